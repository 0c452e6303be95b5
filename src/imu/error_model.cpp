#include "rinskit/imu/error_model.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace rinskit::imu {
namespace {

bool finite(const Vec3& v) { return v.allFinite(); }

// Quantize x + remainder to whole pulses of size q, carrying what is left, as a pulse counter
// does: the sum of outputs plus the final remainder equals the sum of inputs.
void quantize(Vec3* x, Vec3* remainder, const Vec3& q) {
  for (int k = 0; k < 3; ++k) {
    if (q(k) <= 0.0) continue;
    const double s = (*x)(k) + (*remainder)(k);
    const double out = q(k) * std::nearbyint(s / q(k));
    (*remainder)(k) = s - out;
    (*x)(k) = out;
  }
}

// Split E into the parts the mask enables.
Mat3 masked(const Mat3& E, bool diagonal, bool off_diagonal) {
  Mat3 out = Mat3::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if ((i == j && diagonal) || (i != j && off_diagonal)) out(i, j) = E(i, j);
  return out;
}

// Stream identifiers for the per-term random generators.
enum Stream : std::uint64_t { kWhiteGyro = 1, kWhiteAccel, kGmGyro, kGmAccel, kRwGyro, kRwAccel };
std::uint64_t stream_seed(std::uint64_t seed, Stream s) {
  return splitmix64(splitmix64(seed) ^ (s * 0xD1B54A32D192ED03ull));
}

}  // namespace

const char* term_name(ErrorTerm term) {
  switch (term) {
    case kGyroBias:
      return "gyro.bias";
    case kGyroScaleFactor:
      return "gyro.scale_factor";
    case kGyroMisalignment:
      return "gyro.misalignment";
    case kGyroAsymmetry:
      return "gyro.asymmetry";
    case kGyroAngleRandomWalk:
      return "gyro.angle_random_walk";
    case kGyroBiasInstability:
      return "gyro.bias_instability";
    case kGyroRateRandomWalk:
      return "gyro.rate_random_walk";
    case kGyroQuantization:
      return "gyro.quantization";
    case kAccelBias:
      return "accel.bias";
    case kAccelScaleFactor:
      return "accel.scale_factor";
    case kAccelMisalignment:
      return "accel.misalignment";
    case kAccelNonlinearity:
      return "accel.nonlinearity";
    case kAccelAsymmetry:
      return "accel.asymmetry";
    case kAccelVelocityRandomWalk:
      return "accel.velocity_random_walk";
    case kAccelBiasInstability:
      return "accel.bias_instability";
    case kAccelRandomWalk:
      return "accel.random_walk";
    case kAccelQuantization:
      return "accel.quantization";
    case kAccelLeverArm:
      return "accel.lever_arm";
    case kAccelTimeOffset:
      return "accel.time_offset";
  }
  return "?";
}

ErrorMask ImuErrorModel::active() const {
  const GyroErrors& g = gyro;
  const AccelErrors& a = accel;
  const Mat3 off = Mat3::Ones() - Mat3::Identity();
  ErrorMask m = 0;
  auto set = [&](ErrorTerm t, bool nonzero) {
    if (nonzero) m |= t;
  };
  set(kGyroBias, !g.bias.isZero(0.0));
  set(kGyroScaleFactor, !g.E.diagonal().isZero(0.0));
  set(kGyroMisalignment, !g.E.cwiseProduct(off).isZero(0.0));
  set(kGyroAsymmetry, !g.asymmetry.isZero(0.0));
  set(kGyroAngleRandomWalk, !g.angle_random_walk.isZero(0.0));
  set(kGyroBiasInstability, !g.bias_instability.isZero(0.0));
  set(kGyroRateRandomWalk, !g.rate_random_walk.isZero(0.0));
  set(kGyroQuantization, !g.quantum.isZero(0.0));
  set(kAccelBias, !a.bias.isZero(0.0));
  set(kAccelScaleFactor, !a.K.diagonal().isZero(0.0));
  set(kAccelMisalignment, !a.K.cwiseProduct(off).isZero(0.0));
  set(kAccelNonlinearity, !a.nonlinearity.isZero(0.0));
  set(kAccelAsymmetry, !a.asymmetry.isZero(0.0));
  set(kAccelVelocityRandomWalk, !a.velocity_random_walk.isZero(0.0));
  set(kAccelBiasInstability, !a.bias_instability.isZero(0.0));
  set(kAccelRandomWalk, !a.random_walk.isZero(0.0));
  set(kAccelQuantization, !a.quantum.isZero(0.0));
  set(kAccelLeverArm, !a.lever_arm.isZero(0.0));
  set(kAccelTimeOffset, a.time_offset != 0.0);
  return m & mask;
}

