#!/bin/sh
# install.AnotherProgramLinksTheInstalledLibraries: BUILD_DIR SOURCE_DIR WORK_DIR RIG
# The development component (libraries, public headers, CMake package) into a temporary prefix.
set -eu
build=$1 consumer=$2 work=$3 rig=$4
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" --component development > "$work.log" 2>&1 || { cat "$work.log"; exit 1; }
# Only public headers, and whatever one includes is installed too.
include="$work/prefix/include/shaketable"
if [ -e "$include/config/read_sections.hpp" ] || [ -e "$include/daemon/core/logging.hpp" ]; then
  echo "a library's internal header is installed" >&2
  exit 1
fi
missing=$(cd "$include" && grep -rhoE '^#include "[^"]+"' . | sed 's/^#include "\(.*\)"/\1/' | sort -u |
  while read -r h; do [ -e "$h" ] || echo "$h"; done)
if [ -n "$missing" ]; then
  echo "installed headers include what is not installed: $missing" >&2
  exit 1
fi
# Build-only flags (warnings, -Werror, sanitizers, hardening) are not the consumer's.
if grep -nE -- '-Werror|-Wall|-fsanitize|_FORTIFY_SOURCE|build_flags' \
    "$work"/prefix/lib*/cmake/shaketable/shaketableTargets*.cmake; then
  echo "the exported targets carry this build's flags" >&2
  exit 1
fi
# Their output only when they fail: CI shows nothing else of why.
cmake -S "$consumer" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work.log" 2>&1 || { cat "$work.log"; exit 1; }
cmake --build "$work/consumer" > "$work.log" 2>&1 || { cat "$work.log"; exit 1; }
"$work/consumer/consumer" "$rig"
