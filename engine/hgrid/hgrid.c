/* hgrid/hgrid.c -- the hierarchical grid (Ogarko & Luding, Comput. Phys.
 * Commun. 183, 2012) adapted to event-driven prediction (issue 12).
 *
 * Levels 0 .. K-1 have nominal cell sides cell[0] < ... < cell[K-1] = the
 * largest diameter; level l's grid has ncx = floor(lx / (cell (1 + 1e-6)))
 * columns (at least 1) of side hx = lx / ncx, rows alike.  rb_l = cell[l] / 2.
 *
 * Invariants (kept here and by the event loop, dynamics/events.c):
 *   H1. Level.  Disk i lives in level[i] = the finest level with
 *       2 r_i <= cell[l], so r_i <= rb_l; it is registered once, in its
 *       centre cell (cx, cy) of that level's grid, in that level's registry,
 *       and in no other cell of any level.  count of a level = its disks.
 *   H2. Cells.  The centre cell of i is kept as in sim.h invariant 4 with the
 *       level's grid: x within [cxu hx, (cxu + 1) hx], cxu = cx + kx ncx;
 *       crossings are tracked per level with the level's own sides (along an
 *       axis with one cell the cell never changes and nothing is tracked).
 *   H3. Reach.  Disks i (level l, cell C) and j (level k, cell C') are
 *       candidates of each other iff V(C, C') = gx^2 + gy^2 <= reach2[l][k],
 *       gx, gy the periodic gaps between the cells' intervals along x, y and
 *       reach = (rb_l + rb_k)(1 + 1e-10) + 64 eps (lx + ly).  The gaps are
 *       computed from the two (level, index) pairs in a canonical order and
 *       reach2 is one number per unordered pair of levels, so V(C, C') and
 *       V(C', C) are the same bits: the relation is exactly symmetric.
 *       Completeness: two disks in contact have centres r_i + r_j <= rb_l +
 *       rb_k apart, and each centre is in its cell (to rounding, which the
 *       reach's margin covers), so V holds at every contact.
 *   H4. Scans.  A full gather (a disk re-predicting: collision, refresh,
 *       stale event, resize) visits, on EVERY level that holds a disk, the
 *       cells with V true; a crossing in direction d visits only the cells
 *       with V true for the new cell and false for the old one (the forward
 *       projection).  Since V is symmetric and changes only when one of the
 *       two disks changes cell, the argument of docs/ENGINE.md ("Crossings of
 *       large disks") applies word for word: when V turns true at a crossing
 *       of i, that crossing's gather holds j; while V stays true every full
 *       gather of either holds the other; at contact V is true.  So the
 *       disk's prediction stays a lower bound of its next event (sim.h 3).
 *   H3'. A level's own reach is its 3 x 3 block (block3) when it has at
 *       least 3 cells a side and reach_ll < (1 - 1e-9) min(hx, hy), which
 *       the cell slack makes the rule: then the gap to a cell one column or
 *       row away is 0 to the bit (the same product on both sides, or L minus
 *       ncx hx across the box: a rounding error far below the reach), and to
 *       any other cell at least a side minus rounding, above the reach.  So
 *       the 3 x 3 block (and the entering column or row after a crossing)
 *       is exactly the set the gaps of H3 select; the search takes it
 *       without computing them.
 *   H5. Each pair once.  Within one level the candidate columns (and rows)
 *       are distinct cells modulo the grid: a range of the grid's width or
 *       more is replaced by all its columns once (a tiny box, where the
 *       reach wraps around onto itself: the aliasing that geo_alias guards
 *       in the generalized method), and the gaps take the nearest periodic
 *       image.  A disk is registered in one cell of one level (H1), so a
 *       gather lists every disk at most once and needs no stamps.
 *
 * The recipe (Krijgsman, Ogarko & Luding, Comput. Part. Mech. 1, 2014):
 * cell sides in geometric progression from the smallest to the largest
 * diameter (cell[l] = 2 r_max rho^(l - K + 1), rho = (r_max / r_min)^(1/K),
 * as MercuryDPM's "exponential" distribution), and the number of levels K
 * that minimises the paper's estimate of the work of one search per disk:
 * the pair checks plus CELL_VISIT_COST times the cell visits, summed over
 * the levels a disk searches (here: all of them), for the state's own radii,
 * each disk's search weighted by its collision rate; and a second ladder
 * with both ends on the extreme diameters.  plan_cost below says what is
 * counted. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hgrid/hgrid.h"
#include "dynamics/sim.h"

#define CELL_SLACK (1.0 + 1e-6) /* cells a hair wider than the diameter: the 3x3 block suffices */
/* A cell visit against a pair check.  Krijgsman et al. and MercuryDPM take
 * 0.2; here pair checks run batched in the vector kernels while a cell visit
 * is a random 8-byte cell, its gap test and a branch, about one pair check:
 * with 0.2 the recipe gave row 5 three levels at 0.19 M coll/CPU-s, with 1
 * one level at 0.42 (docs/ENGINE.md, hgrid). */
