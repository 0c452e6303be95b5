"""Typed results of rinskit's pipelines: small objects with the numbers as attributes (numpy
arrays for vectors and curves), each value's unit beside it, and `.to_dict()` for the library's
own JSON (what `rinskit calibrate --json` and the study's results.json hold).

For code written against the dicts that these calls returned before, each result also answers
`result["key"]` with its JSON's keys (and the calibration's "estimate_vector", "sigma_vector",
"curves"); new code should use the attributes.
"""
from __future__ import annotations

import copy as _copy
from dataclasses import dataclass, field
from typing import Any, Dict, Iterator, List, Optional, Tuple

import numpy as np

__all__ = ["Curves", "CalibrationResult", "AlignmentResult", "NavigationResult"]


class _JsonResult:
    """A result that keeps the JSON it came from: `to_dict()` and read-only `result[key]`."""

    _json: Dict[str, Any]

    def to_dict(self) -> Dict[str, Any]:
        """The library's JSON of this result, as a dict (a deep copy: changing it changes nothing here)."""
        return _copy.deepcopy(self._json)

    def __getitem__(self, key: str) -> Any:
        return self._json[key]

    def __contains__(self, key: object) -> bool:
        return key in self._json

    def keys(self):
        """The JSON's keys (as a dict's)."""
        return self._json.keys()


@dataclass(frozen=True)
class Curves:
    """Convergence curves of a calibration's last pass: every sensor state's estimate and 1σ.

    t: (n,) [s] from the record's start; states: the names of the columns; estimate, sigma:
    (n, len(states)) in each state's unit (`units[i]`)."""

    t: np.ndarray
    states: List[str]
    estimate: np.ndarray
    sigma: np.ndarray
    units: List[str]

    def __getitem__(self, key: str) -> Any:  # the dict this was before: "t_s", "states", ...
        return {"t_s": self.t, "states": self.states, "estimate": self.estimate, "sigma": self.sigma,
                "units": self.units}[key]


@dataclass(frozen=True, eq=False)
class CalibrationResult(_JsonResult):
    """A system calibration (calib::calibrate): every state's estimate and 1σ in its unit.

    states: names in the filter's order; estimate, sigma: (len(states),) arrays in `units`
    (e.g. "deg/h", "ug", "ppm", "arcsec"); `estimates` / `sigmas` by name; passes: one dict per
    pass; truth / errors_against_truth: by name when a truth was known (a simulation, or
    `errors=`), else empty; curves: with a curve interval, else None."""

    states: List[str]
    estimate: np.ndarray
    sigma: np.ndarray
    units: List[str]
    reference: str
    options: List[str]
    passes: List[Dict[str, Any]]
    converged: bool
    static_start: Tuple[float, float]
    duration: float
    samples: int
    record: str
    scheme: str
    truth: Dict[str, float] = field(default_factory=dict)
    errors_against_truth: Dict[str, float] = field(default_factory=dict)
    curves: Optional[Curves] = None
    _json: Dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def estimates(self) -> Dict[str, float]:
        """Each state's estimate by name, in its unit."""
        return dict(zip(self.states, self.estimate.tolist()))

    @property
    def sigmas(self) -> Dict[str, float]:
        """Each state's 1σ by name, in its unit."""
        return dict(zip(self.states, self.sigma.tolist()))

    def unit(self, state: str) -> str:
        """The unit of a state ("deg/h", "ppm", ...)."""
        return self.units[self.states.index(state)]

    def __getitem__(self, key: str) -> Any:
        if key == "estimate_vector":
            return self.estimate
        if key == "sigma_vector":
            return self.sigma
        if key == "curves":
            if self.curves is None:
                raise KeyError(key)
            return self.curves
        return self._json[key]

    def __repr__(self) -> str:
        return (f"<rinskit.CalibrationResult {self.record or 'simulated'}: {len(self.states)} states, "
                f"{len(self.passes)} passes, reference {self.reference}>")

    @staticmethod
    def from_json(j: Dict[str, Any]) -> "CalibrationResult":
        """From the calibration JSON (the "calibration" job's result, `calibrate --json`)."""
        j = dict(j)
        series = j.pop("series", None)
        states = list(j["states"])
        curves = None
        if series is not None:
            p = series["parameters"]
            names = [n for n in states if n in p]
            curves = Curves(t=np.asarray(series["t_s"], dtype=float), states=names,
                            estimate=np.array([p[n]["estimate"] for n in names], dtype=float).T.reshape(-1, len(names)),
                            sigma=np.array([p[n]["sigma"] for n in names], dtype=float).T.reshape(-1, len(names)),
                            units=[p[n]["unit"] for n in names])
        ss = j.get("static_start_s", [0.0, 0.0])
        return CalibrationResult(
            states=states, estimate=np.array([j["estimates"][n] for n in states], dtype=float),
            sigma=np.array([j["sigma"][n] for n in states], dtype=float), units=[j["units"][n] for n in states],
            reference=j["reference"], options=list(j.get("options", [])), passes=list(j.get("passes", [])),
            converged=bool(j.get("converged", False)), static_start=(float(ss[0]), float(ss[1])),
            duration=float(j.get("duration_s", 0.0)), samples=int(j.get("samples", 0)), record=j.get("record", ""),
            scheme=j.get("scheme", ""), truth=dict(j.get("truth", {})),
            errors_against_truth=dict(j.get("errors_against_truth", {})), curves=curves, _json=j)


