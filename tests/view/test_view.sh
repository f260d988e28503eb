#!/bin/sh
# prt view through a real window and swapchain (Xvfb + lavapipe), validation
# on (PRT_VALIDATION=1: any validation message makes prt view exit 1, and the
# test also fails on any "vulkan error/warning" line on stderr).
#
#   test_view.sh MODE      MODE = screenshot | rotation | compressed | switching | weights | window | panel | resize
#                                 | no-display
#
# Each mode bakes the default scene (all three policies, order 3, few samples:
# noise does not matter, both sides render the same file) and compares
# `prt view --frames N --screenshot` with `prt render` of the same view:
#   exact:  whole image (RGB + alpha, background included) within 1e-6
#           absolute (oiiotool --diff --fail 1e-6): the same renderer, camera
#           and coefficients give the same floats;
#   rotated: where the view's rotation is a product of 15-degree key presses
#           and prt render's a single axis-angle matrix, they differ by
#           ~1e-16, which moves float results by an ulp or so: relative RMSE
#           over covered pixels <= 1e-5 (prt compare), and at most 0.5% of
#           pixels beyond 1e-4 absolute (a background direction on a texel
#           edge may pick the neighbouring texel).
# Scripted runs are reproducible: an environment switch waits for the
# background loader when it comes from --keys.
# The control panel is hidden in --frames runs unless --ui (or TAB) shows
# it; panel modes drive it with --ui-script (clicks through ImGui's own
# input handling) and compare the frame with prt render or with the same
# change made by keys.
set -u
MODE=${1:?mode}
PRT=${PRT_EXE:?PRT_EXE}
ROOT=${PRT_SOURCE_ROOT:?PRT_SOURCE_ROOT}
ASSETS=${PRT_ASSETS:-$ROOT/../shared/assets}
ENVDIR=$ASSETS/env/probulator
required() { [ -n "${PRT_REQUIRE_GPU:-}" ] && [ "${PRT_REQUIRE_GPU}" != 0 ]; }
skip() { echo "SKIP: $*"; exit 77; }
# A missing shared asset skips, or fails under PRT_REQUIRE_ASSETS=1 (.ci/run).
skip_asset() { [ "${PRT_REQUIRE_ASSETS:-0}" != 0 ] && { echo "FAIL: $* (PRT_REQUIRE_ASSETS=1)"; exit 1; }; skip "$@"; }

if [ "$MODE" = no-display ]; then
    # Needs no X server: DISPLAY (and WAYLAND_DISPLAY) removed.
    W=${PRT_TEST_TMP:-/tmp}/view-no-display
    mkdir -p "$W"
    [ -f "$ENVDIR/grace.hdr" ] || skip_asset "shared assets $ENVDIR absent"
    "$PRT" bake "$ROOT/data/default.glb" -o "$W/scene.prt" --policy shadowed --order 2 --samples 4 --threads 2 \
        >/dev/null 2>&1 || { echo "FAIL: prt bake"; exit 1; }
    env -u DISPLAY -u WAYLAND_DISPLAY "$PRT" view "$W/scene.prt" --env "$ENVDIR/grace.hdr" \
        --frames 1 >"$W/out" 2>"$W/err"
    rc=$?
    lines=$(wc -l <"$W/err")
    cat "$W/err"
    [ $rc -eq 1 ] || { echo "FAIL: exit status $rc, expected 1"; exit 1; }
    [ "$lines" -eq 1 ] || { echo "FAIL: $lines lines on stderr, expected 1"; exit 1; }
    grep -q '^prt: view: no display: ' "$W/err" || { echo "FAIL: message does not start with 'prt: view: no display: '"; exit 1; }
    echo "PASS: no display: exit 1, one line"
    exit 0
fi

[ -d "$ENVDIR" ] || skip_asset "shared assets $ENVDIR absent"
if [ -z "${PRT_VIEW_INNER:-}" ]; then
    # Re-run this script inside one Xvfb server for all its prt view calls.
    if ! command -v xvfb-run >/dev/null 2>&1; then
        required && { echo "FAIL: xvfb-run not installed and PRT_REQUIRE_GPU is set"; exit 1; }
        skip "xvfb-run not installed (Debian: xvfb)"
    fi
    PRT_VIEW_INNER=1 exec xvfb-run -a -s '-screen 0 1024x768x24' sh "$0" "$@"