#define CELL_VISIT_COST 1.0

static double real_eps(void)
{
    double e = (double)(sizeof(hdmd_real) == sizeof(float) ? FLT_EPSILON : DBL_EPSILON);
    return e > DBL_EPSILON ? e : DBL_EPSILON;
}

static int32_t cells_along(double l, double cell)
{
    double m = floor(l / (cell * CELL_SLACK));
    return m < 1 ? 1 : (m > 1e9 ? 1000000000 : (int32_t)m);
}

/* The ratio of a ladder of K levels from 2 r_min to 2 r_max (both ends):
 * spread^(1/(K-1)), lowered by ulps until the finest side computed by sides()
 * is no narrower than 2 r_min (so the smallest disks are in level 0, and K
 * and this ratio rebuild the same sides: a checkpoint's levels). */
static double both_ends_ratio(int K, double rmin, double rmax)
{
    double rho = pow(rmax / rmin, 1.0 / (K - 1));
    while (2.0 * rmax * pow(rho, (double)(1 - K)) < 2.0 * rmin) rho = nextafter(rho, 0);
    return rho;
}

/* cell sides of K levels with ratio rho, the top one the largest diameter */
static void sides(int K, double rho, double rmax, double *cell)
{
    for (int l = 0; l < K; l++) cell[l] = 2.0 * rmax * pow(rho, (double)(l - (K - 1)));
    cell[K - 1] = 2.0 * rmax;
}

static int level_in(int K, const double *cell, double r)
{
    for (int l = 0; l < K; l++)
        if (2.0 * r <= cell[l]) return l;
    return -1;
}

/* Level-k cells within reach R of a cell of the same grid (aligned): the
 * exact count, gap(m) = (|m| - 1) side for |m| >= 1. */
static double aligned_cells(double hx, double hy, double R)
{
    int mx = (int)(R / hx) + 2, my = (int)(R / hy) + 2, c = 0;
    for (int m = -mx; m <= mx; m++)
        for (int q = -my; q <= my; q++) {
            double gx = abs(m) > 1 ? (abs(m) - 1) * hx : 0, gy = abs(q) > 1 ? (abs(q) - 1) * hy : 0;
            c += gx * gx + gy * gy <= R * R;
        }
    return c;
}

/* The recipe's estimate of one full search per disk, in pair checks: for a
 * disk of level l and every level k that holds disks, the expected level-k
 * cells within reach of its cell (the area of the cell grown by the reach
 * and by one level-k cell, over a level-k cell: the grids are not aligned;
 * the exact count when k = l) times CELL_VISIT_COST, plus the disks they
 * hold (cells x disks per cell). */
