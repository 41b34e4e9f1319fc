#include "daemon/jobs/campaign_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <type_traits>

#include "config/diagnostic.hpp"

namespace shake::daemon {

using nlohmann::json;

namespace {

constexpr const char* kSchema = "shaketable.campaign.v1";

/// `v` (the value of `key`) as T, or throws naming the file and the key. An integer must be
/// one in T's range: nlohmann casts 1e300 to int, which is undefined behaviour.
template <class T>
T value_as(const json& v, const char* key, const std::string& path, const std::string& where) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    const bool fits =
        v.is_number_integer() &&
        (v.is_number_unsigned()
             ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
             : v.get<std::int64_t>() >= std::numeric_limits<T>::min() &&
                   v.get<std::int64_t>() <= std::numeric_limits<T>::max());
    if (!fits) {
      throw config::InputError(
          config::Diagnostic{path, 0, 0, where + key, v.dump() + " is not an integer in range"});
    }
    return static_cast<T>(v.is_number_unsigned() ? static_cast<std::int64_t>(v.get<std::uint64_t>())
                                                 : v.get<std::int64_t>());
  } else {
    try {
      return v.get<T>();
    } catch (const json::exception& e) {
      throw config::InputError(
          config::Diagnostic{path, 0, 0, where + key, std::string("wrong type: ") + e.what()});
    }
  }
}

/// Reads `key` of the object `j` as T, or throws naming the file and the key.
template <class T>
T field(const json& j, const char* key, const std::string& path, const std::string& where) {
  const auto it = j.is_object() ? j.find(key) : j.end();
  if (it == j.end()) {
    throw config::InputError(config::Diagnostic{path, 0, 0, where + key, "missing"});
  }
  return value_as<T>(*it, key, path, where);
}

/// `key` of `j` as T when present, else `fallback`; a present one of the wrong type throws.
template <class T>
T optional_field(const json& j, const char* key, T fallback, const std::string& path,
                 const std::string& where) {
  const auto it = j.is_object() ? j.find(key) : j.end();
  return it == j.end() ? fallback : value_as<T>(*it, key, path, where);
}

IterationEntry entry_from_json(const json& e, const std::string& path, const std::string& where) {
  IterationEntry out;
  out.k = field<int>(e, "k", path, where);
  out.table_runs = field<int>(e, "table_runs", path, where);
  out.rmse_abs_g = field<std::vector<double>>(e, "rmse_abs_g", path, where);
  out.rmse_rel = field<std::vector<double>>(e, "rmse_rel", path, where);
  out.rmse_abs_g_broadband = optional_field<std::vector<double>>(
      e, "rmse_abs_g_broadband", std::vector<double>{}, path, where);
  out.rmse_rel_broadband = optional_field<std::vector<double>>(e, "rmse_rel_broadband",
                                                               std::vector<double>{}, path, where);
  out.peak_err_rel =
      optional_field<std::vector<double>>(e, "peak_err_rel", std::vector<double>{}, path, where);
  out.psa_share_outside_10pct = optional_field<std::vector<double>>(
      e, "psa_share_outside_10pct", std::vector<double>{}, path, where);
  out.drive_scale = optional_field<double>(e, "drive_scale", 1.0, path, where);
  if (const auto p = e.find("probe"); p != e.end()) {
    const auto complex_of = [&](const json& v, const std::string& key) {
      if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
        throw config::InputError(
            config::Diagnostic{path, 0, 0, where + "probe." + key, "needs [re, im]"});
      }
      return std::complex<double>(v[0].get<double>(), v[1].get<double>());
    };
    ProbeLine probe;
    probe.alpha =
        complex_of(optional_field<json>(*p, "alpha", json(), path, where + "probe."), "alpha");
    for (const auto& v :
         optional_field<json>(*p, "impedance_diag", json::array(), path, where + "probe.")) {
      probe.impedance_diag.push_back(complex_of(v, "impedance_diag"));
    }
    out.probe = probe;
  }
  return out;
}

}  // namespace

const char* campaign_result_name(CampaignResult r) {
  switch (r) {
    case CampaignResult::Running:
      return "running";
    case CampaignResult::Completed:
      return "completed";
    case CampaignResult::Converged:
      return "converged";
    case CampaignResult::Diverged:
      return "diverged";
    case CampaignResult::Aborted:
      return "aborted";
    case CampaignResult::Fault:
      return "fault";
    case CampaignResult::Failed:
      return "failed";
  }
  return "?";
}

double IterationEntry::worst_rmse_rel() const {
  return rmse_rel.empty() ? 0.0 : *std::max_element(rmse_rel.begin(), rmse_rel.end());
}

double IterationEntry::mean_rmse_rel() const {
  return rmse_rel.empty() ? 0.0
                          : std::accumulate(rmse_rel.begin(), rmse_rel.end(), 0.0) /
                                static_cast<double>(rmse_rel.size());
}

