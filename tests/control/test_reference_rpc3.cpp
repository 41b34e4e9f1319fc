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
#include "control/reference/rpc3_writer.hpp"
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
  f.extra = {{"PTS_PER_GROUP", "1000"}};
  EXPECT_NE(error_of(f.bytes()).find("PTS_PER_GROUP: at byte 1152: 1000 is not a whole number of "
                                     "frames of PTS_PER_FRAME = 256"),
            std::string::npos)
      << error_of(f.bytes());
  f.extra = {{"HALF_FRAMES", "2"}};
  EXPECT_NE(error_of(f.bytes()).find("HALF_FRAMES: at byte 1408: '2' is not an integer in [0, 1]"),
            std::string::npos)
      << error_of(f.bytes());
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

// Real writers (nCode, RPC Pro) leave DATA_TYPE out: the layout's default, SHORT_INTEGER.
TEST(ReferenceRpc3, AFileWithoutDataTypeHoldsShortIntegers) {
  Rpc3File f = three_channels();
  f.with_data_type = false;
  expect_reads_back(f);
}

Rpc3File ncode_like() {
  Rpc3File f;
  f.dt_s = 0.004;  // 250 Hz
  f.channels = {{"Force", "N", {}},
                {"Accel X", "m/s^2", {}},
                {"Disp", "mm", {}},
                {"Accel Z", "g", {}},
                {"Strain", "ue", {}}};
  for (int i = 0; i < 2000; ++i) {
    const double t = i * f.dt_s;
    f.channels[0].values.push_back(12000.0 * std::sin(2 * M_PI * 0.8 * t));
    f.channels[1].values.push_back(3.0 * std::sin(2 * M_PI * 2.0 * t));
    f.channels[2].values.push_back(40.0 * std::sin(2 * M_PI * 0.5 * t));
    f.channels[3].values.push_back(0.2 * std::cos(2 * M_PI * 3.0 * t));
    f.channels[4].values.push_back(900.0 * std::sin(2 * M_PI * 1.5 * t));
  }
  f.with_data_type = false;
  f.extra = {{"NCODE_ORIGIN", "GlyphWorks"}, {"TIME_TYPE", "RESPONSE"}};
  return f;
}

// A real nCode file: 5 channels in N, m/s^2, mm, g and microstrain at 250 Hz. Every channel
// is read in its own unit; the accelerations are references (converted to g), the others are
// refused as one, naming the channel and its unit; the header keys kept as written.
TEST(ReferenceRpc3, EveryChannelIsReadInItsUnitAndOnlyAnAccelerationIsAReference) {
  const Rpc3File f = ncode_like();
  const shake::control::Rpc3File file = parse_rpc3_file(f.bytes(), "ncode.rsp");
  ASSERT_EQ(file.channels.size(), 5u);
  EXPECT_DOUBLE_EQ(file.dt_s, 0.004);
  for (std::size_t c = 0; c < 5; ++c) {
    const auto& ch = file.channels[c];
    EXPECT_EQ(ch.desc, f.channels[c].desc);
    EXPECT_EQ(ch.units, f.channels[c].units);
    EXPECT_NEAR(ch.scale, f.scale(c), 1e-9 * f.scale(c));
    ASSERT_EQ(ch.values.size(), 8 * 256);
    for (Eigen::Index i = 0; i < 2000; ++i) {
      ASSERT_NEAR(ch.values[i], f.channels[c].values[static_cast<std::size_t>(i)], f.scale(c))
          << ch.desc << " sample " << i;
    }
    EXPECT_EQ(ch.g_per_unit.has_value(), c == 1 || c == 3) << ch.desc;
  }
  EXPECT_NEAR(file.channels[0].values.maxCoeff(), 12000.0, 1.0) << "N, not converted";
  bool kept = false;
  for (const auto& [key, value] : file.header)
    kept |= key == "NCODE_ORIGIN" && value == "GlyphWorks";
  EXPECT_TRUE(kept) << "a key the reader does not use is kept";

  const RecordSet references = parse_rpc3(f.bytes(), "ncode.rsp");
  ASSERT_EQ(references.size(), 2u) << "the accelerations";
  EXPECT_EQ(references[0].channel, "Accel X");
  EXPECT_NEAR(references[0].g.cwiseAbs().maxCoeff(), 3.0 / 9.80665, 1e-3);
  EXPECT_EQ(references[1].source, "ncode.rsp:4");

  const Record x = select_rpc3_channel(file, "ncode.rsp", "2", "X1");
  EXPECT_EQ(x.g, references[0].g);
  try {
    select_rpc3_channel(file, "ncode.rsp", "Force", "X1");
    FAIL() << "a force was taken as a reference";
  } catch (const shake::config::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ncode.rsp: UNITS.CHAN_1: channel 1 (Force) is in 'N', "
                                         "not an acceleration"),
              std::string::npos)
        << e.what();
  }
}

