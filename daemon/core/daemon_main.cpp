#include "daemon/core/daemon_main.hpp"

#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <memory>
#include <thread>

#include "config/account_check.hpp"
#include "config/load.hpp"
#include "config/rig_config.hpp"
#include "daemon/core/daemon_core.hpp"
#include "daemon/core/exit_marker.hpp"
#include "daemon/core/logging.hpp"
#include "daemon/core/supervisor.hpp"
#include "daemon/core/telemetry.hpp"
#include "daemon/jobs/run_files.hpp"
#include "daemon/lib/instance_lock.hpp"
#include "daemon/lib/socket_server.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::daemon {
namespace {

SocketLimits socket_limits(const config::DaemonConfig& d) {
  SocketLimits l;
  l.max_connections = static_cast<std::size_t>(d.max_connections);
  l.max_per_user = static_cast<std::size_t>(d.max_connections_per_user);
  l.first_line_timeout =
      std::chrono::milliseconds(static_cast<long>(std::lround(d.first_request_timeout_s * 1e3)));
  return l;
}

/// A place the daemon could not use, with the option that picks another (a newcomer running the
/// shipped config as a user meets /run/shaketabled first).
[[noreturn]] void rethrow_with_option(const std::exception& e, const char* option,
                                      const std::string& place) {
  throw std::runtime_error(std::string(e.what()) + " (" + option + " picks another place than " +
                           place + ")");
}

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitConfig = 2;

}  // namespace

int run_daemon(const Options& options) {
  setup_logging(options.log_level);
  const auto loaded = config::load_rig_config(options.config_path);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) spdlog::error("{}", e.str());
    spdlog::error("{}: invalid configuration", options.config_path);
    return kExitConfig;
  }
  const auto accounts = config::check_accounts(*loaded.rig);
  if (!accounts.empty()) {
    for (const auto& e : accounts) spdlog::error("{}", e.str());
    spdlog::error("{}: invalid configuration", options.config_path);
    return kExitConfig;
  }
  config::RigConfig rig = *loaded.rig;
  if (options.socket_path) rig.daemon.socket_path = *options.socket_path;
  if (options.data_dir) rig.daemon.data_dir = *options.data_dir;
  try {
    // Before the session opens a board: a second daemon on the same socket changes nothing.
    const InstanceLock instance = [&] {
      try {
        return InstanceLock(rig.daemon.socket_path);
      } catch (const std::runtime_error& e) {
        if (std::string(e.what()).rfind("another shaketabled", 0) == 0) throw;
        rethrow_with_option(e, "--socket PATH", rig.daemon.socket_path);
      }
    }();
    const std::string previous_exit = read_previous_exit(rig.daemon.data_dir);
    const int signal_fd = block_termination_signals();  // before any thread starts
    RigSession session(rig, options.virtual_time);
    DaemonCore core(session, rig.daemon.data_dir);
    core.set_previous_exit(previous_exit);
    const auto make_server = [&] {
      try {
        return std::make_unique<SocketServer>(
            rig.daemon.socket_path, rig.daemon.socket_group,
            [&core](ConnectionId c, const PeerCredentials& p, std::string_view line) {
              return core.handle(c, p, line);
            },
            [&core](ConnectionId c) { core.on_close(c); }, socket_limits(rig.daemon));
      } catch (const std::system_error& e) {
        rethrow_with_option(e, "--socket PATH", rig.daemon.socket_path);
      }
    };
    const std::unique_ptr<SocketServer> server_holder = make_server();
    SocketServer& server = *server_holder;
    Telemetry telemetry(session, server);
    core.attach(server, telemetry);

    const rt::RtReport report = session.start();
    rt::log_report(report);
    if (!report.ok()) {
      spdlog::error("servo thread not started: {}", report.refusal);
      return kExitFailure;  // the server's destructor removes the socket; no folder was made
    }
    // Only a start that succeeded makes the data folder (a refused one leaves nothing behind).
    try {
      std::filesystem::create_directories(rig.daemon.data_dir);
    } catch (const std::filesystem::filesystem_error& e) {
      rethrow_with_option(e, "--data-dir DIR", rig.daemon.data_dir);
    }
    // The key of the seals on run files (control/io/file_seal.hpp), before any job writes one.
    use_file_seal(control::FileSeal::load_or_create(
        (std::filesystem::path(rig.daemon.data_dir) / ".file-seal-key").string()));
    if (!write_exit_marker(rig.daemon.data_dir, "running pid " + std::to_string(getpid()))) {
      spdlog::warn("cannot write {}/{}: the next start will not know how this one ended",
                   rig.daemon.data_dir, kExitMarkerFile);
    }
    if (previous_exit == "clean") {
      spdlog::info("previous exit: clean");
    } else {
      spdlog::warn(
          "previous exit: {}; started with hydraulics off and the servo off: pressure needs an "
          "operator's `hydraulics on`",
          previous_exit);
    }
    telemetry.start();
    std::thread socket_thread([&server] { server.run(); });
    spdlog::info("shaketabled: rig '{}', {} backend{}, socket {}, data {}", rig.name,
                 rig.backend.kind == config::BackendKind::Sim ? "simulated" : "Comedi",
                 options.virtual_time ? " in virtual time" : "", rig.daemon.socket_path,
                 rig.daemon.data_dir);
    sd_notify(
        0, ("READY=1\nSTATUS=servo thread running; hydraulics off; previous exit: " + previous_exit)
               .c_str());

    Supervisor supervisor(signal_fd, session, core);
    const int signo = supervisor.run();
    spdlog::info("{}: shutting down (runs ramp down, valves to null, hydraulics off)",
                 signo == SIGINT ? "SIGINT" : "SIGTERM");
    sd_notify(0, "STOPPING=1");
    core.shutdown();
    // Streams end in order: subscribers get the last state, every monitor its last samples and
    // monitor_end, then the socket thread sends what is queued (complete lines) and closes.
    core.poll();
    telemetry.stop();
    spdlog::info(
        "servo thread stopped: valves at null (last |valve command| max {:.6f}), "
        "hydraulics off, {} sample records ({} dropped)",
        telemetry.last_max_valve(), telemetry.records(), telemetry.gaps());
    server.stop();
    socket_thread.join();
    close(signal_fd);
    write_exit_marker(rig.daemon.data_dir, "clean");
    spdlog::info("shaketabled stopped");
    return kExitOk;
  } catch (const std::exception& e) {
    spdlog::error("shaketabled: {}", e.what());
    return kExitFailure;
  }
}

}  // namespace shake::daemon
