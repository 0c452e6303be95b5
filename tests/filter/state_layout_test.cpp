#include "rinskit/filter/state_layout.hpp"

#include <gtest/gtest.h>

#include "support/eigen_matchers.hpp"

namespace rinskit::filter {
namespace {

TEST(StateLayout, NamesFollowEquation13) {
  EXPECT_EQ(kStateNames[kAtt], "phi_E");
  EXPECT_EQ(kStateNames[kVel + 2], "dv_U");
  EXPECT_EQ(kStateNames[kLon], "dlambda");
  EXPECT_EQ(kStateNames[kGyroBias], "eps_x");
  EXPECT_EQ(kStateNames[kAccelBias + 2], "nabla_z");
  EXPECT_EQ(kStateNames[kNumStates - 1], "dSaz");
  EXPECT_EQ(state_index("dMazy"), 26);
  EXPECT_EQ(state_index("nope"), -1);
}

TEST(StateLayout, SensorMatrixIndicesMatchNames) {
  // Names say sensor axis then input axis: dMgyx = E_g(y, x), dMaxz = K_a(x, z).
  const char axes[] = "xyz";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const std::string g = r == c ? std::string("dSg") + axes[r] : std::string("dMg") + axes[r] + axes[c];
      const std::string a = r == c ? std::string("dSa") + axes[r] : std::string("dMa") + axes[r] + axes[c];
      const int expected_gyro = r >= c ? state_index(g) : -1;
      EXPECT_EQ(gyro_matrix_index(r, c), expected_gyro) << g;
      EXPECT_EQ(accel_matrix_index(r, c), state_index(a)) << a;
    }
}

TEST(StateLayout, SensorMatricesRoundTrip) {
  Mat3 E, K;
  E << 1, 0, 0, 2, 3, 0, 4, 5, 6;
  K << 7, 8, 9, 10, 11, 12, 13, 14, 15;
  StateVec x = StateVec::Zero();
  set_sensor_matrices(E, K, &x);
  EXPECT_MAT_NEAR(gyro_error_matrix(x), E, 0.0);
  EXPECT_MAT_NEAR(accel_error_matrix(x), K, 0.0);
  EXPECT_EQ(x(state_index("dMgzy")), 5.0);
  EXPECT_EQ(x(state_index("dMaxy")), 8.0);
}

}  // namespace
}  // namespace rinskit::filter
