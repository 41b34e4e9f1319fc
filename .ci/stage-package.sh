#!/usr/bin/env bash
# Package stage: the Debian package made from the build/ the normal stage tested
# (./packaging/build-deb.sh --build-dir build/, lintian included), then installed into a fresh
# Debian root and checked there (packaging/test-install.sh).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${SHAKE_BUILD_DIR:-$root/build}"
"$root/.ci/build.sh"
"$root/packaging/build-deb.sh" --build-dir "$build"
version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
"$root/packaging/test-install.sh" "$root/dist/shaketable_${version}_$(dpkg --print-architecture).deb"
