#!/bin/sh
# prt reference through the executable: usage errors (exit 2), runtime errors
# (exit 1, one line "prt: FILE: ..."), and 32x32 renders of the Khronos Box
# (skipped without the shared assets) that do not depend on the thread count.
prt="$PRT_EXE"
t="$PRT_TEST_TMP/cli_ref"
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

"$prt" sky -o "$t/sky32.exr" --width 32 || fail=1

# reference usage and input errors
expect 2 "reference without args" -- "$prt" reference
one_line "^prt: reference: "
expect 2 "reference without env" -- "$prt" reference x.glb -o "$t/o.exr"
one_line "^prt: reference: --env ENV is required"
expect 2 "reference bad policy" -- "$prt" reference x.glb --env "$t/sky32.exr" -o "$t/o.exr" --policy foo
expect 2 "reference bounces without interreflected" -- "$prt" reference x.glb --env "$t/sky32.exr" -o "$t/o.exr" --bounces 3
expect 2 "reference png output" -- "$prt" reference x.glb --env "$t/sky32.exr" -o "$t/o.png"
expect 2 "reference bad rotation" -- "$prt" reference x.glb --env "$t/sky32.exr" -o "$t/o.exr" --rotate-env 0,0,0,30
expect 1 "reference missing scene" -- "$prt" reference "$t/missing.glb" --env "$t/sky32.exr" -o "$t/o.exr"
one_line "^prt: .*missing.glb"
[ -e "$t/o.exr" ] && { echo "FAIL: output written on error"; fail=1; }

# the Khronos Box, if the shared assets are there
box="$PRT_ASSETS/models/khronos/Box/glTF-Binary/Box.glb"
if [ -f "$box" ]; then
    expect 0 "reference Box" -- "$prt" reference "$box" --env "$t/sky32.exr" -o "$t/box1.exr" \
        --width 32 --height 32 --spp 8 --threads 1 --policy interreflected --bounces 1
    one_line "^prt: reference: .*32x32, 8 spp"
    expect 0 "reference Box, 2 threads" -- "$prt" reference "$box" --env "$t/sky32.exr" -o "$t/box2.exr" \
        --width 32 --height 32 --spp 8 --threads 2 --policy interreflected --bounces 1
    expect 0 "compare thread counts" -- "$prt" compare "$t/box1.exr" "$t/box2.exr" --json
    python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))
assert r["rel_rmse"] == 0 and r["compared"] > 100, r
' "$t/out.txt" || { echo "FAIL: thread counts differ"; cat "$t/out.txt"; fail=1; }
    expect 0 "reference Box, env order 3" -- "$prt" reference "$box" --env "$t/sky32.exr" -o "$t/box3.exr" \
        --width 32 --height 32 --spp 8 --env-order 3 --pixel-centers --rotate-object 0,1,0,30
else
    [ "${PRT_REQUIRE_ASSETS:-0}" != 0 ] && { echo "FAIL: $box not found (PRT_REQUIRE_ASSETS=1)"; fail=1; }
    echo "SKIP: Box.glb not found, the render part is skipped"
fi
exit $fail
