/* prt bench table: speed against error over the configuration space of PRT
 * (order, bake samples, policy, float32 / float16 storage), against the
 * full (not band-limited) reference path tracer, and what the reference
 * itself needs to reach the same error.
 *
 * Per (order, samples) one bake of all three policies (interreflected with
 * one bounce; the policies share their rays, so the bake time is that of the
 * combined bake). Per row: frame time (median GPU ms of F frames, compute +
 * raster, timestamp queries), transfer bytes per vertex, and the relative
 * RMSE over the object (alpha-covered pixels) against a high-spp reference
 * (cached as DIR/ref_POLICY.exr; delete them when the model, map or size
 * changes: the cache key is in their name).
 *
 * The reference is itself noisy: with M spp its squared error adds s^2 / M per
 * pixel channel. A second, progressive reference run (other seed) measures
 * the noise: at n spp its squared difference from the cached one is
 * sum s^2 (1 / n + 1 / M). Errors in the table are corrected for the cached
 * reference's noise (sum s^2 / M subtracted from the squared sums), and the
 * progressive run gives the reference's error against time, from which the
 * time to reach each row's error is interpolated (log-log; beyond the
 * measured range extrapolated with error ~ time^-1/2, marked "extrap").
 *
 * Compressed rows: at the largest sample count, each policy's transfer is
 * also compressed by clustered PCA (prt compress: diffuse vectors and any
 * glossy matrices, K clusters x P basis vectors for every K and P asked
 * for) and rendered like the others: error against the same reference,
 * frame time and bytes per vertex, to pick K and P from. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "app/bench/bench.h"
#include "app/cli.h"
#include "bake/bake.h"
#include "compress/compress.h"
#include "core/fileio.h"
#include "core/timer.h"
#include "gpu/gpu.h"
#include "image/compare.h"
#include "image/envmap.h"
#include "image/image.h"
#include "prtfile/prtfile.h"
#include "reference/reference.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "sh/sh.h"

static const char usage[] =
    "usage: prt bench table [--quick] [--out DIR] [--model GLTF] [--env ENV]\n"
    "                       [--size W] [--ref-spp M] [--frames F] [--device N|NAME]\n"
    "\n"
    "Speed against error: for orders 2..6, bake samples 64..4096, each policy and\n"
    "float32 / float16 storage: bake time, GPU frame time, bytes per vertex, relative\n"
    "RMSE against the full reference (no SH) over the object, and the time the\n"
    "reference path tracer needs to reach the same error. Writes DIR/bench.csv and\n"
    "DIR/bench.md (default DIR: bench-out), the reference's error against its time\n"
    "in DIR/ref_curve.csv, and caches the references there.\n"
    "\n"
    "  --quick     orders 2 and 4, samples 64 and 1024, 64 x 64, M = 512 (~2 min)\n"
    "  --model     default ../shared/assets/models/newell-teapot/teapot.glb\n"
    "  --env       default ../shared/assets/env/polyhaven-1k/studio_small_03_1k.hdr\n"
    "  --size W    W x W pixels (default 128)\n"
    "  --ref-spp M samples per pixel of the reference (default 4096)\n"
    "  --frames F  frames per timing median (default 10)\n"
    "  --clusters K[,K...]  compressed rows' clusters (default 16,64; --quick 16)\n"
    "  --pca P[,P...]       compressed rows' basis vectors (default 2,4,8; --quick 4)\n"
    "                       (rows at the largest sample count; --clusters 0: none)\n";

#define MAX_CHECKPOINTS 32

typedef struct table_opts {
    const char *model, *env, *out, *device;
    int size, ref_spp, prog_spp, frames;
    int orders[8], n_orders;
    int samples[8], n_samples;
    int clusters[8], n_clusters, pca[8], n_pca; /* compressed rows */
} table_opts;

