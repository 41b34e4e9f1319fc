#!/usr/bin/env bash
# The Debian package, in one command: dist/shaketable_<version>_<arch>.deb (stripped programs,
# Depends from their shared libraries) and dist/shaketable-dbgsym_<version>_<arch>.ddeb (the
# debug symbols split off), made by CPack from the runtime component; then lintian, whose
# findings fail the build unless packaging/lintian-overrides lists them with the reason.
# Usage: packaging/build-deb.sh [--build-dir DIR]
#   default          configures build-deb/ (RelWithDebInfo: -O2 -g; the programs only, no tests)
#   --build-dir DIR  packages that configured build folder instead, building what is missing
#                    (CI packages the build/ its tests ran on)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$root/build-deb"
if [[ $# -gt 0 ]]; then
  [[ $1 == --build-dir && $# -eq 2 ]] || { echo "usage: $0 [--build-dir DIR]" >&2; exit 2; }
  build=$(cd "$2" && pwd)
fi
"$root/.ci/install-deps.sh"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  # The compiler the test stages build and test the programs with (.ci/build.sh).
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER=clang++-14 -DBUILD_TESTING=OFF -DSHAKE_BUILD_BENCH=OFF
fi
cmake --build "$build" -j "$(nproc)" --target shaketabled shakectl shake_packaging_files

dist="$root/dist"
rm -rf "$dist/cpack"
mkdir -p "$dist"
(cd "$build" && cpack -G DEB -B "$dist/cpack" > "$dist/cpack.log") ||
  { cat "$dist/cpack.log" >&2; exit 1; }
version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
arch=$(dpkg --print-architecture)
deb="$dist/shaketable_${version}_${arch}.deb"
mv "$dist/cpack/shaketable_${version}_${arch}.deb" "$deb"
mv "$dist/cpack/shaketable-dbgsym_${version}_${arch}.ddeb" "$dist/"
rm -rf "$dist/cpack"
echo "package: $deb"

# lintian: every finding is fixed or listed in lintian-overrides with why (the overrides file
# is the package's own, /usr/share/lintian/overrides/shaketable).
lintian --fail-on error,warning --display-info --show-overrides --tag-display-limit 0 "$deb" | tee "$dist/lintian.log"
echo "lintian: no error or warning ($(grep -c "^O:" "$dist/lintian.log" || true) findings overridden, each with its reason in packaging/lintian-overrides)"
