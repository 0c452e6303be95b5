#include "rinskit/synthesis/evaluator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/conventions.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::synthesis {

using filter::kNumNavStates;
using filter::kNumStates;
using filter::StateMat;
using filter::StateVec;

namespace {

constexpr double kQuarter = 0.5 * units::pi;
// Sub-angle of the Fig. 3 peak search within a rotation [rad]: 2°.
constexpr int kMisalignmentSamplesPerQuarter = 45;
// What analysis::check_principles and analyze_som count as zero / as a rank.
constexpr double kPrincipleTol = 1e-9;
constexpr double kRankTol = 1e-12;
// A position that never reaches full rank.
constexpr double kNeverFullRank = 1000.0;

int quarter_slot(int quarters) {
  switch (quarters) {
    case -2: return 0;
    case -1: return 1;
    case 1: return 2;
    case 2: return 3;
    default: throw std::invalid_argument(fmt::format("a move turns by ±1 or ±2 quarter turns, not {}", quarters));
  }
}

// D⁻¹·T·D for the state scaling D = diag(σ_0).
BlockTransition scaled(const BlockTransition& t, const StateVec& sigma0) {
  const NavVec dn = sigma0.head<kNumNavStates>();
  const SensorVec ds = sigma0.tail<kNumSensorStates>();
  BlockTransition o;
  o.nav = dn.cwiseInverse().asDiagonal() * t.nav * dn.asDiagonal();
  o.gamma = dn.cwiseInverse().asDiagonal() * t.gamma * ds.asDiagonal();
  return o;
}

// The states that move when the vertical channel is held (δv_U and δh stay zero).
constexpr std::array<int, 7> kHeld = {filter::kAtt, filter::kAtt + 1, filter::kAtt + 2, filter::kVel, filter::kVel + 1,
                                      filter::kLat, filter::kLon};
Mat<7, 7> held(const NavMat& M) {
  Mat<7, 7> o;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) o(i, j) = M(kHeld[static_cast<size_t>(i)], kHeld[static_cast<size_t>(j)]);
  return o;
}
Vec<7> held(const NavVec& v) {
  Vec<7> o;
  for (int i = 0; i < 7; ++i) o(i) = v(kHeld[static_cast<size_t>(i)]);
  return o;
}
// x ← M·x + b, column by column (vectorises at this size).
inline void affine(const Mat<7, 7>& M, const Vec<7>& b, Vec<7>* x) {
  Vec<7> y = b;
  for (int j = 0; j < 7; ++j) y += M.col(j) * (*x)(j);
  *x = y;
}

// P ← Φ·P·Φᵀ + Q_d for Φ = [[nav, gamma], [0, I]] and Q_d in the navigation block, by blocks.
void propagate_covariance(const BlockTransition& t, const NavMat& Qd, StateMat* P) {
  // Coefficient-based (lazy) products: faster than the blocked kernels at these sizes.
  const NavSensorMat Pns = P->topRightCorner<kNumNavStates, kNumSensorStates>();
  const NavMat Pnn = P->topLeftCorner<kNumNavStates, kNumNavStates>();
  const Mat<kNumSensorStates, kNumSensorStates> Pss = P->bottomRightCorner<kNumSensorStates, kNumSensorStates>();
  const NavSensorMat Y = t.nav.lazyProduct(Pns) + t.gamma.lazyProduct(Pss);
  const NavMat Z = t.nav.lazyProduct(Pnn) + t.gamma.lazyProduct(Pns.transpose());
  const NavMat nn = Z.lazyProduct(t.nav.transpose()) + Y.lazyProduct(t.gamma.transpose()) + Qd;
  P->topLeftCorner<kNumNavStates, kNumNavStates>() = 0.5 * (nn + nn.transpose());
  P->topRightCorner<kNumNavStates, kNumSensorStates>() = Y;
  P->bottomLeftCorner<kNumSensorStates, kNumNavStates>() = Y.transpose();
}

// Kalman update with z = δv, δp (states 3..8, scaled) and measurement variances r.
void update_covariance(const Vec6& r, StateMat* P) {
  const Mat<kNumStates, 6> Ph = P->middleCols<6>(filter::kVel);
  Mat6 S = Ph.middleRows<6>(filter::kVel);
  S.diagonal() += r;
  const Mat<kNumStates, 6> K = Ph.lazyProduct(S.llt().solve(Mat6::Identity()));
  *P -= K.lazyProduct(Ph.transpose());
  *P = 0.5 * (*P + P->transpose()).eval();
}

}  // namespace

// ---- moves and objectives ------------------------------------------------------------------

std::string to_string(const Move& m) { return fmt::format("{}{:+d}", m.gimbal == 0 ? 'I' : 'O', 90 * m.quarters); }

