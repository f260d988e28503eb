/* A chain of 10^4 composed rotations stays orthonormal and consistent:
 * (a) multiplying 10^4 SH rotations (order 10) block by block, and
 * (b) composing the 10^4 3x3 matrices first and building once,
 * give orthonormal blocks that agree with each other. */
#include "core/rotation.h"
#include "sh/sh.h"
#include "sh_util.h"
#include "test.h"

#define ORDER 10
#define STEPS 10000

int main(void)
{
    uint64_t rng = 777;
    static double total[PRT_SH_ROTATION_MAX_SIZE], step[PRT_SH_ROTATION_MAX_SIZE],
        next[PRT_SH_ROTATION_MAX_SIZE], once[PRT_SH_ROTATION_MAX_SIZE];
    double r_total[9], r[9];
    prt_rot_identity(r_total);
    prt_sh_rotation_build(ORDER, r_total, total);
    double worst_step = 0;
    for (int k = 0; k < STEPS; k++) {
        sh_rand_rotation(&rng, r);
        prt_rot_mul(r, r_total, r_total);
        prt_sh_rotation_build(ORDER, r, step);
        worst_step = fmax(worst_step, sh_orthonormality_error(ORDER, step));
        sh_blocks_mul(ORDER, step, total, next);
        for (int i = 0; i < prt_sh_rotation_size(ORDER); i++)
            total[i] = next[i];
    }
    prt_sh_rotation_build(ORDER, r_total, once);
    double e_chain = sh_orthonormality_error(ORDER, total), e_once = sh_orthonormality_error(ORDER, once);
    double diff = 0;
    for (int i = 0; i < prt_sh_rotation_size(ORDER); i++)
        diff = fmax(diff, fabs(total[i] - once[i]));
    printf("worst single build %.3g; after %d products %.3g; built from the composed matrix %.3g; "
           "difference %.3g\n", worst_step, STEPS, e_chain, e_once, diff);
    /* Each build: 1e-12 (the contract). Roundoff adds up like a random walk over
     * the chain, ~sqrt(10^4) * 19 * 1.1e-16 = 2e-13 per entry; the linear worst
     * case is 2e-11. Threshold 1e-10 for both chains and their difference. */
    CHECK(worst_step <= 1e-12, "a single build is off by %.3g", worst_step);
    CHECK(e_chain <= 1e-10, "product of %d rotations drifted from orthonormal by %.3g", STEPS, e_chain);
    CHECK(e_once <= 1e-10, "rotation of the composed matrix off by %.3g", e_once);
    CHECK(diff <= 1e-10, "the two chains disagree by %.3g", diff);
    return prt_test_end("test_sh_rotate_chain");
}
