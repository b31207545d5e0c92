/* tests/c/test_geometry.c -- exhaustive checks of the generalized cell
 * method's cell geometry (engine/geometry/cells.c) against its definitions.
 *
 * Built and run by tests/test_engine_geometry.py:
 *   gcc -std=c11 -O2 -Iengine/include tests/c/test_geometry.c \
 *       engine/build/double/libhdmd.a -lm -o test_geometry
 *   ./test_geometry [--quick]
 *
 * For every configuration (host policy, smallest radius R0, cell hx x hy) and
 * every diameter on a grid (all >= 2 R0), it builds hdmd_geometry_build() and
 * checks, with its own arithmetic:
 *
 *   structure  H subset of N; N and I disjoint; I = { Lmax < R + R0 };
 *              Eq. (1) cells { Lmin < R + rs, Lmax >= R + R0 } all in N;
 *              covering: every N cell within one cell (Chebyshev) of a host;
 *              immersion (when a small disk can exist, 2 R0 < min(hx, hy)):
 *              the 3x3 block around every host lies in N u I;
 *              forward[d] = { c in N : c + e_d not in N },
 *              backward[d] = { c in N : c - e_d not in N };
 *              a small disk (2R < min(hx, hy)) has N = 3x3, H = {(0,0)}.
 *   invariant  (REPLICATION.md sec. 1) for every pair of diameters (A, B)
 *              and every offset (m, n) of B's centre cell from A's at which
 *              they can touch, Lmin(m,n) < R_A + R_B <= Lmax(m,n): some host
 *              of B shifted by (m, n) is in N(A), and some host of A shifted
 *              by (-m, -n) is in N(B).
 *
 * Output: one line per configuration,
 *   config policy=P r0=R0 hx=HX hy=HY sizes=S pairs=NP offsets=NO \
 *          structure_failures=F1 invariant_failures=F2
 * followed by up to a few "example ..." lines per configuration, then a
 * "total policy=P invariant_failures=..." line per policy and a line for the
 * documented case D_A = 2, D_B = 18, offset (9, 0), R0 = 0.495.
 * Exit status 0 always unless something could not be built (then 1); the
 * test decides what counts as a failure.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hdmd.h"

typedef struct {
    double D, R;
    hdmd_geometry g;
    int K; /* N and I lie in [-K, K]^2 */
    int W;
    unsigned char *cls; /* 0 out, 1 N, 2 I, |4 host */
} geo;

static unsigned char get(const geo *q, int m, int n)
{
    if (m < -q->K || m > q->K || n < -q->K || n > q->K) return 0;
    return q->cls[(n + q->K) * q->W + (m + q->K)];
}
static int inN(const geo *q, int m, int n) { return (get(q, m, n) & 3) == 1; }
static int inI(const geo *q, int m, int n) { return (get(q, m, n) & 3) == 2; }
static int isH(const geo *q, int m, int n) { return (get(q, m, n) & 4) != 0; }

static void lminmax(int m, int n, double hx, double hy, double *lmin, double *lmax)
{
    int am = abs(m), an = abs(n);
    double gx = (am > 1 ? am - 1 : 0) * hx, gy = (an > 1 ? an - 1 : 0) * hy;
    double fx = (am + 1) * hx, fy = (an + 1) * hy;
    *lmin = sqrt(gx * gx + gy * gy);
    *lmax = sqrt(fx * fx + fy * fy);
}

