/* One element type's products for cpca_gemm.c, which includes this twice:
 * T the scalar, V its 32-byte vector of L lanes, COMBINE the fixed lane
 * tree, S the name suffix (f, d). */
#define CAT2(a, b) a##b
#define CAT(a, b) CAT2(a, b)
#define LOAD CAT(load_, S)
#define STORE CAT(store_, S)
#define COMBINE_LANES CAT(combine_, S)
#define NT_TILE CAT(nt_tile_, S)
#define TN_TILE CAT(tn_tile_, S)
#define NT CAT(prt_cpca_gemm_nt_, S)
#define NT_UPPER CAT(prt_cpca_gemm_nt_upper_, S)
#define NT_ROWS CAT(prt_cpca_gemm_nt_rows_, S)
#define TN CAT(prt_cpca_gemm_tn_, S)

INLINE void LOAD(const T *p, uint32_t count, V *v)
{
    if (count >= L) {
        memcpy(v, p, sizeof *v);
    } else {
        *v = (V){0};
        for (uint32_t l = 0; l < count; l++)
            (*v)[l] = p[l];
    }
}
INLINE void STORE(T *p, uint32_t count, const V *v)
{
    memcpy(p, v, sizeof(T) * (count >= L ? L : count));
}
INLINE T COMBINE_LANES(const V *s)
{
    return COMBINE(*s);
}
/* A 3 x 3 tile of dot products: rows a0..a2 of A against rows b0..b2 of B
 * into the rows c0..c2 (an edge tile repeats a row; only the real products
 * are stored; called with a constant mr, the compiler drops the unstored
 * rows' sums: TILE_ROWS). */
INLINE void NT_TILE(int mr, int nr, uint32_t k, const T *a0, const T *a1, const T *a2, const T *b0,
                        const T *b1, const T *b2, T *c0, T *c1, T *c2)
{
    V s00 = {0}, s01 = {0}, s02 = {0}, s10 = {0}, s11 = {0}, s12 = {0}, s20 = {0}, s21 = {0}, s22 = {0};
    V x0, x1, x2, y0, y1, y2;
    uint32_t e = 0;
    for (; e + L <= k; e += L) {
        memcpy(&y0, b0 + e, sizeof y0);
        memcpy(&y1, b1 + e, sizeof y1);
        memcpy(&y2, b2 + e, sizeof y2);
        memcpy(&x0, a0 + e, sizeof x0);
        s00 += x0 * y0;
        s01 += x0 * y1;
        s02 += x0 * y2;
        memcpy(&x1, a1 + e, sizeof x1);
        s10 += x1 * y0;
        s11 += x1 * y1;
        s12 += x1 * y2;
        memcpy(&x2, a2 + e, sizeof x2);
        s20 += x2 * y0;
        s21 += x2 * y1;
        s22 += x2 * y2;
    }
    if (e < k) { /* the zero-padded last step */
        LOAD(b0 + e, k - e, &y0);
        LOAD(b1 + e, k - e, &y1);
        LOAD(b2 + e, k - e, &y2);
        LOAD(a0 + e, k - e, &x0);
        LOAD(a1 + e, k - e, &x1);
        LOAD(a2 + e, k - e, &x2);
        s00 += x0 * y0;
        s01 += x0 * y1;
        s02 += x0 * y2;
        s10 += x1 * y0;
        s11 += x1 * y1;
        s12 += x1 * y2;
        s20 += x2 * y0;
        s21 += x2 * y1;
        s22 += x2 * y2;
    }
    V *row[3][3] = {{&s00, &s01, &s02}, {&s10, &s11, &s12}, {&s20, &s21, &s22}};
    T *out[3] = {c0, c1, c2};
    for (int r = 0; r < mr; r++)
        for (int c = 0; c < nr; c++)
            out[r][c] = COMBINE_LANES(row[r][c]);
}
/* NT_TILE with mr as a constant: a tile of one or two rows costs one or two
 * rows' products, not three. */
