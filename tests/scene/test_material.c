/* prt_material_derive against CONVENTIONS.md "Shading model":
 *   k_s = 0.04 specular (1 - metallic) + baseColor metallic
 *   rho_d = baseColor (1 - metallic) (1 - 0.04 specular)
 *   alpha = roughness^2, s = max(0, 1 / (2 alpha^2) - 1/2). */
#include "scene/scene.h"
#include "test.h"

static prt_material make(float base, float metallic, float roughness, float specular)
{
    prt_material m;
    memset(&m, 0, sizeof m);
    m.base_color[0] = m.base_color[1] = m.base_color[2] = base;
    m.base_color[3] = 1;
    m.metallic = metallic;
    m.roughness = roughness;
    m.specular = specular;
    m.texture = -1;
    prt_material_derive(&m);
    return m;
}

int main(void)
{
    /* White dielectric, specular 1: rho_d + k_s = 0.96 + 0.04 = 1 (energy conserved). */
    prt_material m = make(1, 0, 0.5f, 1);
    for (int c = 0; c < 3; c++) {
        CHECK_NEAR(m.rho_d[c] + m.k_s[c], 1, 1e-7, "white dielectric conserves energy");
        CHECK_NEAR(m.k_s[c], 0.04, 1e-7, "dielectric k_s");
    }
    CHECK(prt_material_is_glossy(&m), "a dielectric is glossy (k_s = 0.04)");
    /* specularFactor 0: pure Lambertian. */
    m = make(0.7f, 0, 0.5f, 0);
    CHECK(m.k_s[0] == 0 && m.k_s[1] == 0 && m.k_s[2] == 0, "specular 0: k_s = 0");
    CHECK_NEAR(m.rho_d[0], 0.7, 1e-7, "specular 0: rho_d = base");
    CHECK(!prt_material_is_glossy(&m), "specular 0 is not glossy");
    /* Metal: no diffuse, k_s = base. */
    m = make(0.6f, 1, 0.5f, 1);
    CHECK(m.rho_d[0] == 0, "metallic 1: rho_d = 0");
    CHECK_NEAR(m.k_s[0], 0.6, 1e-7, "metallic 1: k_s = base");
    /* Half metal, colour per channel. */
    m = make(0.5f, 0.5f, 0.5f, 1);
    m.base_color[1] = 0.2f;
    prt_material_derive(&m);
    CHECK_NEAR(m.k_s[1], 0.04 * 0.5 + 0.2 * 0.5, 1e-7, "k_s mixes per channel");
    CHECK_NEAR(m.rho_d[1], 0.2 * 0.5 * 0.96, 1e-7, "rho_d per channel");
    /* Exponent: roughness 0.3 -> alpha 0.09 -> s = 1 / (2 * 0.0081) - 0.5 = 61.228... */
    m = make(1, 0, 0.3f, 1);
    double a = 0.3f * 0.3f;
    CHECK_NEAR(m.phong_s, 1 / (2 * (double)(float)a * (double)(float)a) - 0.5, 1e-3, "s at roughness 0.3");
    CHECK_NEAR(m.phong_s, 61.2284, 1e-3, "s at roughness 0.3 by hand");
    /* roughness 1: 1/2 - 1/2 = 0 (uniform lobe); beyond 2^-1/4 the max clamps at 0. */
    CHECK(make(1, 0, 1, 1).phong_s == 0, "s = 0 at roughness 1");
    CHECK(make(1, 0, 0.9f, 1).phong_s > 0, "s > 0 below roughness 1");
    /* roughness 0 would be infinite: alpha clamps at 1e-4 (s = 5e7, a mirror at any order). */
    float s0 = make(1, 0, 0, 1).phong_s;
    CHECK(isfinite(s0) && s0 > 4e7, "roughness 0 gives a large finite s: %g", s0);
    /* glTF's default material (white, metallic 1, roughness 1): all glossy,
     * a uniform lobe about the reflection direction, no diffuse. */
    m = make(1, 1, 1, 1);
    CHECK(m.k_s[0] == 1 && m.rho_d[0] == 0 && m.phong_s == 0, "default material");
    return prt_test_end("test_material");
}
