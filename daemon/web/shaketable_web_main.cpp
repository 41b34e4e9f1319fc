// shaketable-web: the operator's console (docs/operator-guide.md, "The web console").
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "daemon/web/console_hub.hpp"
#include "daemon/web/sessions.hpp"
#include "daemon/web/web_options.hpp"
#include "daemon/web/web_server.hpp"

namespace {

std::string shakectl_beside_me() {
  std::error_code ec;
  const auto me = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto beside = me.parent_path() / "shakectl";
    if (std::filesystem::exists(beside, ec)) return beside.string();
  }
  return "/usr/bin/shakectl";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace shake::web;
  spdlog::set_default_logger(spdlog::stderr_color_mt("shaketable-web"));
  const ParsedOptions parsed = parse_web_options(std::vector<std::string>(argv + 1, argv + argc));
  if (parsed.help) {
    std::cout << parsed.message;
    return 0;
  }
  if (!parsed.options) {
    std::cerr << "shaketable-web: " << parsed.message << "\n";
    return 2;
  }
  WebOptions options = *parsed.options;
  if (options.shakectl.empty()) options.shakectl = shakectl_beside_me();
  if (options.listen.host == "0.0.0.0" || options.listen.host == "::") {
    std::cerr << "shaketable-web: --listen " << options.listen.authority()
              << ": give the address of the one interface to serve on (browsers name it in "
                 "their Host header, which the console checks)\n";
    return 2;
  }
  std::string hash;
  if (!options.password_hash_file.empty()) {
    std::ifstream in(options.password_hash_file);
    if (!in || !std::getline(in, hash) || hash.empty() || hash.front() != '$') {
      std::cerr << "shaketable-web: --password-hash-file " << options.password_hash_file
                << ": expected one crypt(3) hash on its first line (e.g. from `mkpasswd -m "
                   "yescrypt`)\n";
      return 2;
    }
  }

  boost::asio::io_context io;
  ConsoleHub hub(io, options);
  Sessions sessions(random_hex(24));
  ServerContext ctx{io, options, hub, sessions, hash, options.listen};
  WebServer server(ctx);
  try {
    server.listen();
  } catch (const boost::system::system_error& e) {
    std::cerr << "shaketable-web: cannot listen on " << options.listen.authority() << ": "
              << e.code().message() << "\n";
    return 1;
  }
  if (!options.listen.loopback()) {
    spdlog::warn(
        "serving {} over plain HTTP beyond this machine (--public): anyone on that "
        "network can watch the rig and press Stop; motion needs the token",
        ctx.bound.authority());
  }
  hub.start();
  std::printf("console: http://%s/?token=%s\n", ctx.bound.authority().c_str(),
              sessions.login_token().c_str());
  std::fflush(stdout);

  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code&, int sig) {
    spdlog::info("signal {}: the console stops (the rig is not touched)", sig);
    io.stop();
  });
  io.run();
  return 0;
}
