/* Real spherical harmonics, exactly as in CONVENTIONS.md.
 *
 * Orthonormal over the unit sphere, functions of the world direction
 * (x, y, z): polar angle from +z, azimuth atan2(y, x), no Condon-Shortley
 * phase. Coefficient index i = l (l + 1) + m; "order N" means bands
 * l = 0 .. N-1, N^2 coefficients. So Y_00 = 0.282095, Y_1-1 = 0.488603 y,
 * Y_10 = 0.488603 z, Y_11 = 0.488603 x, ...
 *
 * RGB coefficient vectors are interleaved: coeffs[3 * i + c]. */
#ifndef PRT_SH_SH_H
#define PRT_SH_SH_H

#include <stdbool.h>

/* Largest supported order (bands 0 .. 15). Everything up to this is tested at
 * order 10; higher orders work but lose accuracy in float. */
#define PRT_SH_MAX_ORDER 16
#define PRT_SH_MAX_COEFFS (PRT_SH_MAX_ORDER * PRT_SH_MAX_ORDER)

static inline int prt_sh_count(int order) { return order * order; }
static inline int prt_sh_index(int l, int m) { return l * (l + 1) + m; }

/* All N^2 basis values at a unit direction, by the normalised associated
 * Legendre recurrence in z and the complex power (x + iy)^m for the azimuth:
 * no factorials, no trigonometry, exact at the poles. dir must be unit length. */
void prt_sh_eval_d(int order, const double dir[3], double *out);
void prt_sh_eval_f(int order, const float dir[3], float *out);

/* ---- Projection (sh_project.c) ---------------------------------------- */
struct prt_image;
/* Projects a 3-channel lat-long map (CONVENTIONS.md mapping, exact per-pixel
 * solid angle): coeffs[3 * i + c] = sum over pixels L_c Y_i dw. The map must
 * already be validated (prt_envmap_load). */
void prt_sh_project_latlong(const struct prt_image *img, int order, double *coeffs);
/* How it is fast: rows of a lat-long map share the world y, so the sum is taken
 * in a frame whose polar axis is world +y, where the basis separates into a
 * per-row Legendre factor and a per-column azimuth factor (about 20 multiply-adds
 * per RGB texel at order 10); the result is rotated back to the world basis
 * (CONVENTIONS.md, polar axis +z) by prt_sh_rotation_build. Pixels are sampled
 * at their centres, weighted by their exact solid angle. Order 1..PRT_SH_MAX_ORDER;
 * img->channels >= 3 (prt_envmap_load gives 3; further channels are ignored);
 * coeffs holds 3 N^2 doubles. No allocation, no failure. */

/* ---- Rotation (sh_rotate.c) -------------------------------------------- */
/* A rotation of SH coefficient vectors is block diagonal, one (2l+1)^2 block
 * per band, stored band after band, each block row-major. If f'(w) = f(R^-1 w)
 * (f rotated by R), then coeffs' = blocks * coeffs. */
int prt_sh_rotation_size(int order); /* doubles in all blocks */
/* Band l's block starts at blocks + prt_sh_rotation_offset(l) = sum_{k<l} (2k+1)^2;
 * prt_sh_rotation_size(order) == prt_sh_rotation_offset(order). */
static inline int prt_sh_rotation_offset(int l) { return l * (4 * l * l - 1) / 3; }
#define PRT_SH_ROTATION_MAX_SIZE (PRT_SH_MAX_ORDER * (4 * PRT_SH_MAX_ORDER * PRT_SH_MAX_ORDER - 1) / 3)
/* r: a proper rotation, row-major (core/rotation.h); it is used as given, so a
 * matrix that is not orthonormal gives blocks that are not either. Built by the
 * Ivanic-Ruedenberg recurrence (J. Phys. Chem. 1996, with the 1998 erratum)
 * from band 1, which in our basis is R with rows and columns ordered (y, z, x);
 * the recurrence's constants are tabulated once (thread-safe). Any order
 * 1..PRT_SH_MAX_ORDER; blocks are orthonormal to about 1e-15 (l + 1). */
void prt_sh_rotation_build(int order, const double r[9], double *blocks);
/* out = blocks * in, for `channels` interleaved channels (out != in). */
void prt_sh_rotate(int order, const double *blocks, const double *in, double *out, int channels);
/* The same from a unit quaternion (w, x, y, z), normalised inside. */
void prt_sh_rotation_build_quat(int order, const double q[4], double *blocks);
/* Float blocks for the GPU and float pipelines: built in double, then rounded,
 * so they are orthonormal to about 1e-7. */
void prt_sh_rotation_build_f(int order, const double r[9], float *blocks);
void prt_sh_rotate_f(int order, const float *blocks, const float *in, float *out, int channels);

/* ---- Zonal kernels and windows (sh_zonal.c) ---------------------------- */
/* Convolving f with a kernel k(w.z) symmetric about +z gives coefficients
 * sqrt(4 pi / (2l + 1)) k_l f_lm, k_l the kernel's Y_l0 coefficient. These fill
 * factors[l] = sqrt(4 pi / (2l + 1)) k_l for l < order, ready to multiply. */
/* Both use the exact ratio recurrence of the Legendre moments of t^s on [0, 1],
 *   I_l = int_0^1 P_l(t) t^s dt = (s - l + 2) / (s + l + 1) I_(l-2),
 *   I_0 = 1 / (s + 1), I_1 = 1 / (s + 2):
 * a product of ratios, no factorials or binomials, accurate for any s >= 0.
 * max(cos, 0): 2 pi I_l(1) = pi, 2 pi / 3, pi / 4, 0, -pi / 24, ... (irradiance,
 * E = sum factors[l] L_lm Y_lm(n)). */
void prt_sh_kernel_clamped_cosine(int order, double *factors);
/* The normalised Phong lobe (s + 1) / (2 pi) max(cos, 0)^s of CONVENTIONS.md,
 * any s >= 0, stable for large s (10^4): (s + 1) I_l(s); factors[0] = 1. */
void prt_sh_kernel_phong(int order, double s, double *factors);

typedef enum prt_sh_window {
    PRT_SH_WINDOW_NONE = 0,
    PRT_SH_WINDOW_HANN,
    PRT_SH_WINDOW_LANCZOS,
} prt_sh_window;
/* Per-band weight w_l (1 for NONE) that tapers band l of an order-N expansion
 * against ringing; multiply band l's coefficients by it. */
double prt_sh_window_weight(prt_sh_window window, int l, int order);
/* Hann: w_l = (1 + cos(pi l / N)) / 2; Lanczos (sigma factors):
 * w_l = sin(pi l / N) / (pi l / N), w_0 = 1; N = order, so both fall towards 0
 * at the first band not kept. */
/* Returns -1 for an unknown name ("none", "hann", "lanczos"). */
int prt_sh_window_parse(const char *name);
const char *prt_sh_window_name(prt_sh_window window);
/* coeffs[channels * i + c] *= factors[l] for every index i of band l < order
 * (a zonal convolution, or a window with factors[l] = w_l). */
void prt_sh_scale_bands(int order, const double *factors, double *coeffs, int channels);
/* Multiplies band l of an order-N vector by prt_sh_window_weight(window, l, N). */
void prt_sh_apply_window(prt_sh_window window, int order, double *coeffs, int channels);

#endif
