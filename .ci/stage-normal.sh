#!/usr/bin/env bash
# Normal build (warnings as errors) and every CTest test.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck disable=SC2086  # options, space-separated (tests/run.sh)
"$root/.ci/build.sh" ${SHAKE_NORMAL_CMAKE_OPTIONS:-}
cd "${SHAKE_BUILD_DIR:-$root/build}"
# One test more than cores: many tests wait on sockets and child processes, and the suite
# passes with the machine busy beside it (virtual time; beside `stress-ng --cpu 2` too).
ctest --output-on-failure -j "$(($(nproc) + 1))" --timeout 900
