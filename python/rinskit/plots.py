"""Figures of a study on matplotlib: the ones the HTML report embeds, so that a notebook gets
the report's figures with one call. Each takes the results (the dict of results.json, e.g.
rinskit.study.run(...) or json.load(open("out/paper/results.json"))) and returns a Figure, or
None when the study has no data for it. Units are on every axis; long time axes are in hours.

    import json, rinskit.plots as rp
    r = json.load(open("out/paper/results.json"))
    rp.navigation_errors(r).savefig("fig4.png")
"""
from __future__ import annotations

import csv
from typing import Any, Dict, List, Optional

import numpy as np

SCHULER_PERIOD_MIN = 84.4
NMI = 1852.0


def _plt():
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    return plt


def _jobs(results: Dict[str, Any], prefix: str) -> List[Dict[str, Any]]:
    return [j for j in results.get("jobs", []) if j["id"].startswith(prefix) and j.get("result") is not None]


def _scheme_of(job_id: str) -> str:
    return job_id.split("/")[1]


def _time_axis(t_s: np.ndarray):
    """Hours on long axes, minutes on short ones."""
    span = float(t_s[-1] - t_s[0]) if len(t_s) else 0.0
    if span >= 3 * 3600:
        return t_s / 3600.0, "time [h]"
    return t_s / 60.0, "time [min]"


def read_nav_csv(path: str) -> Dict[str, np.ndarray]:
    """A navigation CSV of `rinskit run --out` or `rinskit navigate --out`, read by column name
    (never by position), in either frame: keys t_s, lat_deg, lon_deg, h_m, vE, vN, vU, dE, dN,
    dU, dvE, dvN, dvU (ENU, m and m/s), attitude_error_arcsec; missing columns are absent."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, data = rows[0], rows[1:]
    col = {name.split(" [")[0].strip(): i for i, name in enumerate(header)}

    def get(name: str, sign: float = 1.0) -> Optional[np.ndarray]:
        if name not in col:
            return None
        i = col[name]
        return sign * np.array([float(r[i]) if i < len(r) and r[i] != "" else np.nan for r in data])

    out: Dict[str, np.ndarray] = {}
    for key, name in (("t_s", "t"), ("lat_deg", "lat"), ("lon_deg", "lon"), ("h_m", "h"),
                      ("attitude_error_arcsec", "attitude error")):
        v = get(name)
        if v is not None:
            out[key] = v
    # ENU names as they are; NED (vN vE vD, dN dE dD) mapped to ENU by name.
    for p in ("v", "d", "dv"):
        for axis, ned_name, sign in (("E", "E", 1.0), ("N", "N", 1.0), ("U", "D", -1.0)):
            v = get(p + axis)
            if v is None and axis == "U":
                v = get(p + ned_name, sign)
            if v is not None:
                out[p + axis] = v
    return out


def navigation_csv_errors(path: str):
    """Fig. 4-style figure of one navigation CSV (its error columns, read by name)."""
    d = read_nav_csv(path)
    plt = _plt()
    fig, ax = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    x, xl = _time_axis(d["t_s"])
    ax[0].plot(x, d["dvE"])
    ax[0].set_ylabel("δv_E [m/s]")
    ax[1].plot(x, d["dvN"])
    ax[1].set_ylabel("δv_N [m/s]")
    ax[2].plot(x, np.hypot(d["dE"], d["dN"]) / NMI)
    ax[2].set_ylabel("position error [nmi]")
    ax[2].set_xlabel(xl)
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def navigation_errors(results: Dict[str, Any], prefix: str = "navigation/"):
    """Fig. 4 (and 6, 7): east and north velocity error and horizontal position error over the
    run, one line per scheme."""
    jobs = [j for j in _jobs(results, prefix) if "series" in j["result"]]
    if not jobs:
        return None
    plt = _plt()
    fig, ax = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    xl = "time"
    for j in jobs:
        s = j["result"]["series"]
        t = np.asarray(s["t_s"], dtype=float)
        x, xl = _time_axis(t)
        name = _scheme_of(j["id"])
        ax[0].plot(x, s["dvE_mps"], label=name, lw=0.9)
        ax[1].plot(x, s["dvN_mps"], label=name, lw=0.9)
        ax[2].plot(x, np.asarray(s["horizontal_m"], dtype=float) / NMI, label=name, lw=0.9)
    ax[0].set_ylabel("δv_E [m/s]")
    ax[1].set_ylabel("δv_N [m/s]")
    ax[2].set_ylabel("position error [nmi]")
    ax[2].set_xlabel(xl)
    for a in ax:
        a.grid(True, alpha=0.3)
    ax[0].legend(loc="upper left", ncol=len(jobs))
    ax[0].set_title("Velocity and position errors (Fig. 4)")
    fig.tight_layout()
    return fig


def misalignment(results: Dict[str, Any]):
    """Fig. 3: the northward platform misalignment φ_N from the gyro misalignments, per scheme."""
    jobs = _jobs(results, "misalignment/")
    if not jobs:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 4))
    for j in jobs:
        s = j["result"]["series"]
        x, xl = _time_axis(np.asarray(s["t_s"], dtype=float))
        ax.plot(x, s["phi_N_arcsec"], label=_scheme_of(j["id"]), lw=0.9)
    ax.set_xlabel(xl)
    ax.set_ylabel("φ_N [arcsec] (paper's sign)")
    ax.set_title("Platform misalignment from 5″ gyro misalignments (Fig. 3)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


def drift_track(results: Dict[str, Any]):
    """Fig. 2: the drift vector's direction C_n_p·(1,1,1)/√3 over one period, on the cube."""
    jobs = [j for j in _jobs(results, "modulation/") if "drift_track" in j["result"]
            and j["id"] != "modulation/fan48-table3"]
    if not jobs:
        return None
    plt = _plt()
    fig = plt.figure(figsize=(3.3 * len(jobs), 3.6))
    for k, j in enumerate(jobs):
        d = j["result"]["drift_track"]
        ax = fig.add_subplot(1, len(jobs), k + 1, projection="3d")
        c = 1 / np.sqrt(3)
        for s in (-c, c):
            for t in (-c, c):
                ax.plot([-c, c], [s, s], [t, t], color="0.8", lw=0.6)
                ax.plot([s, s], [-c, c], [t, t], color="0.8", lw=0.6)
                ax.plot([s, s], [t, t], [-c, c], color="0.8", lw=0.6)
        ax.plot(d["E"], d["N"], d["U"], lw=1.2)
        ax.scatter([d["E"][0]], [d["N"][0]], [d["U"][0]], color="k", s=12)
        ax.set_xlabel("E")
        ax.set_ylabel("N")
        ax.set_zlabel("U")
        ax.set_title(_scheme_of(j["id"]))
    fig.suptitle("The drift vector's track on the cube over one period (Fig. 2)")
    fig.tight_layout()
    return fig


