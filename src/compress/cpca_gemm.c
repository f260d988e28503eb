/* Fixed-order matrix products (cpca_gemm.h). A dot product (nt) keeps
 * FIXED_LANES partial sums, the lanes of a GCC vector (8 floats or 4
 * doubles: 32 bytes), over the row in steps of the vector (the last step
 * zero-padded), combined by a fixed tree; a column sum (tn) adds its rows
 * in order, element-wise. Vector extensions are lane-wise IEEE operations,
 * lowered to AVX2 or to SSE2 pairs alike, so the clones below (GCC function
 * multi-versioning, picked at load time) round exactly as the baseline.
 * Tiles of 3 x 3 dot products (nt) and 6 columns x two vectors (tn) keep
 * their partial sums in registers; tiling changes which products share
 * loads, never how a product is summed. */
#include "compress/cpca_gemm.h"

#include "compress/cpca_clones.h"

#include <string.h>

typedef float v8f __attribute__((vector_size(32), may_alias));
typedef double v4d __attribute__((vector_size(32), may_alias));

#define COMBINE_8(s) ((((s)[0] + (s)[4]) + ((s)[1] + (s)[5])) + (((s)[2] + (s)[6]) + ((s)[3] + (s)[7])))
#define COMBINE_4(s) (((s)[0] + (s)[2]) + ((s)[1] + (s)[3]))

#define T float
#define V v8f
#define L 8
#define S f
#define COMBINE COMBINE_8
#include "compress/cpca_gemm_body.h"
#undef T
#undef V
#undef L
#undef S
#undef COMBINE

#define T double
#define V v4d
#define L 4
#define S d
#define COMBINE COMBINE_4
#include "compress/cpca_gemm_body.h"
