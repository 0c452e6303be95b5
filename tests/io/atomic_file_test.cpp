#include "rinskit/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "rinskit/io/errors.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::io {
namespace {
namespace fs = std::filesystem;

TEST(AtomicFile, WritesWholeAndLeavesNoTemporary) {
  const rinskit::test::TempDir tmp("atomic_test");
  const fs::path& dir = tmp.path();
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
}

TEST(AtomicFile, UnwritablePlaceThrowsInputError) {
  EXPECT_THROW(write_file_atomically("/nonexistent-dir/x.txt", "x"), InputError);
}

}  // namespace
}  // namespace rinskit::io