static int build(geo *q, double D, double R0, double hx, double hy, hdmd_host_policy pol)
{
    char err[256];
    q->D = D;
    q->R = 0.5 * D;
    if (hdmd_geometry_build(&q->g, q->R, R0, hx, hy, pol, err, sizeof err)) {
        fprintf(stderr, "build D=%g R0=%g hx=%g hy=%g: %s\n", D, R0, hx, hy, err);
        return -1;
    }
    int K = 1;
    const hdmd_offsets *lists[3] = { &q->g.neighbour, &q->g.interior, &q->g.host };
    for (int l = 0; l < 3; l++)
        for (size_t k = 0; k < lists[l]->n; k++) {
            if (abs(lists[l]->dx[k]) > K) K = abs(lists[l]->dx[k]);
            if (abs(lists[l]->dy[k]) > K) K = abs(lists[l]->dy[k]);
        }
    q->K = K + 2;
    q->W = 2 * q->K + 1;
    q->cls = calloc((size_t)q->W * q->W, 1);
    if (!q->cls) return -1;
    for (size_t k = 0; k < q->g.neighbour.n; k++)
        q->cls[(q->g.neighbour.dy[k] + q->K) * q->W + q->g.neighbour.dx[k] + q->K] |= 1;
    for (size_t k = 0; k < q->g.interior.n; k++)
        q->cls[(q->g.interior.dy[k] + q->K) * q->W + q->g.interior.dx[k] + q->K] |= 2;
    for (size_t k = 0; k < q->g.host.n; k++) q->cls[(q->g.host.dy[k] + q->K) * q->W + q->g.host.dx[k] + q->K] |= 4;
    return 0;
}

static void drop(geo *q)
{
    hdmd_geometry_free(&q->g);
    free(q->cls);
    q->cls = NULL;
}

static int nexamples;
static char exbuf[6][256];
#define EXAMPLE(...)                                                                                                   \
    do {                                                                                                               \
        if (nexamples < 6) {                                                                                           \
            snprintf(exbuf[nexamples], sizeof exbuf[0], "example " __VA_ARGS__);                                       \
            nexamples++;                                                                                               \
        }                                                                                                              \
    } while (0)

