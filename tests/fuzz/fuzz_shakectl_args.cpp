// shakectl's command line: the input's words (split at NUL bytes, as argv cannot hold one)
//   - through the daemon commands' parser (socket_cli.hpp, made from the command table) to
//     the request line shakectl would send: what shakectl accepts the daemon must accept
//     (protocol::parse_request of the line), so that an operator's typo is caught on the
//     command line with the table's own words, never sent half-checked; the line is built
//     without an exception but CLI11's usage errors;
//   - through the offline verbs' reader (arguments.hpp) with a number and a band option:
//     its only refusal is a UsageError.
#include <CLI/CLI.hpp>

#include <string>
#include <variant>
#include <vector>

#include "daemon/protocol/parse_request.hpp"
#include "daemon/shakectl/arguments.hpp"
#include "daemon/shakectl/socket_cli.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace shake;
using namespace shake::daemon::shakectl;

std::vector<std::string> words_of(const std::string& bytes) {
  std::vector<std::string> words;
  std::size_t start = 0;
  while (start <= bytes.size() && words.size() < 32) {
    const std::size_t end = std::min(bytes.find('\0', start), bytes.size());
    words.push_back(bytes.substr(start, end - start));
    start = end + 1;
  }
  return words;
}

void daemon_command(const std::vector<std::string>& words) {
  CLI::App app{"shakectl", "shakectl"};
  std::string socket;
  bool json_out = false, detach = false;
  app.add_option("--socket", socket);
  app.add_flag("--json", json_out);
  app.add_flag("--detach", detach);
  app.require_subcommand(1);
  const std::vector<SocketSubcommand> subs = add_socket_commands(app);
  std::vector<const char*> argv{"shakectl"};
  for (const auto& w : words) argv.push_back(w.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError&) {
    return;  // a usage error: shakectl prints it and exits 2
  }
  for (const auto& s : subs) {
    if (!s.app->parsed()) continue;
    const std::string line =
        build_request(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::strict);
    const protocol::ParseResult parsed = protocol::parse_request(line);
    if (const auto* e = std::get_if<protocol::Error>(&parsed.result)) {
      fuzz::violated("shakectl accepted a command the daemon refuses: " + line + " -> " +
                     e->message);
    }
  }
}

void offline_verb(const std::vector<std::string>& words) {
  try {
    const Arguments a(words, {"band", "amount", "out"}, {"force"});
    (void)a.number("amount");
    (void)a.band("band");
    (void)a.values("out");
    (void)a.positionals();
  } catch (const UsageError& e) {
    if (std::string(e.what()).empty()) fuzz::violated("a usage error without a message");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::string> words = words_of(fuzz::as_text(data, size));
  daemon_command(words);
  offline_verb(words);
  return 0;
}
