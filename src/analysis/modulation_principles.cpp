// The six design principles of Fan et al. 2021, section 2.2, as checks on one period of a
// scheme. docs/modulation.md states each criterion and why it reads the paper that way.
#include <Eigen/SVD>
#include <algorithm>
#include <utility>
#include <cmath>
#include <fmt/format.h>

#include "rinskit/analysis/modulation.hpp"
#include "rinskit/analysis/modulation_symbolic.hpp"
#include "rinskit/math/conventions.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::analysis {
namespace {
using rotation::TurntableMotion;

// Attitudes, axes and angles computed from exact 90° steps agree to rounding; this is how
// close two of them must be to count as equal.
constexpr double kGeomTol = 1e-9;

bool same(const Mat3& a, const Mat3& b) { return (a - b).cwiseAbs().maxCoeff() < kGeomTol; }
bool same(const Vec3& a, const Vec3& b) { return (a - b).cwiseAbs().maxCoeff() < kGeomTol; }

// "+E", "-U" for an n axis, "+x" for a p axis; the components otherwise.
std::string axis_text(const Vec3& v, const char* names) {
  for (int j = 0; j < 3; ++j)
    if (std::abs(std::abs(v(j)) - 1.0) < kGeomTol) return fmt::format("{}{}", v(j) > 0 ? '+' : '-', names[j]);
  return fmt::format("({:.3f}, {:.3f}, {:.3f})", v(0), v(1), v(2));
}

std::string join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

// "1, 2, 5-9, 12" from a sorted list of sequence numbers.
std::string ranges(const std::vector<int>& v) {
  std::vector<std::string> parts;
  for (size_t i = 0; i < v.size();) {
    size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
    parts.push_back(j == i ? fmt::format("{}", v[i]) : fmt::format("{}-{}", v[i], v[j]));
    i = j + 1;
  }
  return join(parts);
}

double max_abs(const Mat3x9& M) { return M.cwiseAbs().maxCoeff(); }

std::string symbolic_vector(const Mat3x9& M, double tol) {
  std::vector<std::string> rows;
  for (int r = 0; r < 3; ++r) rows.push_back(symbolic_combination(M.row(r).transpose(), tol));
  std::string out = "[";  // (built by appending: GCC 12 warns falsely on "[" + string)
  out += join(rows, "; ");
  out += "]";
  return out;
}

bool is_rotation(const SequenceAnalysis& s) { return s.angle != 0.0; }

PrincipleCheck centrosymmetric(const TurntableMotion& motion, const std::vector<SequenceAnalysis>& seq,
                               double tol) {
  PrincipleCheck c{"2.2.1", "centrosymmetric track", false, ""};
  Mat3 dwell = Mat3::Zero(), rot = Mat3::Zero();
  for (const auto& s : seq) {
    dwell += s.drift_dwell;
    rot += s.drift_rotation;
  }
  const Mat3 total = dwell + rot;
  const double T = motion.period();
  const bool closes = same(seq.back().C_n_p_end, seq.front().C_n_p_start);
  const double limit = tol * T;
  c.holds = closes && total.cwiseAbs().maxCoeff() <= limit;
  std::string ev = fmt::format("over T = {:.6g} s, ∫C_n_p dt has largest element {:.3g} s (dwells {:.3g} s, "
                               "rotations {:.3g} s; zero means ≤ {:.1g}·T)",
                               T, total.cwiseAbs().maxCoeff(), dwell.cwiseAbs().maxCoeff(),
                               rot.cwiseAbs().maxCoeff(), tol);
  if (total.cwiseAbs().maxCoeff() > limit) {
    Eigen::JacobiSVD<Mat3> svd(total, Eigen::ComputeFullV | Eigen::ComputeFullU);
    const Vec3 v = svd.matrixV().col(0);
    const Vec3 w = svd.matrixU().col(0);
    ev += fmt::format("; a constant drift along IMU ({:.3f}, {:.3f}, {:.3f}) accumulates most, {:.4g} s·ε "
                      "along n ({:.3f}, {:.3f}, {:.3f}) per period",
                      v(0), v(1), v(2), svd.singularValues()(0), w(0), w(1), w(2));
    if (dwell.cwiseAbs().maxCoeff() <= limit) ev += "; the dwell positions are symmetric, the rotation timing is not";
  }
  if (!closes) ev += "; the IMU does not return to its start attitude at the end of the period";
  c.evidence = ev;
  return c;
}

PrincipleCheck inverse_paths(const std::vector<SequenceAnalysis>& seq) {
  PrincipleCheck c{"2.2.2", "opposite rotation directions on the same track", false, ""};
  // A step's track: start and end attitude and the rotation vector in n. Its inverse runs
  // from the end to the start about the same n axis by the opposite angle. Tracks are
  // counted with multiplicity: each must be retraced as often as it is run.
  auto forward = [](const SequenceAnalysis& a, const SequenceAnalysis& b) {
    return same(a.C_n_p_start, b.C_n_p_start) && same(Vec3(a.axis_n * a.angle), Vec3(b.axis_n * b.angle));
  };
  auto reverse = [](const SequenceAnalysis& a, const SequenceAnalysis& b) {
    return same(a.C_n_p_start, b.C_n_p_end) && same(a.C_n_p_end, b.C_n_p_start) &&
           same(Vec3(a.axis_n * a.angle), Vec3(-b.axis_n * b.angle));
  };
  // Every rotation against every other was quadratic: a 10 000-step scheme took over 10 s under
  // the sanitizers (fuzz findings). Equal rotations (the same track, rate and acceleration) are
  // counted once, as a group with its multiplicity, and groups are found by a key, a fixed linear
  // form of the start attitude and the rotation vector, in sorted order: two tracks that match
  // differ by under kGeomTol in each of the 12 numbers, so their keys by under the sum of the
  // weights (< 12) times kGeomTol, and only the groups in that window are compared.
  static constexpr double kWeight[12] = {0.71, 0.53, 0.97, 0.61, 0.83, 0.59, 0.89, 0.67, 0.79, 0.57, 0.93, 0.73};
  auto key = [](const Mat3& C, const Vec3& rv) {
    double k = 0.0;
    for (int i = 0; i < 9; ++i) k += kWeight[i] * C(i);
    for (int i = 0; i < 3; ++i) k += kWeight[9 + i] * rv(i);
    return k;
  };
  auto timed = [](const SequenceAnalysis& a, const SequenceAnalysis& b) {
    return std::abs(b.rate - a.rate) <= kGeomTol * a.rate &&
           std::abs(b.acceleration - a.acceleration) <= kGeomTol * a.acceleration;
  };
  constexpr double kWindow = 12.0 * kGeomTol;
  std::vector<std::pair<double, size_t>> sorted;
  for (size_t k = 0; k < seq.size(); ++k)
    if (is_rotation(seq[k])) sorted.emplace_back(key(seq[k].C_n_p_start, Vec3(seq[k].axis_n * seq[k].angle)), k);
  std::sort(sorted.begin(), sorted.end());
  // The groups in key order: a representative, its key and how many rotations it stands for.
  struct Group {
    double key;
    size_t rep;
    int count;
  };
  std::vector<Group> groups;
  std::vector<size_t> group_of(seq.size(), 0);
  for (const auto& [kk, k] : sorted) {
    size_t g = groups.size();
    for (size_t i = groups.size(); i-- > 0 && groups[i].key >= kk - kWindow;)
      if (forward(seq[groups[i].rep], seq[k]) && timed(seq[groups[i].rep], seq[k])) {
        g = i;
        break;
      }
    if (g == groups.size()) groups.push_back({kk, k, 0});
    ++groups[g].count;
    group_of[k] = g;
  }
  // Calls f(group) for every group whose key is within the window of q.
  auto near = [&](double q, auto&& f) {
    auto it = std::lower_bound(groups.begin(), groups.end(), q - kWindow,
                               [](const Group& g, double v) { return g.key < v; });
    for (; it != groups.end() && it->key <= q + kWindow; ++it) f(*it);
  };
  struct Counts {
    int nf = 0, nr = 0, nr_timed = 0;
  };
  std::vector<Counts> counts(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    const SequenceAnalysis& a = seq[groups[g].rep];
    const Vec3 rv = a.axis_n * a.angle;
    Counts& n = counts[g];
    near(groups[g].key, [&](const Group& o) {
      if (forward(a, seq[o.rep])) n.nf += o.count;
    });
    near(key(a.C_n_p_end, Vec3(-rv)), [&](const Group& o) {
      if (reverse(a, seq[o.rep])) {
        n.nr += o.count;
        if (timed(a, seq[o.rep])) n.nr_timed += o.count;
      }
    });
  }
  std::vector<int> missing, timing;
  int pairs = 0;
  for (size_t k = 0; k < seq.size(); ++k) {
    if (!is_rotation(seq[k])) continue;
    const Counts& n = counts[group_of[k]];
    if (n.nr < n.nf) missing.push_back(seq[k].index);
    else if (n.nr_timed < n.nf) timing.push_back(seq[k].index);
    else ++pairs;
  }
  c.holds = missing.empty() && timing.empty();
  if (c.holds) {
    c.evidence = fmt::format("each of the {} rotations is retraced by a rotation about the same axis in n with the "
                             "opposite angle, from its end to its start, at the same rate and acceleration", pairs);
  } else {
    std::vector<std::string> parts;
    if (!missing.empty()) parts.push_back(fmt::format("no inverse path (same track, opposite direction) for sequence(s) {}",
                                                      ranges(missing)));
    if (!timing.empty())
      parts.push_back(fmt::format("sequence(s) {} are retraced only at another rate or acceleration", ranges(timing)));
    c.evidence = join(parts, "; ");
  }
  return c;
}

PrincipleCheck short_modulation_cycle(const TurntableMotion& motion, double tol) {
  PrincipleCheck c{"2.2.3", "opposite rotation directions around the same axis", false, ""};
  const double T = motion.period();
  const Mat3x9 h1 = delta_phi_between(motion, 0.0, 0.5 * T);
  const Mat3x9 h2 = delta_phi_between(motion, 0.5 * T, T);
  bool quarters = true;
  for (int q = 0; q < 4; ++q) quarters = quarters && max_abs(delta_phi_between(motion, q * T / 4, (q + 1) * T / 4)) <= tol;
  const bool halves = max_abs(h1) <= tol && max_abs(h2) <= tol;
  c.holds = halves;
  if (quarters) {
    c.evidence = "the Δφ caused by E returns to zero within every quarter period T/4 (and so within T/2)";
  } else if (halves) {
    c.evidence = "the Δφ caused by E returns to zero within each half period: every rotation in [0, T/2] and in "
                 "[T/2, T] is undone in the same half (not within each T/4)";
  } else {
    c.evidence = fmt::format("the Δφ caused by E does not return to zero within a half period: over [0, T/2] it is "
                             "{}, over [T/2, T] {}",
                             symbolic_vector(h1, tol), symbolic_vector(h2, tol));
    const Mat3x9 full = h1 + h2;
    c.evidence += max_abs(full) <= tol ? " (over the whole period T it cancels)"
                                       : fmt::format(" (over T: {})", symbolic_vector(full, tol));
  }
  return c;
}

PrincipleCheck alternate(const std::vector<SequenceAnalysis>& seq) {
  PrincipleCheck c{"2.2.4", "alternate rotating and dwelling", false, ""};
  std::vector<int> no_dwell;
  double shortest = -1.0;
  int rotations = 0;
  for (size_t k = 0; k < seq.size(); ++k) {
    if (!is_rotation(seq[k])) continue;
    ++rotations;
    // The dwell after a rotation, including any pure-dwell steps that follow it.
    double d = seq[k].t_end - seq[k].t_dwell;
    for (size_t j = k + 1; j < seq.size() && !is_rotation(seq[j]); ++j) d += seq[j].t_end - seq[j].t_dwell;
    if (!(d > 0.0)) no_dwell.push_back(seq[k].index);
    else if (shortest < 0.0 || d < shortest) shortest = d;
  }
  c.holds = no_dwell.empty();
  c.evidence = c.holds ? fmt::format("each of the {} rotations is followed by a dwell (shortest {:.6g} s)", rotations, shortest)
                       : fmt::format("sequence(s) {} are followed at once by another rotation, with no dwell", ranges(no_dwell));
  return c;
}

PrincipleCheck three_axes(const std::vector<SequenceAnalysis>& seq, double tol) {
  PrincipleCheck c{"2.2.5", "three axis rotations", false, ""};
  std::vector<std::string> axes;
  std::vector<bool> about(3, false);
  bool oblique = false;
  Vec9 excitation = Vec9::Zero();
  for (const auto& s : seq) {
    if (!is_rotation(s)) continue;
    bool aligned = false;
    for (int j = 0; j < 3; ++j)
      if (std::abs(std::abs(s.axis_p(j)) - 1.0) < kGeomTol) about[j] = aligned = true;
    oblique = oblique || !aligned;
    for (int e = 0; e < 9; ++e) excitation(e) = std::max(excitation(e), s.delta_phi.col(e).norm());
  }
  for (int j = 0; j < 3; ++j)
    if (about[j]) axes.push_back(std::string(1, "xyz"[j]));
  if (oblique) axes.push_back("oblique axes");
  std::vector<std::string> never;
  for (int e = 0; e < 9; ++e)
    if (!(excitation(e) > tol)) never.push_back(e_name(e));
  c.holds = never.empty();
  const std::string rotated = axes.empty() ? "the IMU never rotates" : "rotations about IMU " + join(axes);
  c.evidence = c.holds ? rotated + "; all nine elements of E are excited"
                       : rotated + "; never excited: " + join(never);
  return c;
}

PrincipleCheck flips(const std::vector<SequenceAnalysis>& seq) {
  PrincipleCheck c{"2.2.6", "three axes up-and-down flips", false, ""};
  // Dwell positions: the start and the attitude after each step.
  std::vector<Mat3> pos{seq.front().C_n_p_start};
  for (const auto& s : seq) pos.push_back(s.C_n_p_end);
  std::vector<std::string> not_up, not_down;
  for (int k = 0; k < 3; ++k) {
    bool up = false, down = false;
    for (const Mat3& C : pos) {
      up = up || C(conventions::kUp, k) > 1.0 - kGeomTol;
      down = down || C(conventions::kUp, k) < -1.0 + kGeomTol;
    }
    if (!up) not_up.push_back(std::string(1, "xyz"[k]));
    if (!down) not_down.push_back(std::string(1, "xyz"[k]));
  }
  // 180° in total about one horizontal n axis, over consecutive rotations about it.
  bool flip = false;
  std::string flip_where;
  // A rotation by an odd multiple of 90° about a horizontal axis (it exchanges the flip axes).
  bool exchange = false;
  std::string exchange_where;
  Vec3 run_axis = Vec3::Zero();
  double run_angle = 0.0;
  int run_first = 0;
  for (const auto& s : seq) {
    if (!is_rotation(s)) continue;
    const bool horizontal = std::abs(s.axis_n(conventions::kUp)) < kGeomTol;
    if (!horizontal) {
      run_angle = 0.0;
      run_axis.setZero();
      continue;
    }
    const double sgn = run_axis.dot(s.axis_n) < 0 ? -1.0 : 1.0;
    if (run_axis.isZero() || !same(Vec3(sgn * s.axis_n), run_axis)) {
      run_axis = s.axis_n;
      run_angle = s.angle;
      run_first = s.index;
    } else {
      run_angle += sgn * s.angle;
    }
    if (!flip && std::abs(run_angle) >= units::pi * (1.0 - kGeomTol)) {
      flip = true;
      flip_where = run_first == s.index ? fmt::format("sequence {}", s.index)
                                        : fmt::format("sequences {}-{}", run_first, s.index);
    }
    const double r = std::fmod(std::abs(s.angle), units::pi);
    if (!exchange && std::abs(r - units::pi / 2) < kGeomTol) {
      exchange = true;
      exchange_where = fmt::format("sequence {} ({:+.0f} deg about {})", s.index, s.angle / units::deg,
                                   axis_text(s.axis_n, "ENU"));
    }
  }
  const bool all = not_up.empty() && not_down.empty();
  c.holds = all && flip && exchange;
  std::vector<std::string> parts;
  if (all) parts.push_back("every IMU axis points up and down at some dwell");
  if (!not_up.empty()) parts.push_back("IMU " + join(not_up) + " never point(s) up");
  if (!not_down.empty()) parts.push_back("IMU " + join(not_down) + " never point(s) down");
  parts.push_back(flip ? "180 deg about a horizontal axis in " + flip_where
                       : "no 180 deg turn in total about a horizontal axis");
  parts.push_back(exchange ? "a 90 deg turn about a horizontal axis exchanges the flip axes in " + exchange_where
                           : "no 90 deg turn about a horizontal axis to exchange the flip axes");
  c.evidence = join(parts, "; ");
  return c;
}
}  // namespace

std::vector<PrincipleCheck> check_principles(const TurntableMotion& motion, const std::vector<SequenceAnalysis>& seq,
                                             double tol) {
  bool any = false;
  for (const auto& s : seq) any = any || is_rotation(s);
  if (!any) {
    std::vector<PrincipleCheck> out;
    const char* titles[6] = {"centrosymmetric track", "opposite rotation directions on the same track",
                             "opposite rotation directions around the same axis", "alternate rotating and dwelling",
                             "three axis rotations", "three axes up-and-down flips"};
    for (int k = 0; k < 6; ++k)
      out.push_back({fmt::format("2.2.{}", k + 1), titles[k], false, "the scheme never rotates the IMU"});
    return out;
  }
  return {centrosymmetric(motion, seq, tol), inverse_paths(seq), short_modulation_cycle(motion, tol),
          alternate(seq),                    three_axes(seq, tol), flips(seq)};
}

}  // namespace rinskit::analysis
