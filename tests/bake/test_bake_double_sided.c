/* Back faces. A plate (albedo 0.8) 1 m above a floor (albedo 0.5), one bounce:
 *  A: plate double-sided, normals up;  B: double-sided, normals down (winding
 *  flipped);  C: single-sided, normals up.
 * The floor sees the plate's underside: in A its back face (reflecting with
 * the flipped normal), in B its front face; physically the same, so the floor
 * agrees within Monte Carlo error. In C the underside is a single-sided back
 * face: it blocks and reflects nothing, so the floor gets less light. The
 * shadowed floor is the same bit for bit in all three (visibility only). */
#include "test.h"
#include "test_meshes.h"

static void build(prt_scene *s, int variant)
{
    tm_begin(s, 2);
    tm_material(s, 0, 0.5f, 0, 0);
    tm_material(s, 1, 0.8f, 0, variant != 2);
    double o[3] = {-4, 0, -4}, u[3] = {0, 0, 8}, w[3] = {8, 0, 0};
    tm_quad(s, o, u, w, 8, 0);
    double po[3] = {-1, 1, -1}, pu[3] = {0, 0, 2}, pw[3] = {2, 0, 0};
    if (variant == 1)
        tm_quad(s, po, pw, pu, 4, 1);
    else
        tm_quad(s, po, pu, pw, 4, 1);
    tm_bounds(s);
}

int main(void)
{
    const int S = 1024;
    prt_bake_params p = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED) |
                                     PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED),
                         .bounces = 2, .order = 3, .samples = S, .threads = 2, .seed = 4};
    prt_scene s[3];
    prt_transfer t[3][2];
    prt_error err;
    for (int k = 0; k < 3; k++) {
        build(&s[k], k);
        CHECK(prt_bake(&s[k], &p, t[k], NULL, &err), "bake: %s", err.message);
    }
    uint32_t floor_vertices = 81;
    double max_ab = 0, min_ac = 1e9;
    for (uint32_t v = 0; v < floor_vertices; v++) {
        CHECK(t[0][0].diffuse[v * 9] == t[1][0].diffuse[v * 9] && t[0][0].diffuse[v * 9] == t[2][0].diffuse[v * 9],
              "shadowed floor identical");
        double px = s[0].positions[3 * v], pz = s[0].positions[3 * v + 2];
        if (fabs(px) > 1 || fabs(pz) > 1)
            continue; /* right below the plate */
        double ea = tm_furnace_exit(&s[0], &t[0][1], v, 0), eb = tm_furnace_exit(&s[1], &t[1][1], v, 0),
               ec = tm_furnace_exit(&s[2], &t[2][1], v, 0);
        printf("floor (%g, %g): A %.4f B %.4f C %.4f\n", px, pz, ea, eb, ec);
        max_ab = fmax(max_ab, fabs(ea - eb));
        min_ac = fmin(min_ac, ea - ec);
    }
    /* A and B differ only in the underside points' sample shifts: a Monte
     * Carlo difference of the second bounce, ~0.3% of S = 1024 samples. */
    CHECK(max_ab < 0.01, "double-sided back face = flipped front face (max diff %g)", max_ab);
    /* With two bounces the underside passes on floor light (0.8 x ~0.2 over
     * a third to a half of the floor's cosine-weighted hemisphere): at least
     * 0.02 more than a black underside everywhere below the plate. */
    CHECK(min_ac > 0.02, "single-sided back face reflects nothing (min gain %g)", min_ac);
    for (int k = 0; k < 3; k++) {
        prt_transfer_free(&t[k][0]);
        prt_transfer_free(&t[k][1]);
        tm_free(&s[k]);
    }
    return prt_test_end("test_bake_double_sided");
}
