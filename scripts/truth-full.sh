#!/bin/bash
# The accuracy claims the CI suite cannot carry (README, Accuracy): PRT
# against the band-limited reference (tests/integration/test_prt_truth.c,
# the same metric and 1% limits) for
#   - every integration case at full size, 256 x 256 (PRT_TRUTH_SIZE), and
#     the teapot at order 3 both as the suite bakes it (least squares +
#     adaptive refinement, 1.28x its vertices: the issue-17 target; studio
#     S +0.96%, <= 1.01%, fails at this size, 2026-12-17), with denser
#     least-squares samples (:levels=2, orders 3 and 5: 1.28-1.30x; order 3
#     passes at this size, studio S <= 0.85%; order 5 meets 1% at 96 x 96
#     but not here, studio S/I <= 1.04%/1.03%)
#     and subdivided twice (the 1% claim), and
#   - the cases that do not meet 1% in the CI configuration today, at 96 x 96
#     as the suite would run them (tests/integration/meson.build: the default
#     scene and the bunny at order 5 under studio, 2026-12-17; the default
#     scene's order-5 claim is carried by its fitted CI cases), and the bunny
#     subdivided twice at order 5
#     (557k vertices, ~12 GB, a 15-20 minute bake), the configuration meant
#     to carry its order-5 claim, and
#   - glossy-interreflected (issue 18) beyond the suite's default@1 order 3,
#     sphere-plate and glossy teapot orders 3 and 5 and the knot at order
#     5 (CI): the teapot made glossy (PRT_TRUTH_GLOSSY=0.4,4: k_s 0.4, Phong 4 on
#     every material; its glTF's k_s is 0.04) subdivided onto its smooth
#     surface (@2:smooth) at 256 x 256, and the sphere over the plate at
#     256 x 256.
# Nightly, not per commit: 3-5 hours on 2 cores (estimate). Exits 1 when any case
# fails; one summary line per case at the end, the details in DIR/*.log.
# usage: scripts/truth-full.sh [--only-failing] [DIR]   (default DIR truth-out/)
set -uo pipefail
cd "$(dirname "$0")/.."
only_failing=0; dir=truth-out
for a in "$@"; do
    case $a in
        --only-failing) only_failing=1 ;;
        -*) echo "usage: scripts/truth-full.sh [--only-failing] [DIR]" >&2; exit 2 ;;
        *) dir=$a ;;
    esac
