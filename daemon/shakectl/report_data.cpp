#include "daemon/shakectl/report_data.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <filesystem>

#include "config/diagnostic.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/identify/frf_interpolate.hpp"
#include "control/io/signal_file.hpp"
#include "control/io/text_file.hpp"
#include "control/metrics/response_spectrum.hpp"
#include "control/metrics/run_metrics.hpp"
#include "control/signal/band_pass.hpp"
#include "control/signal/fft.hpp"
#include "control/signal/welch.hpp"

namespace shake::daemon::shakectl {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

config::InputError bad(const std::string& file, const std::string& key, const std::string& why) {
  return config::InputError(config::Diagnostic{file, 0, 0, key, why});
}

json read_summary(const fs::path& dir) {
  const std::string path = (dir / "summary.json").string();
  if (!fs::exists(path)) throw bad(path, "", "missing: not a campaign folder");
  json s;
  try {
    s = json::parse(control::read_text_file(path));
  } catch (const json::parse_error& e) {
    throw bad(path, "", std::string("not valid JSON: ") + e.what());
  }
  if (!s.is_object() || s.value("schema", "") != "shaketable.campaign.v1") {
    throw bad(path, "schema", "not a shaketable.campaign.v1 summary");
  }
  for (const char* key : {"channels", "fs_hz", "iterations", "method", "frf"}) {
    if (!s.contains(key)) throw bad(path, key, "missing");
  }
  if (!s["iterations"].is_array() || s["iterations"].empty()) {
    throw bad(path, "iterations", "no control run recorded: nothing to report yet");
  }
  const std::size_t n = s["channels"].size();
  for (std::size_t i = 0; i < s["iterations"].size(); ++i) {
    const json& e = s["iterations"][i];
    const std::string where = "iterations[" + std::to_string(i) + "].";
    for (const char* key : {"k", "table_runs", "rmse_abs_g", "rmse_rel"}) {
      if (!e.contains(key)) throw bad(path, where + key, "missing");
    }
    for (const char* key : {"rmse_abs_g", "rmse_rel"}) {
      if (!e[key].is_array() || e[key].size() != n) {
        throw bad(path, where + key, "needs one number per channel (" + std::to_string(n) + ")");
      }
    }
  }
  return s;
}

/// Dataset `name` of a campaign run file, samples x channels in the summary's channel order.
Eigen::MatrixXd read_signals(const fs::path& file, const std::string& name,
                             const std::vector<std::string>& channels, double fs_hz) {
  const std::string path = file.string();
  if (!fs::exists(file)) throw bad(path, "", "missing from the campaign folder");
  const control::Signals s = control::read_signal_file(path, name);
  if (std::abs(s.fs_hz / fs_hz - 1.0) > 1e-3) {
    throw bad(path, name,
              "sampled at " + std::to_string(s.fs_hz) + " Hz, the campaign at " +
                  std::to_string(fs_hz) + " Hz");
  }
  Eigen::MatrixXd out(s.samples.rows(), static_cast<Eigen::Index>(channels.size()));
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const auto it = std::find(s.channels.begin(), s.channels.end(), channels[c]);
    if (it == s.channels.end()) throw bad(path, channels[c], "no column for this channel");
    out.col(static_cast<Eigen::Index>(c)) =
        s.samples.col(static_cast<Eigen::Index>(it - s.channels.begin()));
  }
  return out;
}

constexpr double kGravity = 9.80665;
constexpr Eigen::Index kBuckets = 1500;  ///< a trace's min/max pairs: about a plot's width

json to_list(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return json(std::vector<double>(v.data(), v.data() + v.size()));
}

/// Rounded to 5 significant digits: the plot's resolution, a third of the file.
json rounded(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::vector<double> out(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double x = v(i);
    if (x == 0 || !std::isfinite(x)) continue;  // 0 (a non-finite value is no plot's)
    const double scale = std::pow(10.0, 4 - std::floor(std::log10(std::abs(x))));
    out[static_cast<std::size_t>(i)] = std::round(x * scale) / scale;
  }
  return out;
}

