#!/usr/bin/env bash
# The web console under load: 0, 1, 10 and 50 browsers during a campaign on the real clock
# (bench/web_console.mjs). Writes docs/results/web-console-load.md.
# Usage: bench/web_console.sh   (SHAKE_WEB_BROWSERS=0,10 for other counts)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/.ci/build.sh" -- shaketabled shakectl shaketable-web
build="${SHAKE_BUILD_DIR:-$root/build}"
table=$(SHAKE_SOURCE_DIR="$root" SHAKE_BUILD_DIR="$build" SHAKE_WEB_OUT="$build/bench-web" \
        node "$root/bench/web_console.mjs")
{
  echo "# The web console under load"
  echo
  echo "Written by \`bench/web_console.sh\` on $(date -u +%F) ($(git -C "$root" rev-parse --short HEAD),"
  echo "$(nproc) cores, $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1), kernel $(uname -r))."
  echo
  echo "A campaign on the real clock (a 4 s synthetic reference, an FRF identified beforehand,"
  echo "2 iterations: 5 table runs) with N browsers on the console: the servo thread alone on"
  echo "CPU 0 (SCHED_FIFO), the daemon's other threads and the console on CPU 1, the browsers"
  echo "(one headless Chromium, up to ten tabs, the first with the actuators' scopes open) on"
  echo "CPU 1 at nice 19, standing in for the control-room PCs; past ten, the rest are feed"
  echo "readers (Node WebSocket clients that read and parse every message, as a tab does, without"
  echo "drawing: fifty renderers on one CPU did not finish loading in 6 minutes). Console CPU is its user + system time"
  echo "over the campaign's wall time; missed periods and wake-up latency are the daemon's"
  echo "\`status\` over the campaign. One run per row, the first and the last without a browser:"
  echo "the kernel is not PREEMPT_RT, and its own stalls (misses with no browser at all) set the"
  echo "floor."
  echo
  echo "$table"
} > "$root/docs/results/web-console-load.md"
cat "$root/docs/results/web-console-load.md"
