#include "control/reference/conditioning.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "control/reference/baseline.hpp"
#include "control/signal/band_pass.hpp"
#include "control/signal/integrate.hpp"
#include "control/signal/resample.hpp"
#include "control/signal/taper.hpp"

namespace shake::control {
namespace {

Eigen::Index samples(double seconds, double fs_hz) {
  return static_cast<Eigen::Index>(std::llround(seconds * fs_hz));
}

/// Steps 1-4 for records that share dt and length, as one multi-channel block (the resampling
/// kernel is then evaluated once for all of them).
TimeSignals prepare(const std::vector<const Record*>& group, const ConditioningSpec& spec) {
  const Record& first = *group.front();
  if (!(first.dt_s > 0.0) || first.g.size() < 2) {
    throw std::invalid_argument("condition: record " + first.source + " has no samples or no dt");
  }
  TimeSignals a(first.g.size(), static_cast<Eigen::Index>(group.size()));
  for (std::size_t c = 0; c < group.size(); ++c)
    a.col(static_cast<Eigen::Index>(c)) = group[c]->g * group[c]->scale;
  detrend(a);
  const double fs_in = std::sqrt(spec.similitude_scale) / first.dt_s;
  if (std::abs(fs_in - spec.fs_hz) > 1e-9 * spec.fs_hz) a = resample(a, fs_in, spec.fs_hz);
  cosine_taper(a, samples(spec.taper_s, spec.fs_hz));
  return a;
}

/// Motion of every record at fs, tapered, batching records of equal dt and length.
std::vector<Eigen::VectorXd> prepare_all(const RecordSet& records, const ConditioningSpec& spec) {
  std::vector<Eigen::VectorXd> motion(records.size());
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
    const TimeSignals a = prepare(group, spec);
    for (std::size_t k = 0; k < members.size(); ++k)
      motion[members[k]] = a.col(static_cast<Eigen::Index>(k));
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
  if (!(spec.similitude_scale > 0.0)) throw std::invalid_argument("condition: scale must be > 0");
  const auto m = static_cast<Eigen::Index>(records.size());
  const std::vector<Eigen::VectorXd> motion = prepare_all(records, spec);
  Conditioned out;
  Eigen::Index longest = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    longest = std::max(longest, samples(r.delay_s, spec.fs_hz) + motion[i].size());
    out.channels.push_back({r.channel, (r.g * r.scale).cwiseAbs().maxCoeff()});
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
