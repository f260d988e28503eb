/* The least-squares fit of the vertex values to baked samples (bake_fit.h).
 * Per field (diffuse rows, or glossy matrices of the glossy vertices), with
 * the unknowns u numbered over the field's vertices:
 * - A = M + smoothness R + mu D, M the mass matrix of the hat functions over
 *   the visible sample triangles, R the edge regulariser, D the lumped
 *   areas; CSR over each vertex's one-ring (plus the far corners of its
 *   edges' neighbour triangles when R is on).
 * - b = M_fs f + mu D y, with M_fs the exact integrals of hat function times
 *   sample hat function, per sample triangle: int phi_i psi_a =
 *   area / 12 (beta_a(i) + sum_a' beta_a'(i)), beta_a the coarse barycentric
 *   coordinates of sample corner a (the P1 product rule
 *   int g h = area / 12 (sum g_a h_a + sum g_a sum h_a)).
 * - Jacobi PCG on blocks of FIT_BLOCK right-hand sides, the blocks spread
 *   over the threads (each column's iteration is its own: the same bits on
 *   any thread count), from x0 = 0.
 * The driver (sample bakes, refinement rounds) is bake_fitted.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake_fit.h"
#include "bake/bake_fit_internal.h"
#include "core/parallel.h"

#define FIT_BLOCK 8
/* The solver threads' scratch at most (fewer threads on huge meshes). */
#define FIT_SCRATCH_BYTES ((size_t)1 << 30)

/* ---- Sample triangles ----------------------------------------------------- */

void prt_fit_child_bary(int levels, uint32_t local, double bary[3][3])
{
    double p[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int l = levels - 1; l >= 0; l--) {
        int k = (int)(local >> (2 * l)) & 3;
        double m[3][3]; /* m01, m12, m20 */
        for (int i = 0; i < 3; i++)
            for (int c = 0; c < 3; c++)
                m[i][c] = 0.5 * (p[i][c] + p[(i + 1) % 3][c]);
        double q[3][3];
        const double *src[4][3] = {{p[0], m[0], m[2]}, {m[0], p[1], m[1]}, {m[2], m[1], p[2]}, {m[0], m[1], m[2]}};
        for (int i = 0; i < 3; i++)
            memcpy(q[i], src[k][i], sizeof q[i]);
        memcpy(p, q, sizeof p);
    }
    memcpy(bary, p, sizeof p);
}

uint32_t prt_fit_midpoint_child(int levels, int corner)
{
    /* Child 3 holds the three midpoints as corners 0, 1, 2; its child
     * `corner`, and so on, keeps that corner. */
    uint32_t local = 3;
    for (int l = 1; l < levels; l++)
        local = 4 * local + (uint32_t)corner;
    return local;
}

static double tri_area(const float *pos, const uint32_t *c)
{
    double e1[3], e2[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = (double)pos[3 * c[1] + k] - pos[3 * c[0] + k];
        e2[k] = (double)pos[3 * c[2] + k] - pos[3 * c[0] + k];
    }
    double x = e1[1] * e2[2] - e1[2] * e2[1], y = e1[2] * e2[0] - e1[0] * e2[2], z = e1[0] * e2[1] - e1[1] * e2[0];
    return 0.5 * sqrt(x * x + y * y + z * z);
}

/* ---- Sparse matrix -------------------------------------------------------- */

typedef struct fit_csr {
    uint32_t n;
    uint32_t *start; /* n + 1 */
    uint32_t *col;
    double *val;
} fit_csr;

