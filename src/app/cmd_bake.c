/* prt bake: loads a glTF scene, bakes one or more transfer policies
 * (bake/bake.h) and writes a .prt file through a temporary file and rename. */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/app_util.h"
#include "app/cli.h"
#include "app/commands.h"
#include "app/compress_run.h"
#include "bake/bake.h"
#include "bake/bake_fit.h"
#include "prtfile/prtfile.h"
#include "scene/scene.h"

static const char usage[] =
    "usage: prt bake SCENE.gltf|SCENE.glb -o OUT.prt [--policy P[,P...]|all] [--bounces B]\n"
    "                [--order N] [--samples S] [--threads T] [--seed X] [--half]\n"
    "                [--subdivide L [--smooth-subdivide]] [--fit vertex|least-squares]\n"
    "                [--sample-levels L [--sample-threshold T]] [--smoothness W] [--moved-samples]\n"
    "                [--adaptive THRESHOLD [--max-depth D] [--vertex-budget R] [--smooth-refine]]\n"
    "                [--compress K,P[,joint]]\n"
    "\n"
    "Precomputes per-vertex SH transfer (CONVENTIONS.md \"Shading model\").\n"
    "  --policy    unshadowed, shadowed, interreflected, glossy-interreflected, a\n"
    "              comma list, or all (default shadowed); several policies share\n"
    "              their rays; glossy-interreflected also carries the glossy light\n"
    "              of glossy materials in every bounce (same as interreflected in\n"
    "              a scene without glossy material)\n"
    "  --bounces   bounces of the interreflected policies (default 2)\n"
    "  --order     SH order N, N^2 coefficients, 1..8 (default 3)\n"
    "  --samples   rays per vertex over its hemisphere (default 256)\n"
    "  --threads   worker threads (default: every core); results do not depend on it\n"
    "  --seed      sample pattern seed (default 0)\n"
    "  --half      store the transfer as float16 (half the size; error reported)\n"
    "  --subdivide split every triangle into 4 at its edge midpoints, L times\n"
    "              (0..4, default 0): the surface is unchanged, the vertices 4^L\n"
    "              times denser where transfer varies within a triangle\n"
    "  --smooth-subdivide  place the new vertices on the smooth surface the\n"
    "              normals describe (Phong tessellation) instead of the flat\n"
    "              triangles: the facets approach the shading normals, which\n"
    "              shrinks the shadow terminator of coarse models\n"
    "  --fit       least-squares (default): also bake points inside the triangles\n"
    "              (one midpoint subdivision) and store the vertex values whose\n"
    "              interpolation fits them best (the same bytes, 4x the bake);\n"
    "              vertex: each vertex keeps its own baked transfer\n"
    "  --sample-levels  least squares: midpoint subdivisions of the samples, 1..3\n"
    "              (default 1; 2 bakes 4x the samples, points inside the triangles)\n"
    "  --sample-threshold  with --sample-levels 2: level-2 samples only inside the\n"
    "              triangles one of whose level-1 samples (edge midpoints) differs\n"
    "              from its edge's ends by more than T as --adaptive measures it\n"
    "              (noise included; e.g. 0.03), level 1 elsewhere: level 2's\n"
    "              accuracy for a fraction of its points\n"
    "  --smoothness  least squares: weight of the edge regulariser (default 0)\n"
    "  --moved-samples  least squares: samples inside other geometry that the bake\n"
    "              moved just outside enter the fit (default: left out)\n"
    "  --adaptive  split only edges whose baked midpoint differs from the mean\n"
    "              of their ends by more than THRESHOLD x the largest exit\n"
    "              radiance per unit light (transfer times rho_d, glossy times\n"
    "              k_s; e.g. 0.01), crack-free, up to --max-depth rounds (default\n"
    "              2); the refined mesh is what the .prt stores\n"
    "  --vertex-budget  refinement adds vertices up to R times the input's (R >= 1),\n"
    "              the largest disagreements first (default: no cap)\n"
    "  --smooth-refine  refinement places its new vertices on the edges' Phong\n"
    "              tessellation (as --smooth-subdivide) instead of flat midpoints:\n"
    "              where it splits, the facets approach the shading normals\n"
    "  --compress  K,P: compress the glossy matrices by clustered PCA, K clusters of\n"
    "              P basis matrices each; K,P,joint: one item per vertex, its diffuse\n"
    "              vector beside its glossy matrix (prt compress --joint; prt\n"
    "              compress has more options)\n"
    "Glossy matrices are baked only for vertices of glossy materials.\n";

