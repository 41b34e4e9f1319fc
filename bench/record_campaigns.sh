#!/usr/bin/env bash
# Drive iteration on every shipped ground-motion record (issue 15; not a benchmark): the
# simulated loaded rig in virtual time, each record at full length as a six-channel reference,
# the FRF identified once per record, then the same FRF for every method. Prints the worst
# channel's relative RMSE after each table run and the table runs to 10 / 5 / 3 %.
#   bench/record_campaigns.sh [ITERATIONS] [RECORD...]   (build dir: $SHAKE_BUILD_DIR or build)
#   FRF=perturbed: the identified FRF turned by 180 degrees over 5-15 Hz (the paper's large error)
#   FRF=bare: the FRF identified on the bare tables (config/sim-bare.yaml, a second daemon)
# Records: elcentro, lomaprieta, kobe, northridge, as data/six_channel_records.txt
# defines them (three components each, or one horizontal component used on three axes).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${SHAKE_BUILD_DIR:-$root/build}"
iterations="${1:-6}"
shift || true
records=("$@")
[[ ${#records[@]} -gt 0 ]] || records=(elcentro lomaprieta kobe northridge)
gm="$root/data/ground_motions"
work=$(mktemp -d /tmp/shaketable-records.XXXXXX)
daemons=()
trap 'kill "${daemons[@]}" 2>/dev/null || true; [[ -n "${KEEP:-}" ]] || rm -rf "$work"' EXIT
# A daemon on config/$1 in virtual time at $work/$2.sock, pressurised.
start_daemon() {
  "$build/daemon/shaketabled" --config "$root/config/$1" --socket "$work/$2.sock" \
    --data-dir "$work/$2-data" --virtual-time --log-level warn 2> "$work/$2-daemon.log" &
  daemons+=($!)
  for _ in $(seq 200); do [[ -S "$work/$2.sock" ]] && break; sleep 0.05; done
  "$build/daemon/shakectl" --socket "$work/$2.sock" hydraulics on > /dev/null
}
ctl() { "$build/daemon/shakectl" --socket "$work/s.sock" "$@"; }
bare_ctl() { "$build/daemon/shakectl" --socket "$work/bare.sock" "$@"; }
start_daemon sim.yaml s
identify_ctl=ctl
if [[ "${FRF:-accurate}" == bare ]]; then
  start_daemon sim-bare.yaml bare
  identify_ctl=bare_ctl
fi

# The six channels of a record (data/six_channel_records.txt, which CTest's
# campaigns read too): X / Y / Z of table 1, table 2 the same 0.1 s later.
sources() {
  local name x y z yscale ydelay zscale
  read -r name x y z yscale ydelay zscale < <(sed 's/#.*//' "$root/data/six_channel_records.txt" |
    awk -v r="$1" '$1 == r') || { echo "unknown record '$1'" >&2; exit 2; }
  echo --channel "X1=$gm/$x" --channel "Y1=$gm/$y*$yscale@$ydelay" --channel "Z1=$gm/$z*$zscale" \
    --channel "X2=$gm/$x@0.1" --channel "Y2=$gm/$y*$yscale@$(python3 -c "print($ydelay + 0.1)")" \
    --channel "Z2=$gm/$z*$zscale@0.1"
}

for record in "${records[@]}"; do
  # shellcheck disable=SC2046  # the channel options are words on purpose
  "$build/daemon/shakectl" reference build --config "$root/config/sim.yaml" \
    --out "$work/$record.csv" $(sources "$record") > "$work/$record.build.txt"
  "$identify_ctl" identify --save-frf "$work/$record.frf.csv" > /dev/null
  if [[ "${FRF:-accurate}" == perturbed ]]; then
    "$build/daemon/shakectl" frf perturb "$work/$record.frf.csv" "$work/$record.frf.csv" \
      --phase-deg 180 --band 5:15 > /dev/null
  fi
  ctl campaign --reference "$work/$record.csv" --frf "$work/$record.frf.csv" \
    --method secant --iterations "$iterations" --out "$work/$record-secant" > /dev/null || true
  for gain in 0.2 0.5 0.7; do
    ctl campaign --reference "$work/$record.csv" --frf "$work/$record.frf.csv" \
      --method traditional --gain "$gain" --iterations "$iterations" \
      --out "$work/$record-traditional-$gain" > /dev/null || true
  done
  ctl campaign --reference "$work/$record.csv" --frf "$work/$record.frf.csv" \
    --method adaptive --iterations "$(( (iterations + 1) / 2 ))" \
    --out "$work/$record-adaptive" > /dev/null || true
done
python3 - "$work" "${records[@]}" <<'PY'
import json, os, sys
work, records = sys.argv[1], sys.argv[2:]
print(f"FRF: {os.environ.get('FRF', 'accurate')}")
print("| record | length | method | worst rmse_rel % after each table run | runs to 10 % | 5 % | 3 % | result |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for rec in records:
    for method in ["secant", "traditional-0.2", "traditional-0.5", "traditional-0.7", "adaptive"]:
        path = os.path.join(work, f"{rec}-{method}", "summary.json")
        if not os.path.exists(path):
            print(f"| {rec} | | {method} | (no summary) | | | | |")
            continue
        s = json.load(open(path))
        by_run = {}
        for e in s["iterations"]:
            by_run[e["table_runs"]] = 100 * max(e["rmse_rel"])
        runs = " ".join(f"{by_run[r]:.1f} ({r})" for r in sorted(by_run))
        to = s["table_runs_to"]
        cell = lambda k: "-" if to.get(k) is None else str(to[k])
        print(f"| {rec} | {s['reference']['duration_s']:.1f} s | {method.replace('-', ' ')} | {runs} "
              f"| {cell('10%')} | {cell('5%')} | {cell('3%')} | {s['result']} |")
PY
