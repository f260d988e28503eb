/* prt_transfer helpers shared by the bake, the .prt file and the renderer. */
#include "prtfile/transfer.h"

#include <stdlib.h>
#include <string.h>

void prt_transfer_free(prt_transfer *t)
{
    if (!t)
        return;
    free(t->diffuse);
    free(t->glossy_slot);
    free(t->glossy);
    prt_cpca_destroy(&t->glossy_cpca);
    prt_cpca_destroy(&t->diffuse_cpca);
    free(t->back_vertex);
    free(t->back_diffuse);
    free(t->back_glossy_slot);
    free(t->back_glossy);
    memset(t, 0, sizeof *t);
}

const char *prt_policy_name(prt_policy p)
{
    switch (p) {
    case PRT_POLICY_UNSHADOWED: return "unshadowed";
    case PRT_POLICY_SHADOWED: return "shadowed";
    case PRT_POLICY_INTERREFLECTED: return "interreflected";
    case PRT_POLICY_GLOSSY_INTERREFLECTED: return "glossy-interreflected";
    }
    return "unknown";
}

int prt_policy_parse(const char *name)
{
    if (!name)
        return -1;
    for (int p = PRT_POLICY_UNSHADOWED; p < PRT_POLICY_COUNT; p++)
        if (strcmp(name, prt_policy_name((prt_policy)p)) == 0)
            return p;
    return -1;
}

const char *prt_fit_name(int fit)
{
    switch (fit) {
    case PRT_FIT_VERTEX: return "vertex";
    case PRT_FIT_LEAST_SQUARES: return "least-squares";
    default: return "unknown";
    }
}
