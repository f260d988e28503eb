/* Scratch memory for the CPCA fit's per-cluster work (cpca_basis.c): an
 * arena per thread that keeps its pages from one cluster to the next. A
 * step of a small cluster is ~0.1 ms of products; allocating and freeing
 * its half a megabyte of buffers each time (fresh pages from the kernel,
 * faulted in again) cost as much again. */
#ifndef PRT_COMPRESS_CPCA_WORK_H
#define PRT_COMPRESS_CPCA_WORK_H

#include <stddef.h>

typedef struct prt_cpca_work_spill prt_cpca_work_spill;

/* Zero-initialise; one thread at a time. */
typedef struct prt_cpca_work {
    unsigned char *base;
    size_t size;                /* bytes at base */
    size_t used;                /* bytes taken since the last reset, spills included */
    prt_cpca_work_spill *spill; /* blocks taken beyond base since the last reset */
} prt_cpca_work;

/* bytes of uninitialised memory, 64-byte aligned, valid until the next
 * reset or free; NULL when out of memory. */
void *prt_cpca_work_take(prt_cpca_work *w, size_t bytes);
/* Gives back everything taken; when some of it did not fit, the arena
 * grows to what was taken, so the same requests fit next time. */
void prt_cpca_work_reset(prt_cpca_work *w);
/* Frees the arena (NULL allowed) and zeroes it. */
void prt_cpca_work_free(prt_cpca_work *w);

#endif
