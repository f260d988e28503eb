/* prt compress: clustered-PCA compression of a .prt file's transfers
 * (src/compress), written as a version-2 .prt through a temporary file and
 * rename. */
#include <limits.h>
#include <stdio.h>
#include <string.h>

#include "app/app_util.h"
#include "app/cli.h"
#include "app/commands.h"
#include "app/compress_run.h"

static const char usage[] =
    "usage: prt compress IN.prt -o OUT.prt [--clusters K] [--pca P] [--target-error E]\n"
    "                    [--policy P[,P...]|all] [--diffuse [--diffuse-error E] | --joint] [--iterations N]\n"
    "                    [--threads T] [--seed X]\n"
    "\n"
    "Compresses per-vertex transfer by clustered PCA (Sloan et al. 2003): each\n"
    "vertex's glossy matrices become a cluster id and P weights on its cluster's\n"
    "mean and P basis matrices. prt render and prt view take the result as is.\n"
    "  --clusters      K, clusters per array (default 64, at most the vertices)\n"
    "  --pca           P, basis vectors per cluster, 0..64 (default 8)\n"
    "  --target-error  E: the smallest P (at K; K doubled if even P = 64, or --pca,\n"
    "                  misses) whose relative Frobenius error over all vertices is\n"
    "                  at most E (e.g. 0.02)\n"
    "  --policy        which transfers (unshadowed, shadowed, interreflected, a\n"
    "                  comma list, or all; default all)\n"
    "  --diffuse       compress the diffuse vectors too (small already; off by default)\n"
    "  --diffuse-error E: the diffuse vectors' own target: the smallest P (at K) whose\n"
    "                  relative error is at most E, whatever --pca / --target-error\n"
    "                  choose for the glossy matrices (e.g. 0.005)\n"
    "  --joint         one item per vertex: its diffuse vector (weighted by what its\n"
    "                  error costs the image, from the materials) beside its glossy\n"
    "                  matrix, one cluster id and one set of P float16 weights for\n"
    "                  both (default P 16; --clusters, --pca, --target-error apply to\n"
    "                  the joint items); transfers without glossy vertices get\n"
    "                  --diffuse\n"
    "  --iterations    most CPCA iterations (default 12; stops earlier when no vertex\n"
    "                  moves or the total error fell by less than 0.1% in one)\n"
    "  --threads       worker threads (default: every core); results do not depend on it\n"
    "  --seed          seeding's random stream (default 0)\n"
    "The file's float32 / float16 storage is kept. Already compressed arrays are\n"
    "expanded and compressed again. prt info shows K, P, sizes and errors.\n";

int prt_cmd_compress(int argc, char **argv)
{
    const char *in_path = NULL, *out_path = NULL, *policy_text = "all";
    int clusters = 0, pca = -1, iterations = 0, threads = 0, seed = 0;
    double target = 0, diffuse_target = 0;
    bool diffuse = false, joint = false;
    prt_cli cli = prt_cli_begin("compress", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_string(&cli, "-o", &out_path)) {
        } else if (prt_cli_int(&cli, "--clusters", 1, 1 << 24, &clusters)) {
        } else if (prt_cli_int(&cli, "--pca", 0, PRT_CPCA_MAX_PCA, &pca)) {
        } else if (prt_cli_double(&cli, "--target-error", 1e-9, 1, &target)) {
        } else if (prt_cli_string(&cli, "--policy", &policy_text)) {
        } else if (prt_cli_flag(&cli, "--diffuse")) {
            diffuse = true;
        } else if (prt_cli_double(&cli, "--diffuse-error", 1e-9, 1, &diffuse_target)) {
        } else if (prt_cli_flag(&cli, "--joint")) {
            joint = true;
        } else if (prt_cli_int(&cli, "--iterations", 1, 1000, &iterations)) {
        } else if (prt_cli_int(&cli, "--threads", 1, 256, &threads)) {
        } else if (prt_cli_int(&cli, "--seed", 0, INT_MAX, &seed)) {
        } else if (prt_cli_positional(&cli, &in_path)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (!in_path)
        return prt_cli_usage_error(&cli, "an IN.prt is required");
    if (!out_path)
        return prt_cli_usage_error(&cli, "-o OUT.prt is required");
    if (diffuse_target > 0 && !diffuse)
        return prt_cli_usage_error(&cli, "--diffuse-error needs --diffuse");
    if (joint && diffuse)
        return prt_cli_usage_error(&cli, "--joint compresses the diffuse vectors with the glossy matrices: not with "
                                         "--diffuse");
    uint32_t policies;
    char bad[256];
    if (!prt_parse_policies(policy_text, &policies, bad, sizeof bad))
        return prt_cli_usage_error(&cli, "--policy: unknown policy '%s' (unshadowed, shadowed, interreflected, "
                                         "glossy-interreflected, all)", bad);
    prt_file f;
    prt_error err;
    if (!prt_file_read(in_path, &f, &err))
        return prt_report(&err);
    bool any = false;
    for (uint32_t k = 0; k < f.transfer_count; k++)
        any |= !policies || (policies & (1u << (unsigned)f.transfers[k].policy));
    if (!any) {
        prt_file_free(&f);
        fprintf(stderr, "prt: %s: no transfer of the policies asked for (--policy %s)\n", in_path, policy_text);
        return 1;
    }
    prt_compress_params p = {.clusters = (uint32_t)clusters, .pca = pca, .target_error = target, .diffuse = diffuse,
                             .diffuse_target_error = diffuse_target, .joint = joint, .iterations = iterations, .threads = threads, .seed = (uint64_t)seed};
    bool half = f.stored_half != 0;
    bool ok = prt_app_compress_file(&f, &p, policies, half, &err);
    prt_write_options opt = {.half = half};
    ok = ok && prt_file_write(out_path, &f, &opt, &err);
    if (ok)
        fprintf(stderr, "prt: compress: wrote %s\n", out_path);
    prt_file_free(&f);
    return ok ? 0 : prt_report(&err);
}
