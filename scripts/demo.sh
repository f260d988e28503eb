#!/bin/bash
# The main job on the bundled default: installs what is missing, builds,
# bakes data/default.glb into build/default.prt when the .prt is missing or
# older than the scene or the prt binary, and renders it under the bundled
# analytic sky (data/sky.exr) to out/default.exr (linear float) and
# out/default.png (sRGB preview). Also prints the sky's SH coefficients.
# Extra arguments go to `prt render` (for example --rotate-env 0,1,0,90).
set -euo pipefail
cd "$(dirname "$0")/.."
sh scripts/setup.sh
sh scripts/build.sh build
prt=build/src/app/prt
mkdir -p out

echo "== SH projection of data/sky.exr (order 3)"
"$prt" project data/sky.exr --order 3

scene=data/default.glb
baked=build/default.prt
if [ ! -f "$baked" ] || [ "$scene" -nt "$baked" ] || [ "$prt" -nt "$baked" ]; then
    echo "== baking $scene"
    # --subdivide 1 --fit vertex: the configuration the integration suite
    # checks within 1% of the reference (prt_truth_default_order3: the
    # backdrop's large triangles under the knot's shadow need the level);
    # 4 s here, where the default least-squares fit on top of it takes 22 s.
    "$prt" bake "$scene" -o "$baked" --policy unshadowed,shadowed,interreflected --bounces 2 --order 3 --samples 512 \
        --subdivide 1 --fit vertex
fi
"$prt" info "$baked"
echo "== rendering out/default.exr and out/default.png"
"$prt" render "$baked" --env data/sky.exr -o out/default.exr --png out/default.png --width 640 --height 480 \
    --camera-pos 0,1.1,3.3 --camera-target 0,0.45,0 --fov 38 "$@"
echo "done: out/default.exr (linear radiance), out/default.png (preview)"
