/* Paths of the reference path tracer: the estimator of CONVENTIONS.md's exit
 * radiance (strategies in reference.h). Camera rays and secondary rays
 * (shadow and indirect), the two estimators that shade a point (with the
 * SH-reconstructed light of env_order, and with the full map by MIS of
 * environment and lobe samples, optionally with the control variate), their
 * bounces, and prt_reference_exit_radiance, the same estimator at a given
 * point. The light it samples and looks up is ref_light.c; the shading data
 * at a hit come from ref_scene.c. */
#include <math.h>
#include <string.h>

#include "core/rotation.h"
#include "reference/reference_internal.h"

/* ---- Sampling ------------------------------------------------------------- */

/* Orthonormal basis around unit n (Duff et al. 2017). */
static void basis(const double n[3], double t[3], double b[3])
{
    double sign = copysign(1.0, n[2]);
    double a = -1.0 / (sign + n[2]);
    double c = n[0] * n[1] * a;
    t[0] = 1.0 + sign * n[0] * n[0] * a;
    t[1] = sign * c;
    t[2] = -sign * n[0];
    b[0] = c;
    b[1] = sign + n[1] * n[1] * a;
    b[2] = -n[1];
}

static void from_local(const double n[3], double x, double y, double z, double out[3])
{
    double t[3], b[3];
    basis(n, t, b);
    for (int i = 0; i < 3; i++)
        out[i] = x * t[i] + y * b[i] + z * n[i];
}

/* Cosine-weighted direction about n; returns cos. */
static double sample_cosine(const double n[3], prt_ref_rng *rng, double w[3])
{
    double u1 = prt_ref_rand(rng), u2 = prt_ref_rand(rng);
    double r = sqrt(u1), phi = 2.0 * M_PI * u2;
    double z = sqrt(fmax(0.0, 1.0 - u1));
    from_local(n, r * cos(phi), r * sin(phi), z, w);
    return z;
}

/* The normalised Phong lobe P_s(t) = (s + 1) / (2 pi) max(t, 0)^s. */
static double phong(double s, double t)
{
    return t > 0 ? (s + 1.0) / (2.0 * M_PI) * pow(t, s) : 0.0;
}

/* A direction with density P_s(R.w) about R. */
static void sample_phong(const double r[3], double s, prt_ref_rng *rng, double w[3])
{
    double u1 = prt_ref_rand(rng), u2 = prt_ref_rand(rng);
    /* cos = u^(1/(s+1)) with u in (0, 1]: exp(log(u) / (s + 1)) keeps large s exact. */
    double ct = exp(log(1.0 - u1) / (s + 1.0));
    double st = sqrt(fmax(0.0, 1.0 - ct * ct)), phi = 2.0 * M_PI * u2;
    from_local(r, st * cos(phi), st * sin(phi), ct, w);
}

static double power_heuristic(double pa, double pb)
{
    double a = pa * pa, b = pb * pb;
    return a + b > 0 ? a / (a + b) : 0.0;
}

/* Order-N truncated zonal kernel K_N(t) = sum_l f_l (2l + 1) / (4 pi) P_l(t). */
static double zonal_kernel(const double *f, int order, double t)
{
    double p0 = 1, p1 = t, sum = f[0] / (4.0 * M_PI);
    if (order > 1)
        sum += f[1] * 3.0 / (4.0 * M_PI) * t;
    for (int l = 2; l < order; l++) {
        double p2 = ((2 * l - 1) * t * p1 - (l - 1) * p0) / l;
        sum += f[l] * (2 * l + 1) / (4.0 * M_PI) * p2;
        p0 = p1;
        p1 = p2;
    }
    return sum;
}

/* ---- Rays ----------------------------------------------------------------- */

/* The direction a hit reached along w sends its light back along: -w under
 * glossy-interreflected (the hit's whole exit radiance, glossy lobe too), NULL
 * under interreflected (its diffuse radiance only). */