bool ImuErrorModel::is_valid(std::string* why) const {
  auto bad = [&](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  const GyroErrors& g = gyro;
  const AccelErrors& a = accel;
  if (!finite(g.bias) || !g.E.allFinite() || !finite(g.asymmetry) || !finite(g.angle_random_walk) ||
      !finite(g.bias_instability) || !finite(g.correlation_time) || !finite(g.rate_random_walk) || !finite(g.quantum))
    return bad("gyro: every value must be finite");
  if (!finite(a.bias) || !a.K.allFinite() || !finite(a.nonlinearity) || !finite(a.asymmetry) ||
      !finite(a.velocity_random_walk) || !finite(a.bias_instability) || !finite(a.correlation_time) ||
      !finite(a.random_walk) || !finite(a.quantum) || !a.lever_arm.allFinite() || !std::isfinite(a.time_offset))
    return bad("accel: every value must be finite");
  for (int k = 0; k < 3; ++k) {
    const char axis = "xyz"[k];
    if (g.angle_random_walk(k) < 0 || g.bias_instability(k) < 0 || g.rate_random_walk(k) < 0)
      return bad(fmt::format("gyro {}: noise magnitudes must be >= 0", axis));
    if (a.velocity_random_walk(k) < 0 || a.bias_instability(k) < 0 || a.random_walk(k) < 0)
      return bad(fmt::format("accel {}: noise magnitudes must be >= 0", axis));
    if (g.quantum(k) < 0 || a.quantum(k) < 0) return bad(fmt::format("{}: quanta must be >= 0", axis));
    if (g.bias_instability(k) > 0 && !(g.correlation_time(k) > 0))
      return bad(fmt::format("gyro {}: bias instability needs a correlation time > 0", axis));
    if (a.bias_instability(k) > 0 && !(a.correlation_time(k) > 0))
      return bad(fmt::format("accel {}: bias instability needs a correlation time > 0", axis));
  }
  return true;
}

ImuErrorModel perfect_imu() {
  ImuErrorModel m;
  m.name = "perfect";
  m.description = "perfect IMU: no errors";
  m.source = "rinskit";
  return m;
}

Vec6 gyro_calibration_states(const Mat3& E) {
  Vec6 s;
  s << E(0, 0), E(1, 0), E(2, 0), E(1, 1), E(2, 1), E(2, 2);
  return s;
}

Mat3 gyro_matrix_from_states(const Vec6& s) {
  Mat3 E = Mat3::Zero();
  E(0, 0) = s(0);
  E(1, 0) = s(1);
  E(2, 0) = s(2);
  E(1, 1) = s(3);
  E(2, 1) = s(4);
  E(2, 2) = s(5);
  return E;
}

Vec9 accel_calibration_states(const Mat3& K) { return Eigen::Map<const Vec9>(K.data()); }

Mat3 accel_matrix_from_states(const Vec9& s) { return Eigen::Map<const Mat3>(s.data()); }

Vec3 gyro_error(const ImuErrorModel& m, const Vec3& w) {
  Vec3 d = Vec3::Zero();
  d += masked(m.gyro.E, m.enabled(kGyroScaleFactor), m.enabled(kGyroMisalignment)) * w;
  if (m.enabled(kGyroBias)) d += m.gyro.bias;
  if (m.enabled(kGyroAsymmetry)) d += m.gyro.asymmetry.cwiseProduct(w.cwiseAbs());
  return d;
}

Vec3 accel_error(const ImuErrorModel& m, const Vec3& f) {
  Vec3 d = Vec3::Zero();
  d += masked(m.accel.K, m.enabled(kAccelScaleFactor), m.enabled(kAccelMisalignment)) * f;
  if (m.enabled(kAccelBias)) d += m.accel.bias;
  if (m.enabled(kAccelNonlinearity)) d += m.accel.nonlinearity.cwiseProduct(f.cwiseProduct(f));
  if (m.enabled(kAccelAsymmetry)) d += m.accel.asymmetry.cwiseProduct(f.cwiseAbs());
  return d;
}

ImuErrorProcess::ImuErrorProcess(const ImuErrorModel& model, std::uint64_t seed)
    : model_(model),
      rng_white_g_(stream_seed(seed, kWhiteGyro)),
      rng_white_a_(stream_seed(seed, kWhiteAccel)),
      rng_gm_g_(stream_seed(seed, kGmGyro)),
      rng_gm_a_(stream_seed(seed, kGmAccel)),
      rng_rw_g_(stream_seed(seed, kRwGyro)),
      rng_rw_a_(stream_seed(seed, kRwAccel)) {
  std::string why;
  if (!model_.is_valid(&why)) throw std::invalid_argument("error model '" + model_.name + "': " + why);
  const ErrorMask act = model_.active();
  auto on = [&](ErrorTerm t) { return (act & t) != 0; };
  I_plus_E_ += masked(model_.gyro.E, on(kGyroScaleFactor), on(kGyroMisalignment));
  I_plus_K_ += masked(model_.accel.K, on(kAccelScaleFactor), on(kAccelMisalignment));
  if (on(kGyroBias)) eps_ = model_.gyro.bias;
  if (on(kAccelBias)) nabla_ = model_.accel.bias;
  asym_g_ = on(kGyroAsymmetry);
  asym_a_ = on(kAccelAsymmetry);
  nonlin_ = on(kAccelNonlinearity);
  lever_ = on(kAccelLeverArm);
  arw_ = on(kGyroAngleRandomWalk);
  vrw_ = on(kAccelVelocityRandomWalk);
  gm_gyro_ = on(kGyroBiasInstability);
  gm_accel_ = on(kAccelBiasInstability);
  rrw_ = on(kGyroRateRandomWalk);
  arw_accel_ = on(kAccelRandomWalk);
  q_gyro_ = on(kGyroQuantization);
  q_accel_ = on(kAccelQuantization);
  // Gauss–Markov biases start in their stationary distribution N(0, σ²).
  if (gm_gyro_)
    for (int k = 0; k < 3; ++k) gm_g_(k) = model_.gyro.bias_instability(k) * rng_gm_g_.normal();
  if (gm_accel_)
    for (int k = 0; k < 3; ++k) gm_a_(k) = model_.accel.bias_instability(k) * rng_gm_a_.normal();
}

void ImuErrorProcess::change_deterministic(const ImuErrorModel& m) {
  std::string why;
  if (!m.is_valid(&why)) throw std::invalid_argument("error model '" + m.name + "': " + why);
  model_.gyro.bias = m.gyro.bias;
  model_.gyro.E = m.gyro.E;
  model_.gyro.asymmetry = m.gyro.asymmetry;
  model_.accel.bias = m.accel.bias;
  model_.accel.K = m.accel.K;
  model_.accel.nonlinearity = m.accel.nonlinearity;
  model_.accel.asymmetry = m.accel.asymmetry;
  const ErrorMask deterministic = kGyroBias | kGyroScaleFactor | kGyroMisalignment | kGyroAsymmetry | kAccelBias |
                                  kAccelScaleFactor | kAccelMisalignment | kAccelNonlinearity | kAccelAsymmetry;
  model_.mask = (model_.mask & ~deterministic) | (m.mask & deterministic);
  const ErrorMask act = model_.active();
  auto on = [&](ErrorTerm t) { return (act & t) != 0; };
  I_plus_E_ = Mat3::Identity() + masked(model_.gyro.E, on(kGyroScaleFactor), on(kGyroMisalignment));
  I_plus_K_ = Mat3::Identity() + masked(model_.accel.K, on(kAccelScaleFactor), on(kAccelMisalignment));
  eps_ = on(kGyroBias) ? model_.gyro.bias : Vec3::Zero();
  nabla_ = on(kAccelBias) ? model_.accel.bias : Vec3::Zero();
  asym_g_ = on(kGyroAsymmetry);
  asym_a_ = on(kAccelAsymmetry);
  nonlin_ = on(kAccelNonlinearity);
}

void ImuErrorProcess::apply(const IntervalIntegrals& in, double h, Vec3* dtheta_out, Vec3* dv_out) {
  Vec3 dth, dv;
  apply_deterministic(in, h, &dth, &dv);
  apply_random(h, dth, dv, dtheta_out, dv_out);
}

void ImuErrorProcess::apply_deterministic(const IntervalIntegrals& in, double h, Vec3* dtheta_out,
                                          Vec3* dv_out) const {
  // Gyro: Δθ̃ = (I + E_g)Δθ + ε h + A|Δθ| + random terms.
  Vec3 dth = I_plus_E_ * in.dtheta + eps_ * h;
  if (asym_g_) dth += model_.gyro.asymmetry.cwiseProduct(in.dtheta.cwiseAbs());

  // Accelerometer k: its input is e_k·(Δv + size effect at r_k).
  Vec3 dv;
  if (lever_) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 in_k = in.dv + in.dv_lever.col(k);
      dv(k) = I_plus_K_.row(k).dot(in_k);
    }
  } else {
    dv = I_plus_K_ * in.dv;
  }
  dv += nabla_ * h;
  if (nonlin_) dv += model_.accel.nonlinearity.cwiseProduct(in.f2);
  if (asym_a_) {
    Vec3 sensed = in.dv;
    if (lever_) sensed += in.dv_lever.diagonal();
    dv += model_.accel.asymmetry.cwiseProduct(sensed.cwiseAbs());
  }
  *dtheta_out = dth;
  *dv_out = dv;
}

