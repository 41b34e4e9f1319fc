// Nothing moves before a check fails (issue 24): a job that could not store what it makes is
// refused before its first run (the FRF's folder, the campaign folder, with the peer's rights),
// and a failure that still comes later leaves summary.json saying `failed` with the reason.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "daemon_process.hpp"
#include "support/as_nobody.hpp"

namespace shake::test::check_before_runs_test {
namespace {

/// The reply to `r`, and whether any run progressed meanwhile (the connection subscribed).
struct Outcome {
  json reply;
  bool played = false;
};
Outcome ask(UnixClient& c, const json& r) {
  Outcome o;
  o.reply = request(c, r, [&](const json& e) {
    const std::string ev = e.value("event", "");
    if (ev == "progress" || ev == "run") o.played = true;
  });
  return o;
}

class CheckBeforeRuns : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(request(c, {{"cmd", "subscribe"}})["ok"], true);
    ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  }
  DaemonProcess d;
  UnixClient c{d.socket()};
};

TEST_F(CheckBeforeRuns, AnIdentifyWhoseFrfCannotBeSavedPlaysNothing) {
  const Outcome o = ask(c, {{"cmd", "identify"}, {"save_frf", "/dev/null/frf.csv"}});
  EXPECT_EQ(error_code(o.reply), "bad_file") << o.reply.dump();
  EXPECT_NE(error_message(o.reply).find("/dev/null: cannot write there: Not a directory"),
            std::string::npos)
      << o.reply.dump();
  EXPECT_NE(error_message(o.reply).find("nothing was played"), std::string::npos);
  EXPECT_FALSE(o.played) << "no noise or excitation run";
}

TEST_F(CheckBeforeRuns, ACampaignWhoseFrfCannotBeSavedMakesNoRunAndNoSummary) {
  const std::string ref = d.make_reference(3.0);
  const fs::path out = d.dir() / "camp";
  const Outcome o = ask(c, {{"cmd", "campaign"},
                            {"reference", ref},
                            {"identify", true},
                            {"iterations", 1},
                            {"save_frf", "/dev/null/frf.csv"},
                            {"out", out.string()}});
  EXPECT_EQ(error_code(o.reply), "bad_file") << o.reply.dump();
  EXPECT_NE(error_message(o.reply).find("save_frf /dev/null/frf.csv: /dev/null: cannot write"),
            std::string::npos)
      << o.reply.dump();
  EXPECT_FALSE(o.played);
  EXPECT_FALSE(fs::exists(out / "noise.h5"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

TEST_F(CheckBeforeRuns, RelativePathsAndDuplicateKeysAreRefusedBeforeAnything) {
  const Outcome rel = ask(c, {{"cmd", "identify"}, {"save_frf", "frf.csv"}});
  EXPECT_EQ(error_code(rel.reply), "bad_value") << rel.reply.dump();
  EXPECT_NE(error_message(rel.reply).find("must be an absolute path"), std::string::npos);
  EXPECT_FALSE(rel.played);
  // The trial's line: the second "cmd" would have pressurised the rig.
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "off"}})["ok"], true);
  c.send_line(R"({"id":7,"cmd":"status","cmd":"hydraulics","state":"on"})");
  const auto line = c.read_line(std::chrono::seconds(10));
  ASSERT_TRUE(line.has_value());
  const json dup = json::parse(*line);
  EXPECT_EQ(dup["id"], 7);
  EXPECT_EQ(error_code(dup), "bad_field") << dup.dump();
  EXPECT_NE(error_message(dup).find("field 'cmd' is given twice"), std::string::npos);
  EXPECT_EQ(request(c, {{"cmd", "status"}})["hydraulics"], "off");
}

