#include "control/reference/at2_loader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <vector>

#include "config/diagnostic.hpp"
#include "control/io/text_file.hpp"
#include "control/reference/acceleration_units.hpp"
#include "control/reference/record_bounds.hpp"

namespace shake::control {
namespace {

using config::Diagnostic;
using config::InputError;

struct Line {
  std::string_view text;
  int number = 0;
};

/// Lines without their CR / CR CR / LF terminators.
std::vector<Line> split_lines(std::string_view text) {
  std::vector<Line> lines;
  int number = 0;
  while (!text.empty()) {
    const std::size_t eol = text.find('\n');
    std::string_view line = text.substr(0, eol);
    while (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back({line, ++number});
    text = eol == std::string_view::npos ? std::string_view{} : text.substr(eol + 1);
  }
  return lines;
}

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

/// Whitespace/comma separated tokens with their column (1-based).
std::vector<std::pair<std::string_view, int>> tokens(std::string_view line) {
  std::vector<std::pair<std::string_view, int>> out;
  std::size_t i = 0;
  const auto sep = [](char c) { return c == ' ' || c == '\t' || c == ','; };
  while (i < line.size()) {
    while (i < line.size() && sep(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !sep(line[i])) ++i;
    if (i > start) out.emplace_back(line.substr(start, i - start), static_cast<int>(start) + 1);
  }
  return out;
}

/// The number after `key` and an optional '=' in an upper-cased line, e.g. `DT= .01000`.
std::optional<double> value_after(const std::string& line, const std::string& key) {
  const std::size_t at = line.find(key);
  if (at == std::string::npos) return std::nullopt;
  std::size_t i = at + key.size();
  while (i < line.size() && (line[i] == ' ' || line[i] == '=')) ++i;
  std::size_t j = i;
  while (j < line.size() && (std::isdigit(static_cast<unsigned char>(line[j])) || line[j] == '.' ||
                             line[j] == '-' || line[j] == '+' || line[j] == 'E')) {
    ++j;
  }
  double v = 0.0;
  if (!parse_double(std::string_view(line).substr(i, j - i), v)) return std::nullopt;
  return v;
}

/// NPTS and DT from the header line, in either the `NPTS=, DT=` or the `n dt NPTS, DT` form.
bool parse_npts_dt(std::string_view text, double& npts, double& dt) {
  const std::string line = upper(text);
  if (line.find("NPTS") == std::string::npos) return false;
  const auto n = value_after(line, "NPTS");
  const auto d = value_after(line, "DT");
  if (n && d) {
    npts = *n, dt = *d;
    return true;
  }
  const auto t = tokens(text);  // NGA-West1: the two numbers come first
  return t.size() >= 2 && parse_double(t[0].first, npts) && parse_double(t[1].first, dt);
}

}  // namespace

GroundMotion load_at2(const std::string& path) {
  return parse_at2(read_text_file(path), path);
}

GroundMotion parse_at2(const std::string& text, const std::string& name) {
  const auto lines = split_lines(text);
  const auto blank = [](const Line& l) { return trim(l.text).empty(); };
  if (std::all_of(lines.begin(), lines.end(), blank)) {
    throw InputError(Diagnostic{name, 1, 0, "", "the file is empty"});
  }
  GroundMotion m;
  m.file = name;
  if (lines.size() > 1) m.title = std::string(trim(lines[1].text));
  // The NPTS/DT line is line 4 in every dialect; accept it anywhere in the first 10 lines.
  std::size_t header = lines.size();
  double npts = 0.0;
  for (std::size_t i = 0; i < std::min<std::size_t>(lines.size(), 10); ++i) {
    if (parse_npts_dt(lines[i].text, npts, m.dt_s)) {
      header = i;
      break;
    }
    const std::string u = upper(lines[i].text);
    const std::size_t at = u.find("UNITS OF");
    if (at != std::string::npos) {
      // First word after UNITS OF, without trailing punctuation: "G. FILTER POINTS: ..." -> G
      const auto words = tokens(std::string_view(u).substr(at + 8));
      if (!words.empty()) {
        std::string_view w = words.front().first;
        while (!w.empty() && (w.back() == '.' || w.back() == ';')) w.remove_suffix(1);
        m.units = std::string(w);
      }
    }
  }
  if (header == lines.size()) {
    throw InputError(Diagnostic{name, std::min<int>(static_cast<int>(lines.size()), 10), 0, "NPTS",
                                "no 'NPTS=..., DT=...' (or 'n dt NPTS, DT') line in the header"});
  }
  const int hline = lines[header].number;
  const auto header_error = [&](const char* key, const std::string& message) {
    return InputError(Diagnostic{name, hline, 0, key, message});
  };
  if (!(npts >= 1.0) || npts != std::floor(npts)) {
    throw header_error("NPTS", "NPTS must be a positive integer");
  }
  if (!(m.dt_s > 0.0)) throw header_error("DT", "DT must be positive");
  if (const auto why = sample_interval_problem(m.dt_s)) throw header_error("DT", *why);
  if (const auto why = record_length_problem(npts, m.dt_s)) {
    throw header_error("NPTS", *why);
  }
  m.npts = static_cast<int>(npts);
  if (m.units.empty()) m.units = "G";
  const auto per_unit = g_per_unit(m.units);
  if (!per_unit) {
    throw InputError(Diagnostic{name, 0, 0, "units",
                                "unknown units '" + m.units + "' (expected an acceleration: " +
                                    acceleration_units_list() + ")"});
  }
  const double factor = *per_unit;
  // Grown by the values found, not by NPTS: a header cannot make the loader allocate more than
  // the data it carries.
  std::vector<double> values;
  int last_line = hline;
  for (std::size_t i = header + 1; i < lines.size(); ++i) {
    for (const auto& [tok, column] : tokens(lines[i].text)) {
      double v = 0.0;
      if (!parse_double(tok, v)) {
        throw InputError(Diagnostic{name, lines[i].number, column, "",
                                    "'" + std::string(tok) + "' is not a number"});
      }
      if (std::ssize(values) == m.npts) {
        throw InputError(Diagnostic{name, lines[i].number, column, "NPTS",
                                    "more values than NPTS = " + std::to_string(m.npts) +
                                        " (line " + std::to_string(hline) + ")"});
      }
      if (const auto why = sample_value_problem(v * factor)) {
        throw InputError(Diagnostic{name, lines[i].number, column, "", *why});
      }
      values.push_back(v * factor);
    }
    if (!blank(lines[i])) last_line = lines[i].number;
  }
  const auto count = static_cast<int>(values.size());
  if (count < m.npts) {
    throw InputError(Diagnostic{name, last_line, 0, "NPTS",
                                "truncated: NPTS = " + std::to_string(m.npts) + " (line " +
                                    std::to_string(hline) + ") but the data ends after " +
                                    std::to_string(count) + " values"});
  }
  m.g = Eigen::Map<const Eigen::VectorXd>(values.data(), count);
  return m;
}

Record to_record(const GroundMotion& motion) {
  Record r;
  r.source = motion.file;
  r.dt_s = motion.dt_s;
  r.units = motion.units;
  r.g = motion.g;
  return r;
}

}  // namespace shake::control
