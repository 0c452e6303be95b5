"""The HTML report: self-contained, every figure and table rendered in headless Chromium."""
import os
import re
import shutil
import subprocess
import tempfile

from conftest import chromium

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def browser(*args):
    profile = tempfile.mkdtemp(prefix="rinskit-chromium-")
    try:
        return subprocess.run([chromium(), *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True,
                              text=True, timeout=120)
    finally:
        shutil.rmtree(profile, ignore_errors=True)


def test_report_is_self_contained(small_study):
    html = (small_study / "report.html").read_text()
    assert not re.search(r'(src|href)="(https?:)?//', html), "the report fetches something"
    assert html.count("data:image/png;base64,") >= 7
    first = html[: html.index('id="modulation"')]
    assert 'id="summary-table"' in first  # the first screen is the summary
    for s in ("Table 2", "Table 3", "Table 4", "Table 5", "Fig. 3", "Fig. 4", "Table 7", "Errata", "Appendix"):
        assert s in html, s
    assert 'class="erratum"' in html


def test_every_figure_and_table_renders_in_chromium(small_study, artifacts):
    url = "file://" + str(small_study / "report.html")
    dom = browser("--virtual-time-budget=10000", "--dump-dom", url)
    assert dom.returncode == 0, dom.stderr[-2000:]
    m = re.search(r'data-render-check="([^"]*)"', dom.stdout)
    assert m, "the page's check did not run"
    assert m.group(1).startswith("ok "), m.group(1)
    figures, tables = map(int, re.findall(r"\d+", m.group(1))[:2])
    assert figures >= 7 and tables >= 15, m.group(1)
    shot = os.path.join(artifacts, "report.png")
    r = browser("--window-size=1280,2400", f"--screenshot={shot}", url)
    assert r.returncode == 0 and os.path.getsize(shot) > 50000, r.stderr[-2000:]


def test_the_noise_section_shows_the_recording_beside_table6(small_study):
    html = (small_study / "report.html").read_text()
    assert '<a href="#noise">Noise</a>' in html  # in the table of contents
    sec = html[html.index('<h2 id="noise">'): html.index('<h2 id="calibration">')]
    assert "Noise of the real recording" in sec
    assert 'id="noise-table"' in sec
    assert sec.count("<tr>") == 1 + 6  # the header and the six channels of lasergyro.imu
    for s in ("lasergyro.imu gyro_x", "ARW [deg/sqrt(h)]", "VRW [ug/sqrt(Hz)]", "fan2021-table6", "is an upper bound"):
        assert s in sec, s
    assert sec.count("data:image/png;base64,") == 1  # the six deviations with their bands


def test_the_at_sea_section_shows_the_voyage_and_the_modulation_runs(small_study):
    html = (small_study / "report.html").read_text()
    assert '<a href="#at-sea">At sea</a>' in html  # in the table of contents
    # To the next section (Calibration at sea, then PSINS).
    sec = html[html.index('<h2 id="at-sea">'): html.index('<h2 id="calibration-at-sea">')]
    assert 'id="at-sea"' in sec and 'id="at-sea-modulation"' in sec
    # Two schemes × three modes, then per scheme the bases (fan48 cannot isolate its heading).
    voyage = sec[sec.index('id="at-sea"'): sec.index('id="at-sea-modulation"')]
    for s in ("pure inertial", "GNSS-aided", "damped", "yuan16", "fan48", "harbour"):
        assert s in sec, s
    assert sec.count("data:image/png;base64,") == 1  # the error against time, the 1σ band, the outage
    assert "not possible" in sec and "heading isolation" in sec
    assert "Why:" in sec
    assert voyage.count("<tr>") >= 1 + 6


def test_the_at_sea_plot_has_the_sigma_band_and_the_outage(small_study):
    import json
    from rinskit import plots
    r = json.load(open(small_study / "results.json"))
    fig = plots.at_sea(r)
    assert fig is not None and len(fig.axes) == 2
    for ax in fig.axes:
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert "GNSS outage" in labels and "filter's 1σ" in labels and "pure inertial" in labels, labels
        assert ax.get_yscale() == "log" and "[m]" in ax.get_ylabel()
    sec = r["sections"]["at_sea"]
    assert {row["scheme"] for row in sec["rows"]} == {"yuan16", "fan48"}
    g = sec["rows"][0]["modes"]["gnss"]
    assert g["outage"]["end_horizontal_m"] > g["outage"]["before_max_horizontal_m"]


def test_the_calibration_at_sea_section_shows_sea_beside_bench_and_the_recalibration(small_study):
    html = (small_study / "report.html").read_text()
    assert '<a href="#calibration-at-sea">Calibration at sea</a>' in html  # in the table of contents
    sec = html[html.index('<h2 id="calibration-at-sea">'): html.index('<h2 id="psins">')]
    # One table per duration (10 and 20 min): the 21 parameters, each scheme at sea beside the bench.
    for d in (600, 1200):
        tid = f'id="calibration-at-sea-{d}s"'
        assert tid in sec, tid
        t = sec[sec.index(tid):]
        t = t[: t.index("</table>")]
        assert t.count("<tr>") == 1 + 21
        for s in ("fan48 at sea: error", "cal18 bench: 1σ", "yuan16 at sea: 1σ", "eps_x", "deg/h", "dMgyx", "arcsec"):
            assert s in t, s
    assert "worst |error| / 1σ at sea" in sec and "1σ at sea over the bench's" in sec
    assert 'id="sea-recalibration"' in sec and 'id="sea-recalibration-states"' in sec
    states = sec[sec.index('id="sea-recalibration-states"'):]
    assert states[: states.index("</table>")].count("<tr>") == 1 + 4  # the four stepped states
    for s in ("tracked (random walks)", "constant sensor states", "the lab's values", "coast"):
        assert s in sec, s
    assert sec.count("data:image/png;base64,") == 2  # 1σ at sea over the bench's; the re-calibration


def test_the_calibration_at_sea_plots_have_units_and_the_coast(small_study):
    import json
    import matplotlib.pyplot as plt
    from rinskit import plots
    r = json.load(open(small_study / "results.json"))
    fig = plots.calibration_at_sea(r)
    assert fig is not None and len(fig.axes) == 2  # one panel per duration
    for ax in fig.axes:
        assert ax.get_yscale() == "log" and "[ratio]" in (fig.axes[0].get_ylabel())
        assert {t.get_text() for t in ax.get_legend().get_texts()} == {"fan48", "cal18", "yuan16"}
    plt.close(fig)
    fig = plots.sea_recalibration(r)
    assert fig is not None
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    for s in ("coast (no GNSS)", "errors step", "tracked: filter's 1σ", "the lab's values (strapdown)"):
        assert s in labels, labels
    assert "[m]" in fig.axes[0].get_ylabel() and "[min]" in fig.axes[0].get_xlabel()
    plt.close(fig)
    t = r["tables"]["calibration_at_sea"]
    assert {row["scheme"] for row in t["rows"]} == {"fan48", "cal18", "yuan16"}
    assert all(row["parameters"] and row["sea_worst_z"]["value"] > 0 for row in t["rows"])
