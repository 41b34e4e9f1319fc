// Bad input over the socket: each gets its error reply, nothing changes, no valve moves, the
// connection and the daemon keep serving.
#include <gtest/gtest.h>

#include "daemon_process.hpp"

namespace shake::test::bad_input_test {
namespace {

/// The rig has not ticked (no valve moved) and the daemon still answers.
void expect_nothing_moved(UnixClient& c) {
  const json s = request(c, {{"id", "check"}, {"cmd", "status"}});
  ASSERT_EQ(s["ok"], true) << s.dump();
  EXPECT_EQ(s["tick"], 0) << "nothing ran on the rig";
  EXPECT_EQ(s["state"], "idle");
  EXPECT_TRUE(s["frf"].is_null());
}

json raw(UnixClient& c, const std::string& bytes) {
  c.send_raw(bytes);
  const auto line = c.read_line();
  return line ? json::parse(*line) : json{{"timeout", bytes.substr(0, 80)}};
}

TEST(DaemonBadInput, EachProtocolErrorHasItsReplyAndTheConnectionStaysUp) {
  DaemonProcess d;
  UnixClient c(d.socket());
  ASSERT_TRUE(c.connected());
  const std::string huge = "{\"cmd\":\"status\",\"pad\":\"" + std::string(70 * 1024, 'x') + "\"}\n";
  EXPECT_EQ(error_code(raw(c, huge)), "line_too_long");
  EXPECT_EQ(error_code(raw(c, "{\"cmd\":\"status\",\"x\":\"\xff\xfe\"}\n")), "invalid_utf8");
  EXPECT_EQ(error_code(raw(c, "{\"cmd\": \"status\"\n")), "malformed_json");
  EXPECT_EQ(error_code(raw(c, "[1, 2]\n")), "not_an_object");
  const json unknown = raw(c, R"({"id": 7, "cmd": "stauts"})"
                              "\n");
  EXPECT_EQ(error_code(unknown), "unknown_command");
  EXPECT_EQ(unknown["id"], 7);
  EXPECT_NE(error_message(unknown).find("status"), std::string::npos) << "did you mean";
  EXPECT_EQ(error_code(raw(c, R"({"cmd": "hydraulics"})"
                              "\n")),
            "missing_field");
  EXPECT_EQ(error_code(raw(c, R"({"cmd": "hydraulics", "state": "maybe"})"
                              "\n")),
            "bad_field");
  EXPECT_EQ(error_code(raw(c, R"({"cmd": "iterate", "iterations": "3"})"
                              "\n")),
            "bad_field");
  EXPECT_EQ(error_code(raw(c, R"({"cmd": "status", "verbose": true})"
                              "\n")),
            "unknown_field");
  EXPECT_EQ(error_code(raw(c, R"({"cmd": 5})"
                              "\n")),
            "missing_field");
  expect_nothing_moved(c);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonBadInput, BadFilesAreNamedAndChangeNothing) {
  DaemonProcess d;
  UnixClient c(d.socket());
  ASSERT_TRUE(c.connected());
  const std::string missing = (d.dir() / "nope.csv").string();
  json r = request(c, {{"cmd", "load-reference"}, {"path", missing}});
  EXPECT_EQ(error_code(r), "bad_file");
  EXPECT_NE(error_message(r).find(missing), std::string::npos) << r.dump();

  // A reference CSV with a bad number on line 3.
  const fs::path bad_ref = d.dir() / "bad_ref.csv";
  std::ofstream(bad_ref) << "t_s,X1,Y1,Z1,X2,Y2,Z2\n0,0,0,0,0,0,0\n0.001,zero,0,0,0,0,0\n";
  r = request(c, {{"cmd", "load-reference"}, {"path", bad_ref.string()}});
  EXPECT_EQ(error_code(r), "bad_file");
  EXPECT_NE(error_message(r).find("bad_ref.csv"), std::string::npos) << r.dump();
  EXPECT_NE(error_message(r).find(":3"), std::string::npos) << "names the line: " << r.dump();

  // An AT2 without the channel it drives, and a channel the rig does not have.
  r = request(
      c, {{"cmd", "load-reference"},
          {"path",
           (fs::path(SHAKE_SOURCE_DIR) / "tests/control/fixtures/tiny_nga_west2.AT2").string()},
          {"channel", "Q7"}});
  EXPECT_EQ(error_code(r), "bad_file");
  EXPECT_NE(error_message(r).find("tiny_nga_west2.AT2: channel 'Q7' is not one of the rig's "
                                  "[X1 Y1 Z1 X2 Y2 Z2]"),
            std::string::npos)
      << r.dump();

  // The same AT2 driving X1 loads (conditioned here; the other channels quiet) ...
  r = request(
      c, {{"cmd", "load-reference"},
          {"path",
           (fs::path(SHAKE_SOURCE_DIR) / "tests/control/fixtures/tiny_nga_west2.AT2").string()},
          {"channel", "X1"}});
  EXPECT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(r["conditioned"], "here");
  const json st = request(c, {{"cmd", "status"}});
  EXPECT_NE(st["reference"]["source"].get<std::string>().find("-> X1"), std::string::npos)
      << st.dump();

  // An FRF file that is not one.
  const fs::path bad_frf = d.dir() / "bad_frf.csv";
  std::ofstream(bad_frf) << "this,is\nnot,an frf\n";
  r = request(c, {{"cmd", "load-frf"}, {"path", bad_frf.string()}});
  EXPECT_EQ(error_code(r), "bad_file");
  EXPECT_NE(error_message(r).find("bad_frf.csv"), std::string::npos) << r.dump();
  r = request(c, {{"cmd", "load-frf"}, {"path", missing}});
  EXPECT_EQ(error_code(r), "bad_file");

  // A reference that does not fit the table (3 g peaks, the limits are 1.5 g).
  const std::string big = (d.dir() / "big.csv").string();
  run_process(std::string(SHAKECTL) + " reference build --config " + d.rig() +
              " --synthetic --duration-s 3 --peak-g 3 --force --out " + big);
  r = request(c, {{"cmd", "load-reference"}, {"path", big}});
  EXPECT_EQ(error_code(r), "bad_file");
  EXPECT_NE(error_message(r).find("does not fit"), std::string::npos) << r.dump();

  EXPECT_EQ(error_code(request(c, {{"cmd", "save-frf"}, {"path", missing}})), "no_frf");
  expect_nothing_moved(c);

  // A campaign whose reference or FRF is bad plays nothing and makes no folder (its files are
  // read on the job thread, with the peer's rights, before anything moves).
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  const auto tick = request(c, {{"cmd", "status"}})["tick"].get<std::uint64_t>();
  const fs::path out = d.dir() / "camp";
  for (const json& fields : {json{{"reference", missing}}, json{{"reference", bad_ref.string()}},
                             json{{"reference", d.make_reference()}, {"frf", bad_frf.string()}}}) {
    json req = {{"cmd", "campaign"}, {"iterations", 1}, {"out", out.string()}};
    req.update(fields);
    r = request(c, req);
    EXPECT_EQ(error_code(r), "bad_file") << r.dump();
  }
  r = request(c,
              {{"cmd", "campaign"}, {"reference", "rel.csv"}, {"iterations", 1}, {"out", "rel"}});
  EXPECT_EQ(error_code(r), "bad_value") << "out must be absolute: " << r.dump();
  r = request(c, {{"cmd", "campaign"}, {"resume", true}, {"out", out.string()}});
  EXPECT_EQ(error_code(r), "bad_file") << r.dump();
  EXPECT_FALSE(fs::exists(out));
  const json s = request(c, {{"cmd", "status"}});
  EXPECT_EQ(s["state"], "armed");
  EXPECT_TRUE(s["run"].is_null());
  EXPECT_EQ(s["last_job"]["reply"]["ok"], false) << s.dump();
  for (const char* f : {"noise.h5", "campaign.json"}) {
    EXPECT_FALSE(fs::exists(out / f)) << f;
  }
  EXPECT_EQ(s["tick"].get<std::uint64_t>(), tick) << "in virtual time the rig stood still: "
                                                     "nothing played";
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonStreams, ASubscriptionOutlivesTheClientsEndOfInput) {
  // `echo '{"cmd":"subscribe"}' | socat -t 600 - UNIX-CONNECT:...` shuts its sending side
  // after the line; the event stream must go on.
  DaemonProcess d;
  UnixClient events(d.socket());
  ASSERT_EQ(request(events, {{"cmd", "subscribe"}})["ok"], true);
  events.shutdown_write();
  UnixClient c(d.socket());
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  EXPECT_TRUE(wait_event(
      events, [](const json& e) { return e["event"] == "state" && e["state"] == "armed"; },
      std::chrono::seconds(10)));
  // A plain request on a half-closed connection still gets its reply, then the close.
  UnixClient once(d.socket());
  once.send_line(R"({"id": 9, "cmd": "status"})");
  once.shutdown_write();
  const auto reply = once.read_line();
  ASSERT_TRUE(reply);
  EXPECT_EQ(json::parse(*reply)["id"], 9);
  EXPECT_FALSE(once.read_line(std::chrono::seconds(2))) << "closed after the reply";
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::bad_input_test
