/* Per-frame CPU lighting math of the renderer (private to src/render). */
#ifndef PRT_RENDER_LIGHT_H
#define PRT_RENDER_LIGHT_H

#include <stdbool.h>

#include "core/error.h"

/* out = coefficients of L rotated by q (L'(w) = L(q^-1 w)), [3 i + c]. */
bool prt_render_rotate_light(int order, const double q[9], const double *in, double *out, prt_error *err);
/* The normalised Phong lobe's convolution factors f_0..f_(order-1) (f_0 = 1). */
void prt_render_phong_factors(int order, double s, double *f);

#endif
