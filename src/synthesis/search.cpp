#include "rinskit/synthesis/search.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <fmt/format.h>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <unordered_set>

#include "rinskit/imu/noise.hpp"

namespace rinskit::synthesis {
namespace {

// Genomes of a batch evaluated together (exhaustive search).
constexpr size_t kBatch = 2048;

std::string key_of(const std::vector<Move>& period) {
  std::string k;
  k.reserve(period.size());
  for (const Move& m : period) k.push_back(static_cast<char>('A' + m.gimbal * 8 + (m.quarters + 2)));
  return k;
}

const std::vector<Objective>& used(const SearchOptions& o) {
  static const std::vector<Objective> all(all_objectives().begin(), all_objectives().end());
  return o.objectives.empty() ? all : o.objectives;
}

// Objective as a cost to minimise.
double cost(const Objectives& o, Objective k) { return larger_is_better(k) ? -o[k] : o[k]; }

// The search state shared by the families: counts, the front and the best candidates.
class Archive {
 public:
  Archive(const SearchOptions& opt) : opt_(opt), use_(used(opt)) {}

  void add(const std::vector<Move>& period, const Structure& st, const Evaluation& ev, double fit) {
    ++evaluated_;
    if (!ev.feasible) return;
    ++feasible_;
    Candidate c{period, st, ev, fit};
    // Best by fitness.
    auto better = [](const Candidate& a, const Candidate& b) {
      return a.fitness != b.fitness ? a.fitness < b.fitness : key_of(a.moves) < key_of(b.moves);
    };
    if (static_cast<int>(best_.size()) < opt_.keep || better(c, best_.back())) {
      best_.insert(std::upper_bound(best_.begin(), best_.end(), c, better), c);
      if (static_cast<int>(best_.size()) > opt_.keep) best_.pop_back();
    }
    // Pareto front: drop the candidate if a member is no worse everywhere (equal objectives:
    // the first found stays), else remove the members it dominates.
    for (const Candidate& m : front_)
      if (no_worse(m.eval.objectives, ev.objectives, use_)) return;
    std::erase_if(front_, [&](const Candidate& m) { return dominates(ev.objectives, m.eval.objectives, use_); });
    front_.push_back(std::move(c));
  }

  SearchResult result() const {
    SearchResult r;
    r.evaluated = evaluated_;
    r.feasible = feasible_;
    r.front = front_;
    std::sort(r.front.begin(), r.front.end(), [](const Candidate& a, const Candidate& b) {
      return a.fitness != b.fitness ? a.fitness < b.fitness : key_of(a.moves) < key_of(b.moves);
    });
    r.best = best_;
    return r;
  }
  long evaluated() const { return evaluated_; }

 private:
  const SearchOptions& opt_;
  const std::vector<Objective>& use_;
  long evaluated_ = 0, feasible_ = 0;
  std::vector<Candidate> front_, best_;
};

// A member of a genetic population.
struct Individual {
  std::vector<Move> genome;
  std::string key;
  Evaluation eval;
  double fitness = 0.0;
};

// Order of quality: feasible by fitness, then infeasible by the number of violations.
bool better_individual(const Individual& a, const Individual& b) {
  if (a.eval.feasible != b.eval.feasible) return a.eval.feasible;
  if (a.eval.feasible && a.fitness != b.fitness) return a.fitness < b.fitness;
  if (!a.eval.feasible && a.eval.violations.size() != b.eval.violations.size())
    return a.eval.violations.size() < b.eval.violations.size();
  return a.key < b.key;
}

class Genetic {
 public:
  Genetic(const SchemeEvaluator& ev, const SearchSpace& space, const SearchOptions& opt, const Structure& st,
          std::uint64_t seed, int threads, Archive* archive)
      : ev_(ev), opt_(opt), st_(st), alpha_(alphabet(space)), rng_(seed), threads_(threads), archive_(archive) {}

