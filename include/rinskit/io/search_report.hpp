#pragma once
/// @file
/// What `rinskit scheme search` writes: the Pareto front as CSV, the whole report as JSON and
/// Markdown, in user units (docs/synthesis.md "Output").
#include <string>

#include "rinskit/synthesis/search.hpp"

namespace rinskit::io {

/// Unit of an objective as written: "g*T_S", "arcsec", "position", "SI", "ratio", "nmi".
const char* objective_unit(synthesis::Objective o);
/// An objective's value in its unit (rad → arcsec, m → nmi; a position never at full rank is NaN).
double objective_in_unit(synthesis::Objective o, double si);

/// One line per front member (best fitness first), then the comparison schemes: rank, name,
/// family, sequences, period, fitness, every objective in its unit, the velocity maxima, the
/// position error at each robust dwell, the moves.
std::string search_front_csv(const synthesis::SearchReport& report, const synthesis::SearchSpec& spec);

/// The whole report as JSON (keys in docs/synthesis.md).
std::string search_report_json(const synthesis::SearchReport& report, const synthesis::SearchSpec& spec);

/// The comparison as Markdown: the best schemes beside the comparison schemes on every
/// objective, the position error at each robust dwell, the counts and the speed.
/// `files` names the scheme file written for each of the best (may be empty).
std::string search_report_markdown(const synthesis::SearchReport& report, const synthesis::SearchSpec& spec,
                                   const std::vector<std::string>& files);

}  // namespace rinskit::io
