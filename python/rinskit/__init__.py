"""rinskit for Python: design, analyse, simulate and navigate dual-axis rotating INS.

The stages are the C++ library's (rinskit._core); results come back as dicts (the library's
JSON, keys with their units) and numpy arrays in batches. Bad input raises ValueError with the
command line's message. Plot helpers: rinskit.plots; studies: rinskit.study; the HTML report:
rinskit.report.
"""
from __future__ import annotations

import json as _json
from typing import Any, Dict, Optional, Sequence

import numpy as _np

try:
    from . import _core
    from ._core import Navigator, Scheme, Simulator  # noqa: F401  (re-exported)
except ImportError as _e:  # a build without the module (sanitizers): rinskit.report and plots still work
    _core_error = _e

    class _Missing:
        def __getattr__(self, name):
            raise ImportError(f"rinskit._core is not built ({_core_error}); the report and plots work without it")

    _core = _Missing()
    Navigator = Scheme = Simulator = None  # type: ignore

__all__ = [
    "Scheme", "Simulator", "Navigator", "load_scheme", "parse_scheme", "scheme_text", "with_timing",
    "builtin_schemes", "builtin_error_models", "analyze", "observability", "misalignment", "run_config",
    "simulator", "navigator_from_truth", "run_simulation", "align_log", "navigate_log", "calibrate", "run_job",
    "job_types",
    "quantity", "schema_version", "allan", "AllanResult",
]

schema_version: int = 1
def load_scheme(name_or_path: str) -> "Scheme":
    """A built-in scheme by name, or a scheme file."""
    return _core.load_scheme(name_or_path)


def parse_scheme(text: str, origin: str = "<python>") -> "Scheme":
    """A scheme from its TOML text (docs/scheme-file.md)."""
    return _core.parse_scheme(text, origin)


def scheme_text(name_or_path: str) -> str:
    return _core.scheme_text(name_or_path)


def builtin_schemes():
    return _core.builtin_schemes()


def builtin_error_models():
    return _core.builtin_error_models()


def job_types():
    return _core.job_types()



def quantity(text: str, dimension: str) -> float:
    """A quantity with its unit ("10 deg/s", "5 arcsec") in SI; dimension: angle, angular_rate,
    angular_acceleration, time, length, velocity, acceleration, ratio or frequency."""
    return _core.quantity(text, dimension)


def with_timing(scheme, dwell: Optional[str] = None, turn_rate: Optional[str] = None,
                turn_acceleration: Optional[str] = None) -> Scheme:
    """The scheme with every step's dwell, rate or acceleration replaced (quantities with units,
    e.g. dwell="30 s", turn_rate="10 deg/s", turn_acceleration="10 deg/s^2")."""
    return _core.with_timing(scheme,
                             None if dwell is None else quantity(dwell, "time"),
                             None if turn_rate is None else quantity(turn_rate, "angular_rate"),
                             None if turn_acceleration is None else quantity(turn_acceleration, "angular_acceleration"))


def analyze(scheme) -> Dict[str, Any]:
    """The modulation analysis (`rinskit scheme analyze --json`): Δφ maps, eq. 8-9, drift integral,
    sawtooth velocity errors (Table 3), the six design principles."""
    return _json.loads(_core.analyze(scheme))


def observability(scheme, latitude: str = "28.2 deg", height: str = "0 m", gravity: Optional[str] = None,
                  start: Optional[str] = None, sequences: int = 0, covariance: bool = True,
                  series: bool = False) -> Dict[str, Any]:
    """SOM ranks per position (Table 4), the spectrum (Table 5), and the covariance analysis."""
    return _json.loads(_core.observability(
        scheme, quantity(latitude, "angle"), quantity(height, "length"),
        None if gravity is None else quantity(gravity, "acceleration"), start, sequences, covariance, series))


def misalignment(scheme, E, bias=(0.0, 0.0, 0.0), duration: str = "1 h", interval: str = "1 s"):
    """φ(t) [rad] with the paper's sign for a gyro matrix E (3x3, ratios) and bias (rad/s): (t, phi (n,3))."""
    return _core.misalignment(scheme, _np.asarray(E, dtype=float), list(bias), quantity(duration, "time"),
                              quantity(interval, "time"))


def run_config(scheme: str = "fan48", errors: str = "fan2021-table6", duration: str = "1 h", rate: float = 100.0,
               seed: int = 1, noise: bool = True, init: str = "truth", latitude: str = "34 deg",
               longitude: str = "0 deg", height: str = "0 m", heading: str = "0 deg", pitch: str = "0 deg",
               roll: str = "0 deg", dwell: Optional[str] = None, error_terms: Sequence[str] = ()) -> Dict[str, Any]:
    """A run configuration (the JSON the library reads), from quantities with units."""
    deg = quantity("1 deg", "angle")
    cfg: Dict[str, Any] = {
        "scheme": scheme, "errors": errors, "error_terms": list(error_terms),
        "duration_s": quantity(duration, "time"), "rate_hz": float(rate), "seed": int(seed), "noise": bool(noise),
        "init": init,
        "site": {"latitude_deg": quantity(latitude, "angle") / deg, "longitude_deg": quantity(longitude, "angle") / deg,
                 "height_m": quantity(height, "length")},
        "attitude": {"pitch_deg": quantity(pitch, "angle") / deg, "roll_deg": quantity(roll, "angle") / deg,
                     "heading_deg": quantity(heading, "angle") / deg},
        "timing": {}, "sway": {},
    }
    if dwell is not None:
        cfg["timing"]["dwell_s"] = quantity(dwell, "time")
    return cfg


