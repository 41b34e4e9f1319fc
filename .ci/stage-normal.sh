#!/usr/bin/env bash
# Normal build (warnings as errors) and every CTest test.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/.ci/build.sh"
cd "${SHAKE_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j "$(nproc)" --timeout 900