static void csr_free(fit_csr *m)
{
    free(m->start);
    free(m->col);
    free(m->val);
    memset(m, 0, sizeof *m);
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* CSR pattern of the given (row << 32 | col) pairs (sorted, duplicates merged). */
static bool csr_from_pairs(fit_csr *m, uint32_t n, uint64_t *pairs, size_t count)
{
    qsort(pairs, count, sizeof *pairs, cmp_u64);
    size_t u = 0;
    for (size_t i = 0; i < count; i++)
        if (!u || pairs[i] != pairs[u - 1])
            pairs[u++] = pairs[i];
    m->n = n;
    m->start = calloc((size_t)n + 1, sizeof *m->start);
    m->col = malloc(sizeof *m->col * (u ? u : 1));
    m->val = calloc(u ? u : 1, sizeof *m->val);
    if (!m->start || !m->col || !m->val)
        return false;
    for (size_t i = 0; i < u; i++) {
        m->start[(pairs[i] >> 32) + 1]++;
        m->col[i] = (uint32_t)pairs[i];
    }
    for (uint32_t i = 0; i < n; i++)
        m->start[i + 1] += m->start[i];
    return true;
}

static double *csr_at(fit_csr *m, uint32_t i, uint32_t j)
{
    uint32_t lo = m->start[i], hi = m->start[i + 1];
    while (lo < hi) {
        uint32_t mid = (lo + hi) / 2;
        if (m->col[mid] < j)
            lo = mid + 1;
        else
            hi = mid;
    }
    return &m->val[lo]; /* the pattern holds every pair added */
}

/* ---- One field's system --------------------------------------------------- */

/* Rows of a transfer array: row q at data + slot[q] * len (slot NULL: q;
 * -1: none); sample vertex v's row q = v, or with dense samples
 * (prt_fit_samples.row) q = row[v], or where that is < 0 the mean of rows
 * mean_of[2 v], mean_of[2 v + 1]. */
typedef struct fit_rows {
    const float *data;
    const int32_t *slot;
    size_t len;
    const int32_t *row;
    const uint32_t *mean_of;
} fit_rows;

static const float *stored_row(const fit_rows *r, uint32_t q)
{
    if (!r->slot)
        return r->data + (size_t)q * r->len;
    return r->slot[q] >= 0 ? r->data + (size_t)r->slot[q] * r->len : NULL;
}

/* Sample vertex v's entries c0 .. c0 + nc - 1: a pointer into its stored
 * row, or, for a mean, buf filled with 0.5 (a + b) in float (the value a
 * copied level-2 sample would hold, bit for bit). */
static const float *row_block(const fit_rows *r, uint32_t v, size_t c0, int nc, float *buf)
{
    if (!r->row || r->row[v] >= 0) {
        const float *p = stored_row(r, r->row ? (uint32_t)r->row[v] : v);
        return p ? p + c0 : NULL;
    }
    const float *a = stored_row(r, r->mean_of[2 * (size_t)v]), *b = stored_row(r, r->mean_of[2 * (size_t)v + 1]);
    if (!a || !b)
        return NULL;
    for (int c = 0; c < nc; c++)
        buf[c] = 0.5f * (a[c0 + c] + b[c0 + c]);
    return buf;
}

float prt_fit_sample_value(const prt_fit_samples *s, int k, uint32_t v, size_t i)
{
    const prt_transfer *t = &s->t[k];
    fit_rows r = {t->diffuse, NULL, (size_t)t->channels * t->order * t->order, s->row, s->mean_of};
    float buf[1];
    return *row_block(&r, v, i, 1, buf);
}

bool prt_fit_sample_glossy(const prt_fit_samples *s, int k, uint32_t v)
{
    const int32_t *slot = s->t[k].glossy_slot;
    if (!s->row)
        return slot[v] >= 0;
    if (s->row[v] >= 0)
        return slot[s->row[v]] >= 0;
    return slot[s->mean_of[2 * (size_t)v]] >= 0 && slot[s->mean_of[2 * (size_t)v + 1]] >= 0;
}

/* A sample triangle's part of b: b_u[i] += sum_a w[i][a] f(sample[a]). */
typedef struct fit_sample_tri {
    uint32_t u[3];      /* unknowns of the coarse corners */
    uint32_t sample[3]; /* sample vertices */
    double w[3][3];
} fit_sample_tri;

typedef struct fit_system {
    fit_csr a;
    double *diag_inv;
    uint32_t n;                 /* unknowns */
    uint32_t *vertex;           /* unknown -> coarse vertex */
    double *anchor;             /* mu m_v per unknown */
    fit_sample_tri *tris;
    size_t tri_count;
    fit_rows fine;              /* samples */
    size_t len;
    float *out;                 /* n rows of len */
    int iterations;
    double residual;
    int threads;
    double *scratch;            /* per thread: 6 blocks of n x FIT_BLOCK */
} fit_system;

static void system_free(fit_system *s)
{
    csr_free(&s->a);
    free(s->diag_inv);
    free(s->vertex);
    free(s->anchor);
    free(s->tris);
    free(s->scratch);
}

/* Unfolded extrapolation across edge (i, j) from triangle (i, j, k) to the
 * far corner l of the other: coefficients (ci, cj, ck) with
 * x_l ~ ci x_i + cj x_j + ck x_k for linear signals. False for degenerate
 * edges. */
static bool unfold(const float *pos, uint32_t i, uint32_t j, uint32_t k, uint32_t l, double coef[3])
{
    double e[3], dk[3], dl[3];
    for (int c = 0; c < 3; c++) {
        e[c] = (double)pos[3 * j + c] - pos[3 * i + c];
        dk[c] = (double)pos[3 * k + c] - pos[3 * i + c];
        dl[c] = (double)pos[3 * l + c] - pos[3 * i + c];
    }
    double el = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    if (!(el > 0))
        return false;
    double xk = (dk[0] * e[0] + dk[1] * e[1] + dk[2] * e[2]) / el;
    double xl = (dl[0] * e[0] + dl[1] * e[1] + dl[2] * e[2]) / el;
    double yk = sqrt(fmax(dk[0] * dk[0] + dk[1] * dk[1] + dk[2] * dk[2] - xk * xk, 0));
    double yl = -sqrt(fmax(dl[0] * dl[0] + dl[1] * dl[1] + dl[2] * dl[2] - xl * xl, 0));
    if (!(yk > 1e-12 * el))
        return false;
    /* l = i + a (j - i) + g (k - i) in the plane: g = yl / yk, a el = xl - g xk. */
    double g = yl / yk, a = (xl - g * xk) / el;
    coef[0] = 1 - a - g;
    coef[1] = a;
    coef[2] = g;
    return true;
}

typedef struct fit_edge {
    uint64_t key;
    uint32_t tri, corner; /* edge (corner, corner + 1) of tri */
} fit_edge;

static int cmp_edge(const void *a, const void *b)
{
    const fit_edge *x = a, *y = b;
    if (x->key != y->key)
        return x->key < y->key ? -1 : 1;
    return x->tri < y->tri ? -1 : x->tri > y->tri;
}

/* Builds A and the sample triangles of one field. uidx: coarse vertex ->
 * unknown or -1; tri_in: coarse triangle in the field; sample_ok: sample
 * vertex visible and in the field. */
static bool system_build(fit_system *s, const prt_scene *mesh, const prt_fit_samples *sm, const int32_t *uidx,
                         const uint8_t *tri_in, const uint8_t *sample_ok, float smoothness)
{
    const uint32_t T = mesh->triangle_count;
    const uint32_t per = 1u << (2 * sm->levels);
    /* Regulariser stencils: interior edges by vertex index. */
    fit_edge *edges = NULL;
    size_t ne = 0;
    if (smoothness > 0) {
        edges = malloc(sizeof *edges * 3 * (size_t)(T ? T : 1));
        if (!edges)
            return false;
        for (uint32_t t = 0; t < T; t++) {
            if (!tri_in[t])
                continue;
            for (uint32_t e = 0; e < 3; e++) {
                uint32_t a = mesh->indices[3 * t + e], b = mesh->indices[3 * t + (e + 1) % 3];
                edges[ne++] = (fit_edge){(uint64_t)(a < b ? a : b) << 32 | (a < b ? b : a), t, e};
            }
        }
        qsort(edges, ne, sizeof *edges, cmp_edge);
    }
    size_t np = 9 * (size_t)T + 16 * ne / 2 + s->n;
    uint64_t *pairs = malloc(sizeof *pairs * (np ? np : 1));
    if (!pairs) {
        free(edges);
        return false;
    }
    size_t k = 0;
    for (uint32_t u = 0; u < s->n; u++)
        pairs[k++] = (uint64_t)u << 32 | u;
    for (uint32_t t = 0; t < T; t++) {
        if (!tri_in[t])
            continue;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                pairs[k++] = (uint64_t)uidx[mesh->indices[3 * t + i]] << 32 | (uint32_t)uidx[mesh->indices[3 * t + j]];
    }
    /* Stencil q of edge pair e: vertices (i, j, k, l). */
    for (size_t e = 0; e + 1 < ne; e++) {
        if (edges[e].key != edges[e + 1].key || (e + 2 < ne && edges[e + 2].key == edges[e].key) ||
            (e > 0 && edges[e - 1].key == edges[e].key))
            continue; /* boundary or non-manifold edge */
        const uint32_t *t1 = &mesh->indices[3 * edges[e].tri], *t2 = &mesh->indices[3 * edges[e + 1].tri];
        uint32_t q[2] = {t1[(edges[e].corner + 2) % 3], t2[(edges[e + 1].corner + 2) % 3]};
        uint32_t v[4] = {t1[edges[e].corner], t1[(edges[e].corner + 1) % 3], q[0], q[1]};
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++)
                pairs[k++] = (uint64_t)uidx[v[i]] << 32 | (uint32_t)uidx[v[j]];
    }
    bool ok = csr_from_pairs(&s->a, s->n, pairs, k);
    free(pairs);
    s->anchor = calloc(s->n ? s->n : 1, sizeof *s->anchor);
    s->diag_inv = malloc(sizeof *s->diag_inv * (s->n ? s->n : 1));
    size_t nst = 0;
    for (uint32_t t = 0; t < T; t++)
        if (tri_in[t])
            nst += per;
    s->tris = malloc(sizeof *s->tris * (nst ? nst : 1));
    if (!ok || !s->anchor || !s->diag_inv || !s->tris) {
        free(edges);
        return false;
    }
    /* Mass over the visible sample triangles, in triangle order. */
    for (uint32_t t = 0; t < T; t++) {
        if (!tri_in[t])
            continue;
        const uint32_t *c = &mesh->indices[3 * t];
        uint32_t u[3] = {(uint32_t)uidx[c[0]], (uint32_t)uidx[c[1]], (uint32_t)uidx[c[2]]};
        double area = tri_area(mesh->positions, c);
        for (int i = 0; i < 3; i++)
            s->anchor[u[i]] += PRT_FIT_ANCHOR * area / 3;
        for (uint32_t local = 0; local < per; local++) {
            const uint32_t *f = &sm->mesh.indices[3 * ((size_t)t * per + local)];
            if (!sample_ok[f[0]] || !sample_ok[f[1]] || !sample_ok[f[2]])
                continue;
            double beta[3][3]; /* beta[a][i]: corner a, coarse vertex i */
            prt_fit_child_bary(sm->levels, local, beta);
            double fa = tri_area(sm->mesh.positions, f) / 12;
            fit_sample_tri *st = &s->tris[s->tri_count++];
            for (int i = 0; i < 3; i++) {
                st->u[i] = u[i];
                st->sample[i] = f[i];
                double si = beta[0][i] + beta[1][i] + beta[2][i];
                for (int a = 0; a < 3; a++)
                    st->w[i][a] = fa * (beta[a][i] + si);
                for (int j = 0; j < 3; j++) {
                    double sj = beta[0][j] + beta[1][j] + beta[2][j];
                    double d = beta[0][i] * beta[0][j] + beta[1][i] * beta[1][j] + beta[2][i] * beta[2][j];
                    *csr_at(&s->a, u[i], u[j]) += fa * (d + si * sj);
                }
            }
        }
    }
    /* Regulariser: weight (area1 + area2) / 3 per interior edge. */
    for (size_t e = 0; e + 1 < ne; e++) {
        if (edges[e].key != edges[e + 1].key || (e + 2 < ne && edges[e + 2].key == edges[e].key) ||
            (e > 0 && edges[e - 1].key == edges[e].key))
            continue;
        const uint32_t *t1 = &mesh->indices[3 * edges[e].tri], *t2 = &mesh->indices[3 * edges[e + 1].tri];
        uint32_t v[4] = {t1[edges[e].corner], t1[(edges[e].corner + 1) % 3], t1[(edges[e].corner + 2) % 3],
                         t2[(edges[e + 1].corner + 2) % 3]};
        double coef[3];
        if (!unfold(mesh->positions, v[0], v[1], v[2], v[3], coef))
            continue;
        double w = smoothness * (tri_area(mesh->positions, t1) + tri_area(mesh->positions, t2)) / 3;
        double cv[4] = {-coef[0], -coef[1], -coef[2], 1};
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++)
                *csr_at(&s->a, (uint32_t)uidx[v[i]], (uint32_t)uidx[v[j]]) += w * cv[i] * cv[j];
    }
    free(edges);
    for (uint32_t u = 0; u < s->n; u++) {
        double *d = csr_at(&s->a, u, u);
        if (!(s->anchor[u] > 0) && !(*d > 0))
            s->anchor[u] = 1; /* a vertex of no triangle keeps its sample */
        *d += s->anchor[u];
        s->diag_inv[u] = 1 / *d;
    }
    return true;
}

