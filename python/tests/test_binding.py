"""rinskit._core through the rinskit package: stages, numpy batches, errors as the CLI's."""
import json

import numpy as np
import pytest

import rinskit
from conftest import SOURCE, run_cli


def test_bad_input_raises_value_error_with_the_cli_message():
    with pytest.raises(ValueError) as e:
        rinskit.load_scheme("nonesuch")
    cli = run_cli("scheme", "show", "nonesuch", check=False)
    assert cli.returncode == 1
    assert str(e.value) in cli.stderr
    with pytest.raises(ValueError, match="has no unit"):
        rinskit.quantity("3", "time")
    with pytest.raises(ValueError, match="field 'duration_s'"):
        rinskit.simulator({"duration_s": "long"})
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        nav = rinskit.navigator_from_truth(rinskit.simulator(rinskit.run_config(duration="1 min")))
        nav.push(np.zeros((5, 2)), np.zeros((5, 2)))
    with pytest.raises(ValueError, match="samples_per_update"):
        sim = rinskit.simulator(rinskit.run_config(duration="1 min"))
        rinskit.navigator_from_truth(sim, samples_per_update=5)
    with pytest.raises(ValueError, match="job c: field 'calibration': missing"):
        rinskit.run_job({"id": "c", "type": "calibrate_navigate"})


def test_analysis_as_the_cli_prints_it():
    a = rinskit.analyze("yuan16")
    cli = json.loads(run_cli("scheme", "analyze", "yuan16", "--json").stdout)
    assert a == cli
    assert a["sawtooth_east_mean_symbolic"] == "5/2*E13+3/2*E31"
    o = rinskit.observability("fan48", covariance=False)
    assert o["rank_by_position"][:7] == [12, 17, 23, 29, 30, 30, 30]
    t, phi = rinskit.misalignment("yuan16", np.full((3, 3), rinskit.quantity("5 arcsec", "angle")) * (1 - np.eye(3)))
    assert t.shape == (3601,) and phi.shape == (3601, 3)
    assert abs(np.abs(phi[:, 1]).max() / rinskit.quantity("1 arcsec", "angle") - 42.1) < 0.05


def test_observability_keywords_are_the_commands_flags():
    # One request (pipeline/observability_request.hpp): the same document as the command's.
    o = rinskit.observability("yuan16", latitude="34 deg", sequences=20, measure="velocity", arw="0.003 deg/sqrt(h)",
                              vrw="10 ug/sqrt(Hz)", update_interval="2 s", cov_rotation_step="0.5 s",
                              sigma0={"eps_x": "0.1 deg/h", "dL": "5 m"})
    cli = json.loads(run_cli("observability", "yuan16", "--latitude", "34", "--sequences", "20", "--measure",
                             "velocity", "--arw", "0.003 deg/sqrt(h)", "--vrw", "10 ug/sqrt(Hz)", "--update-interval",
                             "2 s", "--cov-rotation-step", "0.5 s", "--sigma0", "eps_x=0.1 deg/h", "--sigma0", "dL=5 m",
                             "--json").stdout)
    assert o == cli
    with pytest.raises(ValueError, match="site.latitude_deg"):
        rinskit.observability("yuan16", latitude="95 deg")
    with pytest.raises(ValueError, match="velocity_noise_mps"):
        rinskit.observability("yuan16", velocity_noise="-1 m/s")
    with pytest.raises(ValueError, match="eps_q"):
        rinskit.observability("yuan16", sigma0={"eps_q": "1 deg"})


def test_batches_of_a_perfect_imu_navigate_exactly():
    sim = rinskit.simulator(rinskit.run_config(scheme="fan48", errors="perfect", duration="20 min", noise=False))
    nav = rinskit.navigator_from_truth(sim)
    first = sim.next(7)
    assert first["dtheta"].shape == (7, 3) and first["dv"].shape == (7, 3)
    assert np.allclose(first["t"], np.arange(1, 8) * 0.01)
    nav.push(first["dtheta"], first["dv"])
    while sim.count < sim.samples:
        b = sim.next(min(20000, sim.samples - sim.count))
        nav.push(b["dtheta"], b["dv"])
    s, truth = nav.state(), sim.truth(1200.0)
    assert s["index"] == 120000
    assert abs(s["lat"] - truth["lat"]) * 6.4e6 < 1e-3
    assert np.linalg.norm(s["v_n"]) < 1e-4


