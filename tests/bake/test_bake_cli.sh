#!/bin/sh
# prt bake's command line: usage errors exit 2, bad input exits 1 with one
# line naming the file, a good bake exits 0 and writes the .prt atomically.
prt="$PRT_EXE"
tmp="$PRT_TEST_TMP/bake_cli"
mkdir -p "$tmp"
box="$PRT_ASSETS/models/khronos/Box/glTF-Binary/Box.glb"
[ -f "$box" ] || { [ "${PRT_REQUIRE_ASSETS:-0}" != 0 ] && { echo "FAIL: $box not found (PRT_REQUIRE_ASSETS=1)"; exit 1; }
                  echo "SKIP: $box not found"; exit 77; }
fail=0
expect() { # expect STATUS DESCRIPTION -- COMMAND...
    want=$1; what=$2; shift 3
    "$@" >/dev/null 2>"$tmp/err.txt"; got=$?
    if [ "$got" != "$want" ]; then
        echo "FAIL: $what: exit $got, expected $want"; cat "$tmp/err.txt"; fail=1
    fi
}
one_line() { # one_line PATTERN: stderr is one line matching PATTERN
    lines=$(wc -l < "$tmp/err.txt")
    [ "$lines" = 1 ] || { echo "FAIL: $lines lines on stderr, expected 1"; cat "$tmp/err.txt"; fail=1; }
    grep -q "$1" "$tmp/err.txt" || { echo "FAIL: stderr lacks '$1'"; cat "$tmp/err.txt"; fail=1; }
}
expect 0 "bake --help" -- "$prt" bake --help
expect 2 "no arguments" -- "$prt" bake
expect 2 "no -o" -- "$prt" bake "$box"
expect 2 "unknown flag" -- "$prt" bake "$box" -o "$tmp/a.prt" --bogus
one_line "^prt: bake: unknown flag '--bogus'"
expect 2 "bad policy" -- "$prt" bake "$box" -o "$tmp/a.prt" --policy shadowed,sunny
one_line "sunny"
expect 2 "order 0" -- "$prt" bake "$box" -o "$tmp/a.prt" --order 0
expect 2 "bounces x" -- "$prt" bake "$box" -o "$tmp/a.prt" --bounces x
expect 1 "missing scene" -- "$prt" bake "$tmp/nope.glb" -o "$tmp/a.prt"
one_line "nope.glb"
printf 'not a glb' > "$tmp/bad.glb"
expect 1 "corrupt scene" -- "$prt" bake "$tmp/bad.glb" -o "$tmp/a.prt"
one_line "bad.glb"
expect 1 "unwritable output" -- "$prt" bake "$box" -o "$tmp/no/such/dir/a.prt" --samples 4
grep -q "a.prt" "$tmp/err.txt" || { echo "FAIL: output error lacks the path"; cat "$tmp/err.txt"; fail=1; }
[ -e "$tmp/a.prt" ] && { echo "FAIL: a failed bake left an output"; fail=1; }

