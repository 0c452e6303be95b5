#include "rinskit/filter/nav_rows_transition.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rinskit/filter/error_dynamics.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::filter {
namespace {

// The static calibration model (sensor rows of A zero, isotropic noise: Q_c diagonal) on a
// turning IMU: the navigation rows by series against the general exponential and Van Loan's
// integral, element by element; and Φ·P·Φᵀ + Q_d by blocks against the full products.
TEST(NavRowsTransition, EqualsTheExponentialAndVanLoanOnTheStaticModel) {
  const Mat3 C = rotation_matrix(Vec3(0.3, 1.0, 0.7).normalized(), 1.1);
  LinearizationPoint p = static_point(C, 0.5, 120.0, 9.8);
  p.w_ip_p = Vec3(0.1, -0.05, 0.15);  // a turntable turning at several deg/s
  const StateMat A = system_matrix(p);
  ASSERT_TRUE(A.bottomRows<kNumStates - kNumNavStates>().isZero(0.0));
  ProcessNoise q;
  q.gyro_arw = 0.002 * units::deg_per_sqrt_h;
  q.accel_vrw = 5.0 * units::ug_per_sqrt_hz;
  q.gyro_bias_rw = 1e-9;
  q.accel_bias_rw = 1e-7;
  const StateMat Qc = process_noise_density(C, q);
  ASSERT_TRUE(Qc.isDiagonal(1e-12));
  const Vec<kNumStates> qc = Qc.diagonal();
  std::vector<int> noisy;
  for (int j = 0; j < kNumStates; ++j)
    if (qc(j) != 0.0) noisy.push_back(j);
  for (const double T : {0.2, 1.0, kNavRowsMaxInterval}) {
    Eigen::Matrix<double, 9, kNumStates> M, Q;
    nav_rows_transition<kNumStates>(A.topLeftCorner<9, 9>(), A.topRightCorner<9, kNumStates - 9>(), qc.data(), noisy, T,
                                    &M, &Q);
    const StateMat Phi = transition_matrix(A, T);
    const StateMat Qd = discrete_process_noise(A, Qc, T);
    for (int r = 0; r < 9; ++r)
      for (int c = 0; c < kNumStates; ++c) {
        EXPECT_NEAR(M(r, c), Phi(r, c), 1e-9 * std::abs(Phi(r, c)) + 1e-15) << T << " Phi " << r << "," << c;
        // On the diagonal scale of each pair of states (what is left beyond it is rounding of
        // the 60×60 exponential, as in aid/aided_filter_test.cpp).
        const double s = std::sqrt(Qd(r, r) * Qd(c, c));
        EXPECT_NEAR(Q(r, c), Qd(r, c), 1e-9 * s + 1e-40) << T << " Q " << r << "," << c;
      }
    // The rows below are I and the sensor block Q_c·T: what apply_nav_rows_transition assumes.
    EXPECT_LT((Phi.bottomRows<21>() - StateMat::Identity().bottomRows<21>()).cwiseAbs().maxCoeff(), 1e-15);

    StateMat P = StateMat::Identity() * 1e-6;
    P(0, 12) = P(12, 0) = 3e-8;
    P(4, 20) = P(20, 4) = -2e-8;
    const StateMat full = Phi * P * Phi.transpose() + Qd;
    apply_nav_rows_transition<kNumStates>(M, Q, qc.data(), noisy, T, P);
    EXPECT_LT((P - full).cwiseAbs().maxCoeff(), 1e-9 * full.cwiseAbs().maxCoeff()) << T;
    EXPECT_EQ((P - P.transpose()).cwiseAbs().maxCoeff(), 0.0) << T;
  }
}

}  // namespace
}  // namespace rinskit::filter
