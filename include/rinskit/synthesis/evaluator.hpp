#pragma once
/// @file
/// Fast evaluation of candidate rotation schemes for the scheme search (docs/synthesis.md).
///
/// A candidate is a period of moves, each turning one gimbal by ±90° or ±180° and then dwelling,
/// on an axis-aligned two-axis turntable on a static base, level and heading North (n = b). The
/// IMU's attitude is then always one of the 24 cube attitudes, so everything that depends only
/// on (attitude, gimbal, angle) is computed once when the evaluator is built: the Δφ map of the
/// rotation (analysis/modulation), its drift integral, the navigation transition and forcing of
/// the linear model (synthesis/linear_model), the information it gives the calibration, and the
/// stripped observability matrix of each dwell attitude (analysis/observability). Evaluating a
/// candidate then costs a walk over its moves. evaluate() is const and thread-safe.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "rinskit/analysis/modulation.hpp"
#include "rinskit/analysis/observability.hpp"
#include "rinskit/imu/error_model.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/scheme.hpp"
#include "rinskit/synthesis/cube.hpp"
#include "rinskit/synthesis/linear_model.hpp"

namespace rinskit::synthesis {

/// One step of a candidate: turn a gimbal by a signed number of quarter turns (about its own
/// axis, in the gimbal angle's sense), then dwell.
struct Move {
  int gimbal = 0;    ///< 0 = inner, 1 = outer (rotation::Gimbal)
  int quarters = 1;  ///< ±1 (90°) or ±2 (180°)
  bool operator==(const Move&) const = default;
};
/// The move that retraces m.
inline Move inverse(Move m) { return {m.gimbal, -m.quarters}; }
/// "I+90", "O-180": gimbal and signed angle, for tables.
std::string to_string(const Move& m);
/// The moves of a text such as "I+90 O-90 O-90" (inverse of to_string, space separated).
/// @throws std::invalid_argument on anything else.
std::vector<Move> parse_moves(const std::string& text);

/// The objectives of the search, each computed by the evaluator. Every objective is one number;
/// `larger_is_better` says which way it improves.
enum class Objective {
  kSawtoothMean,       ///< Table 3's mean value, worst |coefficient| over the nine E terms, east and north [g·T_S]
  kSawtoothPeak,       ///< the largest |coefficient| of the sawtooth over all sequences [g·T_S]
  kMisalignmentPeak,   ///< max of |φ_E|, |φ_N| over a period for the error model's gyro E [rad]
  kMisalignmentNorth,  ///< max |φ_N| over a period, what Fig. 3 plots [rad]
  kFullRankPosition,   ///< the first position at which the SOM reaches rank 30 (Table 4)
  kSomSigmaMin,        ///< smallest singular value of the SOM after the calibration run (Table 5's last)
  kCalibrationMean,    ///< geometric mean over the 21 sensor states of σ_final/σ_0
  kCalibrationWorst,   ///< the largest σ_final/σ_0 of the 21 sensor states
  kNavPosition,        ///< max horizontal position error over the navigation run [m]
  kRobustPosition,     ///< the worst over the robust dwells of the max horizontal position error [m]
};
inline constexpr int kNumObjectives = 10;
/// All objectives in order.
const std::array<Objective, kNumObjectives>& all_objectives();
/// Short name used in files and tables ("sawtooth_mean", ...).
const char* objective_name(Objective o);
/// The objective of a name, or nullopt.
std::optional<Objective> parse_objective(const std::string& name);
bool larger_is_better(Objective o);

/// Which principles of section 2.2 a scheme must satisfy, and the other limits.
struct Constraints {
  std::array<bool, 6> principles = {true, true, true, true, true, true};  ///< 2.2.1 ... 2.2.6
  std::optional<double> max_period;  ///< [s]
  std::optional<double> cable_wrap;  ///< largest |gimbal angle| from the start over a period, each gimbal [rad]
  /// Largest allowed robust_position [m] (checked once the objectives are computed).
  std::optional<double> max_robust_position;
};

/// What a search designs for: the turntable, the timing, the site, the errors, and how each
/// objective is measured.
struct DesignSpec {
  rotation::Turntable turntable;  ///< axis-aligned gimbals and a cube start attitude (checked)
  double rate = rotation::kDefaultRate;                  ///< every rotation's cruise rate [rad/s]
  double acceleration = rotation::kDefaultAcceleration;  ///< [rad/s²]
  double dwell = rotation::kDefaultDwell;                ///< dwell after every rotation [s]
  std::vector<double> robust_dwells;  ///< dwells at which the navigation is also run [s]
  /// Latitude and height; the base is static, level, heading North. C_n_p0 and sequences unused.
  analysis::SiteOptions site;
  imu::ImuErrorModel errors;          ///< whose effect the navigation and Fig. 3 objectives measure
  double nav_duration = 3.0 * units::day;  ///< [s]
  double dwell_sample = 60.0;         ///< navigation errors sampled within dwells at least this often [s]
  /// The calibration objectives and the SOM run the scheme to this many sequences (repeating
  /// it), after the start position, as `rinskit observability --sequences N`.
  int calibration_sequences = 48;
  /// σ_0, measurement and process noise, update interval of the covariance analysis
  /// (analysis::analyze_covariance; measure both, no bias random walk). Its rotation_step is used
  /// by check_calibration only: the fast objective integrates rotations by quadrature.
  analysis::CovarianceOptions calibration;
  Constraints constraints;
};

/// Everything the evaluator measures on a candidate. Lengths in m, angles in rad.
struct Objectives {
  std::array<double, kNumObjectives> value{};  ///< indexed by Objective
  double operator[](Objective o) const { return value[static_cast<size_t>(o)]; }
  double& operator[](Objective o) { return value[static_cast<size_t>(o)]; }
  double misalignment_peak_east = 0.0, misalignment_peak_north = 0.0;  ///< [rad]
  Vec3 nav_max_abs_dv = Vec3::Zero();               ///< [m/s] at the nominal dwell
  std::vector<double> robust_positions;             ///< max horizontal error at each robust dwell [m]
  SensorVec calibration_ratio = SensorVec::Zero();  ///< σ_final/σ_0 of the 21 sensor states
  std::vector<int> rank_by_position;                ///< SOM rank at each position until full rank
};

/// The result of evaluating one candidate.
struct Evaluation {
  bool feasible = false;
  /// Requested principles that fail, and other limits broken, in words ("2.2.3", "cable wrap").
  std::vector<std::string> violations;
  /// How far from feasible, to rank infeasible candidates: one per broken constraint, plus
  /// fractions that measure how badly: for 2.2.1 the largest element of ∫C_n_p dt over T, for
  /// 2.2.5 the share of E elements never excited, for 2.2.6 the share of missing up/down positions.
  double infeasibility = 0.0;
  std::array<bool, 6> principles{};  ///< outcome of each check (false where not checked)
  bool objectives_computed = false;  ///< computed for feasible candidates (or when forced)
  double period = 0.0;               ///< [s]
  double wrap_inner = 0.0, wrap_outer = 0.0;  ///< largest |gimbal angle| from the start [rad]
  Objectives objectives;
};

/// Precomputed per-(attitude, gimbal, angle) data and the evaluation of candidates.
class SchemeEvaluator {
 public:
  /// @throws std::invalid_argument if the turntable is not axis-aligned, its start is not a
  ///         cube attitude, or a value is out of range; rotation::SchemeError for timing over
  ///         the turntable's limits.
  explicit SchemeEvaluator(DesignSpec spec);
  ~SchemeEvaluator();
  SchemeEvaluator(SchemeEvaluator&&) noexcept;
  SchemeEvaluator& operator=(SchemeEvaluator&&) noexcept;
  SchemeEvaluator(const SchemeEvaluator&) = delete;
  SchemeEvaluator& operator=(const SchemeEvaluator&) = delete;

