#pragma once
/// @file
/// The shortened cases of the longest tests. Under AddressSanitizer and UndefinedBehaviorSanitizer
/// (scripts/sanitize.sh sets RINSKIT_SANITIZED=1) a few tests run 10 to 50 times slower than in
/// the Release suite; each of them then runs a shortened case: the same assertions with the same
/// tolerances on a shorter input (fewer seconds simulated, fewer epochs), never a skipped check.
/// The Release suite (scripts/test.sh) always runs the whole case. docs/robustness.md, "CI time",
/// lists the tests and what each shortens.
#include <cstdlib>
#include <cstring>

namespace rinskit::test {

/// True in the sanitized suite of scripts/sanitize.sh (RINSKIT_SANITIZED=1).
inline bool sanitized_run() {
  const char* v = std::getenv("RINSKIT_SANITIZED");
  return v != nullptr && std::strcmp(v, "1") == 0;
}

/// `whole` in the Release suite, `shortened` in the sanitized one.
template <class T>
T whole_or_shortened(T whole, T shortened) {
  return sanitized_run() ? shortened : whole;
}

}  // namespace rinskit::test