fi

W=${PRT_TEST_TMP:-/tmp}/view-$MODE
rm -rf "$W"
mkdir -p "$W"
fail=0
check() { # description, command...
    what=$1
    shift
    if "$@" >"$W/check.log" 2>&1; then
        echo "ok: $what"
    else
        echo "FAIL: $what"
        cat "$W/check.log"
        fail=1
    fi
}
run() { # prt subcommand and arguments; fails the test on a non-zero exit or validation output
    "$PRT" "$@" >"$W/run.out" 2>"$W/run.err"
    rc=$?
    cat "$W/run.out"
    if [ $rc -ne 0 ] || grep -qi 'vulkan \(error\|warning\)' "$W/run.err"; then
        cat "$W/run.err"
        if grep -q 'no Vulkan device' "$W/run.err" && ! required; then
            skip "no Vulkan device"
        fi
        echo "FAIL: prt $1 exited $rc"
        exit 1
    fi
}
exact() { oiiotool "$1" "$2" --fail 1e-6 --diff; }
rotated() {
    "$PRT" compare "$1" "$2" --threshold 1e-5 && oiiotool "$1" "$2" --fail 1e-4 --failpercent 0.5 --diff
}

run bake "$ROOT/data/default.glb" -o "$W/scene.prt" --policy all --order 3 --samples 16 --bounces 1 --threads 2
EYE="--camera-pos 0.6,1.6,3.0 --camera-target 0,0.2,0"
CAM="--width 128 --height 96 $EYE"
GRACE=$ENVDIR/grace.hdr

case $MODE in
screenshot)
    run render "$W/scene.prt" --env "$GRACE" $CAM -o "$W/render.exr"
    run view "$W/scene.prt" --env "$GRACE" $CAM --frames 3 --screenshot "$W/view.exr"
    check "screenshot equals prt render (whole image, 1e-6)" exact "$W/view.exr" "$W/render.exr"
    # Camera and object flags as prt render; exposure is display-only and a
    # vsync round trip recreates the swapchain: neither may change the frame.
    run render "$W/scene.prt" --env "$GRACE" $CAM --fov 30 --rotate-object 0,1,0,40 -o "$W/render-obj.exr"
    run view "$W/scene.prt" --env "$GRACE" $CAM --fov 30 --rotate-object 0,1,0,40 --no-vsync \
        --keys shift+E,shift+E,V,E,V,wait --frames 6 --screenshot "$W/view-obj.exr"
    check "--fov, --rotate-object; exposure and vsync keys: as prt render" exact "$W/view-obj.exr" "$W/render-obj.exr"
    ;;
rotation)
    run render "$W/scene.prt" --env "$GRACE" $CAM -o "$W/render.exr"
    run render "$W/scene.prt" --env "$GRACE" $CAM --rotate-env 0,1,0,90 -o "$W/render-90.exr"
    K6=RIGHT,RIGHT,RIGHT,RIGHT,RIGHT,RIGHT
    run view "$W/scene.prt" --env "$GRACE" $CAM --keys $K6 --frames 6 --screenshot "$W/view-90.exr"
    check "RIGHT x 6 equals --rotate-env 0,1,0,90" rotated "$W/view-90.exr" "$W/render-90.exr"
    check "... and differs from the unrotated image" sh -c "! oiiotool '$W/view-90.exr' '$W/render.exr' --fail 1e-3 --diff"
    run view "$W/scene.prt" --env "$GRACE" $CAM --keys $K6,$K6,$K6,$K6 --frames 24 --screenshot "$W/view-360.exr"
    check "RIGHT x 24 (a full turn) equals the unrotated image" rotated "$W/view-360.exr" "$W/render.exr"
    # Arrow keys compose with --rotate-env: 90 from the flag, 90 back with LEFT.
    K6L=LEFT,LEFT,LEFT,LEFT,LEFT,LEFT
    run view "$W/scene.prt" --env "$GRACE" $CAM --rotate-env 0,1,0,90 --keys $K6L --frames 6 \
        --screenshot "$W/view-back.exr"
    check "--rotate-env then LEFT x 6 is unrotated" rotated "$W/view-back.exr" "$W/render.exr"
    ;;
