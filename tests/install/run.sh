#!/bin/sh
# install.AnotherProgramLinksTheInstalledLibraries: BUILD_DIR SOURCE_DIR WORK_DIR RIG
set -eu
build=$1 consumer=$2 work=$3 rig=$4
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work.log" 2>&1 || { cat "$work.log"; exit 1; }
cmake -S "$consumer" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$work/consumer" > /dev/null
"$work/consumer/consumer" "$rig"