std::optional<int> table_runs_to(const CampaignSummary& s, double rmse_rel) {
  for (const auto& e : s.iterations) {
    if (e.worst_rmse_rel() <= rmse_rel) return e.table_runs;
  }
  return std::nullopt;
}

json to_json(const IterationEntry& e) {
  json j = {{"k", e.k},
            {"table_runs", e.table_runs},
            {"rmse_abs_g", e.rmse_abs_g},
            {"rmse_rel", e.rmse_rel},
            {"rmse_abs_g_broadband", e.rmse_abs_g_broadband},
            {"rmse_rel_broadband", e.rmse_rel_broadband},
            {"peak_err_rel", e.peak_err_rel},
            {"psa_share_outside_10pct", e.psa_share_outside_10pct},
            {"drive_scale", e.drive_scale}};
  if (e.probe) {
    json diag = json::array();
    for (const auto& z : e.probe->impedance_diag) diag.push_back({z.real(), z.imag()});
    j["probe"] = {{"alpha", {e.probe->alpha.real(), e.probe->alpha.imag()}},
                  {"impedance_diag", diag}};
  }
  return j;
}

json to_json(const CampaignSummary& s) {
  json iterations = json::array();
  for (const auto& e : s.iterations) iterations.push_back(to_json(e));
  json j = {{"schema", kSchema},
            {"channels", s.channels},
            {"channel_units", s.channel_units},
            {"fs_hz", s.fs_hz},
            {"method", config::iteration_method_name(s.method)},
            {"frf", {{"source", s.frf_source}, {"path", s.frf_path}}},
            {"reference",
             {{"source", s.reference_source},
              {"samples", s.reference_samples},
              {"duration_s", s.reference_duration_s}}},
            {"requested_iterations", s.requested_iterations},
            // rmse_* compare the response band-passed to this band; *_broadband the raw one.
            {"metrics_band_hz", {s.metrics_band_hz[0], s.metrics_band_hz[1]}},
            {"probe_hz", s.probe_hz},
            {"iterations", iterations},
            {"result", campaign_result_name(s.result)}};
  // Only the gain the method uses (a secant campaign's unused `gain: 0.5` misled readers).
  switch (s.method) {
    case config::IterationMethod::Traditional:
      j["gain"] = s.gain;
      break;
    case config::IterationMethod::Adaptive:
      j["learning_gain"] = s.learning_gain;
      break;
    case config::IterationMethod::Secant:
      j["secant_first_gain"] = s.secant_first_gain;
      break;
  }
  // Derived (never read back): table runs to reach each worst-channel rmse_rel, null if not.
  json runs_to = json::object();
  for (double t : kTableRunThresholds) {
    const auto runs = table_runs_to(s, t);
    runs_to[std::to_string(static_cast<int>(std::lround(100 * t))) + "%"] =
        runs ? json(*runs) : json(nullptr);
  }
  j["table_runs_to"] = runs_to;
  if (!s.reason.empty()) j["reason"] = s.reason;
  if (!s.identification_warnings.empty()) j["identification_warnings"] = s.identification_warnings;
  if (!s.reference_warnings.empty()) j["reference_warnings"] = s.reference_warnings;
  if (!s.noise_floor.is_null()) j["noise_floor"] = s.noise_floor;
  if (!s.interrupted_runs.empty()) {
    json runs = json::array();
    for (const auto& r : s.interrupted_runs) {
      runs.push_back(
          {{"name", r.name}, {"outcome", r.outcome}, {"samples", r.samples}, {"file", r.file}});
    }
    j["interrupted_runs"] = runs;
  }
  if (s.resumed > 0) j["resumed"] = s.resumed;
  if (!s.provenance.is_null()) j["provenance"] = s.provenance;
  if (!s.levels.empty()) {
    json levels = json::array();
    for (const LevelSummary& l : s.levels) {
      json level = {
          {"level", l.level}, {"table_runs", l.table_runs}, {"worst_rmse_rel", l.worst_rmse_rel}};
      if (!l.iterations.empty()) {
        json entries = json::array();
        for (const auto& e : l.iterations) entries.push_back(to_json(e));
        level["iterations"] = entries;
      }
      levels.push_back(level);
    }
    j["levels"] = levels;
  }
  return j;
}

