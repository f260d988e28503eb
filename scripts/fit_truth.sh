#!/bin/bash
# Least squares and adaptive refinement against vertex sampling (issue 17):
# runs the integration harness (build/tests/integration/test_prt_truth) at
# SIZE x SIZE (default 256) with the suite's 1% limits (0.01 0.01 0.01: the
# reference refines until its resolution is half the limit, as in CI) for
# each case, JOBS at a time, and tabulates per run vertices, transfer bytes,
# traced points, bake and CPU time, and per map and policy the image error
# (signed estimate and its +2 sd upper bound) with the run's checks; with
# gnuplot, plots the worst image upper bound against bytes.
#   bash scripts/fit_truth.sh OUTDIR 'models/newell-teapot/teapot.glb@1 3' \
#       'models/newell-teapot/teapot.glb:least-squares 5' 'default:least-squares 5 2048' ...
#   bash scripts/fit_truth.sh OUTDIR          (tabulate and plot what OUTDIR holds)
# A case is 'SPEC ORDER [SPP]', SPEC as test_prt_truth takes it
# (MODEL[@L][:least-squares][:adaptive=T][:depth=D][:budget=R][:levels=L]...,
# its header comment; without :least-squares the fit is vertex sampling),
# SPP the reference's starting samples per pixel (default 1024, as
# scripts/truth-full.sh). Env: SIZE (256), JOBS (2), MAPS (both: grace, then
# studio), NICE (5), TITLE (the plot's). A run already finished in OUTDIR is
# kept, not run again (delete its .log to rerun). Writes OUTDIR/table.txt,
# OUTDIR/table.md (the README's form) and OUTDIR/error_vs_bytes.png.
set -u
cd "$(dirname "$0")/.."
out=$1; shift
mkdir -p "$out"
export PRT_ASSETS="${PRT_ASSETS:-$(readlink -f ../shared/assets)}" PRT_TRUTH_SIZE="${SIZE:-256}"
export PRT_VALIDATION=1 PRT_REQUIRE_ASSETS=1
maps=${MAPS:-"env/debevec/grace_latlong.hdr env/polyhaven-1k/studio_small_03_1k.hdr"}
jobs=${JOBS:-2}
running=0
for c in "$@"; do
    set -- $c
    spp=${3:-1024}
    name=$(echo "$1_o$2" | tr '/:@=' '____')
    [ "$spp" = 1024 ] || name+="_spp$spp"
    grep -q '^# end' "$out/$name.log" 2>/dev/null && continue
    if [ "$running" -ge "$jobs" ]; then wait -n; running=$((running - 1)); fi
    ( { echo "# case $1 order $2 spp $spp size $PRT_TRUTH_SIZE start $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg)"
        nice -n "${NICE:-5}" /usr/bin/time -f '# time wall %e s user %U s sys %S s peak %M KiB' \
            build/tests/integration/test_prt_truth "$1" "$2" "$spp" 0.01 0.01 0.01 $maps 2>&1
        echo "# end rc $? $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg)"; } > "$out/$name.log" 2>&1 ) &
    running=$((running + 1))
done
wait

