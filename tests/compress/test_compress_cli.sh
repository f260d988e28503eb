#!/bin/sh
# prt compress and prt bake --compress on the command line: usage errors exit
# 2 and bad input 1, each with one line; a compression writes a version-2
# file (through a temporary file: nothing else is left beside it) that prt
# info describes; the output is byte-identical for 1 and 2 threads and for
# any OPENBLAS_CORETYPE; and --target-error and --diffuse-error meet their
# targets.
prt="$PRT_EXE"
tmp="$PRT_TEST_TMP/compress_cli"
rm -rf "$tmp"
mkdir -p "$tmp"
scene="$PRT_SOURCE_ROOT/data/default.glb"
fail=0
expect() { # expect STATUS DESCRIPTION -- COMMAND...
    want=$1; what=$2; shift 3
    "$@" >"$tmp/out.txt" 2>"$tmp/err.txt"; got=$?
    if [ "$got" != "$want" ]; then
        echo "FAIL: $what: exit $got, expected $want"; cat "$tmp/err.txt"; fail=1
    fi
}
one_line() { # one_line PATTERN: stderr is one line matching PATTERN
    lines=$(wc -l < "$tmp/err.txt")
    [ "$lines" = 1 ] || { echo "FAIL: $lines lines on stderr, expected 1"; cat "$tmp/err.txt"; fail=1; }
    grep -q "$1" "$tmp/err.txt" || { echo "FAIL: stderr lacks '$1'"; cat "$tmp/err.txt"; fail=1; }
}
expect 0 "bake" -- "$prt" bake "$scene" -o "$tmp/in.prt" --order 3 --samples 32
expect 0 "compress --help" -- "$prt" compress --help
expect 2 "no arguments" -- "$prt" compress
one_line "^prt: compress: an IN.prt is required"
expect 2 "no -o" -- "$prt" compress "$tmp/in.prt"
one_line "^prt: compress: -o OUT.prt is required"
expect 2 "--pca 65" -- "$prt" compress "$tmp/in.prt" -o "$tmp/x.prt" --pca 65
one_line "pca"
expect 2 "bad policy" -- "$prt" compress "$tmp/in.prt" -o "$tmp/x.prt" --policy sunny
one_line "sunny"
expect 1 "missing input" -- "$prt" compress "$tmp/none.prt" -o "$tmp/x.prt"
one_line "none.prt"
printf 'not a prt file' > "$tmp/bad.prt"
expect 1 "not a .prt" -- "$prt" compress "$tmp/bad.prt" -o "$tmp/x.prt"
one_line "bad.prt: not a .prt"
expect 1 "policy not in the file" -- "$prt" compress "$tmp/in.prt" -o "$tmp/x.prt" --policy unshadowed
one_line "no transfer"
[ -e "$tmp/x.prt" ] && { echo "FAIL: a failed compression left x.prt"; fail=1; }
expect 2 "bake --compress 4" -- "$prt" bake "$scene" -o "$tmp/x.prt" --compress 4
one_line "K,P"

expect 0 "compress, 1 thread" -- "$prt" compress "$tmp/in.prt" -o "$tmp/c1.prt" --clusters 16 --pca 4 --threads 1
expect 0 "compress, 2 threads" -- "$prt" compress "$tmp/in.prt" -o "$tmp/c2.prt" --clusters 16 --pca 4 --threads 2
cmp -s "$tmp/c1.prt" "$tmp/c2.prt" || { echo "FAIL: 1 and 2 threads wrote different files"; fail=1; }
left=$(ls "$tmp" | grep -v -e '^in.prt$' -e '^c1.prt$' -e '^c2.prt$' -e '^bad.prt$' -e '^out.txt$' -e '^err.txt$')
[ -z "$left" ] || { echo "FAIL: left behind: $left"; fail=1; }
expect 0 "info" -- "$prt" info "$tmp/c1.prt"
grep -q "version 2" "$tmp/out.txt" || { echo "FAIL: info does not say version 2"; fail=1; }
grep -q "glossy compressed: K 16 clusters, P 4 basis vectors" "$tmp/out.txt" ||
    { echo "FAIL: info lacks the compressed glossy line"; cat "$tmp/out.txt"; fail=1; }
expect 0 "info --json" -- "$prt" info --json "$tmp/c1.prt"
grep -q '"glossy_compressed": {"clusters": 16, "pca": 4' "$tmp/out.txt" || { echo "FAIL: json lacks K, P"; fail=1; }

expect 0 "target error" -- "$prt" compress "$tmp/in.prt" -o "$tmp/t.prt" --clusters 16 --target-error 0.05
expect 0 "info --json" -- "$prt" info --json "$tmp/t.prt"
err=$(sed -n 's/.*"glossy_compressed": {[^}]*"rel_error": \([0-9.e+-]*\).*/\1/p' "$tmp/out.txt")
awk -v e="$err" 'BEGIN { exit !(e != "" && e <= 0.05) }' || { echo "FAIL: --target-error 0.05 gave '$err'"; fail=1; }

