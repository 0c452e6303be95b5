#include "rinskit/noise/allan.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <memory>
#include <fmt/format.h>

namespace rinskit::noise {
namespace {

using Point = std::array<double, kChannels>;
using Sums = std::array<long double, kChannels>;

// Samples whose mean is removed before cumulating: the cumulated residual then stays small and
// the second differences of 86 million points lose no digits to cancellation (allantools does
// the same after Benkler). Earth rate and gravity go with the mean; the differences cancel them.
constexpr std::size_t kMeanSamples = 1024;
constexpr int kBlock = 1024;

// Order of the difference: 2 (Allan, modified) or 3 (Hadamard).
int order_of(AllanKind k) { return k == AllanKind::kHadamard ? 3 : 2; }

// The last `cap` cumulated values at one stride s: entry i holds θ at phase index i·s.
struct Ring {
  std::int64_t stride = 1;
  std::int64_t cap = 0;    // a power of two, so that an index is a mask (a division per
  std::int64_t mask = 0;   // difference cost more than the difference)
  std::int64_t count = 0;  // entries pushed since phase index 0
  std::vector<Point> v;
  Ring(std::int64_t s, std::int64_t need) : stride(s), cap(static_cast<std::int64_t>(std::bit_ceil(static_cast<std::uint64_t>(need)))),
                                            mask(cap - 1), v(static_cast<std::size_t>(cap)) {}
  bool full() const { return count >= cap; }
  void push(const Point& p) { v[static_cast<std::size_t>(count++ & mask)] = p; }
  // θ at entry i (phase index i·stride); i must be within the last cap entries.
  const Point& at(std::int64_t i) const { return v[static_cast<std::size_t>(i & mask)]; }
  std::int64_t oldest() const { return std::max<std::int64_t>(0, count - cap); }
};

// One cluster time. Differences are taken on its ring's entries, mp = m/stride apart.
struct Cluster {
  std::int64_t m = 0;
  std::int64_t mp = 0;
  std::size_t ring = 0;
  bool active = false;
  std::int64_t terms = 0;
  // Σ of squared differences: in double over blocks of kBlock terms (an x87 long-double add in
  // memory per term and channel cost 1 µs per sample), each block then added in long double.
  Sums sum{};
  Point part{};
  int npart = 0;
  void add_part() {
    if (++npart < kBlock) return;
    for (int ch = 0; ch < kChannels; ++ch) {
      sum[ch] += part[ch];
      part[ch] = 0.0;
    }
    npart = 0;
  }
  long double total(int ch) const { return sum[ch] + part[ch]; }
  // Modified deviation: the last mp second differences and their running sum.
  std::vector<Point> d;
  std::int64_t nd = 0;
  std::int64_t pos = 0;  // slot of the oldest second difference
  Point run{};           // their sum, recomputed from the slots at every wrap (no drift)
};

}  // namespace

const char* kind_name(AllanKind k) {
  switch (k) {
    case AllanKind::kOverlapping: return "overlapping";
    case AllanKind::kModified: return "modified";
    case AllanKind::kHadamard: return "hadamard";
  }
  return "?";
}

bool parse_kind(const std::string& name, AllanKind* out) {
  for (AllanKind k : {AllanKind::kOverlapping, AllanKind::kModified, AllanKind::kHadamard})
    if (name == kind_name(k)) {
      *out = k;
      return true;
    }
  return false;
}

const char* channel_name(int c) {
  static const char* names[kChannels] = {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"};
  return c >= 0 && c < kChannels ? names[c] : "?";
}

bool AllanOptions::is_valid(std::string* why) const {
  auto fail = [&](std::string s) {
    if (why) *why = std::move(s);
    return false;
  };
  if (points_per_decade < 1 || points_per_decade > 100)
    return fail(fmt::format("points per decade must be 1 to 100, got {}", points_per_decade));
  if (!(max_tau_fraction > 0.0 && max_tau_fraction <= 0.5))
    return fail(fmt::format("the largest cluster time must be more than 0 and at most half the record, got {}",
                            max_tau_fraction));
  if (exact_max_m < 1 || exact_max_m > (std::int64_t{1} << 24))
    return fail(fmt::format("exact_max_m must be 1 to 2^24, got {}", exact_max_m));
  if (decimated_points < 2 || decimated_points > exact_max_m + 1)
    return fail(fmt::format("decimated_points must be 2 to exact_max_m + 1, got {}", decimated_points));
  if (!(confidence > 0.0 && confidence < 1.0))
    return fail(fmt::format("the confidence must be between 0 and 1, got {}", confidence));
  if (min_taus < 1) return fail(fmt::format("min_taus must be at least 1, got {}", min_taus));
  return true;
}

std::vector<std::int64_t> cluster_lengths(int points_per_decade, std::int64_t m_max) {
  std::vector<std::int64_t> out;
  for (int k = 0;; ++k) {
    const double x = std::pow(10.0, static_cast<double>(k) / points_per_decade);
    const auto m = static_cast<std::int64_t>(std::llround(x));
    if (m > m_max) break;
    if (out.empty() || m != out.back()) out.push_back(m);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Degrees of freedom and χ² quantiles.

double oadev_edf(double N, double m, int alpha) {
  // SP1065 Table 5 (Howe, Allan & Barnes 1981); N phase points.
  double nu = 0.0;
  switch (alpha) {
    case 2: nu = (N + 1.0) * (N - 2.0 * m) / (2.0 * (N - m)); break;
    case 1: {
      const double a = std::log((N - 1.0) / (2.0 * m)) * std::log((2.0 * m + 1.0) * (N - 1.0) / 4.0);
      nu = std::exp(std::sqrt(std::max(a, 0.0)));
      break;
    }
    case 0: nu = (3.0 * (N - 1.0) / (2.0 * m) - 2.0 * (N - 2.0) / N) * 4.0 * m * m / (4.0 * m * m + 5.0); break;
    case -1:
      nu = m == 1.0 ? 2.0 * (N - 2.0) * (N - 2.0) / (2.3 * N - 4.9) : 5.0 * N * N / (4.0 * m * (N + 3.0 * m));
      break;
    default: {
      const double a = (N - 1.0) * (N - 1.0) - 3.0 * m * (N - 1.0) + 4.0 * m * m;
      nu = (N - 2.0) / m * a / ((N - 3.0) * (N - 3.0));
      break;
    }
  }
  // The closed forms are asymptotic; at the last few clusters they can fall below one.
  return std::max(nu, 1.0);
}

namespace {
// Regularized lower incomplete gamma P(a, x): series for x < a + 1, else Lentz's continued
// fraction for Q = 1 − P (Abramowitz & Stegun 6.5.29 and 6.5.31).
double gamma_p(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double lg = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 100000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return sum * std::exp(lg);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(lg) * h;
}
}  // namespace

double chi2_quantile(double p, double nu) {
  if (!(p > 0.0 && p < 1.0) || !(nu > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  // Bisection on the CDF P(ν/2, x/2), which is monotonic: slow but sure, and only called once
  // per τ and channel. Bracket: the CDF at 0 is 0; grow the upper end until it passes p.
  double lo = 0.0, hi = std::max(1.0, nu);
  while (gamma_p(0.5 * nu, 0.5 * hi) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (gamma_p(0.5 * nu, 0.5 * mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// ---------------------------------------------------------------------------------------------

struct AllanAccumulator::Impl {
  double dt;
  AllanOptions opt;
  int order;
  std::int64_t n = 0;  // samples added
  // Before the mean is known.
  std::vector<Point> head;
  bool started = false;
  Point offset{};       // per-sample increment removed before cumulating
  Sums theta{};         // cumulated residual, long double
  Sums raw_sum{};       // Σ increments, for the mean
  Point first{};        // the first sample's increments
  std::array<bool, kChannels> varies{};  // some increment differs from the first (bit for bit)
  std::vector<Ring> rings;        // [0] stride 1, then strides s_min, 2 s_min, ...
  std::vector<Cluster> clusters;  // in increasing m
  std::vector<std::int64_t> grid; // raw m of the τ grid not yet turned into clusters
  std::size_t grid_next = 0;
  std::int64_t grid_limit = 0;    // grid generated up to this raw m
  std::int64_t s_min = 0;         // first decimated stride

  Impl(double dt_, const AllanOptions& o) : dt(dt_), opt(o), order(order_of(o.kind)) {
    rings.emplace_back(1, order * opt.exact_max_m + 1);
    s_min = 2;
    while ((opt.exact_max_m + 1 + s_min - 1) / s_min > opt.decimated_points) s_min *= 2;
    // Rings are added one per octave; never more than 64, so references into the vector stay valid.
    rings.reserve(64);
    Point zero{};
    rings[0].push(zero);  // θ_0 = 0
  }

  std::int64_t stride_for(std::int64_t m) const {
    if (m <= opt.exact_max_m) return 1;
    std::int64_t s = s_min;
    while ((m + s / 2) / s > opt.decimated_points) s *= 2;
    return s;
  }
  // A decimated ring holds a cluster's order·m/s + 1 points, and everything the ring before it
  // held when that filled (it starts as a copy of it).
  std::int64_t ring_cap() const {
    return std::max(order * opt.decimated_points + 1, rings[0].cap / s_min + 1);
  }

  // Make clusters for the grid's m up to phase index p / order (their first difference is due).
  void extend_grid(std::int64_t p) {
    const std::int64_t want = p / order;
    while (grid_limit < want) {
      grid_limit = std::max<std::int64_t>(1, grid_limit * 2);
      grid = cluster_lengths(opt.points_per_decade, grid_limit);
    }
    while (grid_next < grid.size() && grid[grid_next] <= want) {
      const std::int64_t raw = grid[grid_next++];
      const std::int64_t s = stride_for(raw);
      const std::int64_t m = std::max<std::int64_t>(1, (raw + s / 2) / s) * s;
      if (!clusters.empty() && m <= clusters.back().m) continue;
      Cluster c;
      c.m = m;
      c.mp = m / s;
      c.ring = s == 1 ? 0 : static_cast<std::size_t>(1 + std::countr_zero(static_cast<std::uint64_t>(s / s_min)));
      if (opt.kind == AllanKind::kModified) c.d.resize(static_cast<std::size_t>(c.mp));
      clusters.push_back(std::move(c));
    }
  }

  // The difference ending at ring entry i (phase index i·stride) for cluster c.
  void term(Cluster& c, const Ring& r, std::int64_t i) {
    const std::int64_t k = c.mp;
    const Point& a = r.at(i);
    const Point& b = r.at(i - k);
    const Point& e = r.at(i - 2 * k);
    if (opt.kind == AllanKind::kOverlapping) {
      for (int ch = 0; ch < kChannels; ++ch) {
        const double d = a[ch] - 2.0 * b[ch] + e[ch];
        c.part[ch] += d * d;
      }
      c.add_part();
      ++c.terms;
    } else if (opt.kind == AllanKind::kHadamard) {
      const Point& f = r.at(i - 3 * k);
      for (int ch = 0; ch < kChannels; ++ch) {
        const double d = a[ch] - 3.0 * b[ch] + 3.0 * e[ch] - f[ch];
        c.part[ch] += d * d;
      }
      c.add_part();
      ++c.terms;
    } else {
      // Running sum over the last mp second differences.
      Point& slot = c.d[static_cast<std::size_t>(c.pos)];
      for (int ch = 0; ch < kChannels; ++ch) {
        const double d = a[ch] - 2.0 * b[ch] + e[ch];
        if (c.nd >= k) c.run[ch] -= slot[ch];
        c.run[ch] += d;
        slot[ch] = d;
      }
      ++c.nd;
      if (++c.pos == k) {
        c.pos = 0;
        // Every k terms: the window is exactly the slots; resum them so rounding cannot accumulate.
        if (c.nd >= k)
          for (int ch = 0; ch < kChannels; ++ch) {
            long double t = 0;
            for (const Point& x : c.d) t += x[ch];
            c.run[ch] = static_cast<double>(t);
          }
      }
      if (c.nd >= k) {
        for (int ch = 0; ch < kChannels; ++ch) c.part[ch] += c.run[ch] * c.run[ch];
        c.add_part();
        ++c.terms;
      }
    }
  }

  // Phase point p (= samples so far) has been pushed into ring j.
  void update_ring(std::size_t j) {
    const Ring& r = rings[j];
    const std::int64_t i = r.count - 1;
    for (Cluster& c : clusters) {
      if (c.ring != j) continue;
      const std::int64_t first = 2 * c.mp + (order == 3 ? c.mp : 0);
      if (i < first) continue;
      if (!c.active) {
        // Catch up on the differences the ring already holds (it has dropped nothing yet).
        if (r.oldest() > 0) throw std::logic_error("allan: a ring dropped values a cluster needs");
        c.active = true;
        for (std::int64_t k = first; k < i; ++k) term(c, r, k);
      }
      term(c, r, i);
    }
  }

  void push_phase(const Point& p) {
    const std::int64_t idx = n;  // phase index of p
    extend_grid(idx);
    for (std::size_t j = 0; j < rings.size() || j == 0; ++j) {
      Ring& r = rings[j];
      if (idx % r.stride != 0) break;  // strides double: a finer ring's miss is a coarser's too
      if (r.full()) {
        const std::int64_t s_next = j == 0 ? s_min : 2 * r.stride;
        if (j + 1 == rings.size()) {
          // Start the next coarser ring from everything this one holds (from phase 0).
          Ring nr(s_next, ring_cap());
          const std::int64_t step = s_next / r.stride;
          for (std::int64_t k = 0; k < r.count; k += step) nr.push(r.at(k));
          rings.push_back(std::move(nr));
        }
      }
      rings[j].push(p);
      update_ring(j);
    }
  }

  void feed(const Point& inc) {
    Point p;
    for (int ch = 0; ch < kChannels; ++ch) {
      theta[ch] += static_cast<long double>(inc[ch]) - offset[ch];
      p[ch] = static_cast<double>(theta[ch]);
    }
    ++n;
    push_phase(p);
  }

  void start() {
    if (started) return;
    started = true;
    for (int ch = 0; ch < kChannels; ++ch) {
      long double s = 0;
      for (const Point& h : head) s += h[ch];
      offset[ch] = head.empty() ? 0.0 : static_cast<double>(s / head.size());
    }
    std::vector<Point> h;
    h.swap(head);
    n = 0;
    for (const Point& x : h) feed(x);
  }

  void add(const Point& inc) {
    for (int ch = 0; ch < kChannels; ++ch)
      if (!std::isfinite(inc[ch]))
        throw AllanError(samples() + 1,
                         fmt::format("sample {}: the {} increment is not a finite number", samples() + 1, channel_name(ch)));
    if (samples() == 0) first = inc;
    for (int ch = 0; ch < kChannels; ++ch) {
      raw_sum[ch] += inc[ch];
      varies[ch] = varies[ch] || inc[ch] != first[ch];
    }
    if (!started) {
      head.push_back(inc);
      if (head.size() >= kMeanSamples) start();
      return;
    }
    feed(inc);
  }
  std::int64_t samples() const { return started ? n : static_cast<std::int64_t>(head.size()); }

  std::size_t memory() const {
    std::size_t b = head.capacity() * sizeof(Point);
    for (const Ring& r : rings) b += r.v.capacity() * sizeof(Point);
    for (const Cluster& c : clusters) b += sizeof(Cluster) + c.d.capacity() * sizeof(Point);
    return b;
  }
};

AllanAccumulator::AllanAccumulator(double dt, const AllanOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument("Allan options: " + why);
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument(fmt::format("Allan deviation: the sampling interval must be > 0, got {}", dt));
  impl_ = new Impl(dt, options);
}
AllanAccumulator::~AllanAccumulator() { delete impl_; }
void AllanAccumulator::add(const std::array<double, kChannels>& increments) { impl_->add(increments); }
std::int64_t AllanAccumulator::samples() const { return impl_->samples(); }

void set_noise_types(AllanResult& r, int ch, const std::vector<int>& alpha) {
  const std::size_t T = r.tau.size();
  if (alpha.size() != T) throw std::invalid_argument("set_noise_types: one noise type per tau");
  const double p_low = 0.5 * (1.0 - r.confidence), p_high = 1.0 - p_low;
  const std::vector<double>& d = r.dev[ch];
  r.alpha[ch] = alpha;
  r.low[ch].resize(T);
  r.high[ch].resize(T);
  r.edf[ch].resize(T);
  const std::vector<std::int64_t> segs = r.segments.empty() ? std::vector<std::int64_t>{r.samples} : r.segments;
  for (std::size_t i = 0; i < T; ++i) {
    const double stride = static_cast<double>(r.stride[i]);
    const double mp = static_cast<double>(r.m[i]) / stride;
    double nu = 0.0;
    for (const std::int64_t n : segs) {
      // A record reaches this τ if result() kept it there: m ≤ a tenth (the fraction) of it.
      if (!r.segments.empty() &&
          static_cast<double>(r.m[i]) > std::floor(r.max_tau_fraction * static_cast<double>(n)))
        continue;
      const double Np = static_cast<double>(n) / stride + 1.0;  // phase points of the decimated series
      if (r.kind == AllanKind::kOverlapping) {
        if (alpha[i] == kAlphaUnknown)
          nu += std::min({oadev_edf(Np, mp, 0), oadev_edf(Np, mp, -1), oadev_edf(Np, mp, -2)});
        else
          nu += oadev_edf(Np, mp, alpha[i]);
      } else {
        // Conservative: the non-overlapping differences, K − 2 for K = ⌊(N' − 1)/m'⌋ clusters
        // (both estimators span three clusters).
        nu += std::max(1.0, std::floor((Np - 1.0) / mp) - 2.0);
      }
    }
    nu = std::max(nu, 1.0);
    r.edf[ch][i] = nu;
    r.low[ch][i] = std::sqrt(d[i] * d[i] * nu / chi2_quantile(p_high, nu));
    r.high[ch][i] = std::sqrt(d[i] * d[i] * nu / chi2_quantile(p_low, nu));
  }
}

AllanResult AllanAccumulator::result() const {
  Impl& s = *impl_;
  s.start();
  const AllanOptions& o = s.opt;
  const std::int64_t N = s.n;
  const auto m_max = static_cast<std::int64_t>(std::floor(o.max_tau_fraction * static_cast<double>(N)));
  AllanResult r;
  r.kind = o.kind;
  r.dt = s.dt;
  r.samples = N;
  r.confidence = o.confidence;
  r.max_tau_fraction = o.max_tau_fraction;
  for (int ch = 0; ch < kChannels; ++ch)
    r.mean[ch] = N > 0 ? static_cast<double>(s.raw_sum[ch] / N) / s.dt : 0.0;
  for (const Cluster& c : s.clusters) {
    if (c.m > m_max || c.terms < 1) continue;
    r.m.push_back(c.m);
    r.stride.push_back(c.m / c.mp);
    r.tau.push_back(static_cast<double>(c.m) * s.dt);
    r.terms.push_back(c.terms);
    for (int ch = 0; ch < kChannels; ++ch) {
      const long double tau = static_cast<long double>(c.m) * s.dt;
      long double var = c.total(ch) / c.terms;
      if (o.kind == AllanKind::kOverlapping) var /= 2.0L * tau * tau;
      else if (o.kind == AllanKind::kHadamard) var /= 6.0L * tau * tau;
      else var /= 2.0L * c.mp * c.mp * tau * tau;
      r.dev[ch].push_back(std::sqrt(static_cast<double>(var)));
    }
  }
  if (static_cast<int>(r.tau.size()) < o.min_taus)
    throw AllanError(0, fmt::format("the record is too short: {} samples ({:.6g} s) give {} cluster time(s) up to {:g} of "
                                    "its length, and at least {} are needed ({} samples at {} points per decade)",
                                    N, static_cast<double>(N) * s.dt, r.tau.size(), o.max_tau_fraction, o.min_taus,
                                    [&] {
                                      const auto g = cluster_lengths(o.points_per_decade, std::int64_t{1} << 40);
                                      const double need = static_cast<double>(g[static_cast<std::size_t>(o.min_taus - 1)]);
                                      return static_cast<std::int64_t>(std::ceil(need / o.max_tau_fraction));
                                    }(),
                                    o.points_per_decade));
  for (int ch = 0; ch < kChannels; ++ch) {
    std::vector<double>& d = r.dev[ch];
    // A constant channel's residual is rounding only: its deviation is exactly zero.
    r.constant[ch] = !s.varies[ch] || std::all_of(d.begin(), d.end(), [](double v) { return v == 0.0; });
    if (r.constant[ch]) std::fill(r.dev[ch].begin(), r.dev[ch].end(), 0.0);
    set_noise_types(r, ch, std::vector<int>(r.tau.size(), kAlphaUnknown));
  }
  r.memory_bytes = s.memory();
  return r;
}

AllanResult pool_results(const std::vector<AllanResult>& parts) {
  if (parts.empty()) throw std::invalid_argument("pool_results: no records");
  const AllanResult& a = parts.front();
  AllanResult r;
  r.kind = a.kind;
  r.dt = a.dt;
  r.confidence = a.confidence;
  r.max_tau_fraction = a.max_tau_fraction;
  // Every m that any record has, in increasing order (the grid is the same for all).
  std::vector<std::int64_t> ms;
  for (const AllanResult& p : parts) {
    if (p.kind != a.kind || p.dt != a.dt) throw std::invalid_argument("pool_results: records of different kind or dt");
    ms.insert(ms.end(), p.m.begin(), p.m.end());
    r.samples += p.samples;
    r.segments.push_back(p.samples);
    r.memory_bytes = std::max(r.memory_bytes, p.memory_bytes);
  }
  std::sort(ms.begin(), ms.end());
  ms.erase(std::unique(ms.begin(), ms.end()), ms.end());
  std::array<long double, kChannels> mean{};
  for (const AllanResult& p : parts)
    for (int ch = 0; ch < kChannels; ++ch) mean[ch] += static_cast<long double>(p.mean[ch]) * p.samples;
  for (int ch = 0; ch < kChannels; ++ch) {
    r.mean[ch] = static_cast<double>(mean[ch] / r.samples);
    r.constant[ch] = true;
    for (const AllanResult& p : parts) r.constant[ch] = r.constant[ch] && p.constant[ch];
  }
  for (const std::int64_t m : ms) {
    std::array<long double, kChannels> s{};
    std::int64_t n = 0, stride = 1;
    for (const AllanResult& p : parts) {
      const auto it = std::find(p.m.begin(), p.m.end(), m);
      if (it == p.m.end()) continue;
      const auto i = static_cast<std::size_t>(it - p.m.begin());
      stride = p.stride[i];
      n += p.terms[i];
      for (int ch = 0; ch < kChannels; ++ch)
        s[ch] += static_cast<long double>(p.dev[ch][i]) * p.dev[ch][i] * p.terms[i];
    }
    r.m.push_back(m);
    r.stride.push_back(stride);
    r.tau.push_back(static_cast<double>(m) * r.dt);
    r.terms.push_back(n);
    for (int ch = 0; ch < kChannels; ++ch) r.dev[ch].push_back(std::sqrt(static_cast<double>(s[ch] / n)));
  }
  for (int ch = 0; ch < kChannels; ++ch) set_noise_types(r, ch, std::vector<int>(r.tau.size(), kAlphaUnknown));
  return r;
}

AllanResult allan_deviation(imu::SampleSource& source, double dt, const AllanOptions& options) {
  AllanAccumulator acc(dt, options);
  imu::ImuSample smp;
  while (source.next(smp))
    acc.add({smp.dtheta.x(), smp.dtheta.y(), smp.dtheta.z(), smp.dv.x(), smp.dv.y(), smp.dv.z()});
  return acc.result();
}

}  // namespace rinskit::noise
