/* The approximation error of a fit against the items it approximates:
 * relative Frobenius error over all items and the worst item (what the file
 * records and prt info shows), and, for --target-error, the error of every
 * truncation to fewer basis vectors of the same clusters. */
#include <math.h>
#include <stdlib.h>

#include "compress/compress.h"
#include "compress/cpca_kernels.h"
#include "core/parallel.h"

typedef struct measure {
    const prt_cpca *c;
    const float *X;
    double *r2, *x2; /* per item */
    float *scratch;  /* per thread: dim floats */
} measure;

static void measure_fn(void *user, int thread, size_t item)
{
    measure *m = user;
    uint32_t i = (uint32_t)item, dim = m->c->dim;
    float *rec = m->scratch + (size_t)thread * dim;
    const float *x = m->X + (size_t)i * dim;
    prt_cpca_reconstruct(m->c, i, rec);
    m->r2[i] = prt_cpca_dist2(x, rec, dim);
    m->x2[i] = prt_cpca_dot(x, x, dim);
}

void prt_cpca_error_summary(const double *r2, const double *x2, size_t stride, uint32_t n, const int32_t *slot,
                            prt_cpca *c)
{
    double r = 0, x = 0, worst = 0;
    uint32_t count = 0, wi = 0;
    for (uint32_t i = 0; i < n; i++)
        if (!slot || slot[i] >= 0) {
            r += r2[i * stride];
            x += x2[i * stride];
            count++;
        }
    /* Relative to the item's norm, floored at the RMS norm: an item near
     * zero (a vertex in full shadow) is judged by the scale of the others
     * instead of giving an infinite ratio. */
    double floor2 = count ? x / count : 0;
    for (uint32_t i = 0; i < n; i++) {
        if (slot && slot[i] < 0)
            continue;
        double n2 = x2[i * stride] > floor2 ? x2[i * stride] : floor2;
        double e = n2 > 0 ? sqrt(r2[i * stride] / n2) : (r2[i * stride] > 0 ? INFINITY : 0);
        if (e > worst) {
            worst = e;
            wi = slot ? (uint32_t)slot[i] : i;
        }
    }
    c->rel_error = (float)(x > 0 ? sqrt(r / x) : (r > 0 ? INFINITY : 0));
    c->worst_error = (float)worst;
    c->worst_item = wi;
}

void prt_cpca_measure(prt_cpca *c, const float *X, int threads)
{
    if (threads <= 0)
        threads = prt_parallel_default_threads();
    measure m = {c, X, malloc(sizeof(double) * c->items), malloc(sizeof(double) * c->items),
                 malloc(sizeof(float) * (size_t)c->dim * PRT_PARALLEL_MAX_THREADS)};
    if (!m.r2 || !m.x2 || !m.scratch) {
        /* Unknown: reported as infinite rather than as a small number. */
        c->rel_error = c->worst_error = INFINITY;
        c->worst_item = 0;
    } else {
        prt_parallel_for(threads, c->items, measure_fn, &m, NULL, NULL);
        prt_cpca_error_summary(m.r2, m.x2, 1, c->items, NULL, c);
    }
    free(m.r2);
    free(m.x2);
    free(m.scratch);
}