/* Structure checks of one geometry; returns the number of violations. */
static long structure(const geo *q, double R0, double hx, double hy, hdmd_host_policy pol)
{
    const int sym = pol == HDMD_HOSTS_SYMMETRIC;
    long bad = 0;
    double h = hx < hy ? hx : hy, rs = 0.5 * h, R = q->R;
    int small_possible = 2.0 * R0 < h;
    static const int ex[4] = { 1, -1, 0, 0 }, ey[4] = { 0, 0, 1, -1 };
    if (2.0 * R < h) {
        if (!q->g.small) {
            bad++;
            EXAMPLE("D=%g: 2R < cell but not small\n", q->D);
        }
        if (q->g.neighbour.n != 9 || q->g.host.n != 1 || q->g.host.dx[0] || q->g.host.dy[0] || q->g.interior.n) {
            bad++;
            EXAMPLE("D=%g: small disk lists are not 3x3 / (0,0)\n", q->D);
        }
        for (int n = -1; n <= 1; n++)
            for (int m = -1; m <= 1; m++)
                if (!inN(q, m, n)) {
                    bad++;
                    EXAMPLE("D=%g: small N lacks (%d,%d)\n", q->D, m, n);
                }
    } else {
        if (q->g.small) {
            bad++;
            EXAMPLE("D=%g: 2R >= cell but small\n", q->D);
        }
        /* Eq. (1) and I, over a box that surely holds both.  Soundness, not
         * one construction: I may only hold cells where no centre of radius
         * >= R0 fits (Lmax < R + R0); every Eq. (1) cell is in N; N and I are
         * disjoint; and (economy) an N cell is either within R + max(hx, hy)/2
         * of a point of the centre cell or next to a host (immersion by
         * extension). */
        double hmax = hx > hy ? hx : hy;
        int L = (int)ceil((R + hmax) / h) + 4;
        for (int n = -L; n <= L; n++)
            for (int m = -L; m <= L; m++) {
                double lmin, lmax;
                lminmax(m, n, hx, hy, &lmin, &lmax);
                int eq1 = lmin < R + rs && lmax >= R + R0;
                if (eq1 && !inN(q, m, n)) {
                    bad++;
                    EXAMPLE("D=%g R0=%g: Eq.(1) cell (%d,%d) not in N\n", q->D, R0, m, n);
                }
                if (inI(q, m, n) && !(lmax < R + R0)) {
                    bad++;
                    EXAMPLE("D=%g R0=%g: interior cell (%d,%d) has Lmax %g >= R + R0\n", q->D, R0, m, n, lmax);
                }
                if ((get(q, m, n) & 3) == 3) {
                    bad++;
                    EXAMPLE("D=%g: (%d,%d) in both N and I\n", q->D, m, n);
                }
                /* the paper's regime (square cells, small disks possible):
                 * I is exactly { Lmax < R + R0 } */
                if (hx == hy && R0 < rs && !sym && inI(q, m, n) != (lmax < R + R0)) {
                    bad++;
                    EXAMPLE("D=%g R0=%g: cell (%d,%d) interior %d, expected %d\n", q->D, R0, m, n, inI(q, m, n),
                            lmax < R + R0);
                }
                if (hx == hy && R0 < rs && sym && (lmax < R + R0) && !(get(q, m, n) & 3)) {
                    bad++;
                    EXAMPLE("D=%g R0=%g: cell (%d,%d) has Lmax < R + R0 but is neither N nor I\n", q->D, R0, m, n);
                }
                int near = 0;
                for (int b = -1; b <= 1; b++)
                    for (int a = -1; a <= 1; a++) near |= isH(q, m + a, n + b);
                if (inN(q, m, n) && !(lmin < R + 0.5 * hmax + 1e-12) && !near) {
                    bad++;
                    EXAMPLE("D=%g: N cell (%d,%d) is far (Lmin %g) and next to no host\n", q->D, m, n, lmin);
                }
                /* SYMMETRIC: N is exactly the cells within one cell of a host,
                 * which makes "A sees a host of B" symmetric */
                if (sym && inN(q, m, n) != near) {
                    bad++;
                    EXAMPLE("D=%g R0=%g: cell (%d,%d) in N %d but next to a host %d\n", q->D, R0, m, n, inN(q, m, n),
                            near);
                }
            }
    }
    for (size_t k = 0; k < q->g.host.n; k++) {
        int m = q->g.host.dx[k], n = q->g.host.dy[k];
        if (!inN(q, m, n)) {
            bad++;
            EXAMPLE("D=%g: host (%d,%d) not in N\n", q->D, m, n);
        }
        if (small_possible && !q->g.small && !sym)
            for (int b = -1; b <= 1; b++)
                for (int a = -1; a <= 1; a++)
                    if (!(get(q, m + a, n + b) & 3)) {
                        bad++;
                        EXAMPLE("D=%g R0=%g: host (%d,%d) not immersed: (%d,%d) outside N u I\n", q->D, R0, m, n, m + a,
                                n + b);
                    }
    }
    for (size_t k = 0; k < q->g.neighbour.n; k++) {
        int m = q->g.neighbour.dx[k], n = q->g.neighbour.dy[k], near = 0;
        for (int b = -1; b <= 1 && !near; b++)
            for (int a = -1; a <= 1 && !near; a++) near = isH(q, m + a, n + b);
        if (!near) {
            bad++;
            EXAMPLE("D=%g: N cell (%d,%d) has no host within one cell\n", q->D, m, n);
        }
    }
    for (int d = 0; d < 4; d++) {
        size_t want_f = 0, want_b = 0;
        for (size_t k = 0; k < q->g.neighbour.n; k++) {
            int m = q->g.neighbour.dx[k], n = q->g.neighbour.dy[k];
            want_f += !inN(q, m + ex[d], n + ey[d]);
            want_b += !inN(q, m - ex[d], n - ey[d]);
        }
        if (q->g.forward[d].n != want_f || q->g.backward[d].n != want_b) {
            bad++;
            EXAMPLE("D=%g: projection %d sizes %zu/%zu, expected %zu/%zu\n", q->D, d, q->g.forward[d].n,
                    q->g.backward[d].n, want_f, want_b);
        }
        for (size_t k = 0; k < q->g.forward[d].n; k++) {
            int m = q->g.forward[d].dx[k], n = q->g.forward[d].dy[k];
            if (!inN(q, m, n) || inN(q, m + ex[d], n + ey[d])) {
                bad++;
                EXAMPLE("D=%g: bad forward[%d] (%d,%d)\n", q->D, d, m, n);
            }
        }
        for (size_t k = 0; k < q->g.backward[d].n; k++) {
            int m = q->g.backward[d].dx[k], n = q->g.backward[d].dy[k];
            if (!inN(q, m, n) || inN(q, m - ex[d], n - ey[d])) {
                bad++;
                EXAMPLE("D=%g: bad backward[%d] (%d,%d)\n", q->D, d, m, n);
            }
        }
    }
    return bad;
}

