/* CPU side of a frame's lighting: the object-space rotation of the
 * environment's SH coefficients (in double), and the Phong lobe's factors. */
#include "render/light.h"

#include <string.h>

#include "prt_gpu_shared.h"
#include "sh/sh.h"

bool prt_render_rotate_light(int order, const double q[9], const double *in, double *out, prt_error *err)
{
    if (order < 1 || order > PRT_GPU_MAX_ORDER)
        return prt_fail(err, "order %d: the renderer supports orders 1 to %d", order, PRT_GPU_MAX_ORDER);
    bool identity = true;
    for (int i = 0; i < 9; i++)
        identity &= q[i] == ((i % 4 == 0) ? 1.0 : 0.0);
    if (identity) { /* exact, and the common case of a still camera-only view */
        memcpy(out, in, sizeof(double) * 3 * (size_t)(order * order));
        return true;
    }
    double blocks[PRT_GPU_MAX_ORDER * (4 * PRT_GPU_MAX_ORDER * PRT_GPU_MAX_ORDER - 1) / 3];
    prt_sh_rotation_build(order, q, blocks);
    prt_sh_rotate(order, blocks, in, out, 3);
    return true;
}

void prt_render_phong_factors(int order, double s, double *f)
{
    prt_sh_kernel_phong(order, s, f);
}
