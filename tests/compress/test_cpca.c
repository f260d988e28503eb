/* The CPCA fit against cases with an exact answer:
 *   - items exactly of rank P about K well-separated means reconstruct
 *     exactly with K clusters and P basis vectors;
 *   - K = number of items, or P = the full dimension, reproduce every item;
 *   - so do fits started from the generating clusters (prt_cpca_fit_from);
 *   - the result is bit-identical for 1, 2 and 3 threads;
 *   - --target-error's choice meets the target, and one basis vector fewer
 *     at the same K does not; the search (fits started from each other's
 *     clusters) gives the same answer on 1 and 2 threads;
 *   - the iterative (block Krylov) cluster basis, cold and warm-started,
 *     agrees with the direct solve (Eigen, limit derived below), and a fit
 *     large enough to take it is bit-identical for 1 and 2 threads;
 *   - a fit large enough to be sampled first (40,000 items of 256 values,
 *     at least four times the seeding's sample: cpca_fit.c) is exact on rank-P data with
 *     the generating clusters, and bit-identical for 1 and 2 threads on
 *     noisy data.
 * "Exact" here is float arithmetic: an item x stored as floats (relative
 * rounding u = 2^-24 = 6e-8 per value), its mean and basis stored as
 * floats too, the weights computed in double from float inputs. The
 * reconstruction mu + sum_p w_p b_p then has a relative error of a few u
 * per term: with P + 1 <= 9 terms of magnitude <= |x| each, at most about
 * 2 (P + 1) u |x| = 1.1e-6 |x|; the limits below are 2e-6 (relative
 * Frobenius and worst item). A wrong cluster or a missing direction gives
 * errors of order 1 on this data. */
#include "test.h"

#include "compress/compress.h"
#include "compress/cpca_basis.h"

static uint32_t rng_state = 12345;

static double rnd(void) /* uniform in [-1, 1) */
{
    rng_state = rng_state * 1664525u + 1013904223u;
    return (double)(rng_state >> 8) / 8388608.0 - 1.0;
}

/* n items of dim values: cluster c = i % K, mean 10 e_c (separated by 14),
 * plus P random directions of that cluster with weights in [-1, 1]. */
static float *rank_p_data(uint32_t n, uint32_t dim, uint32_t K, uint32_t P)
{
    float *X = calloc((size_t)n * dim, sizeof *X);
    double *dirs = malloc(sizeof(double) * K * P * dim);
    for (size_t e = 0; e < (size_t)K * P * dim; e++)
        dirs[e] = rnd() * 0.3;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t c = i % K;
        X[(size_t)i * dim + c] = 10.0f;
        for (uint32_t p = 0; p < P; p++) {
            double w = rnd();
            for (uint32_t e = 0; e < dim; e++)
                X[(size_t)i * dim + e] += (float)(w * dirs[((size_t)c * P + p) * dim + e]);
        }
    }
    free(dirs);
    return X;
}

static bool same_fit(const prt_cpca *a, const prt_cpca *b)
{
    return a->clusters == b->clusters && a->pca == b->pca &&
           memcmp(a->cluster, b->cluster, sizeof(uint32_t) * a->items) == 0 &&
           memcmp(a->weights, b->weights, sizeof(float) * a->items * a->pca) == 0 &&
           memcmp(a->basis, b->basis, sizeof(float) * a->clusters * (a->pca + 1) * a->dim) == 0;
}