/* Does some host of `b`, its centre at offset (m, n) from a's, lie in N(a)? */
static int sees(const geo *a, const geo *b, int m, int n)
{
    for (size_t k = 0; k < b->g.host.n; k++)
        if (inN(a, m + b->g.host.dx[k], n + b->g.host.dy[k])) return 1;
    return 0;
}

typedef struct {
    long pairs, offsets, fail, asym;
} tally;

/* Sizes and the D ranges they stand for: a grid point (lo = hi = D), or a
 * piece of the continuum (lo < D < hi, open) on which the geometry is
 * constant. */
typedef struct {
    double D, lo, hi;
} sizept;

static void fail_example(const geo *A, const geo *B, int m, int n, int ab, int ba)
{
    EXAMPLE("invariant D_A=%.17g D_B=%.17g offset=(%d,%d): %s\n", A->D, B->D, m, n,
            !ab && !ba ? "neither sees the other"
                : !ab  ? "A sees no host of B"
                       : "B sees no host of A");
}

/* Every pair of sizes, every centre-cell offset at which the two can touch
 * for SOME sum of radii in their ranges: both must see the other.  For two
 * grid points that is Lmin < R_A + R_B <= Lmax; when either stands for an
 * open piece, the sums fill the open interval (slo, shi) and an offset is
 * reached iff Lmin < shi and Lmax > slo.  With `symcheck`, also that
 * "A sees B" equals "B sees A" at every offset where either holds and the
 * two need not overlap (Lmax >= the smallest sum). */
static tally invariant(geo *gs, const sizept *sz, int ns, double hx, double hy, int report, int symcheck)
{
    tally t = { 0, 0, 0, 0 };
    for (int i = 0; i < ns; i++)
        for (int j = i; j < ns; j++) {
            const geo *A = &gs[i], *B = &gs[j];
            int point = sz[i].lo == sz[i].hi && sz[j].lo == sz[j].hi;
            double slo = 0.5 * (sz[i].lo + sz[j].lo), shi = 0.5 * (sz[i].hi + sz[j].hi);
            int Mx = (int)ceil(shi / hx) + 2, My = (int)ceil(shi / hy) + 2;
            t.pairs++;
            for (int n = -My; n <= My; n++)
                for (int m = -Mx; m <= Mx; m++) {
                    double lmin, lmax;
                    lminmax(m, n, hx, hy, &lmin, &lmax);
                    if (point ? !(lmin < slo && slo <= lmax) : !(lmin < shi && lmax > slo)) continue;
                    t.offsets++;
                    int ab = sees(A, B, m, n), ba = sees(B, A, -m, -n);
                    if (!ab || !ba) {
                        t.fail++;
                        if (report) fail_example(A, B, m, n, ab, ba);
                    }
                }
            if (!symcheck) continue;
            int Ex = A->K + B->K + 2;
            for (int n = -Ex; n <= Ex; n++)
                for (int m = -Ex; m <= Ex; m++) {
                    double lmin, lmax;
                    lminmax(m, n, hx, hy, &lmin, &lmax);
                    if (lmax < slo) continue; /* the two would overlap */
                    if (sees(A, B, m, n) != sees(B, A, -m, -n)) {
                        t.asym++;
                        if (report)
                            EXAMPLE("asymmetric D_A=%.17g D_B=%.17g offset=(%d,%d): A sees B %d, B sees A %d\n", A->D,
                                    B->D, m, n, sees(A, B, m, n), sees(B, A, -m, -n));
                    }
                }
        }
    return t;
}

