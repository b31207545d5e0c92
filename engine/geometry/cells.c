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
 *                   centre there without overlapping, so no small disk is
 *                   there to be read (another large disk's hosts can be: see
 *                   SYMMETRIC below, which reads the I cells next to a host)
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
 *        (density)   SPARSE and SYMMETRIC: as few hosts as a greedy cover
 *                    finds, so a disk shows up few times in another's candidate
 *                    list (the paper's rule); DENSE: every immersed cell of N
 *                    is a host, plus the sparse cover's picks for what they
 *                    leave uncovered;
 *        (symmetry)  H is a union of orbits of the cell's symmetry group
 *                    (D4 for square cells, reflections for rectangles), so the
 *                    lists have the symmetry of the disk.
 *   N, SYMMETRIC    after the cover, N becomes exactly H + 3x3, the cells within
 *                   one cell (Chebyshev) of a host: Eq. (1)'s N (covering) plus
 *                   the interior cells next to a host.  Then "A reads a host of
 *                   B" holds iff a host of A and a host of B are within one cell
 *                   of each other -- symmetric in A and B, and a small disk
 *                   (H = its centre cell, N = its 3x3) is the same form.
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
 * covering when one of them is small, for every rule.  For two large disks the
 * paper argues it without proof; tests/c/test_geometry.c checks it
 * exhaustively over every piece of the continuum of sizes on which this
 * geometry is constant (the breakpoints of D are where an Lmin or Lmax crosses
 * R + rs or R + R0; docs/ENGINE.md): it holds for SYMMETRIC and DENSE and
 * fails in rare cases for SPARSE: the host of B that A should read can sit in
 * A's interior I(A) (for D_A = 2, D_B = 18 at offset (9, 0) it is A's own
 * centre cell; for D_A = D_B = 11 at (7, 7) neither sees the other), and A
 * never reads I(A).  SYMMETRIC reads exactly those interior cells that lie
 * next to its own hosts.
 *
 * Crossings: forward-only scans after a crossing (HDMD_SCAN_FORWARD) are
 * complete iff visibility is symmetric: the crossing that makes the pair
 * visible brings a host of the other into the crossing disk's forward cells
 * (docs/ENGINE.md has the argument).  That holds for SYMMETRIC; for DENSE and
 * SPARSE a crossing of B can make A see B while nobody scans, so they keep
 * full scans after a large disk's crossing.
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
    free(o->dx);
    free(o->dy);
    o->dx = o->dy = NULL;
    o->n = 0;
}

void hdmd_geometry_free(hdmd_geometry *g)
{
    offsets_free(&g->neighbour);
    offsets_free(&g->host);
    offsets_free(&g->interior);
    for (int d = 0; d < 4; d++) {
        offsets_free(&g->forward[d]);
        offsets_free(&g->backward[d]);
    }
}

static const char *const policy_names[3] = { "dense", "sparse", "symmetric" };

const char *hdmd_host_policy_name(hdmd_host_policy p)
{
    return (p >= HDMD_HOSTS_DENSE && p <= HDMD_HOSTS_SYMMETRIC) ? policy_names[p] : "unknown";
}

int hdmd_host_policy_parse(const char *s, hdmd_host_policy *p)
{
    for (int k = 0; k < 3; k++)
        if (!strcmp(s, policy_names[k])) {
            *p = (hdmd_host_policy)k;
            return 0;
        }
    return -1;
}

static const int dir_dx[4] = { 1, -1, 0, 0 };
static const int dir_dy[4] = { 0, 0, 1, -1 };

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
        if (offsets_alloc(&g->forward[d], g->neighbour.n) || offsets_alloc(&g->backward[d], g->neighbour.n)) return -1;
        for (size_t k = 0; k < g->neighbour.n; k++) {
            int m = g->neighbour.dx[k], n = g->neighbour.dy[k];
            if (tab_get(t, m + dir_dx[d], n + dir_dy[d]) != CELL_N) {
                hdmd_offsets *f = &g->forward[d];
                f->dx[f->n] = m;
                f->dy[f->n] = n;
                f->n++;
            }
            if (tab_get(t, m - dir_dx[d], n - dir_dy[d]) != CELL_N) {
                hdmd_offsets *b = &g->backward[d];
                b->dx[b->n] = m;
                b->dy[b->n] = n;
                b->n++;
            }
        }
    }
    return 0;
}

/* One build in progress: the class table over [-K, K]^2 and the hosts. */
typedef struct {
    double R, R0, hx, hy;
    double h, rs; /* shorter cell side, largest small radius      */
    int square, small_possible;
    hdmd_host_policy policy;
    table t;
    unsigned char *covered;   /* 1: an N cell within one cell of a host       */
    unsigned char *candidate; /* 0: not a host candidate, 1: an N cell,
                                  2: an immersed N cell (or no small disk can
                                  exist, so immersion is not asked)            */
    int32_t *hx_, *hy_;       /* the hosts so far (at most nN: cells of N)    */
    size_t nH, nN, nI, uncovered;
} builder;

