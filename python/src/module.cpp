// rinskit._core: the library's stages for Python. Results cross as the library's own JSON
// (pipeline/json.hpp) or as numpy arrays in batches; the Python package (rinskit/__init__.py)
// turns the JSON into typed results. Bad input raises ValueError with the command line's
// message. Every call that can take long runs with the GIL released on a worker thread while
// the calling thread watches for signals (interruptible below): Ctrl-C raises KeyboardInterrupt.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rinskit/analysis/modulation.hpp"
#include "rinskit/calib/calibration.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_memory.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/nav_output.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "rinskit/pipeline/allan_run.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/log_alignment.hpp"
#include "rinskit/pipeline/log_navigation.hpp"
#include "rinskit/pipeline/record_request.hpp"
#include "rinskit/pipeline/run_request.hpp"
#include "rinskit/pipeline/observability_request.hpp"
#include "rinskit/pipeline/observability_run.hpp"
#include "rinskit/pipeline/voyage_observability.hpp"
#include "rinskit/pipeline/simulated_run.hpp"
#include "rinskit/rotation/turntable_motion.hpp"
#include "rinskit/study/job.hpp"
#include "rinskit/study/results.hpp"
#include "rinskit/study/runner.hpp"
#include "rinskit/study/study.hpp"
#include "rinskit/version.hpp"

namespace py = pybind11;
using namespace rinskit;
using pipeline::Json;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Json parse_json(const std::string& text, const char* what) {
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw io::InputError(what, 0, "", std::string("not valid JSON: ") + e.what());
  }
}

Array make_array(std::size_t rows, std::size_t cols) {
  if (cols == 1) return Array({static_cast<py::ssize_t>(rows)});
  return Array({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)});
}

// An (n, 3) array's rows, checked.
const double* rows3(const Array& a, const char* name, py::ssize_t* n) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw io::InputError("python", 0, name, "expected an array of shape (n, 3)");
  *n = a.shape(0);
  return a.data();
}

// ---- Records in memory ----
// A record from numpy arrays: t (n,), dtheta (n, 3), dv (n, 3) as float64, the site, the rate.
// The arrays are held (and read, never written) for the Record's life; the library reads them
// through io::MemoryImuLog exactly as it would read a .bin file of the same numbers.
Array record_array(const py::object& a, const char* name, int cols) {
  if (!py::isinstance<py::array>(a) && !py::isinstance<py::list>(a) && !py::isinstance<py::tuple>(a))
    throw io::InputError("Record", 0, name, "expected a numpy array");
  const py::array arr = py::array::ensure(a);
  if (!arr) throw io::InputError("Record", 0, name, "expected a numpy array");
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw io::InputError("Record", 0, name,
                         std::string("expected real numbers (float64), got dtype ") + py::str(arr.dtype()).cast<std::string>());
  const bool ok = cols == 1 ? arr.ndim() == 1 : (arr.ndim() == 2 && arr.shape(1) == cols);
  if (!ok) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < arr.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(arr.shape(i));
    shape += arr.ndim() == 1 ? ",)" : ")";
    throw io::InputError("Record", 0, name,
                         std::string("expected an array of shape ") + (cols == 1 ? "(n,)" : "(n, 3)") + ", got " + shape);
  }
  return Array::ensure(arr);
}

class Record {
 public:
  Record(const py::object& t, const py::object& dtheta, const py::object& dv, double lat, double lon, double h,
         std::optional<double> dt, std::optional<double> gravity, const std::string& name)
      : t_(record_array(t, "t", 1)), dtheta_(record_array(dtheta, "dtheta", 3)), dv_(record_array(dv, "dv", 3)) {
    if (dtheta_.shape(0) != t_.shape(0))
      throw io::InputError(name, 0, "dtheta", "expected as many rows as t has samples");
    if (dv_.shape(0) != t_.shape(0)) throw io::InputError(name, 0, "dv", "expected as many rows as t has samples");
    if (!std::isfinite(lat) || std::abs(lat) > 90.0 * units::deg)
      throw io::InputError(name, 0, "latitude", "must be within -90 deg .. 90 deg");
    if (!std::isfinite(lon)) throw io::InputError(name, 0, "longitude", "must be finite");
    if (!std::isfinite(h)) throw io::InputError(name, 0, "height", "must be finite");
    if (gravity && !(*gravity > 0 && std::isfinite(*gravity)))
      throw io::InputError(name, 0, "gravity", "must be > 0 m/s^2");
    io::ImuHeader hd;
    hd.site = earth::Geodetic{lat, lon, h};
    hd.gravity = gravity;
    io::ImuArrays a;
    a.n = t_.shape(0);
    a.t = t_.data();
    a.dtheta = dtheta_.data();
    a.dv = dv_.data();
    log_ = std::make_unique<io::MemoryImuLog>(a, hd, dt, name);
  }
  const io::MemoryImuLog& log() const { return *log_; }
  study::RecordSource source() const {
    const io::MemoryImuLog* log = log_.get();
    return {log->origin(), [log] { return log->open(); }};
  }
  Array t() const { return t_; }
  Array dtheta() const { return dtheta_; }
  Array dv() const { return dv_; }

 private:
  Array t_, dtheta_, dv_;
  std::unique_ptr<io::MemoryImuLog> log_;
};

rotation::Scheme scheme_of(const py::object& s) {
  if (py::isinstance<rotation::Scheme>(s)) return s.cast<rotation::Scheme>();
  return io::load_scheme(s.cast<std::string>());
}

