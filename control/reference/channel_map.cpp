#include "control/reference/channel_map.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "config/diagnostic.hpp"
#include "config/yaml_reader.hpp"
#include "control/io/text_file.hpp"
#include "control/reference/record_file.hpp"

namespace shake::control {
namespace {

using config::Diagnostic;
using config::InputError;

Record load_source(const ChannelSource& s) {
  Record r = load_record_channel(s.file, s.column, s.channel);
  r.channel = s.channel;
  r.scale = s.scale;
  r.delay_s = s.delay_s;
  return r;
}

}  // namespace

ChannelSource parse_channel_argument(const std::string& argument) {
  const std::size_t eq = argument.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == argument.size()) {
    throw std::invalid_argument("'" + argument + "': expected CHANNEL=FILE[*SCALE][@DELAY_S]");
  }
  ChannelSource s;
  s.channel = argument.substr(0, eq);
  std::string rest = argument.substr(eq + 1);
  const auto number_after = [&](char mark, double& value) {
    const std::size_t at = rest.rfind(mark);
    if (at == std::string::npos) return;
    if (!parse_double(rest.substr(at + 1), value)) {
      throw std::invalid_argument("'" + argument + "': '" + rest.substr(at + 1) + "' after '" +
                                  mark + "' is not a number");
    }
    rest.erase(at);
  };
  number_after('@', s.delay_s);
  number_after('*', s.scale);
  if (rest == "zero") return s;
  const std::size_t colon = rest.rfind(':');
  if (colon != std::string::npos && holds_channels(rest.substr(0, colon))) {
    s.file = rest.substr(0, colon);
    s.column = rest.substr(colon + 1);
  } else {
    s.file = rest;
  }
  return s;
}

std::vector<ChannelSource> load_channel_map(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(read_text_file(path));
  } catch (const YAML::Exception& e) {
    throw InputError(Diagnostic{path, e.mark.line + 1, e.mark.column + 1, "", e.msg});
  }
  config::YamlContext duplicates(path);
  config::report_duplicate_keys(duplicates, root);
  if (duplicates.failed()) throw InputError(duplicates.diagnostics());
  const auto where = [&](const YAML::Node& n, const std::string& key, const std::string& msg) {
    return InputError(Diagnostic{path, n.Mark().line + 1, n.Mark().column + 1, key, msg});
  };
  const YAML::Node channels = root["channels"];
  if (!channels || !channels.IsMap()) throw where(root, "channels", "expected a map CHANNEL: FILE");
  const auto dir = std::filesystem::path(path).parent_path();
  const auto resolve = [&](const std::string& f) {
    const std::filesystem::path p(f);
    return (p.is_absolute() || dir.empty() ? p : dir / p).string();
  };
  std::vector<ChannelSource> out;
  for (const auto& item : channels) {
    ChannelSource s;
    s.channel = item.first.as<std::string>();
    const YAML::Node v = item.second;
    const std::string key = "channels." + s.channel;
    if (v.IsScalar()) {
      const auto text = v.as<std::string>();
      if (text != "zero") s.file = resolve(text);
    } else if (v.IsMap()) {
      for (const auto& kv : v) {
        const auto k = kv.first.as<std::string>();
        if (k != "file" && k != "column" && k != "scale" && k != "delay_s") {
          throw where(kv.first, key + "." + k, "unknown key (file, column, scale, delay_s)");
        }
      }
      if (!v["file"]) throw where(v, key + ".file", "missing");
      s.file = resolve(v["file"].as<std::string>());
      if (v["column"]) s.column = v["column"].as<std::string>();
      for (const auto* k : {"scale", "delay_s"}) {
        if (!v[k]) continue;
        double value = 0.0;
        if (!parse_double(v[k].as<std::string>(), value)) {
          throw where(v[k], key + "." + k, "'" + v[k].as<std::string>() + "' is not a number");
        }
        (std::string(k) == "scale" ? s.scale : s.delay_s) = value;
      }
    } else {
      throw where(v, key, "expected a file name, 'zero' or {file: ..., scale: ...}");
    }
    out.push_back(std::move(s));
  }
  return out;
}

RecordSet assemble_records(const std::vector<ChannelSource>& sources,
                           const std::vector<std::string>& channels) {
  RecordSet records;
  std::vector<std::size_t> quiet;
  for (const auto& name : channels) {
    const auto it = std::find_if(sources.begin(), sources.end(),
                                 [&](const ChannelSource& s) { return s.channel == name; });
    if (it == sources.end()) {
      throw std::invalid_argument("channel " + name + " has no source (give " + name +
                                  "=FILE, or " + name + "=zero for a quiet channel)");
    }
    if (it->file.empty()) {
      quiet.push_back(records.size());
      Record r;
      r.channel = name;
      r.source = "zero";
      records.push_back(r);
    } else {
      records.push_back(load_source(*it));
    }
  }
  for (const auto& s : sources) {
    if (std::find(channels.begin(), channels.end(), s.channel) == channels.end()) {
      throw std::invalid_argument("'" + s.channel + "' is not a channel of the rig");
    }
  }
  // Quiet channels: zeros as long as the longest loaded record, at its rate.
  double dt = 0.0, span = 0.0;
  for (const auto& r : records) {
    if (r.g.size() == 0) continue;
    const double s = static_cast<double>(r.g.size() - 1) * r.dt_s;
    if (s > span) span = s, dt = r.dt_s;
  }
  if (dt == 0.0) throw std::invalid_argument("every channel is quiet: nothing to play");
  for (const auto i : quiet) {
    records[i].dt_s = dt;
    records[i].g = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(std::llround(span / dt)) + 1);
  }
  return records;
}

RecordSet records_from_csv(const std::string& path, const std::vector<std::string>& channels) {
  std::vector<ChannelSource> sources;
  for (const auto& c : channels) sources.push_back({c, path, c, 1.0, 0.0});
  return assemble_records(sources, channels);
}

}  // namespace shake::control
