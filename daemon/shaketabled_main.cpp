// shaketabled: the shaking-table control daemon.
#include <cstdio>
#include <string>
#include <vector>

#include "config/account_check.hpp"
#include "config/load.hpp"
#include "config/summary.hpp"
#include "daemon/core/daemon_main.hpp"
#include "daemon/core/exit_marker.hpp"
#include "daemon/options.hpp"
#include "daemon/rt/preflight.hpp"
#include "hal/comedi_loopback.hpp"
#include "hal/comedi_probe.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;  // also: invalid configuration

int check_config(const shake::daemon::Options& options) {
  auto result = shake::config::load_rig_config(options.config_path);
  // What start-up refuses, this refuses too: a named account that does not exist here.
  if (result.ok()) result.errors = shake::config::check_accounts(*result.rig);
  if (!result.errors.empty()) {
    std::fprintf(stderr, "%s: invalid configuration (%zu error(s)):\n", options.config_path.c_str(),
                 result.errors.size());
    for (const auto& e : result.errors) std::fprintf(stderr, "  %s\n", e.str().c_str());
    return kExitUsage;
  }
  std::fputs(shake::config::describe_rig(*result.rig).c_str(), stdout);
  std::printf("configuration OK\n");
  return kExitOk;
}

/// The loader's errors, one per line on stderr; the exit status of an invalid configuration.
int config_errors(const shake::config::LoadResult& result) {
  for (const auto& e : result.errors) std::fprintf(stderr, "  %s\n", e.str().c_str());
  return kExitUsage;
}

/// --probe: the Comedi boards as the rig file maps them, read once; nothing written.
int probe(const shake::daemon::Options& options) {
  const auto result = shake::config::load_rig_config(options.config_path);
  if (!result.ok()) return config_errors(result);
  const auto probed = shake::hal::probe_comedi(*result.rig);
  std::fputs((probed.text + "\n").c_str(), probed.ok ? stdout : stderr);
  return probed.ok ? kExitOk : 1;
}

/// --loopback: each wired output written at test voltages and read back; exit 1 on a failure.
int loopback(const shake::daemon::Options& options) {
  const auto result = shake::config::load_rig_config(options.config_path);
  if (!result.ok()) return config_errors(result);
  const auto tested = shake::hal::run_loopback(*result.rig);
  std::fputs(tested.text.c_str(), tested.ok ? stdout : stderr);
  return tested.ok ? kExitOk : 1;
}

/// --preflight: the machine against the rig's realtime section; exit 1 on a refusal.
int preflight(const shake::daemon::Options& options) {
  namespace rt = shake::daemon::rt;
  const auto result = shake::config::load_rig_config(options.config_path);
  if (!result.ok()) return config_errors(result);
  const rt::PreflightInputs in = rt::preflight_inputs(*result.rig);
  std::printf("preflight of %s: servo %.0f Hz, SCHED_FIFO %d, CPU %d, realtime.require %s\n",
              options.config_path.c_str(), in.fs_hz, in.priority, in.cpu,
              in.require ? "true" : "false");
  std::fflush(stdout);
  auto checks = rt::static_checks(in, rt::SystemFiles{}, rt::ProcessLimits::of_this_process());
  checks.push_back(rt::latency_check(in, rt::measure_latency(in, options.preflight_seconds),
                                     options.preflight_seconds));
  std::fputs(rt::format_preflight(checks).c_str(), stdout);
  return rt::any_refusal(checks) ? 1 : kExitOk;
}

/// --record-exit (ExecStopPost): how the daemon ended, for the next start's previous_exit.
int record_exit(const shake::daemon::Options& options) {
  const auto result = shake::config::load_rig_config(options.config_path);
  if (!result.ok()) return config_errors(result);
  const std::string dir = options.data_dir.value_or(result.rig->daemon.data_dir);
  std::printf("previous exit: %s\n", shake::daemon::record_exit(dir).c_str());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  const auto parsed = shake::daemon::parse_options(args);
  if (parsed.help) {
    std::fputs(shake::daemon::usage().c_str(), stdout);
    return kExitOk;
  }
  if (!parsed.options) {
    std::fprintf(stderr, "shaketabled: %s\n%s", parsed.error.c_str(),
                 shake::daemon::usage().c_str());
    return kExitUsage;
  }
  if (parsed.options->check_config) return check_config(*parsed.options);
  if (parsed.options->probe) return probe(*parsed.options);
  if (parsed.options->preflight) return preflight(*parsed.options);
  if (parsed.options->loopback) return loopback(*parsed.options);
  if (parsed.options->record_exit) return record_exit(*parsed.options);
  return shake::daemon::run_daemon(*parsed.options);
}