@dataclass(frozen=True, eq=False)
class AlignmentResult(_JsonResult):
    """The alignment of a window of a record: the body attitude [deg] with its 1σ [deg], the
    gyro biases [deg/h] and accelerometer biases [ug] in the IMU frame with their 1σ, and the
    window's end [s]."""

    pitch: float
    roll: float
    heading: float
    sigma_pitch: float
    sigma_roll: float
    sigma_heading: float
    gyro_bias: np.ndarray
    sigma_gyro_bias: np.ndarray
    accel_bias: np.ndarray
    sigma_accel_bias: np.ndarray
    window_end: float
    units: Dict[str, str] = field(default_factory=lambda: {
        "pitch": "deg", "roll": "deg", "heading": "deg", "gyro_bias": "deg/h", "accel_bias": "ug",
        "window_end": "s"})
    _json: Dict[str, Any] = field(default_factory=dict, repr=False)

    @staticmethod
    def from_json(j: Dict[str, Any]) -> "AlignmentResult":
        """From the alignment JSON (`rinskit align --json`)."""
        v = lambda k: np.asarray(j[k], dtype=float)  # noqa: E731
        return AlignmentResult(pitch=j["pitch_deg"], roll=j["roll_deg"], heading=j["heading_deg"],
                               sigma_pitch=j["sigma_pitch_deg"], sigma_roll=j["sigma_roll_deg"],
                               sigma_heading=j["sigma_heading_deg"], gyro_bias=v("gyro_bias_deg_per_h"),
                               sigma_gyro_bias=v("sigma_gyro_bias_deg_per_h"), accel_bias=v("accel_bias_ug"),
                               sigma_accel_bias=v("sigma_accel_bias_ug"), window_end=j["window_end_s"], _json=dict(j))


@dataclass(frozen=True, eq=False)
class NavigationResult(_JsonResult):
    """The navigation of a record: the summary (`summary`, the JSON of `rinskit navigate`:
    maxima of the errors against the reference, in the units their keys name) and the series
    at the output interval as numpy arrays (`series`: "t_s", "lat_rad", "lon_rad", "h_m",
    "vE_mps", "vN_mps", "vU_mps", "pitch_rad", "roll_rad", "yaw_rad"). The alignment it started
    from, if any, as an AlignmentResult.

    `summary, series = result` unpacks as the tuple this call returned before."""

    summary: Dict[str, Any]
    series: Dict[str, np.ndarray]
    alignment: Optional[AlignmentResult] = None
    _json: Dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def t(self) -> np.ndarray:
        """Output epochs [s]."""
        return self.series["t_s"]

    @property
    def max_horizontal_position_error(self) -> float:
        """[m] against the reference."""
        return float(self.summary["max_horizontal_position_error_m"])

    @property
    def max_attitude_error(self) -> float:
        """[arcsec] against the reference."""
        return float(self.summary["max_attitude_error_arcsec"])

    def __iter__(self) -> Iterator[Any]:
        return iter((self.summary, self.series))

    @staticmethod
    def from_json(j: Dict[str, Any], series: Dict[str, np.ndarray]) -> "NavigationResult":
        """From the navigation JSON and its series."""
        a = j.get("alignment")
        return NavigationResult(summary=dict(j), series=dict(series),
                                alignment=None if a is None else AlignmentResult.from_json(a), _json=dict(j))