done
sh scripts/build.sh build || exit 1
mkdir -p "$dir"
export PRT_ASSETS="${PRT_ASSETS:-$(cd .. && pwd)/shared/assets}" PRT_VALIDATION=1 PRT_REQUIRE_ASSETS=1
maps="env/debevec/grace_latlong.hdr env/polyhaven-1k/studio_small_03_1k.hdr"
teapot=models/newell-teapot/teapot.glb bunny=models/stanford-bunny/bunny.glb
# size model[@L|:fit spec] order [policy alone (PRT_TRUTH_POLICY), or - for all] [SPP] [VAR=VALUE... for the harness]
cases=(
    "96 default@1 5"
    # default@1 order 3 meets 1% in its images but fails the bounce premise at
    # its hidden hit points (hit_point_check, studio +3.25%, 2026-12-17): its
    # CI cases bake the fitted configuration instead.
    "96 default@1 3" "96 default@1 3 glossy-interreflected"
    "96 $bunny@1 5"
    # bunny@2 order 5 at 256 x 256 (557k vertices, 11.9 GB peak, 1802 s bake):
    # all 78 checks, studio S/I +0.78% / +0.90% (<= 0.88% / 0.98%), 2026-12-18.
    "256 $bunny@2 5"
    # The default scene's order-5 claim (every policy, and the knot under
    # glossy-interreflected) is carried by its least-squares + adaptive
    # configuration, the CI cases default_order5 / default_glossy_order5.
)
[ $only_failing = 1 ] || cases+=(
    "256 $teapot@2 3" "256 $teapot:least-squares:adaptive=0.05:depth=1:budget=1.5 3"
    "256 $teapot:least-squares:adaptive=0.05:depth=1:budget=1.5:levels=2 3"
    # The order-3 CI configuration with --smooth-refine --moved-samples: all 55 checks pass
    # here, studio S/I +0.75%/+0.72% (<= 0.80%/0.79%), grace <= 0.52%, 18.6k points traced
    # against :levels=2's 69.8k (2026-12-18, x17d); at 96 x 96 it fails studio I (<= 1.08%),
    # so the flags stay opt-in and the CI case flat (README issue 17).
    "256 $teapot:least-squares:adaptive=0.05:depth=1:budget=1.5:smooth-refine:moved-samples 3"
    "256 $teapot:least-squares:adaptive=0.05:depth=1:budget=1.5:levels=2 5"
    # Level 2 only where the level-1 samples disagree (the CI case teapot_order5), and with a
    # second refinement round (1.46x vertices): both miss here, studio S/I +1.01%/+1.01% and
    # +1.00%/+1.00% (2026-12-17), like uniform level 2.
    "256 $teapot:least-squares:adaptive=0.05:depth=1:budget=1.5:levels=2:sample-threshold=0.03 5"
    "256 $teapot:least-squares:adaptive=0.05:depth=2:budget=1.5:levels=2:sample-threshold=0.03 5"
    # The same with refinement's new vertices on the Phong tessellation (--smooth-refine; README
    # "Where the 256x256 error lives"): studio S/I +0.87%/+0.91% (<= 0.96%/1.00%, I fails by
    # rounding; +0.96%, <= 1.01% from a 2048-spp reference), grace <= 0.67% (2026-12-17, v17b); a second round (depth 2, 1.38x) does not help, studio S +0.92% (<= 1.01%).
    "256 $teapot:least-squares:adaptive=0.05:depth=1:budget=1.5:levels=2:sample-threshold=0.03:smooth-refine 5"
    # With --moved-samples too (moved buried samples enter the fit): every check passes, studio
    # S/I +0.85%/+0.81% (<= 0.93%/0.91%; from a 2048-spp reference +0.88%/+0.88%, <= 0.93%/0.93%),
    # grace <= 0.57%, all 55 checks (2026-12-17, v17b; 227 CPU s): the issue-17 target at
    # 256 x 256 for the teapot at order 5 (4744 vertices, 1.30x).
    "256 $teapot:least-squares:adaptive=0.05:depth=1:budget=1.5:levels=2:sample-threshold=0.03:smooth-refine:moved-samples 5"
    "256 $teapot@2 5" "256 $bunny@1 3" "256 $bunny@1 5" "256 default@1 3" "256 default@1 5"
    # Least squares alone on the bunny's 35947 vertices (1.0x; CI's bunny_order3
    # until 2026-12-18): passes at 96 x 96, misses here (studio S/I +1.00% /
    # +1.00%, <= 1.04% / 1.05%, 2026-12-18).
    "256 $bunny:least-squares 3"
    # The bunny's CI configuration at both orders (bunny_order3, bunny_order5:
    # 1.08x / 1.07x): every check passes here, studio S/I <= 0.60% / 0.61% at
    # order 3 and <= 0.81% / 0.85% at order 5 (2026-12-18).
    "256 $bunny:least-squares:adaptive=0.05:depth=1:budget=1.5:smooth-refine:moved-samples 3"
    "256 $bunny:least-squares:adaptive=0.05:depth=1:budget=1.5:smooth-refine:moved-samples 5"
    # The default scene's CI configuration (default_order5; order 3 likewise)
    # at full size: both pass every check (2026-12-17, README Accuracy).
    "256 default:least-squares:adaptive=0.02:depth=2:budget=2 3"
    "256 default:least-squares:adaptive=0.02:depth=2:budget=2 5 - 2048"
    # The knot's CI configuration (default_glossy_order3/5): passes here, grace /
    # studio +0.28% / +0.09% (<= 0.38% / 0.41%) at order 3, +0.43% / +0.52%
    # (<= 0.49% / 0.67%) at order 5 (2026-12-18).
    "256 default:least-squares:adaptive=0.02:depth=2:budget=2 3 glossy-interreflected"
    "256 default:least-squares:adaptive=0.02:depth=2:budget=2 5 glossy-interreflected 2048"
    "256 default@1 5 glossy-interreflected" "256 $teapot@2 3 glossy-interreflected"
    "256 $teapot@2 5 glossy-interreflected"
    # The glossy teapot subdivided onto its smooth surface (its CI cases'
    # configuration; flat @2 misses 1% at its shadow terminator). Both miss here
    # under studio (order 3 +1.06%, <= 1.13%; order 5 +1.23%, <= 1.31%; grace
    # <= 0.58% / 0.67%, 2026-12-18): its 1% holds at 96 x 96 only.
    "256 $teapot@2:smooth 3 glossy-interreflected PRT_TRUTH_GLOSSY=0.4,4"
    "256 $teapot@2:smooth 5 glossy-interreflected PRT_TRUTH_GLOSSY=0.4,4"
    "256 sphere-plate 3 glossy-interreflected PRT_TRUTH_CONTRAST=interreflected"
    "256 sphere-plate 5 glossy-interreflected PRT_TRUTH_CONTRAST=interreflected"
)
fail=0; summary=""
for c in "${cases[@]}"; do
    set -- $c
    policy=${4:-}; [ "$policy" = - ] && policy=
    spp=1024; extra=()
    for a in "${@:5}"; do case $a in *=*) extra+=("$a") ;; *) spp=$a ;; esac; done
    name="$(basename "${2%%[@:]*}" .glb)$(echo "${2#"${2%%[@:]*}"}" | tr '/:' '_+')_o$3_$1${policy:+_$policy}"
    [ "$spp" = 1024 ] || name+="_spp$spp"
    [ ${#extra[@]} = 0 ] || name+="_$(printf '%s' "${extra[*]}" | tr -c 'A-Za-z0-9.,=\n' _)"
    echo "== $name"
    env PRT_TRUTH_POLICY=$policy PRT_TRUTH_SIZE=$1 "${extra[@]}" build/tests/integration/test_prt_truth "$2" "$3" \
        "$spp" 0.01 0.01 0.01 $maps > "$dir/$name.log" 2>&1
    rc=$?
    grep -E "order [0-9] |rel RMSE|band-limit|checks" "$dir/$name.log"
    [ $rc = 0 ] && r=OK || { r=FAIL; fail=1; }
    summary+="$r $name"$'\n'
done
printf '%s' "$summary" | tee "$dir/summary.txt"
exit $fail