def simulator(config: Dict[str, Any]) -> Simulator:
    """A streaming IMU simulator: sim.next(n) gives the next n samples as numpy arrays."""
    return _core.Simulator(_json.dumps(config))


def navigator_from_truth(sim: Simulator, samples_per_update: int = 2, vertical: str = "hold") -> Navigator:
    """A strapdown navigator started from the simulator's truth at its start."""
    t = sim.truth(0.0)
    return _core.Navigator(t["C_n_p"], t["lat"], t["lon"], t["h"], t["v_n"], sim.dt, samples_per_update, vertical)


def run_simulation(config: Dict[str, Any], output_interval: float = 10.0, check_interval: float = 1.0,
                   align_time: float = 300.0, coarse_time: float = 60.0, samples_per_update: int = 2):
    """`rinskit run` in one call: (summary dict, series dict of numpy arrays). Intervals in s."""
    summary, series = _core.run_simulation(_json.dumps(config), output_interval, check_interval, align_time,
                                           coarse_time, samples_per_update)
    return _json.loads(summary), series


def align_log(path: str, start: str = "0 s", length: str = "5 min", coarse: str = "60 s",
              scheme: str = "") -> Dict[str, Any]:
    """`rinskit align --json` on a log (PSINS .imu, rinskit .csv or .bin)."""
    return _json.loads(_core.align_log(path, quantity(start, "time"), quantity(length, "time"),
                                       quantity(coarse, "time"), 2, scheme))


def navigate_log(path: str, truth: str = "", init: str = "align", output_interval: str = "1 s", scheme: str = ""):
    """`rinskit navigate` on a log: (summary dict, series dict of numpy arrays)."""
    summary, series = _core.navigate_log(path, truth, init, quantity(output_interval, "time"), scheme)
    return _json.loads(summary), series


def run_job(spec: Dict[str, Any]) -> Dict[str, Any]:
    """Run one study job spec (JSON in, JSON out), as `rinskit job` and the study do."""
    return _json.loads(_core.run_job(_json.dumps(spec)))


def calibrate(record: Optional[str] = None, *, scheme: str = "fan48", errors: Optional[str] = None,
              duration: str = "1 h", static_start: str = "5 min", rate: float = 100.0, noise: bool = True,
              seed: int = 1, latitude: Optional[str] = None, longitude: str = "0 deg", height: str = "0 m",
              options: Sequence[str] = (), reference: str = "gyro", passes: Optional[int] = None,
              min_passes: int = 1, curve_interval: str = "0 s") -> Dict[str, Any]:
    """The system calibration (`rinskit calibrate`), one library call (calib::calibrate through
    the study's "calibration" job): of a recorded file (`record`: any format `navigate` reads;
    the site from latitude/longitude/height or else the file's header), or, without `record`, of
    a simulated record: `scheme` after a `static_start` rest, `duration` of the scheme, the true
    errors `errors` (default fan2021-table7) with their noise if `noise`, at the site
    (latitude default 34 deg). options: any of "nonlinearity", "lever-arms", "time-offset" (or
    "all"); reference: "gyro" or "accel"; passes: at most this many (default 5); curve_interval:
    the convergence curves' step ("0 s": none).

    Returns the calibration's JSON as a dict (`calibrate --json`: "states" in order, "estimates",
    "sigma", "units" keyed by name in the file's units, "passes", "reference", ...; with a truth
    also "truth" and "errors_against_truth") plus numpy arrays: "estimate_vector" and
    "sigma_vector" in the order of "states", and, with curves, "curves": {"t_s": (n,),
    "estimate": (n, len(states)), "sigma": (n, len(states))}. Bad input raises ValueError."""
    deg = quantity("1 deg", "angle")
    spec: Dict[str, Any] = {"id": "python-calibrate", "type": "calibration", "reference": reference,
                            "min_passes": int(min_passes),
                            "curve_interval_s": quantity(curve_interval, "time")}
    if passes is not None:
        spec["max_passes"] = int(passes)
        spec["min_passes"] = min(int(min_passes), int(passes))
    if options:
        spec["with"] = ",".join(options)
    if record is not None or latitude is not None:
        spec["site"] = {"latitude_deg": quantity(latitude or "34 deg", "angle") / deg,
                        "longitude_deg": quantity(longitude, "angle") / deg, "height_m": quantity(height, "length")}
    if record is not None:
        spec["record"] = str(record)
        if latitude is None:
            spec.pop("site")  # the file's header states it
        if errors is not None:
            spec["errors"] = errors
    else:
        rest = quantity(static_start, "time")
        spec.update({"scheme": scheme, "errors": errors or "fan2021-table7", "start_after_s": rest,
                     "duration_s": rest + quantity(duration, "time"), "rate_hz": float(rate), "noise": bool(noise),
                     "seed": int(seed)})
        spec.setdefault("site", {"latitude_deg": 34.0, "longitude_deg": quantity(longitude, "angle") / deg,
                                 "height_m": quantity(height, "length")})
    r = run_job(spec)
    states = r["states"]
    r["estimate_vector"] = _np.array([r["estimates"][n] for n in states], dtype=float)
    r["sigma_vector"] = _np.array([r["sigma"][n] for n in states], dtype=float)
    series = r.pop("series", None)
    if series is not None:
        p = series["parameters"]
        names = [n for n in states if n in p]
        r["curves"] = {"t_s": _np.asarray(series["t_s"], dtype=float), "states": names,
                       "estimate": _np.array([p[n]["estimate"] for n in names], dtype=float).T.reshape(-1, len(names)),
                       "sigma": _np.array([p[n]["sigma"] for n in names], dtype=float).T.reshape(-1, len(names))}
    return r