std::vector<Move> parse_moves(const std::string& text) {
  std::vector<Move> out;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && text[i] == ' ') ++i;
    if (i >= text.size()) break;
    size_t j = text.find(' ', i);
    if (j == std::string::npos) j = text.size();
    const std::string tok = text.substr(i, j - i);
    Move m;
    bool ok = tok.size() >= 3 && (tok[0] == 'I' || tok[0] == 'O') && (tok[1] == '+' || tok[1] == '-');
    if (ok) {
      m.gimbal = tok[0] == 'I' ? 0 : 1;
      const std::string deg = tok.substr(2);
      const int sign = tok[1] == '-' ? -1 : 1;
      if (deg == "90") m.quarters = sign;
      else if (deg == "180") m.quarters = 2 * sign;
      else ok = false;
    }
    if (!ok) throw std::invalid_argument(fmt::format("'{}' is not a move (I+90, O-90, I+180, ...)", tok));
    out.push_back(m);
    i = j;
  }
  return out;
}

const std::array<Objective, kNumObjectives>& all_objectives() {
  static const std::array<Objective, kNumObjectives> all = {
      Objective::kSawtoothMean,      Objective::kSawtoothPeak,    Objective::kMisalignmentPeak,
      Objective::kMisalignmentNorth, Objective::kFullRankPosition, Objective::kSomSigmaMin,
      Objective::kCalibrationMean,   Objective::kCalibrationWorst, Objective::kNavPosition,
      Objective::kRobustPosition};
  return all;
}

const char* objective_name(Objective o) {
  switch (o) {
    case Objective::kSawtoothMean: return "sawtooth_mean";
    case Objective::kSawtoothPeak: return "sawtooth_peak";
    case Objective::kMisalignmentPeak: return "misalignment_peak";
    case Objective::kMisalignmentNorth: return "misalignment_north_peak";
    case Objective::kFullRankPosition: return "full_rank_position";
    case Objective::kSomSigmaMin: return "som_sigma_min";
    case Objective::kCalibrationMean: return "calibration_mean";
    case Objective::kCalibrationWorst: return "calibration_worst";
    case Objective::kNavPosition: return "nav_position";
    case Objective::kRobustPosition: return "robust_position";
  }
  return "?";
}

std::optional<Objective> parse_objective(const std::string& name) {
  for (Objective o : all_objectives())
    if (name == objective_name(o)) return o;
  return std::nullopt;
}

bool larger_is_better(Objective o) { return o == Objective::kSomSigmaMin; }

// ---- precomputation ---------------------------------------------------------------------------

struct SchemeEvaluator::StepData {
  int next = -1;                    // attitude after the move
  int quarters = 0;
  Vec3 axis_p = Vec3::Zero();       // the gimbal's axis in p (the move turns about it by quarters·90°)
  int imu_axis = -1;                // axis_index of the signed rotation axis sign(quarters)·axis_p
  double t_rot = 0.0;
  analysis::SequenceAnalysis seq;   // with t_start = 0 and the nominal dwell
  Vec3 dphi_e = Vec3::Zero();       // Δφ·e over the rotation (paper's sign)
  std::vector<std::array<double, 2>> phi_h;  // horizontal Δφ·e at sub-angles of the rotation
  std::vector<HeldVec> b_first;     // per dwell: forcing over the rotation and the first dwell piece
  std::vector<CalInterval> cal;     // the covariance analysis over rotation + nominal dwell
};

struct SchemeEvaluator::AttitudeData {
  std::vector<HeldVec> b_piece;     // per dwell: forcing over one dwell piece (vertical held)
  StateMat som_r = StateMat::Zero();     // R of [H; H·A; ...; H·A^29]
};

