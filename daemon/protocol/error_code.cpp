#include "daemon/protocol/error_code.hpp"

namespace shake::protocol {

const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::LineTooLong:
      return "line_too_long";
    case ErrorCode::InvalidUtf8:
      return "invalid_utf8";
    case ErrorCode::MalformedJson:
      return "malformed_json";
    case ErrorCode::NotAnObject:
      return "not_an_object";
    case ErrorCode::UnknownCommand:
      return "unknown_command";
    case ErrorCode::MissingField:
      return "missing_field";
    case ErrorCode::UnknownField:
      return "unknown_field";
    case ErrorCode::BadField:
      return "bad_field";
    case ErrorCode::BadValue:
      return "bad_value";
    case ErrorCode::BadFile:
      return "bad_file";
    case ErrorCode::PermissionDenied:
      return "permission_denied";
    case ErrorCode::WrongState:
      return "wrong_state";
    case ErrorCode::Busy:
      return "busy";
    case ErrorCode::QueueFull:
      return "queue_full";
    case ErrorCode::TooManyStreams:
      return "too_many_streams";
    case ErrorCode::TooManyConnections:
      return "too_many_connections";
    case ErrorCode::ShuttingDown:
      return "shutting_down";
    case ErrorCode::NoReference:
      return "no_reference";
    case ErrorCode::NoFrf:
      return "no_frf";
    case ErrorCode::NoDrive:
      return "no_drive";
    case ErrorCode::LimitsExceeded:
      return "limits_exceeded";
    case ErrorCode::HydraulicsFailed:
      return "hydraulics_failed";
    case ErrorCode::IdentifyFailed:
      return "identify_failed";
    case ErrorCode::RunEnded:
      return "run_ended";
    case ErrorCode::ResetFailed:
      return "reset_failed";
    case ErrorCode::JobFailed:
      return "job_failed";
    case ErrorCode::CampaignDiverged:
      return "campaign_diverged";
    case ErrorCode::CampaignAborted:
      return "campaign_aborted";
    case ErrorCode::CampaignFault:
      return "campaign_fault";
    case ErrorCode::FrictionUnfit:
      return "friction_unfit";
    case ErrorCode::Internal:
      return "internal";
  }
  return "internal";
}

}  // namespace shake::protocol