def test_pipeline_gives_the_cli_summary(tmp_path):
    cfg = rinskit.run_config(scheme="yuan16", errors="fan2021-table6", duration="30 min", noise=False)
    summary, series = rinskit.run_simulation(cfg, output_interval="60 s")
    cli_path = tmp_path / "s.json"
    run_cli("run", "--scheme", "yuan16", "--errors", "fan2021-table6", "--duration", "30min", "--noise", "off",
            "--init", "truth", "--output-rate", "0.1 Hz", "--summary", str(cli_path))
    cli = json.loads(cli_path.read_text())
    for k in ("max_horizontal_position_error_m", "max_attitude_error_arcsec", "final_horizontal_position_error_m"):
        assert summary[k] == cli[k], k
    assert series["t_s"].shape == (31,)
    assert series["t_s"][-1] == 1800.0


def test_monte_carlo_runs_are_the_seeds_runs(tmp_path):
    cfg = rinskit.run_config(scheme="fan48", errors="fan2021-table6", duration="20 min")
    mc = rinskit.run_monte_carlo(cfg, seeds=[4, 2])
    assert mc["schema"] == "rinskit.run-monte-carlo/1"
    assert mc["seeds"] == [4, 2]
    for k, seed in enumerate((4, 2)):
        one, _ = rinskit.run_simulation(rinskit.run_config(scheme="fan48", errors="fan2021-table6",
                                                           duration="20 min", seed=seed))
        for key in ("max_horizontal_position_error_m", "max_attitude_error_arcsec", "max_abs_velocity_error_mps"):
            assert mc["runs"][k][key] == one[key], (seed, key)
    p = mc["statistics"]["max_horizontal_position_error_nmi"]
    assert p["n"] == 2 and p["min"] <= p["mean"] <= p["max"]
    with pytest.raises(ValueError, match="seeds"):
        rinskit.run_monte_carlo(cfg, seeds=[])


def test_log_pipelines(tmp_path):
    imu, truth = str(tmp_path / "sim.csv"), str(tmp_path / "truth.csv")
    run_cli("simulate", "--errors", "perfect", "--noise", "off", "--duration", "7min", "--heading", "30",
            "--out", imu, "--truth", truth)
    a = rinskit.align_log(imu)
    assert abs(a["heading_deg"] - 30.0) < 1e-3
    s, series = rinskit.navigate_log(imu, output_interval="10 s")
    assert s["reference"].startswith("static start")
    assert s["max_attitude_error_arcsec"] < 0.01
    assert abs(np.degrees(series["yaw_rad"][0]) + 30.0) < 1e-3  # the body heading, not the IMU's


def test_study_jobs_and_plan():
    import rinskit.study as rs
    specs = rs.plan("paper", quick=True)
    assert any(s["id"] == "navigation/fan48" for s in specs)
    assert set(rinskit.job_types()) >= {"modulation", "navigation", "calibration"}
    mod = [s for s in specs if s["id"] == "modulation/fan48"][0]
    assert rinskit.run_job(mod) == rinskit.run_job(mod)


def test_calibrate_a_simulation_and_a_file():
    # Noise free, 20 min of fan48 after a 2-min rest: every parameter of Table 7 within 1%.
    r = rinskit.calibrate(scheme="fan48", duration="20 min", start_after="2 min", noise=False, passes=3,
                          curve_interval="60 s")
    assert r["schema"] == "rinskit.calibration/2" and r["reference"] == "gyro"
    assert len(r["states"]) == 30 and r["estimate_vector"].shape == (30,) and r["sigma_vector"].shape == (30,)
    assert r["units"]["eps_x"] == "deg/h" and r["units"]["dSgx"] == "ppm"
    for name, truth in r["truth"].items():
        assert abs(r["errors_against_truth"][name]) <= 0.01 * abs(truth), name
    i = r["states"].index("nabla_x")
    assert r["estimate_vector"][i] == r["estimates"]["nabla_x"]
    c = r["curves"]
    assert c["estimate"].shape == (len(c["t_s"]), 21) and c["sigma"].shape == c["estimate"].shape
    assert np.all(np.diff(c["sigma"][:, c["states"].index("eps_z")]) <= 1e-12)  # 1σ only falls
    # PSINS's record, every option, its site given (the file states none).
    import os
    from conftest import SOURCE
    f = rinskit.calibrate(os.path.join(SOURCE, "data", "recordings", "psins-fan48", "imu.bin"), latitude="34 deg",
                          longitude="108.9 deg", height="380 m", options=["all"], reference="accel")
    assert len(f["states"]) == 40 and f["reference"] == "accel"
    assert f["options"] == ["nonlinearity", "lever-arms", "time-offset"]
    with pytest.raises(ValueError, match="field 'with'"):
        rinskit.calibrate(scheme="fan48", duration="5 min", options=["levers"])
    with pytest.raises(ValueError, match="missing.bin"):
        rinskit.calibrate("missing.bin", latitude="34 deg")