expect 0 "bake all policies" -- "$prt" bake "$box" -o "$tmp/box.prt" --policy all --samples 16 --order 4 --threads 2 --seed 3
[ -s "$tmp/box.prt" ] || { echo "FAIL: no output"; fail=1; }
one_line "^prt: bake: wrote .*box.prt: 24 vertices.* M rays in .* M rays/s.*std. error unshadowed"
grep -q "interreflected (2 bounces)" "$tmp/err.txt" || { echo "FAIL: no interreflected summary"; cat "$tmp/err.txt"; fail=1; }
grep -q "\[#" "$tmp/err.txt" && { echo "FAIL: progress bar on a non-terminal"; fail=1; }
expect 0 "bake --half" -- "$prt" bake "$box" -o "$tmp/box16.prt" --samples 16 --half
grep -q "float16" "$tmp/err.txt" || { echo "FAIL: no float16 error figure"; cat "$tmp/err.txt"; fail=1; }
s32=$(wc -c < "$tmp/box.prt"); s16=$(wc -c < "$tmp/box16.prt")
[ "$s16" -lt "$s32" ] || { echo "FAIL: --half file not smaller ($s16 vs $s32)"; fail=1; }
# --subdivide 1: each face of the box (2 triangles, 4 vertices) gains its
# 5 edge midpoints: 6 x 9 = 54 vertices, 48 triangles.
expect 0 "bake --subdivide 1" -- "$prt" bake "$box" -o "$tmp/box4.prt" --samples 16 --subdivide 1
one_line "wrote .*box4.prt: 54 vertices"
expect 2 "subdivide 5" -- "$prt" bake "$box" -o "$tmp/a.prt" --subdivide 5
# --smooth-subdivide: the same vertices (the box's faces are flat and its
# edges hard, so nothing moves: scene/test_subdivide_smooth checks the
# geometry); without --subdivide it warns.
expect 0 "bake --subdivide 1 --smooth-subdivide" -- "$prt" bake "$box" -o "$tmp/box4s.prt" --samples 16 --subdivide 1 --smooth-subdivide
one_line "wrote .*box4s.prt: 54 vertices"
expect 0 "bake --smooth-subdivide alone" -- "$prt" bake "$box" -o "$tmp/box0s.prt" --samples 16 --smooth-subdivide
grep -q "smooth-subdivide applies to --subdivide" "$tmp/err.txt" || { echo "FAIL: no --smooth-subdivide warning"; cat "$tmp/err.txt"; fail=1; }
# The Newell teapot's spout and handle enter its body: the summary counts the
# points found inside it, N = M baked just outside + K filled, N > 0, and the
# same N, M, K at another sample count (the probes do not depend on S); the
# closed box has none and says nothing.
teapot="$PRT_ASSETS/models/newell-teapot/teapot.glb"
buried() { # buried: "N M K" from the summary line in err.txt
    sed -n 's/.*; \([0-9]*\) bake points inside closed geometry (\([0-9]*\) baked just outside, \([0-9]*\) filled from neighbours).*/\1 \2 \3/p' "$tmp/err.txt"
}
expect 0 "bake the teapot" -- "$prt" bake "$teapot" -o "$tmp/teapot.prt" --samples 16
one_line "bake points inside closed geometry"
b16=$(buried)
expect 0 "bake the teapot, S = 64" -- "$prt" bake "$teapot" -o "$tmp/teapot64.prt" --samples 64
b64=$(buried)
set -- $b16
if [ -z "$b16" ] || [ "$1" -le 0 ] || [ "$1" != $(($2 + $3)) ] || [ "$b16" != "$b64" ]; then
    echo "FAIL: teapot buried points '$b16' (S = 16) / '$b64' (S = 64): want N = M + K > 0, the same at both"; fail=1
fi
expect 0 "bake the box again" -- "$prt" bake "$box" -o "$tmp/box.prt" --samples 16
grep -q "inside closed geometry" "$tmp/err.txt" && { echo "FAIL: the box reports buried points"; fail=1; }
# --fit and --adaptive: usage errors; least squares keeps the vertices and
# says so in the summary and in prt info; the box's faces are flat and
# unshadowed (transfer constant on each), so refinement splits nothing.
expect 2 "bad fit" -- "$prt" bake "$box" -o "$tmp/a.prt" --fit nearest
one_line "nearest"
expect 2 "adaptive 0" -- "$prt" bake "$box" -o "$tmp/a.prt" --adaptive 0
expect 2 "vertex budget below 1" -- "$prt" bake "$box" -o "$tmp/a.prt" --adaptive 0.01 --vertex-budget 0.5
one_line "vertex-budget"
expect 0 "bake --fit least-squares" -- "$prt" bake "$box" -o "$tmp/boxls.prt" --samples 16 --fit least-squares
one_line "wrote .*boxls.prt: 24 vertices.*fit least-squares from 54 sample points"
expect 0 "bake --sample-levels 2" -- "$prt" bake "$box" -o "$tmp/boxls2.prt" --samples 16 --sample-levels 2
one_line "wrote .*boxls2.prt: 24 vertices.*fit least-squares from 150 sample points"
expect 2 "sample levels 4" -- "$prt" bake "$box" -o "$tmp/a.prt" --sample-levels 4
one_line "sample-levels"
# Level 2 only where the level-1 samples disagree (by more than T x the
# largest exit-radiance bound; a midpoint's disagreement is at most its own
# value plus its ends' mean, on the box's faces (one transfer each, up to
# noise) about twice that bound, so T = 10 chooses nothing: level 1's 54
# points); at T = 1e-6
# the 16-sample bake's own noise (about a tenth of the transfer) chooses
# every triangle: level 2's 150 points.
expect 0 "bake --sample-threshold 10" -- "$prt" bake "$box" -o "$tmp/boxst.prt" --samples 16 --sample-levels 2 \
    --sample-threshold 10
one_line "wrote .*boxst.prt: 24 vertices.*from 54 sample points.*level-2 samples in 0 of 12 triangles"
expect 0 "bake --sample-threshold 1e-6" -- "$prt" bake "$box" -o "$tmp/boxst.prt" --samples 16 --sample-levels 2 \
    --sample-threshold 1e-6
