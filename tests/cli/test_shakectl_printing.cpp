// What shakectl prints of a daemon's reply, against a stand-in daemon: one Unix socket that
// answers the request line with a reply the real daemon gives (its fields as
// daemon/core/immediate_commands.cpp writes them). Numbers come with the digits they carry,
// in one unit each; what is loaded in words, not as the reply's JSON.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <thread>

#include "run_process.hpp"

namespace shakectl_printing_test {
namespace {

/// Accepts one connection, reads the request line, writes `reply` and a newline.
class OneReplyDaemon {
 public:
  OneReplyDaemon(std::string path, std::string reply) : path_(std::move(path)) {
    std::filesystem::remove(path_);
    fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(fd_, 1) != 0) {
      ADD_FAILURE() << "cannot listen on " << path_;
      return;
    }
    thread_ = std::thread([this, reply = std::move(reply)] {
      const int c = ::accept(fd_, nullptr, nullptr);
      if (c < 0) return;
      std::string request;
      char ch = 0;
      while (::read(c, &ch, 1) == 1 && ch != '\n') request += ch;
      std::string line = reply;  // one line, as the daemon writes it
      for (char& k : line) k = k == '\n' ? ' ' : k;
      line += '\n';
      (void)!::write(c, line.data(), line.size());
      ::close(c);
    });
  }
  ~OneReplyDaemon() {
    if (thread_.joinable()) thread_.join();
    ::close(fd_);
    std::filesystem::remove(path_);
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::thread thread_;
};

std::string socket_path(const char* name) {
  return (std::filesystem::temp_directory_path() / name).string();
}

TEST(ShakectlPrinting, StatusSaysWhatIsLoadedInWordsWithItsUnits) {
  const std::string path = socket_path("shakectl_status.sock");
  const OneReplyDaemon daemon(
      path,
      R"({"id": 1, "ok": true, "state": "idle", "hydraulics": "on", "supply_pressure_mpa": 20.9999,
        "servo_mode": "displacement", "job": null, "fault": null, "run": null,
        "time_s": 12.3456789, "tick": 12345, "virtual_time": true,
        "loop": {"ticks": 12345, "missed": 0, "wakeup_us": {"min": 1.0, "avg": 2.5,
                 "p99": 9.0, "max": 12.345678901}},
        "reference": {"source": "ref.csv", "samples": 20001, "duration_s": 20.001},
        "frf": {"source": "identified", "lines": 2049}, "drive": null})");
  const auto r = shake::test::run_process(std::string(SHAKECTL) + " --socket " + path + " status");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("supply 21.00 MPa"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rig time:    12.346 s (tick 12345), virtual time"), std::string::npos)
      << r.output;
  // Before: "wake-up max 12.345678901 us" and the reply's JSON for what is loaded.
  EXPECT_NE(r.output.find("wake-up max 12.3 us"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("reference:   ref.csv, 20001 samples (20.001 s)"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("frf:         identified, 2049 lines"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("drive:       none"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('{'), std::string::npos) << "no JSON in the human view\n" << r.output;
}

TEST(ShakectlPrinting, AReplysNumbersCarryTheirDigitsNotJsons) {
  const std::string path = socket_path("shakectl_reply.sock");
  const OneReplyDaemon daemon(
      path,
      R"({"id": 1, "ok": true, "duration_s": 20.000000000000004, "peak_g": 0.30000000000000004,
                "samples": 20001, "source": "ref.csv"})");
  const auto r = shake::test::run_process(std::string(SHAKECTL) + " --socket " + path +
                                          " load-reference ref.csv");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("duration_s=20  peak_g=0.3  samples=20001  source=ref.csv"),
            std::string::npos)
      << r.output;
}

TEST(ShakectlPrinting, AReplyWithoutAFieldItPrintsFromIsRefusedNamingTheField) {
  // shakectl reads the replies it prints through the protocol's types: a daemon that renamed a
  // field gets a message naming it, not a crash or a line of zeros.
  const std::string path = socket_path("shakectl_missing.sock");
  const OneReplyDaemon daemon(
      path, R"({"id": 1, "ok": true, "hydraulics": "off", "supply_pressure_mpa": 0.0,
               "servo_mode": "off", "job": null, "fault": null, "run": null, "time_s": 1.0,
               "tick": 1000, "virtual_time": true, "loop": {"ticks": 1000, "missed": 0,
               "wakeup_us": {"min": 1.0, "avg": 2.0, "p99": 3.0, "max": 4.0}},
               "reference": null, "frf": null, "drive": null, "daemon_state": "idle"})");
  const auto r = shake::test::run_process(std::string(SHAKECTL) + " --socket " + path + " status");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("missing field 'state'"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace shakectl_printing_test
