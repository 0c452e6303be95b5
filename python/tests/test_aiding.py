"""Aided navigation from Python (docs/aiding.md): the same request as `rinskit navigate --gnss`,
the same summary, and the filter's 1σ in the series; bad keywords fail with their name."""
import json

import numpy as np
import pytest

import rinskit
from conftest import run_cli


@pytest.fixture(scope="module")
def voyage(tmp_path_factory):
    d = tmp_path_factory.mktemp("aiding")
    run_cli("simulate", "--trajectory", "harbour", "--duration", "5min", "--errors", "fan2021-table6",
            "--error-terms", "gyro.bias,accel.bias", "--noise", "off", "--out", str(d / "imu.csv"),
            "--truth", str(d / "truth.csv"), "--gnss", str(d / "gnss.csv"), "--gnss-position-noise", "1m",
            "--gnss-velocity-noise", "0.05m/s", "--gnss-lever-arm", "0m,2m,10m")
    return d


def test_gnss_aided_navigation_matches_the_command_line(voyage):
    r = rinskit.navigate_log(str(voyage / "imu.csv"), truth=str(voyage / "truth.csv"), init="truth",
                             gnss=str(voyage / "gnss.csv"))
    assert r.summary["aiding"]["mode"] == "filter"
    assert r.summary["vertical_channel"] == "free"
    assert r.max_horizontal_position_error < 5.0
    for k in ("sigma_E_m", "sigma_N_m", "sigma_phiU_rad"):
        assert k in r.series and len(r.series[k]) == len(r.t)
    assert np.all(r.series["sigma_E_m"][1:] > 0.0)
    cli = run_cli("navigate", str(voyage / "imu.csv"), "--init", "truth", "--truth", str(voyage / "truth.csv"),
                  "--gnss", str(voyage / "gnss.csv"), "--summary", str(voyage / "s.json"))
    s = json.loads((voyage / "s.json").read_text())
    assert s["max_horizontal_position_error_m"] == r.summary["max_horizontal_position_error_m"]
    assert s["aiding"] == r.summary["aiding"]


def test_smoothed_is_not_worse(voyage):
    kw = dict(truth=str(voyage / "truth.csv"), init="truth", gnss=str(voyage / "gnss.csv"))
    f = rinskit.navigate_log(str(voyage / "imu.csv"), **kw)
    s = rinskit.navigate_log(str(voyage / "imu.csv"), smooth=True, **kw)
    assert s.summary["aiding"]["smoothed"] is True
    assert s.max_horizontal_position_error <= f.max_horizontal_position_error


def test_bad_keywords_name_themselves(voyage):
    with pytest.raises(ValueError, match="gnss_position_noise"):
        rinskit.navigate_log(str(voyage / "imu.csv"), init="truth", gnss=str(voyage / "gnss.csv"),
                             gnss_position_noise="1")
    with pytest.raises(ValueError, match="damping"):
        rinskit.navigate_log(str(voyage / "imu.csv"), init="truth", damping=True)


def test_calibration_in_service_of_a_simulated_voyage_matches_the_command_line():
    """rinskit.calibrate(trajectory=...) is `calibrate --simulate --trajectory`: the same request,
    the same numbers to the last bit; random walks in their units; bad keywords name themselves."""
    kw = dict(trajectory="harbour", duration="5 min", start_after="5 min", seed=3, gnss_position_noise="0.5 m",
              gnss_velocity_noise="0.02 m/s", gyro_matrix_random_walk="1 ppm/sqrt(h)")
    r = rinskit.calibrate(**kw)
    cli = json.loads(run_cli("calibrate", "--simulate", "--trajectory", "harbour", "--duration", "10min", "--seed",
                             "3", "--gnss-position-noise", "0.5m", "--gnss-velocity-noise", "0.02m/s",
                             "--gyro-matrix-random-walk", "1ppm/sqrt(h)", "--json").stdout)
    assert list(r.states) == cli["states"]
    for name, value in zip(r.states, r.estimate):
        assert value == cli["estimates"][name], name
    with pytest.raises(ValueError, match="gyro_matrix_random_walk"):
        rinskit.calibrate(trajectory="harbour", duration="5 min", gyro_matrix_random_walk="1 ppm")
    with pytest.raises(ValueError, match="trajectory"):
        rinskit.calibrate(trajectory="no-such-voyage", duration="5 min")


def test_voyage_observability_matches_the_command_line():
    """rinskit.observe_voyage is `rinskit observability --trajectory` to the last digit."""
    args = dict(trajectory="harbour", duration="10 min", rate="10 Hz")
    py = rinskit.observe_voyage("fan48", **args)
    cli = json.loads(run_cli("observability", "fan48", "--trajectory", "harbour", "--duration", "10min",
                             "--rate", "10Hz", "--json").stdout)
    assert py["schema"] == "rinskit.voyage-observability/1"
    for k in ("states", "total_observability", "correlated", "series"):
        assert py[k] == cli[k], k
    assert 0.0 < py["states"]["nabla_x"]["sigma_ratio"] < 1.0
    with pytest.raises(ValueError, match="duration"):
        rinskit.observe_voyage("fan48", trajectory="harbour", duration="10")
    with pytest.raises(ValueError, match="gnss_position_noise"):
        rinskit.observe_voyage("fan48", trajectory="harbour", duration="10 min", gnss_position_noise="0 m")