/* Forward-only crossing scans, against an adversary (docs/ENGINE.md).  A
 * pair is "held" when one of the two disks holds a prediction of it.  Third
 * disks can make either disk rescan its whole N at any moment: it then holds
 * the pair iff it sees the other, and the other's prediction goes stale.  So
 * the adversary can drop the pair wherever one of the two does not see the
 * other.  From there the disks fly (A's crossings in the quadrant (sax, say),
 * B's in (sbx, sby)); a crossing picks the pair up again iff a host of the
 * other enters the crossing disk's N (its forward cells).  A failure is an
 * offset at which the two can touch reached with the pair dropped: a
 * collision nobody predicted.  Breadth-first over the offsets of a box
 * around the touching ones, for every pair of sizes and the 16 quadrant
 * choices.  Returns the number of (pair, quadrants) with a failing path;
 * *after counts those that needed at least one crossing (the others start
 * at a touching offset that one of the two does not see). */
static int finds_on_crossing(const geo *X, const geo *P, int wm, int wn, int ex, int ey)
{
    /* w: P's centre cell from X's new one; X's old frame is shifted by e */
    for (size_t k = 0; k < P->g.host.n; k++) {
        int cm = wm + P->g.host.dx[k], cn = wn + P->g.host.dy[k];
        if (inN(X, cm, cn) && !inN(X, cm + ex, cn + ey)) return 1;
    }
    return 0;
}

static long forward_paths(geo *gs, int ns, double hx, double hy, int report, long *after)
{
    long fail = 0;
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < ns; j++) {
            const geo *A = &gs[i], *B = &gs[j];
            double sig = A->R + B->R;
            int Mx = (int)ceil(sig / hx) + 4, My = (int)ceil(sig / hy) + 4;
            int W = 2 * Mx + 1, H = 2 * My + 1;
            unsigned char *vis = malloc((size_t)W * H);
            int *q = malloc(2 * sizeof *q * (size_t)W * H);
            if (!vis || !q) {
                free(vis);
                free(q);
                return -1;
            }
            for (int quad = 0; quad < 16; quad++) {
                int sax = quad & 1 ? -1 : 1, say = quad & 2 ? -1 : 1;
                int sbx = quad & 4 ? -1 : 1, sby = quad & 8 ? -1 : 1;
                int mv[4][2] = { { -sax, 0 }, { 0, -say }, { sbx, 0 }, { 0, sby } }; /* A crosses: v - e; B: v + e */
                memset(vis, 0, (size_t)W * H);
                int h = 0, t = 0, failed = 0, starts;
                for (int n = -My; n <= My; n++)
                    for (int m = -Mx; m <= Mx; m++) {
                        double lmin, lmax;
                        lminmax(m, n, hx, hy, &lmin, &lmax);
                        if (lmax < sig || (sees(A, B, m, n) && sees(B, A, -m, -n))) continue;
                        vis[(n + My) * W + m + Mx] = 1;
                        q[t++] = m;
                        q[t++] = n;
                    }
                starts = t;
                while (h < t && !failed) {
                    int m = q[h++], n = q[h++];
                    double lmin, lmax;
                    lminmax(m, n, hx, hy, &lmin, &lmax);
                    if (lmin < sig && sig <= lmax) {
                        /* dropped at a touching offset: a failure of the pair
                         * invariant itself; after crossings: of the scans */
                        failed = h <= starts ? 1 : 2;
                        if (report)
                            EXAMPLE("forward D_A=%g D_B=%g quadrants A (%d,%d) B (%d,%d): offset (%d,%d) reached "
                                    "unpredicted\n",
                                    A->D, B->D, sax, say, sbx, sby, m, n);
                        break;
                    }
                    for (int k = 0; k < 4; k++) {
                        int m2 = m + mv[k][0], n2 = n + mv[k][1];
                        if (abs(m2) > Mx || abs(n2) > My || vis[(n2 + My) * W + m2 + Mx]) continue;
                        double l2, h2;
                        lminmax(m2, n2, hx, hy, &l2, &h2);
                        if (h2 < sig) continue; /* the two would overlap */
                        int found = k < 2 ? finds_on_crossing(A, B, m2, n2, -mv[k][0], -mv[k][1])
                                          : finds_on_crossing(B, A, -m2, -n2, mv[k][0], mv[k][1]);
                        if (found) continue;
                        vis[(n2 + My) * W + m2 + Mx] = 1;
                        q[t++] = m2;
                        q[t++] = n2;
                    }
                }
                *after += failed == 2;
                fail += failed != 0;
            }
            free(vis);
            free(q);
        }
    return fail;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The continuum [2 R0, dmax] cut where hdmd_geometry_build can change its
 * answer.  Its output depends on D only through the comparisons
 * 2R < min(hx, hy) (small or large), Lmin < R + rs (N) and Lmax < R + R0i
 * (I, R0i = min(R0, rs)); every later step (dilation, candidates, hosts,
 * extension) is a function of that class table.  So the geometry is constant
 * between consecutive values D = min(hx, hy), 2 (Lmin - rs), 2 (Lmax - R0i)
 * over all cell offsets: the breakpoints and the open pieces between them,
 * each represented by its midpoint, are every geometry the engine can build
 * for a D in [2 R0, dmax]. */
