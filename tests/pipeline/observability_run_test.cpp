// pipeline::observe_scheme: Table 4's fan48 column, and errors that name the scheme.
#include "rinskit/pipeline/observability_run.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {
namespace {

TEST(ObserveScheme, Table4Fan48) {
  ObservabilitySettings c;
  c.covariance = false;
  const ObservabilityReport r = observe_scheme(io::load_scheme("fan48"), c, "fan48");
  ASSERT_GE(r.som.rank.size(), 7u);
  const int paper[] = {12, 17, 23, 29, 30, 30, 30};
  for (int k = 0; k < 7; ++k) EXPECT_EQ(r.som.rank[static_cast<size_t>(k)], paper[k]) << k;
  EXPECT_EQ(r.sequences, 48);
  EXPECT_FALSE(r.cov);
}

TEST(ObserveScheme, BadSiteNamesTheScheme) {
  ObservabilitySettings c;
  c.site.latitude = 95.0 * units::deg;
  EXPECT_THAT([&] { observe_scheme(io::load_scheme("fan48"), c, "my.toml"); },
              ::testing::ThrowsMessage<io::InputError>(::testing::StartsWith("my.toml: ")));
}

}  // namespace
}  // namespace rinskit::pipeline
