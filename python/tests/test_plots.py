"""Plot helpers: navigation CSVs read by column name in either frame (issue 9), units on axes."""
import numpy as np

import rinskit.plots as rp
from conftest import run_cli


def test_nav_csv_is_read_by_name_in_either_frame(tmp_path):
    common = ["run", "--scheme", "yuan16", "--errors", "fan2021-table6", "--noise", "off", "--duration", "2h",
              "--init", "truth", "--output-rate", "0.01 Hz"]
    run_cli(*common, "--out", str(tmp_path / "enu"), "--frame", "ENU")
    run_cli(*common, "--out", str(tmp_path / "ned"), "--frame", "NED")
    enu = rp.read_nav_csv(str(tmp_path / "enu" / "nav.csv"))
    ned = rp.read_nav_csv(str(tmp_path / "ned" / "nav.csv"))
    # The old plot step read columns 14, 15, 11, 12; in NED those are dvN, dvE, dN, dE.
    for k in ("dvE", "dvN", "dvU", "dE", "dN", "dU", "vE", "vN"):
        assert np.allclose(enu[k], ned[k], rtol=0, atol=1e-6), k
    assert np.abs(enu["dvE"]).max() > 0.01 and not np.allclose(enu["dvE"], enu["dvN"])
    fig = rp.navigation_csv_errors(str(tmp_path / "ned" / "nav.csv"))
    labels = [a.get_ylabel() for a in fig.axes]
    assert labels == ["δv_E [m/s]", "δv_N [m/s]", "position error [nmi]"]
    assert fig.axes[-1].get_xlabel() == "time [min]"  # 2 h: minutes; 3 h and more: hours
    line = fig.axes[0].lines[0].get_ydata()
    assert np.allclose(line, enu["dvE"], atol=1e-6)


def test_report_figures_have_units_and_hours(small_study):
    import json
    r = json.load(open(small_study / "results.json"))
    for name, f in rp.ALL.items():
        fig = f(r)
        assert fig is not None, name
        if name == "calibration_convergence":  # one panel per parameter, the unit in its title
            assert all("[" in ax.get_title() for ax in fig.axes if ax.get_title())
            continue
        for ax in fig.axes:
            if ax.get_ylabel():
                assert "[" in ax.get_ylabel() or name in ("drift_track",), (name, ax.get_ylabel())
    fig = rp.navigation_errors(r)
    assert fig.axes[-1].get_xlabel() == "time [min]"  # the small study runs 2 h


def test_allan_plot_is_log_log_with_bands_and_fitted_slopes(tmp_path):
    import json
    from conftest import SOURCE
    doc = json.loads(run_cli("allan", f"{SOURCE}/data/recordings/lasergyro.imu", "--json").stdout)
    fig = rp.allan(doc, str(tmp_path / "allan.png"))
    assert (tmp_path / "allan.png").stat().st_size > 10000
    gy, ac = fig.axes
    assert gy.get_xscale() == "log" and gy.get_yscale() == "log"
    assert gy.get_ylabel().endswith("[deg/h]") and ac.get_ylabel().endswith("[ug]")
    assert gy.get_xlabel() == "cluster time τ [s]"
    # One deviation line per channel plus one dashed line per identified term; one band per channel.
    dashed = [ln for ln in gy.lines if ln.get_linestyle() == "--"]
    identified = sum(t is not None for c in ("gyro_x", "gyro_y", "gyro_z") for t in doc[c]["fit"].values())
    assert len(dashed) == identified and len(gy.lines) == 3 + identified
    assert len(gy.collections) == 3
    assert np.allclose(gy.lines[0].get_ydata(), doc["gyro_x"]["adev"])
