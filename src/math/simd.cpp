#include "rinskit/math/simd.hpp"

#include <xsimd/xsimd.hpp>

#include <cstddef>
#include <cstdlib>

namespace rinskit {

std::vector<std::string> machine_simd() {
  std::vector<std::string> out;
#if defined(__x86_64__) || defined(_M_X64)
  const auto arch = xsimd::available_architectures();
  if (arch.avx512f && arch.avx512dq) out.emplace_back("avx512");
  if (arch.avx2) out.emplace_back("avx2");
  if (arch.sse2) out.emplace_back("sse2");
#endif
  out.emplace_back("scalar");
  // RINSKIT_SIMD caps the widest (to compare them, or for a machine that runs wide vectors slowly).
  if (const char* cap = std::getenv("RINSKIT_SIMD"); cap != nullptr && *cap != '\0')
    for (std::size_t i = 0; i < out.size(); ++i)
      if (out[i] == cap) return {out.begin() + static_cast<std::ptrdiff_t>(i), out.end()};
  return out;
}

}  // namespace rinskit
