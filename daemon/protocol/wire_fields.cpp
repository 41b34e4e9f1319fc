#include "daemon/protocol/wire_fields.hpp"

namespace shake::protocol {

const char* presence_name(Presence p) {
  switch (p) {
    case Presence::Required:
      return "required";
    case Presence::Always:
      return "always";
    case Presence::Optional:
      return "optional";
    case Presence::Nullable:
      return "nullable";
  }
  return "?";
}

WireError::WireError(std::string path, std::string problem, bool is_missing)
    : path_(std::move(path)), problem_(std::move(problem)), missing_(is_missing) {
  compose();
}

WireError WireError::missing(std::string field) {
  return {std::move(field), "", true};
}

WireError WireError::wrong(std::string problem) {
  return {"", std::move(problem), false};
}

void WireError::nest_in(std::string_view outer) {
  if (path_.empty() || path_.front() == '[') {
    path_ = std::string(outer) + path_;
  } else {
    path_ = std::string(outer) + "." + path_;
  }
  compose();
}

void WireError::compose() {
  if (missing_) {
    what_ = "missing field '" + path_ + "'";
  } else if (path_.empty()) {
    what_ = problem_;
  } else {
    what_ = "field '" + path_ + "': " + problem_;
  }
}

namespace wire_detail {

void wrong_type(const char* expected, const json& got) {
  throw WireError::wrong(std::string("expected ") + expected + ", got " + got.type_name());
}

}  // namespace wire_detail

}  // namespace shake::protocol
