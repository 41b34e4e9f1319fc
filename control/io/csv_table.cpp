#include "control/io/csv_table.hpp"

#include <algorithm>

#include "config/diagnostic.hpp"

namespace shake::control {
namespace {

using config::Diagnostic;
using config::InputError;

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

}  // namespace

const CsvMeta* CsvTable::find_meta(const std::string& key) const {
  for (const auto& m : meta)
    if (m.key == key) return &m;
  return nullptr;
}

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

CsvTable parse_csv_table(const std::string& text, const std::string& name) {
  CsvTable table;
  table.file = name;
  std::vector<double> flat;
  std::string_view rest(text);
  int line_no = 0;
  while (!rest.empty()) {
    const std::size_t eol = rest.find('\n');
    const std::string_view raw = rest.substr(0, eol);
    rest = eol == std::string_view::npos ? std::string_view{} : rest.substr(eol + 1);
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty()) continue;
    if (line.front() == '#') {
      if (!table.header.empty()) continue;
      const std::string_view body = trim(line.substr(1));
      const std::size_t colon = body.find(':');
      if (colon != std::string_view::npos) {
        CsvMeta m{std::string(trim(body.substr(0, colon))),
                  std::string(trim(body.substr(colon + 1))), line_no};
        if (const CsvMeta* first = table.find_meta(m.key)) {
          throw InputError(Diagnostic{name, line_no, 0, m.key,
                                      "'# " + m.key + ":' is given twice (lines " +
                                          std::to_string(first->line) + " and " +
                                          std::to_string(line_no) + ")"});
        }
        table.meta.push_back(std::move(m));
      }
      continue;
    }
    const auto fields = split(line);
    if (table.header.empty()) {
      if (fields.size() > kMaxCsvColumns) {
        throw InputError(Diagnostic{name, line_no, 0, "header",
                                    std::to_string(fields.size()) + " columns, more than " +
                                        std::to_string(kMaxCsvColumns)});
      }
      for (const auto f : fields) {
        const auto column = static_cast<int>(f.data() - raw.data()) + 1;
        if (f.empty()) {
          throw InputError(Diagnostic{name, line_no, column, "header", "empty column name"});
        }
        // A repeated name would make one column shadow the other (which one drives a channel?).
        const auto first = std::find(table.header.begin(), table.header.end(), f);
        if (first != table.header.end()) {
          throw InputError(Diagnostic{name, line_no, column, std::string(f),
                                      "column '" + std::string(f) + "' appears twice (columns " +
                                          std::to_string(first - table.header.begin() + 1) +
                                          " and " + std::to_string(table.header.size() + 1) + ")"});
        }
        table.header.emplace_back(f);
      }
      table.header_line = line_no;
      continue;
    }
    if (fields.size() != table.header.size()) {
      throw InputError(Diagnostic{name, line_no, 0, "",
                                  "expected " + std::to_string(table.header.size()) +
                                      " fields (as in the header), found " +
                                      std::to_string(fields.size())});
    }
    if (flat.size() + fields.size() > kMaxCsvCells) {
      throw InputError(Diagnostic{name, line_no, 0, "",
                                  "more than " + std::to_string(kMaxCsvCells / fields.size()) +
                                      " rows of " + std::to_string(fields.size()) + " columns"});
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      double v = 0.0;
      if (!parse_double(fields[i], v)) {
        const auto column = static_cast<int>(fields[i].data() - raw.data()) + 1;
        throw InputError(Diagnostic{name, line_no, column, table.header[i],
                                    "'" + std::string(fields[i]) + "' is not a number"});
      }
      flat.push_back(v);
    }
    table.row_lines.push_back(line_no);
  }
  if (table.header.empty()) {
    throw InputError(
        Diagnostic{name, std::max(line_no, 1), 0, "", "the file is empty (no header line)"});
  }
  if (table.row_lines.empty()) {
    throw InputError(Diagnostic{name, table.header_line, 0, "", "no data rows after the header"});
  }
  const auto rows = static_cast<Eigen::Index>(table.row_lines.size());
  const auto cols = static_cast<Eigen::Index>(table.header.size());
  table.values =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          flat.data(), rows, cols);
  return table;
}

}  // namespace shake::control
