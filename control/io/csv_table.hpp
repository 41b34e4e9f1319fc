// A numeric CSV table with a header line and optional `# key: value` metadata lines.
//
//     # fs_hz: 1000           <- metadata (before the header); other comments are ignored
//     t_s,X1,Y1               <- header: column names
//     0.000,0.01,-0.02        <- one number per column
// Blank lines are skipped; CR LF line ends are accepted. Column names are unique. Every problem
// is an InputError that names the file, the line, the column and the field.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "control/io/text_file.hpp"

namespace shake::control {

/// Bounds of a table: a reference of 2^22 samples (70 min at 1 kHz) by 8 channels, an FRF of
/// 24 x 24 channels (the rig's cap: 1 + 2 x 24^2 + 24 = 1177 columns, frf_csv.cpp asserts it)
/// on 16385 lines.
inline constexpr std::size_t kMaxCsvColumns = 2048;
inline constexpr std::size_t kMaxCsvCells = std::size_t{1} << 25;

struct CsvMeta {
  std::string key, value;
  int line = 0;
};

struct CsvTable {
  std::string file;
  std::vector<CsvMeta> meta;
  std::vector<std::string> header;
  int header_line = 0;
  Eigen::MatrixXd values;      ///< rows x header.size()
  std::vector<int> row_lines;  ///< file line of each row (1-based)

  /// Metadata value of `key`, or nullptr.
  [[nodiscard]] const CsvMeta* find_meta(const std::string& key) const;
  /// Index of column `name`, or -1.
  [[nodiscard]] int column(const std::string& name) const;
};

/// Parses `text`; `name` stands for the file in messages. Throws config::InputError (file,
/// line, column, field) on bad input.
CsvTable parse_csv_table(const std::string& text, const std::string& name);

}  // namespace shake::control
