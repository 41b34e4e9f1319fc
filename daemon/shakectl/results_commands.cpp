// `shakectl results show DIR`: a campaign folder's summary.json as a table (offline).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "control/io/text_file.hpp"
#include "daemon/shakectl/arguments.hpp"
#include "daemon/shakectl/command_group.hpp"

namespace shake::daemon::shakectl {
namespace {

using nlohmann::json;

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
        std::printf(" %7.4f g", abs);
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

int run(const std::vector<std::string>& args) {
  return dispatch_verbs("results", kUsage, {{"show", &show}}, args);
}

}  // namespace

const CommandGroup& results_group() {
  static const CommandGroup group{"results", "campaign folders: show (offline)", kUsage, &run};
  return group;
}

}  // namespace shake::daemon::shakectl
