// `shakectl results show DIR`: a campaign folder's summary.json as a table; `results export`:
// its run files as CSV, or a drive as an RPC III file (offline).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "control/io/atomic_write.hpp"
#include "control/io/signal_file.hpp"
#include "control/io/text_file.hpp"
#include "control/reference/rpc3_writer.hpp"
#include "daemon/shakectl/arguments.hpp"
#include "daemon/shakectl/command_group.hpp"
#include "daemon/shakectl/number_format.hpp"

namespace shake::daemon::shakectl {
namespace results_verbs {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: shakectl results <verb> ...\n"
    "  show DIR [--json]\n"
    "      the campaign folder's summary: method, FRF source, result, and per iteration the\n"
    "      cumulative table runs and the relative RMSE per channel (% of the reference RMS),\n"
    "      and the table runs the campaign took to reach 10, 5 and 3 %\n"
    "  export DIR [--out OUT] [--format csv|rpc3] [--run RUN]\n"
    "      csv (default): every dataset of every run file as <run>[_<dataset>].csv in OUT\n"
    "      (default DIR/csv): a `# unit:` line (the channels' unit), then `t_s` and one\n"
    "      column per channel\n"
    "      rpc3: the drive of RUN (default: the campaign's last control run, iter_<k>) as an\n"
    "      MTS RPC III time history OUT/RUN_drive.drv (default OUT: DIR/rpc3), 32-bit floats,\n"
    "      the last frame of 1024 samples padded by holding the last value\n";

double worst(const json& values) {
  double w = 0;
  for (const auto& v : values) w = std::max(w, v.get<double>());
  return w;
}

int show(const std::vector<std::string>& args) {
  const Arguments a(args, {}, {"json"});
  if (a.positionals().size() != 1) throw UsageError("results show needs one campaign folder");
  const auto path = std::filesystem::path(a.positionals()[0]) / "summary.json";
  json s;
  try {
    s = json::parse(control::read_text_file(path.string()));
  } catch (const json::parse_error& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
  if (s.value("schema", "") != "shaketable.campaign.v1") {
    throw std::runtime_error(path.string() + ": not a shaketable.campaign.v1 summary");
  }
  if (a.flag("json")) {
    std::printf("%s\n", s.dump(2).c_str());
    return kExitOk;
  }
  std::printf("%s: %s, FRF %s, result %s%s\n", a.positionals()[0].c_str(),
              s["method"].get<std::string>().c_str(), s["frf"]["source"].get<std::string>().c_str(),
              s["result"].get<std::string>().c_str(),
              s.contains("reason") ? (" (" + s["reason"].get<std::string>() + ")").c_str() : "");
  for (const auto& w : s.value("identification_warnings", json::array())) {
    std::printf("coherence warning: %s\n", w.is_string() ? w.get<std::string>().c_str() : "?");
  }
  for (const auto& w : s.value("reference_warnings", json::array())) {
    std::printf("reference warning: %s\n", w.is_string() ? w.get<std::string>().c_str() : "?");
  }
  std::printf("%4s %10s", "k", "table runs");
  for (const auto& c : s["channels"]) std::printf(" %9s", c.get<std::string>().c_str());
  std::printf("   relative RMSE, %%; a quiet channel (zero reference): its absolute error, g\n");
  for (const auto& e : s["iterations"]) {
    std::printf("%4d %10d", e["k"].get<int>(), e["table_runs"].get<int>());
    for (std::size_t c = 0; c < e["rmse_rel"].size(); ++c) {
      const double rel = e["rmse_rel"][c].get<double>();
      const double abs = e["rmse_abs_g"].size() > c ? e["rmse_abs_g"][c].get<double>() : 0.0;
      // The metrics give 0 for a zero reference (nothing to be relative to): never show 0 %.
      if (rel == 0.0 && abs > 0.0) {
        std::printf(" %7s g", significant(abs).c_str());  // 3 digits: 0.00123, not 0.0012
      } else {
        std::printf(" %9.1f", 100 * rel);
      }
    }
    std::printf("   worst %.1f\n", 100 * worst(e["rmse_rel"]));
  }
  // Beyond the control band, for the last run (older folders have no such keys): what the
  // band-limited RMSE does not show, the record's own peak and its response spectrum.
  if (!s["iterations"].empty()) {
    const json& last = s["iterations"].back();
    const std::pair<const char*, const char*> rows[] = {
        {"rmse_rel_broadband", "broadband relative RMSE, %"},
        {"peak_err_rel", "peak against the reference's, %"},
        {"psa_share_outside_10pct", "PSA (5 %) periods outside +-10 %, %"}};
    bool header = false;
    // The floor the noise alone leaves (control/reference/noise_check.hpp): the RMSE a channel cannot go below.
    if (s.contains("noise_floor") && s["noise_floor"].is_array()) {
      std::printf("last run (k = %d), beyond the control band:\n", last["k"].get<int>());
      header = true;
      std::printf("  %-38s", "noise floor (noise / reference RMS), %");
      for (const auto& c : s["noise_floor"]) {
        const json f = c.is_object() ? c.value("floor_rel", json(nullptr)) : json(nullptr);
        if (f.is_number()) {
          std::printf(" %8.2f", 100 * f.get<double>());
        } else {
          std::printf(" %8s", "quiet");
        }
      }
      std::printf("\n");
    }
    for (const auto& [key, label] : rows) {
      if (!last.contains(key) || !last[key].is_array() || last[key].empty()) continue;
      if (!header) {
        std::printf("last run (k = %d), beyond the control band:\n", last["k"].get<int>());
        header = true;
      }
      std::printf("  %-38s", label);
      for (const auto& v : last[key]) {
        std::printf(" %+8.1f", 100 * v.get<double>());
      }
      std::printf("\n");
    }
  }
  // Written by campaigns since issue 15; older folders have no such key.
  if (s.contains("table_runs_to") && s["table_runs_to"].is_object()) {
    std::printf("table runs to reach (worst channel):");
    for (const char* threshold : {"10%", "5%", "3%"}) {
      const json runs = s["table_runs_to"].value(threshold, json(nullptr));
      std::printf(
          " %s: %s", threshold,
          runs.is_number_integer() ? std::to_string(runs.get<int>()).c_str() : "not reached");
    }
    std::printf("\n");
  }
  return kExitOk;
}

/// `# unit: <unit>`, then `t_s,<channels>` CSV of a dataset; 32-bit samples with the digits
/// they hold, not more.
std::string signals_csv(const control::Signals& s) {
  std::string out = "# unit: " + s.unit + "\nt_s";
  for (const auto& c : s.channels) out += "," + c;
  out += '\n';
  char buf[32];
  for (Eigen::Index t = 0; t < s.samples.rows(); ++t) {
    out.append(buf, std::to_chars(buf, buf + sizeof buf, static_cast<double>(t) / s.fs_hz).ptr);
    for (Eigen::Index c = 0; c < s.samples.cols(); ++c) {
      out += ',';
      const double v = s.samples(t, c);
      out.append(buf, s.format == control::SampleFormat::Float32
                          ? std::to_chars(buf, buf + sizeof buf, static_cast<float>(v)).ptr
                          : std::to_chars(buf, buf + sizeof buf, v).ptr);
    }
    out += '\n';
  }
  return out;
}

/// The campaign's last control run at full level: the largest k of iter_<k>.h5.
std::string last_control_run(const fs::path& dir) {
  int best = -1;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      int k = -1;
      const char* first = name.c_str() + 5;
      if (name.rfind("iter_", 0) == 0 && e.path().extension() == ".h5" &&
          std::from_chars(first, name.c_str() + name.size() - 3, k).ptr ==
              name.c_str() + name.size() - 3) {
        best = std::max(best, k);
      }
    }
  }
  if (best < 0) throw std::runtime_error(dir.string() + ": no control run (iter_<k>.h5)");
  return "iter_" + std::to_string(best);
}

int export_rpc3(const Arguments& a, const fs::path& dir) {
  const std::string run = a.value("run").value_or(last_control_run(dir));
  const fs::path file = dir / (run + ".h5");
  const control::Signals drive = control::read_signal_file(file.string(), "drive");
  control::Rpc3Channels c;
  c.names = drive.channels;
  c.units.assign(drive.channels.size(), drive.unit);
  c.dt_s = 1.0 / drive.fs_hz;
  c.values = drive.samples;
  c.extra = {{"TIME_TYPE", "DRIVE"}, {"OPERATION", "shaketable " + run + " drive"}};
  const fs::path out = a.value("out") ? fs::path(*a.value("out")) : dir / "rpc3";
  fs::create_directories(out);
  const fs::path target = out / (run + "_drive.drv");
  control::write_file_atomically(target.string(), control::rpc3_bytes(c));
  const auto n = static_cast<std::size_t>(drive.samples.rows());
  std::printf(
      "%s: %zu channels x %zu samples at %g Hz in %s (%zu held samples pad the last frame)\n",
      target.string().c_str(), c.names.size(), n, drive.fs_hz, drive.unit.c_str(),
      control::rpc3_padded_samples(n) - n);
  return kExitOk;
}

int export_csv(const std::vector<std::string>& args) {
  const Arguments a(args, {"out", "format", "run"}, {});
  if (a.positionals().size() != 1) throw UsageError("results export needs one campaign folder");
  const fs::path dir(a.positionals()[0]);
  const std::string format = a.value("format").value_or("csv");
  if (format == "rpc3") return export_rpc3(a, dir);
  if (format != "csv") throw UsageError("--format '" + format + "': csv or rpc3");
  if (a.has("run")) throw UsageError("--run is for --format rpc3");
  const fs::path out = a.value("out") ? fs::path(*a.value("out")) : dir / "csv";
  std::vector<fs::path> files;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      // Run files only: the iteration state (state.h5, level<i>_state.h5) is no signal.
      const std::string stem = e.path().stem().string();
      const bool state = stem == "state" || (stem.size() > 6 && stem.ends_with("_state"));
      if (e.path().extension() == ".h5" && !state) files.push_back(e.path());
    }
  }
  if (files.empty()) throw std::runtime_error(dir.string() + ": no run files (*.h5)");
  std::sort(files.begin(), files.end());
  // Every file is read before anything is written: a damaged one is named, nothing written.
  std::vector<std::pair<std::string, control::Signals>> tables;
  for (const auto& f : files) {
    const std::string stem = f.stem().string();
    for (const auto& name : control::signal_file_datasets(f.string())) {
      tables.emplace_back(stem == name ? stem + ".csv" : stem + "_" + name + ".csv",
                          control::read_signal_file(f.string(), name));
    }
  }
  fs::create_directories(out);
  for (const auto& [name, signals] : tables) {
    control::write_file_atomically((out / name).string(), signals_csv(signals));
  }
  std::printf("%zu CSV files from %zu run files in %s\n", tables.size(), files.size(),
              out.string().c_str());
  return kExitOk;
}

int run(const std::vector<std::string>& args) {
  return dispatch_verbs("results", kUsage, {{"show", &show}, {"export", &export_csv}}, args);
}

}  // namespace results_verbs

const CommandGroup& results_group() {
  static const CommandGroup group{"results", "campaign folders: show, export (offline)",
                                  results_verbs::kUsage, &results_verbs::run};
  return group;
}

}  // namespace shake::daemon::shakectl
