/* Frame timings (timing.h). */
#include "view/timing.h"

#include <string.h>

#define MEAN_FRAMES 30

bool prt_timing_create(prt_timing *t, prt_gpu *gpu, int slots, prt_error *err)
{
    memset(t, 0, sizeof *t);
    t->gpu = gpu;
    t->slots = slots < PRT_TIMING_MAX_SLOTS ? slots : PRT_TIMING_MAX_SLOTS;
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(gpu->physical, &n, NULL);
    VkQueueFamilyProperties props[32];
    n = n < 32 ? n : 32;
    vkGetPhysicalDeviceQueueFamilyProperties(gpu->physical, &n, props);
    if (gpu->queue_family >= n || props[gpu->queue_family].timestampValidBits == 0 ||
        gpu->props.limits.timestampPeriod <= 0)
        return true; /* no timestamps: the graph shows wall time only */
    t->period_ms = gpu->props.limits.timestampPeriod * 1e-6;
    VkQueryPoolCreateInfo qci = {.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                                 .queryType = VK_QUERY_TYPE_TIMESTAMP,
                                 .queryCount = (uint32_t)(t->slots * PRT_TIMING_MARKS)};
    return VK_CHECK(vkCreateQueryPool(gpu->device, &qci, NULL, &t->pool));
}

void prt_timing_destroy(prt_timing *t)
{
    if (!t || !t->gpu)
        return;
    if (t->pool)
        vkDestroyQueryPool(t->gpu->device, t->pool, NULL);
    memset(t, 0, sizeof *t);
}

void prt_timing_mark(prt_timing *t, VkCommandBuffer cmd, int slot, prt_timing_mark_id mark)
{
    if (!t->pool)
        return;
    uint32_t first = (uint32_t)(slot * PRT_TIMING_MARKS);
    if (mark == PRT_TIMING_START)
        vkCmdResetQueryPool(cmd, t->pool, first, PRT_TIMING_MARKS);
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, t->pool, first + (uint32_t)mark);
}

void prt_timing_submitted(prt_timing *t, int slot, double wall_ms)
{
    t->pending[slot] = true;
    t->wall_ms[slot] = wall_ms;
}

bool prt_timing_collect(prt_timing *t, int slot, prt_error *err)
{
    if (!t->pending[slot])
        return true;
    t->pending[slot] = false;
    float v[PRT_TIMING_SERIES] = {0};
    if (t->pool) {
        uint64_t ts[PRT_TIMING_MARKS];
        if (!VK_CHECK(vkGetQueryPoolResults(t->gpu->device, t->pool, (uint32_t)(slot * PRT_TIMING_MARKS),
                                            PRT_TIMING_MARKS, sizeof ts, ts, sizeof ts[0],
                                            VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT)))
            return false;
        for (int k = 0; k < PRT_TIMING_OTHER; k++)
            v[k] = (float)((double)(ts[k + 1] - ts[k]) * t->period_ms);
    }
    double gpu = v[PRT_TIMING_RELIGHT] + v[PRT_TIMING_RASTER] + v[PRT_TIMING_DISPLAY];
    v[PRT_TIMING_OTHER] = t->wall_ms[slot] > gpu ? (float)(t->wall_ms[slot] - gpu) : 0.0f;
    for (int k = 0; k < PRT_TIMING_SERIES; k++)
        t->history[k][t->next] = v[k];
    t->next = (t->next + 1) % PRT_TIMING_HISTORY;
    if (t->count < PRT_TIMING_HISTORY)
        t->count++;
    int m = t->count < MEAN_FRAMES ? t->count : MEAN_FRAMES;
    for (int k = 0; k < PRT_TIMING_SERIES; k++) {
        double sum = 0;
        for (int i = 1; i <= m; i++)
            sum += t->history[k][(t->next - i + PRT_TIMING_HISTORY) % PRT_TIMING_HISTORY];
        t->mean[k] = m ? sum / m : 0;
    }
    return true;
}

void prt_timing_series_copy(const prt_timing *t, float *out)
{
    /* Zeros before the first frame, so that the graph fills from the right. */
    int empty = PRT_TIMING_HISTORY - t->count;
    for (int k = 0; k < PRT_TIMING_SERIES; k++)
        for (int i = 0; i < PRT_TIMING_HISTORY; i++)
            out[k * PRT_TIMING_HISTORY + i] =
                i < empty ? 0.0f : t->history[k][(t->next + i) % PRT_TIMING_HISTORY];
}
