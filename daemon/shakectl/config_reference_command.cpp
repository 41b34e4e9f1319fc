// `shakectl config-reference`: docs/configuration.md's reference tables, made from the rig
// file's readers over the shipped rigs (config/config_reference.hpp; offline, reads no file).
#include <cstdio>
#include <exception>

#include "config/config_reference.hpp"
#include "daemon/shakectl/command_group.hpp"

namespace shake::daemon::shakectl {
namespace config_reference_verbs {

constexpr const char* kUsage =
    "usage: shakectl config-reference\n"
    "  prints the rig file's keys as Markdown tables (key, type, range or choices, required,\n"
    "  default), one per top-level section, as the readers read the shipped rigs:\n"
    "  docs/configuration.md holds them between its config-reference markers\n";

int run(const std::vector<std::string>& args) {
  if (!args.empty()) {
    const bool help = args[0] == "--help" || args[0] == "-h";
    std::fputs(kUsage, help ? stdout : stderr);
    if (!help) std::fprintf(stderr, "shakectl: config-reference takes no arguments\n");
    return help ? kExitOk : kExitUsage;
  }
  try {
    std::fputs(config::config_reference_markdown().c_str(), stdout);
    return kExitOk;
  } catch (const std::exception& e) {  // a shipped rig that does not load: a build's bug
    std::fprintf(stderr, "shakectl: config-reference: %s\n", e.what());
    return kExitFailure;
  }
}

}  // namespace config_reference_verbs

const CommandGroup& config_reference_group() {
  static const CommandGroup group{"config-reference",
                                  "docs/configuration.md's reference tables, made from the "
                                  "rig file's readers (offline)",
                                  config_reference_verbs::kUsage, &config_reference_verbs::run,
                                  true};
  return group;
}

}  // namespace shake::daemon::shakectl
