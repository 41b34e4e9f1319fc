// `shakectl reference ...`: offline loading, inspection and conditioning of references.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>

#include "config/diagnostic.hpp"
#include "config/load.hpp"
#include "control/io/signal_file.hpp"
#include "control/io/text_file.hpp"
#include "control/reference/channel_map.hpp"
#include "control/reference/conditioning.hpp"
#include "control/reference/fit_advice.hpp"
#include "control/reference/motion_check.hpp"
#include "control/reference/noise_check.hpp"
#include "control/reference/record_file.hpp"
#include "control/reference/record_window.hpp"
#include "control/reference/reference_csv.hpp"
#include "control/reference/rpc3_loader.hpp"
#include "control/reference/synthetic_earthquake.hpp"
#include "daemon/shakectl/arguments.hpp"
#include "daemon/shakectl/command_group.hpp"
#include "daemon/shakectl/number_format.hpp"

namespace shake::daemon::shakectl {
namespace reference_verbs {

constexpr const char* kUsage =
    "usage: shakectl reference <verb> ...\n"
    "  info FILE... [--json] [--band LO:HI]\n"
    "      npts, dt, duration, units and peak of each channel of each AT2, CSV or RPC III\n"
    "      (.rsp, .drv, .tim) file, and pgv / pgd after\n"
    "      conditioning (detrend, taper, band-pass, baseline) at the file's own rate; an RPC\n"
    "      III file's every channel whatever its unit (name, unit, scale, min, max), the\n"
    "      accelerations also in g\n"
    "  build --config RIG.yaml --out REF.csv SOURCE [options]\n"
    "      SOURCE: --map MAP.yaml | --channel CH=FILE[*SCALE][@DELAY] ... | --csv REF.csv\n"
    "              (FILE: an AT2, FILE.csv:COLUMN, FILE.rsp:N or FILE.rsp:DESC for a channel\n"
    "              of an RPC III file; FILE.rsp alone: the channel whose DESC is CH)\n"
    "              | --synthetic [--seed N] [--duration-s S]\n"
    "      options: --band LO:HI (default: the rig's iteration band)\n"
    "               --similitude-scale S (a 1:S model: time / sqrt(S); --scale is the same;\n"
    "               S < 1 stretches time and needs --force)  --peak-g P (every channel)\n"
    "               --peak CH=P (one)  --amplitude-scale F (every channel times F, after\n"
    "               the peaks: the ratios between channels kept)  --lead-s S  --taper-s S\n"
    "               --window arias:LO:HI (the records' Arias significant duration, e.g.\n"
    "               arias:5:95) | --window START:END (s): trim to it, keeping the taper\n"
    "               --force (write even if it does not fit; allow S < 1)\n"
    "               --noise NOISE.h5 (a campaign's noise run: each channel's reference\n"
    "               against the rig's noise floor, and fit advice that keeps every channel\n"
    "               above it)\n"
    "      each --channel names a channel once\n"
    "      writes the conditioned reference (t_s, one column per rig channel, g at fs) and\n"
    "      checks stroke, velocity and acceleration against the rig's limits; a reference\n"
    "      that does not fit gets the common --amplitude-scale (5 % margin) and the lowest\n"
    "      --band high-pass that fit when given as printed\n";

/// An acceleration channel's figures: peak, and pgv / pgd after conditioning in `band`.
nlohmann::json acceleration_info(const control::Record& r, const std::array<double, 2>& band) {
  control::ConditioningSpec spec;
  spec.fs_hz = 1.0 / r.dt_s;
  spec.band_hz = {band[0], std::min(band[1], 0.4 * spec.fs_hz)};
  const auto c = control::condition({r}, spec);
  const auto& s = c.channels[0];
  const auto n = r.g.size();
  return {{"channel", r.channel},
          {"npts", n},
          {"dt_s", r.dt_s},
          {"duration_s", static_cast<double>(n) * r.dt_s},
          {"units", r.units},
          {"peak_g", s.raw_peak_g},
          {"conditioned_band_hz", spec.band_hz},
          {"pgv_mps", s.pgv_mps},
          {"pgd_m", s.pgd_m}};
}

/// Every channel of an RPC III file, whatever its unit; the accelerations with their figures.
void rpc3_info(const std::string& file, const std::array<double, 2>& band, nlohmann::json& out) {
  const control::Rpc3File f = control::load_rpc3_file(file);
  for (std::size_t c = 0; c < f.channels.size(); ++c) {
    const auto& ch = f.channels[c];
    nlohmann::json e = {{"channel", ch.desc},
                        {"index", c + 1},
                        {"npts", ch.values.size()},
                        {"dt_s", f.dt_s},
                        {"rate_hz", 1.0 / f.dt_s},
                        {"duration_s", static_cast<double>(ch.values.size()) * f.dt_s},
                        {"units", ch.units},
                        {"scale", ch.scale},
                        {"min", ch.values.minCoeff()},
                        {"max", ch.values.maxCoeff()},
                        {"acceleration", ch.g_per_unit.has_value()}};
    if (ch.g_per_unit) {
      e.update(acceleration_info(control::rpc3_record(f, c, file), band));
      e["g_per_unit"] = *ch.g_per_unit;
    }
    e["file"] = file;
    out.push_back(std::move(e));
  }
}

int info(const std::vector<std::string>& args) {
  const Arguments a(args, {"band"}, {"json"});
  if (a.positionals().empty()) throw UsageError("reference info needs at least one FILE");
  const auto band = a.band("band").value_or(std::array<double, 2>{0.1, 20.0});
  nlohmann::json out = nlohmann::json::array();
  for (const auto& file : a.positionals()) {
    if (control::is_rpc3_file(file)) {
      rpc3_info(file, band, out);
      continue;
    }
    for (const auto& r : control::load_record_file(file)) {
      nlohmann::json e = acceleration_info(r, band);
      e["file"] = file;
      out.push_back(std::move(e));
    }
  }
  if (a.flag("json")) {
    std::printf("%s\n", out.dump(2).c_str());
    return kExitOk;
  }
  for (const auto& e : out) {
    if (e.contains("acceleration")) {  // an RPC III channel, whatever its unit
      const std::string units = e["units"].get<std::string>();
      std::printf(
          "%s:%d [%s]: npts %d, dt %g s (%g Hz), duration %.3f s, units %s, scale %s, "
          "min %s, max %s",
          e["file"].get<std::string>().c_str(), e["index"].get<int>(),
          e["channel"].get<std::string>().c_str(), e["npts"].get<int>(), e["dt_s"].get<double>(),
          e["rate_hz"].get<double>(), e["duration_s"].get<double>(),
          units.empty() ? "(none)" : units.c_str(), significant(e["scale"].get<double>()).c_str(),
          significant(e["min"].get<double>()).c_str(), significant(e["max"].get<double>()).c_str());
      if (!e["acceleration"].get<bool>()) {
        std::printf("; not an acceleration: not a reference\n");
        continue;
      }
      std::printf(", peak %s g; after conditioning (%g-%g Hz): pgv %s m/s, pgd %s m\n",
                  significant(e["peak_g"].get<double>()).c_str(),
                  e["conditioned_band_hz"][0].get<double>(),
                  e["conditioned_band_hz"][1].get<double>(),
                  significant(e["pgv_mps"].get<double>()).c_str(),
                  significant(e["pgd_m"].get<double>()).c_str());
      continue;
    }
    std::printf(
        "%s [%s]: npts %d, dt %g s, duration %.3f s, units %s, peak %s g; "
        "after conditioning (%g-%g Hz): pgv %s m/s, pgd %s m\n",
        e["file"].get<std::string>().c_str(), e["channel"].get<std::string>().c_str(),
        e["npts"].get<int>(), e["dt_s"].get<double>(), e["duration_s"].get<double>(),
        e["units"].get<std::string>().c_str(), significant(e["peak_g"].get<double>()).c_str(),
        e["conditioned_band_hz"][0].get<double>(), e["conditioned_band_hz"][1].get<double>(),
        significant(e["pgv_mps"].get<double>()).c_str(),
        significant(e["pgd_m"].get<double>()).c_str());
  }
  return kExitOk;
}

/// A numeric option within (lo, hi] (or [lo, hi] with `closed_lo`), or nothing when not given:
/// a value outside (a peak of -1 g, an amplitude scale of 1e308) is refused, not ignored.
std::optional<double> ranged(const Arguments& a, const char* name, double lo, double hi,
                             bool closed_lo = false) {
  const auto v = a.number(name);
  if (!v) return v;
  if (!((closed_lo ? *v >= lo : *v > lo) && *v <= hi)) {
    char why[160];
    std::snprintf(why, sizeof why, "--%s must be in %s%g, %g], got %g", name, closed_lo ? "[" : "(",
                  lo, hi, *v);
    throw UsageError(why);
  }
  return v;
}

constexpr double kMaxPeakG = 20.0;  ///< beyond any table's acceleration limit

/// Target peaks per rig channel from --peak-g and --peak CH=P (0: keep).
std::vector<double> target_peaks(const Arguments& a, const std::vector<std::string>& names) {
  std::vector<double> peaks(names.size(), ranged(a, "peak-g", 0.0, kMaxPeakG).value_or(0.0));
  for (const auto& p : a.values("peak")) {
    const auto eq = p.find('=');
    double v = 0.0;
    const std::string ch = p.substr(0, eq);
    const auto it = std::find(names.begin(), names.end(), ch);
    if (eq == std::string::npos || it == names.end() ||
        !control::parse_double(p.substr(eq + 1), v) || !(v > 0.0 && v <= kMaxPeakG)) {
      throw UsageError(
          "--peak '" + p +
          "': expected CHANNEL=PEAK_G with a channel of the rig and a peak in (0, 20] g");
    }
    peaks[static_cast<std::size_t>(it - names.begin())] = v;
  }
  return peaks;
}

/// --similitude-scale S (or its short name --scale): time / sqrt(S) for a 1:S model. Below 1
/// it stretches time (a 0.47 "scale" turned a record 1.46 times longer and its displacement
/// 2.1 times larger): that takes --force, and any S != 1 is said.
double similitude_scale(const Arguments& a) {
  if (a.has("scale") && a.has("similitude-scale")) {
    throw UsageError("give --similitude-scale or --scale (the same option), not both");
  }
  const double s = a.number(a.has("scale") ? "scale" : "similitude-scale").value_or(1.0);
  if (!(s > 0.0)) throw UsageError("--similitude-scale must be positive");
  if (s < 1.0 && !a.flag("force")) {
    char why[256];
    std::snprintf(why, sizeof why,
                  "--similitude-scale %g is a similitude (a 1:S model, time / sqrt(S)): below 1 "
                  "it stretches time %.2f times and displacement %.2f times; to scale the "
                  "amplitude use --peak-g, or --force to stretch anyway",
                  s, 1.0 / std::sqrt(s), 1.0 / s);
    throw UsageError(why);
  }
  if (s != 1.0) {
    std::printf("similitude 1:%g: time x %.3f (accelerations unchanged, displacement x %.3f)\n", s,
                1.0 / std::sqrt(s), 1.0 / s);
  }
  return s;
}

/// The reference's channels against the noise of the run file `file` (a campaign's noise.h5:
/// the rig's channels at its rate), printed per channel with a warning for each the noise
/// alone keeps above control::kNoiseWarnShare.
std::vector<control::ChannelNoise> noise_of(const std::string& file, const config::RigConfig& rig,
                                            const control::Reference& ref) {
  const control::Signals quiet = control::read_signal_file(file, "response");
  if (quiet.channels != ref.channels || std::abs(quiet.fs_hz - rig.fs_hz) > 1e-6 * rig.fs_hz) {
    char rates[80];
    std::snprintf(rates, sizeof rates, "%g Hz|%g Hz", quiet.fs_hz, rig.fs_hz);
    const std::string both = rates;
    throw config::InputError(config::Diagnostic{
        file, 0, 0, "response",
        "channels " + config::name_list(quiet.channels) + " at " + both.substr(0, both.find('|')) +
            ", the rig's " + config::name_list(ref.channels) + " at " +
            both.substr(both.find('|') + 1) + ": not a noise run of this rig"});
  }
  const auto channels = control::noise_against_reference(
      control::noise_floor_of(rig, quiet.samples), ref, rig.iteration.band_hz);
  std::printf("noise floor (%s, %g-%g Hz):", file.c_str(), rig.iteration.band_hz[0],
              rig.iteration.band_hz[1]);
  for (const auto& c : channels) {
    if (c.reference_rms_g > 0.0) {
      std::printf(" %s %s g (%.1f %%)", c.channel.c_str(), significant(c.noise_rms_g).c_str(),
                  100.0 * c.floor_rel());
    } else {
      std::printf(" %s %s g (quiet)", c.channel.c_str(), significant(c.noise_rms_g).c_str());
    }
  }
  std::printf("\n");
  for (const auto& w : control::noise_warnings(channels, control::kNoiseWarnShare)) {
    std::printf("warning: %s\n", w.c_str());
  }
  return channels;
}

int build(const std::vector<std::string>& args) {
  const Arguments a(
      args,
      {"config", "out", "map", "channel", "csv", "seed", "band", "scale", "similitude-scale",
       "peak-g", "peak", "amplitude-scale", "lead-s", "taper-s", "duration-s", "window", "noise"},
      {"synthetic", "force"});
  if (!a.value("config") || !a.value("out"))
    throw UsageError("reference build needs --config and --out");
  const int sources =
      int(a.has("map")) + int(a.has("channel")) + int(a.has("csv")) + int(a.flag("synthetic"));
  if (sources != 1) throw UsageError("give exactly one of --map, --channel, --csv, --synthetic");
  const auto rig = config::load_rig_config_or_throw(*a.value("config"));
  const auto names = config::channel_names(rig);
  control::ConditioningSpec spec;
  spec.fs_hz = rig.fs_hz;
  spec.band_hz = a.band("band").value_or(rig.iteration.band_hz);
  spec.similitude_scale = similitude_scale(a);
  spec.lead_s = ranged(a, "lead-s", 0.0, 60.0, true).value_or(std::max(rig.iteration.lead_s, 1.0));
  spec.taper_s = ranged(a, "taper-s", 0.0, 60.0, true).value_or(1.0);
  spec.target_peak_g = target_peaks(a, names);
  const double amplitude_scale = ranged(a, "amplitude-scale", 0.0, 100.0).value_or(1.0);
  control::RecordSet records;
  control::SyntheticSpec synthetic;
  std::uint64_t seed = 1;
  if (a.flag("synthetic")) {
    if (names != std::vector<std::string>{"X1", "Y1", "Z1", "X2", "Y2", "Z2"}) {
      throw UsageError("--synthetic needs the channels X1 Y1 Z1 X2 Y2 Z2");
    }
    synthetic.fs_hz = rig.fs_hz;
    synthetic.lead_s = spec.lead_s;
    if (a.has("peak-g")) synthetic.peak_g = *ranged(a, "peak-g", 0.0, kMaxPeakG);
    if (a.has("duration-s")) {
      // A short record keeps the shape of the default one: rise, strong motion, decay.
      const double d = *a.number("duration-s");
      if (!(d >= 2.0 && d <= 600.0)) throw UsageError("--duration-s must be in [2, 600]");
      const control::SyntheticSpec defaults;
      synthetic.rise_s = defaults.rise_s * d / defaults.duration_s;
      synthetic.strong_until_s = defaults.strong_until_s * d / defaults.duration_s;
      synthetic.duration_s = d;
    }
    const double seed_value = a.number("seed").value_or(1.0);
    if (!(seed_value >= 0.0 && seed_value <= 9007199254740992.0) ||
        seed_value != std::floor(seed_value)) {
      throw UsageError("--seed must be an integer in [0, 2^53]");  // the cast would be undefined
    }
    seed = static_cast<std::uint64_t>(seed_value);
  } else if (a.has("map")) {
    records = control::assemble_records(control::load_channel_map(*a.value("map")), names);
  } else if (a.has("csv")) {
    records = control::records_from_csv(*a.value("csv"), names);
  } else {
    std::vector<control::ChannelSource> list;
    for (const auto& c : a.values("channel")) {
      list.push_back(control::parse_channel_argument(c));
      for (std::size_t i = 0; i + 1 < list.size(); ++i) {
        if (list[i].channel == list.back().channel) {
          throw UsageError("--channel " + list.back().channel + " is given twice ('" +
                           a.values("channel")[i] + "' and '" + c + "'): give each channel once");
        }
      }
    }
    records = control::assemble_records(list, names);
  }
  if (a.has("window")) {
    if (a.flag("synthetic")) throw UsageError("--window trims records: not with --synthetic");
    control::WindowSpec w;
    try {
      w = control::parse_window(*a.value("window"));
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    const double before = control::records_end_s(records);
    const control::RecordWindow window = control::window_of(records, w);
    records = control::apply_window(records, window, spec.taper_s);
    const double kept = control::records_end_s(records);
    char what[64] = "given";
    if (w.arias) std::snprintf(what, sizeof what, "Arias %g-%g %%", w.first, w.second);
    std::printf(
        "window %s: %.2f-%.2f s (+%.2f s of taper each side) of %.2f s: keeps %.2f s, "
        "saves %.2f s (%.0f %%)\n",
        what, window.start_s, window.end_s, spec.taper_s, before, kept, before - kept,
        100.0 * (before - kept) / before);
  }
  // The reference at a band, as this command builds it: the fit advice builds it again so.
  std::vector<std::string> warnings;  // of the conditioning at the band asked for
  const control::ReferenceBuilder make = [&](std::array<double, 2> band) {
    control::Reference built;
    if (a.flag("synthetic")) {
      control::SyntheticSpec s = synthetic;
      s.band_hz = band;
      built = control::synthetic_earthquake(s, seed);
    } else {
      control::ConditioningSpec at = spec;
      at.band_hz = band;
      control::Conditioned done = control::condition(records, at);
      if (band == spec.band_hz) warnings = control::conditioning_warnings(done, at);
      built = std::move(done.reference);
    }
    built.g *= amplitude_scale;  // one factor for every channel: the ratios kept
    return built;
  };
  const control::Reference ref = make(spec.band_hz);
  for (const auto& w : warnings) std::printf("warning: %s\n", w.c_str());
  // The rig's noise floor, from a campaign's noise run (its noise.h5), against each channel.
  std::optional<std::vector<control::ChannelNoise>> noise;
  if (const auto file = a.value("noise")) noise = noise_of(*file, rig, ref);
  const auto check = control::check_motion(ref, rig);
  std::fputs(check.report().c_str(), stdout);
  if (!check.fits()) {
    std::fputs(control::advise_fit(check, rig, make, spec.band_hz, 0.05, noise ? &*noise : nullptr)
                   .report()
                   .c_str(),
               stdout);
  }
  if (!check.fits() && !a.flag("force")) {
    std::fprintf(stderr,
                 "shakectl: the reference does not fit the table; nothing written "
                 "(--force writes it anyway)\n");
    return kExitFailure;
  }
  control::write_reference_csv(*a.value("out"), ref);
  std::printf("wrote %s: %zu channels, %lld samples at %g Hz (%.3f s)\n", a.value("out")->c_str(),
              ref.channels.size(), static_cast<long long>(ref.g.rows()), ref.fs_hz,
              ref.duration_s());
  // --force asked for it written as it is: done is success (the report above says it does
  // not fit).
  return kExitOk;
}

int run(const std::vector<std::string>& args) {
  return dispatch_verbs("reference", kUsage, {{"info", &info}, {"build", &build}}, args);
}

}  // namespace reference_verbs

const CommandGroup& reference_group() {
  static const CommandGroup group{"reference", "reference motions: info, build (offline)",
                                  reference_verbs::kUsage, &reference_verbs::run};
  return group;
}

}  // namespace shake::daemon::shakectl