static double plan_cost(double lx, double ly, const hdmd_real *radius, size_t n, double rmean, int K,
                        const double *cell)
{
    double cnt[HDMD_HGRID_MAXLEV] = { 0 }, w[HDMD_HGRID_MAXLEV] = { 0 }, hx[HDMD_HGRID_MAXLEV], hy[HDMD_HGRID_MAXLEV],
           nc[HDMD_HGRID_MAXLEV];
    for (int l = 0; l < K; l++) {
        int32_t nx = cells_along(lx, cell[l]), ny = cells_along(ly, cell[l]);
        hx[l] = lx / nx;
        hy[l] = ly / ny;
        nc[l] = (double)nx * (double)ny;
    }
    double wsum = 0;
    for (size_t i = 0; i < n; i++) {
        int l = level_in(K, cell, (double)radius[i]);
        if (l < 0) continue;
        cnt[l] += 1;
        w[l] += (double)radius[i] + rmean; /* searches: one per collision, ~ r_i + <r> */
        wsum += (double)radius[i] + rmean;
    }
    double cost = 0;
    for (int l = 0; l < K; l++) {
        if (!cnt[l]) continue;
        for (int k = 0; k < K; k++) {
            if (!cnt[k]) continue;
            double R = 0.5 * (cell[l] + cell[k]);
            double cells = k == l
                ? aligned_cells(hx[l], hy[l], R)
                : ((hx[l] + hx[k] + 2 * R) * (hy[l] + hy[k] + 2 * R) - (4 - HDMD_PI) * R * R) / (hx[k] * hy[k]);
            if (cells > nc[k]) cells = nc[k];
            cost += w[l] * (CELL_VISIT_COST * cells + cells * cnt[k] / nc[k]);
        }
    }
    return cost / (wsum > 0 ? wsum : 1);
}

int hdmd_hgrid_plan(double lx, double ly, const hdmd_real *radius, size_t n, int levels, double ratio, int *nlev,
                    double *ratio_out, double *cell, char *err, size_t errlen)
{
    double rmin = INFINITY, rmax = 0;
    for (size_t i = 0; i < n; i++) {
        if ((double)radius[i] < rmin) rmin = (double)radius[i];
        if ((double)radius[i] > rmax) rmax = (double)radius[i];
    }
    if (!n) rmin = rmax = 0.5;
    if (levels < 0 || levels > HDMD_HGRID_MAXLEV) {
        snprintf(err, errlen, "--levels = %d must be 1 .. %d", levels, HDMD_HGRID_MAXLEV);
        return HDMD_EINVAL;
    }
    if (ratio != 0 && !(ratio > 1 && isfinite(ratio))) {
        snprintf(err, errlen, "--level-ratio = %g must be a number > 1", ratio);
        return HDMD_EINVAL;
    }
    double spread = rmax / rmin;
    int K = levels;
    double rho = ratio;
    if (K && !rho) rho = K > 1 ? pow(spread, 1.0 / K) : 1.0;
    else if (!K && rho) K = spread > 1 ? (int)ceil(log(spread) / log(rho) - 1e-9) : 1;
    if (K < 1) K = 1;
    if (!levels && !ratio) { /* the recipe */
        K = 1;
        rho = 1;
        if (spread > 1 + 1e-12) {
            double best = INFINITY, rmean = 0;
            for (size_t i = 0; i < n; i++) rmean += (double)radius[i];
            rmean /= (double)n;
            /* two ladders for each K: finest side 2 r_min rho (MercuryDPM's
             * "exponential"), and both ends on the extreme diameters (a
             * bimodal mixture then has no empty levels) */
            for (int k = 1; k <= HDMD_HGRID_AUTOLEV; k++)
                for (int ladder = 0; ladder < (k > 1 ? 2 : 1); ladder++) {
                    double c[HDMD_HGRID_MAXLEV], r = ladder ? both_ends_ratio(k, rmin, rmax) : pow(spread, 1.0 / k);
                    sides(k, r, rmax, c);
                    double w = plan_cost(lx, ly, radius, n, rmean, k, c);
                    if (w < best * (1 - 1e-9)) { /* fewer levels on a tie */
                        best = w;
                        K = k;
                        rho = k > 1 ? r : 1; /* one level: no ratio */
                    }
                }
        }
    }
    if (K > HDMD_HGRID_MAXLEV) {
        snprintf(err, errlen, "--level-ratio = %g needs %d levels for radii %g .. %g: more than %d", ratio, K, rmin,
                 rmax, HDMD_HGRID_MAXLEV);
        return HDMD_EINVAL;
    }
    sides(K, rho, rmax, cell);
    double total = 0;
    for (int l = 0; l < K; l++) total += (double)cells_along(lx, cell[l]) * (double)cells_along(ly, cell[l]);
    if (total > 1e9) {
        snprintf(err, errlen, "--levels = %d with --level-ratio = %g cut the box into %.3g cells: more than 1e9", K,
                 rho, total);
        return HDMD_EINVAL;
    }
    *nlev = K;
    *ratio_out = rho;
    return HDMD_OK;
}

