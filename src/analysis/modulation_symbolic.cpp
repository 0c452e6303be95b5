#include "rinskit/analysis/modulation_symbolic.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numeric>

#include "rinskit/analysis/modulation.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::analysis {
namespace {
constexpr long kMaxDen = 12;
constexpr long kMaxPiMultiple = 100;
constexpr long kMaxMixedDen = 4;

// p/q with q ≤ kMaxDen and |x − p/q| ≤ tol, smallest q first.
bool as_fraction(double x, double tol, long* num, long* den) {
  if (!std::isfinite(x) || std::abs(x) > 1e12) return false;
  for (long q = 1; q <= kMaxDen; ++q) {
    const double p = std::round(x * q);
    if (std::abs(x - p / q) <= tol) {
      const long pl = static_cast<long>(p);
      const long g = std::gcd(pl < 0 ? -pl : pl, q);
      *num = pl / (g == 0 ? 1 : g);
      *den = q / (g == 0 ? 1 : g);
      return true;
    }
  }
  return false;
}

std::string fraction_text(long num, long den) {
  if (den == 1) return fmt::format("{}", num);
  return fmt::format("{}/{}", num, den);
}

// b·π as text, b = num/den ≠ 0: "pi", "-pi", "pi/2", "3*pi/2", "-2*pi".
std::string pi_text(long num, long den) {
  std::string s = num < 0 ? "-" : "";
  const long n = num < 0 ? -num : num;
  if (n != 1) s += fmt::format("{}*", n);
  s += "pi";
  if (den != 1) s += fmt::format("/{}", den);
  return s;
}
}  // namespace

std::optional<SymbolicCoefficient> recognize_coefficient(double c, double tol) {
  SymbolicCoefficient r;
  if (as_fraction(c, tol, &r.a_num, &r.a_den)) return r;
  r = {};
  if (as_fraction(c / units::pi, tol / units::pi, &r.b_num, &r.b_den)) return r;
  // a + b·π: try the multiples of π/q (q ≤ 4, |b| ≤ kMaxPiMultiple) in order of size.
  for (long q = 1; q <= kMaxMixedDen; ++q) {
    for (long k = 1; k <= kMaxPiMultiple * q; ++k) {
      if (std::gcd(k, q) != 1) continue;
      for (long sgn : {+1L, -1L}) {
        const double b = static_cast<double>(sgn * k) / q;
        SymbolicCoefficient s;
        if (as_fraction(c - b * units::pi, tol, &s.a_num, &s.a_den)) {
          s.b_num = sgn * k;
          s.b_den = q;
          return s;
        }
      }
    }
  }
  return std::nullopt;
}

std::string coefficient_text(double c, double tol) {
  const auto r = recognize_coefficient(c, tol);
  if (!r) return fmt::format("{:.6g}", c);
  if (r->b_num == 0) return fraction_text(r->a_num, r->a_den);
  if (r->a_num == 0) return pi_text(r->b_num, r->b_den);
  std::string pi = pi_text(r->b_num, r->b_den);
  if (pi[0] != '-') pi = "+" + pi;
  return fmt::format("({}{})", fraction_text(r->a_num, r->a_den), pi);
}

std::string symbolic_combination(const Vec9& coeffs, double tol) {
  std::string out;
  for (int k = 0; k < 9; ++k) {
    const double c = coeffs(k);
    if (!(std::abs(c) > tol)) continue;
    std::string t = coefficient_text(c, tol);
    std::string term;
    if (t == "1") term = e_name(k);
    else if (t == "-1") term = "-" + e_name(k);
    else term = t + "*" + e_name(k);
    if (!out.empty() && term[0] != '-') out += "+";
    out += term;
  }
  return out.empty() ? "0" : out;
}

}  // namespace rinskit::analysis