void ImuErrorProcess::apply_random(double h, const Vec3& dth_deterministic, const Vec3& dv_deterministic,
                                   Vec3* dtheta_out, Vec3* dv_out) {
  Vec3 dth = dth_deterministic;
  Vec3 dv = dv_deterministic;
  // White noise: a random angle (velocity) per interval of σ·√h.
  if (arw_ || vrw_) {
    const double sh = std::sqrt(h);
    if (arw_)
      for (int k = 0; k < 3; ++k) dth(k) += model_.gyro.angle_random_walk(k) * sh * rng_white_g_.normal();
    if (vrw_)
      for (int k = 0; k < 3; ++k) dv(k) += model_.accel.velocity_random_walk(k) * sh * rng_white_a_.normal();
  }
  // Gauss–Markov biases: b' = φb + σ√(1−φ²)·w, φ = exp(−h/τ); the interval sees (b+b')/2·h.
  if (gm_gyro_ || gm_accel_) {
    // Interval lengths differ from dt by ulps of t: reuse the coefficients unless h really changes.
    if (std::abs(h - gm_h_) > 1e-9 * h) {
      for (int k = 0; k < 3; ++k) {
        const double pg = std::exp(-h / model_.gyro.correlation_time(k));
        const double pa = std::exp(-h / model_.accel.correlation_time(k));
        gm_phi_g_(k) = pg;
        gm_q_g_(k) = model_.gyro.bias_instability(k) * std::sqrt(1.0 - pg * pg);
        gm_phi_a_(k) = pa;
        gm_q_a_(k) = model_.accel.bias_instability(k) * std::sqrt(1.0 - pa * pa);
      }
      gm_h_ = h;
    }
    if (gm_gyro_)
      for (int k = 0; k < 3; ++k) {
        const double b1 = gm_phi_g_(k) * gm_g_(k) + gm_q_g_(k) * rng_gm_g_.normal();
        dth(k) += 0.5 * (gm_g_(k) + b1) * h;
        gm_g_(k) = b1;
      }
    if (gm_accel_)
      for (int k = 0; k < 3; ++k) {
        const double b1 = gm_phi_a_(k) * gm_a_(k) + gm_q_a_(k) * rng_gm_a_.normal();
        dv(k) += 0.5 * (gm_a_(k) + b1) * h;
        gm_a_(k) = b1;
      }
  }
  // Random-walk biases b = K·W(t), integrated exactly over the interval: with z1, z2 ~ N(0,1),
  // ΔW = √h z1 and ∫W dt − W₀h = h^{3/2}(z1/2 + z2/√12) (Var h³/3, Cov with ΔW h²/2).
  if (rrw_ || arw_accel_) {
    const double sh = std::sqrt(h);
    const double s3 = h * sh;
    constexpr double kInvSqrt12 = 0.28867513459481288225;
    if (rrw_)
      for (int k = 0; k < 3; ++k) {
        const double z1 = rng_rw_g_.normal(), z2 = rng_rw_g_.normal();
        const double K = model_.gyro.rate_random_walk(k);
        dth(k) += rw_g_(k) * h + K * s3 * (0.5 * z1 + kInvSqrt12 * z2);
        rw_g_(k) += K * sh * z1;
      }
    if (arw_accel_)
      for (int k = 0; k < 3; ++k) {
        const double z1 = rng_rw_a_.normal(), z2 = rng_rw_a_.normal();
        const double K = model_.accel.random_walk(k);
        dv(k) += rw_a_(k) * h + K * s3 * (0.5 * z1 + kInvSqrt12 * z2);
        rw_a_(k) += K * sh * z1;
      }
  }
  if (q_gyro_) quantize(&dth, &rem_g_, model_.gyro.quantum);
  if (q_accel_) quantize(&dv, &rem_a_, model_.accel.quantum);
  *dtheta_out = dth;
  *dv_out = dv;
}

}  // namespace rinskit::imu
