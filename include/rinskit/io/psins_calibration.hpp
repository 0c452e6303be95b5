#pragma once
/// @file
/// Calibration parameters of the PSINS toolbox (its `clbt` struct: Kg, Ka, eb, db, Ka2, rx,
/// ry, rz, tGA) as rinskit error models, from a CSV with the columns
/// `field,row,col,value_SI[,value_in_unit,unit]` (the layout of data/recordings/psins-fan48/).
/// PSINS states two kinds of clbt, with opposite meanings:
///  - the errors `imuclbt` applies to a perfect record: ω̃ = Kg·ω − eb, f̃ ≈ Ka·(f − S·r −
///    tGA·ω×f) − Ka2·f² − db (S·r the size effect), so E_g = Kg − I, ε = −eb, K_a = Ka − I,
///    ∇ = −db, K2 = −Ka2, r = −r, τ = −tGA in rinskit's model;
///  - the compensation `sysclbt` estimates: ω = Kg·ω̃ − eb, f = Ka·f̃ − db − Ka2·f² − S·r −
///    tGA·ω×f, so E_g = Kg⁻¹ − I, ε = Kg⁻¹·eb, K_a = Ka⁻¹ − I, ∇ = Ka⁻¹·db, K2 = Ka2, r = r,
///    τ = tGA (to first order in the small terms).
/// The signs were confirmed by rinskit's own calibration of the record made with them.
#include <string>

#include "rinskit/imu/error_model.hpp"

namespace rinskit::io {

enum class PsinsClbtKind {
  kAppliedErrors,  ///< what imuclbt applied (a truth)
  kCompensation,   ///< what sysclbt estimated
};

/// @throws InputError naming the file, line and field for a malformed row or a missing field.
imu::ImuErrorModel load_psins_clbt_csv(const std::string& path, PsinsClbtKind kind);

}  // namespace rinskit::io
