// The socket server over a real Unix socket: many clients, bad lines, deferred replies, and
// the limits that keep a client from growing the daemon or holding up the others.
#include <grp.h>
#include <gtest/gtest.h>
#include <pwd.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>

#include "daemon/lib/socket_server.hpp"
#include "daemon/protocol/parse_request.hpp"
#include "daemon/protocol/replies.hpp"
#include "support/as_nobody.hpp"
#include "support/unix_client.hpp"

namespace shake::daemon::socket_server_test {
namespace {

using nlohmann::json;
using protocol::reply_ok;
using shake::test::UnixClient;

/// The stand-in handler's replies: the command's name, or that it came late.
struct CmdReply {
  std::string cmd;
  static constexpr const char* kTypeName = "CmdReply";
  static constexpr auto fields() {
    return std::tuple{protocol::field("cmd", &CmdReply::cmd, protocol::Presence::Required, "")};
  }
};
struct LateReply {
  bool late = true;
  static constexpr const char* kTypeName = "LateReply";
  static constexpr auto fields() {
    return std::tuple{protocol::field("late", &LateReply::late, protocol::Presence::Required, "")};
  }
};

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
          last_id_ = id;
          const auto parsed = protocol::parse_request(line);
          if (const auto* e = std::get_if<protocol::Error>(&parsed.result)) {
            return protocol::reply_error(parsed.id, *e);
          }
          const auto& r = std::get<protocol::ParsedRequest>(parsed.result);
          if (r.spec->id == protocol::Command::Play) {  // answered later, from another thread
            std::thread([this, id, rid = r.id] {
              std::this_thread::sleep_for(std::chrono::milliseconds(50));
              server_->send_reply(id, reply_ok(rid, LateReply{}));
            }).detach();
            return std::nullopt;
          }
          return reply_ok(r.id, CmdReply{r.spec->name});
        });
    thread_ = std::thread([this] { server_->run(); });
  }
  void TearDown() override {
    if (server_) server_->stop();
    if (thread_.joinable()) thread_.join();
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
  std::atomic<ConnectionId> last_id_{0};
};

/// `n` lines of `bytes` bytes each (the newline included), all 'e' but for a sequence number.
std::string numbered_line(std::size_t i, std::size_t bytes) {
  std::string line = std::to_string(i) + " ";
  line.resize(bytes - 1, 'e');
  return line + "\n";
}

