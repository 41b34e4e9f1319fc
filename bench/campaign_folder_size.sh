#!/usr/bin/env bash
# The size of a campaign folder: the simulated rig in virtual time, a synthetic record of
# DURATION s of strong motion (default 20: a 22 s reference), identification and ITERATIONS
# adaptive iterations (default 3). Prints the size of each file and the total, then the size
# of the campaign's report (`shakectl report`: its page and the data its plots are drawn from).
#   bench/campaign_folder_size.sh [DURATION_S] [ITERATIONS]   (build dir: $SHAKE_BUILD_DIR or build)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${SHAKE_BUILD_DIR:-$root/build}"
duration="${1:-20}"
iterations="${2:-3}"
work=$(mktemp -d /tmp/shaketable-size.XXXXXX)
"$build/daemon/shaketabled" --config "$root/config/sim.yaml" --socket "$work/s.sock" \
  --data-dir "$work/data" --virtual-time --log-level warn &
daemon=$!
trap 'kill "$daemon" 2>/dev/null || true; [[ -n "${KEEP:-}" ]] || rm -rf "$work"' EXIT
for _ in $(seq 200); do [[ -S "$work/s.sock" ]] && break; sleep 0.05; done
ctl() { "$build/daemon/shakectl" --socket "$work/s.sock" "$@"; }
"$build/daemon/shakectl" reference build --config "$root/config/sim.yaml" --synthetic --seed 1 \
  --duration-s "$duration" --out "$work/ref.csv" > /dev/null
ctl hydraulics on > /dev/null
ctl campaign --reference "$work/ref.csv" --identify --method adaptive \
  --iterations "$iterations" --out "$work/campaign" > /dev/null
python3 - "$work/campaign" <<'PY'
import json, os, sys
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
total = 0
for name in sorted(os.listdir(d)):
    size = os.path.getsize(os.path.join(d, name))
    total += size
    print(f"{size / 1e6:9.3f} MB  {name}")
print(f"{total / 1e6:9.3f} MB  total: reference {s['reference']['duration_s']:.1f} s, "
      f"{len(s['iterations']) - 1} iterations after D0, result {s['result']}")
PY
"$build/daemon/shakectl" report "$work/campaign" > /dev/null
for f in report_data.json index.html; do
  printf '%9.3f MB  report/%s\n' "$(stat -c %s "$work/campaign/report/$f" | awk '{print $1 / 1e6}')" "$f"
done
