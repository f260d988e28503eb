/* prt bench bake: bake throughput against a bare Embree occlusion loop over
 * the same mesh, origins and directions, measured in the same run.
 *
 * Every measurement runs in a child process (fork) so that its peak memory
 * (ru_maxrss from wait4) is its own. Configurations: the bare loop; diffuse
 * order 3 shadowed (materials forced diffuse-only); the bare loop again with
 * the uniform rays of glossy vertices; glossy order 5 shadowed (every vertex
 * glossy); interreflected B = 2 at orders 3 (diffuse) and 5 (glossy);
 * glossy-interreflected B = 2 against interreflected on every vertex glossy
 * (orders 3 and 5) and with the model's own materials (orders 3 and 5: a
 * scene's mix of glossy and diffuse parts, the default scene's knot over its
 * plate). Each row is compared with the bare loop above it. Each is run K
 * times; medians are printed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "app/bench/bench.h"
#include "app/cli.h"
#include "bake/bake.h"
#include "core/timer.h"
#include "scene/scene.h"

static const char usage[] =
    "usage: prt bench bake [MODEL.glb] [--samples S] [--runs K] [--threads T] [--match TEXT]\n"
    "\n"
    "Bakes MODEL (default ../shared/assets/models/stanford-bunny/bunny.glb) with\n"
    "S rays per vertex (default 1024): diffuse order 3 shadowed, glossy order 5\n"
    "shadowed, interreflected 2 bounces at orders 3 and 5, and times a bare\n"
    "rtcOccluded1 loop over the same rays. Prints the median of K runs (default 3)\n"
    "of time, rays/s, the ratio to the bare loop, and the peak memory of each run.\n"
    "Also glossy-interreflected against interreflected (2 bounces, orders 3 and 5)\n"
    "with every material glossy and with the model's own materials. --match TEXT\n"
    "runs only the configurations whose name contains TEXT (and the bare loops).\n";

typedef struct bench_result {
    double seconds, cpu_seconds, rays, rays_per_second;
    double diffuse_stderr, glossy_stderr;
    int ok;
} bench_result;

typedef struct bench_config {
    const char *name;
    uint32_t policies;
    int order;
    int glossy; /* 1: every material glossy, 0: every material diffuse-only, -1: the model's own */
} bench_config;

static void set_glossy(prt_scene *s, int glossy)
{
    if (glossy < 0)
        return;
    for (uint32_t i = 0; i < s->material_count; i++) {
        prt_material *m = &s->materials[i];
        for (int k = 0; k < 3; k++) {
            m->k_s[k] = glossy ? (m->k_s[k] > 0 ? m->k_s[k] : 0.04f) : 0.0f;
            if (m->rho_d[k] <= 0)
                m->rho_d[k] = 0.8f; /* a metal's albedo would hide the bounce cost */
        }
    }
}

/* Runs one measurement in a child; returns its result and peak RSS (KiB). */
static bench_result run_child(const prt_scene *scene, const bench_config *cfg, int samples, int threads,
                              uint32_t bare_rounds, long *maxrss_kib)
{
    bench_result r = {0};
    int fd[2];
    *maxrss_kib = 0;
    if (pipe(fd) != 0)
        return r;
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0) {
        close(fd[0]);
        close(fd[1]);
        return r;
    }
    if (pid == 0) {
        close(fd[0]);
        bench_result c = {0};
        prt_error err;
        prt_scene s = *scene; /* materials are copied below; the rest is shared read-only */
        prt_material *mats = malloc(sizeof(prt_material) * (scene->material_count ? scene->material_count : 1));
        if (mats) {
            memcpy(mats, scene->materials, sizeof(prt_material) * scene->material_count);
            s.materials = mats;
            prt_bake_params p = {.policies = cfg->policies, .bounces = 2, .order = cfg->order,
                                 .samples = samples, .threads = threads, .seed = 1};
            if (!cfg->policies) {
                uint64_t rays = 0;
                double secs = 0, cpu = 0;
                set_glossy(&s, cfg->glossy); /* glossy vertices cast uniform rays */
                if (prt_bake_bare_occlusion(&s, &p, bare_rounds, &rays, &secs, &cpu, &err)) {
                    c.ok = 1;
                    c.seconds = secs;
                    c.cpu_seconds = cpu;
                    c.rays = (double)rays;
                    c.rays_per_second = rays / secs;
                } else
                    fprintf(stderr, "prt: bench bake: %s\n", err.message);
            } else {
                set_glossy(&s, cfg->glossy);
                prt_transfer t[PRT_POLICY_COUNT];
                prt_bake_stats st;
                if (prt_bake(&s, &p, t, &st, &err)) {
                    c.ok = 1;
                    c.seconds = st.seconds;
                    c.rays = (double)st.rays;
                    c.rays_per_second = st.rays_per_second;
                    c.diffuse_stderr = t[0].diffuse_stderr;
                    c.glossy_stderr = t[0].glossy_stderr;
                    for (int i = 0; i < prt_bake_policy_count(&p); i++)
                        prt_transfer_free(&t[i]);
                } else
                    fprintf(stderr, "prt: bench bake: %s\n", err.message);
            }
        }
        ssize_t w = write(fd[1], &c, sizeof c);
        _exit(w == (ssize_t)sizeof c ? 0 : 1);
    }
    close(fd[1]);
    ssize_t got = read(fd[0], &r, sizeof r);
    close(fd[0]);
    int status = 0;
    struct rusage ru;
    memset(&ru, 0, sizeof ru);
    if (wait4(pid, &status, 0, &ru) == pid) {
        *maxrss_kib = ru.ru_maxrss;
        /* The bake's CPU time is its whole child's (forked after loading). */
        if (r.cpu_seconds == 0)
            r.cpu_seconds = ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec +
                            1e-6 * ru.ru_stime.tv_usec;
    }
    if (got != (ssize_t)sizeof r)
        r.ok = 0;
    return r;
}