static size_t at(const table *t, int m, int n) { return (size_t)(n + t->K) * (size_t)t->W + (size_t)(m + t->K); }

static void builder_free(builder *b)
{
    free(b->t.cls);
    free(b->covered);
    free(b->candidate);
    free(b->hx_);
    free(b->hy_);
    b->t.cls = b->covered = b->candidate = NULL;
    b->hx_ = b->hy_ = NULL;
}

/* Make cell (m, n) a host: record it, take it off the candidates, and mark
 * the N cells of its 3x3 block covered. */
static void take_host(builder *b, int m, int n)
{
    const table *t = &b->t;
    b->hx_[b->nH] = m;
    b->hy_[b->nH] = n;
    b->nH++;
    b->candidate[at(t, m, n)] = 0;
    for (int y = -1; y <= 1; y++)
        for (int x = -1; x <= 1; x++) {
            if (tab_get(t, m + x, n + y) != CELL_N) continue;
            unsigned char *cv = &b->covered[at(t, m + x, n + y)];
            if (!*cv) {
                *cv = 1;
                b->uncovered--;
            }
        }
}

/* The orbit of (m, n) under the symmetry group of the cell, deduplicated. */
static int orbit(int m, int n, int square, int *om, int *on)
{
    int cand[8][2] = { { m, n }, { -m, n }, { m, -n }, { -m, -n }, { n, m }, { -n, m }, { n, -m }, { -n, -m } };
    int k = 0;
    for (int c = 0; c < (square ? 8 : 4); c++) {
        int dup = 0;
        for (int e = 0; e < k; e++)
            if (om[e] == cand[c][0] && on[e] == cand[c][1]) dup = 1;
        if (!dup) {
            om[k] = cand[c][0];
            on[k] = cand[c][1];
            k++;
        }
    }
    return k;
}

static int check_args(double R, double R0, double hx, double hy, char *err, size_t errlen)
{
    if (!(R > 0) || !(R0 > 0) || R0 > R || !(hx > 0) || !(hy > 0) || !isfinite(R) || !isfinite(hx) || !isfinite(hy)) {
        snprintf(err, errlen, "geometry: radius %g, smallest radius %g, cells %g x %g are not valid", R, R0, hx, hy);
        return HDMD_EINVAL;
    }
    return HDMD_OK;
}

/* SMALL: the fixed 3x3 block, hosted in the centre cell. */
static int build_small(hdmd_geometry *g)
{
    table t = { 2, 5, calloc(25, 1) };
    g->small = 1;
    if (!t.cls || offsets_alloc(&g->neighbour, 9) || offsets_alloc(&g->host, 1) || offsets_alloc(&g->interior, 0)) {
        free(t.cls);
        return HDMD_ENOMEM;
    }
    for (int n = -1; n <= 1; n++)
        for (int m = -1; m <= 1; m++) {
            t.cls[at(&t, m, n)] = CELL_N;
            g->neighbour.dx[g->neighbour.n] = m;
            g->neighbour.dy[g->neighbour.n] = n;
            g->neighbour.n++;
        }
    g->host.dx[0] = 0;
    g->host.dy[0] = 0;
    g->host.n = 1;
    int rc = build_projections(g, &t) ? HDMD_ENOMEM : HDMD_OK;
    free(t.cls);
    return rc;
}

/* Step 1: classify every cell of a box that surely contains N by Eq. (1).
 * R0i: the interior rule Lmax < R + R0 says no disk CENTRE fits there, but
 * another large disk's HOSTS can; with R0 above half a cell (every disk
 * large) the interior grows into the band where those hosts sit and N can
 * even vanish (D = 6 cells, R0 = 3).  So the interior is computed with R0
 * capped at half a cell, the largest small radius, for which the exhaustive
 * check passes; with small disks present this is Eq. (1). */
