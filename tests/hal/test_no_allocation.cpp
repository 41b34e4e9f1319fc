// The RT path allocates nothing: SimBackend read()/write() cycles (plant ticks with substeps,
// sensor sampling, a fault firing) run under the project's no-allocation guard.
#include <gtest/gtest.h>

#include "config/load.hpp"
#include "hal/sim_backend.hpp"
#include "support/no_alloc_guard.hpp"

namespace shake::hal::no_allocation_test {
namespace {

void expect_cycles_allocate_nothing(const std::string& file) {
  config::RigConfig rig =
      config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/" + file);
  config::FaultEvent f;  // a fault firing inside the guarded window
  f.time_s = 0.05;
  f.kind = config::FaultKind::SensorDropout;
  f.actuator = "T1_X1";
  f.actuator_index = rig.actuator_index("T1_X1");
  f.mode = config::DropoutMode::Stuck;
  rig.backend.sim.faults.push_back(f);
  SimBackend b;
  ASSERT_FALSE(b.configure(rig).has_value());
  ASSERT_FALSE(b.activate().has_value());
  SensorFrame s;
  CommandFrame c;
  c.actuators = rig.actuator_count();
  {
    test::NoAllocGuard guard("200 SimBackend read/write cycles");
    b.set_supply_pressure_target(25e6);
    for (int k = 0; k < 200; ++k) {
      b.read(s);
      c.valve[4] = 0.01 * (k % 7);
      b.write(c);
    }
    b.deactivate();
    for (int k = 0; k < 10; ++k) {
      b.read(s);
      b.write(c);
    }
  }
  EXPECT_EQ(s.tick, 209u);
}

TEST(NoAllocation, SimBackendCyclesAllocateNothingOnceActive) {
  expect_cycles_allocate_nothing("sim.yaml");
}

TEST(NoAllocation, TwelveChannelsAllocateNothing) {
  expect_cycles_allocate_nothing("sim-6dof.yaml");
}

TEST(NoAllocation, FourTablesAndThirtyTwoActuatorsAllocateNothing) {
  expect_cycles_allocate_nothing("sim-array4.yaml");
}

TEST(NoAllocation, TheFlexibleDecksModesAllocateNothing) {
  // Its modal products are fixed-capacity Eigen types (plant_sim/deck_modes.hpp).
  expect_cycles_allocate_nothing("sim-flexible.yaml");
}

}  // namespace
}  // namespace shake::hal::no_allocation_test