/* q = A p for FIT_BLOCK columns. */
static void matvec(const fit_csr *a, const double *p, double *q)
{
    for (uint32_t i = 0; i < a->n; i++) {
        double acc[FIT_BLOCK] = {0};
        for (uint32_t k = a->start[i]; k < a->start[i + 1]; k++) {
            const double v = a->val[k], *pc = p + (size_t)a->col[k] * FIT_BLOCK;
            for (int c = 0; c < FIT_BLOCK; c++)
                acc[c] += v * pc[c];
        }
        memcpy(q + (size_t)i * FIT_BLOCK, acc, sizeof acc);
    }
}

typedef struct fit_block_result {
    int iterations;
    double residual;
} fit_block_result;

/* Solves columns [FIT_BLOCK block, +FIT_BLOCK) of one field. */
static void solve_block(void *user, int thread, size_t block)
{
    fit_system *s = user;
    const size_t n = s->n, W = FIT_BLOCK, c0 = block * W;
    const int nc = (int)(s->len - c0 < W ? s->len - c0 : W);
    double *x = s->scratch + (size_t)thread * 6 * n * W, *b = x + n * W, *r = b + n * W, *z = r + n * W,
           *p = z + n * W, *q = p + n * W;
    memset(b, 0, sizeof *b * n * W);
    memset(x, 0, sizeof *x * n * W);
    /* x0 = 0 (the result leans on no start); b = M_fs f + anchor y. */
    float buf[3][FIT_BLOCK];
    for (size_t u = 0; u < n; u++) {
        const float *y = row_block(&s->fine, s->vertex[u], c0, nc, buf[0]);
        for (int c = 0; c < nc; c++)
            b[u * W + c] = s->anchor[u] * y[c];
    }
    for (size_t k = 0; k < s->tri_count; k++) {
        const fit_sample_tri *t = &s->tris[k];
        const float *f[3] = {row_block(&s->fine, t->sample[0], c0, nc, buf[0]),
                             row_block(&s->fine, t->sample[1], c0, nc, buf[1]),
                             row_block(&s->fine, t->sample[2], c0, nc, buf[2])};
        for (int i = 0; i < 3; i++)
            for (int c = 0; c < nc; c++)
                b[t->u[i] * W + c] += t->w[i][0] * f[0][c] + t->w[i][1] * f[1][c] + t->w[i][2] * f[2][c];
    }
    matvec(&s->a, x, q);
    double bb[FIT_BLOCK] = {0}, rz[FIT_BLOCK] = {0}, rr[FIT_BLOCK] = {0};
    for (size_t u = 0; u < n; u++)
        for (int c = 0; c < FIT_BLOCK; c++) {
            size_t i = u * W + c;
            r[i] = b[i] - q[i];
            z[i] = s->diag_inv[u] * r[i];
            p[i] = z[i];
            bb[c] += b[i] * b[i];
            rz[c] += r[i] * z[i];
            rr[c] += r[i] * r[i];
        }
    bool done[FIT_BLOCK];
    int iters = 0;
    for (int c = 0; c < FIT_BLOCK; c++)
        done[c] = c >= nc || rr[c] <= PRT_FIT_CG_TOLERANCE * PRT_FIT_CG_TOLERANCE * bb[c];
    for (; iters < PRT_FIT_CG_MAX_ITERATIONS; iters++) {
        bool all = true;
        for (int c = 0; c < FIT_BLOCK; c++)
            all = all && done[c];
        if (all)
            break;
        matvec(&s->a, p, q);
        double pq[FIT_BLOCK] = {0};
        for (size_t u = 0; u < n; u++)
            for (int c = 0; c < FIT_BLOCK; c++)
                pq[c] += p[u * W + c] * q[u * W + c];
        double alpha[FIT_BLOCK], rz2[FIT_BLOCK] = {0};
        for (int c = 0; c < FIT_BLOCK; c++)
            alpha[c] = done[c] || !(pq[c] > 0) ? 0 : rz[c] / pq[c];
        for (int c = 0; c < FIT_BLOCK; c++)
            rr[c] = 0;
        for (size_t u = 0; u < n; u++)
            for (int c = 0; c < FIT_BLOCK; c++) {
                size_t i = u * W + c;
                x[i] += alpha[c] * p[i];
                r[i] -= alpha[c] * q[i];
                z[i] = s->diag_inv[u] * r[i];
                rz2[c] += r[i] * z[i];
                rr[c] += r[i] * r[i];
            }
        double beta[FIT_BLOCK];
        for (int c = 0; c < FIT_BLOCK; c++) {
            if (!done[c] && (rr[c] <= PRT_FIT_CG_TOLERANCE * PRT_FIT_CG_TOLERANCE * bb[c] || alpha[c] == 0))
                done[c] = true;
            beta[c] = done[c] || !(rz[c] > 0) ? 0 : rz2[c] / rz[c];
            rz[c] = rz2[c];
        }
        for (size_t u = 0; u < n; u++)
            for (int c = 0; c < FIT_BLOCK; c++)
                p[u * W + c] = z[u * W + c] + beta[c] * p[u * W + c];
    }
    double worst = 0;
    for (int c = 0; c < nc; c++)
        if (bb[c] > 0 && sqrt(rr[c] / bb[c]) > worst)
            worst = sqrt(rr[c] / bb[c]);
    for (size_t u = 0; u < n; u++)
        for (int c = 0; c < nc; c++)
            s->out[u * s->len + c0 + c] = (float)x[u * W + c];
    /* Per-block figures, combined by the caller (max: order-free). */
    fit_block_result *res = (fit_block_result *)(s->scratch + (size_t)s->threads * 6 * n * W) + block;
    res->iterations = iters;
    res->residual = worst;
}

