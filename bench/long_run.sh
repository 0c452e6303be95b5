#!/usr/bin/env bash
# 30-day runs at 100 Hz with a perfect IMU, static and under fan48 (docs/navigation.md, "Long
# runs"): the strapdown alone on exact increments (bench/strapdown_accuracy, errors and resident
# memory printed every simulated day) and the whole pipeline (rinskit run: simulate, navigate,
# compare with the truth, write nav.csv) for 3 and 30 days, whose peak memory must be the same.
# Checks the targets of issue 9: static < 1 m and < 0.01", rotating < 5 m and < 0.01".
#   bench/long_run.sh [BUILD_DIR] [DAYS]      (defaults: build, 30; about 2 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
days=${2:-30}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
py=/usr/bin/python3
fail=0

echo "== strapdown alone, exact increments, ${days} days (bench/strapdown_accuracy)"
for mode in static sim:fan48; do
  "$build"/bench/strapdown_accuracy "$mode" "$days" | tee "$out/$mode.txt"
done

echo "== the pipeline: rinskit run --errors perfect --noise off --init truth"
printf '%-8s %5s %14s %16s %12s %10s\n' scheme days "max pos [m]" "max att [arcsec]" "peak [MB]" "wall [s]"
for scheme in none fan48; do
  for d in 3 "$days"; do
    "$build"/rinskit run --scheme "$scheme" --errors perfect --noise off --duration "${d}d" --init truth \
      --output-rate '0.001 Hz' --out "$out/$scheme-$d" >/dev/null
    $py - "$out/$scheme-$d/summary.json" "$scheme" "$d" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]:<8} {sys.argv[3]:>5} {j['max_horizontal_position_error_m']:14.3e} "
      f"{j['max_attitude_error_arcsec']:16.3e} {j['peak_memory_mb']:12.2f} {j['wall_time_s']:10.1f}")
PY
  done
done

$py - "$out" "$days" <<'PY' || fail=1
import json, sys
out, days = sys.argv[1], sys.argv[2]
ok = True
for scheme, pos_tol in (("none", 1.0), ("fan48", 5.0)):
    a = json.load(open(f"{out}/{scheme}-3/summary.json"))
    b = json.load(open(f"{out}/{scheme}-{days}/summary.json"))
    if b["max_horizontal_position_error_m"] >= pos_tol or b["max_attitude_error_arcsec"] >= 0.01:
        print(f"FAIL {scheme}: beyond {pos_tol} m or 0.01 arcsec"); ok = False
    # Flat memory: the long run's peak within 1 MB of the short run's.
    if b["peak_memory_mb"] > a["peak_memory_mb"] + 1.0:
        print(f"FAIL {scheme}: peak memory {a['peak_memory_mb']:.2f} MB over 3 d, {b['peak_memory_mb']:.2f} MB over {days} d"); ok = False
print("targets met, memory flat" if ok else "targets missed")
sys.exit(0 if ok else 1)
PY
exit "$fail"
