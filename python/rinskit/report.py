"""The study report: one self-contained HTML page (figures embedded as PNG, nothing fetched to
view it) written from OUT/results.json, beside it as OUT/report.html.

    python3 -m rinskit.report OUT        (what `rinskit study` runs)
    rinskit.report.write("out/paper")

The first screen is the summary of the candidate schemes on the metrics that decide; then the
sections, each of the paper's tables beside the paper's values with its errata marked; the job
list is the appendix. The figures are rinskit.plots', the same a notebook gets.
"""
from __future__ import annotations

import base64
import html
import io
import json
import math
import os
import sys
from typing import Any, Dict, List, Optional, Sequence

from . import plots

CSS = """
body{font-family:system-ui,-apple-system,'DejaVu Sans',sans-serif;margin:0 auto;max-width:1180px;padding:1.2em;color:#1c1c1c}
h1{font-size:1.5em;margin:.2em 0}h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:2em}h3{font-size:1.02em}
table{border-collapse:collapse;margin:.6em 0;font-size:.86em}th,td{border:1px solid #d0d0d0;padding:.22em .5em;text-align:right}
th{background:#f2f2f2}td.l,th.l{text-align:left}td.best{background:#dff3df;font-weight:600}
td.erratum{background:#fff1c9}td.fail{color:#b00020}.note{color:#555;font-size:.86em;max-width:62em}
img{max-width:100%;border:1px solid #eee}nav a{margin-right:.8em;font-size:.9em}.errata li{margin:.3em 0}
.unavailable{background:#f6f6f6;border-left:4px solid #999;padding:.5em 1em;color:#444}
sup a{text-decoration:none}
"""

# After loading, the page checks that every figure decoded and every table has rows, and says so
# in <body data-render-check> (the report's test reads it in headless Chromium).
CHECK_JS = """
window.addEventListener('load',function(){var bad=[];var imgs=document.images;
for(var i=0;i<imgs.length;i++){if(!imgs[i].complete||imgs[i].naturalWidth===0){bad.push('img:'+imgs[i].alt);}}
var tables=document.querySelectorAll('table');for(var k=0;k<tables.length;k++){
if(tables[k].querySelectorAll('tbody tr').length===0){bad.push('table:'+(tables[k].id||k));}}
document.body.setAttribute('data-render-check',bad.length?('bad '+bad.join(' ')):('ok '+imgs.length+' figures '+tables.length+' tables'));});
"""


def _esc(x: Any) -> str:
    return html.escape(str(x))


def fmt(v: Any, digits: int = 3) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v == 0:
            return "0"
        if not math.isfinite(v):
            return "–"
        a = abs(v)
        if a >= 1e5 or a < 1e-5:
            return f"{v:.{digits}e}"
        if a >= 10 ** digits:
            return f"{v:.0f}"
        return f"{v:.{digits}g}" if a < 1 else f"{v:.{max(digits, 1)}g}"
    return str(v)


def table(columns: Sequence[str], rows: Sequence[Sequence[Any]], tid: str = "", marks: Optional[Dict] = None,
          classes: Optional[Dict] = None, left: int = 1) -> str:
    """An HTML table; marks[(row, col)] = erratum id adds a marked cell with a link to it."""
    marks = marks or {}
    classes = classes or {}
    h = [f'<table id="{_esc(tid)}"><thead><tr>']
    h += [f'<th class="{"l" if i < left else ""}">{_esc(c)}</th>' for i, c in enumerate(columns)]
    h.append("</tr></thead><tbody>")
    for r, row in enumerate(rows):
        h.append("<tr>")
        for c, cell in enumerate(row):
            cls = ["l"] if c < left else []
            extra = ""
            if (r, c) in marks:
                cls.append("erratum")
                extra = f'<sup><a href="#erratum-{_esc(marks[(r, c)])}" title="erratum">†</a></sup>'
            if (r, c) in classes:
                cls.append(classes[(r, c)])
            text = cell if isinstance(cell, str) else fmt(cell)
            h.append(f'<td class="{" ".join(cls)}">{_esc(text)}{extra}</td>')
        h.append("</tr>")
    h.append("</tbody></table>")
    return "".join(h)


def figure(fig, alt: str) -> str:
    if fig is None:
        return ""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plots._plt().close(fig)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return f'<p><img alt="{_esc(alt)}" src="data:image/png;base64,{data}"></p>'


def errata_links(t: Dict[str, Any]) -> str:
    ids = [e["id"] for e in t.get("errata", [])]
    if not ids:
        return ""
    return '<p class="note">Errata of the paper that apply: ' + ", ".join(
        f'<a href="#erratum-{_esc(i)}">{_esc(i)}</a>' for i in ids) + ".</p>"


def marks_of(t: Dict[str, Any]) -> Dict:
    return {(e["row"] - 1, e["column"]): e["id"] for e in t.get("errata", []) if "row" in e and "column" in e}


def job(results: Dict[str, Any], jid: str) -> Optional[Dict[str, Any]]:
    for j in results.get("jobs", []):
        if j["id"] == jid:
            return j
    return None


def summary_section(r: Dict[str, Any], timings: Optional[Dict[str, float]] = None) -> str:
    s = r["summary"]
    names = [row["scheme"] for row in s["rows"]]
    rows, classes = [], {}
    # A scheme that holds no design principle does not modulate (e.g. "none"): it is shown, but
    # never the best of a row (its zero sawtooth is no merit).
    ranked = [row.get("principles_held") != 0 for row in s["rows"]]
    for c in s["columns"]:
        vals = [row.get(c["key"]) for row in s["rows"]]
        if all(v is None for v in vals):
            continue
        i = len(rows)
        rows.append([f'{c["label"]} [{c["unit"]}]'] + vals)
        nums = [(k, v) for k, v in enumerate(vals)
                if ranked[k] and isinstance(v, (int, float)) and not isinstance(v, bool)]
        if len(nums) > 1 and c["better"] != "none":
            key = (lambda kv: abs(kv[1])) if c["better"] == "lower_abs" else (lambda kv: kv[1])
            best = (max if c["better"] == "higher" else min)(nums, key=key)
            for k, v in nums:
                if key((k, v)) == key(best):
                    classes[(i, k + 1)] = "best"
    failed = [row for row in s["rows"] if row.get("principles_failed")]
    out = ['<h2 id="summary">Summary: the candidate schemes on the metrics that decide</h2>',
           table(["metric"] + names, rows, "summary-table", classes=classes),
           f'<p class="note">{_esc(s["note"])} Green: the best value of the row among the schemes that modulate. ']
    for row in failed:
        out.append(f'{_esc(row["scheme"])} fails principles {", ".join(row["principles_failed"])}. ')
    ref = s.get("calibration_reference")
    if ref:
        out.append(f"Calibration: each scheme's 1σ relative to {_esc(ref)}'s, averaged over the 21 parameters of "
                   "Table 7, and the worst error of one seed in units of its own 1σ (see Calibration).")
    out.append("</p>")
    findings = _cal_findings(r, timings or {})
    if findings:
        out.append('<p class="note"><b>Calibration at a glance</b></p><ul class="note">' +
                   "".join(f"<li>{_esc(x)}</li>" for x in findings) + "</ul>")
    return "".join(out)