/// Per bucket of `v` (samples first..last of it, `buckets` of them), the bucket's start time,
/// its least and its greatest sample: a screen-sized trace that keeps every peak (a 150 s
/// record at 1 kHz in 1500 buckets is 4500 numbers a signal, not 150 000).
json envelope(const Eigen::Ref<const Eigen::VectorXd>& v, double fs_hz, Eigen::Index first,
              Eigen::Index last, Eigen::Index buckets) {
  const Eigen::Index n = std::max<Eigen::Index>(last - first, 1);
  buckets = std::clamp<Eigen::Index>(buckets, 1, n);
  Eigen::VectorXd t(buckets), lo(buckets), hi(buckets);
  for (Eigen::Index b = 0; b < buckets; ++b) {
    const Eigen::Index a = first + b * n / buckets, e = first + (b + 1) * n / buckets;
    const auto part = v.segment(a, std::max<Eigen::Index>(e - a, 1));
    t(b) = static_cast<double>(a) / fs_hz;
    lo(b) = part.minCoeff();
    hi(b) = part.maxCoeff();
  }
  return {{"t_s", rounded(t)}, {"min", rounded(lo)}, {"max", rounded(hi)}};
}

/// The Arias intensity's 5 % and 95 % times of `a` (samples), as sample indices.
std::array<Eigen::Index, 2> arias_window(const Eigen::Ref<const Eigen::VectorXd>& a) {
  const double total = a.squaredNorm();
  if (!(total > 0.0)) return {0, a.size()};
  double sum = 0.0;
  std::array<Eigen::Index, 2> out{0, a.size()};
  bool started = false;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    sum += a(i) * a(i);
    if (!started && sum >= 0.05 * total) {
      out[0] = i;
      started = true;
    }
    if (sum >= 0.95 * total) {
      out[1] = std::max(i + 1, out[0] + 1);
      break;
    }
  }
  return out;
}

json frf_data(const fs::path& file, const std::vector<std::string>& channels) {
  const std::string path = file.string();
  if (!fs::exists(file)) throw bad(path, "", "missing from the campaign folder");
  const control::Frf frf = control::load_frf_csv(path);
  json out = {{"f_hz", to_list(frf.f_hz)}, {"band_hz", frf.band_hz}, {"diag", json::array()}};
  for (const auto& name : channels) {
    const auto o = std::find(frf.outputs.begin(), frf.outputs.end(), name);
    const auto i = std::find(frf.inputs.begin(), frf.inputs.end(), name);
    if (o == frf.outputs.end() || i == frf.inputs.end()) {
      throw bad(path, name, "the FRF has no " + name + " -> " + name + " entry");
    }
    const auto r = static_cast<Eigen::Index>(o - frf.outputs.begin());
    const auto c = static_cast<Eigen::Index>(i - frf.inputs.begin());
    // Acceleration per commanded acceleration: |H| (g per m of drive) over w^2 / g, which
    // takes the double integrator's w^2 rise off and leaves the servo's own dynamics (1 at
    // low frequency for a table that follows its command).
    Eigen::VectorXd mag(frf.f_hz.size()), phase(frf.f_hz.size());
    for (Eigen::Index l = 0; l < frf.f_hz.size(); ++l) {
      const double w = 2.0 * M_PI * frf.f_hz(l);
      mag(l) = w > 0.0 ? std::abs(frf.h[l](r, c)) * kGravity / (w * w) : 0.0;
      // H of displacement to acceleration carries -w^2 (180 degrees): the phase of the
      // acceleration ratio, 0 for a table that follows.
      phase(l) = std::arg(-frf.h[l](r, c)) * 180.0 / M_PI;
    }
    out["diag"].push_back({{"channel", name},
                           {"accel_ratio", rounded(mag)},
                           {"phase_deg", rounded(phase)},
                           {"coherence", rounded(frf.coherence.row(r).transpose())}});
  }
  return out;
}

