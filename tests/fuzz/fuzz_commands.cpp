// The daemon's command handlers after parsing: requests that parse but carry hostile values,
// one per line of the input, handed to a real DaemonCore on the simulated bare rig in
// virtual time (its servo, job and file threads running), as a motion user would send them.
// A job a line starts gets two seconds before `abort`; at the end the core shuts down as on
// SIGTERM. Each input gets a fresh rig, so that a finding replays alone.
//
// Invariants: an immediate reply is one JSON object with the id sent, `ok` or an error whose
// code is never `internal` (a handler that throws on a value it should have refused), and
// the sanitizers' reports (a float-to-int cast of `rate_hz: 1e-308`, an overflow) are fatal.
//
// The peer is user nobody's uid, so the daemon's own checks keep file writes to what nobody
// may write; lines naming a path outside the input's own folder or the source tree are not
// sent, so that the fuzzer cannot fill /tmp. `@BOX@` and `@SRC@` in an input stand for
// those two folders (the seeds load the project's reference and FRF files through them).
#include <unistd.h>

#include <spdlog/spdlog.h>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "config/load.hpp"
#include "daemon/core/daemon_core.hpp"
#include "daemon/core/telemetry.hpp"
#include "daemon/lib/socket_server.hpp"
#include "daemon/station/rig_session.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace shake;
using namespace std::chrono_literals;
using nlohmann::json;
namespace fs = std::filesystem;

const fs::path& box() {
  static const fs::path dir =
      fs::temp_directory_path() / ("fuzz-commands-" + std::to_string(getpid()));
  return dir;
}

/// A fresh simulated rig and its daemon core, shut down as on SIGTERM when destroyed.
struct Daemon {
  config::RigConfig rig = [] {
    config::RigConfig r =
        config::load_rig_config_or_throw(SHAKE_SOURCE_DIR "/config/sim-bare.yaml");
    r.daemon.socket_path = (box() / "sock").string();
    r.daemon.socket_group.clear();
    r.daemon.data_dir = (box() / "data").string();
    r.daemon.motion_users = {"fuzz"};
    return r;
  }();
  daemon::RigSession session{rig, true};
  daemon::DaemonCore core{session, rig.daemon.data_dir};
  daemon::SocketServer server{rig.daemon.socket_path, "",
                              [](daemon::ConnectionId, const daemon::PeerCredentials&,
                                 std::string_view) { return std::optional<std::string>(); }};
  daemon::Telemetry telemetry{session, server};
  daemon::PeerCredentials peer;

  Daemon() {
    core.attach(server, telemetry);
    if (!session.start().ok()) fuzz::violated("the simulated rig's servo thread did not start");
    telemetry.start();
    peer.uid = 65534;
    peer.gid = 65534;
    peer.user = "fuzz";
  }
  ~Daemon() {
    core.shutdown();
    telemetry.stop();
    server.stop();
  }

  [[nodiscard]] bool busy() const {
    using protocol::DaemonState;
    const DaemonState s = core.state();
    return s == DaemonState::Pressurising || s == DaemonState::Running ||
           s == DaemonState::Computing || s == DaemonState::Depressurising;
  }
  void settle() {
    for (auto until = std::chrono::steady_clock::now() + 2s; busy();) {
      if (std::chrono::steady_clock::now() > until) {
        (void)core.handle(1, peer, R"({"cmd":"abort"})");
        until = std::chrono::steady_clock::now() + 10s;
      }
      std::this_thread::sleep_for(1ms);
    }
  }

  void send(const std::string& line) {
    const std::optional<std::string> reply = core.handle(1, peer, line);
    core.poll();
    if (!reply) {
      settle();  // a job or a file command: its reply goes to the (absent) connection
      return;
    }
    const json r = json::parse(*reply, nullptr, false);
    if (r.is_discarded() || !r.is_object() || reply->find('\n') != reply->size() - 1) {
      fuzz::violated("a reply that is not one JSON line: " + *reply);
    }
    if (r.contains("error") && r["error"].value("code", "") == "internal") {
      fuzz::violated(line + " -> " + *reply);
    }
    const json sent = json::parse(line, nullptr, false);
    if (!sent.is_discarded() && sent.is_object() && sent.contains("id") && r.contains("id") &&
        r["id"] != sent["id"] && r["id"] != nullptr) {
      fuzz::violated("reply id " + r["id"].dump() + " for id " + sent["id"].dump());
    }
  }
};

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t at = 0; (at = s.find(from, at)) != std::string::npos; at += to.size()) {
    s.replace(at, from.size(), to);
  }
}

/// A path outside the box and the source tree, or one climbing out with "..".
bool names_a_foreign_path(const json& j) {
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s.find("..") != std::string::npos) return true;
    if (s.find('/') == std::string::npos) return false;
    return s.rfind(box().string() + "/", 0) != 0 && s.rfind(SHAKE_SOURCE_DIR "/", 0) != 0;
  }
  if (j.is_structured()) {
    for (const auto& v : j) {
      if (names_a_foreign_path(v)) return true;
    }
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool quiet = [] {  // the daemon's log lines of a million requests say nothing
    spdlog::set_level(spdlog::level::err);
    return true;
  }();
  (void)quiet;
  std::vector<std::string> lines;
  std::string text = fuzz::as_text(data, size);
  replace_all(text, "@BOX@", box().string());
  replace_all(text, "@SRC@", SHAKE_SOURCE_DIR);
  for (std::size_t start = 0; start < text.size() && lines.size() < 8;) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const json j = json::parse(line, nullptr, false);
    // Lines that do not parse are the request fuzzer's; here only requests reach handlers.
    if (j.is_discarded() || !j.is_object() || names_a_foreign_path(j)) continue;
    lines.push_back(line);
  }
  if (lines.empty()) return 0;
  fs::remove_all(box());
  fs::create_directories(box() / "data");
  fs::permissions(box(), fs::perms::all);  // nobody may write here, as in /tmp
  {
    Daemon d;
    for (const auto& line : lines) d.send(line);
    d.settle();
  }
  fs::remove_all(box());
  return 0;
}
