#!/usr/bin/env bash
# Fuzz stage: builds the libFuzzer targets of tests/fuzz with clang (ASan + UBSan, assertions
# on) in build-asan/, the asan stage's tree (.ci/sanitizer-env.sh), and runs each for
# SHAKE_FUZZ_SECONDS (default 4: ten targets two at a time fuzz for 20 s; 6 until the web console came, 10 until
# the stages together came near CI's 25 minutes, 20 with seven targets) over its seeds, the inputs that once crashed and the
# project's real files, one target per core at a time. New inputs go to
# build-asan/fuzz/corpus/ (kept between runs, so coverage accumulates); a crash, hang
# (-timeout) or out-of-memory (-rss_limit_mb) is saved to build-asan/fuzz/artifacts/<target>/
# and fails the stage after all targets ran. To turn a finding into a regression: copy the
# artifact into tests/fuzz/<target>/regressions/, fix the code, and the replay test
# (ctest -L fuzz_replay) keeps it fixed.
#
# The long run (docs/development.md#bad-input-and-fuzzing): SHAKE_FUZZ_RUNS=N gives each
# target N executions (-runs) within SHAKE_FUZZ_SECONDS, one target at a time
# (SHAKE_FUZZ_JOBS, default one per core), SHAKE_FUZZ_TARGETS a subset, and
# SHAKE_FUZZ_REPORT=FILE writes the executions each reached as docs/results' table.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/.ci/sanitizer-env.sh"
seconds=${SHAKE_FUZZ_SECONDS:-4}
if [[ ${SHAKE_FUZZ_BUILDS_ASAN_TESTS:-} == 1 ]]; then
  asan_build fuzzers "${asan_test_targets[@]}"
else
  asan_build fuzzers
fi
dir="$asan_dir/fuzz"
programs="$asan_dir/tests/fuzz"

# target: max input length, then the read-only corpus folders besides its own.
declare -A max_len=([at2]=8192 [rpc3]=16384 [reference_csv]=8192 [frf_csv]=65536 [state_file]=4096
                    [config]=16384 [request]=4096 [campaign_folder]=20000
                    [shakectl_args]=1024 [commands]=2048)
declare -A extra=([at2]="$root/tests/control/fixtures"
                  [config]="$root/config $root/tests/cli/fixtures")
# One target per core at a time: each libFuzzer process is single-threaded.
fuzz_target() {
  local target=$1
  local corpus="$dir/corpus/$target" artifacts="$dir/artifacts/$target"
  mkdir -p "$corpus" "$artifacts"
  local -a inputs=() options=()
  # pending/: findings whose fix is someone else's change in flight; they fail the stage
  # until it lands (then they move to regressions/).
  for sub in seeds regressions pending; do
    [[ -d "$root/tests/fuzz/$target/$sub" ]] && inputs+=("$root/tests/fuzz/$target/$sub")
  done
  # shellcheck disable=SC2206  # the extra folders are space-separated on purpose
  inputs+=(${extra[$target]:-})
  local dict="$root/tests/fuzz/$target/$target.dict"
  [[ -f "$dict" ]] && options+=(-dict="$dict")
  local log="$dir/fuzz_$target.log" status=0
  # -use_value_profile: comparisons count as coverage, so inputs creep up on a bound (the
  # wrapped iterations count was found this way).
  [[ -n ${SHAKE_FUZZ_RUNS:-} ]] && options+=(-runs="$SHAKE_FUZZ_RUNS")
  "$programs/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len="${max_len[$target]}" -use_value_profile=1 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "${options[@]}" "$corpus" "${inputs[@]}" >"$log" 2>&1 ||
    status=$?
  echo "$status" >"$dir/fuzz_$target.status"
}
targets=(at2 rpc3 reference_csv frf_csv state_file config request campaign_folder shakectl_args commands)
# shellcheck disable=SC2206  # a space-separated list on purpose
[[ -n ${SHAKE_FUZZ_TARGETS:-} ]] && targets=(${SHAKE_FUZZ_TARGETS})
jobs_max=${SHAKE_FUZZ_JOBS:-$(nproc)}
for target in "${targets[@]}"; do
  while (($(jobs -rp | wc -l) >= jobs_max)); do wait -n || true; done
  fuzz_target "$target" &
done
wait
failed=()
report=${SHAKE_FUZZ_REPORT:-}
if [[ -n $report ]]; then
  {
    echo "# Results: the long fuzz run"
    echo
    echo "> **Produced by** \`SHAKE_FUZZ_RUNS=${SHAKE_FUZZ_RUNS:-} SHAKE_FUZZ_SECONDS=$seconds" \
      "SHAKE_FUZZ_JOBS=$jobs_max SHAKE_FUZZ_REPORT=$report ./tests/run.sh --stage fuzz\`"
    echo "> on $(date -u +%Y-%m-%d), $(nproc) cores ($(uname -m)), git $(git -C "$root" rev-parse --short HEAD)."
    echo "> Each target runs until its executions or its seconds are used up; the corpus of"
    echo "> earlier runs (build-asan/fuzz/corpus/) is its starting point."
    echo
    echo "| target | executions | seconds | coverage (edges) | corpus files | finding |"
    echo "| --- | --- | --- | --- | --- | --- |"
  } >"$report"
fi
for target in "${targets[@]}"; do
  log="$dir/fuzz_$target.log" status=$(cat "$dir/fuzz_$target.status")
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  took=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | grep -o 'in [0-9]*' | grep -o '[0-9]*' || echo "$seconds")
  files=$(ls "$dir/corpus/$target" | wc -l)
  echo "fuzz_$target: $runs executions in ${took} s, $cov, corpus $files files, exit $status"
  if [[ -n $report ]]; then
    finding=none
    [[ $status -ne 0 ]] && finding="exit $status: see $dir/artifacts/$target/"
    echo "| \`$target\` | $runs | $took | ${cov#cov: } | $files | $finding |" >>"$report"
  fi
  if [[ $status -ne 0 ]]; then
    failed+=("$target")
    grep -E "ERROR|invariant|SUMMARY|Test unit written|deadly signal|timeout|out-of-memory" "$log" | head -20 >&2
  fi
done
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz stage: findings in ${failed[*]} (logs: $dir/fuzz_<target>.log, inputs: $dir/artifacts/)" >&2
  exit 1
fi
