#include "rinskit/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "rinskit/io/errors.hpp"

namespace rinskit::io {
namespace {
namespace fs = std::filesystem;

TEST(AtomicFile, WritesWholeAndLeavesNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / "rinskit_atomic_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string p = (dir / "a.txt").string();
  write_file_atomically(p, "first\n");
  write_file_atomically(p, "second\n");
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "second\n");
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
  EXPECT_EQ(n, 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, UnwritablePlaceThrowsInputError) {
  EXPECT_THROW(write_file_atomically("/nonexistent-dir/x.txt", "x"), InputError);
}

}  // namespace
}  // namespace rinskit::io
