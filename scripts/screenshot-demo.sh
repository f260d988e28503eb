#!/bin/bash
# Writes the README's picture of the demo: `prt view` with its control
# panel shown, rendered under Xvfb through the real swapchain, to
# data/demo.png (or the path given). Installs what is missing, builds into
# build/ (or $BUILD), and bakes data/default.glb into $BUILD/default.prt as
# scripts/demo.sh does (only when it is missing or stale). The maps are
# data/sky.exr and, where ../shared/assets is present, the Probulator maps,
# so the panel's list has thumbnails to show.
#
#   bash scripts/screenshot-demo.sh [OUT.png]
set -euo pipefail
cd "$(dirname "$0")/.."
sh scripts/setup.sh
build=${BUILD:-build}
sh scripts/build.sh "$build"
prt=$build/src/app/prt
out=${1:-data/demo.png}
mkdir -p "$(dirname "$out")"

scene=data/default.glb
baked=$build/default.prt
if [ ! -f "$baked" ] || [ "$scene" -nt "$baked" ] || [ "$prt" -nt "$baked" ]; then
    echo "== baking $scene"
    "$prt" bake "$scene" -o "$baked" --policy unshadowed,shadowed,interreflected --bounces 2 --order 3 --samples 512 \
        --subdivide 1 --fit vertex
fi
envs=(data/sky.exr)
probulator=../shared/assets/env/probulator
[ -d "$probulator" ] && envs+=("$probulator")

# 90 frames so that the timing graph has some history; the script opens
# the File section and has the relight run every frame (so the graph shows
# it); the light is turned 40 degrees so the previews show a rotated map.
echo "== prt view under Xvfb -> $out"
xvfb-run -a -s '-screen 0 1400x1200x24' "$prt" view "$baked" --env "${envs[@]}" \
    --width 1280 --height 1100 --camera-pos 0,1.1,3.3 --camera-target 0,0.45,0 --fov 38 \
    --rotate-env 0,1,0,40 --ui --ui-script "click:File,click:Relight every frame" \
    --frames 90 --window-png "$out"
echo "done: $out"