/* The reference's error against its own time, for one policy. */
typedef struct ref_curve {
    prt_image ref;          /* M spp, cached */
    double noise_ss;        /* estimated sum s^2 / M over the compared pixels */
    double rel_noise;       /* sqrt(noise_ss / sum |ref|^2) */
    int n;
    double t[MAX_CHECKPOINTS], e[MAX_CHECKPOINTS];
    int spp[MAX_CHECKPOINTS];
} ref_curve;

typedef struct prog_state {
    ref_curve *c;
    double t0, overhead;
    int next_spp;
    double ss_at16;         /* raw sum |p - ref|^2 at the 16 spp checkpoint */
    double ss[MAX_CHECKPOINTS], sref[MAX_CHECKPOINTS];
    bool failed;
    prt_error err;
} prog_state;

static bool on_prog_pass(void *user, const prt_image *img, int spp_done)
{
    prog_state *ps = user;
    if (spp_done < ps->next_spp || ps->c->n >= MAX_CHECKPOINTS)
        return true;
    double t = prt_now_seconds() - ps->t0 - ps->overhead;
    double c0 = prt_now_seconds();
    prt_compare_result r;
    if (!prt_image_compare(img, &ps->c->ref, "progressive", "reference", &r, &ps->err)) {
        ps->failed = true;
        return false;
    }
    int k = ps->c->n++;
    ps->c->t[k] = t;
    ps->c->spp[k] = spp_done;
    ps->ss[k] = r.sum_sq_diff;
    ps->sref[k] = r.sum_sq_ref;
    while (ps->next_spp <= spp_done)
        ps->next_spp *= 2;
    ps->overhead += prt_now_seconds() - c0;
    return true;
}

static bool make_dir(const char *dir, prt_error *err)
{
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return prt_fail(err, "%s: cannot create directory: %s", dir, strerror(errno));
    return true;
}

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* The cached high-spp reference for a policy, and the progressive curve. */
static bool reference_curve(const table_opts *o, const prt_scene *scene, const prt_image *env,
                            const prt_camera *cam, prt_policy policy, ref_curve *c, prt_error *err)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/ref_%s_%s_%s_%d_%d.exr", o->out, base_name(o->model), base_name(o->env),
             prt_policy_name(policy), o->size, o->ref_spp);
    prt_reference *ref = NULL;
    prt_reference_params p = {.policy = policy, .bounces = policy == PRT_POLICY_INTERREFLECTED ? 1 : 0};
    if (!prt_reference_create(&ref, scene, env, &p, err))
        return false;
    bool ok = true;
    if (prt_file_exists(path)) {
        ok = prt_image_read(path, 4, &c->ref, err);
        if (ok && (c->ref.width != o->size || c->ref.height != o->size || c->ref.channels != 4))
            ok = prt_fail(err, "%s: not a %d x %d RGBA reference: delete it", path, o->size, o->size);
    } else {
        fprintf(stderr, "prt: bench table: reference %s, %d spp ...\n", prt_policy_name(policy), o->ref_spp);
        double t0 = prt_now_seconds();
        prt_reference_render_params rp = {.spp = o->ref_spp, .seed = 1, .pixel_centers = true};
        ok = prt_reference_render(ref, cam, &rp, &c->ref, err) && prt_image_write(path, &c->ref, err);
        fprintf(stderr, "prt: bench table: ... %.1f s\n", prt_now_seconds() - t0);
    }
    if (ok) {
        prog_state ps = {.c = c, .next_spp = 1};
        prt_reference_render_params rp = {.spp = o->prog_spp, .pass_spp = 1, .seed = 2, .pixel_centers = true,
                                          .on_pass = on_prog_pass, .user = &ps};
        prt_image img = {0};
        c->n = 0;
        ps.t0 = prt_now_seconds();
        ok = prt_reference_render(ref, cam, &rp, &img, err);
        prt_image_free(&img);
        if (ps.failed)
            ok = prt_fail(err, "%s", ps.err.message);
        if (ok && c->n < 2)
            ok = prt_fail(err, "bench table: too few progressive checkpoints");
        if (ok) {
            /* sum s^2 from the 16 spp checkpoint (or the last before it): far
             * from both 1 spp outliers and the M spp floor. */
            int k16 = 0;
            while (k16 + 1 < c->n && c->spp[k16 + 1] <= 16)
                k16++;
            double n = c->spp[k16], m = o->ref_spp;
            double sigma_ss = ps.ss[k16] / (1 / n + 1 / m);
            c->noise_ss = sigma_ss / m;
            c->rel_noise = sqrt(c->noise_ss / ps.sref[k16]);
            for (int k = 0; k < c->n; k++)
                c->e[k] = sqrt(fmax(ps.ss[k] - c->noise_ss, 0) / ps.sref[k]);
        }
    }
    prt_reference_destroy(&ref);
    return ok;
}

