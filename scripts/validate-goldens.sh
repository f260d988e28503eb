#!/bin/sh
# Validates the golden images of tests/render/goldens/ against the reference
# path tracer: builds, then runs the 'golden' test suite with
# PRT_VALIDATE_GOLDENS=1, which also renders each case's band-limited truth
# (prt_reference at the case's SH order, PRT_VALIDATE_SPP samples per pixel,
# default 1024) and checks the golden file against it with the integration
# metric (noise-corrected relative RMSE, 2 sd upper bound) within the bound
# recorded beside the case in tests/render/test_render_golden.c. Run it after
# scripts/update-goldens.sh, before committing new goldens. Needs
# ../shared/assets; 5-15 minutes on 2 cores.
set -eu
cd "$(dirname "$0")/.."
sh scripts/build.sh build
PRT_VALIDATE_GOLDENS=1 PRT_REQUIRE_ASSETS=1 meson test -C build --suite golden --num-processes 1 \
    --timeout-multiplier 10 --print-errorlogs "$@"
grep -h "against the band-limited truth" build/meson-logs/testlog.txt || true
