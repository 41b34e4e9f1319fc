#include "control/reference/conditioning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "config/diagnostic.hpp"
#include "control/reference/baseline.hpp"
#include "control/reference/record_bounds.hpp"
#include "control/signal/band_pass.hpp"
#include "control/signal/integrate.hpp"
#include "control/signal/resample.hpp"
#include "control/signal/taper.hpp"

namespace shake::control {
namespace {

Eigen::Index samples(double seconds, double fs_hz) {
  return static_cast<Eigen::Index>(std::llround(seconds * fs_hz));
}

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

[[noreturn]] void spec_error(const char* pattern, double a, double b = 0.0) {
  char text[240];
  std::snprintf(text, sizeof text, pattern, a, b);
  throw std::invalid_argument(std::string("conditioning: ") + text);
}

void check_spec(const ConditioningSpec& spec) {
  if (!(spec.fs_hz >= kMinRecordRateHz && spec.fs_hz <= kMaxRecordRateHz)) {
    spec_error("output rate %g Hz is outside [10, 20000] Hz", spec.fs_hz);
  }
  const auto [lo, hi] = spec.band_hz;
  if (!(lo >= 0.0 && hi > lo && hi <= 0.5 * spec.fs_hz)) {
    spec_error("band %g-%g Hz must satisfy 0 <= lo < hi <= fs / 2", lo, hi);
  }
  if (const BandPassSpec b = inside_band(spec.band_hz); !(b.hi_hz > b.lo_hz)) {
    spec_error("band %g-%g Hz is too narrow for its edges (lo / 2 above lo, hi / 10 below hi)", lo,
               hi);
  }
  if (!(spec.similitude_scale >= 0.01 && spec.similitude_scale <= 1e4)) {
    spec_error("similitude scale %g is outside [0.01, 10000]", spec.similitude_scale);
  }
  if (!(spec.taper_s >= 0.0 && spec.taper_s <= 60.0)) {
    spec_error("taper %g s is outside [0, 60] s", spec.taper_s);
  }
  if (!(spec.lead_s >= 0.0 && spec.lead_s <= 60.0)) {
    spec_error("lead %g s is outside [0, 60] s", spec.lead_s);
  }
  for (const double p : spec.target_peak_g) {
    if (!(p <= kMaxRecordAbsG)) spec_error("target peak %g g is beyond 100 g", p);
  }
}

/// Every record within record_bounds.hpp, and the conditioned length within
/// kMaxRecordSamples, checked before anything is allocated (in doubles: no overflow).
void check_records(const RecordSet& records, const ConditioningSpec& spec) {
  double longest = 0.0;
  for (const Record& r : records) {
    const auto fail = [&](const char* key, const std::string& message) {
      throw config::InputError(config::Diagnostic{r.source, 0, 0, key, r.channel + ": " + message});
    };
    if (const auto why = sample_interval_problem(r.dt_s)) fail("dt_s", *why);
    if (const auto why = record_length_problem(static_cast<double>(r.g.size()), r.dt_s)) {
      fail("samples", *why);
    }
    if (!(r.delay_s >= 0.0 && r.delay_s <= kMaxRecordDelayS)) {
      fail("delay_s", "delay " + number_text(r.delay_s) + " s is outside [0, 60] s");
    }
    if (!(std::abs(r.scale) <= kMaxRecordScale)) {
      fail("scale", "scale " + number_text(r.scale) + " is beyond +-100");
    }
    if (!r.g.allFinite()) fail("", "a sample is not finite");
    const double fs_in = std::sqrt(spec.similitude_scale) / r.dt_s;
    const double out = std::floor(static_cast<double>(r.g.size() - 1) * spec.fs_hz / fs_in) + 1.0;
    longest = std::max(longest, out + std::round(r.delay_s * spec.fs_hz));
  }
  const double total = longest + 2.0 * std::round(spec.lead_s * spec.fs_hz);
  if (total > static_cast<double>(kMaxRecordSamples)) {
    spec_error("the reference would have %.0f samples at the output rate, more than %.0f", total,
               static_cast<double>(kMaxRecordSamples));
  }
}

/// Steps 1-4 for records that share dt and length, as one multi-channel block (the resampling
/// kernel is then evaluated once for all of them); `energy` gets each record's energy after
/// its baseline, on the similitude's time.
TimeSignals prepare(const std::vector<const Record*>& group, const ConditioningSpec& spec,
                    Eigen::VectorXd& energy) {
  const Record& first = *group.front();
  if (!(first.dt_s > 0.0) || first.g.size() < 2) {
    throw std::invalid_argument("condition: record " + first.source + " has no samples or no dt");
  }
  TimeSignals a(first.g.size(), static_cast<Eigen::Index>(group.size()));
  // Froude similitude keeps accelerations and angles: an angular acceleration scales by S.
  for (std::size_t c = 0; c < group.size(); ++c)
    a.col(static_cast<Eigen::Index>(c)) =
        group[c]->g * group[c]->scale * (group[c]->angular ? spec.similitude_scale : 1.0);
  detrend(a);
  const double fs_in = std::sqrt(spec.similitude_scale) / first.dt_s;
  energy = a.colwise().squaredNorm().transpose() / fs_in;
  if (std::abs(fs_in - spec.fs_hz) > 1e-9 * spec.fs_hz) a = resample(a, fs_in, spec.fs_hz);
  cosine_taper(a, samples(spec.taper_s, spec.fs_hz));
  return a;
}

/// Motion of every record at fs, tapered, batching records of equal dt and length; `energy`
/// as prepare() gives it, per record.
std::vector<Eigen::VectorXd> prepare_all(const RecordSet& records, const ConditioningSpec& spec,
                                         std::vector<double>& energy) {
  std::vector<Eigen::VectorXd> motion(records.size());
  energy.assign(records.size(), 0.0);
  std::vector<bool> done(records.size(), false);
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (done[i]) continue;
    std::vector<const Record*> group;  // records are large: point, don't copy
    std::vector<std::size_t> members;
    for (std::size_t j = i; j < records.size(); ++j) {
      if (!done[j] && records[j].dt_s == records[i].dt_s &&
          records[j].g.size() == records[i].g.size()) {
        group.push_back(&records[j]);
        members.push_back(j);
        done[j] = true;
      }
    }
    Eigen::VectorXd group_energy;
    const TimeSignals a = prepare(group, spec, group_energy);
    for (std::size_t k = 0; k < members.size(); ++k) {
      motion[members[k]] = a.col(static_cast<Eigen::Index>(k));
      energy[members[k]] = group_energy(static_cast<Eigen::Index>(k));
    }
  }
  return motion;
}

}  // namespace

