#!/usr/bin/python3
"""Define a new rotation scheme, analyse it, calibrate an IMU on it, simulate a day and
navigate it, from Python: the parsed Scheme object goes straight into every stage.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/new_scheme.py [--duration "1 d"] [--plot out.png]

(or, after `pip install .`, from any folder: python examples/python/new_scheme.py)

The scheme: eight 180° rotations about IMU z and x, then the same path reversed (an
8-sequence relative of yuan16).
"""
import argparse

import rinskit
import rinskit.plots

SCHEME = """
name = "eight"
description = "8-sequence 180-degree scheme: z x x z, then reversed"
source = "examples/python/new_scheme.py"

[defaults]
rate = "10 deg/s"
acceleration = "10 deg/s^2"
dwell = "10 s"

[turntable]
inner_axis = "x"
outer_axis = "U"
initial_attitude = "E,N,U"

[[step]]
axis = "+z"
angle = "180 deg"
[[step]]
axis = "-x"
angle = "180 deg"
[[step]]
axis = "-x"
angle = "180 deg"
[[step]]
axis = "+z"
angle = "180 deg"
[[step]]
axis = "-z"
angle = "180 deg"
[[step]]
axis = "+x"
angle = "180 deg"
[[step]]
axis = "+x"
angle = "180 deg"
[[step]]
axis = "-z"
angle = "180 deg"
"""


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--duration", default="1 d")
    p.add_argument("--plot", default="")
    a = p.parse_args()

    scheme = rinskit.parse_scheme(SCHEME, "eight.toml")
    print(f"{scheme.name}: {scheme.sequences} sequences, period {scheme.period / 60:.1f} min")

    # Analyse: the closed-form modulation and the design principles.
    an = rinskit.analyze(scheme)
    print("mean eastward sawtooth:", an["sawtooth_east_mean_symbolic"], "[g*T_S]")
    for pr in an["principles"]:
        print(f"  {pr['id']} {pr['title']}: {'holds' if pr['holds'] else 'FAILS'}")

    # Observability of the 30-state calibration model along it.
    ob = rinskit.observability(scheme, sequences=48, covariance=False)
    print("SOM rank per position:", ob["rank_by_position"][:8], "... final", ob["rank_by_position"][-1])

    # Calibrate: the system calibration on this scheme of a simulated IMU with Table 7's errors
    # (20 min after a 2-min rest, no noise), every estimate against the truth it was made with.
    cal = rinskit.calibrate(scheme=scheme, errors="fan2021-table7", duration="20 min", start_after="2 min",
                            noise=False, passes=2)
    worst = max(cal.truth, key=lambda n: abs(cal.errors_against_truth[n]) / max(abs(cal.truth[n]), 1e-12))
    i = cal.states.index("eps_x")
    print(f"calibration: {len(cal.states)} states, {len(cal.passes)} passes; eps_x = {cal.estimate[i]:.5f} "
          f"+- {cal.sigma[i]:.5f} {cal.units[i]}; worst relative error {worst} "
          f"{cal.errors_against_truth[worst]:.3g} {cal.unit(worst)} of {cal.truth[worst]:.3g}")

    # Simulate and navigate: the streaming pipeline in one call, with Table 6's errors, no noise.
    cfg = rinskit.run_config(scheme=scheme, errors="fan2021-table6", duration=a.duration, noise=False)
    summary, series = rinskit.run_simulation(cfg, output_interval="60 s")
    print(f"navigated {summary['duration_s'] / 3600:.1f} h: max position error "
          f"{summary['max_horizontal_position_error_nmi']:.3f} nmi, max |dv_E| "
          f"{summary['max_abs_velocity_error_mps']['E']:.3f} m/s")

    # The same by hand in numpy batches: the simulator and the navigator as separate stages.
    sim = rinskit.simulator(rinskit.run_config(scheme=scheme, errors="perfect", duration="10 min", noise=False))
    nav = rinskit.navigator_from_truth(sim)
    while sim.count < sim.samples:
        batch = sim.next(min(10000, sim.samples - sim.count))
        nav.push(batch["dtheta"], batch["dv"])
    truth = sim.truth(sim.count * sim.dt)
    print(f"perfect IMU, 10 min: latitude error {abs(nav.state()['lat'] - truth['lat']) * 6.4e6:.2e} m")

    if a.plot:
        fig = rinskit.plots.navigation_errors({"jobs": [{"id": "navigation/eight", "result": {"series": {
            "t_s": series["t_s"], "dvE_mps": series["dvE_mps"], "dvN_mps": series["dvN_mps"],
            "horizontal_m": (series["dE_m"] ** 2 + series["dN_m"] ** 2) ** 0.5}}}]})
        fig.savefig(a.plot)
        print("plot:", a.plot)


if __name__ == "__main__":
    main()