/* Time the reference needs for error e; note says how it was found. */
static double time_for_error(const ref_curve *c, double e, const char **note)
{
    if (!(e > 0)) {
        *note = "none";
        return NAN;
    }
    if (e >= c->e[0]) {
        *note = "extrap";
        return c->t[0] * (c->e[0] / e) * (c->e[0] / e);
    }
    for (int k = 0; k + 1 < c->n; k++) {
        if (e <= c->e[k] && e >= c->e[k + 1] && c->e[k + 1] > 0) {
            double f = log(c->e[k] / e) / log(c->e[k] / c->e[k + 1]);
            *note = "interp";
            return exp(log(c->t[k]) + f * (log(c->t[k + 1]) - log(c->t[k])));
        }
    }
    int k = c->n - 1;
    *note = "extrap";
    return c->t[k] * (c->e[k] / e) * (c->e[k] / e);
}

/* "a,b,c" into v (at most 8 values in lo..hi). */
static bool parse_list(const char *text, int lo, int hi, int *v, int *n)
{
    *n = 0;
    const char *c = text;
    while (*c) {
        char *end;
        long x = strtol(c, &end, 10);
        if (end == c || x < lo || x > hi || *n == 8)
            return false;
        v[(*n)++] = (int)x;
        c = end;
        if (*c == ',')
            c++;
        else if (*c)
            return false;
    }
    return *n > 0;
}

static double transfer_bytes_per_vertex(const prt_transfer *t, bool half)
{
    double n2 = (double)t->order * t->order, elem = half ? 2 : 4;
    double floats = (double)t->vertex_count * t->channels * n2 + (double)t->glossy_count * t->channels * n2 * n2;
    double bytes = floats * elem + (t->glossy_count ? 4.0 * t->vertex_count : 0);
    return bytes / t->vertex_count;
}

typedef struct row_result {
    double frame_ms, compute_ms, raster_ms, rel, rel_raw;
} row_result;

/* One line of the table, kept for the markdown summary. */
typedef struct table_row {
    int policy, order, samples, half;
    int K, P;               /* > 0: compressed (clustered PCA) */
    double compress_s;
    double bake_s, bpv, tref;
    bool extrap;
    row_result r;
} table_row;

