#include "config/validate_safety.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "config/yaml_marks.hpp"

namespace shake::config {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

const char* kAxes[] = {"x", "y", "z"};

/// A runtime limit per axis must not be below what the pre-run check lets a drive reach.
void check_axis_above(const YAML::Node& top, YamlContext& ctx, const char* key,
                      const AxisLimit& runtime, const Vec3& drive, const char* drive_key) {
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (runtime.limit[k] >= drive[k]) continue;
    ctx.error(mark_at(top, {"safety", "dof", key, "limit", i}),
              std::string("safety.dof.") + key + ".limit[" + std::to_string(i) + "]",
              std::string(kAxes[i]) + " limit " + num(runtime.limit[k]) + " is below limits." +
                  drive_key + " (" + num(drive[k]) +
                  "): a drive that passes the pre-run check would trip it");
  }
}

void check_stroke(const YAML::Node& top, const RigConfig& rig, YamlContext& ctx) {
  const auto& d = rig.limits.displacement_m;
  const double margin = rig.safety.stroke.margin_m;
  for (int t = 0; t < static_cast<int>(rig.tables.size()); ++t) {
    const auto& table = rig.tables[static_cast<std::size_t>(t)];
    for (int a = 0; a < static_cast<int>(table.actuators.size()); ++a) {
      const auto& act = table.actuators[static_cast<std::size_t>(a)];
      const double along = std::abs(act.direction[0]) * d[0] + std::abs(act.direction[1]) * d[1] +
                           std::abs(act.direction[2]) * d[2];
      if (act.stroke_m / 2 - margin > along) continue;
      ctx.error(mark_at(top, {"safety", "stroke", "margin_m"}), "safety.stroke.margin_m",
                "the trip line of " + act.name + " (half stroke " + num(act.stroke_m / 2) +
                    " m - margin " + num(margin) +
                    " m) is not beyond the displacement limit along it (" + num(along) +
                    " m): a drive within the limits would trip at its peak");
      return;  // one message says it
    }
  }
}

void check_filters(const YAML::Node& top, const RigConfig& rig, YamlContext& ctx) {
  const auto& p = rig.safety.plausibility;
  const double nyquist = rig.fs_hz / 2;
  const std::pair<const char*, double> filters[] = {{"parity_filter_hz", p.parity_filter_hz},
                                                    {"flow_filter_hz", p.flow_filter_hz}};
  for (const auto& [key, hz] : filters) {
    if (hz < nyquist) continue;
    ctx.error(mark_at(top, {"safety", "plausibility", key}),
              std::string("safety.plausibility.") + key,
              "must be below fs/2 (" + num(nyquist) + " Hz), got " + num(hz));
  }
  if (p.kinematic_hz > rig.fs_hz / 20) {
    ctx.error(mark_at(top, {"safety", "plausibility", "kinematic_hz"}),
              "safety.plausibility.kinematic_hz",
              "must be at most fs/20 (" + num(rig.fs_hz / 20) + " Hz), got " + num(p.kinematic_hz));
  }
  if (rig.safety.stroke.velocity_filter_hz >= nyquist) {
    ctx.error(mark_at(top, {"safety", "stroke", "velocity_filter_hz"}),
              "safety.stroke.velocity_filter_hz",
              "must be below fs/2 (" + num(nyquist) + " Hz), got " +
                  num(rig.safety.stroke.velocity_filter_hz));
  }
}

}  // namespace

void check_safety(const YAML::Node& top, const RigConfig& rig, YamlContext& ctx) {
  const SafetyConfig& s = rig.safety;
  check_axis_above(top, ctx, "displacement_m", s.dof_displacement_m, rig.limits.displacement_m,
                   "displacement_m");
  check_axis_above(top, ctx, "velocity_mps", s.dof_velocity_mps, rig.limits.velocity_mps,
                   "velocity_mps");
  check_axis_above(top, ctx, "acceleration_g", s.dof_acceleration_g, rig.limits.acceleration_g,
                   "acceleration_g");
  if (s.dof_rotation_rad.limit < rig.limits.rotation_rad) {
    ctx.error(mark_at(top, {"safety", "dof", "rotation_rad", "limit"}),
              "safety.dof.rotation_rad.limit",
              num(s.dof_rotation_rad.limit) + " is below limits.rotation_rad (" +
                  num(rig.limits.rotation_rad) +
                  "): a drive that passes the pre-run check would trip it");
  }
  check_stroke(top, rig, ctx);
  if (s.plausibility.action == TripAction::Stop) {
    ctx.error(mark_at(top, {"safety", "plausibility", "action"}), "safety.plausibility.action",
              "'stop' would close the loop on the sensor that lies; use abort, hydraulics_off "
              "or indicate");
  }
  const int frozen = s.plausibility.frozen_ticks;
  if (frozen > 0 && frozen < 10) {
    ctx.error(mark_at(top, {"safety", "plausibility", "frozen_ticks"}),
              "safety.plausibility.frozen_ticks",
              "must be 0 (off) or at least 10, got " + std::to_string(frozen) +
                  ": a few identical readings in a row happen by chance (an LVDT's noise is "
                  "about one ADC step)");
  }
  check_filters(top, rig, ctx);
}

}  // namespace shake::config
