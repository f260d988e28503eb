#!/bin/sh
# prt project through the executable: the --json format, the table, --rotate
# and --window semantics, and bad input (exit 1 with one line naming the file
# for runtime errors, exit 2 for usage errors). Each run of prt costs ~0.5 s of
# start-up here (its many shared libraries), so the cases are chosen, not
# exhaustive; the library tests cover the rest.
prt="$PRT_EXE"
part=${1:-all} # format | errors | all (meson runs the two halves as two tests)
tmp="$PRT_TEST_TMP/cli_project_$part" # one folder per half: they run in parallel
mkdir -p "$tmp"
env="$PRT_ASSETS/env/probulator/grace.hdr"
[ -f "$env" ] || { [ "${PRT_REQUIRE_ASSETS:-0}" != 0 ] && { echo "FAIL: $env not found (PRT_REQUIRE_ASSETS=1)"; exit 1; }
                  echo "SKIP: $env not found"; exit 77; }
fail=0
err="$tmp/err.txt"

# expect STATUS DESCRIPTION -- COMMAND...: exit status and (for failures) a
# one-line stderr.
expect() {
    want=$1; what=$2; shift 3
    "$@" >"$tmp/out.txt" 2>"$err"; got=$?
    if [ "$got" != "$want" ]; then
        echo "FAIL: $what: exit $got, expected $want"; cat "$err"; fail=1
    fi
    if [ "$want" != 0 ] && [ "$(wc -l < "$err")" != 1 ]; then
        echo "FAIL: $what: stderr is not one line"; cat "$err"; fail=1
    fi
}
# has TEXT DESCRIPTION: the last stderr contains TEXT.
has() {
    grep -qF -- "$1" "$err" || { echo "FAIL: $2: stderr lacks '$1'"; cat "$err"; fail=1; }
}
# py DESCRIPTION SCRIPT FILES...: a python check over JSON outputs.
py() {
    what=$1; script=$2; shift 2
    python3 -c "$script" "$@" || { echo "FAIL: $what"; fail=1; }
}

if [ "$part" != errors ]; then
# --json: exactly {"order": N, "coefficients": [[r, g, b], ...]}, N^2 rows.
expect 0 "--json" -- "$prt" project "$env" --order 4 --json
cp "$tmp/out.txt" "$tmp/o4.json"
py "--json format" '
import json, sys
d = json.load(open(sys.argv[1]))
assert list(d) == ["order", "coefficients"], list(d)
assert d["order"] == 4
c = d["coefficients"]
assert len(c) == 16 and all(len(r) == 3 and all(isinstance(v, float) for v in r) for r in c)
assert all(v > 0 for v in c[0]), c[0]
' "$tmp/o4.json"

# Default: order 3, a table of index, l, m, r, g, b with the same numbers.
expect 0 "table" -- "$prt" project "$env"
py "table matches --json" '
import json, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip() and not l.startswith("#")]
assert rows[0] == ["index", "l", "m", "r", "g", "b"], rows[0]
rows = rows[1:]
assert len(rows) == 9, len(rows)
j = json.load(open(sys.argv[2]))["coefficients"]
for i, r in enumerate(rows):
    l = int(r[1]); m = int(r[2])
    assert int(r[0]) == i == l * (l + 1) + m
    assert all(abs(float(a) - b) <= 1e-8 * (1 + abs(b)) for a, b in zip(r[3:], j[i])), (r, j[i])
' "$tmp/out.txt" "$tmp/o4.json"