compressed)
    # A clustered-PCA compressed file (two compute stages) needs no flag: the
    # environment turning by keys relights both stages each frame and equals
    # prt render of the same file; keys that change only the display
    # (exposure) relight nothing after the first frame.
    run compress "$W/scene.prt" -o "$W/scene-c.prt" --clusters 16 --pca 4
    run render "$W/scene-c.prt" --env "$GRACE" $CAM --rotate-env 0,1,0,90 -o "$W/render-c90.exr"
    K6=RIGHT,RIGHT,RIGHT,RIGHT,RIGHT,RIGHT
    run view "$W/scene-c.prt" --env "$GRACE" $CAM --keys $K6 --frames 6 --screenshot "$W/view-c90.exr"
    check "compressed: RIGHT x 6 equals --rotate-env 0,1,0,90" rotated "$W/view-c90.exr" "$W/render-c90.exr"
    run view "$W/scene-c.prt" --env "$GRACE" $CAM --keys shift+E,E,shift+E,E --frames 5
    check "compressed: display-only keys relight once (the first frame)" grep -q "(1 relit)" "$W/run.out"
    ;;
switching)
    # A directory: its maps sorted (ennis, grace, pisa, ...); N goes to grace.
    run render "$W/scene.prt" --env "$GRACE" $CAM --policy unshadowed -o "$W/render-grace-un.exr"
    run render "$W/scene.prt" --env "$ENVDIR/pisa.hdr" $CAM --policy shadowed -o "$W/render-pisa-sh.exr"
    run render "$W/scene.prt" --env "$ENVDIR/ennis.hdr" $CAM -o "$W/render-ennis.exr"
    run view "$W/scene.prt" --env "$ENVDIR" $CAM --frames 2 --screenshot "$W/view-ennis.exr"
    check "directory: first map (ennis), default policy interreflected" exact "$W/view-ennis.exr" "$W/render-ennis.exr"
    run view "$W/scene.prt" --env "$ENVDIR" $CAM --keys N,1 --frames 2 --screenshot "$W/view-grace-un.exr"
    check "N, 1: grace, unshadowed" exact "$W/view-grace-un.exr" "$W/render-grace-un.exr"
    run view "$W/scene.prt" --env "$ENVDIR" $CAM --keys B,B,B,2,1,2 --frames 6 --screenshot "$W/view-pisa-sh.exr"
    check "B x 3 wraps to pisa; 2 1 2: shadowed" exact "$W/view-pisa-sh.exr" "$W/render-pisa-sh.exr"
    run render "$W/scene.prt" --env "$ENVDIR/wells.hdr" $CAM --policy unshadowed -o "$W/render-wells-un.exr"
    run view "$W/scene.prt" --env "$GRACE" "$ENVDIR/wells.hdr" $CAM --policy unshadowed --keys N --frames 1 \
        --screenshot "$W/view-wells-un.exr"
    check "two maps listed after --env, --policy unshadowed, N" exact "$W/view-wells-un.exr" "$W/render-wells-un.exr"
    ;;