void hdmd_hgrid_free(hdmd_hgrid *g)
{
    if (!g) return;
    if (g->lev)
        for (int l = 0; l < g->nlev; l++) hdmd_registry_free(&g->lev[l].reg);
    free(g->lev);
    free(g->reach2);
    free(g->level);
    free(g->buf);
    free(g->col);
    free(g->row);
    free(g->gx0);
    free(g->gx1);
    free(g->gy0);
    free(g->gy1);
    memset(g, 0, sizeof *g);
}

int hdmd_hgrid_init(hdmd_hgrid *g, double lx, double ly, size_t n, int nlev, double ratio, const double *cell,
                    char *err, size_t errlen)
{
    memset(g, 0, sizeof *g);
    g->nlev = nlev;
    g->ratio = ratio;
    g->lx = lx;
    g->ly = ly;
    g->lev = calloc((size_t)nlev, sizeof *g->lev);
    g->reach2 = malloc((size_t)nlev * (size_t)nlev * sizeof *g->reach2);
    g->level = malloc(n ? n : 1);
    g->cap = 256;
    g->buf = malloc(g->cap * sizeof *g->buf);
    if (!g->lev || !g->reach2 || !g->level || !g->buf) goto oom;
    memset(g->level, HDMD_HGRID_NONE, n ? n : 1);
    int32_t widest = 1;
    for (int l = 0; l < nlev; l++) {
        hdmd_hlevel *L = &g->lev[l];
        L->cell = cell[l];
        L->rb = 0.5 * cell[l];
        L->ncx = cells_along(lx, cell[l]);
        L->ncy = cells_along(ly, cell[l]);
        L->hx = lx / L->ncx;
        L->hy = ly / L->ncy;
        L->hxr = (hdmd_real)lx / (hdmd_real)L->ncx;
        L->hyr = (hdmd_real)ly / (hdmd_real)L->ncy;
        L->cross_x = L->ncx >= 2;
        L->cross_y = L->ncy >= 2;
        if (L->ncx > widest) widest = L->ncx;
        if (L->ncy > widest) widest = L->ncy;
        if (hdmd_registry_init(&L->reg, L->ncx, L->ncy, n, 0)) goto oom;
    }
    double margin = 64.0 * real_eps() * (lx + ly);
    for (int l = 0; l < nlev; l++)
        for (int k = l; k < nlev; k++) {
            double R = (g->lev[l].rb + g->lev[k].rb) * (1 + 1e-10) + margin;
            g->reach2[l * nlev + k] = g->reach2[k * nlev + l] = R * R;
        }
    for (int l = 0; l < nlev; l++) {
        hdmd_hlevel *L = &g->lev[l];
        double side = L->hx < L->hy ? L->hx : L->hy;
        L->block3 = L->ncx >= 3 && L->ncy >= 3 && sqrt(g->reach2[l * nlev + l]) < (1 - 1e-9) * side;
    }
    g->scap = (size_t)widest + 8;
    g->col = malloc(g->scap * sizeof *g->col);
    g->row = malloc(g->scap * sizeof *g->row);
    g->gx0 = malloc(g->scap * sizeof *g->gx0);
    g->gx1 = malloc(g->scap * sizeof *g->gx1);
    g->gy0 = malloc(g->scap * sizeof *g->gy0);
    g->gy1 = malloc(g->scap * sizeof *g->gy1);
    if (!g->col || !g->row || !g->gx0 || !g->gx1 || !g->gy0 || !g->gy1) goto oom;
    return HDMD_OK;
oom:
    hdmd_hgrid_free(g);
    snprintf(err, errlen, "out of memory for the hierarchical grid (%d levels)", nlev);
    return HDMD_ENOMEM;
}

int hdmd_hgrid_level_of(const hdmd_hgrid *g, double r)
{
    for (int l = 0; l < g->nlev; l++)
        if (2.0 * r <= g->lev[l].cell) return l;
    return -1;
}

/* The periodic gap between interval a of level la and interval b of level
 * lb along one axis (side h of each level, box length L), in a canonical
 * order of the two (level, index) pairs, so that either side of a pair
 * computes the same bits (H3). */