one_line "wrote .*boxst.prt: 24 vertices.*from 150 sample points.*level-2 samples in 12 of 12 triangles"
expect 2 "sample threshold without 2 levels" -- "$prt" bake "$box" -o "$tmp/a.prt" --sample-threshold 0.05
one_line "sample-threshold wants --sample-levels 2"
"$prt" info "$tmp/boxls.prt" | grep -q "fit: least squares" || { echo "FAIL: prt info lacks the fit"; fail=1; }
"$prt" info "$tmp/box.prt" | grep -q "fit: least squares" || { echo "FAIL: least squares is not the default"; fail=1; }
expect 0 "bake --fit vertex" -- "$prt" bake "$box" -o "$tmp/boxv.prt" --samples 16 --fit vertex
grep -q "fit " "$tmp/err.txt" && { echo "FAIL: vertex sampling reports a fit"; fail=1; }
"$prt" info "$tmp/boxv.prt" | grep -q "fit: vertex sampling" || { echo "FAIL: prt info lacks vertex sampling"; fail=1; }
expect 0 "bake --adaptive" -- "$prt" bake "$box" -o "$tmp/boxad.prt" --samples 16 --adaptive 0.01 --max-depth 3 --fit vertex \
    --vertex-budget 1.5
one_line "refinement added 0 vertices to 24 in 0 rounds"
"$prt" info --json "$tmp/boxad.prt" | grep -q '"fit": "vertex", "refined_vertices": 0, "refine_threshold": 0.01' ||
    { echo "FAIL: prt info --json lacks the refinement"; "$prt" info --json "$tmp/boxad.prt"; fail=1; }
# --moved-samples and --smooth-refine are opt-in (README issue 17: each one
# measured worse on the teapot's order-3 CI case): off by default, recorded
# in prt info when given, a warning where they do not apply. The teapot's
# moved buried points change its least-squares fit; the box has none.
"$prt" info "$tmp/teapot.prt" | grep -q "moved buried samples in" &&
    { echo "FAIL: moved samples are in the fit by default"; fail=1; }
expect 0 "bake the teapot --moved-samples" -- "$prt" bake "$teapot" -o "$tmp/teapotm.prt" --samples 16 --moved-samples
"$prt" info "$tmp/teapotm.prt" | grep -q "fit parameters: samples 1 level, smoothness 0, moved buried samples in" ||
    { echo "FAIL: prt info lacks the moved samples"; "$prt" info "$tmp/teapotm.prt"; fail=1; }
cmp -s "$tmp/teapot.prt" "$tmp/teapotm.prt" && { echo "FAIL: --moved-samples did not change the teapot's fit"; fail=1; }
"$prt" info --json "$tmp/teapotm.prt" | grep -q '"moved_samples": true' ||
    { echo "FAIL: prt info --json lacks the moved samples"; fail=1; }
expect 0 "bake --moved-samples --fit vertex" -- "$prt" bake "$box" -o "$tmp/boxvm.prt" --samples 16 --fit vertex --moved-samples
grep -q "moved-samples applies to --fit least-squares only" "$tmp/err.txt" ||
    { echo "FAIL: no --moved-samples warning"; cat "$tmp/err.txt"; fail=1; }
"$prt" info "$tmp/boxad.prt" | grep -q "refinement at most 3 rounds, vertex budget 1.5x, flat midpoints" ||
    { echo "FAIL: refinement is not flat by default"; "$prt" info "$tmp/boxad.prt"; fail=1; }
expect 0 "bake --adaptive --smooth-refine" -- "$prt" bake "$box" -o "$tmp/boxsr.prt" --samples 16 --adaptive 0.01 \
    --smooth-refine
"$prt" info "$tmp/boxsr.prt" | grep -q "smooth (Phong) midpoints" ||
    { echo "FAIL: prt info lacks the smooth refinement"; "$prt" info "$tmp/boxsr.prt"; fail=1; }
expect 0 "bake --smooth-refine alone" -- "$prt" bake "$box" -o "$tmp/boxsr0.prt" --samples 16 --smooth-refine
grep -q "smooth-refine applies to --adaptive only" "$tmp/err.txt" ||
    { echo "FAIL: no --smooth-refine warning"; cat "$tmp/err.txt"; fail=1; }
"$prt" info --json "$tmp/boxsr0.prt" | grep -q '"smooth_refine": false' ||
    { echo "FAIL: --smooth-refine without --adaptive was recorded"; fail=1; }
ls -a "$tmp" | grep -q '\.tmp' && { echo "FAIL: temporary file left behind"; fail=1; }
exit $fail
