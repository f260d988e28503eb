#!/bin/bash
# Builds the libFuzzer targets with clang (build-fuzz/) and runs each for a
# bounded time from its seed corpus: scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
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
[ ${#targets[@]} = 0 ] && targets=($(cd tests/fuzz && ls fuzz_*.c | sed 's/\.c$//'))
status=0
for t in "${targets[@]}"; do
    corpus=build-fuzz/corpus-$t
    mkdir -p "$corpus"
    cp -n tests/fuzz/corpus/$t/* "$corpus"/ 2>/dev/null || true
    echo "fuzz: $t for ${seconds}s"
    if ! (cd build-fuzz && ASAN_OPTIONS=detect_leaks=1 ./tests/fuzz/$t -max_total_time="$seconds" \
            -timeout=10 -rss_limit_mb=2048 -print_final_stats=0 ../"$corpus" > fuzz-$t.log 2>&1); then
        echo "fuzz: $t FAILED (see build-fuzz/fuzz-$t.log)"; tail -30 build-fuzz/fuzz-$t.log; status=1
    fi
done
exit $status
