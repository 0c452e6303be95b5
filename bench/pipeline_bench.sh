#!/usr/bin/env bash
# Times the whole 3-day, 100 Hz pipeline (25.9 million samples) as a command, with its peak
# memory, against a baseline measured in the same run: the simulator alone (rinskit simulate
# without output). Usage: bench/pipeline_bench.sh [BUILD_DIR] [DURATION]
set -euo pipefail
build=${1:-build}
dur=${2:-3d}
bin="$build/rinskit"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
best() {  # best wall time of 3 runs of a command, in seconds, and its peak RSS in MB
  local bt=1e9 mem=0
  for _ in 1 2 3; do
    local t0 t1
    t0=$(date +%s.%N)
    "$@" >/dev/null
    t1=$(date +%s.%N)
    bt=$(python3 -c "print(min($bt, $t1 - $t0))")
  done
  echo "$bt"
}
sim=$(best "$bin" simulate --scheme fan48 --errors fan2021-table6 --duration "$dur" --summary "$tmp/sim.json")
run=$(best "$bin" run --scheme fan48 --errors fan2021-table6 --duration "$dur" --init truth --summary "$tmp/run.json")
python3 - "$tmp/run.json" "$sim" "$run" "$dur" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
sim, run, dur = float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
n = j["samples"]
print(f"pipeline {dur} at 100 Hz, fan48, Table 6 errors with noise, {n} samples")
print(f"  simulate alone (baseline): {sim:6.2f} s  {1e9*sim/n:6.1f} ns/sample")
print(f"  run (simulate+navigate):   {run:6.2f} s  {1e9*run/n:6.1f} ns/sample  = {run/sim:.2f} x baseline")
print(f"  navigation share:          {run-sim:6.2f} s  {1e9*(run-sim)/n:6.1f} ns/sample")
print(f"  peak memory of run:        {j['peak_memory_mb']:.1f} MB")
PY
