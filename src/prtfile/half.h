/* IEEE 754 binary16 conversion (round to nearest, ties to even), used for
 * the optional float16 storage of transfer data in .prt files. */
#ifndef PRT_PRTFILE_HALF_H
#define PRT_PRTFILE_HALF_H

#include <stdint.h>

/* NaN stays NaN, |f| >= 65520 becomes infinity (65504 is the largest half). */
uint16_t prt_float_to_half(float f);
float prt_half_to_float(uint16_t h);

/* The relative rounding error the .prt file reports for a value:
 * |half(x) - x| / max(|x|, 2^-14). At most 2^-11 (4.9e-4) for |x| <= 65504:
 * half's unit roundoff for normal numbers and, below 2^-14, the subnormal
 * spacing 2^-24 halved, divided by 2^-14. */
double prt_half_rel_error(float x);

#endif
