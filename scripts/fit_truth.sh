#!/bin/sh
# Least squares and adaptive refinement against vertex sampling (issue 17):
# runs the integration harness (build/tests/integration/test_prt_truth) at
# W x W (default 256) for each MODEL_SPEC ORDER pair, two at a time, and
# tabulates vertices, transfer bytes, bake time and the image error per
# policy and map; with gnuplot, plots error against bytes.
#   scripts/fit_truth.sh OUTDIR 'models/newell-teapot/teapot.glb 3' \
#       'models/newell-teapot/teapot.glb:least-squares 3' ...
# MODEL_SPEC as test_prt_truth takes it:
# MODEL[@L][:least-squares][:adaptive=T][:depth=D][:budget=R][:smoothness=W].
# Env: SIZE (256), SPP (512), JOBS (2), MAPS (both: grace, then studio),
# TITLE (the plot's).
# The figures are the harness's noise-corrected image errors (signed
# estimate; the reference at SPP, not refined: limits 1); a run already in
# OUTDIR is kept, not run again.
set -u
cd "$(dirname "$0")/.."
out=$1; shift
mkdir -p "$out"
export PRT_ASSETS="${PRT_ASSETS:-$(readlink -f ../shared/assets)}" PRT_TRUTH_SIZE="${SIZE:-256}"
maps=${MAPS:-"env/debevec/grace_latlong.hdr env/polyhaven-1k/studio_small_03_1k.hdr"}
jobs=${JOBS:-2}
n=0
for c in "$@"; do
    set -- $c
    name=$(echo "$1_o$2" | tr '/:@=' '____')
    grep -q '^wall' "$out/$name.txt" 2>/dev/null && continue
    ( start=$(date +%s)
      build/tests/integration/test_prt_truth "$1" "$2" "${SPP:-512}" 1 1 1 $maps > "$out/$name.txt" 2>&1
      echo "wall $(( $(date +%s) - start )) s" >> "$out/$name.txt" ) &
    n=$((n + 1))
    [ $((n % jobs)) = 0 ] && wait
done
wait
# Table: one row per run. Transfer bytes of the three policies (float32):
# diffuse V x (1 + 1 + 3) x N^2 floats, glossy G x 5 x N^4, slots 3 x 4 V.
printf '%-60s %5s %8s %10s %7s %s\n' case order vertices bytes bake_s "U/S/I per map, MAPS order (rel. RMSE %)"
for f in "$out"/*.txt; do
    [ "$(basename "$f")" = table.txt ] && continue
    grep -q 'rel RMSE' "$f" || continue # failed or unfinished
    awk -v file="$(basename "$f" .txt)" '
        /vertices \(/ { v = $2; g = substr($4, 2); split($0, a, "order "); o = a[2] + 0;
                        match($0, /bake [0-9.]+ s/); t = substr($0, RSTART + 5, RLENGTH - 7) }
        /image, reference .*rel RMSE/ { for (i = 1; i <= NF; i++) if ($i == "RMSE") e = e sprintf(" %.2f", 100 * $(i + 1));
                     k++; if (k == 3) e = e " |" }
        END { n2 = o * o; b = (v * 5 * n2 + g * 5 * n2 * n2) * 4 + (g ? 12 * v : 0);
              printf "%-60s %5d %8d %10d %7.1f %s\n", file, o, v, b, t, e }' "$f"
done | tee "$out/table.txt"
if command -v gnuplot >/dev/null; then
    # error = worst of the six image figures, against bytes
    awk '{ w = 0; for (i = 6; i <= NF; i++) if ($i != "|" && $i + 0 > w) w = $i + 0; print $4, w, $1 }' \
        "$out/table.txt" | grep -v '^bytes' > "$out/plot.dat"
    gnuplot -e "set terminal pngcairo size 900,600 noenhanced; set output '$out/error_vs_bytes.png'; set title '${TITLE:-}';
        set logscale x; set xlabel 'transfer bytes (3 policies, float32)'; set ylabel 'worst image error (%)';
        set key off; plot '$out/plot.dat' using 1:2 with points pt 7, '' using 1:2:3 with labels offset 0,1 font ',7'" \
        2>/dev/null || gnuplot -e "set terminal png size 900,600; set output '$out/error_vs_bytes.png';
        set logscale x; set xlabel 'transfer bytes'; set ylabel 'worst image error (%)'; set key off;
        plot '$out/plot.dat' using 1:2 with points pt 7, '' using 1:2:3 with labels offset 0,1"
fi
