#!/bin/bash
# Builds prt (release-like debugoptimized build/) and runs the benchmarks:
# the section benchmarks (prt bench sh|bake|render, each with --quick when
# given; prt bench compress) and the speed-against-error table (prt bench table), then plots the
# table with scripts/plot_bench.sh. Results go to DIR (default bench-out/):
# bench.csv, bench.md, error_vs_frame_time.png, error_vs_bake_time.png, and
# the cached references (ref_*.exr; delete them after changing the renderer
# or the reference).
# With --truth it also runs the accuracy cases of tests/integration (PRT
# against the band-limited reference) at full size, 256 x 256 instead of the
# tests' 96 x 96 (PRT_TRUTH_SIZE), and the bunny subdivided twice at order
# 5, into DIR/truth.txt.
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
    echo "== accuracy at 256 x 256 (tests/integration, PRT_TRUTH_SIZE=256)"
    PRT_TRUTH_SIZE=256 meson test -C build --suite integration --timeout-multiplier 10 --verbose \
        | grep -E "rel RMSE|vertices \(|checks|OK|FAIL" | tee "$dir/truth.txt"
    # The bunny at order 5 needs a second subdivision level at full size
    # (README, Accuracy): 557k vertices, a 15-20 minute bake and ~12 GB, too
    # much for the test suite, so it runs here only, to the issue's 1%.
    echo "== bunny@2 order 5 at 256 x 256"
    PRT_TRUTH_SIZE=256 PRT_ASSETS="${PRT_ASSETS:-$(cd .. && pwd)/shared/assets}" \
        build/tests/integration/test_prt_truth models/stanford-bunny/bunny.glb@2 5 512 0.01 0.01 0.01 \
        env/debevec/grace_latlong.hdr env/polyhaven-1k/studio_small_03_1k.hdr \
        | grep -E "rel RMSE|vertices \(|checks|FAIL" | tee -a "$dir/truth.txt"
    # glossy-interreflected beyond the suite's default@1 order 3 (issue 18):
    # the knot at order 5 and the teapot (k_s 0.04 from its glTF, s = 0) at 3 and 5.
    for c in "default@1 5 0.015" "models/newell-teapot/teapot.glb@2 3 0.01" \
             "models/newell-teapot/teapot.glb@2 5 0.012"; do
        set -- $c
        echo "== glossy-interreflected $1 order $2 at 256 x 256"
        PRT_TRUTH_SIZE=256 PRT_TRUTH_POLICY=glossy-interreflected \
            PRT_ASSETS="${PRT_ASSETS:-$(cd .. && pwd)/shared/assets}" \
            build/tests/integration/test_prt_truth "$1" "$2" 512 0.01 "$3" 0.01 \
            env/debevec/grace_latlong.hdr env/polyhaven-1k/studio_small_03_1k.hdr \
            | grep -E "rel RMSE|vertices \(|checks|FAIL" | tee -a "$dir/truth.txt"
    done
fi
