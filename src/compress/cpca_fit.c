/* The CPCA iteration (compress.h): k-means++ seeding from a fixed random
 * stream (on a fixed sample of at most SEED_SAMPLE items, then every item
 * to its nearest centre), then alternately each cluster's mean and
 * principal directions (cpca_basis.c) and each item's best cluster, the one
 * whose affine subspace leaves the smallest residual
 *     |x - mu_k|^2 - sum_p (b_kp . (x - mu_k))^2
 *   = |x|^2 - 2 x.mu_k + |mu_k|^2 - sum_p (x.b_kp - mu_k.b_kp)^2
 * (ties to the lowest k). Both steps lower the total squared error, so it
 * stops when no item moves, or after the iteration limit. A cluster left
 * empty takes the item of largest residual, so K stay in use. Loops run
 * over items or clusters in parallel; every per-item result depends on the
 * item alone, and sums over items run in item order afterwards.
 *
 * The assignment's inner products, n K (P + 1) dim multiply-adds per
 * iteration without bounds, are matrix products per fixed chunk of up to
 * ASSIGN_BLOCK members of one cluster (cpca_gemm.h: each product a fixed
 * function of its item and basis row, whichever thread, CPU or chunk
 * computes it). From the second iteration on, bounds per item and cluster
 * (assign_fn) leave out the clusters no member of the chunk can prefer: on
 * the bunny (order 5, K 64, P 8) 12-22 of 64 are computed per item, the
 * same assignment as the full product (the products computed are the same
 * numbers either way). Float dots carry a relative error of
 * about 1e-6 of |x| |b|; the residuals they decide between are 1e-4 of
 * |x|^2 and more at useful K and P, and ties go either way harmlessly (the
 * weights and the reported errors are computed in double afterwards).
 *
 * The bases of the iterations are steps (cpca_basis.c): one float
 * subspace-iteration product from the cluster's block of the previous
 * iteration; the final bases, those written, are converged.
 *
 * Sampled fit: where the items are at least SAMPLED_MIN_ITEMS times the
 * seeding's sample (and it holds SAMPLED_PER_CLUSTER items per cluster), the
 * iteration runs first on that sample alone (sampled_start), every item
 * then goes to its best cluster of that fit, and at most
 * SAMPLED_ITERATIONS iterations on every item follow before the final
 * bases: the usual subsample-then-assign of CPCA implementations, with the
 * few full iterations for what the sample missed. On the bunny (order 5, K
 * 64, P 8, 35,947 items, a sample of 7190) the relative error went 0.0502
 * -> 0.0504 one channel and 0.0567 -> 0.0571 RGB (one full iteration
 * instead of three: 0.0509, 0.0574) for a quarter less time. Not for
 * items of fewer than SAMPLED_MIN_DIM values, nor joint items: on the same
 * bunny the order-3 glossy matrices (81 values) lost 1.5% of their
 * relative error (0.0221 -> 0.0224), the order-5 diffuse vectors (25) 2.3%
 * and the joint items' diffuse part 3% (0.00527 -> 0.00543): those need
 * more full iterations than the cap, which would leave little gain.
 *
 * Convergence: besides "no item moved", the iteration stops when the total
 * squared residual fell by less than CONVERGED (relative) in an iteration:
 * the later iterations move a few items for little gain (their gains decay
 * slowly: stopping at 0.3% instead of 0.1% cost the one-channel bunny, order
 * 5, K 64, P 8, two of twelve iterations and 0.3% of its relative error,
 * 0.0502 -> 0.0504; the teapot and default scene 0.05% and 0.1%). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "compress/compress.h"
#include "compress/cpca_basis.h"
#include "compress/cpca_eigen.h"
#include "compress/cpca_gemm.h"
#include "compress/cpca_kernels.h"
#include "compress/cpca_work.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "prtfile/half.h"

#define BLOCK 16 /* items per parallel-for item */
#define SEED_SAMPLE 8192 /* items k-means++ draws its centres from, at most */
#define ASSIGN_BLOCK 64 /* items per matrix product in the assignment */
#define BOUNDS_MAX_ENTRIES ((size_t)1 << 26) /* items x clusters: beyond, no bounds (their memory) */
#define SAMPLED_MIN_ITEMS 4   /* a sampled fit only where the items are this many times the seeding's sample */
#define SAMPLED_PER_CLUSTER 64 /* and the sample has at least this many items per cluster */
#define SAMPLED_ITERATIONS 3   /* iterations on every item after a sampled fit, at most */
#define SAMPLED_MIN_DIM 256    /* and items of at least this many values, not joint (file comment) */
#define CONVERGED 3e-3  /* relative decrease of the total residual that ends the iteration */

