#pragma once
/// @file
/// Symbolic rendering of modulation coefficients as the paper writes them:
/// `pi/2*E11`, `E21-E31`, `-2*E23`, `pi*E33`, `5/2*E13+3/2*E31`.
#include <optional>
#include <string>

#include "rinskit/math/types.hpp"

namespace rinskit::analysis {

/// A coefficient recognised as a + b·π with a and b simple fractions (denominators ≤ 12).
struct SymbolicCoefficient {
  long a_num = 0, a_den = 1;  ///< a = a_num / a_den
  long b_num = 0, b_den = 1;  ///< b = b_num / b_den (the multiple of π)
};

/// Recognise c as a + b·π (rational a, b with denominators ≤ 12, or ≤ 4 for b when a ≠ 0, and |b| ≤ 100), or nullopt.
/// `tol` is absolute.
std::optional<SymbolicCoefficient> recognize_coefficient(double c, double tol = 1e-9);

/// The coefficient as text: "1", "-2", "5/2", "pi", "-pi/2", "3*pi/2", "(1+pi/2)"; a number
/// with 6 significant digits if not recognised.
std::string coefficient_text(double c, double tol = 1e-9);

/// Σ coeffs(k)·E_k as text, e.g. "E21-E31", "pi/2*E11", "0" if all vanish (|c| ≤ tol).
std::string symbolic_combination(const Vec9& coeffs, double tol = 1e-9);

}  // namespace rinskit::analysis
