#!/usr/bin/env bash
# The main job on the simulated rig: installs missing packages, builds, checks the shipped
# configuration of the two-table rig, then measures the closed-loop response of its servo
# loop on the simulated plant (virtual time: about ten seconds), and finally starts the daemon
# and its web console, and runs a short campaign through shakectl while the console shows it.
# Usage: daemon/demo.sh [--stay]   (--stay: keep the daemon and the console up afterwards, until
#                                   Ctrl-C, to look at the page)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
stay=0
[[ ${1:-} == --stay ]] && stay=1
# Only the four programs it runs (no tests, no benchmarks).
"$root/.ci/build.sh" -- shaketabled shakectl shaketable-web tune_servo
build="${SHAKE_BUILD_DIR:-$root/build}"
"$build/daemon/shaketabled" --config "$root/config/sim.yaml" --check-config
echo
echo "Servo loop on the simulated rig (both tables in phase, specimen on):"
"$build/bench/tune_servo" --config "$root/config/sim.yaml"

echo
echo "The daemon on the simulated rig (virtual time): hydraulics on, a short adaptive campaign"
echo "on a synthetic earthquake through shakectl, the campaign summary, a clean shutdown:"
work=$(mktemp -d /tmp/shaketable-demo.XXXXXX)
# The shipped rig as it is: no socket group (an owner-only socket), and the user who starts
# the daemon may move the simulated table.
"$build/daemon/shaketabled" --config "$root/config/sim.yaml" --socket "$work/shaketabled.sock" \
  --data-dir "$work/data" --virtual-time --log-level warn &
daemon=$!
console=""
trap 'kill "$daemon" $console 2>/dev/null || true' EXIT
ctl() { "$build/daemon/shakectl" --socket "$work/shaketabled.sock" "$@"; }
for _ in $(seq 100); do
  [[ -S "$work/shaketabled.sock" ]] && break
  kill -0 "$daemon" 2>/dev/null || { echo "shaketabled did not start" >&2; exit 1; }
  sleep 0.05
done
# The operator's console beside it (loopback only; SHAKE_WEB_LISTEN=127.0.0.1:8080 for a
# fixed port): it prints its address with the login token once it serves.
"$build/daemon/shaketable-web" --socket "$work/shaketabled.sock" \
  --listen "${SHAKE_WEB_LISTEN:-127.0.0.1:0}" > "$work/console.txt" 2> "$work/console.log" &
console=$!
for _ in $(seq 100); do
  grep -q '^console: ' "$work/console.txt" 2>/dev/null && break
  kill -0 "$console" 2>/dev/null || { cat "$work/console.log" >&2; echo "shaketable-web did not start" >&2; exit 1; }
  sleep 0.05
done
grep '^console: ' "$work/console.txt"
echo "(open it in a browser on this machine, or from another one through ssh -L PORT:127.0.0.1:PORT;"
echo " in virtual time the campaign below takes seconds: ./daemon/demo.sh --stay keeps the page up)"
"$build/daemon/shakectl" reference build --config "$root/config/sim.yaml" --synthetic --seed 1 \
  --duration-s 8 --out "$work/ref.csv" > /dev/null
ctl hydraulics on
# The reply says how the campaign ended; show status and the summary either way, then fail
# the demo if the campaign did not complete.
campaign=0
ctl campaign --reference "$work/ref.csv" --identify --method adaptive --iterations 3 \
  --out "$work/campaign" || campaign=$?
ctl status
if [[ -f "$work/campaign/summary.json" ]]; then
  "$build/daemon/shakectl" results show "$work/campaign"
  # The campaign's report: PNG plots and one HTML page (it prints where they are).
  "$build/daemon/shakectl" report "$work/campaign" | tail -1 || campaign=1
fi
if ((stay)); then
  echo "the daemon and the console stay up; Ctrl-C ends them"
  trap 'kill -TERM "$console" 2>/dev/null || true' INT
  wait "$console" || true
fi
kill -TERM "$console" 2>/dev/null || true
wait "$console" 2>/dev/null || true
kill -TERM "$daemon"
status=0
wait "$daemon" || status=$?
trap - EXIT
if ((status != 0)); then
  echo "shaketabled exited with $status after SIGTERM" >&2
  exit 1
fi
echo "shaketabled stopped cleanly (exit 0); campaign folder: $work/campaign"
exit "$campaign"
