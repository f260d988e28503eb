/* What CPU this is, and which Embree kernels run on it.
 *
 * Embree picks its kernels at run time (SSE2, SSE4.2, AVX, AVX2 or AVX-512,
 * as compiled into the library), and the bake and reference must give the
 * same result under each. PRT_EMBREE_ISA (sse2, sse4.2, avx, avx2, avx512)
 * caps the kernels for a run, so that the tests can bake under every ISA the
 * machine has; unset, Embree takes the widest the CPU supports. */
#ifndef PRT_CORE_CPU_H
#define PRT_CORE_CPU_H

#include <stdbool.h>
#include <stddef.h>

#include "core/error.h"

#define PRT_EMBREE_ISA_COUNT 5

/* The Embree kernel names, narrowest first. */
extern const char *const prt_embree_isa_names[PRT_EMBREE_ISA_COUNT];

/* Whether this CPU can run Embree's kernels for ISA i (index into
 * prt_embree_isa_names), by the feature sets Embree requires of each. */
bool prt_cpu_has_embree_isa(int i);

/* Index of the kernels Embree runs here: PRT_EMBREE_ISA if set (-1 with err
 * filled when it names no ISA or one this CPU lacks), else the widest. */
int prt_embree_isa(prt_error *err);

/* The rtcNewDevice configuration: "threads=T" (T > 0) and, with
 * PRT_EMBREE_ISA set, "isa=NAME". False (err filled) for a bad ISA. */
bool prt_embree_config(char *out, size_t size, int threads, prt_error *err);

/* The CPU's model name ("AMD EPYC", "Intel(R) Xeon(R) CPU @ 2.00GHz"). */
void prt_cpu_model(char *out, size_t size);

#endif
