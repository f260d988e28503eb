/* The image render of the reference: prt_reference_render's progressive
 * passes over the samples, the worker threads that take rows in turn, and
 * the per-pixel loop (seeding, jitter, camera ray through
 * prt_ref_camera_radiance). Each sample is seeded from (seed, pixel, sample
 * index) alone, so the image depends neither on the thread count nor on the
 * pass split. */
#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

#include "reference/reference_internal.h"

typedef struct render_job {
    const prt_reference *ref;
    const prt_camera *cam;
    const prt_reference_render_params *rp;
    double *accum;           /* width * height * 4 */
    int sample_begin, sample_end;
    _Atomic int next_row;
    _Atomic long samples_done;
    long samples_total;
    pthread_mutex_t progress_lock;
} render_job;

static void render_pixel(const render_job *job, int x, int y, double acc[4])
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
    }
}

static void *render_worker(void *arg)
{
    render_job *job = arg;
    const prt_camera *cam = job->cam;
    int n = job->sample_end - job->sample_begin;
    for (;;) {
        int y = atomic_fetch_add(&job->next_row, 1);
        if (y >= cam->height)
            break;
        for (int x = 0; x < cam->width; x++)
            render_pixel(job, x, y, job->accum + ((size_t)y * cam->width + x) * 4);
        long row = (long)n * cam->width;
        long done = atomic_fetch_add(&job->samples_done, row) + row;
        if (job->rp->on_progress) {
            pthread_mutex_lock(&job->progress_lock);
            job->rp->on_progress(job->rp->user, (double)done / (double)job->samples_total);
            pthread_mutex_unlock(&job->progress_lock);
        }
    }
    return NULL;
}

static int default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)(n < 256 ? n : 256) : 1;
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
    int threads = rp.threads > 0 ? rp.threads : default_threads();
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
    pthread_t *tids = malloc((size_t)threads * sizeof *tids);
    if (!tids) {
        free(accum);
        prt_image_free(out);
        return prt_fail(err, "reference: out of memory");
    }
    render_job job = {.ref = ref, .cam = cam, .rp = &rp, .accum = accum,
                      .samples_total = (long)npix * rp.spp};
    pthread_mutex_init(&job.progress_lock, NULL);
    for (int begin = 0; begin < rp.spp;) {
        int end = begin + rp.pass_spp < rp.spp ? begin + rp.pass_spp : rp.spp;
        job.sample_begin = begin;
        job.sample_end = end;
        atomic_store(&job.next_row, 0);
        int started = 0;
        for (; started < threads - 1; started++)
            if (pthread_create(&tids[started], NULL, render_worker, &job) != 0)
                break;
        render_worker(&job); /* the calling thread works too */
        for (int t = 0; t < started; t++)
            pthread_join(tids[t], NULL);
        begin = end;
        double inv = 1.0 / end;
        for (size_t k = 0; k < npix * 4; k++)
            out->pixels[k] = (float)(accum[k] * inv);
        if (rp.on_pass && !rp.on_pass(rp.user, out, end))
            break;
    }
    pthread_mutex_destroy(&job.progress_lock);
    free(tids);
    free(accum);
    return true;
}