static inline double axis_gap(int la, int32_t a, double ha, int lb, int32_t b, double hb, double L)
{
    if (la > lb || (la == lb && a > b)) {
        int tl = la;
        la = lb;
        lb = tl;
        int32_t ti = a;
        a = b;
        b = ti;
        double th = ha;
        ha = hb;
        hb = th;
    }
    const double lo1 = (double)a * ha, hi1 = (double)(a + 1) * ha;
    const double lo2 = (double)b * hb, hi2 = (double)(b + 1) * hb;
    double best = INFINITY;
    for (int m = -1; m <= 1; m++) {
        double sh = (double)m * L;
        double gp = lo2 + sh - hi1, gm = lo1 - (hi2 + sh);
        double gap = gp > gm ? gp : gm;
        if (gap < 0) gap = 0;
        if (gap < best) best = gap;
    }
    (void)la;
    (void)lb;
    return best;
}

/* The distinct level-k intervals (columns or rows) that can be within reach
 * R of interval a of level l, and their gaps to a (g0) and, when a_old >= 0,
 * to a_old (g1).  Returns how many, all with g0 <= R. */
static size_t candidates_1d(hdmd_hgrid *g, int l, int32_t a, int32_t a_old, int k, int y, int32_t *idx, double *g0,
                            double *g1)
{
    const hdmd_hlevel *Ll = &g->lev[l], *Lk = &g->lev[k];
    const double hl = y ? Ll->hy : Ll->hx, hk = y ? Lk->hy : Lk->hx, L = y ? g->ly : g->lx;
    const int32_t nk = y ? Lk->ncy : Lk->ncx;
    const double R = sqrt(g->reach2[l * g->nlev + k]);
    double lo = floor(((double)a * hl - R) / hk) - 1, hi = floor(((double)(a + 1) * hl + R) / hk) + 1;
    int all = hi - lo + 1 >= (double)nk;
    int32_t b0 = all ? 0 : (int32_t)lo, nb = all ? nk : (int32_t)(hi - lo + 1);
    size_t m = 0;
    for (int32_t q = 0; q < nb; q++) {
        int32_t b = all ? q : hdmd_wrap_index(b0 + q, nk);
        double gap = axis_gap(l, a, hl, k, b, hk, L);
        if (gap > R) continue;
        idx[m] = b;
        g0[m] = gap;
        g1[m] = a_old >= 0 ? axis_gap(l, a_old, hl, k, b, hk, L) : gap;
        m++;
    }
    return m;
}

static inline void push(hdmd_hgrid *g, size_t *n, int32_t j)
{
    if (__builtin_expect(*n < g->cap, 1)) {
        g->buf[(*n)++] = j;
        return;
    }
    if (*n == g->cap) {
        size_t cap = 2 * g->cap;
        int32_t *nb = realloc(g->buf, cap * sizeof *nb);
        if (!nb) return; /* out of memory: the candidate is dropped (never at Table 1 sizes) */
        g->buf = nb;
        g->cap = cap;
    }
    g->buf[(*n)++] = j;
}

/* the disks registered in cell c of registry r, i left out */
static inline void push_cell(hdmd_hgrid *g, size_t *n, const hdmd_registry *r, int32_t c, int32_t i)
{
    const hdmd_cell *cl = &r->cell[c];
    if (cl->first >= 0 && cl->first != i) push(g, n, cl->first);
    if (hdmd_cell_second(cl) >= 0 && hdmd_cell_second(cl) != i) push(g, n, hdmd_cell_second(cl));
    for (int32_t nd = cl->more; nd >= 0; nd = r->node[nd].next)
        if (r->node[nd].owner != i) push(g, n, r->node[nd].owner);
}

/* A level's own 3 x 3 block around (a, c), or after a crossing in direction
 * dir the column or row that entered it (H3'). */
