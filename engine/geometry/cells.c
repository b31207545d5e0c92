/* geometry/cells.c -- the cell geometry of one disk size: which cells play
 * which role around a disk whose centre lies in cell (0, 0).
 *
 * Cells are rectangles hx by hy (square for square boxes); a disk of radius R
 * is SMALL when 2R < min(hx, hy), else LARGE.  R0 is the smallest radius in
 * the system, rs = min(hx, hy)/2 bounds every small radius.
 *
 * For a cell (m, n) let Lmin / Lmax be the smallest / largest distance between
 * a point of the centre cell and a point of (m, n) (the paper's nearest and
 * farthest vertices).  Then, for a LARGE disk:
 *
 *   N  (neighbour)  Lmin <  R + rs  and  Lmax >= R + R0        -- Eq. (1)
 *   I  (interior)   Lmax <  R + R0: no disk of radius >= R0 can have its
 *                   centre there without overlapping, so nobody reads from it
 *   H  (host)       a subset of N chosen so that
 *        (immersion) every cell within one cell of a host is in N or I, so a
 *                    small disk that reads a host from its 3x3 block is itself
 *                    in N: small-large discovery is symmetric.  Where no
 *                    immersed cell can cover part of N (thin annuli: R0 close
 *                    to half a cell), a non-immersed host is taken and N is
 *                    extended by the cells around it, which keeps the rule at
 *                    the price of a slightly larger N; when no small disk can
 *                    exist (2 R0 >= cell) immersion is moot and not asked;
 *        (covering)  every cell of N is within one cell of some host, so a
 *                    small disk centred anywhere in N finds a host in its 3x3;
 *        (density)   SPARSE: as few hosts as a greedy cover finds, so a disk
 *                    shows up few times in another's candidate list (the
 *                    paper's rule); DENSE (default): every immersed cell of N
 *                    is a host, plus the sparse cover's picks for what they
 *                    leave uncovered.  SPARSE breaks the large-large
 *                    invariant below: the host of B that A should read can
 *                    sit in A's interior I(A) -- for D_A = 2, D_B = 18 at
 *                    offset (9, 0) it is A's own centre cell -- and A never
 *                    reads I(A).  DENSE puts a host in every cell of B's band,
 *                    so one of them always lies in A's band;
 *        (symmetry)  H is a union of orbits of the cell's symmetry group
 *                    (D4 for square cells, reflections for rectangles), so the
 *                    lists have the symmetry of the disk.
 *   P  (projection) forward[d] = { c in N : c + e_d not in N }: the cells that
 *                   enter N when the centre moves by e_d (in the new centre's
 *                   frame); backward[d] = { c in N : c - e_d not in N } (old
 *                   frame).  d = 0..3 is +x, -x, +y, -y.
 *
 * For a SMALL disk: N = the 3x3 block, H = { (0,0) }, I empty, forward[+x] =
 * the column x = +1, and so on.
 *
 * The invariant the event loop relies on (REPLICATION.md sec. 1) -- for any
 * two disks A, B that can touch while both keep their centre cells, a host of
 * B lies in N(A) and a host of A lies in N(B) -- follows from immersion and
 * covering when one of them is small.  For two large disks the paper argues it
 * without proof; tests/c/test_geometry.c checks it exhaustively over sizes
 * and offsets: it holds for DENSE and fails in rare cases for SPARSE.
 *
 * Why the dynamics still rescans the whole N of a large disk after a crossing
 * by default: the relation "A sees a host of B" is not symmetric for two large
 * disks, so a crossing of A can make B see A while A's forward projection does
 * not contain any host of B; a forward-only scan then relies on B discovering
 * A later, which it may not (see docs/ENGINE.md).  HDMD_SCAN_FORWARD keeps the
 * paper's economy for measurement.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "hdmd.h"

enum { CELL_OUT = 0, CELL_N = 1, CELL_I = 2 };

static int offsets_alloc(hdmd_offsets *o, size_t n)
{
    o->n = 0;
    o->dx = malloc((n ? n : 1) * sizeof *o->dx);
    o->dy = malloc((n ? n : 1) * sizeof *o->dy);
    return (o->dx && o->dy) ? 0 : -1;
}

static void offsets_free(hdmd_offsets *o)
{
    free(o->dx); free(o->dy);
    o->dx = o->dy = NULL; o->n = 0;
}

void hdmd_geometry_free(hdmd_geometry *g)
{
    offsets_free(&g->neighbour);
    offsets_free(&g->host);
    offsets_free(&g->interior);
    for (int d = 0; d < 4; d++) { offsets_free(&g->forward[d]); offsets_free(&g->backward[d]); }
}

static const int dir_dx[4] = {1, -1, 0, 0};
static const int dir_dy[4] = {0, 0, 1, -1};

/* A square table of cell classes over [-K, K]^2 (with a margin of one). */
typedef struct {
    int K, W;
    unsigned char *cls;
} table;

