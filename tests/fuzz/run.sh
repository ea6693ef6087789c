#!/usr/bin/env bash
# Runs tipcast's libFuzzer targets (`make fuzz`): each for SECONDS on its seed corpus
# (tests/fuzz/corpus/<target>) and its kept regressions, with its dictionary. New inputs
# and crash files go under WORK/<target>/ (never into the tree); each target's output is in
# WORK/<target>.log. Prints one line per target (executions, exec/s, cov, ft, corpus) and
# exits non-zero when any target found a crash, a leak, a timeout or an out-of-memory.
#
#   tests/fuzz/run.sh BUILD_DIR SECONDS WORK_DIR TARGET...
#
# FUZZ_JOBS targets run at once (default: the number of cores), each on one core.
set -uo pipefail
build=$1 seconds=$2 work=$3
shift 3
src="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
start=$(date +%s)
jobs=${FUZZ_JOBS:-$(nproc)}
# One target: its summary line into WORK/<target>.line, its verdict into WORK/<target>.rc.
run_one() {
  local t=$1 bin="$build/fuzz/fuzz_$1"
  if [ ! -x "$bin" ]; then
    echo "fuzz: $bin is missing (make fuzz-build)" >"$work/$t.line"
    echo 1 >"$work/$t.rc"
    return
  fi
  mkdir -p "$work/$t/corpus" "$work/$t/artifacts"
  local dirs=("$work/$t/corpus" "$src/corpus/$t")
  [ -d "$src/regressions/$t" ] && dirs+=("$src/regressions/$t")
  local opts=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1
        -artifact_prefix="$work/$t/artifacts/")
  [ -f "$src/$t.dict" ] && opts+=(-dict="$src/$t.dict")
  local t0 t1 rc last execs rate cov ft corp status
  t0=$(date +%s)
  "$bin" "${opts[@]}" "${dirs[@]}" >"$work/$t.log" 2>&1
  rc=$?
  t1=$(date +%s)
  last=$(grep -E '^#[0-9]+' "$work/$t.log" | tail -1)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/$t.log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/$t.log")
  cov=$(sed -n 's/.*cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.*ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.*corp: \([0-9]*\/[0-9a-zA-Z]*\).*/\1/p' <<<"$last")
  status=ok
  [ $rc -ne 0 ] && status="FAILED (exit $rc; see $work/$t.log and $work/$t/artifacts/)"
  printf 'fuzz %-10s %4ss  %9s execs  %6s exec/s  cov %5s  ft %6s  corpus %-10s %s\n' \
    "$t" "$((t1 - t0))" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$status" >"$work/$t.line"
  echo $rc >"$work/$t.rc"
}
mkdir -p "$work"
running=0
for t in "$@"; do
  run_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n
    running=$((running - 1))
  fi
done
wait
failed=()
for t in "$@"; do
  cat "$work/$t.line"
  [ "$(cat "$work/$t.rc")" = 0 ] || failed+=("$t")
done
echo "fuzz: $# targets in $(($(date +%s) - start)) s"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: failed: ${failed[*]}"
  exit 1
fi
