#include "rinskit/io/search_file.hpp"

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include "rinskit/io/errors.hpp"
#include "support/temp_dir.hpp"
#include <fstream>
#include <nlohmann/json.hpp>
#include "rinskit/math/units.hpp"

namespace rinskit::io {
namespace {

using ::testing::HasSubstr;
using synthesis::Objective;

std::string data(const std::string& name) { return std::string(RINSKIT_SOURCE_DIR) + "/tests/data/searches/" + name; }

std::string error_of(const std::string& text) {
  try {
    parse_search(text, "s.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SearchFile, BuiltInPaperSearch) {
  const synthesis::SearchSpec s = load_search("paper");
  EXPECT_EQ(s.name, "paper");
  const synthesis::DesignSpec& d = s.design;
  EXPECT_TRUE(d.turntable.inner_axis_p.isApprox(Vec3::UnitX()));
  EXPECT_TRUE(d.turntable.outer_axis_b.isApprox(Vec3::UnitY()));
  EXPECT_NEAR(d.rate, 10 * units::deg, 1e-15);
  EXPECT_NEAR(d.dwell, 10.0, 0.0);
  EXPECT_NEAR(d.site.latitude, 34 * units::deg, 1e-15);
  EXPECT_EQ(d.errors.name, "fan2021-table6");
  EXPECT_NEAR(*d.constraints.max_period, 960.0, 0.0);
  EXPECT_EQ(d.constraints.principles, (std::array<bool, 6>{true, true, true, true, true, true}));
  EXPECT_EQ(s.space.sequences, std::vector<int>{48});
  EXPECT_EQ(s.options.objectives.size(), 9u);
  ASSERT_EQ(s.reference.size(), 1u);
  EXPECT_EQ(s.reference[0].name, "fan48");
  EXPECT_EQ(s.compare.size(), 2u);
  EXPECT_EQ(builtin_search_names(), (std::vector<std::string>{"paper", "robust", "sixteen"}));
  const synthesis::SearchSpec r = load_search("robust");
  EXPECT_NEAR(*r.design.constraints.max_robust_position, 0.69 * units::nmi, 1e-9);
  EXPECT_EQ(r.design.robust_dwells.size(), 8u);
}

TEST(SearchFile, DefaultsOfAnEmptyFile) {
  const synthesis::SearchSpec s = parse_search("", "empty.toml");
  EXPECT_EQ(s.name, "empty");
  // Without robust dwells the robust objective is not used.
  EXPECT_EQ(s.options.objectives.size(), synthesis::kNumObjectives - 1u);
  EXPECT_FALSE(s.design.constraints.max_period.has_value());
  EXPECT_EQ(s.design.errors.name, "fan2021-table6");
}

TEST(SearchFile, TheTestSearch) {
  const synthesis::SearchSpec s = load_search(data("tiny.toml"));
  EXPECT_NEAR(*s.design.constraints.cable_wrap, units::pi, 1e-15);
  EXPECT_EQ(s.design.constraints.principles, (std::array<bool, 6>{false, true, false, true, false, false}));
  EXPECT_EQ(s.options.objectives,
            (std::vector<Objective>{Objective::kNavPosition, Objective::kCalibrationMean, Objective::kRobustPosition}));
  EXPECT_EQ(s.options.method, synthesis::SearchMethod::kExhaustive);
  EXPECT_NEAR(s.design.nav_duration, 7200.0, 0.0);
}

TEST(SearchFile, ErrorsNameFileLineAndField) {
  EXPECT_THAT(error_of("[timing]\ndwell = 10\n"), HasSubstr("s.toml:2: field 'timing.dwell': a bare number has no unit"));
  EXPECT_THAT(error_of("[space]\nsequences = [48, 15]\n"), HasSubstr("field 'space.sequences': 15 is odd"));
  EXPECT_THAT(error_of("[objectives]\nuse = [\"speed\"]\n"), HasSubstr("unknown objective 'speed'"));
  EXPECT_THAT(error_of("[constraints]\nprinciples = [\"2.2.7\"]\n"), HasSubstr("field 'constraints.principles'"));
  EXPECT_THAT(error_of("[space]\nangles = [\"45 deg\"]\n"), HasSubstr("expected \"90 deg\" or \"180 deg\""));
  EXPECT_THAT(error_of("[space]\npairs = [5]\n"), HasSubstr("field 'space.pairs'"));
  EXPECT_THAT(error_of("[search]\nmethod = \"random\"\n"), HasSubstr("expected auto, exhaustive or genetic"));
  EXPECT_THAT(error_of("[objectives]\nreference = [\"nope\"]\n"), HasSubstr("field 'objectives.reference'"));
  EXPECT_THAT(error_of("speed = 3\n"), HasSubstr("field 'speed': unknown key"));
  EXPECT_THAT(error_of("[turntable]\ninner_axis = \"N\"\n"), HasSubstr("field 'turntable.inner_axis'"));
  EXPECT_THAT(error_of("[timing]\nrate = \"30 deg/s\"\n[turntable]\nmax_rate = \"20 deg/s\"\n"),
              HasSubstr("field 'timing.rate': 30 deg/s exceeds the turntable's limit"));
  EXPECT_THAT(error_of("[constraints]\nmax_robust_position = \"1 nmi\"\n"), HasSubstr("needs timing.robust_dwells"));
  EXPECT_THAT(error_of("[objectives]\nuse = [\"robust_position\"]\n"), HasSubstr("needs timing.robust_dwells"));
  EXPECT_THAT(error_of("[errors]\nterms = [\"gyro.nope\"]\n"), HasSubstr("field 'errors.terms'"));
  EXPECT_THAT(error_of("[search]\npopulation = 1\n"), HasSubstr("at least 2"));
}

TEST(SearchFile, PathsRelativeToTheFile) {
  // A scheme named by a relative path is looked up beside the search file.
  const std::string dir = std::string(RINSKIT_SOURCE_DIR) + "/tests/data/searches/";
  const synthesis::SearchSpec s =
      parse_search("[objectives]\nreference = [\"../schemes/limited.toml\"]\ncompare = []\n", dir + "x.toml");
  ASSERT_EQ(s.reference.size(), 1u);
  EXPECT_TRUE(s.compare.empty());
}

// The search request's JSON form: the file's document key for key; read back, the same search.
namespace json_form {
using Json = nlohmann::ordered_json;

std::string error_of_json(const Json& j) {
  try {
    parse_search_json(j, "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SearchFile, TheJsonFormIsTheSameSearch) {
  const std::string text = search_text("paper");
  const Json j = search_json(text, "builtin:paper");
  EXPECT_EQ(j["timing"]["rate"], "10 deg/s");  // quantities keep their units
  const synthesis::SearchSpec a = parse_search(text, "builtin:paper");
  const synthesis::SearchSpec b = parse_search_json(j, "builtin:paper");
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.design.rate, b.design.rate);
  EXPECT_EQ(a.design.dwell, b.design.dwell);
  EXPECT_EQ(a.design.nav_duration, b.design.nav_duration);
  EXPECT_EQ(a.design.constraints.max_period, b.design.constraints.max_period);
  EXPECT_EQ(a.space.sequences, b.space.sequences);
  EXPECT_EQ(a.options.objectives, b.options.objectives);
  EXPECT_EQ(a.options.seed, b.options.seed);
  ASSERT_EQ(a.reference.size(), b.reference.size());
  EXPECT_EQ(a.reference[0].name, b.reference[0].name);
  // Round trip of the form itself.
  EXPECT_EQ(j.dump(), search_json(search_json_text(j, "s.json"), "s.json").dump());
}

TEST(SearchFile, TheJsonFormIsCheckedAsTheFileIs) {
  Json j = search_json(search_text("paper"), "builtin:paper");
  Json bad = j;
  bad["timing"]["rate"] = "-1 deg/s";
  EXPECT_THAT(error_of_json(bad), HasSubstr("s.json: field 'timing.rate'"));
  bad = j;
  bad["timing"]["colour"] = "red";
  EXPECT_THAT(error_of_json(bad), HasSubstr("colour"));
  bad = j;
  bad["timing"]["dwell"] = nullptr;
  EXPECT_THAT(error_of_json(bad), HasSubstr("field 'timing.dwell'"));
  bad = j;
  bad["timing"]["rate"] = 10;  // a bare number: the file's rule, a quantity with its unit
  EXPECT_THAT(error_of_json(bad), HasSubstr("timing.rate"));
  EXPECT_THAT(error_of_json(Json::array()), HasSubstr("expected an object"));
}

TEST(SearchFile, AJsonSearchFileLoadsAsTheTomlOne) {
  const ::rinskit::test::TempDir dir("search_json");
  const std::string path = dir / "paper.json";
  std::ofstream(path) << search_json(search_text("paper"), "builtin:paper").dump(2);
  const synthesis::SearchSpec a = load_search("paper"), b = load_search(path);
  EXPECT_EQ(a.design.rate, b.design.rate);
  EXPECT_EQ(a.options.objectives, b.options.objectives);
  std::ofstream(dir / "broken.json") << "{ not json";
  try {
    load_search(dir / "broken.json");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("not valid JSON"));
  }
}
}  // namespace json_form

}  // namespace
}  // namespace rinskit::io