static void write_markdown(FILE *md, const table_row *rows, int n, int max_samples)
{
    fprintf(md, "Summary at S = %d bake samples (float16: error and size of the same bake stored as "
                "half):\n\n", max_samples);
    fprintf(md, "| policy | order | rel. RMSE f32 | rel. RMSE f16 | frame ms | B/vertex f32 / f16 | bake s | "
                "reference time to same error |\n|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < n; i++) {
        const table_row *a = &rows[i];
        if (a->samples != max_samples || a->half || a->K)
            continue;
        const table_row *h = i + 1 < n && rows[i + 1].half ? &rows[i + 1] : a;
        fprintf(md, "| %s | %d | %.4f | %.4f | %.3f | %.0f / %.0f | %.2f | %.3g s%s |\n",
                prt_policy_name((prt_policy)a->policy), a->order, a->r.rel, h->r.rel, a->r.frame_ms, a->bpv,
                h->bpv, a->bake_s, a->tref, a->extrap ? " (extrap.)" : "");
    }
    bool any = false;
    for (int i = 0; i < n; i++)
        any |= rows[i].K > 0;
    if (any) {
        fprintf(md, "\nCompressed (clustered PCA of the S = %d bake, float32; error against the same "
                    "reference):\n\n| policy | order | K | P | rel. RMSE | uncompressed | frame ms | uncompressed | "
                    "B/vertex | uncompressed | compress s |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
                max_samples);
        for (int i = 0; i < n; i++) {
            const table_row *a = &rows[i], *d = NULL;
            if (!a->K)
                continue;
            for (int j = 0; j < n; j++)
                if (!rows[j].K && !rows[j].half && rows[j].policy == a->policy && rows[j].order == a->order &&
                    rows[j].samples == a->samples)
                    d = &rows[j];
            if (!d)
                d = a;
            fprintf(md, "| %s | %d | %d | %d | %.4f | %.4f | %.3f | %.3f | %.0f | %.0f | %.2f |\n",
                    prt_policy_name((prt_policy)a->policy), a->order, a->K, a->P, a->r.rel, d->r.rel, a->r.frame_ms,
                    d->r.frame_ms, a->bpv, d->bpv, a->compress_s);
        }
    }
    fprintf(md, "\nAll rows:\n\n| policy | order | samples | storage | bake s | frame ms | B/vertex | rel. RMSE | "
                "reference time to same error |\n|---|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < n; i++) {
        const table_row *a = &rows[i];
        if (a->K) {
            fprintf(md, "| %s | %d | %d | cpca K %d P %d | %.2f | %.3f | %.0f | %.4f | %.3g s%s |\n",
                    prt_policy_name((prt_policy)a->policy), a->order, a->samples, a->K, a->P, a->bake_s,
                    a->r.frame_ms, a->bpv, a->r.rel, a->tref, a->extrap ? " (extrap.)" : "");
            continue;
        }
        fprintf(md, "| %s | %d | %d | %s | %.2f | %.3f | %.0f | %.4f | %.3g s%s |\n",
                prt_policy_name((prt_policy)a->policy), a->order, a->samples, a->half ? "float16" : "float32",
                a->bake_s, a->r.frame_ms, a->bpv, a->r.rel, a->tref, a->extrap ? " (extrap.)" : "");
    }
}

static bool render_row(prt_gpu *gpu, const prt_file *f, prt_policy policy, const prt_image *env,
                       const double *coeffs, const table_opts *o, const ref_curve *c, row_result *res,
                       prt_camera *cam_out, prt_error *err);

/* One compressed row: policy's transfer of f compressed at K, P (diffuse
 * and glossy), rendered, then back to uncompressed (its dense arrays stay
 * throughout; the renderer takes the compressed forms while they exist). */
static bool compressed_row(prt_gpu *gpu, prt_file *f, prt_policy policy, const prt_image *env,
                           const double *coeffs, const table_opts *o, const ref_curve *c, int K, int P,
                           table_row *row, prt_error *err)
{
    prt_transfer *t = NULL;
    for (uint32_t k = 0; k < f->transfer_count; k++)
        if (f->transfers[k].policy == policy)
            t = &f->transfers[k];
    if (!t)
        return prt_fail(err, "bench table: no %s transfer", prt_policy_name(policy));
    prt_compress_params cp = {.clusters = (uint32_t)K, .pca = P, .diffuse = true};
    prt_compress_stats cs;
    memset(row, 0, sizeof *row);
    bool ok = prt_compress_transfer(t, &cp, &cs, err) &&
              render_row(gpu, f, policy, env, coeffs, o, c, &row->r, NULL, err);
    if (ok) {
        double n2 = (double)t->order * t->order;
        double glossy = t->glossy_cpca ? (double)prt_cpca_bytes(t->glossy_cpca, 4)
                                       : 4.0 * t->glossy_count * t->channels * n2 * n2;
        row->bpv = ((double)prt_cpca_bytes(t->diffuse_cpca, 4) + glossy +
                    (t->glossy_count ? 4.0 * t->vertex_count : 0)) / t->vertex_count;
        row->policy = policy;
        row->K = (int)t->diffuse_cpca->clusters;
        row->P = (int)t->diffuse_cpca->pca;
        row->compress_s = cs.seconds;
    }
    prt_cpca_destroy(&t->diffuse_cpca);
    prt_cpca_destroy(&t->glossy_cpca);
    return ok;
}

