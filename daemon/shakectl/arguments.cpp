#include "daemon/shakectl/arguments.hpp"

#include "control/io/text_file.hpp"

namespace shake::daemon::shakectl {

Arguments::Arguments(const std::vector<std::string>& args, const std::set<std::string>& options,
                     const std::set<std::string>& flags) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0) {
      positionals_.push_back(a);
      continue;
    }
    const std::string name = a.substr(2);
    if (flags.count(name)) {
      flags_.insert(name);
    } else if (options.count(name)) {
      if (i + 1 >= args.size()) throw UsageError("option '" + a + "' needs a value");
      values_.emplace(name, args[++i]);
    } else {
      throw UsageError("unknown option '" + a + "'");
    }
  }
}

std::optional<std::string> Arguments::value(const std::string& name) const {
  const auto range = values_.equal_range(name);
  if (range.first == range.second) return std::nullopt;
  return std::prev(range.second)->second;
}

std::vector<std::string> Arguments::values(const std::string& name) const {
  std::vector<std::string> out;
  for (auto [it, end] = values_.equal_range(name); it != end; ++it) out.push_back(it->second);
  return out;
}

std::optional<double> Arguments::number(const std::string& name) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  double x = 0.0;
  if (!control::parse_double(*v, x))
    throw UsageError("--" + name + ": '" + *v + "' is not a number");
  return x;
}

std::optional<std::array<double, 2>> Arguments::band(const std::string& name) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  const std::size_t colon = v->find(':');
  double lo = 0.0, hi = 0.0;
  if (colon == std::string::npos || !control::parse_double(v->substr(0, colon), lo) ||
      !control::parse_double(v->substr(colon + 1), hi) || lo < 0.0 || !(hi > lo)) {
    throw UsageError("--" + name + ": '" + *v + "' is not a band LO:HI in Hz (0 <= LO < HI)");
  }
  return std::array<double, 2>{lo, hi};
}

}  // namespace shake::daemon::shakectl
