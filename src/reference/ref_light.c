/* The environment light of the reference: its set-up (the full map's
 * sampling table, env_order's SH reconstruction L_N with its |L_N| table, the
 * control variate's clamped projection, and the zonal factors both are
 * convolved with) and the lookups the integrator makes (radiance toward a
 * direction, the sampling density, SH expansions). The alias-table
 * distribution itself is env_sample.c. Coefficients are in the map's frame;
 * every lookup here takes world directions and applies the env rotation. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/rotation.h"
#include "image/envmap.h"
#include "reference/reference_internal.h"

/* ---- Set-up --------------------------------------------------------------- */

/* Order-N coefficients of the map: sum over pixels of L Y(pixel centre) dw,
 * the same definition as the SH library's projection, computed here
 * independently so the reference can check it. */
static void project_env(const prt_image *env, int order, double *coeffs)
{
    int n = prt_sh_count(order);
    double y[PRT_SH_MAX_COEFFS];
    memset(coeffs, 0, sizeof(double) * 3 * n);
    for (int j = 0; j < env->height; j++) {
        double omega = prt_latlong_pixel_solid_angle(j, env->width, env->height);
        for (int i = 0; i < env->width; i++) {
            double d[3];
            prt_latlong_to_dir((i + 0.5) / env->width, (j + 0.5) / env->height, d);
            prt_sh_eval_d(order, d, y);
            const float *p = prt_image_pixel(env, i, j);
            for (int k = 0; k < n; k++)
                for (int c = 0; c < 3; c++)
                    coeffs[3 * k + c] += p[c] * y[k] * omega;
        }
    }
}

/* A sampling table of |L_N| (the largest channel magnitude) on a lat-long
 * grid fine enough for order N: 8N x 4N texels, at least 64 x 32. */
static bool build_sh_table(prt_reference *ref, prt_error *err)
{
    int order = ref->order;
    int h = 4 * order < 32 ? 32 : 4 * order, w = 2 * h;
    prt_image mag;
    if (!prt_image_create(&mag, w, h, 3, err))
        return false;
    int n = prt_sh_count(order);
    double y[PRT_SH_MAX_COEFFS];
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            double d[3];
            prt_latlong_to_dir((i + 0.5) / w, (j + 0.5) / h, d);
            prt_sh_eval_d(order, d, y);
            double m = 0;
            for (int c = 0; c < 3; c++) {
                double v = 0;
                for (int k = 0; k < n; k++)
                    v += ref->sh[3 * k + c] * y[k];
                m = fmax(m, fabs(v));
            }
            float *p = prt_image_pixel(&mag, i, j);
            p[0] = p[1] = p[2] = (float)m; /* luminance weights sum to 1 */
        }
    bool ok = prt_env_dist_build(&ref->sh_dist, &mag, err);
    prt_image_free(&mag);
    return ok;
}

/* Each material's order-N zonal factors of its Phong lobe, into *kernel
 * (material_count * order; order > 0). */
static bool material_kernels(const prt_ref_scene *sc, int order, double **kernel,
                             prt_error *err)
{
    double *k = *kernel = malloc((size_t)(sc->material_count ? sc->material_count : 1) * order *
                                 sizeof(double));
    if (!k)
        return prt_fail(err, "reference: out of memory");
    for (uint32_t m = 0; m < sc->material_count; m++)
        prt_ref_phong_factors(order, sc->materials[m].phong_s, k + (size_t)m * order);
    return true;
}

/* env_order > 0: L_N, its sampling table and the kernels. */
static bool setup_sh(prt_reference *ref, const prt_image *env, prt_error *err)
{
    project_env(env, ref->order, ref->sh);
    prt_ref_phong_factors(ref->order, 1.0, ref->cosine_factors); /* P_1 = cos / pi */
    bool ok = build_sh_table(ref, err);
    return material_kernels(&ref->scene, ref->order, &ref->kernel, err) && ok;
}

/* The control variate: the order-N projection of the map with every texel's
 * luminance clamped to PRT_REFERENCE_CV_CLAMP times the mean, so that a sun
 * does not ring through it. */
