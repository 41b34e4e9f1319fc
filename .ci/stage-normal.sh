#!/usr/bin/env bash
# Normal build (warnings as errors) and every CTest test.
# Usage: stage-normal.sh [build|test] (default: both; tests/run.sh starts the next stage's build
# between the two).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
part=${1:-all}
if [[ $part != test ]]; then
  # shellcheck disable=SC2086  # options, space-separated (tests/run.sh)
  "$root/.ci/build.sh" ${SHAKE_NORMAL_CMAKE_OPTIONS:-}
fi
[[ $part == build ]] && exit 0
cd "${SHAKE_BUILD_DIR:-$root/build}"
# One test more than cores: many tests wait on sockets and child processes, and the suite
# passes with the machine busy beside it (virtual time; beside `stress-ng --cpu 2` too).
ctest --output-on-failure -j "$(($(nproc) + 1))" --timeout 900