def modulation_section(r: Dict[str, Any]) -> str:
    t = r.get("tables", {})
    out = ['<h2 id="modulation">Modulation (paper sections 2-3.1)</h2>']
    if "table2" in t:
        t2 = t["table2"]
        out.append(f"<h3>{_esc(t2['title'])}</h3>")
        out.append(table(t2["columns"], t2["rows"], "table2", marks=marks_of(t2)))
        out.append(errata_links(t2))
    if "eq9" in t:
        e = t["eq9"]
        out.append(f"<h3>{_esc(e['title'])}</h3>")
        out.append(table(["integral", "Δφ_E", "Δφ_N", "Δφ_U"],
                         [["∫₀^(T/2)"] + e["first_half"], ["∫_(T/2)^T"] + e["second_half"], ["∫₀^T"] + e["period"]],
                         "eq9"))
        out.append(errata_links(e))
    if "table3" in t:
        t3 = t["table3"]
        out.append(f"<h3>{_esc(t3['title'])}</h3>")
        rows = [list(x) for x in t3["rows"]]
        rows.append(["mean (rinskit)"] + t3["mean"]["rinskit"])
        rows.append(["mean (paper)"] + t3["mean"]["paper"])
        out.append(table(t3["columns"], rows, "table3", marks=marks_of(t3)))
        out.append(f'<p class="note">The means {"match" if t3.get("matches") else "do NOT match"} the paper. '
                   f'The physical fan48 (a stop after every 90°) has mean {_esc(t3.get("fan48_physical_mean", "–"))}.</p>')
        out.append(errata_links(t3))
    mods = [j for j in r.get("jobs", []) if j["id"].startswith("modulation/") and j.get("result")
            and j["id"] != "modulation/fan48-table3"]
    if mods:
        out.append("<h3>Section 2.2: the six design principles</h3>")
        names = [j["result"]["scheme"] for j in mods]
        rows, classes = [], {}
        for k in range(6):
            p0 = mods[0]["result"]["principles"][k]
            row = [f'{p0["id"]} {p0["title"]}']
            for c, j in enumerate(mods):
                holds = j["result"]["principles"][k]["holds"]
                row.append("holds" if holds else "fails")
                if not holds:
                    classes[(k, c + 1)] = "fail"
            rows.append(row)
        out.append(table(["principle"] + names, rows, "principles", classes=classes))
        out.append("<h3>Sawtooth velocity errors with the study's IMU</h3>")
        rows = [[j["result"]["scheme"], j["result"]["sawtooth_mps"]["mean_east"], j["result"]["sawtooth_mps"]["peak_east"],
                 j["result"]["sawtooth_mps"]["mean_north"], j["result"]["sawtooth_mps"]["peak_north"],
                 j["result"]["period_s"] / 60.0] for j in mods]
        out.append(table(["scheme", "mean δv_E [m/s]", "peak |δv_E| [m/s]", "mean δv_N [m/s]", "peak |δv_N| [m/s]",
                          "period [min]"], rows, "sawtooth"))
        out.append(figure(plots.drift_track(r), "Fig. 2 drift track"))
    f3 = plots.misalignment(r)
    if f3 is not None:
        out.append('<h3 id="fig3">Fig. 3: platform misalignment over an hour</h3>')
        rows = [[j["result"]["scheme"], j["result"]["max_abs_phi_N_arcsec"], j["result"]["mean_phi_N_arcsec"]]
                for j in r["jobs"] if j["id"].startswith("misalignment/") and j.get("result")]
        out.append(table(["scheme", "max |φ_N| [arcsec]", "mean φ_N [arcsec]"], rows, "fig3"))
        out.append('<p class="note">The paper: both the mean and the maximum are smaller for the 48-sequence '
                   "scheme than for the 16-sequence one.</p>")
        out.append(figure(f3, "Fig. 3 misalignment"))
    return "".join(out)


def observability_section(r: Dict[str, Any]) -> str:
    t = r.get("tables", {})
    out = ['<h2 id="observability">Observability (section 3.2)</h2>']
    if "table4" in t:
        t4 = t["table4"]
        out.append(f"<h3>{_esc(t4['title'])}</h3>")
        out.append(table(t4["columns"], t4["rows"], "table4", marks={(i, 2): "table4-counting" for i in range(len(t4["rows"]))}))
        out.append(f'<p class="note">rinskit {"reproduces" if t4.get("matches") else "does NOT reproduce"} both columns.</p>')
        out.append(errata_links(t4))
    if "table5" in t:
        t5 = t["table5"]
        out.append(f"<h3>{_esc(t5['title'])}</h3>")
        out.append(table(t5["columns"], t5["rows"], "table5"))
        out.append(f'<p class="note">Largest difference: fan48 {t5["worst_fan48_percent"]:.1f}%, cal18 '
                   f'{t5["worst_cal18_percent"]:.1f}% (see docs/observability.md for why cal18 differs).</p>')
        out.append(errata_links(t5))
    out.append(figure(plots.observability(r), "Table 4 ranks and spectrum"))
    obs = [j for j in r.get("jobs", []) if j["id"].startswith("observability/") and j.get("result")
           and "sigma_ratio" in j["result"]]
    if obs:
        out.append("<h3>A real per-parameter degree of observability (covariance analysis)</h3>")
        states = list(obs[0]["result"]["sigma_ratio"].keys())
        rows = [[s] + [j["result"]["sigma_ratio"][s] for j in obs] for s in states if not s.startswith(("phi", "dv", "dL", "dl", "dh"))]
        out.append(table(["state"] + [f'{j["result"]["scheme"]} σ/σ0' for j in obs], rows, "degree"))
        out.append(figure(plots.observability_degree(r), "covariance sigma ratio"))
    return "".join(out)