weights)
    # Diffuse weight 0 (ten D presses) and glossy off (G): every covered pixel
    # is exactly 0, the background (alpha 0) is the environment as before.
    run render "$W/scene.prt" --env "$GRACE" $CAM -o "$W/render.exr"
    run view "$W/scene.prt" --env "$GRACE" $CAM --keys G,D,D,D,D,D,D,D,D,D,D --frames 11 --screenshot "$W/view-0.exr"
    oiiotool "$W/view-0.exr" --ch R,G,B "$W/view-0.exr" --ch A,A,A --mul -o "$W/covered.exr" >/dev/null 2>&1
    check "weights 0: covered radiance is 0" sh -c "oiiotool --stats '$W/covered.exr' | grep 'Stats Max: 0.000000 0.000000 0.000000 '"
    oiiotool "$W/render.exr" --ch R,G,B "$W/render.exr" --ch A,A,A --mul -o "$W/covered-ref.exr" >/dev/null 2>&1
    oiiotool "$W/render.exr" --ch R,G,B "$W/covered-ref.exr" --sub -o "$W/bg-ref.exr" >/dev/null 2>&1
    oiiotool "$W/view-0.exr" --ch R,G,B "$W/covered.exr" --sub -o "$W/bg.exr" >/dev/null 2>&1
    check "weights 0: background unchanged" exact "$W/bg.exr" "$W/bg-ref.exr"
    check "weights 0: the scene was visible (covered radiance > 0 unweighted)" \
        sh -c "! oiiotool --stats '$W/covered-ref.exr' | grep -q 'Stats Max: 0.000000 0.000000 0.000000 '"
    # Shift+D back up to 1 and G on again: the unweighted image.
    run view "$W/scene.prt" --env "$GRACE" $CAM --keys G,D,D,shift+D,shift+D,G --frames 6 --screenshot "$W/view-1.exr"
    check "weights back to 1, glossy on: equals prt render" rotated "$W/view-1.exr" "$W/render.exr"
    ;;
window)
    # The SH window (W key, none -> Hann -> Lanczos -> none) tapers the light:
    # it changes the frame, and a full cycle gives back the unwindowed one.
    run render "$W/scene.prt" --env "$GRACE" $CAM -o "$W/render.exr"
    run view "$W/scene.prt" --env "$GRACE" $CAM --keys W --frames 2 --screenshot "$W/view-hann.exr"
    check "W (Hann) changes the frame" sh -c "! oiiotool '$W/view-hann.exr' '$W/render.exr' --fail 1e-3 --diff"
    run view "$W/scene.prt" --env "$GRACE" $CAM --keys W,W,W --frames 3 --screenshot "$W/view-none.exr"
    check "W x 3 (back to none) equals prt render" exact "$W/view-none.exr" "$W/render.exr"
    # What the window shows: without the panel, prt render's sRGB preview
    # (within one 8-bit step); with it, something else where it is drawn.
    run render "$W/scene.prt" --env "$GRACE" $CAM -o "$W/render.exr" --png "$W/render.png"
    run view "$W/scene.prt" --env "$GRACE" $CAM --no-ui --frames 2 --window-png "$W/window-noui.png"
    check "--no-ui --window-png equals prt render --png (1/255)" \
        sh -c "oiiotool '$W/window-noui.png' --ch R,G,B '$W/render.png' --ch R,G,B --fail 0.0040 --diff"
    run view "$W/scene.prt" --env "$GRACE" $CAM --ui --frames 4 --window-png "$W/window-ui.png"
    check "--ui --window-png shows the panel" \
        sh -c "! oiiotool '$W/window-ui.png' '$W/window-noui.png' --fail 0.05 --failpercent 5 --diff"
    ;;
