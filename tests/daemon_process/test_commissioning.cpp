// Commissioning over the socket, as the checklist of docs/commissioning.md runs it:
// `hydraulics low` (the low stage, servo off), then `valve` offsets that say each actuator's
// polarity; the refusals that keep it small; then `hydraulics on` from there, and a `valve`
// from hold.
#include <gtest/gtest.h>

#include "daemon_process.hpp"

namespace shake::test::commissioning_test {
namespace {

TEST(DaemonCommissioning, HydraulicsLowThenValveOffsetsShowPolarityWithinTheirBounds) {
  DaemonProcess d;
  auto r = d.ctl("valve T1_X1 0.02");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("'valve' needs pressure: hydraulics low"), std::string::npos) << r.output;

  r = d.ctl("hydraulics low");
  ASSERT_EQ(r.exit_code, 0) << r.output << d.log();
  EXPECT_NE(r.output.find("hydraulics=low"), std::string::npos) << r.output;
  json s = json::parse(d.ctl("--json status").output);
  EXPECT_EQ(s["state"], "idle");
  EXPECT_EQ(s["hydraulics"], "low");
  EXPECT_EQ(s["servo_mode"], "off");

  r = d.ctl("valve T1_X1 0.02");
  ASSERT_EQ(r.exit_code, 0) << r.output << d.log();
  EXPECT_NE(r.output.find("valve T1_X1 +0.02 for 0.5 s: completed; extends"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("polarity as commanded (from the load_pressure)"), std::string::npos)
      << r.output;
  // A negative offset is a value, not an option; the reply in JSON.
  r = d.ctl("--json valve T2_Z3 -0.03 --seconds 0.4");
  ASSERT_EQ(r.exit_code, 0) << r.output << d.log();
  const json v = json::parse(r.output);
  EXPECT_EQ(v["outcome"], "completed") << v.dump();
  EXPECT_EQ(v["offset"], -0.03);
  EXPECT_EQ(v["moved"], "retracts") << v.dump();
  EXPECT_EQ(v["polarity"], "as commanded") << v.dump();
  EXPECT_EQ(v["evidence"], "load_pressure") << v.dump();
  EXPECT_LT(v["pressure_change_mpa"].get<double>(), -1.0) << v.dump();
  EXPECT_TRUE(v.contains("drift_mm")) << v.dump();
  s = json::parse(d.ctl("--json status").output);
  EXPECT_EQ(s["servo_mode"], "off") << "the valves at null again";
  EXPECT_TRUE(s["fault"].is_null()) << s.dump();

  // Refused, with nothing moved: an actuator that is not the rig's, an offset or a time
  // beyond the bounds.
  r = d.ctl("valve T1_X9 0.01");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("unknown actuator 'T1_X9'; did you mean 'T1_X1'?"), std::string::npos)
      << r.output;
  r = d.ctl("valve T1_X1 0.2");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("must be in [-0.05, 0.05], got 0.2"), std::string::npos) << r.output;
  r = d.ctl("valve T1_X1 0.01 --seconds 5");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("must be in [0.1, 2], got 5"), std::string::npos) << r.output;
  r = d.ctl("hydraulics low");
  EXPECT_EQ(r.exit_code, 0) << "already there: " << r.output;

  // Then the loop closes from the low stage, and a valve offset lets go of the hold and takes
  // it up again where the table is.
  r = d.ctl("hydraulics on");
  ASSERT_EQ(r.exit_code, 0) << r.output << d.log();
  r = d.ctl("--json valve T1_Y2 0.03 --seconds 1");
  ASSERT_EQ(r.exit_code, 0) << r.output << d.log();
  EXPECT_EQ(json::parse(r.output)["polarity"], "as commanded") << r.output;
  s = json::parse(d.ctl("--json status").output);
  EXPECT_EQ(s["state"], "armed");
  EXPECT_EQ(s["servo_mode"], "hold");
  r = d.ctl("hydraulics low");
  EXPECT_NE(r.exit_code, 0) << "low only from idle";
  EXPECT_NE(r.output.find("only from idle"), std::string::npos) << r.output;
  const std::string log = d.log();
  EXPECT_NE(log.find("valve: T2_Z3 open loop at -0.030, then reversed"), std::string::npos) << log;
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::commissioning_test