typedef struct bar_state {
    bool tty;
    double last;
} bar_state;

static void progress_bar(void *user, const prt_bake_progress *p)
{
    bar_state *b = user;
    if (!b->tty)
        return;
    char bar[PRT_BAR_WIDTH + 1];
    prt_progress_bar_text(p->fraction, bar);
    double rate = p->seconds > 0 ? p->rays / p->seconds : 0;
    double left = p->fraction > 0.01 ? p->seconds * (1 - p->fraction) / p->fraction : -1;
    char eta[32];
    if (left >= 0)
        snprintf(eta, sizeof eta, "%.0f s left", left);
    else
        snprintf(eta, sizeof eta, "-- s left");
    fprintf(stderr, "\rprt: bake [%s] %3.0f%% %6.2f Mrays/s %-12s %-16s", bar, 100 * p->fraction, rate / 1e6,
            eta, p->stage);
    fflush(stderr);
    b->last = p->seconds;
}

int prt_cmd_bake(int argc, char **argv)
{
    const char *in_path = NULL, *out_path = NULL, *policy_text = "shadowed", *compress_text = NULL;
    int bounces = 0, order = PRT_BAKE_DEFAULT_ORDER, samples = PRT_BAKE_DEFAULT_SAMPLES, threads = 0;
    int seed = 0, subdivide = 0;
    bool half = false, bounces_set = false, smooth_subdivide = false, smooth_refine = false,
         moved_samples = false;
    /* Least squares by default: at the same bytes it had the lower image
     * error in every measured case (README "Accuracy", issue 17). */
    const char *fit_text = "least-squares";
    double adaptive = 0, smoothness = 0, vertex_budget = 0, sample_threshold = 0;
    int max_depth = 0, sample_levels = 0;
    prt_cli cli = prt_cli_begin("bake", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_string(&cli, "-o", &out_path)) {
        } else if (prt_cli_string(&cli, "--policy", &policy_text)) {
        } else if (prt_cli_int(&cli, "--bounces", 1, PRT_BAKE_MAX_BOUNCES, &bounces)) {
            bounces_set = true;
        } else if (prt_cli_int(&cli, "--order", PRT_BAKE_MIN_ORDER, PRT_BAKE_MAX_ORDER, &order)) {
        } else if (prt_cli_int(&cli, "--samples", 1, PRT_BAKE_MAX_SAMPLES, &samples)) {
        } else if (prt_cli_int(&cli, "--threads", 1, 256, &threads)) {
        } else if (prt_cli_int(&cli, "--seed", 0, INT_MAX, &seed)) {
        } else if (prt_cli_int(&cli, "--subdivide", 0, 4, &subdivide)) {
        } else if (prt_cli_string(&cli, "--compress", &compress_text)) {
        } else if (prt_cli_string(&cli, "--fit", &fit_text)) {
        } else if (prt_cli_double(&cli, "--smoothness", 0, 1e6, &smoothness)) {
        } else if (prt_cli_int(&cli, "--sample-levels", 1, PRT_FIT_MAX_SAMPLE_LEVELS, &sample_levels)) {
        } else if (prt_cli_double(&cli, "--sample-threshold", 1e-6, 10, &sample_threshold)) {
        } else if (prt_cli_double(&cli, "--adaptive", 1e-6, 10, &adaptive)) {
        } else if (prt_cli_int(&cli, "--max-depth", 1, PRT_FIT_MAX_DEPTH, &max_depth)) {
        } else if (prt_cli_double(&cli, "--vertex-budget", 1, 1e6, &vertex_budget)) {
        } else if (prt_cli_flag(&cli, "--half")) {
            half = true;
        } else if (prt_cli_flag(&cli, "--smooth-subdivide")) {
            smooth_subdivide = true;
        } else if (prt_cli_flag(&cli, "--smooth-refine")) {
            smooth_refine = true;
        } else if (prt_cli_flag(&cli, "--moved-samples")) {
            moved_samples = true;
        } else if (prt_cli_positional(&cli, &in_path)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (!in_path)
        return prt_cli_usage_error(&cli, "a SCENE.gltf or SCENE.glb is required");
    if (!out_path)
        return prt_cli_usage_error(&cli, "-o OUT.prt is required");
    uint32_t policies;
    char bad[256];
    if (!prt_parse_policies(policy_text, &policies, bad, sizeof bad))
        return prt_cli_usage_error(&cli, "--policy: unknown policy '%s' (unshadowed, shadowed, "
                                         "interreflected, glossy-interreflected, all)", bad);
    int ck = 0, cp = 0, used = 0;
    bool joint = false;
    if (compress_text) {
        bool ok_text = sscanf(compress_text, "%d,%d%n", &ck, &cp, &used) == 2;
        if (ok_text && !strcmp(compress_text + used, ",joint"))
            joint = true;
        else if (ok_text && compress_text[used])
            ok_text = false;
        if (!ok_text || ck < 1 || cp < 0 || cp > PRT_CPCA_MAX_PCA)
            return prt_cli_usage_error(&cli,
                                       "--compress: '%s' is not K,P or K,P,joint (K >= 1 clusters, P 0..%d basis "
                                       "vectors)",
                                       compress_text, PRT_CPCA_MAX_PCA);
    }
    if (bounces_set && !(policies & (PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED) |
                                     PRT_BAKE_POLICY_BIT(PRT_POLICY_GLOSSY_INTERREFLECTED))))
        prt_warn("bake: --bounces applies to the interreflected policies only");
    int fit = prt_fit_parse(fit_text);
    if (fit < 0)
        return prt_cli_usage_error(&cli, "--fit: unknown fit '%s' (vertex, least-squares)", fit_text);
    if (max_depth && adaptive <= 0)
        prt_warn("bake: --max-depth applies to --adaptive only");
    if (vertex_budget > 0 && adaptive <= 0)
        prt_warn("bake: --vertex-budget applies to --adaptive only");
    if (moved_samples && fit != PRT_FIT_LEAST_SQUARES)
        prt_warn("bake: --moved-samples applies to --fit least-squares only");
    if (smooth_refine && adaptive <= 0)
        prt_warn("bake: --smooth-refine applies to --adaptive only");
    if (smoothness > 0 && fit != PRT_FIT_LEAST_SQUARES)
        prt_warn("bake: --smoothness applies to --fit least-squares only");
    if (sample_levels && fit != PRT_FIT_LEAST_SQUARES)
        prt_warn("bake: --sample-levels applies to --fit least-squares only");
    if (sample_threshold > 0 && fit != PRT_FIT_LEAST_SQUARES)
        prt_warn("bake: --sample-threshold applies to --fit least-squares only");
    else if (sample_threshold > 0 && sample_levels != 2)
        return prt_cli_usage_error(&cli, "--sample-threshold wants --sample-levels 2");

    prt_file f;
    memset(&f, 0, sizeof f);
    prt_error err;
    if (!prt_scene_load_gltf(in_path, &f.scene, &err))
        return prt_report(&err);
    if (smooth_subdivide && subdivide == 0)
        prt_warn("bake: --smooth-subdivide applies to --subdivide L only");
    if (!(smooth_subdivide ? prt_scene_subdivide_smooth(&f.scene, subdivide, &err)
                           : prt_scene_subdivide(&f.scene, subdivide, &err))) {
        prt_file_free(&f);
        return prt_report(&err);
    }
    snprintf(f.source, sizeof f.source, "%s", in_path);

    bar_state bar = {.tty = isatty(STDERR_FILENO) != 0};
    prt_bake_params params = {
        .policies = policies, .bounces = bounces, .order = order, .samples = samples,
        .threads = threads, .seed = (uint32_t)seed, .progress = progress_bar, .progress_user = &bar,
    };
    int count = prt_bake_policy_count(&params);
    prt_transfer transfers[PRT_POLICY_COUNT];
    prt_bake_stats st;
    prt_bake_fit_params fp = {.fit = fit, .smoothness = (float)smoothness, .adaptive = (float)adaptive,
                              .max_depth = max_depth, .vertex_budget = (float)vertex_budget,
                              .sample_levels = sample_levels, .sample_threshold = (float)sample_threshold,
                              .smooth_refine = smooth_refine, .moved_samples = moved_samples};
    prt_bake_fit_stats fst = {0};
    bool ok = prt_bake_fitted(&f.scene, &params, &fp, transfers, &st, &fst, &err);
    if (bar.tty)
        fputc('\n', stderr);
    if (!ok) {
        prt_file_free(&f);
        return prt_report(&err);
    }
    f.transfers = transfers;
    f.transfer_count = (uint32_t)count;
    prt_write_options opt = {.half = half};
    prt_compress_params cparams = {.clusters = (uint32_t)ck, .pca = cp, .joint = joint, .threads = threads};
    ok = (!compress_text || prt_app_compress_file(&f, &cparams, 0, half, &err)) &&
         prt_file_write(out_path, &f, &opt, &err);
    if (ok) {
        /* One summary line: work, speed, Monte Carlo error (diffuse/glossy) per policy. */
        char line[1024];
        int n = snprintf(line, sizeof line,
                         "prt: bake: wrote %s: %u vertices (%u glossy), order %d, %d samples, %.1f M rays in "
                         "%.2f s (%.2f M rays/s, %d threads, stored hits %.0f MiB%s); std. error",
                         out_path, f.scene.vertex_count, st.glossy_vertices, order, samples, st.rays / 1e6,
                         st.seconds, st.rays_per_second / 1e6, st.threads, st.hit_bytes / 1048576.0,
                         st.retraced ? ", over budget: bounces re-traced" : "");
        for (int i = 0; i < count && n > 0 && (size_t)n < sizeof line; i++) {
            const prt_transfer *t = &transfers[i];
            char bb[32] = "";
            if (prt_policy_interreflects(t->policy))
                snprintf(bb, sizeof bb, " (%d bounces)", t->bounces);
            n += snprintf(line + n, sizeof line - n, "%s %s%s %.2g/%.2g", i ? "," : "", prt_policy_name(t->policy),
                          bb, t->diffuse_stderr, t->glossy_stderr);
            if (half && (size_t)n < sizeof line) {
                double mx, rms;
                prt_transfer_half_error(t, &mx, &rms);
                n += snprintf(line + n, sizeof line - n, " (float16 rel. error max %.2g)", mx);
            }
        }
        if (st.buried_points && n > 0 && (size_t)n < sizeof line)
            n += snprintf(line + n, sizeof line - n, "; %u bake points inside closed geometry (%u baked just "
                          "outside, %u filled from neighbours)", st.buried_points, st.buried_moved,
                          st.buried_points - st.buried_moved);
        if ((fit != PRT_FIT_VERTEX || adaptive > 0) && n > 0 && (size_t)n < sizeof line)
            n += snprintf(line + n, sizeof line - n, "; fit %s from %u sample points (%llu traced in all rounds, "
                          "%d CG iterations at most, %.2f s)", prt_fit_name(fit), fst.sample_points,
                          (unsigned long long)fst.traced_points, fst.cg_iterations, fst.fit_seconds);
        if (fp.fit == PRT_FIT_LEAST_SQUARES && sample_threshold > 0 && n > 0 && (size_t)n < sizeof line)
            n += snprintf(line + n, sizeof line - n, "; level-2 samples in %u of %u triangles", fst.dense_triangles,
                          f.scene.triangle_count);
        if (adaptive > 0 && n > 0 && (size_t)n < sizeof line)
            n += snprintf(line + n, sizeof line - n, "; refinement added %u vertices to %u in %d round%s",
                          fst.added_vertices, fst.input_vertices, fst.depth, fst.depth == 1 ? "" : "s");
        if (st.loose_vertices && n > 0 && (size_t)n < sizeof line)
            snprintf(line + n, sizeof line - n, "; %u vertices of no triangle left unbaked", st.loose_vertices);
        fprintf(stderr, "%s\n", line);
    }
    f.transfers = NULL;
    f.transfer_count = 0;
    for (int i = 0; i < count; i++)
        prt_transfer_free(&transfers[i]);
    prt_file_free(&f);
    return ok ? 0 : prt_report(&err);
}
