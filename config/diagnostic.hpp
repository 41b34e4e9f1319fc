// A located error message: which file, where in it, which key, what is wrong.
//
// Every loader of the project (rig YAML, reference files, FRF files) reports bad input this
// way, so an operator always sees `file:line:column: key.path: message`.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace shake::config {

struct Diagnostic {
  std::string file;
  int line = 0;     ///< 1-based; 0 when the problem is not at one place in the file
  int column = 0;   ///< 1-based; 0 when unknown
  std::string key;  ///< key path such as `tables[1].actuators[3].stroke_m`; may be empty
  std::string message;

  /// `file:line:column: key: message`, leaving out the parts that are unknown.
  [[nodiscard]] std::string str() const;
};

/// Thrown by loaders that fail on the first error; carries every diagnostic found.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Diagnostic> diagnostics);
  explicit InputError(Diagnostic diagnostic);
  [[nodiscard]] const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// Joins diagnostics one per line.
std::string join(const std::vector<Diagnostic>& diagnostics);

/// `[X1 Y1 Z1]`: a list of names (channels, actuators) as messages show it.
std::string name_list(const std::vector<std::string>& names);

}  // namespace shake::config
