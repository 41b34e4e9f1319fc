// `shaketabled --config FILE --preflight`: every check with its level on this machine, the
// plain answer on a kernel without PREEMPT_RT, and the exit status (1 only on a refusal).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "run_process.hpp"

namespace preflight_cli_test {
namespace {

using shake::test::run_process;

bool this_kernel_is_preempt_rt() {
  std::ifstream in("/sys/kernel/realtime");
  int flag = 0;
  return (in >> flag) && flag == 1;
}

std::string preflight(const std::string& config) {
  return std::string(SHAKETABLED) + " --config " + SHAKE_SOURCE_DIR "/config/" + config +
         " --preflight --preflight-seconds 0.3 2>&1";
}

TEST(PreflightCli, TheSimulatedRigIsCheckedLineByLineAndSaysWhatThisKernelIs) {
  const auto r = run_process(preflight("sim.yaml"));
  for (const char* check : {"kernel", "servo CPU", "memory lock", "RT priority", "DAQ interrupt",
                            "CPU frequency", "latency"}) {
    EXPECT_NE(r.output.find("\n  " + std::string(check) + " "), std::string::npos) << check << "\n"
                                                                                   << r.output;
  }
  EXPECT_NE(r.output.find("preflight of "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("DAQ interrupt  n/a      simulated backend: no board"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("wake-up lateness over 0.3 s at 1000 Hz"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\nresult: "), std::string::npos) << r.output;
  if (this_kernel_is_preempt_rt()) {
    EXPECT_NE(r.output.find("  kernel         ok       PREEMPT_RT ("), std::string::npos);
  } else {
    // realtime.require is false in sim.yaml: a warning, said plainly.
    EXPECT_NE(r.output.find("  kernel         warning  not a PREEMPT_RT kernel ("),
              std::string::npos)
        << r.output;
  }
  // The exit status follows the refusals the report counts.
  const bool refused = r.output.find("result: 0 refusal(s)") == std::string::npos;
  EXPECT_EQ(r.exit_code, refused ? 1 : 0) << r.output;
}

// comedi-example.yaml sets realtime.require: on a kernel without PREEMPT_RT that is a refusal
// and exit 1, on a PREEMPT_RT kernel the kernel check passes and the status follows the rest.
TEST(PreflightCli, ARealRigThatRequiresRealTimeRefusesAKernelWithoutPreemptRt) {
  const auto r = run_process(preflight("comedi-example.yaml"));
  EXPECT_NE(r.output.find("realtime.require true"), std::string::npos) << r.output;
  if (this_kernel_is_preempt_rt()) {
    EXPECT_NE(r.output.find("  kernel         ok       PREEMPT_RT ("), std::string::npos)
        << r.output;
    const bool refused = r.output.find("result: 0 refusal(s)") == std::string::npos;
    EXPECT_EQ(r.exit_code, refused ? 1 : 0) << r.output;
  } else {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("  kernel         refusal  not a PREEMPT_RT kernel ("),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("fix: boot a PREEMPT_RT kernel"), std::string::npos) << r.output;
  }
  // The board's devices are named, present here or not.
  EXPECT_NE(r.output.find("DAQ interrupt"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/dev/comedi0"), std::string::npos) << r.output;
}

TEST(PreflightCli, AMeasurementLengthOutOfRangeIsNamed) {
  const auto r = run_process(std::string(SHAKETABLED) + " --config " + SHAKE_SOURCE_DIR +
                             "/config/sim.yaml --preflight --preflight-seconds 0 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--preflight-seconds must be 0.1 to 600 s, not '0'"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("wake-up lateness"), std::string::npos) << "nothing was measured";
}

TEST(PreflightCli, ABadConfigurationIsNamedAndNothingIsMeasured) {
  const auto r =
      run_process(std::string(SHAKETABLED) + " --config /nonexistent/rig.yaml --preflight 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/rig.yaml"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("latency"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace preflight_cli_test
