/* Sphere over a plane, shadowed, constant environment 1, plane albedo a.
 * A sphere of radius r whose centre is at distance D from a plane point,
 * at height h, hides a cap of angular radius asin(r / D) centred at polar
 * angle acos(h / D); when the cap is above the horizon its cosine-weighted
 * solid angle is pi (r / D)^2 (h / D), so the exit radiance is
 * a (1 - r^2 h / D^3), and a (1 - r^2 / h^2) right below the centre. */
#include "test.h"
#include "test_meshes.h"

int main(void)
{
    const double a = 0.8, r = 1.0, h = 2.0;
    prt_scene s;
    tm_begin(&s, 2);
    tm_material(&s, 0, (float)a, 0, 0);
    tm_material(&s, 1, 0.3f, 0, 0);
    double o[3] = {-10, 0, -10}, u[3] = {0, 0, 20}, v[3] = {20, 0, 0}; /* z x x = +y: faces up */
    tm_quad(&s, o, u, v, 20, 0);
    double c[3] = {0, h, 0};
    tm_sphere(&s, c, r, 0, 32, 64, 0, 1);
    tm_bounds(&s);
    prt_bake_params p = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED), .order = 3,
                         .samples = 1024, .threads = 2, .seed = 5};
    prt_transfer t;
    prt_error err;
    prt_bake_stats st;
    if (!prt_bake(&s, &p, &t, &st, &err)) {
        CHECK(0, "bake: %s", err.message);
        return prt_test_end("test_bake_sphere_plane");
    }
    printf("%llu rays, %.2f s, %.3g rays/s, diffuse stderr %.3g\n", (unsigned long long)st.rays,
           st.seconds, st.rays_per_second, t.diffuse_stderr);
    CHECK(st.rays >= (uint64_t)s.vertex_count * 1024, "every vertex traced its rays");
    const double pts[][2] = {{0, 0}, {1, 0}, {0, -2}, {2, 1}, {3, 3}, {5, 0}, {-7, 4}};
    for (int k = 0; k < 7; k++) {
        double q[3] = {pts[k][0], 0, pts[k][1]};
        uint32_t vi = tm_nearest(&s, q);
        double D2 = q[0] * q[0] + h * h + q[2] * q[2], D = sqrt(D2);
        double want = a * (1 - r * r * h / (D2 * D));
        double got = tm_furnace_exit(&s, &t, vi, 0);
        printf("plane (%g, %g): %.5f, want %.5f\n", q[0], q[2], got, want);
        /* 1024 stratified samples resolve the hidden cap to ~0.3% of the
         * hemisphere; the 32 x 64 facets hide ~0.5% less than the sphere: 0.005. */
        CHECK_NEAR(got, want, 0.005, "sphere over plane, shadowed exit");
    }
    /* The sphere's top sees the whole hemisphere (the plane is below its horizon). */
    double top[3] = {0, h + r, 0};
    CHECK_NEAR(tm_furnace_exit(&s, &t, tm_nearest(&s, top), 0), 0.3, 1e-5, "sphere top unshadowed");
    prt_transfer_free(&t);
    tm_free(&s);
    return prt_test_end("test_bake_sphere_plane");
}
