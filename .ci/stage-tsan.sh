#!/usr/bin/env bash
# ThreadSanitizer stage: the tests whose code runs on more than one thread (RT runner, rings,
# station and rig session, socket server, the daemon process), in build-tsan/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/.ci/sanitizer-env.sh"
dir="$root/build-tsan"
sanitizer_build "$dir" -DSHAKE_SANITIZE_THREAD=ON -- \
  test_daemon test_integration test_daemon_process shaketabled shakectl
cd "$dir"
# Threads: the RT runner and its rings (test_daemon), the station and rig session, the
# bare-table campaign through the servo thread, and the daemon process (socket, job,
# telemetry and servo threads, supervisor).
select='^(RtRunner|PeriodicLoop|SpscRing|LatencyStats|SocketServer|SocketServerTest|RigSession|'
select+='CampaignOnBareTables|Daemon[A-Za-z]*)\.'
ctest --output-on-failure -j "$(nproc)" --timeout 900 -R "$select"
