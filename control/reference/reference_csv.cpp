#include "control/reference/reference_csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>

#include "config/diagnostic.hpp"
#include "control/io/atomic_write.hpp"
#include "control/io/csv_table.hpp"
#include "control/reference/acceleration_units.hpp"
#include "control/reference/record_bounds.hpp"

namespace shake::control {
namespace {

using config::Diagnostic;
using config::InputError;

}  // namespace

RecordSet load_reference_csv(const std::string& path, std::optional<double> dt_s) {
  return parse_reference_csv(read_text_file(path), path, dt_s);
}

RecordSet parse_reference_csv(const std::string& text, const std::string& name,
                              std::optional<double> dt_s) {
  const CsvTable t = parse_csv_table(text, name);
  const int time_col = t.column("t_s");
  double dt = 0.0;
  if (const auto* m = t.find_meta("dt_s")) {
    if (!parse_double(m->value, dt) || !(dt > 0.0)) {
      throw InputError(
          Diagnostic{name, m->line, 0, "dt_s", "'" + m->value + "' is not a positive number"});
    }
  }
  const double header_dt = dt;  // 0: no '# dt_s:'
  if (dt_s) dt = *dt_s;
  const Eigen::Index n = t.values.rows();
  if (time_col >= 0) {
    if (n < 2)
      throw InputError(Diagnostic{name, t.header_line, 0, "t_s", "need at least two samples"});
    const auto time = t.values.col(time_col);
    dt = time[1] - time[0];
    if (!(dt > 0.0))
      throw InputError(Diagnostic{name, t.row_lines[1], 0, "t_s", "time must increase"});
    for (Eigen::Index i = 1; i < n; ++i) {
      const double step = time[i] - time[i - 1];
      if (std::abs(step - dt) > 1e-3 * dt) {
        throw InputError(Diagnostic{name, t.row_lines[static_cast<std::size_t>(i)], 0, "t_s",
                                    "samples are not uniformly spaced (step " +
                                        std::to_string(step) + " s, expected " +
                                        std::to_string(dt) + " s)"});
      }
    }
    // Both given: they must agree (the column silently winning hid a file made at another rate).
    if (header_dt > 0.0 && std::abs(header_dt - dt) > 1e-6 * dt) {
      const auto* m = t.find_meta("dt_s");
      throw InputError(Diagnostic{name, m->line, 0, "dt_s",
                                  "the header's sample interval " + std::to_string(header_dt) +
                                      " s is not the t_s column's " + std::to_string(dt) +
                                      " s (line " + std::to_string(t.row_lines[1]) +
                                      "): give one, or make them agree"});
    }
  } else if (!(dt > 0.0)) {
    throw InputError(Diagnostic{name, t.header_line, 0, "t_s",
                                "no t_s column: give the sample interval as '# dt_s: ...'"});
  }
  // Where dt came from, for the message: the t_s rows, the '# dt_s:' line or the caller.
  const auto* dt_meta = t.find_meta("dt_s");
  const int dt_line = time_col >= 0 ? t.row_lines[1] : dt_meta ? dt_meta->line : t.header_line;
  const char* dt_key = time_col >= 0 ? "t_s" : "dt_s";
  if (const auto why = sample_interval_problem(dt)) {
    throw InputError(Diagnostic{name, dt_line, 0, dt_key, *why});
  }
  if (const auto why = record_length_problem(static_cast<double>(n), dt)) {
    throw InputError(Diagnostic{name, t.row_lines.back(), 0, dt_key, *why});
  }
  // `# unit:` (results export writes it): the columns' unit, an acceleration converted to g.
  double per_unit = 1.0;
  std::string units = "g";
  if (const auto* m = t.find_meta("unit")) {
    const auto g = g_per_unit(m->value);
    if (!g) {
      throw InputError(Diagnostic{name, m->line, 0, "unit",
                                  "'" + m->value + "' is not an acceleration (" +
                                      acceleration_units_list() +
                                      "): a reference is the table's acceleration"});
    }
    per_unit = *g;
    units = m->value;
  }
  RecordSet records;
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    if (static_cast<int>(c) == time_col) continue;
    const Eigen::VectorXd col = t.values.col(static_cast<Eigen::Index>(c)) * per_unit;
    Eigen::Index worst = 0;
    col.cwiseAbs().maxCoeff(&worst);
    if (const auto why = sample_value_problem(col[worst])) {
      throw InputError(
          Diagnostic{name, t.row_lines[static_cast<std::size_t>(worst)], 0, t.header[c], *why});
    }
    Record r;
    r.channel = t.header[c];
    r.source = name + ":" + t.header[c];
    r.dt_s = dt;
    r.units = units;
    r.per_unit = per_unit;
    r.g = col;
    records.push_back(std::move(r));
  }
  if (records.empty()) {
    throw InputError(
        Diagnostic{name, t.header_line, 0, "header", "no channel columns besides t_s"});
  }
  return records;
}

void write_reference_csv(const std::string& path, const Reference& reference) {
  std::string out = "t_s";
  for (const auto& c : reference.channels) out += "," + c;
  out += '\n';
  char buf[32];
  for (Eigen::Index t = 0; t < reference.g.rows(); ++t) {
    const double time = static_cast<double>(t) / reference.fs_hz;
    out.append(buf, std::to_chars(buf, buf + sizeof buf, time).ptr);
    for (Eigen::Index c = 0; c < reference.g.cols(); ++c) {
      out += ',';
      out.append(buf, std::to_chars(buf, buf + sizeof buf, reference.g(t, c)).ptr);
    }
    out += '\n';
  }
  write_file_atomically(path, out);  // control/io/atomic_write.hpp
}

}  // namespace shake::control
