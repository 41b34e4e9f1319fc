#!/usr/bin/env bash
# Configures (once) and builds incrementally into build/ with warnings as errors.
# Usage: .ci/build.sh [extra cmake -D options]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/.ci/install-deps.sh"
build="${SHAKE_BUILD_DIR:-$root/build}"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHAKE_WERROR=ON "$@"
fi
cmake --build "$build" -j "$(nproc)"
