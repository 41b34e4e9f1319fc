// The iteration state in HDF5 (control/iterate/state_hdf5.hpp), as campaigns keep it: exact
// round trips of every method's state, what h5py reads of it, its seal, and counts or shapes
// that lie named before anything is allocated from them.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "config/diagnostic.hpp"
#include "control/io/file_seal.hpp"
#include "control/io/text_file.hpp"
#include "control/iterate/spectral_iteration.hpp"
#include "control/iterate/state_file.hpp"
#include "test_iterate_plant.hpp"

namespace shake::control::iterate::iterate_state_hdf5_test {
namespace {

namespace fs = std::filesystem;
using testing::LinearPlant;

/// A state after `runs` table runs of `method` on n channels x `lines`, noise floor included.
IterationState played_state(config::IterationMethod method, int runs, Eigen::Index n = 3,
                            Eigen::Index lines = 90) {
  std::mt19937_64 rng(11);
  LinearPlant plant{testing::random_near_identity(n, lines, rng, 0.3)};
  const Spectra r = testing::random_spectra(n, lines, rng);
  config::IterationConfig settings;
  settings.method = method;
  settings.secant_band_hz = 4.0;
  SpectralIteration it(r,
                       testing::product(testing::inverse(plant.h),
                                        testing::random_near_identity(n, lines, rng, 0.4)),
                       settings, Spectra::Constant(n, lines, cplx(1e-4, 0.0)), 1.0);
  for (int i = 0; i < runs; ++i) it.record_response(plant.respond(it.planned_drive()));
  return it.state();
}

void expect_same(const IterationState& a, const IterationState& b) {
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.next_kind, b.next_kind);
  EXPECT_EQ(a.iteration, b.iteration);
  EXPECT_EQ(a.learning_runs, b.learning_runs);
  EXPECT_EQ(a.control_runs, b.control_runs);
  EXPECT_EQ(a.has_response, b.has_response);
  EXPECT_TRUE(a.reference == b.reference);
  EXPECT_TRUE(a.noise_floor == b.noise_floor);
  EXPECT_TRUE(a.drive == b.drive);
  EXPECT_TRUE(a.response == b.response);
  EXPECT_TRUE(a.planned == b.planned);
  EXPECT_TRUE(a.impedance.data() == b.impedance.data());
  EXPECT_TRUE(a.alpha == b.alpha);
  EXPECT_TRUE((a.active == b.active).all());
  EXPECT_TRUE((a.frozen == b.frozen).all());
  EXPECT_TRUE((a.gain_source == b.gain_source).all());
  EXPECT_TRUE((a.broyden == b.broyden).all());
  EXPECT_EQ(a.band_lines, b.band_lines);
  EXPECT_TRUE(a.model_input == b.model_input);
  EXPECT_TRUE(a.model_planned == b.model_planned);
  EXPECT_TRUE(a.band_uu.data() == b.band_uu.data());
  EXPECT_TRUE(a.band_yu.data() == b.band_yu.data());
  EXPECT_TRUE(a.line_fit == b.line_fit);
}

class StateHdf5 : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(SHAKE_BINARY_DIR) / "test_iterate_state_hdf5" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  [[nodiscard]] std::string path(const char* name) const { return (dir_ / name).string(); }
  static std::string error_of(const std::string& p, const FileSeal* seal = nullptr) {
    try {
      (void)load_state(p, seal);
    } catch (const config::InputError& e) {
      return e.diagnostics().at(0).key + ": " + e.diagnostics().at(0).message;
    }
    return "no error";
  }
  /// Opens an unsealed state file for writing and applies `change` to it (a forger's tool).
  static void edit(const std::string& p, const std::function<void(hid_t)>& change) {
    const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    change(f);
    H5Fclose(f);
  }
  static void set_int(hid_t f, const char* name, std::int64_t v) {
    const hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT64, &v);
    H5Aclose(a);
  }
  fs::path dir_;
};

TEST_F(StateHdf5, EveryMethodsStateComesBackExactly) {
  for (auto method : {config::IterationMethod::Traditional, config::IterationMethod::Adaptive,
                      config::IterationMethod::Secant}) {
    const IterationState st = played_state(method, 3);
    save_state(st, path("state.h5"));
    expect_same(load_state(path("state.h5")), st);
  }
}

TEST_F(StateHdf5, IsSmallerThanTheRawState) {
  // Random spectra on every line (the worst case for packing); 6 channels as the shipped rigs.
  const IterationState st = played_state(config::IterationMethod::Secant, 3, 6, 4000);
  save_state(st, path("state.h5"));
  save_state(st, path("state.bin"), StateEncoding::Packed);
  save_state(st, path("raw.bin"), StateEncoding::Raw);
  const auto h5 = fs::file_size(path("state.h5")), packed = fs::file_size(path("state.bin")),
             raw = fs::file_size(path("raw.bin"));
  std::printf("state of 6 channels x 4000 lines: raw %zu, packed %zu, HDF5 %zu bytes\n",
              static_cast<std::size_t>(raw), static_cast<std::size_t>(packed),
              static_cast<std::size_t>(h5));
  EXPECT_LT(h5, raw) << "shuffle and deflate pack it";
}