# --rotate: a full turn is the identity; order 1 is rotation invariant; a
# quarter turn about +z maps the band-1 vector (x, y, z) = (L_11, L_1-1, L_10)
# to (-y, x, z), since L'(w) = L(R^-1 w).
expect 0 "--rotate 360" -- "$prt" project "$env" --order 4 --json --rotate 1,2,3,360
cp "$tmp/out.txt" "$tmp/full.json"
expect 0 "--rotate 90 about z" -- "$prt" project "$env" --order 4 --json --rotate 0,0,1,90
cp "$tmp/out.txt" "$tmp/quarter.json"
expect 0 "--order 1 --rotate" -- "$prt" project "$env" --order 1 --json --rotate 0.3,-1,0.2,71
cp "$tmp/out.txt" "$tmp/o1r.json"
py "--rotate semantics" '
import json, sys
a, full, q, o1r = [json.load(open(f))["coefficients"] for f in sys.argv[1:]]
o1 = a[:1] # the order-4 projection starts with the order-1 one
close = lambda u, v, t=1e-6: abs(u - v) <= t * (1 + abs(v))
assert all(close(x, y) for r, s in zip(a, full) for x, y in zip(r, s)), "360 degrees is not the identity"
assert len(o1r) == 1 and all(close(x, y) for x, y in zip(o1[0], o1r[0])), "order 1 changed under rotation"
assert any(abs(x - y) > 1e-3 for r, s in zip(a, q) for x, y in zip(r, s)), "rotation had no effect"
for c in range(3):
    assert close(q[3][c], -a[1][c]) and close(q[1][c], a[3][c]) and close(q[2][c], a[2][c]), c
' "$tmp/o4.json" "$tmp/full.json" "$tmp/quarter.json" "$tmp/o1r.json"

# --window hann at order 4 scales band 1 by (1 + cos(pi / 4)) / 2.
expect 0 "--window hann" -- "$prt" project "$env" --order 4 --json --window hann
py "--window hann" '
import json, math, sys
a, h = [json.load(open(f))["coefficients"] for f in sys.argv[1:]]
w = (1 + math.cos(math.pi / 4)) / 2
assert all(abs(h[0][c] - a[0][c]) <= 1e-7 * abs(a[0][c]) for c in range(3))
assert all(abs(h[i][c] - w * a[i][c]) <= 1e-7 * (1 + abs(a[i][c])) for i in (1, 2, 3) for c in range(3))
' "$tmp/o4.json" "$tmp/out.txt"

fi

if [ "$part" != format ]; then
# Runtime errors: exit 1, "prt: FILE: what is wrong".
expect 1 "missing file" -- "$prt" project "$tmp/no_such_map.hdr"
has "prt: $tmp/no_such_map.hdr: " "missing file"
head -c 20000 "$env" > "$tmp/truncated.hdr"
expect 1 "truncated .hdr" -- "$prt" project "$tmp/truncated.hdr"
has "prt: $tmp/truncated.hdr: " "truncated .hdr"
python3 -c '
import struct, sys
open(sys.argv[1], "wb").write(b"PF\n4 2\n-1.0\n" + struct.pack("<24f", *([1.0] * 10 + [float("nan")] + [1.0] * 13)))
open(sys.argv[2], "wb").write(b"PF\n3 1\n-1.0\n" + struct.pack("<9f", *([1.0] * 4 + [-2.0] + [1.0] * 4)))
' "$tmp/nan.pfm" "$tmp/odd.pfm"
expect 1 "NaN texel" -- "$prt" project "$tmp/nan.pfm"
has "prt: $tmp/nan.pfm: texel (3, 1) is NaN" "NaN texel"

# Warnings, not errors: negative texels (clamped) and a map that is not 2:1.
"$prt" project "$tmp/odd.pfm" --order 1 --json >"$tmp/out.txt" 2>"$err" || { echo "FAIL: odd.pfm"; fail=1; }
has "negative texel values clamped to 0" "negative texels"
has "is not 2:1" "aspect warning"
py "clamped map" '
import json, math, sys
c = json.load(open(sys.argv[1]))["coefficients"][0]
# 3 pixels of one row, each 4 pi / 3 sr: L_00 = 2 sqrt(pi) for the constant
# channels, 2/3 of it for g whose middle pixel was -2 and is clamped to 0.
want = [2 * math.sqrt(math.pi), 2 * math.sqrt(math.pi) * 2 / 3, 2 * math.sqrt(math.pi)]
assert all(abs(a - b) <= 1e-6 for a, b in zip(c, want)), c
' "$tmp/out.txt"

# Usage errors: exit 2.
expect 2 "unknown flag" -- "$prt" project "$env" --bogus
has "unknown flag '--bogus'" "unknown flag"
expect 2 "no map" -- "$prt" project
expect 2 "order 0" -- "$prt" project "$env" --order 0
expect 2 "bad window" -- "$prt" project "$env" --window gauss
expect 2 "bad rotation" -- "$prt" project "$env" --rotate 1,0,0
expect 0 "--help" -- "$prt" project --help
fi
exit $fail