static const double *toward_origin(const prt_reference *ref, const double w[3], double wo[3])
{
    if (ref->opt.policy != PRT_POLICY_GLOSSY_INTERREFLECTED)
        return NULL;
    for (int i = 0; i < 3; i++)
        wo[i] = -w[i];
    return wo;
}

enum { RAY_ESCAPED, RAY_HIT, RAY_BLOCKED };

/* Follows a secondary ray from s along w. With want_hit, a hit on a visible
 * side fills q (RAY_HIT); otherwise any hit is RAY_BLOCKED. */
static int trace(const prt_reference *ref, const prt_ref_surface *s, const double w[3],
                 bool want_hit, prt_ref_surface *q)
{
    if (ref->opt.policy == PRT_POLICY_UNSHADOWED)
        return RAY_ESCAPED;
    double side = prt_ref_dot3(s->ng, w) >= 0 ? ref->scene.offset : -ref->scene.offset;
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (!want_hit) {
        struct RTCRay ray = {0};
        ray.org_x = (float)(s->p[0] + side * s->ng[0]);
        ray.org_y = (float)(s->p[1] + side * s->ng[1]);
        ray.org_z = (float)(s->p[2] + side * s->ng[2]);
        ray.dir_x = (float)w[0];
        ray.dir_y = (float)w[1];
        ray.dir_z = (float)w[2];
        ray.tnear = 0;
        ray.tfar = INFINITY;
        ray.mask = 0xFFFFFFFFu;
        rtcOccluded1(ref->scene.rtc, &ctx, &ray);
        return ray.tfar == -INFINITY ? RAY_BLOCKED : RAY_ESCAPED;
    }
    struct RTCRayHit rh = {0};
    rh.ray.org_x = (float)(s->p[0] + side * s->ng[0]);
    rh.ray.org_y = (float)(s->p[1] + side * s->ng[1]);
    rh.ray.org_z = (float)(s->p[2] + side * s->ng[2]);
    rh.ray.dir_x = (float)w[0];
    rh.ray.dir_y = (float)w[1];
    rh.ray.dir_z = (float)w[2];
    rh.ray.tnear = 0;
    rh.ray.tfar = INFINITY;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(ref->scene.rtc, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return RAY_ESCAPED;
    double wo[3] = {-w[0], -w[1], -w[2]};
    return prt_ref_surface_at(ref, rh.hit.primID, rh.hit.u, rh.hit.v, wo, false, q) ? RAY_HIT
                                                                             : RAY_BLOCKED;
}

/* Camera rays skip single-sided back faces (intersection-context filter). */
typedef struct camera_context {
    struct RTCIntersectContext ctx; /* first member: Embree passes &ctx back */
    const struct prt_reference *ref;
} camera_context;

/* Rejects hits on back faces of single-sided materials (camera rays only). */
static void camera_filter(const struct RTCFilterFunctionNArguments *args)
{
    const camera_context *cc = (const camera_context *)args->context;
    const prt_ref_scene *sc = &cc->ref->scene;
    unsigned n = args->N;
    for (unsigned i = 0; i < n; i++) {
        if (args->valid[i] != -1)
            continue;
        const float *ray = (const float *)args->ray;
        const unsigned *hit = (const unsigned *)args->hit;
        unsigned prim = hit[5 * n + i];
        const double *ng = sc->tri_ng + 3 * (size_t)prim;
        double d = ray[4 * n + i] * ng[0] + ray[5 * n + i] * ng[1] + ray[6 * n + i] * ng[2];
        if (d > 0 && !sc->materials[sc->tri_mat[prim]].double_sided)
            args->valid[i] = 0;
    }
}

bool prt_ref_camera_radiance(const prt_reference *ref, const double org[3], const double dir[3],
                             prt_ref_rng *rng, double out[3])
{
    int bounces = prt_policy_interreflects(ref->opt.policy) ? ref->opt.bounces : 0;
    camera_context cc;
    rtcInitIntersectContext(&cc.ctx);
    cc.ctx.filter = camera_filter;
    cc.ref = ref;
    struct RTCRayHit rh = {0};
    rh.ray.org_x = (float)org[0];
    rh.ray.org_y = (float)org[1];
    rh.ray.org_z = (float)org[2];
    rh.ray.dir_x = (float)dir[0];
    rh.ray.dir_y = (float)dir[1];
    rh.ray.dir_z = (float)dir[2];
    rh.ray.tnear = 0;
    rh.ray.tfar = INFINITY;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(ref->scene.rtc, &cc.ctx, &rh);
    prt_ref_surface s;
    double wo[3] = {-dir[0], -dir[1], -dir[2]};
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID &&
        prt_ref_surface_at(ref, rh.hit.primID, rh.hit.u, rh.hit.v, wo, true, &s)) {
        prt_ref_shade(ref, &s, wo, bounces, rng, out);
        return true;
    }
    prt_ref_env(ref, dir, false, out); /* the background is the map itself */
    return false;
}

