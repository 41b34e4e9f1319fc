#!/usr/bin/env bash
# Configures (once) and builds incrementally into build/ with warnings as errors.
# Usage: .ci/build.sh [extra cmake -D options] [-- target...]   (no target: everything)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/.ci/install-deps.sh"
build="${SHAKE_BUILD_DIR:-$root/build}"
options=() targets=()
while [[ $# -gt 0 && $1 != -- ]]; do options+=("$1"); shift; done
[[ $# -gt 0 ]] && shift
targets=("$@")
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  # Line tables only (-g1): backtraces and sanitizer reports keep file:line, and the build
  # takes a third less time than with -g (docs/development.md, "Build time").
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHAKE_WERROR=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" "${options[@]}"
fi
cmake --build "$build" -j "$(nproc)" ${targets[@]+--target "${targets[@]}"}
