// The previous-exit marker: what systemd's ExecStopPost variables mean, and the marker's
// round trip through a data folder.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "daemon/core/exit_marker.hpp"

namespace shake::daemon::exit_marker_test {
namespace {

namespace fs = std::filesystem;

TEST(ExitMarker, SystemdsVariablesSayWatchdogCrashOrTheSignal) {
  EXPECT_EQ(exit_from_systemd("watchdog", "killed", "ABRT"), "watchdog");
  EXPECT_EQ(exit_from_systemd("core-dump", "dumped", "SEGV"), "crash");
  EXPECT_EQ(exit_from_systemd("signal", "killed", "KILL"), "signal KILL");
  EXPECT_EQ(exit_from_systemd("exit-code", "exited", "1"), "crash");
  EXPECT_EQ(exit_from_systemd("success", "exited", "0"), "") << "nothing to add to clean";
  EXPECT_EQ(exit_from_systemd(nullptr, nullptr, nullptr), "") << "not under systemd";
}

TEST(ExitMarker, RunningReadsUnknownAndTheHookFillsIn) {
  const fs::path dir = fs::temp_directory_path() / ("shake-exit-" + std::to_string(getpid()));
  fs::create_directories(dir);
  EXPECT_EQ(read_previous_exit(dir.string()), "unknown") << "no marker yet";
  ASSERT_TRUE(write_exit_marker(dir.string(), "running pid 42"));
  EXPECT_EQ(read_previous_exit(dir.string()), "unknown") << "died, nobody said how";
  setenv("SERVICE_RESULT", "signal", 1);
  setenv("EXIT_CODE", "killed", 1);
  setenv("EXIT_STATUS", "TERM", 1);
  EXPECT_EQ(record_exit(dir.string()), "signal TERM");
  ASSERT_TRUE(write_exit_marker(dir.string(), "clean"));
  EXPECT_EQ(record_exit(dir.string()), "clean") << "an orderly exit is not overwritten";
  unsetenv("SERVICE_RESULT");
  unsetenv("EXIT_CODE");
  unsetenv("EXIT_STATUS");
  std::ofstream(dir / kExitMarkerFile) << "garbage\n";
  EXPECT_EQ(read_previous_exit(dir.string()), "unknown");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shake::daemon::exit_marker_test
