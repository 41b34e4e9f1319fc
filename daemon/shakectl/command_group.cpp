#include "daemon/shakectl/command_group.hpp"

#include <cstdio>
#include <exception>

#include "daemon/shakectl/arguments.hpp"

namespace shake::daemon::shakectl {

int dispatch_verbs(const char* group, const char* usage, const std::vector<Verb>& verbs,
                   const std::vector<std::string>& args) {
  try {
    for (const Verb& v : verbs) {
      if (args[0] == v.name) return v.run({args.begin() + 1, args.end()});
    }
    throw UsageError("unknown verb '" + std::string(group) + " " + args[0] + "'");
  } catch (const UsageError& e) {
    std::fprintf(stderr, "shakectl: %s\n%s", e.what(), usage);
  } catch (const std::exception& e) {  // bad input files (config::InputError) and the rest
    std::fprintf(stderr, "shakectl: %s\n", e.what());
  }
  return kExitUsage;
}

}  // namespace shake::daemon::shakectl
