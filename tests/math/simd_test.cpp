// machine_simd: the instruction sets of the lanes, widest first, and RINSKIT_SIMD's cap.
#include "rinskit/math/simd.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include "rinskit/nav/strapdown_bank.hpp"

namespace rinskit {
namespace {

// Sets RINSKIT_SIMD for one scope and restores it.
class SimdCap {
 public:
  explicit SimdCap(const char* value) {
    if (const char* old = std::getenv("RINSKIT_SIMD")) old_ = old, had_ = true;
    setenv("RINSKIT_SIMD", value, 1);
  }
  ~SimdCap() {
    if (had_)
      setenv("RINSKIT_SIMD", old_.c_str(), 1);
    else
      unsetenv("RINSKIT_SIMD");
  }

 private:
  std::string old_;
  bool had_ = false;
};

TEST(MachineSimd, WidestFirstScalarLastAndCapped) {
  std::vector<std::string> all;
  {
    SimdCap none("");
    all = machine_simd();
  }
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all.back(), "scalar");
  const std::vector<std::string> order = {"avx512", "avx2", "sse2", "scalar"};
  std::size_t at = 0;
  for (const std::string& s : all) {  // a subsequence of the order
    while (at < order.size() && order[at] != s) ++at;
    EXPECT_LT(at, order.size()) << s;
  }
#if defined(__x86_64__)
  EXPECT_EQ(all[all.size() - 2], "sse2");  // every x86-64 runs SSE2
#endif
  {
    SimdCap cap("scalar");
    EXPECT_EQ(machine_simd(), std::vector<std::string>{"scalar"});
    EXPECT_EQ(nav::StrapdownBank::available_simd(), std::vector<std::string>{"scalar"});
    EXPECT_EQ(nav::StrapdownBank(std::vector<nav::NavState>(3), 0.01).simd(), "scalar");
  }
  {
    SimdCap cap(all.front().c_str());
    EXPECT_EQ(machine_simd(), all);
  }
  {
    SimdCap cap("no-such-set");  // ignored
    EXPECT_EQ(machine_simd(), all);
  }
}

}  // namespace
}  // namespace rinskit