// ---- Interruptible calls ----
// Run f(keep_going) on a worker thread with the GIL released. The calling thread wakes every
// 50 ms, takes the GIL and runs the signal handlers (PyErr_CheckSignals); when one raises (Ctrl-C:
// KeyboardInterrupt), keep_going turns false, the library stops at its next check (it throws
// pipeline::Cancelled, within ~0.1 s of work), and the handler's exception is raised here. The
// worker touches no Python object: f works on C++ values and on numpy buffers its caller holds.
template <class F>
auto interruptible(F&& f) {
  using R = std::invoke_result_t<F&, const study::KeepGoing&>;
  std::atomic<bool> stop{false};
  const study::KeepGoing keep_going = [&stop] { return !stop.load(std::memory_order_relaxed); };
  std::conditional_t<std::is_void_v<R>, bool, std::optional<R>> result{};
  std::exception_ptr error;
  bool done = false, interrupted = false;
  std::mutex mu;
  std::condition_variable cv;
  {
    py::gil_scoped_release nogil;
    std::thread worker([&] {
      try {
        if constexpr (std::is_void_v<R>)
          f(keep_going);
        else
          result.emplace(f(keep_going));
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mu);
      done = true;
      cv.notify_all();
    });
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mu);
        if (cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) break;
      }
      if (!interrupted) {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {  // the handler's exception is now set on this thread
          interrupted = true;
          stop = true;
        }
      }
    }
    worker.join();
  }
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
  if constexpr (!std::is_void_v<R>) return std::move(*result);
}

