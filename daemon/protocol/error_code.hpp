// Every error code a reply may carry. The names are a contract: clients and operators' scripts
// match on them.
#pragma once

#include <cstdint>
#include <string>

namespace shake::protocol {

enum class ErrorCode : std::uint8_t {
  // the line itself
  LineTooLong,
  InvalidUtf8,
  MalformedJson,
  NotAnObject,
  // the request against the command table
  UnknownCommand,
  MissingField,
  UnknownField,
  BadField,  ///< wrong type, or not one of the field's choices
  BadValue,  ///< out of range, relative path, unknown signal or setting
  // the request against the daemon
  BadFile,  ///< missing, unreadable (with the peer's rights) or invalid file
  PermissionDenied,
  WrongState,
  Busy,                ///< another job is running (nothing else)
  QueueFull,           ///< the servo thread's mailbox for this kind of change is full: try again
  TooManyStreams,      ///< this connection has its monitor streams open already
  TooManyConnections,  ///< the daemon serves its connections already (then it closes)
  ShuttingDown,
  NoReference,
  NoFrf,
  NoDrive,
  LimitsExceeded,
  // a job that ran and failed
  HydraulicsFailed,
  IdentifyFailed,
  RunEnded,
  ResetFailed,
  JobFailed,
  CampaignDiverged,
  CampaignAborted,
  CampaignFault,
  FrictionUnfit,  ///< `friction`: no actuator's record could be fitted
  Internal,
};

const char* error_code_name(ErrorCode code);

/// A refusal or failure: its code and a message that says what to do.
struct Error {
  ErrorCode code = ErrorCode::Internal;
  std::string message;
};

}  // namespace shake::protocol
