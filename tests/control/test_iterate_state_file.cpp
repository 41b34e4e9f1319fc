// Campaign state on disk: exact round trip, resumption, and clear errors on bad files.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <complex>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>
#include <vector>

#include "config/diagnostic.hpp"
#include "control/iterate/spectral_iteration.hpp"
#include "control/iterate/state_file.hpp"
#include "test_iterate_plant.hpp"

namespace shake::control::iterate::iterate_state_file_test {
namespace {

namespace fs = std::filesystem;
using testing::LinearPlant;

class IterateStateFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(SHAKE_BINARY_DIR) / "test_iterate_state_file" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  [[nodiscard]] std::string path(const char* name) const { return (dir_ / name).string(); }

  static std::vector<char> read(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  static void write(const std::string& p, const std::vector<char>& bytes) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  /// load_state must fail naming the file and `key`, with `words` in the message.
  static void expect_error(const std::string& p, const std::string& key, const std::string& words) {
    try {
      (void)load_state(p);
      FAIL() << "no error for " << p;
    } catch (const config::InputError& e) {
      ASSERT_FALSE(e.diagnostics().empty());
      EXPECT_EQ(e.diagnostics()[0].file, p);
      EXPECT_EQ(e.diagnostics()[0].key, key);
      EXPECT_NE(e.diagnostics()[0].message.find(words), std::string::npos) << e.what();
    }
  }

  fs::path dir_;
};

struct Campaign {
  std::mt19937_64 rng{31};
  LinearPlant plant{testing::random_near_identity(4, 120, rng, 0.3)};
  Spectra r = testing::random_spectra(4, 120, rng);
  config::IterationConfig settings;
  SpectralIteration it;

