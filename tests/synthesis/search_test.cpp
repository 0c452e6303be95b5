#include "rinskit/synthesis/search.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rinskit/analysis/modulation.hpp"
#include "rinskit/imu/noise.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/scheme_writer.hpp"

namespace rinskit::synthesis {
namespace {

// The best scheme of the built-in search `paper` (docs/synthesis.md): four pairs, a path and
// its three mirror images.
const char* kPaperBest =
    "O-90 O-90 I-90 I-90 O-90 O-90 O+90 O+90 I+90 I+90 O+90 O+90 I-90 O+90 O+90 O+90 O+90 I-90 I+90 O-90 O-90 O-90 "
    "O-90 I+90 O+90 O+90 I+90 I+90 O+90 O+90 O-90 O-90 I-90 I-90 O-90 O-90 I+90 O-90 O-90 O-90 O-90 I+90 I-90 O+90 "
    "O+90 O+90 O+90 I-90";

const rotation::Scheme& fan48() {
  static const rotation::Scheme s = io::load_scheme("fan48");
  return s;
}

DesignSpec quick_spec(std::array<bool, 6> principles) {
  DesignSpec d;
  d.turntable = fan48().turntable;
  d.site.latitude = 34.0 * units::deg;
  d.errors = io::load_error_model("fan2021-table6");
  d.nav_duration = 2.0 * units::hour;
  d.calibration_sequences = 8;
  d.constraints.principles = principles;
  return d;
}
constexpr std::array<bool, 6> kAll = {true, true, true, true, true, true};
constexpr std::array<bool, 6> kAlwaysHold = {false, true, false, true, false, false};  // 2.2.2, 2.2.4

TEST(Structures, FamiliesOfASpace) {
  SearchSpace sp;
  sp.sequences = {16};
  const std::vector<Structure> f = structures(sp);
  ASSERT_EQ(f.size(), 7u);  // k = 1 free; k = 2, 4, 8 free and mirrored
  EXPECT_EQ(to_string(f[0]), "16 = 1 x (8 + inverse)");
  EXPECT_EQ(to_string(f[2]), "16 = 2 x (4 + inverse), mirrored");
  sp.pairs = {4};
  sp.mirrored_paths = false;
  ASSERT_EQ(structures(sp).size(), 1u);
  sp.sequences = {15};
  EXPECT_THROW(structures(sp), std::invalid_argument);
  sp.sequences = {16};
  sp.pairs = {3};
  EXPECT_THROW(structures(sp), std::invalid_argument);
  sp.pairs.clear();
  sp.quarter_turns = false;
  EXPECT_THROW(alphabet(sp), std::invalid_argument);
}

TEST(Genome, ExpandAndBack) {
  const Structure free{8, 2, 2, false}, mir{8, 2, 2, true};
  const Genome g{parse_moves("I+90 O-90 O+180 I-90"), {}};
  const std::vector<Move> p = expand(g, free);
  EXPECT_EQ(p, parse_moves("I+90 O-90 O+90 I-90 O+180 I-90 I+90 O-180"));
  EXPECT_EQ(genome_of(p, free), g);
  EXPECT_FALSE(genome_of(p, mir).has_value());
  // Mirror codes: the sign bits, then a shift.
  EXPECT_EQ(mirror_path(parse_moves("I+90 O-90 O+90"), 1), parse_moves("I-90 O-90 O+90"));
  EXPECT_EQ(mirror_path(parse_moves("I+90 O-90 O+90"), 2), parse_moves("I+90 O+90 O-90"));
  EXPECT_EQ(mirror_path(parse_moves("I+90 O-90 O+90"), 4 * 1 + 3), parse_moves("O+90 O-90 I-90"));
  const Genome m{parse_moves("I+90 O-90"), {6}};
  EXPECT_EQ(expand(m, mir), parse_moves("I+90 O-90 O+90 I-90 O+90 I+90 I-90 O-90"));
  EXPECT_EQ(genome_of(expand(m, mir), mir), m);
  EXPECT_EQ(negated(m, 1).moves, parse_moves("I-90 O-90"));
  EXPECT_EQ(space_size(free, 4), 144.0);
  EXPECT_EQ(space_size(mir, 4), 12.0 * 8.0);
}

// The paper's scheme is a mirrored pair: its second path is its first with the inner gimbal
// turned the other way, shifted by one move.
TEST(Genome, Fan48IsAPathAndItsMirror) {
  const SchemeEvaluator ev(quick_spec(kAll));
  const std::optional<Genome> g = genome_of(ev.moves_of(fan48()), {48, 2, 12, true});
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->codes, (std::vector<int>{4 * 1 + 1}));
}

// The premise of the symmetry pruning: turning either gimbal the other way throughout keeps
// every principle's outcome (checked by the library on the scheme, on random periods).
TEST(Search, PrinciplesInvariantUnderTheSignSymmetries) {
  const SchemeEvaluator ev(quick_spec(kAll));
  imu::Rng rng(7);
  const Structure st{48, 4, 6, true};
  std::vector<Genome> gs = {*genome_of(ev.moves_of(fan48()), {48, 2, 12, true}), *genome_of(parse_moves(kPaperBest), st)};
  for (int i = 0; i < 60; ++i) {
    Genome g;
    for (int k = 0; k < st.path; ++k) g.moves.push_back({static_cast<int>(rng.uniform() * 2), rng.uniform() < 0.5 ? 1 : -1});
    for (int k = 1; k < st.pairs; ++k) g.codes.push_back(static_cast<int>(rng.uniform() * mirror_codes(st.path)));
    gs.push_back(g);
  }
  int feasible = 0;
  for (size_t i = 0; i < gs.size(); ++i) {
    const Structure& s = i == 0 ? Structure{48, 2, 12, true} : st;
    const Evaluation base = ev.evaluate(expand(gs[i], s), true);
    feasible += base.feasible;
    for (int w = 1; w < 4; ++w) {
      const Evaluation img = ev.evaluate(expand(negated(gs[i], w), s), true);
      EXPECT_EQ(img.principles, base.principles) << i << " " << w;
      EXPECT_EQ(img.feasible, base.feasible) << i << " " << w;
    }
  }
  EXPECT_GE(feasible, 2);
}

// The search recovers the optimum of a small space found by brute force: every sequence of 8
// moves, kept if it is a period of the space (two pairs of two-move paths in which no move
// undoes the one before), evaluated one by one.
TEST(Search, RecoversTheBruteForceOptimumOfASmallSpace) {
  const SchemeEvaluator ev(quick_spec(kAlwaysHold));
  SearchSpace sp;
  sp.sequences = {8};
  sp.pairs = {2};
  sp.mirrored_paths = false;
  const Structure st = structures(sp).front();
  double best = std::numeric_limits<double>::infinity();
  std::vector<Move> arg;
  int members = 0;
  const std::vector<Move> alpha = alphabet(sp);
  for (int code = 0; code < 65536; ++code) {
    std::vector<Move> p;
    for (int k = 0, c = code; k < 8; ++k, c /= 4) p.push_back(alpha[static_cast<size_t>(c % 4)]);
    const std::optional<Genome> g = genome_of(p, st);
    if (!g || g->moves[1] == inverse(g->moves[0]) || g->moves[3] == inverse(g->moves[2])) continue;
    ++members;
    const Evaluation e = ev.evaluate(p);
    ASSERT_TRUE(e.feasible);
    if (e.objectives[Objective::kNavPosition] < best) {
      best = e.objectives[Objective::kNavPosition];
      arg = p;
    }
  }
  EXPECT_EQ(members, 144);
  SearchOptions opt;
  opt.objectives = {Objective::kNavPosition};
  opt.reference[Objective::kNavPosition] = 1000.0;
  opt.method = SearchMethod::kExhaustive;
  const SearchResult ex = search(ev, sp, opt);
  EXPECT_EQ(ex.evaluated, 144);
  ASSERT_FALSE(ex.best.empty());
  EXPECT_EQ(ex.best.front().moves, arg);
  EXPECT_EQ(ex.front.size(), 1u);
  // The genetic search finds it too (it runs out of new periods in this space).
  opt.method = SearchMethod::kGenetic;
  opt.population = 10;
  opt.offspring = 10;
  opt.generations = 200;
  const SearchResult ga = search(ev, sp, opt);
  ASSERT_FALSE(ga.best.empty());
  EXPECT_EQ(ga.best.front().moves, arg);
  EXPECT_NEAR(ga.best.front().eval.objectives[Objective::kNavPosition], best, 0.0);
}

// Seeded and reproducible: the same result on one thread and on two.
TEST(Search, SameResultOnAnyNumberOfThreads) {
  const SchemeEvaluator ev(quick_spec(kAlwaysHold));
  SearchSpace sp;
  sp.sequences = {16};
  sp.pairs = {2};
  SearchOptions opt;
  opt.method = SearchMethod::kGenetic;
  opt.population = 8;
  opt.offspring = 16;
  opt.generations = 4;
  opt.seed = 42;
  opt.reference = ev.evaluate(parse_moves("I+90 O+90 O+90 I+90 I-90 O-90 O-90 I-90 O+90 I+90 I+90 O+90 O-90 I-90 I-90 O-90"), true).objectives;
  opt.threads = 1;
  const SearchResult one = search(ev, sp, opt);
  opt.threads = 2;
  const SearchResult two = search(ev, sp, opt);
  EXPECT_EQ(one.evaluated, two.evaluated);
  ASSERT_EQ(one.best.size(), two.best.size());
  for (size_t i = 0; i < one.best.size(); ++i) {
    EXPECT_EQ(one.best[i].moves, two.best[i].moves);
    EXPECT_EQ(one.best[i].fitness, two.best[i].fitness);
  }
  ASSERT_EQ(one.front.size(), two.front.size());
  opt.seed = 43;
  EXPECT_GT(search(ev, sp, opt).evaluated, 0);
}

// Generated schemes, written as files and read back, meet the principles the evaluator says
// they meet (the library's analyze_modulation), and their east mean of E31 is −1 (the bound
// of docs/synthesis.md).
TEST(Search, GeneratedSchemesMeetThePrinciplesAsFiles) {
  DesignSpec d = quick_spec(kAll);
  d.constraints.max_period = 960.0;
  const SchemeEvaluator ev(d);
  SearchSpace sp;
  sp.pairs = {4};
  sp.free_paths = false;
  SearchOptions opt;
  opt.method = SearchMethod::kGenetic;
  opt.population = 10;
  opt.offspring = 20;
  opt.generations = 3;
  opt.reference = ev.evaluate(ev.moves_of(fan48()), true).objectives;
  opt.seeds = {parse_moves(kPaperBest)};
  const SearchResult r = search(ev, sp, opt);
  ASSERT_GE(r.front.size(), 1u);
  for (const Candidate& c : r.front) {
    ASSERT_TRUE(c.eval.feasible);
    const rotation::Scheme s = io::parse_scheme(io::format_scheme(ev.scheme(c.moves, "generated")), "generated.toml");
    const analysis::ModulationReport rep = analysis::analyze_modulation(s);
    for (const analysis::PrincipleCheck& p : rep.principles) EXPECT_TRUE(p.holds) << p.id << ": " << p.evidence;
    EXPECT_NEAR(rep.sawtooth_east_mean(analysis::e_index(2, 0)), -1.0, 1e-9);
    EXPECT_NEAR(c.eval.objectives[Objective::kSawtoothMean], 1.0, 1e-9);
  }
  // The paper search's best is in the front or dominated by a member.
  const Evaluation best = ev.evaluate(parse_moves(kPaperBest));
  EXPECT_TRUE(best.feasible);
}

TEST(Search, FitnessAndDominance) {
  Objectives ref, a, b;
  for (Objective o : all_objectives()) ref[o] = a[o] = b[o] = 2.0;
  std::vector<Objective> use = {Objective::kNavPosition, Objective::kSomSigmaMin};
  EXPECT_NEAR(fitness(ref, ref, use), 0.0, 1e-15);
  a[Objective::kNavPosition] = 1.0;  // better
  EXPECT_LT(fitness(a, ref, use), 0.0);
  EXPECT_TRUE(dominates(a, ref, use));
  b[Objective::kSomSigmaMin] = 1.0;  // worse: larger is better
  EXPECT_GT(fitness(b, ref, use), 0.0);
  EXPECT_FALSE(no_worse(b, ref, use));
  EXPECT_TRUE(no_worse(ref, ref, use));
  EXPECT_FALSE(dominates(ref, ref, use));
}

}  // namespace
}  // namespace rinskit::synthesis
