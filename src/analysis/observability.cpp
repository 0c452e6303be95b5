#include "rinskit/analysis/observability.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/filter/nav_rows_transition.hpp"
#include "rinskit/imu/default_noise.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::analysis {
namespace {

using filter::kNumStates;
using filter::StateMat;
using filter::StateVec;

// Two attitudes are the same position when no DCM element differs by more than this.
constexpr double kSameAttitudeTol = 1e-9;
// A nullspace component is named when it is at least this fraction of the largest one.
constexpr double kDominantFraction = 0.1;
// Time comparisons on the update clock [s].
constexpr double kClockTol = 1e-9;

void check_site(const SiteOptions& site) {
  if (!std::isfinite(site.latitude) || std::abs(site.latitude) > 90.0 * units::deg)
    throw std::invalid_argument(fmt::format("latitude {} deg is outside [-90, 90] deg", site.latitude / units::deg));
  if (site.gravity && !(*site.gravity > 0.0 && std::isfinite(*site.gravity)))
    throw std::invalid_argument(fmt::format("gravity {} m/s^2 must be positive", *site.gravity));
  if (site.sequences < 0) throw std::invalid_argument("the number of sequences must not be negative");
}

// Basis of the nullspace (columns of N) in reduced echelon form with full pivoting, so that
// each vector has one state of its own: pure single-state directions come out as such.
std::vector<StateVec> echelon_basis(const Eigen::Matrix<double, kNumStates, Eigen::Dynamic>& N) {
  Eigen::MatrixXd M = N.transpose();  // k × 30
  const int k = static_cast<int>(M.rows());
  std::vector<bool> used(kNumStates, false);
  for (int r = 0; r < k; ++r) {
    Eigen::Index pr = r, pc = 0;
    double best = -1.0;
    for (int i = r; i < k; ++i)
      for (int j = 0; j < kNumStates; ++j)
        if (!used[j] && std::abs(M(i, j)) > best) {
          best = std::abs(M(i, j));
          pr = i;
          pc = j;
        }
    M.row(r).swap(M.row(pr));
    used[pc] = true;
    M.row(r) /= M(r, pc);
    for (int i = 0; i < k; ++i)
      if (i != r) M.row(i) -= M(i, pc) * M.row(r);
  }
  std::vector<StateVec> out;
  for (int r = 0; r < k; ++r) out.push_back(M.row(r).transpose().normalized());
  return out;
}

}  // namespace

double site_gravity(const SiteOptions& site) {
  return site.gravity ? *site.gravity : earth::normal_gravity(site.latitude, site.height);
}

filter::LinearizationPoint segment_point(const Segment& seg, const SiteOptions& site) {
  filter::LinearizationPoint p = filter::static_point(seg.C_n_p, site.latitude, site.height, site_gravity(site));
  p.w_ip_p = seg.w_ip_p;
  return p;
}

