// `friction`'s procedure on the simulated rig: the triangles it plays, and that what it measures
// is the plant's friction, whatever the servo's feed-forward was set to.
#include <gtest/gtest.h>

#include <cmath>

#include "control/iterate/drive_limits.hpp"
#include "daemon/jobs/friction_job.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "support/shipped_rig.hpp"

namespace shake::daemon::friction_test {
namespace {

using test::shipped_rig;

TEST(FrictionDrive, TwoSpeedsOutAndBackEndAtTheHoldWithinTheLimits) {
  const config::RigConfig rig = shipped_rig();
  const FrictionSpec spec;
  const FrictionDrive d = friction_drive(rig, config::Dof::X, spec);
  ASSERT_EQ(d.drive_m.cols(), static_cast<Eigen::Index>(rig.channels.size()));
  ASSERT_EQ(d.steady.size(), static_cast<std::size_t>(d.drive_m.rows()));
  for (std::size_t c = 0; c < rig.channels.size(); ++c) {
    const Eigen::VectorXd col = d.drive_m.col(static_cast<Eigen::Index>(c));
    if (rig.channels[c].dof == config::Dof::X) {
      EXPECT_LT(col.maxCoeff(), spec.amplitude_m + 1e-12) << rig.channels[c].name;
      EXPECT_GT(col.maxCoeff(), 0.95 * spec.amplitude_m) << "the rounding takes little";
      EXPECT_GT(-col.minCoeff(), 0.95 * spec.amplitude_m);
      EXPECT_NEAR(col(col.size() - 1), 0.0, 1e-12) << "back at the hold";
      EXPECT_EQ(col(0), 0.0);
    } else {
      EXPECT_EQ(col.cwiseAbs().maxCoeff(), 0.0) << rig.channels[c].name << " stays still";
    }
  }
  // The steady samples move at one of the two speeds, both ways; they are most of the run.
  const Eigen::VectorXd x = d.drive_m.col(0);
  int slow_out = 0, slow_back = 0, fast_out = 0, fast_back = 0, steady = 0;
  for (Eigen::Index k = 1; k < x.size(); ++k) {
    if (!d.steady[static_cast<std::size_t>(k)]) continue;
    ++steady;
    const double v = (x(k) - x(k - 1)) * rig.fs_hz;
    if (std::abs(v - spec.slow_mps) < 1e-9)
      ++slow_out;
    else if (std::abs(v + spec.slow_mps) < 1e-9)
      ++slow_back;
    else if (std::abs(v - spec.fast_mps) < 1e-9)
      ++fast_out;
    else if (std::abs(v + spec.fast_mps) < 1e-9)
      ++fast_back;
    else
      ADD_FAILURE() << "sample " << k << " is marked steady at " << v << " m/s";
  }
  EXPECT_GT(slow_out, 1000);
  EXPECT_GT(slow_back, 1000);
  EXPECT_GT(fast_out, 500);
  EXPECT_GT(fast_back, 500);
  EXPECT_GT(steady, d.drive_m.rows() / 2);
  EXPECT_TRUE(control::iterate::DriveLimits(rig).check(d.drive_m).ok());
}

TEST(FrictionDrive, ASmallerRigGetsAQuarterOfItsDisplacementLimit) {
  config::RigConfig rig = shipped_rig();
  rig.limits.displacement_m[2] = 0.02;
  const FrictionDrive d = friction_drive(rig, config::Dof::Z);
  const Eigen::Index z1 = 2;
  ASSERT_EQ(rig.channels[2].dof, config::Dof::Z);
  EXPECT_LT(d.drive_m.col(z1).cwiseAbs().maxCoeff(), 0.005 + 1e-12);
  EXPECT_GT(d.drive_m.col(z1).cwiseAbs().maxCoeff(), 0.9 * 0.005);
}

/// A player that must not be asked to play.
class NoPlay final : public TablePlayer {
 public:
  using TablePlayer::play;
  PlayResult play(RunKind, const Eigen::MatrixXd&, const std::function<void(double)>&,
                  const Eigen::MatrixXd*) override {
    ADD_FAILURE() << "played a run";
    PlayResult none;
    return none;
  }
};

TEST(FrictionProcedure, WithoutTheLoadPressuresOrATranslationNothingPlays) {
  NoPlay player;
  config::RigConfig rig = shipped_rig();
  rig.recording.actuator_signals = false;
  FrictionResult r = measure_friction(rig, player, {});
  EXPECT_EQ(r.failure, FrictionResult::Failure::NotRecorded);
  EXPECT_NE(r.message.find("recording.actuator_signals"), std::string::npos) << r.message;

  rig = shipped_rig();
  std::erase_if(rig.channels,
                [](const config::ChannelConfig& c) { return !config::is_rotation(c.dof); });
  rig.channels.push_back({"RZ1", 0, config::Dof::Yaw});
  r = measure_friction(rig, player, {});
  EXPECT_EQ(r.failure, FrictionResult::Failure::NoTranslation);

  rig = shipped_rig();
  rig.limits.velocity_mps[0] = 0.02;  // the fast triangle's 30 mm/s is over it
  r = measure_friction(rig, player, {});
  EXPECT_EQ(r.failure, FrictionResult::Failure::Limits);
  EXPECT_NE(r.message.find("the x triangle exceeds the rig's limits"), std::string::npos)
      << r.message;
  EXPECT_NE(r.message.find("nothing was played"), std::string::npos);
}

FrictionResult measured_on(const config::RigConfig& rig) {
  RigSession session(rig, true);
  if (!session.start().ok()) throw std::runtime_error("the session did not start");
  if (session.hydraulics_on(session.ticket()).result != HydraulicsOn::Result::Reached) {
    throw std::runtime_error("hydraulics did not reach high pressure");
  }
  SessionPlayer player(session, session.ticket());
  return measure_friction(rig, player, {});
}

void print(const FrictionResult& r) {
  for (const ActuatorFriction& a : r.actuators) {
    std::printf(
        "  %-8s %s  Coulomb %6.1f N  viscous %7.0f N s/m  residual %5.1f N  (%zd samples)\n",
        a.actuator.c_str(), config::dof_name(a.run), a.fit.coulomb_n, a.fit.viscous_nspm,
        a.fit.residual_rms_n, static_cast<std::ptrdiff_t>(a.fit.samples));
  }
  std::printf("  median Coulomb %.1f N, viscous %.0f N s/m\n", r.coulomb_n, r.viscous_nspm);
}

// The loaded rig with a plant whose seals have half again the friction the servo's feed-forward
// was set for: the procedure measures the plant, every actuator of both tables.
TEST(FrictionProcedure, MeasuresThePlantsFrictionNotWhatTheFeedForwardWasSetTo) {
  config::RigConfig rig = shipped_rig();
  rig.actuator.coulomb_friction_n = 750.0;  // the plant; servo.friction_compensation stays
  ASSERT_LT(rig.servo.friction_compensation.coulomb_n, 600.0);
  const FrictionResult r = measured_on(rig);
  print(r);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.actuators.size(), config::actuator_names(rig).size()) << "every actuator moved";
  for (const ActuatorFriction& a : r.actuators) {
    ASSERT_TRUE(a.fit.ok()) << a.actuator << ": " << a.fit.unfit;
    EXPECT_NEAR(a.fit.coulomb_n, 750.0, 75.0) << a.actuator;
  }
  EXPECT_NEAR(r.coulomb_n, 750.0, 0.05 * 750.0);
  EXPECT_EQ(friction_set_line(r.coulomb_n), "set servo.friction_compensation.coulomb_n " +
                                                std::to_string(std::llround(r.coulomb_n)));
}

// What the shipped sim configs feed forward is what this procedure measured on their plant
// (config/sim.yaml says so where it sets it), and the other sim rigs share those actuators.
TEST(FrictionProcedure, TheShippedFeedForwardIsWhatTheProcedureMeasuresOnTheShippedRig) {
  const config::RigConfig rig = shipped_rig();
  const FrictionResult r = measured_on(rig);
  print(r);
  ASSERT_TRUE(r.ok()) << r.message;
  // To the newton, as `shakectl friction` prints it (the sanitizer builds round a little apart).
  EXPECT_NEAR(rig.servo.friction_compensation.coulomb_n, r.coulomb_n, 1.5);
  for (const char* other : {"sim-flexible.yaml", "sim-6dof.yaml", "sim-bare.yaml"}) {
    const config::RigConfig o = shipped_rig(other);
    EXPECT_EQ(o.actuator, rig.actuator) << other;
    EXPECT_EQ(o.servo.friction_compensation, rig.servo.friction_compensation) << other;
  }
}

}  // namespace
}  // namespace shake::daemon::friction_test
