// study files: the built-in study, the plan, and bad input caught before any job runs.
#include "rinskit/study/study.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "rinskit/io/errors.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::study {
namespace {
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(Study, TheBuiltInStudyIsThePapersEvaluation) {
  const StudyConfig s = load_study("paper");
  EXPECT_EQ(s.name, "paper");
  EXPECT_EQ(s.schemes, (std::vector<std::string>{"none", "yuan16", "fan48", "cal18"}));
  EXPECT_DOUBLE_EQ(s.duration, 3 * 86400.0);
  EXPECT_EQ(s.runs, 20);
  const std::vector<Json> full = plan_study(s, false);
  const std::vector<Json> quick = plan_study(s, true);
  // Fewer navigation Monte Carlo seeds (10 a job: 20 seeds in 2 jobs a scheme, --quick's 4 in
  // one) and fewer calibration durations (the calibration Monte Carlo is one job per scheme
  // either way).
  EXPECT_EQ(full.size(), quick.size() + 2 * (2 - 1) + 2 * (4 - 2));
  std::set<std::string> ids;
  for (const Json& j : full) EXPECT_TRUE(ids.insert(j["id"].get<std::string>()).second) << j["id"];
  for (const char* id : {"modulation/fan48-table3", "paper/table5-fan48", "navigation/yuan16", "dwell/fan48/300s",
                         "terms/none/accel.bias", "monte_carlo/fan48/seeds-11-20", "misalignment/yuan16",
                         "observability/cal18", "calibration/fan48", "calibrate_navigate/cal18-fan48",
                         "calibrate_navigate/cal18-yuan16", "calibrate_navigate/fan48-fan48",
                         "calibration_duration/fan48/3600s", "calibration_duration/cal18/86400s",
                         "calibration_monte_carlo/fan48", "calibration_monte_carlo/cal18", "recalibration/fan48", "allan/lasergyro",
                         "psins_record/psins-fan48", "calibration_noise_free/fan48", "calibration_noise_free/cal18",
                         "at_sea/yuan16", "at_sea/fan48", "at_sea_effect/yuan16/scale_factor/voyage_isolated",
                         "at_sea_effect/fan48/asymmetry/moored"})
    EXPECT_TRUE(ids.count(id)) << id;
  // The long calibration work is the full run's: Table 7 over 8 h, the Monte Carlo 50 seeds, the
  // re-calibration 3 days; --quick takes 1 h, 6 seeds and 8 h.
  auto find = [](const std::vector<Json>& plan, const std::string& id) {
    for (const Json& j : plan)
      if (j["id"] == id) return j;
    ADD_FAILURE() << id << " not planned";
    return Json();
  };
  EXPECT_DOUBLE_EQ(find(full, "calibration/fan48")["duration_s"].get<double>(), 300.0 + 8 * 3600.0);
  EXPECT_DOUBLE_EQ(find(quick, "calibration/fan48")["duration_s"].get<double>(), 300.0 + 3600.0);
  // The navigation Monte Carlo's seeds 1..20 of each scheme, 10 to a job, side by side.
  EXPECT_EQ(find(full, "monte_carlo/yuan16/seeds-1-10")["seeds"], Json({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  EXPECT_EQ(find(full, "monte_carlo/yuan16/seeds-11-20")["seeds"].size(), 10u);
  EXPECT_EQ(find(quick, "monte_carlo/fan48/seeds-1-4")["seeds"], Json({1, 2, 3, 4}));
  EXPECT_EQ(find(full, "monte_carlo/fan48/seeds-1-10")["type"], "navigation_monte_carlo");
  StudyConfig odd = s;
  odd.seeds_per_job = 7;  // 20 seeds: 7, 7 and the 6 left
  const std::vector<Json> odd_plan = plan_study(odd, false);
  EXPECT_EQ(find(odd_plan, "monte_carlo/fan48/seeds-15-20")["seeds"].size(), 6u);
  EXPECT_EQ(find(odd_plan, "monte_carlo/fan48/seeds-8-14")["seeds"].size(), 7u);
  EXPECT_EQ(find(full, "calibration_monte_carlo/cal18")["runs"], 50);
  EXPECT_EQ(find(quick, "calibration_monte_carlo/cal18")["runs"], 6);
  EXPECT_DOUBLE_EQ(find(full, "recalibration/fan48")["duration_s"].get<double>(), 3 * 86400.0);
  EXPECT_DOUBLE_EQ(find(quick, "recalibration/fan48")["duration_s"].get<double>(), 8 * 3600.0);
  EXPECT_EQ(find(quick, "psins_record/psins-fan48")["with"], "all");
  // The calibration record has noise; the navigation after it has none (docs/study.md).
  const Json cn = find(quick, "calibrate_navigate/cal18-fan48");
  EXPECT_EQ(cn["calibration"]["noise"], true);
  EXPECT_EQ(cn["run"]["noise"], false);
  EXPECT_EQ(cn["run"]["errors"], "fan2021-table7");
  for (const Json& j : quick) {
    if (j["type"] != "navigation") continue;
    EXPECT_DOUBLE_EQ(j["run"]["duration_s"].get<double>(), 6 * 3600.0) << j["id"];
  }
}

TEST(Study, BadFieldsNameFileLineAndField) {
  struct Case {
    const char* text;
    const char* want;
  };
  for (const Case& c : {
           Case{"schemes = [\"fan48\"]\nsections = [\"navigaton\"]\n", "study.toml:2: field 'sections[0]': unknown section 'navigaton'"},
           Case{"schemes = [\"fan48\"]\n[navigation]\nduration = 3\n", "study.toml:3: field 'navigation.duration'"},
           Case{"schemes = [\"fan48\"]\ncolour = 1\n", "field 'colour': unknown key"},
           Case{"schemes = []\n", "field 'schemes': name at least one candidate scheme"},
           Case{"schemes = [\"fan48\"]\n[monte_carlo]\nruns = 0\n", "field 'monte_carlo.runs': expected a whole number >= 1"},
           Case{"schemes = [\"fan48\"]\n[monte_carlo]\nseeds_per_job = 0\n",
                "field 'monte_carlo.seeds_per_job': expected a whole number >= 1"},
           // The plan held a job per run: 2e9 runs took all memory (fuzz/regressions/study/).
           Case{"schemes = [\"fan48\"]\n[monte_carlo]\nruns = 2000000000\n",
                "study.toml:3: field 'monte_carlo.runs': expected a whole number <= 100000"},
           Case{"schemes = [\"fan48\"]\n[error_terms]\nterms = [\"gyro.bais\"]\n", "field 'error_terms.terms[0]'"},
           Case{"schemes = [\"fan48\"]\n[navigation]\nseries_interval = \"0.001 s\"\nrate = \"100 Hz\"\n",
                "field 'navigation.series_interval'"},
       })
    EXPECT_THAT([&] { parse_study(c.text, "study.toml"); }, ThrowsMessage<io::InputError>(HasSubstr(c.want))) << c.text;
}

TEST(Study, BadCalibrationFieldsNameFileLineAndField) {
  struct Case {
    const char* text;
    const char* want;
  };
  for (const Case& c : {
           Case{"schemes = [\"fan48\"]\n[calibration]\nstatic_start = \"10 s\"\n",
                "study.toml:3: field 'calibration.static_start': must be at least 30 s"},
           Case{"schemes = [\"fan48\"]\n[calibration]\ndurations = [\"1 h\", \"0 h\"]\n",
                "field 'calibration.durations': every duration must be positive"},
           Case{"schemes = [\"fan48\"]\n[calibration]\ndurations = [\"1 h\", 2]\n",
                "study.toml:3: field 'calibration.durations[1]': expected a quantity"},
           Case{"schemes = [\"fan48\"]\n[calibration_monte_carlo]\nruns = 1\n",
                "study.toml:3: field 'calibration_monte_carlo.runs': expected at least 2 runs"},
           Case{"schemes = [\"fan48\"]\n[calibration_monte_carlo]\nseeds = 3\n",
                "field 'calibration_monte_carlo.seeds': unknown key"},
           Case{"schemes = [\"fan48\"]\n[recalibration]\ngyro_bias_step = [\"1 deg/h\", \"2 deg/h\"]\n",
                "study.toml:3: field 'recalibration.gyro_bias_step': expected one quantity for all axes or three"},
           Case{"schemes = [\"fan48\"]\n[recalibration]\naccel_bias_step = \"5 deg/h\"\n",
                "field 'recalibration.accel_bias_step'"},
           Case{"schemes = [\"fan48\"]\n[recalibration]\nduration = \"2 h\"\nchange_at = \"1 h\"\n",
                "field 'recalibration.duration': must be longer than change_at + delay + window"},
           Case{"schemes = [\"fan48\"]\n[recalibration]\nnoise = 1\n", "field 'recalibration.noise'"},
           Case{"schemes = [\"fan48\"]\n[calibrate_navigate]\nnavigation_noise = \"no\"\n",
                "field 'calibrate_navigate.navigation_noise'"},
           Case{"schemes = [\"fan48\"]\n[psins_record]\nlatitude = \"100 deg\"\n",
                "study.toml:3: field 'psins_record.latitude': must be within -90..90 deg"},
       })
    EXPECT_THAT([&] { parse_study(c.text, "study.toml"); }, ThrowsMessage<io::InputError>(HasSubstr(c.want))) << c.text;
}

TEST(Study, BadAtSeaFieldsNameFileLineAndField) {
  struct Case {
    const char* text;
    const char* want;
  };
  for (const Case& c : {
           Case{"schemes = [\"fan48\"]\n[at_sea]\nduraton = \"3 d\"\n", "study.toml:3: field 'at_sea.duraton': unknown key"},
           Case{"schemes = [\"fan48\"]\n[at_sea]\nrate = 20\n", "study.toml:3: field 'at_sea.rate'"},
           Case{"schemes = [\"fan48\"]\n[at_sea]\nmodes = [\"inertial\", \"kalman\"]\n",
                "study.toml:3: field 'at_sea.modes[1]': unknown mode 'kalman'"},
           Case{"schemes = [\"fan48\"]\n[at_sea]\nmodes = [\"gnss\", \"gnss\"]\n", "field 'at_sea.modes[1]': mode 'gnss' named twice"},
           Case{"schemes = [\"fan48\"]\n[at_sea]\nduration = \"1 d\"\n",
                "field 'at_sea.outage_length': the outage must end within the duration"},
           Case{"schemes = [\"fan48\"]\n[at_sea]\noutage_length = \"6 m\"\n", "field 'at_sea.outage_length'"},
           Case{"schemes = [\"fan48\"]\n[at_sea]\nseries_interval = \"0.01 s\"\n",
                "field 'at_sea.series_interval': must be a whole number of samples"},
           Case{"schemes = [\"fan48\"]\n[at_sea]\nlever_arm = [\"1 m\", \"2 m\"]\n", "field 'at_sea.lever_arm': expected three lengths"},
           Case{"schemes = [\"fan48\"]\n[at_sea]\neffect_bases = [\"dock\"]\n",
                "study.toml:3: field 'at_sea.effect_bases[0]': unknown base 'dock'"},
           Case{"schemes = [\"fan48\"]\n[at_sea]\neffect_asymmetry = \"1 deg\"\n", "field 'at_sea.effect_asymmetry'"},
           Case{"schemes = [\"fan48\"]\n[at_sea]\neffect_terms = [\"gyro.scale\"]\n",
                "study.toml:3: field 'at_sea.effect_terms[0]'"},
           Case{"schemes = [\"fan48\"]\n[at_sea]\nschemes = []\n", "field 'at_sea.schemes': name at least one scheme"},
       })
    EXPECT_THAT([&] { parse_study(c.text, "study.toml"); }, ThrowsMessage<io::InputError>(HasSubstr(c.want))) << c.text;
  // A trajectory that does not exist fails before any job runs.
  const StudyConfig s = parse_study("schemes = [\"fan48\"]\nsections = [\"at_sea\"]\n[at_sea]\ntrajectory = \"atlantis\"\n",
                                    "study.toml");
  EXPECT_THAT([&] { plan_study(s, true); }, ThrowsMessage<io::InputError>(HasSubstr("at_sea.trajectory")));
}

TEST(Study, AtSeaPlansTheVoyageAndTheModulationRunsAndIsOptIn) {
  const StudyConfig s = parse_study(
      "schemes = [\"fan48\"]\nsections = [\"at_sea\"]\n[at_sea]\nduration = \"2 d\"\noutage_start = \"1 d\"\n"
      "effect_duration = \"1 d\"\nmodes = [\"inertial\", \"gnss\"]\neffect_terms = [\"gyro.scale_factor\"]\n",
      "study.toml");
  const std::vector<Json> full = plan_study(s, false), quick = plan_study(s, true);
  std::set<std::string> ids;
  for (const Json& j : full) ids.insert(j["id"].get<std::string>());
  // yuan16 can isolate its heading (outer axis U), fan48 cannot (outer axis N).
  EXPECT_EQ(ids, (std::set<std::string>{"at_sea/yuan16", "at_sea/fan48", "at_sea_effect/yuan16/scale_factor/static",
                                        "at_sea_effect/yuan16/scale_factor/moored", "at_sea_effect/yuan16/scale_factor/voyage",
                                        "at_sea_effect/yuan16/scale_factor/voyage_isolated",
                                        "at_sea_effect/fan48/scale_factor/static", "at_sea_effect/fan48/scale_factor/moored",
                                        "at_sea_effect/fan48/scale_factor/voyage"}));
  const Json& v = full[0];
  EXPECT_EQ(v["type"], "at_sea");
  EXPECT_EQ(v["trajectory"], "ocean-3d");
  EXPECT_DOUBLE_EQ(v["rate_hz"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(v["duration_s"].get<double>(), 2 * 86400.0);
  EXPECT_EQ(v["modes"], (Json{"inertial", "gnss"}));
  EXPECT_DOUBLE_EQ(v["gnss"]["outage_start_s"].get<double>(), 86400.0);
  EXPECT_DOUBLE_EQ(v["gnss"]["outage_length_s"].get<double>(), 6 * 3600.0);
  for (const Json& j : full)
    if (j["id"].get<std::string>().rfind("at_sea_effect/", 0) == 0) {
      EXPECT_EQ(j["noise"], false);
      EXPECT_EQ(j["error_terms"], (Json{"gyro.scale_factor"}));
      EXPECT_DOUBLE_EQ(j["duration_s"].get<double>(), 86400.0);
      EXPECT_EQ(j["heading_isolation"], j["id"] == "at_sea_effect/yuan16/scale_factor/voyage_isolated");
    }
  // --quick: 6 h, the outage scaled with it.
  EXPECT_DOUBLE_EQ(quick[0]["duration_s"].get<double>(), 6 * 3600.0);
  EXPECT_DOUBLE_EQ(quick[0]["gnss"]["outage_start_s"].get<double>(), 3 * 3600.0);
  EXPECT_DOUBLE_EQ(quick[0]["gnss"]["outage_length_s"].get<double>(), 0.75 * 3600.0);
  // Not among the sections of a file that names none.
  const StudyConfig d = parse_study("schemes = [\"fan48\"]\n", "study.toml");
  EXPECT_EQ(std::count(d.sections.begin(), d.sections.end(), "at_sea"), 0);
  EXPECT_EQ(study_json(s, false)["at_sea"]["effect_duration_s"], 86400.0);
}

// Calibration at sea: per scheme and duration a calibration in service on the voyage (a
// trajectory and the GNSS noise, no site) and its bench twin (the same record but for the base),
// and one re-calibration at sea; --quick shortens the durations, and the step and the coast
// with the voyage. Opt-in, like at_sea; bad fields name file, line and field.
TEST(Study, CalibrationAtSeaPlansSeaBesideBenchAndIsOptIn) {
  const StudyConfig s = parse_study(
      "schemes = [\"fan48\"]\nsections = [\"calibration_at_sea\"]\n[calibration_at_sea]\nschemes = [\"fan48\", \"cal18\"]\n",
      "study.toml");
  const std::vector<Json> full = plan_study(s, false), quick = plan_study(s, true);
  std::set<std::string> ids;
  for (const Json& j : full) ids.insert(j["id"].get<std::string>());
  EXPECT_EQ(ids, (std::set<std::string>{"calibration_at_sea/fan48/28800s", "calibration_at_sea_bench/fan48/28800s",
                                        "calibration_at_sea/fan48/86400s", "calibration_at_sea_bench/fan48/86400s",
                                        "calibration_at_sea/cal18/28800s", "calibration_at_sea_bench/cal18/28800s",
                                        "calibration_at_sea/cal18/86400s", "calibration_at_sea_bench/cal18/86400s",
                                        "sea_recalibration/fan48"}));
  const Json& sea = full[0];
  const Json& bench = full[1];
  EXPECT_EQ(sea["type"], "calibration");
  EXPECT_EQ(sea["trajectory"], "ocean-3d");
  EXPECT_FALSE(sea.contains("site"));
  EXPECT_DOUBLE_EQ(sea["gnss_position_noise_m"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(sea["gnss_velocity_noise_mps"].get<double>(), 0.05);
  EXPECT_FALSE(bench.contains("trajectory"));
  EXPECT_TRUE(bench.contains("site"));
  for (const char* k : {"scheme", "errors", "duration_s", "start_after_s", "rate_hz", "noise", "seed"})
    EXPECT_EQ(sea[k], bench[k]) << k;
  EXPECT_DOUBLE_EQ(sea["duration_s"].get<double>(), 300.0 + 8 * 3600.0);
  EXPECT_DOUBLE_EQ(sea["rate_hz"].get<double>(), 20.0);
  EXPECT_EQ(sea["errors"], "fan2021-table7");
  const Json& re = full.back();
  EXPECT_EQ(re["type"], "sea_recalibration");
  EXPECT_DOUBLE_EQ(re["duration_s"].get<double>(), 86400.0);
  EXPECT_DOUBLE_EQ(re["change_at_s"].get<double>(), 8 * 3600.0);
  EXPECT_DOUBLE_EQ(re["coast_at_s"].get<double>(), 22 * 3600.0);
  EXPECT_NEAR(re["step"]["gyro_bias_deg_h"][0].get<double>(), 0.05, 1e-12);
  EXPECT_NEAR(re["step"]["accel_scale_factor_ppm"][0].get<double>(), 30.0, 1e-9);
  // --quick: 30 min and 1 h; the re-calibration over 2 h, the step at 40 min, the coast 10 min.
  EXPECT_DOUBLE_EQ(quick[0]["duration_s"].get<double>(), 300.0 + 1800.0);
  EXPECT_DOUBLE_EQ(quick.back()["duration_s"].get<double>(), 7200.0);
  EXPECT_DOUBLE_EQ(quick.back()["change_at_s"].get<double>(), 2400.0);
  EXPECT_DOUBLE_EQ(quick.back()["coast_at_s"].get<double>(), 6600.0);
  EXPECT_EQ(study_json(s, true)["calibration_at_sea"]["durations_s"], (Json{1800.0, 3600.0}));
  // Not among the sections of a file that names none.
  const StudyConfig d = parse_study("schemes = [\"fan48\"]\n", "study.toml");
  EXPECT_EQ(std::count(d.sections.begin(), d.sections.end(), "calibration_at_sea"), 0);
  struct Case {
    const char* text;
    const char* want;
  };
  for (const Case& c : {
           Case{"schemes = [\"fan48\"]\n[calibration_at_sea]\ndurations = [\"8\"]\n",
                "study.toml:3: field 'calibration_at_sea.durations[0]'"},
           Case{"schemes = [\"fan48\"]\n[calibration_at_sea]\nchange_at = \"30 h\"\n",
                "field 'calibration_at_sea.change_at': must be within [0, recalibration_duration)"},
           Case{"schemes = [\"fan48\"]\n[calibration_at_sea]\ncoast = \"20 h\"\n", "field 'calibration_at_sea.coast'"},
           Case{"schemes = [\"fan48\"]\n[calibration_at_sea]\nrate = \"0 Hz\"\n", "field 'calibration_at_sea.rate'"},
           Case{"schemes = [\"fan48\"]\n[calibration_at_sea]\nschemes = []\n", "field 'calibration_at_sea.schemes'"},
           Case{"schemes = [\"fan48\"]\n[calibration_at_sea]\ncoats = \"1 h\"\n",
                "study.toml:3: field 'calibration_at_sea.coats': unknown key"},
       })
    EXPECT_THAT([&] { parse_study(c.text, "study.toml"); }, ThrowsMessage<io::InputError>(HasSubstr(c.want))) << c.text;
  const StudyConfig t = parse_study(
      "schemes = [\"fan48\"]\nsections = [\"calibration_at_sea\"]\n[calibration_at_sea]\ntrajectory = \"atlantis\"\n",
      "study.toml");
  EXPECT_THAT([&] { plan_study(t, true); }, ThrowsMessage<io::InputError>(HasSubstr("calibration_at_sea.trajectory")));
}

TEST(Study, AMissingPsinsRecordFailsBeforeAnyJob) {
  test::TempDir d("study");
  std::ofstream(d / "p.toml") << "schemes = [\"fan48\"]\nsections = [\"psins_record\"]\n[psins_record]\nrecord = \"nowhere\"\n";
  EXPECT_THAT([&] { plan_study(load_study(d / "p.toml"), true); },
              ThrowsMessage<io::InputError>(HasSubstr("imu.bin: no such file")));
  // A record marked optional is left out of the plan instead.
  std::ofstream(d / "q.toml") << "schemes = [\"fan48\"]\nsections = [\"psins_record\"]\n[psins_record]\nrecord = \"nowhere\"\n"
                                 "optional = true\n";
  EXPECT_TRUE(plan_study(load_study(d / "q.toml"), true).empty());
}

TEST(Study, UnknownSchemesAndMissingRecordsFailBeforeAnyJob) {
  test::TempDir d("study");
  std::ofstream(d / "s.toml") << "schemes = [\"nonesuch\"]\n";
  EXPECT_THAT([&] { plan_study(load_study(d / "s.toml"), true); },
              ThrowsMessage<io::InputError>(HasSubstr("nonesuch")));
  std::ofstream(d / "r.toml") << "schemes = [\"fan48\"]\n[real_data]\nrecords = [\"missing.imu\"]\n";
  EXPECT_THAT([&] { plan_study(load_study(d / "r.toml"), true); },
              ThrowsMessage<io::InputError>(HasSubstr("missing.imu: no such file")));
  // A timing the scheme cannot run names the override.
  std::ofstream(d / "t.toml") << "schemes = [\"fan48\"]\n[timing]\ndwell = \"-5 s\"\n";
  EXPECT_THAT([&] { plan_study(load_study(d / "t.toml"), true); },
              ThrowsMessage<io::InputError>(HasSubstr("dwell")));
  EXPECT_THAT([] { load_study("no-such-study"); }, ThrowsMessage<io::InputError>(HasSubstr("no-such-study")));
}

TEST(Study, FilesResolveRelativePathsAndDefaultSections) {
  test::TempDir d("study");
  std::ofstream(d / "s.toml") << "schemes = [\"fan48\", \"my.toml\"]\n";
  const StudyConfig s = parse_study("schemes = [\"fan48\", \"my.toml\"]\n", d / "s.toml");
  EXPECT_EQ(s.schemes[1], d / "my.toml");
  EXPECT_EQ(s.name, "s");
  // Without "sections" every section runs but the paper's own comparisons and the voyage.
  EXPECT_EQ(std::count(s.sections.begin(), s.sections.end(), "paper"), 0);
  EXPECT_EQ(std::count(s.sections.begin(), s.sections.end(), "at_sea"), 0);
  EXPECT_EQ(s.sections.size(), std::size(kSections) - std::size(kOptInSections));
}

}  // namespace
}  // namespace rinskit::study
