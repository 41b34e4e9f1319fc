// What a loader reads: regular files only, of a bounded size, and numbers that are numbers.
// (`shakectl reference info /dev/zero` read for ever; a FIFO blocked the reader.)
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "config/diagnostic.hpp"
#include "control/io/text_file.hpp"

namespace io_text_file_test {
namespace {

using namespace shake::control;
namespace fs = std::filesystem;

std::string error_of(const std::string& path, std::size_t max_bytes = kMaxTextFileBytes) {
  try {
    read_text_file(path, max_bytes);
  } catch (const shake::config::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(IoTextFile, OnlyRegularFilesOfBoundedSizeAreRead) {
  const fs::path dir = fs::path(SHAKE_BINARY_DIR) / "test_io_text_file";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string fifo = (dir / "fifo").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(error_of(fifo), fifo + ": not a regular file");  // and returns: nobody writes it
  EXPECT_EQ(error_of("/dev/zero"), "/dev/zero: not a regular file");
  EXPECT_EQ(error_of(dir.string()), dir.string() + ": not a regular file");
  const std::string file = (dir / "ten.txt").string();
  std::ofstream(file) << "0123456789";
  EXPECT_EQ(read_text_file(file, 10), "0123456789");
  EXPECT_EQ(error_of(file, 9), file + ": the file has 10 bytes, more than the 9 a loader reads");
  EXPECT_EQ(error_of((dir / "missing").string()),
            (dir / "missing").string() + ": cannot open the file: No such file or directory");
}

TEST(IoTextFile, NumbersAreFiniteAndIntegersInRange) {
  double d = 0.0;
  EXPECT_TRUE(parse_double(" +1.5e3\r", d));
  EXPECT_EQ(d, 1500.0);
  EXPECT_FALSE(parse_double("1e400", d));
  EXPECT_FALSE(parse_double("nan", d));
  EXPECT_FALSE(parse_double("1.5x", d));
  long long i = 0;
  EXPECT_TRUE(parse_integer(" 4096 ", i, 2, 1 << 20));
  EXPECT_EQ(i, 4096);
  EXPECT_FALSE(parse_integer("1e300", i, 2, 1 << 20));
  EXPECT_FALSE(parse_integer("4096.5", i, 2, 1 << 20));
  EXPECT_FALSE(parse_integer("99999999999999999999", i, 2, 1 << 20));
  EXPECT_FALSE(parse_integer("1", i, 2, 1 << 20));
}

}  // namespace
}  // namespace io_text_file_test
