#!/usr/bin/env bash
# Build the libFuzzer targets of fuzz/ (clang 14, AddressSanitizer + UndefinedBehaviorSanitizer)
# in the sanitizers' tree build-asan/ (scripts/asan-build.sh, shared with scripts/sanitize.sh:
# after it, nothing is left to build) and run each for a fixed time, as many at once as there are
# cores.
#   scripts/fuzz.sh [SECONDS_PER_TARGET [TARGET...]]     default: 30 s, every target
# CI (scripts/ci-checks.sh) runs the short default; run it longer by hand (e.g. 3600). Seeds are
# fuzz/corpus/<target>/ and fuzz/regressions/<target>/ (read only); the inputs a run adds go to
# build-asan/fuzz/corpus/<target>/, findings to build-asan/fuzz/findings/<target>/, logs and the
# number of executions to build-asan/fuzz/logs/. Exit status 1 if any target found something: fix
# it and keep the input in fuzz/regressions/<target>/ (the default suite replays it). libFuzzer's
# seed is RINSKIT_FUZZ_SEED (default 1): from the same corpus a run makes the same inputs in the
# same order on any machine, so a CI finding is reproducible; a long run by hand may take others.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
shift || true
if [ $# -gt 0 ]; then
  targets=("$@")
else
  read -r -a targets < <(sed -n 's/^set(RINSKIT_FUZZ_TARGETS \(.*\))$/\1/p' fuzz/CMakeLists.txt)
fi
bash scripts/asan-build.sh rinskit_fuzz
fz=build-asan/fuzz
mkdir -p "$fz"/logs
# The file readers' targets write each input to a file: in memory if possible.
if [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi
export ASAN_OPTIONS=detect_leaks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

run_one() {
  local t=$1 seeds=(fuzz/corpus/"$1")
  [ -d fuzz/regressions/"$t" ] && seeds+=(fuzz/regressions/"$t")
  mkdir -p "$fz"/corpus/"$t" "$fz"/findings/"$t"
  if "$fz"/fuzz_"$t" -max_total_time="$seconds" -seed="${RINSKIT_FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$fz"/findings/"$t"/ "$fz"/corpus/"$t" "${seeds[@]}" >"$fz"/logs/"$t".log 2>&1; then
    echo ok >"$fz"/logs/"$t".status
  else
    echo FINDING >"$fz"/logs/"$t".status
  fi
}
running=0
for t in "${targets[@]}"; do
  run_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$(nproc)" ]; then
    wait -n
    running=$((running - 1))
  fi
done
wait

{
  printf '%-12s %12s %8s %s\n' target executions seconds result
  for t in "${targets[@]}"; do
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$fz"/logs/"$t".log | tail -1)
    printf '%-12s %12s %8s %s\n' "$t" "${runs:-?}" "$seconds" "$(cat "$fz"/logs/"$t".status)"
  done
} | tee "$fz"/logs/summary.txt
# The status is taken here, not inside the pipeline above: a variable set in a pipeline's
# subshell is lost, and the script exited 0 with a finding.
status=0
for t in "${targets[@]}"; do
  [ "$(cat "$fz"/logs/"$t".status)" = ok ] || status=1
done
if [ "$status" -ne 0 ]; then
  echo "fuzzing found something: see $fz/logs/<target>.log and $fz/findings/" >&2
  for t in "${targets[@]}"; do
    [ "$(cat "$fz"/logs/"$t".status)" = ok ] || tail -40 "$fz"/logs/"$t".log >&2
  done
fi
exit "$status"
