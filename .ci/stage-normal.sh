#!/usr/bin/env bash
# Normal build (warnings as errors) and every CTest test.
# Usage: stage-normal.sh [build|test|realclock] (default: all of it). tests/run.sh starts the
# tsan stage's build after `build`, runs `test` (every test but the real-clock ones) beside it,
# and `realclock` (label realclock: they time the wall clock) once that build is done.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
part=${1:-all}
if [[ $part == build || $part == all ]]; then
  # shellcheck disable=SC2086  # options, space-separated (tests/run.sh)
  "$root/.ci/build.sh" ${SHAKE_NORMAL_CMAKE_OPTIONS:-}
fi
[[ $part == build ]] && exit 0
cd "${SHAKE_BUILD_DIR:-$root/build}"
# One test more than cores: many tests wait on sockets and child processes, and the suite
# passes with the machine busy beside it (virtual time; beside `stress-ng --cpu 2` too).
case $part in
  test) ctest --output-on-failure -j "$(($(nproc) + 1))" --timeout 900 -LE realclock ;;
  realclock) ctest --output-on-failure --timeout 900 -L realclock ;;
  *) ctest --output-on-failure -j "$(($(nproc) + 1))" --timeout 900 ;;
esac