BandPassSpec inside_band(const std::array<double, 2>& band_hz) {
  // Edges: lo / 2 wide above lo (as band_pass's default), 10 % of hi below hi.
  const double lo_w = 0.5 * band_hz[0], hi_w = 0.1 * band_hz[1];
  return {band_hz[0] + lo_w, band_hz[1] - hi_w, lo_w, hi_w};
}

Conditioned condition(const RecordSet& records, const ConditioningSpec& spec) {
  if (records.empty()) throw std::invalid_argument("condition: no records");
  check_spec(spec);
  check_records(records, spec);
  const auto m = static_cast<Eigen::Index>(records.size());
  std::vector<double> energy_in;
  const std::vector<Eigen::VectorXd> motion = prepare_all(records, spec, energy_in);
  Conditioned out;
  Eigen::Index longest = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    longest = std::max(longest, samples(r.delay_s, spec.fs_hz) + motion[i].size());
    ChannelSummary summary;
    summary.channel = r.channel;
    summary.source = r.source;
    summary.dt_s = r.dt_s;
    summary.raw_peak_g = (r.g * r.scale).cwiseAbs().maxCoeff();
    out.channels.push_back(summary);
  }
  const Eigen::Index lead = samples(spec.lead_s, spec.fs_hz);
  TimeSignals a = TimeSignals::Zero(lead + longest + lead, m);
  for (Eigen::Index c = 0; c < m; ++c) {
    const Eigen::Index delay = samples(records[static_cast<std::size_t>(c)].delay_s, spec.fs_hz);
    a.col(c).segment(lead + delay, motion[static_cast<std::size_t>(c)].size()) =
        motion[static_cast<std::size_t>(c)];
  }
  a = band_pass(a, spec.fs_hz, inside_band(spec.band_hz));
  // The high-pass edge rings into the quiet lead regions; ramp them to exactly 0 at the ends.
  cosine_taper(a, lead);
  baseline_correct(a, 1.0 / spec.fs_hz);
  for (Eigen::Index c = 0; c < m; ++c) {
    auto& summary = out.channels[static_cast<std::size_t>(c)];
    const double peak = a.col(c).cwiseAbs().maxCoeff();
    const auto i = static_cast<std::size_t>(c);
    const double kept = a.col(c).squaredNorm() / spec.fs_hz;  // before step 8's scaling
    summary.energy_removed =
        energy_in[i] > 0.0 ? std::clamp(1.0 - kept / energy_in[i], 0.0, 1.0) : 0.0;
    if (i < spec.target_peak_g.size() && spec.target_peak_g[i] > 0.0 && peak > 0.0) {
      summary.scale = spec.target_peak_g[i] / peak;
      a.col(c) *= summary.scale;
    }
    summary.peak_g = a.col(c).cwiseAbs().maxCoeff();
  }
  out.reference.fs_hz = spec.fs_hz;
  for (const auto& r : records) out.reference.channels.push_back(r.channel);
  out.reference.g = std::move(a);
  const auto vd = peak_velocity_displacement(out.reference);
  for (std::size_t c = 0; c < vd.size(); ++c) {
    out.channels[c].pgv_mps = vd[c][0];
    out.channels[c].pgd_m = vd[c][1];
  }
  return out;
}

