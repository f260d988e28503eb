/* CPU model and Embree kernel selection (core/cpu.h). */
#include "core/cpu.h"

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#endif

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const prt_embree_isa_names[PRT_EMBREE_ISA_COUNT] = {"sse2", "sse4.2", "avx", "avx2", "avx512"};

#if defined(__x86_64__) || defined(__i386__)
/* LZCNT (AMD's ABM bit, CPUID 0x80000001 ECX bit 5): clang's __builtin_cpu_supports knows no name for it. */
static bool has_lzcnt(void)
{
    unsigned a, b, c, d;
    return __get_cpuid(0x80000001u, &a, &b, &c, &d) && (c & (1u << 5));
}
#endif

bool prt_cpu_has_embree_isa(int i)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_cpu_init();
    switch (i) {
    case 0:
        return __builtin_cpu_supports("sse2");
    case 1:
        return __builtin_cpu_supports("sse4.2") && __builtin_cpu_supports("popcnt");
    case 2:
        return prt_cpu_has_embree_isa(1) && __builtin_cpu_supports("avx");
    case 3: /* Embree's AVX2 also needs FMA3, BMI1/2 and LZCNT (abm) */
        return prt_cpu_has_embree_isa(2) && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
               __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2") && has_lzcnt();
    case 4: /* the Skylake-X set */
        return prt_cpu_has_embree_isa(3) && __builtin_cpu_supports("avx512f") &&
               __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512cd") &&
               __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
    default:
        return false;
    }
#else
    (void)i;
    return false;
#endif
}

int prt_embree_isa(prt_error *err)
{
    const char *want = getenv("PRT_EMBREE_ISA");
    if (want && *want) {
        for (int i = 0; i < PRT_EMBREE_ISA_COUNT; i++)
            if (strcmp(want, prt_embree_isa_names[i]) == 0) {
                if (prt_cpu_has_embree_isa(i))
                    return i;
                prt_fail(err, "PRT_EMBREE_ISA=%s: this CPU cannot run those kernels", want);
                return -1;
            }
        prt_fail(err, "PRT_EMBREE_ISA=%s: not an Embree ISA (sse2, sse4.2, avx, avx2 or avx512)", want);
        return -1;
    }
    int best = 0;
    for (int i = 1; i < PRT_EMBREE_ISA_COUNT; i++)
        if (prt_cpu_has_embree_isa(i))
            best = i;
    return best;
}

bool prt_embree_config(char *out, size_t size, int threads, prt_error *err)
{
    int isa = prt_embree_isa(err);
    if (isa < 0)
        return false;
    const char *want = getenv("PRT_EMBREE_ISA");
    int n = snprintf(out, size, "threads=%d", threads > 0 ? threads : 0);
    if (want && *want && n >= 0 && (size_t)n < size)
        snprintf(out + n, size - (size_t)n, ",isa=%s", prt_embree_isa_names[isa]);
    return true;
}

void prt_cpu_model(char *out, size_t size)
{
    snprintf(out, size, "unknown CPU");
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f)
        return;
    char line[512];
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "model name", 10) != 0)
            continue;
        const char *v = strchr(line, ':');
        if (!v)
            break;
        v++;
        while (*v == ' ' || *v == '\t')
            v++;
        size_t len = strcspn(v, "\n");
        snprintf(out, size, "%.*s", (int)len, v);
        break;
    }
    fclose(f);
}
