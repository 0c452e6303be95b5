#pragma once
/// @file
/// The scheme search (issue 10, docs/synthesis.md): periods built of pairs, a path of moves and
/// its inverse path (which gives principle 2.2.2 and returns the IMU to its start), explored
/// exhaustively where the space is small and by a seeded genetic search where it is not.
/// Candidates are evaluated in parallel by synthesis::SchemeEvaluator; every decision is taken
/// in one thread in a fixed order, so the result does not depend on the number of threads.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "rinskit/synthesis/evaluator.hpp"

namespace rinskit::synthesis {

/// The space of periods: k pairs (B₁ B₁⁻¹ B₂ B₂⁻¹ … B_k B_k⁻¹), each path B_i of L moves from the
/// start attitude, so a period has N = 2·k·L sequences. In a mirrored family the paths B₂…B_k are
/// images of B₁ under the turntable's symmetries (docs/synthesis.md): the paper's scheme is one,
/// its second path is its first with the inner gimbal turned the other way, shifted by one move.
struct SearchSpace {
  std::vector<int> sequences = {48};  ///< period lengths N (even)
  std::vector<int> pairs;             ///< numbers of pairs k (dividing N/2); empty = every divisor
  bool quarter_turns = true;          ///< moves of ±90°
  bool half_turns = false;            ///< moves of ±180°
  bool inner = true;                  ///< the inner gimbal may turn
  bool outer = true;                  ///< the outer gimbal may turn
  bool free_paths = true;             ///< families of k independent paths
  bool mirrored_paths = true;         ///< families of one path and its images (k ≥ 2)
};

/// One family of the space: N sequences as k pairs of L-move paths, free or mirrored.
struct Structure {
  int sequences = 0, pairs = 0, path = 0;  ///< N, k, L
  bool mirrored = false;
};
/// "48 = 4 x (6 + inverse), mirrored".
std::string to_string(const Structure& st);
/// The families of a space, in order of N, then k, free before mirrored.
/// @throws std::invalid_argument if a length is odd or not positive, or no family remains.
std::vector<Structure> structures(const SearchSpace& space);
/// The moves a path may use.
std::vector<Move> alphabet(const SearchSpace& space);

/// Number of mirror codes for paths of L moves: 4·L.
inline int mirror_codes(int L) { return 4 * L; }
/// The image of a path under mirror code c: the turn of the inner gimbal reversed if c % 4 is 1
/// or 3, of the outer if it is 2 or 3, then the path shifted cyclically by c / 4 moves (a
/// closed path then visits the same positions moved on the torus of gimbal angles).
std::vector<Move> mirror_path(const std::vector<Move>& path, int code);

/// A point of a family: the k paths concatenated, or for a mirrored family the first path and
/// the k − 1 codes of the others.
struct Genome {
  std::vector<Move> moves;
  std::vector<int> codes;
  bool operator==(const Genome&) const = default;
};
/// The period of a genome: each path followed by its inverse.
std::vector<Move> expand(const Genome& genome, const Structure& st);
/// The genome of a period in the family, or nullopt if the period is not one of it.
std::optional<Genome> genome_of(const std::vector<Move>& period, const Structure& st);
/// The number of genomes of the family in which no move undoes the one before it.
double space_size(const Structure& st, int alphabet_size);
/// The genome with the turns of the inner (bit 0 of `which`) and outer (bit 1) gimbal reversed
/// everywhere: the period's mirror image, which meets the principles exactly when it does.
Genome negated(const Genome& genome, int which);

enum class SearchMethod { kAuto, kExhaustive, kGenetic };

struct SearchOptions {
  SearchMethod method = SearchMethod::kAuto;
  /// kAuto searches a family exhaustively if it holds at most this many genomes.
  double max_exhaustive = 200000;
  std::uint64_t seed = 1;
  int threads = 0;                ///< 0: every hardware thread
  int population = 200;           ///< genetic: survivors per generation, per family
  int offspring = 2000;           ///< genetic: children per generation
  int generations = 50;           ///< genetic: generations per family
  /// The objectives of the Pareto front and of the fitness (default all).
  std::vector<Objective> objectives;
  /// The fitness compares with these (the reference scheme's): max over objectives of the log
  /// ratio to the reference, plus a tenth of their mean. Below 0: better on every objective.
  Objectives reference;
  int keep = 10;                  ///< best candidates kept by fitness
  /// Periods to start the genetic search from (e.g. the reference scheme), when they fit a family.
  std::vector<std::vector<Move>> seeds;
};

/// One evaluated candidate.
struct Candidate {
  std::vector<Move> moves;  ///< the period
  Structure structure;      ///< the family it was generated in
  Evaluation eval;
  double fitness = 0.0;
};

/// What a search found.
struct SearchResult {
  long evaluated = 0;                 ///< distinct candidates evaluated
  long feasible = 0;                  ///< of which feasible
  /// How often each constraint was found broken ("2.2.1", "cable wrap", ...), over the
  /// infeasible candidates (a candidate rejected by a cheap necessary condition is counted for
  /// the conditions it failed, and not checked further).
  std::map<std::string, long> violations;
  std::vector<std::string> methods;   ///< per family: "exhaustive" or "genetic"
  std::vector<Structure> families;
  std::vector<Candidate> front;       ///< non-dominated feasible candidates, best fitness first
  std::vector<Candidate> best;        ///< the `keep` best feasible candidates by fitness
  int threads = 1;
  double seconds = 0.0;
  bool stopped = false;               ///< the progress callback asked to stop
};

/// Fitness of objectives against a reference (lower is better; < 0: better on every objective).
double fitness(const Objectives& o, const Objectives& reference, const std::vector<Objective>& use);
/// a is no worse than b on every objective of `use` and better on one.
bool dominates(const Objectives& a, const Objectives& b, const std::vector<Objective>& use);
/// a is no worse than b on every objective of `use`.
bool no_worse(const Objectives& a, const Objectives& b, const std::vector<Objective>& use);

/// Evaluate candidates on `threads` threads (0: all); the results are in input order.
std::vector<Evaluation> evaluate_all(const SchemeEvaluator& evaluator, const std::vector<std::vector<Move>>& periods,
                                     int threads);

/// Called after every batch with the candidates evaluated so far; return false to stop.
using SearchProgress = std::function<bool(long evaluated, const std::string& family)>;

/// Run the search. @throws std::invalid_argument for an invalid space or options.
SearchResult search(const SchemeEvaluator& evaluator, const SearchSpace& space, const SearchOptions& options,
                    const SearchProgress& progress = {});

}  // namespace rinskit::synthesis

