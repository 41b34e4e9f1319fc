// shakectl: the operator's command-line tool.
//   shakectl [--socket PATH] [--json] COMMAND ...   the daemon's commands over its socket,
//                                                   one per command of the protocol's table
//   shakectl <group> <verb> [arguments]             offline groups (reference, frf, results)
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "config/did_you_mean.hpp"
#include "daemon/protocol/wire_reference.hpp"
#include "daemon/shakectl/command_group.hpp"
#include "daemon/shakectl/daemon_client.hpp"
#include "daemon/shakectl/socket_cli.hpp"
#include "daemon/shakectl/socket_commands.hpp"

namespace {

using namespace shake::daemon::shakectl;

std::vector<const CommandGroup*> groups() {
  return {&reference_group(), &frf_group(), &results_group(), &report_group(),
          &config_reference_group(), &commission_group()};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "shakectl: the operator's tool for shaketabled.\n"
      "Daemon commands go over its socket; exit status: 0 ok, 1 the daemon refused (or "
      "the campaign did not complete), 2 usage, 3 cannot connect, 130 detached by Ctrl-C.",
      "shakectl"};
  GlobalOptions options{kDefaultSocket, false, false};
  app.add_option("--socket", options.socket, "the daemon's socket")
      ->type_name("PATH")
      ->capture_default_str();
  app.add_flag("--json", options.json, "print the raw reply line");
  app.add_flag("--detach", options.detach,
               "Ctrl-C leaves a command that moves the table going and shakectl exits 130 "
               "(default: the first Ctrl-C sends stop, a second abort)");
  app.require_subcommand(1);
  std::vector<SocketSubcommand> socket = add_socket_commands(app);
  // The offline groups parse their own verbs: everything after the group goes to them.
  std::vector<std::pair<const CommandGroup*, CLI::App*>> offline;
  for (const auto* g : groups()) {
    CLI::App* sub = app.add_subcommand(g->name, g->summary);
    sub->prefix_command();
    sub->set_help_flag();
    sub->group(g->offline ? "Offline (no daemon needed)" : "Commissioning");
    offline.emplace_back(g, sub);
  }
  CLI::App* table = app.add_subcommand(
      "protocol-table",
      "docs/protocol.md's protocol table, made from the protocol's command table");
  table->group("Offline (no daemon needed)");
  bool replies_table = false;
  table->add_flag("--replies", replies_table,
                  "the replies and events field by field instead, made from their types");
  // The first word that is not a global option names the command: say so when it is none.
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--socket") {
      ++i;
      continue;
    }
    if (word.rfind("-", 0) == 0) continue;
    std::vector<std::string> names;
    for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      names.push_back(sub->get_name());
    }
    if (std::find(names.begin(), names.end(), word) != names.end()) break;
    const std::string guess = shake::config::closest_match(word, names);
    std::fprintf(stderr, "shakectl: unknown command '%s'%s (shakectl --help lists them)\n",
                 word.c_str(), guess.empty() ? "" : ("; did you mean '" + guess + "'?").c_str());
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (table->parsed()) {
    std::fputs((replies_table ? shake::protocol::markdown_wire_reference()
                              : shake::protocol::markdown_table())
                   .c_str(),
               stdout);
    return kExitOk;
  }
  for (const auto& s : socket) {
    if (s.app->parsed()) return run_socket_command(options, build_request(s));
  }
  for (const auto& [g, sub] : offline) {
    if (!sub->parsed()) continue;
    const std::vector<std::string> args = sub->remaining();
    if (args.empty() ? !g->runs_without_verb : (args[0] == "--help" || args[0] == "-h")) {
      std::fputs(g->usage, args.empty() ? stderr : stdout);
      return args.empty() ? kExitUsage : kExitOk;
    }
    return g->run(args);
  }
  return kExitUsage;
}