static unsigned char tab_get(const table *t, int m, int n)
{
    if (m < -t->K || m > t->K || n < -t->K || n > t->K) return CELL_OUT;
    return t->cls[(n + t->K) * t->W + (m + t->K)];
}

/* Projection lists from N (shared by the small and the large case). */
static int build_projections(hdmd_geometry *g, const table *t)
{
    for (int d = 0; d < 4; d++) {
        if (offsets_alloc(&g->forward[d], g->neighbour.n) ||
            offsets_alloc(&g->backward[d], g->neighbour.n)) return -1;
        for (size_t k = 0; k < g->neighbour.n; k++) {
            int m = g->neighbour.dx[k], n = g->neighbour.dy[k];
            if (tab_get(t, m + dir_dx[d], n + dir_dy[d]) != CELL_N) {
                hdmd_offsets *f = &g->forward[d];
                f->dx[f->n] = m; f->dy[f->n] = n; f->n++;
            }
            if (tab_get(t, m - dir_dx[d], n - dir_dy[d]) != CELL_N) {
                hdmd_offsets *b = &g->backward[d];
                b->dx[b->n] = m; b->dy[b->n] = n; b->n++;
            }
        }
    }
    return 0;
}

/* Make cell (m, n) a host: record it, take it off the candidates, and mark
 * the N cells of its 3x3 block covered. */
static void take_host(const table *t, unsigned char *covered, unsigned char *candidate, int m, int n,
                      int32_t *hx, int32_t *hy, size_t *nH, size_t *uncovered)
{
    const int K = t->K;
    hx[*nH] = m; hy[*nH] = n; (*nH)++;
    candidate[(n + K) * t->W + (m + K)] = 0;
    for (int b = -1; b <= 1; b++)
        for (int a = -1; a <= 1; a++) {
            if (tab_get(t, m + a, n + b) != CELL_N) continue;
            unsigned char *cv = &covered[(n + b + K) * t->W + (m + a + K)];
            if (!*cv) { *cv = 1; (*uncovered)--; }
        }
}

/* The orbit of (m, n) under the symmetry group of the cell, deduplicated. */
static int orbit(int m, int n, int square, int *om, int *on)
{
    int cand[8][2] = {{m, n}, {-m, n}, {m, -n}, {-m, -n},
                      {n, m}, {-n, m}, {n, -m}, {-n, -m}};
    int k = 0;
    for (int c = 0; c < (square ? 8 : 4); c++) {
        int dup = 0;
        for (int e = 0; e < k; e++) if (om[e] == cand[c][0] && on[e] == cand[c][1]) dup = 1;
        if (!dup) { om[k] = cand[c][0]; on[k] = cand[c][1]; k++; }
    }
    return k;
}

