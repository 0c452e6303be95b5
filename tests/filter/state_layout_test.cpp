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

TEST(StateLayout, PaperLayoutIsTheCompileTimeOne) {
  const StateLayout L = StateLayout::paper();
  ASSERT_EQ(L.size(), kNumStates);
  for (int i = 0; i < kNumStates; ++i) EXPECT_EQ(L.name(i), kStateNames[static_cast<size_t>(i)]);
  EXPECT_EQ(L.att(), kAtt);
  EXPECT_EQ(L.pos(), kPos);
  EXPECT_EQ(L.gyro_bias(), kGyroBias);
  EXPECT_EQ(L.accel_bias(), kAccelBias);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(L.gyro_matrix_index(r, c), gyro_matrix_index(r, c));
      EXPECT_EQ(L.accel_matrix_index(r, c), accel_matrix_index(r, c));
    }
  EXPECT_EQ(L.num_nav(), kNumNavStates);
}

TEST(StateLayout, OptionsAppendInOrderWithTheirNames) {
  LayoutOptions o;
  o.nonlinearity = o.lever_arms = o.time_offset = true;
  const StateLayout L(o);
  ASSERT_EQ(L.size(), 30 + 3 + 6 + 1);
  EXPECT_EQ(L.name(30), "Ka2_x");
  EXPECT_EQ(L.name(32), "Ka2_z");
  // The z accelerometer is the reference point: rx_*, ry_* are estimated, rz_* are not.
  EXPECT_EQ(L.name(33), "rx_x");
  EXPECT_EQ(L.name(38), "ry_z");
  EXPECT_EQ(L.name(39), "tGA");
  EXPECT_EQ(L.lever_index(0, 1), L.index("rx_y"));
  EXPECT_EQ(L.lever_index(2, 0), -1);
  EXPECT_EQ(L.time_offset(), 39);
  o.lever_reference = 0;
  const StateLayout Lx(o);
  EXPECT_EQ(Lx.index("rx_x"), -1);
  EXPECT_EQ(Lx.name(33), "ry_x");
  EXPECT_EQ(Lx.index("rz_z"), 38);
}

TEST(StateLayout, AccelerometerReferenceSwapsTheTriangularMatrix) {
  LayoutOptions o;
  o.reference = ReferenceTriad::kAccel;
  const StateLayout L(o);
  ASSERT_EQ(L.size(), 30);
  // E_g full (9, column-major with dMg{row}{col} names), then K_a's lower triangle (6).
  EXPECT_EQ(L.name(15), "dSgx");
  EXPECT_EQ(L.name(18), "dMgxy");
  EXPECT_EQ(L.gyro_matrix_index(0, 1), L.index("dMgxy"));
  EXPECT_EQ(L.name(24), "dSax");
  EXPECT_EQ(L.name(29), "dSaz");
  EXPECT_EQ(L.accel_matrix_index(0, 1), -1);
  EXPECT_EQ(L.accel_matrix_index(2, 1), L.index("dMazy"));
}

TEST(StateLayout, AlignmentLayoutHasNoPositionOrMatrices) {
  const StateLayout L = StateLayout::alignment();
  ASSERT_EQ(L.size(), 12);
  EXPECT_EQ(L.pos(), -1);
  EXPECT_EQ(L.num_nav(), 6);
  EXPECT_EQ(L.name(6), "eps_x");
  EXPECT_EQ(L.name(11), "nabla_z");
  EXPECT_EQ(L.gyro_matrix_index(0, 0), -1);
}

TEST(StateLayout, RejectsImpossibleOptions) {
  LayoutOptions o;
  o.lever_reference = 3;
  EXPECT_THROW(StateLayout{o}, std::invalid_argument);
  LayoutOptions m;
  m.biases = false;
  EXPECT_THROW(StateLayout{m}, std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::filter