/* ---- Shading with the SH-reconstructed light (env_order > 0) -------------- */

/* What a secondary ray from s along w brings minus what the unoccluded L_N
 * would: 0 where it escapes, -L_N(w) where blocked, L_q - L_N(w) at a hit
 * that reflects (indirect light). */
static void sh_deficit(const prt_reference *ref, const prt_ref_surface *s, const double w[3],
                       bool below, bool indirect, int bounces, prt_ref_rng *rng, double out[3])
{
    double ln[3], wo[3];
    int hit = below ? RAY_BLOCKED : RAY_ESCAPED;
    prt_ref_surface q;
    if (!below)
        hit = trace(ref, s, w, indirect, &q);
    if (hit == RAY_ESCAPED) {
        out[0] = out[1] = out[2] = 0;
        return;
    }
    prt_ref_env(ref, w, true, ln);
    if (hit == RAY_HIT)
        prt_ref_shade(ref, &q, toward_origin(ref, w, wo), bounces - 1, rng, out);
    else
        out[0] = out[1] = out[2] = 0;
    for (int c = 0; c < 3; c++)
        out[c] -= ln[c];
}

/* Estimator with the SH-reconstructed environment (env_order > 0). L_N and K_N
 * are signed, so there is no importance sampling by the environment; instead
 * the unoccluded integrals are exact SH convolutions (irradiance:
 * sum f_l(1) L_lm Y_lm(n); glossy over the whole sphere:
 * sum f_l(s) L_lm Y_lm(R)), and Monte Carlo estimates only the difference
 * occlusion, the horizon and indirect light make (a control variate): a
 * convex object under the unshadowed policy has no noise at all. Diffuse
 * samples are cosine-weighted; glossy ones a 50/50 mixture of uniform over
 * the sphere and the Phong lobe about R (K_N is non-zero everywhere). */
