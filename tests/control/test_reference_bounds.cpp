// Inputs found by fuzzing `shakectl reference info` and the loaders (tests/fuzz/*/regressions):
// each is now refused with a message naming the file, the line and the header value, before
// anything is allocated from it; before the fix they corrupted the heap (DT 1e-30), asked for
// gigabytes (DT 1e-7, NPTS 1e8, dt_s 1e-9), took 40 s to condition (DT 1000 s), or let the
// last of two same-named columns drive the channel.
#include <gtest/gtest.h>

#include <string>

#include "config/diagnostic.hpp"
#include "control/reference/at2_loader.hpp"
#include "control/reference/conditioning.hpp"
#include "control/reference/reference_csv.hpp"

namespace reference_bounds_test {
namespace {

using namespace shake::control;

const std::string kFound = SHAKE_SOURCE_DIR "/tests/fuzz";

template <class Load>
std::string error_of(Load&& load) {
  try {
    load();
  } catch (const shake::config::InputError& e) {
    return e.what();
  } catch (const std::invalid_argument& e) {
    return std::string("invalid_argument: ") + e.what();
  }
  return "no error";
}

std::string at2_error(const std::string& file) {
  return error_of([&] { load_at2(kFound + "/at2/regressions/" + file); });
}

std::string csv_error(const std::string& file) {
  return error_of([&] { load_reference_csv(kFound + "/reference_csv/regressions/" + file); });
}

/// The message without the folder, which differs per checkout.
std::string tail(const std::string& message) {
  return message.substr(message.find_last_of('/') + 1);
}

TEST(ReferenceBounds, TinyDtIsRefusedAtTheHeaderLine) {
  EXPECT_EQ(tail(at2_error("dt_1e-30_heap_corruption.AT2")),
            "dt_1e-30_heap_corruption.AT2:4: DT: sample interval 1e-30 s is outside [5e-05, 0.1] "
            "s (sample rates 10 Hz to 20 kHz)");
  EXPECT_EQ(tail(at2_error("dt_1e-7_asks_7GB.AT2")),
            "dt_1e-7_asks_7GB.AT2:4: DT: sample interval 1e-07 s is outside [5e-05, 0.1] s "
            "(sample rates 10 Hz to 20 kHz)");
}

TEST(ReferenceBounds, HugeDtIsRefusedInsteadOfConditionedForMinutes) {
  EXPECT_EQ(tail(at2_error("dt_1000s_slow_conditioning.AT2")),
            "dt_1000s_slow_conditioning.AT2:4: DT: sample interval 1000 s is outside [5e-05, "
            "0.1] s (sample rates 10 Hz to 20 kHz)");
}

TEST(ReferenceBounds, NptsBeyondTheBoundIsRefusedBeforeAnythingIsAllocated) {
  EXPECT_EQ(tail(at2_error("npts_1e8_preallocates.AT2")),
            "npts_1e8_preallocates.AT2:4: NPTS: 99999999 samples, more than the 4194304 a record "
            "may have");
}

TEST(ReferenceBounds, RecordLongerThanTheBoundIsRefused) {
  std::string values;
  for (int i = 0; i < 20001; ++i) values += i % 8 == 7 ? "0.0\n" : "0.0 ";
  EXPECT_EQ(error_of([&] {
              parse_at2("A\nB\nUNITS OF G\nNPTS= 20001, DT= 0.1 SEC\n" + values, "long.AT2");
            }),
            "long.AT2:4: NPTS: 20001 samples at 0.1 s last 2000 s, longer than the 1000 s a "
            "record may last");
}

TEST(ReferenceBounds, AValueBeyond100GIsAWrongUnitNotGroundMotion) {
  EXPECT_EQ(error_of([] {
              parse_at2("A\nB\nUNITS OF G\nNPTS= 3, DT= 0.01 SEC\n0.1 312.5 0.2\n", "cms2.AT2");
            }),
            "cms2.AT2:5:5: 312.5 g is beyond +-100 g: wrong units (cm/s^2 labelled G?) or a "
            "damaged value");
}

TEST(ReferenceBounds, ReferenceCsvDtIsBoundedWithItsLine) {
  EXPECT_EQ(tail(csv_error("dt_meta_1e-9_bad_alloc.csv")),
            "dt_meta_1e-9_bad_alloc.csv:1: dt_s: sample interval 1e-09 s is outside [5e-05, 0.1] "
            "s (sample rates 10 Hz to 20 kHz)");
  EXPECT_EQ(tail(csv_error("t_s_step_1e-30.csv")),
            "t_s_step_1e-30.csv:3: t_s: sample interval 1e-30 s is outside [5e-05, 0.1] s "
            "(sample rates 10 Hz to 20 kHz)");
}

TEST(ReferenceBounds, AHeaderDtThatIsNotTheTimeColumnsIsRefused) {
  // The trial: '# dt_s' disagreeing with t_s was accepted, the column winning silently.
  const std::string text = "# dt_s: 0.01\nt_s,X1\n0,0\n0.005,0.1\n0.010,0\n";
  const std::string e = error_of([&] { shake::control::parse_reference_csv(text, "two_dt.csv", {}); });
  EXPECT_NE(e.find("two_dt.csv:1: dt_s: the header's sample interval 0.010000 s is not the t_s "
                   "column's 0.005000 s (line 4)"),
            std::string::npos)
      << e;
  // Agreeing, both are fine.
  shake::control::parse_reference_csv("# dt_s: 0.005\nt_s,X1\n0,0\n0.005,0.1\n0.010,0\n",
                                      "agree.csv", {});
}

TEST(ReferenceBounds, DuplicateCsvColumnIsAnErrorNamingIt) {
  EXPECT_EQ(tail(csv_error("duplicate_column_last_wins.csv")),
            "duplicate_column_last_wins.csv:1:8: X1: column 'X1' appears twice (columns 2 and "
            "3)");
}

TEST(ReferenceBounds, DuplicateCsvMetadataIsAnErrorNamingBothLines) {
  EXPECT_EQ(
      error_of([] { parse_reference_csv("# dt_s: 0.01\n# dt_s: 0.001\nX1\n0\n1\n", "m.csv"); }),
      "m.csv:2: dt_s: '# dt_s:' is given twice (lines 1 and 2)");
}

Record record(double dt_s, Eigen::Index n) {
  Record r;
  r.channel = "X1";
  r.source = "rec.AT2";
  r.dt_s = dt_s;
  r.g = Eigen::VectorXd::LinSpaced(n, 0.0, 0.1);
  return r;
}

TEST(ReferenceBounds, ConditioningRefusesANegativeDelayThatWouldWriteBeforeTheBuffer) {
  Record r = record(0.01, 500);
  r.delay_s = -5.0;  // `X1=rec.AT2@-5`: wrote 4 s before the start of the padded reference
  EXPECT_EQ(error_of([&] { condition({r}, ConditioningSpec{}); }),
            "rec.AT2: delay_s: X1: delay -5 s is outside [0, 60] s");
}

TEST(ReferenceBounds, ConditioningRefusesAnOutputBeyondTheSampleBound) {
  ConditioningSpec spec;
  spec.fs_hz = 20000.0;  // 1000 s at 20 kHz: 20 million samples per channel
  EXPECT_EQ(error_of([&] { condition({record(0.1, 10001)}, spec); }),
            "invalid_argument: conditioning: the reference would have 20040001 samples at the "
            "output rate, more than 4194304");
}

TEST(ReferenceBounds, ConditioningRefusesABandOutsideNyquist) {
  ConditioningSpec spec;
  spec.fs_hz = 20.0;  // `reference info --band 0.1:20` of a 20 Hz record before the clamp
  EXPECT_EQ(error_of([&] { condition({record(0.05, 400)}, spec); }),
            "invalid_argument: conditioning: band 0.1-20 Hz must satisfy 0 <= lo < hi <= fs / 2");
}

}  // namespace
}  // namespace reference_bounds_test
