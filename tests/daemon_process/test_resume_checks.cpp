// What a campaign folder may not make the daemon do (issue 24): `--resume` reads campaign.json
// and summary.json as strictly as a request, against the rig and the folder's own files; a
// tampered value is refused with its file and key, and nothing plays.
#include <gtest/gtest.h>

#include <string>

#include "control/io/signal_file.hpp"
#include "daemon_process.hpp"

namespace shake::test::resume_checks_test {
namespace {

void write_json(const fs::path& p, const json& j) {
  std::ofstream(p) << j.dump(2) << "\n";
}

TEST(DaemonResumeChecks, TamperedCampaignAndSummaryValuesAreRefusedBeforeAnyRun) {
  DaemonProcess d;
  const std::string ref = d.make_reference(3.0);
  UnixClient c(d.socket());
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  const fs::path good = d.dir() / "camp";
  // Stopped after its noise run and identification: a campaign that a resume would go on with.
  const json first = request(c, {{"cmd", "campaign"},
                                 {"reference", ref},
                                 {"identify", true},
                                 {"iterations", 1},
                                 {"out", good.string()}});
  ASSERT_EQ(first["ok"], true) << first.dump();
  const json campaign = json::parse(read_file(good / "campaign.json"));
  const json summary = json::parse(read_file(good / "summary.json"));
  struct Case {
    const char* file;
    const char* key;
    json value;
    const char* says;
  };
  const Case cases[] = {
      {"campaign.json", "iterations", 1000000, "is not an integer in [0, 1000]"},
      {"campaign.json", "iterations", 1e10, "is not an integer in [0, 1000]"},
      {"campaign.json", "iterations", 2147483648LL, "is not an integer in [0, 1000]"},
      {"campaign.json", "iterations", -5, "is not an integer in [0, 1000]"},
      {"campaign.json", "iterations", 2.7, "is not an integer in [0, 1000]"},
      {"campaign.json", "gain", 50.0, "is not a number in (0"},
      {"summary.json", "channels", json::array({"X1", "Y1"}),
       "are not the rig's iterated channels"},
      {"summary.json", "fs_hz", 2000.0, "is not the rig's"},
  };
  int n = 0;
  for (const Case& k : cases) {
    const fs::path dir = d.dir() / ("tampered" + std::to_string(n++));
    fs::copy(good, dir, fs::copy_options::recursive);
    json j = std::string(k.file) == "campaign.json" ? campaign : summary;
    j[k.key] = k.value;
    write_json(dir / k.file, j);
    const std::string before = read_file(dir / "summary.json");
    bool played = false;
    const json r = request(c, {{"cmd", "campaign"}, {"resume", true}, {"out", dir.string()}},
                           [&](const json& e) {
                             if (e.value("event", "") == "run") played = true;
                           });
    EXPECT_EQ(error_code(r), "bad_file") << k.key << " = " << k.value.dump() << ": " << r.dump();
    EXPECT_NE(error_message(r).find(std::string(k.file) + ": " + k.key), std::string::npos)
        << r.dump();
    EXPECT_NE(error_message(r).find(k.says), std::string::npos) << r.dump();
    EXPECT_FALSE(played);
    EXPECT_EQ(read_file(dir / "summary.json"), before) << "the folder is left as it was";
  }
  // libhdf5 is not safe on a forged file: the run files are read back only when they carry
  // the daemon's seal (a changed byte, or a well-formed file the daemon did not write, is
  // refused before libhdf5 sees a byte).
  for (const std::string how : {"changed", "unsealed"}) {
    const fs::path dir = d.dir() / ("hdf5-" + how);
    fs::copy(good, dir, fs::copy_options::recursive);
    const fs::path file = dir / "reference.h5";
    if (how == "changed") {
      std::string bytes = read_file(file);
      bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
      std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
    } else {
      const control::Signals s = control::read_signal_file(file.string(), "reference");
      control::write_signal_file(file.string(), "reference", s.channels, s.fs_hz,
                                 {{"reference", "g", control::SampleFormat::Float64, s.samples}});
    }
    bool played = false;
    const json r = request(c, {{"cmd", "campaign"}, {"resume", true}, {"out", dir.string()}},
                           [&](const json& e) {
                             if (e.value("event", "") == "run") played = true;
                           });
    EXPECT_EQ(error_code(r), "bad_file") << how << ": " << r.dump();
    EXPECT_NE(error_message(r).find(
                  file.string() + ": " +
                  (how == "changed" ? "its seal does not hold" : "carries no seal of the daemon")),
              std::string::npos)
        << r.dump();
    EXPECT_FALSE(played);
  }
  // The untampered folder: completed, so a resume plays nothing and changes nothing.
  const std::string before = read_file(good / "summary.json");
  bool played = false;
  const json again = request(c, {{"cmd", "campaign"}, {"resume", true}, {"out", good.string()}},
                             [&](const json& e) {
                               if (e.value("event", "") == "run") played = true;
                             });
  EXPECT_EQ(again["ok"], true) << again.dump();
  EXPECT_FALSE(played);
  EXPECT_EQ(read_file(good / "summary.json"), before) << "resumed is not counted";
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::resume_checks_test
