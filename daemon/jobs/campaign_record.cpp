#include "daemon/jobs/campaign_record.hpp"

#include <filesystem>
#include <stdexcept>
#include <vector>

#include "config/diagnostic.hpp"
#include "control/io/text_file.hpp"

namespace shake::daemon {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

[[noreturn]] void bad(const std::string& path, const std::string& key, const std::string& why) {
  throw config::InputError(config::Diagnostic{path, 0, 0, key, why});
}

/// A number in (lo, hi] (the request's range for a gain).
double number_in(const json& v, const std::string& path, const char* key, double lo, double hi) {
  if (!v.is_number() || !(v.get<double>() > lo && v.get<double>() <= hi)) {
    bad(path, key,
        v.dump() + " is not a number in (" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v.get<double>();
}

}  // namespace

json read_json_file(const std::string& path) {
  try {
    return json::parse(control::read_text_file(path));
  } catch (const json::parse_error& e) {
    throw config::InputError(
        config::Diagnostic{path, 0, 0, "", std::string("not valid JSON: ") + e.what()});
  }
}

json spec_to_json(const CampaignSpec& s) {
  json j = {{"reference_source", s.reference_source},
            {"method", config::iteration_method_name(s.method)},
            {"iterations", s.iterations}};
  if (s.frf_path) j["frf_path"] = *s.frf_path;
  if (s.save_frf) j["save_frf"] = *s.save_frf;
  if (s.gain) j["gain"] = *s.gain;
  if (s.learning_gain) j["learning_gain"] = *s.learning_gain;
  if (!s.levels.empty()) j["levels"] = s.levels;
  return j;
}

// A tampered summary is refused, not carried into the resumed one.
void require_summary_fits(const CampaignSummary& s, const config::RigConfig& rig,
                          const CampaignSpec& spec, std::int64_t reference_samples,
                          const std::string& path) {
  if (s.channels != config::channel_names(rig)) {
    bad(path, "channels", "are not the rig's iterated channels");
  }
  if (s.fs_hz != rig.fs_hz) {
    bad(path, "fs_hz", std::to_string(s.fs_hz) + " is not the rig's " + std::to_string(rig.fs_hz));
  }
  if (s.method != spec.method) bad(path, "method", "is not campaign.json's");
  if (s.requested_iterations != spec.iterations) {
    bad(path, "requested_iterations", "is not campaign.json's iterations");
  }
  if (s.reference_samples != reference_samples) {
    bad(path, "reference.samples",
        std::to_string(s.reference_samples) + " is not reference.h5's " +
            std::to_string(reference_samples));
  }
  if (s.levels.size() != (spec.levels.empty() ? 0 : campaign_levels(spec.levels).size())) {
    bad(path, "levels", "are not campaign.json's");
  }
}

CampaignSpec spec_from_json(const json& j, const std::string& out_dir) {
  const std::string path = (fs::path(out_dir) / "campaign.json").string();
  CampaignSpec s;
  s.out_dir = out_dir;
  try {
    s.reference_source = j.at("reference_source").get<std::string>();
    const auto method = config::iteration_method_from_name(j.at("method").get<std::string>());
    if (!method) {
      throw config::InputError(config::Diagnostic{path, 0, 0, "method", "unknown method"});
    }
    s.method = *method;
    // As strictly as the request that made it (protocol/command_table.cpp's ranges): a
    // tampered folder must not make the daemon run a million iterations or a gain of 50.
    const json& n = j.at("iterations");
    if (!n.is_number_integer() || n.get<std::int64_t>() < 0 || n.get<std::int64_t>() > 1000) {
      bad(path, "iterations", n.dump() + " is not an integer in [0, 1000]");
    }
    s.iterations = static_cast<int>(n.get<std::int64_t>());
    if (j.contains("frf_path")) s.frf_path = j["frf_path"].get<std::string>();
    if (j.contains("gain")) {
      s.gain = number_in(j["gain"], path, "gain", 0.0, 2.0);
    }
    if (j.contains("learning_gain")) {
      s.learning_gain = number_in(j["learning_gain"], path, "learning_gain", 0.0, 1.0);
    }
    if (j.contains("levels")) s.levels = j["levels"].get<std::vector<double>>();
  } catch (const json::exception& e) {
    throw config::InputError(config::Diagnostic{path, 0, 0, "", e.what()});
  }
  try {
    campaign_levels(s.levels);
  } catch (const std::invalid_argument& e) {
    bad(path, "levels", e.what());
  }
  return s;
}

}  // namespace shake::daemon
