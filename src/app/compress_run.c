/* prt_app_compress_file (compress_run.h). */
#include "app/compress_run.h"

#include "app/app_util.h"
#include "core/timer.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

typedef struct bar_state {
    bool tty;
    const char *policy;
} bar_state;

static void progress_bar(void *user, const prt_compress_progress *p)
{
    bar_state *b = user;
    if (!b->tty)
        return;
    char bar[PRT_BAR_WIDTH + 1];
    prt_progress_bar_text(p->fraction, bar);
    fprintf(stderr, "\rprt: compress [%s] %3.0f%% %6.1f s  %s %-24s", bar, 100 * p->fraction, p->seconds, b->policy,
            p->stage);
    fflush(stderr);
}

static void summary(const prt_transfer *t, const char *name, const prt_cpca *c, uint32_t vb)
{
    if (!c)
        return;
    double dense = (double)c->items * c->dim * vb, bytes = (double)prt_cpca_bytes(c, vb);
    fprintf(stderr, "prt: compress: %s %s: %u items of %u values -> K %u, P %u: relative error %.3g (worst item %.3g), "
                    "%.0f -> %.1f B/item (%.1fx smaller)\n",
            prt_policy_name(t->policy), name, c->items, c->dim, c->clusters, c->pca, c->rel_error, c->worst_error,
            dense / c->items, bytes / c->items, dense / bytes);
}

bool prt_app_compress_file(prt_file *f, const prt_compress_params *p, uint32_t policies, bool half, prt_error *err)
{
    bar_state bar = {.tty = isatty(STDERR_FILENO) != 0};
    prt_compress_params q = *p;
    q.half = half;
    if (!q.progress) {
        q.progress = progress_bar;
        q.progress_user = &bar;
    }
    for (uint32_t k = 0; k < f->transfer_count; k++) {
        prt_transfer *t = &f->transfers[k];
        if (policies && !(policies & (1u << (unsigned)t->policy)))
            continue;
        bar.policy = prt_policy_name(t->policy);
        if (!prt_compress_expand(t, err))
            return false;
        prt_compress_stats st;
        prt_compress_params tq = q;
        if (q.joint)
            prt_compress_joint_params(&f->scene, t, &tq);
        bool ok = prt_compress_transfer(t, &tq, &st, err);
        if (bar.tty)
            fputc('\n', stderr);
        if (!ok)
            return false;
        if (!t->cpca_joint) {
            summary(t, "glossy", t->glossy_cpca, half ? 2 : 4);
            summary(t, "diffuse", t->diffuse_cpca, half ? 2 : 4);
        } else
            fprintf(stderr, "prt: compress: %s joint: %u items of %u + %u values -> K %u, P %u, diffuse weight %g: "
                            "relative error diffuse %.3g (worst vertex %.3g), glossy %.3g (worst vertex %.3g); "
                            "%.1f B per vertex stored (ids, float16 weights, bases) against %.1f dense\n",
                    prt_policy_name(t->policy), t->vertex_count, t->diffuse_cpca->dim, t->glossy_cpca->dim,
                    t->diffuse_cpca->clusters, t->diffuse_cpca->pca, t->cpca_joint_weight,
                    t->diffuse_cpca->rel_error, t->diffuse_cpca->worst_error, t->glossy_cpca->rel_error,
                    t->glossy_cpca->worst_error,
                    (double)prt_file_transfer_bytes(t, half ? 2 : 4) / t->vertex_count,
                    (double)prt_file_transfer_bytes(&(prt_transfer){.order = t->order, .channels = t->channels,
                                                                     .vertex_count = t->vertex_count,
                                                                     .glossy_count = t->glossy_count,
                                                                     .glossy_slot = t->glossy_slot},
                                                    half ? 2 : 4) /
                        t->vertex_count);
        fprintf(stderr, "prt: compress: %s: %d fit%s (%d iterations in the last) in %.2f s on %d threads, peak memory "
                        "%.0f MiB\n",
                prt_policy_name(t->policy), st.fits, st.fits == 1 ? "" : "s", st.iterations, st.seconds, st.threads,
                prt_peak_mib());
    }
    return true;
}
