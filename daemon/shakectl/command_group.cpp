#include "daemon/shakectl/command_group.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <sstream>

#include "daemon/shakectl/arguments.hpp"

namespace shake::daemon::shakectl {

namespace {

/// The part of a group's usage that describes `verb`: its line ("  verb ...") and the lines
/// indented under it, up to the next verb. Empty when the usage has no such line.
std::string verb_usage(const char* group, const std::string& usage, const std::string& verb) {
  std::istringstream in(usage);
  std::string line, out;
  bool inside = false;
  while (std::getline(in, line)) {
    const bool verb_line = line.rfind("  ", 0) == 0 && line.size() > 2 && line[2] != ' ';
    if (verb_line)
      inside = line.compare(2, verb.size() + 1, verb + " ") == 0 || line == "  " + verb;
    if (inside)
      out += (out.empty() ? "usage: shakectl " + std::string(group) + " " + line.substr(2) : line) +
             "\n";
  }
  return out;
}

bool asks_help(const std::vector<std::string>& args) {
  return std::any_of(args.begin(), args.end(),
                     [](const std::string& a) { return a == "--help" || a == "-h"; });
}

}  // namespace

int dispatch_verbs(const char* group, const char* usage, const std::vector<Verb>& verbs,
                   const std::vector<std::string>& args) {
  // `--help` anywhere after a verb: that verb's usage (before: "unknown option '--help'").
  if (!args.empty() && asks_help({args.begin() + 1, args.end()})) {
    const std::string mine = verb_usage(group, usage, args[0]);
    std::fputs(mine.empty() ? usage : mine.c_str(), stdout);
    return kExitOk;
  }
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