expect 2 "--diffuse-error without --diffuse" -- "$prt" compress "$tmp/in.prt" -o "$tmp/x.prt" --diffuse-error 0.01
one_line "needs --diffuse"
expect 0 "diffuse error" -- "$prt" compress "$tmp/in.prt" -o "$tmp/d.prt" --clusters 8 --pca 2 --diffuse \
    --diffuse-error 0.01
expect 0 "info --json" -- "$prt" info --json "$tmp/d.prt"
derr=$(sed -n 's/.*"diffuse_compressed": {[^}]*"rel_error": \([0-9.e+-]*\).*/\1/p' "$tmp/out.txt")
awk -v e="$derr" 'BEGIN { exit !(e != "" && e <= 0.01) }' || { echo "FAIL: --diffuse-error 0.01 gave '$derr'"; fail=1; }
grep -q '"glossy_compressed": {"clusters": 8, "pca": 2' "$tmp/out.txt" ||
    { echo "FAIL: --diffuse-error changed the glossy K, P"; fail=1; }

# --joint: one item per vertex; both parts' errors in info; 1 and 2 threads
# write the same file; not with --diffuse.
expect 2 "--joint with --diffuse" -- "$prt" compress "$tmp/in.prt" -o "$tmp/x.prt" --joint --diffuse
one_line "not with --diffuse"
expect 0 "joint, 1 thread" -- "$prt" compress "$tmp/in.prt" -o "$tmp/j1.prt" --joint --clusters 8 --threads 1
expect 0 "joint, 2 threads" -- "$prt" compress "$tmp/in.prt" -o "$tmp/j2.prt" --joint --clusters 8 --threads 2
cmp -s "$tmp/j1.prt" "$tmp/j2.prt" || { echo "FAIL: --joint on 1 and 2 threads wrote different files"; fail=1; }
expect 0 "info of the joint file" -- "$prt" info "$tmp/j1.prt"
grep -q "joint compressed (diffuse vector x [0-9.e+-]* beside the glossy matrix, one item per vertex): K 8 clusters, P 16" \
    "$tmp/out.txt" || { echo "FAIL: info lacks the joint line"; cat "$tmp/out.txt"; fail=1; }
expect 0 "info --json of the joint file" -- "$prt" info --json "$tmp/j1.prt"
grep -q '"joint_compressed": {"clusters": 8, "pca": 16' "$tmp/out.txt" || { echo "FAIL: json lacks the joint K, P"; fail=1; }

expect 0 "bake --compress" -- "$prt" bake "$scene" -o "$tmp/b.prt" --order 3 --samples 32 --compress 8,2
expect 0 "info of the baked file" -- "$prt" info "$tmp/b.prt"
grep -q "glossy compressed: K 8 clusters, P 2" "$tmp/out.txt" || { echo "FAIL: bake --compress not applied"; fail=1; }
expect 2 "bake --compress 8,2,x" -- "$prt" bake "$scene" -o "$tmp/x.prt" --compress 8,2,x
expect 0 "bake --compress K,P,joint" -- "$prt" bake "$scene" -o "$tmp/bj.prt" --order 3 --samples 32 --compress 8,4,joint
expect 0 "info of the joint bake" -- "$prt" info "$tmp/bj.prt"
grep -q "joint compressed (diffuse vector x [0-9.e+-]* beside the glossy matrix, one item per vertex): K 8 clusters, P 4" \
    "$tmp/out.txt" || { echo "FAIL: bake --compress K,P,joint not applied"; cat "$tmp/out.txt"; fail=1; }
# The same file on every CPU: the output must not follow the BLAS kernels
# OpenBLAS picks per CPU model (OPENBLAS_CORETYPE forces them: AVX2,
# SSE3-only and AVX-512 ones). Order 5, K 16 P 4 on the default scene
# (300 glossy vertices per cluster, whose final bases take the Krylov path):
# when the fit called OpenBLAS, these three runs wrote three different files.
# An OpenBLAS that ignores the variable (no DYNAMIC_ARCH) makes this check
# vacuous, not wrong; the kernels' own ISA check is compress_cpca_gemm.
expect 0 "bake order 5" -- "$prt" bake "$scene" -o "$tmp/in5.prt" --order 5 --samples 32 --fit vertex
for core in Haswell Prescott SkylakeX; do
    expect 0 "compress under $core" -- env OPENBLAS_CORETYPE=$core "$prt" compress "$tmp/in5.prt" \
        -o "$tmp/core_$core.prt" --clusters 16 --pca 4
done
for core in Prescott SkylakeX; do
    cmp -s "$tmp/core_Haswell.prt" "$tmp/core_$core.prt" ||
        { echo "FAIL: OPENBLAS_CORETYPE=$core wrote another file than Haswell"; fail=1; }
done
[ $fail = 0 ] && echo "compress cli: all checks passed"
exit $fail
