// The typed requests: one struct per command, in Command order, made by parse_request() from a
// line that the command table has validated. The daemon core dispatches on the variant; JSON
// stays at the socket.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/rig_config.hpp"
#include "daemon/protocol/command_table.hpp"

namespace shake::protocol {

using json = nlohmann::json;
using config::IterationMethod;

struct StatusRequest {};
struct SubscribeRequest {};
struct MonitorRequest {
  std::vector<std::string> signals;
  std::optional<double> rate_hz;
  std::optional<double> duration_s;
};
struct HydraulicsRequest {
  bool on = false;
  bool low = false;  ///< `low`: the low stage only, servo off (on is false)
};
struct SetRequest {
  std::string path;
  double value = 0;
};
struct IdentifyRequest {
  std::optional<std::string> save_frf;
};
struct PlayRequest {};
struct IterateRequest {
  int iterations = 0;
  std::optional<IterationMethod> method;
  std::optional<double> gain;
  std::optional<double> learning_gain;
};
struct CampaignRequest {
  std::optional<std::string> reference;
  std::optional<std::string> channel;
  std::optional<std::string> frf;
  bool identify = false;
  std::optional<std::string> save_frf;
  std::optional<IterationMethod> method;
  std::optional<int> iterations;
  std::optional<double> gain;
  std::optional<double> learning_gain;
  std::optional<std::string> levels;  ///< as sent, e.g. "0.25,0.5" (checked by the handler)
  std::string out;
  bool resume = false;
};
struct StopRequest {};
struct AbortRequest {};
struct ResetRequest {
  /// A stuck valve cannot be seen with the pressure off: the operator says it was checked.
  bool valve_checked = false;
};
struct SaveFrfRequest {
  std::string path;
};
struct LoadFrfRequest {
  std::string path;
};
struct LoadReferenceRequest {
  std::string path;
  std::optional<std::string> channel;
};
struct ValveRequest {
  std::string actuator;
  double offset = 0;
  std::optional<double> seconds;
};
struct FrictionRequest {};

/// Index i holds the request of Command(i).
using Request =
    std::variant<StatusRequest, SubscribeRequest, MonitorRequest, HydraulicsRequest, SetRequest,
                 IdentifyRequest, PlayRequest, IterateRequest, CampaignRequest, StopRequest,
                 AbortRequest, ResetRequest, SaveFrfRequest, LoadFrfRequest, LoadReferenceRequest,
                 ValveRequest, FrictionRequest>;
static_assert(std::variant_size_v<Request> == kCommandCount);

inline Command command_of(const Request& r) {
  return static_cast<Command>(r.index());
}

/// The request as it goes on the wire (without "id"): what a client sends.
json to_json(const Request& r);

const char* method_name(IterationMethod m);
std::optional<IterationMethod> method_from_name(const std::string& name);

}  // namespace shake::protocol
