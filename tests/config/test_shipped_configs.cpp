// Every shipped configuration loads, and describes the paper's rig.
#include <gtest/gtest.h>

#include <cmath>

#include "config/config_text.hpp"
#include "config/load.hpp"
#include "config/summary.hpp"

namespace shake::config::shipped_configs_test {
namespace {

using shake::test::shipped_config_path;

RigConfig load_ok(const std::string& name) {
  const auto r = load_rig_config(shipped_config_path(name));
  EXPECT_TRUE(r.ok()) << join(r.errors);
  return r.ok() ? *r.rig : RigConfig{};
}

class ShippedConfig : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedConfig, LoadsWithoutErrors) {
  const RigConfig rig = load_ok(GetParam());
  EXPECT_EQ(rig.tables.size(), 2u);
  EXPECT_EQ(rig.actuator_count(), 16);
  EXPECT_DOUBLE_EQ(rig.fs_hz, 1000.0);
  ASSERT_EQ(rig.channels.size(), 6u);
  const char* names[] = {"X1", "Y1", "Z1", "X2", "Y2", "Z2"};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(rig.channels[i].name, names[i]);
}

TEST_P(ShippedConfig, MatchesPaperTable1) {
  const RigConfig rig = load_ok(GetParam());
  EXPECT_DOUBLE_EQ(rig.hydraulics.supply_pressure_pa, 25e6);
  EXPECT_DOUBLE_EQ(rig.hydraulics.oil_density_kgpm3, 845.0);
  EXPECT_DOUBLE_EQ(rig.actuator.area_m2, 0.0075);
  EXPECT_DOUBLE_EQ(rig.actuator.valve.rated_flow_lpm, 400.0);
  EXPECT_DOUBLE_EQ(rig.actuator.valve.natural_frequency_hz, 120.0);
  for (const auto& t : rig.tables) {
    EXPECT_DOUBLE_EQ(t.platform.mass_kg, 4000.0);
    int vertical = 0, along_x = 0, along_y = 0;
    for (const auto& a : t.actuators) {
      vertical += std::abs(a.direction[2]) > 0.99;
      along_x += std::abs(a.direction[0]) > 0.99;
      along_y += std::abs(a.direction[1]) > 0.99;
    }
    EXPECT_EQ(vertical, 4);
    EXPECT_EQ(along_x, 2);
    EXPECT_EQ(along_y, 2);
  }
}

INSTANTIATE_TEST_SUITE_P(All, ShippedConfig,
                         ::testing::Values("sim.yaml", "sim-bare.yaml", "sim-flexible.yaml",
                                           "comedi-example.yaml", "comedi-emulated.yaml"));

TEST(ShippedConfigs, SixDofIsSimWithEveryDegreeOfFreedomOfBothTablesIterated) {
  RigConfig six = load_ok("sim-6dof.yaml");
  const RigConfig sim = load_ok("sim.yaml");
  ASSERT_EQ(six.channels.size(), 12u);
  const char* names[] = {"X1", "Y1", "Z1", "RX1", "RY1", "RZ1",
                         "X2", "Y2", "Z2", "RX2", "RY2", "RZ2"};
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(six.channels[i].name, names[i]);
    EXPECT_EQ(six.channels[i].table, static_cast<int>(i / 6));
    EXPECT_EQ(static_cast<int>(six.channels[i].dof), static_cast<int>(i % 6));
    EXPECT_STREQ(channel_unit(six.channels[i].dof), i % 6 < 3 ? "g" : "rad/s^2");
  }
  // Nothing else differs: the same rig, the same specimen, the same servo.
  six.channels = sim.channels;
  six.name = sim.name;
  six.identification.excitation_rms_radps2 = sim.identification.excitation_rms_radps2;
  six.source_file = sim.source_file;
  six.source_text = sim.source_text;
  EXPECT_TRUE(six == sim);
}

// Four of sim-flexible.yaml's tables under one deck, every DOF iterated: the same actuators,
// servo, limits and safety settings, so that what the array adds is only its size.
TEST(ShippedConfigs, ArrayFourIsFourOfTheFlexibleRigsTablesWithEveryDofIterated) {
  const RigConfig array = load_ok("sim-array4.yaml");
  const RigConfig flexible = load_ok("sim-flexible.yaml");
  ASSERT_EQ(array.tables.size(), 4u);
  EXPECT_EQ(array.actuator_count(), 32);
  ASSERT_EQ(array.channels.size(), 24u);
  for (std::size_t i = 0; i < 24; ++i) {
    EXPECT_EQ(array.channels[i].table, static_cast<int>(i / 6));
    EXPECT_EQ(static_cast<int>(array.channels[i].dof), static_cast<int>(i % 6));
  }
  EXPECT_EQ(array.channels[9].name, "RX2");
  for (std::size_t t = 0; t < 4; ++t) {
    const auto& table = array.tables[t];
    const auto& same = flexible.tables[t % 2];
    EXPECT_EQ(table.platform, same.platform);
    ASSERT_EQ(table.actuators.size(), same.actuators.size());
    for (std::size_t a = 0; a < table.actuators.size(); ++a) {
      EXPECT_EQ(table.actuators[a].position_m, same.actuators[a].position_m);
      EXPECT_EQ(table.actuators[a].direction, same.actuators[a].direction);
    }
  }
  EXPECT_EQ(array.actuator, flexible.actuator);
  EXPECT_EQ(array.servo, flexible.servo);
  EXPECT_EQ(array.limits, flexible.limits);
  EXPECT_EQ(array.safety.plausibility, flexible.safety.plausibility);  // the rest is derived
  ASSERT_TRUE(array.specimen && array.specimen->flexible);
  EXPECT_EQ(array.specimen->table_bearings.size(), 4u);
}

