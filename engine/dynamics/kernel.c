/* dynamics/kernel.c -- the batched contact-time kernels (contract:
 * kernel.h).  The AVX2 kernel is hdmd_predict() written four pairs wide;
 * read the two side by side: each vector line is the scalar line above it
 * in kernel.h, and the three early returns become blends applied in the
 * reverse order, so the first test that fires wins, as in the scalar code. */
#include <math.h>
#include <string.h>

#include "dynamics/kernel.h"

#if defined(__x86_64__) && !defined(HDMD_PRECISION_FLOAT) && !defined(HDMD_PRECISION_LONGDOUBLE) &&                    \
    !defined(HDMD_NO_VECTOR_KERNELS)
#define HAVE_AVX2_KERNEL 1
#include <immintrin.h>
#endif

static const char *const kernel_names[] = { "auto", "scalar", "avx2", "avx512" };

const char *hdmd_kernel_name(hdmd_kernel k)
{
    return (k >= HDMD_KERNEL_AUTO && k <= HDMD_KERNEL_AVX512) ? kernel_names[k] : "unknown";
}

int hdmd_kernel_parse(const char *str, hdmd_kernel *k)
{
    for (int q = 0; q < 4; q++)
        if (!strcmp(str, kernel_names[q])) {
            *k = (hdmd_kernel)q;
            return 0;
        }
    return -1;
}

unsigned hdmd_kernels_available(void)
{
    unsigned m = 1u << HDMD_KERNEL_SCALAR;
#ifdef HAVE_AVX2_KERNEL
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2")) m |= 1u << HDMD_KERNEL_AVX2;
    if (__builtin_cpu_supports("avx512f")) m |= 1u << HDMD_KERNEL_AVX512;
#endif
    return m;
}

hdmd_kernel hdmd_kernel_auto(void)
{
    unsigned m = hdmd_kernels_available();
    for (int k = HDMD_KERNEL_AVX512; k > HDMD_KERNEL_SCALAR; k--)
        if ((m >> k) & 1) return (hdmd_kernel)k;
    return HDMD_KERNEL_SCALAR;
}

/* The plain loops, one hdmd_predict a pair: the reference the vector kernels
 * match bit for bit (times_*: every time; below_*: the contract of
 * hdmd_kernel_below in kernel.h). */
static void times_scalar(const hdmd_kparams *k, const hdmd_body *b, const hdmd_body *bi, const int32_t *cand, size_t n,
                         hdmd_real *t)
{
    for (size_t q = 0; q < n; q++) t[q] = hdmd_predict(k, bi, &b[cand[q]]);
}

static size_t below_scalar(const hdmd_kparams *k, const hdmd_body *b, const hdmd_body *bi, const int32_t *cand,
                           size_t n, hdmd_real bound, hdmd_real *t, int32_t *j)
{
    size_t m = 0;
    for (size_t q = 0; q < n; q++) {
        hdmd_real tq = hdmd_predict(k, bi, &b[cand[q]]);
        if (tq <= bound && tq < (hdmd_real)INFINITY) {
            t[m] = tq;
            j[m++] = cand[q];
            bound = tq; /* tq <= bound: later ones must beat it */
        }
    }
    return m;
}

#ifdef HAVE_AVX2_KERNEL
/* d -= l rint(d / l) where |d| > hl (hdmd_kwrap).  The quotient by a
 * multiplication with 1/l: its error is a few ulps of |d / l| < 4, so its
 * rint is the division's unless d / l lies within 2^-40 of a half-integer,
 * and there (never, in practice) the division decides: the same bits as the
 * scalar wrap at a fraction of the cost (a packed division is ~16 cycles,
 * and the standard method's large cells need the wrap for most pairs). */
