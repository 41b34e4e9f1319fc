// A file's content never reaches other viewers (issue 24): a motion user's load-frf of a
// private file gets the reader's detail in its own reply; the `job` event every subscriber
// gets, and status.last_job, say where and why only.
#include <gtest/gtest.h>

#include <fstream>

#include "daemon_process.hpp"

namespace shake::test::file_content_test {
namespace {

TEST(DaemonFileContent, ABadFilesLinesReachOnlyTheRequester) {
  DaemonProcess d;
  const fs::path secret = d.dir() / "id_rsa";
  std::ofstream(secret) << "ssh-rsa AAAAB3Nza secret@host\nSECRET-LINE-TWO\n";
  UnixClient requester(d.socket()), viewer(d.socket());
  ASSERT_EQ(request(viewer, {{"cmd", "subscribe"}})["ok"], true);
  for (const char* cmd : {"load-frf", "load-reference"}) {
    const json r = request(requester, {{"cmd", cmd}, {"path", secret.string()}});
    EXPECT_EQ(error_code(r), "bad_file") << r.dump();
    json job;
    ASSERT_TRUE(wait_event(viewer, [&](const json& e) {
      job = e;
      return e.value("event", "") == "job";
    }));
    const std::string seen = job.dump() + request(viewer, {{"cmd", "status"}})["last_job"].dump();
    for (const char* content : {"ssh-rsa", "AAAAB3Nza", "secret@host", "SECRET-LINE-TWO"}) {
      EXPECT_EQ(seen.find(content), std::string::npos) << cmd << ": '" << content << "' in " << seen;
    }
    EXPECT_NE(seen.find(secret.string()), std::string::npos) << "the position stays: " << seen;
  }
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::file_content_test
