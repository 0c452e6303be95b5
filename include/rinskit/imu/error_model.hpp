#pragma once
/// @file
/// The IMU error model: one parameter struct that composes every error term (no inheritance
/// ladder), SI inside, with a mask of the terms that act. The measurement equation is the
/// paper's eq. (2), ω̃ = ω + δω and f̃ = f + δf, with
///   δω = E_g·ω + ε + A_g·|ω| + noise,
///   δf = K_a·f + ∇ + K2·f² + A_a·|f| + noise   (f² and |f| per axis),
/// where E_g and K_a hold scale factor (diagonal) and misalignment (off-diagonal). Row i is
/// the sensor axis, column j the input axis: E_g(1,0) = dMgyx is gyro y's sensitivity to a
/// rate about x. Accelerometer k senses the specific force at its own position r_k from the
/// rotation centre: f_k = f + α×r_k + ω×(ω×r_k), ω = ω_ip^p, α = dω/dt (size effect). The
/// accelerometers may sample τ later than the gyros (time offset: f̃(t) = f(t − τ) + …).
/// How each term acts on the increments of one sampling interval: docs/error-models.md.
#include <cstdint>
#include <string>

#include "rinskit/imu/noise.hpp"
#include "rinskit/math/types.hpp"

namespace rinskit::imu {

/// One error term: a bit of an ErrorMask.
enum ErrorTerm : std::uint32_t {
  kGyroBias = 1u << 0,              ///< ε
  kGyroScaleFactor = 1u << 1,       ///< diag(E_g)
  kGyroMisalignment = 1u << 2,      ///< off-diagonal of E_g
  kGyroAsymmetry = 1u << 3,         ///< A_g
  kGyroAngleRandomWalk = 1u << 4,   ///< ARW
  kGyroBiasInstability = 1u << 5,   ///< first-order Gauss–Markov bias
  kGyroRateRandomWalk = 1u << 6,    ///< RRW
  kGyroQuantization = 1u << 7,      ///< angle pulse quantization
  kAccelBias = 1u << 8,             ///< ∇
  kAccelScaleFactor = 1u << 9,      ///< diag(K_a)
  kAccelMisalignment = 1u << 10,    ///< off-diagonal of K_a
  kAccelNonlinearity = 1u << 11,    ///< K2·f²
  kAccelAsymmetry = 1u << 12,       ///< A_a
  kAccelVelocityRandomWalk = 1u << 13,  ///< VRW
  kAccelBiasInstability = 1u << 14,     ///< first-order Gauss–Markov bias
  kAccelRandomWalk = 1u << 15,          ///< acceleration random walk (bias random walk)
  kAccelQuantization = 1u << 16,        ///< velocity pulse quantization
  kAccelLeverArm = 1u << 17,            ///< inner lever arms (size effect)
  kAccelTimeOffset = 1u << 18,          ///< the accelerometers sample later than the gyros
};
using ErrorMask = std::uint32_t;
inline constexpr ErrorMask kAllTerms = (1u << 19) - 1u;
/// Every term, in bit order (for files, messages and loops over the terms).
inline constexpr ErrorTerm kAllTermList[] = {
    kGyroBias,          kGyroScaleFactor,         kGyroMisalignment,     kGyroAsymmetry,   kGyroAngleRandomWalk,
    kGyroBiasInstability, kGyroRateRandomWalk,    kGyroQuantization,     kAccelBias,       kAccelScaleFactor,
    kAccelMisalignment, kAccelNonlinearity,       kAccelAsymmetry,       kAccelVelocityRandomWalk,
    kAccelBiasInstability, kAccelRandomWalk,      kAccelQuantization,    kAccelLeverArm,   kAccelTimeOffset,
};
static_assert(sizeof(kAllTermList) / sizeof(kAllTermList[0]) == 19);
/// The random terms, which `--noise off` removes.
inline constexpr ErrorMask kRandomTerms = kGyroAngleRandomWalk | kGyroBiasInstability | kGyroRateRandomWalk |
                                          kAccelVelocityRandomWalk | kAccelBiasInstability | kAccelRandomWalk;

/// Name of a term as used in files and messages ("gyro.bias", "accel.lever_arm").
const char* term_name(ErrorTerm term);

/// Gyro triad errors, SI.
struct GyroErrors {
  Vec3 bias = Vec3::Zero();              ///< ε [rad/s]
  Mat3 E = Mat3::Zero();                 ///< ΔS_g + ΔM_g [ratio]; row = gyro, column = input axis
  Vec3 asymmetry = Vec3::Zero();         ///< A: scale factor is S+A for ω>0, S−A for ω<0 [ratio]
  Vec3 angle_random_walk = Vec3::Zero(); ///< N [rad/√s]: white rate noise of PSD N²
  Vec3 bias_instability = Vec3::Zero();  ///< σ of the Gauss–Markov bias [rad/s]
  Vec3 correlation_time = Vec3::Constant(3600.0);  ///< τ of the Gauss–Markov bias [s]
  Vec3 rate_random_walk = Vec3::Zero();  ///< K [rad/s/√s]: the bias is a Wiener process
  Vec3 quantum = Vec3::Zero();           ///< angle per pulse [rad]; 0 = no quantization
};

/// Accelerometer triad errors, SI.
struct AccelErrors {
  Vec3 bias = Vec3::Zero();              ///< ∇ [m/s²]
  Mat3 K = Mat3::Zero();                 ///< ΔS_a + ΔM_a [ratio]; row = accelerometer, column = input
  Vec3 nonlinearity = Vec3::Zero();      ///< K2 [1/(m/s²)]: error K2·f_k²
  Vec3 asymmetry = Vec3::Zero();         ///< A [ratio]
  Vec3 velocity_random_walk = Vec3::Zero();  ///< [(m/s)/√s]: white specific-force noise
  Vec3 bias_instability = Vec3::Zero();  ///< σ of the Gauss–Markov bias [m/s²]
  Vec3 correlation_time = Vec3::Constant(3600.0);  ///< [s]
  Vec3 random_walk = Vec3::Zero();       ///< [(m/s²)/√s]: the bias is a Wiener process
  Vec3 quantum = Vec3::Zero();           ///< velocity per pulse [m/s]; 0 = no quantization
  Mat3 lever_arm = Mat3::Zero();         ///< column k: r_k, accelerometer k from the rotation centre, in p [m]
  /// τ [s]: the accelerometer triad's samples lag the gyros' by τ, so the increment stamped
  /// (t − dt, t] covers (t − dt − τ, t − τ]. On a static base this adds ≈ τ·ω×f to f.
  double time_offset = 0.0;
};

/// A complete IMU error model. A term acts when its mask bit is set (its values may be zero).
struct ImuErrorModel {
  std::string name;
  std::string description;
  std::string source;
  GyroErrors gyro;
  AccelErrors accel;
  ErrorMask mask = kAllTerms;

