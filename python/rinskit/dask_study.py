"""`rinskit study --dask ADDRESS` runs this: the study's pending jobs on the Dask scheduler at
ADDRESS, each saved in OUT/jobs as it completes. The command line then assembles results.json
from the saved jobs, as it does after a run on this machine."""
from __future__ import annotations

import argparse
import sys

from . import _core
from .study import run_pending_on_dask


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m rinskit.dask_study")
    p.add_argument("--address", required=True, help="Dask scheduler, e.g. tcp://127.0.0.1:8786")
    p.add_argument("--out", required=True)
    p.add_argument("--study", default="paper")
    p.add_argument("--quick", action="store_true")
    a = p.parse_args(argv)
    try:
        from distributed import Client
    except ImportError:
        print("rinskit: study: --dask needs Dask's distributed (Debian: python3-distributed)", file=sys.stderr)
        return 1
    _, specs, _ = _core.plan_study(a.study, a.quick)
    try:
        client = Client(a.address, timeout="20s")
    except OSError as e:
        print(f"rinskit: study: cannot reach the Dask scheduler at {a.address}: {e}", file=sys.stderr)
        return 1

    def show(done: int, total: int, job: str) -> None:
        print(f"[{done}/{total}] {job} done (dask)", file=sys.stderr, flush=True)

    with client:
        run_pending_on_dask(client, specs, a.out, show)
    return 0


if __name__ == "__main__":
    sys.exit(main())
