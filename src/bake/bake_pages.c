/* Page residency of the bake's large arrays: memory about to be written in
 * full is mapped in one call instead of one page fault per 4 KiB page.
 *
 * Why: a glossy order-5 interreflected bake of the bunny (S = 1024) took
 * ~85,000 page faults (the glossy output's rows, the stored hits, e_prev,
 * the diffuse rows), and the kernel was 8% of its CPU time on the
 * development VM (paravirtualised: a fault's entry and exit are dear, ~7 us
 * a page in a micro benchmark). MADV_POPULATE_WRITE (Linux 5.14) maps a
 * range's pages in one system call: ~8,000 faults and ~2.5% kernel time
 * after. Only the pages the caller's writes would touch are mapped, so the
 * resident set and the peak memory are the same; so are the values (it is
 * only a hint, ignored where unsupported). What stays is the VM's cost of a
 * user page's first access (~6 us per 4 KiB page there, none with huge
 * pages): huge pages on the whole glossy output would also map the rows of
 * the vertices that are not baked (+3.8 MB for the bunny), so they stay
 * limited to the regions the bake writes in full (bake.c). */
#include <stdint.h>
#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

#include "bake/bake_internal.h"

void prt_bake_populate(void *p, size_t bytes)
{
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
    if (!p || !bytes)
        return;
    const long ps = sysconf(_SC_PAGESIZE); /* per call: a cached static would be shared by the threads */
    const size_t page = ps > 0 ? (size_t)ps : 4096;
    const uintptr_t begin = (uintptr_t)p & ~(uintptr_t)(page - 1);
    const uintptr_t end = ((uintptr_t)p + bytes + page - 1) & ~(uintptr_t)(page - 1);
    (void)madvise((void *)begin, end - begin, MADV_POPULATE_WRITE);
#else
    (void)p;
    (void)bytes;
#endif
}

/* One call per run of consecutive slots: a chunk's points are mostly
 * consecutive rows. */
void prt_bake_populate_rows(const prt_bake_ctx *c, uint32_t first, uint32_t end, float *base, size_t row_floats,
                            prt_bake_slots slots)
{
    if (!base)
        return;
    int64_t run0 = -1, run1 = -1; /* slots [run0, run1) */
    for (uint32_t p = first; p <= end; p++) {
        int64_t g = -1;
        if (p < end && c->active[p] && prt_bake_known(c, p) < 0) {
            switch (slots) {
            case PRT_BAKE_SLOT_POINT: g = p; break;
            case PRT_BAKE_SLOT_VERTEX: g = p < c->V ? (int64_t)p : -1; break;
            case PRT_BAKE_SLOT_GLOSSY: g = p < c->V ? c->glossy_slot[p] : -1; break;
            default: g = prt_bake_point_glossy(c, p); break;
            }
        }
        if (g >= 0 && g == run1) {
            run1++;
            continue;
        }
        if (run0 >= 0)
            prt_bake_populate(base + (size_t)run0 * row_floats, (size_t)(run1 - run0) * row_floats * sizeof(float));
        run0 = g >= 0 ? g : -1;
        run1 = g >= 0 ? g + 1 : -1;
    }
}