#define WRAP_GUARD (0.5 - 0x1.0p-40)
__attribute__((target("avx2"))) static inline __m256d wrap4(__m256d d, __m256d l, __m256d il, __m256d hl, __m256d mhl)
{
    __m256d far = _mm256_or_pd(_mm256_cmp_pd(d, hl, _CMP_GT_OQ), _mm256_cmp_pd(d, mhl, _CMP_LT_OQ));
    if (!_mm256_movemask_pd(far)) return d; /* nearly always, for small cells */
    __m256d q = _mm256_mul_pd(d, il);
    __m256d r = _mm256_round_pd(q, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    __m256d g = _mm256_andnot_pd(_mm256_set1_pd(-0.0), _mm256_sub_pd(q, r)); /* |q - rint q| */
    if (_mm256_movemask_pd(_mm256_and_pd(far, _mm256_cmp_pd(g, _mm256_set1_pd(WRAP_GUARD), _CMP_GT_OQ))))
        r = _mm256_round_pd(_mm256_div_pd(d, l), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    return _mm256_blendv_pd(d, _mm256_sub_pd(d, _mm256_mul_pd(l, r)), far);
}

/* The broadcast side of the AVX2 kernel: disk i and the box. */
typedef struct {
    __m256d px, py, pvx, pvy, pt, pr, lx, ilx, hlx, mhlx, ly, ily, hly, mhly, zero, inf, sign;
    int textbook;
} k4;

__attribute__((target("avx2"))) static inline void k4_init(k4 *c, const hdmd_kparams *k, const hdmd_body *bi)
{
    c->px = _mm256_set1_pd(bi->x), c->py = _mm256_set1_pd(bi->y);
    c->pvx = _mm256_set1_pd(bi->vx), c->pvy = _mm256_set1_pd(bi->vy);
    c->pt = _mm256_set1_pd(bi->t), c->pr = _mm256_set1_pd(bi->r);
    c->ilx = _mm256_set1_pd(1 / k->lx), c->ily = _mm256_set1_pd(1 / k->ly);
    c->lx = _mm256_set1_pd(k->lx), c->hlx = _mm256_set1_pd(k->hlx), c->mhlx = _mm256_set1_pd(-k->hlx);
    c->ly = _mm256_set1_pd(k->ly), c->hly = _mm256_set1_pd(k->hly), c->mhly = _mm256_set1_pd(-k->hly);
    c->zero = _mm256_setzero_pd(), c->inf = _mm256_set1_pd(INFINITY);
    c->sign = _mm256_set1_pd(-0.0);
    c->textbook = k->textbook;
}

/* The six fields the kernels read of four bodies, one __m256d a field.
 * Loads and shuffles, no gather: a body is one 64-byte line, (x, y, vx, vy)
 * and (t, r, ivx, ivy), so two aligned loads a body and a 4x4 transpose
 * give the fields (a gather is slow on AMD's cores, and on Intel's since
 * the Downfall microcode: on the Zen 5 VM the AVX-512 kernel that gathered
 * ran the standard method's pair checks at 0.6x the AVX2 kernel's rate). */
typedef struct {
    __m256d x, y, vx, vy, t, r;
} q4;

__attribute__((target("avx2"), always_inline)) static inline void load4(q4 *q, const hdmd_body *b, const int32_t *cand)
{
    const hdmd_body *b0 = &b[cand[0]], *b1 = &b[cand[1]], *b2 = &b[cand[2]], *b3 = &b[cand[3]];
    __m256d a0 = _mm256_load_pd(&b0->x), a1 = _mm256_load_pd(&b1->x);
    __m256d a2 = _mm256_load_pd(&b2->x), a3 = _mm256_load_pd(&b3->x);
    __m256d h0 = _mm256_load_pd(&b0->t), h1 = _mm256_load_pd(&b1->t);
    __m256d h2 = _mm256_load_pd(&b2->t), h3 = _mm256_load_pd(&b3->t);
    __m256d s0 = _mm256_unpacklo_pd(a0, a1), s1 = _mm256_unpackhi_pd(a0, a1);
    __m256d s2 = _mm256_unpacklo_pd(a2, a3), s3 = _mm256_unpackhi_pd(a2, a3);
    q->x = _mm256_permute2f128_pd(s0, s2, 0x20), q->vx = _mm256_permute2f128_pd(s0, s2, 0x31);
    q->y = _mm256_permute2f128_pd(s1, s3, 0x20), q->vy = _mm256_permute2f128_pd(s1, s3, 0x31);
    __m256d u0 = _mm256_unpacklo_pd(h0, h1), u1 = _mm256_unpackhi_pd(h0, h1);
    __m256d u2 = _mm256_unpacklo_pd(h2, h3), u3 = _mm256_unpackhi_pd(h2, h3);
    q->t = _mm256_permute2f128_pd(u0, u2, 0x20), q->r = _mm256_permute2f128_pd(u1, u3, 0x20);
}

/* The contact times of disk i with the four bodies b[cand[0..3]]. */
__attribute__((target("avx2"), always_inline)) static inline __m256d times4(const k4 *kc, const hdmd_body *b,
                                                                            const int32_t *cand)
{
    const __m256d px = kc->px, py = kc->py, pvx = kc->pvx, pvy = kc->pvy, pt = kc->pt, pr = kc->pr;
    const __m256d lx = kc->lx, ilx = kc->ilx, ily = kc->ily, hlx = kc->hlx, mhlx = kc->mhlx, ly = kc->ly, hly = kc->hly,
                  mhly = kc->mhly;
    const __m256d zero = kc->zero, inf = kc->inf, sign = kc->sign;
    q4 q;
    load4(&q, b, cand);
    const __m256d qx = q.x, qy = q.y, qvx = q.vx, qvy = q.vy, qt = q.t, qr = q.r;

    __m256d tr = _mm256_max_pd(pt, qt); /* pt > qt ? pt : qt */
    __m256d dx = _mm256_sub_pd(_mm256_add_pd(qx, _mm256_mul_pd(qvx, _mm256_sub_pd(tr, qt))),
                               _mm256_add_pd(px, _mm256_mul_pd(pvx, _mm256_sub_pd(tr, pt))));
    __m256d dy = _mm256_sub_pd(_mm256_add_pd(qy, _mm256_mul_pd(qvy, _mm256_sub_pd(tr, qt))),
                               _mm256_add_pd(py, _mm256_mul_pd(pvy, _mm256_sub_pd(tr, pt))));
    dx = wrap4(dx, lx, ilx, hlx, mhlx);
    dy = wrap4(dy, ly, ily, hly, mhly);
    __m256d dvx = _mm256_sub_pd(qvx, pvx), dvy = _mm256_sub_pd(qvy, pvy);
    __m256d bb = _mm256_add_pd(_mm256_mul_pd(dx, dvx), _mm256_mul_pd(dy, dvy));
    __m256d sig = _mm256_add_pd(pr, qr);
    __m256d c = _mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(sig, sig));
    __m256d a = _mm256_add_pd(_mm256_mul_pd(dvx, dvx), _mm256_mul_pd(dvy, dvy));
    __m256d disc = _mm256_sub_pd(_mm256_mul_pd(bb, bb), _mm256_mul_pd(a, c));
    /* the blends in reverse order of the scalar tests: the first that
     * fires there is applied last here */
    __m256d res = inf; /* disc < 0 */
    /* only approaching lanes need the root: a receding one ends at inf
     * whatever it holds (the last blend), so leaving it out changes no bit
     * and lets more steps skip the sqrt and division */
    __m256d root = _mm256_and_pd(_mm256_cmp_pd(disc, zero, _CMP_GE_OQ), _mm256_cmp_pd(bb, zero, _CMP_LT_OQ));
    if (_mm256_movemask_pd(root)) {           /* most candidates miss: skip sqrt and division */
        __m256d mb = _mm256_xor_pd(bb, sign); /* -b, exactly */
        __m256d sq = _mm256_sqrt_pd(disc);
        __m256d dt = kc->textbook ? _mm256_div_pd(_mm256_sub_pd(mb, sq), a) : _mm256_div_pd(c, _mm256_add_pd(mb, sq));
        dt = _mm256_blendv_pd(dt, zero, _mm256_cmp_pd(dt, zero, _CMP_LT_OQ));
        res = _mm256_blendv_pd(res, _mm256_add_pd(tr, dt), root);
    }
    res = _mm256_blendv_pd(res, tr, _mm256_cmp_pd(c, zero, _CMP_LE_OQ));
    res = _mm256_blendv_pd(res, inf, _mm256_cmp_pd(bb, zero, _CMP_GE_OQ));
    return res;
}

/* Four pairs a step (times4); t[] written up to n rounded up to 4. */
__attribute__((target("avx2"))) static void times_avx2(const hdmd_kparams *k, const hdmd_body *b, const hdmd_body *bi,
                                                       const int32_t *cand, size_t n, double *t)
{
    k4 c;
    k4_init(&c, k, bi);
    for (size_t q = 0; q < n; q += 4) _mm256_storeu_pd(&t[q], times4(&c, b, &cand[q]));
}

__attribute__((target("avx2"))) static size_t below_avx2(const hdmd_kparams *k, const hdmd_body *b, const hdmd_body *bi,
                                                         const int32_t *cand, size_t n, double bound, double *t,
                                                         int32_t *j)
{
    k4 c;
    k4_init(&c, k, bi);
    __m256d bv = _mm256_set1_pd(bound);
    size_t m = 0;
    for (size_t q = 0; q < n; q += 4) {
        __m256d res = times4(&c, b, &cand[q]);
        int keep = _mm256_movemask_pd(
            _mm256_and_pd(_mm256_cmp_pd(res, bv, _CMP_LE_OQ), _mm256_cmp_pd(res, c.inf, _CMP_LT_OQ)));
        if (keep) { /* rare once a close candidate is known: the bound tightens */
            double r[4];
            _mm256_storeu_pd(r, res);
            for (; keep; keep &= keep - 1) { /* the padding is the self pair: never kept */
                int l = __builtin_ctz((unsigned)keep);
                t[m] = r[l];
                j[m++] = cand[q + (size_t)l];
                if (r[l] < bound) bound = r[l];
            }
            bv = _mm256_set1_pd(bound);
        }
    }
    return m;
}

/* The same, eight pairs a step; the bodies loaded as in times4, four at a
 * time. */
__attribute__((target("avx512f,avx2"))) static inline __m512d wrap8(__m512d d, __m512d l, __m512d il, __m512d hl,
                                                                    __m512d mhl)
{
    __mmask8 far = _mm512_cmp_pd_mask(d, hl, _CMP_GT_OQ) | _mm512_cmp_pd_mask(d, mhl, _CMP_LT_OQ);
    if (!far) return d;
    __m512d q = _mm512_mul_pd(d, il); /* as wrap4 */
    __m512d r = _mm512_roundscale_pd(q, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    __m512d g = _mm512_castsi512_pd(_mm512_andnot_si512(_mm512_set1_epi64((long long)0x8000000000000000ULL),
                                                        _mm512_castpd_si512(_mm512_sub_pd(q, r))));
    if (far & _mm512_cmp_pd_mask(g, _mm512_set1_pd(WRAP_GUARD), _CMP_GT_OQ))
        r = _mm512_roundscale_pd(_mm512_div_pd(d, l), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    return _mm512_mask_blend_pd(far, d, _mm512_sub_pd(d, _mm512_mul_pd(l, r)));
}

/* The broadcast side of the AVX-512 kernel: disk i and the box. */
typedef struct {
    __m512d px, py, pvx, pvy, pt, pr, lx, ilx, hlx, mhlx, ly, ily, hly, mhly, zero, inf;
    __m512i sign;
    int textbook;
} k8;

__attribute__((target("avx512f,avx2"))) static inline void k8_init(k8 *c, const hdmd_kparams *k, const hdmd_body *bi)
{
    c->px = _mm512_set1_pd(bi->x), c->py = _mm512_set1_pd(bi->y);
    c->pvx = _mm512_set1_pd(bi->vx), c->pvy = _mm512_set1_pd(bi->vy);
    c->pt = _mm512_set1_pd(bi->t), c->pr = _mm512_set1_pd(bi->r);
    c->ilx = _mm512_set1_pd(1 / k->lx), c->ily = _mm512_set1_pd(1 / k->ly);
    c->lx = _mm512_set1_pd(k->lx), c->hlx = _mm512_set1_pd(k->hlx), c->mhlx = _mm512_set1_pd(-k->hlx);
    c->ly = _mm512_set1_pd(k->ly), c->hly = _mm512_set1_pd(k->hly), c->mhly = _mm512_set1_pd(-k->hly);
    c->zero = _mm512_setzero_pd(), c->inf = _mm512_set1_pd(INFINITY);
    c->sign = _mm512_set1_epi64((long long)0x8000000000000000ULL);
    c->textbook = k->textbook;
}

/* Lanes 0..3 from lo, 4..7 from hi. */
__attribute__((target("avx512f,avx2"), always_inline)) static inline __m512d join8(__m256d lo, __m256d hi)
{
    return _mm512_insertf64x4(_mm512_castpd256_pd512(lo), hi, 1);
}

/* The contact times of disk i with the eight bodies b[cand[0..7]]. */
__attribute__((target("avx512f,avx2"), always_inline)) static inline __m512d times8(const k8 *kc, const hdmd_body *b,
                                                                                    const int32_t *cand)
{
    const __m512d px = kc->px, py = kc->py, pvx = kc->pvx, pvy = kc->pvy, pt = kc->pt, pr = kc->pr;
    const __m512d lx = kc->lx, ilx = kc->ilx, ily = kc->ily, hlx = kc->hlx, mhlx = kc->mhlx, ly = kc->ly, hly = kc->hly,
                  mhly = kc->mhly;
    const __m512d zero = kc->zero, inf = kc->inf;
    const __m512i sign = kc->sign;
    q4 lo, hi; /* bodies 0..3 and 4..7, as in times4, joined into eight lanes */
    load4(&lo, b, cand);
    load4(&hi, b, cand + 4);
    const __m512d qx = join8(lo.x, hi.x), qy = join8(lo.y, hi.y), qvx = join8(lo.vx, hi.vx);
    const __m512d qvy = join8(lo.vy, hi.vy), qt = join8(lo.t, hi.t), qr = join8(lo.r, hi.r);

    __m512d tr = _mm512_max_pd(pt, qt); /* pt > qt ? pt : qt */
    __m512d dx = _mm512_sub_pd(_mm512_add_pd(qx, _mm512_mul_pd(qvx, _mm512_sub_pd(tr, qt))),
                               _mm512_add_pd(px, _mm512_mul_pd(pvx, _mm512_sub_pd(tr, pt))));
    __m512d dy = _mm512_sub_pd(_mm512_add_pd(qy, _mm512_mul_pd(qvy, _mm512_sub_pd(tr, qt))),
                               _mm512_add_pd(py, _mm512_mul_pd(pvy, _mm512_sub_pd(tr, pt))));
    dx = wrap8(dx, lx, ilx, hlx, mhlx);
    dy = wrap8(dy, ly, ily, hly, mhly);
    __m512d dvx = _mm512_sub_pd(qvx, pvx), dvy = _mm512_sub_pd(qvy, pvy);
    __m512d bb = _mm512_add_pd(_mm512_mul_pd(dx, dvx), _mm512_mul_pd(dy, dvy));
    __m512d sig = _mm512_add_pd(pr, qr);
    __m512d c = _mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(sig, sig));
    __m512d a = _mm512_add_pd(_mm512_mul_pd(dvx, dvx), _mm512_mul_pd(dvy, dvy));
    __m512d disc = _mm512_sub_pd(_mm512_mul_pd(bb, bb), _mm512_mul_pd(a, c));
    __m512d res = inf; /* disc < 0 */
    __mmask8 root = _mm512_cmp_pd_mask(disc, zero, _CMP_GE_OQ);
    if (root) {
        __m512d mb = _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(bb), sign)); /* -b */
        __m512d sq = _mm512_sqrt_pd(disc);
        __m512d dt = kc->textbook ? _mm512_div_pd(_mm512_sub_pd(mb, sq), a) : _mm512_div_pd(c, _mm512_add_pd(mb, sq));
        dt = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(dt, zero, _CMP_LT_OQ), dt, zero);
        res = _mm512_mask_blend_pd(root, res, _mm512_add_pd(tr, dt));
    }
    res = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(c, zero, _CMP_LE_OQ), res, tr);
    res = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(bb, zero, _CMP_GE_OQ), res, inf);
    return res;
}

