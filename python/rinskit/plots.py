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


def _table7_schemes(results: Dict[str, Any]) -> List[str]:
    """The schemes of Table 7 (cal18, fan48) that the study calibrated, else every calibrated one."""
    done = [_scheme_of(j["id"]) for j in _jobs(results, "calibration/")]
    t7 = [s for s in ("cal18", "fan48") if s in done]
    return t7 or done


def calibration_convergence(results: Dict[str, Any], schemes: Optional[List[str]] = None):
    """Fig. 8: each estimated parameter over the last pass of the calibration with its 1σ band,
    per scheme (default: Table 7's, cal18 and fan48). Needs calibration jobs whose result has
    "series": {"t_s": [...], "parameters": {name: {"estimate": [...], "sigma": [...], "truth": x,
    "unit": u}}}."""
    schemes = schemes or _table7_schemes(results)
    jobs = [j for j in _jobs(results, "calibration/") if "series" in j["result"] and _scheme_of(j["id"]) in schemes]
    if not jobs:
        return None
    plt = _plt()
    params = list(jobs[0]["result"]["series"]["parameters"].keys())
    cols = 3
    rows = (len(params) + cols - 1) // cols
    fig, ax = plt.subplots(rows, cols, figsize=(11, 2.0 * rows), squeeze=False)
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
                tr = s["parameters"][p]["truth"]
                a.axhline(tr, color="k", lw=0.6, ls=":")
                # Past the first minutes the band is what matters: zoom on truth ± a few final 1σ.
                half = 6 * max(float(sd[-1]), 1e-12) + 0.02 * abs(tr)
                a.set_ylim(tr - half, tr + half)
            a.set_title(f"{p} [{s['parameters'][p].get('unit', '')}]", fontsize=8)
            a.tick_params(labelsize=7)
            if k // cols == rows - 1:
                a.set_xlabel(xl, fontsize=7)
    for k in range(len(params), rows * cols):
        ax[k // cols][k % cols].axis("off")
    ax[0][0].legend(fontsize=7)
    fig.suptitle("Calibration convergence with 1σ bands, the last pass (Fig. 8; dotted: truth)")
    fig.tight_layout()
    return fig


def calibration_sigma_duration(results: Dict[str, Any]):
    """Each parameter's 1σ against the calibration's duration, relative to the paper's
    48-sequence |error| (Table 7): where a line would cross 1 is the duration the paper's
    accuracy needs. Dashed: 1/√T from the longest duration."""
    td = results.get("tables", {}).get("table7_duration")
    if not td or not td.get("rows"):
        return None
    plt = _plt()
    schemes, durations = td["schemes"], np.asarray(td["durations_s"], dtype=float) / 3600.0
    nd = len(durations)
    paper_col = 2 + len(schemes) * nd
    fig, ax = plt.subplots(1, len(schemes), figsize=(5.5 * len(schemes), 4.2), sharey=True, squeeze=False)
    colours = {"eps": "C0", "nabla": "C1", "dSg": "C2", "dSa": "C3", "dMg": "C4", "dMa": "C5"}
    t_ext = np.geomspace(max(durations[-1], 1e-3), 1e4, 20)
    for i, sch in enumerate(schemes):
        a = ax[0][i]
        seen = set()
        for row in td["rows"]:
            err = row[paper_col]
            sig = np.asarray([np.nan if v is None else v for v in row[2 + i * nd: 2 + (i + 1) * nd]], dtype=float)
            if not err or not np.isfinite(sig).any():
                continue
            group = next((g for g in colours if row[0].startswith(g)), "eps")
            label = None if group in seen else group
            seen.add(group)
            a.loglog(durations, sig / err, "o-", ms=3, lw=0.8, color=colours[group], label=label)
            a.loglog(t_ext, sig[-1] / err * np.sqrt(durations[-1] / t_ext), "--", lw=0.5, color=colours[group])
        a.axhline(1.0, color="k", lw=1)
        a.text(durations[0], 1.05, "the paper's 48-sequence |error|", fontsize=7, va="bottom")
        a.set_xlabel("calibration duration after the static start [h]")
        a.set_title(sch)
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=7, ncol=3, title="parameters", title_fontsize=7)
    ax[0][0].set_ylabel("1σ / paper's |error| [ratio]")
    fig.suptitle("1σ of each parameter against the duration (dashed: 1/√T extrapolated)")
    fig.tight_layout()
    return fig