// Optional keys left out: no DESC (CHAN_n), no UNITS (read, not a reference), no FILE_TYPE,
// INT_FULL_SCALE or HALF_FRAMES, and floats without SCALE (1).
TEST(ReferenceRpc3, OptionalKeysMayBeLeftOut) {
  Rpc3File f = three_channels();
  f.floating = true;
  f.omit = {"DESC.CHAN_1",  "UNITS.CHAN_3", "FILE_TYPE",    "INT_FULL_SCALE", "HALF_FRAMES",
            "SCALE.CHAN_1", "SCALE.CHAN_2", "SCALE.CHAN_3", "TIME_TYPE",      "REPEATS"};
  const shake::control::Rpc3File file = parse_rpc3_file(f.bytes(), "run.rsp");
  ASSERT_EQ(file.channels.size(), 3u);
  EXPECT_EQ(file.channels[0].desc, "CHAN_1");
  EXPECT_EQ(file.channels[2].units, "");
  EXPECT_FALSE(file.channels[2].g_per_unit.has_value());
  EXPECT_DOUBLE_EQ(file.channels[1].scale, 1.0);
  EXPECT_EQ(file.channels[1].values[10],
            static_cast<double>(static_cast<float>(f.channels[1].values[10])));
  EXPECT_EQ(parse_rpc3(f.bytes(), "run.rsp").size(), 2u);
}

// A half frame at the end (HALF_FRAMES 1): FRAMES whole frames and half of one more.
TEST(ReferenceRpc3, AHalfFrameAtTheEndIsRead) {
  for (const bool padded : {true, false}) {
    Rpc3File f = three_channels();  // 1300 samples: 5 frames of 256 and 20 more
    f.half_frame = true;
    f.pad_last_group = padded;
    const RecordSet r = parse_rpc3(f.bytes(), "run.rsp");
    ASSERT_EQ(r.size(), 3u);
    ASSERT_EQ(r[0].g.size(), 5 * 256 + 128) << "padded " << padded;
    for (std::size_t i = 0; i < 5 * 256 + 128; ++i) {
      ASSERT_NEAR(r[1].g[static_cast<Eigen::Index>(i)], written_g(f, 1, i), 1e-12) << i;
    }
  }
}

// Channels grouped in partitions (PARTITIONS, PART.CHAN_n, PART.NCHAN_n): the data's layout is
// the same, the records are kept.
TEST(ReferenceRpc3, SeveralPartitionsReadAsOneFile) {
  Rpc3File f = three_channels();
  f.extra = {{"PARTITIONS", "2"},
             {"PART.CHAN_1", "1"},
             {"PART.NCHAN_1", "2"},
             {"PART.CHAN_2", "3"},
             {"PART.NCHAN_2", "1"}};
  expect_reads_back(f);
  const shake::control::Rpc3File file = parse_rpc3_file(f.bytes(), "run.rsp");
  int parts = 0;
  for (const auto& [key, value] : file.header) parts += key.rfind("PART", 0) == 0;
  EXPECT_EQ(parts, 5);
}

// The project's writer (results export --format rpc3) reads back as the floats it wrote.
TEST(ReferenceRpc3, TheProjectsWriterReadsBackAsTheFloatsItWrote) {
  shake::control::Rpc3Channels c;
  c.names = {"X1", "Y1"};
  c.units = {"m", "m"};
  c.dt_s = 0.001;
  c.values.resize(2500, 2);
  for (Eigen::Index i = 0; i < 2500; ++i) {
    c.values(i, 0) = 0.01 * std::sin(0.01 * static_cast<double>(i));
    c.values(i, 1) = -0.003 + 1e-9 * static_cast<double>(i);
  }
  c.extra = {{"TIME_TYPE", "DRIVE"}};
  const shake::control::Rpc3File file = parse_rpc3_file(rpc3_bytes(c), "drive.drv");
  ASSERT_EQ(file.channels.size(), 2u);
  EXPECT_EQ(file.channels[1].desc, "Y1");
  EXPECT_EQ(file.channels[0].units, "m");
  EXPECT_DOUBLE_EQ(file.dt_s, 0.001);
  ASSERT_EQ(file.channels[0].values.size(), 3 * 1024);
  for (Eigen::Index ch = 0; ch < 2; ++ch) {
    EXPECT_TRUE(file.channels[static_cast<std::size_t>(ch)].values.head(2500).cast<float>() ==
                c.values.col(ch).cast<float>());
    EXPECT_EQ(file.channels[static_cast<std::size_t>(ch)].values[3 * 1024 - 1],
              static_cast<double>(static_cast<float>(c.values(2499, ch))));
  }
  EXPECT_THROW(
      rpc3_bytes({{"X1"}, {"m"}, 0.001, Eigen::MatrixXd::Constant(3, 1, std::nan("")), {}}),
      std::invalid_argument);
}

}  // namespace
}  // namespace reference_rpc3_test
