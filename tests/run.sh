#!/usr/bin/env bash
# The whole test suite, in stages (each prints its wall time):
#   normal  build/ (warnings as errors), every CTest test
#   package the Debian package of build/ (lintian), installed into a fresh Debian root and checked
#   asan    build-asan/: the test executables under AddressSanitizer + UBSan
#   tsan    build-tsan/: the threaded tests under ThreadSanitizer
#   fuzz    build-asan/ (the asan stage's tree): each libFuzzer target for a bounded time over its corpus
# Usage: tests/run.sh [--quick | --stage normal|package|asan|tsan|fuzz ...]
#   --quick        the normal stage only (what a developer runs while working)
#   --stage S ...  only the stages named (e.g. --stage asan); default: all five, in the order
#                  normal, package, tsan, fuzz, asan (the quickest findings first;
#                  docs/development.md, "Test stages").
# Environment: SHAKE_FUZZ_SECONDS (per target, default 4), SHAKE_BUILD_DIR (normal stage).
# Installs missing packages first (.ci/install-deps.sh). Any test failure or sanitizer report
# fails its stage, and the script stops at the first failing stage.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

stages=(normal package tsan fuzz asan)
if [[ $# -gt 0 ]]; then
  case "$1" in
    --quick) stages=(normal) ;;
    --stage) shift; stages=("$@") ;;
    *) echo "usage: $0 [--quick | --stage normal|package|asan|tsan|fuzz ...]" >&2; exit 2 ;;
  esac
fi

for stage in "${stages[@]}"; do
  case "$stage" in
    normal|package|asan|tsan|fuzz) ;;
    *) echo "unknown stage '$stage' (normal, package, asan, tsan, fuzz)" >&2; exit 2 ;;
  esac
done

# A run of all five stages (CI's) keeps within CI's 25 minutes by leaving two things out of
# the normal stage's tree, when this run configures it (docs/development.md, "Test stages"):
# the fuzz replays (fuzz_replay.*), which the fuzz stage runs first over the same inputs under
# ASan and UBSan, and the benchmark programs, which no test runs (the bench scripts and a
# `--quick` run build them).
if [[ ${#stages[@]} -eq 5 ]]; then
  export SHAKE_NORMAL_CMAKE_OPTIONS="-DSHAKE_FUZZ_REPLAY=OFF -DSHAKE_BUILD_BENCH=OFF"
fi

# With both in the run, the fuzz stage builds the asan stage's programs too (one build of the
# tree they share: .ci/sanitizer-env.sh).
if [[ " ${stages[*]} " == *" fuzz "* && " ${stages[*]} " == *" asan "* ]]; then
  export SHAKE_FUZZ_BUILDS_ASAN_TESTS=1
fi

began=$SECONDS
existing=""
for d in build build-asan build-tsan; do
  if [[ -d $root/$d ]]; then existing+="$d "; fi
done
"$root/.ci/install-deps.sh"
times=("| packages | $((SECONDS - began)) s |")
# The package stage, mostly waiting on apt and dpkg in a fresh Debian root, runs beside the
# tsan stage's build when both are in the run; its output follows the tsan stage's, and a
# failure of it fails the run there.
beside=""
package_pid=""
if [[ " ${stages[*]} " == *" package "* && " ${stages[*]} " == *" tsan "* ]]; then
  beside=$(mktemp -d)
fi
trap '[[ -n $package_pid ]] && kill "$package_pid" 2>/dev/null || true' EXIT
finish_package() {
  [[ -n $package_pid ]] || return 0
  wait "$package_pid" || true
  package_pid=""
  local status took
  read -r status took < "$beside/result"
  echo "=== stage package (beside the tsan stage) ===" >&2
  cat "$beside/log" >&2
  rm -rf "$beside"
  if ((status != 0)); then
    echo "=== stage package failed (exit $status) ===" >&2
    exit "$status"
  fi
  echo "=== stage package passed in $took s (beside tsan) ===" >&2
  times+=("| package (beside tsan) | $took s |")
}
for stage in "${stages[@]}"; do
  start=$SECONDS
  if [[ -n $beside && $stage == package ]]; then
    echo "=== stage package (beside the tsan stage) ===" >&2
    ( s=$SECONDS; status=0; "$root/.ci/stage-package.sh" > "$beside/log" 2>&1 || status=$?
      echo "$status $((SECONDS - s))" > "$beside/result" ) &
    package_pid=$!
    continue
  fi
  echo "=== stage $stage ===" >&2
  "$root/.ci/stage-$stage.sh"
  echo "=== stage $stage passed in $((SECONDS - start)) s ===" >&2
  times+=("| $stage | $((SECONDS - start)) s |")
  if [[ $stage == tsan ]]; then finish_package; fi
done
finish_package
times+=("| all | $((SECONDS - began)) s |")
# The stage times as a table; with SHAKE_STAGE_TIMES=FILE also into FILE, with the date, the
# machine and the command (docs/results/test-stages.md is written so).
table=$(printf '| stage | wall time |\n| --- | --- |\n'; printf '%s\n' "${times[@]}")
echo "$table" >&2
if [[ -n ${SHAKE_STAGE_TIMES:-} ]]; then
  {
    echo "# Test stage times"
    echo
    echo "Written by \`SHAKE_STAGE_TIMES=$SHAKE_STAGE_TIMES ./tests/run.sh $*\` on $(date -u +%F)"
    echo "($(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo "no git"); $(nproc) cores,"
    echo "$(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1), $(free -g | awk '/Mem:/{print $2}') GiB;"
    echo "build folders at the start: ${existing:-none, a fresh clone})."
    echo
    echo "$table"
  } > "$SHAKE_STAGE_TIMES"
fi
