// A numeric CSV table with a header line and optional `# key: value` metadata lines.
//
//     # fs_hz: 1000           <- metadata (before the header); other comments are ignored
//     t_s,X1,Y1               <- header: column names
//     0.000,0.01,-0.02        <- one number per column
// Blank lines are skipped; CR LF line ends are accepted. Every problem is an InputError that
// names the file, the line, the column and the field.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace shake::control {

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

/// Reads and parses `path`. Throws config::InputError (file, line, column, field) on bad input.
CsvTable read_csv_table(const std::string& path);

/// Same from text; `name` stands for the file in messages.
CsvTable parse_csv_table(const std::string& text, const std::string& name);

/// Reads a whole file; throws config::InputError naming it when it cannot be opened.
std::string read_text_file(const std::string& path);

/// Parses a double (leading/trailing blanks allowed); false when `s` is not a number.
bool parse_double(std::string_view s, double& value);

/// Trims blanks and CRs from both ends.
std::string_view trim(std::string_view s);

}  // namespace shake::control
