#!/bin/bash
# Writes the README's strip of the four transfer policies side by side
# (unshadowed, shadowed, interreflected, glossy-interreflected) on the
# default scene under data/sky.exr, to data/policies.png (or the path
# given): one bake of all four (order 3, 2 bounces, 512 samples, the scene
# subdivided once), `prt render` of each with the same camera, joined by
# oiiotool (openimageio-tools, scripts/setup.sh). Builds into build/ (or
# $BUILD).
#
#   bash scripts/policy-strip.sh [OUT.png]
set -euo pipefail
cd "$(dirname "$0")/.."
sh scripts/setup.sh
build=${BUILD:-build}
sh scripts/build.sh "$build"
prt=$build/src/app/prt
out=${1:-data/policies.png}
mkdir -p "$(dirname "$out")"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "== baking data/default.glb, every policy"
"$prt" bake data/default.glb -o "$tmp/policies.prt" --policy all --bounces 2 --order 3 --samples 512 --subdivide 1 --fit vertex
tiles=()
for p in unshadowed shadowed interreflected glossy-interreflected; do
    echo "== rendering $p"
    "$prt" render "$tmp/policies.prt" --env data/sky.exr --policy "$p" --width 400 --height 300 \
        --camera-pos 0.35,0.95,2.3 --camera-target 0.15,0.55,0 --fov 40 \
        -o "$tmp/$p.exr" --png "$tmp/$p.png"
    tiles+=("$tmp/$p.png")
done
oiiotool "${tiles[@]}" --mosaic:pad=4 4x1 -o "$tmp/strip.png"
mv "$tmp/strip.png" "$out"
echo "wrote $out (left to right: unshadowed, shadowed, interreflected, glossy-interreflected)"
