#!/usr/bin/env bash
# ThreadSanitizer stage: the tests whose code runs on more than one thread (RT runner, rings,
# station and rig session, socket server, the daemon process), in build-tsan/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/.ci/sanitizer-env.sh"
dir="$root/build-tsan"
# clang at -O1 with line tables only: against gcc 12 at -O2 -g1 on the same machine, the stage's
# build took 169 s against 249 s and its tests 83 s against 106 s. (The no-allocation guard
# counts through the sanitizer's allocator hooks, so clang's TSan runtime, which defines
# operator new itself, links with it.)
sanitizer_build "$dir" -DSHAKE_SANITIZE_THREAD=ON -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -- \
  test_threads test_daemon_process shaketabled shakectl
cd "$dir"
# Threads: the no-allocation guard (that it counts under TSan too), the RT runner and its rings,
# the station and rig session, the bare-table campaign through the servo thread (test_threads:
# those files of test_daemon and test_integration), and the daemon process (socket, job,
# telemetry and servo threads, supervisor).
select='^(NoAllocGuard|RtRunner|PeriodicLoop|SpscRing|LatencyStats|SocketServer|SocketServerTest|RigSession|'
select+='CampaignOnBareTables|Daemon[A-Za-z]*)\.'
# Left out: the daemon-process tests that run whole campaigns or long plays over the socket
# (15-25 s each without TSan on a loaded 2-core machine; under TSan's 5-15x they pass the
# test client's 60 s reply timeout, as 3 of them did in session 3). Their threads are the
# same as those of the tests that stay: a campaign through the servo thread in process
# (CampaignOnBareTables, no client timeout), and the daemon's socket, job, telemetry and
# supervisor threads in the short daemon-process tests (bad input, state guards, a fault and
# reset, the systemd pings).
exclude='^Daemon(Campaign\.|Shutdown\.|StateGuard\.StatusFromASecondClient|'
# Monitor.FiftyStalled... measures the daemon's resident memory: TSan's shadow memory is in it
# (459 MB against its 388 MB bound, no report), a figure for the normal stage.
exclude+='RunControl\.(IdentifyThenIterate|StopEndsTheCampaign)|Soak\.|FaultInjection|FaultDuringPlay|'
exclude+='Monitor\.FiftyStalled|'
# A whole campaign, then its tampered copies resumed (the readers' logic, in the normal stage).
exclude+='ResumeChecks\.|'
# A whole campaign over the socket as another user (24-29 s each under TSan, the stage's
# longest after the in-process campaign); the peer's rights are the file thread's, which the
# short tests run, and are checked in the normal and asan stages.
exclude+='Safety\.(FilesARequestNamesAreOpenedWithThePeersRights|AnUnprivilegedDaemonWithOnlySetuidAndSetgidOpensFilesWithThePeersRights))|'
# One whole campaign under TSan (the adaptive one: job, servo and socket threads together);
# resuming at a level is the same threads, and its logic runs in the other stages.
exclude+='CampaignOnBareTables\.ACampaignWithLevelsResumes'
ctest --output-on-failure -j "$(nproc)" --timeout 900 -R "$select" -E "$exclude"
