#!/usr/bin/env bash
# The Debian package as a lab installs it: a fresh Debian root is made (mmdebstrap, from the
# Debian archive, with nothing but apt), the package is installed into it with the
# dependencies it declares, and then its files, accounts, unit and programs are checked there.
# Usage: packaging/test-install.sh DEB [ROOT]   (ROOT: where to build the root; default a
# temporary folder, removed at the end). Needs root, or unprivileged user namespaces.
set -euo pipefail
deb=$(realpath "$1")
root=${2:-}
keep=1
if [[ -z $root ]]; then
  root=$(mktemp -d /tmp/shaketable-root.XXXXXX)
  keep=0
fi
suite=$(. /etc/os-release && echo "${VERSION_CODENAME:-bookworm}")
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
check() {  # check DESCRIPTION COMMAND...: the command must succeed
  local what=$1; shift
  if "$@" > "$root.out" 2>&1; then echo "ok: $what"; else fail "$what"; sed 's/^/  /' "$root.out" >&2; fi
}
in_root() { chroot "$root" "$@"; }

cleanup() {
  if ((keep == 0)); then rm -rf "$root"; fi
  rm -f "$root.out"
}
trap cleanup EXIT

# A root with nothing but apt; there apt installs the package from its file with what its
# Depends: name (no recommends), as `apt install ./shaketable_*.deb` does on a lab's PC.
rm -rf "$root"
name=$(basename "$deb")
mmdebstrap --quiet --variant=apt --aptopt='APT::Install-Recommends "false"' \
  --customize-hook="copy-in '$deb' /tmp" \
  --customize-hook="chroot \"\$1\" apt-get install --yes --quiet /tmp/$name" \
  --customize-hook="rm \"\$1/tmp/$name\"" \
  "$suite" "$root" > "$root.mmdebstrap.log" 2>&1 || { cat "$root.mmdebstrap.log" >&2; exit 1; }
rm -f "$root.mmdebstrap.log"

version=$(dpkg-deb -f "$deb" Version)
check "the package is installed (version $version)" \
  sh -c "chroot '$root' dpkg-query -W -f='\${Status} \${Version}' shaketable | grep -qx 'install ok installed $version'"

# Files where a lab looks for them.
for f in /usr/sbin/shaketabled /usr/bin/shakectl /usr/bin/shaketable-web /usr/lib/systemd/system/shaketabled.service \
         /usr/lib/sysusers.d/shaketable.conf /usr/lib/udev/rules.d/60-shaketable.rules \
         /etc/shaketable/rig.yaml /etc/shaketable/examples/comedi-example.yaml \
         /usr/share/man/man8/shaketabled.8.gz /usr/share/man/man1/shakectl.1.gz \
         /usr/share/man/man1/shaketable-web.1.gz \
         /usr/share/doc/shaketable/copyright /usr/share/doc/shaketable/README.md \
         /usr/share/doc/shaketable/docs/operator-guide.md; do
  check "$f" test -s "$root$f"
done
check "no headers or static libraries (the development component)" \
  sh -c "! chroot '$root' dpkg -L shaketable | grep -E '\\.(a|hpp)\$|/include/|/cmake/'"
check "the programs are stripped (symbols in the -dbgsym package)" \
  sh -c "! readelf -S '$root/usr/sbin/shaketabled' '$root/usr/bin/shakectl' '$root/usr/bin/shaketable-web' | grep -qE '\\.debug_|\\.symtab'"
check "the configuration files are conffiles" \
  sh -c "chroot '$root' dpkg-query -W -f='\${Conffiles}' shaketable | grep -q /etc/shaketable/rig.yaml"

# The accounts the postinst made.
check "the system user shaketable" sh -c "chroot '$root' getent passwd shaketable | grep -q ':/var/lib/shaketabled:'"
check "the group shaketable" in_root getent group shaketable
check "the motion group shaketable-motion" in_root getent group shaketable-motion
check "the user is a system account" sh -c "test \$(chroot '$root' id -u shaketable) -lt 1000"

# The unit: unprivileged, with only the capabilities it needs, the folders systemd makes.
unit="$root/usr/lib/systemd/system/shaketabled.service"
for line in "User=shaketable" "Group=shaketable" "AmbientCapabilities=CAP_SETUID CAP_SETGID" \
            "CapabilityBoundingSet=CAP_SETUID CAP_SETGID" "LimitRTPRIO=98" \
            "LimitMEMLOCK=infinity" "RuntimeDirectory=shaketabled" "StateDirectory=shaketabled" \
            "ExecStart=/usr/sbin/shaketabled --config /etc/shaketable/rig.yaml --socket /run/shaketabled/shaketabled.sock --data-dir /var/lib/shaketabled" \
            "Documentation=man:shaketabled(8) file:///usr/share/doc/shaketable/README.md"; do
  check "unit: $line" grep -qxF "$line" "$unit"
done
check "unit: the installed documentation it names exists" test -s "$root/usr/share/doc/shaketable/README.md"

# The programs run there, with the libraries the package's Depends: brought.
check "shaketabled --check-config on the shipped rig.yaml, as the user shaketable" \
  in_root setpriv --reuid=shaketable --regid=shaketable --init-groups \
  /usr/sbin/shaketabled --config /etc/shaketable/rig.yaml --check-config
check "shaketabled --check-config on the Comedi example" \
  in_root /usr/sbin/shaketabled --config /etc/shaketable/examples/comedi-example.yaml --check-config
check "shakectl builds a synthetic reference offline" \
  in_root /usr/bin/shakectl reference build --config /etc/shaketable/rig.yaml --synthetic \
  --seed 1 --duration-s 2 --out /tmp/ref.csv
check "shakectl without a daemon says it cannot connect (exit 3)" \
  sh -c "chroot '$root' /usr/bin/shakectl --socket /run/none.sock status; test \$? -eq 3"
check "shaketable-web refuses a wide bind without --public (exit 2)" \
  sh -c "chroot '$root' /usr/bin/shaketable-web --socket /run/none.sock --listen 192.0.2.1:8080; test \$? -eq 2"

# Removal keeps the data and the accounts; purge removes the configuration.
mkdir -p "$root/var/lib/shaketabled/campaign"
check "dpkg --remove" in_root dpkg --remove shaketable
check "campaign data stays after removal" test -d "$root/var/lib/shaketabled/campaign"
check "dpkg --purge" in_root dpkg --purge shaketable
check "purge removes /etc/shaketable/rig.yaml" test ! -e "$root/etc/shaketable/rig.yaml"

if ((failures > 0)); then
  echo "package install test: $failures check(s) failed" >&2
  exit 1
fi
echo "package install test: every check passed in a fresh $suite root"