  bool enabled(ErrorTerm t) const { return (mask & t) != 0; }
  /// Terms that are enabled and have a non-zero value: what the filter may estimate.
  ErrorMask active() const;
  /// Check finiteness and ranges (quanta ≥ 0, noise ≥ 0, τ > 0 where σ > 0).
  /// Returns false and the reason in *why if invalid.
  bool is_valid(std::string* why) const;
};

/// A model with every term zero: the perfect IMU.
ImuErrorModel perfect_imu();

/// The six gyro calibration states of the paper's eq. (13): the column-major lower triangle
/// of E_g, (dSgx, dMgyx, dMgzx, dSgy, dMgzy, dSgz).
Vec6 gyro_calibration_states(const Mat3& E_g);
/// E_g from the six states (upper triangle zero).
Mat3 gyro_matrix_from_states(const Vec6& states);
/// The nine accelerometer states of eq. (13): K_a column-major,
/// (dSax, dMayx, dMazx, dMaxy, dSay, dMazy, dMaxz, dMayz, dSaz).
Vec9 accel_calibration_states(const Mat3& K_a);
/// K_a from the nine states.
Mat3 accel_matrix_from_states(const Vec9& states);

/// Continuous-time deterministic gyro error δω [rad/s] at true rate w_ip_p (eq. 2 + asymmetry).
Vec3 gyro_error(const ImuErrorModel& m, const Vec3& w_ip_p);
/// Continuous-time deterministic accelerometer error δf [m/s²] at the true specific force f_p
/// (eq. 2 + nonlinearity + asymmetry; without lever arms and time offset).
Vec3 accel_error(const ImuErrorModel& m, const Vec3& f_p);

/// What the truth contributes to one sampling interval of length h, integrated exactly.
struct IntervalIntegrals {
  Vec3 dtheta = Vec3::Zero();   ///< ∫ ω_ip^p dt [rad]
  Vec3 dv = Vec3::Zero();       ///< ∫ f_ip^p dt at the rotation centre [m/s]
  /// Column k: ∫ (α×r_k + ω×(ω×r_k)) dt, the size effect at accelerometer k [m/s].
  Mat3 dv_lever = Mat3::Zero();
  /// ∫ (e_k·f_k)² dt, f_k the specific force at accelerometer k [m²/s³] (for K2).
  Vec3 f2 = Vec3::Zero();
};

/// The error model applied over time: holds the random generators (one stream per term, so
/// enabling a term does not change the draws of another), the Gauss–Markov and random-walk
/// biases, and the quantization remainders. Reproducible bit for bit for a given seed.
class ImuErrorProcess {
 public:
  /// Noise is scaled by the length h of each interval given to apply().
  /// @throws std::invalid_argument if !model.is_valid().
  ImuErrorProcess(const ImuErrorModel& model, std::uint64_t seed);

