// Command line of shaketabled.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace shake::daemon {

struct Options {
  std::string config_path;
  std::optional<std::string> socket_path;  ///< overrides daemon.socket_path
  std::optional<std::string> data_dir;     ///< overrides daemon.data_dir
  bool virtual_time = false;
  bool check_config = false;
  bool probe = false;        ///< --probe: describe the Comedi boards and read every input once
  bool loopback = false;     ///< --loopback: each wired output written and read back, pump off
  bool record_exit = false;  ///< --record-exit: systemd's ExecStopPost, see exit_marker.hpp
  bool preflight = false;    ///< --preflight: whether this machine runs the loop on time
  double preflight_seconds = 2.0;  ///< --preflight-seconds: the latency measurement's length
  std::string log_level = "info";
};

struct ParsedOptions {
  std::optional<Options> options;
  std::string error;  ///< set when the command line is wrong
  bool help = false;
};

ParsedOptions parse_options(const std::vector<std::string>& args);
std::string usage();

}  // namespace shake::daemon