int hdmd_geometry_build(hdmd_geometry *g, double R, double R0, double hx, double hy,
                        hdmd_host_policy hosts, char *err, size_t errlen)
{
    memset(g, 0, sizeof *g);
    g->radius = R;
    if (!(R > 0) || !(R0 > 0) || R0 > R || !(hx > 0) || !(hy > 0) ||
        !isfinite(R) || !isfinite(hx) || !isfinite(hy)) {
        snprintf(err, errlen, "geometry: radius %g, smallest radius %g, cells %g x %g are not valid",
                 R, R0, hx, hy);
        return HDMD_EINVAL;
    }
    double h = hx < hy ? hx : hy, rs = 0.5 * h;
    int square = (hx == hy);
    table t = {0, 0, NULL};
    int rc = HDMD_ENOMEM;

    if (2.0 * R < h) {
        /* SMALL: the fixed 3x3 block, hosted in the centre cell */
        g->small = 1;
        t.K = 2; t.W = 5;
        t.cls = calloc(25, 1);
        if (!t.cls || offsets_alloc(&g->neighbour, 9) || offsets_alloc(&g->host, 1) ||
            offsets_alloc(&g->interior, 0)) goto fail;
        for (int n = -1; n <= 1; n++)
            for (int m = -1; m <= 1; m++) {
                t.cls[(n + 2) * 5 + (m + 2)] = CELL_N;
                g->neighbour.dx[g->neighbour.n] = m; g->neighbour.dy[g->neighbour.n] = n;
                g->neighbour.n++;
            }
        g->host.dx[0] = 0; g->host.dy[0] = 0; g->host.n = 1;
        if (build_projections(g, &t)) goto fail;
        free(t.cls);
        return HDMD_OK;
    }

    /* LARGE: classify every cell of a box that surely contains N.
     * R0i: the interior rule Lmax < R + R0 says no disk CENTRE fits there,
     * but another large disk's HOSTS can; with R0 above half a cell (every
     * disk large) the interior grows into the band where those hosts sit and
     * N can even vanish (D = 6 cells, R0 = 3).  So the interior is computed
     * with R0 capped at half a cell, the largest small radius, for which the
     * exhaustive check passes; with small disks present this is Eq. (1). */
    double R0i = R0 < rs ? R0 : rs;
    int K = (int)ceil((R + rs) / h) + 4; /* N, one dilation, one extension, a margin */
    if (K > 20000) { snprintf(err, errlen, "geometry: radius %g is %g cells: too large", R, R / h); return HDMD_EINVAL; }
    t.K = K; t.W = 2 * K + 1;
    t.cls = calloc((size_t)t.W * (size_t)t.W, 1);
    unsigned char *covered = calloc((size_t)t.W * (size_t)t.W, 1);
    unsigned char *candidate = calloc((size_t)t.W * (size_t)t.W, 1);
    if (!t.cls || !covered || !candidate) { free(covered); free(candidate); goto fail; }
    size_t nN = 0, nI = 0;
    for (int n = -K; n <= K; n++)
        for (int m = -K; m <= K; m++) {
            double gx = (abs(m) > 1 ? abs(m) - 1 : 0) * hx, gy = (abs(n) > 1 ? abs(n) - 1 : 0) * hy;
            double fx = (abs(m) + 1) * hx, fy = (abs(n) + 1) * hy;
            double lmin = sqrt(gx * gx + gy * gy), lmax = sqrt(fx * fx + fy * fy);
            unsigned char c = CELL_OUT;
            if (lmax < R + R0i) c = CELL_I;
            else if (lmin < R + rs) c = CELL_N;
            t.cls[(n + K) * t.W + (m + K)] = c;
            nN += (c == CELL_N); nI += (c == CELL_I);
        }
    /* Rectangular cells (hx != hy): Eq. (1) is tight along the longer side
     * (two D = 9.1 disks ten rows of 1.01 apart touch, yet N reaches five rows
     * and immersed hosts four), so N is dilated by one cell: a superset
     * costs candidates, never collisions. */
    if (!square) {
        unsigned char *grow = calloc((size_t)t.W * (size_t)t.W, 1);
        if (!grow) { free(covered); free(candidate); goto fail; }
        for (int n = -K + 1; n <= K - 1; n++)
            for (int m = -K + 1; m <= K - 1; m++) {
                if (tab_get(&t, m, n) != CELL_OUT) continue;
                for (int b = -1; b <= 1; b++)
                    for (int a = -1; a <= 1; a++)
                        if (tab_get(&t, m + a, n + b) == CELL_N) grow[(n + K) * t.W + (m + K)] = 1;
            }
        for (size_t k = 0; k < (size_t)t.W * (size_t)t.W; k++)
            if (grow[k]) { t.cls[k] = CELL_N; nN++; }
        free(grow);
    }
    /* candidate hosts: every N cell; immersed[] marks those whose 3x3 block
     * lies in N or I (all of N when no small disk can exist) */
    int small_possible = 2.0 * R0 < h;
    for (int n = -K; n <= K; n++)
        for (int m = -K; m <= K; m++) {
            if (tab_get(&t, m, n) != CELL_N) continue;
            int ok = 1;
            for (int b = -1; b <= 1 && ok; b++)
                for (int a = -1; a <= 1 && ok; a++)
                    if (tab_get(&t, m + a, n + b) == CELL_OUT) ok = 0;
            candidate[(n + K) * t.W + (m + K)] = (unsigned char)(1 + (ok || !small_possible));
        }
    /* Greedy cover by orbits: take the immersed orbit that covers most
     * uncovered N cells, a non-immersed one only when no immersed orbit
     * helps; ties go to the first in row-major order of the first octant, so
     * the result is deterministic. */
    size_t nH = 0;   /* hosts are distinct cells of N: at most nN of them */
    int32_t *hx_ = malloc((nN + 1) * sizeof *hx_), *hy_ = malloc((nN + 1) * sizeof *hy_);
    if (!hx_ || !hy_) { free(hx_); free(hy_); free(covered); free(candidate); goto fail; }
    size_t uncovered = nN;
    if (hosts == HDMD_HOSTS_DENSE)
        for (int n = -K; n <= K; n++)
            for (int m = -K; m <= K; m++) {
                if (candidate[(n + K) * t.W + (m + K)] != 2) continue;
                take_host(&t, covered, candidate, m, n, hx_, hy_, &nH, &uncovered);
            }
    while (uncovered > 0) {
        int best_m = 0, best_n = 0;
        long best_gain = 0;
        for (int pass = 2; pass >= 1 && best_gain == 0; pass--)
            for (int n = -K; n <= K; n++)
                for (int m = -K; m <= K; m++) {
                    if (candidate[(n + K) * t.W + (m + K)] != pass) continue;
                    if (m < 0 || n < 0 || (square && n > m)) continue; /* orbit representatives */
                    int om[8], on[8], k = orbit(m, n, square, om, on);
                    long gain = 0;
                    /* count each uncovered cell once even if two orbit members share it */
                    for (int e = 0; e < k; e++)
                        for (int b = -1; b <= 1; b++)
                            for (int a = -1; a <= 1; a++) {
                                int cm = om[e] + a, cn = on[e] + b;
                                if (tab_get(&t, cm, cn) != CELL_N) continue;
                                unsigned char *cv = &covered[(cn + K) * t.W + (cm + K)];
                                if (*cv == 0) { gain++; *cv = 2; }
                            }
                    for (int e = 0; e < k; e++) /* undo the marks */
                        for (int b = -1; b <= 1; b++)
                            for (int a = -1; a <= 1; a++) {
                                int cm = om[e] + a, cn = on[e] + b;
                                if (tab_get(&t, cm, cn) != CELL_N) continue;
                                unsigned char *cv = &covered[(cn + K) * t.W + (cm + K)];
                                if (*cv == 2) *cv = 0;
                            }
                    if (gain > best_gain) { best_gain = gain; best_m = m; best_n = n; }
                }
        if (best_gain == 0) { /* cannot happen: every N cell covers itself */
            snprintf(err, errlen, "geometry: radius %g: host cover stalled with %zu cells left", R, uncovered);
            free(hx_); free(hy_); free(covered); free(candidate);
            rc = HDMD_EINVAL;
            goto fail;
        }
        int om[8], on[8], k = orbit(best_m, best_n, square, om, on);
        for (int e = 0; e < k; e++)
            take_host(&t, covered, candidate, om[e], on[e], hx_, hy_, &nH, &uncovered);
    }
    /* immersion by extension: cells around a non-immersed host join N */
    if (small_possible)
        for (size_t e = 0; e < nH; e++)
            for (int b = -1; b <= 1; b++)
                for (int a = -1; a <= 1; a++) {
                    int cm = hx_[e] + a, cn = hy_[e] + b;
                    if (tab_get(&t, cm, cn) == CELL_OUT) { t.cls[(cn + K) * t.W + (cm + K)] = CELL_N; nN++; }
                }
    if (offsets_alloc(&g->neighbour, nN) || offsets_alloc(&g->interior, nI) ||
        offsets_alloc(&g->host, nH)) { free(hx_); free(hy_); free(covered); free(candidate); goto fail; }
    /* row-major order (dy outer, dx inner) so that scans walk memory forward */
    for (int n = -K; n <= K; n++)
        for (int m = -K; m <= K; m++) {
            unsigned char c = tab_get(&t, m, n);
            hdmd_offsets *o = c == CELL_N ? &g->neighbour : c == CELL_I ? &g->interior : NULL;
            if (o) { o->dx[o->n] = m; o->dy[o->n] = n; o->n++; }
        }
    memcpy(g->host.dx, hx_, nH * sizeof *hx_);
    memcpy(g->host.dy, hy_, nH * sizeof *hy_);
    g->host.n = nH;
    free(hx_); free(hy_);
    free(covered); free(candidate);
    if (build_projections(g, &t)) goto fail;
    free(t.cls);
    return HDMD_OK;
fail:
    free(t.cls);
    hdmd_geometry_free(g);
    if (rc == HDMD_ENOMEM) snprintf(err, errlen, "geometry: out of memory");
    return rc;
}
