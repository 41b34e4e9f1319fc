// Loading and validating a rig configuration file.
#pragma once

#include <cstddef>
#include <string>
#include <variant>
#include <vector>

#include "config/diagnostic.hpp"
#include "config/rig_config.hpp"

namespace shake::config {

class KeySchema;

/// Either a fully validated rig, or every problem found in the file.
struct LoadResult {
  std::optional<RigConfig> rig;
  std::vector<Diagnostic> errors;
  [[nodiscard]] bool ok() const { return rig.has_value(); }
};

/// Largest rig file read (the shipped ones are under 10 kB).
inline constexpr std::size_t kMaxRigFileBytes = std::size_t{4} << 20;

/// Parses and validates `path`. Never throws for bad input: all problems land in `errors`.
LoadResult load_rig_config(const std::string& path);

/// Same, from YAML text (`name` stands for the file in messages). With `schema`, every key the
/// readers read is also recorded there (config/key_schema.hpp); the result is the same.
LoadResult parse_rig_config(const std::string& yaml_text, const std::string& name,
                            KeySchema* schema = nullptr);

/// Loads or throws InputError with every diagnostic.
RigConfig load_rig_config_or_throw(const std::string& path);

}  // namespace shake::config