static bool setup_control_variate(prt_reference *ref, const prt_image *env, int order,
                                  prt_error *err)
{
    prt_image clamped;
    if (!prt_image_create(&clamped, env->width, env->height, 3, err))
        return false;
    double limit = PRT_REFERENCE_CV_CLAMP * ref->env.total / (4 * M_PI);
    for (size_t k = 0; k < (size_t)env->width * env->height; k++) {
        double l = ref->env.lum[k], scale = l > limit ? limit / l : 1;
        for (int c = 0; c < 3; c++)
            clamped.pixels[3 * k + c] = (float)(env->pixels[3 * k + c] * scale);
    }
    ref->cv.order = order;
    project_env(&clamped, order, ref->cv.sh);
    prt_image_free(&clamped);
    prt_ref_phong_factors(order, 1.0, ref->cv.cosine);
    return material_kernels(&ref->scene, order, &ref->cv.kernel, err);
}

bool prt_ref_light_build(prt_reference *ref, const prt_image *env,
                         const prt_reference_params *params, prt_error *err)
{
    if (params->rotate_env)
        memcpy(ref->env_rot, params->rotate_env, sizeof ref->env_rot);
    else
        prt_rot_identity(ref->env_rot);
    prt_rot_transpose(ref->env_rot, ref->env_rot_inv);
    ref->order = params->env_order;
    if (!prt_env_dist_build(&ref->env, env, err))
        return false;
    if (ref->order > 0 && !setup_sh(ref, env, err))
        return false;
    if (ref->order == 0 && ref->opt.sampling == PRT_REFERENCE_SAMPLE_MIS && ref->env.total > 0 &&
        params->control_variate_order > 0)
        return setup_control_variate(ref, env, params->control_variate_order, err);
    return true;
}

void prt_ref_light_free(prt_reference *ref)
{
    free(ref->kernel);
    free(ref->cv.kernel);
    prt_env_dist_free(&ref->env);
    prt_env_dist_free(&ref->sh_dist);
}

void prt_ref_phong_factors(int order, double s, double *factors)
{
    /* f_l = (s + 1) int_0^1 t^s P_l(t) dt: f_0 = 1, f_1 = (s + 1) / (s + 2),
     * f_l = f_(l-2) (s - l + 2) / (s + l + 1) (from the Legendre recurrence;
     * ratios of nearby numbers, so stable for any s). Independent of the SH
     * library on purpose: the reference checks it. */
    bool mirror = !(s <= PRT_REFERENCE_MIRROR_S);
    for (int l = 0; l < order; l++) {
        if (mirror)
            factors[l] = 1;
        else if (l == 0)
            factors[l] = 1;
        else if (l == 1)
            factors[l] = (s + 1) / (s + 2);
        else
            factors[l] = factors[l - 2] * (s - l + 2) / (s + l + 1);
    }
}

/* ---- Lookups (world directions) ------------------------------------------ */

/* sum_l f_l sum_m c_lm Y_lm(E^-1 d) for order-N coefficients c ([3 i + ch],
 * world frame of the map; E the env rotation): the map's SH reconstruction
 * (f = NULL) or its convolution with a zonal kernel of factors f, at world
 * direction d. Exact, both being band-limited. */
void prt_ref_sh_expand(const prt_reference *ref, int order, const double *coeffs,
                       const double *f, const double d[3], double out[3])
{
    double e[3], y[PRT_SH_MAX_COEFFS];
    prt_rot_apply(ref->env_rot_inv, d, e);
    out[0] = out[1] = out[2] = 0;
    if (!prt_ref_normalize3(e))
        return;
    prt_sh_eval_d(order, e, y);
    for (int l = 0; l < order; l++)
        for (int i = l * l; i < (l + 1) * (l + 1); i++)
            for (int c = 0; c < 3; c++)
                out[c] += (f ? f[l] : 1.0) * coeffs[3 * i + c] * y[i];
}

void prt_ref_env(const prt_reference *ref, const double w[3], bool lighting, double out[3])
{
    if (lighting && ref->order > 0) {
        prt_ref_sh_expand(ref, ref->order, ref->sh, NULL, w, out);
        return;
    }
    double d[3];
    prt_rot_apply(ref->env_rot_inv, w, d);
    prt_env_dist_radiance(&ref->env, d, out);
}

double prt_ref_env_pdf(const prt_reference *ref, const double w[3])
{
    double d[3];
    prt_rot_apply(ref->env_rot_inv, w, d);
    return prt_env_dist_pdf(&ref->env, d);
}

/* The order-N projection of the map with its brightest texels clamped. */
void prt_ref_cv_env(const prt_reference *ref, const double w[3], double out[3])
{
    prt_ref_sh_expand(ref, ref->cv.order, ref->cv.sh, NULL, w, out);
}

void prt_reference_env_radiance(const prt_reference *ref, const double w[3], double out[3])
{
    prt_ref_env(ref, w, true, out);
}
