#!/usr/bin/env bash
# The whole test suite, in stages (each prints its wall time):
#   normal  build/ (warnings as errors), every CTest test
#   asan    build-asan/: the test executables under AddressSanitizer + UBSan
#   tsan    build-tsan/: the threaded tests under ThreadSanitizer
#   fuzz    build-fuzz/ (clang): each libFuzzer target for a bounded time over its corpus
# Usage: tests/run.sh [--quick | --stage normal|asan|tsan|fuzz ...]
#   --quick        the normal stage only (what a developer runs while working)
#   --stage S ...  only the stages named (e.g. --stage asan); default: all four, in the order
#                  normal, tsan, fuzz, asan (the quickest findings first;
#                  docs/development.md, "Test stages").
# Environment: SHAKE_FUZZ_SECONDS (per target, default 30), SHAKE_BUILD_DIR (normal stage).
# Installs missing packages first (.ci/install-deps.sh). Any test failure or sanitizer report
# fails its stage, and the script stops at the first failing stage.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

stages=(normal tsan fuzz asan)
if [[ $# -gt 0 ]]; then
  case "$1" in
    --quick) stages=(normal) ;;
    --stage) shift; stages=("$@") ;;
    *) echo "usage: $0 [--quick | --stage normal|asan|tsan|fuzz ...]" >&2; exit 2 ;;
  esac
fi

for stage in "${stages[@]}"; do
  case "$stage" in
    normal|asan|tsan|fuzz) ;;
    *) echo "unknown stage '$stage' (normal, asan, tsan, fuzz)" >&2; exit 2 ;;
  esac
done

"$root/.ci/install-deps.sh"
for stage in "${stages[@]}"; do
  start=$SECONDS
  echo "=== stage $stage ===" >&2
  "$root/.ci/stage-$stage.sh"
  echo "=== stage $stage passed in $((SECONDS - start)) s ===" >&2
done
