#include "prtfile/half.h"

#include <math.h>
#include <string.h>

uint16_t prt_float_to_half(float f)
{
    uint32_t x;
    memcpy(&x, &f, 4);
    uint32_t sign = (x >> 16) & 0x8000u, ax = x & 0x7fffffffu;
    if (ax >= 0x7f800000u) /* infinity or NaN (keep NaN quiet and non-zero) */
        return (uint16_t)(sign | 0x7c00u | (ax > 0x7f800000u ? 0x200u : 0));
    if (ax >= 0x477ff000u) /* >= 65520 rounds to infinity */
        return (uint16_t)(sign | 0x7c00u);
    if (ax < 0x38800000u) { /* below 2^-14: a subnormal half or zero */
        if (ax <= 0x33000000u) /* <= 2^-25: rounds (ties to even) to zero */
            return (uint16_t)sign;
        uint32_t e = ax >> 23, m = (ax & 0x7fffffu) | 0x800000u;
        uint32_t shift = 126 - e; /* 14 .. 24: value / 2^-24 = m >> shift */
        uint32_t h = m >> shift, rem = m & ((1u << shift) - 1), half = 1u << (shift - 1);
        if (rem > half || (rem == half && (h & 1)))
            h++; /* may carry into the smallest normal, which is the right code */
        return (uint16_t)(sign | h);
    }
    /* Normal: rebias the exponent, round the 13 dropped bits to nearest even;
     * a carry into the exponent is the correct result. */
    ax -= (127u - 15u) << 23;
    return (uint16_t)(sign | ((ax + 0x0fffu + ((ax >> 13) & 1u)) >> 13));
}

float prt_half_to_float(uint16_t h)
{
    uint32_t sign = (uint32_t)(h & 0x8000u) << 16, e = (h >> 10) & 0x1fu, m = h & 0x3ffu, x;
    if (e == 0x1f)
        x = sign | 0x7f800000u | (m << 13);
    else if (e)
        x = sign | ((e + 112u) << 23) | (m << 13);
    else if (m == 0)
        x = sign;
    else {
        float f = (float)m * 0x1p-24f; /* subnormal: exact in float */
        return sign ? -f : f;
    }
    float f;
    memcpy(&f, &x, 4);
    return f;
}

double prt_half_rel_error(float x)
{
    double h = prt_half_to_float(prt_float_to_half(x));
    double ax = fabs((double)x);
    return fabs(h - x) / (ax > 0x1p-14 ? ax : 0x1p-14);
}
