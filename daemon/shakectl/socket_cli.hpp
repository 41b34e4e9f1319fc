// shakectl's daemon commands, made from the protocol's command table: one CLI11 subcommand per
// command, one positional or --option per field (types, choices, ranges, what is required
// and what excludes what, as the table says), and the request line built from what was given.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "daemon/protocol/command_table.hpp"

namespace shake::daemon::shakectl {

/// What the command line gave for one field (only the member of its type is used).
struct FieldInput {
  std::string text;
  std::vector<std::string> list;
  double number = 0;
  long long integer = 0;
  bool flag = false;
  CLI::Option* option = nullptr;
};

/// One command's subcommand and the inputs CLI11 parses into.
struct SocketSubcommand {
  const protocol::CommandSpec* spec = nullptr;
  CLI::App* app = nullptr;
  std::map<std::string, FieldInput> inputs;
};

/// Adds a subcommand per command of the table to `app`. The returned objects hold the parsed
/// values: keep them alive (and in place) until the request is built.
std::vector<SocketSubcommand> add_socket_commands(CLI::App& app);

/// The request of the subcommand that was given (paths made absolute: the daemon runs elsewhere).
nlohmann::json build_request(const SocketSubcommand& sub);

}  // namespace shake::daemon::shakectl