namespace {

CampaignSummary summary_of(const json& j, const std::string& path) {
  if (!j.is_object() ||
      optional_field<std::string>(j, "schema", std::string(""), path, "") != kSchema) {
    throw config::InputError(
        config::Diagnostic{path, 0, 0, "schema", std::string("not a ") + kSchema + " summary"});
  }
  CampaignSummary s;
  s.channels = field<std::vector<std::string>>(j, "channels", path, "");
  s.channel_units = optional_field<std::vector<std::string>>(j, "channel_units", {}, path, "");
  s.fs_hz = field<double>(j, "fs_hz", path, "");
  const auto method = field<std::string>(j, "method", path, "");
  const auto parsed = config::iteration_method_from_name(method);
  if (!parsed) {
    throw config::InputError(config::Diagnostic{path, 0, 0, "method", "unknown method " + method});
  }
  s.method = *parsed;
  s.gain = optional_field<double>(j, "gain", 0.0, path, "");
  s.learning_gain = optional_field<double>(j, "learning_gain", 0.0, path, "");
  s.secant_first_gain = optional_field<double>(j, "secant_first_gain", 0.0, path, "");
  const json frf = field<json>(j, "frf", path, "");
  s.frf_source = optional_field<std::string>(frf, "source", std::string("file"), path, "frf.");
  s.frf_path = optional_field<std::string>(frf, "path", std::string(""), path, "frf.");
  const json ref = field<json>(j, "reference", path, "");
  s.reference_source =
      optional_field<std::string>(ref, "source", std::string(""), path, "reference.");
  s.reference_samples =
      optional_field<std::int64_t>(ref, "samples", std::int64_t{0}, path, "reference.");
  s.reference_duration_s = optional_field<double>(ref, "duration_s", 0.0, path, "reference.");
  s.requested_iterations = field<int>(j, "requested_iterations", path, "");
  const auto band = field<std::vector<double>>(j, "metrics_band_hz", path, "");
  if (band.size() != 2) {
    throw config::InputError(config::Diagnostic{path, 0, 0, "metrics_band_hz", "needs [lo, hi]"});
  }
  s.metrics_band_hz = {band[0], band[1]};
  s.probe_hz = optional_field<double>(j, "probe_hz", 0.0, path, "");
  const json iterations = field<json>(j, "iterations", path, "");
  if (!iterations.is_array()) {
    throw config::InputError(config::Diagnostic{path, 0, 0, "iterations", "must be a list"});
  }
  for (std::size_t i = 0; i < iterations.size(); ++i) {
    s.iterations.push_back(
        entry_from_json(iterations[i], path, "iterations[" + std::to_string(i) + "]."));
  }
  s.identification_warnings = optional_field<std::vector<std::string>>(
      j, "identification_warnings", std::vector<std::string>{}, path, "");
  s.reference_warnings = optional_field<std::vector<std::string>>(
      j, "reference_warnings", std::vector<std::string>{}, path, "");
  s.noise_floor = optional_field<json>(j, "noise_floor", json(), path, "");
  if (!s.noise_floor.is_null() && !s.noise_floor.is_array()) {
    throw config::InputError(config::Diagnostic{path, 0, 0, "noise_floor", "must be a list"});
  }
  for (const auto& r : optional_field<json>(j, "interrupted_runs", json::array(), path, "")) {
    if (!r.is_object()) {
      throw config::InputError(
          config::Diagnostic{path, 0, 0, "interrupted_runs", "lists a run that is not an object"});
    }
    s.interrupted_runs.push_back(
        {optional_field<std::string>(r, "name", std::string(""), path, "interrupted_runs[]."),
         optional_field<std::string>(r, "outcome", std::string(""), path, "interrupted_runs[]."),
         optional_field<std::int64_t>(r, "samples", std::int64_t{0}, path, "interrupted_runs[]."),
         optional_field<std::string>(r, "file", std::string(""), path, "interrupted_runs[].")});
  }
  const std::string result =
      optional_field<std::string>(j, "result", std::string("running"), path, "");
  for (auto r : {CampaignResult::Running, CampaignResult::Completed, CampaignResult::Converged,
                 CampaignResult::Diverged, CampaignResult::Aborted, CampaignResult::Fault,
                 CampaignResult::Failed}) {
    if (result == campaign_result_name(r)) s.result = r;
  }
  s.reason = optional_field<std::string>(j, "reason", std::string(""), path, "");
  s.resumed = optional_field<int>(j, "resumed", 0, path, "");
  s.provenance = optional_field<json>(j, "provenance", json(), path, "");
  if (!s.provenance.is_null() && !s.provenance.is_object()) {
    throw config::InputError(config::Diagnostic{path, 0, 0, "provenance", "must be an object"});
  }
  const json levels = optional_field<json>(j, "levels", json::array(), path, "");
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const std::string where = "levels[" + std::to_string(i) + "].";
    LevelSummary l;
    l.level = field<double>(levels[i], "level", path, where);
    l.table_runs = field<int>(levels[i], "table_runs", path, where);
    l.worst_rmse_rel = optional_field<std::vector<double>>(levels[i], "worst_rmse_rel",
                                                           std::vector<double>{}, path, where);
    const json entries = optional_field<json>(levels[i], "iterations", json::array(), path, where);
    for (std::size_t e = 0; e < entries.size(); ++e) {
      l.iterations.push_back(
          entry_from_json(entries[e], path, where + "iterations[" + std::to_string(e) + "]."));
    }
    s.levels.push_back(l);
  }
  return s;
}

}  // namespace

CampaignSummary summary_from_json(const json& j, const std::string& path) {
  try {
    return summary_of(j, path);
  } catch (const json::exception& e) {
    // A value of the wrong kind where a list or an object was read: named by the file.
    throw config::InputError(config::Diagnostic{path, 0, 0, "", e.what()});
  }
}

}  // namespace shake::daemon
