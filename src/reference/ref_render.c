/* The image render of the reference: prt_reference_render's progressive
 * passes over the samples, each a prt_parallel_for over the rows, and the
 * per-pixel loop (seeding, jitter, camera ray through
 * prt_ref_camera_radiance). Each sample is seeded from (seed, pixel, sample
 * index) alone, so the image depends neither on the thread count nor on the
 * pass split. */
#include <stdlib.h>

#include "core/parallel.h"
#include "reference/reference_internal.h"

typedef struct render_job {
    const prt_reference *ref;
    const prt_camera *cam;
    const prt_reference_render_params *rp;
    double *accum;           /* width * height * 4 */
    /* With variance_out: per pixel RGB, the sum of squared deviations of the
     * samples from the pixel's first sample (shifted sums: no cancellation). */
    double *accum_sq, *shift;
    int sample_begin, sample_end;
    long samples_total;
} render_job;

static void render_pixel(const render_job *job, int x, int y, double acc[4], double *sq, double *shift)
{
    const prt_reference *ref = job->ref;
    const prt_camera *cam = job->cam;
    uint64_t pixel = (uint64_t)y * (uint64_t)cam->width + (uint64_t)x;
    double org_d[3];
    for (int i = 0; i < 3; i++)
        org_d[i] = cam->pos[i] - ref->scene.centre[i];
    for (int k = job->sample_begin; k < job->sample_end; k++) {
        prt_ref_rng rng = prt_ref_rng_seed(job->rp->seed, pixel, (uint64_t)k);
        double jx = 0.5, jy = 0.5;
        if (!job->rp->pixel_centers) {
            jx = prt_ref_rand(&rng);
            jy = prt_ref_rand(&rng);
        }
        double dir[3], l[3];
        prt_camera_ray(cam, x + jx, y + jy, dir);
        if (prt_ref_camera_radiance(ref, org_d, dir, &rng, l))
            acc[3] += 1;
        for (int c = 0; c < 3; c++)
            acc[c] += l[c];
        if (sq) {
            if (k == 0)
                for (int c = 0; c < 3; c++)
                    shift[c] = l[c];
            for (int c = 0; c < 3; c++)
                sq[c] += (l[c] - shift[c]) * (l[c] - shift[c]);
        }
    }
}

static void render_row(void *user, int thread, size_t row)
{
    (void)thread;
    const render_job *job = user;
    int y = (int)row, width = job->cam->width;
    for (int x = 0; x < width; x++) {
        size_t i = (size_t)y * width + x;
        render_pixel(job, x, y, job->accum + i * 4, job->accum_sq ? job->accum_sq + i * 3 : NULL,
                     job->shift ? job->shift + i * 3 : NULL);
    }
}

static void report_progress(void *user, size_t rows_done)
{
    const render_job *job = user;
    long per_row = (long)(job->sample_end - job->sample_begin) * job->cam->width;
    long done = (long)job->sample_begin * job->cam->width * job->cam->height + (long)rows_done * per_row;
    job->rp->on_progress(job->rp->user, (double)done / (double)job->samples_total);
}

bool prt_reference_render(const prt_reference *ref, const prt_camera *cam,
                          const prt_reference_render_params *params, prt_image *out,
                          prt_error *err)
{
    *out = (prt_image){0};
    prt_reference_render_params rp = params ? *params : (prt_reference_render_params){0};
    if (rp.spp <= 0)
        rp.spp = 64;
    if (rp.pass_spp <= 0)
        rp.pass_spp = rp.spp / 8 > 0 ? rp.spp / 8 : 1;
    int threads = rp.threads > 0 ? rp.threads : prt_parallel_default_threads();
    if (cam->width < 1 || cam->height < 1 || cam->width > 65536 || cam->height > 65536)
        return prt_fail(err, "reference: image size %dx%d out of range", cam->width, cam->height);
    size_t npix = (size_t)cam->width * (size_t)cam->height;
    double *accum = calloc(npix * 4, sizeof(double));
    if (!accum)
        return prt_fail(err, "reference: out of memory for a %dx%d image", cam->width, cam->height);
    if (!prt_image_create(out, cam->width, cam->height, 4, err)) {
        free(accum);
        return false;
    }
    render_job job = {.ref = ref, .cam = cam, .rp = &rp, .accum = accum,
                      .samples_total = (long)npix * rp.spp};
    if (rp.variance_out) {
        *rp.variance_out = (prt_image){0};
        job.accum_sq = calloc(npix * 6, sizeof(double));
        job.shift = job.accum_sq ? job.accum_sq + npix * 3 : NULL;
        if (!job.accum_sq || !prt_image_create(rp.variance_out, cam->width, cam->height, 4, err)) {
            if (!job.accum_sq)
                prt_fail(err, "reference: out of memory for a %dx%d variance image", cam->width, cam->height);
            free(job.accum_sq);
            free(accum);
            prt_image_free(out);
            return false;
        }
    }
    int done = 0;
    for (int begin = 0; begin < rp.spp;) {
        int end = begin + rp.pass_spp < rp.spp ? begin + rp.pass_spp : rp.spp;
        job.sample_begin = begin;
        job.sample_end = end;
        prt_parallel_for(threads, (size_t)cam->height, render_row, &job,
                         rp.on_progress ? report_progress : NULL, NULL);
        begin = end;
        done = end;
        double inv = 1.0 / end;
        for (size_t k = 0; k < npix * 4; k++)
            out->pixels[k] = (float)(accum[k] * inv);
        if (rp.on_pass && !rp.on_pass(rp.user, out, end))
            break;
    }
    if (rp.variance_out) {
        /* Sample variance about the shifted mean m - shift: (sum d^2 - n m'^2) / (n - 1), over n. */
        for (size_t i = 0; i < npix; i++) {
            for (int c = 0; c < 3; c++) {
                double mean_d = accum[4 * i + c] / done - job.shift[3 * i + c];
                double var = done > 1 ? (job.accum_sq[3 * i + c] - done * mean_d * mean_d) / (done - 1) : 0;
                rp.variance_out->pixels[4 * i + c] = (float)(var > 0 ? var / done : 0);
            }
            rp.variance_out->pixels[4 * i + 3] = 0;
        }
        free(job.accum_sq);
    }
    free(accum);
    return true;
}
