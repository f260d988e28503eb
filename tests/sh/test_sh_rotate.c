/* SH rotation (Ivanic-Ruedenberg) against the definition f'(w) = f(R^-1 w),
 * and its algebra: identity, composition, inverse, half turns, axes at and
 * near the poles, per-band energy, orthonormality in double and float. */
#include "core/rotation.h"
#include "sh/sh.h"
#include "sh_util.h"
#include "test.h"

#define ORDER PRT_SH_MAX_ORDER
#define NB PRT_SH_ROTATION_MAX_SIZE

static double max_block_diff(int order, const double *a, const double *b)
{
    double worst = 0;
    for (int k = 0; k < prt_sh_rotation_size(order); k++)
        worst = fmax(worst, fabs(a[k] - b[k]));
    return worst;
}

/* The rotated expansion equals the original expansion at R^-1 w, at 40
 * random points. Metric: max abs difference over points, relative to the sum
 * of |coefficients| (a bound on |f|). 1e-12: double evaluation and rotation
 * roundoff at order 10 are ~1e-14. */
static void check_rotated_function(int order, const double r[9], uint64_t *rng, const char *what)
{
    static double blocks[NB];
    double c[PRT_SH_MAX_COEFFS], c2[PRT_SH_MAX_COEFFS], scale = 0;
    for (int i = 0; i < order * order; i++) {
        c[i] = sh_rand_signed(rng);
        scale += fabs(c[i]);
    }
    prt_sh_rotation_build(order, r, blocks);
    prt_sh_rotate(order, blocks, c, c2, 1);
    double worst = 0;
    for (int k = 0; k < 40; k++) {
        double w[3], rinv_w[3], rt[9];
        sh_rand_dir(rng, w);
        prt_rot_transpose(r, rt);
        prt_rot_apply(rt, w, rinv_w);
        worst = fmax(worst, fabs(sh_expand(order, c2, 1, 0, w) - sh_expand(order, c, 1, 0, rinv_w)));
    }
    CHECK(worst <= 1e-12 * scale, "%s: order %d rotated expansion differs from f(R^-1 w) by %.3g", what,
          order, worst / scale);
    CHECK(sh_orthonormality_error(order, blocks) <= 1e-12, "%s: order %d blocks not orthonormal (%.3g)",
          what, order, sh_orthonormality_error(order, blocks));
}

