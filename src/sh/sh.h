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

#endif