  // Returns false if stopped by the progress callback.
  bool run(const SearchProgress& progress, const std::string& family) {
    std::vector<std::vector<Move>> init;
    for (const auto& s : opt_.seeds) {
      const std::vector<Move> g = genome_of(s, st_);
      if (g.empty()) continue;
      init.push_back(g);
      for (int t = 0; t < 4; ++t) init.push_back(transformed_all(g, t));
    }
    int attempts = 0;
    while (static_cast<int>(init.size()) < opt_.population && attempts++ < 100 * opt_.population)
      init.push_back(random_genome());
    pop_ = evaluate(unique(init));
    std::sort(pop_.begin(), pop_.end(), better_individual);
    if (progress && !progress(archive_->evaluated(), family)) return false;
    for (int gen = 0; gen < opt_.generations; ++gen) {
      std::vector<std::vector<Move>> children;
      int tries = 0;
      while (static_cast<int>(children.size()) < opt_.offspring && tries++ < 50 * opt_.offspring) {
        std::vector<Move> child = pick().genome;
        if (uniform() < 0.4 && pop_.size() > 1) crossover(&child, pick().genome);
        mutate(&child);
        if (uniform() < 0.5) mutate(&child);
        if (!fresh(child)) continue;
        children.push_back(child);
      }
      if (children.empty()) break;  // the family is exhausted
      std::vector<Individual> born = evaluate(children);
      pop_.insert(pop_.end(), born.begin(), born.end());
      std::sort(pop_.begin(), pop_.end(), better_individual);
      if (static_cast<int>(pop_.size()) > opt_.population) pop_.resize(static_cast<size_t>(opt_.population));
      if (progress && !progress(archive_->evaluated(), family)) return false;
    }
    return true;
  }

 private:
  double uniform() { return rng_.uniform(); }
  int below(int n) { return std::min(n - 1, static_cast<int>(uniform() * n)); }

  // Tournament of two on the sorted population: the better is the lower index.
  const Individual& pick() {
    const int n = static_cast<int>(pop_.size());
    return pop_[static_cast<size_t>(std::min(below(n), below(n)))];
  }

  Move random_move(const Move* previous) {
    for (;;) {
      const Move m = alpha_[static_cast<size_t>(below(static_cast<int>(alpha_.size())))];
      if (!previous || !(m == inverse(*previous)) || alpha_.size() == 1) return m;
    }
  }

  std::vector<Move> random_genome() {
    std::vector<Move> g;
    for (int b = 0; b < st_.pairs; ++b)
      for (int i = 0; i < st_.path; ++i) g.push_back(random_move(i == 0 ? nullptr : &g.back()));
    return g;
  }

  bool allowed(const Move& m) const { return std::find(alpha_.begin(), alpha_.end(), m) != alpha_.end(); }

  // Transforms of one path: 0 negate all, 1 negate inner, 2 negate outer, 3 reverse, 4 copy.
  std::vector<Move> transform(std::vector<Move> path, int t) const {
    if (t == 3) {
      std::reverse(path.begin(), path.end());
      return path;
    }
    for (Move& m : path)
      if (t == 0 || (t == 1 && m.gimbal == 0) || (t == 2 && m.gimbal == 1)) m.quarters = -m.quarters;
    return path;
  }
  std::vector<Move> transformed_all(const std::vector<Move>& g, int t) const {
    std::vector<Move> out;
    for (int b = 0; b < st_.pairs; ++b) {
      const std::vector<Move> p = transform(block(g, b), t);
      out.insert(out.end(), p.begin(), p.end());
    }
    return out;
  }
  std::vector<Move> block(const std::vector<Move>& g, int b) const {
    return {g.begin() + b * st_.path, g.begin() + (b + 1) * st_.path};
  }
  void set_block(std::vector<Move>* g, int b, const std::vector<Move>& p) const {
    std::copy(p.begin(), p.end(), g->begin() + b * st_.path);
  }

