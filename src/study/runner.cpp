#include "rinskit/study/runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/version.hpp"

namespace rinskit::study {
namespace fs = std::filesystem;

namespace {

std::string id_of(const Json& spec) { return spec.at("id").get<std::string>(); }

// A rough cost of a job, to share the time left among the jobs left and to start the long ones
// first, in samples simulated (about 1e7 per second): a covariance analysis weighs about 5 s.
double cost_of(const Json& spec) {
  const std::string type = spec.value("type", "");
  if (type == "navigation") {
    const Json& r = spec.at("run");
    return r.value("duration_s", 3600.0) * r.value("rate_hz", 100.0);
  }
  // A navigation Monte Carlo simulates the truth once for all its seeds: measured at about 0.6
  // of a navigation job per seed (bench/README.md).
  if (type == "navigation_monte_carlo") {
    const Json& r = spec.at("run");
    const double seeds = spec.contains("seeds") && spec.at("seeds").is_array() ? spec.at("seeds").size() : 1.0;
    return (0.4 + 0.6 * seeds) * r.value("duration_s", 3600.0) * r.value("rate_hz", 100.0);
  }
  if (type == "observability") return spec.value("covariance", true) ? 5e7 : 2e6;
  // A calibration pass costs about a simulated sample's time per sample; three passes.
  const double rate = spec.value("rate_hz", 100.0);
  // In service (a trajectory): one pass of the aided filter and the moving base's simulation,
  // measured at about 1.5 times a bench calibration of the same record.
  if (type == "calibration")
    return (spec.contains("trajectory") ? 4.5 : 3.0) * spec.value("duration_s", 3600.0) * rate;
  // Two aided filters on the voyage: measured at about twice a bench calibration's.
  if (type == "sea_recalibration") return 6.0 * spec.value("duration_s", 3600.0) * spec.value("rate_hz", 20.0);
  if (type == "calibration_monte_carlo") return 3.0 * spec.value("runs", 2) * spec.value("duration_s", 3600.0) * rate;
  if (type == "calibrate_navigate") {
    const Json& c = spec.at("calibration");
    const Json& r = spec.at("run");
    return 3.0 * c.value("duration_s", 3600.0) * c.value("rate_hz", 100.0) +
           2.0 * r.value("duration_s", 3600.0) * r.value("rate_hz", 100.0);
  }
  if (type == "recalibration") return 3.0 * spec.value("duration_s", 3600.0) * rate;
  // A voyage: the moving base's simulation (about 18 static samples' time per sample,
  // bench/README.md) shared by its modes, each about three more (the navigator, or the aided
  // filter). A job of the vehicle's motion on the modulation (base static or moored) is one mode.
  if (type == "at_sea") {
    const double modes = spec.contains("modes") && spec.at("modes").is_array()
                             ? static_cast<double>(spec.at("modes").size())
                             : 3.0;
    return (18.0 + 3.0 * modes) * spec.value("duration_s", 3600.0) * spec.value("rate_hz", 20.0);
  }
  if (type == "psins_record") return 5e6;
  return 2e5;
}

std::optional<std::string> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

JobStore::JobStore(std::string out_dir) : dir_(std::move(out_dir)) {
  std::error_code ec;
  fs::create_directories(fs::path(dir_) / "jobs", ec);
  if (ec) throw io::InputError(dir_, 0, "", fmt::format("cannot create the output folder: {}", ec.message()));
  // A run killed while it wrote a job (SIGKILL, power loss) leaves the temporary file of
  // io::write_file_atomically behind: ".<job>.json.tmp-XXXXXX". It never became a result, so a
  // new run over the same folder removes it rather than letting it pile up.
  for (const auto& e : fs::directory_iterator(fs::path(dir_) / "jobs", ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".json.tmp-") != std::string::npos) {
      std::error_code rm;
      fs::remove(e.path(), rm);
    }
  }
  // Prove that it can be written before any job runs.
  const std::string probe = (fs::path(dir_) / "jobs" / ".write-test").string();
  io::write_file_atomically(probe, "ok\n");
  fs::remove(probe, ec);
}

std::string JobStore::path_of(const std::string& id) const {
  std::string name = id;
  for (char& c : name)
    if (c == '/' || c == '\\' || c == ' ') c = '_';
  return (fs::path(dir_) / "jobs" / (name + ".json")).string();
}

namespace {
// The saved record of a spec as JSON, if it is readable and for exactly this spec.
std::optional<Json> saved_record(const JobStore& store, const Json& spec) {
  const auto text = slurp(store.path_of(id_of(spec)));
  if (!text) return std::nullopt;
  Json j;
  try {
    j = Json::parse(*text);
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable: run it again
  }
  if (!j.is_object() || !j.contains("spec") || j["spec"].dump() != spec.dump()) return std::nullopt;
  return j;
}

// Made by this rinskit, with this record schema: a job of another version may compute otherwise.
bool current(const Json& record) {
  return pipeline::schema_of(record) == io::schema_id(io::documents::kJob) &&
         record.value("rinskit_version", std::string()) == kVersion;
}
}  // namespace

const char* to_string(JobStatus s) {
  switch (s) {
    case JobStatus::kDone: return "done";
    case JobStatus::kFailed: return "failed";
    case JobStatus::kUnavailable: return "unavailable";
  }
  return "failed";
}

std::optional<std::string> JobStore::stale(const Json& spec) const {
  const std::optional<Json> j = saved_record(*this, spec);
  if (!j || current(*j)) return std::nullopt;
  if (j->contains("rinskit_version") && (*j)["rinskit_version"].is_string())
    return "rinskit " + (*j)["rinskit_version"].get<std::string>();
  return std::string("an older rinskit (no version in the record)");
}

std::optional<JobRecord> JobStore::find(const Json& spec) const {
  const std::optional<Json> saved = saved_record(*this, spec);
  if (!saved || !current(*saved)) return std::nullopt;
  const Json& j = *saved;
  if (j.value("status", "") != "done" || !j.contains("result")) return std::nullopt;
  JobRecord r;
  r.spec = spec;
  r.result = j["result"];
  r.wall_time = j.value("wall_time_s", 0.0);
  return r;
}

void JobStore::save(const JobRecord& r) const {
  Json j = pipeline::document(io::documents::kJob);
  j["spec"] = r.spec;
  j["status"] = to_string(r.status);
  if (r.result) j["result"] = *r.result;
  if (!r.error.empty()) j["error"] = r.error;
  j["wall_time_s"] = r.wall_time;
  io::write_file_atomically(path_of(id_of(r.spec)), j.dump() + "\n");
}

JobRecord run_and_record(const Json& spec, const KeepGoing& keep_going) {
  JobRecord r;
  r.spec = spec;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    // Through text, so that a result made here is the same value as one read back from disk.
    r.result = Json::parse(run_job(spec, keep_going).dump());
    r.status = JobStatus::kDone;
  } catch (const pipeline::Cancelled&) {
    throw;
  } catch (const JobUnavailable& e) {
    r.error = e.what();
    r.status = JobStatus::kUnavailable;
  } catch (const std::exception& e) {
    r.error = e.what();
    r.status = JobStatus::kFailed;
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::vector<Json> pending_jobs(const std::vector<Json>& specs, const JobStore& store) {
  std::vector<Json> out;
  for (const Json& s : specs)
    if (!store.find(s)) out.push_back(s);
  return out;
}

std::vector<JobRecord> load_records(const std::vector<Json>& specs, const JobStore& store) {
  std::vector<JobRecord> out;
  for (const Json& s : specs) {
    std::optional<JobRecord> r = store.find(s);
    if (!r) {
      // A failed or unavailable job: its saved message.
      const auto text = slurp(store.path_of(id_of(s)));
      if (!text) throw io::InputError(store.path_of(id_of(s)), 0, "", "this job has not run");
      const Json j = Json::parse(*text);
      const std::string status = j.value("status", std::string("failed"));
      r = JobRecord{s, std::nullopt, j.value("error", std::string("failed")),
                    status == "unavailable" ? JobStatus::kUnavailable : JobStatus::kFailed, j.value("wall_time_s", 0.0)};
    }
    out.push_back(*r);
  }
  return out;
}

std::vector<JobRecord> run_jobs(const std::vector<Json>& specs, const JobStore& store, const RunOptions& o) {
  std::vector<JobRecord> records(specs.size());
  std::vector<std::size_t> todo;
  StudyProgress p;
  p.total = specs.size();
  double cost_left = 0.0;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    if (std::optional<JobRecord> r = store.find(specs[i])) {
      records[i] = std::move(*r);
      ++p.done;
      ++p.resumed;
    } else {
      if (std::optional<std::string> from = store.stale(specs[i])) {
        ++p.stale;
        p.stale_from = *from;
      }
      todo.push_back(i);
      cost_left += cost_of(specs[i]);
    }
  }
  // The longest first, so that the pool does not end on one long job.
  std::stable_sort(todo.begin(), todo.end(),
                   [&](std::size_t a, std::size_t b) { return cost_of(specs[a]) > cost_of(specs[b]); });
  const int threads = std::max(1, o.jobs > 0 ? o.jobs : static_cast<int>(std::thread::hardware_concurrency()));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mu;
  double cost_done = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  if (o.progress && (p.resumed > 0 || p.stale > 0)) o.progress(p);
  KeepGoing keep_going = [&] {
    if (stop.load()) return false;
    if (o.keep_going && !o.keep_going()) {
      stop = true;
      return false;
    }
    return true;
  };
  std::exception_ptr failure;
  auto worker = [&] {
    for (;;) {
      if (!keep_going()) return;
      const std::size_t k = next++;
      if (k >= todo.size()) return;
      const std::size_t i = todo[k];
      JobRecord r;
      try {
        r = run_and_record(specs[i], keep_going);
        store.save(r);
      } catch (const pipeline::Cancelled&) {
        stop = true;
        return;
      } catch (...) {  // the store cannot be written: stop everything
        std::lock_guard<std::mutex> lock(mu);
        if (!failure) failure = std::current_exception();
        stop = true;
        return;
      }
      std::lock_guard<std::mutex> lock(mu);
      cost_done += cost_of(specs[i]);
      ++p.done;
      p.last_id = id_of(specs[i]);
      p.last_failed = r.status == JobStatus::kFailed;
      p.last_status = to_string(r.status);
      if (p.last_failed) ++p.failed;
      p.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      p.remaining = cost_done > 0 ? p.elapsed * (cost_left - cost_done) / cost_done : 0.0;
      records[i] = std::move(r);
      if (o.progress) o.progress(p);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::min<int>(threads, static_cast<int>(std::max<std::size_t>(1, todo.size()))); ++t)
    pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  if (stop.load()) throw pipeline::Cancelled();
  return records;
}

}  // namespace rinskit::study
