// The replies of the file thread's commands: save-frf, load-frf, load-reference.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "daemon/protocol/wire_fields.hpp"

namespace shake::protocol {

struct SaveFrfReply {
  std::string path{};

  bool operator==(const SaveFrfReply&) const = default;
  static constexpr const char* kTypeName = "SaveFrfReply";
  static constexpr auto fields() {
    return std::tuple{field("path", &SaveFrfReply::path, Presence::Required, "the file written")};
  }
};

struct LoadFrfReply {
  std::string path{};
  std::uint64_t lines = 0;
  std::vector<std::string> outputs{};

  bool operator==(const LoadFrfReply&) const = default;
  static constexpr const char* kTypeName = "LoadFrfReply";
  static constexpr auto fields() {
    using enum Presence;
    using R = LoadFrfReply;
    return std::tuple{field("path", &R::path, Required, "the file read"),
                      field("lines", &R::lines, Required, "frequency lines"),
                      field("outputs", &R::outputs, Required, "the channels it maps")};
  }
};

struct LoadReferenceReply {
  std::string source{};
  std::vector<std::string> channels{};
  std::int64_t samples = 0;
  double fs_hz = 0;
  double duration_s = 0;
  std::string conditioned{};

  bool operator==(const LoadReferenceReply&) const = default;
  static constexpr const char* kTypeName = "LoadReferenceReply";
  static constexpr auto fields() {
    using enum Presence;
    using R = LoadReferenceReply;
    return std::tuple{
        field("source", &R::source, Required, "the file read (and the channel of an AT2)"),
        field("channels", &R::channels, Required, "the channels it drives"),
        field("samples", &R::samples, Required, "at fs_hz"),
        field("fs_hz", &R::fs_hz, Required, "the rig's rate"),
        field("duration_s", &R::duration_s, Required, "s"),
        field("conditioned", &R::conditioned, Required,
              "`here` (conditioned on loading) or `already`")};
  }
};

}  // namespace shake::protocol
