#include "config/rig_config.hpp"

namespace shake::config {

const char* dof_name(Dof d) {
  static constexpr const char* kNames[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  return kNames[static_cast<int>(d)];
}

const char* channel_unit(Dof d) {
  return is_rotation(d) ? "rad/s^2" : "g";
}

const char* iteration_method_name(IterationMethod m) {
  switch (m) {
    case IterationMethod::Adaptive:
      return "adaptive";
    case IterationMethod::Traditional:
      return "traditional";
    case IterationMethod::Secant:
      return "secant";
  }
  return "unknown";
}

std::optional<IterationMethod> iteration_method_from_name(std::string_view name) {
  for (IterationMethod m : kIterationMethods) {
    if (name == iteration_method_name(m)) return m;
  }
  return std::nullopt;
}

int RigConfig::actuator_count() const {
  int n = 0;
  for (const auto& t : tables) n += static_cast<int>(t.actuators.size());
  return n;
}

int RigConfig::actuator_index(const std::string& actuator_name) const {
  int index = 0;
  for (const auto& t : tables) {
    for (const auto& a : t.actuators) {
      if (a.name == actuator_name) return index;
      ++index;
    }
  }
  return -1;
}

std::vector<std::string> channel_names(const RigConfig& rig) {
  std::vector<std::string> names;
  names.reserve(rig.channels.size());
  for (const auto& c : rig.channels) names.push_back(c.name);
  return names;
}

std::vector<std::string> actuator_names(const RigConfig& rig) {
  std::vector<std::string> names;
  for (const auto& t : rig.tables)
    for (const auto& a : t.actuators) names.push_back(a.name);
  return names;
}

}  // namespace shake::config
