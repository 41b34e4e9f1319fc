#include "daemon/core/servo_settings.hpp"

#include <array>
#include <cmath>
#include <sstream>
#include <vector>

#include "config/stroke_check.hpp"

namespace shake::daemon {
namespace {

struct Range {
  double lo;
  double hi;
  bool lo_open;
  [[nodiscard]] bool holds(double v) const { return (lo_open ? v > lo : v >= lo) && v <= hi; }
  [[nodiscard]] std::string str() const {
    std::ostringstream s;
    s << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
    return s.str();
  }
};

std::vector<std::string> split(const std::string& path) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(path);
  while (std::getline(in, part, '.')) parts.push_back(part);
  return parts;
}

double* axis(config::Vec3& v, const std::string& name) {
  if (name == "x") return &v[0];
  if (name == "y") return &v[1];
  if (name == "z") return &v[2];
  return nullptr;
}

double config::DofGains::*gain_field(const std::string& key) {
  if (key == "kp") return &config::DofGains::kp;
  if (key == "kv") return &config::DofGains::kv;
  if (key == "ka") return &config::DofGains::ka;
  if (key == "ff_v") return &config::DofGains::ff_v;
  if (key == "ff_a") return &config::DofGains::ff_a;
  return nullptr;
}

/// The gain, and in `max` what `set` may make of it (servo.gain_max).
double* dof_gain(config::ServoConfig& s, const std::string& dof, const std::string& key,
                 double& max) {
  static constexpr std::array<const char*, 6> kDofs = {"x", "y", "z", "roll", "pitch", "yaw"};
  const auto field = gain_field(key);
  if (field == nullptr) return nullptr;
  for (std::size_t d = 0; d < kDofs.size(); ++d) {
    if (dof != kDofs[d]) continue;
    max = s.gain_max.*field;
    return &(s.gains[d].*field);
  }
  return nullptr;
}

double* pick(Range& out, Range r, double* field) {
  out = r;
  return field;
}

/// The field `path` names, its range, and whether it is a servo setting.
double* locate(config::RigConfig& rig, const std::vector<std::string>& p, Range& range,
               bool& servo) {
  servo = !p.empty() && p[0] == "servo";
  if (p.size() == 4 && servo && p[1] == "gains") {
    double max = 0;
    double* gain = dof_gain(rig.servo, p[2], p[3], max);
    return pick(range, {0, max, false}, gain);
  }
  if (p.size() == 2 && servo) {
    if (p[1] == "force_balance_gain")
      return pick(range, {0, 1, false}, &rig.servo.force_balance_gain);
    if (p[1] == "valve_limit") return pick(range, {0, 1, true}, &rig.servo.valve_limit);
    if (p[1] == "arm_ramp_s") return pick(range, {0, 60, false}, &rig.servo.arm_ramp_s);
    return nullptr;
  }
  // What `friction` measures, fed forward (the loader's range).
  if (p.size() == 3 && servo && p[1] == "friction_compensation" && p[2] == "coulomb_n") {
    return pick(range, {0, 1e5, false}, &rig.servo.friction_compensation.coulomb_n);
  }
  if (p.empty() || p[0] != "limits") return nullptr;
  auto& l = rig.limits;
  if (p.size() == 3) {
    if (p[1] == "displacement_m") return pick(range, {0, 2, true}, axis(l.displacement_m, p[2]));
    if (p[1] == "velocity_mps") return pick(range, {0, 10, true}, axis(l.velocity_mps, p[2]));
    if (p[1] == "acceleration_g") return pick(range, {0, 50, true}, axis(l.acceleration_g, p[2]));
  }
  if (p.size() == 2 && p[1] == "rotation_rad") return pick(range, {0, 1, true}, &l.rotation_rad);
  if (p.size() == 2 && p[1] == "valve_command") return pick(range, {0, 1, true}, &l.valve_command);
  return nullptr;
}

}  // namespace

SettingChange apply_setting(config::RigConfig& rig, const std::string& path, double value) {
  SettingChange change;
  Range range{0, 0, false};
  double* field = locate(rig, split(path), range, change.servo);
  if (field == nullptr) {
    change.error = "unknown setting '" + path +
                   "': servo.gains.<dof>.<kp|kv|ka|ff_v|ff_a>, servo.force_balance_gain, "
                   "servo.valve_limit, servo.arm_ramp_s, servo.friction_compensation.coulomb_n, "
                   "limits.<displacement_m|velocity_mps|"
                   "acceleration_g>.<x|y|z>, limits.rotation_rad, limits.valve_command";
    return change;
  }
  if (!std::isfinite(value) || !range.holds(value)) {
    std::ostringstream s;
    s << path << " must be in " << range.str() << ", got " << value;
    if (split(path).size() == 4) s << " (servo.gain_max of the configuration)";
    change.error = s.str();
    return change;
  }
  change.old_value = *field;
  *field = value;
  // The loader's cross-check, for a displacement limit set at run time: a drive within the
  // limits must never reach an end stop.
  if (const auto conflicts = config::stroke_conflicts(rig); !conflicts.empty()) {
    *field = change.old_value;
    const auto& c = conflicts.front();
    std::ostringstream s;
    s << path << " = " << value << " m would let a drive move "
      << rig.tables[static_cast<std::size_t>(c.table)]
             .actuators[static_cast<std::size_t>(c.actuator)]
             .name
      << " " << c.limit_m << " m, beyond its half stroke of " << c.half_stroke_m << " m";
    change.error = s.str();
  }
  return change;
}

}  // namespace shake::daemon
