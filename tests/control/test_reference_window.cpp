// Trimming records to their strong motion (record_window.hpp): the Arias significant duration
// of a burst of known energy, windows in common time across delayed channels, and bad specs.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "control/reference/record_window.hpp"
#include "signal_test_util.hpp"

namespace reference_window_test {
namespace {

using namespace shake::control;

/// 40 s at 100 Hz: zero, then a 10 Hz sine of constant amplitude from `from_s` to `to_s`.
Record burst(const std::string& channel, double from_s, double to_s, double delay_s = 0.0) {
  Record r;
  r.channel = channel;
  r.source = channel + ".AT2";
  r.dt_s = 0.01;
  r.delay_s = delay_s;
  r.g = Eigen::VectorXd::Zero(4000);
  for (Eigen::Index i = 0; i < r.g.size(); ++i) {
    const double t = static_cast<double>(i) * r.dt_s;
    if (t >= from_s && t < to_s) r.g(i) = 0.3 * std::sin(2.0 * M_PI * 10.0 * t + 0.3);
  }
  return r;
}

TEST(ReferenceWindow, AriasOfAUniformBurstIsItsShareOfTheBurst) {
  // Uniform energy over 10 s: I reaches 5 % at 0.5 s into it and 95 % at 9.5 s (the sine's
  // ripple in I is a twentieth of its period).
  const RecordWindow w = arias_window({burst("X1", 10.0, 20.0)}, 5.0, 95.0);
  EXPECT_NEAR(w.start_s, 10.5, 0.03);
  EXPECT_NEAR(w.end_s, 19.5, 0.03);
}

TEST(ReferenceWindow, ChannelsShareOneWindowInCommonTimeAndKeepTheirDelays) {
  // Y1's burst is 5-15 s of its own time, delayed 3 s: 8-18 s in common time.
  const RecordSet records = {burst("X1", 10.0, 20.0), burst("Y1", 5.0, 15.0, 3.0)};
  const RecordWindow w = arias_window(records, 5.0, 95.0);
  EXPECT_NEAR(w.start_s, 8.5, 0.03);
  EXPECT_NEAR(w.end_s, 19.5, 0.03);
  const RecordSet cut = apply_window(records, {8.5, 19.5}, 1.0);  // 7.5 - 20.5 s
  ASSERT_EQ(cut.size(), 2u);
  // X1 starts at the window (its delay 0), Y1 at 7.5 - 3 = 4.5 s of its own time (delay 0).
  EXPECT_NEAR(cut[0].delay_s, 0.0, 1e-12);
  EXPECT_NEAR(cut[1].delay_s, 0.0, 1e-12);
  EXPECT_EQ(cut[0].g.size(), 1301);  // 7.5 .. 20.5 s at 100 Hz, both ends kept
  EXPECT_EQ(cut[0].g(0), records[0].g(750));
  EXPECT_EQ(cut[1].g(0), records[1].g(450));
  // The burst's samples are where they were relative to each other: X1's 10 s is Y1's 7 s.
  EXPECT_EQ(cut[0].g(250), records[0].g(1000));
  EXPECT_EQ(cut[1].g(250), records[1].g(700));
  EXPECT_NEAR(records_end_s(records), 43.0, 1e-9);
  EXPECT_NEAR(records_end_s(cut), 13.01, 1e-9) << "re-based to the window's start";
}

TEST(ReferenceWindow, ADelayLaterThanTheWindowStartIsKeptRelativeToIt) {
  const RecordSet records = {burst("X1", 10.0, 20.0), burst("X2", 10.0, 20.0, 0.5)};
  const RecordSet cut = apply_window(records, {2.0, 30.0}, 1.0);  // from 1 s
  EXPECT_NEAR(cut[0].delay_s, 0.0, 1e-12);
  EXPECT_NEAR(cut[1].delay_s, 0.0, 1e-12);
  EXPECT_EQ(cut[1].g(0), records[1].g(50));  // 1 s common = 0.5 s of X2's own time
  const RecordSet late = apply_window(records, {0.0, 30.0}, 1.0);  // from 0 s: nothing cut
  EXPECT_NEAR(late[1].delay_s, 0.5, 1e-12);
  EXPECT_EQ(late[1].g.size(), 3051);  // its own -0.5 .. 30.5 s, within its 40 s
}

TEST(ReferenceWindow, SpecsAreParsedAndBadOnesSayWhatIsExpected) {
  const WindowSpec a = parse_window("arias:5:95");
  EXPECT_TRUE(a.arias);
  EXPECT_EQ(a.first, 5.0);
  EXPECT_EQ(a.second, 95.0);
  const WindowSpec t = parse_window("2.5:12");
  EXPECT_FALSE(t.arias);
  EXPECT_EQ(t.first, 2.5);
  EXPECT_EQ(t.second, 12.0);
  for (const char* bad : {"arias:95:5", "arias:5:101", "12:2", "x:3", "5", "arias:5", "-1:3"}) {
    EXPECT_THROW(parse_window(bad), std::invalid_argument) << bad;
  }
  try {
    parse_window("arias:95:5");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected arias:LO:HI in per cent"), std::string::npos);
  }
}

TEST(ReferenceWindow, AWindowOutsideAChannelAndAllZeroRecordsAreNamed) {
  try {
    apply_window({burst("X1", 10.0, 20.0)}, {100.0, 120.0}, 1.0);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("channel X1 (X1.AT2) has no samples in the window"),
              std::string::npos)
        << e.what();
  }
  Record quiet = burst("Z1", 0.0, 0.0);
  EXPECT_THROW(arias_window({quiet}, 5.0, 95.0), std::invalid_argument);
}

}  // namespace
}  // namespace reference_window_test
