#!/bin/sh
# Builds the seed corpora for the fuzz targets from project outputs and the
# small shared models:  sh tests/fuzz/make_corpus.sh BUILD_DIR
# then e.g.  BUILD_DIR/tests/fuzz/fuzz_gltf -max_total_time=60 BUILD_DIR/corpus/gltf
#            BUILD_DIR/tests/fuzz/fuzz_prt_resealed -max_total_time=60 BUILD_DIR/corpus/prt
set -eu
build=${1:?usage: make_corpus.sh BUILD_DIR}
cd "$(dirname "$0")/../.."
mkdir -p "$build/corpus/gltf" "$build/corpus/prt"
prt="$build/src/app/prt"
if [ -x "$prt" ]; then
    "$prt" scene -o "$build/corpus/gltf/default.glb" 2>/dev/null
    "$prt" scene -o "$build/corpus/gltf/default.gltf" 2>/dev/null
fi
assets=../shared/assets/models
for f in khronos/Box/glTF-Binary/Box.glb cornellbox-suzanne/cornellbox_suzanne.glb; do
    [ -f "$assets/$f" ] && cp "$assets/$f" "$build/corpus/gltf/"
done
# Small hand-written cases: strips, sparse accessors, data URIs.
cat > "$build/corpus/gltf/tri_datauri.gltf" <<'JSON'
{"asset": {"version": "2.0"}, "buffers": [{"byteLength": 44, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA="}],
 "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
               {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
               {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5123}, "values": {"bufferView": 0}}}],
 "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 0.5, 0.2, 1], "metallicFactor": 0},
                "extensions": {"KHR_materials_specular": {"specularFactor": 0.5}}}],
 "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0},
                            {"attributes": {"POSITION": 2}, "mode": 5}]}],
 "nodes": [{"mesh": 0, "rotation": [0, 0.7071, 0, 0.7071], "children": [1]}, {"mesh": 0, "scale": [-1, 1, 1]}],
 "scenes": [{"nodes": [0]}], "scene": 0}
JSON
[ -x "$build/tests/fuzz/make_prt_seed" ] && "$build/tests/fuzz/make_prt_seed" "$build/corpus/prt"
echo "corpus in $build/corpus"