def navigation_section(r: Dict[str, Any]) -> str:
    t = r.get("tables", {})
    sec = r.get("sections", {})
    nav = r["study"]["navigation"]
    out = ['<h2 id="navigation">Navigation over days (section 4.1.1)</h2>',
           f'<p class="note">{nav["duration_s"] / 3600:.4g} h at {nav["rate_hz"]:g} Hz, start from the {nav["init"]}, '
           f'error model {_esc(r["study"]["errors"])}, no noise, errors against the truth every second.</p>']
    if "fig4" in t:
        f4 = t["fig4"]
        out.append(f"<h3>{_esc(f4['title'])}</h3>")
        out.append(table(f4["columns"], f4["rows"], "fig4-table"))
        out.append(errata_links(f4))
    out.append(figure(plots.navigation_errors(r), "Fig. 4 navigation errors"))
    if "dwell_sweep" in sec:
        d = sec["dwell_sweep"]
        out.append('<h3 id="dwell">The dwell sweep and the Schuler period</h3>')
        schemes = sorted({k for row in d["rows"] for k in row if k not in ("dwell_s",) and not k.startswith("period_min_")})
        rows = [[row["dwell_s"]] + [row.get("period_min_" + s) for s in schemes] + [row.get(s) for s in schemes]
                for row in d["rows"]]
        out.append(table(["dwell [s]"] + [f"{s} period [min]" for s in schemes] + [f"{s} max position [nmi]" for s in schemes],
                         rows, "dwell-table"))
        out.append(figure(plots.dwell_sweep(r), "dwell sweep"))
    if "error_terms" in sec:
        e = sec["error_terms"]
        schemes = [k for k in e["rows"][0] if k != "term"]
        out.append("<h3>One error source at a time: max position error [nmi]</h3>")
        out.append(table(["error term"] + schemes, [[row["term"]] + [row.get(s) for s in schemes] for row in e["rows"]],
                         "terms-table"))
    if "monte_carlo" in sec:
        m = sec["monte_carlo"]
        out.append("<h3>With noise: Monte Carlo over seeds</h3>")
        rows = []
        for row in m["rows"]:
            cells = [row["scheme"], row["runs"]]
            for k in ("max_abs_dv_e_mps", "max_abs_dv_n_mps", "max_position_nmi"):
                v = row.get(k)
                cells.append("–" if not v else f'{v["mean"]:.3f} ± {v["sd"]:.3f} ({v["min"]:.3f} … {v["max"]:.3f})')
            rows.append(cells)
        out.append(table(["scheme", "runs", "max |δv_E| [m/s]", "max |δv_N| [m/s]", "max position [nmi]"], rows, "mc-table"))
        out.append(figure(plots.monte_carlo(r), "Monte Carlo error bars"))
    return "".join(out)


def real_data_section(r: Dict[str, Any]) -> str:
    sec = r.get("sections", {}).get("real_data")
    if not sec:
        return ""
    rows = []
    for row in sec["rows"]:
        a = row.get("result")
        if not a:
            rows.append([row["id"], "failed: " + row.get("error", ""), "", "", ""])
            continue
        rows.append([f'{a["record"]} {a["window_end_s"] - a["fine_duration_s"]:.0f}…{a["window_end_s"]:.0f} s',
                     f'{a["pitch_deg"]:.4f} ± {a["sigma_pitch_deg"]:.4f}', f'{a["roll_deg"]:.4f} ± {a["sigma_roll_deg"]:.4f}',
                     f'{a["heading_deg"]:.3f} ± {a["sigma_heading_deg"]:.3f}', ", ".join(f"{x:+.4f}" for x in a["gyro_bias_deg_per_h"])])
    return ('<h2 id="real-data">Real data: alignment of a recording</h2>' +
            table(["window", "pitch [deg]", "roll [deg]", "heading [deg]", "gyro bias [deg/h]"], rows, "real-data") +
            '<p class="note">Coarse double-vector alignment, then the zero-velocity Kalman filter (docs/alignment.md).</p>')


def noise_section(r: Dict[str, Any]) -> str:
    """The Allan deviation of each real record and its white-noise term beside the error model's
    (sections.noise of results.json; the deviation itself from the allan job's result)."""
    sec = r.get("sections", {}).get("noise")
    if not sec:
        return ""
    rows, findings, figs = [], [], []
    for row in sec["rows"]:
        if "channel" not in row:
            rows.append([row["id"], "failed: " + row.get("error", ""), "", "", "", ""])
            continue
        f = row["fitted"]
        fitted = "not identifiable" if f is None else f'{fmt(f["value"])} ± {fmt(f["sigma"], 2)}'
        tau = "" if f is None else f' (τ {fmt(f["tau_range_s"][0])}–{fmt(f["tau_range_s"][1])} s)'
        rows.append([f'{row["record"]} {row["channel"]}', f'{row["term"].upper()} [{row["unit"]}]', fitted + tau,
                     row["reference"], row["ratio"], ", ".join(row["identifiable"]) or "none"])
        findings.append(f'<li><b>{_esc(row["record"])} {_esc(row["channel"])}</b>: {_esc(row["finding"])}</li>')
    for jid in dict.fromkeys(row["id"] for row in sec["rows"]):
        j = job(r, jid)
        if j and j.get("result"):
            figs.append(figure(plots.allan(j["result"]), f"Allan deviation of {j['result']['record']}"))
    ref = next((row["reference_errors"] for row in sec["rows"] if "reference_errors" in row), "the error model")
    return ('<h2 id="noise">Noise of the real recording</h2>'
            f'<p class="note">The overlapping Allan deviation of each real-data record and the noise terms fitted to '
            f'it (docs/noise.md), the white-noise term beside {_esc(ref)}\'s'
            + (" (Table 6: 0.002 deg/√h; 5 µg/√Hz, rinskit's choice)" if ref == "fan2021-table6" else "")
            + '. The record\'s length bounds τ, so only some terms are identifiable.</p>' +
            table(["channel", "term", "fitted ± 1σ", ref, "ratio", "identifiable terms"], rows, "noise-table", left=2) +
            "<ul>" + "".join(findings) + "</ul>" + "".join(figs))


def _hours(seconds: float) -> str:
    return f"{seconds / 3600:.3g} h" if seconds >= 3600 else f"{seconds / 60:.3g} min"


