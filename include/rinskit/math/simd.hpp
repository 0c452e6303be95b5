#pragma once
/// @file
/// The instruction sets of rinskit's SIMD lanes (nav::StrapdownBank, imu::NormalBank): which of
/// them this machine runs, found at run time.
#include <string>
#include <vector>

namespace rinskit {

/// Of "avx512" (AVX-512F and DQ), "avx2" and "sse2", those this machine runs, widest first,
/// then "scalar" (always). A bank also needs the kernel compiled in (its available_simd()).
/// The environment variable RINSKIT_SIMD, one of these names, drops the wider ones (a name this
/// machine does not run is ignored).
std::vector<std::string> machine_simd();

}  // namespace rinskit
