#pragma once
/// @file
/// The results of a study as one document (results.json, schema in docs/study.md): the study's
/// definition, a summary of the candidate schemes on the deciding metrics, each section's tables
/// (the paper's tables beside its values, with the errata of its reading notes marked), every
/// job's result, and the job list. It holds no wall times, so it is the same however and
/// wherever the jobs ran. write_results() also writes one CSV per series.
#include <string>
#include <vector>

#include "rinskit/study/runner.hpp"
#include "rinskit/study/study.hpp"

namespace rinskit::study {

/// Assemble results.json from the study and its records (in plan order).
Json assemble_results(const StudyConfig& study, bool quick, const std::vector<JobRecord>& records);

/// Write OUT/results.json, OUT/csv/*.csv and OUT/timings.json (the wall times). Returns the
/// results. @throws io::InputError if a file cannot be written.
Json write_results(const StudyConfig& study, bool quick, const std::vector<JobRecord>& records,
                   const JobStore& store);

/// The paper's values and errata (data/paper/fan2021.toml) as JSON.
Json paper_values();

}  // namespace rinskit::study
