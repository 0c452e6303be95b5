#!/usr/bin/env bash
# Confirms what `rinskit scheme search` claims with the full tools (docs/synthesis.md):
# for the comparison schemes and the best schemes of a search's output folder, at the nominal
# dwell and at every robust dwell, the 3-day `rinskit run` (Table 6 without noise, from the
# true attitude, 34 deg N, as the fast model assumes) beside the fast model's numbers in
# report.json; and at the nominal dwell the covariance analysis of `rinskit observability`
# beside the fast calibration objective; then the calibration filter of `rinskit calibrate`
# (docs/calibration.md) on the same simulated records for every scheme: CAL_RUNS seeds
# (default 10, seeds 1...) of fan2021-table7 with noise, a 5-min static start and CAL_MINUTES
# (default 60) of the scheme, zero velocity measured at CAL_VELOCITY_NOISE (default the filter's
# 1e-4 m/s), each state's mean 1 sigma and RMS error and the NEES, beside
# the covariance analysis (`rinskit observability`) run with the filter's prior, noises and
# measurements over the same time: what the search predicted against what the filter gives.
# Usage: bench/synthesis_confirm.sh BUILD_DIR SEARCH_OUT_DIR [NUMBER_OF_BEST (default 1)]
# PARTS="navigation calibration" (the default) runs both parts; name one to run only it.
set -euo pipefail
build=${1:?build folder}
out=${2:?output folder of rinskit scheme search --out}
nbest=${3:-1}
parts=${PARTS:-navigation calibration}
cal_runs=${CAL_RUNS:-10}
cal_minutes=${CAL_MINUTES:-60}
cal_vnoise=${CAL_VELOCITY_NOISE:-1e-4 m/s}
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
              j["calibration_sequences"], e["sequences"], e["period_s"], o["calibration_worst"])
PY
scheme_file() { if [ -f "$out/$1" ]; then echo "$out/$1"; else echo "$1"; fi; }

if [[ " $parts " == *" navigation "* ]]; then
printf "%-16s %6s %10s %10s %7s   %s\n" scheme dwell_s run_nmi fast_nmi diff "max |dv| E, N [m/s]: run / fast (nominal dwell)"
declare -A cal_done
while read -r label scheme dwell fast dve dvn cal lat dur nseq _; do
  src=$(scheme_file "$scheme")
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
fi

[[ " $parts " == *" calibration "* ]] || exit 0
# The calibration filter's prior (calib::PriorSigma's defaults, docs/calibration.md), given to
# the covariance analysis too so that its sigma and the filter's are comparable state by state.
prior=(phi_E='0.1 deg' phi_N='0.1 deg' phi_U='1 deg' dv_E='0.1 m/s' dv_N='0.1 m/s' dv_U='0.1 m/s' dL='0.1 m'
       dlambda='0.1 m' dh='0.1 m')
for s in eps_x eps_y eps_z; do prior+=("$s=0.1 deg/h"); done
for s in nabla_x nabla_y nabla_z; do prior+=("$s=1000 ug"); done
for s in dSgx dSgy dSgz dSax dSay dSaz; do prior+=("$s=100 ppm"); done
for s in dMgyx dMgzx dMgzy dMayx dMazx dMaxy dMazy dMaxz dMayz; do prior+=("$s=100 arcsec"); done
sigma0=()
for p in "${prior[@]}"; do sigma0+=(--sigma0 "$p"); done
echo
echo "Calibration filter: fan2021-table7 with noise, 5 min static start + ${cal_minutes} min, seeds 1..${cal_runs};"
echo "covariance analysis: the same ${cal_minutes} min, the filter's prior, zero velocity at ${cal_vnoise}, 5 ug/sqrt(Hz)"
: > "$tmp/caljobs"
awk '!seen[$1]++' "$tmp/jobs" | while read -r label scheme dwell fast dve dvn cal lat dur nseq seqs period worst; do
  src=$(scheme_file "$scheme")
  nseq_cal=$("$py" -c "print(max(1, round($cal_minutes * 60 * $seqs / $period)))")
  "$bin" calibrate --simulate --scheme "$src" --errors fan2021-table7 --noise on --latitude "$lat" \
    --duration "$((cal_minutes + 5))min" --velocity-noise "$cal_vnoise" --seed 1 --monte-carlo "$cal_runs" --json > "$tmp/mc-$label.json"
  "$bin" observability "$src" --latitude "$lat" --sequences "$nseq_cal" --measure velocity \
    --velocity-noise "$cal_vnoise" --vrw '5 ug/sqrt(Hz)' "${sigma0[@]}" --json > "$tmp/cov-$label.json"
  echo "$label $cal $worst $nseq_cal" >> "$tmp/caljobs"
