#!/usr/bin/env bash
# The main job on the simulated rig: installs missing packages, builds, then checks the
# shipped configuration of the two-table rig.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/.ci/build.sh"
build="${SHAKE_BUILD_DIR:-$root/build}"
"$build/daemon/shaketabled" --config "$root/config/sim.yaml" --check-config
