/* Reuse of an earlier bake's points (bake.h "Reuse"): a known point is
 * not probed, moved or traced; pass 0 copies its earlier rows (every
 * policy's, the shadowed row the bounces start from) and each bounce its
 * earlier transfer after that bounce, which the other points' bounces then
 * gather like any other vertex's. The record is what a later bake needs of
 * this one beyond its outputs: buried states, back-side points, shadowed
 * rows and the transfer between bounces. */
#include <stdlib.h>
#include <string.h>

#include "bake/bake_internal.h"

void prt_bake_record_free(prt_bake_record *r)
{
    if (!r)
        return;
    free(r->state);
    free(r->back_point);
    free(r->shadowed);
    free(r->bounce);
    free(r->moved);
    memset(r, 0, sizeof *r);
}

static uint32_t resolved_policies(const prt_bake_params *p)
{
    uint32_t pol = p->policies & PRT_BAKE_POLICY_MASK;
    return pol ? pol : PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED);
}

bool prt_bake_reuse_init(prt_bake_ctx *c, prt_error *err)
{
    const prt_bake_params *p = c->params;
    c->record = p->record;
    if (c->record)
        memset(c->record, 0, sizeof *c->record);
    c->reuse = p->reuse;
    if (!c->reuse)
        return true;
    const prt_bake_record *r = c->reuse->record;
    const bool bounces = c->want_i || c->want_g;
    if (!r || !c->reuse->t || !c->reuse->from || c->want_g || r->policies != resolved_policies(p) ||
        r->order != c->order || r->samples != c->S || (bounces && r->bounces != c->bounces))
        return prt_fail(err, "bake: points reused from a bake of other parameters or of glossy-interreflected");
    if (c->tsh && !r->shadowed)
        return prt_fail(err, "bake: points reused from a bake without shadowed rows");
    c->known = malloc(sizeof(int32_t) * (c->P ? c->P : 1));
    if (!c->known)
        return prt_fail(err, "bake: out of memory for %u bake points", c->P);
    for (uint32_t q = 0; q < c->P; q++)
        c->known[q] = -1;
    /* A glossy vertex's matrices are in every output, a diffuse one's in none. */
    const int32_t *old_slot = c->reuse->t[0].glossy_slot;
    for (uint32_t v = 0; v < c->V; v++) {
        const int32_t q = c->reuse->from[v];
        if (q < 0 || (uint32_t)q >= r->vertex_count || !c->active[v])
            continue;
        if ((c->back_point[v] >= 0) != (r->back_point[q] >= 0) || (c->glossy_slot[v] >= 0) != (old_slot[q] >= 0))
            continue; /* not the same kind of point: baked afresh */
        c->known[v] = q;
        if (c->back_point[v] >= 0)
            c->known[c->back_point[v]] = r->back_point[q];
    }
    /* A moved point keeps where it was baked: the error estimate traces it
     * from there (positions re-centred on the same bounding box's centre
     * here: a refined mesh keeps its box; converted if not). */
    const bool same_center = memcmp(r->center, c->dev.center, sizeof r->center) == 0;
    for (uint32_t q = 0; q < c->P; q++) {
        const int32_t k = c->known[q];
        if (k < 0 || r->state[k] != 2)
            continue;
        const float *m = r->moved + 6 * (size_t)k;
        for (int i = 0; i < 3; i++) {
            c->origin[3 * (size_t)q + i] = same_center ? m[i] : (m[i] + r->center[i]) - c->dev.center[i];
            c->normal[3 * (size_t)q + i] = m[3 + i];
        }
    }
    return true;
}

/* The earlier outputs of the policies of this bake, in enum order. */
static const prt_transfer *earlier(const prt_bake_ctx *c, prt_policy policy)
{
    int slot = 0;
    if (policy > PRT_POLICY_UNSHADOWED)
        slot += c->want_u;
    if (policy > PRT_POLICY_SHADOWED)
        slot += c->want_s;
    return &c->reuse->t[slot];
}

/* Row of earlier point q in t's front (diffuse) or back-side rows. */
static const float *earlier_row(const prt_bake_ctx *c, const prt_transfer *t, uint32_t q)
{
    const size_t len = (size_t)t->channels * c->n2;
    const uint32_t V0 = c->reuse->record->vertex_count;
    return q < V0 ? t->diffuse + q * len : t->back_diffuse + (q - V0) * len;
}