static void shade_sh(const prt_reference *ref, const prt_ref_surface *s, const double *v,
                     int bounces, prt_ref_rng *rng, double out[3])
{
    bool indirect = prt_policy_interreflects(ref->opt.policy) && bounces > 0;
    out[0] = out[1] = out[2] = 0;
    if (prt_ref_max3(s->rho) > 0) {
        double w[3], base[3], d[3];
        prt_ref_sh_expand(ref, ref->order, ref->sh, ref->cosine_factors, s->n, base);
        for (int c = 0; c < 3; c++)
            out[c] += s->rho[c] * base[c];
        /* Where |L_N| is large (a sun's lobe), occlusion is sampled by |L_N|
         * too: MIS of that table and cosine samples for the blocked part;
         * indirect light from the cosine sample alone. */
        bool table = ref->sh_dist.total > 0;
        if (table) {
            double xi[4] = {prt_ref_rand(rng), prt_ref_rand(rng), prt_ref_rand(rng),
                            prt_ref_rand(rng)};
            double e[3];
            double pe = prt_env_dist_sample(&ref->sh_dist, xi, e);
            prt_rot_apply(ref->env_rot, e, w);
            double cn = prt_ref_dot3(s->n, w);
            if (cn > 0 && trace(ref, s, w, false, NULL) != RAY_ESCAPED) {
                double ln[3], wgt = power_heuristic(pe, cn / M_PI);
                prt_ref_env(ref, w, true, ln);
                for (int c = 0; c < 3; c++)
                    out[c] -= s->rho[c] * ln[c] * cn / M_PI * wgt / pe;
            }
        }
        double cn = sample_cosine(s->n, rng, w);
        double wgt = 1;
        if (table) {
            double e[3];
            prt_rot_apply(ref->env_rot_inv, w, e);
            wgt = power_heuristic(cn / M_PI, prt_env_dist_pdf(&ref->sh_dist, e));
        }
        prt_ref_surface q;
        int hit = trace(ref, s, w, indirect, &q);
        if (hit != RAY_ESCAPED) {
            double ln[3];
            prt_ref_env(ref, w, true, ln);
            for (int c = 0; c < 3; c++)
                d[c] = -ln[c] * wgt;
            if (hit == RAY_HIT) {
                double lq[3];
                double wo[3];
                prt_ref_shade(ref, &q, toward_origin(ref, w, wo), bounces - 1, rng, lq);
                for (int c = 0; c < 3; c++)
                    d[c] += lq[c];
            }
            for (int c = 0; c < 3; c++)
                out[c] += s->rho[c] * d[c]; /* (rho / pi) cos / (cos / pi) */
        }
    }
    if (v && prt_ref_max3(s->ks) > 0) {
        double r[3], w[3], base[3], d[3], sv = fmin(s->s, PRT_REFERENCE_MIRROR_S);
        double nv = prt_ref_dot3(s->n, v);
        for (int i = 0; i < 3; i++)
            r[i] = 2 * nv * s->n[i] - v[i];
        prt_ref_normalize3(r);
        prt_ref_sh_expand(ref, ref->order, ref->sh, s->kernel, r, base);
        if (prt_ref_rand(rng) < 0.5) {
            double z = 2 * prt_ref_rand(rng) - 1, phi = 2 * M_PI * prt_ref_rand(rng);
            double rr = sqrt(fmax(0.0, 1 - z * z));
            w[0] = rr * cos(phi);
            w[1] = rr * sin(phi);
            w[2] = z;
        } else {
            sample_phong(r, sv, rng, w);
        }
        double rw = prt_ref_dot3(r, w);
        double pdf = 0.5 / (4 * M_PI) + 0.5 * phong(sv, rw);
        double k = zonal_kernel(s->kernel, ref->order, rw) / pdf;
        sh_deficit(ref, s, w, !(prt_ref_dot3(s->n, w) > 0), indirect, bounces, rng, d);
        for (int c = 0; c < 3; c++)
            out[c] += s->ks[c] * (base[c] + k * d[c]);
    }
}

/* ---- Shading with the full map -------------------------------------------- */

/* Full-map estimator. With the control variate G (cv.order > 0, MIS only):
 * L = int f = int G k + int (f - G k), the first an exact SH convolution
 * (k the cosine or Phong kernel, no horizon, no occlusion), the second
 * estimated by the same MIS strategies; G follows the smooth part of the
 * sky, so what is left to sample is mostly the sun and the shadows. */