static bool render_row(prt_gpu *gpu, const prt_file *f, prt_policy policy, const prt_image *env,
                       const double *coeffs, const table_opts *o, const ref_curve *c, row_result *res,
                       prt_camera *cam_out, prt_error *err)
{
    prt_renderer r = {0};
    prt_offscreen off = {0};
    prt_image img = {0};
    prt_render_params rp = {.policy = policy, .timestamps = true};
    bool ok = prt_renderer_create(&r, gpu, f, &rp, err) && prt_renderer_set_env_map(&r, env, err) &&
              prt_offscreen_create(&r, (uint32_t)o->size, (uint32_t)o->size, &off, err);
    double comp[64], rast[64], tot[64];
    int frames = o->frames > 64 ? 64 : o->frames;
    prt_render_view view;
    if (ok) {
        prt_render_view_default(&r, o->size, o->size, &view);
        view.env_coeffs = coeffs;
        if (cam_out)
            *cam_out = view.camera;
    }
    for (int k = 0; ok && k < frames; k++) {
        prt_image_free(&img);
        ok = prt_offscreen_render(&r, &off, &view, &img, err) &&
             prt_renderer_timings(&r, &comp[k], &rast[k], err);
        tot[k] = comp[k] + rast[k];
    }
    if (ok) {
        res->frame_ms = prt_median(tot, frames);
        res->compute_ms = prt_median(comp, frames);
        res->raster_ms = prt_median(rast, frames);
        if (c) {
            prt_compare_result cr;
            ok = prt_image_compare(&img, &c->ref, "prt", "reference", &cr, err);
            if (ok) {
                res->rel_raw = cr.rel_rmse;
                res->rel = sqrt(fmax(cr.sum_sq_diff - c->noise_ss, 0) / cr.sum_sq_ref);
            }
        }
    }
    prt_image_free(&img);
    prt_offscreen_destroy(&r, &off);
    prt_renderer_destroy(&r);
    return ok;
}

