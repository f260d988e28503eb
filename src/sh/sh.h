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

/* ---- Rotation (sh_rotate.c) -------------------------------------------- */
/* A rotation of SH coefficient vectors is block diagonal, one (2l+1)^2 block
 * per band, stored band after band, each block row-major. If f'(w) = f(R^-1 w)
 * (f rotated by R), then coeffs' = blocks * coeffs. */
int prt_sh_rotation_size(int order); /* doubles in all blocks */
void prt_sh_rotation_build(int order, const double r[9], double *blocks);
/* out = blocks * in, for `channels` interleaved channels (out != in). */
void prt_sh_rotate(int order, const double *blocks, const double *in, double *out, int channels);

/* ---- Zonal kernels and windows (sh_zonal.c) ---------------------------- */
/* Convolving f with a kernel k(w.z) symmetric about +z gives coefficients
 * sqrt(4 pi / (2l + 1)) k_l f_lm, k_l the kernel's Y_l0 coefficient. These fill
 * factors[l] = sqrt(4 pi / (2l + 1)) k_l for l < order, ready to multiply. */
/* max(cos, 0): pi, 2 pi / 3, pi / 4, 0, -pi / 24, ... (irradiance). */
void prt_sh_kernel_clamped_cosine(int order, double *factors);
/* The normalised Phong lobe (s + 1) / (2 pi) max(cos, 0)^s of CONVENTIONS.md,
 * any s >= 0, stable for large s (10^4); factors[0] = 1. */
void prt_sh_kernel_phong(int order, double s, double *factors);

typedef enum prt_sh_window {
    PRT_SH_WINDOW_NONE = 0,
    PRT_SH_WINDOW_HANN,
    PRT_SH_WINDOW_LANCZOS,
} prt_sh_window;
/* Per-band weight w_l (1 for NONE) that tapers band l of an order-N expansion
 * against ringing; multiply band l's coefficients by it. */
double prt_sh_window_weight(prt_sh_window window, int l, int order);
/* Returns -1 for an unknown name ("none", "hann", "lanczos"). */
int prt_sh_window_parse(const char *name);

#endif