static int make_pieces(sizept *out, int cap, double R0, double hx, double hy, double dmax)
{
    double h = hx < hy ? hx : hy, rs = 0.5 * h, R0i = R0 < rs ? R0 : rs;
    int M = (int)ceil((0.5 * dmax + 1) / h) + 2, nb = 0;
    double *bp = malloc((size_t)(2 * (M + 1) * (M + 1) + 2) * sizeof *bp);
    if (!bp) return -1;
    bp[nb++] = 2.0 * R0;
    bp[nb++] = h;
    for (int n = 0; n <= M; n++)
        for (int m = 0; m <= M; m++) {
            double lmin, lmax;
            lminmax(m, n, hx, hy, &lmin, &lmax);
            bp[nb++] = 2.0 * (lmin - rs);
            bp[nb++] = 2.0 * (lmax - R0i);
        }
    qsort(bp, (size_t)nb, sizeof *bp, cmp_double);
    int k = 0;
    double last = -1;
    for (int b = 0; b < nb && k + 2 < cap; b++) {
        double d = bp[b];
        if (d < 2.0 * R0 || d > dmax || d == last) continue;
        if (last >= 0) out[k++] = (sizept){ 0.5 * (last + d), last, d };
        out[k++] = (sizept){ d, d, d };
        last = d;
    }
    free(bp);
    return k;
}

static int make_sizes(double *out, int cap, double R0, double dmax, double step, int with_small)
{
    int k = 0;
    if (with_small) {
        /* the small path: 2 R0 itself and a grid of D < 1 above it */
        out[k++] = 2.0 * R0;
        for (int s = 2; s <= 9; s++)
            if (s / 10.0 > 2.0 * R0 + 1e-12 && k < cap) out[k++] = s / 10.0;
        if (0.99 > 2.0 * R0 + 1e-12 && k < cap) out[k++] = 0.99;
    }
    int nstep = (int)floor((dmax - 1.0) / step + 1e-9);
    for (int s = 0; s <= nstep && k < cap; s++) {
        double d = 1.0 + s * step;
        if (d >= 2.0 * R0 - 1e-12 && (k == 0 || d > out[k - 1] + 1e-12)) out[k++] = d;
    }
    return k;
}

static const char *pol_name(int pol)
{
    return pol == HDMD_HOSTS_DENSE ? "dense" : pol == HDMD_HOSTS_SPARSE ? "sparse" : "symmetric";
}