TEST_F(SocketServerTest, WithoutAGroupTheSocketIsItsOwnersOnly) {
  struct stat st {};
  ASSERT_EQ(stat(path_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
}

TEST(SocketServerGroup, WithAGroupTheSocketIsMode0660AndThatGroups) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("shake-group-" + std::to_string(getpid()) + ".sock");
  const group* g = getgrgid(getgid());
  ASSERT_NE(g, nullptr);
  {
    SocketServer server(path.string(), g->gr_name,
                        [](ConnectionId, const PeerCredentials&, std::string_view) {
                          return std::optional<std::string>{};
                        });
    struct stat st {};
    ASSERT_EQ(stat(path.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0660u);
    EXPECT_EQ(st.st_gid, getgid());
  }
  EXPECT_FALSE(std::filesystem::exists(path)) << "the destructor removes the socket";
}

TEST(SocketServerGroup, AMissingGroupRefusesAndLeavesNoSocketFile) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("shake-nogroup-" + std::to_string(getpid()) + ".sock");
  EXPECT_THROW(SocketServer(path.string(), "no-such-group-shk",
                            [](ConnectionId, const PeerCredentials&, std::string_view) {
                              return std::optional<std::string>{};
                            }),
               std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(path)) << "bound, then refused: the file must go";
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

TEST_F(SocketServerTest, ALastLineWithoutItsNewlineIsAnsweredAtTheEndOfInput) {
  // printf '{...}' | socat: no newline before EOF; and a client ending lines with a bare '\r'.
  const std::string status = R"({"id":1,"cmd":"status"})";
  for (const std::string& last : {status, status + "\r"}) {
    UnixClient c(path_);
    ASSERT_TRUE(c.send_raw(last));
    c.shutdown_write();
    const auto reply = c.read_line(std::chrono::seconds(5));
    ASSERT_TRUE(reply.has_value()) << "no reply to " << last;
    EXPECT_EQ(json::parse(*reply)["id"], 1);
  }
}

TEST_F(SocketServerTest, AHalfClosedClientStillGetsItsDeferredReply) {
  UnixClient c(path_);  // like `echo '{...}' | socat - UNIX-CONNECT:...`
  ASSERT_TRUE(c.send_line(R"({"id":3,"cmd":"play"})"));
  c.shutdown_write();
  const auto reply = c.read_line();
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(json::parse(*reply)["id"], 3);
}

TEST_F(SocketServerTest, AClientThatLeavesItsEventsUnreadIsClosedNotGrown) {
  UnixClient c(path_);
  ASSERT_EQ(ask(c, R"({"cmd":"status"})")["ok"], true);
  const ConnectionId id = last_id_;
  ASSERT_TRUE(server_->send(id, numbered_line(0, 100)));
  ASSERT_EQ(c.read_line(), numbered_line(0, 100).substr(0, 99));
  // Events that must not be dropped (send), 10 MB of them, to a client that reads no more.
  std::size_t queued = 0;
  bool refused = false;
  for (std::size_t i = 1; i < 100000 && !refused; ++i) {
    refused = !server_->send(id, numbered_line(i, 100));
    if (!refused) queued += 100;
  }
  EXPECT_TRUE(refused) << "the queue grew to " << queued << " bytes";
  EXPECT_LT(queued, server_->limits().max_queued + 1024 * 1024) << "its cap plus the kernel's";
  EXPECT_FALSE(server_->send(id, "late\n")) << "closed: nothing more is queued";
  // The client finds the lines that went out, in order (the last may be cut), then the end.
  std::size_t next = 1;
  std::optional<std::string> last;
  while (auto line = c.read_line(std::chrono::seconds(5))) {
    if (last) {
      ASSERT_EQ(*last, numbered_line(next, 100).substr(0, 99));
      ++next;
    }
    last = std::move(line);
  }
  EXPECT_TRUE(c.eof());
}

TEST_F(SocketServerTest, StopSendsWhatIsQueuedBeforeTheConnectionsClose) {
  UnixClient c(path_);
  ASSERT_EQ(ask(c, R"({"cmd":"status"})")["ok"], true);
  const ConnectionId id = last_id_;
  constexpr std::size_t kLines = 5000;  // 500 kB: more than the kernel's buffer holds
  std::size_t received = 0;
  std::thread reader([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // a client a little slow
    while (auto line = c.read_line(std::chrono::seconds(5))) {
      if (*line == numbered_line(received, 100).substr(0, 99)) ++received;
    }
  });
  for (std::size_t i = 0; i < kLines; ++i) ASSERT_TRUE(server_->send(id, numbered_line(i, 100)));
  server_->stop();
  thread_.join();
  server_.reset();  // closes every connection
  reader.join();
  EXPECT_EQ(received, kLines) << "every queued line, complete, before the close";
  EXPECT_TRUE(c.eof());
}

/// A server with small limits, serving on its own thread: `status` answers at once.
class LimitedServer {
 public:
  explicit LimitedServer(SocketLimits limits)
      : path_((std::filesystem::temp_directory_path() /
               ("shake-limits-" + std::to_string(getpid()) + ".sock"))
                  .string()),
        server_(
            path_, "",
            [this](ConnectionId id, const PeerCredentials&, std::string_view line) {
              last_id_ = id;
              const auto parsed = protocol::parse_request(line);
              const auto* r = std::get_if<protocol::ParsedRequest>(&parsed.result);
              return std::optional<std::string>(
                  r != nullptr
                      ? reply_ok(r->id, CmdReply{r->spec->name})
                      : protocol::reply_error(parsed.id, std::get<protocol::Error>(parsed.result)));
            },
            {}, limits),
        thread_([this] { server_.run(); }) {}
  ~LimitedServer() {
    server_.stop();
    thread_.join();
  }
  LimitedServer(const LimitedServer&) = delete;
  LimitedServer& operator=(const LimitedServer&) = delete;

  SocketServer& server() { return server_; }
  const std::string& path() const { return path_; }
  /// Connects and asks `status`; the connection's id.
  ConnectionId connect(UnixClient& c) {
    EXPECT_TRUE(c.send_line(R"({"cmd":"status"})"));
    EXPECT_TRUE(c.read_line().has_value());
    return last_id_;
  }
  /// Queues stream lines within stream_room() until the room stays at 0 (the kernel's buffer
  /// and the budget are full); the bytes queued.
  std::size_t fill(ConnectionId id) {
    std::size_t queued = 0, i = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    int empty_rounds = 0;
    while (empty_rounds < 20 && std::chrono::steady_clock::now() < deadline) {
      const std::size_t room = server_.stream_room(id);
      if (room < 100) {
        ++empty_rounds;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      empty_rounds = 0;
      std::string lines;
      while (lines.size() + 100 <= std::min<std::size_t>(room, 8192)) {
        lines += numbered_line(i++, 100);
      }
      EXPECT_TRUE(server_.send(id, lines));
      queued += lines.size();
    }
    return queued;
  }

 private:
  std::string path_;
  std::atomic<ConnectionId> last_id_{0};
  SocketServer server_;
  std::thread thread_;
};

TEST(SocketServerLimits, StreamRoomIsTheBudgetLessWhatWaitsAndComesBackWhenTheClientReads) {
  SocketLimits limits;
  limits.stream_budget = 64 * 1024;
  LimitedServer s(limits);
  UnixClient c(s.path());
  const ConnectionId id = s.connect(c);
  EXPECT_EQ(s.server().stream_room(id), limits.stream_budget);
  const std::size_t queued = s.fill(id);
  EXPECT_LT(s.server().stream_room(id), 100u);
  EXPECT_GT(queued, limits.stream_budget) << "the kernel took some first";
  std::size_t read = 0;
  while (read < queued) {
    const auto line = c.read_line(std::chrono::seconds(5));
    ASSERT_TRUE(line.has_value()) << read << " of " << queued;
    read += line->size() + 1;
  }
  EXPECT_EQ(s.server().stream_room(id), limits.stream_budget);
  EXPECT_EQ(s.server().stream_room(999), 0u) << "no such connection";
}

TEST(SocketServerLimits, AStalledClientIsDisconnectedWhileTheOthersAreServed) {
  SocketLimits limits;
  limits.stream_budget = 64 * 1024;
  limits.stall_timeout = std::chrono::milliseconds(300);
  LimitedServer s(limits);
  UnixClient stalled(s.path()), other(s.path());
  const ConnectionId id = s.connect(stalled);
  s.connect(other);
  s.fill(id);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(other.send_line(R"({"id":1,"cmd":"status"})"));
  ASSERT_TRUE(other.read_line(std::chrono::seconds(1)).has_value()) << "served meanwhile";
  while (s.server().send(id, "x\n") &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // About stall_timeout: 0.33 s in 25 of 25 runs on a quiet machine. The trickle of small
  // lines is what a kernel with room left keeps taking: counting that as the client reading
  // (before SIOCOUTQ) held one for 7 s to for ever (CI: more than 30 s). On a machine loaded
  // by a parallel build the kernel's unread count still fell now and then (3 to 17 s in 5 of
  // 12 runs; cause not found): the bound is the one for "never", the queue's cap
  // (max_queued) bounds the memory whatever the kernel does.
  EXPECT_LT(waited, 30.0) << "the stalled client was never disconnected";
  while (stalled.read_line(std::chrono::seconds(2))) {
  }
  EXPECT_TRUE(stalled.eof());
  ASSERT_TRUE(other.send_line(R"({"id":2,"cmd":"status"})"));
  EXPECT_TRUE(other.read_line().has_value());
}

TEST(SocketServerLimits, ASlowClientThatKeepsReadingStaysConnected) {
  SocketLimits limits;
  limits.stream_budget = 64 * 1024;
  limits.stall_timeout = std::chrono::milliseconds(1000);
  LimitedServer s(limits);
  UnixClient slow(s.path());
  const ConnectionId id = s.connect(slow);
  s.fill(id);
  // Every 100 ms the client reads 4 kB (one read of its own) and the queue is topped up to the
  // budget again: output waits the whole time, and only the client's reads (a 16 KiB message
  // freed every 0.4 s) tell it from a stalled one. Topping up rather than sending a fixed 4 kB:
  // the kernel admits a whole message while it is under its buffer's size, so now and then it
  // takes more than the client freed (CI, loaded: the whole 64 KiB queue once, after which a
  // fixed top-up never waited again and the test no longer tested anything).
  std::size_t lines = 0, rounds = 0, rounds_waiting = 0, next = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(3)) {
    ++rounds;
    const std::size_t room = s.server().stream_room(id);
    if (room < limits.stream_budget) ++rounds_waiting;
    std::string more;
    while (more.size() + 100 <= room) more += numbered_line(next++, 100);
    ASSERT_TRUE(more.empty() || s.server().send(id, more)) << "let go after " << lines;
    for (int i = 0; i < 41; ++i) {
      ASSERT_TRUE(slow.read_line(std::chrono::seconds(1)).has_value());
      ++lines;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_GE(2 * rounds_waiting, rounds)
      << "output waited in only " << rounds_waiting << " of " << rounds << " rounds";
  EXPECT_TRUE(s.server().send(id, "x\n")) << "still connected";
  EXPECT_FALSE(slow.eof());
}

TEST(SocketServerLimits, APipeliningClientIsThrottledAndGetsEveryReplyInOrder) {
  // Requests are not read while replies wait: the queue stays under a cap that reading all
  // 20000 requests at once (about 700 kB of replies) would pass, which would close it.
  SocketLimits limits;
  limits.read_pause = 16 * 1024;
  limits.max_queued = 64 * 1024;
  LimitedServer s(limits);
  UnixClient c(s.path()), other(s.path());
  s.connect(other);
  constexpr int kRequests = 20000;
  std::thread writer([&] {
    std::string batch;
    for (int i = 0; i < kRequests; ++i) {
      batch += R"({"id":)" + std::to_string(i) + R"(,"cmd":"status"})" + "\n";
      if (batch.size() > 4000 || i + 1 == kRequests) {
        ASSERT_TRUE(c.send_raw(batch));  // blocks while the daemon is not reading
        batch.clear();
      }
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(other.send_line(R"({"id":"o","cmd":"status"})"));
  ASSERT_TRUE(other.read_line(std::chrono::seconds(1)).has_value());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
  for (int i = 0; i < kRequests; ++i) {
    const auto line = c.read_line(std::chrono::seconds(5));
    ASSERT_TRUE(line.has_value()) << "reply " << i << (c.eof() ? ": closed" : ": none");
    ASSERT_EQ(json::parse(*line)["id"], i);
  }
  writer.join();
}

TEST(SocketServerLimits, ConnectionsBeyondTheLimitAreRefusedWithTheReason) {
  SocketLimits limits;
  limits.max_connections = 2;
  LimitedServer s(limits);
  auto a = std::make_unique<UnixClient>(s.path());
  UnixClient b(s.path());
  s.connect(*a);
  s.connect(b);
  UnixClient refused(s.path());
  const auto line = refused.read_line();
  ASSERT_TRUE(line.has_value());
  EXPECT_EQ(json::parse(*line)["error"]["code"], "too_many_connections") << *line;
  EXPECT_FALSE(refused.read_line(std::chrono::seconds(2)).has_value());
  EXPECT_TRUE(refused.eof());
  a.reset();  // one goes: there is room again
  bool served = false;
  for (int i = 0; i < 100 && !served; ++i) {
    UnixClient again(s.path());
    again.send_line(R"({"cmd":"status"})");
    const auto reply = again.read_line();
    served = reply && json::parse(*reply).value("ok", false);
    if (!served) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(served);
}

TEST(SocketServerLimits, OneUsersConnectionsPastItsCapAreRefusedNamingTheCap) {
  SocketLimits limits;
  limits.max_connections = 10;
  limits.max_per_user = 2;
  LimitedServer s(limits);
  UnixClient a(s.path());
  UnixClient b(s.path());
  s.connect(a);
  s.connect(b);
  UnixClient third(s.path());
  const auto line = third.read_line();
  ASSERT_TRUE(line.has_value());
  const json j = json::parse(*line);
  EXPECT_EQ(j["error"]["code"], "too_many_connections") << *line;
  EXPECT_NE(j["error"]["message"].get<std::string>().find("this user holds 2 connections"),
            std::string::npos)
      << *line;
}

TEST(SocketServerLimits, AConnectionThatSendsNoRequestIsClosedAndOneThatDidStays) {
  SocketLimits limits;
  limits.first_line_timeout = std::chrono::milliseconds(300);
  LimitedServer s(limits);
  UnixClient idle(s.path());
  UnixClient talking(s.path());
  s.connect(talking);
  EXPECT_FALSE(idle.read_line(std::chrono::seconds(5)).has_value());
  EXPECT_TRUE(idle.eof()) << "closed after 0.3 s without a request";
  ASSERT_TRUE(talking.send_line(R"({"cmd":"status"})"));
  const auto reply = talking.read_line(std::chrono::seconds(5));
  ASSERT_TRUE(reply.has_value()) << "a connection that sent a request stays open";
  EXPECT_EQ(json::parse(*reply)["ok"], true);
}

// The trial's lock-out: one user holding every connection. Another user (here nobody, as
// root can act) still gets in, at the cost of one of the holder's connections, which is told.
TEST(SocketServerLimits, AUserHoldingEveryConnectionLosesOneToAnotherUser) {
  const auto nobody = test::nobody_if_root();
  if (!nobody) GTEST_SKIP() << test::kNeedsNobody;
  SocketLimits limits;
  limits.max_connections = 3;
  limits.max_per_user = 3;
  LimitedServer s(limits);
  ASSERT_EQ(chmod(s.path().c_str(), 0666), 0);  // the test's socket: any user may connect
  std::vector<std::unique_ptr<UnixClient>> mine;
  for (int i = 0; i < 3; ++i) {
    mine.push_back(std::make_unique<UnixClient>(s.path()));
    s.connect(*mine.back());
  }
  const pid_t child = fork();
  if (child == 0) {
    if (!test::become(*nobody)) _exit(10);
    UnixClient c(s.path());
    if (!c.connected() || !c.send_line(R"({"cmd":"stop"})")) _exit(11);
    const auto reply = c.read_line(std::chrono::seconds(5));
    _exit(reply && json::parse(*reply).value("ok", false) ? 0 : 12);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10 setuid, 11 connect, 12 no reply to stop";
  int displaced = 0;
  for (auto& c : mine) {
    const auto line = c->read_line(std::chrono::milliseconds(500));
    if (!line) continue;
    const json j = json::parse(*line);
    EXPECT_EQ(j["error"]["code"], "too_many_connections");
    EXPECT_NE(j["error"]["message"].get<std::string>().find("closed to let another user in"),
              std::string::npos);
    EXPECT_FALSE(c->read_line(std::chrono::seconds(2)).has_value());
    EXPECT_TRUE(c->eof());
    ++displaced;
  }
  EXPECT_EQ(displaced, 1);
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
}  // namespace shake::daemon::socket_server_test
