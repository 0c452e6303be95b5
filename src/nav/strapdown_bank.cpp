#include "rinskit/nav/strapdown_bank.hpp"

#include <stdexcept>

#include "rinskit/math/simd.hpp"

#include "strapdown_bank_api.hpp"

namespace rinskit::nav {

namespace bank_detail {
KernelBase::KernelBase(BankState* st) : st_(st) {}
KernelBase::~KernelBase() = default;
}  // namespace bank_detail

namespace {

bank_detail::KernelBase* make_kernel(const std::string& simd, bank_detail::BankState* st) {
  if (simd == "avx512") return bank_detail::make_kernel_avx512(st);
  if (simd == "avx2") return bank_detail::make_kernel_avx2(st);
  if (simd == "sse2") return bank_detail::make_kernel_sse2(st);
  return nullptr;
}

}  // namespace

// The lanes' arrays (bank_detail::BankState's pointers into one block) and their kernel.
struct StrapdownBank::Lanes {
  bank_detail::BankState st;
  std::vector<double> block;
  std::unique_ptr<bank_detail::KernelBase> kernel;
  int count = 0;                 // samples of the current update
  std::int64_t index = 0;        // samples integrated (NavState::index)
  std::vector<Strapdown>* scalar = nullptr;
};

std::vector<std::string> StrapdownBank::available_simd() {
  std::vector<std::string> out;
  for (const std::string& s : machine_simd()) {
    if (s == "scalar") {
      out.push_back(s);
      continue;
    }
    bank_detail::BankState probe;
    if (std::unique_ptr<bank_detail::KernelBase> k{make_kernel(s, &probe)}) out.push_back(s);
  }
  return out;
}

StrapdownBank::StrapdownBank(const std::vector<NavState>& initial, double dt, const StrapdownOptions& options,
                             const std::string& simd)
    : n_(initial.size()) {
  if (initial.empty()) throw std::invalid_argument("strapdown bank: expected at least one initial state");
  const std::vector<std::string> can = available_simd();
  simd_ = simd == "best" ? can.front() : simd;
  bool known = false;
  for (const std::string& s : can) known = known || s == simd_;
  if (!known) {
    std::string list;
    for (const std::string& s : can) list += (list.empty() ? "" : ", ") + s;
    throw std::invalid_argument("strapdown bank: instruction set '" + simd + "' is not available here; expected best or one of: " + list);
  }
  scalar_.reserve(n_);
  for (const NavState& s : initial) scalar_.emplace_back(s, dt, options);  // checks each
  if (simd_ == "scalar") return;

  lanes_ = std::make_unique<Lanes>();
  Lanes& L = *lanes_;
  bank_detail::BankState& S = L.st;
  L.kernel.reset(make_kernel(simd_, &S));
  const std::size_t W = L.kernel->lanes();
  S.padded = (n_ + W - 1) / W * W;
  // The lanes past the last seed repeat seed 0, so that they compute finite values.
  while (scalar_.size() < S.padded) scalar_.emplace_back(initial.front(), dt, options);
  L.scalar = &scalar_;
  const Strapdown& s0 = scalar_.front();
  S.n = s0.n_;
  S.T = s0.T_;
  S.vertical = options.vertical == VerticalChannel::kHold     ? bank_detail::kHold
               : options.vertical == VerticalChannel::kDamped ? bank_detail::kDamped
                                                               : bank_detail::kFree;
  S.earth_refresh_angle = options.earth_refresh_angle;
  S.earth_refresh_height = options.earth_refresh_height;

  double** arrays[] = {&S.qw,       &S.qx,         &S.qy,         &S.qz,         &S.v[0],       &S.v[1],
                       &S.v[2],     &S.lat,        &S.lon,        &S.h,          &S.lat_lo,     &S.lon_lo,
                       &S.h_lo,     &S.last_dv_n[0], &S.last_dv_n[1], &S.last_dv_n[2], &S.last_dlat, &S.last_dh,
                       &S.lat_c,    &S.h_c,        &S.tan_lat,    &S.sec_lat,    &S.inv_rm,     &S.inv_rn,
                       &S.gamma,    &S.w_ie_n[0],  &S.w_ie_n[1],  &S.w_ie_n[2],  &S.w_ie2_n[0], &S.w_ie2_n[1],
                       &S.w_ie2_n[2], &S.w_en_n[0], &S.w_en_n[1], &S.w_en_n[2], &S.dv_sf_n[0], &S.dv_sf_n[1],
                       &S.dv_sf_n[2], &S.h_ref,     &S.k1,         &S.k2,         &S.prev_dtheta[0], &S.prev_dtheta[1],
                       &S.prev_dtheta[2], &S.prev_dv[0], &S.prev_dv[1], &S.prev_dv[2],
                       &S.dtheta[0][0], &S.dtheta[0][1], &S.dtheta[0][2], &S.dtheta[1][0], &S.dtheta[1][1], &S.dtheta[1][2],
                       &S.dtheta[2][0], &S.dtheta[2][1], &S.dtheta[2][2], &S.dtheta[3][0], &S.dtheta[3][1], &S.dtheta[3][2],
                       &S.dv[0][0], &S.dv[0][1], &S.dv[0][2], &S.dv[1][0], &S.dv[1][1], &S.dv[1][2],
                       &S.dv[2][0], &S.dv[2][1], &S.dv[2][2], &S.dv[3][0], &S.dv[3][1], &S.dv[3][2]};
  constexpr std::size_t kArrays = sizeof(arrays) / sizeof(arrays[0]);
  L.block.assign(kArrays * S.padded, 0.0);
  for (std::size_t a = 0; a < kArrays; ++a) *arrays[a] = L.block.data() + a * S.padded;

  for (std::size_t l = 0; l < S.padded; ++l) {
    const Strapdown& sd = scalar_[l];
    const NavState& x = sd.state_;
    S.qw[l] = x.q_n_p.w();
    S.qx[l] = x.q_n_p.x();
    S.qy[l] = x.q_n_p.y();
    S.qz[l] = x.q_n_p.z();
    for (int c = 0; c < 3; ++c) S.v[c][l] = x.v_n(c);
    S.lat[l] = x.pos.lat;
    S.lon[l] = x.pos.lon;
    S.h[l] = x.pos.h;
    S.h_ref[l] = sd.h_ref_;
    S.k1[l] = sd.k1_;
    S.k2[l] = sd.k2_;
    copy_earth(sd, S, l);
  }
  L.index = scalar_.front().state_.index;
  S.context = &L;
  S.refresh = [](void* context, std::size_t lane, double lat, double h) {
    Lanes& lanes = *static_cast<Lanes*>(context);
    Strapdown& sd = (*lanes.scalar)[lane];
    sd.refresh_earth(lat, h);
    copy_earth(sd, lanes.st, lane);
  };
}

StrapdownBank::~StrapdownBank() = default;

void StrapdownBank::copy_earth(const Strapdown& sd, bank_detail::BankState& S, std::size_t lane) {
  S.lat_c[lane] = sd.lat_c_;
  S.h_c[lane] = sd.h_c_;
  S.tan_lat[lane] = sd.tan_lat_;
  S.sec_lat[lane] = sd.sec_lat_;
  S.inv_rm[lane] = sd.inv_rm_;
  S.inv_rn[lane] = sd.inv_rn_;
  S.gamma[lane] = sd.gamma_;
  for (int c = 0; c < 3; ++c) {
    S.w_ie_n[c][lane] = sd.w_ie_n_(c);
    S.w_ie2_n[c][lane] = sd.w_ie2_n_(c);
  }
}

bool StrapdownBank::push(const imu::ImuSample* samples) {
  if (!lanes_) {
    bool updated = false;
    for (std::size_t j = 0; j < n_; ++j) updated = scalar_[j].push(samples[j]);
    return updated;
  }
  Lanes& L = *lanes_;
  bank_detail::BankState& S = L.st;
  const int i = L.count;
  for (std::size_t l = 0; l < S.padded; ++l) {
    const imu::ImuSample& s = samples[l < n_ ? l : 0];
    for (int c = 0; c < 3; ++c) {
      S.dtheta[i][c][l] = s.dtheta(c);
      S.dv[i][c][l] = s.dv(c);
    }
  }
  if (++L.count < S.n) return false;
  L.kernel->update();
  L.count = 0;
  L.index += S.n;
  return true;
}

NavState StrapdownBank::state(std::size_t j) const {
  if (j >= n_) throw std::out_of_range("strapdown bank: no navigator " + std::to_string(j));
  if (!lanes_) return scalar_[j].state();
  const bank_detail::BankState& S = lanes_->st;
  NavState x;
  x.index = lanes_->index;
  x.q_n_p = Quat(S.qw[j], S.qx[j], S.qy[j], S.qz[j]);
  x.v_n = Vec3(S.v[0][j], S.v[1][j], S.v[2][j]);
  x.pos.lat = S.lat[j];
  x.pos.lon = S.lon[j];
  x.pos.h = S.h[j];
  return x;
}

}  // namespace rinskit::nav
