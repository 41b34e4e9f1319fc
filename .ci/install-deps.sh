#!/usr/bin/env bash
# Installs the Debian packages shaketable needs, if any is missing.
# As root it runs apt-get itself; otherwise through sudo when that works without a prompt;
# otherwise it prints the apt-get line to run and fails.
set -euo pipefail

packages=(cmake g++ ninja-build pkg-config libeigen3-dev libfftw3-dev libcomedi-dev
          libyaml-cpp-dev libspdlog-dev nlohmann-json3-dev libgtest-dev libgmock-dev
          libbenchmark-dev libsystemd-dev libcli11-dev socat
          libhdf5-dev zlib1g-dev  # campaign run files (HDF5), compressed iteration state
          libboost-dev libcrypt-dev  # shaketable-web: Boost.Beast and Asio, crypt(3) passwords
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
# The browser tests' Node.js: the machine's own when it has one (it may not be Debian's
# package), Debian's otherwise.
command -v node >/dev/null && command -v npm >/dev/null || missing+=(nodejs npm)

# The browser tests' npm packages (tests/web: playwright-core, and the uPlot the page vendors),
# exactly as the lockfile pins them, whenever node_modules is not what the lockfile says.
web_packages() {
  local web
  web="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tests/web"
  if ! cmp -s "$web/package-lock.json" "$web/node_modules/.shaketable-lock"; then
    echo "shaketable: installing the browser tests' npm packages (tests/web/package-lock.json)" >&2
    (cd "$web" && npm ci --no-audit --no-fund --loglevel=error >&2)
    cp "$web/package-lock.json" "$web/node_modules/.shaketable-lock"
  fi
}
if [[ ${#missing[@]} -eq 0 ]]; then
  web_packages
  exit 0
fi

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
web_packages