def calibration_monte_carlo(results: Dict[str, Any]):
    """The calibration Monte Carlo per parameter: mean error ± spread over the seeds, both in
    units of the filter's own mean 1σ; a consistent filter keeps the bars near ±1 (shaded)."""
    sec = results.get("sections", {}).get("calibration_monte_carlo")
    rows = [r for r in (sec or {}).get("rows", []) if "states" in r]
    if not rows:
        return None
    plt = _plt()
    names = [s["name"] for s in rows[0]["states"]]
    fig, ax = plt.subplots(figsize=(11, 4))
    ax.axhspan(-1, 1, color="0.9")
    for k, r in enumerate(rows):
        by = {s["name"]: s for s in r["states"]}
        x = np.arange(len(names)) + (k - (len(rows) - 1) / 2) * 0.25
        m = [by[n]["mean_error"] / by[n]["mean_sigma"] for n in names]
        sd = [by[n]["std_error"] / by[n]["mean_sigma"] for n in names]
        ax.errorbar(x, m, yerr=sd, fmt="o", ms=4, capsize=3,
                    label=f'{r["scheme"]}: NEES {r["nees"]:.1f} in [{r["nees_low_95"]:.1f}, {r["nees_high_95"]:.1f}]')
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names, rotation=60, fontsize=8)
    ax.set_ylabel("error / filter's 1σ [ratio]")
    ax.axhline(0, color="k", lw=0.6)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    n = rows[0]["runs"]
    ax.set_title(f"Calibration Monte Carlo over {n} seeds: mean error ± spread, in units of the filter's 1σ")
    fig.tight_layout()
    return fig


def calibrate_navigate(results: Dict[str, Any]):
    """Fig. 6-7: the paper's experiments (a)-(c): velocity and position errors of the navigation
    without the calibration (left) and after it (right, its own scale: far smaller), one colour
    per experiment."""
    jobs = [j for j in _jobs(results, "calibrate_navigate/") if "series" in j["result"]]
    if not jobs:
        return None
    plt = _plt()
    fig, ax = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    xl = "time"
    keys = (("velocity_error_E_mps", "δv_E [m/s]", 1.0), ("velocity_error_N_mps", "δv_N [m/s]", 1.0),
            ("horizontal_position_error_m", "position error [nmi]", NMI))
    for k, j in enumerate(jobs):
        s = j["result"]["series"]
        name = _scheme_of(j["id"]).replace("-", " → ")
        for c, which in enumerate(("uncalibrated", "calibrated")):
            t = np.asarray(s[which]["t_s"], dtype=float)
            x, xl = _time_axis(t)
            for r, (key, _, scale) in enumerate(keys):
                ax[r][c].plot(x, np.asarray(s[which][key], dtype=float) / scale, lw=0.9, color=f"C{k}",
                              ls="-" if k < 2 else "--", label=f"calibrate {name}")
    for r, (_, label, _) in enumerate(keys):
        for c in range(2):
            ax[r][c].set_ylabel(label)
            ax[r][c].grid(True, alpha=0.3)
    for c in range(2):
        ax[2][c].set_xlabel(xl)
    ax[0][0].set_title("uncalibrated")
    ax[0][1].set_title("calibrated and compensated")
    ax[0][1].legend(fontsize=7)
    fig.suptitle("Calibrate with one scheme, navigate with another (Fig. 6-7)")
    fig.tight_layout()
    return fig


