// The `safety:` section: defaults derived from the rest of the rig, and every key checked with
// its file, line and key path.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "config/config_text.hpp"
#include "config/load.hpp"
#include "config/summary.hpp"

namespace shake::config::safety_config_test {
namespace {

using shake::test::line_of;
using shake::test::read_text;
using shake::test::replace_once;
using shake::test::shipped_config_path;

const std::string kName = "broken.yaml";

std::string sim_text() {
  return read_text(shipped_config_path("sim.yaml"));
}

/// The shipped file without its safety section: every value derived.
std::string without_safety(std::string text) {
  const auto a = text.find("\nsafety:");
  const auto b = text.find("\nchannels:");
  text.erase(a, b - a);
  return text;
}

RigConfig load_text(const std::string& text) {
  const auto r = parse_rig_config(text, kName);
  EXPECT_TRUE(r.ok()) << join(r.errors);
  return r.ok() ? *r.rig : RigConfig{};
}

void expect_error(const std::string& text, const std::string& key, int line,
                  const std::string& fragment) {
  const auto r = parse_rig_config(text, kName);
  ASSERT_FALSE(r.ok()) << "accepted: " << key;
  for (const auto& e : r.errors) {
    if (e.key != key) continue;
    EXPECT_EQ(e.file, kName);
    EXPECT_EQ(e.line, line) << e.str();
    EXPECT_GT(e.column, 0) << e.str();
    EXPECT_NE(e.message.find(fragment), std::string::npos) << e.str();
    return;
  }
  ADD_FAILURE() << "no error for '" << key << "'; got:\n" << join(r.errors);
}

TEST(SafetyConfig, DefaultsFollowFromTheRig) {
  const RigConfig sim = load_text(without_safety(sim_text()));
  const auto& s = sim.safety;
  // Braking: 2 actuators along x at 25 MPa on the platform and half the specimen.
  EXPECT_NEAR(s.stroke.deceleration_mps2, 2 * 0.0075 * 25e6 / (4000 + 6500), 1e-9);
  // Oil column: 2 x 2 beta A^2 / V over the same mass, V = hose + A stroke / 2.
  const double k = 2 * 0.7e9 * 0.0075 * 0.0075 / (1e-3 + 0.0075 * 0.125);
  EXPECT_NEAR(s.stroke.oil_column_hz, std::sqrt(2 * k / 10500) / (2 * std::numbers::pi), 1e-9);
  EXPECT_NEAR(s.stroke.oil_column_hz, 14.0, 0.05);
  EXPECT_DOUBLE_EQ(s.dof_displacement_m.limit[2], 1.1 * sim.limits.displacement_m[2]);
  EXPECT_DOUBLE_EQ(s.dof_velocity_mps.limit[0], 1.25 * sim.limits.velocity_mps[0]);
  EXPECT_DOUBLE_EQ(s.dof_acceleration_g.limit[1], 1.5 * sim.limits.acceleration_g[1]);
  EXPECT_DOUBLE_EQ(s.dof_rotation_rad.limit, 1.5 * sim.limits.rotation_rad);
  EXPECT_DOUBLE_EQ(s.actuator_pressure_pa.limit, 0.9 * 25e6);
  EXPECT_DOUBLE_EQ(s.force_fight_pa.limit, 0.32 * 25e6);
  EXPECT_DOUBLE_EQ(s.actuator_velocity_mps.limit, 1.25 * 0.8);
  EXPECT_EQ(s.plausibility.action, TripAction::Abort);
  EXPECT_EQ(s.plausibility.valve_action, TripAction::HydraulicsOff);
  const RigConfig bare = load_text(without_safety(read_text(shipped_config_path("sim-bare.yaml"))));
  EXPECT_NEAR(bare.safety.stroke.deceleration_mps2, 2 * 0.0075 * 25e6 / 4000, 1e-9);
  // The shipped section only writes out defaults: it loads to the same values.
  const RigConfig shipped = load_text(sim_text());
  EXPECT_DOUBLE_EQ(shipped.safety.stroke.deceleration_mps2, s.stroke.deceleration_mps2);
  EXPECT_DOUBLE_EQ(shipped.safety.sync_error_m.limit, s.sync_error_m.limit);
  EXPECT_DOUBLE_EQ(shipped.safety.plausibility.flow_mps, s.plausibility.flow_mps);
  EXPECT_EQ(shipped.safety.plausibility.frozen_ticks, s.plausibility.frozen_ticks);
}

TEST(SafetyConfig, TheSummarySaysWhatTrips) {
  const std::string s = describe_rig(load_text(sim_text()));
  for (const char* part : {"safety", "stroke trip 5.0 mm", "braking 35.7 m/s^2", "14.0 Hz",
                           "sensor faults abort", "stuck valve hydraulics_off", "85 %"}) {
    EXPECT_NE(s.find(part), std::string::npos) << "missing '" << part << "' in:\n" << s;
  }
}

struct BadValue {
  std::string from, to, key, fragment;
  std::string marker = "";  ///< text on the line of the error; default: the last line of `to`
};

TEST(SafetyConfig, EveryKeyIsCheckedWhereItIs) {
  const std::vector<BadValue> cases = {
      {"margin_m: 0.005", "margin_m: -1", "safety.stroke.margin_m", "must be in [0.0005, 1]"},
      // The trial's interlock-off values: no margin, no reaction time, a 1e-320 supply check.
      {"margin_m: 0.005", "margin_m: 0", "safety.stroke.margin_m", "must be in [0.0005, 1]"},
      {"reaction_s: 0.004", "reaction_s: 0", "safety.stroke.reaction_s", "must be in [0.001, 1]"},
      {"min_fraction: 0.85", "min_fraction: 1e-320", "safety.supply.min_fraction",
       "must be in [0.1, 1)"},
      {"reaction_s: 0.004", "reaction_s: x", "safety.stroke.reaction_s", "expected a number"},
      {"reaction_s: 0.004", "reaction_s: 0.004, deceleration_mps2: 0",
       "safety.stroke.deceleration_mps2", "must be in (0, 10000]"},
      {"reaction_s: 0.004", "reaction_s: 0.004, oil_column_hz: 0", "safety.stroke.oil_column_hz",
       "must be in [0.1, 1000]"},
      {"reaction_s: 0.004", "reaction_s: 0.004, velocity_filter_hz: 0.5",
       "safety.stroke.velocity_filter_hz", "must be in [1, 1000]"},
      {"reaction_s: 0.004, action: abort", "reaction_s: 0.004, action: halt",
       "safety.stroke.action", "'halt' is not one of: indicate, stop, abort, hydraulics_off"},
      {"velocity_mps: {action: stop}       # 1.25",
       "velocity_mps: {limit: 0, action: stop}  # 1.25", "safety.actuator.velocity_mps.limit",
       "must be in (0, 100]"},
      {"pressure_pa: {action: stop}", "pressure_pa: {action: stopp}",
       "safety.actuator.pressure_pa.action", "did you mean 'stop'?"},
      {"force_fight_pa: {action: abort}", "force_fight_pa: {limit: -2, action: abort}",
       "safety.actuator.force_fight_pa.limit", "must be in (0, 1e+08]"},
      {"valve_saturation_s: {limit: 0.25", "valve_saturation_s: {limit: 1000",
       "safety.actuator.valve_saturation_s.limit", "must be in (0, 600]"},
      {"displacement_m: {action: stop}", "displacement_m: {limit: [0.2, 0.2], action: stop}",
       "safety.dof.displacement_m.limit", "expected a list of 3 numbers, got 2 items"},
      {"rotation_rad: {action: stop}", "rotation_rad: {limit: 2, action: stop}",
       "safety.dof.rotation_rad.limit", "must be in (0, 1]"},
      {"    velocity_mps: {action: stop}\n    acceleration_g",
       "    velocity_mps: {limit: [1, 1, -1], action: stop}\n    acceleration_g",
       "safety.dof.velocity_mps.limit[2]", "must be in (0, 100]", "[1, 1, -1]"},
      {"acceleration_g: {action: stop}", "acceleration_g: {action: 3}",
       "safety.dof.acceleration_g.action", "is not one of"},
      {"sync_error_m: {limit: 0.015", "sync_error_m: {limit: 0", "safety.sync_error_m.limit",
       "must be in (0, 10]"},
      {"    action: abort                # sensor", "    action: indicat                # sensor",
       "safety.plausibility.action", "did you mean 'indicate'?"},
      {"valve_action: hydraulics_off", "valve_action: off", "safety.plausibility.valve_action",
       "is not one of"},
      {"frozen_ticks: 50", "frozen_ticks: 2.5", "safety.plausibility.frozen_ticks",
       "expected an integer"},
      {"displacement_parity_m: 1.0e-3", "displacement_parity_m: 0",
       "safety.plausibility.displacement_parity_m", "must be in (0, 1]"},
      {"acceleration_parity_g: 0.05", "acceleration_parity_g: -0.05",
       "safety.plausibility.acceleration_parity_g", "must be in (0, 50]"},
      {"kinematic_m: 2.0e-3", "kinematic_m: 0", "safety.plausibility.kinematic_m",
       "must be in (0, 1]"},
      {"flow_mps: 0.04", "flow_mps: 0", "safety.plausibility.flow_mps", "must be in (0, 100]"},
      {"flow_gain_tolerance: 0.1", "flow_gain_tolerance: -0.1",
       "safety.plausibility.flow_gain_tolerance", "must be in [0, 10]"},
      {"persistence_s: 0.005", "persistence_s: 2", "safety.plausibility.persistence_s",
       "must be in [0, 1]"},
      {"persistence_s: 0.005", "persistence_s: 0.005\n    kinematic_hz: 0",
       "safety.plausibility.kinematic_hz", "must be in [0.01, 50]"},
      {"persistence_s: 0.005", "persistence_s: 0.005\n    parity_filter_hz: 0",
       "safety.plausibility.parity_filter_hz", "must be in [0.1, 1000]"},
      {"persistence_s: 0.005", "persistence_s: 0.005\n    flow_filter_hz: 2000",
       "safety.plausibility.flow_filter_hz", "must be in [0.1, 1000]"},
      {"persistence_s: 0.005", "persistence_s: 0.005\n    flow_response_slope: 1.5",
       "safety.plausibility.flow_response_slope", "must be in [0.05, 0.95]"},
      {"persistence_s: 0.005", "persistence_s: 0.005\n    flow_response_window_s: 0",
       "safety.plausibility.flow_response_window_s", "must be in [0.005, 1]"},
      {"persistence_s: 0.005", "persistence_s: 0.005\n    flow_response_min_mps: -1",
       "safety.plausibility.flow_response_min_mps", "must be in (0, 10]"},
      {"persistence_s: 0.005", "persistence_s: 0.005\n    isolation_s: 5",
       "safety.plausibility.isolation_s", "must be in [0, 1]"},
      {"persistence_s: 0.005", "persistence_s: 0.005\n    displacement_range_m: -1",
       "safety.plausibility.displacement_range_m", "must be in [0, 1]"},
      {"min_fraction: 0.85", "min_fraction: 1", "safety.supply.min_fraction", "must be in [0.1, 1)"},
      {"supply: {min_fraction: 0.85, action: abort}", "supply: {min_fraction: 0.85, action: no}",
       "safety.supply.action", "is not one of"},
      {"rest_velocity_mps: 0.01", "rest_velocity_mps: 0", "safety.rest_velocity_mps",
       "must be in (0, 10]"},
      {"frozen_ticks: 50", "frozen_tick: 50", "safety.plausibility.frozen_tick",
       "unknown key; did you mean 'frozen_ticks'?"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.key);
    const std::string text = replace_once(sim_text(), c.from, c.to);
    const auto at = c.to.find('\n');
    const std::string marker = !c.marker.empty()         ? c.marker
                               : at == std::string::npos ? c.to
                                                         : c.to.substr(at + 1);
    expect_error(text, c.key, line_of(text, marker), c.fragment);
  }
}

TEST(SafetyConfig, RuntimeLimitsBelowThePreRunLimitsAreRefused) {
  std::string text = replace_once(sim_text(), "displacement_m: {action: stop}",
                                  "displacement_m: {limit: [0.11, 0.09, 0.088], action: stop}");
  expect_error(text, "safety.dof.displacement_m.limit[1]", line_of(text, "[0.11, 0.09, 0.088]"),
               "y limit 0.09 is below limits.displacement_m (0.1): a drive that passes the "
               "pre-run check would trip it");
  text = replace_once(sim_text(), "rotation_rad: {action: stop}",
                      "rotation_rad: {limit: 0.01, action: stop}");
  expect_error(text, "safety.dof.rotation_rad.limit", line_of(text, "limit: 0.01"),
               "below limits.rotation_rad");
}

TEST(SafetyConfig, AStrokeLineInsideTheDisplacementLimitIsRefused) {
  const std::string text = replace_once(sim_text(), "margin_m: 0.005", "margin_m: 0.03");
  expect_error(text, "safety.stroke.margin_m", line_of(text, "margin_m: 0.03"),
               "the trip line of T1_X1 (half stroke 0.125 m - margin 0.03 m) is not beyond the "
               "displacement limit along it (0.1 m)");
}

TEST(SafetyConfig, PlausibilityNeverStops) {
  const std::string text = replace_once(sim_text(), "    action: abort                # sensor",
                                        "    action: stop                # sensor");
  expect_error(text, "safety.plausibility.action", line_of(text, "action: stop                #"),
               "would close the loop on the sensor that lies");
}

TEST(SafetyConfig, FrozenNeedsEnoughTicksAndFiltersStayBelowNyquist) {
  std::string text = replace_once(sim_text(), "frozen_ticks: 50", "frozen_ticks: 3");
  expect_error(text, "safety.plausibility.frozen_ticks", line_of(text, "frozen_ticks: 3"),
               "must be 0 (off) or at least 10");
  text = replace_once(sim_text(), "persistence_s: 0.005",
                      "persistence_s: 0.005\n    kinematic_hz: 40");
  text = replace_once(text, "fs_hz: 1000 ", "fs_hz: 500 ");
  expect_error(text, "safety.plausibility.kinematic_hz", line_of(text, "kinematic_hz: 40"),
               "at most fs/20 (25 Hz)");
  text = replace_once(sim_text(), "persistence_s: 0.005",
                      "persistence_s: 0.005\n    parity_filter_hz: 600");
  expect_error(text, "safety.plausibility.parity_filter_hz", line_of(text, "parity_filter_hz: 600"),
               "below fs/2 (500 Hz)");
  EXPECT_TRUE(
      parse_rig_config(replace_once(sim_text(), "frozen_ticks: 50", "frozen_ticks: 0"), kName).ok())
      << "0 turns the frozen test off";
}

TEST(SafetyConfig, TheNewFaultEventsLoad) {
  const std::string text = replace_once(
      sim_text(), "    faults: []",
      "    faults:\n"
      "      - {time_s: 1, kind: estop, duration_s: 2}\n"
      "      - {time_s: 2, kind: pressure_switch}\n"
      "      - {time_s: 3, kind: sensor_dropout, actuator: T1_X1, sensor: displacement, "
      "mode: full_scale}");
  const RigConfig rig = load_text(text);
  ASSERT_EQ(rig.backend.sim.faults.size(), 3u);
  EXPECT_EQ(rig.backend.sim.faults[0].kind, FaultKind::EStop);
  EXPECT_DOUBLE_EQ(rig.backend.sim.faults[0].duration_s, 2.0);
  EXPECT_EQ(rig.backend.sim.faults[1].kind, FaultKind::PressureSwitch);
  EXPECT_EQ(rig.backend.sim.faults[2].mode, DropoutMode::FullScale);
  const std::string bad =
      replace_once(sim_text(), "    faults: []", "    faults:\n      - {time_s: 1, kind: estopp}");
  expect_error(bad, "backend.sim.faults[0].kind", line_of(bad, "estopp"), "did you mean 'estop'?");
}

}  // namespace
}  // namespace shake::config::safety_config_test
