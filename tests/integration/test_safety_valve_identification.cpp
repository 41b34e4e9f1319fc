// A servo valve that sticks during identification, the rig's quietest run (0.05 g RMS random
// noise): the actuator's spool no longer follows its command, and the safety monitor must say
// so within the bound it keeps on an earthquake drive (100 ms), naming the actuator, with the
// supply off. At that level the flow residual of a stuck spool is a few mm/s, below the
// absolute floor that tolerates the model's error on strong motion; the test of the valve's
// response to its own command (flow_check.hpp) is what sees it.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "control/identify/excitation.hpp"
#include "safety_support.hpp"
#include "station_rig.hpp"

namespace shake::test::safety_valve_identification_test {
namespace {

using daemon::FaultCode;

struct IdentificationCase {
  std::string config;
  std::string actuator;
  double after_s;  ///< fault this long after the run starts (past the fade-in)
};

class SafetyValveDuringIdentification : public ::testing::TestWithParam<IdentificationCase> {};

TEST_P(SafetyValveDuringIdentification, AStuckSpoolTripsWithinTheBound) {
  const IdentificationCase& c = GetParam();
  config::RigConfig rig_cfg = shipped_rig(c.config);
  control::ExcitationSpec spec = control::excitation_spec_from_rig(rig_cfg);
  spec.duration_s = 10.0;
  const control::Excitation ex = control::make_excitation(spec);
  const double start_s = 5.5 + 0.002;  // StationRig::hydraulics_on, then the run
  const double fault_s = start_s + c.after_s;
  rig_cfg.backend.sim.faults.push_back(
      fault_event(rig_cfg, fault_s, config::FaultKind::ValveStuck, c.actuator));

  StationRig rig(rig_cfg);
  rig.hydraulics_on();
  ASSERT_EQ(rig.status().fault, FaultCode::None) << describe(rig_cfg, rig.status().fault_record);
  daemon::PlayRun run(1, daemon::RunKind::Identification, ex.displacement_m, rig_cfg);
  rig.start(run);
  ASSERT_TRUE(rig.run_until(fault_s + 2.0 - rig.time_s(),
                            [&] { return rig.status().fault != FaultCode::None; }))
      << c.actuator << ": a stuck valve during identification went unseen for 2 s";
  rig.run_until(3.0, [&] { return rig.status().fault_record.rest_tick >= 0; });
  const daemon::FaultRecord f = rig.status().fault_record;
  const double detect_ms = 1e3 * (f.time_s - fault_s);
  std::printf("stuck %s during identification: %s, detected %.1f ms after\n", c.actuator.c_str(),
              describe(rig_cfg, f).c_str(), detect_ms);
  EXPECT_EQ(f.trip.code, FaultCode::ValveStuck) << describe(rig_cfg, f);
  EXPECT_EQ(f.trip.actuator, rig_cfg.actuator_index(c.actuator)) << describe(rig_cfg, f);
  EXPECT_GE(detect_ms, 0.0) << "latched before the fault";
  EXPECT_LE(detect_ms, 100.0) << describe(rig_cfg, f);
  EXPECT_EQ(rig.backend().supply_pressure_target(), 0.0);
  EXPECT_LT(rig.worst_overtravel(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Shipped, SafetyValveDuringIdentification,
                         ::testing::Values(IdentificationCase{"sim.yaml", "T2_X1", 3.0},
                                           IdentificationCase{"sim.yaml", "T1_Z3", 4.2},
                                           IdentificationCase{"sim-bare.yaml", "T1_Y1", 3.5}),
                         [](const auto& case_info) {
                           return (case_info.param.config == "sim.yaml" ? std::string("Loaded")
                                                                        : std::string("Bare")) +
                                  case_info.param.actuator;
                         });

}  // namespace
}  // namespace shake::test::safety_valve_identification_test
