// What every reply has beside its command's fields: the request's id, ok, and the error of a
// refusal or a failure.
#pragma once

#include <optional>
#include <string>
#include <tuple>

#include "daemon/protocol/wire_fields.hpp"

namespace shake::protocol {

/// A reply with nothing beside its envelope (a job that failed before it had anything).
struct NoFields {
  bool operator==(const NoFields&) const = default;
  static constexpr const char* kTypeName = "NoFields";
  static constexpr auto fields() { return std::tuple<>{}; }
};

struct ErrorDetail {
  std::string code{};
  std::string message{};

  bool operator==(const ErrorDetail&) const = default;
  static constexpr const char* kTypeName = "ErrorDetail";
  static constexpr auto fields() {
    using enum Presence;
    return std::tuple{
        field("code", &ErrorDetail::code, Required, "the error code (Error codes, above)"),
        field("message", &ErrorDetail::message, Required, "what happened and what to do")};
  }
};

/// What every reply has, beside its command's fields.
struct ReplyEnvelope {
  json id{};
  bool ok = false;
  std::optional<ErrorDetail> error{};

  bool operator==(const ReplyEnvelope&) const = default;
  static constexpr const char* kTypeName = "ReplyEnvelope";
  static constexpr auto fields() {
    using enum Presence;
    using R = ReplyEnvelope;
    return std::tuple{field("id", &R::id, Required, "the request's id (null when it had none)"),
                      field("ok", &R::ok, Required, "whether it was done"),
                      field("error", &R::error, Optional, "when ok is false")};
  }
};

}  // namespace shake::protocol