typedef struct fit {
    const float *X;
    uint32_t n, dim, K, P;
    prt_cpca *out;          /* basis[k] = [mean | P directions] */
    double *norm2;          /* n: |x|^2 */
    double *mu2, *mub;      /* K, K P: |mu|^2, b_p . mu */
    uint32_t *count, *start, *members; /* members of k: members[start[k] .. start[k] + count[k]) */
    uint32_t *assign, *next;
    unsigned char *changed; /* K: members changed since the cluster's basis was fitted */
    unsigned char *stepped; /* K: the basis is a step, not converged */
    bool step;              /* this update takes steps */
    float *block;           /* K blocks of prt_cpca_block_rows(P) x dim: each cluster's warm start */
    prt_cpca_work *work;    /* per thread: the cluster bases' and drifts' scratch */
    float *scratch;         /* per thread: ASSIGN_BLOCK x K (P + 1) products */
    size_t scratch_stride;
    double *resid;          /* n: residual at next */
    /* Bounds (assign_fn): per item and cluster a lower bound on the
     * distance to the cluster's subspace and an upper bound on the distance
     * to its mean, for the clusters of the last assignment (prev); per
     * cluster how far its mean and subspace moved since. */
    bool bounded;           /* lower and upper hold for prev */
    float *prev;            /* K (P + 1) dim */
    float *lower, *upper;   /* n x K; NULL: no bounds (too many items x clusters) */
    double *shift, *tilt;   /* K: |mu' - mu|, a bound on ||P' - P|| (projectors) */
    double rounding;        /* relative rounding of the float products */
    unsigned char *flags;   /* per thread: ASSIGN_BLOCK x K, per chunk row and cluster: computed / wanted */
    uint32_t *pick;         /* per thread: ASSIGN_BLOCK, the chunk rows of one product */
    uint32_t *chunk_start;  /* chunks of members (chunk_count + 1 offsets) */
    size_t chunk_count;
    float *rows;            /* per thread: ASSIGN_BLOCK x dim, a chunk's rows */
    /* seeding */
    double *dist;
    const float *center;
    uint32_t center_k;
    uint32_t *center_item;  /* K: the sample entries chosen as centres */
    uint32_t sample_stride, sample_count;
    float *centers;         /* K x dim */
    double *center2;        /* K: |c|^2 */
    double *center_dist;    /* K: |centre_k - centre being added|^2 */
    /* after the seeding: dist[i] = |x_i - its centre|; the first
     * assignment's bounds from each centre's distances to the clusters */
    double *centre_lower, *centre_upper; /* K x K: centre a to cluster k's subspace, to its mean */
    bool failed;
    /* progress */
    const prt_compress_params *p;
    const char *stage;
    double t0, frac0, frac_span;
    size_t progress_total;  /* the assign pass's share of the fit */
    double progress_base, progress_span;
} fit;

static void report(fit *f, double fraction)
{
    if (!f->p->progress)
        return;
    prt_compress_progress pr = {f->frac0 + f->frac_span * fraction, prt_now_seconds() - f->t0, f->stage};
    if (pr.fraction > 1)
        pr.fraction = 1;
    f->p->progress(f->p->progress_user, &pr);
}

static void block_range(const fit *f, size_t item, uint32_t *lo, uint32_t *hi)
{
    *lo = (uint32_t)(item * BLOCK);
    *hi = *lo + BLOCK < f->n ? *lo + BLOCK : f->n;
}

static size_t blocks(const fit *f)
{
    return ((size_t)f->n + BLOCK - 1) / BLOCK;
}

static void norm_fn(void *user, int thread, size_t item)
{
    fit *f = user;
    uint32_t lo, hi;
    block_range(f, item, &lo, &hi);
    for (uint32_t i = lo; i < hi; i++) {
        const float *x = f->X + (size_t)i * f->dim;
        f->norm2[i] = prt_cpca_dot(x, x, f->dim);
    }
}

static void seed_fn(void *user, int thread, size_t item)
{
    fit *f = user;
    uint32_t lo, hi;
    block_range(f, item, &lo, &hi);
    hi = hi < f->sample_count ? hi : f->sample_count;
    for (uint32_t j = lo; j < hi; j++) {
        /* |x - c| >= |c - c_a| - |x - c_a| >= |x - c_a| when |c - c_a|^2 >=
         * 4 |x - c_a|^2 (c_a: x's nearest centre so far): c cannot be
         * nearer, skip reading x (the margin covers the rounding). */
        if (f->center_k > 0 && f->center_dist[f->assign[j]] >= 4 * (1 + 1e-6) * f->dist[j])
            continue;
        double d = prt_cpca_dist2(f->X + (size_t)j * f->sample_stride * f->dim, f->center, f->dim);
        if (d < f->dist[j]) {
            f->dist[j] = d;
            f->assign[j] = f->center_k;
        }
    }
}

/* Every item to its nearest centre (ties to the lowest k): |x|^2 - 2 x.c +
 * |c|^2 from one sgemm per block of items against the centres' rows. */
static void nearest_fn(void *user, int thread, size_t item)
{
    fit *f = user;
    uint32_t lo = (uint32_t)(item * ASSIGN_BLOCK), hi = lo + ASSIGN_BLOCK < f->n ? lo + ASSIGN_BLOCK : f->n;
    uint32_t kc = f->center_k;
    float *dots = f->scratch + (size_t)thread * f->scratch_stride;
    prt_cpca_gemm_nt_f(hi - lo, kc, f->dim, f->X + (size_t)lo * f->dim, f->dim, f->centers, f->dim, dots, kc);
    for (uint32_t i = lo; i < hi; i++) {
        const float *d = dots + (size_t)(i - lo) * kc;
        uint32_t best = 0;
        double bd = INFINITY;
        for (uint32_t k = 0; k < kc; k++) {
            double r = f->norm2[i] - 2 * d[k] + f->center2[k];
            if (r < bd) {
                bd = r;
                best = k;
            }
        }
        f->assign[i] = best;
        f->dist[i] = sqrt(prt_cpca_dist2(f->X + (size_t)i * f->dim, f->centers + (size_t)best * f->dim, f->dim));
    }
}

