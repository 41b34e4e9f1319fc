// `shakectl results show DIR`: a campaign folder's summary.json as a table (offline).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "control/io/atomic_write.hpp"
#include "control/io/signal_file.hpp"
#include "control/io/text_file.hpp"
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
    "      and the table runs the campaign took to reach 10, 5 and 3 %\n";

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

/// `t_s,<channels>` CSV of a dataset; 32-bit samples with the digits they hold, not more.
std::string signals_csv(const control::Signals& s) {
  std::string out = "t_s";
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

int export_csv(const std::vector<std::string>& args) {
  const Arguments a(args, {"out"}, {});
  if (a.positionals().size() != 1) throw UsageError("results export needs one campaign folder");
  const fs::path dir(a.positionals()[0]);
  const fs::path out = a.value("out") ? fs::path(*a.value("out")) : dir / "csv";
  std::vector<fs::path> files;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".h5") files.push_back(e.path());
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
