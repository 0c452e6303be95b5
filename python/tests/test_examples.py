"""The examples run: a new scheme defined, analysed, simulated and navigated (Python and C++)."""
import os
import subprocess
import sys

from conftest import CLI, SOURCE


def test_python_example(tmp_path):
    r = subprocess.run([sys.executable, os.path.join(SOURCE, "examples", "python", "new_scheme.py"), "--duration",
                        "2 h", "--plot", str(tmp_path / "p.png")], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "8 sequences" in r.stdout and "max position error" in r.stdout
    assert "calibration: 30 states, 2 passes" in r.stdout
    assert (tmp_path / "p.png").stat().st_size > 10000


def test_cpp_example():
    exe = os.path.join(os.path.dirname(CLI), "example_new_scheme")
    r = subprocess.run([exe, "2"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "8 sequences" in r.stdout and "navigated 2.0 h" in r.stdout
