#pragma once
/// @file
/// Running a study's jobs and keeping their results: each finished job is saved at once as
/// OUT/jobs/ID.json (atomically), so a study killed part-way resumes where it stopped and ends
/// with the same results.json as one that ran straight through. Jobs run on a pool of threads
/// in this process; an outside executor (Dask, through the Python module) can run the pending
/// specs instead and hand back their results with save().
#include <chrono>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>  // records hold JSON by value
#include <optional>
#include <string>
#include <vector>

#include "rinskit/study/job.hpp"
#include "rinskit/study/study.hpp"

namespace rinskit::study {

/// How a job ended: from the exception type it threw (never from its message).
enum class JobStatus { kDone, kFailed, kUnavailable };
/// "done", "failed", "unavailable".
const char* to_string(JobStatus s);

/// A job's outcome as stored: its spec, and its result or error.
struct JobRecord {
  Json spec;
  std::optional<Json> result;  ///< absent if it failed
  std::string error;           ///< the message if it failed
  JobStatus status = JobStatus::kDone;
  double wall_time = 0.0;      ///< [s], not part of results.json
};

/// The folder of a study's outputs and its saved jobs.
class JobStore {
 public:
  /// Creates OUT and OUT/jobs, and removes the temporary files a killed run left in OUT/jobs.
  /// @throws io::InputError naming the folder if it cannot be written.
  explicit JobStore(std::string out_dir);
  const std::string& dir() const { return dir_; }
  /// The saved record of this spec, if one exists for exactly this spec, made by this rinskit
  /// version with this job-record schema (a changed spec, or a job of another version, runs again).
  std::optional<JobRecord> find(const Json& spec) const;
  /// Whether a saved record of this spec exists but was made by another rinskit version or schema
  /// (what it says, e.g. "rinskit 0.1.0"), so that a resumed run can say it recomputes it.
  std::optional<std::string> stale(const Json& spec) const;
  /// Save a finished job (atomically). Thread-safe (distinct jobs).
  void save(const JobRecord& record) const;
  /// The path of a job's file.
  std::string path_of(const std::string& id) const;

 private:
  std::string dir_;
};

/// Progress of a study run.
struct StudyProgress {
  std::size_t done = 0, total = 0, failed = 0, resumed = 0;
  std::size_t stale = 0;          ///< saved jobs of another rinskit version, recomputed
  std::string stale_from;         ///< the version one of them was made by
  std::string last_id;            ///< the job that just finished
  bool last_failed = false;
  std::string last_status;        ///< "done", "failed" or "unavailable"
  double elapsed = 0.0;           ///< [s]
  double remaining = 0.0;         ///< [s], estimated from the jobs done in this run
};
using StudyProgressFn = std::function<void(const StudyProgress&)>;

/// How a study runs on this machine.
struct RunOptions {
  int jobs = 0;                   ///< threads; 0 = the number of cores
  StudyProgressFn progress;       ///< called after every finished job (from one thread at a time)
  KeepGoing keep_going;           ///< false: stop (running jobs are abandoned, not saved)
};

/// Run every job that has no saved record, save each as it finishes, and return all records in
/// plan order. @throws pipeline::Cancelled if keep_going said stop.
std::vector<JobRecord> run_jobs(const std::vector<Json>& specs, const JobStore& store, const RunOptions& options);

/// The specs that have no saved record yet (for an outside executor).
std::vector<Json> pending_jobs(const std::vector<Json>& specs, const JobStore& store);
/// Run one spec and capture its outcome (errors become the record's error).
JobRecord run_and_record(const Json& spec, const KeepGoing& keep_going = {});
/// The saved records of all specs, in plan order. @throws io::InputError if one is missing.
std::vector<JobRecord> load_records(const std::vector<Json>& specs, const JobStore& store);

}  // namespace rinskit::study
