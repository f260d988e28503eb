/* Sample directions and SH evaluation for the bake (bake_internal.h). */
#include <math.h>
#include <stdlib.h>

#include "bake/bake_internal.h"

bool prt_bake_samples_init(prt_bake_samples *s, int count, prt_error *err)
{
    s->count = count;
    s->u = malloc(sizeof(float) * (size_t)count);
    s->cos_phi = malloc(sizeof(float) * (size_t)count);
    s->sin_phi = malloc(sizeof(float) * (size_t)count);
    if (!s->u || !s->cos_phi || !s->sin_phi) {
        prt_bake_samples_free(s);
        return prt_fail(err, "bake: out of memory for %d sample directions", count);
    }
    for (int i = 0; i < count; i++) {
        /* Radical inverse in base 2 by bit reversal of the 32-bit index. */
        uint32_t v = (uint32_t)i;
        v = ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
        v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
        v = ((v >> 4) & 0x0F0F0F0Fu) | ((v & 0x0F0F0F0Fu) << 4);
        v = ((v >> 8) & 0x00FF00FFu) | ((v & 0x00FF00FFu) << 8);
        v = (v >> 16) | (v << 16);
        double phi = 2 * M_PI * (double)v * (1.0 / 4294967296.0);
        s->u[i] = (float)((double)i / count);
        s->cos_phi[i] = (float)cos(phi);
        s->sin_phi[i] = (float)sin(phi);
    }
    return true;
}

void prt_bake_samples_free(prt_bake_samples *s)
{
    free(s->u);
    free(s->cos_phi);
    free(s->sin_phi);
    s->u = s->cos_phi = s->sin_phi = NULL;
    s->count = 0;
}

static uint64_t splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

void prt_bake_hash2(uint32_t seed, uint32_t point, float out[2])
{
    uint64_t h = splitmix64(((uint64_t)seed << 32) ^ point ^ 0x5851F42D4C957F2Dull);
    h = splitmix64(h);
    /* 24 bits each: exactly representable in float, strictly below 1. */
    out[0] = (float)(h >> 40) * (1.0f / 16777216.0f);
    out[1] = (float)((h >> 8) & 0xFFFFFFu) * (1.0f / 16777216.0f);
}

void prt_bake_frame_init(prt_bake_frame *f, const float origin[3], const float n[3], uint32_t seed,
                         uint32_t point, int uniform)
{
    for (int k = 0; k < 3; k++) {
        f->origin[k] = origin[k];
        f->n[k] = n[k];
    }
    /* Branchless orthonormal basis (Duff et al. 2017). */
    float sign = copysignf(1.0f, n[2]);
    float a = -1.0f / (sign + n[2]);
    float b = n[0] * n[1] * a;
    float t0[3] = {1.0f + sign * n[0] * n[0] * a, sign * b, -sign * n[0]};
    float b0[3] = {b, sign + n[1] * n[1] * a, -n[1]};
    float h[2];
    prt_bake_hash2(seed, point, h);
    /* The shift of the azimuth coordinate is a rotation of the frame. */
    double ang = 2 * M_PI * (double)h[1];
    float c = (float)cos(ang), s = (float)sin(ang);
    for (int k = 0; k < 3; k++) {
        f->t[k] = c * t0[k] + s * b0[k];
        f->b[k] = -s * t0[k] + c * b0[k];
    }
    f->shift = h[0];
    f->uniform = uniform;
}

void prt_bake_sh_init(prt_bake_sh *t, int order)
{
    t->order = order;
    double nmm = 0.28209479177387814;
    for (int m = 0; m < order; m++) {
        if (m > 0)
            nmm *= sqrt((double)(2 * m + 1) / (double)(2 * m));
        t->nmm[m] = (float)(m ? nmm * sqrt(2.0) : nmm);
        t->c1[m] = (float)sqrt((double)(2 * m + 3));
        for (int l = 0; l < order; l++) {
            double a = 0, ab = 0;
            if (l >= m + 2) {
                a = sqrt((double)(4 * l * l - 1) / (double)(l * l - m * m));
                ab = a * sqrt((double)((l - 1) * (l - 1) - m * m) / (double)(4 * (l - 1) * (l - 1) - 1));
            }
            t->a[m][l] = (float)a;
            t->b[m][l] = (float)ab;
        }
    }
}

void prt_bake_sh_eval(const prt_bake_sh *t, const float dir[3], float *out)
{
    const float x = dir[0], y = dir[1], z = dir[2];
    const int order = t->order;
    float c = 1, s = 0; /* Re, Im of (x + iy)^m */
    for (int m = 0; m < order; m++) {
        if (m > 0) {
            float c2 = c * x - s * y;
            s = c * y + s * x;
            c = c2;
        }
        /* N_lm with sqrt(2) folded into nmm for m > 0. */
        float p2 = t->nmm[m], p1;
        int base = m * (m + 1);
        out[base + m] = p2 * c;
        if (m > 0)
            out[base - m] = p2 * s;
        if (m + 1 >= order)
            continue;
        p1 = t->c1[m] * z * p2;
        base = (m + 1) * (m + 2);
        out[base + m] = p1 * c;
        if (m > 0)
            out[base - m] = p1 * s;
        for (int l = m + 2; l < order; l++) {
            float n = t->a[m][l] * z * p1 - t->b[m][l] * p2;
            p2 = p1;
            p1 = n;
            base = l * (l + 1);
            out[base + m] = n * c;
            if (m > 0)
                out[base - m] = n * s;
        }
    }
}
