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
        if a >= 1e4 or a < 1e-3:
            return f"{v:.{digits}e}"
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


def summary_section(r: Dict[str, Any]) -> str:
    s = r["summary"]
    names = [row["scheme"] for row in s["rows"]]
    rows, classes = [], {}
    # A scheme that holds no design principle does not modulate (e.g. "none"): it is shown, but
    # never the best of a row (its zero sawtooth is no merit).
    ranked = [row.get("principles_held") != 0 for row in s["rows"]]
    for c in s["columns"]:
        vals = [row.get(c["key"]) for row in s["rows"]]
        if all(v is None for v in vals):
            if c["key"] != "calibration_error":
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
    out.append("Calibration: the largest error of an estimated sensor error relative to its true value "
               "(see Calibration).</p>")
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


def calibration_section(r: Dict[str, Any]) -> str:
    t7 = r.get("tables", {}).get("table7")
    out = ['<h2 id="calibration">Calibration (section 4.1.2, Table 7, Fig. 8)</h2>']
    fig = plots.calibration_convergence(r)
    if fig is not None:
        out.append(figure(fig, "Fig. 8 calibration convergence"))
    else:
        msg = t7.get("message", "") if t7 else ""
        out.append(f'<p class="unavailable">No calibration result: {_esc(msg or "the section did not run")}. '
                   "This section fills from the calibration jobs' per-parameter series.</p>")
    if t7 and t7.get("rows"):
        out.append("<h3>Table 7: the paper's estimates beside rinskit's</h3>")
        out.append(table(t7["columns"], t7["rows"], "table7", left=2))
        out.append(f'<p class="note">{_esc(t7.get("note", ""))}. The paper gives no duration, noise or filter '
                   "settings for its calibration; rinskit's are in docs/study.md.</p>")
    cn = [j for j in r.get("jobs", []) if j["type"] == "calibrate_navigate"]
    if cn:
        out.append("<h3>Calibrate with one scheme, navigate with another (the paper's experiments)</h3>")
        out.append(table(["job", "status"], [[j["id"], j["status"]] for j in cn], "calibrate-navigate"))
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
            f'{_esc(st["errors"])}; site {st["site"]["latitude_deg"]:.4g}° N; made by {_esc(results["generator"])}, '
            f'results.json schema {results["schema_version"]}.</p>')
    navbar = "<nav>" + "".join(f'<a href="#{a}">{t}</a>' for a, t in (
        ("summary", "Summary"), ("modulation", "Modulation"), ("observability", "Observability"),
        ("navigation", "Navigation"), ("real-data", "Real data"), ("calibration", "Calibration"),
        ("errata", "Errata"), ("jobs", "Jobs"))) + "</nav>"
    body = [head, navbar, summary_section(results), modulation_section(results), observability_section(results),
            navigation_section(results), real_data_section(results), calibration_section(results),
            errata_section(results), appendix(results, timings or {})]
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