def _cal_findings(r: Dict[str, Any], timings: Dict[str, float]) -> List[str]:
    """One line per calibration result that decides, for the summary and the section."""
    t, sec = r.get("tables", {}), r.get("sections", {})
    out = []
    t7 = t.get("table7", {})
    q = t7.get("sigma_ratio_fan48_to_cal18")
    if q:
        out.append(f'Table 7 ({_hours(t7["duration_s"])} after a {_hours(t7["static_start_s"])} rest, one seed): '
                   f'fan48\'s 1σ is {q["mean"]:.2f} × cal18\'s on average ({q["fan48_smaller"]} of {q["parameters"]} '
                   "parameters smaller).")
    td = t.get("table7_duration", {})
    for sch, h in td.get("hours_needed", {}).items():
        out.append(f"To reach the paper's 48-sequence accuracy {sch} would need about {fmt(h['median_h'])} h of "
                   f"calibration (median over the parameters; {fmt(h['min_h'])} h for {h['min_parameter']} to "
                   f"{fmt(h['max_h'])} h for {h['max_parameter']}), if 1σ keeps falling as 1/√T.")
    for row in sec.get("calibration_monte_carlo", {}).get("rows", []):
        if "nees" in row:
            inside = row["nees_low_95"] <= row["nees"] <= row["nees_high_95"]
            out.append(f'Monte Carlo, {row["scheme"]}, {row["runs"]} seeds: mean NEES {row["nees"]:.1f} '
                       f'({"within" if inside else "OUTSIDE"} its 95% bounds {row["nees_low_95"]:.1f}–'
                       f'{row["nees_high_95"]:.1f}).')
    for row in sec.get("calibrate_navigate", {}).get("rows", []):
        if "calibrated" in row:
            out.append(f'Experiment ({row["experiment"] or "–"}), calibrate with {row["calibration_scheme"]}, navigate '
                       f'{_hours(row["duration_s"])} with {row["navigation_scheme"]}: max position error '
                       f'{fmt(row["calibrated"]["max_position_nmi"])} nmi calibrated against '
                       f'{fmt(row["uncalibrated"]["max_position_nmi"])} nmi uncalibrated.')
    for row in sec.get("recalibration", {}).get("rows", []):
        if "B" in row:
            out.append(f'Re-calibration on the running {row["scheme"]} after the IMU\'s errors step: max position error '
                       f'after the window {fmt(row["B"]["max_position_nmi"])} nmi re-calibrated (B), '
                       f'{fmt(row["A"]["max_position_nmi"])} nmi with the old values (A), '
                       f'{fmt(row["C"]["max_position_nmi"])} nmi reset with the old values (C).')
    for row in sec.get("psins_record", {}).get("rows", []):
        if "groups" in row:
            wall = timings.get(row["id"])
            speed = f", {row['psins_seconds'] / wall:.0f} × faster than PSINS's {row['psins_seconds']:.0f} s" \
                if wall else ""
            out.append(f'PSINS\'s fan48 record: rinskit is {"closer to the truth than PSINS in every group" if row["closer_in_every_group"] else "NOT closer than PSINS in every group"}{speed}.')
    return out


def calibration_section(r: Dict[str, Any], timings: Optional[Dict[str, float]] = None) -> str:
    timings = timings or {}
    t = r.get("tables", {})
    t7 = t.get("table7")
    cal = r["study"].get("calibration", {})
    out = ['<h2 id="calibration">Calibration (section 4.1.2, Table 7, Fig. 8)</h2>']
    if not t7 or t7.get("status") != "done":
        msg = (t7 or {}).get("message", "")
        out.append(f'<p class="unavailable">No calibration result: {_esc(msg or "the section did not run")}.</p>')
        return "".join(out)
    if cal:
        out.append(f'<p class="note">A simulated record of each scheme: a {_hours(cal["static_start_s"])} rest, then '
                   f'{_hours(cal["duration_s"])} of the scheme, true errors {_esc(cal["errors"])} with Table 6\'s noise '
                   f'(gyro ARW 0.002°/√h), seed {cal["seed"]}, the same noise for every scheme; zero-velocity '
                   "measurements while the IMU rests, passes with feedback until the corrections fall below 1% of 1σ. "
                   "The paper gives no duration: the study takes a working day on the turntable, and shows below how "
                   "each 1σ falls with the duration and what duration the paper's 48-sequence column would need.</p>")
    if t7.get("rows"):
        out.append('<h3 id="table7">Table 7: the paper\'s estimates beside rinskit\'s</h3>')
        # Mark rinskit's errors beyond 3σ: a single seed's error should be within its own 1σ scale.
        classes = {}
        cols = t7["columns"]
        for i, row in enumerate(t7["rows"]):
            for e, sd in ((7, 8), (12, 13)):
                if isinstance(row[e], (int, float)) and isinstance(row[sd], (int, float)) and abs(row[e]) > 3 * row[sd]:
                    classes[(i, e)] = "fail"
        out.append(table(cols, t7["rows"], "table7", left=2, classes=classes))
        wz = t7.get("worst_error_over_sigma", {})
        wz_text = "; ".join(f'{k}: {v["value"]:.2f} ({v["parameter"]})' for k, v in wz.items())
        out.append(f'<p class="note">{_esc(t7.get("note", ""))}. Worst |error| / 1σ of this seed: {_esc(wz_text)} '
                   "(red: beyond 3σ). The paper's \"its error\" columns are its estimate less its actual value.</p>")
    nf = t.get("table7_noise_free")
    if nf and nf.get("rows"):
        out.append('<h3 id="noise-free">Noise free: every injected parameter recovered</h3>')
        rows, classes = [], {}
        for i, row in enumerate(nf["rows"]):
            if "error" in row:
                rows.append([row["scheme"], "failed: " + row["error"], "", "", "", ""])
                continue
            rows.append([row["scheme"], _hours(row["duration_s"]), row["worst_relative_error_percent"],
                         row["worst_parameter"], row["limit_percent"], row["within_limit"]])
            classes[(i, 5)] = "best" if row["within_limit"] else "fail"
        out.append(table(["scheme", "record", "worst |error| / truth [%]", "at", "limit [%]", "within"], rows,
                         "noise-free", classes=classes))
        out.append(f'<p class="note">{_esc(nf["note"])}.</p>')
    fig = plots.calibration_convergence(r)
    if fig is not None:
        out.append('<h3 id="fig8">Fig. 8: convergence of the estimates with their 1σ bands</h3>')
        out.append(figure(fig, "Fig. 8 calibration convergence"))
    td = t.get("table7_duration")
    if td and td.get("rows"):
        out.append('<h3 id="sigma-duration">1σ against the duration, and the duration the paper\'s accuracy needs</h3>')
        out.append(table(td["columns"], td["rows"], "sigma-duration", left=2))
        ratio = td.get("sigma_ratio_fan48_to_cal18", {})
        if ratio:
            out.append('<p class="note">fan48\'s 1σ relative to cal18\'s (mean over the 21 parameters): ' + "; ".join(
                f'{k}: {v["mean"]:.2f} ({v["fan48_smaller"]} of {v["parameters"]} smaller)' for k, v in ratio.items())
                + ".</p>")
        out.append(f'<p class="note">{_esc(td.get("note", ""))}.</p>')
        out.append(figure(plots.calibration_sigma_duration(r), "1 sigma against duration"))
    return "".join(out)


