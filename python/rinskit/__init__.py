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
    "simulator", "navigator_from_truth", "run_simulation", "align_log", "navigate_log", "run_job", "job_types",
    "quantity", "schema_version",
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
