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
  # clang 14, line tables only: backtraces and sanitizer reports keep file:line. Against gcc 12
  # -O2 -g1 on the same machine at the same time: test_control's largest file compiles in
  # 12.8 s against 19.4 s, and the whole normal suite takes 225 s of CPU against 347 s
  # (docs/development.md, "Build time"). Options given here come after and win.
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHAKE_WERROR=ON \
    -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
    "${options[@]}"
fi
# A full test run leaves the benchmarks out of build/ (tests/run.sh); a build of named targets
# (the demo's tune_servo, the bench scripts') puts them back first.
if [[ ${#targets[@]} -gt 0 ]] && grep -q '^SHAKE_BUILD_BENCH:BOOL=OFF' "$build/CMakeCache.txt"; then
  cmake -S "$root" -B "$build" -DSHAKE_BUILD_BENCH=ON > /dev/null
fi
cmake --build "$build" -j "$(nproc)" ${targets[@]+--target "${targets[@]}"}