# Table: one row per finished run. Transfer bytes of the three policies
# (float32): diffuse V x (1 + 1 + 3) x N^2 floats, glossy G x 5 x N^4, slots
# 3 x 4 V. Image figures in %: signed estimate (its +2 sd upper bound), per
# map in MAPS order, U / S / I. The configuration is the SPEC after the model.
for f in "$out"/*.log; do
    grep -q '^# end' "$f" || continue # unfinished
    awk '
        /^# case / { spec = $3; o = $5; spp = $7; split($0, a, " start "); split(a[2], b, " "); start = b[1]; l0 = b[3] }
        /^# end / { rc = $4; l1 = $7 }
        /^# time / { wall = $4; cpu = $7 + $10; peak = $13 / 1048576 }
        / vertices \(/ && /points traced/ {
            v = $2; g = substr($4, 2); match($0, /bake [0-9.]+ s/); bake = substr($0, RSTART + 5, RLENGTH - 7)
            match($0, /\([0-9]+ points traced/); traced = substr($0, RSTART + 1, RLENGTH - 15) + 0
            match($0, /\(([0-9.]+) s, [0-9]+ CG/); fit = RSTART ? substr($0, RSTART + 1, index(substr($0, RSTART), " s,") - 2) : 0
            match($0, /, [0-9]+ vertices in/); vin = substr($0, RSTART + 2, RLENGTH - 14) + 0 }
        / order [0-9]+ [a-z-]+:$/ { pol = substr($NF, 1, 1); sub(/:$/, "", pol) }
        /^  image, reference .*rel RMSE/ {
            for (i = 1; i <= NF; i++) if ($i == "RMSE") { e = 100 * $(i + 1); u = 100 * substr($(i + 3), 1, length($(i + 3)) - 1) }
            k++; fig[k] = sprintf("%+.2f (%.2f)", e, u); if (u > worst) worst = u; up[k] = u; if (k == 1) worst = u }
        /checks passed/ { checks = $3 "/" $3 }
        /checks failed/ { checks = ($4 - $2) "/" $4 }
        END {
            if (v == 0) { printf "%s: no bake line (failed: see the log)\n", FILENAME > "/dev/stderr"; exit }
            model = spec; cfg = ""; p = index(spec, ":"); q = index(spec, "@")
            if (q && (!p || q < p)) p = q
            if (p) { model = substr(spec, 1, p - 1); cfg = substr(spec, p) }
            if (cfg == "") cfg = "@0"
            sub(/.*\//, "", model); sub(/\.glb$/, "", model)
            n2 = o * o; bytes = (v * 5 * n2 + g * 5 * n2 * n2) * 4 + (g ? 12 * v : 0)
            maps = ""; for (i = 1; i <= k; i++) maps = maps (i > 1 ? (i % 3 == 1 ? " | " : " / ") : "") fig[i]
            # tab-separated: model order cfg vertices in bytes traced bake fit cpu wall peak load checks worst rc maps spp start
            printf "%s\t%d\t%s\t%d\t%d\t%.0f\t%d\t%.0f\t%.0f\t%.0f\t%.0f\t%.2f\t%.0f-%.0f\t%s\t%.2f\t%s\t%s\t%s\t%s\n",
                model, o, cfg, v, vin, bytes, traced, bake, fit, cpu, wall, peak, l0, l1,
                checks ? checks : "?", worst, rc, maps, spp, start }' "$f"
done | sort -t$'\t' -k1,1 -k2,2n -k6,6n -k7,7n |
    # column 5: vertices over the model's input mesh (a run without @L says how many it has)
    awk -F'\t' -v OFS='\t' '{ r[NR] = $0; m[NR] = $1; if ($3 !~ /^@[1-9]/) base[$1] = $5 }
        END { for (i = 1; i <= NR; i++) { $0 = r[i]; $5 = base[$1] ? sprintf("%.2f", $4 / base[$1]) : "?"; print } }' \
    > "$out/rows.tsv"
{
    printf '%-10s %2s %-70s %7s %5s %10s %8s %6s %5s %6s %6s %5s %-11s %7s %6s  %s\n' model N configuration vertices x \
        bytes traced bake_s fit_s cpu_s wall_s GiB load checks worst% "U / S / I per map (MAPS order): estimate (+2sd) %"
    awk -F'\t' '{ printf "%-10s %2d %-70s %7d %5.2f %10d %8d %6d %5d %6d %6d %5.2f %-11s %7s %6.2f  %s\n",
        $1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $14, $15, $17 }' "$out/rows.tsv"
} | tee "$out/table.txt"
# Markdown, one table per model (README, issue 17).
awk -F'\t' '
    function mb(b) { return b >= 1e8 ? sprintf("%.0f MB", b / 1e6) : sprintf("%.1f MB", b / 1e6) }
    function bold(s,   n, a, i, r, x) { n = split(s, a, " / "); r = ""
        for (i = 1; i <= n; i++) { x = a[i]; match(x, /\(([0-9.]+)\)/)
            if (substr(x, RSTART + 1, RLENGTH - 2) + 0 > 1) x = "**" x "**"; r = r (i > 1 ? " / " : "") x }
        return r }
    $1 != m { m = $1; printf "\n| %s | N | vertices | bytes | traced points | bake s (fit) | case CPU s / wall s | load | grace U / S / I, %% (+2 sd) | studio U / S / I | checks |\n|---|---|---|---|---|---|---|---|---|---|---|\n", m }
    { split($17, mp, " \\| "); ok = $14; split(ok, c, "/"); if (c[1] != c[2]) ok = "**" ok "**"
      printf "| `%s` | %d | %d (%sx) | %s | %.1fk | %d (%d) | %d / %d | %s | %s | %s | %s |\n",
        $3, $2, $4, $5, mb($6), $7 / 1000, $8, $9, $10, $11, $13, bold(mp[1]), bold(mp[2]), ok }' \
    "$out/rows.tsv" > "$out/table.md"
if command -v gnuplot >/dev/null && [ -s "$out/rows.tsv" ]; then
    # One series per model and order: worst image upper bound against bytes,
    # each point labelled with its configuration (short form).
    rm -f "$out"/series_*.dat
    awk -F'\t' -v dir="$out" '{ l = $3; gsub(/least-squares/, "LS", l); gsub(/adaptive=/, "ad", l); gsub(/depth=/, "d", l)
        gsub(/budget=/, "b", l); gsub(/levels=/, "lv", l); gsub(/sample-threshold=/, "st", l); gsub(/smooth-refine/, "sr", l)
        gsub(/moved-samples/, "ms", l); sub(/^:/, "", l); gsub(/:/, "+", l)
        f = dir "/series_" $1 "_o" $2 ".dat"; print $6, $15, l > f }' "$out/rows.tsv"
    plots=""; k=0 # one colour and point shape per series (the labels would take colour slots otherwise)
    for s in "$out"/series_*.dat; do
        t=$(basename "$s" .dat); t=${t#series_}
        sort -n "$s" -o "$s"; k=$((k + 1))
        plots+="'$s' using (\$1 / 1e6):2 with points lc $k pt $((4 + 2 * k)) ps 1.3 title '$t', '$s' using (\$1 / 1e6):2:3 with labels offset 0,0.8 font ',7' tc rgb 'black' notitle, "
    done
    gnuplot -e "set terminal pngcairo size 1100,700 noenhanced; set output '$out/error_vs_bytes.png'; set title '${TITLE:-}';
        set logscale x; set xlabel 'transfer, MB (3 policies, float32)'; set ylabel 'worst image error, +2 sd upper bound (%)';
        set key outside right top; set grid; set yrange [0:*]; set offsets graph 0.05, graph 0.05, graph 0.05, 0;
        set arrow from graph 0, first 1 to graph 1, first 1 nohead dt 2 lc rgb 'black'; set label '1% target' at graph 0.01, first 1.03 font ',8';
        plot ${plots%, }"
fi
