// One atomic writer for every file (control/io/atomic_write.hpp, issue 24): a symlink planted
// at the temporary's name redirects nothing, a leftover temporary blocks nothing, and errors
// carry errno's words.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "control/io/atomic_write.hpp"

namespace shake::control::atomic_write_test {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class AtomicWrite : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::path(::testing::TempDir()) / ("atomic-write-" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};

TEST_F(AtomicWrite, ASymlinkPlantedAtTheTemporaryRedirectsNothing) {
  // The trial: a viewer's symlink at results.csv.tmp.<pid> made a motion user's save overwrite
  // the file it pointed to.
  const fs::path target = dir / "results.csv";
  const fs::path private_file = dir / "private.key";
  std::ofstream(private_file) << "secret\n";
  fs::create_symlink(private_file,
                     dir / ("results.csv.tmp." + std::to_string(::getpid())));
  write_file_atomically(target.string(), "t_s,X1\n0,0\n");
  EXPECT_EQ(read(private_file), "secret\n") << "the symlink's target is untouched";
  EXPECT_EQ(read(target), "t_s,X1\n0,0\n");
  EXPECT_FALSE(fs::is_symlink(target));
  EXPECT_FALSE(fs::exists(dir / ("results.csv.tmp." + std::to_string(::getpid()))));
}

TEST_F(AtomicWrite, ALeftoverTemporaryNeverBlocksTheNextWrite) {
  const fs::path target = dir / "frf.csv";
  std::ofstream(dir / ("frf.csv.tmp." + std::to_string(::getpid()))) << "half a file";
  write_file_atomically(target.string(), "whole\n");
  EXPECT_EQ(read(target), "whole\n");
  write_file_atomically(target.string(), "again\n");
  EXPECT_EQ(read(target), "again\n");
}

TEST_F(AtomicWrite, AFailureNamesThePathAndErrnosWords) {
  try {
    write_file_atomically((dir / "missing" / "f.csv").string(), "x");
    FAIL() << "no error";
  } catch (const std::system_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir / "missing" / "f.csv").string()), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace shake::control::atomic_write_test
