#!/usr/bin/env bash
# Runs a benchmark or study and writes what it printed to docs/results/NAME.md, with the date,
# the tree, the machine and the command, so that measured figures come from a file a program
# wrote, not from prose. The output also goes to the terminal.
# Usage: bench/record.sh NAME [--about TEXT] -- COMMAND [ARG...]
#   NAME     the results file (docs/results/NAME.md)
#   --about  one line saying what the figures are and where the docs explain them
# The command runs in the source tree with the build folder's programs on PATH
# ($SHAKE_BUILD_DIR or build/: bench/ and daemon/), e.g.
#   bench/record.sh tune-servo -- tune_servo --config config/sim.yaml
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${SHAKE_BUILD_DIR:-$root/build}"
usage() { echo "usage: $0 NAME [--about TEXT] -- COMMAND [ARG...]" >&2; exit 2; }
[[ $# -ge 3 ]] || usage
name=$1; shift
about=""
if [[ $1 == --about ]]; then about=$2; shift 2; fi
[[ $# -ge 2 && $1 == -- ]] || usage
shift
command=("$@")
display=$(printf '%q ' "$@")
display=${display% }
export PATH="$build/bench:$build/daemon:$root/bench:$PATH"
out="$root/docs/results/$name.md"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
start=$SECONDS
# The command's status, not tee's, and the file is written when it fails too.
set +e
(cd "$root" && "${command[@]}") 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
[[ -z $(tail -c1 "$log") ]] || echo
elapsed=$((SECONDS - start))
revision=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
# (the results files this script writes do not count as changes to the tree)
git -C "$root" diff --quiet HEAD -- . ':!docs/results' 2>/dev/null ||
  revision+=" with uncommitted changes"
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:STRING=//p' "$build/CMakeCache.txt" 2>/dev/null || true)
flags=$(sed -n 's/^CMAKE_CXX_FLAGS_RELWITHDEBINFO:STRING=//p' "$build/CMakeCache.txt" 2>/dev/null || true)
cpu=$(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1)
load=$(cut -d' ' -f1-3 /proc/loadavg)
{
  echo "# Results: $name"
  echo
  [[ -n $about ]] && { echo "$about"; echo; }
  echo "Written by \`bench/record.sh $name -- $display\` on $(date -u '+%F %H:%M') UTC:"
  echo "tree $revision; build ${build_type:-?} (${flags:-default flags}); $(nproc) cores of"
  echo "$cpu, $(free -g | awk '/Mem:/{print $2}') GiB, Linux $(uname -r); load average $load at the end;"
  echo "$elapsed s, exit status $status. Simulation results (RMSE, runs, bandwidths) depend on the"
  echo "tree and the compiler only; times depend on the machine and what ran beside it."
  echo
  echo '```'
  cat "$log"
  [[ -z $(tail -c1 "$log") ]] || echo
  echo '```'
} > "$out"
echo "results: $out" >&2
exit "$status"
