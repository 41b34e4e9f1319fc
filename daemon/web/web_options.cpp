#include "daemon/web/web_options.hpp"

#include <CLI/CLI.hpp>
#include <charconv>

namespace shake::web {

bool ListenAddress::loopback() const {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

std::string ListenAddress::authority() const {
  const bool v6 = host.find(':') != std::string::npos;
  return (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

std::optional<ListenAddress> parse_listen(const std::string& text, std::string& error) {
  ListenAddress a;
  std::string host;
  std::string port;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':') {
      error = "--listen '" + text + "': an IPv6 address is written [ADDRESS]:PORT";
      return std::nullopt;
    }
    host = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos) {
      error = "--listen '" + text + "': expected HOST:PORT, e.g. 127.0.0.1:8080";
      return std::nullopt;
    }
    host = text.substr(0, colon);
    port = text.substr(colon + 1);
  }
  if (!host.empty()) a.host = host;
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc{} || end != port.data() + port.size() || value > 65535) {
    error = "--listen '" + text + "': the port must be a number in [0, 65535] (0: any free one)";
    return std::nullopt;
  }
  a.port = static_cast<std::uint16_t>(value);
  return a;
}

ParsedOptions parse_web_options(const std::vector<std::string>& args) {
  CLI::App app{
      "shaketable-web: the operator's console, a web page beside the rig. A client of "
      "shaketabled's socket like shakectl; it prints `console: http://HOST:PORT/?token=TOKEN` "
      "once it serves (the token logs a browser in for motion, when this user may move the "
      "table)."};
  WebOptions o;
  std::string listen = "127.0.0.1:8080";
  app.add_option("--socket", o.socket, "the daemon's socket")->required();
  app.add_option("--listen", listen,
                 "HOST:PORT to serve on (default 127.0.0.1:8080; port 0: any free one)");
  app.add_flag("--public", o.public_bind,
               "allow a --listen address other than loopback (plain HTTP on the lab network: "
               "prefer an SSH tunnel, docs/operator-guide.md)");
  app.add_option("--password-hash-file", o.password_hash_file,
                 "a file with one crypt(3) hash (e.g. from `mkpasswd -m yescrypt`): its "
                 "password logs a browser in as the token does");
  app.add_option("--shakectl", o.shakectl,
                 "shakectl, for campaign reports (default: beside "
                 "this program)");
  app.add_option("--status-period", o.status_period_s, "seconds between status refreshes")
      ->check(CLI::Range(0.05, 10.0));
  ParsedOptions out;
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    out.help = true;
    out.message = app.help();
    return out;
  } catch (const CLI::ParseError& e) {
    out.message = e.what();
    return out;
  }
  std::string error;
  const auto address = parse_listen(listen, error);
  if (!address) {
    out.message = error;
    return out;
  }
  o.listen = *address;
  if (!o.listen.loopback() && !o.public_bind) {
    out.message = "--listen " + listen +
                  ": not a loopback address; the console would serve the lab network over plain "
                  "HTTP. Use an SSH tunnel (docs/operator-guide.md), or add --public";
    return out;
  }
  out.options = o;
  return out;
}

}  // namespace shake::web