/* Fits one field: out rows (slot, len as fine's) of the coarse vertices
 * with uidx >= 0. */
static bool fit_field(const prt_scene *mesh, const prt_fit_samples *sm, const fit_rows *fine, const int32_t *uidx,
                      uint32_t n, const uint8_t *tri_in, const uint8_t *sample_ok, float smoothness, int threads,
                      float *out, int *iterations, double *residual)
{
    /* Threads: no more than blocks, and scratch (6 blocks of n x FIT_BLOCK
     * doubles each) within FIT_SCRATCH_BYTES. */
    size_t blocks = (fine->len + FIT_BLOCK - 1) / FIT_BLOCK, per_thread = 6 * sizeof(double) * FIT_BLOCK * (size_t)n;
    size_t cap = per_thread ? FIT_SCRATCH_BYTES / per_thread : (size_t)threads;
    if ((size_t)threads > blocks)
        threads = (int)blocks;
    if ((size_t)threads > cap)
        threads = cap ? (int)cap : 1;
    if (threads < 1)
        threads = 1;
    fit_system s = {.n = n, .fine = *fine, .len = fine->len, .out = out, .threads = threads};
    s.vertex = malloc(sizeof *s.vertex * (n ? n : 1));
    if (!s.vertex)
        return false;
    for (uint32_t v = 0; v < mesh->vertex_count; v++)
        if (uidx[v] >= 0)
            s.vertex[uidx[v]] = v;
    bool ok = system_build(&s, mesh, sm, uidx, tri_in, sample_ok, smoothness);
    if (ok && n) {
        size_t words = (size_t)threads * 6 * n * FIT_BLOCK;
        s.scratch = malloc(sizeof(double) * words + sizeof(fit_block_result) * blocks);
        ok = s.scratch != NULL;
        if (ok) {
            prt_parallel_for(threads, blocks, solve_block, &s, NULL, NULL);
            const fit_block_result *res = (const fit_block_result *)(s.scratch + words);
            for (size_t k = 0; k < blocks; k++) {
                if (res[k].iterations > *iterations)
                    *iterations = res[k].iterations;
                if (res[k].residual > *residual)
                    *residual = res[k].residual;
            }
        }
    }
    system_free(&s);
    return ok;
}

