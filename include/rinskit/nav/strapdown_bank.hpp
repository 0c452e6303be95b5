#pragma once
/// @file
/// The strapdown navigators of several seeds side by side, one seed per SIMD lane (a navigation
/// Monte Carlo: the same run over many seeds). Each seed's state is bit for bit that of its own
/// nav::Strapdown fed the same samples (tested on every instruction set the machine runs): the
/// lanes do the scalar update's operations in its order, and leave the lanes for the scalar
/// code where it branches per seed on something rare (a rotation beyond 0.01 rad in one update,
/// a refresh of the Earth terms). The instruction set is the widest the machine runs (AVX-512,
/// AVX2 or SSE2 on x86-64, chosen at run time), or plain nav::Strapdown objects where the build
/// has none. docs/navigation.md, "Many seeds at once".
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "rinskit/imu/sample.hpp"
#include "rinskit/nav/nav_state.hpp"
#include "rinskit/nav/strapdown.hpp"

namespace rinskit::nav {
namespace bank_detail {
struct BankState;
}

class StrapdownBank {
 public:
  /// One navigator per initial state, all with the same dt and options.
  /// @param simd  "best" (the widest the machine runs), or one of available_simd()
  /// @throws std::invalid_argument as nav::Strapdown for a state or the options, for no state,
  ///         or for a simd this machine or build cannot run.
  StrapdownBank(const std::vector<NavState>& initial, double dt, const StrapdownOptions& options = {},
                const std::string& simd = "best");
  ~StrapdownBank();
  StrapdownBank(const StrapdownBank&) = delete;
  StrapdownBank& operator=(const StrapdownBank&) = delete;

  /// One sample of every navigator: samples[j] for navigator j (size() of them). Returns true
  /// when this sample completed an update (every navigator updates on the same samples).
  bool push(const imu::ImuSample* samples);
  /// Navigator j's state at the end of the last completed update.
  NavState state(std::size_t j) const;
  std::size_t size() const { return n_; }
  /// The instruction set of the lanes: "avx512", "avx2", "sse2", or "scalar".
  const std::string& simd() const { return simd_; }
  /// The instruction sets this build and machine run, widest first ("scalar" last, always).
  static std::vector<std::string> available_simd();

 private:
  struct Lanes;
  // Lane `lane`'s Earth terms from its Strapdown (whose refresh is the one code that computes them).
  static void copy_earth(const Strapdown& sd, bank_detail::BankState& S, std::size_t lane);
  std::size_t n_ = 0;
  std::string simd_;
  std::vector<Strapdown> scalar_;  // "scalar": the navigators; else each lane's Earth terms
  std::unique_ptr<Lanes> lanes_;
};

}  // namespace rinskit::nav
