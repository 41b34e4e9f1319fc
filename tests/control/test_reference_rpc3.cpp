// RPC III time-history files written to the published layout read back sample for sample, in
// both data types, both byte orders, with the last group whole or cut; damaged files give an
// error naming the file and the keyword or byte offset, before anything is allocated from them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "config/diagnostic.hpp"
#include "control/reference/channel_map.hpp"
#include "control/reference/rpc3_loader.hpp"
#include "support/rpc3_writer.hpp"

namespace reference_rpc3_test {
namespace {

using namespace shake::control;
using shake::test::Rpc3File;

/// Three channels, 1300 samples at 200 Hz: 6 frames of 256 (the last one partial, zero padded)
/// in groups of 4 frames (the last group partial): a 1.2 Hz sine in g, a 3 Hz one in m/s^2, a
/// chirp-like one in cm/s^2.
Rpc3File three_channels() {
  Rpc3File f;
  f.channels = {{"Table X", "g", {}}, {"Table Y", "m/s^2", {}}, {"Table Z", "cm/s**2", {}}};
  for (int i = 0; i < 1300; ++i) {
    const double t = i * f.dt_s;
    f.channels[0].values.push_back(0.3 * std::sin(2 * M_PI * 1.2 * t));
    f.channels[1].values.push_back(2.0 * std::sin(2 * M_PI * 3.0 * t));
    f.channels[2].values.push_back(150.0 * std::sin(2 * M_PI * (1.0 + t) * t));
  }
  return f;
}

std::string error_of(const std::string& bytes) {
  try {
    parse_rpc3(bytes, "run.rsp");
  } catch (const shake::config::InputError& e) {
    return e.what();
  }
  return "no error";
}

/// What the file holds, channel c sample i, in g: the writer's counts x scale (or the float).
double written_g(const Rpc3File& f, std::size_t c, std::size_t i) {
  const double per_unit[] = {1.0, 1.0 / 9.80665, 0.01 / 9.80665};
  const double v = i < f.channels[c].values.size() ? f.channels[c].values[i] : 0.0;
  char text[64];  // the scale as the header writes it
  std::snprintf(text, sizeof text, "%.9E", f.scale(c));
  const double stored = f.floating ? static_cast<double>(static_cast<float>(v))
                                   : std::round(v / f.scale(c)) * std::stod(text);
  return stored * per_unit[c];
}

void expect_reads_back(const Rpc3File& f) {
  const RecordSet r = parse_rpc3(f.bytes(), "run.rsp");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].channel, "Table X");
  EXPECT_EQ(r[2].units, "cm/s**2");
  EXPECT_EQ(r[1].source, "run.rsp:2");
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_DOUBLE_EQ(r[c].dt_s, 0.005);
    ASSERT_EQ(r[c].g.size(), 6 * 256) << "FRAMES x PTS_PER_FRAME samples per channel";
    double worst = 0.0;
    for (std::size_t i = 0; i < 6 * 256; ++i) {
      worst = std::max(worst, std::abs(r[c].g[static_cast<Eigen::Index>(i)] - written_g(f, c, i)));
    }
    EXPECT_LT(worst, 1e-12) << "channel " << c + 1;
  }
  // The units converted: each channel's peak in g.
  EXPECT_NEAR(r[0].g.cwiseAbs().maxCoeff(), 0.3, 1e-4);
  EXPECT_NEAR(r[1].g.cwiseAbs().maxCoeff(), 2.0 / 9.80665, 1e-4);
  EXPECT_NEAR(r[2].g.cwiseAbs().maxCoeff(), 1.5 / 9.80665, 1e-3);
}

TEST(ReferenceRpc3, ShortIntegersLittleEndianWithAPaddedLastGroupReadBack) {
  expect_reads_back(three_channels());
}

TEST(ReferenceRpc3, ShortIntegersWithTheLastGroupCutToItsFramesReadBack) {
  Rpc3File f = three_channels();
  f.pad_last_group = false;
  expect_reads_back(f);
}

TEST(ReferenceRpc3, FloatsBigEndianReadBackExactly) {
  Rpc3File f = three_channels();
  f.floating = true;
  f.big_endian = true;
  expect_reads_back(f);
  f.pad_last_group = false;
  expect_reads_back(f);
}

