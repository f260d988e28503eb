/* Normal generation and repair: angle weighting (a cube corner gets the
 * diagonal whatever the faces' triangulation), a tessellated sphere gets
 * normals close to the analytic ones, degenerate triangles are ignored, and
 * zero / NaN normals are replaced. */
#include <math.h>

#include "scene/scene.h"
#include "test.h"

int main(void)
{
    /* Three faces of a cube meeting at the origin's opposite corner (1,1,1):
     * face x=1 split into 2 triangles, y=1 into 4 (fan around its centre),
     * z=1 into 2 the other way. At the corner, the y face's triangles have
     * half the area of the others' (area weighting would tilt away from +y);
     * angle weighting gives 90 degrees per face, so the exact diagonal. */
    float p[] = {
        1, 1, 1,                               /* 0: the corner */
        1, 0, 1, 1, 0, 0, 1, 1, 0,             /* 1-3: face x = 1 */
        0, 1, 1, 0, 1, 0, 1, 1, 0, 0.5f, 1, 0.5f, /* 4-7: face y = 1 (7 = centre) */
        0, 1, 1, 0, 0, 1, 1, 0, 1,             /* 8-10: face z = 1 */
    };
    uint32_t ix[] = {
        0, 1, 2, 0, 2, 3,                       /* x = 1, outward +x */
        7, 0, 6, 7, 6, 5, 7, 5, 4, 7, 4, 0,     /* y = 1 fan, outward +y */
        0, 8, 9, 0, 9, 10,                      /* z = 1, outward +z */
    };
    float n[11 * 3];
    prt_mesh_generate_normals(p, 11, ix, 8, n);
    double d = 1 / sqrt(3.0);
    for (int k = 0; k < 3; k++)
        CHECK_NEAR(n[k], d, 1e-6, "corner normal is the diagonal (angle weighting)");
    CHECK_NEAR(n[3 * 2 + 0], 1, 1e-6, "vertex on one face only gets that face's normal");
    CHECK_NEAR(n[3 * 7 + 1], 1, 1e-6, "face centre");

    /* UV sphere, 32 x 16: generated normals within 1 degree of the exact ones
     * (a vertex's normal from its ring of faces; error O(h^2)). */
    enum { NU = 32, NV = 16 };
    static float sp[(NU * (NV - 1) + 2) * 3], sn[(NU * (NV - 1) + 2) * 3];
    static uint32_t si[NU * (NV - 1) * 2 * 3];
    uint32_t nv = 0, nt = 0;
    for (int j = 1; j < NV; j++)
        for (int i = 0; i < NU; i++) {
            double th = M_PI * j / NV, ph = 2 * M_PI * i / NU;
            sp[3 * nv] = (float)(sin(th) * cos(ph));
            sp[3 * nv + 1] = (float)cos(th);
            sp[3 * nv + 2] = (float)(-sin(th) * sin(ph));
            nv++;
        }
    uint32_t top = nv++, bottom = nv++;
    sp[3 * top + 1] = 1;
    sp[3 * bottom + 1] = -1;
    for (int i = 0; i < NU; i++) {
        uint32_t i1 = (uint32_t)((i + 1) % NU);
        si[3 * nt] = top, si[3 * nt + 1] = (uint32_t)i, si[3 * nt + 2] = i1, nt++;
        uint32_t b = (uint32_t)((NV - 2) * NU);
        si[3 * nt] = bottom, si[3 * nt + 1] = b + i1, si[3 * nt + 2] = b + (uint32_t)i, nt++;
        for (int j = 0; j < NV - 2; j++) {
            uint32_t a = (uint32_t)(j * NU + i), c = (uint32_t)(j * NU) + i1, e = a + NU, f = c + NU;
            si[3 * nt] = a, si[3 * nt + 1] = e, si[3 * nt + 2] = f, nt++;
            si[3 * nt] = a, si[3 * nt + 1] = f, si[3 * nt + 2] = c, nt++;
        }
    }
    prt_mesh_generate_normals(sp, nv, si, nt, sn);
    double worst = 1;
    for (uint32_t v = 0; v < nv; v++) {
        double dot = 0;
        for (int k = 0; k < 3; k++)
            dot += (double)sn[3 * v + k] * sp[3 * v + k];
        worst = fmin(worst, dot);
    }
    CHECK(worst > cos(M_PI / 180), "sphere normals within 1 degree (worst cos %.8f)", worst);

    /* Degenerate triangles contribute nothing; an isolated vertex gets 0. */
    float q[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 5, 5, 5};
    uint32_t qi[] = {0, 1, 2, 0, 1, 3};
    float qn[15];
    prt_mesh_generate_normals(q, 5, qi, 2, qn);
    CHECK_NEAR(qn[2], 1, 1e-6, "degenerate triangle ignored");
    CHECK(qn[12] == 0 && qn[13] == 0 && qn[14] == 0, "unreferenced vertex gets zero");

    /* Repair: zero, NaN and infinite normals replaced; others normalised. */
    float rn[15] = {0, 0, 0, 0, 0, 2, NAN, 0, 1, INFINITY, 0, 0, 0, 0, 0};
    uint32_t bad = prt_mesh_repair_normals(q, 5, qi, 2, rn);
    CHECK(bad == 4, "4 bad normals (zero, NaN, inf, isolated zero): %u", bad);
    CHECK_NEAR(rn[2], 1, 1e-6, "zero -> generated");
    CHECK_NEAR(rn[5], 1, 1e-6, "non-unit normalised");
    CHECK_NEAR(rn[8], 1, 1e-6, "NaN -> generated");
    CHECK(rn[13] == 1, "isolated vertex -> +Y");
    return prt_test_end("test_normals");
}