done
"$py" - "$tmp" <<'PY'
import json, math, sys
tmp = sys.argv[1]
prior = {"deg/h": 0.1, "ug": 1000.0, "ppm": 100.0, "arcsec": 100.0}
names = ["eps_x", "eps_y", "eps_z", "nabla_x", "nabla_y", "nabla_z", "dSgx", "dMgyx", "dMgzx", "dSgy", "dMgzy",
         "dSgz", "dSax", "dMayx", "dMazx", "dMaxy", "dSay", "dMazy", "dMaxz", "dMayz", "dSaz"]
rows = []
for line in open(f"{tmp}/caljobs"):
    label, fast_mean, fast_worst, nseq = line.split()
    mc = json.load(open(f"{tmp}/mc-{label}.json"))
    cov = json.load(open(f"{tmp}/cov-{label}.json"))["sigma_ratio"]
    st = mc["states"]
    ratio = {k: st[k]["mean_sigma"] / prior[st[k]["unit"]] for k in names}
    rms = {k: st[k]["rms_error"] / prior[st[k]["unit"]] for k in names}
    rows.append((label, float(fast_mean), float(fast_worst), int(nseq), cov, ratio, rms, mc))
gm = lambda d: math.exp(sum(math.log(d[k]) for k in names) / len(names))
worst = lambda d: max(names, key=lambda k: d[k])
print(f"{'scheme':<16} {'search mean':>11} {'worst':>7} | {'cov mean':>11} {'worst':>15} | {'filter sigma':>12} "
      f"{'worst':>15} | {'filter rms':>10} {'worst':>15} | NEES (95% of the mean)")
for label, fm, fw, nseq, cov, ratio, rms, mc in rows:
    wc, wf, wr = worst(cov), worst(ratio), worst(rms)
    n = mc["nees"]
    print(f"{label:<16} {fm:11.5f} {fw:7.4f} | {gm(cov):11.3e} {cov[wc]:.2e} {wc:<6} | {gm(ratio):12.3e} "
          f"{ratio[wf]:.2e} {wf:<6} | {gm(rms):10.3e} {rms[wr]:.2e} {wr:<6} | {n['mean']:.1f} "
          f"({n['low_95']:.1f}-{n['high_95']:.1f}, {mc['runs']} runs)")
print()
print("sigma ratio to the filter's prior, state by state: covariance analysis / filter (mean 1 sigma)")
print(f"{'state':<8}" + "".join(f" {r[0]:>21}" for r in rows))
for k in names:
    print(f"{k:<8}" + "".join(f" {r[4][k]:10.3e}/{r[5][k]:10.3e}" for r in rows))
base = rows[0]
print()
print(f"against {base[0]}: states with a filter sigma no larger; geometric mean and worst ratio of the sigma")
for label, fm, fw, nseq, cov, ratio, rms, mc in rows[1:]:
    q = {k: ratio[k] / base[5][k] for k in names}
    qc = {k: cov[k] / base[4][k] for k in names}
    print(f"{label:<16} filter: {sum(q[k] <= 1 for k in names):2d}/21, {gm(q):.3f}, {max(q.values()):.3f} ({worst(q)});"
          f" covariance analysis: {sum(qc[k] <= 1 for k in names):2d}/21, {gm(qc):.3f}, {max(qc.values()):.3f} ({worst(qc)})")
PY
