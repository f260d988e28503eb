#!/bin/sh
# prt compare through the executable: usage errors (exit 2), runtime errors
# (exit 1, one line "prt: FILE: ..."), the text and JSON reports, diff images.
prt="$PRT_EXE"
t="$PRT_TEST_TMP/cli_compare"
mkdir -p "$t"
fail=0
expect() { # expect STATUS DESCRIPTION -- COMMAND...
    want=$1; what=$2; shift 3
    "$@" >"$t/out.txt" 2>"$t/err.txt"; got=$?
    if [ "$got" != "$want" ]; then
        echo "FAIL: $what: exit $got, expected $want"; cat "$t/err.txt"; fail=1
    fi
}
one_line() { # one_line PATTERN: stderr is one line matching PATTERN
    lines=$(wc -l < "$t/err.txt")
    [ "$lines" = 1 ] || { echo "FAIL: stderr has $lines lines"; cat "$t/err.txt"; fail=1; }
    grep -q "$1" "$t/err.txt" || { echo "FAIL: stderr lacks '$1'"; cat "$t/err.txt"; fail=1; }
}

"$prt" sky -o "$t/sky16.exr" --width 16 || fail=1
"$prt" sky -o "$t/sky32.exr" --width 32 || fail=1
"$prt" sky -o "$t/sky32b.exr" --width 32 --sun-elevation 20 || fail=1

# compare
expect 2 "compare with one image" -- "$prt" compare "$t/sky16.exr"
one_line "^prt: compare: expected two images"
expect 1 "compare size mismatch" -- "$prt" compare "$t/sky16.exr" "$t/sky32.exr"
one_line "sky16.exr: 16x8, but .*sky32.exr is 32x16; sizes must match"
expect 1 "compare missing file" -- "$prt" compare "$t/nope.exr" "$t/sky32.exr"
one_line "^prt: .*nope.exr"
expect 2 "compare bad diff extension" -- "$prt" compare "$t/sky32.exr" "$t/sky32.exr" --diff "$t/d.txt"
expect 0 "compare identical" -- "$prt" compare "$t/sky32.exr" "$t/sky32.exr" --json
python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))
assert r["rel_rmse"] == 0 and r["psnr"] is None and r["compared"] == 512, r
' "$t/out.txt" || { echo "FAIL: identical JSON"; cat "$t/out.txt"; fail=1; }
expect 0 "compare different, diff png" -- "$prt" compare "$t/sky32b.exr" "$t/sky32.exr" --diff "$t/d.png"
grep -q "^relative RMSE" "$t/out.txt" || { echo "FAIL: text report"; cat "$t/out.txt"; fail=1; }
[ -s "$t/d.png" ] || { echo "FAIL: no diff png"; fail=1; }
expect 0 "compare diff exr" -- "$prt" compare "$t/sky32b.exr" "$t/sky32.exr" --diff "$t/d.exr"
[ -s "$t/d.exr" ] || { echo "FAIL: no diff exr"; fail=1; }
expect 1 "compare over threshold" -- "$prt" compare "$t/sky32b.exr" "$t/sky32.exr" --threshold 1e-6
one_line "exceeds --threshold"

exit $fail
