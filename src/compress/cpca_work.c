/* The per-thread scratch arena (cpca_work.h): bump allocation from one
 * block; what does not fit goes to blocks of its own until the reset,
 * which replaces the block by one as large as everything taken. */
#include "compress/cpca_work.h"

#include <stdint.h>
#include <stdlib.h>

#define ALIGN 64 /* a cache line, and every vector width the kernels use */

struct prt_cpca_work_spill {
    prt_cpca_work_spill *next;
    unsigned char *memory;
};

static size_t round_up(size_t bytes)
{
    return (bytes + ALIGN - 1) / ALIGN * ALIGN;
}

void *prt_cpca_work_take(prt_cpca_work *w, size_t bytes)
{
    bytes = round_up(bytes ? bytes : 1);
    if (bytes > SIZE_MAX - w->used)
        return NULL;
    if (w->used + bytes <= w->size) {
        void *p = w->base + w->used;
        w->used += bytes;
        return p;
    }
    prt_cpca_work_spill *s = malloc(sizeof *s);
    unsigned char *memory = s ? aligned_alloc(ALIGN, bytes) : NULL;
    if (!memory) {
        free(s);
        return NULL;
    }
    s->memory = memory;
    s->next = w->spill;
    w->spill = s;
    w->used += bytes; /* the block that would have held everything */
    return memory;
}

static void free_spills(prt_cpca_work *w)
{
    while (w->spill) {
        prt_cpca_work_spill *s = w->spill;
        w->spill = s->next;
        free(s->memory);
        free(s);
    }
}

void prt_cpca_work_reset(prt_cpca_work *w)
{
    if (w->spill) {
        free_spills(w);
        free(w->base);
        w->base = aligned_alloc(ALIGN, w->used);
        w->size = w->base ? w->used : 0;
    }
    w->used = 0;
}

void prt_cpca_work_free(prt_cpca_work *w)
{
    if (!w)
        return;
    free_spills(w);
    free(w->base);
    *w = (prt_cpca_work){0};
}
