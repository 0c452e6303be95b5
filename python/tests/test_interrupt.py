"""Ctrl-C: a long call interrupted by SIGINT raises KeyboardInterrupt within 1 s, and the GIL is
free while it runs (another Python thread keeps going)."""
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import rinskit

# Each child starts one long call and says so; the parent sends SIGINT a moment later and
# times the child's answer. The child prints "interrupted" when KeyboardInterrupt reaches it.
SETUP = textwrap.dedent("""
    import sys, time
    import numpy as np
    import rinskit
    def static_record(hours):
        n = int(hours * 3600 * 100)
        t = np.arange(1, n + 1) * 0.01
        dth = np.tile([0.0, 7.292115e-5 * 0.01 * 0.83, 7.292115e-5 * 0.01 * 0.56], (n, 1))
        dv = np.tile([0.0, 0.0, 9.7949 * 0.01], (n, 1))
        return rinskit.Record(t, dth, dv, latitude="34 deg", longitude="0 deg")
""")
CALLS = {
    "calibrate": "rinskit.calibrate(scheme='fan48', duration='10 h', start_after='2 min', passes=5)",
    "run_simulation": "rinskit.run_simulation(rinskit.run_config(duration='48 h', noise=True))",
    "navigate_log": "rinskit.navigate_log(rec, output_interval='60 s')",
    "align_log": "rinskit.align_log(rec, align_length='23 h')",
    "run_job": "rinskit.run_job({'id': 'n', 'type': 'navigation', 'run': rinskit.run_config(duration='48 h')})",
    "simulator.next": "rinskit.simulator(rinskit.run_config(duration='48 h')).next(8000000)",
    "observability": "rinskit.observability('fan48', sequences=480)",
    "study.run": "import rinskit.study, tempfile; rinskit.study.run('paper', out=tempfile.mkdtemp(), jobs=2, "
                 "report=False)",
}


def child(call):
    prep = "rec = static_record(24)\n" if "rec" in call else ""  # 8.6 million samples, 0.5 GB
    return SETUP + prep + textwrap.dedent(f"""
        print("started", flush=True)
        try:
            for _ in range(100):  # repeated: a machine fast enough to end one call before the signal
                {call}
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
    """)


@pytest.mark.parametrize("name", sorted(CALLS))
def test_sigint_stops_a_long_call_within_a_second(name):
    p = subprocess.Popen([sys.executable, "-c", child(CALLS[name])], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    try:
        assert p.stdout.readline().strip() == "started", p.stderr.read()
        time.sleep(0.3)  # inside a call (the calls are repeated: 2 s or more in all unloaded)
        assert p.poll() is None, f"{name} ended before the signal: {p.stdout.read()!r} {p.stderr.read()[-2000:]}"
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        line = p.stdout.readline().strip()
        latency = time.monotonic() - sent
    finally:
        p.kill() if p.poll() is None else None
        p.wait()
    assert line == "interrupted", f"{name}: {line!r}\n{p.stderr.read()}"
    print(f"{name}: KeyboardInterrupt {latency * 1000:.0f} ms after SIGINT")
    assert latency < 1.0, f"{name}: {latency:.2f} s"


def test_the_gil_is_free_during_a_long_call():
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    th = threading.Thread(target=tick)
    th.start()
    try:
        t0 = time.monotonic()
        rinskit.run_simulation(rinskit.run_config(duration="24 h", noise=False), output_interval="600 s")
        t1 = time.monotonic()
    finally:
        stop.set()
        th.join()
    during = [t for t in ticks if t0 < t < t1]
    assert t1 - t0 > 0.3, "the call is too short to tell"
    # The other thread ran all along: no gap longer than 0.2 s.
    assert len(during) > 10 and np.max(np.diff([t0, *during, t1])) < 0.2