/// The model error the last control run measures, per line of the control band: the scalar
/// g with y = g u in the least-squares sense over all channels, y the run's response and u what
/// the FRF used says its drive gives (H D); 1 where the FRF is right. Eq. 13's radius
/// |1 - alpha g| of the fixed real gain alpha: above 1 the traditional iteration with that gain
/// diverges at the line. Lines where the drive is 1000 times below its strongest line are left
/// out (g is the noise's there).
json model_error_data(const fs::path& dir, const json& summary,
                      const std::vector<std::string>& channels, double fs_hz,
                      const std::string& frf_path) {
  const int k = summary["iterations"].back()["k"].get<int>();
  const fs::path run = dir / ("iter_" + std::to_string(k) + ".h5");
  const Eigen::MatrixXd drive = read_signals(run, "drive", channels, fs_hz);
  const Eigen::MatrixXd response = read_signals(run, "response", channels, fs_hz);
  if (response.rows() != drive.rows()) {
    throw bad(run.string(), "", "its drive and response differ in length");
  }
  const control::Frf frf = control::load_frf_csv(frf_path);
  const Eigen::Index n = drive.rows();
  control::RealFft fft(n, drive.cols());
  control::Spectra d, c;
  fft.forward(drive, d);
  fft.forward(response, c);
  const control::LineMatrices h = control::interpolate_frf(frf, n, fs_hz);
  const auto band = summary.value("metrics_band_hz", std::array<double, 2>{0.1, 20.0});
  const double alpha = summary.value("gain", 0.5);
  std::vector<Eigen::Index> lines;
  std::vector<double> strength;
  for (Eigen::Index l = 0; l < d.cols(); ++l) {
    const double fl = control::line_frequency_hz(l, n, fs_hz);
    if (fl < band[0] || fl > band[1]) continue;
    lines.push_back(l);
    strength.push_back((h[l] * d.col(l)).squaredNorm());
  }
  const double strongest =
      strength.empty() ? 0.0 : *std::max_element(strength.begin(), strength.end());
  std::vector<double> f, g_abs, g_deg, radius;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (!(strength[i] > 1e-6 * strongest)) continue;  // |u| 1000 times below the strongest
    const Eigen::Index l = lines[i];
    const Eigen::VectorXcd u = h[l] * d.col(l);
    const std::complex<double> g = u.dot(c.col(l)) / strength[i];  // u^H y / u^H u
    f.push_back(control::line_frequency_hz(l, n, fs_hz));
    g_abs.push_back(std::abs(g));
    g_deg.push_back(std::arg(g) * 180.0 / M_PI);
    radius.push_back(std::abs(1.0 - alpha * g));
  }
  const auto list = [](const std::vector<double>& v) {
    return rounded(
        Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  return {{"run", k},
          {"alpha", alpha},
          {"f_hz", list(f)},
          {"gain", list(g_abs)},
          {"phase_deg", list(g_deg)},
          {"radius", list(radius)}};
}

}  // namespace

