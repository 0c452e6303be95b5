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
    if (!ev.feasible) {
      for (const std::string& v : ev.violations) ++violations_[v];
      return;
    }
    // A period can belong to several families (a mirrored one is also free): file it once.
    if (!filed_.insert(key_of(period)).second) return;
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
    r.violations = violations_;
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
  std::unordered_set<std::string> filed_;
  std::map<std::string, long> violations_;
};

// A member of a genetic population.
struct Individual {
  Genome genome;
  std::string key;
  Evaluation eval;
  double fitness = 0.0;
};

// Order of quality: feasible by fitness, then infeasible by how far from feasible.
bool better_individual(const Individual& a, const Individual& b) {
  if (a.eval.feasible != b.eval.feasible) return a.eval.feasible;
  if (a.eval.feasible && a.fitness != b.fitness) return a.fitness < b.fitness;
  if (!a.eval.feasible && a.eval.infeasibility != b.eval.infeasibility)
    return a.eval.infeasibility < b.eval.infeasibility;
  return a.key < b.key;
}

// Evaluates genomes of one family in parallel and files them in the archive; remembers every
// period seen so that none is evaluated twice.
class FamilyRunner {
 public:
  FamilyRunner(const SchemeEvaluator& ev, const SearchOptions& opt, const Structure& st, int threads, Archive* archive)
      : ev_(ev), opt_(opt), st_(st), threads_(threads), archive_(archive) {}

  bool fresh(const Genome& g) { return seen_.insert(key_of(expand(g, st_))).second; }

  std::vector<Individual> evaluate(const std::vector<Genome>& genomes) {
    std::vector<std::vector<Move>> periods;
    periods.reserve(genomes.size());
    for (const Genome& g : genomes) periods.push_back(expand(g, st_));
    const std::vector<Evaluation> evs = evaluate_all(ev_, periods, threads_);
    std::vector<Individual> out;
    out.reserve(genomes.size());
    for (size_t i = 0; i < genomes.size(); ++i) {
      Individual ind{genomes[i], key_of(periods[i]), evs[i], 0.0};
      if (ind.eval.feasible) ind.fitness = fitness(ind.eval.objectives, opt_.reference, used(opt_));
      archive_->add(periods[i], st_, ind.eval, ind.fitness);
      out.push_back(std::move(ind));
    }
    return out;
  }

  const Structure& structure() const { return st_; }

 private:
  const SchemeEvaluator& ev_;
  const SearchOptions& opt_;
  Structure st_;
  int threads_;
  Archive* archive_;
  std::unordered_set<std::string> seen_;
};

class Genetic {
 public:
  Genetic(FamilyRunner* runner, const SearchSpace& space, const SearchOptions& opt, std::uint64_t seed)
      : run_(runner), st_(runner->structure()), opt_(opt), alpha_(alphabet(space)), rng_(seed) {}