// As a peer who may move the table but not write where it asks (the daemon acts with the
// peer's rights): a campaign into a folder it cannot write, and the resume of one, play
// nothing; a save that becomes impossible during the campaign leaves `failed` in its summary.
TEST(CheckBeforeRunsAsAnotherUser, FoldersThePeerCannotWriteAreRefusedAndALaterFailureIsRecorded) {
  const auto nobody = nobody_if_root();
  if (!nobody) GTEST_SKIP() << kNeedsNobody;
  DaemonProcess d(test_rig_text("  socket_group: " + nobody->group +
                                "\n  motion_users: [root, nobody]\n  motion_groups: []\n"));
  const std::string ref = d.make_reference(3.0);
  chmod(d.dir().c_str(), 0755);
  chmod(ref.c_str(), 0644);
  const fs::path theirs = d.dir() / "root-only";  // root's, 0755: nobody cannot write in it
  fs::create_directories(theirs);
  const fs::path open_dir = d.dir() / "nobodys";  // nobody's own
  fs::create_directories(open_dir);
  ASSERT_EQ(chown(open_dir.c_str(), nobody->uid, nobody->gid), 0);
  int pipefd[2];
  ASSERT_EQ(pipe(pipefd), 0);
  const pid_t child = fork();
  if (child == 0) {
    close(pipefd[0]);
    if (!become(*nobody)) _exit(10);
    UnixClient c(d.socket());
    if (request(c, {{"cmd", "subscribe"}})["ok"] != true) _exit(11);
    if (request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"] != true) _exit(12);
    // 1. The campaign folder: root's.
    Outcome o = ask(c, {{"cmd", "campaign"},
                        {"reference", ref},
                        {"identify", true},
                        {"iterations", 1},
                        {"out", theirs.string()}});
    if (o.played ||
        error_message(o.reply).find("cannot write there: Permission denied") == std::string::npos) {
      _exit(13);
    }
    // 2. A campaign into its own folder whose FRF goes to a folder of its own, made
    // unwritable by the parent once the campaign runs (after the checks).
    const fs::path frf_dir = open_dir / "frf";
    fs::create_directories(frf_dir);
    c.send_line(json{{"id", "camp"},
                     {"cmd", "campaign"},
                     {"reference", ref},
                     {"identify", true},
                     {"iterations", 1},
                     {"save_frf", (frf_dir / "frf.csv").string()},
                     {"out", (open_dir / "camp").string()}}
                    .dump());
    if (!wait_event(c, [](const json& e) { return e.value("event", "") == "progress"; })) _exit(14);
    const char byte = 1;
    if (write(pipefd[1], &byte, 1) != 1) _exit(15);  // the parent takes the folder away
    for (;;) {
      const auto line = c.read_line(std::chrono::seconds(120));
      if (!line) _exit(16);
      const json j = json::parse(*line);
      if (j.value("id", json()) == json("camp")) _exit(j["ok"] == false ? 0 : 17);
    }
  }
  close(pipefd[1]);
  char byte = 0;
  ASSERT_EQ(read(pipefd[0], &byte, 1), 1);
  ASSERT_EQ(chmod((open_dir / "frf").c_str(), 0555), 0);
  ASSERT_EQ(chown((open_dir / "frf").c_str(), 0, 0), 0);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "10 setuid, 11 subscribe, 12 hydraulics, 13 root's folder not refused before a run, "
         "14 no progress, 15 pipe, 16 no reply, 17 the campaign succeeded\n"
      << d.log();
  EXPECT_FALSE(fs::exists(theirs / "campaign.json"));
  const json summary = json::parse(read_file(open_dir / "camp" / "summary.json"));
  EXPECT_EQ(summary["result"], "failed") << summary.dump(2);
  EXPECT_NE(summary["reason"].get<std::string>().find("frf.csv"), std::string::npos)
      << summary.dump(2);
}

// The resume of a campaign folder the peer cannot write (root's, 0755) plays nothing: the
// writability check runs with the peer's rights before the first run, as for a new campaign.
TEST(CheckBeforeRunsAsAnotherUser, TheResumeOfAFolderThePeerCannotWritePlaysNothing) {
  const auto nobody = nobody_if_root();
  if (!nobody) GTEST_SKIP() << kNeedsNobody;
  DaemonProcess d(test_rig_text("  socket_group: " + nobody->group +
                                "\n  motion_users: [root, nobody]\n  motion_groups: []\n"));
  ASSERT_EQ(chmod(d.dir().c_str(), 0755), 0);
  const std::string ref = d.make_reference(3.0);
  const fs::path camp = d.dir() / "roots-campaign";
  {
    // Root's campaign, stopped in its first control run (after the FRF): one a resume goes on with.
    UnixClient root(d.socket());
    ASSERT_EQ(request(root, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
    ASSERT_EQ(request(root, {{"cmd", "subscribe"}})["ok"], true);
    bool stopped = false;
    const json r = request(
        root,
        {{"cmd", "campaign"},
         {"reference", ref},
         {"identify", true},
         {"iterations", 3},
         {"out", camp.string()}},
        [&](const json& e) {
          if (!stopped && e.value("event", "") == "progress" && e.value("stage", "") == "iter_0") {
            UnixClient other(d.socket());
            stopped = request(other, {{"cmd", "stop"}})["ok"] == true;
          }
        });
    ASSERT_TRUE(stopped) << r.dump();
    ASSERT_EQ(error_code(r), "campaign_aborted") << r.dump();
  }
  ASSERT_EQ(chmod(camp.c_str(), 0755), 0);
  const std::string before = read_file(camp / "summary.json");
  const pid_t child = fork();
  if (child == 0) {
    if (!become(*nobody)) _exit(10);
    UnixClient c(d.socket());
    if (request(c, {{"cmd", "subscribe"}})["ok"] != true) _exit(11);
    const Outcome o = ask(c, {{"cmd", "campaign"}, {"resume", true}, {"out", camp.string()}});
    if (o.played) _exit(12);
    if (error_message(o.reply).find("cannot write there: Permission denied") == std::string::npos) {
      std::fprintf(stderr, "%s\n", o.reply.dump().c_str());
      _exit(13);
    }
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "10 setuid, 11 subscribe, 12 the resume played, 13 not refused as unwritable\n"
      << d.log();
  EXPECT_EQ(read_file(camp / "summary.json"), before) << "the folder is left as it was";
}

}  // namespace
}  // namespace shake::test::check_before_runs_test
