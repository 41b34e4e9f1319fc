// Reference CSV files: `t_s,<channel>,...` with one row per sample, accelerations in g.
//
//     # dt_s: 0.001            <- optional; required when there is no t_s column
//     # unit: m/s^2            <- optional (default g): an acceleration, converted to g;
//                                 `results export` writes it (a drive's `m` is refused)
//     t_s,X1,Y1,Z1,X2,Y2,Z2
//     0.000,0.0,0.0,...
// With a t_s column the samples must be uniformly spaced (to 0.1 % of dt); dt is taken from
// it. Without one, dt comes from `# dt_s:` or the caller. Errors name file, line and column.
#pragma once

#include <optional>
#include <string>

#include "control/reference/reference.hpp"

namespace shake::control {

/// Every channel column as a Record (channel = column name, source = "file:column").
RecordSet load_reference_csv(const std::string& path, std::optional<double> dt_s = std::nullopt);

/// Same from text; `name` stands for the file in messages.
RecordSet parse_reference_csv(const std::string& text, const std::string& name,
                              std::optional<double> dt_s = std::nullopt);

/// Writes `t_s,<channels>` rows (shortest round-trip numbers); throws InputError on failure.
void write_reference_csv(const std::string& path, const Reference& reference);

}  // namespace shake::control