namespace rinskit::synthesis {

/// A whole search as a search file states it (io/search_file.hpp, docs/synthesis.md).
struct SearchSpec {
  std::string name;         ///< names the outputs
  std::string description;
  DesignSpec design;
  SearchSpace space;
  /// options.reference is filled by run_search from `reference`; options.seeds gets the
  /// reference and comparison schemes that run on the design's turntable.
  SearchOptions options;
  /// The fitness target: per objective, the best of these schemes' values.
  std::vector<rotation::Scheme> reference;
  /// Schemes shown beside the results (each on its own turntable, with the design's timing,
  /// site and errors).
  std::vector<rotation::Scheme> compare;
};

/// A scheme evaluated as the candidates are.
struct Comparison {
  std::string name;
  std::vector<Move> moves;
  Evaluation eval;
  double fitness = 0.0;
};

/// What run_search reports.
struct SearchReport {
  SearchResult result;
  Objectives target;                  ///< the fitness target
  std::vector<Comparison> reference;  ///< the reference schemes, evaluated
  std::vector<Comparison> compare;    ///< the comparison schemes, evaluated
  /// Feasible candidates no worse than the target on every objective used (fitness ≤ 0),
  /// from the front, best first.
  std::vector<Candidate> winners;
  std::vector<Objective> objectives;  ///< those used
};

/// Evaluate a scheme (built-in or file) with the design's timing, site and errors on its own
/// turntable, objectives always computed.
/// @throws std::invalid_argument if its steps are not turns by 90° or 180° about its gimbals.
Comparison evaluate_scheme(const rotation::Scheme& scheme, const DesignSpec& design);

/// Build the evaluator, evaluate the references and comparisons, and search.
SearchReport run_search(const SearchSpec& spec, const SearchProgress& progress = {});

}  // namespace rinskit::synthesis
