// A small command-line reader for shakectl's verbs: positionals, `--key value` options
// (repeatable), and `--flag` switches declared by the verb.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace shake::daemon::shakectl {

/// A usage error: shakectl prints it with the group's usage and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Arguments {
 public:
  /// Parses args (after the verb). `options` take a value, `flags` do not; anything else
  /// starting with `--` is a UsageError.
  Arguments(const std::vector<std::string>& args, const std::set<std::string>& options,
            const std::set<std::string>& flags);

  [[nodiscard]] const std::vector<std::string>& positionals() const { return positionals_; }
  [[nodiscard]] bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  [[nodiscard]] bool has(const std::string& name) const { return values_.count(name) > 0; }
  /// Last value of an option, if given.
  [[nodiscard]] std::optional<std::string> value(const std::string& name) const;
  /// Every value of a repeatable option, in order.
  [[nodiscard]] std::vector<std::string> values(const std::string& name) const;
  /// Option as a number (UsageError naming it when not a number).
  [[nodiscard]] std::optional<double> number(const std::string& name) const;
  /// Option `LO:HI` as two increasing numbers.
  [[nodiscard]] std::optional<std::array<double, 2>> band(const std::string& name) const;

 private:
  std::vector<std::string> positionals_;
  std::multimap<std::string, std::string> values_;
  std::set<std::string> flags_;
};

}  // namespace shake::daemon::shakectl
