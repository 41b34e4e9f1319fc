// Campaign state on disk: exact round trip, resumption, and clear errors on bad files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>
#include <vector>

#include "config/diagnostic.hpp"
#include "control/iterate/spectral_iteration.hpp"
#include "control/iterate/state_file.hpp"
#include "test_iterate_plant.hpp"

namespace shake::control::iterate {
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

TEST_F(IterateStateFile, RoundTripIsExactAndTheCampaignResumes) {
  Campaign c;
  c.play(4);  // control, learning, control, learning: a learning run is next-but-one
  save_state(c.it.state(), path("state.bin"));
  const IterationState loaded = load_state(path("state.bin"));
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
  save_state(c.it.state(), path("good.bin"));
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
  newer[8] = 2;  // the version field follows the 8-byte magic
  write(path("newer.bin"), newer);
  expect_error(path("newer.bin"), "version", "version 2 is not supported");

  expect_error(path("missing.bin"), "", "cannot open");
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
}  // namespace shake::control::iterate