static void gather_block3(hdmd_hgrid *g, size_t *n, const hdmd_hlevel *L, int32_t a, int32_t c, int dir, int32_t i)
{
    const int32_t nx = L->ncx, ny = L->ncy;
    const int32_t col[3] = { a == 0 ? nx - 1 : a - 1, a, a + 1 == nx ? 0 : a + 1 };
    const int32_t row[3] = { (c == 0 ? ny - 1 : c - 1) * nx, c * nx, (c + 1 == ny ? 0 : c + 1) * nx };
    if (dir < 0) {
        for (int q = 0; q < 3; q++)
            for (int p = 0; p < 3; p++) push_cell(g, n, &L->reg, row[q] + col[p], i);
    } else if (dir < 2) {
        const int32_t x = col[dir == 0 ? 2 : 0];
        for (int q = 0; q < 3; q++) push_cell(g, n, &L->reg, row[q] + x, i);
    } else {
        const int32_t y = row[dir == 2 ? 2 : 0];
        for (int p = 0; p < 3; p++) push_cell(g, n, &L->reg, y + col[p], i);
    }
}

size_t hdmd_hgrid_gather(hdmd_sim *s, int32_t i, int dir, const int32_t **out)
{
    hdmd_hgrid *g = s->hg;
    const int l = g->level[i];
    const hdmd_hlevel *Ll = &g->lev[l];
    const int32_t a = s->d[i].cx, c = s->d[i].cy;
    /* the old cell, for a crossing's forward projection */
    int32_t a_old = -1, c_old = -1;
    if (dir == 0) a_old = hdmd_wrap_index(a - 1, Ll->ncx);
    else if (dir == 1) a_old = hdmd_wrap_index(a + 1, Ll->ncx);
    else if (dir == 2) c_old = hdmd_wrap_index(c - 1, Ll->ncy);
    else if (dir == 3) c_old = hdmd_wrap_index(c + 1, Ll->ncy);
    const int forward = dir >= 0;
    size_t n = 0;
    for (int k = 0; k < g->nlev; k++) {
        const hdmd_hlevel *Lk = &g->lev[k];
        if (!Lk->count) continue;
        if (k == l && Lk->block3) {
            gather_block3(g, &n, Lk, a, c, dir, i);
            continue;
        }
#ifdef HDMD_MUTANT_HGRID_BOTTOM_UP
        /* a deliberate bug, for tests/test_engine_hgrid.py: the DEM HGrid's
         * bottom-up search (each pair found by its smaller disk only), which
         * breaks sim.h invariant 3 when the larger disk re-predicts */
        if (k < l) continue;
#endif
        const double R2 = g->reach2[l * g->nlev + k];
        size_t ncol = candidates_1d(g, l, a, a_old, k, 0, g->col, g->gx0, g->gx1);
        size_t nrow = candidates_1d(g, l, c, c_old, k, 1, g->row, g->gy0, g->gy1);
        for (size_t q = 0; q < nrow; q++) {
            const double gy = g->gy0[q] * g->gy0[q], gyo = g->gy1[q] * g->gy1[q];
            const int32_t base = g->row[q] * Lk->ncx;
            for (size_t p = 0; p < ncol; p++) {
                if (g->gx0[p] * g->gx0[p] + gy > R2) continue;
                if (forward && g->gx1[p] * g->gx1[p] + gyo <= R2) continue; /* was in reach already */
                push_cell(g, &n, &Lk->reg, base + g->col[p], i);
            }
        }
    }
    *out = g->buf;
    return n;
}

/* The centre cell of position x in a level's grid (half-open cells). */
static inline int32_t cell_of(double x, double h, int32_t nc)
{
    int32_t c = (int32_t)floor(x / h);
    if (c >= nc) c = nc - 1;
    if (c < 0) c = 0;
    return c;
}

int hdmd_hgrid_register(hdmd_sim *s, int32_t i)
{
    hdmd_hgrid *g = s->hg;
    int l = hdmd_hgrid_level_of(g, (double)s->b[i].r);
    if (l < 0) return -2;
    hdmd_hlevel *L = &g->lev[l];
    if (g->level[i] != (uint8_t)l) {
        /* a new level: its cell from the position now, unwrapped from the
         * clock's frame as sim.h invariant 4 has it (cxu = cx + kx ncx holds
         * x + vx (now - t), which may have left [0, lx) since t) */
        const hdmd_body *bi = &s->b[i];
        double x = (double)(bi->x + bi->vx * (s->now - bi->t)), y = (double)(bi->y + bi->vy * (s->now - bi->t));
        double kx = floor(x / g->lx), ky = floor(y / g->ly);
        s->d[i].cx = cell_of(x - kx * g->lx, L->hx, L->ncx);
        s->d[i].cy = cell_of(y - ky * g->ly, L->hy, L->ncy);
        s->d[i].kx = (int16_t)kx;
        s->d[i].ky = (int16_t)ky;
    }
    if (hdmd_registry_add_small(&L->reg, i, s->d[i].cy * L->ncx + s->d[i].cx)) return -1;
    g->level[i] = (uint8_t)l;
    L->count++;
    return 0;
}