int prt_bench_table(int argc, char **argv)
{
    table_opts o = {
        .model = "../shared/assets/models/newell-teapot/teapot.glb",
        .env = "../shared/assets/env/polyhaven-1k/studio_small_03_1k.hdr",
        .out = "bench-out", .size = 128, .ref_spp = 4096, .frames = 10,
        .orders = {2, 3, 4, 5, 6}, .n_orders = 5,
        .samples = {64, 256, 1024, 4096}, .n_samples = 4,
        .clusters = {16, 64}, .n_clusters = 2, .pca = {2, 4, 8}, .n_pca = 3,
    };
    const char *clusters_text = NULL, *pca_text = NULL;
    bool quick = false;
    int size = 0, ref_spp = 0;
    prt_cli cli = prt_cli_begin("bench table", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_flag(&cli, "--quick")) {
            quick = true;
        } else if (prt_cli_string(&cli, "--out", &o.out)) {
        } else if (prt_cli_string(&cli, "--model", &o.model)) {
        } else if (prt_cli_string(&cli, "--env", &o.env)) {
        } else if (prt_cli_string(&cli, "--device", &o.device)) {
        } else if (prt_cli_int(&cli, "--size", 8, 4096, &size)) {
        } else if (prt_cli_int(&cli, "--ref-spp", 16, 1 << 20, &ref_spp)) {
        } else if (prt_cli_int(&cli, "--frames", 1, 64, &o.frames)) {
        } else if (prt_cli_string(&cli, "--clusters", &clusters_text)) {
        } else if (prt_cli_string(&cli, "--pca", &pca_text)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (quick) {
        o.size = 64;
        o.ref_spp = 512;
        o.orders[0] = 2, o.orders[1] = 4, o.n_orders = 2;
        o.samples[0] = 64, o.samples[1] = 1024, o.n_samples = 2;
        o.frames = 5;
        o.clusters[0] = 16, o.n_clusters = 1;
        o.pca[0] = 4, o.n_pca = 1;
    }
    if ((clusters_text && !parse_list(clusters_text, 0, 1 << 24, o.clusters, &o.n_clusters)) ||
        (pca_text && !parse_list(pca_text, 0, PRT_CPCA_MAX_PCA, o.pca, &o.n_pca)))
        return prt_cli_usage_error(&cli, "--clusters / --pca: comma lists of at most 8 counts (P at most %d)",
                                   PRT_CPCA_MAX_PCA);
    if (o.n_clusters == 1 && o.clusters[0] == 0) /* --clusters 0: no compressed rows */
        o.n_clusters = 0;
    if (size)
        o.size = size;
    if (ref_spp)
        o.ref_spp = ref_spp;
    o.prog_spp = o.ref_spp / 4; /* the curve stays well above the cached reference's noise */

    prt_error err;
    prt_file f = {0};
    prt_image env = {0};
    prt_gpu gpu = {0};
    ref_curve curves[3];
    memset(curves, 0, sizeof curves);
    FILE *csv = NULL, *md = NULL;
    table_row *rows = NULL;
    int status = 1;
    char path[4096], tmp_prt[4096];
    prt_gpu_params gp = {.device = o.device};
    if (!make_dir(o.out, &err) || !prt_scene_load_gltf(o.model, &f.scene, &err) ||
        !prt_envmap_load(o.env, &env, &err) || !prt_gpu_create(&gpu, &gp, &err)) {
        prt_report(&err);
        goto done;
    }
    printf("prt bench table: %s (%u vertices) under %s, %d x %d, device %s\n", o.model, f.scene.vertex_count,
           o.env, o.size, o.size, gpu.props.deviceName);
    printf("reference: %d spp (progressive to %d spp for its time against error), %ld CPU threads\n",
           o.ref_spp, o.prog_spp, sysconf(_SC_NPROCESSORS_ONLN));

    /* The camera of `prt render` without flags, from a throwaway order-1 bake. */
    prt_camera cam;
    {
        prt_transfer t1;
        prt_bake_params bp = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_UNSHADOWED), .order = 1, .samples = 1};
        if (!prt_bake(&f.scene, &bp, &t1, NULL, &err)) {
            prt_report(&err);
            goto done;
        }
        f.transfers = &t1;
        f.transfer_count = 1;
        double c1[3] = {0};
        row_result rr;
        table_opts o1 = o;
        o1.frames = 1;
        bool ok = render_row(&gpu, &f, PRT_POLICY_UNSHADOWED, &env, c1, &o1, NULL, &rr, &cam, &err);
        prt_transfer_free(&t1);
        f.transfers = NULL;
        f.transfer_count = 0;
        if (!ok) {
            prt_report(&err);
            goto done;
        }
    }
    for (int p = 0; p < 3; p++) {
        if (!reference_curve(&o, &f.scene, &env, &cam, (prt_policy)p, &curves[p], &err)) {
            prt_report(&err);
            goto done;
        }
        printf("reference %-14s noise of the cached one %.4f; progressive:", prt_policy_name((prt_policy)p),
               curves[p].rel_noise);
        for (int k = 0; k < curves[p].n; k++)
            printf(" %d spp %.3f s %.4f;", curves[p].spp[k], curves[p].t[k], curves[p].e[k]);
        printf("\n");
    }

    snprintf(path, sizeof path, "%s/bench.csv", o.out);
    csv = fopen(path, "w");
    snprintf(path, sizeof path, "%s/bench.md", o.out);
    md = fopen(path, "w");
    snprintf(tmp_prt, sizeof tmp_prt, "%s/bench_tmp.prt", o.out);
    if (!csv || !md) {
        fprintf(stderr, "prt: %s: cannot write: %s\n", path, strerror(errno));
        goto done;
    }
    fprintf(csv, "model,env,size,policy,order,samples,storage,bake_s,frame_ms,compute_ms,raster_ms,"
                 "bytes_per_vertex,rel_rmse,rel_rmse_raw,ref_time_s,ref_time_note\n");
    fprintf(md, "Model `%s` (%u vertices) under `%s`, %d x %d pixels, GPU: %s. Reference: %d spp "
                "(error of PRT corrected for its noise). Bake: all three policies in one bake "
                "(shared rays; interreflected = 1 bounce).\n\n",
            base_name(o.model), f.scene.vertex_count, base_name(o.env), o.size, o.size, gpu.props.deviceName,
            o.ref_spp);
    int n_rows = 0;
    rows = calloc((size_t)o.n_orders * o.n_samples * 6 + (size_t)o.n_orders * 3 * o.n_clusters * o.n_pca + 1,
                  sizeof *rows);
    if (!rows) {
        fprintf(stderr, "prt: bench table: out of memory\n");
        goto done;
    }
    printf("%-14s %5s %7s %7s %8s %9s %9s %9s %12s\n", "policy", "order", "samples", "storage", "bake s",
           "frame ms", "B/vertex", "rel RMSE", "ref time s");

    for (int oi = 0; oi < o.n_orders; oi++) {
        int order = o.orders[oi];
        double coeffs[3 * PRT_SH_MAX_ORDER * PRT_SH_MAX_ORDER];
        prt_sh_project_latlong(&env, order, coeffs);
        for (int si = 0; si < o.n_samples; si++) {
            prt_transfer transfers[PRT_POLICY_COUNT];
            prt_bake_params bp = {.policies = PRT_BAKE_ALL_POLICIES, .bounces = 1, .order = order,
                                  .samples = o.samples[si]};
            prt_bake_stats st;
            if (!prt_bake(&f.scene, &bp, transfers, &st, &err)) {
                prt_report(&err);
                goto done;
            }
            f.transfers = transfers;
            f.transfer_count = 3;
            prt_file half = {0};
            prt_write_options wo = {.half = true};
            bool ok = prt_file_write(tmp_prt, &f, &wo, &err) && prt_file_read(tmp_prt, &half, &err);
            unlink(tmp_prt);
            for (int p = 0; ok && p < 3; p++) {
                for (int h = 0; ok && h < 2; h++) {
                    row_result rr;
                    const prt_file *src = h ? &half : &f;
                    ok = render_row(&gpu, src, (prt_policy)p, &env, coeffs, &o, &curves[p], &rr, NULL, &err);
                    if (!ok)
                        break;
                    const char *note;
                    double tref = time_for_error(&curves[p], rr.rel, &note);
                    double bpv = transfer_bytes_per_vertex(&transfers[p], h);
                    const char *pol = prt_policy_name((prt_policy)p), *stor = h ? "float16" : "float32";
                    fprintf(csv, "%s,%s,%d,%s,%d,%d,%s,%.3f,%.4f,%.4f,%.4f,%.1f,%.6f,%.6f,%.4g,%s\n",
                            base_name(o.model), base_name(o.env), o.size, pol, order, o.samples[si], stor,
                            st.seconds, rr.frame_ms, rr.compute_ms, rr.raster_ms, bpv, rr.rel, rr.rel_raw,
                            tref, note);
                    rows[n_rows++] = (table_row){.policy = p, .order = order, .samples = o.samples[si], .half = h,
                                                 .bake_s = st.seconds, .bpv = bpv, .tref = tref,
                                                 .extrap = strcmp(note, "interp") != 0, .r = rr};
                    printf("%-14s %5d %7d %7s %8.2f %9.3f %9.0f %9.4f %10.3g %s\n", pol, order, o.samples[si],
                           stor, st.seconds, rr.frame_ms, bpv, rr.rel, tref, note);
                    fflush(stdout);
                }
                for (int ki = 0; ok && si == o.n_samples - 1 && ki < o.n_clusters; ki++)
                    for (int pi = 0; ok && pi < o.n_pca; pi++) {
                        ok = compressed_row(&gpu, &f, (prt_policy)p, &env, coeffs, &o, &curves[p], o.clusters[ki],
                                            o.pca[pi], &rows[n_rows], &err);
                        if (!ok)
                            break;
                        table_row *a = &rows[n_rows++];
                        a->order = order;
                        a->samples = o.samples[si];
                        a->bake_s = st.seconds;
                        const char *note;
                        a->tref = time_for_error(&curves[p], a->r.rel, &note);
                        a->extrap = strcmp(note, "interp") != 0;
                        char stor[32];
                        snprintf(stor, sizeof stor, "cpca-K%d-P%d", a->K, a->P);
                        const char *pol = prt_policy_name((prt_policy)p);
                        fprintf(csv, "%s,%s,%d,%s,%d,%d,%s,%.3f,%.4f,%.4f,%.4f,%.1f,%.6f,%.6f,%.4g,%s\n",
                                base_name(o.model), base_name(o.env), o.size, pol, order, o.samples[si], stor,
                                st.seconds, a->r.frame_ms, a->r.compute_ms, a->r.raster_ms, a->bpv, a->r.rel,
                                a->r.rel_raw, a->tref, note);
                        printf("%-14s %5d %7d %7s %8.2f %9.3f %9.0f %9.4f %10.3g %s (compressed in %.2f s)\n", pol,
                               order, o.samples[si], stor, st.seconds, a->r.frame_ms, a->bpv, a->r.rel, a->tref,
                               note, a->compress_s);
                        fflush(stdout);
                    }
            }
            prt_file_free(&half);
            for (int p = 0; p < 3; p++)
                prt_transfer_free(&transfers[p]);
            f.transfers = NULL;
            f.transfer_count = 0;
            if (!ok) {
                prt_report(&err);
                goto done;
            }
        }
    }
    write_markdown(md, rows, n_rows, o.samples[o.n_samples - 1]);
    free(rows);
    rows = NULL;
    snprintf(path, sizeof path, "%s/ref_curve.csv", o.out);
    FILE *rc = fopen(path, "w");
    if (rc) {
        fprintf(rc, "policy,spp,seconds,rel_rmse\n");
        for (int p = 0; p < 3; p++)
            for (int k = 0; k < curves[p].n; k++)
                fprintf(rc, "%s,%d,%.5f,%.6f\n", prt_policy_name((prt_policy)p), curves[p].spp[k], curves[p].t[k],
                        curves[p].e[k]);
    }
    if (!rc || fclose(rc) != 0) {
        fprintf(stderr, "prt: %s: cannot write\n", path);
        goto done;
    }
    fprintf(md, "\nReference path tracer (progressive, this machine): ");
    for (int p = 0; p < 3; p++) {
        const ref_curve *c = &curves[p];
        fprintf(md, "%s%s %d spp in %.2f s -> %.4f", p ? "; " : "", prt_policy_name((prt_policy)p),
                c->spp[c->n - 1], c->t[c->n - 1], c->e[c->n - 1]);
    }
    fprintf(md, ".\n");
    status = 0;
    printf("wrote %s/bench.csv, %s/bench.md\n", o.out, o.out);
done:
    free(rows);
    if (csv && fclose(csv) != 0)
        status = 1;
    if (md && fclose(md) != 0)
        status = 1;
    for (int p = 0; p < 3; p++)
        prt_image_free(&curves[p].ref);
    prt_file_free(&f);
    prt_image_free(&env);
    prt_gpu_destroy(&gpu);
    return status;
}
