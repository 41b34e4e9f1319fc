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