def recalibration(results: Dict[str, Any]):
    """Re-calibration on the running scheme: the horizontal position error of A (never
    re-calibrated), B (re-calibrated on a window of the running scheme) and C (reset with the old
    values), the step and the window marked."""
    jobs = [j for j in _jobs(results, "recalibration/") if "series" in j["result"]]
    if not jobs:
        return None
    plt = _plt()
    fig, ax = plt.subplots(len(jobs), 1, figsize=(9, 3.6 * len(jobs)), squeeze=False)
    labels = {"A": "A: old values, never re-calibrated", "B": "B: re-calibrated on the running scheme",
              "C": "C: reset at the same time, old values"}
    for a, j in zip(ax[:, 0], jobs):
        r = j["result"]
        span = r["duration_s"]
        scale, xl = (3600.0, "time [h]") if span >= 3 * 3600 else (60.0, "time [min]")
        for key in ("A", "B", "C"):
            s = r["series"][key]
            a.plot(np.asarray(s["t_s"], dtype=float) / scale, np.asarray(s["horizontal_position_error_m"]) / NMI,
                   lw=0.9, label=labels[key])
        a.axvline(r["change_at_s"] / scale, color="r", ls="--", lw=1)
        a.axvspan(r["recalibrate_at_s"] / scale, (r["recalibrate_at_s"] + r["window_s"]) / scale, color="0.85")
        a.text(r["change_at_s"] / scale, a.get_ylim()[1], " errors step", color="r", va="top", fontsize=8)
        a.set_xlabel(xl)
        a.set_ylabel("position error [nmi]")
        a.set_title(f'{r["scheme"]}: re-calibration after a step of the IMU errors (grey: the window)')
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    return fig


def at_sea(results: Dict[str, Any]):
    """At sea: the horizontal position error against time on the voyage, one panel per scheme,
    one curve per mode (pure inertial, damped by the velocity log, GNSS-aided), the filter's 1σ
    band of the GNSS mode and its outage shaded. Logarithmic: metres to nautical miles."""
    jobs = [j for j in _jobs(results, "at_sea/") if "series" in j["result"]]
    if not jobs:
        return None
    plt = _plt()
    fig, ax = plt.subplots(len(jobs), 1, figsize=(11, 3.6 * len(jobs)), squeeze=False)
    labels = {"inertial": "pure inertial", "damped": "damped by the velocity log", "gnss": "GNSS-aided"}
    colours = {"inertial": "C0", "damped": "C2", "gnss": "C3"}
    for a, j in zip(ax[:, 0], jobs):
        r = j["result"]
        s = r["series"]
        t, xl = _time_axis(np.asarray(s["t_s"], dtype=float))
        scale = (t[-1] / s["t_s"][-1]) if len(t) > 1 and s["t_s"][-1] else 1.0
        for mode in r["modes_run"]:
            m = s[mode]
            e = np.maximum(np.asarray(m["horizontal_m"], dtype=float), 1e-3)
            a.plot(t, e, lw=0.9, color=colours.get(mode), label=labels.get(mode, mode))
            if "sigma_horizontal_m" in m:
                sg = np.asarray(m["sigma_horizontal_m"], dtype=float)
                a.fill_between(t, 1e-3, np.maximum(3.0 * sg, 1e-3), color=colours.get(mode), alpha=0.15,
                               label="GNSS-aided: filter's 3σ (horizontal)")
                a.plot(t, np.maximum(sg, 1e-3), lw=0.7, ls="--", color=colours.get(mode), label="filter's 1σ")
        g = r.get("gnss") or {}
        if g.get("outage_start_s") is not None:
            a.axvspan(g["outage_start_s"] * scale, g["outage_end_s"] * scale, color="0.85", zorder=0,
                      label="GNSS outage")
        a.set_yscale("log")
        a.set_xlabel(xl)
        a.set_ylabel("horizontal position error [m]")
        a.set_title(f'{r["scheme"]} on {r["trajectory"]} ({r["errors"]}, with noise, {r["rate_hz"]:g} Hz)')
        a.grid(True, alpha=0.3, which="both")
        a.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    return fig