json campaign_report_data(const std::string& dir_name) {
  const fs::path dir(dir_name);
  json summary = read_summary(dir);
  const auto channels = summary["channels"].get<std::vector<std::string>>();
  // Each channel's unit (g, rad/s^2 for a rotation); a folder from before channel_units: g.
  auto units = summary.value("channel_units", std::vector<std::string>{});
  if (units.size() != channels.size()) units.assign(channels.size(), "g");
  const double fs_hz = summary["fs_hz"].get<double>();
  const int last_k = summary["iterations"].back()["k"].get<int>();
  const std::string last_run = "iter_" + std::to_string(last_k) + ".h5";

  const Eigen::MatrixXd reference =
      read_signals(dir / "reference.h5", "reference", channels, fs_hz);
  const Eigen::MatrixXd response = read_signals(dir / last_run, "response", channels, fs_hz);
  if (response.rows() != reference.rows()) {
    throw bad((dir / last_run).string(), "",
              std::to_string(response.rows()) + " samples, the reference " +
                  std::to_string(reference.rows()));
  }
  // The error as the table counts it: the response in the control band (metrics_band_pass).
  const auto band = summary.value("metrics_band_hz", std::array<double, 2>{0.1, 20.0});
  const Eigen::MatrixXd in_band =
      control::band_pass(response, fs_hz, control::metrics::metrics_band_pass(band));
  const Eigen::MatrixXd error = reference - in_band;
  const json frf = frf_data(dir / "frf.csv", channels);

  control::WelchOptions welch;
  welch.segment = std::min<Eigen::Index>(4096, std::max<Eigen::Index>(64, reference.rows() / 4));
  // Channels x lines, line l at l fs / segment.
  const Eigen::MatrixXd error_psd = control::welch_psd(error, fs_hz, welch);
  const Eigen::MatrixXd reference_psd = control::welch_psd(reference, fs_hz, welch);
  const Eigen::VectorXd periods = control::metrics::log_periods(0.05, 5.0, 100);

  json channels_out = json::array();
  for (Eigen::Index c = 0; c < reference.cols(); ++c) {
    const Eigen::VectorXd target =
        control::metrics::pseudo_acceleration_spectrum(reference.col(c), fs_hz, periods, 0.05);
    const Eigen::VectorXd achieved =
        control::metrics::pseudo_acceleration_spectrum(response.col(c), fs_hz, periods, 0.05);
    const Eigen::Index rows = reference.rows();
    const auto strong = arias_window(reference.col(c));
    json trace = {
        {"whole",
         {{"reference", envelope(reference.col(c), fs_hz, 0, rows, kBuckets)},
          {"achieved", envelope(response.col(c), fs_hz, 0, rows, kBuckets)},
          {"error", envelope(error.col(c), fs_hz, 0, rows, kBuckets)}}},
        {"strong",
         {{"reference", envelope(reference.col(c), fs_hz, strong[0], strong[1], kBuckets)},
          {"achieved", envelope(response.col(c), fs_hz, strong[0], strong[1], kBuckets)}}},
        {"arias_5_95_s",
         {static_cast<double>(strong[0]) / fs_hz, static_cast<double>(strong[1]) / fs_hz}}};
    channels_out.push_back(
        {{"name", channels[static_cast<std::size_t>(c)]},
         {"unit", units[static_cast<std::size_t>(c)]},
         {"reference_rms_g",
          std::sqrt(reference.col(c).squaredNorm() /
                    static_cast<double>(std::max<Eigen::Index>(1, reference.rows())))},
         {"trace", trace},
         {"error_psd_g2_per_hz", rounded(error_psd.row(c).transpose())},
         {"reference_psd_g2_per_hz", rounded(reference_psd.row(c).transpose())},
         {"psa_target_g", rounded(target)},
         {"psa_achieved_g", rounded(achieved)}});
  }
  return {
      {"folder", fs::absolute(dir).string()},
      {"summary", summary},
      {"last_k", last_k},
      {"fs_hz", fs_hz},
      {"psd_f_hz",
       to_list(Eigen::VectorXd::LinSpaced(error_psd.cols(), 0.0,
                                          static_cast<double>(error_psd.cols() - 1) * fs_hz /
                                              static_cast<double>(welch.segment)))},
      {"psd_segment", welch.segment},
      {"periods_s", to_list(periods)},
      {"damping", 0.05},
      {"frf", frf},
      {"model_error", model_error_data(dir, summary, channels, fs_hz, (dir / "frf.csv").string())},
      {"channels", channels_out}};
}

}  // namespace shake::daemon::shakectl