int main(void)
{
    prt_error err;
    const uint32_t n = 600, dim = 40, K = 6, P = 3;
    float *X = rank_p_data(n, dim, K, P);
    prt_compress_params p = {.pca = -1};

    /* Exact rank P per cluster: 100 items per cluster > 40 dimensions (the
     * scatter-matrix form), then 12 per cluster (the Gram form). */
    prt_cpca c;
    p.threads = 2;
    CHECK(prt_cpca_fit(X, n, dim, K, P, &p, "test", &c, NULL, &err), "fit: %s", err.message);
    prt_cpca_measure(&c, X, 2);
    CHECK(c.rel_error < 2e-6 && c.worst_error < 2e-6, "rank-%u clusters: relative error %g, worst %g (limit 2e-6)",
          P, c.rel_error, c.worst_error);
    uint32_t wrong = 0;
    for (uint32_t i = 0; i < n; i++)
        wrong += c.cluster[i] != c.cluster[i % K];
    CHECK(wrong == 0, "%u items not clustered with their generating cluster", wrong);
    /* Started from the generating clusters (prt_cpca_fit_from): exact too,
     * with those clusters. */
    uint32_t *truth = malloc(sizeof(uint32_t) * n);
    for (uint32_t i = 0; i < n; i++)
        truth[i] = i % K;
    prt_cpca from;
    CHECK(prt_cpca_fit_from(X, n, dim, K, P, &p, "test", truth, &from, NULL, &err), "fit from: %s", err.message);
    prt_cpca_measure(&from, X, 2);
    CHECK(from.rel_error < 2e-6 && from.worst_error < 2e-6 && memcmp(from.cluster, truth, sizeof(uint32_t) * n) == 0,
          "fit from the generating clusters: relative error %g, worst %g (limit 2e-6), clusters %s", from.rel_error,
          from.worst_error, memcmp(from.cluster, truth, sizeof(uint32_t) * n) == 0 ? "kept" : "changed");
    truth[0] = K; /* a cluster id out of range */
    CHECK(!prt_cpca_fit_from(X, n, dim, K, P, &p, "test", truth, &from, NULL, &err), "cluster id %u accepted", K);
    prt_cpca_free(&from);
    free(truth);
    /* With P - 1 directions the same data cannot be exact. */
    prt_cpca fewer;
    CHECK(prt_cpca_fit(X, n, dim, K, P - 1, &p, "test", &fewer, NULL, &err), "fit: %s", err.message);
    prt_cpca_measure(&fewer, X, 2);
    CHECK(fewer.rel_error > 1e-3, "P - 1 directions: relative error %g should be far from 0", fewer.rel_error);
    prt_cpca_free(&fewer);

    float *Xs = rank_p_data(24, dim, 2, P); /* 12 items per cluster < 40 dims: Gram form */
    prt_cpca g;
    CHECK(prt_cpca_fit(Xs, 24, dim, 2, P, &p, "test", &g, NULL, &err), "fit: %s", err.message);
    prt_cpca_measure(&g, Xs, 1);
    CHECK(g.rel_error < 2e-6 && g.worst_error < 2e-6, "Gram form: relative error %g, worst %g", g.rel_error,
          g.worst_error);
    prt_cpca_free(&g);

    /* One cluster per item: exact with P = 0 (the mean of one float item is
     * the item). The full dimension at K = 1: exact to rounding. */
    prt_cpca one;
    CHECK(prt_cpca_fit(Xs, 24, dim, 24, 0, &p, "test", &one, NULL, &err), "fit: %s", err.message);
    prt_cpca_measure(&one, Xs, 2);
    CHECK(one.rel_error == 0 && one.worst_error == 0, "K = items: error %g, worst %g (expected 0)", one.rel_error,
          one.worst_error);
    prt_cpca_free(&one);
    float *R = malloc(sizeof(float) * 30 * 8);
    for (int e = 0; e < 30 * 8; e++)
        R[e] = (float)rnd();
    prt_cpca full;
    CHECK(prt_cpca_fit(R, 30, 8, 1, 8, &p, "test", &full, NULL, &err), "fit: %s", err.message);
    prt_cpca_measure(&full, R, 2);
    /* 9 terms of magnitude <= |x|: 2 * 9 u = 1.1e-6. */
    CHECK(full.rel_error < 2e-6 && full.worst_error < 2e-6, "P = dim: error %g, worst %g", full.rel_error,
          full.worst_error);
    prt_cpca_free(&full);

    /* Thread count: bit-identical results (noisy data so that assignments
     * are close calls). */
    float *N = malloc(sizeof(float) * n * dim);
    for (size_t e = 0; e < (size_t)n * dim; e++)
        N[e] = X[e] + (float)(0.5 * rnd());
    prt_cpca t1, t2, t3;
    p.threads = 1;
    bool ok = prt_cpca_fit(N, n, dim, 8, 4, &p, "test", &t1, NULL, &err);
    p.threads = 2;
    ok = ok && prt_cpca_fit(N, n, dim, 8, 4, &p, "test", &t2, NULL, &err);
    p.threads = 3;
    ok = ok && prt_cpca_fit(N, n, dim, 8, 4, &p, "test", &t3, NULL, &err);
    CHECK(ok, "fits: %s", err.message);
    if (ok) {
        CHECK(same_fit(&t1, &t2) && same_fit(&t1, &t3), "1, 2 and 3 threads give different fits");
        prt_cpca_free(&t1);
        prt_cpca_free(&t2);
        prt_cpca_free(&t3);
    }

    /* --target-error through a transfer: order 2, one channel, glossy
     * matrices (16 values) = the noisy items' first 16 values. */
    prt_transfer t = {.order = 2, .channels = 1, .vertex_count = n, .glossy_count = n};
    t.diffuse = calloc((size_t)n * 4, sizeof(float));
    t.glossy = malloc(sizeof(float) * n * 16);
    t.glossy_slot = malloc(sizeof(int32_t) * n);
    for (uint32_t i = 0; i < n; i++) {
        memcpy(t.glossy + (size_t)i * 16, N + (size_t)i * dim, sizeof(float) * 16);
        t.glossy_slot[i] = (int32_t)i;
    }
    prt_compress_params tp = {.clusters = 4, .pca = -1, .target_error = 0.05, .threads = 2};
    prt_compress_stats st;
    CHECK(prt_compress_transfer(&t, &tp, &st, &err), "target: %s", err.message);
    if (t.glossy_cpca) {
        const prt_cpca *gc = t.glossy_cpca;
        CHECK(gc->rel_error <= 0.05, "target 0.05: got %g with K %u P %u", gc->rel_error, gc->clusters, gc->pca);
        if (gc->pca > 0) {
            prt_cpca less;
            p.threads = 2;
            CHECK(prt_cpca_fit(t.glossy, n, 16, gc->clusters, gc->pca - 1, &p, "test", &less, NULL, &err), "%s",
                  err.message);
            prt_cpca_measure(&less, t.glossy, 2);
            CHECK(less.rel_error > 0.05, "P - 1 = %u already meets the target (%g): P was not the smallest",
                  gc->pca - 1, less.rel_error);
            prt_cpca_free(&less);
        }
        printf("target 0.05: K %u, P %u, error %.4g, %d fits\n", gc->clusters, gc->pca, gc->rel_error, st.fits);
        /* The search's fits start from each other's clusters: still the
         * same answer on one thread. */
        prt_cpca *two = t.glossy_cpca;
        t.glossy_cpca = NULL;
        tp.threads = 1;
        CHECK(prt_compress_transfer(&t, &tp, &st, &err), "target: %s", err.message);
        CHECK(t.glossy_cpca && same_fit(t.glossy_cpca, two), "the --target-error search differs on 1 and 2 threads");
        prt_cpca_destroy(&two);
    }
    prt_transfer_free(&t);

    /* Iterative against direct basis: 400 items of 300 values (large enough
     * that the Krylov iteration is chosen), six directions of standard
     * deviation 1.0, 0.9, .. 0.5 plus isotropic noise of 0.05: eigenvalue
     * gaps between the first seven are at least 0.11 theta_1 (0.36 - 0.25
     * and the last to the noise's 0.0025 + sampling). The iteration stops at
     * residual 1e-7 theta_1 (cpca_basis.c), so each direction is within
     * 1e-7 / 0.11 = 9e-7 of the exact one, plus float storage (6e-8 each):
     * limit 1.5e-6 on every component. The warm start: the same with 40
     * members left out, from the block the first call left. */
    {
        const uint32_t km = 400, kd = 300, kp = 6;
        float *K6 = malloc(sizeof(float) * km * kd);
        double *dirs = malloc(sizeof(double) * kp * kd);
        for (size_t e = 0; e < (size_t)kp * kd; e++)
            dirs[e] = rnd();
        for (uint32_t j = 0; j < kp; j++) { /* orthonormal directions */
            double *v = dirs + (size_t)j * kd;
            for (uint32_t q = 0; q < j; q++) {
                double d = 0;
                for (uint32_t e = 0; e < kd; e++)
                    d += v[e] * dirs[(size_t)q * kd + e];
                for (uint32_t e = 0; e < kd; e++)
                    v[e] -= d * dirs[(size_t)q * kd + e];
            }
            double nn = 0;
            for (uint32_t e = 0; e < kd; e++)
                nn += v[e] * v[e];
            for (uint32_t e = 0; e < kd; e++)
                v[e] /= sqrt(nn);
        }
        for (uint32_t i = 0; i < km; i++) { /* weights uniform, variance 1: sqrt(3) rnd() */
            double wj[6];
            for (uint32_t j = 0; j < kp; j++)
                wj[j] = (1.0 - 0.1 * j) * sqrt(3.0) * rnd();
            for (uint32_t e = 0; e < kd; e++) {
                double x = 0.05 * sqrt(3.0) * rnd();
                for (uint32_t j = 0; j < kp; j++)
                    x += wj[j] * dirs[(size_t)j * kd + e];
                K6[(size_t)i * kd + e] = (float)x;
            }
        }
        uint32_t *idx = malloc(sizeof(uint32_t) * km);
        for (uint32_t i = 0; i < km; i++)
            idx[i] = i;
        float *block = calloc((size_t)prt_cpca_block_rows(kp) * kd, sizeof(float));
        float *mi = malloc(sizeof(float) * kd), *bi = malloc(sizeof(float) * kp * kd);
        float *md = malloc(sizeof(float) * kd), *bd = malloc(sizeof(float) * kp * kd);
        for (int pass = 0; pass < 2; pass++) {
            uint32_t mm = pass == 0 ? km : km - 40;
            const uint32_t *ii = pass == 0 ? idx : idx + 40;
            CHECK(prt_cpca_cluster_basis(K6, kd, ii, mm, kp, mi, bi, block, false, NULL), "iterative basis failed");
            CHECK(prt_cpca_cluster_basis_direct(K6, kd, ii, mm, kp, md, bd), "direct basis failed");
            double worst = 0;
            for (size_t e = 0; e < (size_t)kp * kd; e++)
                worst = fmax(worst, fabs((double)bi[e] - bd[e]));
            CHECK(worst <= 1.5e-6, "%s iterative basis differs from the direct one by %g (limit 1.5e-6)",
                  pass == 0 ? "cold" : "warm", worst);
            printf("%s Krylov basis: largest difference from the direct solve %.3g\n", pass == 0 ? "cold" : "warm", worst);
        }
        /* Thread count with the iterative bases: two clusters of 500. */
        float *K2 = malloc(sizeof(float) * 1000 * kd);
        for (uint32_t i = 0; i < 1000; i++)
            for (uint32_t e = 0; e < kd; e++)
                K2[(size_t)i * kd + e] = K6[(size_t)(i % km) * kd + e] + (i % 2 ? 3.0f : 0.0f) + (float)(0.1 * rnd());
        prt_cpca k1, k2;
        p.threads = 1;
        bool kok = prt_cpca_fit(K2, 1000, kd, 2, 4, &p, "test", &k1, NULL, &err);
        p.threads = 2;
        kok = kok && prt_cpca_fit(K2, 1000, kd, 2, 4, &p, "test", &k2, NULL, &err);
        CHECK(kok, "fits: %s", err.message);
        if (kok) {
            CHECK(same_fit(&k1, &k2), "1 and 2 threads give different fits (iterative bases)");
            prt_cpca_free(&k1);
            prt_cpca_free(&k2);
        }
        free(K2);
        free(K6);
        free(dirs);
        free(idx);
        free(block);
        free(mi);
        free(bi);
        free(md);
        free(bd);
    }
    {
        /* The sampled fit (the iteration on the seeding's sample of 8000,
         * then every item assigned and a few full iterations). */
        const uint32_t sn = 40000, sd = 256, sk = 8, sp = 2; /* (sampled from 256 values an item) */
        float *S = rank_p_data(sn, sd, sk, sp);
        /* The spread about each mean a quarter (exact in float: the
         * directions' 0.3 per value spans ~2.8 at 256 values, close enough to
         * the means' 14 for k-means++ to put two centres in one cluster now
         * and then, a local minimum no CPCA iteration leaves). */
        for (uint32_t i = 0; i < sn; i++)
            for (uint32_t e = 0; e < sd; e++) {
                float *x = S + (size_t)i * sd + e, m = e == i % sk ? 10.0f : 0.0f;
                *x = m + 0.25f * (*x - m);
            }
        prt_cpca s1, s2;
        p.threads = 2;
        CHECK(prt_cpca_fit(S, sn, sd, sk, sp, &p, "test", &s1, NULL, &err), "sampled fit: %s", err.message);
        prt_cpca_measure(&s1, S, 2);
        uint32_t off = 0;
        for (uint32_t i = 0; i < sn; i++)
            off += s1.cluster[i] != s1.cluster[i % sk];
        CHECK(s1.rel_error < 2e-6 && s1.worst_error < 2e-6 && off == 0,
              "sampled fit of rank-%u clusters: relative error %g, worst %g (limit 2e-6), %u items off their cluster",
              sp, s1.rel_error, s1.worst_error, off);
        prt_cpca_free(&s1);
        for (size_t e = 0; e < (size_t)sn * sd; e++)
            S[e] += (float)(0.5 * rnd());
        p.threads = 1;
        bool sok = prt_cpca_fit(S, sn, sd, sk, 4, &p, "test", &s1, NULL, &err);
        p.threads = 2;
        sok = sok && prt_cpca_fit(S, sn, sd, sk, 4, &p, "test", &s2, NULL, &err);
        CHECK(sok, "sampled fits: %s", err.message);
        if (sok) {
            CHECK(same_fit(&s1, &s2), "1 and 2 threads give different sampled fits");
            prt_cpca_free(&s1);
            prt_cpca_free(&s2);
        }
        free(S);
    }
    prt_cpca_free(&c);
    free(X);
    free(Xs);
    free(R);
    free(N);
    return prt_test_end("test_cpca");
}