def calibration_consistency_section(r: Dict[str, Any]) -> str:
    sec = r.get("sections", {}).get("calibration_monte_carlo")
    if not sec:
        return ""
    out = ['<h2 id="calibration-mc">Calibration Monte Carlo: is each error consistent with its own 1σ?</h2>']
    done = [row for row in sec["rows"] if "states" in row]
    for row in sec["rows"]:
        if "states" not in row:
            out.append(f'<p class="unavailable">{_esc(row["scheme"])}: {_esc(row.get("error", ""))}</p>')
    if done:
        out.append(table(["scheme", "seeds", "mean NEES (21 sensor states)", "95% bounds", "consistent"],
                         [[row["scheme"], row["runs"], row["nees"], f'{row["nees_low_95"]:.1f} … {row["nees_high_95"]:.1f}',
                           row["nees_low_95"] <= row["nees"] <= row["nees_high_95"]] for row in done],
                         "calibration-nees"))
        names = [st["name"] for st in done[0]["states"]]
        cols = ["parameter", "unit", "truth"]
        for row in done:
            cols += [f'{row["scheme"]} mean error', f'{row["scheme"]} spread', f'{row["scheme"]} mean 1σ',
                     "spread / 1σ", "mean error / (1σ/√N)"]
        rows, classes = [], {}
        for i, n in enumerate(names):
            first = {st["name"]: st for st in done[0]["states"]}[n]
            cells = [n, first["unit"], first["truth"]]
            for row in done:
                st = {x["name"]: x for x in row["states"]}.get(n)
                lo, hi = row["spread_bounds_95"]
                if st is None:
                    cells += [None] * 5
                    continue
                c0 = len(cells)
                cells += [st["mean_error"], st["std_error"], st["mean_sigma"], st["spread_over_sigma"], st["mean_error_z"]]
                if lo is not None and hi is not None and not lo <= st["spread_over_sigma"] <= hi:
                    classes[(i, c0 + 3)] = "fail"
                if abs(st["mean_error_z"]) > 1.96:
                    classes[(i, c0 + 4)] = "fail"
            rows.append(cells)
        out.append(table(cols, rows, "calibration-mc", left=2, classes=classes))
        for row in done:
            out.append(f'<p class="note">{_esc(row["summary"])}</p>')
        lo, hi = done[0]["spread_bounds_95"]
        out.append(f'<p class="note">Red: outside the 95% bounds of a consistent filter (spread / 1σ in '
                   f"[{fmt(lo)}, {fmt(hi)}] for {done[0]['runs']} seeds, |mean error| below 1.96 σ/√N); at that level "
                   "about one state in twenty falls outside by chance. The spread is the sample standard deviation "
                   "of the error over the seeds, in the parameter's unit.</p>")
    out.append(figure(plots.calibration_monte_carlo(r), "calibration Monte Carlo error bars"))
    low = [row["scheme"] for row in done if row["nees"] < row["nees_low_95"]]
    high = [row["scheme"] for row in done if row["nees"] > row["nees_high_95"]]
    why = []
    if low:
        why.append(f"The mean NEES of {', '.join(low)} is below its bounds: the filter is pessimistic there (its 1σ "
                   "larger than its errors), most in the parameters whose spread / 1σ is below 1, the accelerometer "
                   "scale factors above all. The cause is not established (docs/calibration.md, Consistency: the "
                   "zero-velocity measurements' 1σ changes the NEES but not the accelerometer scale factors' "
                   "spread / 1σ). The likely cause "
                   "is the prior on the position (0.1 m): a height error is a gravity error the filter cannot tell "
                   "from a common accelerometer scale factor, so it keeps a floor under their 1σ (see their 1σ level "
                   "off against the duration above) that the simulation, whose site is exact, does not have.")
    if high:
        why.append(f"The mean NEES of {', '.join(high)} is above its bounds: the filter is optimistic there (its 1σ "
                   "smaller than its errors): an effect its model leaves out (the strapdown's own integration error "
                   "at this rate, the linearisation about the previous pass's estimate) adds errors it does not "
                   "count.")
    if not low and not high:
        why.append("Every mean NEES is within its bounds: the filter's 1σ is what its errors are, as a whole. "
                   "Single parameters outside their bounds are as many as chance gives at the 95% level.")
    out.append('<p class="note">' + _esc(" ".join(why)) + "</p>")
    return "".join(out)


def calibrate_navigate_section(r: Dict[str, Any]) -> str:
    sec = r.get("sections", {}).get("calibrate_navigate")
    if not sec:
        return ""
    out = ['<h2 id="calibrate-navigate">Calibrate with one scheme, navigate with another (section 4.2, Fig. 6-7)</h2>',
           '<p class="note">The paper\'s experiments: (a) calibrate with cal18, navigate with yuan16; (b) calibrate '
           "with cal18, navigate with fan48; (c) calibrate and navigate with fan48. The calibration record is the "
           "calibration section's (with noise); the navigation runs with the calibration's true errors, compensated "
           "with its estimate, beside the same run uncompensated.</p>"]
    jobs = [job(r, row["id"]) for row in sec["rows"]]
    noisy = [j for j in jobs if j and j["spec"]["run"].get("noise")]
    out.append('<p class="note">' + ("The navigation runs have the gyro and accelerometer noise of the error model: "
                                     "over days its angle random walk weighs beside what the calibration left."
                                     if noisy else
                                     "The navigation runs have no noise (the study's calibrate_navigate."
                                     "navigation_noise): over days the angle random walk, not what the calibration "
                                     "left, would decide; the difference is the calibration's.") + "</p>")
    rows = []
    for row in sec["rows"]:
        if "error" in row:
            rows.append([row["experiment"], row["calibration_scheme"], row["navigation_scheme"], "failed: " + row["error"],
                         "", "", "", "", "", ""])
            continue
        c, u = row["calibrated"], row["uncalibrated"]
        rows.append([row["experiment"] or "–", row["calibration_scheme"], row["navigation_scheme"],
                     _hours(row["duration_s"]), c["max_abs_dv_e_mps"], u["max_abs_dv_e_mps"], c["max_abs_dv_n_mps"],
                     u["max_abs_dv_n_mps"], c["max_position_nmi"], u["max_position_nmi"]])
    out.append(table(["exp.", "calibrate with", "navigate with", "navigation", "max |δv_E| calibrated [m/s]",
                      "uncalibrated [m/s]", "max |δv_N| calibrated [m/s]", "uncalibrated [m/s]",
                      "max position calibrated [nmi]", "uncalibrated [nmi]"], rows, "calibrate-navigate", left=3))
    out.append(figure(plots.calibrate_navigate(r), "Fig. 6-7 calibrate then navigate"))
    return "".join(out)


