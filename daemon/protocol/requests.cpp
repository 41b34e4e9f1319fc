#include "daemon/protocol/requests.hpp"

namespace shake::protocol {
namespace {

void put(json& j, const char* key, const std::optional<std::string>& v) {
  if (v) j[key] = *v;
}
void put(json& j, const char* key, const std::optional<double>& v) {
  if (v) j[key] = *v;
}
void put(json& j, const char* key, const std::optional<int>& v) {
  if (v) j[key] = *v;
}
void put(json& j, const std::optional<IterationMethod>& m) {
  if (m) j["method"] = method_name(*m);
}

struct ToJson {
  json& j;
  void operator()(const StatusRequest&) const {}
  void operator()(const SubscribeRequest&) const {}
  void operator()(const MonitorRequest& r) const {
    j["signals"] = r.signals;
    put(j, "rate_hz", r.rate_hz);
    put(j, "duration_s", r.duration_s);
  }
  void operator()(const HydraulicsRequest& r) const {
    j["state"] = r.on ? "on" : r.low ? "low" : "off";
  }
  void operator()(const SetRequest& r) const {
    j["path"] = r.path;
    j["value"] = r.value;
  }
  void operator()(const IdentifyRequest& r) const { put(j, "save_frf", r.save_frf); }
  void operator()(const PlayRequest&) const {}
  void operator()(const IterateRequest& r) const {
    j["iterations"] = r.iterations;
    put(j, r.method);
    put(j, "gain", r.gain);
    put(j, "learning_gain", r.learning_gain);
  }
  void operator()(const CampaignRequest& r) const {
    put(j, "reference", r.reference);
    put(j, "channel", r.channel);
    put(j, "frf", r.frf);
    if (r.identify) j["identify"] = true;
    put(j, "save_frf", r.save_frf);
    put(j, r.method);
    put(j, "iterations", r.iterations);
    put(j, "gain", r.gain);
    put(j, "learning_gain", r.learning_gain);
    put(j, "levels", r.levels);
    j["out"] = r.out;
    if (r.resume) j["resume"] = true;
  }
  void operator()(const StopRequest&) const {}
  void operator()(const AbortRequest&) const {}
  void operator()(const ResetRequest& r) const {
    if (r.valve_checked) j["valve_checked"] = true;
  }
  void operator()(const SaveFrfRequest& r) const { j["path"] = r.path; }
  void operator()(const LoadFrfRequest& r) const { j["path"] = r.path; }
  void operator()(const LoadReferenceRequest& r) const {
    j["path"] = r.path;
    put(j, "channel", r.channel);
  }
  void operator()(const ValveRequest& r) const {
    j["actuator"] = r.actuator;
    j["offset"] = r.offset;
    put(j, "seconds", r.seconds);
  }
  void operator()(const FrictionRequest&) const {}
};

}  // namespace

json to_json(const Request& r) {
  json j = {{"cmd", spec_of(command_of(r)).name}};
  std::visit(ToJson{j}, r);
  return j;
}

const char* method_name(IterationMethod m) {
  return config::iteration_method_name(m);
}

std::optional<IterationMethod> method_from_name(const std::string& name) {
  return config::iteration_method_from_name(name);
}

}  // namespace shake::protocol
