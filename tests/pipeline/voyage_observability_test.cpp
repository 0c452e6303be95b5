// pipeline::observe_voyage on shortened voyages: the two answers (the total observability
// matrix and the filter's covariance) are one when there is no process noise; the scheme's
// rotations are what makes the sensor states visible (a parked turntable leaves directions the
// prior knows better than the voyage, fan48 fewer); the document has its keys; bad options are
// refused.
#include "rinskit/pipeline/voyage_observability.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <nlohmann/json.hpp>

#include "rinskit/io/scheme_file.hpp"

namespace rinskit::pipeline {
namespace {

VoyageObservabilityOptions short_voyage(const char* scheme, double duration) {
  VoyageObservabilityOptions o;
  o.trajectory = "harbour";
  o.scheme = io::load_scheme(scheme);
  o.duration = duration;
  o.rate = 10.0;
  o.series_interval = 300.0;
  return o;
}

int index_of(const VoyageObservabilityResult& r, const std::string& name) {
  for (std::size_t i = 0; i < r.states.size(); ++i)
    if (r.states[i] == name) return static_cast<int>(i);
  return -1;
}

TEST(VoyageObservability, WithoutProcessNoiseTheFilterIsThePriorPlusTheTotalObservabilityMatrix) {
  // Without process noise the filter's P at the end is Φ·(P₀⁻¹ + OᵀR⁻¹O)⁻¹·Φᵀ, O the stacked
  // H·Φ(t_k, 0): the filter's Joseph updates one fix at a time and the QR of the whole stack are
  // independent computations of it.
  VoyageObservabilityOptions o = short_voyage("fan48", 1200.0);
  o.noise = {};
  const VoyageObservabilityResult r = observe_voyage(o);
  ASSERT_EQ(r.states.size(), 30u);
  EXPECT_GT(r.fixes, 1100);
  const Eigen::VectorXd s0 = Eigen::Map<const Eigen::VectorXd>(r.sigma0.data(), 30);
  const Eigen::MatrixXd D = s0.asDiagonal();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(30, 30);
  const Eigen::MatrixXd Rt = r.information_r;
  const Eigen::MatrixXd inner = (I + Rt.transpose() * Rt).ldlt().solve(I);
  const Eigen::MatrixXd P = r.transition * D * inner * D * r.transition.transpose();
  for (int i = 0; i < 30; ++i)
    for (int k = 0; k < 30; ++k) {
      const double scale = std::sqrt(r.covariance(i, i) * r.covariance(k, k));
      EXPECT_NEAR(P(i, k), r.covariance(i, k), 1e-6 * scale) << r.states[static_cast<std::size_t>(i)] << ", "
                                                             << r.states[static_cast<std::size_t>(k)];
    }
  // The position is seen directly by every fix, far beyond its 1 m prior.
  EXPECT_LT(r.sigma_ratio[6], 0.2);
  EXPECT_LT(r.sigma_ratio[7], 0.2);
  EXPECT_GE(r.seen, 9);
}

TEST(VoyageObservability, TheSchemesRotationsMakeTheSensorStatesVisible) {
  // Twenty minutes of the harbour exit with fixes: with the turntable parked the IMU's axes
  // follow the ship's few turns only; fan48 turns them through the scheme's positions. The
  // prior is the calibration's (0.05 deg/h, 200 ug, 100 ppm).
  const VoyageObservabilityResult parked = observe_voyage(short_voyage("none", 1200.0));
  const VoyageObservabilityResult fan48 = observe_voyage(short_voyage("fan48", 1200.0));
  EXPECT_GT(fan48.seen, parked.seen);
  EXPECT_LT(fan48.weak.size(), parked.weak.size());
  // The accelerometer biases: parked, the horizontal ones are tied to the tilt (a level IMU
  // cannot tell ∇_E from φ_N); fan48 turns them through gravity.
  for (const char* name : {"nabla_x", "nabla_y"}) {
    const int i = index_of(fan48, name);
    ASSERT_GE(i, 0) << name;
    EXPECT_LT(fan48.sigma_ratio[static_cast<std::size_t>(i)], 0.5 * parked.sigma_ratio[static_cast<std::size_t>(i)])
        << name;
  }
  // The series starts at the prior and never rises above it.
  ASSERT_FALSE(fan48.sigma_ratio_series.empty());
  for (double v : fan48.sigma_ratio_series.front()) EXPECT_NEAR(v, 1.0, 1e-12);
  for (const auto& row : fan48.sigma_ratio_series)
    for (double v : row) EXPECT_LE(v, 1.0 + 1e-6);
  // The weak directions are unit vectors named by their largest components, weakest first.
  for (std::size_t i = 0; i + 1 < parked.weak.size(); ++i)
    EXPECT_LE(parked.weak[i].singular_value, parked.weak[i + 1].singular_value);
  for (const WeakDirection& w : parked.weak) {
    ASSERT_FALSE(w.dominant.empty());
    EXPECT_LT(w.singular_value, 1.0);
  }

  const nlohmann::json j = voyage_observability_json(short_voyage("fan48", 1200.0), fan48);
  EXPECT_EQ(j["schema"], "rinskit.voyage-observability/1");
  EXPECT_EQ(j["states"]["eps_x"]["unit"], "deg/h");
  EXPECT_NEAR(j["states"]["eps_x"]["sigma0"].get<double>(), 0.05, 1e-9);
  EXPECT_EQ(j["states"]["dSgx"]["unit"], "ppm");
  EXPECT_EQ(j["total_observability"]["singular_values"].size(), 30u);
  EXPECT_EQ(j["state_order"].size(), 30u);
  EXPECT_TRUE(j.contains("correlated"));
}

TEST(VoyageObservability, BadOptionsAreRefused) {
  VoyageObservabilityOptions o = short_voyage("fan48", 1e9);
  EXPECT_THROW(observe_voyage(o), std::invalid_argument);  // longer than the trajectory
  o = short_voyage("fan48", 600.0);
  o.gnss_rate = 6.0;  // above half the 10 Hz rate
  EXPECT_THROW(observe_voyage(o), std::invalid_argument);
  o = short_voyage("fan48", 600.0);
  o.gnss_position_noise = 0.0;
  EXPECT_THROW(observe_voyage(o), std::invalid_argument);
  o = short_voyage("fan48", 600.0);
  o.trajectory = "nonesuch";
  EXPECT_ANY_THROW(observe_voyage(o));
}

}  // namespace
}  // namespace rinskit::pipeline