std::vector<std::string> conditioning_warnings(const Conditioned& c, const ConditioningSpec& spec) {
  std::vector<std::string> out;
  for (const ChannelSummary& s : c.channels) {
    if (!(s.energy_removed > kEnergyRemovedWarnShare)) continue;
    char text[400];
    std::snprintf(text, sizeof text,
                  "%s (%s): the conditioning removed %.0f %% of the record's energy (more than "
                  "%.0f %%): the band %g-%g Hz leaves much of its motion out. Check the "
                  "record's DT (%g s, %g Hz: a DT 10 times too small puts the motion 10 times "
                  "higher in frequency) and the band",
                  s.channel.c_str(), s.source.c_str(), 100.0 * s.energy_removed,
                  100.0 * kEnergyRemovedWarnShare, spec.band_hz[0], spec.band_hz[1], s.dt_s,
                  s.dt_s > 0.0 ? 1.0 / s.dt_s : 0.0);
    out.emplace_back(text);
  }
  return out;
}

std::vector<std::array<double, 2>> peak_velocity_displacement(const Reference& reference,
                                                              double gravity_mps2) {
  const Eigen::Index m = reference.g.cols();
  Eigen::RowVectorXd v_peak = Eigen::RowVectorXd::Zero(m), d_peak = v_peak;
  for_each_integral(reference.g, 1.0 / reference.fs_hz,
                    [&](Eigen::Index, const auto& v, const auto& d) {
                      v_peak = v_peak.cwiseMax(v.cwiseAbs());
                      d_peak = d_peak.cwiseMax(d.cwiseAbs());
                    });
  std::vector<std::array<double, 2>> out;
  for (Eigen::Index c = 0; c < m; ++c)
    out.push_back({gravity_mps2 * v_peak[c], gravity_mps2 * d_peak[c]});
  return out;
}

}  // namespace shake::control