static void copy_point(const prt_bake_ctx *c, uint32_t p, uint32_t q, const prt_transfer *t, prt_transfer *out)
{
    const size_t n2 = (size_t)c->n2, len = (size_t)out->channels * n2;
    float *dst = p < c->V ? out->diffuse + p * len : out->back_diffuse + (p - c->V) * len;
    memcpy(dst, earlier_row(c, t, q), sizeof(float) * len);
    const int32_t g = p < c->V ? c->glossy_slot[p] : -1;
    if (g >= 0)
        memcpy(out->glossy + g * len * n2, t->glossy + t->glossy_slot[q] * len * n2, sizeof(float) * len * n2);
}

void prt_bake_reuse_direct(prt_bake_ctx *c, uint32_t p)
{
    const uint32_t q = (uint32_t)c->known[p];
    const size_t n2 = (size_t)c->n2;
    if (c->want_u)
        copy_point(c, p, q, earlier(c, PRT_POLICY_UNSHADOWED), c->out_u);
    if (c->want_s && p < c->V) /* the back sides' shadowed rows come from tsh */
        copy_point(c, p, q, earlier(c, PRT_POLICY_SHADOWED), c->out_s);
    if (c->tsh)
        memcpy(c->tsh + p * n2, c->reuse->record->shadowed + q * n2, sizeof(float) * n2);
}

void prt_bake_reuse_bounce(prt_bake_ctx *c, uint32_t p, int b, float *tc)
{
    const uint32_t q = (uint32_t)c->known[p];
    const prt_bake_record *r = c->reuse->record;
    const size_t row = 3 * (size_t)c->n2;
    if (b < c->bounces) {
        memcpy(tc, r->bounce + ((size_t)(b - 1) * r->point_count + q) * row, sizeof(float) * row);
        return;
    }
    const prt_transfer *t = earlier(c, PRT_POLICY_INTERREFLECTED);
    memcpy(tc, earlier_row(c, t, q), sizeof(float) * row);
    const int32_t g = p < c->V ? c->glossy_slot[p] : -1;
    if (g >= 0)
        memcpy(c->pass.out->glossy + g * row * c->n2, t->glossy + t->glossy_slot[q] * row * c->n2,
               sizeof(float) * row * c->n2);
}

bool prt_bake_record_bounce(prt_bake_ctx *c, int b)
{
    prt_bake_record *r = c->record;
    if (!r || c->pass.glossy || b >= c->bounces)
        return true;
    const size_t block = (size_t)c->P * 3 * c->n2;
    if (!r->bounce && !(r->bounce = malloc(sizeof(float) * block * (size_t)(c->bounces - 1))))
        return false;
    memcpy(r->bounce + (size_t)(b - 1) * block, c->t_cur, sizeof(float) * block);
    return true;
}

bool prt_bake_record_finish(prt_bake_ctx *c)
{
    prt_bake_record *r = c->record;
    if (!r)
        return true;
    r->policies = resolved_policies(c->params);
    r->order = c->order;
    r->samples = c->S;
    r->bounces = c->bounces;
    r->vertex_count = c->V;
    r->point_count = c->P;
    r->state = malloc(c->P ? c->P : 1);
    r->back_point = malloc(sizeof(int32_t) * (c->V ? c->V : 1));
    if (!r->state || !r->back_point)
        return false;
    memcpy(r->state, c->buried.state, c->P);
    memcpy(r->back_point, c->back_point, sizeof(int32_t) * c->V);
    memcpy(r->center, c->dev.center, sizeof r->center);
    if (c->buried.moved_count) {
        r->moved = calloc(6 * (size_t)c->P, sizeof(float));
        if (!r->moved)
            return false;
        for (uint32_t q = 0; q < c->P; q++)
            if (c->buried.state[q] == 2) {
                memcpy(r->moved + 6 * (size_t)q, c->origin + 3 * (size_t)q, sizeof(float) * 3);
                memcpy(r->moved + 6 * (size_t)q + 3, c->normal + 3 * (size_t)q, sizeof(float) * 3);
            }
    }
    if (c->tsh) {
        r->shadowed = malloc(sizeof(float) * c->P * (size_t)c->n2);
        if (!r->shadowed)
            return false;
        memcpy(r->shadowed, c->tsh, sizeof(float) * c->P * (size_t)c->n2);
    }
    return true;
}
