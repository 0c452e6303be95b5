"""Records as numpy arrays (rinskit.Record) against the same numbers in a file and against a
study job: calibrate, align and navigate give the same estimates and 1σ, bit for bit; bad
arrays and keywords fail at once with the field's name."""
import json
import os

import numpy as np
import pytest

import rinskit
from conftest import SOURCE, run_cli

PSINS = os.path.join(SOURCE, "data", "recordings", "psins-fan48", "imu.bin")
PSINS_SITE = dict(latitude="34 deg", longitude="108.9 deg", height="380 m")


def bits(a):
    """The exact bytes of a float64 array (NaN-safe, -0 distinct): equal means bit for bit."""
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64)).tobytes()


def read_bin(path):
    rows = np.fromfile(path, dtype="<f8").reshape(-1, 7)
    return rows[:, 0].copy(), rows[:, 1:4].copy(), rows[:, 4:7].copy()


def write_bin(path, t, dtheta, dv):
    np.column_stack([t, dtheta, dv]).astype("<f8").tofile(path)


def cli_job(tmp_path, spec):
    f = tmp_path / f"{spec['id']}.json"
    f.write_text(json.dumps(spec))
    return json.loads(run_cli("job", str(f)).stdout)


def same_calibration(a, b):
    assert a.states == b.states
    assert bits(a.estimate) == bits(b.estimate)
    assert bits(a.sigma) == bits(b.sigma)
    assert a.units == b.units and len(a.passes) == len(b.passes)


def same_as_job(r, job):
    """A CalibrationResult against a job's JSON result (parsed from `rinskit job`'s output)."""
    assert r.states == job["states"]
    assert bits(r.estimate) == bits([job["estimates"][n] for n in job["states"]])
    assert bits(r.sigma) == bits([job["sigma"][n] for n in job["states"]])


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    """25 min of fan48 after a 2-min rest at 100 Hz, with noise: arrays and the same in a .bin."""
    cfg = rinskit.run_config(scheme="fan48", errors="fan2021-table7", duration="27 min", noise=True, seed=3,
                             latitude="34 deg")
    cfg["timing"]["start_after_s"] = 120.0
    sim = rinskit.simulator(cfg)
    parts = []
    while sim.count < sim.samples:
        b = sim.next(min(50000, sim.samples - sim.count))
        parts.append((b["t"].copy(), b["dtheta"].copy(), b["dv"].copy()))
    t, dth, dv = (np.concatenate([p[i] for p in parts]) for i in range(3))
    path = str(tmp_path_factory.mktemp("sim") / "sim.bin")
    write_bin(path, t, dth, dv)
    return path, t, dth, dv


def test_psins_record_calibrated_from_a_path_arrays_and_a_study_job_bit_for_bit(tmp_path):
    t, dth, dv = read_bin(PSINS)
    rec = rinskit.Record(t, dth, dv, **PSINS_SITE)
    assert len(rec) == 97400 and rec.dt == t[1] - t[0]
    by_path = rinskit.calibrate(PSINS, passes=2, **PSINS_SITE)
    by_arrays = rinskit.calibrate(rec, passes=2)
    same_calibration(by_path, by_arrays)
    spec = {"id": "psins", "type": "calibration", "record": PSINS, "max_passes": 2, "min_passes": 1,
            "site": {"latitude_deg": 34.0, "longitude_deg": 108.9, "height_m": 380.0}}
    same_as_job(by_arrays, cli_job(tmp_path, spec))
    assert by_arrays.to_dict()["record"] == "arrays" and by_path.record == "imu.bin"


def test_simulated_record_calibrated_from_a_path_arrays_and_a_study_job_bit_for_bit(simulated, tmp_path):
    path, t, dth, dv = simulated
    site = dict(latitude="34 deg", longitude="0 deg", height="0 m")
    rec = rinskit.Record(t, dth, dv, rate="100 Hz", **site)
    by_arrays = rinskit.calibrate(rec, passes=2, errors="fan2021-table7", curve_interval="60 s")
    by_path = rinskit.calibrate(path, passes=2, errors="fan2021-table7", curve_interval="60 s", **site)
    same_calibration(by_arrays, by_path)
    assert bits(by_arrays.curves.sigma) == bits(by_path.curves.sigma)
    spec = {"id": "sim", "type": "calibration", "record": path, "max_passes": 2, "min_passes": 1,
            "errors": "fan2021-table7", "site": {"latitude_deg": 34.0, "longitude_deg": 0.0, "height_m": 0.0}}
    same_as_job(by_arrays, cli_job(tmp_path, spec))
    # A real calibration: the gyro biases within 3 sigma of the truth it was simulated with.
    for n in ("eps_x", "eps_y", "eps_z"):
        i = by_arrays.states.index(n)
        assert abs(by_arrays.errors_against_truth[n]) < 3 * by_arrays.sigma[i], n
    assert by_arrays.unit("eps_x") == "deg/h"


