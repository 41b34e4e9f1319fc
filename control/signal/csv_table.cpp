#include "control/signal/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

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

std::string_view trim(std::string_view s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

bool parse_double(std::string_view s, double& value) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && ptr == s.data() + s.size() && std::isfinite(value);
}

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

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(Diagnostic{path, 0, 0, "", std::string("cannot open the file: ") +
                                                    std::strerror(errno)});
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

CsvTable read_csv_table(const std::string& path) {
  return parse_csv_table(read_text_file(path), path);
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
        table.meta.push_back({std::string(trim(body.substr(0, colon))),
                              std::string(trim(body.substr(colon + 1))), line_no});
      }
      continue;
    }
    const auto fields = split(line);
    if (table.header.empty()) {
      for (const auto f : fields) {
        if (f.empty()) {
          throw InputError(Diagnostic{name, line_no, 0, "header", "empty column name"});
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