  void crossover(std::vector<Move>* child, const std::vector<Move>& other) {
    if (st_.pairs > 1) {
      for (int b = 0; b < st_.pairs; ++b)
        if (uniform() < 0.5) set_block(child, b, block(other, b));
    } else {
      const int cut = below(static_cast<int>(child->size()));
      std::copy(other.begin() + cut, other.end(), child->begin() + cut);
    }
  }

  void mutate(std::vector<Move>* g) {
    const int n = static_cast<int>(g->size());
    switch (below(6)) {
      case 0: {  // one move replaced
        const int i = below(n);
        (*g)[static_cast<size_t>(i)] = random_move(nullptr);
        break;
      }
      case 1: {  // one move reversed
        Move& m = (*g)[static_cast<size_t>(below(n))];
        const Move r{m.gimbal, -m.quarters};
        if (allowed(r)) m = r;
        break;
      }
      case 2: {  // two moves of a path swapped
        const int b = below(st_.pairs);
        const int i = below(st_.path), j = below(st_.path);
        std::swap((*g)[static_cast<size_t>(b * st_.path + i)], (*g)[static_cast<size_t>(b * st_.path + j)]);
        break;
      }
      case 3: {  // a path replaced by a transform of a path (the mirror of the paper's scheme)
        const int from = below(st_.pairs), to = below(st_.pairs);
        set_block(g, to, transform(block(*g, from), below(5)));
        break;
      }
      case 4: {  // two paths swapped
        const int a = below(st_.pairs), b = below(st_.pairs);
        const std::vector<Move> pa = block(*g, a);
        set_block(g, a, block(*g, b));
        set_block(g, b, pa);
        break;
      }
      default: {  // 90° ↔ 180°
        Move& m = (*g)[static_cast<size_t>(below(n))];
        const Move r{m.gimbal, std::abs(m.quarters) == 1 ? 2 * m.quarters : m.quarters / 2};
        if (allowed(r)) m = r;
        break;
      }
    }
    // Keep every move allowed (transforms keep the alphabet; a replaced one is drawn from it).
    for (Move& m : *g)
      if (!allowed(m)) m = random_move(nullptr);
  }

  bool fresh(const std::vector<Move>& genome) { return seen_.insert(key_of(expand(genome, st_))).second; }

  std::vector<std::vector<Move>> unique(const std::vector<std::vector<Move>>& genomes) {
    std::vector<std::vector<Move>> out;
    for (const auto& g : genomes)
      if (fresh(g)) out.push_back(g);
    return out;
  }

  std::vector<Individual> evaluate(const std::vector<std::vector<Move>>& genomes) {
    std::vector<std::vector<Move>> periods;
    for (const auto& g : genomes) periods.push_back(expand(g, st_));
    const std::vector<Evaluation> evs = evaluate_all(ev_, periods, threads_);
    std::vector<Individual> out;
    for (size_t i = 0; i < genomes.size(); ++i) {
      Individual ind{genomes[i], key_of(periods[i]), evs[i], 0.0};
      if (ind.eval.feasible) ind.fitness = fitness(ind.eval.objectives, opt_.reference, used(opt_));
      archive_->add(periods[i], st_, ind.eval, ind.fitness);
      out.push_back(std::move(ind));
    }
    return out;
  }