def test_align_and_navigate_from_arrays_as_from_the_file(simulated, tmp_path):
    path, t, dth, dv = simulated
    site = dict(latitude="34 deg", longitude="0 deg", height="0 m")
    rec = rinskit.Record(t, dth, dv, **site)
    # The .bin has no sidecar: give it one with the site (what the arrays' Record states).
    sided = str(tmp_path / "sided.bin")
    write_bin(sided, t, dth, dv)
    with open(sided + ".json", "w") as f:
        json.dump({"format": "rinskit-imu-bin", "version": 1, "columns": [
            "t [s]", "dtheta_x [rad]", "dtheta_y [rad]", "dtheta_z [rad]", "dv_x [m/s]", "dv_y [m/s]", "dv_z [m/s]"],
            "dt_s": t[1] - t[0], "t0_s": t[0] - (t[1] - t[0]), "latitude_deg": 34.0, "longitude_deg": 0.0,
            "height_m": 0.0}, f)
    a_file, a_arr = rinskit.align_log(sided, align_length="100 s", coarse_length="30 s"), \
        rinskit.align_log(rec, align_length="100 s", coarse_length="30 s")
    # The same numbers; only the record's name (a file's, the Record's) and the request differ.
    assert same_but_the_record(a_file.to_dict(), a_arr.to_dict())
    assert bits(a_file.gyro_bias) == bits(a_arr.gyro_bias) and a_file.heading == a_arr.heading
    job = cli_job(tmp_path, {"id": "al", "type": "alignment", "record": sided,
                             "align_length_s": 100.0, "coarse_length_s": 30.0})
    for k in ("pitch_deg", "roll_deg", "heading_deg", "sigma_heading_deg", "gyro_bias_deg_per_h"):
        assert a_arr[k] == job[k], k
    n_file, n_arr = rinskit.navigate_log(sided, output_interval="30 s"), rinskit.navigate_log(rec,
                                                                                              output_interval="30 s")
    assert same_but_the_record(n_file.summary, n_arr.summary)
    for k in n_file.series:
        assert bits(n_file.series[k]) == bits(n_arr.series[k]), k
    # The study's log_navigation job: the same request, the same numbers.
    nav_job = cli_job(tmp_path, {"id": "nv", "type": "log_navigation", "record": sided, "output_interval_s": 30.0})
    for k in ("max_horizontal_position_error_m", "final_horizontal_position_error_m", "max_attitude_error_arcsec",
              "final", "alignment", "duration_s"):
        assert n_arr.summary[k] == nav_job[k], k
    summary, series = n_arr  # the tuple this call returned before
    assert summary["duration_s"] > 1000 and series["t_s"].shape == n_arr.t.shape


def same_but_the_record(a, b):
    drop = ("record", "request")
    return {k: v for k, v in a.items() if k not in drop} == {k: v for k, v in b.items() if k not in drop}


def test_a_parsed_scheme_and_error_model_stand_for_their_names():
    text = rinskit.scheme_text("fan48")
    parsed = rinskit.parse_scheme(text, "fan48-copy")
    kw = dict(duration="10 min", start_after="2 min", noise=False, passes=1)
    by_name = rinskit.calibrate(scheme="fan48", errors="fan2021-table7", **kw)
    by_object = rinskit.calibrate(scheme=parsed, errors=rinskit.load_error_model("fan2021-table7"), **kw)
    same_calibration(by_name, by_object)
    assert by_object.truth == by_name.truth


def test_calibration_settings_reach_the_filter():
    kw = dict(scheme="fan48", duration="10 min", start_after="2 min", noise=False, passes=1)
    base = rinskit.calibrate(**kw)
    loose = rinskit.calibrate(velocity_noise="1e-3 m/s", **kw)
    i = base.states.index("eps_x")
    assert loose.sigma[i] > 1.1 * base.sigma[i]  # noisier measurements: a wider 1σ
    same = rinskit.calibrate(velocity_noise="1e-4 m/s", **kw)  # the default, given: the same bits
    assert bits(same.sigma) == bits(base.sigma) and bits(same.estimate) == bits(base.estimate)
    pos = rinskit.calibrate(measure_position=True, position_noise="0.05 m", **kw)
    assert pos.passes[0]["measurements"] > base.passes[0]["measurements"] or \
        bits(pos.sigma) != bits(base.sigma)
    win = rinskit.calibrate(align_length="90 s", **kw)
    assert win.static_start == (0.0, 90.0) and base.static_start[1] > 100
    g = rinskit.calibrate(gravity="9.7966 m/s^2", **kw)
    assert g.to_dict()["gravity_m_s2"] == 9.7966
    nm = rinskit.calibrate(noise_model="perfect", **kw)  # no process noise: a narrower 1σ
    assert nm.sigma[i] < base.sigma[i]


