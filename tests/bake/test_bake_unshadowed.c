/* Unshadowed transfer against its closed form (Funk-Hecke):
 *   diffuse T_lm = (1/pi) int max(n.w, 0) Y_lm dw = (A_l / pi) Y_lm(n),
 *     A_l = 2 pi int_0^1 t P_l(t) dt = pi, 2 pi/3, pi/4, 0, -pi/24, 0, ...
 *   glossy (M L_const)_lm = int_{n.w > 0} Y_lm dw = H_l Y_lm(n),
 *     H_l = 2 pi int_0^1 P_l(t) dt,
 * for diffuse-only vertices (cosine-weighted samples) and glossy vertices
 * (uniform samples), at order 6. */
#include "test.h"
#include "test_meshes.h"

#define ORDER 6
#define N2 (ORDER * ORDER)

static double legendre(int l, double t)
{
    double p0 = 1, p1 = t;
    if (l == 0)
        return 1;
    for (int k = 2; k <= l; k++) {
        double p2 = ((2 * k - 1) * t * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    return p1;
}

typedef struct result {
    double rms_diffuse, stderr_diffuse, rms_glossy, stderr_glossy;
} result;

static result run(prt_scene *s, int samples, const double *A, const double *H)
{
    prt_bake_params p = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_UNSHADOWED), .order = ORDER,
                         .samples = samples, .threads = 2, .seed = 3};
    prt_transfer t;
    prt_error err;
    result r = {0};
    CHECK(prt_bake(s, &p, &t, NULL, &err), "bake: %s", err.message);
    double sd = 0, sg = 0;
    int nd = 0, ng = 0;
    for (uint32_t v = 0; v < s->vertex_count; v++) {
        double n[3] = {s->normals[3 * v], s->normals[3 * v + 1], s->normals[3 * v + 2]}, y[N2];
        prt_sh_eval_d(ORDER, n, y);
        for (int l = 0; l < ORDER; l++)
            for (int m = -l; m <= l; m++) {
                int i = prt_sh_index(l, m);
                double e = t.diffuse[v * N2 + i] - A[l] / M_PI * y[i];
                sd += e * e;
                nd++;
            }
        int g = t.glossy_slot[v];
        if (g < 0)
            continue;
        const float *m = t.glossy + (size_t)g * N2 * N2;
        for (int j = 0; j < N2; j++)
            for (int k = 0; k < N2; k++)
                CHECK(m[j * N2 + k] == m[k * N2 + j], "unshadowed M symmetric");
        for (int l = 0; l < ORDER; l++)
            for (int mm = -l; mm <= l; mm++) {
                int j = prt_sh_index(l, mm);
                /* M times L_const = 2 sqrt(pi) e_0, compared per unit of env. */
                double e = m[j * N2] - H[l] * y[j] / (2 * sqrt(M_PI));
                sg += e * e;
                ng++;
            }
    }
    r.rms_diffuse = sqrt(sd / nd);
    r.rms_glossy = ng ? sqrt(sg / ng) : 0;
    r.stderr_diffuse = t.diffuse_stderr;
    r.stderr_glossy = t.glossy_stderr;
    CHECK(t.policy == PRT_POLICY_UNSHADOWED && t.order == ORDER && t.samples == samples &&
              t.channels == 1 && t.vertex_count == s->vertex_count && t.seed == 3,
          "header fields");
    prt_transfer_free(&t);
    return r;
}

int main(void)
{
    double A[ORDER], H[ORDER];
    for (int l = 0; l < ORDER; l++) {
        double a = 0, h = 0;
        const int q = 200000;
        for (int k = 0; k < q; k++) {
            double t = (k + 0.5) / q;
            a += t * legendre(l, t) / q;
            h += legendre(l, t) / q;
        }
        A[l] = 2 * M_PI * a;
        H[l] = 2 * M_PI * h;
    }
    const double closed[5] = {M_PI, 2 * M_PI / 3, M_PI / 4, 0, -M_PI / 24};
    for (int l = 0; l < 5; l++)
        CHECK_NEAR(A[l], closed[l], 1e-9, "clamped-cosine factor A_l");

    /* 49 vertices of a small quad with normals spread over the sphere (no rays
     * are traced for unshadowed, so the geometry need not match); every other
     * vertex glossy. */
    prt_scene s;
    tm_begin(&s, 2);
    tm_material(&s, 1, 0.5f, 0.5f, 0);
    double o[3] = {0, 0, 0}, u[3] = {1, 0, 0}, w[3] = {0, 1, 0};
    tm_quad(&s, o, u, w, 6, 0);
    for (uint32_t v = 0; v < s.vertex_count; v++) {
        double z = 1 - 2 * (v + 0.5) / s.vertex_count, ph = v * 2.399963229728653, r = sqrt(1 - z * z);
        s.normals[3 * v] = (float)(r * cos(ph));
        s.normals[3 * v + 1] = (float)(r * sin(ph));
        s.normals[3 * v + 2] = (float)z;
        s.vertex_material[v] = v % 2;
    }
    tm_bounds(&s);

    result lo = run(&s, 64, A, H), hi = run(&s, 4096, A, H);
    printf("S=64: rms diffuse %.3g (stderr %.3g), glossy %.3g (stderr %.3g)\n", lo.rms_diffuse,
           lo.stderr_diffuse, lo.rms_glossy, lo.stderr_glossy);
    printf("S=4096: rms diffuse %.3g (stderr %.3g), glossy %.3g (stderr %.3g)\n", hi.rms_diffuse,
           hi.stderr_diffuse, hi.rms_glossy, hi.stderr_glossy);
    /* Within the reported error bars: the RMS error over all entries is at
     * most 3 RMS standard errors (the iid estimate is an upper bound for the
     * stratified samples, so this has margin rather than 1-in-100 flakes). */
    CHECK(lo.rms_diffuse <= 3 * lo.stderr_diffuse, "S=64 diffuse within error bars");
    CHECK(hi.rms_diffuse <= 3 * hi.stderr_diffuse, "S=4096 diffuse within error bars");
    CHECK(lo.rms_glossy <= 3 * lo.stderr_glossy, "S=64 glossy within error bars");
    CHECK(hi.rms_glossy <= 3 * hi.stderr_glossy, "S=4096 glossy within error bars");
    /* The iid error bar scales as 1/sqrt(S): a factor 8 from 64 to 4096 (25%
     * slack for the sample variance's own noise). */
    CHECK(lo.stderr_diffuse / hi.stderr_diffuse > 6 && lo.stderr_diffuse / hi.stderr_diffuse < 10,
          "diffuse stderr ratio %g", lo.stderr_diffuse / hi.stderr_diffuse);
    CHECK(lo.stderr_glossy / hi.stderr_glossy > 6 && lo.stderr_glossy / hi.stderr_glossy < 10,
          "glossy stderr ratio %g", lo.stderr_glossy / hi.stderr_glossy);
    /* The error itself falls at least as fast as 1/sqrt(S) (a factor 8). */
    CHECK(hi.rms_diffuse < lo.rms_diffuse / 8, "diffuse error falls with S");
    CHECK(hi.rms_glossy < lo.rms_glossy / 8, "glossy error falls with S");
    /* And is small in absolute terms at S=4096 (Y values are O(1)). */
    CHECK(hi.rms_diffuse < 2e-3 && hi.rms_glossy < 2e-2, "absolute error at S=4096");
    tm_free(&s);
    return prt_test_end("test_bake_unshadowed");
}