  // Returns false if stopped by the progress callback.
  bool run(const SearchProgress& progress, const std::string& family, const Archive& archive) {
    std::vector<Genome> init;
    for (const auto& s : opt_.seeds) {
      const std::optional<Genome> g = genome_of(s, st_);
      if (!g) continue;
      for (int w = 0; w < 4; ++w) init.push_back(negated(*g, w));
    }
    int attempts = 0;
    while (static_cast<int>(init.size()) < opt_.population && attempts++ < 100 * opt_.population) init.push_back(random());
    std::vector<Genome> first;
    for (const Genome& g : init)
      if (run_->fresh(g)) first.push_back(g);
    pop_ = run_->evaluate(first);
    std::sort(pop_.begin(), pop_.end(), better_individual);
    if (progress && !progress(archive.evaluated(), family)) return false;
    for (int gen = 0; gen < opt_.generations && !pop_.empty(); ++gen) {
      std::vector<Genome> children;
      int tries = 0;
      while (static_cast<int>(children.size()) < opt_.offspring && tries++ < 50 * opt_.offspring) {
        Genome child = pick().genome;
        if (uniform() < 0.4 && pop_.size() > 1) crossover(&child, pick().genome);
        mutate(&child);
        if (uniform() < 0.5) mutate(&child);
        if (run_->fresh(child)) children.push_back(child);
      }
      if (children.empty()) break;  // nothing new left to try
      std::vector<Individual> born = run_->evaluate(children);
      pop_.insert(pop_.end(), born.begin(), born.end());
      std::sort(pop_.begin(), pop_.end(), better_individual);
      if (static_cast<int>(pop_.size()) > opt_.population) pop_.resize(static_cast<size_t>(opt_.population));
      if (progress && !progress(archive.evaluated(), family)) return false;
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
  void random_path(std::vector<Move>* out) {
    for (int i = 0; i < st_.path; ++i) out->push_back(random_move(i == 0 ? nullptr : &out->back()));
  }
  Genome random() {
    Genome g;
    const int paths = st_.mirrored ? 1 : st_.pairs;
    for (int b = 0; b < paths; ++b) random_path(&g.moves);
    if (st_.mirrored)
      for (int b = 1; b < st_.pairs; ++b) g.codes.push_back(below(mirror_codes(st_.path)));
    else if (st_.pairs > 1 && uniform() < 0.5)
      remirror(&g, 0);
    return g;
  }

  bool allowed(const Move& m) const { return std::find(alpha_.begin(), alpha_.end(), m) != alpha_.end(); }
  std::vector<Move> block(const Genome& g, int b) const {
    return {g.moves.begin() + b * st_.path, g.moves.begin() + (b + 1) * st_.path};
  }
  void set_block(Genome* g, int b, const std::vector<Move>& p) const {
    std::copy(p.begin(), p.end(), g->moves.begin() + b * st_.path);
  }
  // Free family: every path but `base` a random mirror image of path `base`.
  void remirror(Genome* g, int base) {
    const std::vector<Move> p = block(*g, base);
    for (int b = 0; b < st_.pairs; ++b)
      if (b != base) set_block(g, b, mirror_path(p, below(mirror_codes(st_.path))));
  }

  void crossover(Genome* child, const Genome& other) {
    if (!st_.mirrored && st_.pairs > 1) {
      for (int b = 0; b < st_.pairs; ++b)
        if (uniform() < 0.5) set_block(child, b, block(other, b));
      return;
    }
    const int cut = below(static_cast<int>(child->moves.size()));
    std::copy(other.moves.begin() + cut, other.moves.end(), child->moves.begin() + cut);
    for (size_t i = 0; i < child->codes.size(); ++i)
      if (uniform() < 0.5) child->codes[i] = other.codes[i];
  }

  void mutate(Genome* g) {
    const int n = static_cast<int>(g->moves.size());
    const int path = below(static_cast<int>(g->moves.size()) / st_.path);
    switch (below(7)) {
      case 0:  // one move replaced
        g->moves[static_cast<size_t>(below(n))] = random_move(nullptr);
        break;
      case 1: {  // one move turned the other way
        Move& m = g->moves[static_cast<size_t>(below(n))];
        m.quarters = -m.quarters;
        break;
      }
      case 2: {  // two moves of a path swapped
        const int i = below(st_.path), j = below(st_.path);
        std::swap(g->moves[static_cast<size_t>(path * st_.path + i)], g->moves[static_cast<size_t>(path * st_.path + j)]);
        break;
      }
      case 3: {  // a path shifted cyclically or reversed
        std::vector<Move> p = block(*g, path);
        if (uniform() < 0.5) std::reverse(p.begin(), p.end());
        else std::rotate(p.begin(), p.begin() + below(st_.path), p.end());
        set_block(g, path, p);
        break;
      }
      case 4:  // mirrored: one image changed; free: a path replaced by an image of another
        if (st_.mirrored) {
          if (!g->codes.empty()) g->codes[static_cast<size_t>(below(static_cast<int>(g->codes.size())))] = below(mirror_codes(st_.path));
        } else if (st_.pairs > 1) {
          set_block(g, below(st_.pairs), mirror_path(block(*g, path), below(mirror_codes(st_.path))));
        }
        break;
      case 5:  // mirrored: the images reordered; free: every path an image of one
        if (st_.mirrored) {
          if (g->codes.size() > 1) std::swap(g->codes[static_cast<size_t>(below(static_cast<int>(g->codes.size())))], g->codes.back());
        } else if (st_.pairs > 1) {
          remirror(g, path);
        }
        break;
      default: {  // 90° ↔ 180°
        Move& m = g->moves[static_cast<size_t>(below(n))];
        m.quarters = std::abs(m.quarters) == 1 ? 2 * m.quarters : m.quarters / 2;
        break;
      }
    }
    // Keep every move allowed.
    for (Move& m : g->moves)
      if (!allowed(m)) m = random_move(nullptr);
  }

  FamilyRunner* run_;
  Structure st_;
  const SearchOptions& opt_;
  std::vector<Move> alpha_;
  imu::Rng rng_;
  std::vector<Individual> pop_;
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

// The period's first inner and first outer turn are positive: one genome of each orbit of the
// sign symmetries (negated()).
bool canonical(const std::vector<Move>& period) {
  int seen = 0;
  for (const Move& m : period) {
    const int bit = 1 << m.gimbal;
    if (seen & bit) continue;
    if (m.quarters < 0) return false;
    seen |= bit;
    if (seen == 3) break;
  }
  return true;
}

// Exhaustive search with symmetry pruning: a genome's mirror images under the sign symmetries
// meet the principles exactly when it does, so the constraints are checked on one genome per
// orbit and the objectives computed for every image of a feasible one.
bool exhaustive(FamilyRunner* run, const SearchSpace& space, const SearchProgress& progress,
                const std::string& family, const Archive& archive) {
  const Structure& st = run->structure();
  const std::vector<std::vector<Move>> paths = all_paths(alphabet(space), st.path);
  const size_t np = paths.size();
  const int codes = st.mirrored ? st.pairs - 1 : 0;
  const size_t nc = static_cast<size_t>(mirror_codes(st.path));
  // Mixed-radix counter: path digits (k for a free family, 1 mirrored), then the codes.
  std::vector<size_t> radix(static_cast<size_t>(st.mirrored ? 1 : st.pairs), np);
  for (int c = 0; c < codes; ++c) radix.push_back(nc);
  std::vector<size_t> digit(radix.size(), 0);
  bool done = np == 0;
  while (!done) {
    std::vector<Genome> reps;
    while (reps.size() < kBatch && !done) {
      Genome g;
      const size_t npaths = st.mirrored ? 1 : static_cast<size_t>(st.pairs);
      for (size_t d = 0; d < npaths; ++d) g.moves.insert(g.moves.end(), paths[digit[d]].begin(), paths[digit[d]].end());
      for (size_t d = npaths; d < digit.size(); ++d) g.codes.push_back(static_cast<int>(digit[d]));
      // The enumeration visits each genome once: no need to remember them (a family can
      // hold millions).
      if (canonical(expand(g, st))) reps.push_back(g);
      size_t i = digit.size();
      while (i > 0 && ++digit[i - 1] == radix[i - 1]) digit[--i] = 0;
      done = i == 0;
    }
    const std::vector<Individual> evaluated = run->evaluate(reps);
    std::vector<Genome> images;
    for (const Individual& ind : evaluated)
      if (ind.eval.feasible) {
        // Images of different genomes differ, and are not canonical: only one orbit's can repeat.
        const size_t first = images.size();
        for (int w = 1; w < 4; ++w) {
          const Genome img = negated(ind.genome, w);
          if (img != ind.genome && std::find(images.begin() + static_cast<long>(first), images.end(), img) == images.end())
            images.push_back(img);
        }
      }
    run->evaluate(images);
    if (progress && !progress(archive.evaluated(), family)) return false;
  }
  return true;
}

}  // namespace

std::string to_string(const Structure& st) {
  return fmt::format("{} = {} x ({} + inverse){}", st.sequences, st.pairs, st.path, st.mirrored ? ", mirrored" : "");
}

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
      if (space.free_paths || k == 1) out.push_back({n, k, half / k, false});
      if (space.mirrored_paths && k > 1) out.push_back({n, k, half / k, true});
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

std::vector<Move> mirror_path(const std::vector<Move>& path, int code) {
  std::vector<Move> out = path;
  const int sign = code % 4;
  for (Move& m : out)
    if ((m.gimbal == 0 && (sign & 1)) || (m.gimbal == 1 && (sign & 2))) m.quarters = -m.quarters;
  if (!out.empty()) std::rotate(out.begin(), out.begin() + (code / 4) % static_cast<int>(out.size()), out.end());
  return out;
}

std::vector<Move> expand(const Genome& genome, const Structure& st) {
  std::vector<Move> out;
  out.reserve(static_cast<size_t>(st.sequences));
  auto pair = [&](auto first, auto last) {
    out.insert(out.end(), first, last);
    for (auto it = last; it != first;) out.push_back(inverse(*--it));
  };
  if (st.mirrored) {
    pair(genome.moves.begin(), genome.moves.end());
    for (int code : genome.codes) {
      const std::vector<Move> p = mirror_path(genome.moves, code);
      pair(p.begin(), p.end());
    }
    return out;
  }
  for (int b = 0; b < st.pairs; ++b) pair(genome.moves.begin() + b * st.path, genome.moves.begin() + (b + 1) * st.path);
  return out;
}

std::optional<Genome> genome_of(const std::vector<Move>& period, const Structure& st) {
  if (static_cast<int>(period.size()) != st.sequences) return std::nullopt;
  Genome g;
  if (st.mirrored) {
    g.moves.assign(period.begin(), period.begin() + st.path);
    for (int b = 1; b < st.pairs; ++b) {
      const std::vector<Move> p(period.begin() + 2 * b * st.path, period.begin() + (2 * b + 1) * st.path);
      int found = -1;
      for (int c = 0; c < mirror_codes(st.path) && found < 0; ++c)
        if (mirror_path(g.moves, c) == p) found = c;
      if (found < 0) return std::nullopt;
      g.codes.push_back(found);
    }
  } else {
    for (int b = 0; b < st.pairs; ++b)
      g.moves.insert(g.moves.end(), period.begin() + 2 * b * st.path, period.begin() + (2 * b + 1) * st.path);
  }
  if (expand(g, st) != period) return std::nullopt;
  return g;
}

double space_size(const Structure& st, int alphabet_size) {
  const double per_path = alphabet_size * std::pow(std::max(alphabet_size - 1, 1), st.path - 1);
  if (st.mirrored) return per_path * std::pow(mirror_codes(st.path), st.pairs - 1);
  return std::pow(per_path, st.pairs);
}

Genome negated(const Genome& genome, int which) {
  Genome g = genome;
  for (Move& m : g.moves)
    if (which & (1 << m.gimbal)) m.quarters = -m.quarters;
  return g;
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
    const std::string family = to_string(st);
    const double size = space_size(st, nalpha);
    const bool exh = options.method == SearchMethod::kExhaustive ||
                     (options.method == SearchMethod::kAuto && size <= options.max_exhaustive);
    if (options.method == SearchMethod::kExhaustive && size > 1e9)
      throw std::invalid_argument(
          fmt::format("family {} holds {:.3g} candidates: too many for an exhaustive search", family, size));
    methods.push_back(exh ? "exhaustive" : "genetic");
    FamilyRunner runner(evaluator, options, st, threads, &archive);
    if (exh) {
      stopped = !exhaustive(&runner, space, progress, family, archive);
    } else {
      // One random stream per family, derived from the seed.
      const std::uint64_t seed = imu::splitmix64(options.seed ^ (0x9E3779B97F4A7C15ull * (f + 1)));
      Genetic ga(&runner, space, options, seed);
      stopped = !ga.run(progress, family, archive);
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

namespace rinskit::synthesis {

Comparison evaluate_scheme(const rotation::Scheme& scheme, const DesignSpec& design) {
  DesignSpec d = design;
  d.turntable = scheme.turntable;
  const SchemeEvaluator ev(d);
  Comparison c;
  c.name = scheme.name;
  c.moves = ev.moves_of(scheme);
  c.eval = ev.evaluate(c.moves, true);
  return c;
}

SearchReport run_search(const SearchSpec& spec, const SearchProgress& progress) {
  SearchReport rep;
  rep.objectives = spec.options.objectives;
  if (rep.objectives.empty()) rep.objectives.assign(all_objectives().begin(), all_objectives().end());
  for (const rotation::Scheme& s : spec.reference) rep.reference.push_back(evaluate_scheme(s, spec.design));
  for (const rotation::Scheme& s : spec.compare) rep.compare.push_back(evaluate_scheme(s, spec.design));
  // The target: per objective the best reference value (a reference need not be feasible).
  for (Objective o : all_objectives()) {
    bool first = true;
    for (const Comparison& c : rep.reference) {
      const double v = c.eval.objectives[o];
      if (first || (larger_is_better(o) ? v > rep.target[o] : v < rep.target[o])) rep.target[o] = v;
      first = false;
    }
  }
  SearchOptions opt = spec.options;
  opt.objectives = rep.objectives;
  opt.reference = rep.target;
  const SchemeEvaluator ev(spec.design);
  auto seed_with = [&](const rotation::Scheme& s) {
    try {
      opt.seeds.push_back(ev.moves_of(s));
    } catch (const std::invalid_argument&) {
      // On another turntable: not a seed.
    }
  };
  for (const rotation::Scheme& s : spec.reference) seed_with(s);
  for (const rotation::Scheme& s : spec.compare) seed_with(s);
  for (std::vector<Comparison>* list : {&rep.reference, &rep.compare})
    for (Comparison& c : *list) c.fitness = fitness(c.eval.objectives, rep.target, rep.objectives);
  rep.result = search(ev, spec.space, opt, progress);
  for (const Candidate& c : rep.result.front)
    if (c.fitness <= 0.0 && no_worse(c.eval.objectives, rep.target, rep.objectives)) rep.winners.push_back(c);
  return rep;
}

}  // namespace rinskit::synthesis