  /// Evaluate the period `moves`. Constraints first; objectives only for feasible candidates
  /// unless `always_objectives`, and only for a period that returns to its start attitude.
  Evaluation evaluate(const std::vector<Move>& moves, bool always_objectives = false) const;

  /// The candidate as a scheme (steps about IMU axes, the spec's timing).
  rotation::Scheme scheme(const std::vector<Move>& moves, const std::string& name) const;
  /// The moves of a scheme on this turntable (every step a multiple of 90° about a gimbal).
  /// Its timing is not used: candidates run at the spec's timing.
  /// @throws std::invalid_argument if a step is not a multiple of 90°, or rotation::SchemeError.
  std::vector<Move> moves_of(const rotation::Scheme& s) const;
  /// The attitude (cube index) after each move, starting with the start attitude.
  std::vector<int> attitudes(const std::vector<Move>& moves) const;

  const DesignSpec& spec() const { return spec_; }
  /// The error state the navigation objectives start from (the spec's error model).
  const InitialErrors& initial() const { return initial_; }
  /// Rotation time of a 90° and a 180° turn [s].
  double rotation_time(int quarters) const;

 private:
  struct StepData;
  struct AttitudeData;
  const StepData& step(int attitude, const Move& m) const;
  bool check_structure(const std::vector<Move>& moves, Evaluation* ev) const;
  void compute_objectives(const std::vector<Move>& moves, const std::vector<int>& att, Evaluation* ev) const;
  double navigation(const std::vector<Move>& moves, const std::vector<int>& att, size_t dwell_index, Vec3* max_dv) const;

  DesignSpec spec_;
  int start_ = 0;
  InitialErrors initial_;
  std::vector<StepData> steps_;        // (attitude·2 + gimbal)·4 + quarter index
  std::vector<AttitudeData> att_;      // per cube attitude
  std::vector<double> dwells_;         // nominal dwell, then the robust dwells
  // Navigation with the vertical channel held: δv_U = δh = 0, so 7 states (φ, δv_E, δv_N, δL, δλ).
  using HeldMat = Mat<7, 7>;
  using HeldVec = Vec<7>;
  std::vector<HeldMat> first_nav_;     // [(|q| − 1)·dwells + d]: exp(F·piece)·exp(F·t_rot)
  std::vector<HeldMat> piece_nav_;     // [d]: exp(F·piece)
  std::vector<int> dwell_pieces_;      // pieces per dwell
  HeldVec x0_held_ = HeldVec::Zero();
  // Calibration, in states scaled by σ_0: the intervals between updates of the start position,
  // the process noise per interval length, the measurement variances.
  struct CalInterval {
    BlockTransition tr;
    int qd = 0;
    bool update = false;
  };
  std::vector<CalInterval> cal0_;
  std::vector<NavMat> cal_qd_;
  Vec6 r_meas_ = Vec6::Zero();
};

/// The covariance analysis and SOM of the library (analysis::analyze_covariance with its
/// process noise, analysis::analyze_som) on a scheme, as `rinskit observability` runs them:
/// what confirms the fast calibration objectives.
struct CalibrationCheck {
  SensorVec sigma_ratio = SensorVec::Zero();  ///< σ_final/σ_0 of the 21 sensor states
  double ratio_mean = 0.0;                    ///< geometric mean
  double ratio_worst = 0.0;
  int full_rank_position = -1;                ///< −1 if never
  double sigma_min = 0.0;                     ///< smallest singular value of the final SOM
};
CalibrationCheck check_calibration(const rotation::Scheme& scheme, const DesignSpec& spec);

}  // namespace rinskit::synthesis