std::vector<Segment> scheme_segments(const rotation::Scheme& scheme, const SiteOptions& site, double rotation_step) {
  check_site(site);
  if (!(rotation_step >= 0.0) || !std::isfinite(rotation_step))
    throw std::invalid_argument("the rotation sampling step must be a non-negative time");
  const rotation::TurntableMotion motion(scheme);
  const auto& steps = motion.steps();
  const auto first_dwell = std::find_if(steps.begin(), steps.end(), [](const auto& r) { return r.step.dwell > 0.0; });
  if (first_dwell == steps.end())
    throw std::invalid_argument(fmt::format("scheme '{}' has no dwell after any rotation: the piece-wise constant "
                                            "analysis needs at least one position after a rotation",
                                            scheme.name));
  const Mat3 C_b_p0 = motion.C_b_p(0.0, 0.0);
  // C_n_b = I (level, heading North); a new start re-bases the same IMU-frame motion.
  const Mat3 C_map = site.C_n_p0 ? Mat3(*site.C_n_p0 * C_b_p0.transpose()) : Mat3::Identity();
  const Vec3 w_ie_n = earth::w_ie_n(site.latitude);
  const int n = static_cast<int>(steps.size());
  const int sequences = site.sequences > 0 ? site.sequences : n;
  const double d0 = first_dwell->step.dwell;  // the start position is held as long as the first dwell

  std::vector<Segment> out;
  auto add = [&](const Mat3& C_b_p, const Vec3& w_bp_p, double t0, double dt, int position, int sequence, bool rot) {
    Segment s;
    s.C_n_p = C_map * C_b_p;
    s.w_ip_p = w_bp_p + s.C_n_p.transpose() * w_ie_n;
    s.t0 = t0;
    s.dt = dt;
    s.position = position;
    s.sequence = sequence;
    s.rotating = rot;
    out.push_back(s);
  };
  add(C_b_p0, Vec3::Zero(), 0.0, d0, 0, 0, false);
  int position = 0;
  for (int k = 1; k <= sequences; ++k) {
    const rotation::ResolvedStep& r = steps[static_cast<size_t>((k - 1) % n)];
    const double base = static_cast<double>((k - 1) / n) * motion.period();
    if (rotation_step > 0.0) {
      const double duration = r.t_dwell - r.t_start;
      const int parts = std::max(1, static_cast<int>(std::ceil(duration / rotation_step - kClockTol)));
      const double tau = duration / parts;
      for (int j = 0; j < parts; ++j) {
        const rotation::TurntableState st = motion.at(base + r.t_start + (j + 0.5) * tau);
        add(st.C_b_p, st.w_bp_p, d0 + base + r.t_start + j * tau, tau, position + 1, k, true);
      }
    }
    if (r.step.dwell > 0.0) {
      const rotation::TurntableState st = motion.at(base + 0.5 * (r.t_dwell + r.t_end));
      add(st.C_b_p, Vec3::Zero(), d0 + base + r.t_dwell, r.step.dwell, ++position, k, false);
    }
  }
  return out;
}

SomResult analyze_som(const std::vector<Segment>& segments, const SiteOptions& site, const SomOptions& opt) {
  check_site(site);
  if (!(opt.rank_rel_tol > 0.0 && opt.rank_rel_tol < 1.0))
    throw std::invalid_argument("the relative rank tolerance must be in (0, 1)");
  const filter::MeasurementMat H = filter::measurement_matrix(opt.measure);
  const int m = static_cast<int>(H.rows());
  SomResult res;
  StateMat R = StateMat::Zero();  // R factor of the SOM so far: same singular values
  Eigen::MatrixXd stack(kNumStates + m * kNumStates, kNumStates);
  std::vector<Mat3> visited;
  Eigen::JacobiSVD<StateMat> svd;
  for (const Segment& seg : segments) {
    if (seg.rotating && opt.rotation_step <= 0.0) continue;
    const StateMat A = filter::system_matrix(segment_point(seg, site));
    stack.topRows(kNumStates) = R;
    Eigen::Matrix<double, Eigen::Dynamic, kNumStates, 0, 6, kNumStates> B = H;
    for (int k = 0; k < kNumStates; ++k) {
      stack.block(kNumStates + k * m, 0, m, kNumStates) = B;
      B = (B * A).eval();
    }
    res.rows += m * kNumStates;
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(stack);
    R = qr.matrixQR().topRows(kNumStates).triangularView<Eigen::Upper>();
    if (seg.rotating) continue;
    // A dwell: one position.
    svd.compute(R);
    const StateVec sv = svd.singularValues();
    const double tol = opt.rank_rel_tol * sv(0);
    const int rank = static_cast<int>((sv.array() > tol).count());
    bool is_new = true;
    for (const Mat3& C : visited)
      if ((C - seg.C_n_p).cwiseAbs().maxCoeff() < kSameAttitudeTol) is_new = false;
    if (is_new) visited.push_back(seg.C_n_p);
    res.sequence.push_back(seg.sequence);
    res.rank.push_back(rank);
    res.new_attitude.push_back(is_new);
    if (is_new) res.rank_new_attitudes.push_back(rank);
    res.spectrum.push_back(sv);
    res.singular_values = sv;
    res.tolerance = tol;
    res.window_low = std::min(res.window_low, sv(rank - 1) / sv(0));
    if (rank < kNumStates) res.window_high = std::max(res.window_high, sv(rank) / sv(0));
    res.gap = rank < kNumStates ? (sv(rank) > 0.0 ? sv(rank - 1) / sv(rank) : std::numeric_limits<double>::infinity())
                                : std::numeric_limits<double>::infinity();
  }
  res.r_factor = R;
  if (res.rank.empty()) return res;
  const int rank = res.rank.back();
  if (rank < kNumStates) {
    Eigen::JacobiSVD<StateMat> full(R, Eigen::ComputeFullV);
    const Eigen::Matrix<double, kNumStates, Eigen::Dynamic> N = full.matrixV().rightCols(kNumStates - rank);
    for (const StateVec& v : echelon_basis(N)) {
      UnobservableDirection d;
      d.vector = v;
      d.singular_value = (R * v).norm();
      const double mx = v.cwiseAbs().maxCoeff();
      for (int i = 0; i < kNumStates; ++i)
        if (std::abs(v(i)) >= kDominantFraction * mx) d.dominant.emplace_back(i, v(i));
      std::sort(d.dominant.begin(), d.dominant.end(),
                [](const auto& a, const auto& b) { return std::abs(a.second) > std::abs(b.second); });
      res.unobservable.push_back(d);
    }
  }
  return res;
}