/* One configuration: build every size, check the structure, then the pairs. */
static int run_config(int pol, const char *mode, double r0, double hx, double hy, double dmax, const sizept *sz, int ns,
                      int symcheck, long *tot_struct, long *tot_fail, long *tot_asym)
{
    geo *gs = calloc((size_t)ns, sizeof *gs);
    if (!gs) return 1;
    nexamples = 0;
    long sbad = 0;
    size_t hmin = (size_t)-1, hmax = 0;
    for (int i = 0; i < ns; i++) {
        if (build(&gs[i], sz[i].D, r0, hx, hy, (hdmd_host_policy)pol)) return 1;
        sbad += structure(&gs[i], r0, hx, hy, (hdmd_host_policy)pol);
    }
    (void)hmin;
    (void)hmax;
    tally t = invariant(gs, sz, ns, hx, hy, 1, symcheck);
    printf("config policy=%s mode=%s r0=%g hx=%g hy=%g sizes=%d dmin=%g dmax=%g pairs=%ld offsets=%ld "
           "structure_failures=%ld invariant_failures=%ld asymmetric=%ld symcheck=%d\n",
           pol_name(pol), mode, r0, hx, hy, ns, sz[0].D, dmax, t.pairs, t.offsets, sbad, t.fail, t.asym, symcheck);
    for (int e = 0; e < nexamples; e++) fputs(exbuf[e], stdout);
    fflush(stdout);
    *tot_struct += sbad;
    *tot_fail += t.fail;
    *tot_asym += t.asym;
    for (int i = 0; i < ns; i++) drop(&gs[i]);
    free(gs);
    return 0;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && !strcmp(argv[1], "--quick");
    /* fwd: also the forward-scan search (sizes every 0.5 up to 16) */
    struct {
        double r0, hx, hy, dmax, step;
        int fwd;
    } cfg[16] = {
        { 0.1, 1.0, 1.0, 30.0, 0.1, 1 },
        { 0.3, 1.0, 1.0, 30.0, 0.1, 0 },
        { 0.495, 1.0, 1.0, 30.0, 0.1, 1 },
        { 0.75, 1.0, 1.0, 20.0, 0.25, 0 },   /* no small disk can exist (2 R0 >= cell) */
        { 2.0, 1.0, 1.0, 16.0, 0.25, 0 },    /* every disk large, R0 = 2 cells */
        { 3.0, 1.0, 1.0, 16.0, 0.5, 0 },     /* R0 = 3 cells (D = 6: N once vanished) */
        { 0.3, 1.0, 1.25, 12.0, 0.2, 0 },    /* rectangular cells */
        { 0.3, 1.0, 1.01025, 12.0, 0.1, 1 }, /* rectangular: the D = 9.1 pair ten rows apart */
        { 0.495, 1.0, 1.003, 12.0, 0.2, 0 }, /* almost square: D4 broken by a hair */
        /* Table 1's small disks (D = 0.99) at the scaling factors 0.5, 2, 3 */
        { 0.2475, 1.0, 1.0, 30.0, 0.1, 0 },
        { 0.99, 1.0, 1.0, 20.0, 0.25, 1 },
        { 1.485, 1.0, 1.0, 20.0, 0.25, 0 },
    };
    int ncfg = 12;
    enum { NPOL = 3, CAP = 20000 };
    int pol0 = 0, pol1 = NPOL - 1;
    /* --config R0 HX HY DMAX STEP [POLICY]: that one configuration only */
    if ((argc == 7 || argc == 8) && !strcmp(argv[1], "--config")) {
        cfg[0].r0 = atof(argv[2]);
        cfg[0].hx = atof(argv[3]);
        cfg[0].hy = atof(argv[4]);
        cfg[0].dmax = atof(argv[5]);
        cfg[0].step = atof(argv[6]);
        cfg[0].fwd = 1;
        ncfg = 1;
        hdmd_host_policy p;
        if (argc == 8) {
            if (hdmd_host_policy_parse(argv[7], &p)) {
                fprintf(stderr, "unknown policy %s\n", argv[7]);
                return 1;
            }
            pol0 = pol1 = (int)p;
        }
    }
    long total[NPOL] = { 0 }, total_struct[NPOL] = { 0 }, total_asym[NPOL] = { 0 };
    sizept *sz = malloc(CAP * sizeof *sz);
    double *grid = malloc(CAP * sizeof *grid);
    if (!sz || !grid) return 1;
    for (int pol = pol0; pol <= pol1; pol++)
        for (int c = 0; c < ncfg; c++) {
            double r0 = cfg[c].r0, hx = cfg[c].hx, hy = cfg[c].hy;
            /* a grid of sizes (independent of the breakpoint analysis) ... */
            double step = quick ? cfg[c].step * 5 : cfg[c].step;
            int ng = make_sizes(grid, CAP, r0, cfg[c].dmax, step, 1);
            for (int i = 0; i < ng; i++) sz[i] = (sizept){ grid[i], grid[i], grid[i] };
            if (run_config(pol, "grid", r0, hx, hy, cfg[c].dmax, sz, ng, pol == HDMD_HOSTS_SYMMETRIC,
                           &total_struct[pol], &total[pol], &total_asym[pol]))
                return 1;
            /* ... and every piece of the continuum (the proof) */
            if (quick && c > 2) continue;
            int np = make_pieces(sz, CAP, r0, hx, hy, quick ? 0.5 * cfg[c].dmax : cfg[c].dmax);
            if (np < 0) return 1;
            if (run_config(pol, "pieces", r0, hx, hy, cfg[c].dmax, sz, np, 0, &total_struct[pol], &total[pol],
                           &total_asym[pol]))
                return 1;
            /* forward-only crossing scans against the adversary, sizes every
             * 0.5 up to 16 (quick: every 1.5) */
            if (!cfg[c].fwd) continue;
            double fmax = cfg[c].dmax < 16 ? cfg[c].dmax : 16;
            int nf = make_sizes(grid, CAP, r0, fmax, quick ? 1.5 : 0.5, 1);
            geo *gs = calloc((size_t)nf, sizeof *gs);
            if (!gs) return 1;
            nexamples = 0;
            for (int i = 0; i < nf; i++)
                if (build(&gs[i], grid[i], r0, hx, hy, (hdmd_host_policy)pol)) return 1;
            long after = 0, ff = forward_paths(gs, nf, hx, hy, 1, &after);
            if (ff < 0) return 1;
            printf("forward policy=%s r0=%g hx=%g hy=%g sizes=%d dmax=%g ordered_pairs=%d failing=%ld "
                   "failing_after_crossings=%ld\n",
                   pol_name(pol), r0, hx, hy, nf, fmax, nf * nf, ff, after);
            for (int e = 0; e < nexamples; e++) fputs(exbuf[e], stdout);
            fflush(stdout);
            for (int i = 0; i < nf; i++) drop(&gs[i]);
            free(gs);
        }
    for (int pol = pol0; pol <= pol1; pol++)
        printf("total policy=%s structure_failures=%ld invariant_failures=%ld asymmetric=%ld\n", pol_name(pol),
               total_struct[pol], total[pol], total_asym[pol]);
    /* the documented cases: D_A = 2, D_B = 18, offset (9, 0) (the sparse
     * hosts' interior miss) and D_A = D_B = 11, offset (7, 7) (the issue's
     * case no minimum cover of the paper's rule sees), R0 = 0.495 */
    static const struct {
        double a, b;
        int m, n;
    } cases[2] = { { 2, 18, 9, 0 }, { 11, 11, 7, 7 } };
    for (int pol = 0; pol < NPOL; pol++)
        for (int c = 0; c < 2; c++) {
            geo g2[2];
            if (build(&g2[0], cases[c].a, 0.495, 1, 1, (hdmd_host_policy)pol) ||
                build(&g2[1], cases[c].b, 0.495, 1, 1, (hdmd_host_policy)pol))
                return 1;
            printf("case policy=%s D_A=%g D_B=%g offset=(%d,%d) r0=0.495 hosts=%zu A_sees_B=%d B_sees_A=%d\n",
                   pol_name(pol), cases[c].a, cases[c].b, cases[c].m, cases[c].n, g2[1].g.host.n,
                   sees(&g2[0], &g2[1], cases[c].m, cases[c].n), sees(&g2[1], &g2[0], -cases[c].m, -cases[c].n));
            drop(&g2[0]);
            drop(&g2[1]);
        }
    free(sz);
    free(grid);
    return 0;
}
