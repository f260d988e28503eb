#!/bin/bash
# Builds prt (release-like debugoptimized build/) and runs the benchmarks:
# the section benchmarks (prt bench sh|bake|render, each with --quick when
# given; prt bench compress) and the speed-against-error table (prt bench table), then plots the
# table with scripts/plot_bench.sh. Results go to DIR (default bench-out/):
# bench.csv, bench.md, error_vs_frame_time.png, error_vs_bake_time.png, and
# the cached references (ref_*.exr; delete them after changing the renderer
# or the reference).
# With --truth it also runs scripts/truth-full.sh (the accuracy cases of
# tests/integration at full size, 256 x 256, and those the CI suite cannot
# carry), into DIR/truth/ and DIR/truth.txt.
# usage: scripts/bench.sh [--quick] [--table-only] [--truth] [DIR]
# The full table takes about 12-20 minutes on 2 cores; --quick about 2;
# --truth adds two to three hours.
set -euo pipefail
cd "$(dirname "$0")/.."
quick=""; table_only=0; truth=0; dir=bench-out
for a in "$@"; do
    case $a in
        --quick) quick=--quick ;;
        --table-only) table_only=1 ;;
        --truth) truth=1 ;;
        -*) echo "usage: scripts/bench.sh [--quick] [--table-only] [--truth] [DIR]" >&2; exit 2 ;;
        *) dir=$a ;;
    esac
done
sh scripts/setup.sh
sh scripts/build.sh build
prt=build/src/app/prt
mkdir -p "$dir"
if [ $table_only = 0 ]; then
    for s in sh bake render; do
        echo "== prt bench $s $quick"
        "$prt" bench $s $quick | tee "$dir/bench_$s.txt"
    done
    echo "== prt bench compress (teapot, default scene; and without --quick the glossy bunny at order 5)"
    "$prt" bench compress | tee "$dir/bench_compress.txt"
    if [ -z "$quick" ]; then
        for p in shadowed interreflected; do
            "$prt" bench compress --model ../shared/assets/models/stanford-bunny/bunny.glb --glossy --orders 5 \
                --samples 64 --frames 5 --policy $p | tee -a "$dir/bench_compress.txt"
        done
    fi
fi
echo "== prt bench table $quick --out $dir"
"$prt" bench table $quick --out "$dir" | tee "$dir/bench_table.txt"
sh scripts/plot_bench.sh "$dir"
if [ $truth = 1 ]; then
    # The accuracy cases at full size and those the CI suite cannot carry
    # (scripts/truth-full.sh, README "Accuracy").
    echo "== accuracy (scripts/truth-full.sh $dir/truth)"
    bash scripts/truth-full.sh "$dir/truth" | tee "$dir/truth.txt"
fi