static int classify(builder *b, char *err, size_t errlen)
{
    double R0i = b->R0 < b->rs ? b->R0 : b->rs;
    int K = (int)ceil((b->R + b->rs) / b->h) + 4; /* N, one dilation, one extension, a margin */
    if (K > 20000) {
        snprintf(err, errlen, "geometry: radius %g is %g cells: too large", b->R, b->R / b->h);
        return HDMD_EINVAL;
    }
    size_t W = 2 * (size_t)K + 1;
    b->t.K = K;
    b->t.W = (int)W;
    b->t.cls = calloc(W * W, 1);
    b->covered = calloc(W * W, 1);
    b->candidate = calloc(W * W, 1);
    if (!b->t.cls || !b->covered || !b->candidate) return HDMD_ENOMEM;
    for (int n = -K; n <= K; n++)
        for (int m = -K; m <= K; m++) {
            double gx = (abs(m) > 1 ? abs(m) - 1 : 0) * b->hx, gy = (abs(n) > 1 ? abs(n) - 1 : 0) * b->hy;
            double fx = (abs(m) + 1) * b->hx, fy = (abs(n) + 1) * b->hy;
            double lmin = sqrt(gx * gx + gy * gy), lmax = sqrt(fx * fx + fy * fy);
            unsigned char c = CELL_OUT;
            if (lmax < b->R + R0i) c = CELL_I;
            else if (lmin < b->R + b->rs) c = CELL_N;
            b->t.cls[at(&b->t, m, n)] = c;
            b->nN += (c == CELL_N);
            b->nI += (c == CELL_I);
        }
    return HDMD_OK;
}

/* Step 2, rectangular cells (hx != hy): Eq. (1) is tight along the longer
 * side (two D = 9.1 disks ten rows of 1.01 apart touch, yet N reaches five
 * rows and immersed hosts four), so N is dilated by one cell: a superset
 * costs candidates, never collisions. */
static int dilate_rectangular(builder *b)
{
    table *t = &b->t;
    const int K = t->K;
    unsigned char *grow = calloc((size_t)t->W * (size_t)t->W, 1);
    if (!grow) return HDMD_ENOMEM;
    for (int n = -K + 1; n <= K - 1; n++)
        for (int m = -K + 1; m <= K - 1; m++) {
            if (tab_get(t, m, n) != CELL_OUT) continue;
            for (int y = -1; y <= 1; y++)
                for (int x = -1; x <= 1; x++)
                    if (tab_get(t, m + x, n + y) == CELL_N) grow[at(t, m, n)] = 1;
        }
    for (size_t k = 0; k < (size_t)t->W * (size_t)t->W; k++)
        if (grow[k]) {
            t->cls[k] = CELL_N;
            b->nN++;
        }
    free(grow);
    return HDMD_OK;
}

/* Step 3: candidate hosts are the N cells; immersed ones (3x3 block in
 * N u I, or any when no small disk can exist) are preferred. */
static int mark_candidates(builder *b)
{
    const table *t = &b->t;
    const int K = t->K;
    for (int n = -K; n <= K; n++)
        for (int m = -K; m <= K; m++) {
            if (tab_get(t, m, n) != CELL_N) continue;
            int ok = 1;
            for (int y = -1; y <= 1 && ok; y++)
                for (int x = -1; x <= 1 && ok; x++)
                    if (tab_get(t, m + x, n + y) == CELL_OUT) ok = 0;
            b->candidate[at(t, m, n)] = (unsigned char)(1 + (ok || !b->small_possible));
        }
    b->hx_ = malloc((b->nN + 1) * sizeof *b->hx_);
    b->hy_ = malloc((b->nN + 1) * sizeof *b->hy_);
    b->uncovered = b->nN;
    return (b->hx_ && b->hy_) ? HDMD_OK : HDMD_ENOMEM;
}

/* Step 4 (DENSE): every immersed N cell is a host. */
static void take_dense(builder *b)
{
    const int K = b->t.K;
    for (int n = -K; n <= K; n++)
        for (int m = -K; m <= K; m++)
            if (b->candidate[at(&b->t, m, n)] == 2) take_host(b, m, n);
}

/* How many uncovered N cells the orbit of (m, n) would cover; each counted
 * once even if two orbit members share it. */
static long orbit_gain(builder *b, int m, int n)
{
    const table *t = &b->t;
    int om[8], on[8], k = orbit(m, n, b->square, om, on);
    long gain = 0;
    for (int pass = 0; pass < 2; pass++) /* 0: count and mark, 1: undo the marks */
        for (int e = 0; e < k; e++)
            for (int y = -1; y <= 1; y++)
                for (int x = -1; x <= 1; x++) {
                    int cm = om[e] + x, cn = on[e] + y;
                    if (tab_get(t, cm, cn) != CELL_N) continue;
                    unsigned char *cv = &b->covered[at(t, cm, cn)];
                    if (pass == 0 && *cv == 0) {
                        gain++;
                        *cv = 2;
                    } else if (pass == 1 && *cv == 2) *cv = 0;
                }
    return gain;
}

/* Step 5: greedy cover by orbits: take the immersed orbit that covers most
 * uncovered N cells, a non-immersed one only when no immersed orbit helps;
 * ties go to the first in row-major order of the first octant, so the result
 * is deterministic. */