  Campaign()
      : it(r,
           testing::product(testing::inverse(plant.h),
                            testing::random_near_identity(4, 120, rng, 0.5)),
           settings, Spectra::Constant(4, 120, cplx(1e-4, 0.0))) {
    plant.noise_rms = 1e-4;
  }
  void play(int runs) {
    for (int i = 0; i < runs; ++i) it.record_response(plant.respond(it.planned_drive()));
  }
};

class IterateStateEncodings : public IterateStateFile,
                              public ::testing::WithParamInterface<StateEncoding> {};

TEST_P(IterateStateEncodings, RoundTripIsExactAndTheCampaignResumes) {
  Campaign c;
  c.play(4);  // control, learning, control, learning: a learning run is next-but-one
  save_state(c.it.state(), path("state"), GetParam());
  const IterationState loaded = load_state(path("state"));
  const IterationState& st = c.it.state();
  EXPECT_EQ(loaded.method, st.method);
  EXPECT_EQ(loaded.next_kind, st.next_kind);
  EXPECT_EQ(loaded.iteration, st.iteration);
  EXPECT_EQ(loaded.table_runs(), 4);
  EXPECT_TRUE(loaded.reference == st.reference);
  EXPECT_TRUE(loaded.noise_floor == st.noise_floor);
  EXPECT_TRUE(loaded.drive == st.drive);
  EXPECT_TRUE(loaded.planned == st.planned);
  EXPECT_TRUE(loaded.impedance.data() == st.impedance.data());
  EXPECT_TRUE(loaded.alpha == st.alpha);
  EXPECT_TRUE((loaded.frozen == st.frozen).all());
  EXPECT_TRUE((loaded.gain_source == st.gain_source).all());

  SpectralIteration resumed(loaded, c.settings);
  for (int i = 0; i < 3; ++i) {
    const Spectra response = c.plant.respond(c.it.planned_drive());
    ASSERT_TRUE(resumed.planned_drive() == c.it.planned_drive()) << "run " << i;
    c.it.record_response(response);
    resumed.record_response(response);
  }
  EXPECT_TRUE(resumed.impedance().data() == c.it.impedance().data());
  // Only the target file remains: the temporary was renamed over it.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

// HDF5 (what campaigns write) and the two binary layouts of earlier folders (still read).
INSTANTIATE_TEST_SUITE_P(Every, IterateStateEncodings,
                         ::testing::Values(StateEncoding::Hdf5, StateEncoding::Packed,
                                           StateEncoding::Raw));

TEST_F(IterateStateFile, AVersion3SecantStateResumesWithTheFrfAsItsPrior) {
  // Version 3 kept six rows of per-line fits; version 4 adds the band fit's prior (D0's gain
  // against rest). A campaign saved by version 3 resumes with the FRF as its prior, c0 = 1.
  std::mt19937_64 rng{37};
  const Eigen::Index lines = 120;
  LinearPlant plant{testing::random_near_identity(4, lines, rng, 0.3)};
  const Spectra r = testing::random_spectra(4, lines, rng);
  LineMatrices j0 = testing::inverse(plant.h);
  for (Eigen::Index l = 0; l < lines; ++l) j0[l] *= std::polar(0.5, 2.0);  // D0 shows a gain
  config::IterationConfig settings;
  settings.method = config::IterationMethod::Secant;
  plant.noise_rms = 0.01;  // a ridge that the prior shows in
  SpectralIteration it(r, j0, settings, plant.noise_floor());
  for (int i = 0; i < 2; ++i) it.record_response(plant.respond(it.planned_drive()));
  const auto prior = it.state().line_fit.row(kLineFitPrior).array();
  ASSERT_GT((prior - cplx(1.0, 0.0)).abs().maxCoeff(), 0.5);
  save_state(it.state(), path("v4.bin"), StateEncoding::Raw);
  // The same file as version 3 wrote it: the fits without their last row, a new checksum.
  const std::vector<char> v4 = read(path("v4.bin"));
  const std::size_t row = sizeof(cplx), checksum = sizeof(std::uint64_t);
  const std::size_t fits = row * static_cast<std::size_t>(kLineFitRows * lines);
  std::vector<char> v3(v4.begin(), v4.end() - static_cast<std::ptrdiff_t>(checksum + fits));
  const char* fit = v4.data() + v4.size() - checksum - fits;
  for (Eigen::Index l = 0; l < lines; ++l) {
    const char* column = fit + row * static_cast<std::size_t>(l * kLineFitRows);
    v3.insert(v3.end(), column, column + row * static_cast<std::size_t>(kLineFitPrior));
  }
  const std::uint32_t three = 3;
  std::memcpy(v3.data() + 8, &three, sizeof(three));  // the version follows the 8-byte magic
  std::uint64_t h = 1469598103934665603ull;           // FNV-1a, as the file's checksum
  for (const char ch : v3) {
    h ^= static_cast<unsigned char>(ch);
    h *= 1099511628211ull;
  }
  const char* hb = reinterpret_cast<const char*>(&h);
  v3.insert(v3.end(), hb, hb + checksum);
  write(path("v3.bin"), v3);

  const IterationState loaded = load_state(path("v3.bin"));
  ASSERT_EQ(loaded.line_fit.rows(), kLineFitRows);
  EXPECT_TRUE(loaded.line_fit.topRows(kLineFitPrior) == it.state().line_fit.topRows(kLineFitPrior));
  EXPECT_TRUE((loaded.line_fit.row(kLineFitPrior).array() == cplx(1.0, 0.0)).all());
  // Its next step is that of the version 4 state with the prior set to 1, not the saved one.
  IterationState with_frf_prior = load_state(path("v4.bin"));
  with_frf_prior.line_fit.row(kLineFitPrior).setConstant(cplx(1.0, 0.0));
  SpectralIteration resumed(loaded, settings), expected(with_frf_prior, settings),
      saved(load_state(path("v4.bin")), settings);
  const Spectra response = plant.respond(resumed.planned_drive());
  for (SpectralIteration* s : {&resumed, &expected, &saved}) s->record_response(response);
  EXPECT_TRUE(resumed.planned_drive() == expected.planned_drive());
  EXPECT_FALSE(resumed.planned_drive() == saved.planned_drive());
}

TEST_F(IterateStateFile, OverwritingKeepsAValidFile) {
  Campaign c;
  c.play(1);
  save_state(c.it.state(), path("state.bin"));
  c.play(2);
  save_state(c.it.state(), path("state.bin"));
  EXPECT_EQ(load_state(path("state.bin")).table_runs(), 3);
}

TEST_F(IterateStateFile, CorruptTruncatedForeignAndNewerFilesAreRefused) {
  Campaign c;
  c.play(2);
  save_state(c.it.state(), path("good.bin"), StateEncoding::Packed);  // an earlier version's
  const std::vector<char> good = read(path("good.bin"));

  std::vector<char> flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x10);
  write(path("flipped.bin"), flipped);
  expect_error(path("flipped.bin"), "checksum", "corrupt");

  write(path("short.bin"), std::vector<char>(good.begin(), good.begin() + 1000));
  expect_error(path("short.bin"), "checksum", "corrupt");

  write(path("tiny.bin"), std::vector<char>(good.begin(), good.begin() + 10));
  expect_error(path("tiny.bin"), "version", "truncated");

  std::vector<char> foreign = good;
  foreign[0] = 'X';
  write(path("foreign.bin"), foreign);
  expect_error(path("foreign.bin"), "magic", "not an iteration state file");

  std::vector<char> newer = good;
  newer[8] = static_cast<char>(kStateFileVersion + 1);  // the version follows the 8-byte magic
  write(path("newer.bin"), newer);
  expect_error(path("newer.bin"), "version",
               "version " + std::to_string(kStateFileVersion + 1) + " is not supported");

  expect_error(path("missing.bin"), "", "cannot open");
}

/// The pid of a child that has exited and been reaped: no process has it (until reused).
pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

/// `bytes` with its trailing FNV-1a checksum recomputed, as a writer of that content would.
std::vector<char> with_checksum(std::vector<char> bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i + 8 < bytes.size(); ++i)
    h = (h ^ static_cast<unsigned char>(bytes[i])) * 1099511628211ull;
  std::memcpy(bytes.data() + bytes.size() - 8, &h, 8);
  return bytes;
}

// Found by fuzzing: a header announcing 64 channels x 2^26 lines (with a right checksum)
// made the reader allocate 68 GB for the first spectrum before it noticed the file was short.
TEST_F(IterateStateFile, HeaderSizesMustMatchTheFileBeforeAnythingIsAllocated) {
  Campaign c;
  c.play(1);
  save_state(c.it.state(), path("good.bin"), StateEncoding::Raw);  // the header in the open
  std::vector<char> bytes = read(path("good.bin"));
  const std::int64_t channels = 64, lines = std::int64_t{1} << 26;
  std::memcpy(bytes.data() + 32, &channels, 8);  // after magic, version, mark, 4 flags, 3 counters
  std::memcpy(bytes.data() + 40, &lines, 8);
  write(path("huge.bin"), with_checksum(bytes));
  expect_error(path("huge.bin"), "lines", "64 channels x 67108864 lines need");
}

// A save killed between creating its temporary and renaming it (kill -9, power loss) left
// `state.bin.tmp.<pid>` behind for good. The next save or load of the same file removes the
// temporaries of processes that are gone, and nothing else.
TEST_F(IterateStateFile, StaleTemporariesOfTheSameFileAreRemovedBySaveAndLoad) {
  Campaign c;
  c.play(1);
  const std::string target = path("state.bin");
  const auto touch = [](const std::string& p) { std::ofstream(p) << "partial"; };
  const std::string stale = target + ".tmp." + std::to_string(dead_pid());
  const std::string live = target + ".tmp." + std::to_string(::getppid());  // alive: kept
  const std::vector<std::string> foreign = {path("other.bin.tmp.1234567"), target + ".tmp.notapid",
                                            target + ".tmp.", target + ".tmp.12x", target + ".bak"};
  touch(stale);
  touch(live);
  for (const auto& f : foreign) touch(f);
  save_state(c.it.state(), target);
  EXPECT_FALSE(fs::exists(stale)) << "the temporary of a dead process was left behind";
  EXPECT_TRUE(fs::exists(live));
  for (const auto& f : foreign) EXPECT_TRUE(fs::exists(f)) << f;

  const std::string stale_again = target + ".tmp." + std::to_string(dead_pid());
  touch(stale_again);
  EXPECT_EQ(load_state(target).table_runs(), 1);
  EXPECT_FALSE(fs::exists(stale_again)) << "load left the stale temporary";
  // Our own pid: a restarted daemon can get its old pid back, and no save of ours is running.
  const std::string own = target + ".tmp." + std::to_string(::getpid());
  touch(own);
  (void)load_state(target);
  EXPECT_FALSE(fs::exists(own));
}

TEST_F(IterateStateFile, ResumingWithTheOtherMethodIsRefused) {
  Campaign c;
  c.play(1);
  config::IterationConfig traditional = c.settings;
  traditional.method = config::IterationMethod::Traditional;
  EXPECT_THROW(SpectralIteration(c.it.state(), traditional), std::invalid_argument);
}

TEST_F(IterateStateFile, UnwritablePathRaisesASystemError) {
  Campaign c;
  EXPECT_THROW(save_state(c.it.state(), path("no/such/dir/state.bin")), std::system_error);
}

}  // namespace
}  // namespace shake::control::iterate::iterate_state_file_test
