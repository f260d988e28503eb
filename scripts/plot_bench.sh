#!/bin/sh
# Plots DIR/bench.csv (written by `prt bench table`) with gnuplot (Debian
# gnuplot-nox, scripts/setup.sh): DIR/error_vs_frame_time.png and
# DIR/error_vs_bake_time.png, log-log, one colour per policy, filled points
# for float32 and open ones for float16, point size growing with the order.
# usage: scripts/plot_bench.sh [DIR]   (default bench-out)
set -eu
dir=${1:-bench-out}
csv=$dir/bench.csv
[ -f "$csv" ] || { echo "plot_bench: $csv: no such file (run prt bench table first)" >&2; exit 1; }
command -v gnuplot >/dev/null || { echo "plot_bench: gnuplot not found (apt-get install gnuplot-nox)" >&2; exit 1; }
term=png
gnuplot -e "set terminal" 2>/dev/null | grep -q pngcairo && term=pngcairo
# Columns: 4 policy, 5 order, 6 samples, 7 storage, 8 bake_s, 9 frame_ms, 13 rel_rmse, 15 ref_time_s
for plot in frame bake; do
    if [ $plot = frame ]; then col=9; xl="GPU frame time (ms, compute + raster)"; out=$dir/error_vs_frame_time.png
    else col=8; xl="seconds: PRT bake (all three policies, one bake) or reference path tracer"
        out=$dir/error_vs_bake_time.png; fi
    extra=""
    # The bake-time plot also shows the reference path tracer's error against its own time.
    if [ $plot = bake ] && [ -f "$dir/ref_curve.csv" ]; then
        extra=", for [i=1:3] '$dir/ref_curve.csv' every ::1 using (strcol(1) eq word(pols, i) ? \$3 : 1/0):4 with linespoints lc i dt 2 pt 1 title 'reference path tracer, '.word(pols, i)"
    fi
    gnuplot <<GP
set terminal $term size 900,640 noenhanced
set output '$out'
set datafile separator ','
set logscale xy
set grid
set key outside right top
set xlabel '$xl'
set ylabel 'relative RMSE against the full reference'
set title 'prt bench table: $(head -2 "$csv" | tail -1 | cut -d, -f1,2,3 | sed 's/,/, /g') px'
sel(p, s) = (strcol(4) eq p && strcol(7) eq s) ? column($col) : 1/0
pols = "unshadowed shadowed interreflected"
plot for [i=1:3] '$csv' every ::1 using (sel(word(pols, i), "float32")):13:(0.6 + 0.25 * column(5)) \\
        with points pt 7 ps variable lc i title word(pols, i).' float32', \\
     for [i=1:3] '$csv' every ::1 using (sel(word(pols, i), "float16")):13:(0.6 + 0.25 * column(5)) \\
        with points pt 6 ps variable lc i title word(pols, i).' float16'$extra
GP
    echo "wrote $out"
done
