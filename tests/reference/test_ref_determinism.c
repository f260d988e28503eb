/* Renders depend only on the seed: the same image bit for bit with 1 or 3
 * threads and any pass split; a different seed gives a different image.
 * Also checks single-sided back faces are invisible to camera rays and that
 * --rotate-object turns the geometry in place (a plane rotated 180 degrees
 * about X shows its back: invisible when single-sided). */
#include "core/rotation.h"
#include "ref_scenes.h"
#include "test.h"

static prt_image render(const prt_reference *ref, int threads, int pass_spp, uint64_t seed)
{
    prt_camera cam = {.width = 20, .height = 12, .pos = {0.5, 2.5, 4}, .target = {0, 0.5, 0}};
    prt_camera_update(&cam);
    prt_reference_render_params rp = {.spp = 6, .pass_spp = pass_spp, .threads = threads,
                                      .seed = seed};
    prt_image img = {0};
    prt_error err;
    CHECK(prt_reference_render(ref, &cam, &rp, &img, &err), "render: %s", err.message);
    return img;
}

static void determinism(void)
{
    prt_scene scene = {0};
    ref_scene_sphere_over_floor(&scene);
    prt_image env = ref_constant_env(16, 8, 1.0);
    prt_image_pixel(&env, 3, 2)[0] = 40;
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params p = {.policy = PRT_POLICY_INTERREFLECTED, .bounces = 2};
    CHECK(prt_reference_create(&ref, &scene, &env, &p, &err), "create: %s", err.message);
    prt_image a = render(ref, 1, 0, 9), b = render(ref, 3, 1, 9), d = render(ref, 2, 6, 10);
    size_t bytes = (size_t)a.width * a.height * 4 * sizeof(float);
    CHECK(a.pixels && b.pixels && memcmp(a.pixels, b.pixels, bytes) == 0,
          "1 thread, 1 pass vs 3 threads, 6 passes differ");
    CHECK(a.pixels && d.pixels && memcmp(a.pixels, d.pixels, bytes) != 0,
          "another seed gives the same image");
    prt_image_free(&a);
    prt_image_free(&b);
    prt_image_free(&d);
    prt_reference_destroy(&ref);
    prt_image_free(&env);
    ref_scene_free(&scene);
}

static double render_coverage(const prt_scene *scene, const double *rot)
{
    prt_image env = ref_constant_env(8, 4, 1.0);
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params p = {.rotate_object = rot};
    double cover = -1;
    if (prt_reference_create(&ref, scene, &env, &p, &err)) {
        prt_camera cam = {.width = 8, .height = 8, .pos = {0, 3, 0.01}, .target = {0, 0, 0}};
        prt_camera_update(&cam);
        prt_reference_render_params rp = {.spp = 1, .pixel_centers = true};
        prt_image img;
        if (prt_reference_render(ref, &cam, &rp, &img, &err)) {
            cover = 0;
            for (int k = 0; k < 64; k++)
                cover += img.pixels[4 * k + 3] / 64;
            prt_image_free(&img);
        }
        prt_reference_destroy(&ref);
    }
    prt_image_free(&env);
    return cover;
}

static void back_faces(void)
{
    /* A large plane facing +Y seen from above: fully covered; rotated 180
     * degrees about X it faces down: single-sided, so invisible; double-sided,
     * covered again. */
    double flip[9];
    prt_rot_axis_angle((double[3]){1, 0, 0}, 180, flip);
    for (int ds = 0; ds < 2; ds++) {
        prt_scene scene = {0};
        uint32_t m = ref_scene_material(&scene, 0.5, 0, 0, ds);
        ref_scene_floor(&scene, 0, 0, 0, 10, m);
        CHECK(render_coverage(&scene, NULL) == 1, "front face coverage");
        double cov = render_coverage(&scene, flip);
        CHECK(cov == (ds ? 1 : 0), "back face coverage %g (double-sided %d)", cov, ds);
        ref_scene_free(&scene);
    }
}

/* Interreflection off a textured floor with indirect_texture_average equals
 * the same floor untextured with albedo times the texture's average (the
 * paths are the same: texturing draws no random numbers). */
static void texture_average(void)
{
    double results[2][3];
    for (int variant = 0; variant < 2; variant++) {
        prt_scene scene = {0};
        uint32_t ms = ref_scene_material(&scene, 0.5, 0, 0, 0);
        uint32_t mf = ref_scene_material(&scene, variant ? 0.8 * 0.25 : 0.8, 0, 0, 0);
        double c[3] = {0, 1, 0};
        ref_scene_sphere(&scene, c, 0.5, 12, 6, 0, ms);
        ref_scene_floor(&scene, 0, 0, 0, 3, mf);
        if (variant == 0) {
            scene.textures = calloc(1, sizeof *scene.textures);
            scene.texture_count = 1;
            scene.textures[0].width = scene.textures[0].height = 2;
            scene.textures[0].rgba = calloc(16, 1);
            for (int k = 0; k < 4; k++) /* one white texel of four: average 0.25 */
                for (int ch = 0; ch < 4; ch++)
                    scene.textures[0].rgba[4 * k + ch] = (k == 0 || ch == 3) ? 255 : 0;
            for (int ch = 0; ch < 3; ch++)
                scene.textures[0].average[ch] = 0.25f;
            /* UV at the centre of the white texel: exact lookup would give 1. */
            scene.uvs = calloc(2 * (size_t)scene.vertex_count, sizeof(float));
            for (uint32_t k = 0; k < 2 * scene.vertex_count; k++)
                scene.uvs[k] = 0.25f;
            scene.materials[mf].texture = 0;
        }
        prt_image env = ref_constant_env(8, 4, 1.0);
        prt_reference *ref = NULL;
        prt_error err;
        prt_reference_params p = {.policy = PRT_POLICY_INTERREFLECTED, .bounces = 1,
                                  .indirect_texture_average = true};
        CHECK(prt_reference_create(&ref, &scene, &env, &p, &err), "create: %s", err.message);
        /* The bottom of the sphere faces the floor. */
        prt_reference_point pt = {.p = {0, 0.5, 0}, .n = {0, -1, 0}, .ng = {0, -1, 0},
                                  .rho_d = {0.5, 0.5, 0.5}};
        double v[3] = {0, -1, 0};
        if (ref)
            prt_reference_exit_radiance(ref, &pt, v, 500, 4, results[variant], NULL);
        prt_reference_destroy(&ref);
        prt_image_free(&env);
        ref_scene_free(&scene);
    }
    CHECK_NEAR(results[0][0], results[1][0], 1e-6 * results[1][0], "texture average indirect");
}

int main(void)
{
    determinism();
    back_faces();
    texture_average();
    return prt_test_end("ref_determinism");
}
