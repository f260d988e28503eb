/* Projection of lat-long maps onto the SH basis (see sh.h).
 *
 * The sum over pixels of L Y_i dw is taken in the "map frame" d = P w with
 * d = (w_z, w_x, w_y) (a proper rotation, a cyclic permutation), whose polar
 * axis is world +y. Pixel (i, j) then has polar angle theta_j = pi (j + 1/2) / H,
 * shared by the row, and map-frame azimuth alpha_i = atan2(w_x, w_z) =
 * pi / 2 - phi_i with phi_i = 2 pi (i + 1/2) / W - pi, shared by the column.
 * So Y_lm(d) = Lambda_lm(theta_j) A_m(alpha_i): per row we take the azimuthal
 * moments sum_i L(i, j) A_m(alpha_i) (2 order - 1 of them), then multiply by
 * the row's Legendre factors and solid angle. The map-frame coefficients g
 * belong to the function L(P^-1 d), i.e. L rotated by P, so g = Rot(P) f and
 * f = Rot(P^T) g. */
#include "sh/sh.h"

#include <math.h>
#include <string.h>

#include "image/envmap.h"
#include "image/image.h"

#define PRT_SH_MAX_AZ (2 * PRT_SH_MAX_ORDER - 1)
/* Columns per azimuth table: the table lives on the stack (no allocation, so
 * no failure path) and stays in L1 while the rows stream past. */
#define PRT_SH_CHUNK 128

/* Azimuth table: for each column, 1, cos alpha, sin alpha, cos 2 alpha, ... */
static void azimuth_table(int first, int cols, int width, int order, double *table)
{
    const int k = 2 * order - 1;
    (void)k;
    for (int c = 0; c < cols; c++) {
        int i = first + c;
        double *t = table + c; /* entry q at t[q * PRT_SH_CHUNK] */
        t[0] = 1;
        /* m alpha_i = 2 pi m (3 W - 4 i - 2) / (4 W): reduce the integer numerator
         * exactly so the argument of cos/sin stays in [0, 2 pi). */
        long num = 3L * width - 4L * i - 2, den = 4L * width;
        for (int m = 1; m < order; m++) {
            long r = ((long)m * num) % den;
            if (r < 0)
                r += den;
            double a = 2.0 * M_PI * (double)r / (double)den;
            t[(2 * m - 1) * PRT_SH_CHUNK] = cos(a);
            t[2 * m * PRT_SH_CHUNK] = sin(a);
        }
    }
}

/* Azimuthal moments sum_i L(i, j) A_q(alpha_i) of part of a row, RGB. The
 * chunk is first split into channels, then each moment is three dot products
 * with two partial sums each (independent chains the compiler can pair). */
static void row_moments(const float *row, int cols, int channels, int k, const double *table,
                        double *moments /* k x 3 */)
{
    double r[PRT_SH_CHUNK], g[PRT_SH_CHUNK], b[PRT_SH_CHUNK];
    for (int i = 0; i < cols; i++) {
        const float *p = row + (long)i * channels;
        r[i] = p[0];
        g[i] = p[1];
        b[i] = p[2];
    }
    for (int q = 0; q < k; q++) {
        const double *t = table + q * PRT_SH_CHUNK;
        double r0 = 0, r1 = 0, g0 = 0, g1 = 0, b0 = 0, b1 = 0;
        int i = 0;
        for (; i + 1 < cols; i += 2) {
            r0 += t[i] * r[i];
            r1 += t[i + 1] * r[i + 1];
            g0 += t[i] * g[i];
            g1 += t[i + 1] * g[i + 1];
            b0 += t[i] * b[i];
            b1 += t[i + 1] * b[i + 1];
        }
        if (i < cols) {
            r0 += t[i] * r[i];
            g0 += t[i] * g[i];
            b0 += t[i] * b[i];
        }
        moments[3 * q] = r0 + r1;
        moments[3 * q + 1] = g0 + g1;
        moments[3 * q + 2] = b0 + b1;
    }
}


void prt_sh_project_latlong(const struct prt_image *img, int order, double *coeffs)
{
    const int n = order * order, k = 2 * order - 1;
    const int width = img->width, height = img->height, channels = img->channels;
    double g[3 * PRT_SH_MAX_COEFFS];
    memset(g, 0, sizeof(double) * 3 * n);
    double table[PRT_SH_CHUNK * PRT_SH_MAX_AZ];
    for (int i0 = 0; i0 < width; i0 += PRT_SH_CHUNK) {
        int cols = width - i0 < PRT_SH_CHUNK ? width - i0 : PRT_SH_CHUNK;
        azimuth_table(i0, cols, width, order, table);
        for (int j = 0; j < height; j++) {
            double mom[3 * PRT_SH_MAX_AZ];
            row_moments(img->pixels + ((long)j * width + i0) * channels, cols, channels, k, table, mom);
            /* Legendre factors: the basis at map-frame direction (sin theta, 0,
             * cos theta), azimuth 0, is Lambda_l0 for m = 0 and sqrt(2) Lambda_lm
             * for m > 0. */
            double theta = M_PI * (j + 0.5) / height;
            double d[3] = {sin(theta), 0, cos(theta)}, y[PRT_SH_MAX_COEFFS];
            prt_sh_eval_d(order, d, y);
            double dw = prt_latlong_pixel_solid_angle(j, width, height);
            for (int l = 0; l < order; l++)
                for (int m = -l; m <= l; m++) {
                    int am = m < 0 ? -m : m;
                    double lam = y[l * (l + 1) + am] * dw;
                    const double *mo = mom + 3 * (m == 0 ? 0 : m > 0 ? 2 * m - 1 : 2 * am);
                    double *gi = g + 3 * (l * (l + 1) + m);
                    gi[0] += lam * mo[0];
                    gi[1] += lam * mo[1];
                    gi[2] += lam * mo[2];
                }
        }
    }
    /* f = Rot(P^T) g; P^T maps map-frame axes back: w = (d_y, d_z, d_x). */
    static const double pt[9] = {0, 1, 0, 0, 0, 1, 1, 0, 0};
    double blocks[PRT_SH_ROTATION_MAX_SIZE];
    prt_sh_rotation_build(order, pt, blocks);
    prt_sh_rotate(order, blocks, g, coeffs, 3);
}
