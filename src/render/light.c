/* CPU side of a frame's lighting: the object-space rotation of the
 * environment's SH coefficients, and the Phong lobe's zonal factors. */
#include "render/light.h"

#include <string.h>

bool prt_render_rotate_light(int order, const double q[9], const double *in, double *out, prt_error *err)
{
    int n = order * order;
    bool identity = true;
    for (int i = 0; i < 9; i++)
        identity &= q[i] == ((i % 4 == 0) ? 1.0 : 0.0);
    if (identity) {
        memcpy(out, in, sizeof(double) * 3 * (size_t)n);
        return true;
    }
    /* TODO(sh): prt_sh_rotation_build / prt_sh_rotate once the SH library lands. */
    return prt_fail(err, "rotations need the SH rotation library, which this build lacks");
}

void prt_render_phong_factors(int order, double s, double *f)
{
    /* f_l = (s + 1) int_0^1 t^s P_l(t) dt, by the exact two-term recurrence
     * I_l = (s - l + 2) / (s + l + 1) I_(l-2), I_0 = 1 / (s + 1),
     * I_1 = 1 / (s + 2): stable for any s >= 0. */
    for (int l = 0; l < order; l++) {
        if (l == 0)
            f[l] = 1.0;
        else if (l == 1)
            f[l] = (s + 1) / (s + 2);
        else
            f[l] = f[l - 2] * (s - l + 2) / (s + l + 1);
    }
}
