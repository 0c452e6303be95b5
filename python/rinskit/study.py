"""Studies from Python: the same plan, jobs, saved records and results.json as `rinskit study`,
run on this machine's cores or on a Dask cluster (a distributed.Client).

    import rinskit.study
    results = rinskit.study.run("paper", out="out/paper", quick=True)            # all cores
    results = rinskit.study.run("my-study.toml", out="out/mine", client=client)  # Dask

Each job is a JSON spec; a Dask worker runs it with rinskit._core.run_and_record and returns
the record, which this process saves as it completes. Killed and started again, a study runs
only the jobs that have no saved record, and ends with the same results.json.
"""
from __future__ import annotations

import json
from typing import Any, Callable, Dict, List, Optional

from . import _core


def plan(study: str = "paper", quick: bool = False) -> List[Dict[str, Any]]:
    """The job specs of a study (built-in name or TOML file), in plan order."""
    _, specs, _ = _core.plan_study(study, quick)
    return [json.loads(s) for s in specs]


def run_one(spec_json: str) -> str:
    """Run one job spec and return its record (spec, result or error, wall time) as JSON text.
    This is what a Dask worker runs; it needs only the rinskit package on the worker."""
    from rinskit import _core as core  # imported on the worker
    return core.run_and_record(spec_json)


def run_pending_on_dask(client, specs: List[str], out: str,
                        progress: Optional[Callable[[int, int, str], None]] = None) -> int:
    """Run the specs that have no saved record on the cluster; save each as it completes.
    Returns the number of jobs run."""
    from distributed import as_completed
    pending = _core.pending_jobs(specs, out)
    futures = client.map(run_one, pending, pure=False)
    done = 0
    for fut in as_completed(futures):
        record = fut.result()
        _core.save_record(out, record)
        done += 1
        if progress:
            progress(done, len(pending), json.loads(record)["spec"]["id"])
    return len(pending)


def run(study: str = "paper", out: Optional[str] = None, quick: bool = False, client=None, jobs: int = 0,
        report: bool = True) -> Dict[str, Any]:
    """Run a study and return results.json as a dict; with report=True also write report.html."""
    name, specs, _ = _core.plan_study(study, quick)
    out = out or f"out/{name}"
    _core.open_store(out)
    if client is None:
        _core.run_jobs(specs, out, jobs)
    else:
        run_pending_on_dask(client, specs, out)
    results = json.loads(_core.write_results(study, quick, specs, out))
    if report:
        from . import report as _report
        _report.write(out)
    return results
