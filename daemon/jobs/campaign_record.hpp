// What a campaign folder records of itself and how --resume reads it back: campaign.json (the
// request that made the campaign) and the checks that summary.json fits the rig, the request
// and the folder's own files. A folder is input like a request: a tampered one is refused with
// config::InputError naming the file and the key, never carried into the resumed campaign.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "config/rig_config.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/campaign_summary.hpp"

namespace shake::daemon {

/// A JSON file of the campaign folder; a damaged one is an InputError naming the file.
nlohmann::json read_json_file(const std::string& path);

/// campaign.json: the request's settings (not the reference itself, which is reference.h5).
nlohmann::json spec_to_json(const CampaignSpec& s);

/// campaign.json read back as strictly as the request that made it (the command table's
/// ranges); `out_dir` is the folder, for the spec and the messages. The reference is not read.
CampaignSpec spec_from_json(const nlohmann::json& j, const std::string& out_dir);

/// What summary.json (at `path`) says must be what the rig, campaign.json and reference.h5
/// (`reference_samples`) are.
void require_summary_fits(const CampaignSummary& s, const config::RigConfig& rig,
                          const CampaignSpec& spec, std::int64_t reference_samples,
                          const std::string& path);

}  // namespace shake::daemon
