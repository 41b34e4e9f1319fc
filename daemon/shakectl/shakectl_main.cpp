// shakectl: the operator's command-line tool, `shakectl <group> <verb> [arguments]`.
// Offline groups (reference, frf) work on files without the daemon.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "daemon/shakectl/command_group.hpp"

namespace {

using namespace shake::daemon::shakectl;

std::vector<const CommandGroup*> groups() {
  return {&reference_group(), &frf_group()};
}

void print_usage(FILE* out) {
  std::fputs("usage: shakectl <group> <verb> [arguments]   (shakectl <group> --help)\n\ngroups:\n",
             out);
  for (const auto* g : groups()) std::fprintf(out, "  %-10s %s\n", g->name, g->summary);
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    print_usage(args.empty() ? stderr : stdout);
    return args.empty() ? kExitUsage : kExitOk;
  }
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