/* Eight pairs a step (times8); t[] written up to n rounded up to 8. */
__attribute__((target("avx512f,avx2"))) static void
times_avx512(const hdmd_kparams *k, const hdmd_body *b, const hdmd_body *bi, const int32_t *cand, size_t n, double *t)
{
    k8 c;
    k8_init(&c, k, bi);
    for (size_t q = 0; q < n; q += 8) _mm512_storeu_pd(&t[q], times8(&c, b, &cand[q]));
}

__attribute__((target("avx512f,avx2"))) static size_t below_avx512(const hdmd_kparams *k, const hdmd_body *b,
                                                                   const hdmd_body *bi, const int32_t *cand, size_t n,
                                                                   double bound, double *t, int32_t *j)
{
    k8 c;
    k8_init(&c, k, bi);
    __m512d bv = _mm512_set1_pd(bound);
    size_t m = 0;
    for (size_t q = 0; q < n; q += 8) {
        __m512d res = times8(&c, b, &cand[q]);
        unsigned keep = _mm512_cmp_pd_mask(res, bv, _CMP_LE_OQ) & _mm512_cmp_pd_mask(res, c.inf, _CMP_LT_OQ);
        if (keep) { /* rare once a close candidate is known: the bound tightens */
            double r[8];
            _mm512_storeu_pd(r, res);
            for (; keep; keep &= keep - 1) { /* the padding is the self pair: never kept */
                int l = __builtin_ctz(keep);
                t[m] = r[l];
                j[m++] = cand[q + (size_t)l];
                if (r[l] < bound) bound = r[l];
            }
            bv = _mm512_set1_pd(bound);
        }
    }
    return m;
}
#endif

