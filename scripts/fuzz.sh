#!/bin/bash
# Builds the libFuzzer targets with clang (build-fuzz/), makes the seed
# corpora, and runs each target for a bounded time:
#     scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
# Targets: fuzz_image (environment maps), fuzz_gltf (glTF adapter), fuzz_prt
# (.prt reader, checksum re-sealed so mutations reach the parser). Seeds are
# in tests/fuzz/corpus/<target>/.
# A crash, leak or timeout fails the run; the reproducer is left in build-fuzz/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
[ $# -gt 0 ] && shift
if [ ! -f build-fuzz/build.ninja ]; then
    CC=clang CXX=clang++ meson setup build-fuzz -Dfuzz=true -Db_lundef=false >/dev/null
fi
ninja -C build-fuzz >/dev/null
targets=("$@")
[ ${#targets[@]} = 0 ] && targets=(fuzz_image fuzz_gltf fuzz_prt)
status=0
for t in "${targets[@]}"; do
    seeds=tests/fuzz/corpus/$t
    [ -x build-fuzz/tests/fuzz/$t ] || { echo "fuzz: unknown target $t"; exit 2; }
    corpus=build-fuzz/corpus-$t
    mkdir -p "$corpus"
    cp -n "$seeds"/* "$corpus"/ 2>/dev/null || true
    echo "fuzz: $t for ${seconds}s"
    if ! (cd build-fuzz && ASAN_OPTIONS=detect_leaks=1 ./tests/fuzz/$t -max_total_time="$seconds" \
            -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 ../"$corpus" > fuzz-$t.log 2>&1); then
        echo "fuzz: $t FAILED (see build-fuzz/fuzz-$t.log)"; tail -30 build-fuzz/fuzz-$t.log; status=1
    else
        grep -E "^stat::number_of_executed_units" build-fuzz/fuzz-$t.log | sed "s/^/fuzz: $t: /" || true
    fi
done
exit $status
