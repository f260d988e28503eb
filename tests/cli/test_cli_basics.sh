#!/bin/sh
# The prt command's contract: --version, --help, unknown commands and flags
# are usage errors (exit 2) with one line on stderr.
prt="$PRT_EXE"
fail=0
expect() { # expect STATUS DESCRIPTION -- COMMAND...
    want=$1; what=$2; shift 3
    "$@" >/dev/null 2>"$PRT_TEST_TMP/cli_err.txt"; got=$?
    if [ "$got" != "$want" ]; then
        echo "FAIL: $what: exit $got, expected $want"; cat "$PRT_TEST_TMP/cli_err.txt"; fail=1
    fi
}
expect 0 "--version" -- "$prt" --version
expect 0 "--help" -- "$prt" --help
expect 2 "no command" -- "$prt"
expect 2 "unknown command" -- "$prt" frobnicate
expect 0 "sky --help" -- "$prt" sky --help
expect 2 "sky unknown flag" -- "$prt" sky --bogus
lines=$(wc -l < "$PRT_TEST_TMP/cli_err.txt")
[ "$lines" = 1 ] || { echo "FAIL: usage error is $lines lines, expected 1"; fail=1; }
grep -q "^prt: sky: unknown flag '--bogus'" "$PRT_TEST_TMP/cli_err.txt" || { echo "FAIL: message"; cat "$PRT_TEST_TMP/cli_err.txt"; fail=1; }
"$prt" --version | grep -q '^prt [0-9]' || { echo "FAIL: version text"; fail=1; }
exit $fail
