#!/bin/sh
# install.AnotherProgramLinksTheInstalledLibraries: BUILD_DIR SOURCE_DIR WORK_DIR RIG
# The development component (libraries, public headers, CMake package) into a temporary prefix.
set -eu
build=$1 consumer=$2 work=$3 rig=$4
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" --component development > "$work.log" 2>&1 || { cat "$work.log"; exit 1; }
# Build-only flags (warnings, -Werror, sanitizers, hardening) are not the consumer's.
if grep -nE -- '-Werror|-Wall|-fsanitize|_FORTIFY_SOURCE|build_flags' \
    "$work"/prefix/lib*/cmake/shaketable/shaketableTargets*.cmake; then
  echo "the exported targets carry this build's flags" >&2
  exit 1
fi
cmake -S "$consumer" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$work/consumer" > /dev/null
"$work/consumer/consumer" "$rig"