// Between the batches of a loop that holds the GIL now and then: raise a pending signal's exception.
void check_signals() {
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

// ---- streaming simulator and navigator, in batches ----
constexpr std::int64_t kChunk = std::int64_t{1} << 16;
// A run configuration (JSON) resolved, with a Scheme and an ErrorModel (or None) standing for
// the names it holds.
io::ResolvedRun resolved_run(const std::string& config_json, const py::object& scheme, const py::object& errors) {
  std::optional<rotation::Scheme> s;
  std::optional<imu::ImuErrorModel> e;
  if (!scheme.is_none()) {
    if (!py::isinstance<rotation::Scheme>(scheme)) throw io::InputError("config", 0, "scheme", "expected a Scheme");
    s = scheme.cast<rotation::Scheme>();
  }
  if (!errors.is_none()) {
    if (!py::isinstance<imu::ImuErrorModel>(errors))
      throw io::InputError("config", 0, "errors", "expected an ErrorModel");
    e = errors.cast<imu::ImuErrorModel>();
  }
  return io::resolve_run(pipeline::run_config_from_json(parse_json(config_json, "config"), "config"),
                         s ? &*s : nullptr, e ? &*e : nullptr);
}

class Simulator {
 public:
  Simulator(const std::string& config_json, const py::object& scheme, const py::object& errors)
      : run_(resolved_run(config_json, scheme, errors)),
        scenario_(run_.config.base, run_.scheme),
        sim_(scenario_, run_.errors, run_.simulator) {}
  double dt() const { return run_.simulator.dt; }
  std::int64_t samples() const { return run_.samples; }
  std::int64_t count() const { return sim_.count(); }
  /// The next n samples: t (n), dtheta (n,3), dv (n,3), inner (n), outer (n).
  py::dict next(std::int64_t n) {
    if (n < 0) throw io::InputError("python", 0, "n", "expected n >= 0");
    Batch& b = batch(n);
    double *pt = b.t.mutable_data(), *pa = b.dtheta.mutable_data(), *pv = b.dv.mutable_data(),
           *pi = b.inner.mutable_data(), *po = b.outer.mutable_data();
    // In chunks of 2^16 samples (tens of ms) with the GIL released, a pending Ctrl-C raised between them.
    for (std::int64_t k0 = 0; k0 < n; k0 += kChunk) {
      if (k0 > 0) check_signals();
      py::gil_scoped_release nogil;
      imu::ImuSample s;
      for (std::int64_t k = k0; k < std::min(n, k0 + kChunk); ++k) {
        sim_.next(&s);
        pt[k] = s.t;
        std::memcpy(pa + 3 * k, s.dtheta.data(), 3 * sizeof(double));
        std::memcpy(pv + 3 * k, s.dv.data(), 3 * sizeof(double));
        pi[k] = s.inner;
        po[k] = s.outer;
      }
    }
    py::dict d;
    // A batch shorter than the arrays (the last one of a run) gets views of their first rows.
    const auto rows = [&](const Array& a) -> py::object {
      if (b.n == n) return a;
      return a[py::slice(0, static_cast<py::ssize_t>(n), 1)];
    };
    d["t"] = rows(b.t);
    d["dtheta"] = rows(b.dtheta);
    d["dv"] = rows(b.dv);
    d["inner"] = rows(b.inner);
    d["outer"] = rows(b.outer);
    return d;
  }
  /// The truth at time t [s]: C_n_p, C_n_b, C_b_p (3x3), position, velocity.
  py::dict truth(double t) const {
    const imu::TruthState s = scenario_.at(t);
    py::dict d;
    auto m = [](const Mat3& M) {
      Array a = make_array(3, 3);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a.mutable_data()[3 * r + c] = M(r, c);
      return a;
    };
    d["C_n_p"] = m(s.C_n_p);
    d["C_n_b"] = m(s.C_n_b);
    d["C_b_p"] = m(s.C_b_p);
    d["lat"] = s.position.lat;
    d["lon"] = s.position.lon;
    d["h"] = s.position.h;
    d["v_n"] = std::vector<double>{s.v_n.x(), s.v_n.y(), s.v_n.z()};
    return d;
  }

 private:
  // The arrays of a batch. A batch whose arrays nobody but this pool references any more (the
  // caller dropped them, and no view of them exists) is filled again instead of allocating new
  // ones: fresh arrays for every batch cost fresh memory pages (glibc returns a freed batch
  // above its trim threshold to the kernel, and the next one faults its pages in again), which
  // made a batched loop from Python twice as slow as the same loop in C++ (docs/python.md).
  struct Batch {
    std::int64_t n = 0;
    Array t, dtheta, dv, inner, outer;
    bool unreferenced() const {
      return t.ref_count() == 1 && dtheta.ref_count() == 1 && dv.ref_count() == 1 && inner.ref_count() == 1 &&
             outer.ref_count() == 1;
    }
  };
  Batch& batch(std::int64_t n) {
    Batch* fit = nullptr;  // the smallest unreferenced batch that holds n rows
    for (Batch& b : pool_)
      if (b.n >= n && b.unreferenced() && (fit == nullptr || b.n < fit->n)) fit = &b;
    if (fit != nullptr) return *fit;
    // Two batches in flight cover `b = sim.next(n)` (the old batch is still bound while the
    // next is made); a caller who keeps every batch gets new arrays each time.
    if (pool_.size() >= 2) pool_.erase(pool_.begin());
    const auto rows = static_cast<std::size_t>(n);
    pool_.push_back(Batch{n, make_array(rows, 1), make_array(rows, 3), make_array(rows, 3), make_array(rows, 1),
                          make_array(rows, 1)});
    return pool_.back();
  }

  io::ResolvedRun run_;
  imu::RinsScenario scenario_;
  imu::ImuSimulator sim_;
  std::vector<Batch> pool_;
};

class Navigator {
 public:
  Navigator(const Array& C_n_p, double lat, double lon, double h, const std::vector<double>& v_n, double dt,
            int samples_per_update, const std::string& vertical) {
    if (C_n_p.ndim() != 2 || C_n_p.shape(0) != 3 || C_n_p.shape(1) != 3)
      throw io::InputError("python", 0, "C_n_p", "expected a 3x3 array");
    if (v_n.size() != 3) throw io::InputError("python", 0, "v_n", "expected 3 values");
    if (!(dt > 0)) throw io::InputError("python", 0, "dt", "must be > 0 s");
    nav::StrapdownOptions o;
    o.samples_per_update = samples_per_update;
    o.vertical = pipeline::parse_vertical_channel(vertical);
    std::string why;
    if (!o.is_valid(&why)) throw io::InputError("python", 0, "samples_per_update", why);
    Mat3 C;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) C(r, c) = C_n_p.data()[3 * r + c];
    nav::NavState s;
    s.q_n_p = m2q(C);
    s.pos = {lat, lon, h};
    s.v_n = Vec3(v_n[0], v_n[1], v_n[2]);
    sd_ = std::make_unique<nav::Strapdown>(s, dt, o);
  }
  /// Integrate a batch. Returns the number of updates completed.
  std::int64_t push(const Array& dtheta, const Array& dv) {
    py::ssize_t n = 0, m = 0;
    const double* a = rows3(dtheta, "dtheta", &n);
    const double* b = rows3(dv, "dv", &m);
    if (n != m) throw io::InputError("python", 0, "dv", "dtheta and dv must have the same number of rows");
    std::int64_t updates = 0;
    for (py::ssize_t k0 = 0; k0 < n; k0 += kChunk) {  // as Simulator::next: Ctrl-C between chunks
      if (k0 > 0) check_signals();
      py::gil_scoped_release nogil;
      for (py::ssize_t k = k0; k < std::min<py::ssize_t>(n, k0 + kChunk); ++k)
        updates += sd_->push(Eigen::Map<const Vec3>(a + 3 * k), Eigen::Map<const Vec3>(b + 3 * k)) ? 1 : 0;
    }
    return updates;
  }
  py::dict state() const {
    const nav::NavState& s = sd_->state();
    py::dict d;
    d["index"] = s.index;
    d["lat"] = s.pos.lat;
    d["lon"] = s.pos.lon;
    d["h"] = s.pos.h;
    d["v_n"] = std::vector<double>{s.v_n.x(), s.v_n.y(), s.v_n.z()};
    d["q_n_p"] = std::vector<double>{s.q_n_p.w(), s.q_n_p.x(), s.q_n_p.y(), s.q_n_p.z()};
    return d;
  }

 private:
  std::unique_ptr<nav::Strapdown> sd_;
};

std::vector<std::string> texts(const std::vector<Json>& v) {
  std::vector<std::string> out;
  for (const auto& j : v) out.push_back(j.dump());
  return out;
}
std::vector<Json> jsons(const std::vector<std::string>& v) {
  std::vector<Json> out;
  for (const auto& t : v) out.push_back(parse_json(t, "spec"));
  return out;
}

study::JobRecord record_from(const std::string& text) {
  const Json j = parse_json(text, "record");
  study::JobRecord r;
  r.spec = j.at("spec");
  if (j.contains("result") && !j["result"].is_null()) r.result = j["result"];
  r.error = j.value("error", std::string());
  const std::string status = j.value("status", std::string(r.result ? "done" : "failed"));
  r.status = status == "done" ? study::JobStatus::kDone
             : status == "unavailable" ? study::JobStatus::kUnavailable
                                       : study::JobStatus::kFailed;
  r.wall_time = j.value("wall_time_s", 0.0);
  return r;
}
std::string record_text(const study::JobRecord& r) {
  Json j = {{"spec", r.spec}, {"result", r.result ? *r.result : Json(nullptr)}, {"error", r.error},
            {"status", study::to_string(r.status)}, {"wall_time_s", r.wall_time}};
  return j.dump();
}

