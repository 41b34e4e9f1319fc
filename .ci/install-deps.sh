#!/usr/bin/env bash
# Installs the Debian packages shaketable needs, if any is missing.
# As root it runs apt-get itself; otherwise through sudo when that works without a prompt;
# otherwise it prints the apt-get line to run and fails.
set -euo pipefail

packages=(cmake g++ ninja-build pkg-config libeigen3-dev libfftw3-dev libcomedi-dev
          libyaml-cpp-dev libspdlog-dev nlohmann-json3-dev libgtest-dev libgmock-dev
          libbenchmark-dev libsystemd-dev libcli11-dev socat
          libhdf5-dev zlib1g-dev  # campaign run files (HDF5), compressed iteration state
          python3-matplotlib  # shakectl report
          python3-h5py  # tests: h5py reads the campaign's run files
          chromium  # tests: the campaign report in a real browser (headless)
          clang-14 libclang-rt-14-dev llvm-14  # fuzz stage: libFuzzer, llvm-symbolizer
          dpkg-dev lintian mmdebstrap)  # the Debian package: shlibdeps, lintian, install test

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

echo "shaketable: installing missing Debian packages: ${missing[*]}" >&2
if [[ $(id -u) -eq 0 ]]; then
  as_root=()
elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
  as_root=(sudo -n)
else
  echo "shaketable: cannot install packages (not root, no password-less sudo). Run:" >&2
  echo "  sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