#define TILE_ROWS(mr, ...)                                                                                     \
    do {                                                                                                       \
        if ((mr) == 3)                                                                                         \
            NT_TILE(3, __VA_ARGS__);                                                                           \
        else if ((mr) == 2)                                                                                    \
            NT_TILE(2, __VA_ARGS__);                                                                           \
        else                                                                                                   \
            NT_TILE(1, __VA_ARGS__);                                                                           \
    } while (0)
CLONES void NT(uint32_t m, uint32_t n, uint32_t k, const T *A, size_t lda, const T *B,
                                 size_t ldb, T *C, size_t ldc)
{
    for (uint32_t i = 0; i < m; i += 3) {
        int mr = m - i < 3 ? (int)(m - i) : 3;
        const T *a0 = A + i * lda, *a1 = mr > 1 ? a0 + lda : a0, *a2 = mr > 2 ? a0 + 2 * lda : a0;
        for (uint32_t j = 0; j < n; j += 3) {
            int nr = n - j < 3 ? (int)(n - j) : 3;
            const T *b0 = B + j * ldb, *b1 = nr > 1 ? b0 + ldb : b0, *b2 = nr > 2 ? b0 + 2 * ldb : b0;
            T *c0 = C + i * ldc + j;
            TILE_ROWS(mr, nr, k, a0, a1, a2, b0, b1, b2, c0, c0 + ldc, c0 + 2 * ldc);
        }
    }
}
CLONES void NT_ROWS(uint32_t m, uint32_t n, uint32_t k, const uint32_t *rows, const T *A, size_t lda, const T *B,
                    size_t ldb, T *C, size_t ldc)
{
    for (uint32_t i = 0; i < m; i += 3) {
        int mr = m - i < 3 ? (int)(m - i) : 3;
        uint32_t r0 = rows[i], r1 = mr > 1 ? rows[i + 1] : r0, r2 = mr > 2 ? rows[i + 2] : r0;
        const T *a0 = A + r0 * lda, *a1 = A + r1 * lda, *a2 = A + r2 * lda;
        for (uint32_t j = 0; j < n; j += 3) {
            int nr = n - j < 3 ? (int)(n - j) : 3;
            const T *b0 = B + j * ldb, *b1 = nr > 1 ? b0 + ldb : b0, *b2 = nr > 2 ? b0 + 2 * ldb : b0;
            TILE_ROWS(mr, nr, k, a0, a1, a2, b0, b1, b2, C + r0 * ldc + j, C + r1 * ldc + j, C + r2 * ldc + j);
        }
    }
}
CLONES void NT_UPPER(uint32_t m, uint32_t k, const T *A, size_t lda, T *C, size_t ldc)
{
    for (uint32_t i = 0; i < m; i += 3) {
        int mr = m - i < 3 ? (int)(m - i) : 3;
        const T *a0 = A + i * lda, *a1 = mr > 1 ? a0 + lda : a0, *a2 = mr > 2 ? a0 + 2 * lda : a0;
        for (uint32_t j = i; j < m; j += 3) { /* the tiles on and above the diagonal */
            int nr = m - j < 3 ? (int)(m - j) : 3;
            const T *b0 = A + j * lda, *b1 = nr > 1 ? b0 + lda : b0, *b2 = nr > 2 ? b0 + 2 * lda : b0;
            T *c0 = C + i * ldc + j;
            NT_TILE(mr, nr, k, a0, a1, a2, b0, b1, b2, c0, c0 + ldc, c0 + 2 * ldc);
        }
    }
}
/* Six columns j0..j5 of a (an edge tile repeats one; only the real ones are
 * stored; called with a constant jr, the compiler drops the unstored
 * columns' sums: TILE_COLS) x two vectors from e (count elements). */