/* splitmix64: the seeding's random stream. */
static uint64_t next_random(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static double uniform(uint64_t *s)
{
    return (double)(next_random(s) >> 11) * 0x1p-53;
}

/* k-means++ (Arthur and Vassilvitskii 2007) on a fixed sample of the items
 * (every sample_stride-th, at most SEED_SAMPLE of them: the seeding reads
 * its items once per centre, K passes): each next centre drawn with
 * probability proportional to the squared distance to the nearest chosen
 * one. Then assign = every item's nearest centre. Centres that cannot be
 * drawn (all distances zero) leave their clusters empty for the reseeding. */
static void seed(fit *f, int threads)
{
    uint64_t rng = f->p->seed ^ 0x5eedc9cau;
    f->sample_stride = f->n > SEED_SAMPLE ? (f->n + SEED_SAMPLE - 1) / SEED_SAMPLE : 1;
    f->sample_count = (f->n + f->sample_stride - 1) / f->sample_stride;
    uint32_t ns = f->sample_count;
    for (uint32_t j = 0; j < ns; j++) {
        f->dist[j] = INFINITY;
        f->assign[j] = 0;
    }
    size_t sample_blocks = ((size_t)ns + BLOCK - 1) / BLOCK;
    uint32_t pick = (uint32_t)(uniform(&rng) * ns), drawn = 0;
    for (uint32_t k = 0; k < f->K; k++) {
        f->center = f->X + (size_t)pick * f->sample_stride * f->dim;
        f->center_k = k;
        f->center_item[k] = pick;
        drawn = k + 1;
        for (uint32_t j = 0; j < k; j++)
            f->center_dist[j] =
                prt_cpca_dist2(f->X + (size_t)f->center_item[j] * f->sample_stride * f->dim, f->center, f->dim);
        prt_parallel_for(threads, sample_blocks, seed_fn, f, NULL, NULL);
        report(f, 0.1 * (k + 1) / f->K);
        if (k + 1 == f->K)
            break;
        double total = 0;
        for (uint32_t j = 0; j < ns; j++)
            total += f->dist[j];
        if (!(total > 0))
            break;
        double r = uniform(&rng) * total, run = 0;
        pick = ns - 1;
        for (uint32_t j = 0; j < ns; j++) {
            run += f->dist[j];
            if (run > r && f->dist[j] > 0) {
                pick = j;
                break;
            }
        }
    }
    for (uint32_t k = 0; k < drawn; k++) {
        const float *c = f->X + (size_t)f->center_item[k] * f->sample_stride * f->dim;
        memcpy(f->centers + (size_t)k * f->dim, c, sizeof(float) * f->dim);
        f->center2[k] = prt_cpca_dot(c, c, f->dim);
    }
    f->center_k = drawn;
    prt_parallel_for(threads, ((size_t)f->n + ASSIGN_BLOCK - 1) / ASSIGN_BLOCK, nearest_fn, f, NULL, NULL);
}

/* The first assignment's bounds (assign_fn), from the seeding: the distance
 * to a set changes by at most the distance moved, so item i of seed centre
 * c_a is at least d_k(c_a) - |x_i - c_a| from cluster k's subspace and at
 * most |c_a - mu_k| + |x_i - c_a| from its mean. The centres' K x K
 * distances are the products of the assignment (plus and minus their
 * rounding), |x_i - c_a| is exact in double: on the bunny (order 5, K 64,
 * P 8) the first assignment then computes 7.7 of the 64 clusters per item,
 * and gives the same clusters as computing all of them. */
static void centre_bounds_fn(void *user, int thread, size_t item)
{
    fit *f = user;
    uint32_t K = f->K, nb = K * (f->P + 1), lo = (uint32_t)(item * ASSIGN_BLOCK);
    uint32_t hi = lo + ASSIGN_BLOCK < f->center_k ? lo + ASSIGN_BLOCK : f->center_k;
    float *dots = f->scratch + (size_t)thread * f->scratch_stride;
    prt_cpca_gemm_nt_f(hi - lo, nb, f->dim, f->centers + (size_t)lo * f->dim, f->dim, f->out->basis, f->dim, dots, nb);
    for (uint32_t a = lo; a < hi; a++) {
        const float *d = dots + (size_t)(a - lo) * nb;
        for (uint32_t k = 0; k < K; k++) {
            const float *dk = d + (size_t)k * (f->P + 1);
            double c2 = f->center2[a], to_mean = c2 - 2 * dk[0] + f->mu2[k], r = to_mean;
            for (uint32_t q = 0; q < f->P; q++) {
                double w = dk[1 + q] - f->mub[(size_t)k * f->P + q];
                r -= w * w;
            }
            double margin = f->rounding * (c2 + f->mu2[k]);
            f->centre_lower[(size_t)a * K + k] = sqrt(fmax(r - margin, 0)) * (1 - 1e-6);
            f->centre_upper[(size_t)a * K + k] = sqrt(fmax(to_mean, 0) + margin) * (1 + 1e-6);
        }
    }
}

static void item_bounds_fn(void *user, int thread, size_t item)
{
    fit *f = user;
    uint32_t lo, hi, K = f->K;
    block_range(f, item, &lo, &hi);
    for (uint32_t i = lo; i < hi; i++) {
        const double *cl = f->centre_lower + (size_t)f->assign[i] * K, *cu = f->centre_upper + (size_t)f->assign[i] * K;
        double e = f->dist[i] * (1 + 1e-6);
        float *lw = f->lower + (size_t)i * K, *up = f->upper + (size_t)i * K;
        for (uint32_t k = 0; k < K; k++) { /* (the factors cover the rounding to float) */
            lw[k] = (float)(fmax(cl[k] - e, 0) * (1 - 1e-6));
            up[k] = (float)((cu[k] + e) * (1 + 1e-6));
        }
    }
}

/* Bounds for the first assignment after the seeding; false: none (memory). */
static bool centre_bounds(fit *f, int threads)
{
    f->centre_lower = malloc(sizeof(double) * f->K * (size_t)f->K);
    f->centre_upper = malloc(sizeof(double) * f->K * (size_t)f->K);
    bool ok = f->centre_lower && f->centre_upper;
    if (ok) {
        prt_parallel_for(threads, ((size_t)f->center_k + ASSIGN_BLOCK - 1) / ASSIGN_BLOCK, centre_bounds_fn, f, NULL,
                         NULL);
        prt_parallel_for(threads, blocks(f), item_bounds_fn, f, NULL, NULL);
        for (uint32_t k = 0; k < f->K; k++)
            f->shift[k] = f->tilt[k] = 0;
    }
    free(f->centre_lower);
    free(f->centre_upper);
    f->centre_lower = f->centre_upper = NULL;
    return ok;
}

/* Members by cluster, in item order. */
static void gather(fit *f)
{
    memset(f->count, 0, sizeof *f->count * f->K);
    for (uint32_t i = 0; i < f->n; i++)
        f->count[f->assign[i]]++;
    uint32_t run = 0;
    for (uint32_t k = 0; k < f->K; k++) {
        f->start[k] = run;
        run += f->count[k];
    }
    uint32_t *fill = f->next; /* scratch: the next assignment is written later */
    memcpy(fill, f->start, sizeof *fill * f->K);
    for (uint32_t i = 0; i < f->n; i++)
        f->members[fill[f->assign[i]]++] = i;
    f->chunk_count = 0;
    for (uint32_t k = 0; k < f->K; k++)
        for (uint32_t c = 0; c < f->count[k]; c += ASSIGN_BLOCK)
            f->chunk_start[f->chunk_count++] = f->start[k] + c;
    f->chunk_start[f->chunk_count] = f->n;
}

static float *cluster_block(const fit *f, uint32_t k)
{
    return f->out->basis + (size_t)k * (f->P + 1) * f->dim;
}

/* mu2 and mub of cluster k from its (possibly rounded) basis block. */
static void cluster_dots(fit *f, uint32_t k)
{
    const float *mu = cluster_block(f, k);
    f->mu2[k] = prt_cpca_dot(mu, mu, f->dim);
    for (uint32_t q = 0; q < f->P; q++)
        f->mub[(size_t)k * f->P + q] = prt_cpca_dot(mu + (size_t)(q + 1) * f->dim, mu, f->dim);
}

static void update_fn(void *user, int thread, size_t item)
{
    fit *f = user;
    uint32_t k = (uint32_t)item;
    /* The same members give the same mean and, converged, the same basis:
     * keep it. A step of unchanged members would only advance the block by
     * one more power step, for a little less residual than it costs (default
     * scene, order 5: 0.2% more relative error, 10-15% less time); the final
     * update converges it anyway. */
    if (!f->changed[k] && (!f->stepped[k] || f->step))
        return;
    f->changed[k] = 0;
    float *b = cluster_block(f, k);
    float *block = f->block + (size_t)k * prt_cpca_block_rows(f->P) * f->dim;
    if (!prt_cpca_cluster_basis(f->X, f->dim, f->members + f->start[k], f->count[k], f->P, b, b + f->dim, block,
                                f->step, f->work + thread))
        f->failed = true;
    f->stepped[k] = f->step;
    cluster_dots(f, k);
}

/* Products of the chunk rows pick[0 .. count-1] with cluster k's (P + 1)
 * rows into dots (row stride K (P + 1), the full product's layout). */
static void cluster_products(fit *f, float *dots, const float *rows, const uint32_t *pick, uint32_t count,
                             uint32_t k)
{
    uint32_t nb = f->K * (f->P + 1);
    prt_cpca_gemm_nt_rows_f(count, f->P + 1, f->dim, pick, rows, f->dim, cluster_block(f, k), f->dim,
                            dots + (size_t)k * (f->P + 1), nb);
}

/* Products of cluster k with the chunk rows whose flag (row stride K) is
 * state; their flags become COMPUTED. */
enum { SKIPPED, COMPUTED, WANTED };
static void flagged_products(fit *f, float *dots, const float *rows, unsigned char *flags, uint32_t m, uint32_t k,
                             unsigned char state, uint32_t *pick)
{
    uint32_t count = 0;
    for (uint32_t j = 0; j < m; j++)
        if (flags[(size_t)j * f->K + k] == state) {
            pick[count++] = j;
            flags[(size_t)j * f->K + k] = COMPUTED;
        }
    if (count)
        cluster_products(f, dots, rows, pick, count, k);
}

/* Squared residual of item i to cluster k from its products dk. */
static double residual(const fit *f, uint32_t i, uint32_t k, const float *dk)
{
    double r = f->norm2[i] - 2 * dk[0] + f->mu2[k];
    for (uint32_t q = 0; q < f->P; q++) {
        double w = dk[1 + q] - f->mub[(size_t)k * f->P + q];
        r -= w * w;
    }
    return r > 0 ? r : 0;
}

/* One chunk of a cluster's members (up to ASSIGN_BLOCK, gathered: members
 * of one cluster mostly hesitate between the same few others): each to
 * the cluster of least residual. With bounds, only the clusters an item may
 * prefer are computed, for that item alone: its own cluster, then every
 * cluster k whose lower bound for it is below its residual to its own (a
 * cluster of larger bound cannot be nearer); per cluster one product of
 * the rows that want it (on the bunny, order 5, K 64, P 8: about 5 clusters
 * per item, where the chunk's union of them was 15). The bounds move with
 * the clusters: the distance to
 * cluster k's subspace changes by at most |mu'_k - mu_k| + ||P'_k - P_k||
 * |x - mu_k| (triangle inequality on (I - P')(x - mu') - (I - P)(x - mu)),
 * and |x - mu_k| by at most |mu'_k - mu_k|; computed values reset them,
 * less (lower) or plus (upper) the float products' rounding. Where items
 * want more than half the clusters on average, one product with all of
 * them. Which products a chunk computes depends on its items and the
 * clusters alone, and a product is the same number whichever rows share
 * it (cpca_gemm.h). */
static void assign_fn(void *user, int thread, size_t item)
{
    fit *f = user;
    const uint32_t *idx = f->members + f->chunk_start[item];
    uint32_t m = f->chunk_start[item + 1] - f->chunk_start[item], K = f->K, nb = K * (f->P + 1);
    float *dots = f->scratch + (size_t)thread * f->scratch_stride;
    float *rows = f->rows + (size_t)thread * ASSIGN_BLOCK * f->dim;
    for (uint32_t j = 0; j < m; j++)
        memcpy(rows + (size_t)j * f->dim, f->X + (size_t)idx[j] * f->dim, sizeof(float) * f->dim);
    unsigned char *flags = f->flags + (size_t)thread * ASSIGN_BLOCK * K; /* [j][k] */
    uint32_t *pick = f->pick + (size_t)thread * ASSIGN_BLOCK;
    bool bounded = f->bounded && f->lower;
    if (bounded) {
        memset(flags, SKIPPED, (size_t)m * K);
        for (uint32_t j = 0; j < m; j++) {
            uint32_t i = idx[j];
            float *lw = f->lower + (size_t)i * K, *up = f->upper + (size_t)i * K;
            for (uint32_t k = 0; k < K; k++) {
                lw[k] = (float)((double)lw[k] - f->shift[k] - f->tilt[k] * up[k]);
                up[k] = (float)(((double)up[k] + f->shift[k]) * (1 + 1e-6));
            }
            flags[(size_t)j * K + f->assign[i]] = WANTED;
        }
        for (uint32_t j = 0; j < m; j++) /* the items' own clusters (one, mostly) */
            if (flags[(size_t)j * K + f->assign[idx[j]]] == WANTED)
                flagged_products(f, dots, rows, flags, m, f->assign[idx[j]], WANTED, pick);
        size_t pairs = m;
        for (uint32_t j = 0; j < m; j++) {
            uint32_t i = idx[j];
            uint32_t a = f->assign[i];
            double ra = sqrt(residual(f, i, a, dots + (size_t)j * nb + (size_t)a * (f->P + 1)));
            const float *lw = f->lower + (size_t)i * K;
            unsigned char *fj = flags + (size_t)j * K;
            for (uint32_t k = 0; k < K; k++)
                if (fj[k] == SKIPPED && f->count[k] && lw[k] < ra) {
                    fj[k] = WANTED;
                    pairs++;
                }
        }
        if (2 * pairs > (size_t)m * K)
            bounded = false;
        else
            for (uint32_t k = 0; k < K; k++)
                flagged_products(f, dots, rows, flags, m, k, WANTED, pick);
    }
    if (!bounded) {
        prt_cpca_gemm_nt_f(m, nb, f->dim, rows, f->dim, f->out->basis, f->dim, dots, nb);
        memset(flags, COMPUTED, (size_t)m * K);
    }
    for (uint32_t j = 0; j < m; j++) {
        uint32_t i = idx[j];
        const float *d = dots + (size_t)j * nb;
        const unsigned char *fj = flags + (size_t)j * K;
        float *lw = f->lower ? f->lower + (size_t)i * K : NULL, *up = f->upper ? f->upper + (size_t)i * K : NULL;
        uint32_t best = f->assign[i];
        double br = INFINITY;
        for (uint32_t k = 0; k < K; k++) {
            if (!f->count[k] && lw) /* in no bound until reseeded (then every bound is reset) */
                lw[k] = up[k] = 0;
            if (!f->count[k] || fj[k] != COMPUTED)
                continue;
            const float *dk = d + (size_t)k * (f->P + 1);
            double r = residual(f, i, k, dk);
            if (lw) {
                double margin = f->rounding * (f->norm2[i] + f->mu2[k]);
                lw[k] = (float)(sqrt(fmax(r - margin, 0)) * (1 - 1e-6));
                up[k] = (float)(sqrt(fmax(f->norm2[i] - 2 * dk[0] + f->mu2[k], 0) + margin) * (1 + 1e-6));
            }
            if (r < br) {
                br = r;
                best = k;
            }
        }
        f->next[i] = best;
        f->resid[i] = br;
    }
}

/* How far cluster k moved from prev: shift = |mu' - mu|, tilt >= ||P' - P||
 * for the orthogonal projectors on the old and new spans: with equal ranks
 * ||P' - P|| = ||(I - P') B^T|| for B's orthonormal rows (the largest
 * singular value, from the eigenvalues of R^T R, R = (I - P') B^T), and at
 * most 1 always. */
static void drift_fn(void *user, int thread, size_t item)
{
    fit *f = user;
    uint32_t k = (uint32_t)item, dim = f->dim, P = f->P;
    const float *old = f->prev + (size_t)k * (P + 1) * dim, *cur = cluster_block(f, k);
    f->shift[k] = sqrt(prt_cpca_dist2(old, cur, dim)) * (1 + 1e-6);
    uint32_t rank_old = 0, rank_cur = 0;
    for (uint32_t q = 0; q < P; q++) {
        rank_old += prt_cpca_dot(old + (size_t)(q + 1) * dim, old + (size_t)(q + 1) * dim, dim) > 0;
        rank_cur += prt_cpca_dot(cur + (size_t)(q + 1) * dim, cur + (size_t)(q + 1) * dim, dim) > 0;
    }
    f->tilt[k] = 1;
    if (rank_old != rank_cur || rank_old == 0) {
        if (rank_old == 0 && rank_cur == 0)
            f->tilt[k] = 0;
        return;
    }
    prt_cpca_work *work = f->work + thread;
    prt_cpca_work_reset(work);
    double *r = prt_cpca_work_take(work, sizeof(double) * rank_old * (size_t)dim);
    double *G = prt_cpca_work_take(work, sizeof(double) * rank_old * rank_old);
    double *ev = prt_cpca_work_take(work, sizeof(double) * rank_old);
    double *vec = prt_cpca_work_take(work, sizeof(double) * rank_old * rank_old);
    if (r && G && ev && vec) {
        for (uint32_t p = 0; p < rank_old; p++) {
            const float *b = old + (size_t)(p + 1) * dim;
            double *rp = r + (size_t)p * dim;
            for (uint32_t e = 0; e < dim; e++)
                rp[e] = b[e];
            for (uint32_t q = 0; q < rank_cur; q++) {
                const float *c = cur + (size_t)(q + 1) * dim;
                prt_cpca_sub_scaled_f(rp, c, prt_cpca_dot(b, c, dim), dim);
            }
        }
        prt_cpca_gemm_nt_d(rank_old, rank_old, dim, r, dim, r, dim, G, rank_old);
        if (prt_cpca_symmetric_eigen(G, rank_old, ev, vec))
            f->tilt[k] = fmin(1.0, sqrt(fmax(ev[rank_old - 1], 0)) + 1e-6); /* + the float rows' rounding */
    }
}

static void assign_progress(void *user, size_t done)
{
    fit *f = user;
    report(f, f->progress_base + f->progress_span * (double)done / (double)(f->progress_total ? f->progress_total : 1));
}

/* Empty clusters take the item of largest residual from a cluster of two
 * or more (the first of equals): sequential, in item order. */
static bool reseed_empty(fit *f)
{
    bool moved = false;
    memset(f->count, 0, sizeof *f->count * f->K);
    for (uint32_t i = 0; i < f->n; i++)
        f->count[f->next[i]]++;
    for (uint32_t k = 0; k < f->K; k++) {
        if (f->count[k])
            continue;
        uint32_t pick = UINT32_MAX;
        for (uint32_t i = 0; i < f->n; i++)
            if (f->count[f->next[i]] >= 2 && (pick == UINT32_MAX || f->resid[i] > f->resid[pick]))
                pick = i;
        if (pick == UINT32_MAX)
            return moved; /* fewer items than clusters */
        f->count[f->next[pick]]--;
        f->next[pick] = k;
        f->count[k] = 1;
        f->resid[pick] = 0;
        moved = true;
    }
    return moved;
}

/* The sampled fit: the CPCA iteration on the seeding's sample alone (every
 * sample_stride-th item, the same k-means++ centres in the same order),
 * then every item to its best cluster of that fit, bounded from the
 * seeding as a first assignment is (centre_bounds), so that what follows
 * (the last iterations and the final bases on every item) starts near the
 * end. */
static bool sampled_start(fit *f, int threads, prt_error *err)
{
    uint32_t ns = f->sample_count, dim = f->dim;
    float *Xs = malloc(sizeof(float) * (size_t)ns * dim);
    if (!Xs)
        return false;
    for (uint32_t j = 0; j < ns; j++)
        memcpy(Xs + (size_t)j * dim, f->X + (size_t)j * f->sample_stride * dim, sizeof(float) * dim);
    prt_compress_params sp = *f->p;
    sp.progress = NULL;
    sp.half = false;
    prt_cpca sub = {0};
    bool ok = prt_cpca_fit_from(Xs, ns, dim, f->K, f->P, &sp, f->stage, NULL, &sub, NULL, err);
    free(Xs);
    if (!ok)
        return false;
    memcpy(f->out->basis, sub.basis, sizeof(float) * (size_t)f->K * (f->P + 1) * dim);
    prt_cpca_free(&sub);
    for (uint32_t k = 0; k < f->K; k++)
        cluster_dots(f, k);
    f->bounded = centre_bounds(f, threads);
    gather(f);
    prt_parallel_for(threads, f->chunk_count, assign_fn, f, NULL, NULL);
    f->bounded = !reseed_empty(f);
    memcpy(f->assign, f->next, sizeof(uint32_t) * f->n);
    memset(f->changed, 1, f->K);
    return true;
}

static void weights_fn(void *user, int thread, size_t item)
{
    fit *f = user;
    uint32_t lo, hi;
    block_range(f, item, &lo, &hi);
    for (uint32_t i = lo; i < hi; i++) {
        const float *x = f->X + (size_t)i * f->dim, *b = cluster_block(f, f->assign[i]);
        float *w = f->out->weights + (size_t)i * f->P;
        for (uint32_t q = 0; q < f->P; q++) {
            double v = prt_cpca_dot(x, b + (size_t)(q + 1) * f->dim, f->dim) -
                       f->mub[(size_t)f->assign[i] * f->P + q];
            if (f->p->half) /* clamped as the writer clamps */
                v = prt_half_to_float(prt_float_to_half((float)fmax(fmin(v, 65504.0), -65504.0)));
            w[q] = (float)v;
        }
    }
}

bool prt_cpca_fit(const float *X, uint32_t n, uint32_t dim, uint32_t clusters, uint32_t pca,
                  const prt_compress_params *p, const char *stage, prt_cpca *out, int *iterations,
                  prt_error *err)
{
    return prt_cpca_fit_from(X, n, dim, clusters, pca, p, stage, NULL, out, iterations, err);
}

bool prt_cpca_fit_from(const float *X, uint32_t n, uint32_t dim, uint32_t clusters, uint32_t pca,
                       const prt_compress_params *p, const char *stage, const uint32_t *start, prt_cpca *out,
                       int *iterations, prt_error *err)
{
    for (uint32_t i = 0; start && i < n; i++)
        if (start[i] >= clusters)
            return prt_fail(err, "compress: starting cluster %u of item %u is not below %u", start[i], i, clusters);
    if (n == 0 || dim == 0 || clusters == 0 || clusters > n || pca > dim || pca > PRT_CPCA_MAX_PCA)
        return prt_fail(err, "compress: %u clusters and %u basis vectors do not fit %u items of %u values",
                        clusters, pca, n, dim);
    if (!prt_cpca_alloc(out, clusters, pca, n, dim))
        return prt_fail(err, "compress: out of memory");
    int threads = p->threads > 0 ? p->threads : prt_parallel_default_threads();
    fit f = {.X = X, .n = n, .dim = dim, .K = clusters, .P = pca, .out = out, .p = p, .stage = stage,
             .t0 = prt_now_seconds(), .frac0 = 0, .frac_span = 1};
    f.norm2 = malloc(sizeof(double) * n);
    f.mu2 = malloc(sizeof(double) * clusters);
    f.mub = malloc(sizeof(double) * ((size_t)clusters * pca + 1));
    f.count = malloc(sizeof(uint32_t) * clusters);
    f.start = malloc(sizeof(uint32_t) * clusters);
    f.members = malloc(sizeof(uint32_t) * n);
    f.assign = malloc(sizeof(uint32_t) * n);
    f.next = malloc(sizeof(uint32_t) * (n > clusters ? n : clusters));
    f.resid = malloc(sizeof(double) * n);
    f.dist = malloc(sizeof(double) * n);
    f.center_item = malloc(sizeof(uint32_t) * clusters);
    f.center_dist = malloc(sizeof(double) * clusters);
    f.centers = malloc(sizeof(float) * clusters * (size_t)dim);
    f.center2 = malloc(sizeof(double) * clusters);
    f.changed = malloc(clusters);
    f.stepped = calloc(clusters, 1);
    f.block = calloc((size_t)clusters * prt_cpca_block_rows(pca) * dim + 1, sizeof(float));
    f.work = calloc((size_t)threads, sizeof *f.work);
    if (f.changed)
        memset(f.changed, 1, clusters);
    f.scratch_stride = (size_t)ASSIGN_BLOCK * clusters * (pca + 1);
    f.scratch = malloc(sizeof(float) * f.scratch_stride * (size_t)threads);
    f.prev = malloc(sizeof(float) * ((size_t)clusters * (pca + 1) * dim));
    f.shift = malloc(sizeof(double) * clusters);
    f.tilt = malloc(sizeof(double) * clusters);
    f.flags = malloc((size_t)ASSIGN_BLOCK * clusters * (size_t)threads);
    f.pick = malloc(sizeof(uint32_t) * ASSIGN_BLOCK * (size_t)threads);
    f.chunk_start = malloc(sizeof(uint32_t) * ((size_t)n / ASSIGN_BLOCK + clusters + 1));
    f.rows = malloc(sizeof(float) * (size_t)ASSIGN_BLOCK * dim * (size_t)threads);
    if ((size_t)n * clusters <= BOUNDS_MAX_ENTRIES) {
        f.lower = malloc(sizeof(float) * (size_t)n * clusters);
        f.upper = malloc(sizeof(float) * (size_t)n * clusters);
    }
    /* 4 sqrt(dim) float roundings: the typical (random-walk) error of a
     * float dot product of dim terms, four times over */
    f.rounding = 4 * sqrt((double)dim) * 0x1p-24;
    bool ok = f.norm2 && f.mu2 && f.mub && f.count && f.start && f.members && f.assign && f.next && f.resid &&
              f.dist && f.scratch && f.changed && f.block && f.work && f.stepped && f.center_item && f.center_dist && f.centers && f.center2 &&
              f.prev && f.shift && f.tilt && f.flags && f.pick && f.chunk_start && f.rows && (f.lower != NULL) == (f.upper != NULL);
    double last_total = INFINITY;
    int iters = p->iterations > 0 ? p->iterations : PRT_COMPRESS_DEFAULT_ITERATIONS, it = 0;
    bool sampled = false;
    if (ok) {
        prt_parallel_for(threads, blocks(&f), norm_fn, &f, NULL, NULL);
        if (start)
            memcpy(f.assign, start, sizeof(uint32_t) * n);
        else
            seed(&f, threads);
        sampled = !start && f.lower && !p->joint && dim >= SAMPLED_MIN_DIM &&
                  (size_t)f.sample_count * SAMPLED_MIN_ITEMS <= n &&
                  f.sample_count >= (size_t)SAMPLED_PER_CLUSTER * clusters;
        if (sampled) {
            f.failed = !sampled_start(&f, threads, err);
            iters = iters < SAMPLED_ITERATIONS ? iters : SAMPLED_ITERATIONS;
        }
        for (it = 0; it < iters && !f.failed; it++) {
            gather(&f);
            f.step = true;
            if (f.bounded) {
                memcpy(f.prev, out->basis, sizeof(float) * (size_t)clusters * (pca + 1) * dim);
                prt_parallel_for(threads, clusters, update_fn, &f, NULL, NULL);
                prt_parallel_for(threads, clusters, drift_fn, &f, NULL, NULL);
            } else {
                prt_parallel_for(threads, clusters, update_fn, &f, NULL, NULL);
                if (it == 0 && !start && !sampled && f.lower) /* the clusters of the seeding */
                    f.bounded = centre_bounds(&f, threads);
            }
            size_t assign_blocks = f.chunk_count;
            f.progress_total = assign_blocks;
            f.progress_base = 0.1 + 0.9 * (it + 0.2) / iters;
            f.progress_span = 0.9 * 0.8 / iters;
            prt_parallel_for(threads, assign_blocks, assign_fn, &f, p->progress ? assign_progress : NULL, NULL);
            double total = 0; /* before reseeding: the residual of the best clusters */
            for (uint32_t i = 0; i < n; i++)
                total += f.resid[i];
            f.bounded = f.lower && !reseed_empty(&f); /* a reseeded cluster was in no item's bounds */
            uint32_t moved = 0;
            for (uint32_t i = 0; i < n; i++)
                if (f.next[i] != f.assign[i]) {
                    moved++;
                    f.changed[f.next[i]] = f.changed[f.assign[i]] = 1;
                }
            memcpy(f.assign, f.next, sizeof(uint32_t) * n);
            bool converged = !(last_total - total > CONVERGED * last_total);
            last_total = total;
            if (moved == 0) {
                it++;
                break;
            }
            if (converged && it > 0) {
                it++;
                break; /* the update after the loop fits the bases to this assignment */
            }
        }
        /* The final bases converged (those of steps recomputed). */
        for (uint32_t k = 0; k < clusters; k++)
            if (f.stepped[k])
                f.changed[k] = 1;
        f.step = false;
        if (!f.failed) {
            gather(&f);
            prt_parallel_for(threads, clusters, update_fn, &f, NULL, NULL);
        }
        ok = !f.failed;
    }
    if (ok) {
        if (p->half) { /* what the file will hold; the weights are fitted to it */
            size_t nb = (size_t)clusters * (pca + 1) * dim;
            for (size_t e = 0; e < nb; e++)
                out->basis[e] = prt_half_to_float(prt_float_to_half(out->basis[e]));
            for (uint32_t k = 0; k < clusters; k++)
                cluster_dots(&f, k);
        }
        memcpy(out->cluster, f.assign, sizeof(uint32_t) * n);
        prt_parallel_for(threads, blocks(&f), weights_fn, &f, NULL, NULL);
        report(&f, 1.0);
    }
    free(f.norm2);
    free(f.mu2);
    free(f.mub);
    free(f.count);
    free(f.start);
    free(f.members);
    free(f.assign);
    free(f.next);
    free(f.resid);
    free(f.dist);
    free(f.center_item);
    free(f.center_dist);
    free(f.centers);
    free(f.center2);
    free(f.scratch);
    free(f.changed);
    free(f.block);
    for (int t = 0; f.work && t < threads; t++)
        prt_cpca_work_free(f.work + t);
    free(f.work);
    free(f.stepped);
    free(f.prev);
    free(f.shift);
    free(f.tilt);
    free(f.flags);
    free(f.pick);
    free(f.chunk_start);
    free(f.rows);
    free(f.lower);
    free(f.upper);
    if (iterations)
        *iterations = it;
    if (!ok) {
        prt_cpca_free(out);
        return prt_fail(err, "compress: out of memory or the eigensolver failed");
    }
    return true;
}