  const SchemeEvaluator& ev_;
  const SearchOptions& opt_;
  Structure st_;
  std::vector<Move> alpha_;
  imu::Rng rng_;
  int threads_;
  Archive* archive_;
  std::vector<Individual> pop_;
  std::unordered_set<std::string> seen_;
};

// Every path of L moves from the alphabet in which no move undoes the one before.
std::vector<std::vector<Move>> all_paths(const std::vector<Move>& alpha, int L) {
  std::vector<std::vector<Move>> out = {{}};
  for (int i = 0; i < L; ++i) {
    std::vector<std::vector<Move>> next;
    for (const auto& p : out)
      for (const Move& m : alpha) {
        if (!p.empty() && m == inverse(p.back())) continue;
        next.push_back(p);
        next.back().push_back(m);
      }
    out = std::move(next);
  }
  return out;
}

bool exhaustive(const SchemeEvaluator& ev, const SearchSpace& space, const SearchOptions& opt, const Structure& st,
                int threads, Archive* archive, const SearchProgress& progress, const std::string& family) {
  const std::vector<std::vector<Move>> paths = all_paths(alphabet(space), st.path);
  const size_t np = paths.size();
  std::vector<size_t> digit(static_cast<size_t>(st.pairs), 0);
  bool done = np == 0;
  while (!done) {
    std::vector<std::vector<Move>> periods;
    while (periods.size() < kBatch && !done) {
      std::vector<Move> genome;
      for (size_t d : digit) genome.insert(genome.end(), paths[d].begin(), paths[d].end());
      periods.push_back(expand(genome, st));
      // Next genome: mixed-radix counter over the paths, last pair fastest.
      size_t i = digit.size();
      while (i > 0 && ++digit[i - 1] == np) digit[--i] = 0;
      done = i == 0;
    }
    const std::vector<Evaluation> evs = evaluate_all(ev, periods, threads);
    for (size_t i = 0; i < periods.size(); ++i)
      archive->add(periods[i], st, evs[i],
                   evs[i].feasible ? fitness(evs[i].objectives, opt.reference, used(opt)) : 0.0);
    if (progress && !progress(archive->evaluated(), family)) return false;
  }
  return true;
}

}  // namespace

std::vector<Structure> structures(const SearchSpace& space) {
  std::vector<Structure> out;
  for (int n : space.sequences) {
    if (n < 2 || n % 2 != 0)
      throw std::invalid_argument(fmt::format("a period of {} sequences cannot be made of paths and their inverses: "
                                              "it must be even and at least 2",
                                              n));
    const int half = n / 2;
    for (int k = 1; k <= half; ++k) {
      if (half % k != 0) continue;
      if (!space.pairs.empty() && std::find(space.pairs.begin(), space.pairs.end(), k) == space.pairs.end()) continue;
      out.push_back({n, k, half / k});
    }
  }
  if (out.empty()) throw std::invalid_argument("no family of the search space: every number of pairs must divide N/2");
  return out;
}

std::vector<Move> alphabet(const SearchSpace& space) {
  std::vector<Move> out;
  for (int g = 0; g < 2; ++g) {
    if ((g == 0 && !space.inner) || (g == 1 && !space.outer)) continue;
    for (int q : {1, -1, 2, -2}) {
      if (std::abs(q) == 1 && !space.quarter_turns) continue;
      if (std::abs(q) == 2 && !space.half_turns) continue;
      out.push_back({g, q});
    }
  }
  if (out.empty()) throw std::invalid_argument("the search space allows no move (gimbals or angles)");
  return out;
}

std::vector<Move> expand(const std::vector<Move>& genome, const Structure& st) {
  std::vector<Move> out;
  out.reserve(static_cast<size_t>(st.sequences));
  for (int b = 0; b < st.pairs; ++b) {
    const auto first = genome.begin() + b * st.path, last = first + st.path;
    out.insert(out.end(), first, last);
    for (auto it = last; it != first;) out.push_back(inverse(*--it));
  }
  return out;
}

std::vector<Move> genome_of(const std::vector<Move>& period, const Structure& st) {
  if (static_cast<int>(period.size()) != st.sequences) return {};
  std::vector<Move> g;
  for (int b = 0; b < st.pairs; ++b)
    for (int i = 0; i < st.path; ++i) g.push_back(period[static_cast<size_t>(2 * b * st.path + i)]);
  return expand(g, st) == period ? g : std::vector<Move>{};
}

double space_size(const Structure& st, int alphabet_size) {
  const double per_path = alphabet_size * std::pow(std::max(alphabet_size - 1, 1), st.path - 1);
  return std::pow(per_path, st.pairs);
}

double fitness(const Objectives& o, const Objectives& ref, const std::vector<Objective>& use) {
  double worst = -std::numeric_limits<double>::infinity(), sum = 0.0;
  for (Objective k : use) {
    const double floor = std::max(1e-3 * std::abs(ref[k]), 1e-300);
    double r = std::log(std::max(o[k], floor) / std::max(ref[k], floor));
    if (larger_is_better(k)) r = -r;
    worst = std::max(worst, r);
    sum += r;
  }
  return use.empty() ? 0.0 : worst + 0.1 * sum / static_cast<double>(use.size());
}

bool no_worse(const Objectives& a, const Objectives& b, const std::vector<Objective>& use) {
  for (Objective k : use)
    if (cost(a, k) > cost(b, k)) return false;
  return true;
}

bool dominates(const Objectives& a, const Objectives& b, const std::vector<Objective>& use) {
  bool strictly = false;
  for (Objective k : use) {
    if (cost(a, k) > cost(b, k)) return false;
    if (cost(a, k) < cost(b, k)) strictly = true;
  }
  return strictly;
}

std::vector<Evaluation> evaluate_all(const SchemeEvaluator& evaluator, const std::vector<std::vector<Move>>& periods,
                                     int threads) {
  std::vector<Evaluation> out(periods.size());
  int n = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  n = std::min<int>(n, static_cast<int>(std::max<size_t>(1, periods.size())));
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (size_t i; (i = next.fetch_add(1)) < periods.size();) {
      try {
        out[i] = evaluator.evaluate(periods[i]);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = periods.size();
      }
    }
  };
  if (n == 1) {
    work();
  } else {
    std::vector<std::jthread> pool;
    for (int t = 0; t < n; ++t) pool.emplace_back(work);
  }
  if (error) std::rethrow_exception(error);
  return out;
}