def observability(results: Dict[str, Any]):
    """Table 4 as a plot (rank after each position) and the spectrum of singular values."""
    jobs = _jobs(results, "observability/")
    if not jobs:
        return None
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for j in jobs:
        r = j["result"]
        ax[0].step(range(len(r["rank_by_position"])), r["rank_by_position"], where="post", label=r["scheme"])
        ax[1].semilogy(range(1, len(r["singular_values"]) + 1), np.maximum(r["singular_values"], 1e-30), "o-", ms=3,
                       label=r["scheme"])
    ax[0].set_xlabel("position (0 = start)")
    ax[0].set_ylabel("rank of the SOM [of 30]")
    ax[0].set_xlim(0, 20)
    ax[0].set_title("Rank per position (Table 4)")
    ax[1].set_xlabel("k")
    ax[1].set_ylabel("k-th singular value [SI]")
    ax[1].set_title("Spectrum of the final SOM (Table 5)")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend()
    fig.tight_layout()
    return fig


def observability_degree(results: Dict[str, Any]):
    """The covariance analysis: σ/σ0 over time per state group (a real per-parameter degree)."""
    jobs = [j for j in _jobs(results, "observability/") if "series" in j["result"].get("covariance", {})]
    if not jobs:
        return None
    plt = _plt()
    fig, ax = plt.subplots(1, len(jobs), figsize=(4.2 * len(jobs), 3.8), sharey=True, squeeze=False)
    for k, j in enumerate(jobs):
        s = j["result"]["covariance"]["series"]
        t = np.asarray(s["t_s"], dtype=float) / 60.0
        for name, v in s["sigma_ratio"].items():
            if name.startswith(("eps", "nabla", "dS", "dM")):
                ax[0][k].semilogy(t, v, lw=0.8)
        ax[0][k].set_title(j["result"]["scheme"])
        ax[0][k].set_xlabel("time [min]")
        ax[0][k].grid(True, alpha=0.3)
    ax[0][0].set_ylabel("σ / σ0 of the 24 sensor states [ratio]")
    fig.suptitle("Degree of observability from the covariance analysis")
    fig.tight_layout()
    return fig


