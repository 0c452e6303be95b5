// rinskit paper --quick: the main job, shortened, writes a whole report.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/cli.hpp"

namespace {
using ::testing::HasSubstr;

TEST(PaperCli, QuickRunWritesEverySection) {
  rinskit::test::TempDir d("paper");
  const auto r = rinskit::test::run_cli("paper --quick --jobs 2 --out " + d / "out");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string report = rinskit::test::read_file(d / "out/report.md");
  for (const char* section : {"## Table 2", "## Eq. (9)", "## Table 3", "## Section 2.2", "## Fig. 3", "## Table 4",
                              "## Table 5", "## Fig. 4", "dwell sweep", "## One error source", "seeds per scheme",
                              "## Real data"})
    EXPECT_THAT(report, HasSubstr(section));
  EXPECT_THAT(report, ::testing::Not(HasSubstr("failed")));
  // The real recording is in the repository (data/recordings/), so that section is never skipped.
  EXPECT_THAT(report, ::testing::Not(HasSubstr("was not found")));
  // Table 3's 16-sequence mean, as the paper prints it.
  EXPECT_THAT(report, HasSubstr("| mean | 5/2*E13+3/2*E31 | -E31 |"));
}

}  // namespace
