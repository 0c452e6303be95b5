#!/usr/bin/python3
"""The Python binding's overhead: simulate and navigate one hour at 100 Hz (fan48, Table 6's
errors) in numpy batches through rinskit._core, against the same batched loop in C++
(bench/sim_nav_baseline), measured in the same run, alternating: each round runs the C++ loop
--repeats times in one process and the Python loop --repeats times in this one (both warm: the
first run of a fresh process pays for its page faults and cold caches), best of all rounds.
Both run on one CPU (--cpu, default the last this process may use; the C++ process inherits it):
on the 2-core CI machine one core ran this loop 1.5 times slower than the other, and a ratio
taken across two cores measured the cores, not the binding.

    PYTHONPATH=build/python /usr/bin/python3 bench/binding_overhead.py build [--rounds 5] [--repeats 3] [--batch 10000] [--cpu N]

Prints the times and the ratio Python / C++ (target < 1.1).
"""
import argparse
import json
import os
import subprocess
import sys
import time

import rinskit


def python_run(batch: int) -> tuple:
    t0 = time.perf_counter()
    sim = rinskit.simulator(rinskit.run_config(scheme="fan48", errors="fan2021-table6", duration="1 h"))
    nav = rinskit.navigator_from_truth(sim)
    while sim.count < sim.samples:
        b = sim.next(min(batch, sim.samples - sim.count))
        nav.push(b["dtheta"], b["dv"])
    return time.perf_counter() - t0, nav.state()["lat"]


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("build")
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--batch", type=int, default=10000)
    p.add_argument("--cpu", type=int, default=max(os.sched_getaffinity(0)))
    a = p.parse_args()
    os.sched_setaffinity(0, {a.cpu})
    py, cc = [], []
    lat_py = lat_cc = None
    for _ in range(a.rounds):
        out = subprocess.run([f"{a.build}/bench/sim_nav_baseline", "3600", str(a.batch), str(a.repeats)], check=True,
                             capture_output=True, text=True).stdout
        r = json.loads(out)
        cc.append(r["seconds"])
        lat_cc = r["lat"]
        for _ in range(a.repeats):
            t, lat_py = python_run(a.batch)
            py.append(t)
    if lat_py != lat_cc:
        print(f"the two runs differ: lat {lat_py!r} vs {lat_cc!r}", file=sys.stderr)
        return 1
    print(f"1 h at 100 Hz, batches of {a.batch}, CPU {a.cpu}: C++ best {min(cc):.4f} s, Python best {min(py):.4f} s, "
          f"ratio {min(py) / min(cc):.3f} (medians {sorted(py)[len(py) // 2]:.4f} / {sorted(cc)[len(cc) // 2]:.4f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
