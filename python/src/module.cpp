// rinskit._core: the library's stages for Python. Results cross as the library's own JSON
// (pipeline/json.hpp) or as numpy arrays in batches; the Python package (rinskit/__init__.py)
// turns the JSON into dicts. Bad input raises ValueError with the command line's message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rinskit/analysis/modulation.hpp"
#include "rinskit/calib/calibration.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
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
#include "rinskit/pipeline/observability_run.hpp"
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

py::dict series_to_numpy(const Json& series) {
  py::dict d;
  for (const auto& [k, v] : series.items()) {
    Array a = make_array(v.size(), 1);
    double* p = a.mutable_data();
    for (std::size_t i = 0; i < v.size(); ++i) p[i] = v[i].is_number() ? v[i].get<double>() : NAN;
    d[py::str(k)] = a;
  }
  return d;
}

rotation::Scheme scheme_of(const py::object& s) {
  if (py::isinstance<rotation::Scheme>(s)) return s.cast<rotation::Scheme>();
  return io::load_scheme(s.cast<std::string>());
}

// ---- streaming simulator and navigator, in batches ----
class Simulator {
 public:
  explicit Simulator(const std::string& config_json)
      : run_(io::resolve_run(pipeline::run_config_from_json(parse_json(config_json, "config"), "config"))),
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
    {
      py::gil_scoped_release nogil;
      imu::ImuSample s;
      for (std::int64_t k = 0; k < n; ++k) {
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
    py::gil_scoped_release nogil;
    for (py::ssize_t k = 0; k < n; ++k)
      updates += sd_->push(Eigen::Map<const Vec3>(a + 3 * k), Eigen::Map<const Vec3>(b + 3 * k)) ? 1 : 0;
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

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "rinskit's C++ stages (use the rinskit package, which wraps these)";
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
        {"ratio", io::Dimension::kRatio},       {"frequency", io::Dimension::kFrequency}};
    for (const auto& [n, d] : dims)
      if (n == dimension) return io::parse_quantity(text, d);
    throw io::InputError("python", 0, "dimension", "expected angle, angular_rate, angular_acceleration, time, length, velocity, "
                                                   "acceleration, ratio or frequency");
  }, py::arg("text"), py::arg("dimension"));

  // Schemes.
  py::class_<rotation::Scheme>(m, "Scheme")
      .def_readonly("name", &rotation::Scheme::name)
      .def_readonly("description", &rotation::Scheme::description)
      .def_property_readonly("sequences", [](const rotation::Scheme& s) { return s.steps.size(); })
      .def_property_readonly("period", [](const rotation::Scheme& s) { return rotation::TurntableMotion(s).period(); })
      .def("__repr__", [](const rotation::Scheme& s) { return "<rinskit.Scheme " + s.name + ">"; });
  m.def("builtin_schemes", &io::builtin_scheme_names);
  m.def("builtin_error_models", &io::builtin_error_model_names);
  m.def("load_scheme", &io::load_scheme, py::arg("name_or_path"));
  m.def("parse_scheme", &io::parse_scheme, py::arg("text"), py::arg("origin") = "<python>");
  m.def("scheme_text", &io::scheme_text, py::arg("name_or_path"));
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
     py::arg("turn_acceleration_rad_s2") = py::none());
  m.def("check_error_model", [](const std::string& n) { io::load_error_model(n); }, py::arg("name_or_path"));

  // Analyses.
  m.def("analyze", [](const py::object& scheme) {
    const rotation::Scheme s = scheme_of(scheme);
    return pipeline::modulation_json(analysis::analyze_modulation(s), s).dump();
  }, py::arg("scheme"));
  m.def("observability", [](const py::object& scheme, double latitude, double height, std::optional<double> gravity,
                            std::optional<std::string> start, int sequences, bool covariance, bool series) {
    pipeline::ObservabilitySettings c;
    c.site.latitude = latitude;
    c.site.height = height;
    c.site.gravity = gravity;
    if (start) {
      Mat3 C;
      if (!rotation::attitude_from_axes(*start, &C))
        throw io::InputError("python", 0, "start", "expected the directions of IMU x, y, z, e.g. N,E,D");
      c.site.C_n_p0 = C;
    }
    if (sequences < 0) throw io::InputError("python", 0, "sequences", "expected >= 0");
    c.site.sequences = sequences;
    c.covariance = covariance;
    const rotation::Scheme s = scheme_of(scheme);
    return pipeline::observability_json(c, pipeline::observe_scheme(s, c, s.name), series).dump();
  }, py::arg("scheme"), py::arg("latitude_rad"), py::arg("height_m") = 0.0, py::arg("gravity") = py::none(),
     py::arg("start") = py::none(), py::arg("sequences") = 0, py::arg("covariance") = true, py::arg("series") = false);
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
    const auto series = analysis::misalignment_series(rotation::TurntableMotion(scheme_of(scheme)), o);
    Array t = make_array(series.size(), 1), phi = make_array(series.size(), 3);
    for (std::size_t k = 0; k < series.size(); ++k) {
      t.mutable_data()[k] = series[k].t;
      std::memcpy(phi.mutable_data() + 3 * k, series[k].phi_n.data(), 3 * sizeof(double));
    }
    return py::make_tuple(t, phi);
  }, py::arg("scheme"), py::arg("E"), py::arg("bias") = std::vector<double>{0, 0, 0}, py::arg("duration_s") = 3600.0,
     py::arg("interval_s") = 1.0);

  // Simulation and navigation in batches.
  py::class_<Simulator>(m, "Simulator")
      .def(py::init<const std::string&>(), py::arg("config_json"))
      .def_property_readonly("dt", &Simulator::dt)
      .def_property_readonly("samples", &Simulator::samples)
      .def_property_readonly("count", &Simulator::count)
      .def("next", &Simulator::next, py::arg("n"))
      .def("truth", &Simulator::truth, py::arg("t"));
  py::class_<Navigator>(m, "Navigator")
      .def(py::init<const Array&, double, double, double, const std::vector<double>&, double, int, const std::string&>(),
           py::arg("C_n_p"), py::arg("lat"), py::arg("lon"), py::arg("h"), py::arg("v_n"), py::arg("dt"),
           py::arg("samples_per_update") = 2, py::arg("vertical") = "hold")
      .def("push", &Navigator::push, py::arg("dtheta"), py::arg("dv"))
      .def("state", &Navigator::state);

  // Pipelines.
  m.def("run_simulation", [](const std::string& config_json, double output_interval, double check_interval,
                             double align_time, double coarse_time, int samples_per_update) {
    const io::ResolvedRun run = io::resolve_run(pipeline::run_config_from_json(parse_json(config_json, "config"), "config"));
    pipeline::SimulatedRunOptions o;
    o.output_interval = output_interval;
    o.check_interval = check_interval;
    o.align_time = align_time;
    o.coarse_time = coarse_time;
    o.samples_per_update = samples_per_update;
    std::vector<double> cols[10];
    pipeline::SimulatedRunResult r;
    {
      py::gil_scoped_release nogil;
      r = pipeline::run_simulation(run, o, [&](const pipeline::NavEpoch& e) {
        const double v[10] = {e.t, e.dpos_enu.x(), e.dpos_enu.y(), e.dpos_enu.z(), e.dv_n.x(), e.dv_n.y(), e.dv_n.z(),
                              e.phi.x(), e.phi.y(), e.phi.z()};
        for (int i = 0; i < 10; ++i) cols[i].push_back(v[i]);
      });
    }
    static const char* names[10] = {"t_s", "dE_m", "dN_m", "dU_m", "dvE_mps", "dvN_mps", "dvU_mps",
                                    "phiE_rad", "phiN_rad", "phiU_rad"};
    py::dict s;
    for (int i = 0; i < 10; ++i) s[names[i]] = py::array_t<double>(static_cast<py::ssize_t>(cols[i].size()), cols[i].data());
    return py::make_tuple(pipeline::simulated_run_json(run, r).dump(), s);
  }, py::arg("config_json"), py::arg("output_interval_s") = 10.0, py::arg("check_interval_s") = 1.0,
     py::arg("align_time_s") = 300.0, py::arg("coarse_time_s") = 60.0, py::arg("samples_per_update") = 2);
  m.def("align_log", [](const std::string& path, double start, double length, double coarse, int spu,
                        const std::string& scheme) {
    auto log = io::open_imu_log(path);
    if (!log->header().site) throw io::InputError(path, 0, "site", "the log states no position");
    // The length is always given here: a turn inside the window is an error (docs/alignment.md).
    pipeline::AlignWindowOptions o;
    o.start = start;
    o.length = length;
    o.coarse = coarse;
    o.samples_per_update = spu;
    const auto a = pipeline::align_window(*log, *log->header().site, o,
                                          pipeline::GimbalAttitude::of_log(log->header(), scheme), path);
    return pipeline::window_alignment_json(a, std::nullopt).dump();
  }, py::arg("path"), py::arg("start_s") = 0.0, py::arg("length_s") = 300.0, py::arg("coarse_s") = 60.0,
     py::arg("samples_per_update") = 2, py::arg("scheme") = "");
  m.def("navigate_log", [](const std::string& path, const std::string& truth_path, const std::string& init,
                           double output_interval, const std::string& scheme) {
    auto log = io::open_imu_log(path);
    if (!log->header().site) throw io::InputError(path, 0, "site", "the log states no position");
    std::unique_ptr<io::TruthCsvReader> truth;
    if (!truth_path.empty()) truth = std::make_unique<io::TruthCsvReader>(truth_path);
    pipeline::LogNavigationOptions o;
    o.init = init;
    o.output_interval = output_interval;
    std::vector<double> cols[10];
    const auto r = pipeline::navigate_log(*log, path, *log->header().site,
                                          pipeline::GimbalAttitude::of_log(log->header(), scheme), truth.get(), o,
                                          [&](const pipeline::NavEpoch& e) {
                                            const Vec3 a = m2a(e.C_n_b());
                                            const double v[10] = {e.t,      e.state.pos.lat, e.state.pos.lon,
                                                                  e.state.pos.h, e.state.v_n.x(), e.state.v_n.y(),
                                                                  e.state.v_n.z(), a.x(), a.y(), a.z()};
                                            for (int i = 0; i < 10; ++i) cols[i].push_back(v[i]);
                                          });
    static const char* names[10] = {"t_s", "lat_rad", "lon_rad", "h_m", "vE_mps", "vN_mps", "vU_mps",
                                    "pitch_rad", "roll_rad", "yaw_rad"};
    py::dict s;
    for (int i = 0; i < 10; ++i) s[names[i]] = py::array_t<double>(static_cast<py::ssize_t>(cols[i].size()), cols[i].data());
    return py::make_tuple(pipeline::log_navigation_json(r).dump(), s);
  }, py::arg("path"), py::arg("truth") = "", py::arg("init") = "align", py::arg("output_interval_s") = 1.0,
     py::arg("scheme") = "");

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
  m.def("job_types", &study::job_types);
  m.def("run_job", [](const std::string& spec) {
    py::gil_scoped_release nogil;
    return study::run_job_text(spec);
  }, py::arg("spec_json"));
  m.def("run_and_record", [](const std::string& spec) {
    const Json j = parse_json(spec, "spec");
    py::gil_scoped_release nogil;
    return record_text(study::run_and_record(j));
  }, py::arg("spec_json"));
  m.def("builtin_studies", &study::StudyConfig::builtin_names);
  m.def("plan_study", [](const std::string& study, bool quick) {
    const study::StudyConfig c = study::load_study(study);
    return py::make_tuple(c.name, texts(study::plan_study(c, quick)), study::study_json(c, quick).dump());
  }, py::arg("study"), py::arg("quick") = false);
  m.def("open_store", [](const std::string& out) { study::JobStore s(out); }, py::arg("out"));
  m.def("pending_jobs", [](const std::vector<std::string>& specs, const std::string& out) {
    return texts(study::pending_jobs(jsons(specs), study::JobStore(out)));
  }, py::arg("specs"), py::arg("out"));
  m.def("save_record", [](const std::string& out, const std::string& record) {
    study::JobStore(out).save(record_from(record));
  }, py::arg("out"), py::arg("record_json"));
  m.def("run_jobs", [](const std::vector<std::string>& specs, const std::string& out, int jobs) {
    const std::vector<Json> s = jsons(specs);
    study::JobStore store(out);
    study::RunOptions o;
    o.jobs = jobs;
    py::gil_scoped_release nogil;
    study::run_jobs(s, store, o);
  }, py::arg("specs"), py::arg("out"), py::arg("jobs") = 0);
  m.def("write_results", [](const std::string& study, bool quick, const std::vector<std::string>& specs,
                            const std::string& out) {
    const study::StudyConfig c = study::load_study(study);
    study::JobStore store(out);
    return study::write_results(c, quick, study::load_records(jsons(specs), store), store).dump();
  }, py::arg("study"), py::arg("quick"), py::arg("specs"), py::arg("out"));
}
