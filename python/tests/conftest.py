"""Shared fixtures of the Python tests: the CLI, the source tree, and one small study run."""
import os
import shutil
import subprocess

import pytest

SOURCE = os.environ.get("RINSKIT_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
CLI = os.environ.get("RINSKIT_CLI", os.path.join(SOURCE, "build", "rinskit"))
SMALL_STUDY = os.path.join(SOURCE, "tests", "data", "studies", "small.toml")


def run_cli(*args, check=True):
    r = subprocess.run([CLI, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"rinskit {' '.join(args)} failed ({r.returncode}):\n{r.stderr}")
    return r


@pytest.fixture(scope="session")
def small_study(tmp_path_factory):
    """The small study, run once by the command line with its report."""
    out = tmp_path_factory.mktemp("small") / "out"
    run_cli("study", SMALL_STUDY, "--jobs", "2", "--out", str(out))
    return out


@pytest.fixture(scope="session")
def artifacts():
    d = os.environ.get("RINSKIT_ARTIFACTS", os.path.join(SOURCE, "build", "test-artifacts"))
    os.makedirs(d, exist_ok=True)
    return d


def chromium():
    return shutil.which("chromium") or "/usr/bin/chromium"
