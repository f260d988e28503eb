#!/bin/sh
# Regenerates the golden images of tests/render/goldens/ (after an intended
# change of the renderer or the bake): builds, then runs the 'golden' test
# suite with PRT_UPDATE_GOLDENS=1, which writes CASE.exr instead of comparing.
# Review the new images (e.g. `prt compare` against the old ones) before
# committing them.
set -eu
cd "$(dirname "$0")/.."
sh scripts/build.sh build
PRT_UPDATE_GOLDENS=1 meson test -C build --suite golden --print-errorlogs
git status --short tests/render/goldens/
