#!/bin/bash
# Builds prt and runs every test: the full suite in build/, then the CPU
# suites again under AddressSanitizer + UndefinedBehaviorSanitizer in
# build-asan/. Ends with one line "N passed, N failed, N skipped".
#
# PRT_EMBREE_ISA=sse2|sse4.2|avx|avx2|avx512 runs every bake and reference
# on those Embree kernels (default: the widest the CPU has; core/cpu.h).
#
# With CI=true (or PRT_REQUIRE_GPU=1) a GPU test that finds no Vulkan device
# fails instead of skipping: CI always has lavapipe. CI also runs each libFuzzer
# target for PRT_FUZZ_SECONDS (default 60; 0 skips) - locally set it to opt in.
set -u
cd "$(dirname "$0")/.."
start=$(date +%s)
sh scripts/setup.sh || { echo "setup failed"; echo "0 passed, 1 failed"; exit 1; }
werror=""
[ "${CI:-}" = true ] && { werror="--werror"; export PRT_REQUIRE_GPU=1; }

passed=0; failed=0; skipped=0
# run_suite DIR [meson test args...]: runs the tests, adds to the totals.
run_suite() {
    dir=$1; shift
    meson test -C "$dir" --print-errorlogs --num-processes 2 --timeout-multiplier "${mult:-2}" "$@"
    status=$?
    local log="$dir/meson-logs/testlog.json"
    if [ -f "$log" ]; then
        read -r p f s < <(python3 - "$log" <<'PY'
import json, sys
p = f = s = 0
for line in open(sys.argv[1]):
    r = json.loads(line)["result"]
    if r in ("OK", "EXPECTEDFAIL"): p += 1
    elif r == "SKIP": s += 1
    else: f += 1
print(p, f, s)
PY
)
        passed=$((passed + p)); failed=$((failed + f)); skipped=$((skipped + s))
    elif [ $status != 0 ]; then
        failed=$((failed + 1))
    fi
}

if ! sh scripts/build.sh build $werror; then
    echo "build failed"; echo "$passed passed, $((failed + 1)) failed, $skipped skipped"; exit 1
fi
# Where this runs: a failure report should say on what CPU and Embree kernels.
build/src/app/prt --version | sed 's/^/test: /'
run_suite build

if [ "${PRT_SKIP_ASAN:-0}" != 1 ]; then
    if sh scripts/build.sh build-asan $werror -Db_sanitize=address,undefined -Db_lundef=false; then
        # Sanitised code runs 2-5x slower: give each test proportionally longer.
        mult=4 ASAN_OPTIONS=detect_leaks=1 run_suite build-asan --suite cpu --suite cli
    else
        echo "sanitizer build failed"; failed=$((failed + 1))
    fi
fi
# Fuzz targets for a bounded time each (CI: 60 s); each counts as one test.
fuzz_seconds=${PRT_FUZZ_SECONDS:-0}
[ "${CI:-}" = true ] && fuzz_seconds=${PRT_FUZZ_SECONDS:-60}
if [ "$fuzz_seconds" -gt 0 ]; then
    for t in fuzz_image fuzz_gltf fuzz_prt; do
        if bash scripts/fuzz.sh "$fuzz_seconds" "$t"; then passed=$((passed + 1)); else failed=$((failed + 1)); fi
    done
fi
echo "test: whole run $(( $(date +%s) - start )) s"
echo "$passed passed, $failed failed, $skipped skipped"
[ $failed = 0 ]
