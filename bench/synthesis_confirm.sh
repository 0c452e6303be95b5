#!/usr/bin/env bash
# Confirms what `rinskit scheme search` claims with the full tools (docs/synthesis.md):
# for the comparison schemes and the best schemes of a search's output folder, at the nominal
# dwell and at every robust dwell, the 3-day `rinskit run` (Table 6 without noise, from the
# true attitude, 34 deg N, as the fast model assumes) beside the fast model's numbers in
# report.json; and at the nominal dwell the covariance analysis of `rinskit observability`
# beside the fast calibration objective.
# Usage: bench/synthesis_confirm.sh BUILD_DIR SEARCH_OUT_DIR [NUMBER_OF_BEST (default 1)]
set -euo pipefail
build=${1:?build folder}
out=${2:?output folder of rinskit scheme search --out}
nbest=${3:-1}
bin="$build/rinskit"
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$py" - "$out/report.json" "$nbest" > "$tmp/jobs" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
n = int(sys.argv[2])
dwells = [j["timing"]["dwell_s"]] + j["timing"]["robust_dwells_s"]
entries = [(c["name"], c["name"], c) for c in j["compare"]]
entries += [(f'{j["search"]}-best-{k + 1}', f'{j["search"]}-best-{k + 1}.toml', b) for k, b in enumerate(j["best"][:n])]
for label, scheme, e in entries:
    o = e["objectives"]
    fast = [o["nav_position"]] + o["robust_positions_nmi"]
    for k, (d, f) in enumerate(zip(dwells, fast)):
        dv = o["nav_max_abs_velocity_mps"] if k == 0 else {"E": -1, "N": -1}
        print(label, scheme, d, f, dv["E"], dv["N"], o["calibration_mean"], j["latitude_deg"], j["navigation_duration_s"],
              j["calibration_sequences"])
PY
printf "%-16s %6s %10s %10s %7s   %s\n" scheme dwell_s run_nmi fast_nmi diff "max |dv| E, N [m/s]: run / fast (nominal dwell)"
declare -A cal_done
while read -r label scheme dwell fast dve dvn cal lat dur nseq; do
  src="$scheme"
  [ -f "$out/$scheme" ] && src="$out/$scheme"
  "$bin" run --scheme "$src" --errors fan2021-table6 --noise off --duration "${dur}s" --latitude "$lat" \
    --init truth --dwell "${dwell}s" --summary "$tmp/run.json" > /dev/null
  "$py" - "$tmp/run.json" "$label" "$dwell" "$fast" "$dve" "$dvn" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
run = j["max_horizontal_position_error_nmi"]
fast = float(sys.argv[4])
line = f"{sys.argv[2]:<16} {float(sys.argv[3]):6.0f} {run:10.4f} {fast:10.4f} {100 * (fast - run) / run:+6.2f}%"
if float(sys.argv[5]) >= 0:
    v = j["max_abs_velocity_error_mps"]
    line += f"   {v['E']:.4f} / {float(sys.argv[5]):.4f}, {v['N']:.4f} / {float(sys.argv[6]):.4f}"
print(line)
PY
  if [ -z "${cal_done[$label]:-}" ]; then
    cal_done[$label]=1
    "$bin" observability "$src" --latitude "$lat" --sequences "$nseq" --json > "$tmp/obs.json"
    "$py" - "$tmp/obs.json" "$label" "$cal" >> "$tmp/cal" <<'PY'
import json, math, sys
j = json.load(open(sys.argv[1]))
r = j["sigma_ratio"]
names = ["eps_x", "eps_y", "eps_z", "nabla_x", "nabla_y", "nabla_z", "dSgx", "dMgyx", "dMgzx", "dSgy", "dMgzy",
         "dSgz", "dSax", "dMayx", "dMazx", "dMaxy", "dSay", "dMazy", "dMaxz", "dMayz", "dSaz"]
gm = math.exp(sum(math.log(r[k]) for k in names) / len(names))
fast = float(sys.argv[3])
print(f"{sys.argv[2]:<16} {gm:10.5f} {fast:10.5f} {100 * (fast - gm) / gm:+6.2f}%")
PY
  fi
done < "$tmp/jobs"
echo
printf "%-16s %10s %10s %7s\n" scheme observability fast diff
cat "$tmp/cal"