static int greedy_cover(builder *b, char *err, size_t errlen)
{
    const int K = b->t.K;
    while (b->uncovered > 0) {
        int best_m = 0, best_n = 0;
        long best_gain = 0;
        for (int pass = 2; pass >= 1 && best_gain == 0; pass--)
            for (int n = -K; n <= K; n++)
                for (int m = -K; m <= K; m++) {
                    if (b->candidate[at(&b->t, m, n)] != pass) continue;
                    if (m < 0 || n < 0 || (b->square && n > m)) continue; /* orbit representatives */
                    long gain = orbit_gain(b, m, n);
                    if (gain > best_gain) {
                        best_gain = gain;
                        best_m = m;
                        best_n = n;
                    }
                }
        if (best_gain == 0) { /* cannot happen: every N cell covers itself */
            snprintf(err, errlen, "geometry: radius %g: host cover stalled with %zu cells left", b->R, b->uncovered);
            return HDMD_EINVAL;
        }
        int om[8], on[8], k = orbit(best_m, best_n, b->square, om, on);
        for (int e = 0; e < k; e++) take_host(b, om[e], on[e]);
    }
    return HDMD_OK;
}

/* Step 6 (DENSE, SPARSE): immersion by extension: the cells around a
 * non-immersed host join N.  (SYMMETRIC): N becomes exactly the cells within
 * one cell of a host, interior cells next to a host included. */
static void finish_neighbours(builder *b)
{
    table *t = &b->t;
    if (!b->small_possible && b->policy != HDMD_HOSTS_SYMMETRIC) return;
    for (size_t e = 0; e < b->nH; e++)
        for (int y = -1; y <= 1; y++)
            for (int x = -1; x <= 1; x++) {
                int cm = b->hx_[e] + x, cn = b->hy_[e] + y;
                unsigned char c = tab_get(t, cm, cn);
                if (c == CELL_OUT || (c == CELL_I && b->policy == HDMD_HOSTS_SYMMETRIC)) {
                    t->cls[at(t, cm, cn)] = CELL_N;
                    b->nN++;
                    b->nI -= (c == CELL_I);
                }
            }
}

/* Step 7: the offset lists, N and I in row-major order (dy outer, dx inner)
 * so that scans walk memory forward; hosts in the order they were taken. */
static int emit_lists(hdmd_geometry *g, const builder *b)
{
    const table *t = &b->t;
    const int K = t->K;
    if (offsets_alloc(&g->neighbour, b->nN) || offsets_alloc(&g->interior, b->nI) || offsets_alloc(&g->host, b->nH))
        return HDMD_ENOMEM;
    for (int n = -K; n <= K; n++)
        for (int m = -K; m <= K; m++) {
            unsigned char c = tab_get(t, m, n);
            hdmd_offsets *o = c == CELL_N ? &g->neighbour : c == CELL_I ? &g->interior : NULL;
            if (o) {
                o->dx[o->n] = m;
                o->dy[o->n] = n;
                o->n++;
            }
        }
    memcpy(g->host.dx, b->hx_, b->nH * sizeof *b->hx_);
    memcpy(g->host.dy, b->hy_, b->nH * sizeof *b->hy_);
    g->host.n = b->nH;
    return build_projections(g, t) ? HDMD_ENOMEM : HDMD_OK;
}

int hdmd_geometry_build(hdmd_geometry *g, double R, double R0, double hx, double hy, hdmd_host_policy hosts, char *err,
                        size_t errlen)
{
    memset(g, 0, sizeof *g);
    g->radius = R;
    int rc = check_args(R, R0, hx, hy, err, errlen);
    if (rc) return rc;
    builder b;
    memset(&b, 0, sizeof b);
    b.R = R;
    b.R0 = R0;
    b.hx = hx;
    b.hy = hy;
    b.h = hx < hy ? hx : hy;
    b.rs = 0.5 * b.h;
    b.square = (hx == hy);
    b.small_possible = 2.0 * R0 < b.h;
    b.policy = hosts;
    if (2.0 * R < b.h) rc = build_small(g);
    else if (!(rc = classify(&b, err, errlen)) && !(rc = b.square ? HDMD_OK : dilate_rectangular(&b)) &&
             !(rc = mark_candidates(&b))) {
        if (hosts == HDMD_HOSTS_DENSE) take_dense(&b);
        if (!(rc = greedy_cover(&b, err, errlen))) {
            finish_neighbours(&b);
            rc = emit_lists(g, &b);
        }
    }
    builder_free(&b);
    if (rc) {
        hdmd_geometry_free(g);
        if (rc == HDMD_ENOMEM) snprintf(err, errlen, "geometry: out of memory");
    }
    return rc;
}
