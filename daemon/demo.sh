#!/usr/bin/env bash
# The main job on the simulated rig: installs missing packages, builds, checks the shipped
# configuration of the two-table rig, then measures the closed-loop response of its servo
# loop on the simulated plant (virtual time: about ten seconds).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/.ci/build.sh"
build="${SHAKE_BUILD_DIR:-$root/build}"
"$build/daemon/shaketabled" --config "$root/config/sim.yaml" --check-config
echo
echo "Servo loop on the simulated rig (both tables in phase, specimen on):"
"$build/bench/tune_servo" --config "$root/config/sim.yaml"
