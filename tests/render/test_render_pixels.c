/* Every shaded pixel against a CPU evaluation of the shading model
 * (CONVENTIONS.md) from the renderer's own per-vertex relight outputs:
 *   rho_d sum_k b_k d_k + k_s sum_lm f_l (sum_k b_k c_k,lm) Y_lm(R),
 *   R = 2 (n.v) n - v, n = +-normalize(sum_k b_k n_k),
 * b the barycentrics where the pixel centre's camera ray (prt_camera_ray)
 * meets the nearest triangle, found here by brute force in double.
 *
 * The scene is an open, double-sided, glossy sphere (the cap z > 0.35 cut
 * away) with random transfer (every other vertex glossy, so c jumps from
 * vertex to vertex), seen from above at an angle under a random light with
 * the object rotated: the outside shows front faces, the inside back faces
 * (drawn: culling off; their flipped normal leaves R unchanged). This
 * checks what the images cannot show by formula: the deferred glossy
 * pass's triangle, barycentrics and material per pixel, and the diffuse
 * pass beside it. Orders 3 and 5.
 *
 * Metric: per channel |GPU - CPU| over the sum of the absolute values of
 * the terms (rho_d b_k |d_k| and every |k_s b_k f_l Y_j c_k,j|: with random
 * signed transfer the sums cancel, and float rounding is relative to the
 * terms, not to the result), over pixels whose hit lies at least 0.02
 * (barycentric) inside its triangle (nearer an edge, float and double may
 * pick the neighbour; its values agree there anyway, continuity is not
 * what is tested). Threshold 1e-3: the rasteriser interpolates the
 * diffuse exit from vertex positions snapped to its 1/256-pixel grid
 * (subPixelPrecisionBits = 8), which moves the weights by up to ~1e-3 on
 * these ~5-pixel triangles while corner values differ by about the terms'
 * size; the rest is float (measured worst: 1.4e-4; a wrong normal, triangle
 * or material is off by O(1)). At least half the covered pixels must be compared, >100 of each
 * face, and coverage may differ from the CPU's in at most 5% of them.
 * Once more at order 5 with the relight split into many small chunks. */
#include "gpu/gpu_test.h"
#include "core/rotation.h"
#include "sh/sh.h"

static void open_top(prt_file *f, float zcut)
{
    prt_scene *s = &f->scene;
    uint32_t kept = 0;
    for (uint32_t t = 0; t < s->triangle_count; t++) {
        const uint32_t *tri = &s->indices[3 * t];
        bool cut = true;
        for (int k = 0; k < 3; k++)
            cut = cut && s->positions[3 * tri[k] + 2] > zcut;
        if (!cut)
            memmove(&s->indices[3 * kept++], tri, 3 * sizeof *tri);
    }
    s->triangle_count = kept;
    s->materials[0].double_sided = true;
}

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* Nearest hit of o + t d (t > 0) over the mesh; false if none. */
static bool intersect(const prt_scene *s, const double o[3], const double d[3], uint32_t *hit_tri, double b[3],
                      bool *front)
{
    double best = INFINITY;
    for (uint32_t t = 0; t < s->triangle_count; t++) {
        const uint32_t *tri = &s->indices[3 * t];
        double p0[3], e1[3], e2[3], pv[3], tv[3], qv[3];
        for (int k = 0; k < 3; k++) {
            p0[k] = s->positions[3 * tri[0] + k];
            e1[k] = s->positions[3 * tri[1] + k] - p0[k];
            e2[k] = s->positions[3 * tri[2] + k] - p0[k];
            tv[k] = o[k] - p0[k];
        }
        cross3(d, e2, pv);
        double det = dot3(e1, pv);
        if (fabs(det) < 1e-14)
            continue;
        double u = dot3(tv, pv) / det;
        cross3(tv, e1, qv);
        double v = dot3(d, qv) / det, dist = dot3(e2, qv) / det;
        if (u < 0 || v < 0 || u + v > 1 || dist <= 0 || dist >= best)
            continue;
        best = dist;
        *hit_tri = t;
        b[0] = 1 - u - v, b[1] = u, b[2] = v;
        double gn[3];
        cross3(e1, e2, gn);
        *front = dot3(gn, d) < 0; /* counter-clockwise towards the eye */
    }
    return best < INFINITY;
}

