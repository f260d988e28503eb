#!/bin/sh
# Regenerates the committed seed corpora of fuzz_gltf and fuzz_prt in
# tests/fuzz/corpus/ (small files made by the project itself):
#     sh tests/fuzz/make_corpus.sh [BUILD_DIR]      (default build-fuzz, configured with -Dfuzz=true)
# scripts/fuzz.sh then runs every target from its corpus.
set -eu
cd "$(dirname "$0")/../.."
build=${1:-build-fuzz}
gltf=tests/fuzz/corpus/fuzz_gltf
prt=tests/fuzz/corpus/fuzz_prt
mkdir -p "$gltf" "$prt"
ninja -C "$build" tests/fuzz/make_fuzz_seeds >/dev/null
"$build/tests/fuzz/make_fuzz_seeds" "$prt" "$gltf"
# Hand-written: a data URI, a sparse accessor, a strip, KHR_materials_specular,
# a mirrored child node.
cat > "$gltf/tri_datauri.gltf" <<'JSON'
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
ls -l "$gltf" "$prt"