INLINE void TN_TILE(int jr, uint32_t rows, uint32_t count, const T *A, size_t a_row, const size_t *jc,
                        const T *B, size_t ldb, T *C, size_t ldc)
{
    V s00 = {0}, s01 = {0}, s10 = {0}, s11 = {0}, s20 = {0}, s21 = {0};
    V s30 = {0}, s31 = {0}, s40 = {0}, s41 = {0}, s50 = {0}, s51 = {0};
    size_t j0 = jc[0], j1 = jc[1], j2 = jc[2], j3 = jc[3], j4 = jc[4], j5 = jc[5];
#define TN_ROW(Y0, Y1)                                                                                         \
    do {                                                                                                       \
        const T *a = A + r * a_row;                                                                            \
        V x;                                                                                                   \
        x = (V){0} + a[j0];                                                                                    \
        s00 += x * Y0;                                                                                         \
        s01 += x * Y1;                                                                                         \
        x = (V){0} + a[j1];                                                                                    \
        s10 += x * Y0;                                                                                         \
        s11 += x * Y1;                                                                                         \
        x = (V){0} + a[j2];                                                                                    \
        s20 += x * Y0;                                                                                         \
        s21 += x * Y1;                                                                                         \
        x = (V){0} + a[j3];                                                                                    \
        s30 += x * Y0;                                                                                         \
        s31 += x * Y1;                                                                                         \
        x = (V){0} + a[j4];                                                                                    \
        s40 += x * Y0;                                                                                         \
        s41 += x * Y1;                                                                                         \
        x = (V){0} + a[j5];                                                                                    \
        s50 += x * Y0;                                                                                         \
        s51 += x * Y1;                                                                                         \
    } while (0)
    if (count == 2 * L) {
        for (uint32_t r = 0; r < rows; r++) {
            V y0, y1;
            memcpy(&y0, B + r * ldb, sizeof y0);
            memcpy(&y1, B + r * ldb + L, sizeof y1);
            TN_ROW(y0, y1);
        }
    } else if (count > L) {
        for (uint32_t r = 0; r < rows; r++) {
            V y0, y1;
            memcpy(&y0, B + r * ldb, sizeof y0);
            LOAD(B + r * ldb + L, count - L, &y1);
            TN_ROW(y0, y1);
        }
    } else {
        V zero = {0};
        for (uint32_t r = 0; r < rows; r++) {
            V y0;
            LOAD(B + r * ldb, count, &y0);
            TN_ROW(y0, zero);
        }
    }
#undef TN_ROW
    V *col[6][2] = {{&s00, &s01}, {&s10, &s11}, {&s20, &s21}, {&s30, &s31}, {&s40, &s41}, {&s50, &s51}};
    for (int j = 0; j < jr; j++) {
        STORE(C + j * ldc, count, col[j][0]);
        if (count > L)
            STORE(C + j * ldc + L, count - L, col[j][1]);
    }
}
/* TN_TILE with jr as a constant: a product with one column (a matrix-vector
 * product) costs one column's sums, not six. */
#define TILE_COLS(jr, ...)                                                                                     \
    do {                                                                                                       \
        switch (jr) {                                                                                          \
        case 6: TN_TILE(6, __VA_ARGS__); break;                                                                \
        case 5: TN_TILE(5, __VA_ARGS__); break;                                                                \
        case 4: TN_TILE(4, __VA_ARGS__); break;                                                                \
        case 3: TN_TILE(3, __VA_ARGS__); break;                                                                \
        case 2: TN_TILE(2, __VA_ARGS__); break;                                                                \
        default: TN_TILE(1, __VA_ARGS__); break;                                                               \
        }                                                                                                      \
    } while (0)
CLONES void TN(uint32_t rows, uint32_t n, uint32_t k, const T *A, size_t a_row,
                                 size_t a_col, const T *B, size_t ldb, T *C, size_t ldc)
{
    for (uint32_t e = 0; e < k; e += 2 * L) {
        uint32_t count = k - e < 2 * L ? k - e : 2 * L;
        for (uint32_t j = 0; j < n; j += 6) {
            int jr = n - j < 6 ? (int)(n - j) : 6;
            size_t jc[6];
            for (int c = 0; c < 6; c++)
                jc[c] = (j + (c < jr ? (uint32_t)c : 0)) * a_col;
            TILE_COLS(jr, rows, count, A, a_row, jc, B + e, ldb, C + j * ldc + e, ldc);
        }
    }
}

#undef LOAD
#undef STORE
#undef COMBINE_LANES
#undef NT_TILE
#undef TN_TILE
#undef NT
#undef NT_UPPER
#undef NT_ROWS
#undef TILE_ROWS
#undef TILE_COLS
#undef TN
#undef CAT
#undef CAT2