def test_bad_arrays_and_keywords_name_the_field():
    n = 1000
    t = np.arange(1, n + 1) * 0.01
    z = np.zeros((n, 3))
    site = dict(latitude="34 deg", longitude="0 deg")
    with pytest.raises(ValueError, match=r"field 'dtheta'.*shape \(n, 3\), got \(1000, 2\)"):
        rinskit.Record(t, np.zeros((n, 2)), z, **site)
    with pytest.raises(ValueError, match=r"field 't'.*shape \(n,\)"):
        rinskit.Record(t.reshape(-1, 1), z, z, **site)
    with pytest.raises(ValueError, match=r"field 'dv'.*dtype"):
        rinskit.Record(t, z, z.astype(complex), **site)
    with pytest.raises(ValueError, match=r"field 'dv'.*rows"):
        rinskit.Record(t, z, z[:-1], **site)
    bad = z.copy()
    bad[500, 1] = np.nan
    with pytest.raises(ValueError, match=r"field 'dtheta'.*dtheta\[500, 1\] is nan"):
        rinskit.Record(t, bad, z, **site)
    with pytest.raises(ValueError, match=r"field 'rate'.*disagree"):
        rinskit.Record(t, z, z, rate="200 Hz", **site)
    jump = t.copy()
    jump[700:] += 0.5
    with pytest.raises(ValueError, match=r"field 't'.*t\[700\]"):
        rinskit.Record(jump, z, z, **site)
    with pytest.raises(ValueError, match="latitude"):
        rinskit.Record(t, z, z, latitude="95 deg", longitude="0 deg")
    with pytest.raises(ValueError, match="latitude: .*unit"):
        rinskit.Record(t, z, z, latitude="34", longitude="0 deg")
    with pytest.raises(TypeError, match="unexpected keyword argument 'duraton'"):
        rinskit.calibrate(scheme="fan48", duraton="10 min")
    with pytest.raises(ValueError, match="velocity_noise"):
        rinskit.calibrate(scheme="fan48", velocity_noise="-1 m/s")
    with pytest.raises(ValueError, match="propagation"):
        rinskit.calibrate(scheme="fan48", propagation="slow")
    with pytest.raises(ValueError, match="samples_per_update"):
        rinskit.calibrate(scheme="fan48", samples_per_update=7)
    with pytest.raises(ValueError, match="align_length"):
        rinskit.calibrate(scheme="fan48", align_start="60 s", align_length="-30 s")
    with pytest.raises(ValueError, match="record"):
        rinskit.navigate_log(42)
    with pytest.raises(ValueError, match="init"):
        rinskit.navigate_log(PSINS, init="magic")


def test_align_and_navigate_name_their_bad_keywords():
    with pytest.raises(ValueError, match="site"):
        rinskit.align_log(PSINS)  # the file states no position
    with pytest.raises(ValueError, match="align_length"):
        rinskit.align_log(PSINS, align_length="-5 s", **PSINS_SITE)
    with pytest.raises(ValueError, match="align_length"):
        rinskit.align_log(PSINS, align_length=30, **PSINS_SITE)  # a number without its unit
    with pytest.raises(ValueError, match="latitude"):
        rinskit.align_log(PSINS, latitude="95 deg", longitude="0 deg")
    with pytest.raises(ValueError, match="samples_per_update"):
        rinskit.align_log(PSINS, samples_per_update=9, **PSINS_SITE)
    with pytest.raises(ValueError, match="scheme"):
        rinskit.align_log(PSINS, scheme="no-such-scheme", **PSINS_SITE)
    with pytest.raises(TypeError, match="windowlength"):
        rinskit.align_log(PSINS, windowlength="60 s")
    with pytest.raises(ValueError, match="filter_interval"):
        rinskit.navigate_log(PSINS, filter_interval="0 s", **PSINS_SITE)
    with pytest.raises(ValueError, match="zupt"):
        rinskit.navigate_log(PSINS, zupt="0s-60s", **PSINS_SITE)
    with pytest.raises(ValueError, match="damping"):
        rinskit.navigate_log(PSINS, damping=True, **PSINS_SITE)  # no reference velocity
    # A turn inside a given window names the window's length.
    with pytest.raises(ValueError, match="align_length"):
        rinskit.align_log(PSINS, align_length="100 s", **PSINS_SITE)