def test_allan_of_arrays_is_the_cli_result_and_fits_the_injected_arw(tmp_path):
    # White rate noise of a known ARW on every channel, seeded; the same record through the CLI (.csv).
    rng = np.random.default_rng(7)
    dt, n, N = 0.01, 50000, 2e-4  # N in rad/sqrt(s) and (m/s)/sqrt(s)
    dth = N * np.sqrt(dt) * rng.standard_normal((n, 3))
    dv = N * np.sqrt(dt) * rng.standard_normal((n, 3))
    r = rinskit.allan((dth, dv), dt=dt)
    assert r.tau_s[0] == pytest.approx(dt) and r.tau_s[-1] <= 0.1 * n * dt + 1e-9
    assert r.units["gyro_x"] == "deg/h" and r.units["accel_z"] == "ug"
    for ch in ("gyro_x", "gyro_y", "gyro_z"):
        arw = r.fit[ch]["arw"]
        assert arw["unit"] == "deg/sqrt(h)"
        assert arw["value"] == pytest.approx(N / (np.pi / 180 / 60), rel=0.05)
        assert np.all(r.adev_low[ch] < r.adev[ch]) and np.all(r.adev[ch] < r.adev_high[ch])
    assert r.fit["gyro_x"]["rrw"] is None and "longer record" in r.fit_notes["gyro_x"]["rrw"]
    # (t, dtheta, dv): dt from t.
    t = np.arange(1, n + 1) * dt
    r2 = rinskit.allan((t, dth, dv))
    assert np.allclose(r2.adev["gyro_x"], r.adev["gyro_x"], rtol=1e-12)
    d = r.to_dict()
    assert d["schema"] == "rinskit.allan/1" and list(d["tau_s"]) == list(r.tau_s)
    # A file: the shipped recording, Python against the command line, key for key.
    lg = rinskit.allan(f"{SOURCE}/data/recordings/lasergyro.imu")
    cli = json.loads(run_cli("allan", f"{SOURCE}/data/recordings/lasergyro.imu", "--json").stdout)
    assert lg.to_dict() == cli


def test_allan_bad_input_raises_the_cli_message():
    with pytest.raises(ValueError, match="too short: 20 samples"):
        rinskit.allan((np.zeros((20, 3)) + 1e-7 * np.arange(20)[:, None], np.zeros((20, 3))), dt=0.01)
    with pytest.raises(ValueError, match="field 'dt'"):
        rinskit.allan((np.zeros((100, 3)), np.zeros((100, 3))))
    with pytest.raises(ValueError, match="kind"):
        rinskit.allan((np.zeros((100, 3)), np.zeros((100, 3))), dt=0.01, kind="total")
    x = np.zeros((1000, 3))
    x[500, 1] = np.nan
    with pytest.raises(ValueError, match="sample 501"):
        rinskit.allan((x, np.zeros((1000, 3))), dt=0.01)


def test_allan_recovers_the_simulators_table6_noise(tmp_path):
    # The simulator's Table 6 noise (ARW 0.002 deg/sqrt(h), VRW 5 ug/sqrt(Hz)) on a still base,
    # through the command line; its noise.toml is read back by simulate --errors.
    rec = tmp_path / "t6.bin"
    run_cli("simulate", "--scheme", "none", "--errors", "fan2021-table6", "--duration", "20min", "--out", str(rec))
    r = rinskit.allan(str(rec))
    for ch in ("gyro_x", "gyro_y", "gyro_z"):
        assert r.fit[ch]["arw"]["value"] == pytest.approx(0.002, rel=0.05)
    for ch in ("accel_x", "accel_y", "accel_z"):
        assert r.fit[ch]["vrw"]["value"] == pytest.approx(5.0, rel=0.05)
    out = tmp_path / "out"
    run_cli("allan", str(rec), "--out", str(out), "--no-plot")
    assert sorted(p.name for p in out.iterdir()) == ["allan.csv", "allan.json", "noise.toml"]
    again = tmp_path / "again.bin"
    run_cli("simulate", "--scheme", "none", "--errors", str(out / "noise.toml"), "--duration", "20min",
            "--out", str(again))
    r2 = rinskit.allan(str(again))
    assert r2.fit["gyro_z"]["arw"]["value"] == pytest.approx(0.002, rel=0.05)
    # A turning record: refused, or its rest intervals pooled.
    turning = tmp_path / "fan48.bin"
    run_cli("simulate", "--scheme", "fan48", "--start-after", "2min", "--duration", "10min", "--out", str(turning))
    with pytest.raises(ValueError, match="turns at t = 120"):
        rinskit.allan(str(turning))
    r3 = rinskit.allan(str(turning), rest_only=True)
    assert len(r3.to_dict()["rest_intervals"]) > 5
    assert r3.fit["gyro_x"]["arw"]["value"] == pytest.approx(0.002, rel=0.05)