  /// Measured increments of one interval of length h [s] from its exact integrals: the two
  /// steps below, one after the other.
  void apply(const IntervalIntegrals& in, double h, Vec3* dtheta, Vec3* dv);
  /// Its deterministic part (biases, scale factors, misalignments, asymmetry, nonlinearity, lever
  /// arms), which is the same for every seed of one model: a bank of seeds computes it once.
  void apply_deterministic(const IntervalIntegrals& in, double h, Vec3* dtheta, Vec3* dv) const;
  /// Its random part and the quantization, added to the deterministic part, from this process's
  /// streams and states.
  void apply_random(double h, const Vec3& dtheta_deterministic, const Vec3& dv_deterministic, Vec3* dtheta,
                    Vec3* dv);
  /// From now on, the deterministic terms of m: biases, scale factors, misalignments,
  /// asymmetry and nonlinearity (as after a temperature change). The random terms, their
  /// streams and states, the quantization remainders, lever arms and time offset stay.
  /// @throws std::invalid_argument if m is invalid.
  void change_deterministic(const ImuErrorModel& m);

  const ImuErrorModel& model() const { return model_; }
  /// Current Gauss–Markov plus random-walk biases [rad/s], [m/s²].
  Vec3 gyro_random_bias() const { return gm_g_ + rw_g_; }
  Vec3 accel_random_bias() const { return gm_a_ + rw_a_; }
  /// Quantization remainders carried to the next interval [rad], [m/s].
  const Vec3& gyro_remainder() const { return rem_g_; }
  const Vec3& accel_remainder() const { return rem_a_; }

 private:
  ImuErrorModel model_;
  // Precomputed: which groups act, and the deterministic matrices.
  bool arw_ = false, vrw_ = false, gm_gyro_ = false, gm_accel_ = false, rrw_ = false, arw_accel_ = false;
  bool q_gyro_ = false, q_accel_ = false, asym_g_ = false, asym_a_ = false, nonlin_ = false, lever_ = false;
  Mat3 I_plus_E_ = Mat3::Identity();
  Mat3 I_plus_K_ = Mat3::Identity();
  Vec3 eps_ = Vec3::Zero(), nabla_ = Vec3::Zero();
  Rng rng_white_g_, rng_white_a_, rng_gm_g_, rng_gm_a_, rng_rw_g_, rng_rw_a_;
  Vec3 gm_g_ = Vec3::Zero(), gm_a_ = Vec3::Zero(), rw_g_ = Vec3::Zero(), rw_a_ = Vec3::Zero();
  Vec3 rem_g_ = Vec3::Zero(), rem_a_ = Vec3::Zero();
  double gm_h_ = -1.0;  // h for which the Gauss–Markov coefficients were computed
  Vec3 gm_phi_g_ = Vec3::Zero(), gm_q_g_ = Vec3::Zero(), gm_phi_a_ = Vec3::Zero(), gm_q_a_ = Vec3::Zero();
};

}  // namespace rinskit::imu
