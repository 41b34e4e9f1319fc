// The socket server over a real Unix socket: many clients, bad lines, deferred replies.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "daemon/lib/socket_server.hpp"
#include "daemon/protocol/parse_request.hpp"
#include "daemon/protocol/replies.hpp"
#include "support/unix_client.hpp"

namespace shake::daemon {
namespace {

using nlohmann::json;
using protocol::reply_ok;
using shake::test::UnixClient;

class SocketServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("shake-test-" + std::to_string(getpid()) + ".sock"))
                .string();
    server_ = std::make_unique<SocketServer>(
        path_, "",
        [this](ConnectionId id, const PeerCredentials& peer,
               std::string_view line) -> std::optional<std::string> {
          last_peer_ = peer;
          const auto parsed = protocol::parse_request(line);
          if (const auto* e = std::get_if<protocol::Error>(&parsed.result)) {
            return protocol::reply_error(parsed.id, *e);
          }
          const auto& r = std::get<protocol::ParsedRequest>(parsed.result);
          if (r.spec->id == protocol::Command::Play) {  // answered later, from another thread
            std::thread([this, id, rid = r.id] {
              std::this_thread::sleep_for(std::chrono::milliseconds(50));
              server_->send_reply(id, reply_ok(rid, json{{"late", true}}));
            }).detach();
            return std::nullopt;
          }
          return reply_ok(r.id, json{{"cmd", r.spec->name}});
        });
    thread_ = std::thread([this] { server_->run(); });
  }
  void TearDown() override {
    server_->stop();
    thread_.join();
    server_.reset();
  }

  static json ask(UnixClient& c, const std::string& line) {
    EXPECT_TRUE(c.send_line(line));
    const auto reply = c.read_line();
    EXPECT_TRUE(reply.has_value()) << "no reply to " << line;
    return reply ? json::parse(*reply) : json();
  }

  std::string path_;
  std::unique_ptr<SocketServer> server_;
  std::thread thread_;
  PeerCredentials last_peer_;
};

TEST_F(SocketServerTest, SocketIsMode0660) {
  struct stat st {};
  ASSERT_EQ(stat(path_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0660u);
}

TEST_F(SocketServerTest, AnswersEachRequestWithItsIdAndKnowsThePeer) {
  UnixClient c(path_);
  ASSERT_TRUE(c.connected());
  const json reply = ask(c, R"({"id": 42, "cmd": "status"})");
  EXPECT_EQ(reply["id"], 42);
  EXPECT_EQ(reply["ok"], true);
  EXPECT_EQ(last_peer_.uid, getuid());
  EXPECT_EQ(last_peer_.pid, getpid());
}

TEST_F(SocketServerTest, BadLinesGetErrorsAndTheConnectionStaysUp) {
  UnixClient c(path_);
  EXPECT_EQ(ask(c, "this is not json")["error"]["code"], "malformed_json");
  EXPECT_EQ(ask(c, "\xff\xfe{}")["error"]["code"], "invalid_utf8");
  EXPECT_EQ(ask(c, R"({"id":1,"cmd":"fly"})")["error"]["code"], "unknown_command");
  EXPECT_EQ(ask(c, std::string(70 * 1024, 'x'))["error"]["code"], "line_too_long");
  EXPECT_EQ(ask(c, R"({"id":2,"cmd":"status"})")["ok"], true);
}

TEST_F(SocketServerTest, ServesSeveralClientsWhileOneWaitsForADeferredReply) {
  UnixClient slow(path_), fast(path_);
  ASSERT_TRUE(slow.send_line(R"({"id":"s","cmd":"play"})"));
  EXPECT_EQ(ask(fast, R"({"id":"f","cmd":"status"})")["id"], "f");
  const auto late = slow.read_line();
  ASSERT_TRUE(late.has_value());
  EXPECT_EQ(json::parse(*late)["late"], true);
}

TEST_F(SocketServerTest, AHalfClosedClientStillGetsItsDeferredReply) {
  UnixClient c(path_);  // like `echo '{...}' | socat - UNIX-CONNECT:...`
  ASSERT_TRUE(c.send_line(R"({"id":3,"cmd":"play"})"));
  c.shutdown_write();
  const auto reply = c.read_line();
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(json::parse(*reply)["id"], 3);
}

TEST(SocketServer, RefusesAPathThatIsNotASocket) {
  const auto path = std::filesystem::temp_directory_path() / "shake-not-a-socket";
  { std::ofstream(path.string()) << "x"; }
  EXPECT_THROW(SocketServer(path.string(), "", {}), std::runtime_error);
  std::filesystem::remove(path);
}

TEST(SocketServer, UnknownGroupIsNamed) {
  const auto path = std::filesystem::temp_directory_path() / "shake-group.sock";
  try {
    SocketServer s(path.string(), "no-such-group-xyz", {});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-group-xyz"), std::string::npos);
  }
}

}  // namespace
}  // namespace shake::daemon