bool prt_fit_copy_back_sides(const prt_transfer *ft, uint32_t V, prt_transfer *t)
{
    t->back_count = t->back_glossy_count = 0;
    t->back_vertex = NULL;
    t->back_diffuse = NULL;
    t->back_glossy_slot = NULL;
    t->back_glossy = NULL;
    uint32_t B = 0;
    while (B < ft->back_count && ft->back_vertex[B] < V) /* back_vertex increases */
        B++;
    if (!B)
        return true;
    const size_t dl = (size_t)ft->channels * ft->order * ft->order, gl = dl * ft->order * ft->order;
    t->back_vertex = malloc(sizeof(uint32_t) * B);
    t->back_glossy_slot = malloc(sizeof(int32_t) * B);
    t->back_diffuse = malloc(sizeof(float) * B * dl);
    if (!t->back_vertex || !t->back_glossy_slot || !t->back_diffuse)
        return false;
    t->back_count = B;
    memcpy(t->back_vertex, ft->back_vertex, sizeof(uint32_t) * B);
    memcpy(t->back_diffuse, ft->back_diffuse, sizeof(float) * B * dl);
    for (uint32_t b = 0; b < B; b++)
        t->back_glossy_slot[b] =
            ft->back_glossy && ft->back_glossy_slot[b] >= 0 ? (int32_t)t->back_glossy_count++ : -1;
    if (!t->back_glossy_count)
        return true;
    t->back_glossy = malloc(sizeof(float) * t->back_glossy_count * gl);
    if (!t->back_glossy)
        return false;
    for (uint32_t b = 0; b < B; b++)
        if (t->back_glossy_slot[b] >= 0)
            memcpy(t->back_glossy + t->back_glossy_slot[b] * gl, ft->back_glossy + ft->back_glossy_slot[b] * gl,
                   sizeof(float) * gl);
    return true;
}

