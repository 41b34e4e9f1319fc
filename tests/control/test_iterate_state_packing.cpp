// The packed iteration state of earlier versions (state_file.hpp's StateEncoding::Packed): the same
// state as the raw file, a fraction of its size when lines are empty (outside the band), and
// damaged packing named before anything is allocated from it.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>

#include "config/diagnostic.hpp"
#include "control/io/atomic_write.hpp"
#include "control/io/shuffle_deflate.hpp"
#include "control/io/text_file.hpp"
#include "control/iterate/state_file.hpp"

namespace shake::control::iterate::iterate_state_packing_test {
namespace {

namespace fs = std::filesystem;

/// A traditional-method state of 6 channels on 4000 lines, iterated on 200 of them (the band):
/// the reference and response are noise-like everywhere, drive and impedance zero outside.
IterationState band_limited_state() {
  constexpr Eigen::Index n = 6, lines = 4000, band = 200;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  const auto noisy = [&](Eigen::Index rows, Eigen::Index cols) {
    Spectra s(rows, cols);
    for (Eigen::Index i = 0; i < s.size(); ++i) s.data()[i] = cplx(g(rng), g(rng));
    return s;
  };
  IterationState st;
  st.method = config::IterationMethod::Traditional;
  st.has_response = true;
  st.control_runs = 2;
  st.iteration = 2;
  st.reference = noisy(n, lines);
  st.noise_floor = noisy(n, lines).cwiseAbs().cast<cplx>();
  st.response = noisy(n, lines);
  st.drive = Spectra::Zero(n, lines);
  st.drive.leftCols(band) = noisy(n, band);
  st.planned = st.drive;
  st.impedance = LineMatrices(n, n, lines);
  st.impedance.data().setZero();
  st.impedance.data().leftCols(n * band) = noisy(n, n * band);
  st.alpha = Eigen::VectorXcd::Constant(lines, cplx(0.5, 0.0));
  st.active = LineFlags::Zero(lines);
  st.active.head(band).setOnes();
  st.frozen = LineFlags::Zero(lines);
  st.gain_source = Eigen::Array<GainSource, Eigen::Dynamic, 1>::Constant(lines, GainSource::None);
  st.broyden =
      Eigen::Array<BroydenOutcome, Eigen::Dynamic, 1>::Constant(lines, BroydenOutcome::None);
  return st;
}

class StatePacking : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(SHAKE_BINARY_DIR) / "test_iterate_state_packing" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  [[nodiscard]] std::string path(const char* name) const { return (dir_ / name).string(); }
  static std::string error_of(const std::string& p) {
    try {
      (void)load_state(p);
    } catch (const config::InputError& e) {
      return e.diagnostics().at(0).key + ": " + e.diagnostics().at(0).message;
    }
    return "no error";
  }
  fs::path dir_;
};

TEST_F(StatePacking, PackedIsTheRawStateInAFractionOfTheBytes) {
  const IterationState st = band_limited_state();
  save_state(st, path("raw.bin"), StateEncoding::Raw);
  save_state(st, path("packed.bin"), StateEncoding::Packed);
  const auto raw = fs::file_size(path("raw.bin")), packed = fs::file_size(path("packed.bin"));
  // Drive, planned and impedance are 70 % of the raw bytes and zero outside the band; the
  // noise-like spectra (6 % of the raw bytes zeroed) keep about 90 % of theirs.
  EXPECT_LT(packed, raw * 40 / 100) << raw << " -> " << packed;
  const IterationState a = load_state(path("raw.bin")), b = load_state(path("packed.bin"));
  EXPECT_TRUE(a.reference == b.reference && a.response == b.response && a.drive == b.drive);
  EXPECT_TRUE(a.impedance.data() == b.impedance.data());
  EXPECT_TRUE(b.noise_floor == st.noise_floor && b.alpha == st.alpha);
  EXPECT_EQ(b.method, st.method);
  EXPECT_EQ(b.table_runs(), 2);
}

TEST_F(StatePacking, TheVersionWordSaysPackedAndWhichImage) {
  save_state(band_limited_state(), path("packed.bin"), StateEncoding::Packed);
  const std::string bytes = read_text_file(path("packed.bin"));
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, 0x10000u | kStateFileVersion);
}