void prt_ref_shade(const prt_reference *ref, const prt_ref_surface *s, const double *v,
                   int bounces, prt_ref_rng *rng, double out[3])
{
    if (ref->order > 0) {
        shade_sh(ref, s, v, bounces, rng, out);
        return;
    }
    out[0] = out[1] = out[2] = 0;
    bool diffuse = prt_ref_max3(s->rho) > 0, glossy = v && prt_ref_max3(s->ks) > 0;
    if (!diffuse && !glossy)
        return;
    bool indirect = prt_policy_interreflects(ref->opt.policy) && bounces > 0;
    bool env_ok = ref->env.total > 0 && ref->opt.sampling != PRT_REFERENCE_SAMPLE_LOBE;
    bool lobe_env = ref->opt.sampling != PRT_REFERENCE_SAMPLE_ENV || !(ref->env.total > 0);
    bool mirror = !(s->s <= PRT_REFERENCE_MIRROR_S);
    bool cv = ref->cv.order > 0 && s->cv_kernel; /* only set up for MIS */
    bool cv_g = cv && glossy && !mirror;
    double r[3] = {0, 0, 0};
    if (glossy) {
        double nv = prt_ref_dot3(s->n, v);
        for (int i = 0; i < 3; i++)
            r[i] = 2 * nv * s->n[i] - v[i];
        prt_ref_normalize3(r);
    }
    if (cv) {
        double base[3];
        if (diffuse) {
            prt_ref_sh_expand(ref, ref->cv.order, ref->cv.sh, ref->cv.cosine, s->n, base);
            for (int c = 0; c < 3; c++)
                out[c] += s->rho[c] * base[c];
        }
        if (cv_g) {
            prt_ref_sh_expand(ref, ref->cv.order, ref->cv.sh, s->cv_kernel, r, base);
            for (int c = 0; c < 3; c++)
                out[c] += s->ks[c] * base[c];
        }
    }
    double g[3] = {0, 0, 0};

    /* 1. One environment sample for both terms, MIS-weighted against each lobe. */
    if (env_ok && !(mirror && !diffuse)) {
        double xi[4] = {prt_ref_rand(rng), prt_ref_rand(rng), prt_ref_rand(rng),
                        prt_ref_rand(rng)};
        double d[3], w[3];
        double pe = prt_env_dist_sample(&ref->env, xi, d);
        prt_rot_apply(ref->env_rot, d, w);
        double cn = prt_ref_dot3(s->n, w);
        double fd = diffuse && cn > 0 ? cn / M_PI : 0;
        double pg = glossy && !mirror ? phong(s->s, prt_ref_dot3(r, w)) : 0; /* P_s, no horizon */
        double fg = cn > 0 ? pg : 0;
        double l[3] = {0, 0, 0};
        if ((fd > 0 || fg > 0) && trace(ref, s, w, false, NULL) == RAY_ESCAPED)
            prt_ref_env(ref, w, true, l);
        if (cv && (fd > 0 || (cv_g && pg > 0)))
            prt_ref_cv_env(ref, w, g);
        double wd = lobe_env ? power_heuristic(pe, cn / M_PI) : 1;
        double wg = lobe_env ? power_heuristic(pe, pg) : 1;
        for (int c = 0; c < 3; c++)
            out[c] += (s->rho[c] * fd * wd * (l[c] - g[c]) +
                       s->ks[c] * wg * (fg * l[c] - (cv_g ? pg * g[c] : 0))) / pe;
    }

    /* 2. A cosine sample: the diffuse term's other strategy, and indirect light. */
    if (diffuse && (lobe_env || indirect)) {
        double w[3];
        double cn = sample_cosine(s->n, rng, w);
        prt_ref_surface q;
        int hit = trace(ref, s, w, indirect, &q);
        double wgt =
            lobe_env ? (env_ok ? power_heuristic(cn / M_PI, prt_ref_env_pdf(ref, w)) : 1) : 0;
        double l[3] = {0, 0, 0};
        if (hit == RAY_ESCAPED)
            prt_ref_env(ref, w, true, l);
        if (cv)
            prt_ref_cv_env(ref, w, g);
        for (int c = 0; c < 3; c++)
            out[c] += s->rho[c] * wgt * (l[c] - (cv ? g[c] : 0));
        if (hit == RAY_HIT) {
            double wo[3];
            prt_ref_shade(ref, &q, toward_origin(ref, w, wo), bounces - 1, rng, l);
            for (int c = 0; c < 3; c++)
                out[c] += s->rho[c] * l[c];
        }
    }

    /* 3. A Phong-lobe sample about R: the glossy term's other strategy, and
     * indirect light (a mirror has only this strategy). */
    if (glossy && (lobe_env || indirect || mirror)) {
        double w[3];
        if (mirror)
            memcpy(w, r, sizeof w);
        else
            sample_phong(r, s->s, rng, w);
        bool above = prt_ref_dot3(s->n, w) > 0;
        double wgt = (lobe_env || mirror)
                         ? (env_ok && !mirror ? power_heuristic(phong(s->s, prt_ref_dot3(r, w)),
                                                                prt_ref_env_pdf(ref, w))
                                              : 1)
                         : 0;
        prt_ref_surface q;
        int hit = above ? trace(ref, s, w, indirect, &q) : RAY_BLOCKED;
        double l[3] = {0, 0, 0};
        if (hit == RAY_ESCAPED)
            prt_ref_env(ref, w, true, l);
        if (cv_g)
            prt_ref_cv_env(ref, w, g);
        for (int c = 0; c < 3; c++)
            out[c] += s->ks[c] * wgt * (l[c] - (cv_g ? g[c] : 0));
        if (hit == RAY_HIT) {
            double wo[3];
            prt_ref_shade(ref, &q, toward_origin(ref, w, wo), bounces - 1, rng, l);
            for (int c = 0; c < 3; c++)
                out[c] += s->ks[c] * l[c];
        }
    }
}