panel)
    # Panel clicks change the frame as keys and prt render flags do. A
    # larger window than the other modes: the panel needs room (it scrolls
    # to a widget below the fold, as a user would).
    CAMP="--width 480 --height 360 $EYE"
    run render "$W/scene.prt" --env "$GRACE" $CAMP --policy shadowed -o "$W/render-sh.exr"
    run render "$W/scene.prt" --env "$GRACE" $CAMP --policy unshadowed -o "$W/render-un.exr"
    run view "$W/scene.prt" --env "$GRACE" $CAMP --ui --ui-script click:shadowed --frames 8 \
        --screenshot "$W/view-sh.exr"
    check "panel: click shadowed equals prt render --policy shadowed" exact "$W/view-sh.exr" "$W/render-sh.exr"
    run view "$W/scene.prt" --env "$GRACE" $CAMP --ui --ui-script "click:shadowed,set:Diffuse weight=0.5" \
        --frames 12 --screenshot "$W/view-ui-w.exr"
    run view "$W/scene.prt" --env "$GRACE" $CAMP --policy shadowed --keys D,D,D,D,D --frames 5 \
        --screenshot "$W/view-keys-w.exr"
    check "panel: diffuse weight 0.5 equals five D presses" exact "$W/view-ui-w.exr" "$W/view-keys-w.exr"
    check "... and differs from the unweighted frame" \
        sh -c "! oiiotool '$W/view-ui-w.exr' '$W/render-sh.exr' --fail 1e-3 --diff"
    # TAB in --keys shows the panel; at --ui-scale 2 (the high-DPI layout)
    # the script still finds its widgets; Hann from the panel equals W.
    run view "$W/scene.prt" --env "$GRACE" $CAMP --keys TAB --ui-scale 2 --ui-script click:unshadowed \
        --frames 10 --screenshot "$W/view-un.exr"
    check "TAB, scale 2, click unshadowed: prt render --policy unshadowed" exact "$W/view-un.exr" "$W/render-un.exr"
    run view "$W/scene.prt" --env "$GRACE" $CAMP --ui --ui-script click:Hann --frames 8 \
        --screenshot "$W/view-hann-ui.exr"
    run view "$W/scene.prt" --env "$GRACE" $CAMP --keys W --frames 2 --screenshot "$W/view-hann-key.exr"
    check "panel: Hann equals the W key" exact "$W/view-hann-ui.exr" "$W/view-hann-key.exr"
    # A map picked in the list (scrolled to), and a panel that is hidden:
    # the script's widget never appears, one line, exit 1.
    run render "$W/scene.prt" --env "$ENVDIR/pisa.hdr" $CAMP -o "$W/render-pisa.exr"
    run view "$W/scene.prt" --env "$ENVDIR" $CAMP --ui --ui-script click:pisa.hdr --frames 8 \
        --screenshot "$W/view-pisa.exr"
    check "panel: click pisa.hdr in the list equals prt render of pisa" exact "$W/view-pisa.exr" "$W/render-pisa.exr"
    "$PRT" view "$W/scene.prt" --env "$GRACE" $CAM --ui-script click:shadowed --frames 70 >"$W/hidden.out" \
        2>"$W/hidden.err"
    rc=$?
    check "hidden panel: exit 1" test $rc -eq 1
    check "hidden panel: one line" sh -c "[ \$(wc -l <'$W/hidden.err') -eq 1 ]"
    check "... naming the widget" grep -q "^prt: view: --ui-script: no widget 'shadowed'" "$W/hidden.err"
    ;;
resize)
    # The window is resized from outside (tests/view/xresize.c, once frames
    # run: the title starts "prt view |"): swapchain and offscreen target are
    # recreated, and the last frame is prt render's at the new size. 400
    # frames: the helper polls every 10 ms, and at ~200 frames/s 40 frames
    # were over before it saw the window.
    run render "$W/scene.prt" --env "$GRACE" --width 200 --height 150 $EYE -o "$W/render-200.exr"
    "${PRT_XRESIZE:?}" "prt view |" 200 150 120 &
    helper=$!
    run view "$W/scene.prt" --env "$GRACE" $CAM --frames 400 --screenshot "$W/view-resized.exr"
    check "the resize helper found the window" wait $helper
    check "after a resize to 200x150: prt render at 200x150" exact "$W/view-resized.exr" "$W/render-200.exr"
    # The same with the panel shown: it follows the new size.
    "${PRT_XRESIZE:?}" "prt view |" 200 150 120 &
    helper=$!
    run view "$W/scene.prt" --env "$GRACE" $CAM --ui --frames 400 --screenshot "$W/view-resized-ui.exr"
    check "the resize helper found the window (panel shown)" wait $helper
    check "panel shown, after a resize: prt render at 200x150" exact "$W/view-resized-ui.exr" "$W/render-200.exr"
    ;;
*)
    echo "unknown mode $MODE"
    exit 2
    ;;
esac
[ $fail -eq 0 ] && echo "PASS: $MODE" || echo "FAIL: $MODE"
exit $fail
