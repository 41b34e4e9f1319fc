#!/usr/bin/env bash
# systemd's exposure analysis of the unit as the package installs it, written to
# docs/results/unit-security.md with the date, the machine and the command.
# Usage: packaging/unit-security.sh [DEB]   (default: the newest dist/shaketable_*.deb)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
deb=${1:-$(ls -t "$root"/dist/shaketable_*.deb 2>/dev/null | head -1)}
[[ -f $deb ]] || { echo "no package: run ./packaging/build-deb.sh first" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
dpkg-deb -x "$deb" "$work"
unit="$work/usr/lib/systemd/system/shaketabled.service"
analysis=$(systemd-analyze security --offline=yes --no-pager "$unit" 2>&1)
out="$root/docs/results/unit-security.md"
{
  echo "# Results: systemd's exposure analysis of shaketabled.service"
  echo
  echo "Written by \`packaging/unit-security.sh\` on $(date -u +%F) from $(basename "$deb")"
  echo "($(systemd-analyze --version | head -1); \`systemd-analyze security --offline=yes\`)."
  echo "Lower is better: 0 is the most confined, 10 the least. The unit that ran the daemon as"
  echo "root (before the package, 2026-12-23) scored 9.2 UNSAFE."
  echo
  echo "**$(sed -n 's/^→ //p' <<<"$analysis")**"
  echo
  echo '```'
  grep -v '^→' <<<"$analysis"
  echo '```'
} > "$out"
echo "$(sed -n 's/^→ //p' <<<"$analysis") -> $out"
