#!/bin/sh
# Configures (once) and builds a build directory: scripts/build.sh [DIR [MESON_OPTIONS...]]
# DIR defaults to build/. Extra options apply when DIR is first configured.
set -eu
cd "$(dirname "$0")/.."
dir=${1:-build}
[ $# -gt 0 ] && shift
if [ ! -f "$dir/build.ninja" ]; then
    meson setup "$dir" "$@" >/dev/null
fi
ninja -C "$dir" >/dev/null || ninja -C "$dir"
