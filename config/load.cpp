#include "config/load.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/read_sections.hpp"
#include "config/validate_rig.hpp"

namespace shake::config {

LoadResult parse_rig_config(const std::string& yaml_text, const std::string& name,
                            KeySchema* schema) {
  LoadResult result;
  YamlContext ctx(name);
  ctx.record_keys(schema);
  YAML::Node top;
  try {
    top = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    ctx.error(e.mark, "", "YAML syntax error: " + e.msg);
    result.errors = ctx.diagnostics();
    return result;
  }
  report_duplicate_keys(ctx, top);
  RigConfig rig;
  rig.source_file = name;
  rig.source_text = yaml_text;
  MapReader reader(ctx, top, "");
  if (reader.valid()) {
    read_rig(reader, rig);
    read_hydraulics(reader, rig.hydraulics);
    read_actuator_model(reader, rig.actuator);
    read_tables(reader, rig.tables);
    read_specimen(reader, rig.specimen);
    read_sensors(reader, rig.sensors);
    read_backend(reader, rig.backend);
    read_servo(reader, rig.servo);
    read_limits(reader, rig.limits);
    read_realtime(reader, rig.realtime);
    read_channels(reader, rig.channels);
    read_identification(reader, rig.identification);
    read_iteration(reader, rig.iteration);
    read_recording(reader, rig.recording);
    read_daemon(reader, rig.daemon);
    read_safety(reader, rig, rig.safety);
    reader.finish();
    // Cross-field checks only mean something once every key was read cleanly.
    if (!ctx.failed()) validate_rig(top, rig, ctx);
  }
  if (ctx.failed()) {
    result.errors = ctx.diagnostics();
  } else {
    result.rig = std::move(rig);
  }
  return result;
}

LoadResult load_rig_config(const std::string& path) {
  const auto refuse = [&](std::string message) {
    LoadResult result;
    result.errors.push_back({path, 0, 0, "", std::move(message)});
    return result;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code cwd_error;
    const auto cwd = std::filesystem::current_path(cwd_error);
    const bool relative = std::filesystem::path(path).is_relative();
    const int why = errno;
    return refuse(std::string("cannot open the file: ") + std::strerror(why) +
                  (relative ? " (relative to the working directory " +
                                  (cwd_error ? std::string("?") : cwd.string()) + ")"
                            : ""));
  }
  // A rig file is a few kB: a FIFO or /dev/zero would never end, a huge file is no rig.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return refuse("not a regular file");
  if (std::filesystem::file_size(path, ec) > kMaxRigFileBytes) {
    return refuse("larger than " + std::to_string(kMaxRigFileBytes) + " bytes: not a rig file");
  }
  std::stringstream text;
  text << in.rdbuf();
  return parse_rig_config(text.str(), path);
}

RigConfig load_rig_config_or_throw(const std::string& path) {
  LoadResult r = load_rig_config(path);
  if (!r.ok()) throw InputError(std::move(r.errors));
  return std::move(*r.rig);
}

}  // namespace shake::config