ALLAN_CHANNELS = ("gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z")


class AllanResult:
    """The Allan deviation of the six channels and the noise fitted to it (`rinskit allan`).

    tau_s: cluster times [s]; adev, adev_low, adev_high: dicts channel -> array, in deg/h for the
    gyros and ug for the accelerometers (units[channel]); fit: channel -> {term: {"value", "unit",
    "sigma", "tau_range_s"} or None}; fit_notes: why a term is None. to_dict() is the JSON
    document (schema rinskit.allan/1, docs/noise.md)."""

    def __init__(self, doc: Dict[str, Any]):
        self._doc = doc
        self.kind: str = doc["kind"]
        self.tau_s = _np.asarray(doc["tau_s"], dtype=float)
        self.adev = {c: _np.asarray(doc[c]["adev"], dtype=float) for c in ALLAN_CHANNELS}
        self.adev_low = {c: _np.asarray(doc[c]["adev_low"], dtype=float) for c in ALLAN_CHANNELS}
        self.adev_high = {c: _np.asarray(doc[c]["adev_high"], dtype=float) for c in ALLAN_CHANNELS}
        self.units = {c: doc[c]["unit"] for c in ALLAN_CHANNELS}
        self.fit = {c: doc[c]["fit"] for c in ALLAN_CHANNELS}
        self.fit_notes = {c: doc[c]["fit_notes"] for c in ALLAN_CHANNELS}

    def to_dict(self) -> Dict[str, Any]:
        return self._doc

    def __repr__(self) -> str:
        return f"<rinskit.AllanResult {self.kind}, {len(self.tau_s)} tau from {self.tau_s[0]:g} to {self.tau_s[-1]:g} s>"


def allan(record, dt: Optional[float] = None, kind: str = "overlapping", points_per_decade: int = 10,
          start: str = "0 s", length: Optional[str] = None, confidence: float = 0.683,
          rest_threshold: str = "1 deg/s", rest_only: bool = False) -> AllanResult:
    """Allan deviation of an IMU record and its fitted noise terms (the library's `rinskit allan`).

    record: a log path (PSINS .imu, .csv, .bin), or arrays (dtheta, dv) or (t, dtheta, dv) with
    dtheta [rad] and dv [m/s] of shape (n, 3), one row per sample; dt [s] is then required
    unless t is given (its mean step). kind: overlapping, modified or hadamard. start, length,
    rest_threshold: quantities with units. rest_only: on a turning record, pool its rest
    intervals instead of refusing it. The computation releases the GIL. Bad input raises
    ValueError with the command line's message."""
    st = quantity(start, "time")
    ln = 0.0 if length is None else quantity(length, "time")
    rest = quantity(rest_threshold, "angular_rate")
    if isinstance(record, (str, bytes)) or hasattr(record, "__fspath__"):
        text = _core.allan_log(str(record), kind, int(points_per_decade), st, ln, float(confidence), rest,
                               bool(rest_only))
        return AllanResult(_json.loads(text))
    parts = tuple(record)
    if len(parts) == 3:
        t = _np.asarray(parts[0], dtype=float)
        if dt is None:
            if len(t) < 2:
                raise ValueError("python: field 't': need at least two times to find dt")
            dt = float((t[-1] - t[0]) / (len(t) - 1))
        parts = parts[1:]
    if len(parts) != 2:
        raise ValueError("python: field 'record': expected a path, (dtheta, dv) or (t, dtheta, dv)")
    if dt is None:
        raise ValueError("python: field 'dt': give the sampling interval [s] with (dtheta, dv) arrays")
    dth = _np.ascontiguousarray(parts[0], dtype=float)
    dv = _np.ascontiguousarray(parts[1], dtype=float)
    text = _core.allan_arrays(dth, dv, float(dt), kind, int(points_per_decade), st, ln, float(confidence), rest,
                              bool(rest_only))
    return AllanResult(_json.loads(text))
