#!/usr/bin/env bash
# `pip install .` as a user does it, checked (CI: scripts/ci-checks.sh): a fresh clone of this
# checkout into a temporary folder, a fresh venv of Debian's Python with its packages
# (--system-site-packages: numpy; no registry is reachable, so --no-build-isolation --no-index),
# `pip install .`, then from another folder `import rinskit`, its version, and a short simulated
# calibration. Exits non-zero on any failure. RINSKIT_PIP_KEEP=1 keeps the temporary folder.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
py=/usr/bin/python3  # named: the first python3 on PATH may be another interpreter without numpy
tmp="$(mktemp -d "${TMPDIR:-/tmp}/rinskit-pip.XXXXXX")"
[ "${RINSKIT_PIP_KEEP:-0}" = 1 ] || trap 'rm -rf "$tmp"' EXIT
start=$(date +%s)
git clone -q --no-local "$here" "$tmp/src"
# The commit this checkout is at (a branch, a worktree or a detached HEAD alike); uncommitted
# changes are not part of it.
git -C "$tmp/src" fetch -q "$here" HEAD
git -C "$tmp/src" checkout -q --detach FETCH_HEAD
echo "pip-check: clone of $(git -C "$tmp/src" rev-parse --short HEAD) in $tmp/src"
"$py" -m venv --system-site-packages "$tmp/venv"
# The clone's folder is hashed out of the compile commands, so the cache of other builds hits.
export CCACHE_BASEDIR="$tmp/src" CCACHE_NOHASHDIR=1
export CMAKE_BUILD_PARALLEL_LEVEL="${CMAKE_BUILD_PARALLEL_LEVEL:-2}"
(cd "$tmp/src" && "$tmp/venv/bin/pip" install -q --no-build-isolation --no-index .)
installed=$(date +%s)
echo "pip-check: pip install . took $((installed - start)) s"
mkdir "$tmp/elsewhere"
cd "$tmp/elsewhere"
"$tmp/venv/bin/python" - "$tmp/src" <<'PY'
import os, sys
import rinskit
src = sys.argv[1]
where = os.path.dirname(rinskit.__file__)
assert not where.startswith(src), f"rinskit imported from the sources ({where}), not the venv"
assert rinskit.__version__ not in ("", "unknown"), rinskit.__version__
print("rinskit", rinskit.__version__, "from", where)
r = rinskit.calibrate(scheme="fan48", duration="10 min", start_after="2 min", noise=False, passes=2)
i = r.states.index("eps_x")
print(f"calibrated {len(r.states)} states in {len(r.passes)} passes: eps_x = {r.estimate[i]:.5f} "
      f"+- {r.sigma[i]:.5f} {r.units[i]}")
assert len(r.states) == 30 and r.sigma[i] > 0
for name, truth in r.truth.items():
    assert abs(r.errors_against_truth[name]) <= 0.05 * abs(truth) + 3 * r.sigmas[name], name
PY
echo "pip-check: ok ($(( $(date +%s) - start )) s in all)"