/* ---- At a given point ----------------------------------------------------- */

void prt_reference_exit_radiance(const prt_reference *ref, const prt_reference_point *pt,
                                 const double v[3], int samples, uint64_t seed, double mean[3],
                                 double stderr_out[3])
{
    prt_ref_surface s;
    for (int i = 0; i < 3; i++) {
        s.p[i] = pt->p[i] - ref->scene.centre[i];
        s.n[i] = pt->n[i];
        s.ng[i] = pt->ng[i];
        s.rho[i] = pt->rho_d[i];
        s.ks[i] = pt->k_s[i];
    }
    s.s = pt->phong_s;
    /* The point's own zonal factors: the first material's with this exponent
     * would be a guess, so compute them here when needed. */
    double kernel[PRT_SH_MAX_ORDER];
    s.kernel = NULL;
    if (ref->order > 0) {
        prt_ref_phong_factors(ref->order, pt->phong_s, kernel);
        s.kernel = kernel;
    }
    double cv_kernel[PRT_SH_MAX_ORDER];
    s.cv_kernel = NULL;
    if (ref->cv.order > 0) {
        prt_ref_phong_factors(ref->cv.order, pt->phong_s, cv_kernel);
        s.cv_kernel = cv_kernel;
    }
    int bounces = prt_policy_interreflects(ref->opt.policy) ? ref->opt.bounces : 0;
    double sum[3] = {0, 0, 0}, sum2[3] = {0, 0, 0};
    for (int k = 0; k < samples; k++) {
        prt_ref_rng rng = prt_ref_rng_seed(seed, UINT64_MAX, (uint64_t)k);
        double x[3];
        prt_ref_shade(ref, &s, v, bounces, &rng, x);
        for (int c = 0; c < 3; c++) {
            sum[c] += x[c];
            sum2[c] += x[c] * x[c];
        }
    }
    for (int c = 0; c < 3; c++) {
        double m = samples > 0 ? sum[c] / samples : 0;
        mean[c] = m;
        if (stderr_out) {
            double var = samples > 1 ? (sum2[c] - samples * m * m) / (samples - 1) : 0;
            stderr_out[c] = sqrt(fmax(0.0, var) / (samples > 0 ? samples : 1));
        }
    }
}