/* Whether sample vertex v enters the integral: not buried, or, with
 * moved_samples, buried but baked just outside (bake.h: its value is the
 * light at the junction, which the visible part of its sample triangles
 * runs into); a filled point never does. */
static bool sample_visible(const prt_fit_samples *sm, const prt_bake_fit_params *fp, uint32_t v)
{
    return sm->buried[v] == 0 || (fp->moved_samples && sm->buried[v] == 2);
}

bool prt_fit_least_squares(const prt_scene *mesh, const prt_fit_samples *sm, const prt_bake_fit_params *fp,
                           int threads, prt_transfer *out, prt_bake_fit_stats *fs)
{
    const uint32_t V = mesh->vertex_count, T = mesh->triangle_count, Vs = sm->mesh.vertex_count;
    int32_t *uidx = malloc(sizeof *uidx * (V ? V : 1));
    uint8_t *tri_in = malloc(T ? T : 1), *ok_s = malloc(Vs ? Vs : 1);
    bool ok = uidx && tri_in && ok_s;
    for (int k = 0; ok && k < sm->count; k++) {
        const prt_transfer *ft = &sm->t[k];
        prt_transfer *t = &out[k];
        *t = *ft;
        t->diffuse = NULL;
        t->glossy = NULL;
        t->glossy_slot = NULL;
        t->vertex_count = V;
        ok = prt_fit_copy_back_sides(ft, V, t);
        const size_t n2 = (size_t)ft->order * ft->order, dl = (size_t)ft->channels * n2, gl = dl * n2;
        t->glossy_count = 0;
        t->glossy_slot = malloc(sizeof(int32_t) * (V ? V : 1));
        ok = ok && t->glossy_slot != NULL;
        for (uint32_t v = 0; ok && v < V; v++)
            t->glossy_slot[v] = prt_fit_sample_glossy(sm, k, v) ? (int32_t)t->glossy_count++ : -1;
        t->diffuse = malloc(sizeof(float) * V * dl + 1);
        t->glossy = t->glossy_count ? malloc(sizeof(float) * t->glossy_count * gl) : NULL;
        ok = ok && t->diffuse && (!t->glossy_count || t->glossy);
        /* Diffuse: every vertex, every triangle, samples not buried. */
        for (uint32_t v = 0; ok && v < V; v++)
            uidx[v] = (int32_t)v;
        if (ok) {
            memset(tri_in, 1, T);
            for (uint32_t v = 0; v < Vs; v++)
                ok_s[v] = sample_visible(sm, fp, v);
            fit_rows rows = {ft->diffuse, NULL, dl, sm->row, sm->mean_of};
            ok = fit_field(mesh, sm, &rows, uidx, V, tri_in, ok_s, fp->smoothness, threads, t->diffuse,
                           &fs->cg_iterations, &fs->cg_residual);
        }
        if (ok && t->glossy_count) {
            for (uint32_t v = 0; v < V; v++)
                uidx[v] = t->glossy_slot[v];
            for (uint32_t f = 0; f < T; f++) {
                const uint32_t *c = &mesh->indices[3 * f];
                tri_in[f] = uidx[c[0]] >= 0 && uidx[c[1]] >= 0 && uidx[c[2]] >= 0;
            }
            for (uint32_t v = 0; v < Vs; v++)
                ok_s[v] = sample_visible(sm, fp, v) && prt_fit_sample_glossy(sm, k, v);
            fit_rows rows = {ft->glossy, ft->glossy_slot, gl, sm->row, sm->mean_of};
            ok = fit_field(mesh, sm, &rows, uidx, t->glossy_count, tri_in, ok_s, fp->smoothness, threads,
                           t->glossy, &fs->cg_iterations, &fs->cg_residual);
        }
    }
    free(uidx);
    free(tri_in);
    free(ok_s);
    return ok;
}