TEST_F(StatePacking, ATruncatedOrDamagedPackingIsNamed) {
  save_state(band_limited_state(), path("packed.bin"), StateEncoding::Packed);
  const std::string good = read_text_file(path("packed.bin"));
  write_file_atomically(path("short.bin"), good.substr(0, good.size() / 2));
  EXPECT_NE(error_of(path("short.bin")).find("checksum: the file is corrupt or truncated"),
            std::string::npos)
      << error_of(path("short.bin"));
  std::string flipped = good;
  flipped[good.size() / 3] = static_cast<char>(flipped[good.size() / 3] ^ 0x5a);
  write_file_atomically(path("flipped.bin"), flipped);
  EXPECT_EQ(error_of(path("flipped.bin")).rfind("checksum: ", 0), 0u)
      << error_of(path("flipped.bin"));
}

TEST_F(StatePacking, AnAnnouncedSizeBeyondAnyStateIsRefusedBeforeAllocating) {
  save_state(band_limited_state(), path("packed.bin"), StateEncoding::Packed);
  std::string bytes = read_text_file(path("packed.bin"));
  const std::uint64_t huge = std::uint64_t{1} << 40;
  std::memcpy(bytes.data() + 16, &huge, 8);  // after magic, version word, byte-order mark
  write_file_atomically(path("huge.bin"), bytes);
  EXPECT_NE(error_of(path("huge.bin")).find("size: announces 1099511627776 bytes"),
            std::string::npos)
      << error_of(path("huge.bin"));
}

TEST_F(StatePacking, AnnouncedAndPackedSizesMustAgree) {
  save_state(band_limited_state(), path("packed.bin"), StateEncoding::Packed);
  std::string bytes = read_text_file(path("packed.bin"));
  std::uint64_t size = 0;
  std::memcpy(&size, bytes.data() + 16, 8);
  size += 8;
  std::memcpy(bytes.data() + 16, &size, 8);
  write_file_atomically(path("longer.bin"), bytes);
  EXPECT_NE(error_of(path("longer.bin")).find("announced"), std::string::npos)
      << error_of(path("longer.bin"));
}

TEST(ShuffleDeflate, RoundTripsEveryElementSizeAndRemainder) {
  std::mt19937 rng(3);
  for (const std::size_t size : {0u, 1u, 7u, 8u, 17u, 1000u, 65537u}) {
    std::string raw(size, '\0');
    for (auto& c : raw) c = static_cast<char>(rng() & 0x0f);
    for (const std::size_t k : {1u, 4u, 8u, 16u}) {
      EXPECT_EQ(inflate_unshuffle(shuffle_deflate(raw, k), size, k), raw) << size << " " << k;
    }
  }
}

TEST(ShuffleDeflate, AnAnnouncedSizeLargerThanTheDataIsNamed) {
  const std::string packed = shuffle_deflate(std::string(1000, 'x'), 8);
  try {
    (void)inflate_unshuffle(packed, std::size_t{1} << 30, 8);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("holds 1000 bytes, 1073741824 announced"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)inflate_unshuffle(packed, 999, 8), std::runtime_error)
      << "more than announced";
}

TEST(ShuffleDeflate, ShufflingPacksDoublesTighterThanDeflateAlone) {
  // A smooth signal: its doubles share sign and exponent bytes, which shuffling groups.
  std::vector<double> x(20000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(0.01 * static_cast<double>(i));
  const std::string_view raw(reinterpret_cast<const char*>(x.data()), x.size() * 8);
  EXPECT_LT(shuffle_deflate(raw, 8).size(), shuffle_deflate(raw, 1).size() * 9 / 10);
}

}  // namespace
}  // namespace shake::control::iterate::iterate_state_packing_test