def calibration_at_sea(results: Dict[str, Any]):
    """Calibration at sea beside the bench: each parameter's 1σ in service on the voyage over the
    same scheme's bench calibration of the same length, one panel per duration, one marker per
    scheme; above 1 the voyage sees the parameter less well than the turntable's rests do."""
    t = results.get("tables", {}).get("calibration_at_sea")
    rows = [r for r in (t or {}).get("rows", []) if r.get("parameters")]
    if not rows:
        return None
    plt = _plt()
    durations = sorted({r["duration_s"] for r in rows})
    fig, ax = plt.subplots(1, len(durations), figsize=(5.8 * len(durations), 4.2), sharey=True, squeeze=False)
    markers = ("o", "s", "^", "D", "v")
    schemes = list(dict.fromkeys(r["scheme"] for r in rows))
    for a, d in zip(ax[0], durations):
        names: List[str] = []
        for k, sch in enumerate(schemes):
            row = next((r for r in rows if r["scheme"] == sch and r["duration_s"] == d), None)
            if row is None:
                continue
            ps = [p for p in row["parameters"] if p.get("sigma_ratio")]
            if not names:
                names = [p["name"] for p in ps]
            by = {p["name"]: p["sigma_ratio"] for p in ps}
            x = np.arange(len(names)) + (k - (len(schemes) - 1) / 2) * 0.2
            a.semilogy(x, [by.get(n, np.nan) for n in names], markers[k % len(markers)], ms=4, label=sch)
        a.axhline(1.0, color="k", lw=0.8)
        a.set_xticks(range(len(names)))
        a.set_xticklabels(names, rotation=70, fontsize=7)
        a.set_title(f"after {d / 3600.0:g} h" if d >= 3600 else f"after {d / 60.0:g} min")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=7, title="scheme", title_fontsize=7)
    ax[0][0].set_ylabel("1σ at sea / 1σ on the bench [ratio]")
    fig.suptitle("Calibration at sea: each parameter's 1σ in service over the bench's (same scheme, same length)")
    fig.tight_layout()
    return fig


def sea_recalibration(results: Dict[str, Any]):
    """Continuous re-calibration at sea: the horizontal position error of the filter tracking the
    sensor states (random walks), the same filter with constant states and, from the coast on, a
    strapdown on the lab's values, with the step and the coast marked (left); the tracked
    estimate of each stepped state with its 1σ band against its truth (right)."""
    jobs = [j for j in _jobs(results, "sea_recalibration/") if "series" in j["result"]]
    if not jobs:
        return None
    plt = _plt()
    r = jobs[0]["result"]
    s = r["series"]
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2))
    span = r["duration_s"]
    scale, xl = (3600.0, "time [h]") if span >= 3 * 3600 else (60.0, "time [min]")
    labels = {"tracked": "tracked (random walks on the sensor states)", "constant": "constant sensor states",
              "lab": "the lab's values (strapdown)"}
    for key, colour in (("tracked", "C3"), ("constant", "C0"), ("lab", "C2")):
        if key not in s:
            continue
        tt = np.asarray(s[key]["t_s"], dtype=float) / scale
        ax[0].plot(tt, np.maximum(np.asarray(s[key]["horizontal_m"], dtype=float), 1e-2), lw=0.9, color=colour,
                   label=labels[key])
    if "sigma_horizontal_m" in s.get("tracked", {}):
        tt = np.asarray(s["tracked"]["t_s"], dtype=float) / scale
        ax[0].plot(tt, np.maximum(np.asarray(s["tracked"]["sigma_horizontal_m"], dtype=float), 1e-2), lw=0.7,
                   ls="--", color="C3", label="tracked: filter's 1σ")
    ax[0].axvline(r["change_at_s"] / scale, color="r", ls="--", lw=1, label="errors step")
    if r.get("coast_at_s") is not None:
        ax[0].axvspan(r["coast_at_s"] / scale, span / scale, color="0.85", zorder=0, label="coast (no GNSS)")
    ax[0].set_yscale("log")
    ax[0].set_xlabel(xl)
    ax[0].set_ylabel("horizontal position error [m]")
    ax[0].set_title(f'{r["scheme"]} on {r["trajectory"]}: re-calibration at sea')
    ax[0].grid(True, which="both", alpha=0.3)
    ax[0].legend(fontsize=7)
    tr = s["tracked"]
    tt = np.asarray(tr["t_s"], dtype=float) / scale
    stepped = [n for n, st in r["states"].items() if st["step"] != 0]
    for k, n in enumerate(stepped):
        st = r["states"][n]
        step = st["step"]
        e = (np.asarray(tr["estimate"][n], dtype=float) - st["truth_before"]) / step
        sg = np.asarray(tr["sigma"][n], dtype=float) / abs(step)
        ax[1].plot(tt, e, lw=0.9, color=f"C{k}", label=f'{n} (step {step:g} {st["unit"]})')
        ax[1].fill_between(tt, e - sg, e + sg, color=f"C{k}", alpha=0.15)
    ax[1].plot([0, r["change_at_s"] / scale, r["change_at_s"] / scale, span / scale], [0, 0, 1, 1], "k", lw=0.8,
               label="truth")
    ax[1].set_xlabel(xl)
    ax[1].set_ylabel("(tracked estimate − truth before) / step, ±1σ [ratio]")
    ax[1].set_title("the stepped states, tracked")
    ax[1].grid(True, alpha=0.3)
    ax[1].legend(fontsize=7)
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
    "calibration_sigma_duration": calibration_sigma_duration,
    "calibration_monte_carlo": calibration_monte_carlo,
    "calibrate_navigate": calibrate_navigate,
    "recalibration": recalibration,
    "at_sea": at_sea,
    "calibration_at_sea": calibration_at_sea,
    "sea_recalibration": sea_recalibration,
}


