#!/usr/bin/env bash
# AddressSanitizer + UBSan stage: the test executables and the two programs they run (no
# benchmarks) in build-asan/, and every CTest test on them.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/.ci/sanitizer-env.sh"
dir="$root/build-asan"
# clang at -O1 with line tables only: gcc at -O2 with full debug information took over 45
# minutes for one Eigen-heavy file under ASan; clang -O1 builds the stage in CI's budget.
# Assertions stay on (no -DNDEBUG), Eigen's bounds checks included.
sanitizer_build "$dir" -DSHAKE_SANITIZE_ADDRESS=ON -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -- \
  test_config test_plant_sim test_hal test_control test_daemon test_integration test_cli \
  test_daemon_process shaketabled shakectl fuzz_replay_at2 fuzz_replay_rpc3 fuzz_replay_reference_csv \
  fuzz_replay_frf_csv fuzz_replay_state_file fuzz_replay_config fuzz_replay_request
cd "$dir"
# Left out under ASan (each runs in the normal stage): the closed-loop iteration studies, the
# no-false-trip drives and the full-length real-record campaigns, 10-40 s each there and 3
# times that here, which repeat the code paths the shorter tests cover; the soak's 150 steps
# (its first steps run in the fault tests).
# The real-clock tests (label realclock) keep wall-clock margins that ASan's slowdown breaks;
# they run alone in the normal stage. The emulated Comedi boards (label comedi_emulated, a
# library preloaded into the test programs and the daemon) run in the normal stage only: they
# have not been tried under ASan.
slow='^(ClosedLoop\.|SafetyNormalOperation\.|DaemonSoak\.|RealRecord\.|FlexibleDeck\.)'
ctest --output-on-failure -j "$(nproc)" --timeout 900 -E "$slow" -LE 'realclock|comedi_emulated'
