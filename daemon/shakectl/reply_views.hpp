// How shakectl shows a daemon's reply to a person. The commands with a view of their own
// (status, valve, campaign and iterate, identify, and a campaign's error) read the reply as
// its protocol type (daemon/protocol/reply_types.hpp); the others are listed field by field as
// they came, a newer daemon's added fields too.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "daemon/protocol/reply_envelope.hpp"

namespace shake::daemon::shakectl {

/// An ok reply to `cmd`, on stdout. Throws protocol::WireError when it does not fit its type.
void print_reply(const std::string& cmd, const nlohmann::json& reply);
/// A refusal or failure, on stderr (a campaign's folder and warnings with it).
void print_error_reply(const nlohmann::json& reply, const protocol::ErrorDetail& error);

}  // namespace shake::daemon::shakectl
