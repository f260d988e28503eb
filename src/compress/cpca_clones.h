/* The fit's kernels are built twice, for AVX2 and for baseline x86-64, and
 * GCC picks a clone at load time (function multi-versioning). Both round
 * alike: the kernels use lane-wise vector extensions and the build has
 * -ffp-contract=off. No clones under clang, the sanitizers (the ASan build is
 * the SSE2 check of that claim) or PRT_NO_SIMD_CLONES (tests/compress). */
#ifndef PRT_CPCA_CLONES_H
#define PRT_CPCA_CLONES_H

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(PRT_NO_SIMD_CLONES)
#define CLONES __attribute__((target_clones("avx2", "default")))
#else
#define CLONES
#endif
#define INLINE static inline __attribute__((always_inline))

#endif