static void run(prt_gpu *gpu, int order, uint64_t max_binding)
{
    prt_file f;
    prt_test_sphere_params sp = {.order = order, .channels = 1, .nlat = 24, .nlon = 48,
                                 .glossy = PRT_TEST_GLOSSY_RANDOM, .rho_d = 0.5f, .k_s = 0.7f,
                                 .phong_s = 8, .random_diffuse = true};
    prt_test_sphere(&f, &sp);
    open_top(&f, 0.35f);
    const prt_scene *s = &f.scene;
    int nc = order * order, W = 96, H = 80;
    prt_error err;
    prt_renderer r;
    prt_render_params rp = {.max_binding_bytes = max_binding};
    if (!prt_renderer_create(&r, gpu, &f, &rp, &err)) {
        CHECK(false, "order %d: create: %s", order, err.message);
        prt_test_file_free(&f);
        return;
    }
    prt_render_view view;
    prt_render_view_default(&r, W, H, &view);
    const double eye[3] = {0.9, -1.6, 2.6}, target[3] = {0, 0, -0.1};
    for (int k = 0; k < 3; k++) {
        view.camera.pos[k] = eye[k];
        view.camera.target[k] = target[k];
    }
    prt_camera_update(&view.camera);
    const double axis[3] = {0.3, 1, 0.2};
    prt_rot_axis_angle(axis, 25, view.object_rotation);
    double coeffs[3 * PRT_GPU_MAX_COEFFS] = {0};
    uint32_t state = 99u + (uint32_t)order;
    for (int i = 0; i < 3 * nc; i++)
        coeffs[i] = (i < 3 ? 2.0 : 0.6) * prt_test_randf(&state) + (i < 3 ? 2.5 : 0.0);
    view.env_coeffs = coeffs;

    prt_offscreen off;
    prt_image img = {0};
    float *dif = malloc(16ull * s->vertex_count);
    float *gl = malloc(sizeof(float) * 3 * nc * (f.transfers[0].glossy_count + 1));
    bool ok = dif && gl && prt_offscreen_create(&r, (uint32_t)W, (uint32_t)H, &off, &err);
    if (ok) {
        ok = prt_offscreen_render(&r, &off, &view, &img, &err) && prt_renderer_read_relight(&r, dif, gl, &err);
        prt_offscreen_destroy(&r, &off);
    }
    CHECK(ok, "order %d: render: %s", order, ok ? "" : err.message);

    double f_l[PRT_GPU_MAX_ORDER];
    prt_sh_kernel_phong(order, s->materials[0].phong_s, f_l);
    const double *ro = view.object_rotation;
    double c[3], o[3], rel[3];
    for (int k = 0; k < 3; k++) {
        c[k] = 0.5 * ((double)s->bounds_min[k] + s->bounds_max[k]);
        rel[k] = view.camera.pos[k] - c[k];
    }
    for (int k = 0; k < 3; k++) /* eye in object space: R^T (pos - c) + c */
        o[k] = ro[k] * rel[0] + ro[3 + k] * rel[1] + ro[6 + k] * rel[2] + c[k];
    long covered = 0, compared = 0, coverage_diff = 0, back = 0, bad = 0;
    double worst = 0;
    for (int y = 0; ok && y < H; y++)
        for (int x = 0; x < W; x++) {
            double dw[3], d[3], b[3];
            prt_camera_ray(&view.camera, x + 0.5, y + 0.5, dw);
            for (int k = 0; k < 3; k++)
                d[k] = ro[k] * dw[0] + ro[3 + k] * dw[1] + ro[6 + k] * dw[2];
            uint32_t t = 0;
            bool front = true, hit = intersect(s, o, d, &t, b, &front);
            const float *px = prt_image_pixel(&img, x, y);
            if (!hit) {
                coverage_diff += px[3] != 0.0f;
                continue;
            }
            covered++;
            if (px[3] != 1.0f) {
                coverage_diff++;
                continue;
            }
            if (b[0] < 0.02 || b[1] < 0.02 || b[2] < 0.02)
                continue;
            compared++;
            back += !front;
            const uint32_t *tri = &s->indices[3 * t];
            double p[3] = {0}, n[3] = {0}, diffuse[3] = {0}, scale[3] = {0};
            for (int k = 0; k < 3; k++)
                for (int a = 0; a < 3; a++) {
                    p[a] += b[k] * s->positions[3 * tri[k] + a];
                    n[a] += b[k] * s->normals[3 * tri[k] + a];
                    diffuse[a] += b[k] * s->materials[0].rho_d[a] * dif[4 * tri[k] + a];
                    scale[a] += b[k] * s->materials[0].rho_d[a] * fabs(dif[4 * tri[k] + a]);
                }
            double nn = sqrt(dot3(n, n)), v[3], rv[3], yv[PRT_SH_MAX_COEFFS];
            for (int a = 0; a < 3; a++)
                n[a] = (front ? 1 : -1) * n[a] / nn;
            for (int a = 0; a < 3; a++)
                v[a] = o[a] - p[a];
            double vn = sqrt(dot3(v, v));
            for (int a = 0; a < 3; a++)
                v[a] /= vn;
            for (int a = 0; a < 3; a++)
                rv[a] = 2 * dot3(n, v) * n[a] - v[a];
            prt_sh_eval_d(order, rv, yv);
            double glossy[3] = {0};
            for (int k = 0; k < 3; k++) {
                int32_t slot = f.transfers[0].glossy_slot[tri[k]];
                if (slot < 0)
                    continue;
                for (int j = 0; j < nc; j++) {
                    int l = (int)sqrt((double)j);
                    for (int a = 0; a < 3; a++) {
                        double term = b[k] * s->materials[0].k_s[a] * f_l[l] * yv[j] *
                                      gl[((size_t)slot * nc + j) * 3 + a];
                        glossy[a] += term;
                        scale[a] += fabs(term);
                    }
                }
            }
            for (int a = 0; a < 3; a++) {
                double e = fabs(px[a] - (diffuse[a] + glossy[a])) / scale[a];
                worst = e > worst ? e : worst;
                bad += e > 1e-3;
            }
        }
    printf("order %d, %u + %u relight chunks: %ld covered, %ld compared (%ld back faces), worst relative error "
           "%.3g, coverage differs in %ld\n",
           order, r.diffuse_chunk_count, r.glossy_chunk_count, covered, compared, back, worst, coverage_diff);
    CHECK(!max_binding || r.glossy_chunk_count > 10, "order %d: a %llu-byte binding limit should split the glossy "
          "relight, got %u chunks", order, (unsigned long long)max_binding, r.glossy_chunk_count);
    CHECK(compared >= 0.5 * covered && covered > 500, "order %d: compared %ld of %ld covered pixels", order,
          compared, covered);
    CHECK(back > 100 && compared - back > 100, "order %d: both faces seen (%ld back of %ld)", order, back, compared);
    CHECK(bad == 0, "order %d: %ld channel values off the CPU shading by more than 1e-3 (worst %.3g)", order, bad,
          worst);
    CHECK(coverage_diff <= 0.05 * covered, "order %d: coverage differs in %ld pixels", order, coverage_diff);
    prt_renderer_destroy(&r);
    prt_image_free(&img);
    free(dif);
    free(gl);
    prt_test_file_free(&f);
}

int main(void)
{
    prt_gpu gpu;
    prt_test_gpu_open(&gpu);
    run(&gpu, 3, 0);
    run(&gpu, 5, 0);
    /* Bindings of 16 KiB: the relight runs in many chunks, each writing its
     * slice of the outputs the shading pass reads whole. */
    run(&gpu, 5, 16 * 1024);
    prt_test_gpu_close(&gpu);
    return prt_test_end("test_render_pixels");
}
