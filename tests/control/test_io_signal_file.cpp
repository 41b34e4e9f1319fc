// The HDF5 run files of a campaign (control/io/signal_file.hpp): exact and 32-bit round trips,
// self-describing attributes that h5py reads, the same bytes for the same run, and bad files
// named with what is wrong.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "config/diagnostic.hpp"
#include "control/io/file_seal.hpp"
#include "control/io/signal_file.hpp"
#include "control/io/text_file.hpp"

namespace shake::control::io_signal_file_test {
namespace {

namespace fs = std::filesystem;

class SignalFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("shake_signal_file_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::mt19937 rng(7);
    std::normal_distribution<double> n(0.0, 0.1);
    drive_.resize(20000, 3);
    response_.resize(20000, 3);
    for (Eigen::Index i = 0; i < drive_.size(); ++i) {
      drive_.data()[i] = n(rng);
      response_.data()[i] = n(rng);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write_run(const std::string& name) {
    const std::string path = (dir_ / name).string();
    write_signal_file(path, "iter_2", channels_, 1000.0,
                      {{"drive", "m", SampleFormat::Float64, drive_},
                       {"response", "g", SampleFormat::Float32, response_}});
    return path;
  }
  static std::string error_of(const std::string& path, const std::string& dataset) {
    try {
      read_signal_file(path, dataset);
    } catch (const config::InputError& e) {
      return e.what();
    }
    return "no error";
  }

  fs::path dir_;
  std::vector<std::string> channels_{"X1", "Y1", "Z1"};
  Eigen::MatrixXd drive_, response_;
};

TEST_F(SignalFile, DoublesComeBackExactlyAndFloatsToTheirPrecision) {
  const std::string path = write_run("iter_2.h5");
  const Signals drive = read_signal_file(path, "drive");
  EXPECT_EQ(drive.channels, channels_);
  EXPECT_EQ(drive.fs_hz, 1000.0);
  EXPECT_EQ(drive.unit, "m");
  ASSERT_EQ(drive.samples.rows(), 20000);
  EXPECT_TRUE(drive.samples == drive_) << "64-bit samples are stored exactly";
  const Signals response = read_signal_file(path, "response");
  EXPECT_EQ(response.unit, "g");
  const double worst =
      ((response.samples - response_).array().abs() / response_.array().abs().max(1e-30))
          .maxCoeff();
  EXPECT_LE(worst, 6e-8) << "32-bit floats: 2^-24 relative";
  EXPECT_GT(worst, 0.0) << "the response is stored as 32-bit floats";
  EXPECT_EQ(signal_file_datasets(path), (std::vector<std::string>{"drive", "response"}));
}

TEST_F(SignalFile, ADatasetOfOtherColumnsAndRateAndTheRootsAttributesComeBack) {
  const std::string path = (dir_ / "iter_2.h5").string();
  const Eigen::MatrixXd valves = drive_.topRows(5000).leftCols(2);
  write_signal_file(path, "iter_2", channels_, 1000.0,
                    {{"response", "g", SampleFormat::Float32, response_},
                     {"valve_command", "1", SampleFormat::Float32, valves, {"A1", "A2"}, 250.0}},
                    nullptr, {{"provenance.rig", "two tables"}, {"provenance.user", "ana"}});
  const Signals v = read_signal_file(path, "valve_command");
  EXPECT_EQ(v.channels, (std::vector<std::string>{"A1", "A2"}));
  EXPECT_EQ(v.fs_hz, 250.0);
  EXPECT_EQ(v.samples.rows(), 5000);
  EXPECT_EQ(read_signal_file(path, "response").channels, channels_);
  const FileAttributes attrs = signal_file_attributes(path);
  const auto has = [&](const std::string& k, const std::string& v2) {
    return std::find(attrs.begin(), attrs.end(), std::make_pair(k, v2)) != attrs.end();
  };
  EXPECT_TRUE(has("provenance.rig", "two tables"));
  EXPECT_TRUE(has("provenance.user", "ana"));
  EXPECT_TRUE(has("schema", "shaketable.run.v1"));
  EXPECT_TRUE(has("run", "iter_2"));
  // A dataset whose width is not its names', or an attribute of the layout's, is refused.
  EXPECT_THROW(write_signal_file(path, "iter_2", channels_, 1000.0,
                                 {{"valve_command", "1", SampleFormat::Float32, valves, {"A1"}}}),
               std::invalid_argument);
  EXPECT_THROW(write_signal_file(path, "iter_2", channels_, 1000.0, {}, nullptr, {{"run", "x"}}),
               std::invalid_argument);
}

TEST_F(SignalFile, IsAFractionOfTheCsvItReplaces) {
  const std::string path = write_run("iter_2.h5");
  // A CSV of the same samples, as campaigns wrote them: ~20 characters a value.
  const auto size = fs::file_size(path);
  EXPECT_LT(size, 20000u * 3u * (8u + 4u)) << "at most its raw binary size";
  EXPECT_GT(size, 20000u * 3u * 4u) << "random samples do not compress to nothing";
}

TEST_F(SignalFile, TheSameRunGivesTheSameBytes) {
  const std::string a = read_text_file(write_run("a.h5"));
  const std::string b = read_text_file(write_run("b.h5"));
  EXPECT_EQ(a, b) << "no object times or other varying bytes in the file";
}

TEST_F(SignalFile, H5pyReadsTheSamplesAndTheirDescription) {
  // Debian's python3 (the one python3-h5py installs into) when there.
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  if (std::system((python + " -c 'import h5py' 2>/dev/null").c_str()) != 0) {
    FAIL() << "python3-h5py is not installed (.ci/install-deps.sh installs it): the test of "
              "what another program reads cannot run";
  }
  const std::string path = write_run("iter_2.h5");
  const std::string out = (dir_ / "h5py.txt").string();
  const std::string script =
      "import h5py, sys\n"
      "f = h5py.File(sys.argv[1], 'r')\n"
      "d = f['drive']\n"
      "print(f.attrs['schema'], f.attrs['run'], d.shape, d.attrs['unit'], d.attrs['fs_hz'],\n"
      "      ' '.join(d.attrs['channels']), repr(float(d[3, 1])), f['response'].dtype)\n";
  std::ofstream(dir_ / "read.py") << script;
  ASSERT_EQ(
      std::system((python + " " + (dir_ / "read.py").string() + " " + path + " > " + out).c_str()),
      0);
  const std::string text = read_text_file(out);
  EXPECT_NE(text.find("shaketable.run.v1 iter_2 (20000, 3) m 1000.0 X1 Y1 Z1 "), std::string::npos)
      << text;
  EXPECT_NE(text.find(" float32"), std::string::npos) << text;
  // Python's repr is the shortest round trip of the double: compare as numbers.
  const auto start = text.find("Z1 ") + 3;
  EXPECT_EQ(std::strtod(text.c_str() + start, nullptr), drive_(3, 1)) << text;
}

TEST_F(SignalFile, ACsvIsNotARunFile) {
  const std::string path = (dir_ / "iter_2.h5").string();
  std::ofstream(path) << "t_s,X1\n0,1\n";
  EXPECT_NE(error_of(path, "drive").find(path + ": not an HDF5 file"), std::string::npos)
      << error_of(path, "drive");
}

TEST_F(SignalFile, ATruncatedFileIsNamed) {
  const std::string path = write_run("iter_2.h5");
  fs::resize_file(path, fs::file_size(path) / 2);
  const std::string e = error_of(path, "response");
  EXPECT_EQ(e.rfind(path + ": ", 0), 0u) << e;
  EXPECT_EQ(e.find("no error"), std::string::npos);
}

TEST_F(SignalFile, AMissingDatasetOrFileIsNamed) {
  const std::string path = write_run("iter_2.h5");
  EXPECT_NE(error_of(path, "reference").find(path + ": reference: no such dataset"),
            std::string::npos)
      << error_of(path, "reference");
  EXPECT_NE(error_of((dir_ / "none.h5").string(), "drive").find("none.h5"), std::string::npos);
}

TEST_F(SignalFile, AForeignHdf5FileIsRefusedByItsSchema) {
  const std::string path = (dir_ / "foreign.h5").string();
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t dims[2] = {4, 1};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  const hid_t set =
      H5Dcreate2(f, "drive", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const double v[4] = {1, 2, 3, 4};
  H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
  H5Dclose(set);
  H5Sclose(space);
  H5Fclose(f);
  EXPECT_NE(error_of(path, "drive").find(path + ": schema: missing attribute"), std::string::npos)
      << error_of(path, "drive");
}

TEST_F(SignalFile, ADatasetOfTheWrongWidthIsNotWritten) {
  const std::string path = (dir_ / "bad.h5").string();
  const Eigen::MatrixXd two = Eigen::MatrixXd::Zero(10, 2);
  EXPECT_THROW(
      write_signal_file(path, "x", channels_, 1000.0, {{"drive", "m", SampleFormat::Float64, two}}),
      std::invalid_argument);
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(SignalFile, AnEmptyRunIsAValidFile) {
  const std::string path = (dir_ / "empty.h5").string();
  const Eigen::MatrixXd none(0, 3);
  write_signal_file(path, "x", channels_, 1000.0, {{"response", "g", SampleFormat::Float32, none}});
  EXPECT_EQ(read_signal_file(path, "response").samples.rows(), 0);
}

// libhdf5 overruns its buffers on a crafted file (tests/fuzz/campaign_folder/libhdf5/): the
// daemon reads back only files that carry its seal, checked before libhdf5 sees a byte.
TEST_F(SignalFile, ASealedFileReadsBackOnlyUnderItsOwnKeyAndUnchanged) {
  const FileSeal seal = FileSeal::random();
  const std::string path = (dir_ / "sealed.h5").string();
  write_signal_file(path, "iter_2", channels_, 1000.0,
                    {{"drive", "m", SampleFormat::Float64, drive_}}, &seal);
  EXPECT_EQ(read_signal_file(path, "drive", &seal).samples, drive_);
  EXPECT_EQ(read_signal_file(path, "drive").samples, drive_) << "shakectl reads it unsealed";
  EXPECT_EQ(read_text_file(path).rfind("shaketable-seal-v1 ", 0), 0u) << "in the user block";

  const auto refusal = [&](const std::string& p, const FileSeal& s) -> std::string {
    try {
      read_signal_file(p, "drive", &s);
    } catch (const config::InputError& e) {
      return e.what();
    }
    return "read";
  };
  EXPECT_NE(refusal(path, FileSeal::random()).find("its seal does not hold"), std::string::npos);
  std::string bytes = read_text_file(path);
  bytes[bytes.size() - 100] ^= 1;  // one bit of the data
  const std::string changed = (dir_ / "changed.h5").string();
  std::ofstream(changed, std::ios::binary) << bytes;
  EXPECT_NE(refusal(changed, seal).find(changed + ": its seal does not hold"), std::string::npos)
      << refusal(changed, seal);
  EXPECT_NE(refusal(write_run("unsealed.h5"), seal).find("carries no seal of the daemon"),
            std::string::npos);
}

// The reference's test vectors (SipHash paper, appendix A: key 00..0f, messages 00.. of
// length 0 and 15).
TEST(FileSealMac, IsSipHash24) {
  std::array<std::uint8_t, 16> key{};
  for (std::size_t i = 0; i < 16; ++i) key[i] = static_cast<std::uint8_t>(i);
  std::string message;
  EXPECT_EQ(siphash24(key, message), 0x726fdb47dd0e0e31ULL);
  for (int i = 0; i < 15; ++i) message.push_back(static_cast<char>(i));
  EXPECT_EQ(siphash24(key, message), 0xa129ca6149be45e5ULL);
}

TEST(FileSealKey, IsMadeOnceAndRefusedWhenOthersMayReadIt) {
  const fs::path key = fs::temp_directory_path() / ("shake-seal-key-" + std::to_string(getpid()));
  fs::remove(key);
  const FileSeal made = FileSeal::load_or_create(key.string());
  EXPECT_EQ(fs::status(key).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  const std::string file = made.sealed("an image");
  EXPECT_EQ(file.size(), kSealBytes + 8);
  EXPECT_EQ(FileSeal::load_or_create(key.string()).why_not_sealed(file), "") << "the same key";
  fs::permissions(key, fs::perms::group_read, fs::perm_options::add);
  try {
    FileSeal::load_or_create(key.string());
    ADD_FAILURE() << "a key others may read was used";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a file-seal key of this user"), std::string::npos);
  }
  fs::remove(key);
}

}  // namespace
}  // namespace shake::control::io_signal_file_test