def recalibration_section(r: Dict[str, Any]) -> str:
    sec = r.get("sections", {}).get("recalibration")
    if not sec:
        return ""
    out = ['<h2 id="recalibration">Re-calibration on the running scheme</h2>']
    for row in sec["rows"]:
        if "error" in row:
            out.append(f'<p class="unavailable">{_esc(row["id"])}: {_esc(row["error"])}</p>')
            continue
        st = row["step"]
        names = {"gyro_bias_deg_h": ("gyro bias", "deg/h"), "gyro_scale_factor_ppm": ("gyro scale factor", "ppm"),
                 "accel_bias_ug": ("accelerometer bias", "ug"), "accel_scale_factor_ppm": ("accelerometer scale factor", "ppm")}
        steps = "; ".join(f"{names.get(k, (k, ''))[0]} {', '.join(f'{x:g}' for x in v)} {names.get(k, ('', ''))[1]}"
                          for k, v in st.items() if any(x != 0 for x in v))
        spec = (job(r, row["id"]) or {}).get("spec", {})
        noise = "with Table 6's noise" if spec.get("noise") else "without noise (the study's recalibration.noise)"
        out.append(f'<p class="note">{_esc(row["scheme"])} runs {_hours(row["duration_s"])} on a static base, {noise}, '
                   f'and is never stopped or switched. At {_hours(row["change_at_s"])} the IMU\'s errors step ({_esc(steps)}); the '
                   f'system re-calibrates on the {_hours(row["window_s"])} window from {_hours(row["recalibrate_at_s"])} of '
                   f'the same running scheme ({row["passes"]} passes, worst |error| / 1σ of the new values '
                   f'{fmt(row["recalibration_worst_z"])} at {_esc(row["recalibration_worst_z_parameter"])}) and navigates '
                   "on from the window's end with the new values (B), beside the run that keeps the old values (A) and "
                   "the run reset at the same time with the old values (C): B against C is what the re-calibration "
                   "itself brings. Errors from the window's end to the run's end:</p>")
        rows = [[k, row[k]["max_position_nmi"], row[k]["final_position_nmi"], row[k]["max_abs_dv_e_mps"],
                 row[k]["max_abs_dv_n_mps"]] for k in ("A", "B", "C")]
        out.append(table(["run", "max position [nmi]", "final position [nmi]", "max |δv_E| [m/s]", "max |δv_N| [m/s]"],
                         rows, f'recalibration-{row["scheme"]}'))
    out.append(figure(plots.recalibration(r), "re-calibration"))
    return "".join(out)


AT_SEA_EFFECT_LABELS = {"static": "static base (the voyage's start)", "moored": "moored in the sea state",
                        "voyage": "the voyage", "voyage_isolated": "the voyage, heading isolation"}


def at_sea_section(r: Dict[str, Any]) -> str:
    sec = r.get("sections", {}).get("at_sea")
    if not sec:
        return ""
    st = r["study"].get("at_sea", {})
    out = ['<h2 id="at-sea">At sea</h2>']
    rows = sec.get("rows", [])
    if rows:
        o_start, o_len = st.get("outage_start_s"), st.get("outage_length_s")
        outage = (f"a GNSS outage of {_hours(o_len)} from {_hours(o_start)}" if o_len else "no GNSS outage")
        out.append(f'<p class="note">The {_esc(st.get("trajectory", "ocean-3d"))} voyage ({_hours(st.get("duration_s", 0))}, '
                   f'{st.get("rate_hz", 20):g} Hz) with {_esc(r["study"]["errors"])}\'s errors and noise, started from '
                   "the truth, navigated three ways on the same samples: pure inertial (vertical channel held at sea "
                   "level), damped (the Schuler loop damped with ζ = 0.5 by a velocity log of 0.05 m/s noise, "
                   "aid/aided_navigator.hpp) and GNSS-aided (1 Hz fixes of 1 m and 0.05 m/s with the antenna's lever "
                   f"arm, the 30-state filter of docs/aiding.md, {outage}, during which a sea-level vertical "
                   "reference holds the height).</p>")
        trs = []
        for row in rows:
            if "error" in row:
                out.append(f'<p class="unavailable">{_esc(row["id"])}: {_esc(row["error"])}</p>')
                continue
            for mode, m in row["modes"].items():
                o = m.get("outage", {})
                trs.append([row["scheme"], mode, m["max_horizontal_position_error_m"], m["max_horizontal_position_error_nmi"],
                            m["final_horizontal_position_error_m"], o.get("end_horizontal_m"),
                            o.get("end_sigma_horizontal_m"), o.get("after_max_horizontal_m"), m.get("max_error_to_sigma")])
        if trs:
            out.append(table(["scheme", "mode", "max position [m]", "max position [nmi]", "final [m]",
                              "at the outage's end [m]", "filter's 1σ there [m]", "max 10 min after it [m]",
                              "max |error| / 1σ (E, N)"], trs, "at-sea", left=2))
            out.append('<p class="note">The last column is the largest of |error|/1σ over every second\'s check of '
                       "the east and north errors of the GNSS-aided run: with some 10⁵ correlated checks a consistent "
                       "filter's largest is expected near 4 (the Gaussian tail), not below 3.</p>")
        out.append(figure(plots.at_sea(r), "at sea: horizontal position error against time"))
    eff = sec.get("effect_rows", [])
    if eff:
        term_names = {"gyro.scale_factor": "scale factor", "gyro.asymmetry": "asymmetry"}
        trs, sf, asym, by = [], None, None, {}
        for row in eff:
            label = AT_SEA_EFFECT_LABELS.get(row["base"], row["base"])
            term = term_names.get(row.get("term", ""), row.get("term", ""))
            if "not_possible" in row:
                trs.append([row["scheme"], term, label, "not possible: " + row["not_possible"], None, None, None, None])
                continue
            if "error" in row:
                trs.append([row["scheme"], term, label, "failed: " + row["error"], None, None, None, None])
                continue
            if row.get("term") == "gyro.scale_factor":
                sf = row.get("gyro_scale_factor_ppm")
            if row.get("term") == "gyro.asymmetry":
                asym = row.get("gyro_asymmetry_ppm")
            by[(row["scheme"], term, row["base"])] = row
            trs.append([row["scheme"], term, label, row["max_horizontal_position_error_m"],
                        row["final_horizontal_position_error_m"], row["max_attitude_error_arcsec"],
                        row["max_abs_heading_error_arcsec"], row["max_period_end_heading_error_arcsec"]])
        values = "; ".join(x for x in (f"scale factor {fmt(sf)} ppm" if sf is not None else "",
                                       f"asymmetry {fmt(asym)} ppm" if asym is not None else "") if x)
        out.append('<h3 id="at-sea-modulation">The vehicle\'s motion on the modulation</h3>')
        out.append(f'<p class="note">Pure inertial, no noise, one gyro error term at a time on every axis ({values}) '
                   f"over {_hours(st.get('effect_duration_s', 0))}: on the voyage's start held still, moored there in "
                   "the sea state (the first roll, pitch and heading component), on the voyage, and on the voyage "
                   "with heading isolation where the scheme's outer axis is vertical. The heading error at the ends "
                   "of the scheme's periods is read where the turntable is back at its start, so the sawtooth of "
                   "its own rotations is out of it.</p>")
        out.append(table(["scheme", "term", "base", "max position [m]", "final position [m]", "max attitude error [″]",
                          "max |heading error| [″]", "max |heading error| at period ends [″]"], trs,
                         "at-sea-modulation", left=3))
        found = []
        for (scheme, term, base), row in by.items():
            if base != "voyage":
                continue
            parts = [f"{b} {fmt(by[(scheme, term, b)]['max_period_end_heading_error_arcsec'])}″"
                     for b in ("static", "moored", "voyage", "voyage_isolated") if (scheme, term, b) in by]
            found.append(f"{_esc(scheme)}, {term}: {', '.join(parts)}")
        if found:
            out.append('<p class="note">Measured, the heading error at the period ends: ' + "; ".join(found) + ".</p>")
        out.append('<p class="note">Why: a scale-factor error δS multiplies every rate the gyros sense. The '
                   "turntable's own rotations and the sea's roll and pitch come back to where they started, so "
                   "their products with δS are bounded sawtooths that the scheme closes at the end of each period. "
                   "The vehicle's yaw does not come back: in n its error is C_n_p·diag(δS)·C_p_n·(0, 0, r), whose "
                   "vertical part r·Σ δS_i·(p_i·U)² is a weighted mean of the scale factors whatever the "
                   "turntable's attitude, so no rotation of the IMU averages it out, and each turn leaves a heading "
                   "error of the order of δS·Δψ (1 ppm × 75° of the voyage's largest net turn = 0.27″; what is "
                   "measured is larger, and the rest is not separated here), which "
                   "through the Earth rate acts as a north gyro drift Ω·cos L·φ_U. Heading isolation turns the "
                   "outer gimbal against the yaw, so the IMU no longer senses it and its motion in n is the bench's: "
                   "the scale factor's heading error falls back to the static base's. It needs the outer axis "
                   "vertical in the body (yuan16; fan48's outer axis is North). The asymmetry instead rectifies the "
                   "sea's oscillating roll and pitch rates into a bias in the IMU's axes (δA·mean |ω|), which "
                   "isolation does not touch: with yuan16's 180° turns each IMU axis stays on the same body axis, so "
                   "it is a constant bias the scheme modulates; fan48's 90° turns move the IMU's axes between the "
                   "body's, so the rectified bias changes with the scheme's orientation and is only partly "
                   "cancelled.</p>")
    return "".join(out)