def dwell_sweep(results: Dict[str, Any]):
    """The dwell sweep: max position error against each scheme's period, the Schuler period marked."""
    sec = results.get("sections", {}).get("dwell_sweep")
    if not sec:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 4))
    schemes = sorted({k[len("period_min_"):] for r in sec["rows"] for k in r if k.startswith("period_min_")})
    for s in schemes:
        pts = [(r["period_min_" + s], r[s], r["dwell_s"]) for r in sec["rows"]
               if r.get(s) is not None and ("period_min_" + s) in r]
        if not pts:
            continue
        x, y, d = zip(*pts)
        ax.semilogy(x, y, "o-", label=s)
        for xi, yi, di in pts:
            ax.annotate(f"{di:g} s", (xi, yi), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.axvline(SCHULER_PERIOD_MIN, color="r", ls="--", lw=1)
    ax.text(SCHULER_PERIOD_MIN, ax.get_ylim()[1], " Schuler period 84.4 min", color="r", va="top", fontsize=8)
    ax.set_xlabel("scheme period [min] (labels: dwell)")
    ax.set_ylabel("max position error [nmi]")
    ax.set_title("Dwell sweep: the modulation period against the Schuler period")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


def monte_carlo(results: Dict[str, Any]):
    """Monte Carlo error bars per scheme: mean ± 1σ over the seeds, min…max as thin bars."""
    sec = results.get("sections", {}).get("monte_carlo")
    if not sec:
        return None
    plt = _plt()
    keys = (("max_abs_dv_e_mps", "max |δv_E| [m/s]"), ("max_abs_dv_n_mps", "max |δv_N| [m/s]"),
            ("max_position_nmi", "max position error [nmi]"))
    fig, ax = plt.subplots(1, 3, figsize=(11, 3.6))
    names = [r["scheme"] for r in sec["rows"]]
    for a, (k, label) in zip(ax, keys):
        for i, r in enumerate(sec["rows"]):
            m = r.get(k)
            if not m:
                continue
            a.errorbar([i], [m["mean"]], yerr=[[m["mean"] - m["min"]], [m["max"] - m["mean"]]], fmt="none",
                       ecolor="0.6", elinewidth=1, capsize=2)
            a.errorbar([i], [m["mean"]], yerr=[m["sd"]], fmt="o", capsize=4)
        a.set_xticks(range(len(names)))
        a.set_xticklabels(names)
        a.set_ylabel(label)
        a.grid(True, alpha=0.3)
    n = sec["rows"][0].get("runs", 0) if sec["rows"] else 0
    fig.suptitle(f"Monte Carlo over {n} seeds: mean ± 1σ (thin: min…max)")
    fig.tight_layout()
    return fig


def calibration_convergence(results: Dict[str, Any]):
    """Fig. 8: each estimated parameter over the calibration with its 1σ band, per scheme. Needs
    calibration jobs whose result has "series": {"t_s": [...], "parameters": {name: {"estimate":
    [...], "sigma": [...], "truth": x, "unit": u}}}; None until the calibration stage exists."""
    jobs = [j for j in _jobs(results, "calibration/") if "series" in j["result"]]
    if not jobs:
        return None
    plt = _plt()
    params = list(jobs[0]["result"]["series"]["parameters"].keys())
    cols = 3
    rows = (len(params) + cols - 1) // cols
    fig, ax = plt.subplots(rows, cols, figsize=(11, 2.2 * rows), squeeze=False)
    for j in jobs:
        s = j["result"]["series"]
        t, xl = _time_axis(np.asarray(s["t_s"], dtype=float))
        for k, p in enumerate(params):
            a = ax[k // cols][k % cols]
            e = np.asarray(s["parameters"][p]["estimate"], dtype=float)
            sd = np.asarray(s["parameters"][p]["sigma"], dtype=float)
            a.plot(t, e, lw=0.9, label=_scheme_of(j["id"]))
            a.fill_between(t, e - sd, e + sd, alpha=0.25)
            if "truth" in s["parameters"][p]:
                a.axhline(s["parameters"][p]["truth"], color="k", lw=0.6, ls=":")
            a.set_title(f"{p} [{s['parameters'][p].get('unit', '')}]", fontsize=8)
            a.set_xlabel(xl, fontsize=7)
    ax[0][0].legend(fontsize=7)
    fig.suptitle("Calibration convergence with 1σ bands (Fig. 8)")
    fig.tight_layout()
    return fig


ALL = {
    "drift_track": drift_track,
    "misalignment": misalignment,
    "observability": observability,
    "observability_degree": observability_degree,
    "navigation_errors": navigation_errors,
    "dwell_sweep": dwell_sweep,
    "monte_carlo": monte_carlo,
    "calibration_convergence": calibration_convergence,
}
