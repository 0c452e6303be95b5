#pragma once
// What src/nav/strapdown.cpp's scalar update and the SIMD lanes of strapdown_bank_kernel.hpp
// share: the coning and sculling coefficients and the update's constants (written once, here),
// and the lanes' state in arrays of one value per seed. Private to src/nav.
//
// Compiled into translation units for several instruction sets: every function here has
// internal linkage (static), so that none is linked in another unit's instruction set.
#include <cstddef>

namespace rinskit::nav::bank_detail {

// Coning correction Σ_{i<j} k_ij·Δθ_i×Δθ_j and, by the coning/sculling duality, the sculling
// correction Σ_{i<j} k_ij·(Δθ_i×Δv_j + Δv_i×Δθ_j), with the coefficients that are exact (to the
// order of the truncated Bortz equation) for an angular rate that is a polynomial of degree N−1
// over the update: N = 2: 2/3 (Miller 1983); N = 3: k13 = 33/80, k12 = k23 = 57/80 (Lee et al.,
// J. Guidance 13(4), 1990); N = 4: k12 = k34 = 736/945, k13 = k24 = 334/945, k14 = 526/945,
// k23 = 654/945 (Jiang & Lin, IEEE TAES 28(2), 1992). The shorter "last-sample" form
// (Σ_{i<N} k_i Δθ_i)×Δθ_N is exact only for a linear rate when N > 2 (docs/navigation.md).
struct Pair {
  int i, j;
  double k;
};
static constexpr Pair kPairs2[] = {{0, 1, 2.0 / 3.0}};
static constexpr Pair kPairs3[] = {{0, 2, 33.0 / 80.0}, {0, 1, 57.0 / 80.0}, {1, 2, 57.0 / 80.0}};
static constexpr Pair kPairs4[] = {{0, 1, 736.0 / 945.0}, {2, 3, 736.0 / 945.0}, {0, 2, 334.0 / 945.0},
                                   {1, 3, 334.0 / 945.0}, {0, 3, 526.0 / 945.0}, {1, 2, 654.0 / 945.0}};
// One sample plus the previous one (Savage, J. Guidance 21(1), 1998).
static constexpr double kOnePlusPrevious = 1.0 / 12.0;

static constexpr const Pair* pairs_of(int n) { return n == 2 ? kPairs2 : (n == 3 ? kPairs3 : kPairs4); }
static constexpr int pair_count(int n) { return n == 2 ? 1 : (n == 3 ? 3 : 6); }

// |q|² − 1 beyond which the attitude quaternion is renormalised (a few round-off units).
static constexpr double kNormTolerance = 8.0 * 2.220446049250313e-16;

// Fourth-order residual c·|Δθ|²·(Δθ×Δv) of the rotation + sculling terms for an IMU turning at a
// constant rate while the specific force is fixed in inertial-like axes (a static base on a
// turntable), derived symbolically (docs/navigation.md, "fourth-order term"): zero for the
// polynomial-exact coefficients of N = 2, 3, 4; 1/24 for the one-plus-previous algorithm.
static constexpr double kFourthOrderOnePlusPrevious = 1.0 / 24.0;

// nav::VerticalChannel's values.
enum Vertical { kHold = 0, kDamped = 1, kFree = 2 };

// The lanes' state: each pointer an array of `padded` values, one per seed (the lanes past the
// last seed repeat seed 0 and are not read). Names as nav::Strapdown's members.
struct BankState {
  int n = 2;  // samples per update
  double T = 0.0;
  int vertical = kHold;
  double earth_refresh_angle = 0.0, earth_refresh_height = 0.0;
  bool have_prev = false;
  std::size_t padded = 0;
  double *qw = nullptr, *qx = nullptr, *qy = nullptr, *qz = nullptr;
  double* v[3] = {};
  double *lat = nullptr, *lon = nullptr, *h = nullptr, *lat_lo = nullptr, *lon_lo = nullptr, *h_lo = nullptr;
  double* last_dv_n[3] = {};
  double *last_dlat = nullptr, *last_dh = nullptr;
  double *lat_c = nullptr, *h_c = nullptr, *tan_lat = nullptr, *sec_lat = nullptr, *inv_rm = nullptr,
         *inv_rn = nullptr, *gamma = nullptr;
  double* w_ie_n[3] = {};
  double* w_ie2_n[3] = {};
  double* w_en_n[3] = {};
  double* dv_sf_n[3] = {};
  double *h_ref = nullptr, *k1 = nullptr, *k2 = nullptr;
  double* prev_dtheta[3] = {};
  double* prev_dv[3] = {};
  double* dtheta[4][3] = {};  // the update's samples
  double* dv[4][3] = {};
  // Recompute lane `lane`'s Earth terms at (lat, h) into the arrays (Strapdown::refresh_earth).
  void (*refresh)(void* context, std::size_t lane, double lat, double h) = nullptr;
  void* context = nullptr;
};

// The update of every lane, in one instruction set.
class KernelBase {
 public:
  explicit KernelBase(BankState* st);
  virtual ~KernelBase();
  virtual std::size_t lanes() const = 0;
  virtual void update() = 0;

 protected:
  BankState* st_;
};

// One per instruction set compiled (nullptr where the build has none); the caller owns it.
KernelBase* make_kernel_sse2(BankState* st);
KernelBase* make_kernel_avx2(BankState* st);
KernelBase* make_kernel_avx512(BankState* st);

}  // namespace rinskit::nav::bank_detail