def calibration_at_sea_section(r: Dict[str, Any]) -> str:
    t = r.get("tables", {}).get("calibration_at_sea")
    if not t:
        return ""
    st = r["study"].get("calibration_at_sea", {})
    out = ['<h2 id="calibration-at-sea">Calibration at sea</h2>']
    out.append(f'<p class="note">Each scheme calibrated in service on the {_esc(st.get("trajectory", "ocean-3d"))} voyage '
               f'({st.get("rate_hz", 20):g} Hz, GNSS fixes of {fmt(st.get("gnss_position_noise_m"))} m and '
               f'{fmt(st.get("gnss_velocity_noise_mps"))} m/s at 1 Hz, the 30-state aided filter in one forward pass '
               f'from the truth, {_esc(st.get("errors", ""))}\'s errors with noise) beside the bench calibration of the same '
               "scheme and length (static, the calibration section's site and rest, multi-pass): each parameter's "
               "error (estimate − truth, the filter's form) and 1σ in its unit.</p>")
    rows = [row for row in t.get("rows", [])]
    for row in rows:
        for side in ("sea", "bench"):
            if f"{side}_error" in row:
                out.append(f'<p class="unavailable">{_esc(row[f"{side}_job"])}: {_esc(row[f"{side}_error"])}</p>')
    schemes = t.get("schemes", [])
    for d in t.get("durations_s", []):
        by = {row["scheme"]: row for row in rows if row["duration_s"] == d and row.get("parameters")}
        if not by:
            continue
        first = next(iter(by.values()))
        cols = ["parameter", "unit", "truth"]
        for sch in schemes:
            if sch in by:
                cols += [f"{sch} at sea: error", f"{sch} at sea: 1σ", f"{sch} bench: error", f"{sch} bench: 1σ"]
        trs = []
        for i, p in enumerate(first["parameters"]):
            cells = [p["name"], p["unit"], p["truth"]]
            for sch in schemes:
                if sch not in by:
                    continue
                q = by[sch]["parameters"][i]
                sea, bench = q.get("sea") or {}, q.get("bench") or {}
                cells += [sea.get("error"), sea.get("sigma"), bench.get("error"), bench.get("sigma")]
            trs.append(cells)
        out.append(f"<h3>After {_hours(d)}</h3>")
        out.append(table(cols, trs, f"calibration-at-sea-{int(d)}s", left=2))
        notes = []
        for sch in schemes:
            row = by.get(sch)
            if not row:
                continue
            q = row.get("sigma_ratio_sea_to_bench")
            part = f"{_esc(sch)}: worst |error| / 1σ at sea {fmt(row['sea_worst_z']['value'])} ({_esc(row['sea_worst_z']['parameter'])})" \
                if "sea_worst_z" in row else _esc(sch)
            if "bench_worst_z" in row:
                part += f", on the bench {fmt(row['bench_worst_z']['value'])}"
            if q:
                part += (f"; 1σ at sea over the bench's: geometric mean {fmt(q['geometric_mean'])}, "
                         f"smaller at sea for {q['sea_smaller']} of {q['parameters']}")
            if row.get("unobserved"):
                part += "; not observed on the voyage: " + _esc(", ".join(row["unobserved"]))
            notes.append(part)
        if notes:
            out.append('<p class="note">' + ". ".join(notes) + ".</p>")
    out.append(figure(plots.calibration_at_sea(r), "calibration at sea: 1σ at sea over the bench's"))
    rc = t.get("recalibration")
    if rc:
        out.append('<h3 id="sea-recalibration">Re-calibration at sea</h3>')
        if "error" in rc:
            out.append(f'<p class="unavailable">{_esc(rc["id"])}: {_esc(rc["error"])}</p>')
        else:
            coast = (f"; the fixes stop at {_hours(rc['coast_at_s'])} and the last {_hours(rc['duration_s'] - rc['coast_at_s'])} "
                     "coast on the IMU alone" if rc.get("coast_at_s") is not None else "")
            out.append(f'<p class="note">{_esc(rc["scheme"])} runs the whole {_hours(rc["duration_s"])} of the '
                       f'{_esc(rc["trajectory"])} voyage, compensated with the lab\'s calibration; at '
                       f'{_hours(rc["change_at_s"])} four of the IMU\'s errors step{coast}. The aided filter with random '
                       "walks on its sensor states (tracked) against the same filter with constant states and, in the "
                       "coast, a strapdown on the lab's values. Each stepped state at the end of the voyage (and at the "
                       "coast's start, the last fix; in the coast the random walks widen the 1σ):</p>")
            trs = [[x["name"], x["unit"], x["step"], x.get("tracked_estimate"), x.get("tracked_error"),
                    x.get("tracked_sigma"), x.get("coast_start_tracked_error"), x.get("coast_start_tracked_sigma"),
                    x.get("constant_error"), x.get("constant_sigma")] for x in rc["stepped"]]
            out.append(table(["state", "unit", "step", "tracked estimate", "tracked error", "tracked 1σ",
                              "tracked error, coast start", "tracked 1σ, coast start", "constant error",
                              "constant 1σ"], trs, "sea-recalibration-states", left=2))
            trs = []
            for key, label in (("tracked", "tracked (random walks)"), ("constant", "constant sensor states"),
                               ("lab", "the lab's values")):
                k = (rc.get("tracks") or {}).get(key)
                if not k:
                    continue
                c = k.get("coast") or {}
                trs.append([label, k.get("rms_error_to_sigma"), k.get("max_error_to_sigma"),
                            c.get("max_horizontal_position_error_m"), c.get("final_horizontal_position_error_m")])
            out.append(table(["navigator", "RMS |error| / 1σ (E, N)", "max |error| / 1σ", "coast: max position [m]",
                              "coast: final position [m]"], trs, "sea-recalibration-tracks", left=1))
            w = rc.get("tracked_within_3_sigma", {})
            out.append(f'<p class="note">The tracked filter ends with {w.get("states")} of {w.get("of")} sensor states '
                       f'within 3σ of the truth after the step (worst {fmt(rc["tracked_worst_z"]["value"])}σ at '
                       f'{_esc(rc["tracked_worst_z"]["parameter"])}).</p>')
        out.append(figure(plots.sea_recalibration(r), "re-calibration at sea: horizontal error, the stepped states"))
    return "".join(out)


