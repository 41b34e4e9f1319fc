// shakectl: the operator's command-line tool.
//   shakectl [--socket PATH] [--json] COMMAND ...   the daemon's commands over its socket
//   shakectl <group> <verb> [arguments]             offline groups (reference, frf): files only
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "daemon/shakectl/command_group.hpp"
#include "daemon/shakectl/daemon_client.hpp"
#include "daemon/shakectl/socket_commands.hpp"

namespace {

using namespace shake::daemon::shakectl;

std::vector<const CommandGroup*> groups() {
  return {&reference_group(), &frf_group(), &results_group()};
}

void print_usage(FILE* out) {
  std::fputs(
      "usage: shakectl [--socket PATH] [--json] COMMAND ...\n"
      "       shakectl <group> <verb> [arguments]   (shakectl <group> --help)\n\n",
      out);
  std::fputs(socket_usage(), out);
  std::fputs("\noffline groups (no daemon needed):\n", out);
  for (const auto* g : groups()) std::fprintf(out, "  %-10s %s\n", g->name, g->summary);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  GlobalOptions options{kDefaultSocket, false};
  while (!args.empty() && (args[0] == "--socket" || args[0] == "--json")) {
    if (args[0] == "--json") {
      options.json = true;
      args.erase(args.begin());
      continue;
    }
    if (args.size() < 2) {
      std::fputs("shakectl: --socket needs a PATH\n", stderr);
      return kExitUsage;
    }
    options.socket = args[1];
    args.erase(args.begin(), args.begin() + 2);
  }
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    print_usage(args.empty() ? stderr : stdout);
    return args.empty() ? kExitUsage : kExitOk;
  }
  if (is_socket_command(args[0])) return run_socket_command(options, args);
  for (const auto* g : groups()) {
    if (args[0] != g->name) continue;
    if (args.size() < 2 || args[1] == "--help" || args[1] == "-h") {
      std::fputs(g->usage, args.size() < 2 ? stderr : stdout);
      return args.size() < 2 ? kExitUsage : kExitOk;
    }
    return g->run(std::vector<std::string>(args.begin() + 1, args.end()));
  }
  std::fprintf(stderr, "shakectl: unknown command group '%s'\n", args[0].c_str());
  print_usage(stderr);
  return kExitUsage;
}
