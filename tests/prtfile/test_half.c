/* float16 conversion: exhaustive half -> float -> half identity, correct
 * rounding (ties to even) against the exact midpoints, and overflow. */
#include <stdbool.h>
#include <stdint.h>

#include "prtfile/half.h"
#include "test.h"

int main(void)
{
    int bad = 0;
    for (uint32_t h = 0; h < 65536; h++) {
        float f = prt_half_to_float((uint16_t)h);
        uint16_t back = prt_float_to_half(f);
        bool nan = ((h >> 10) & 31) == 31 && (h & 1023);
        if (nan ? !(isnan(f) && ((back >> 10) & 31) == 31 && (back & 1023)) : back != h)
            bad++;
    }
    CHECK(bad == 0, "%d half values do not survive half -> float -> half", bad);

    /* Midpoints between consecutive finite halves round to the even one; a
     * hair above rounds up, a hair below rounds down. */
    int wrong = 0;
    for (uint32_t h = 0; h < 0x7bff; h++) {
        double a = prt_half_to_float((uint16_t)h), b = prt_half_to_float((uint16_t)(h + 1));
        float mid = (float)((a + b) / 2); /* exact in float: 11 + 1 significant bits */
        uint16_t even = (h & 1) ? (uint16_t)(h + 1) : (uint16_t)h;
        if (prt_float_to_half(mid) != even)
            wrong++;
        if (prt_float_to_half(nextafterf(mid, 1e9f)) != h + 1 || prt_float_to_half(nextafterf(mid, -1e9f)) != h)
            wrong++;
        if (prt_float_to_half(-mid) != (even | 0x8000))
            wrong++;
    }
    CHECK(wrong == 0, "%d rounding mistakes at midpoints", wrong);

    CHECK(prt_float_to_half(65504.0f) == 0x7bff, "largest half");
    CHECK(prt_float_to_half(65519.99f) == 0x7bff, "below the overflow midpoint");
    CHECK(prt_float_to_half(65520.0f) == 0x7c00, "overflow midpoint ties to infinity");
    CHECK(prt_float_to_half(-1e30f) == 0xfc00, "negative overflow");
    CHECK(prt_float_to_half(0x1p-25f) == 0, "2^-25 ties to zero");
    CHECK(prt_float_to_half(0x1.000002p-25f) == 1, "just above 2^-25 is the smallest subnormal");
    CHECK(prt_half_to_float(1) == 0x1p-24f, "smallest subnormal");
    CHECK(isnan(prt_half_to_float(prt_float_to_half(NAN))), "NaN stays NaN");

    /* The documented error bound. */
    double worst = 0;
    for (int k = 0; k < 200000; k++) {
        float x = (float)ldexp(1.0 + (k % 4096) / 4096.0 + 1e-7 * k, k % 40 - 30);
        double e = prt_half_rel_error(x);
        worst = e > worst ? e : worst;
    }
    CHECK(worst <= 0x1p-11, "relative error %.3g <= 2^-11", worst);
    return prt_test_end("test_half");
}
