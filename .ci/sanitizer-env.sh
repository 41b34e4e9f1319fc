# Sourced by the sanitizer stages: every report is fatal and names its stack.
# (ASan: leaks too; UBSan: -fno-sanitize-recover=all at compile time, halt here as well.)
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="halt_on_error=1:abort_on_error=1:print_stacktrace=1"
export TSAN_OPTIONS="halt_on_error=1:abort_on_error=1:second_deadlock_stack=1"
# Configures (once) and builds `targets` into `dir` with the given options.
sanitizer_build() {
  local dir=$1; shift
  local -a options=() targets=()
  while [[ $# -gt 0 && $1 != -- ]]; do options+=("$1"); shift; done
  shift
  targets=("$@")
  local -a launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  if [[ ! -f "$dir/CMakeCache.txt" ]]; then
    cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHAKE_WERROR=ON \
      -DSHAKE_BUILD_BENCH=OFF "${launcher[@]}" "${options[@]}"
  fi
  cmake --build "$dir" -j "$(nproc)" --target "${targets[@]}"
}
# The asan stage's tree, which the fuzz stage shares: the same libraries under ASan + UBSan,
# plus the libFuzzer programs and coverage in the code they fuzz (SHAKE_FUZZ). One tree
# instead of two saves the fuzz stage building every library again (a third of its time).
# clang at -O1 with line tables only: gcc at -O2 with full debug information took over 45
# minutes for one Eigen-heavy file under ASan; clang -O1 builds the stage in CI's budget.
# Assertions stay on (no -DNDEBUG), Eigen's bounds checks included.
asan_dir="$root/build-asan"
# What the asan stage runs; the fuzz stage builds them with its own targets when tests/run.sh
# runs both (SHAKE_FUZZ_BUILDS_ASAN_TESTS=1): one build graph keeps both cores busy where two
# builds one after the other each end on one long file.
asan_test_targets=(test_config test_plant_sim test_hal test_control test_daemon test_integration
                   test_cli test_daemon_process shaketabled shakectl)
asan_build() {
  sanitizer_build "$asan_dir" -DSHAKE_SANITIZE_ADDRESS=ON -DSHAKE_FUZZ=ON \
    -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
    -- "$@"
}