py::dict columns(const char* const* names, std::vector<double>* cols, int n) {
  py::dict s;
  for (int i = 0; i < n; ++i)
    s[names[i]] = py::array_t<double>(static_cast<py::ssize_t>(cols[i].size()), cols[i].data());
  return s;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "rinskit's C++ stages (use the rinskit package, which wraps these with units and typed results).\n\n"
      "Long calls release the GIL and stop on Ctrl-C with KeyboardInterrupt; bad input raises ValueError.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const study::JobUnavailable& e) {
      PyErr_SetString(PyExc_NotImplementedError, e.what());
    } catch (const pipeline::Cancelled& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    } catch (const io::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const calib::CalibrationError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const io::QuantityError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const rotation::SchemeError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  {
    py::dict schemas;  // every JSON document's schema id by name (io/documents.hpp)
    for (const io::DocumentSchema& d : io::document_schemas()) schemas[d.name] = io::schema_id(d);
    m.attr("schemas") = schemas;
  }
  m.attr("__version__") = rinskit::kVersion;

  // Units: a quantity with its unit, to SI.
  m.def("quantity", [](const std::string& text, const std::string& dimension) {
    static const std::vector<std::pair<std::string, io::Dimension>> dims = {
        {"angle", io::Dimension::kAngle},       {"angular_rate", io::Dimension::kAngularRate},
        {"angular_acceleration", io::Dimension::kAngularAcceleration},
        {"time", io::Dimension::kTime},         {"length", io::Dimension::kLength},
        {"velocity", io::Dimension::kVelocity}, {"acceleration", io::Dimension::kAcceleration},
        {"ratio", io::Dimension::kRatio},       {"frequency", io::Dimension::kFrequency},
        {"rate_random_walk", io::Dimension::kRateRandomWalk},
        {"accel_random_walk", io::Dimension::kAccelRandomWalk},
        {"ratio_random_walk", io::Dimension::kRatioRandomWalk},
        {"angle_random_walk", io::Dimension::kAngleRandomWalk},
        {"velocity_random_walk", io::Dimension::kVelocityRandomWalk}};
    for (const auto& [n, d] : dims)
      if (n == dimension) return io::parse_quantity(text, d);
    throw io::InputError("python", 0, "dimension", "expected angle, angular_rate, angular_acceleration, time, length, velocity, "
                                                   "acceleration, ratio, frequency, rate_random_walk, accel_random_walk, "
                                                   "ratio_random_walk, angle_random_walk or velocity_random_walk");
  }, py::arg("text"), py::arg("dimension"),
     "A quantity with its unit (\"10 deg/s\") in SI; dimension: angle, angular_rate, angular_acceleration, time, "
     "length, velocity, acceleration, ratio, frequency, rate_random_walk, accel_random_walk, ratio_random_walk, "
     "angle_random_walk (\"deg/sqrt(h)\") or velocity_random_walk (\"ug/sqrt(Hz)\"). "
     "ValueError for a missing or wrong unit.");

  // Schemes and error models.
  py::class_<rotation::Scheme>(m, "Scheme", "A rotation scheme (docs/scheme-file.md): its steps and timing.")
      .def_readonly("name", &rotation::Scheme::name, "The scheme's name.")
      .def_readonly("description", &rotation::Scheme::description, "Its description.")
      .def_property_readonly("sequences", [](const rotation::Scheme& s) { return s.steps.size(); },
                             "The number of rotation sequences (steps).")
      .def_property_readonly("period", [](const rotation::Scheme& s) { return rotation::TurntableMotion(s).period(); },
                             "One period of the scheme [s].")
      .def("__repr__", [](const rotation::Scheme& s) { return "<rinskit.Scheme " + s.name + ">"; });
  py::class_<imu::ImuErrorModel>(m, "ErrorModel", "An IMU error model (docs/error-model.md): what a simulation applies.")
      .def_readonly("name", &imu::ImuErrorModel::name, "The model's name.")
      .def("__repr__", [](const imu::ImuErrorModel& e) { return "<rinskit.ErrorModel " + e.name + ">"; });
  m.def("builtin_schemes", &io::builtin_scheme_names, "The names of the built-in schemes.");
  m.def("builtin_error_models", &io::builtin_error_model_names, "The names of the built-in error models.");
  m.def("load_scheme", &io::load_scheme, py::arg("name_or_path"), "A built-in scheme by name, or a scheme file.");
  m.def("parse_scheme", &io::parse_scheme, py::arg("text"), py::arg("origin") = "<python>",
        "A scheme from its TOML text; origin names it in messages.");
  m.def("scheme_text", &io::scheme_text, py::arg("name_or_path"), "The TOML text of a built-in scheme or file.");
  m.def("load_error_model", &io::load_error_model, py::arg("name_or_path"),
        "A built-in error model by name, or an error-model file.");
  m.def("parse_error_model", &io::parse_error_model, py::arg("text"), py::arg("origin") = "<python>",
        "An error model from its TOML text; origin names it in messages.");
  m.def("with_timing", [](const py::object& scheme, std::optional<double> dwell_s, std::optional<double> turn_rate,
                          std::optional<double> turn_acceleration) {
    rotation::TimingOverride t;
    t.dwell = dwell_s;
    t.rate = turn_rate;
    t.acceleration = turn_acceleration;
    rotation::Scheme s = rotation::with_timing(scheme_of(scheme), t);
    rotation::validate(s);
    rotation::TurntableMotion check(s);
    return s;
  }, py::arg("scheme"), py::arg("dwell_s") = py::none(), py::arg("turn_rate_rad_s") = py::none(),
     py::arg("turn_acceleration_rad_s2") = py::none(),
     "The scheme with every step's dwell [s], rate [rad/s] or acceleration [rad/s^2] replaced.");
  m.def("check_error_model", [](const std::string& n) { io::load_error_model(n); }, py::arg("name_or_path"),
        "Raise ValueError unless the error model loads.");

  // Analyses.
  m.def("analyze", [](const py::object& scheme) {
    const rotation::Scheme s = scheme_of(scheme);
    return interruptible([&](const study::KeepGoing&) {
      return pipeline::modulation_json(analysis::analyze_modulation(s), s).dump();
    });
  }, py::arg("scheme"), "The modulation analysis of a scheme (Scheme or name/file) as JSON text.");
  m.def("observability", [](const py::object& scheme, const std::string& request) {
    // The observability request (pipeline/observability_request.hpp), the scheme an object
    // (or a name or file) standing for its "scheme" key.
    pipeline::RequestObjects objects;
    objects.scheme = scheme_of(scheme);
    const pipeline::ObservabilityRequest q =
        pipeline::observability_request(parse_json(request, "request"), "python", {}, &objects);
    return interruptible([&](const study::KeepGoing& keep_going) {
      return pipeline::observability_document(q, keep_going).dump();
    });
  }, py::arg("scheme"), py::arg("request"),
     "SOM ranks, spectrum and covariance analysis of a scheme (Scheme or name/file) for an observability request "
     "(its JSON form, docs/observability.md), as JSON text; with a trajectory in the request, the voyage's "
     "analysis (rinskit.voyage-observability/1). GIL released.");
  m.def("misalignment", [](const py::object& scheme, const Array& E, const std::vector<double>& bias, double duration,
                           double interval) {
    if (E.ndim() != 2 || E.shape(0) != 3 || E.shape(1) != 3) throw io::InputError("python", 0, "E", "expected 3x3");
    if (bias.size() != 3) throw io::InputError("python", 0, "bias", "expected 3 values");
    analysis::MisalignmentOptions o;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) o.E(r, c) = E.data()[3 * r + c];
    o.bias_p = Vec3(bias[0], bias[1], bias[2]);
    o.duration = duration;
    o.interval = interval;
    if (!(interval > 0) || !(duration >= 0) || duration / interval > 5e7)
      throw io::InputError("python", 0, "interval", "expected interval > 0, duration >= 0, at most 5e7 points");
    const rotation::Scheme s = scheme_of(scheme);
    const auto series = interruptible(
        [&](const study::KeepGoing&) { return analysis::misalignment_series(rotation::TurntableMotion(s), o); });
    Array t = make_array(series.size(), 1), phi = make_array(series.size(), 3);
    for (std::size_t k = 0; k < series.size(); ++k) {
      t.mutable_data()[k] = series[k].t;
      std::memcpy(phi.mutable_data() + 3 * k, series[k].phi_n.data(), 3 * sizeof(double));
    }
    return py::make_tuple(t, phi);
  }, py::arg("scheme"), py::arg("E"), py::arg("bias") = std::vector<double>{0, 0, 0}, py::arg("duration_s") = 3600.0,
     py::arg("interval_s") = 1.0, "phi(t) [rad] of a gyro matrix E and bias [rad/s] over the scheme: (t (n,), phi (n, 3)).");

  // Records in memory.
  py::class_<Record>(m, "Record",
                     "An IMU record from numpy arrays (t (n,) [s], dtheta (n, 3) [rad], dv (n, 3) [m/s], float64), "
                     "read exactly as a .bin file of the same numbers: dt from the rate or t[1] - t[0], t0 = t[0] - dt.")
      .def(py::init<const py::object&, const py::object&, const py::object&, double, double, double,
                    std::optional<double>, std::optional<double>, const std::string&>(),
           py::arg("t"), py::arg("dtheta"), py::arg("dv"), py::arg("latitude_rad"), py::arg("longitude_rad"),
           py::arg("height_m"), py::arg("dt_s") = py::none(), py::arg("gravity_m_s2") = py::none(),
           py::arg("name") = "arrays",
           "Check the arrays (shape, dtype, finite, time stamps against the rate) and hold them.")
      .def_property_readonly("t", &Record::t, "Time stamps [s], (n,).")
      .def_property_readonly("dtheta", &Record::dtheta, "Angle increments [rad], (n, 3).")
      .def_property_readonly("dv", &Record::dv, "Velocity increments [m/s], (n, 3).")
      .def_property_readonly("dt", [](const Record& r) { return r.log().header().dt; }, "Sampling interval [s].")
      .def_property_readonly("t0", [](const Record& r) { return r.log().header().t0; },
                             "Start of the first sample's interval [s].")
      .def_property_readonly("name", [](const Record& r) { return r.log().origin(); }, "The record's name.")
      .def("__len__", [](const Record& r) { return r.log().size(); })
      .def("__repr__", [](const Record& r) {
        return "<rinskit.Record " + r.log().origin() + ": " + std::to_string(r.log().size()) + " samples>";
      });

  // Simulation and navigation in batches.
  py::class_<Simulator>(m, "Simulator", "A streaming IMU simulator of a run configuration (JSON).")
      .def(py::init<const std::string&, const py::object&, const py::object&>(), py::arg("config_json"),
           py::arg("scheme") = py::none(), py::arg("errors") = py::none(),
           "The simulator of a run configuration; a Scheme or ErrorModel given stands for the one it names.")
      .def_property_readonly("dt", &Simulator::dt, "Sampling interval [s].")
      .def_property_readonly("samples", &Simulator::samples, "Samples in the run.")
      .def_property_readonly("count", &Simulator::count, "Samples made so far.")
      .def("next", &Simulator::next, py::arg("n"),
           "The next n samples (GIL released): dict of t (n), dtheta (n, 3), dv (n, 3), inner (n), outer (n).")
      .def("truth", &Simulator::truth, py::arg("t"), "The truth at time t [s].");
  py::class_<Navigator>(m, "Navigator", "A strapdown navigator fed in batches of increments.")
      .def(py::init<const Array&, double, double, double, const std::vector<double>&, double, int, const std::string&>(),
           py::arg("C_n_p"), py::arg("lat"), py::arg("lon"), py::arg("h"), py::arg("v_n"), py::arg("dt"),
           py::arg("samples_per_update") = 2, py::arg("vertical") = "hold",
           "Start from attitude C_n_p (3x3), position (rad, rad, m), velocity ENU [m/s], at interval dt [s].")
      .def("push", &Navigator::push, py::arg("dtheta"), py::arg("dv"),
           "Integrate a batch of (n, 3) increments (GIL released); returns the updates completed.")
      .def("state", &Navigator::state, "The navigator's state: index, lat, lon, h, v_n, q_n_p.");

  // Pipelines.
  // The run request (pipeline/run_request.hpp) with a Scheme or an ErrorModel standing for the
  // one the run names.
  auto run_request_of = [](const std::string& request_json, const py::object& scheme, const py::object& errors) {
    pipeline::RequestObjects objects;
    if (!scheme.is_none()) {
      if (!py::isinstance<rotation::Scheme>(scheme)) throw io::InputError("python", 0, "scheme", "expected a Scheme");
      objects.scheme = scheme.cast<rotation::Scheme>();
    }
    if (!errors.is_none()) {
      if (!py::isinstance<imu::ImuErrorModel>(errors))
        throw io::InputError("python", 0, "errors", "expected an ErrorModel");
      objects.errors = errors.cast<imu::ImuErrorModel>();
    }
    return pipeline::run_request(parse_json(request_json, "request"), "python", {}, &objects);
  };
  m.def("run_simulation", [run_request_of](const std::string& request_json, const py::object& scheme,
                                           const py::object& errors) {
    const pipeline::RunRequest q = run_request_of(request_json, scheme, errors);
    std::vector<double> cols[10];
    const pipeline::SimulatedRunResult r = interruptible([&](const study::KeepGoing& keep_going) {
      return pipeline::run_request_simulation(q, [&](const pipeline::NavEpoch& e) {
        const double v[10] = {e.t, e.dpos_enu.x(), e.dpos_enu.y(), e.dpos_enu.z(), e.dv_n.x(), e.dv_n.y(), e.dv_n.z(),
                              e.phi.x(), e.phi.y(), e.phi.z()};
        for (int i = 0; i < 10; ++i) cols[i].push_back(v[i]);
      }, [&](std::int64_t, std::int64_t) { return keep_going(); });
    });
    static const char* names[10] = {"t_s", "dE_m", "dN_m", "dU_m", "dvE_mps", "dvN_mps", "dvU_mps",
                                    "phiE_rad", "phiN_rad", "phiU_rad"};
    pipeline::Json j = pipeline::simulated_run_json(q.run, r);
    if (!q.notes.empty()) j["notes"] = q.notes;
    return py::make_tuple(j.dump(), columns(names, cols, 10));
  }, py::arg("request_json"), py::arg("scheme") = py::none(), py::arg("errors") = py::none(),
     "`rinskit run`: the run request's JSON form (pipeline/run_request.hpp: \"run\", \"options\") in, (summary "
     "JSON text, series of numpy arrays) out; a Scheme or ErrorModel stands for the one the run names. "
     "Interruptible.");
  m.def("run_monte_carlo", [run_request_of](const std::string& request_json, const std::vector<std::uint64_t>& seeds,
                               const py::object& scheme, const py::object& errors) {
    const pipeline::RunRequest q = run_request_of(request_json, scheme, errors);
    const std::vector<pipeline::SimulatedRunResult> r = interruptible([&](const study::KeepGoing& keep_going) {
      return pipeline::run_request_simulation_seeds(q, seeds, {},
                                                    [&](std::int64_t, std::int64_t) { return keep_going(); });
    });
    pipeline::Json j = pipeline::run_monte_carlo_json(q.run, seeds, r);
    if (!q.notes.empty()) j["notes"] = q.notes;
    return j.dump();
  }, py::arg("request_json"), py::arg("seeds"), py::arg("scheme") = py::none(), py::arg("errors") = py::none(),
     "`rinskit run --monte-carlo`: the run request's JSON form and the seeds in, the rinskit.run-monte-carlo "
     "document (JSON text) out; the seeds run side by side on one truth, each bit for bit its own run. "
     "Interruptible.");
  // The record pipelines (pipeline/record_request.hpp): the request's JSON form in, its
  // document out; a Record or a Scheme object stands for "record" or "scheme".
  auto record_objects = [](const py::object& record, const py::object& scheme) {
    pipeline::RequestObjects o;
    if (!record.is_none()) {
      if (!py::isinstance<Record>(record)) throw io::InputError("python", 0, "record", "expected a Record");
      const study::RecordSource src = record.cast<const Record&>().source();
      o.record_name = src.name;
      o.open_record = src.open;
    }
    if (!scheme.is_none()) {
      if (!py::isinstance<rotation::Scheme>(scheme)) throw io::InputError("python", 0, "scheme", "expected a Scheme");
      o.scheme = scheme.cast<rotation::Scheme>();
    }
    return o;
  };
  m.def("align_request", [record_objects](const std::string& request, const py::object& record,
                                          const py::object& scheme) {
    const pipeline::RequestObjects objects = record_objects(record, scheme);
    const pipeline::AlignmentRequest q =
        pipeline::alignment_request(parse_json(request, "request"), "python", {}, &objects);
    return interruptible([&](const study::KeepGoing& keep_going) {
      return pipeline::alignment_document(
                 q, pipeline::run_alignment(q, [&](std::int64_t, std::int64_t) { return keep_going(); }))
          .dump();
    });
  }, py::arg("request_json"), py::arg("record") = py::none(), py::arg("scheme") = py::none(),
     "`rinskit align --json`: the alignment request's JSON form (pipeline/record_request.hpp) in, the "
     "rinskit.alignment document out (JSON text); a Record or Scheme stands for \"record\" or \"scheme\". "
     "Interruptible.");
  m.def("navigate_request", [record_objects](const std::string& request, const py::object& record,
                                             const py::object& scheme) {
    const pipeline::RequestObjects objects = record_objects(record, scheme);
    const pipeline::NavigationRequest q =
        pipeline::navigation_request(parse_json(request, "request"), "python", {}, &objects);
    constexpr int kCols = 19;
    std::vector<double> cols[kCols];
    bool with_sigma = false;
    const auto r = interruptible([&](const study::KeepGoing& keep_going) {
      return pipeline::run_navigation(q,
                                      [&](const pipeline::NavEpoch& e) {
                                        const Vec3 a = m2a(e.C_n_b());
                                        const double v[10] = {e.t,      e.state.pos.lat, e.state.pos.lon,
                                                              e.state.pos.h, e.state.v_n.x(), e.state.v_n.y(),
                                                              e.state.v_n.z(), a.x(), a.y(), a.z()};
                                        for (int i = 0; i < 10; ++i) cols[i].push_back(v[i]);
                                        if (e.sigma) {
                                          with_sigma = true;
                                          // φ, δv, then position ENU: stored position first.
                                          for (int i = 0; i < 3; ++i) cols[10 + i].push_back((*e.sigma)(6 + i));
                                          for (int i = 0; i < 3; ++i) cols[13 + i].push_back((*e.sigma)(3 + i));
                                          for (int i = 0; i < 3; ++i) cols[16 + i].push_back((*e.sigma)(i));
                                        }
                                      },
                                      [&](std::int64_t, std::int64_t) { return keep_going(); });
    });
    static const char* names[kCols] = {"t_s", "lat_rad", "lon_rad", "h_m", "vE_mps", "vN_mps", "vU_mps",
                                       "pitch_rad", "roll_rad", "yaw_rad", "sigma_E_m", "sigma_N_m", "sigma_U_m",
                                       "sigma_vE_mps", "sigma_vN_mps", "sigma_vU_mps", "sigma_phiE_rad",
                                       "sigma_phiN_rad", "sigma_phiU_rad"};
    return py::make_tuple(pipeline::navigation_document(q, r).dump(), columns(names, cols, with_sigma ? kCols : 10));
  }, py::arg("request_json"), py::arg("record") = py::none(), py::arg("scheme") = py::none(),
     "`rinskit navigate`: the navigation request's JSON form (pipeline/record_request.hpp) in, (the "
     "rinskit.navigation document as JSON text, series of numpy arrays) out; a Record or Scheme stands for "
     "\"record\" or \"scheme\". Interruptible.");

  // Allan deviation (pipeline/allan_run.hpp): the result's JSON text, parsed by rinskit.allan.
  auto allan_request = [](const std::string& kind, int ppd, double start, double length, double confidence,
                          double rest_threshold, bool rest_only) {
    pipeline::AllanRequest r;
    if (!noise::parse_kind(kind, &r.allan.kind))
      throw io::InputError("python", 0, "kind", "expected overlapping, modified or hadamard, got '" + kind + "'");
    r.allan.points_per_decade = ppd;
    r.start = start;
    r.length = length;
    r.allan.confidence = confidence;
    r.rest_threshold = rest_threshold;
    r.rest_only = rest_only;
    return r;
  };
  m.def("allan_log", [allan_request](const std::string& path, const std::string& kind, int ppd, double start,
                                     double length, double confidence, double rest_threshold, bool rest_only) {
    const pipeline::AllanRequest r = allan_request(kind, ppd, start, length, confidence, rest_threshold, rest_only);
    py::gil_scoped_release nogil;
    return pipeline::allan_json(pipeline::analyse_allan_log(path, r)).dump();
  }, py::arg("path"), py::arg("kind") = "overlapping", py::arg("points_per_decade") = 10, py::arg("start_s") = 0.0,
     py::arg("length_s") = 0.0, py::arg("confidence") = 0.683, py::arg("rest_threshold_rad_s") = 1.0 * units::deg,
     py::arg("rest_only") = false);
  m.def("allan_arrays", [allan_request](const Array& dtheta, const Array& dv, double dt, const std::string& kind,
                                        int ppd, double start, double length, double confidence,
                                        double rest_threshold, bool rest_only) {
    py::ssize_t n = 0, n2 = 0;
    const double* a = rows3(dtheta, "dtheta", &n);
    const double* b = rows3(dv, "dv", &n2);
    if (n != n2) throw io::InputError("python", 0, "dv", "dtheta and dv must have the same number of rows");
    const pipeline::AllanRequest r = allan_request(kind, ppd, start, length, confidence, rest_threshold, rest_only);
    // The arrays stay referenced by the caller's frame while the GIL is released.
    class Rows : public imu::SampleSource {
     public:
      Rows(const double* a, const double* b, py::ssize_t n, double dt) : a_(a), b_(b), n_(n), dt_(dt) {}
      bool next(imu::ImuSample& s) override {
        if (k_ >= n_) return false;
        s.index = k_ + 1;
        s.t = static_cast<double>(k_ + 1) * dt_;
        s.dtheta = Vec3(a_[3 * k_], a_[3 * k_ + 1], a_[3 * k_ + 2]);
        s.dv = Vec3(b_[3 * k_], b_[3 * k_ + 1], b_[3 * k_ + 2]);
        ++k_;
        return true;
      }

     private:
      const double *a_, *b_;
      py::ssize_t n_, k_ = 0;
      double dt_;
    } rows(a, b, n, dt);
    py::gil_scoped_release nogil;
    return pipeline::allan_json(pipeline::analyse_allan(rows, dt, r, "arrays")).dump();
  }, py::arg("dtheta"), py::arg("dv"), py::arg("dt"), py::arg("kind") = "overlapping", py::arg("points_per_decade") = 10,
     py::arg("start_s") = 0.0, py::arg("length_s") = 0.0, py::arg("confidence") = 0.683,
     py::arg("rest_threshold_rad_s") = 1.0 * units::deg, py::arg("rest_only") = false);

  // Studies.
  m.def("job_types", &study::job_types, "The job types run_job knows.");
  m.def("run_job", [](const std::string& spec) {
    const Json j = parse_json(spec, "spec");
    return interruptible([&](const study::KeepGoing& keep_going) { return study::run_job(j, keep_going).dump(); });
  }, py::arg("spec_json"), "Run one study job spec (JSON text in, JSON text out). Interruptible.");
  m.def("run_job_with", [](const std::string& spec, const py::object& scheme, const py::object& errors,
                           const py::object& record) {
    const Json j = parse_json(spec, "spec");
    study::JobInputs in;
    if (!scheme.is_none()) {
      if (!py::isinstance<rotation::Scheme>(scheme)) throw io::InputError("python", 0, "scheme", "expected a Scheme");
      in.scheme = scheme.cast<rotation::Scheme>();
    }
    if (!errors.is_none()) {
      if (!py::isinstance<imu::ImuErrorModel>(errors))
        throw io::InputError("python", 0, "errors", "expected an ErrorModel");
      in.errors = errors.cast<imu::ImuErrorModel>();
    }
    if (!record.is_none()) {
      if (!py::isinstance<Record>(record)) throw io::InputError("python", 0, "record", "expected a Record");
      in.record = record.cast<const Record&>().source();
    }
    return interruptible(
        [&](const study::KeepGoing& keep_going) { return study::run_job_with(j, in, keep_going).dump(); });
  }, py::arg("spec_json"), py::arg("scheme") = py::none(), py::arg("errors") = py::none(),
     py::arg("record") = py::none(),
     "run_job with a Scheme, an ErrorModel or a Record standing for the spec's \"scheme\", \"errors\", \"record\".");
  m.def("run_and_record", [](const std::string& spec) {
    const Json j = parse_json(spec, "spec");
    return interruptible(
        [&](const study::KeepGoing& keep_going) { return record_text(study::run_and_record(j, keep_going)); });
  }, py::arg("spec_json"), "Run one spec and return its record (spec, result or error, wall time) as JSON text.");
  m.def("builtin_studies", &study::StudyConfig::builtin_names, "The names of the built-in studies.");
  m.def("plan_study", [](const std::string& study, bool quick) {
    const study::StudyConfig c = study::load_study(study);
    return py::make_tuple(c.name, texts(study::plan_study(c, quick)), study::study_json(c, quick).dump());
  }, py::arg("study"), py::arg("quick") = false, "A study's (name, job specs as JSON texts, study JSON text).");
  m.def("open_store", [](const std::string& out) { study::JobStore s(out); }, py::arg("out"),
        "Create (or check) a study's output folder.");
  m.def("pending_jobs", [](const std::vector<std::string>& specs, const std::string& out) {
    return texts(study::pending_jobs(jsons(specs), study::JobStore(out)));
  }, py::arg("specs"), py::arg("out"), "The specs that have no saved record in out.");
  m.def("save_record", [](const std::string& out, const std::string& record) {
    study::JobStore(out).save(record_from(record));
  }, py::arg("out"), py::arg("record_json"), "Save a job record into out.");
  m.def("run_jobs", [](const std::vector<std::string>& specs, const std::string& out, int jobs) {
    const std::vector<Json> s = jsons(specs);
    study::JobStore store(out);
    interruptible([&](const study::KeepGoing& keep_going) {
      study::RunOptions o;
      o.jobs = jobs;
      o.keep_going = keep_going;
      study::run_jobs(s, store, o);
    });
  }, py::arg("specs"), py::arg("out"), py::arg("jobs") = 0,
     "Run every spec without a saved record on `jobs` threads (0: all cores). Interruptible.");
  m.def("write_results", [](const std::string& study, bool quick, const std::vector<std::string>& specs,
                            const std::string& out) {
    const study::StudyConfig c = study::load_study(study);
    study::JobStore store(out);
    const std::vector<Json> s = jsons(specs);
    return interruptible([&](const study::KeepGoing&) {
      return study::write_results(c, quick, study::load_records(s, store), store).dump();
    });
  }, py::arg("study"), py::arg("quick"), py::arg("specs"), py::arg("out"),
     "Write a study's results.json from its saved records and return it as JSON text.");
}
