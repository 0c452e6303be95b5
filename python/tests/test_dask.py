"""A study on a Dask LocalCluster with two workers gives the same results.json as one process,
through the Python API and through `rinskit study --dask`."""
import json

import pytest

import rinskit.study as rs
from conftest import SMALL_STUDY, run_cli

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster():
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with Client(c) as client:
            yield client


def test_dask_gives_the_single_process_results(tmp_path, cluster, small_study):
    single = (small_study / "results.json").read_text()
    rs.run(SMALL_STUDY, out=str(tmp_path / "api"), client=cluster, report=False)
    assert (tmp_path / "api" / "results.json").read_text() == single
    r = run_cli("study", SMALL_STUDY, "--dask", cluster.scheduler.address, "--no-report", "--out", str(tmp_path / "cli"))
    assert "(dask)" in r.stderr
    assert (tmp_path / "cli" / "results.json").read_text() == single
    res = json.loads(single)
    assert sum(j["status"] == "done" for j in res["jobs"]) >= 30