filter::StateVec default_initial_sigma(double latitude) {
  StateVec s;
  s.segment<3>(filter::kAtt) = Vec3(1.0, 1.0, 10.0) * units::arcmin;
  s.segment<3>(filter::kVel).setConstant(0.1);
  s(filter::kLat) = 1.0 / earth::meridian_radius(latitude);
  s(filter::kLon) = 1.0 / (earth::prime_vertical_radius(latitude) * std::cos(latitude));
  s(filter::kHeight) = 1.0;
  s.segment<3>(filter::kGyroBias).setConstant(0.05 * units::deg_per_h);
  s.segment<3>(filter::kAccelBias).setConstant(200.0 * units::ug);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      const double v = r == c ? 100.0 * units::ppm : 60.0 * units::arcsec;
      if (r >= c) s(filter::gyro_matrix_index(r, c)) = v;
      s(filter::accel_matrix_index(r, c)) = v;
    }
  return s;
}

filter::ProcessNoise default_process_noise() {
  filter::ProcessNoise q;
  q.gyro_arw = imu::kDefaultAngleRandomWalk;
  q.accel_vrw = imu::kDefaultVelocityRandomWalk;
  return q;
}

CovarianceResult analyze_covariance(const std::vector<Segment>& segments, const SiteOptions& site,
                                    const CovarianceOptions& opt) {
  check_site(site);
  const StateVec sigma0 = opt.sigma0 ? *opt.sigma0 : default_initial_sigma(site.latitude);
  if (!(sigma0.array() > 0.0).all() || !sigma0.allFinite())
    throw std::invalid_argument("every initial standard deviation must be positive");
  if (!(opt.update_interval > 0.0) || !(opt.sigma_velocity > 0.0) || !(opt.sigma_position > 0.0) ||
      !(opt.settle_band > 0.0))
    throw std::invalid_argument("the update interval, measurement noises and settle band must be positive");
  const filter::MeasurementMat H = filter::measurement_matrix(opt.measure);
  const int m = static_cast<int>(H.rows());
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> r_diag(m);
  {
    const double rm = earth::meridian_radius(site.latitude) + site.height;
    const double rn = (earth::prime_vertical_radius(site.latitude) + site.height) * std::cos(site.latitude);
    int i = 0;
    if (opt.measure != filter::Measurement::kPosition)
      for (int k = 0; k < 3; ++k) r_diag(i++) = opt.sigma_velocity * opt.sigma_velocity;
    if (opt.measure != filter::Measurement::kVelocity) {
      r_diag(i++) = std::pow(opt.sigma_position / rm, 2);
      r_diag(i++) = std::pow(opt.sigma_position / rn, 2);
      r_diag(i++) = std::pow(opt.sigma_position, 2);
    }
  }
  using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  const SmallMat Rm = r_diag.asDiagonal();

  CovarianceResult res;
  res.sigma0 = sigma0;
  StateMat P = StateMat(sigma0.array().square().matrix().asDiagonal());
  double t = 0.0;
  double next_update = opt.update_interval;
  res.times.push_back(0.0);
  res.sigma.push_back(sigma0);
  // A measurement at t: Joseph-form update with z = H·X + noise.
  auto measure = [&] {
    if (opt.keep_going && !opt.keep_going()) throw AnalysisStopped();
    const SmallMat S = H * P * H.transpose() + Rm;
    const Eigen::Matrix<double, kNumStates, Eigen::Dynamic, 0, kNumStates, 6> K =
        P * H.transpose() * S.llt().solve(SmallMat::Identity(m, m));
    const StateMat IKH = StateMat::Identity() - K * H;
    P = IKH * P * IKH.transpose() + K * Rm * K.transpose();
    P = 0.5 * (P + P.transpose()).eval();
    next_update += opt.update_interval;
    res.times.push_back(t);
    res.sigma.push_back(P.diagonal().cwiseMax(0.0).cwiseSqrt());
  };
  for (const Segment& seg : segments) {
    if (seg.rotating && opt.rotation_step <= 0.0) continue;
    const StateMat A = filter::system_matrix(segment_point(seg, site));
    const StateMat Qc = filter::process_noise_density(seg.C_n_p, opt.noise);
    // The sensor states are constants here (zero rows of A) and Q_c is diagonal (the noise is
    // the same on every axis): the time update on Φ's navigation rows, by series, instead of a
    // 30×30 exponential and a 60×60 one for Q_d (Van Loan) per rotation step, which were three
    // quarters of the analysis (filter/nav_rows_transition.hpp).
    constexpr int kN = filter::kNumNavStates;
    const bool by_rows = A.bottomRows<kNumStates - kN>().isZero(0.0) && Qc.isDiagonal(1e-12);  // C·q·Cᵀ: q·I to rounding
    const Vec<kNumStates> qc = Qc.diagonal();
    std::vector<int> noisy;
    for (int j = 0; j < kNumStates; ++j)
      if (qc(j) != 0.0) noisy.push_back(j);
    const Mat<kN, kN> Ann = A.topLeftCorner<kN, kN>();
    const Eigen::Matrix<double, kN, kNumStates - kN> Ans = A.topRightCorner<kN, kNumStates - kN>();
    Eigen::Matrix<double, kN, kNumStates> M_full, Q_full;
    StateMat Phi_full, Qd_full;
    bool have_full = false;
    double remaining = seg.dt;
    while (remaining > kClockTol) {
      const double tau = std::min(remaining, next_update - t);
      if (by_rows && tau <= filter::kNavRowsMaxInterval) {
        Eigen::Matrix<double, kN, kNumStates> M, Qr;
        if (std::abs(tau - opt.update_interval) < kClockTol) {
          if (!have_full) filter::nav_rows_transition<kNumStates>(Ann, Ans, qc.data(), noisy, tau, &M_full, &Q_full);
          have_full = true;
          M = M_full;
          Qr = Q_full;
        } else {
          filter::nav_rows_transition<kNumStates>(Ann, Ans, qc.data(), noisy, tau, &M, &Qr);
        }
        filter::apply_nav_rows_transition<kNumStates>(M, Qr, qc.data(), noisy, tau, P);
        t += tau;
        remaining -= tau;
        if (std::abs(t - next_update) < kClockTol) measure();
        continue;
      }
      StateMat Phi, Qd;
      if (std::abs(tau - opt.update_interval) < kClockTol) {
        if (!have_full) {
          Phi_full = filter::transition_matrix(A, opt.update_interval);
          Qd_full = filter::discrete_process_noise(A, Qc, opt.update_interval);
          have_full = true;
        }
        Phi = Phi_full;
        Qd = Qd_full;
      } else {
        Phi = filter::transition_matrix(A, tau);
        Qd = filter::discrete_process_noise(A, Qc, tau);
      }
      P = Phi * P * Phi.transpose() + Qd;
      t += tau;
      remaining -= tau;
      if (std::abs(t - next_update) < kClockTol) measure();
    }
  }
  res.duration = t;
  res.sigma_final = res.sigma.back();
  res.sigma_ratio = res.sigma_final.cwiseQuotient(sigma0);
  for (int i = 0; i < kNumStates; ++i) {
    const double limit = (1.0 + opt.settle_band) * res.sigma_final(i);
    double settle = 0.0;
    for (size_t k = res.sigma.size(); k-- > 0;)
      if (res.sigma[k](i) > limit) {
        settle = k + 1 < res.times.size() ? res.times[k + 1] : res.times[k];
        break;
      }
    res.settle_time(i) = settle;
  }
  return res;
}

}  // namespace rinskit::analysis
