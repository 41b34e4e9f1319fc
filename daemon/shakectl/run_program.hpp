// Runs a program and collects what it prints (stdout and stderr together), for shakectl
// commands that call shaketabled's own checks.
#pragma once

#include <string>
#include <vector>

namespace shake::daemon::shakectl {

struct ProgramResult {
  int exit_code = -1;  ///< its exit status; 128 + signal when killed; -1 when it could not run
  std::string output;
};

/// `argv[0]` searched on the PATH unless it holds a '/'. Blocks until the program ends.
ProgramResult run_program(const std::vector<std::string>& argv);

}  // namespace shake::daemon::shakectl