int main(void)
{
    uint64_t rng = 0x9e3779b97f4a7c15ULL;
    static double a[NB], b[NB], ab[NB], c[NB];

    /* Identity gives identity blocks, exactly up to roundoff. */
    double id[9];
    prt_rot_identity(id);
    prt_sh_rotation_build(ORDER, id, a);
    for (int l = 0; l < ORDER; l++) {
        int n = 2 * l + 1;
        double worst = 0;
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++)
                worst = fmax(worst, fabs(a[prt_sh_rotation_offset(l) + i * n + j] - (i == j)));
        CHECK(worst <= 1e-14, "identity: band %d off by %.3g", l, worst);
    }

    /* Band 1 is R with rows and columns in the order (y, z, x). */
    double r[9];
    sh_rand_rotation(&rng, r);
    prt_sh_rotation_build(2, r, a);
    static const int ax[3] = {1, 2, 0};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            CHECK(a[1 + 3 * i + j] == r[3 * ax[i] + ax[j]], "band 1 entry (%d, %d)", i, j);

    /* The definition, for random rotations at every order up to 10 and at 16. */
    for (int order = 1; order <= 10; order++)
        for (int t = 0; t < 3; t++) {
            sh_rand_rotation(&rng, r);
            check_rotated_function(order, r, &rng, "random rotation");
        }
    sh_rand_rotation(&rng, r);
    check_rotated_function(ORDER, r, &rng, "random rotation");

    /* Axes at and near the poles (+-z, the basis's polar axis, and +-y, the
     * lat-long map's), tiny angles and angles near a half turn. */
    const double axes[][3] = {{0, 0, 1}, {0, 0, -1}, {1e-9, 0, 1}, {0, 1e-7, -1}, {0, 1, 0},
                              {1e-8, 1, 0}, {1, 0, 0}, {1, 1, 1}};
    const double angles[] = {1e-9, 0.5, 90, 179.999999, 180, 270, -33};
    for (unsigned i = 0; i < sizeof axes / sizeof axes[0]; i++)
        for (unsigned k = 0; k < sizeof angles / sizeof angles[0]; k++) {
            prt_rot_axis_angle(axes[i], angles[k], r);
            check_rotated_function(10, r, &rng, "axis near a pole");
        }

    /* Half turns about x, y, z are diagonal: from Y_lm(theta, phi) under
     * (theta, phi) -> (pi - theta, -phi), (pi - theta, pi - phi), (theta, phi + pi):
     * about x: (-1)^(l+m) for m >= 0 and -(-1)^(l+m) for m < 0;
     * about y: (-1)^l for m >= 0 and -(-1)^l for m < 0; about z: (-1)^m. */
    for (int axis = 0; axis < 3; axis++) {
        double v[3] = {axis == 0, axis == 1, axis == 2};
        prt_rot_axis_angle(v, 180, r);
        prt_sh_rotation_build(ORDER, r, a);
        double worst = 0;
        for (int l = 0; l < ORDER; l++) {
            int n = 2 * l + 1;
            for (int m = -l; m <= l; m++) {
                int am = m < 0 ? -m : m;
                double s = axis == 0 ? ((l + am) % 2 ? -1 : 1) * (m < 0 ? -1 : 1)
                         : axis == 1 ? (l % 2 ? -1 : 1) * (m < 0 ? -1 : 1)
                                     : (am % 2 ? -1 : 1);
                for (int q = -l; q <= l; q++) {
                    double want = q == m ? s : 0;
                    worst = fmax(worst, fabs(a[prt_sh_rotation_offset(l) + (m + l) * n + q + l] - want));
                }
            }
        }
        CHECK(worst <= 1e-13, "half turn about axis %d: off by %.3g", axis, worst);
    }

    /* Composition and inverse at order 16: B(R1 R2) = B(R1) B(R2), B(R^T) = B(R)^T.
     * 1e-12: a few hundred roundoff-sized terms per entry. */
    for (int t = 0; t < 5; t++) {
        double r1[9], r2[9], r12[9], rt[9];
        sh_rand_rotation(&rng, r1);
        sh_rand_rotation(&rng, r2);
        prt_rot_mul(r1, r2, r12);
        prt_sh_rotation_build(ORDER, r1, a);
        prt_sh_rotation_build(ORDER, r2, b);
        prt_sh_rotation_build(ORDER, r12, c);
        sh_blocks_mul(ORDER, a, b, ab);
        CHECK(max_block_diff(ORDER, ab, c) <= 1e-12, "composition off by %.3g", max_block_diff(ORDER, ab, c));
        prt_rot_transpose(r1, rt);
        prt_sh_rotation_build(ORDER, rt, b);
        double worst = 0;
        for (int l = 0; l < ORDER; l++) {
            int n = 2 * l + 1, off = prt_sh_rotation_offset(l);
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++)
                    worst = fmax(worst, fabs(b[off + i * n + j] - a[off + j * n + i]));
        }
        CHECK(worst <= 1e-12, "inverse is not the transpose: %.3g", worst);
        /* Quaternion path: the same blocks as the matrix it stands for. */
        double q[4] = {0.3 + t, -0.2, 0.7, 0.1 * t}, rq[9];
        prt_rot_from_quat(q, rq);
        prt_sh_rotation_build_quat(ORDER, q, a);
        prt_sh_rotation_build(ORDER, rq, b);
        CHECK(max_block_diff(ORDER, a, b) == 0, "quaternion build differs from matrix build");
    }

    /* Per-band energy is preserved (RGB, order 10): relative 1e-13. */
    {
        double cin[3 * 100], cout[3 * 100];
        for (int i = 0; i < 300; i++)
            cin[i] = sh_rand_signed(&rng);
        sh_rand_rotation(&rng, r);
        prt_sh_rotation_build(10, r, a);
        prt_sh_rotate(10, a, cin, cout, 3);
        for (int l = 0; l < 10; l++)
            for (int ch = 0; ch < 3; ch++) {
                double e0 = 0, e1 = 0;
                for (int i = l * l; i < (l + 1) * (l + 1); i++) {
                    e0 += cin[3 * i + ch] * cin[3 * i + ch];
                    e1 += cout[3 * i + ch] * cout[3 * i + ch];
                }
                CHECK_NEAR(e1, e0, 1e-13 * e0, "band energy");
            }
        /* Generic channel count gives the same as the RGB path. */
        double c1[100], c1o[100];
        for (int i = 0; i < 100; i++)
            c1[i] = cin[3 * i + 1];
        prt_sh_rotate(10, a, c1, c1o, 1);
        for (int i = 0; i < 100; i++)
            CHECK_NEAR(c1o[i], cout[3 * i + 1], 1e-15, "one channel vs RGB");

        /* Float path: orthonormal to 1e-6 (rounded double blocks: ~1e-7 per
         * entry times sqrt(2l + 1)), and rotate_f within 1e-5 of double. */
        static float fb[NB];
        float fin[300], fout[300];
        for (int i = 0; i < 300; i++)
            fin[i] = (float)cin[i];
        for (int order = 1; order <= ORDER; order++) {
            prt_sh_rotation_build_f(order, r, fb);
            double worst = 0;
            for (int l = 0; l < order; l++) {
                const int n = 2 * l + 1;
                const float *bb = fb + prt_sh_rotation_offset(l);
                for (int i = 0; i < n; i++)
                    for (int j = 0; j < n; j++) {
                        float s = 0;
                        for (int k = 0; k < n; k++)
                            s += bb[i * n + k] * bb[j * n + k];
                        worst = fmax(worst, fabs(s - (i == j)));
                    }
            }
            CHECK(worst <= 1e-6, "float blocks order %d not orthonormal: %.3g", order, worst);
        }
        prt_sh_rotation_build_f(10, r, fb);
        prt_sh_rotate_f(10, fb, fin, fout, 3);
        for (int i = 0; i < 300; i++)
            CHECK_NEAR(fout[i], cout[i], 1e-5, "float rotate vs double");
    }
    return prt_test_end("test_sh_rotate");
}
