// One reader per top-level section of the rig YAML (schema in docs/configuration.md).
#pragma once

#include "config/rig_config.hpp"
#include "config/yaml_reader.hpp"

namespace shake::config {

/// Shorthands of the section readers.
inline constexpr Need kOpt = Need::Optional;
inline constexpr Need kReq = Need::Required;

void read_rig(MapReader& top, RigConfig& rig);
void read_hydraulics(MapReader& top, HydraulicsConfig& h);
void read_actuator_model(MapReader& top, ActuatorModelConfig& a);
void read_tables(MapReader& top, std::vector<TableConfig>& tables);
void read_specimen(MapReader& top, std::optional<SpecimenConfig>& specimen);
void read_sensors(MapReader& top, SensorsConfig& s);
void read_backend(MapReader& top, BackendConfig& b);
void read_servo(MapReader& top, ServoConfig& s);
void read_limits(MapReader& top, LimitsConfig& l);
void read_realtime(MapReader& top, RealtimeConfig& r);
/// After every section its defaults derive from (tables, specimen, hydraulics, limits...).
void read_safety(MapReader& top, const RigConfig& rig, SafetyConfig& s);
void read_channels(MapReader& top, std::vector<ChannelConfig>& channels);
void read_identification(MapReader& top, IdentificationConfig& id);
void read_iteration(MapReader& top, IterationConfig& it);
void read_recording(MapReader& top, RecordingConfig& r);
void read_daemon(MapReader& top, DaemonConfig& d);

/// Each element of the sequence under `key`, as a MapReader with path `key[i]`.
template <class F>
void for_each_item(MapReader& parent, const char* key, Need need, F&& f) {
  const YAML::Node seq = parent.list(key, need);
  if (!seq.IsDefined() || seq.IsNull()) return;
  if (!seq.IsSequence()) {
    parent.context().error(seq.Mark(), parent.path_of(key),
                           std::string("expected a list, got ") + node_kind(seq));
    return;
  }
  for (std::size_t i = 0; i < seq.size(); ++i) {
    MapReader item(parent.context(), seq[i], parent.path_of(key) + "[" + std::to_string(i) + "]");
    f(item, static_cast<int>(i));
    item.finish();
  }
}

/// Runs `f` on the sub-mapping `key` (if present, or reports it missing when required).
template <class F>
void with_section(MapReader& parent, const char* key, Need need, F&& f) {
  const YAML::Node node = parent.section(key, need);
  if (!node.IsDefined() || node.IsNull()) return;
  MapReader section(parent.context(), node, parent.path_of(key));
  if (!section.valid()) return;
  f(section);
  section.finish();
}

}  // namespace shake::config