void hdmd_kernel_times(hdmd_kernel kind, const hdmd_kparams *k, const hdmd_body *b, const hdmd_body *bi,
                       const int32_t *cand, size_t n, hdmd_real *t)
{
#ifdef HAVE_AVX2_KERNEL
    if (kind == HDMD_KERNEL_AVX2) {
        times_avx2(k, b, bi, cand, n, t);
        return;
    }
    if (kind == HDMD_KERNEL_AVX512) {
        times_avx512(k, b, bi, cand, n, t);
        return;
    }
#endif
    (void)kind;
    times_scalar(k, b, bi, cand, n, t);
}

size_t hdmd_kernel_below(hdmd_kernel kind, const hdmd_kparams *k, const hdmd_body *b, const hdmd_body *bi,
                         const int32_t *cand, size_t n, hdmd_real bound, hdmd_real *t, int32_t *j)
{
#ifdef HAVE_AVX2_KERNEL
    if (kind == HDMD_KERNEL_AVX2) return below_avx2(k, b, bi, cand, n, bound, t, j);
    if (kind == HDMD_KERNEL_AVX512) return below_avx512(k, b, bi, cand, n, bound, t, j);
#endif
    (void)kind;
    return below_scalar(k, b, bi, cand, n, bound, t, j);
}

size_t hdmd_kernel_below_grow(const hdmd_kparams *k, hdmd_real g, const hdmd_body *b, const hdmd_body *bi,
                              const int32_t *cand, size_t n, hdmd_real bound, hdmd_real *t, int32_t *j)
{
    size_t m = 0;
    for (size_t q = 0; q < n; q++) { /* below_scalar with hdmd_predict_grow */
        hdmd_real tq = hdmd_predict_grow(k, g, bi, &b[cand[q]]);
        if (tq <= bound && tq < (hdmd_real)INFINITY) {
            t[m] = tq;
            j[m++] = cand[q];
            bound = tq;
        }
    }
    return m;
}
