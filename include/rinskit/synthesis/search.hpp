#pragma once
/// @file
/// The scheme search (issue 10, docs/synthesis.md): periods built of pairs, a path of moves and
/// its inverse path (which gives principle 2.2.2 and returns the IMU to its start), explored
/// exhaustively where the space is small and by a seeded genetic search where it is not.
/// Candidates are evaluated in parallel by synthesis::SchemeEvaluator; every decision is taken
/// in one thread in a fixed order, so the result does not depend on the number of threads.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rinskit/synthesis/evaluator.hpp"

namespace rinskit::synthesis {

/// The space of periods: k pairs (B₁ B₁⁻¹ B₂ B₂⁻¹ … B_k B_k⁻¹), each path B_i of L moves from the
/// start attitude, so a period has N = 2·k·L sequences.
struct SearchSpace {
  std::vector<int> sequences = {48};  ///< period lengths N (even)
  std::vector<int> pairs;             ///< numbers of pairs k (dividing N/2); empty = every divisor
  bool quarter_turns = true;          ///< moves of ±90°
  bool half_turns = false;            ///< moves of ±180°
  bool inner = true;                  ///< the inner gimbal may turn
  bool outer = true;                  ///< the outer gimbal may turn
};

/// One family of the space: N sequences as k pairs of L-move paths.
struct Structure {
  int sequences = 0, pairs = 0, path = 0;  ///< N, k, L
};
/// The families of a space, in order of N, then k.
/// @throws std::invalid_argument if a length is odd or not positive, or no family remains.
std::vector<Structure> structures(const SearchSpace& space);
/// The moves a path may use.
std::vector<Move> alphabet(const SearchSpace& space);
/// The period of a genome (k paths of L moves, concatenated): each path followed by its inverse.
std::vector<Move> expand(const std::vector<Move>& genome, const Structure& st);
/// The genome of a period of that structure, or an empty vector if the period is not one.
std::vector<Move> genome_of(const std::vector<Move>& period, const Structure& st);
/// How many genomes of the structure the exhaustive search visits: paths in which no move
/// undoes the one before it.
double space_size(const Structure& st, int alphabet_size);

enum class SearchMethod { kAuto, kExhaustive, kGenetic };

struct SearchOptions {
  SearchMethod method = SearchMethod::kAuto;
  /// kAuto searches a family exhaustively if it holds at most this many genomes.
  double max_exhaustive = 200000;
  std::uint64_t seed = 1;
  int threads = 0;                ///< 0: every hardware thread
  int population = 40;            ///< genetic: survivors per generation, per family
  int offspring = 80;             ///< genetic: children per generation
  int generations = 60;           ///< genetic: generations per family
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