def allan(result, path: Optional[str] = None):
    """Log-log Allan deviation of the six channels (rinskit.allan's result, or the dict of
    `rinskit allan --json` / allan.json) with the confidence band and the fitted terms' slopes
    drawn over the τ range each was read from. Saves to `path` if given; returns the Figure."""
    doc = result.to_dict() if hasattr(result, "to_dict") else result
    plt = _plt()
    tau = np.asarray(doc["tau_s"], dtype=float)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    # σ(τ) of each term per unit value, in the document's units (deg/h, ug): IEEE Std 952.
    # ARW in deg/sqrt(h) -> deg/h·sqrt(s) is ×60; VRW ug/sqrt(Hz) -> ug·sqrt(s) ×1; RRW in
    # deg/h/sqrt(h) -> deg/h/sqrt(s) is /60; rate ramp in deg/h/h -> deg/h/s is /3600.
    # Quantization: sqrt(3)·Q/τ; Q in arcsec gives arcsec/s = deg/h, Q in m/s gives m/s² (/ug).
    def curve(key, value, t, gyro):
        if key == "quantization":
            return np.sqrt(3.0) * value / t / (1.0 if gyro else 9.80665e-6)
        if key in ("arw", "vrw"):
            return value * (60.0 if key == "arw" else 1.0) / np.sqrt(t)
        if key == "bias_instability":
            return 0.664 * value * np.ones_like(t)
        if key == "rrw":
            return value / 60.0 * np.sqrt(t / 3.0)
        if key == "rate_ramp":
            return value / 3600.0 * t / np.sqrt(2.0)
        return None
    for ax, group, unit in ((axes[0], ("gyro_x", "gyro_y", "gyro_z"), "deg/h"),
                            (axes[1], ("accel_x", "accel_y", "accel_z"), "ug")):
        for ch in group:
            c = doc[ch]
            dev = np.asarray(c["adev"], dtype=float)
            if not np.any(dev > 0):
                continue
            line, = ax.loglog(tau, dev, label=ch)
            ax.fill_between(tau, np.asarray(c["adev_low"], dtype=float), np.asarray(c["adev_high"], dtype=float),
                            color=line.get_color(), alpha=0.2, linewidth=0)
            for key, t in (c.get("fit") or {}).items():
                if t is None:
                    continue
                lo, hi = t["tau_range_s"]
                tt = np.geomspace(lo, hi, 20) if hi > lo else np.array([lo, lo])
                y = curve(key, t["value"], tt, ch.startswith("gyro"))
                if y is None:
                    continue
                ax.loglog(tt, y, "--", color=line.get_color(), linewidth=1.5)
        ax.set_xlabel("cluster time τ [s]")
        ax.set_ylabel(f"{doc.get('kind', 'overlapping')} Allan deviation [{unit}]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    axes[0].set_title("gyros (dashed: fitted terms over their τ ranges)")
    axes[1].set_title(f"accelerometers (bands: {100 * doc.get('confidence', 0.683):.1f}% confidence)")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def _main(argv: List[str]) -> int:
    """python -m rinskit.plots allan ALLAN.json OUT.png (used by `rinskit allan --out`)."""
    import json
    import sys
    if len(argv) != 3 or argv[0] != "allan":
        print("usage: python -m rinskit.plots allan ALLAN.json OUT.png", file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        doc = json.load(f)
    allan(doc, argv[2])
    return 0


if __name__ == "__main__":
    import sys
    raise SystemExit(_main(sys.argv[1:]))
