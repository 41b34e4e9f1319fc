#include "daemon/jobs/friction_job.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "control/iterate/drive_limits.hpp"

namespace shake::daemon {
namespace {

/// The rig's translations that some channel iterates, in x y z order.
std::vector<config::Dof> translations_of(const config::RigConfig& rig) {
  std::vector<config::Dof> out;
  for (const config::Dof d : {config::Dof::X, config::Dof::Y, config::Dof::Z}) {
    if (std::any_of(rig.channels.begin(), rig.channels.end(),
                    [d](const config::ChannelConfig& c) { return c.dof == d; })) {
      out.push_back(d);
    }
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::string friction_set_line(double coulomb_n) {
  return "set servo.friction_compensation.coulomb_n " +
         std::to_string(std::llround(std::max(coulomb_n, 0.0)));
}

FrictionDrive friction_drive(const config::RigConfig& rig, config::Dof dof,
                             const FrictionSpec& spec) {
  const double dt = 1.0 / rig.fs_hz;
  const double amplitude =
      std::min(spec.amplitude_m, 0.25 * rig.limits.displacement_m[static_cast<std::size_t>(dof)]);
  // The nominal velocity, sample by sample: still, then per speed out to +amplitude, 2 x
  // `cycles` full strokes between the two ends (the long steady parts), and back to the hold;
  // still.
  std::vector<double> v;
  const auto hold = static_cast<std::size_t>(std::llround(spec.hold_s * rig.fs_hz));
  v.insert(v.end(), hold, 0.0);
  for (const double speed : {spec.slow_mps, spec.fast_mps}) {
    // Whole samples, the way back exactly twice the way out: the triangle ends at the hold.
    const auto quarter = static_cast<std::size_t>(
        std::max<long long>(1, std::llround(amplitude / speed * rig.fs_hz)));
    v.insert(v.end(), quarter, speed);
    for (int c = 0; c < spec.cycles; ++c) {
      v.insert(v.end(), 2 * quarter, -speed);
      v.insert(v.end(), 2 * quarter, speed);
    }
    v.insert(v.end(), quarter, -speed);
  }
  v.insert(v.end(), hold, 0.0);
  const auto n = static_cast<Eigen::Index>(v.size());

  // Corners rounded: the velocity through a Hann window of corner_s (unit sum, centred), so the
  // acceleration stays finite; the position, its running sum, ends where it started.
  const auto half = static_cast<Eigen::Index>(std::llround(0.5 * spec.corner_s * rig.fs_hz));
  std::vector<double> window(static_cast<std::size_t>(2 * half + 1));
  double sum = 0;
  for (Eigen::Index k = -half; k <= half; ++k) {
    const double w =
        0.5 *
        (1 + std::cos(std::numbers::pi * static_cast<double>(k) / static_cast<double>(half + 1)));
    window[static_cast<std::size_t>(k + half)] = w;
    sum += w;
  }
  for (double& w : window) w /= sum;
  Eigen::VectorXd position(n);
  double x = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    double vs = 0;
    for (Eigen::Index j = -half; j <= half; ++j) {
      const Eigen::Index i = k + j;
      if (i >= 0 && i < n)
        vs += window[static_cast<std::size_t>(j + half)] * v[static_cast<std::size_t>(i)];
    }
    x += vs * dt;
    position(k) = x;
  }

  // Steady: the nominal velocity has not changed within the window, nor for settle_s before it.
  FrictionDrive out;
  out.dof = dof;
  out.steady.assign(static_cast<std::size_t>(n), false);
  const auto settle = static_cast<Eigen::Index>(std::llround(spec.settle_s * rig.fs_hz));
  std::vector<Eigen::Index> last_change(static_cast<std::size_t>(n), 0);
  std::vector<Eigen::Index> next_change(static_cast<std::size_t>(n), n);
  for (Eigen::Index k = 1; k < n; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    last_change[ku] = v[ku] != v[ku - 1] ? k : last_change[ku - 1];
  }
  for (Eigen::Index k = n - 2; k >= 0; --k) {
    const auto ku = static_cast<std::size_t>(k);
    next_change[ku] = v[ku + 1] != v[ku] ? k + 1 : next_change[ku + 1];
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    out.steady[ku] =
        v[ku] != 0 && k - last_change[ku] >= half + settle && next_change[ku] - k > half;
  }

  out.drive_m = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(rig.channels.size()));
  for (std::size_t c = 0; c < rig.channels.size(); ++c) {
    if (rig.channels[c].dof == dof) out.drive_m.col(static_cast<Eigen::Index>(c)) = position;
  }
  return out;
}

FrictionResult measure_friction(const config::RigConfig& rig, TablePlayer& player,
                                const std::function<void(const std::string&, double)>& progress,
                                const FrictionSpec& spec) {
  FrictionResult result;
  if (!rig.recording.actuator_signals) {
    result.failure = FrictionResult::Failure::NotRecorded;
    result.message =
        "friction needs the actuators' load pressures: set recording.actuator_signals: true";
    return result;
  }
  const std::vector<config::Dof> dofs = translations_of(rig);
  if (dofs.empty()) {
    result.failure = FrictionResult::Failure::NoTranslation;
    result.message = "the rig's channels iterate no translation: no triangle to play";
    return result;
  }
  // Every run checked before any plays, as an iteration's are.
  std::vector<FrictionDrive> drives;
  const control::iterate::DriveLimits limits(rig);
  for (const config::Dof d : dofs) {
    drives.push_back(friction_drive(rig, d, spec));
    const control::iterate::LimitReport report = limits.check(drives.back().drive_m);
    if (!report.ok()) {
      result.failure = FrictionResult::Failure::Limits;
      result.message = std::string("the ") + config::dof_name(d) +
                       " triangle exceeds the rig's limits: " + report.describe() +
                       "; nothing was played";
      return result;
    }
  }

  const std::vector<std::string> names = config::actuator_names(rig);
  const auto actuators = static_cast<Eigen::Index>(names.size());
  std::vector<ActuatorFriction> best(names.size());
  for (std::size_t a = 0; a < names.size(); ++a) best[a].actuator = names[a];

  for (const FrictionDrive& drive : drives) {
    const std::string dof = config::dof_name(drive.dof);
    PlayResult r = player.play(RunKind::Friction, drive.drive_m, [&](double f) {
      if (progress) progress(dof, f);
    });
    if (r.outcome != RunOutcome::Completed) {
      result.failure = FrictionResult::Failure::RunEnded;
      result.outcome = r.outcome;
      result.message = "the " + dof + " triangle ended: " + run_outcome_name(r.outcome);
      return result;
    }
    const ActuatorRecord& rec = r.actuators;
    const Eigen::Index rows = rec.rows_for(r.samples_played);
    const double row_dt = rec.every / rig.fs_hz;
    for (Eigen::Index a = 0; a < actuators && rows > 2; ++a) {
      // The stroke velocity the servo asked for (J q_ref), central differences.
      std::vector<Eigen::Index> picked;
      Eigen::VectorXd velocity = Eigen::VectorXd::Zero(rows);
      double peak = 0;
      for (Eigen::Index k = 1; k + 1 < rows; ++k) {
        velocity(k) = (static_cast<double>(rec.command_m(k + 1, a)) -
                       static_cast<double>(rec.command_m(k - 1, a))) /
                      (2 * row_dt);
        if (drive.steady[static_cast<std::size_t>(k * rec.every)]) {
          picked.push_back(k);
          peak = std::max(peak, std::abs(velocity(k)));
        }
      }
      // Measured in the run that moves it fastest, and only if that is a third of the speed.
      ActuatorFriction& b = best[static_cast<std::size_t>(a)];
      if (peak < spec.fast_mps / 3 || peak <= b.peak_speed_mps) continue;
      const auto m = static_cast<Eigen::Index>(picked.size());
      Eigen::VectorXd x(m), v(m), f(m);
      for (Eigen::Index i = 0; i < m; ++i) {
        const Eigen::Index k = picked[static_cast<std::size_t>(i)];
        x(i) = rec.displacement_m(k, a);
        v(i) = velocity(k);
        f(i) = rec.load_pressure_pa(k, a) * rig.actuator.area_m2;
      }
      b.run = drive.dof;
      b.peak_speed_mps = peak;
      b.fit = control::fit_friction(x, v, f);
    }
  }
  result.outcome = RunOutcome::Completed;
  std::vector<double> coulomb;
  std::vector<double> viscous;
  for (ActuatorFriction& b : best) {
    if (b.peak_speed_mps == 0) continue;
    if (b.fit.ok()) {
      coulomb.push_back(b.fit.coulomb_n);
      viscous.push_back(b.fit.viscous_nspm);
    }
    result.actuators.push_back(std::move(b));
  }
  if (coulomb.empty()) {
    result.failure = FrictionResult::Failure::Unfit;
    result.message = "no actuator's friction could be fitted";
    for (const ActuatorFriction& b : result.actuators) {
      result.message += "; " + b.actuator + ": " + b.fit.unfit;
    }
    return result;
  }
  result.coulomb_n = median(coulomb);
  result.viscous_nspm = median(viscous);
  return result;
}

}  // namespace shake::daemon
