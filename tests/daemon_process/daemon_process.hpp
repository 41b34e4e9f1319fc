// A real shaketabled for a test: simulated bare tables in virtual time, a temporary folder
// holding its configuration, socket, data and log. Stopped with SIGTERM at the end (a test
// that kills it otherwise says so).
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/run_process.hpp"
#include "support/unix_client.hpp"

namespace shake::test {

namespace fs = std::filesystem;
using nlohmann::json;

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The shipped bare rig without its socket group (the test machine need not have the group
/// `shaketable`); `extra_daemon_lines` replace its motion_users/motion_groups.
inline std::string test_rig_text(const std::string& extra_daemon_lines = "") {
  std::string text = read_file(fs::path(SHAKE_SOURCE_DIR) / "config" / "sim-bare.yaml");
  std::istringstream in(text);
  std::string out, line;
  while (std::getline(in, line)) {
    if (line.find("socket_group:") != std::string::npos) continue;
    if (!extra_daemon_lines.empty() && (line.find("motion_users:") != std::string::npos ||
                                        line.find("motion_groups:") != std::string::npos)) {
      continue;
    }
    out += line + "\n";
    if (line.rfind("daemon:", 0) == 0) out += extra_daemon_lines;
  }
  return out;
}

/// The bare rig with `from` replaced by `to` (a key of the shipped file).
inline std::string rig_with(std::string rig, const std::string& from, const std::string& to) {
  const auto at = rig.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) rig.replace(at, from.size(), to);
  return rig;
}

/// A temporary folder for a test, removed at the end (kept with SHAKE_KEEP_TEST_DIRS).
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/shake-test-XXXXXX";
    path_ = mkdtemp(tmpl);
  }
  ~TempDir() {
    if (std::getenv("SHAKE_KEEP_TEST_DIRS") == nullptr) fs::remove_all(path_);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

class DaemonProcess {
 public:
  struct Launch {
    bool virtual_time = true;
    std::vector<std::pair<std::string, std::string>> env;  ///< set in the daemon only
    /// A command the daemon runs under, e.g. setpriv as another user (empty: none).
    std::vector<std::string> wrapper;
    /// The owner the test folder is given before the daemon starts (-1: the test's).
    uid_t folder_owner = static_cast<uid_t>(-1);
    gid_t folder_group = static_cast<gid_t>(-1);
  };

  explicit DaemonProcess(const std::string& rig_text = test_rig_text())
      : DaemonProcess(rig_text, Launch{}) {}
  DaemonProcess(const std::string& rig_text, Launch launch) : launch_(std::move(launch)) {
    char tmpl[] = "/tmp/shake-daemon-XXXXXX";
    dir_ = mkdtemp(tmpl);
    chmod(dir_.c_str(), 0755);
    std::ofstream(dir_ / "rig.yaml") << rig_text;
    if (launch_.folder_owner != static_cast<uid_t>(-1)) {
      EXPECT_EQ(chown(dir_.c_str(), launch_.folder_owner, launch_.folder_group), 0);
    }
    start();
  }
  ~DaemonProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (std::getenv("SHAKE_KEEP_TEST_DIRS") == nullptr) fs::remove_all(dir_);
  }
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  /// Starts (again) on the same folder; waits until the socket accepts connections.
  void start() {
    pid_ = fork();
    if (pid_ == 0) {
      const int log = open((dir_ / "daemon.log").c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      dup2(log, 1);
      dup2(log, 2);
      for (const auto& [key, value] : launch_.env) setenv(key.c_str(), value.c_str(), 1);
      const std::string rig_file = (dir_ / "rig.yaml").string(), sock = socket(),
                        data = (dir_ / "data").string();
      std::vector<const char*> argv;
      for (const std::string& w : launch_.wrapper) argv.push_back(w.c_str());
      for (const char* a : {SHAKETABLED, "--config", rig_file.c_str(), "--socket", sock.c_str(),
                            "--data-dir", data.c_str()}) {
        argv.push_back(a);
      }
      if (launch_.virtual_time) argv.push_back("--virtual-time");
      argv.push_back(nullptr);
      execvp(argv[0], const_cast<char* const*>(argv.data()));
      _exit(127);
    }
    for (int i = 0; i < 200; ++i) {
      UnixClient probe(socket());
      if (probe.connected()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
  }

  /// Sends `signal` and waits for the exit (up to `timeout`); the exit status, or -1.
  int stop(int signal = SIGTERM, std::chrono::seconds timeout = std::chrono::seconds(30)) {
    if (pid_ <= 0) return -1;
    kill(pid_, signal);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        if (WIFEXITED(status)) return WEXITSTATUS(status);
        return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }

  [[nodiscard]] const fs::path& dir() const { return dir_; }
  [[nodiscard]] std::string socket() const { return (dir_ / "s.sock").string(); }
  [[nodiscard]] std::string rig() const { return (dir_ / "rig.yaml").string(); }
  [[nodiscard]] std::string log() const { return read_file(dir_ / "daemon.log"); }
  [[nodiscard]] pid_t pid() const { return pid_; }

  /// `shakectl --socket ... ARGS`, run in the test folder.
  [[nodiscard]] ProcessResult ctl(const std::string& args) const {
    return run_process("cd " + dir_.string() + " && " + SHAKECTL + " --socket " + socket() + " " +
                       args);
  }
  /// A short synthetic reference (`seconds` of strong motion) in the test folder.
  std::string make_reference(double seconds = 3.0) const {
    const std::string out = (dir_ / "ref.csv").string();
    run_process(std::string(SHAKECTL) + " reference build --config " + rig() +
                " --synthetic --duration-s " + std::to_string(seconds) + " --out " + out);
    return out;
  }

 private:
  Launch launch_;
  fs::path dir_;
  pid_t pid_ = -1;
};

/// Sends a request and returns its reply (events on the connection are passed to `on_event`).
template <class OnEvent>
inline json request(UnixClient& c, const json& r, OnEvent on_event,
                    std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  c.send_line(r.dump());
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto line = c.read_line(std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()));
    if (!line) break;
    json j = json::parse(*line);
    if (j.contains("event")) {
      on_event(j);
      continue;
    }
    return j;
  }
  return json{{"ok", false}, {"error", {{"code", "test_timeout"}, {"message", r.dump()}}}};
}

inline json request(UnixClient& c, const json& r,
                    std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  return request(
      c, r, [](const json&) {}, timeout);
}

/// Reads events until `pred(event)` holds (true) or the time is up (false).
template <class Pred>
inline bool wait_event(UnixClient& c, Pred pred,
                       std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto line = c.read_line(std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()));
    if (!line) return false;
    const json j = json::parse(*line);
    if (j.contains("event") && pred(j)) return true;
  }
  return false;
}

inline std::string error_code(const json& reply) {
  return reply.contains("error") ? reply["error"].value("code", "") : "";
}
inline std::string error_message(const json& reply) {
  return reply.contains("error") ? reply["error"].value("message", "") : "";
}

}  // namespace shake::test