SchemeEvaluator::SchemeEvaluator(DesignSpec spec) : spec_(std::move(spec)) {
  const rotation::Turntable& tt = spec_.turntable;
  if (axis_index(tt.inner_axis_p) < 0 || axis_index(tt.outer_axis_b) < 0)
    throw std::invalid_argument("the scheme search needs gimbal axes along frame axes (x, y, z / E, N, U)");
  start_ = cube_index(tt.C_b_p0);
  if (start_ < 0) throw std::invalid_argument("the scheme search needs a start attitude with IMU axes along E, N, U");
  if (spec_.site.C_n_p0) throw std::invalid_argument("the scheme search runs from the turntable's own start attitude");
  if (!(spec_.dwell > 0.0) || !std::isfinite(spec_.dwell))
    throw std::invalid_argument("the dwell must be positive (principle 2.2.4)");
  for (double d : spec_.robust_dwells)
    if (!(d > 0.0) || !std::isfinite(d)) throw std::invalid_argument("every robust dwell must be positive");
  if (!(spec_.nav_duration > 0.0) || !(spec_.dwell_sample > 0.0))
    throw std::invalid_argument("the navigation duration and its sampling interval must be positive");
  if (spec_.calibration_sequences < 1) throw std::invalid_argument("the calibration needs at least one sequence");
  const analysis::CovarianceOptions& co = spec_.calibration;
  if (!(co.update_interval > 0.0) || !(co.sigma_velocity > 0.0) || !(co.sigma_position > 0.0))
    throw std::invalid_argument("the calibration's update interval and measurement noises must be positive");
  {  // The timing against the turntable's limits, with the scheme checker's messages.
    rotation::Scheme probe;
    probe.turntable = tt;
    probe.steps.push_back({{rotation::AxisKind::kInner, 0, 1}, kQuarter, spec_.rate, spec_.acceleration, spec_.dwell, 0});
    rotation::validate(probe);
  }
  const analysis::SiteOptions& site = spec_.site;
  initial_ = initial_errors(spec_.errors, tt.C_b_p0);
  const SensorVec s = initial_.x0.tail<kNumSensorStates>();
  const auto active = spec_.errors.active();
  Mat3 E_fig3 = Mat3::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if ((i == j && (active & imu::kGyroScaleFactor)) || (i != j && (active & imu::kGyroMisalignment)))
        E_fig3(i, j) = spec_.errors.gyro.E(i, j);
  const Vec9 e = analysis::e_vector(E_fig3);

  dwells_.push_back(spec_.dwell);
  for (double d : spec_.robust_dwells) dwells_.push_back(d);

  // Calibration: the covariance analysis of analysis::analyze_covariance (measure both, Joseph
  // update every update_interval, Van Loan process noise), in states scaled by σ_0.
  const StateVec sigma0 = co.sigma0 ? *co.sigma0 : analysis::default_initial_sigma(site.latitude);
  if (!(sigma0.array() > 0.0).all() || !sigma0.allFinite())
    throw std::invalid_argument("every initial standard deviation must be positive");
  if (co.measure != filter::Measurement::kBoth)
    throw std::invalid_argument("the search's calibration objective measures velocity and position");
  if (co.noise.gyro_bias_rw != 0.0 || co.noise.accel_bias_rw != 0.0)
    throw std::invalid_argument("the search's calibration objective has no bias random walk (constant sensor states)");
  {
    const double rm = earth::meridian_radius(site.latitude) + site.height;
    const double rn = (earth::prime_vertical_radius(site.latitude) + site.height) * std::cos(site.latitude);
    Vec6 r;
    r << Vec3::Constant(co.sigma_velocity * co.sigma_velocity), std::pow(co.sigma_position / rm, 2),
        std::pow(co.sigma_position / rn, 2), std::pow(co.sigma_position, 2);
    r_meas_ = r.cwiseQuotient(sigma0.segment<6>(filter::kVel).cwiseAbs2());
  }
  const double dt_meas = co.update_interval;
  NavExponential exp_cal(site, false), exp_nav(site, true);
  const StateMat A_any = model_matrix(filter::static_point(Mat3::Identity(), site.latitude, site.height,
                                                           analysis::site_gravity(site)),
                                      false);
  // Isotropic white noise: Q_c, and so Q_d, is the same at every attitude; one per interval length.
  const StateMat Qc = filter::process_noise_density(Mat3::Identity(), co.noise);
  std::map<double, int> qd_index;
  auto qd_of = [&](double tau) {
    auto it = qd_index.find(tau);
    if (it != qd_index.end()) return it->second;
    const StateMat Qd = filter::discrete_process_noise(A_any, Qc, tau);
    const NavVec dn = sigma0.head<kNumNavStates>().cwiseInverse();
    cal_qd_.push_back(dn.asDiagonal() * Qd.topLeftCorner<kNumNavStates, kNumNavStates>() * dn.asDiagonal());
    qd_index.emplace(tau, static_cast<int>(cal_qd_.size()) - 1);
    return static_cast<int>(cal_qd_.size()) - 1;
  };
  auto on_clock = [&](double t) { return std::abs(t / dt_meas - std::round(t / dt_meas)) < 1e-9; };
  // The intervals of a step from its start: the rotation's (cumulative transitions at `cuts`,
  // ending with its end), then the dwell at C1 cut at every update.
  auto intervals = [&](const std::vector<BlockTransition>& rot, const std::vector<double>& cuts, const Mat3& C1,
                       double t_rot, double dwell) {
    std::vector<CalInterval> out;
    double t = 0.0;
    BlockTransition prev;
    for (size_t j = 0; j < rot.size(); ++j) {
      const double tau = cuts[j] - t;
      if (tau <= 1e-12) continue;
      CalInterval iv;
      iv.tr.nav = exp_cal(tau);
      iv.tr.gamma = rot[j].gamma - iv.tr.nav * prev.gamma;
      iv.tr = scaled(iv.tr, sigma0);
      iv.qd = qd_of(tau);
      iv.update = on_clock(cuts[j]);
      out.push_back(iv);
      prev = rot[j];
      t = cuts[j];
    }
    std::map<double, BlockTransition> dwell_tr;
    const double end = t_rot + dwell;
    while (t < end - 1e-12) {
      const double next = std::min(end, (std::floor(t / dt_meas + 1e-9) + 1.0) * dt_meas);
      const double tau = next - t;
      auto it = dwell_tr.find(tau);
      if (it == dwell_tr.end()) it = dwell_tr.emplace(tau, scaled(dwell_transition(C1, tau, site, false), sigma0)).first;
      out.push_back({it->second, qd_of(tau), on_clock(next)});
      t = next;
    }
    return out;
  };

  const auto& cube = cube_attitudes();
  // Dwells: navigation forcing per attitude and dwell, in pieces of at most dwell_sample.
  att_.resize(kNumCubeAttitudes);
  for (double d : dwells_) dwell_pieces_.push_back(std::max(1, static_cast<int>(std::ceil(d / spec_.dwell_sample - 1e-9))));
  std::vector<NavMat> piece_full(dwells_.size());
  const filter::MeasurementMat H = filter::measurement_matrix(filter::Measurement::kBoth);
  for (int a = 0; a < kNumCubeAttitudes; ++a) {
    const Mat3& C = cube[static_cast<size_t>(a)];
    AttitudeData& ad = att_[static_cast<size_t>(a)];
    for (size_t k = 0; k < dwells_.size(); ++k) {
      const BlockTransition t = dwell_transition(C, dwells_[k] / dwell_pieces_[k], site, true);
      ad.b_piece.push_back(held(NavVec(t.gamma * s)));
      piece_full[k] = t.nav;
    }
    // The SOM block of a dwell at this attitude, as analysis::analyze_som stacks it.
    analysis::Segment seg;
    seg.C_n_p = C;
    seg.w_ip_p = C.transpose() * earth::w_ie_n(site.latitude);
    const StateMat A = filter::system_matrix(analysis::segment_point(seg, site));
    Eigen::Matrix<double, 6 * kNumStates, kNumStates> stack;
    Eigen::Matrix<double, 6, kNumStates> B = H;
    for (int k = 0; k < kNumStates; ++k) {
      stack.middleRows<6>(6 * k) = B;
      B = (B * A).eval();
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(stack);
    ad.som_r = qr.matrixQR().topRows(kNumStates).triangularView<Eigen::Upper>();
  }
  steps_.resize(static_cast<size_t>(kNumCubeAttitudes * 2 * 4));
  for (const NavMat& E : piece_full) piece_nav_.push_back(held(E));
  first_nav_.resize(2 * dwells_.size());
  x0_held_ = held(NavVec(initial_.x0.head<kNumNavStates>()));
  const LinearModelOptions nav_opt{.hold_vertical = true};
  const LinearModelOptions cal_opt{.hold_vertical = false};
  for (int a = 0; a < kNumCubeAttitudes; ++a) {
    const Mat3& C0 = cube[static_cast<size_t>(a)];
    for (int g = 0; g < 2; ++g) {
      const Vec3 gimbal_axis = g == 0 ? tt.inner_axis_p : Vec3(C0.transpose() * tt.outer_axis_b);
      for (int q : {-2, -1, 1, 2}) {
        StepData& d = steps_[static_cast<size_t>((a * 2 + g) * 4 + quarter_slot(q))];
        d.quarters = q;
        d.axis_p = gimbal_axis;
        const Vec3 u = (q > 0 ? 1.0 : -1.0) * gimbal_axis;  // the step's own axis; its angle is positive
        const double angle = std::abs(q) * kQuarter;
        d.imu_axis = axis_index(u);
        const Mat3 C1 = C0 * rotation_matrix(u, angle);
        d.next = cube_index(C1);
        const rotation::TrapezoidProfile prof = rotation::make_profile(angle, spec_.rate, spec_.acceleration);
        d.t_rot = prof.duration();
        analysis::SequenceAnalysis& sq = d.seq;
        sq.axis_p = u;
        sq.axis_n = C0 * u;
        sq.angle = angle;
        sq.rate = spec_.rate;
        sq.acceleration = spec_.acceleration;
        sq.t_start = 0.0;
        sq.t_dwell = d.t_rot;
        sq.t_end = d.t_rot + spec_.dwell;
        sq.C_n_p_start = C0;
        sq.C_n_p_end = cube[static_cast<size_t>(d.next)];
        sq.delta_phi = analysis::delta_phi_map(C0, u, angle);
        sq.drift_rotation = C0 * analysis::rotation_time_integral(u, analysis::profile_moments(prof));
        sq.drift_dwell = spec_.dwell * sq.C_n_p_end;
        d.dphi_e = sq.delta_phi * e;
        const int n_sub = kMisalignmentSamplesPerQuarter * std::abs(q);
        for (int j = 1; j <= n_sub; ++j) {
          const Vec3 p = analysis::delta_phi_map(C0, u, angle * j / n_sub) * e;
          d.phi_h.push_back({p(conventions::kEast), p(conventions::kNorth)});
        }
        // Navigation: the rotation's forcing with the vertical channel held.
        const BlockTransition nav = rotation_transitions(C0, u, prof, {d.t_rot}, site, nav_opt, &exp_nav).back();
        const NavVec b_rot = nav.gamma * s;
        for (size_t k = 0; k < dwells_.size(); ++k) {
          d.b_first.push_back(held(NavVec(piece_full[k] * b_rot)) + att_[static_cast<size_t>(d.next)].b_piece[k]);
          first_nav_[(static_cast<size_t>(std::abs(q)) - 1) * dwells_.size() + k] = held(NavMat(piece_full[k] * nav.nav));
        }
        // Calibration: the rotation cut at every update, then the dwell.
        std::vector<double> cuts;
        for (long k = 1; k * dt_meas < d.t_rot - 1e-9; ++k) cuts.push_back(k * dt_meas);
        cuts.push_back(d.t_rot);
        d.cal = intervals(rotation_transitions(C0, u, prof, cuts, site, cal_opt, &exp_cal), cuts, C1, d.t_rot,
                          spec_.dwell);
      }
    }
  }
  // The start position, held as long as the first dwell (as analyze_covariance does).
  cal0_ = intervals({}, {}, tt.C_b_p0, 0.0, spec_.dwell);
}

SchemeEvaluator::~SchemeEvaluator() = default;
SchemeEvaluator::SchemeEvaluator(SchemeEvaluator&&) noexcept = default;
SchemeEvaluator& SchemeEvaluator::operator=(SchemeEvaluator&&) noexcept = default;

const SchemeEvaluator::StepData& SchemeEvaluator::step(int attitude, const Move& m) const {
  if (m.gimbal != 0 && m.gimbal != 1) throw std::invalid_argument("a move turns the inner (0) or outer (1) gimbal");
  return steps_[static_cast<size_t>((attitude * 2 + m.gimbal) * 4 + quarter_slot(m.quarters))];
}

double SchemeEvaluator::rotation_time(int quarters) const { return step(start_, {0, quarters}).t_rot; }

std::vector<int> SchemeEvaluator::attitudes(const std::vector<Move>& moves) const {
  std::vector<int> out{start_};
  for (const Move& m : moves) out.push_back(step(out.back(), m).next);
  return out;
}

rotation::Scheme SchemeEvaluator::scheme(const std::vector<Move>& moves, const std::string& name) const {
  rotation::Scheme s;
  s.name = name;
  s.turntable = spec_.turntable;
  int a = start_;
  for (const Move& m : moves) {
    const StepData& d = step(a, m);
    rotation::Step st;
    st.axis = {rotation::AxisKind::kImu, d.imu_axis / 2, d.imu_axis % 2 == 0 ? 1 : -1};
    st.angle = std::abs(m.quarters) * kQuarter;
    st.rate = spec_.rate;
    st.acceleration = spec_.acceleration;
    st.dwell = spec_.dwell;
    s.steps.push_back(st);
    a = d.next;
  }
  return s;
}

std::vector<Move> SchemeEvaluator::moves_of(const rotation::Scheme& s) const {
  const rotation::Turntable& a = s.turntable;
  const rotation::Turntable& b = spec_.turntable;
  if ((a.inner_axis_p - b.inner_axis_p).cwiseAbs().maxCoeff() > 1e-9 ||
      (a.outer_axis_b - b.outer_axis_b).cwiseAbs().maxCoeff() > 1e-9 || (a.C_b_p0 - b.C_b_p0).cwiseAbs().maxCoeff() > 1e-9)
    throw std::invalid_argument(fmt::format("scheme '{}' runs on another turntable (gimbal axes or start attitude)", s.name));
  const rotation::TurntableMotion motion(s);
  std::vector<Move> out;
  for (const rotation::ResolvedStep& r : motion.steps()) {
    const double q = r.gimbal_delta / kQuarter;
    const long qi = std::lround(q);
    if (std::abs(q - static_cast<double>(qi)) > 1e-9 || qi == 0 || std::abs(qi) > 2)
      throw std::invalid_argument(fmt::format("scheme '{}': a step of {} deg is not a turn by 90 or 180 deg", s.name,
                                              r.step.angle / units::deg));
    out.push_back({r.gimbal == rotation::Gimbal::kInner ? 0 : 1, static_cast<int>(qi)});
  }
  return out;
}

// ---- evaluation ---------------------------------------------------------------------------------

bool SchemeEvaluator::check_structure(const std::vector<Move>& moves, Evaluation* ev) const {
  const Constraints& c = spec_.constraints;
  if (moves.empty()) {
    ev->violations.push_back("no rotation");
    return false;
  }
  int a = start_;
  long inner = 0, outer = 0, max_inner = 0, max_outer = 0;
  double period = 0.0;
  for (const Move& m : moves) {
    const StepData& d = step(a, m);
    (m.gimbal == 0 ? inner : outer) += m.quarters;
    max_inner = std::max(max_inner, std::abs(inner));
    max_outer = std::max(max_outer, std::abs(outer));
    period += d.t_rot + spec_.dwell;
    a = d.next;
  }
  ev->period = period;
  ev->wrap_inner = static_cast<double>(max_inner) * kQuarter;
  ev->wrap_outer = static_cast<double>(max_outer) * kQuarter;
  if (a != start_) ev->violations.push_back("does not return to the start attitude");
  if (c.cable_wrap) {
    if (std::max(ev->wrap_inner, ev->wrap_outer) > *c.cable_wrap + 1e-9) ev->violations.push_back("cable wrap");
    else if (inner != 0 || outer != 0) ev->violations.push_back("cable wrap (the gimbals do not unwind each period)");
  }
  if (c.max_period && period > *c.max_period * (1.0 + 1e-12)) ev->violations.push_back("period");
  ev->infeasibility = 10.0 * static_cast<double>(ev->violations.size());  // worse than any principle
  return ev->violations.empty();
}

Evaluation SchemeEvaluator::evaluate(const std::vector<Move>& moves, bool always_objectives) const {
  Evaluation ev;
  const bool structure_ok = check_structure(moves, &ev);
  if (moves.empty()) return ev;
  const std::vector<int> att = attitudes(moves);
  const Constraints& c = spec_.constraints;
  const bool any_principle = std::find(c.principles.begin(), c.principles.end(), true) != c.principles.end();
  const std::vector<std::string> structural = ev.violations;
  const double structural_bad = ev.infeasibility;
  if ((structure_ok || always_objectives) && any_principle) {
    // Necessary conditions of 2.2.1, 2.2.5 and 2.2.6(a), from the precomputed sums, the same
    // numbers the library's checks sum: a candidate that fails one skips the full check.
    Mat3 drift = Mat3::Zero();
    Vec9 excitation = Vec9::Zero();
    for (size_t k = 0; k < moves.size(); ++k) {
      const StepData& d = step(att[k], moves[k]);
      drift += d.seq.drift_rotation + d.seq.drift_dwell;
      for (int j = 0; j < 9; ++j) excitation(j) = std::max(excitation(j), d.seq.delta_phi.col(j).norm());
    }
    std::array<bool, 6> pre = {true, true, true, true, true, true};
    std::array<double, 6> how_bad{};
    const double drift_max = drift.cwiseAbs().maxCoeff();
    pre[0] = drift_max <= kPrincipleTol * ev.period;
    how_bad[0] = std::min(drift_max / ev.period, 0.999);
    pre[4] = (excitation.array() > kPrincipleTol).all();
    how_bad[4] = static_cast<double>((excitation.array() <= kPrincipleTol).count()) / 9.0;
    const auto& cube = cube_attitudes();
    int missing = 0;
    for (int k = 0; k < 3; ++k) {
      bool up = false, down = false;
      for (int i : att) {
        const double v = cube[static_cast<size_t>(i)](conventions::kUp, k);
        up = up || v > 0.5;
        down = down || v < -0.5;
      }
      missing += !up + !down;
    }
    pre[5] = missing == 0;
    how_bad[5] = missing / 6.0;
    bool pass = true;
    for (int i = 0; i < 6; ++i)
      if (c.principles[static_cast<size_t>(i)] && !pre[static_cast<size_t>(i)]) {
        ev.violations.push_back(fmt::format("2.2.{}", i + 1));
        ev.infeasibility += 1.0 + how_bad[static_cast<size_t>(i)];
        pass = false;
      }
    // The library's checks decide (and report every outcome when all objectives are asked for).
    if (pass || always_objectives) {
      ev.violations = structural;
      ev.infeasibility = structural_bad;
      const rotation::Scheme s = scheme(moves, "candidate");
      const rotation::TurntableMotion motion(s);
      std::vector<analysis::SequenceAnalysis> seq;
      seq.reserve(moves.size());
      double t = 0.0;
      for (size_t k = 0; k < moves.size(); ++k) {
        analysis::SequenceAnalysis sq = step(att[k], moves[k]).seq;
        sq.index = static_cast<int>(k) + 1;
        sq.t_start += t;
        sq.t_dwell += t;
        sq.t_end += t;
        t = sq.t_end;
        seq.push_back(sq);
      }
      const std::vector<analysis::PrincipleCheck> checks = analysis::check_principles(motion, seq, kPrincipleTol);
      for (size_t i = 0; i < 6; ++i) {
        ev.principles[i] = checks[i].holds;
        if (c.principles[i] && !checks[i].holds) {
          ev.violations.push_back(checks[i].id);
          ev.infeasibility += 1.0 + how_bad[i];
        }
      }
    }
  }
  ev.feasible = ev.violations.empty();
  // The objectives repeat the period: only for one that returns to its start.
  if ((ev.feasible || always_objectives) && att.back() == start_) compute_objectives(moves, att, &ev);
  if (ev.objectives_computed && c.max_robust_position) {
    const double p = ev.objectives[Objective::kRobustPosition];
    if (p > *c.max_robust_position) {
      ev.violations.push_back("robust position");
      ev.infeasibility += 1.0 + std::min(0.999, (p - *c.max_robust_position) / p);
      ev.feasible = false;
    }
  }
  return ev;
}

double SchemeEvaluator::navigation(const std::vector<Move>& moves, const std::vector<int>& att, size_t di,
                                   Vec3* max_dv) const {
  const analysis::SiteOptions& site = spec_.site;
  const double kn = earth::meridian_radius(site.latitude) + site.height;
  const double ke = (earth::prime_vertical_radius(site.latitude) + site.height) * std::cos(site.latitude);
  const size_t nd = dwells_.size();
  const int pieces = dwell_pieces_[di];
  const double piece = dwells_[di] / pieces;
  const HeldMat& Ep = piece_nav_[di];
  // Held states: 3 = δv_E, 4 = δv_N, 5 = δL, 6 = δλ.
  HeldVec x = x0_held_;
  double vmax_e = 0.0, vmax_n = 0.0, pmax2 = 0.0;
  auto record = [&] {
    vmax_e = std::max(vmax_e, std::abs(x(3)));
    vmax_n = std::max(vmax_n, std::abs(x(4)));
    const double e = ke * x(6), n = kn * x(5);
    pmax2 = std::max(pmax2, e * e + n * n);
  };
  record();
  struct Run {
    const HeldMat* first;
    const HeldVec* b_first;
    const HeldVec* b_piece;
    double t_rot;
  };
  std::vector<Run> runs;
  runs.reserve(moves.size());
  for (size_t k = 0; k < moves.size(); ++k) {
    const StepData& d = step(att[k], moves[k]);
    runs.push_back({&first_nav_[(static_cast<size_t>(std::abs(d.quarters)) - 1) * nd + di], &d.b_first[di],
                    &att_[static_cast<size_t>(d.next)].b_piece[di], d.t_rot});
  }
  // Whole steps (rotation and first dwell piece, then the other pieces) that end within the run.
  const double T = spec_.nav_duration * (1.0 + 1e-12);
  double t = 0.0;
  bool more = true;
  while (more) {
    for (const Run& r : runs) {
      if (t + r.t_rot + piece > T) {
        more = false;
        break;
      }
      affine(*r.first, *r.b_first, &x);
      t += r.t_rot + piece;
      record();
      for (int j = 1; j < pieces && more; ++j) {
        if (t + piece > T) {
          more = false;
          break;
        }
        affine(Ep, *r.b_piece, &x);
        t += piece;
        record();
      }
      if (!more) break;
    }
  }
  *max_dv = Vec3(vmax_e, vmax_n, 0.0);
  return std::sqrt(pmax2);
}

void SchemeEvaluator::compute_objectives(const std::vector<Move>& moves, const std::vector<int>& att,
                                         Evaluation* ev) const {
  ev->objectives_computed = true;
  Objectives& o = ev->objectives;
  const size_t n = moves.size();
  // Sawtooth (Table 3): rotations instantaneous, every dwell one T_S.
  {
    std::vector<analysis::SequenceAnalysis> seq;
    seq.reserve(n);
    for (size_t k = 0; k < n; ++k) seq.push_back(step(att[k], moves[k]).seq);
    std::vector<Vec9> east, north;
    analysis::sawtooth(seq, spec_.dwell, false, &east, &north);
    double peak = 0.0;
    for (size_t k = 0; k < n; ++k) peak = std::max({peak, east[k].cwiseAbs().maxCoeff(), north[k].cwiseAbs().maxCoeff()});
    o[Objective::kSawtoothPeak] = peak;
    o[Objective::kSawtoothMean] =
        std::max(east.back().cwiseAbs().maxCoeff(), north.back().cwiseAbs().maxCoeff()) / static_cast<double>(n);
  }
  // Fig. 3: φ over one period from zero, the error model's gyro E.
  {
    Vec3 phi = Vec3::Zero();
    double pe = 0.0, pn = 0.0;
    for (size_t k = 0; k < n; ++k) {
      const StepData& d = step(att[k], moves[k]);
      for (const auto& h : d.phi_h) {
        pe = std::max(pe, std::abs(phi(conventions::kEast) + h[0]));
        pn = std::max(pn, std::abs(phi(conventions::kNorth) + h[1]));
      }
      phi += d.dphi_e;
    }
    o.misalignment_peak_east = pe;
    o.misalignment_peak_north = pn;
    o[Objective::kMisalignmentPeak] = std::max(pe, pn);
    o[Objective::kMisalignmentNorth] = pn;
  }
  // SOM ranks by position (a repeated attitude adds no new rows), and the final spectrum.
  const int ncal = spec_.calibration_sequences;
  {
    std::array<int, kNumCubeAttitudes> count{};
    std::array<bool, kNumCubeAttitudes> seen{};
    StateMat R = StateMat::Zero();
    int rank = 0;
    o.rank_by_position.clear();
    int full = -1;
    Eigen::Matrix<double, 2 * kNumStates, kNumStates> stack;
    for (int p = 0; p <= ncal; ++p) {
      const int a = p == 0 ? att[0] : att[static_cast<size_t>((p - 1) % static_cast<int>(n)) + 1];
      ++count[static_cast<size_t>(a)];
      if (!seen[static_cast<size_t>(a)] && rank < kNumStates) {
        seen[static_cast<size_t>(a)] = true;
        if (p == 0) {
          R = att_[static_cast<size_t>(a)].som_r;
        } else {
          stack.topRows<kNumStates>() = R;
          stack.bottomRows<kNumStates>() = att_[static_cast<size_t>(a)].som_r;
          const Eigen::HouseholderQR<Eigen::Matrix<double, 2 * kNumStates, kNumStates>> qr(stack);
          R = qr.matrixQR().topRows<kNumStates>().triangularView<Eigen::Upper>();
        }
        const StateVec sv = Eigen::JacobiSVD<StateMat>(R).singularValues();
        rank = static_cast<int>((sv.array() > kRankTol * sv(0)).count());
      }
      if (full < 0) o.rank_by_position.push_back(rank);
      if (full < 0 && rank == kNumStates) full = p;
    }
    o[Objective::kFullRankPosition] = full < 0 ? kNeverFullRank : full;
    // The final SOM has the rows of each attitude's block once per visit: stack √count·R.
    int distinct = 0;
    for (int c : count) distinct += c > 0;
    Eigen::MatrixXd all(distinct * kNumStates, kNumStates);
    int row = 0;
    for (int a = 0; a < kNumCubeAttitudes; ++a)
      if (count[static_cast<size_t>(a)] > 0) {
        all.middleRows(row, kNumStates) = std::sqrt(static_cast<double>(count[static_cast<size_t>(a)])) * att_[static_cast<size_t>(a)].som_r;
        row += kNumStates;
      }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(all);
    const StateMat Rf = qr.matrixQR().topRows(kNumStates).triangularView<Eigen::Upper>();
    o[Objective::kSomSigmaMin] = Eigen::JacobiSVD<StateMat>(Rf).singularValues()(kNumStates - 1);
  }
  // Calibration: the Kalman filter's covariance through the run, scaled by σ_0 (P_0 = I).
  {
    StateMat P = StateMat::Identity();
    auto run = [&](const std::vector<CalInterval>& ivs) {
      for (const CalInterval& iv : ivs) {
        propagate_covariance(iv.tr, cal_qd_[static_cast<size_t>(iv.qd)], &P);
        if (iv.update) update_covariance(r_meas_, &P);
      }
    };
    run(cal0_);
    for (int p = 1; p <= ncal; ++p) {
      const size_t k = static_cast<size_t>((p - 1) % static_cast<int>(n));
      run(step(att[k], moves[k]).cal);
    }
    double log_sum = 0.0, worst = 0.0;
    for (int i = 0; i < kNumSensorStates; ++i) {
      const double r = std::sqrt(std::max(P(kSensor + i, kSensor + i), 0.0));
      o.calibration_ratio(i) = r;
      log_sum += std::log(r);
      worst = std::max(worst, r);
    }
    o[Objective::kCalibrationMean] = std::exp(log_sum / kNumSensorStates);
    o[Objective::kCalibrationWorst] = worst;
  }
  // Navigation, at the nominal dwell and the robust ones.
  o[Objective::kNavPosition] = navigation(moves, att, 0, &o.nav_max_abs_dv);
  o.robust_positions.clear();
  double worst = o[Objective::kNavPosition];
  for (size_t k = 1; k < dwells_.size(); ++k) {
    Vec3 dv;
    o.robust_positions.push_back(navigation(moves, att, k, &dv));
    worst = std::max(worst, o.robust_positions.back());
  }
  o[Objective::kRobustPosition] = worst;
}

CalibrationCheck check_calibration(const rotation::Scheme& scheme, const DesignSpec& spec) {
  analysis::SiteOptions site = spec.site;
  site.sequences = spec.calibration_sequences;
  CalibrationCheck out;
  const std::vector<analysis::Segment> seg = analysis::scheme_segments(scheme, site, spec.calibration.rotation_step);
  const analysis::CovarianceResult cov = analysis::analyze_covariance(seg, site, spec.calibration);
  double log_sum = 0.0;
  for (int i = 0; i < kNumSensorStates; ++i) {
    out.sigma_ratio(i) = cov.sigma_ratio(kSensor + i);
    log_sum += std::log(out.sigma_ratio(i));
    out.ratio_worst = std::max(out.ratio_worst, out.sigma_ratio(i));
  }
  out.ratio_mean = std::exp(log_sum / kNumSensorStates);
  const analysis::SomResult som = analysis::analyze_som(analysis::scheme_segments(scheme, site, 0.0), site, {});
  for (size_t p = 0; p < som.rank.size(); ++p)
    if (som.rank[p] == kNumStates) {
      out.full_rank_position = static_cast<int>(p);
      break;
    }
  out.sigma_min = som.singular_values(kNumStates - 1);
  return out;
}

}  // namespace rinskit::synthesis
