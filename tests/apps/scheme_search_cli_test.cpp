// rinskit scheme search: the command on a small search, its files, and its errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/cli.hpp"

namespace rinskit::test {
namespace {

using ::testing::HasSubstr;

std::string data(const std::string& name) { return std::string(RINSKIT_SOURCE_DIR) + "/tests/data/searches/" + name; }

TEST(SchemeSearchCli, WritesTheFrontTheReportAndSchemesThatAnalyzeReads) {
  TempDir dir("scheme_search");
  const CliResult r = run_cli("scheme search " + data("tiny.toml") + " --out " + dir / "out" + " --threads 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("# Scheme search `tiny`"));
  EXPECT_THAT(r.out, HasSubstr("| nav_position | nmi | yes |"));
  EXPECT_THAT(r.out, HasSubstr("144 candidates evaluated (144 feasible)"));
  for (const char* f : {"report.md", "report.json", "front.csv", "tiny-best-1.toml", "tiny-best-2.toml", "tiny-best-3.toml"})
    EXPECT_TRUE(std::filesystem::exists(dir / ("out/" + std::string(f)))) << f;
  const nlohmann::json j = nlohmann::json::parse(read_file(dir / "out/report.json"));
  EXPECT_EQ(j["evaluated"], 144);
  EXPECT_EQ(j["best"].size(), 3u);
  EXPECT_EQ(j["compare"][0]["name"], "fan48");
  EXPECT_TRUE(j["best"][0]["objectives"]["nav_position"].is_number());
  const std::string csv = read_file(dir / "out/front.csv");
  EXPECT_EQ(csv.rfind("rank,name,family,sequences,period_s,fitness,sawtooth_mean_gTs", 0), 0u);
  EXPECT_THAT(csv, HasSubstr("position_nmi_at_60s"));
  // The best scheme is a scheme file like any other.
  const CliResult a = run_cli("scheme analyze " + dir / "out/tiny-best-1.toml");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_THAT(a.out, HasSubstr("2.2.2 opposite rotation directions on the same track       holds"));
  EXPECT_THAT(a.out, HasSubstr("2.2.4 alternate rotating and dwelling                      holds"));
}

TEST(SchemeSearchCli, ListDumpAndErrors) {
  const CliResult l = run_cli("scheme search --list");
  ASSERT_EQ(l.code, 0) << l.err;
  EXPECT_THAT(l.out, HasSubstr("paper"));
  EXPECT_THAT(l.out, HasSubstr("robust"));
  const CliResult d = run_cli("scheme search --dump");
  ASSERT_EQ(d.code, 0);
  EXPECT_THAT(d.out, HasSubstr("name = \"paper\""));
  const CliResult b = run_cli("scheme search " + data("bad-bare-number.toml"));
  EXPECT_EQ(b.code, 1);
  EXPECT_THAT(b.err, HasSubstr("bad-bare-number.toml:3: field 'timing.dwell': a bare number has no unit"));
  const CliResult o = run_cli("scheme search " + data("bad-odd-sequences.toml"));
  EXPECT_EQ(o.code, 1);
  EXPECT_THAT(o.err, HasSubstr("field 'space.sequences': 15 is odd"));
  const CliResult n = run_cli("scheme search no-such-search");
  EXPECT_EQ(n.code, 1);
  EXPECT_THAT(n.err, HasSubstr("no such built-in search or file"));
  const CliResult t = run_cli("scheme search " + data("tiny.toml") + " --threads many");
  EXPECT_EQ(t.code, 1);
  EXPECT_THAT(t.err, HasSubstr("field '--threads'"));
}

}  // namespace
}  // namespace rinskit::test