SearchResult search(const SchemeEvaluator& evaluator, const SearchSpace& space, const SearchOptions& options,
                    const SearchProgress& progress) {
  if (options.population < 2 || options.offspring < 1 || options.generations < 0 || options.keep < 1)
    throw std::invalid_argument("the genetic search needs a population of 2 or more, offspring and keep of 1 or more");
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Structure> fams = structures(space);
  const int nalpha = static_cast<int>(alphabet(space).size());
  const int threads =
      options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  Archive archive(options);
  std::vector<std::string> methods;
  bool stopped = false;
  for (size_t f = 0; f < fams.size() && !stopped; ++f) {
    const Structure& st = fams[f];
    const std::string family = fmt::format("{} = {} x ({} + inverse)", st.sequences, st.pairs, st.path);
    const bool small = space_size(st, nalpha) <= options.max_exhaustive;
    const bool exh = options.method == SearchMethod::kExhaustive || (options.method == SearchMethod::kAuto && small);
    if (options.method == SearchMethod::kExhaustive && space_size(st, nalpha) > 1e9)
      throw std::invalid_argument(fmt::format("family {} holds {:.3g} candidates: too many for an exhaustive search",
                                              family, space_size(st, nalpha)));
    methods.push_back(exh ? "exhaustive" : "genetic");
    if (exh) {
      stopped = !exhaustive(evaluator, space, options, st, threads, &archive, progress, family);
    } else {
      // One stream per family, derived from the seed.
      const std::uint64_t seed = imu::splitmix64(options.seed ^ (0x9E3779B97F4A7C15ull * (f + 1)));
      Genetic ga(evaluator, space, options, st, seed, threads, &archive);
      stopped = !ga.run(progress, family);
    }
  }
  SearchResult r = archive.result();
  r.methods = methods;
  r.families = fams;
  r.threads = threads;
  r.stopped = stopped;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace rinskit::synthesis