TEST_F(StateHdf5, H5pyReadsTheCountsAndTheComplexSpectra) {
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  if (std::system((python + " -c 'import h5py' 2>/dev/null").c_str()) != 0) {
    FAIL() << "python3-h5py is not installed (.ci/install-deps.sh installs it)";
  }
  const IterationState st = played_state(config::IterationMethod::Adaptive, 2);
  save_state(st, path("state.h5"));
  const std::string out = path("h5py.txt");
  std::ofstream(path("read.py"))
      << "import h5py, sys\n"
         "f = h5py.File(sys.argv[1], 'r')\n"
         "r = f['reference']\n"
         "print(f.attrs['schema'], f.attrs['method'], int(f.attrs['channels']),\n"
         "      int(f.attrs['lines']), r.shape, r.dtype, f['impedance'].shape,\n"
         "      repr(complex(r[5, 2])))\n";
  ASSERT_EQ(
      std::system((python + " " + path("read.py") + " " + path("state.h5") + " > " + out).c_str()),
      0);
  const std::string text = read_text_file(out);
  EXPECT_NE(text.find("shaketable.state.v1 adaptive 3 90 (90, 3) complex128 (90, 3, 3) "),
            std::string::npos)
      << text;
  const auto at = text.find("((") + 1;
  EXPECT_NE(text.find(std::to_string(st.reference(2, 5).real()).substr(0, 6), at),
            std::string::npos)
      << text << " (reference line 5, channel 2: " << st.reference(2, 5) << ")";
}

TEST_F(StateHdf5, ASealedStateMustKeepItsSealForTheDaemon) {
  const IterationState st = played_state(config::IterationMethod::Secant, 2);
  const FileSeal seal = FileSeal::random();
  save_state(st, path("state.h5"), StateEncoding::Hdf5, &seal);
  expect_same(load_state(path("state.h5"), &seal), st);
  expect_same(load_state(path("state.h5")), st);  // shakectl, h5py: the seal is a user block
  std::string bytes = read_text_file(path("state.h5"));
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x01);
  std::ofstream(path("changed.h5"), std::ios::binary) << bytes;
  EXPECT_NE(error_of(path("changed.h5"), &seal).find("seal does not hold"), std::string::npos)
      << error_of(path("changed.h5"), &seal);
  save_state(st, path("unsealed.h5"));
  EXPECT_NE(error_of(path("unsealed.h5"), &seal).find("carries no seal"), std::string::npos)
      << error_of(path("unsealed.h5"), &seal);
}

TEST_F(StateHdf5, CountsThatDescribeAHugeStateAreRefusedBeforeAnythingIsAllocated) {
  save_state(played_state(config::IterationMethod::Adaptive, 1), path("state.h5"));
  edit(path("state.h5"), [](hid_t f) {
    set_int(f, "channels", 64);
    set_int(f, "lines", std::int64_t{1} << 26);
  });
  EXPECT_NE(error_of(path("state.h5")).find("lines: 64 channels x 67108864 lines describe"),
            std::string::npos)
      << error_of(path("state.h5"));
}

TEST_F(StateHdf5, ADatasetOfAnotherShapeOrACountOutOfRangeIsNamed) {
  save_state(played_state(config::IterationMethod::Adaptive, 1), path("state.h5"));
  fs::copy_file(path("state.h5"), path("lines.h5"));
  edit(path("lines.h5"), [](hid_t f) { set_int(f, "lines", 89); });
  EXPECT_NE(
      error_of(path("lines.h5")).find("reference: shape 90 x 3, the root's counts give 89 x 3"),
      std::string::npos)
      << error_of(path("lines.h5"));
  fs::copy_file(path("state.h5"), path("kind.h5"));
  edit(path("kind.h5"), [](hid_t f) { set_int(f, "next_kind", 7); });
  EXPECT_EQ(error_of(path("kind.h5")), "next_kind: 7 is outside [0, 1]");
  fs::copy_file(path("state.h5"), path("gone.h5"));
  edit(path("gone.h5"), [](hid_t f) { H5Ldelete(f, "planned", H5P_DEFAULT); });
  EXPECT_EQ(error_of(path("gone.h5")), "planned: missing dataset");
}

TEST_F(StateHdf5, ACorruptChunkFailsItsChecksum) {
  save_state(played_state(config::IterationMethod::Secant, 2, 6, 4000), path("state.h5"));
  std::string bytes = read_text_file(path("state.h5"));
  // In the middle of the compressed data (the file is mostly chunks), far from the superblock.
  for (std::size_t at = bytes.size() / 2; at < bytes.size() / 2 + 64; ++at) bytes[at] ^= 0x5a;
  std::ofstream(path("corrupt.h5"), std::ios::binary) << bytes;
  const std::string e = error_of(path("corrupt.h5"));
  EXPECT_NE(e, "no error");
  EXPECT_EQ(e.find("std::"), std::string::npos) << e;
}

}  // namespace
}  // namespace shake::control::iterate::iterate_state_hdf5_test