void hdmd_hgrid_unregister(hdmd_sim *s, int32_t i)
{
    hdmd_hgrid *g = s->hg;
    int l = g->level[i];
    if (l == HDMD_HGRID_NONE) return;
    hdmd_hlevel *L = &g->lev[l];
    hdmd_registry_del_small(&L->reg, i, s->d[i].cy * L->ncx + s->d[i].cx);
    L->count--;
    /* level[i] stays: register keeps the cell when the level does not change */
}

void hdmd_hgrid_move(hdmd_sim *s, int32_t i, int d)
{
    hdmd_hlevel *L = &s->hg->lev[s->hg->level[i]];
    hdmd_disk *di = &s->d[i];
    const int32_t old = di->cy * L->ncx + di->cx;
    hdmd_cell_step(di, d, L->ncx, L->ncy); /* the unwrapped cell moves by one (H2) */
    hdmd_registry_del_small(&L->reg, i, old);
    if (hdmd_registry_add_small(&L->reg, i, di->cy * L->ncx + di->cx)) s->oom = 1;
}

void hdmd_hgrid_next_crossing(hdmd_sim *s, int32_t i)
{
    const hdmd_hlevel *L = &s->hg->lev[s->hg->level[i]];
    hdmd_disk *di = &s->d[i];
    hdmd_next_crossing_in(di, &s->b[i], di->cx + di->kx * L->ncx, di->cy + di->ky * L->ncy, L->hxr, L->hyr, L->cross_x,
                          L->cross_y, s->now);
}

const char *hdmd_hgrid_check(const hdmd_sim *s, int32_t i, char *msg, size_t len)
{
    const hdmd_hgrid *g = s->hg;
    const hdmd_body *b = &s->b[i];
    const hdmd_disk *d = &s->d[i];
    int l = hdmd_hgrid_level_of(g, (double)b->r);
    if (l < 0 || g->level[i] != (uint8_t)l) {
        snprintf(msg, len, "H1 (level): disk %d of radius %.17g is in level %d, the finest that holds it is %d", i,
                 (double)b->r, (int)g->level[i], l);
        return msg;
    }
    const hdmd_hlevel *L = &g->lev[l];
    if (d->cx < 0 || d->cx >= L->ncx || d->cy < 0 || d->cy >= L->ncy || abs(d->kx) > 2 || abs(d->ky) > 2) {
        snprintf(msg, len, "H2 (cells): disk %d has cell (%d, %d), wraps (%d, %d) in level %d (%d x %d)", i, d->cx,
                 d->cy, d->kx, d->ky, l, L->ncx, L->ncy);
        return msg;
    }
    double x = (double)(b->x + b->vx * (s->now - b->t)), y = (double)(b->y + b->vy * (s->now - b->t));
    double tol = hdmd_cell_tol(s, b);
    double cxu = (double)(d->cx + d->kx * L->ncx), cyu = (double)(d->cy + d->ky * L->ncy);
    if ((L->cross_x && (x < cxu * L->hx - tol || x > (cxu + 1) * L->hx + tol)) ||
        (L->cross_y && (y < cyu * L->hy - tol || y > (cyu + 1) * L->hy + tol))) {
        snprintf(msg, len, "H2 (cells): disk %d at (%.17g, %.17g) now is outside its cell (%g, %g) of level %d", i, x,
                 y, cxu, cyu, l);
        return msg;
    }
    if (!hdmd_registry_holds(&L->reg, i, d->cy * L->ncx + d->cx)) {
        snprintf(msg, len, "H1 (registry): disk %d is not registered in its cell (%d, %d) of level %d", i, d->cx, d->cy,
                 l);
        return msg;
    }
    return NULL;
}