TEST(ReferenceRpc3, ALoadedFileMapsChannelsByIndexDescOrTheRigChannelsName) {
  Rpc3File f = three_channels();
  f.channels[2].desc = "Z1";
  const std::string path = (std::filesystem::temp_directory_path() / "shake_rpc3_map.drv").string();
  f.write(path);
  const auto records = assemble_records(
      {parse_channel_argument("X1=" + path + ":2*0.5"),
       parse_channel_argument("Y1=" + path + ":Table X"), parse_channel_argument("Z1=" + path)},
      {"X1", "Y1", "Z1"});
  const RecordSet all = load_rpc3(path);
  EXPECT_EQ(records[0].g, all[1].g);
  EXPECT_DOUBLE_EQ(records[0].scale, 0.5);
  EXPECT_EQ(records[1].g, all[0].g);
  EXPECT_EQ(records[2].g, all[2].g) << "no column: the channel whose DESC is Z1";
  EXPECT_EQ(records[0].channel, "X1");
  try {
    assemble_records({parse_channel_argument("X1=" + path + ":7")}, {"X1"});
    FAIL() << "channel 7 of 3 was accepted";
  } catch (const shake::config::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": DESC.CHAN_n: no channel '7'; the file has "
                                                "channels 1-3 [Table X Table Y Z1]"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove(path);
}

TEST(ReferenceRpc3, AShortOrForeignHeaderIsNamed) {
  EXPECT_NE(error_of(std::string(300, '\0')).find("run.rsp: at byte 0: the file is 300 bytes"),
            std::string::npos);
  std::string b = three_channels().bytes();
  b.replace(0, 6, "FORMAX");
  EXPECT_NE(error_of(b).find("FORMAT: at byte 0: not an RPC III header: record 1 is 'FORMAX'"),
            std::string::npos)
      << error_of(b);
  Rpc3File f = three_channels();
  f.extra = {{"NUM_HEADER_BLOCKS", "4000"}};
  EXPECT_NE(error_of(f.bytes()).find("NUM_HEADER_BLOCKS: at byte 128: '4000' is not an integer "
                                     "in [1, 256]"),
            std::string::npos)
      << error_of(f.bytes());
  f.extra = {{"NUM_HEADER_BLOCKS", "200"}};
  EXPECT_NE(error_of(f.bytes()).find("truncated header: 200 blocks are 102400 bytes"),
            std::string::npos)
      << error_of(f.bytes());
}

TEST(ReferenceRpc3, AMissingKeyABadNumberAndAnUnknownDataTypeAreNamed) {
  Rpc3File f = three_channels();
  f.extra = {{"DELTA_T", "fast"}};
  EXPECT_NE(error_of(f.bytes()).find("DELTA_T: at byte 768: 'fast' is not a number"),
            std::string::npos)
      << error_of(f.bytes());
  f.extra = {{"DATA_TYPE", "DOUBLE_PRECISION"}};
  EXPECT_NE(error_of(f.bytes()).find("DATA_TYPE: at byte 512: 'DOUBLE_PRECISION' is not a data "
                                     "type of the layout (SHORT_INTEGER, FLOATING_POINT)"),
            std::string::npos)
      << error_of(f.bytes());
  f.extra = {{"CHANNELS", "3x"}};
  EXPECT_NE(error_of(f.bytes()).find("CHANNELS: at byte 896: '3x' is not an integer in [1, 256]"),
            std::string::npos)
      << error_of(f.bytes());
  f.extra = {{"UNITS.CHAN_2", "mm"}};
  EXPECT_NE(error_of(f.bytes()).find("UNITS.CHAN_2: at byte 2304: 'mm' is not an acceleration"),
            std::string::npos)
      << error_of(f.bytes());
  f.extra = {{"PTS_PER_GROUP", "1000"}};
  EXPECT_NE(error_of(f.bytes()).find("PTS_PER_GROUP: at byte 1152: 1000 is not a whole number of "
                                     "frames of PTS_PER_FRAME = 256"),
            std::string::npos)
      << error_of(f.bytes());
  f.extra = {{"HALF_FRAMES", "1"}};
  EXPECT_NE(error_of(f.bytes()).find("HALF_FRAMES: at byte 1408: a half frame"), std::string::npos);
  // A key the header leaves out: the last record in use, SCALE.CHAN_3, no longer counted.
  f.extra = {{"NUM_PARAMS", std::to_string(14 + 3 * 3 - 1)}};
  EXPECT_NE(error_of(f.bytes()).find("run.rsp: SCALE.CHAN_3: missing from the RPC III header"),
            std::string::npos)
      << error_of(f.bytes());
  f.extra = {{"FILE_TYPE", "HISTOGRAM"}};
  EXPECT_NE(error_of(f.bytes()).find("FILE_TYPE: at byte 384: 'HISTOGRAM' is not a time history"),
            std::string::npos);
  f.extra = {{"DESC.CHAN_9", "Table X"}, {"DESC.CHAN_9 ", "again"}};
  EXPECT_NE(error_of(f.bytes()).find("DESC.CHAN_9: at byte 3072: given twice (records at bytes "
                                     "2944 and 3072)"),
            std::string::npos)
      << error_of(f.bytes());
}

TEST(ReferenceRpc3, TruncatedDataNamesTheBytesNeededAndWhereTheFileEnds) {
  const std::string b = three_channels().bytes();
  // 3 channels x 1536 samples x 2 bytes = 9216 bytes from the 3072-byte header: cut one short.
  const std::string cut = b.substr(0, 3072 + 9216 - 1);
  EXPECT_NE(error_of(cut).find("FRAMES: at byte 12287: truncated data: 3 channels x 1536 samples "
                               "(FRAMES x PTS_PER_FRAME) of 2 bytes need 9216 bytes from byte "
                               "3072, the file ends at byte 12287"),
            std::string::npos)
      << error_of(cut);
}

TEST(ReferenceRpc3, AbsurdSizesAreRefusedBeforeAnythingIsAllocatedFromThem) {
  Rpc3File f = three_channels();
  f.extra = {{"FRAMES", "4000000000"}};
  EXPECT_NE(error_of(f.bytes()).find("FRAMES: at byte 1280: '4000000000' is not an integer in "
                                     "[1, 4194304]"),
            std::string::npos)
      << error_of(f.bytes());
  f.extra = {{"FRAMES", "16000"}};  // 4 M samples of 256 channels' worth: past the bounds
  EXPECT_NE(error_of(f.bytes()).find("FRAMES: at byte 1280: FRAMES x PTS_PER_FRAME = 4096000: "),
            std::string::npos)
      << error_of(f.bytes());
  // A 60-frame header on a 6-frame file is truncated data, and 200 channels of 400 frames are
  // more values than a file may carry: both refused from the header, before decoding.
  f.extra = {{"FRAMES", "60"}, {"DELTA_T", "1E-4"}};
  const std::string message = error_of(f.bytes());
  EXPECT_NE(message.find("truncated data: 3 channels x 15360 samples"), std::string::npos)
      << message;
  f.extra = {{"CHANNELS", "200"}, {"FRAMES", "400"}, {"DELTA_T", "1E-4"}};
  EXPECT_NE(error_of(f.bytes()).find("CHANNELS: at byte 896: 200 channels of 102400 samples are "
                                     "more than the 16777216 values"),
            std::string::npos)
      << error_of(f.bytes());
}

TEST(ReferenceRpc3, AValueBeyondAHundredGIsAWrongUnitNamedWithItsChannelAndSample) {
  Rpc3File f = three_channels();
  f.channels[1].units = "g";  // 2 "g": fine; now make one sample 250 g
  f.channels[1].values[700] = 250.0;
  EXPECT_NE(error_of(f.bytes()).find("DESC.CHAN_2: channel 2 (Table Y), sample 700: "),
            std::string::npos)
      << error_of(f.bytes());
  f.floating = true;
  f.channels[1].values[700] = std::nan("");
  EXPECT_NE(error_of(f.bytes()).find("sample 700: not a finite number"), std::string::npos)
      << error_of(f.bytes());
}

}  // namespace
}  // namespace reference_rpc3_test