def psins_section(r: Dict[str, Any], timings: Dict[str, float]) -> str:
    sec = r.get("sections", {}).get("psins_record")
    if not sec:
        return ""
    out = ['<h2 id="psins">A record made by another tool: PSINS\'s fan48 record</h2>',
           '<p class="note">data/recordings/psins-fan48: a noise-free fan48 record simulated by the PSINS toolbox with '
           "its default calibration errors (nonlinearity, inner lever arms, a 5 ms time offset). rinskit calibrates it "
           "with every option (40 states, the accelerometer triad as the reference, as PSINS) and 5 passes; each "
           "group's worst error against the errors PSINS applied, beside PSINS's own estimate (sysclbt).</p>"]
    for row in sec["rows"]:
        if "groups" not in row:
            out.append(f'<p class="unavailable">{_esc(row["id"])}: {_esc(row.get("error", ""))}</p>')
            continue
        rows, classes = [], {}
        for i, g in enumerate(row["groups"]):
            rows.append([g["group"], g["rinskit"], g["psins"], g["ratio"]])
            classes[(i, 1 if g["rinskit"] < g["psins"] else 2)] = "best"
        wall = timings.get(row["id"])
        rows.append(["wall time [s]", wall, row["psins_seconds"], (wall / row["psins_seconds"]) if wall else None])
        out.append(table(["group", "rinskit worst error", "PSINS worst error", "rinskit / PSINS"], rows,
                         "psins-record", classes=classes))
        speed = f" and {row['psins_seconds'] / wall:.0f} times faster (this run's wall time, timings.json)" if wall else ""
        out.append(f'<p class="note">rinskit is {"closer than PSINS in every group" if row["closer_in_every_group"] else "NOT closer than PSINS in every group"}'
                   f"{speed}. docs/calibration.md explains the accelerometer scale factors' common 0.5 ppm (gravity).</p>")
    return "".join(out)


def errata_section(r: Dict[str, Any]) -> str:
    items = "".join(f'<li id="erratum-{_esc(e["id"])}"><b>{_esc(e["where"])}</b>: {_esc(e["text"])}</li>'
                    for e in r["paper"].get("errata", []))
    return ('<h2 id="errata">Errata of the paper</h2><p class="note">From the project\'s reading notes: cells '
            f'marked † are where they apply.</p><ul class="errata">{items}</ul>')


def appendix(r: Dict[str, Any], timings: Dict[str, float]) -> str:
    rows = [[j["id"], j["type"], j["status"], timings.get(j["id"]), j.get("error", "")] for j in r["jobs"]]
    return ('<h2 id="jobs">Appendix: the jobs</h2><p class="note">Each job is a JSON spec (results.json, "jobs"); '
            "`rinskit job SPEC` runs one. Times are this run's wall times (timings.json).</p>" +
            table(["job", "type", "status", "wall time [s]", "message"], rows, "job-list", left=3))


def render(results: Dict[str, Any], timings: Optional[Dict[str, float]] = None) -> str:
    st = results["study"]
    head = (f'<h1>{_esc(st["title"])}</h1><p class="note">Study <b>{_esc(st["name"])}</b>'
            f'{" (--quick)" if st.get("quick") else ""}: schemes {_esc(", ".join(st["schemes"]))}; IMU '
            f'{_esc(st["errors"])}; site {st["site"]["latitude_deg"]:.4g}° N; made by rinskit {_esc(results["rinskit_version"])}, '
            f'results.json schema {_esc(results["schema"])}.</p>')
    navbar = "<nav>" + "".join(f'<a href="#{a}">{t}</a>' for a, t in (
        ("summary", "Summary"), ("modulation", "Modulation"), ("observability", "Observability"),
        ("navigation", "Navigation"), ("real-data", "Real data"), ("noise", "Noise"),
        ("calibration", "Calibration"),
        ("calibration-mc", "Consistency"), ("calibrate-navigate", "Calibrate, navigate"),
        ("recalibration", "Re-calibration"), ("at-sea", "At sea"), ("calibration-at-sea", "Calibration at sea"),
        ("psins", "PSINS record"),
        ("errata", "Errata"), ("jobs", "Jobs"))) + "</nav>"
    t = timings or {}
    body = [head, navbar, summary_section(results, t), modulation_section(results), observability_section(results),
            navigation_section(results), real_data_section(results), noise_section(results),
            calibration_section(results, t),
            calibration_consistency_section(results), calibrate_navigate_section(results),
            recalibration_section(results), at_sea_section(results), calibration_at_sea_section(results),
            psins_section(results, t), errata_section(results), appendix(results, t)]
    return ('<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
            f'<title>{_esc(st["title"])}</title><style>{CSS}</style><script>{CHECK_JS}</script></head><body>'
            + "".join(body) + "</body></html>\n")


def write(out_dir: str) -> str:
    """Write OUT/report.html from OUT/results.json (and OUT/timings.json). Returns its path."""
    with open(os.path.join(out_dir, "results.json")) as f:
        results = json.load(f)
    timings: Dict[str, float] = {}
    tp = os.path.join(out_dir, "timings.json")
    if os.path.exists(tp):
        with open(tp) as f:
            timings = {j["id"]: j["wall_time_s"] for j in json.load(f)["jobs"]}
    text = render(results, timings)
    path = os.path.join(out_dir, "report.html")
    tmp = path + f".tmp{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)  # never a half-written report
    return path


def main(argv: List[str]) -> int:
    if len(argv) != 1:
        print("usage: python3 -m rinskit.report OUT_DIR", file=sys.stderr)
        return 2
    try:
        print(write(argv[0]), file=sys.stderr)
    except (OSError, KeyError, ValueError) as e:
        print(f"rinskit: report: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
