#include "control/identify/frf_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "config/diagnostic.hpp"
#include "config/rig_config.hpp"
#include "control/io/atomic_write.hpp"
#include "control/io/csv_table.hpp"

namespace shake::control {

// The FRF of a rig with every channel it may have fits a CSV table: frequency, the re and im
// of each output-input pair, each output's coherence.
static_assert(1 + 2 * config::kMaxRigChannels * config::kMaxRigChannels + config::kMaxRigChannels <=
              static_cast<int>(kMaxCsvColumns));
namespace {

using config::Diagnostic;
using config::InputError;

void put(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
  return out;
}

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::string pair_column(const std::string& out, const std::string& in, const char* part) {
  return "H_" + out + "_" + in + "_" + part;
}

/// Channel names from the header alone: outputs from coh_<out>, inputs from H_<out0>_<in>_re.
void names_from_header(const CsvTable& t, std::vector<std::string>& outputs,
                       std::vector<std::string>& inputs) {
  for (const auto& h : t.header)
    if (h.rfind("coh_", 0) == 0) outputs.push_back(h.substr(4));
  if (outputs.empty()) return;
  const std::string prefix = "H_" + outputs.front() + "_";
  for (const auto& h : t.header) {
    if (h.rfind(prefix, 0) == 0 && h.size() > prefix.size() + 3 &&
        h.compare(h.size() - 3, 3, "_re") == 0) {
      inputs.push_back(h.substr(prefix.size(), h.size() - prefix.size() - 3));
    }
  }
}

/// Bounds of the header values: the rig's loop rates with room, Welch segments of 2 to 2^20.
constexpr double kMinFrfRateHz = 1.0, kMaxFrfRateHz = 100000.0;
constexpr long long kMaxFrfSegment = 1LL << 20;

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

[[noreturn]] void meta_error(const CsvTable& t, const CsvMeta& m, const std::string& message) {
  throw InputError(Diagnostic{t.file, m.line, 0, m.key, "'" + m.value + "' " + message});
}

double meta_number(const CsvTable& t, const CsvMeta& m, double lo, double hi) {
  double v = 0.0;
  if (!parse_double(m.value, v)) meta_error(t, m, "is not a number");
  if (!(v >= lo && v <= hi)) {
    meta_error(t, m, "is outside [" + number_text(lo) + ", " + number_text(hi) + "]");
  }
  return v;
}

}  // namespace

void save_frf_csv(const std::string& path, const Frf& frf) {
  std::string out = "# shaketable FRF (H1: response per drive, multiple coherence per output)\n";
  out += "# rig: " + frf.rig + "\n# fs_hz: ";
  put(out, frf.fs_hz);
  out += "\n# segment: " + std::to_string(frf.segment) +
         "\n# lines: " + std::to_string(frf.f_hz.size()) + "\n# band_hz: ";
  put(out, frf.band_hz[0]);
  out += ' ';
  put(out, frf.band_hz[1]);
  out += "\n# outputs: " + joined(frf.outputs) + "\n# inputs: " + joined(frf.inputs) + "\nf_hz";
  for (const auto& o : frf.outputs)
    for (const auto& i : frf.inputs)
      out += "," + pair_column(o, i, "re") + "," + pair_column(o, i, "im");
  for (const auto& o : frf.outputs) out += ",coh_" + o;
  out += '\n';
  for (Eigen::Index k = 0; k < frf.f_hz.size(); ++k) {
    put(out, frf.f_hz[k]);
    const auto h = frf.h[k];
    for (Eigen::Index r = 0; r < h.rows(); ++r) {
      for (Eigen::Index c = 0; c < h.cols(); ++c) {
        out += ',';
        put(out, h(r, c).real());
        out += ',';
        put(out, h(r, c).imag());
      }
    }
    for (Eigen::Index r = 0; r < frf.coherence.rows(); ++r) {
      out += ',';
      put(out, frf.coherence(r, k));
    }
    out += '\n';
  }
  // Atomically (control/io/atomic_write.hpp): the error carries errno's words.
  write_file_atomically(path, out);
}

Frf load_frf_csv(const std::string& path) {
  return parse_frf_csv(read_text_file(path), path);
}

Frf parse_frf_csv(const std::string& text, const std::string& name) {
  const CsvTable t = parse_csv_table(text, name);
  Frf frf;
  if (const auto* m = t.find_meta("outputs")) frf.outputs = words(m->value);
  if (const auto* m = t.find_meta("inputs")) frf.inputs = words(m->value);
  if (frf.outputs.empty() || frf.inputs.empty()) {
    frf.outputs.clear(), frf.inputs.clear();
    names_from_header(t, frf.outputs, frf.inputs);
  }
  if (frf.outputs.empty() || frf.inputs.empty()) {
    throw InputError(Diagnostic{name, t.header_line, 0, "header",
                                "no channels: expected H_<out>_<in>_re/_im and coh_<out> columns"});
  }
  // The header must be exactly f_hz, every pair's re/im, every coherence, in this order.
  std::vector<std::string> expected{"f_hz"};
  for (const auto& o : frf.outputs)
    for (const auto& i : frf.inputs) {
      expected.push_back(pair_column(o, i, "re"));
      expected.push_back(pair_column(o, i, "im"));
    }
  for (const auto& o : frf.outputs) expected.push_back("coh_" + o);
  for (std::size_t c = 0; c < expected.size(); ++c) {
    const std::string found = c < t.header.size() ? t.header[c] : "<missing>";
    if (found != expected[c]) {
      throw InputError(Diagnostic{name, t.header_line, 0, "header",
                                  "column " + std::to_string(c + 1) + " is '" + found +
                                      "', expected '" + expected[c] + "'"});
    }
  }
  if (t.header.size() != expected.size()) {
    throw InputError(Diagnostic{name, t.header_line, 0, "header",
                                "unexpected column '" + t.header[expected.size()] + "'"});
  }
  const auto m = static_cast<Eigen::Index>(frf.outputs.size());
  const auto n = static_cast<Eigen::Index>(frf.inputs.size());
  const Eigen::Index lines = t.values.rows();
  frf.f_hz = t.values.col(0);
  frf.h = LineMatrices(m, n, lines);
  frf.coherence.resize(m, lines);
  for (Eigen::Index k = 0; k < lines; ++k) {
    const int line = t.row_lines[static_cast<std::size_t>(k)];
    if (k > 0 && !(frf.f_hz[k] > frf.f_hz[k - 1])) {
      throw InputError(Diagnostic{name, line, 1, "f_hz", "frequencies must increase"});
    }
    if (frf.f_hz[k] < 0.0)
      throw InputError(Diagnostic{name, line, 1, "f_hz", "negative frequency"});
    for (Eigen::Index r = 0; r < m; ++r)
      for (Eigen::Index c = 0; c < n; ++c) {
        const Eigen::Index col = 1 + 2 * (r * n + c);
        frf.h[k](r, c) = cplx(t.values(k, col), t.values(k, col + 1));
      }
    for (Eigen::Index r = 0; r < m; ++r) {
      const double g2 = t.values(k, 1 + 2 * m * n + r);
      if (g2 < -1e-9 || g2 > 1.0 + 1e-9) {
        throw InputError(Diagnostic{name, line, 0,
                                    "coh_" + frf.outputs[static_cast<std::size_t>(r)],
                                    "coherence must be within [0, 1]"});
      }
      frf.coherence(r, k) = g2;
    }
  }
  if (const auto* meta = t.find_meta("rig")) frf.rig = meta->value;
  frf.fs_hz = 2.0 * frf.f_hz[lines - 1];
  if (const auto* meta = t.find_meta("fs_hz")) {
    frf.fs_hz = meta_number(t, *meta, kMinFrfRateHz, kMaxFrfRateHz);
  } else if (!(frf.fs_hz >= kMinFrfRateHz && frf.fs_hz <= kMaxFrfRateHz)) {
    throw InputError(Diagnostic{name, t.row_lines.back(), 1, "f_hz",
                                "the last line (taken as Nyquist, no '# fs_hz:') gives a "
                                "sampling rate outside [1, 100000] Hz"});
  }
  // Every line on or below Nyquist: a line above it is no line of this sampling rate.
  if (frf.f_hz[lines - 1] > 0.5 * frf.fs_hz * (1.0 + 1e-12)) {
    throw InputError(Diagnostic{
        name, t.row_lines.back(), 1, "f_hz",
        "frequency " + number_text(frf.f_hz[lines - 1]) +
            " Hz is above Nyquist (fs_hz / 2 = " + number_text(0.5 * frf.fs_hz) + " Hz)"});
  }
  frf.segment = static_cast<int>(std::min<Eigen::Index>(2 * (lines - 1), kMaxFrfSegment));
  if (lines < 2 && t.find_meta("segment") == nullptr) {
    // The segment is taken from the line spacing, which one line does not have.
    throw InputError(Diagnostic{name, t.row_lines.back(), 0, "segment",
                                "one frequency line gives no Welch segment length: add "
                                "'# segment: N' to the header"});
  }
  if (const auto* meta = t.find_meta("segment")) {
    long long segment = 0;
    if (!parse_integer(meta->value, segment, 2, kMaxFrfSegment)) {
      meta_error(t, *meta, "is not a Welch segment length (an integer in [2, 1048576])");
    }
    frf.segment = static_cast<int>(segment);
  }
  // Written by save_frf_csv: the number of frequency lines. Fewer is a file cut short (a copy
  // that stopped, a full disk), whose lines would pass for a narrower FRF.
  if (const auto* meta = t.find_meta("lines")) {
    long long declared = 0;
    if (!parse_integer(meta->value, declared, 1, kMaxFrfSegment / 2 + 1)) {
      meta_error(t, *meta, "is not a number of frequency lines");
    }
    if (declared != lines) {
      throw InputError(Diagnostic{name, t.row_lines.back(), 0, "lines",
                                  std::to_string(lines) +
                                      " frequency lines where '# lines: " + meta->value +
                                      "' (line " + std::to_string(meta->line) + ") says " +
                                      std::to_string(declared) + ": the file is cut short"});
    }
  }
  frf.band_hz = {frf.f_hz[0], frf.f_hz[lines - 1]};
  if (const auto* meta = t.find_meta("band_hz")) {
    const auto w = words(meta->value);
    double lo = 0.0, hi = 0.0;
    if (w.size() != 2 || !parse_double(w[0], lo) || !parse_double(w[1], hi) || !(lo >= 0.0) ||
        !(hi > lo) || hi > 0.5 * frf.fs_hz) {
      throw InputError(Diagnostic{name, meta->line, 0, "band_hz",
                                  "expected two increasing frequencies 'LO HI' in [0, fs_hz / 2]"});
    }
    frf.band_hz = {lo, hi};
  }
  return frf;
}

}  // namespace shake::control