int prt_bench_bake(int argc, char **argv)
{
    const char *model = "../shared/assets/models/stanford-bunny/bunny.glb";
    const char *given = NULL, *match = NULL;
    int samples = 1024, runs = 3, threads = 0;
    prt_cli cli = prt_cli_begin("bench bake", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_int(&cli, "--samples", 1, PRT_BAKE_MAX_SAMPLES, &samples)) {
        } else if (prt_cli_int(&cli, "--runs", 1, 100, &runs)) {
        } else if (prt_cli_int(&cli, "--threads", 1, 256, &threads)) {
        } else if (prt_cli_string(&cli, "--match", &match)) {
        } else if (prt_cli_positional(&cli, &given)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (given)
        model = given;
    prt_scene scene;
    prt_error err;
    if (!prt_scene_load_gltf(model, &scene, &err))
        return prt_report(&err);
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    printf("bench bake: %s, %u vertices, %u triangles, S = %d, %d runs, %d threads of %ld cores\n", model,
           scene.vertex_count, scene.triangle_count, samples, runs, threads ? threads : (int)cores, cores);

    /* The bare loop traces every vertex's rays (the bake's pass 0 rays), in
     * rounds that each store at most ~2M of them (48 bytes a ray). A fraction
     * of them (every 18th vertex of the bunny, ~0.2 s) made the baseline, and
     * so every "vs bare", vary by 10-45% between runs on a shared machine. */
    uint64_t total = (uint64_t)scene.vertex_count * samples;
    uint32_t rounds = (uint32_t)(total / (2u << 20) + 1);
    const uint32_t sh = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED), ir = PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED);
    const uint32_t gi = PRT_BAKE_POLICY_BIT(PRT_POLICY_GLOSSY_INTERREFLECTED);
    const bench_config cfgs[] = {
        {"bare rtcOccluded1 loop, cosine rays", 0, 3, 0},
        {"diffuse order 3 shadowed", sh, 3, 0},
        {"diffuse order 3 interreflected B=2", ir, 3, 0},
        {"bare loop, uniform (glossy) rays", 0, 5, 1},
        {"glossy order 5 shadowed", sh, 5, 1},
        {"glossy order 5 interreflected B=2", ir, 5, 1},
        {"glossy order 3 interreflected B=2", ir, 3, 1},
        {"glossy order 3 glossy-interreflected B=2", gi, 3, 1},
        {"glossy order 5 glossy-interreflected B=2", gi, 5, 1},
        {"bare loop, own materials", 0, 3, -1},
        {"own order 3 interreflected B=2", ir, 3, -1},
        {"own order 3 glossy-interreflected B=2", gi, 3, -1},
        {"own order 5 interreflected B=2", ir, 5, -1},
        {"own order 5 glossy-interreflected B=2", gi, 5, -1},
    };
    const int ncfg = (int)(sizeof cfgs / sizeof cfgs[0]);
    double bare_rate = 0, bare_cpu_rate = 0;
    printf("%-41s %7s %7s %9s %7s %11s %7s %8s %11s\n", "configuration", "time s", "M rays", "M rays/s",
           "vs bare", "M rays/cpu-s", "vs bare", "peak MiB", "stderr d/g");
    int status = 0;
    for (int c = 0; c < ncfg; c++) {
        if (match && cfgs[c].policies && !strstr(cfgs[c].name, match))
            continue;
        double secs[100], rates[100], cpurates[100], rays = 0, dse = 0, gse = 0;
        long peak = 0;
        int good = 0;
        for (int k = 0; k < runs; k++) {
            long rss;
            bench_result r = run_child(&scene, &cfgs[c], samples, threads, rounds, &rss);
            if (!r.ok)
                continue;
            secs[good] = r.seconds;
            cpurates[good] = r.cpu_seconds > 0 ? r.rays / r.cpu_seconds : 0;
            rates[good++] = r.rays_per_second;
            rays = r.rays;
            dse = r.diffuse_stderr;
            gse = r.glossy_stderr;
            peak = rss > peak ? rss : peak;
        }
        if (!good) {
            printf("%-41s failed\n", cfgs[c].name);
            status = 1;
            continue;
        }
        double t = prt_median(secs, good), rate = prt_median(rates, good), cpurate = prt_median(cpurates, good);
        if (!cfgs[c].policies) { /* later rows compare with the bare loop above them */
            bare_rate = rate;
            bare_cpu_rate = cpurate;
        }
        char se[32] = "";
        if (cfgs[c].policies)
            snprintf(se, sizeof se, "%.2g/%.2g", dse, gse);
        printf("%-41s %7.2f %7.2f %9.2f %6.0f%% %11.2f %6.0f%% %8.0f %11s\n", cfgs[c].name, t, rays / 1e6,
               rate / 1e6, bare_rate > 0 ? 100 * rate / bare_rate : 0, cpurate / 1e6,
               bare_cpu_rate > 0 ? 100 * cpurate / bare_cpu_rate : 0, peak / 1024.0, se);
        fflush(stdout);
    }
    printf("bare loop: every vertex's rays, in %u rounds of every %u-th vertex, each generated before\n"
           "its timing. Bake times include the BVH build and the error estimate. M rays/cpu-s: rays per\n"
           "CPU second of the run (bare: of the tracing threads), robust against other processes on the\n"
           "cores. stderr = RMS Monte Carlo error diffuse/glossy. peak = ru_maxrss of the run's process\n"
           "(the loaded model included).\n",
           rounds, rounds);
    prt_scene_free(&scene);
    return status;
}
