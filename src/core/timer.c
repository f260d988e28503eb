#include "core/timer.h"

#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

double prt_now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double prt_cpu_seconds(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return 0;
    return (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

double prt_peak_mib(void)
{
    struct rusage ru;
    return getrusage(RUSAGE_SELF, &ru) == 0 ? ru.ru_maxrss / 1024.0 : 0; /* kilobytes on Linux */
}

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double prt_median(const double *values, int n)
{
    double tmp[1024];
    if (n <= 0)
        return 0.0;
    if (n > 1024)
        n = 1024;
    memcpy(tmp, values, (size_t)n * sizeof *tmp);
    qsort(tmp, (size_t)n, sizeof *tmp, compare_double);
    return (n % 2) ? tmp[n / 2] : 0.5 * (tmp[n / 2 - 1] + tmp[n / 2]);
}
