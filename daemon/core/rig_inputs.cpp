#include "daemon/core/rig_inputs.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "config/diagnostic.hpp"
#include "control/identify/frf_check.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/reference/channel_map.hpp"
#include "control/reference/conditioning.hpp"
#include "control/reference/motion_check.hpp"
#include "control/reference/reference_csv.hpp"

namespace shake::daemon {
namespace fs = std::filesystem;

namespace {

void require_file(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw std::runtime_error(path + ": " +
                             (fs::exists(path, ec) ? "not a regular file" : "no such file"));
  }
}

/// A CSV with exactly the rig's channels, in order, at the rig's rate is a conditioned
/// reference already (what `shakectl reference build` and the campaign folder write): taken
/// as it is, so that the campaign tracks exactly the file the operator checked.
std::optional<control::Reference> as_conditioned(const control::RecordSet& records,
                                                 const std::vector<std::string>& names,
                                                 double fs_hz) {
  if (records.size() != names.size()) return std::nullopt;
  for (std::size_t c = 0; c < records.size(); ++c) {
    if (records[c].channel != names[c] || std::abs(records[c].dt_s * fs_hz - 1.0) > 1e-6) {
      return std::nullopt;
    }
  }
  control::Reference ref;
  ref.fs_hz = fs_hz;
  ref.channels = names;
  ref.g.resize(records[0].g.size(), static_cast<Eigen::Index>(records.size()));
  for (std::size_t c = 0; c < records.size(); ++c) {
    ref.g.col(static_cast<Eigen::Index>(c)) = records[c].g;
  }
  return ref;
}

/// The records of the rig's rotations hold rad/s^2 (control::take_as_rotation).
control::RecordSet with_rotations(control::RecordSet records, const config::RigConfig& rig) {
  for (auto& r : records) {
    const auto it =
        std::find_if(rig.channels.begin(), rig.channels.end(),
                     [&](const config::ChannelConfig& c) { return c.name == r.channel; });
    if (it != rig.channels.end() && config::is_rotation(it->dof)) control::take_as_rotation(r);
  }
  return records;
}

LoadedReference checked(LoadedReference out, const config::RigConfig& rig) {
  const auto check = control::check_motion(out.reference, rig);
  out.fits = check.fits();
  out.fit_report = check.report();
  return out;
}

/// What condition() did, for the record: the steps' settings and each channel's figures.
nlohmann::json conditioning_record(const control::Conditioned& c,
                                   const control::ConditioningSpec& spec) {
  nlohmann::json channels = nlohmann::json::array();
  for (const auto& s : c.channels) {
    channels.push_back({{"channel", s.channel},
                        {"source", s.source},
                        {"dt_s", s.dt_s},
                        {"raw_peak_g", s.raw_peak_g},
                        {"peak_g", s.peak_g},
                        {"energy_removed", s.energy_removed}});
  }
  return {{"applied", true},
          {"steps",
           "scale, mean and trend removed, similitude time scaling, resampling, "
           "cosine taper, lead-in/out, zero-phase band-pass, baseline correction, "
           "target peaks"},
          {"fs_hz", spec.fs_hz},
          {"band_hz", spec.band_hz},
          {"similitude_scale", spec.similitude_scale},
          {"taper_s", spec.taper_s},
          {"lead_s", spec.lead_s},
          {"channels", channels}};
}

}  // namespace

LoadedReference load_rig_reference(const config::RigConfig& rig, const std::string& path,
                                   const std::optional<std::string>& channel) {
  require_file(path);
  const auto names = config::channel_names(rig);
  const auto ext = fs::path(path).extension().string();
  const bool csv = ext == ".csv" || ext == ".CSV";
  control::RecordSet records;
  LoadedReference out;
  if (csv) {
    if (channel) throw std::runtime_error(path + ": 'channel' is for an AT2 file, not a CSV");
    if (auto ready = as_conditioned(with_rotations(control::load_reference_csv(path), rig), names,
                                    rig.fs_hz)) {
      out.reference = std::move(*ready);
      out.source = path;
      out.conditioned_here = false;
      out.conditioning = {{"applied", false},
                          {"why", "a conditioned reference: the rig's channels at its rate"}};
      return checked(std::move(out), rig);
    }
    records = with_rotations(control::records_from_csv(path, names), rig);
    out.source = path;
  } else {
    if (!channel) {
      throw std::runtime_error(
          path +
          ": an AT2 file needs 'channel' (one of the rig's channels; shakectl: --channel CH)");
    }
    const auto it = std::find(names.begin(), names.end(), *channel);
    if (it == names.end()) {
      throw std::runtime_error(path + ": channel '" + *channel + "' is not one of the rig's " +
                               config::name_list(names));
    }
    if (config::is_rotation(rig.channels[static_cast<std::size_t>(it - names.begin())].dof)) {
      throw std::runtime_error(path + ": channel '" + *channel +
                               "' is a rotation (rad/s^2), and an AT2 record is a translation's "
                               "acceleration; give a rotation's record as a CSV column");
    }
    std::vector<control::ChannelSource> sources;
    for (const auto& n : names) {
      control::ChannelSource s;
      s.channel = n;
      if (n == *channel) s.file = path;
      sources.push_back(s);
    }
    records = control::assemble_records(sources, names);
    out.source = path + " -> " + *channel;
  }
  control::ConditioningSpec spec;
  spec.fs_hz = rig.fs_hz;
  spec.band_hz = rig.iteration.band_hz;
  spec.lead_s = std::max(rig.iteration.lead_s, 1.0);
  control::Conditioned done = control::condition(records, spec);
  out.warnings = control::conditioning_warnings(done, spec);
  out.conditioning = conditioning_record(done, spec);
  out.reference = std::move(done.reference);
  return checked(std::move(out), rig);
}

control::Frf load_rig_frf(const config::RigConfig& rig, const std::string& path) {
  require_file(path);
  control::Frf frf = control::load_frf_csv(path);
  control::require_frf_fits_rig(frf, rig, path);
  return frf;
}

}  // namespace shake::daemon