TEST(ShippedConfigs, SimCarriesTheSpecimenAndBareDoesNot) {
  const RigConfig sim = load_ok("sim.yaml");
  const RigConfig bare = load_ok("sim-bare.yaml");
  ASSERT_TRUE(sim.specimen.has_value());
  EXPECT_DOUBLE_EQ(sim.specimen->mass_kg, 13000.0);
  EXPECT_FALSE(bare.specimen.has_value());
  EXPECT_EQ(sim.backend.kind, BackendKind::Sim);
  EXPECT_EQ(bare.backend.kind, BackendKind::Sim);
}

TEST(ShippedConfigs, BareIsTheSimRigWithoutItsSpecimen) {
  // The two files are maintained side by side; any other difference is a mistake.
  std::string sim = shake::test::read_text(shipped_config_path("sim.yaml"));
  std::string bare = shake::test::read_text(shipped_config_path("sim-bare.yaml"));
  const auto cut = [](std::string& s, const std::string& from, const std::string& to) {
    const auto a = s.find(from), b = s.find(to);
    ASSERT_NE(a, std::string::npos);
    ASSERT_NE(b, std::string::npos);
    s.erase(a, b - a);
  };
  cut(sim, "\n# One 13,000 kg specimen", "\nsensors:");
  cut(bare, "\n# No specimen", "\nsensors:");
  cut(sim, "rig:\n", "  fs_hz");
  cut(bare, "rig:\n", "  fs_hz");
  EXPECT_EQ(sim, bare);
}

TEST(ShippedConfigs, FlexibleIsTheSimRigWithAFlexibleDeck) {
  // Side by side like the bare rig: the same rig, its specimen a beam (and its name).
  std::string sim = shake::test::read_text(shipped_config_path("sim.yaml"));
  std::string flexible = shake::test::read_text(shipped_config_path("sim-flexible.yaml"));
  const auto cut = [](std::string& s, const std::string& from, const std::string& to) {
    const auto a = s.find(from), b = s.find(to, a);
    ASSERT_NE(a, std::string::npos);
    ASSERT_NE(b, std::string::npos);
    s.erase(a, b - a);
  };
  cut(flexible, "  flexible:", "\nsensors:");
  cut(sim, "rig:\n", "  fs_hz");
  cut(flexible, "rig:\n", "  fs_hz");
  EXPECT_EQ(sim, flexible);
  const RigConfig rig = load_ok("sim-flexible.yaml");
  ASSERT_TRUE(rig.specimen && rig.specimen->flexible);
  EXPECT_EQ(rig.specimen->flexible->modes_per_kind, 3);
}

TEST(ShippedConfigs, TheSimulatedRigsToleranceSuitsADesktopAndTheComediExamplesTheTargetPc) {
  // A desktop without PREEMPT_RT wakes 12.7 ms late now and then (20 missed periods latched
  // `deadline` within a second with 5); hypervisors here show 100 ms. The target PC keeps
  // the tight tolerance: a real table must not run on a late loop.
  const auto tolerance_s = [](const RigConfig& rig) {
    return rig.realtime.max_consecutive_misses / rig.fs_hz;
  };
  for (const char* sim : {"sim.yaml", "sim-bare.yaml", "sim-flexible.yaml"}) {
    EXPECT_GE(tolerance_s(load_ok(sim)), 0.2) << sim;
  }
  EXPECT_LE(tolerance_s(load_ok("comedi-example.yaml")), 0.01);
}

TEST(ShippedConfigs, TheSimulatedRigsNeedNoGroupAndTheComediExampleKeepsIt) {
  for (const char* sim : {"sim.yaml", "sim-bare.yaml", "sim-flexible.yaml"}) {
    const RigConfig rig = load_ok(sim);
    EXPECT_TRUE(rig.daemon.socket_group.empty()) << sim;
    EXPECT_TRUE(rig.daemon.motion_groups.empty()) << sim;
  }
  EXPECT_EQ(load_ok("comedi-example.yaml").daemon.socket_group, "shaketable");
}

TEST(ShippedConfigs, ComediExampleMapsEveryActuator) {
  const RigConfig rig = load_ok("comedi-example.yaml");
  EXPECT_EQ(rig.backend.kind, BackendKind::Comedi);
  EXPECT_EQ(rig.backend.comedi.valve_outputs.size(), 16u);
  EXPECT_EQ(rig.backend.comedi.displacement_inputs.size(), 16u);
  EXPECT_EQ(rig.backend.comedi.pressure_inputs.size(), 16u);
  EXPECT_EQ(rig.backend.comedi.acceleration_inputs.size(), 16u);
  EXPECT_EQ(rig.backend.comedi.supply_pressure_input.channel, 48);
  EXPECT_TRUE(rig.realtime.require);
}

TEST(ShippedConfigs, SummaryNamesTablesChannelsBackendAndLimits) {
  const std::string s = describe_rig(load_ok("sim.yaml"));
  for (const char* part : {"T1", "T2", "16 in all", "simulated", "1000 Hz", "X1=T1.x", "Z2=T2.z",
                           "13000 kg", "limits", "4 vertical, 2 along X, 2 along Y"}) {
    EXPECT_NE(s.find(part), std::string::npos) << "missing '" << part << "' in:\n" << s;
  }
}

}  // namespace
}  // namespace shake::config::shipped_configs_test
