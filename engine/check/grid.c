/* check/grid.c -- an independent overlap grid.
 *
 * Purpose: answer "which disks are near this point?" with no code shared with
 * the cell methods of geometry/ and registry/, so that it can check them
 * (final overlap check, validation of input states) and serve placement.
 *
 * Invariant: a disk inserted with centre (x, y) and radius r is listed in
 * every cell that its bounding box [x-r, x+r] x [y-r, y+r] touches (periodic
 * images folded in).  Hence if two bounding boxes meet, the disks share at
 * least one cell, and a query over the cells of a square sees every disk whose
 * bounding box meets that square.  A per-query stamp reports each disk once.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "hdmd.h"

struct hdmd_grid {
    double lx, ly, wx, wy; /* box and cell widths                         */
    long ncx, ncy;
    int32_t *head; /* first entry of each cell, -1 if empty       */
    int32_t *next; /* next entry in the same cell                 */
    int32_t *what; /* disk index of each entry                    */
    size_t nent, cap;
    uint32_t *stamp; /* last query that reported each disk          */
    size_t nstamp;
    uint32_t query;
};

double hdmd_wrap_delta(double d, double l)
{
    /* nearest image; the two branches keep |d| <= l/2 for |d| < 1.5 l, and
     * the rint fallback handles anything further away */
    if (d > 0.5 * l) {
        d -= l;
        if (d > 0.5 * l) d -= l * rint(d / l);
    } else if (d < -0.5 * l) {
        d += l;
        if (d < -0.5 * l) d -= l * rint(d / l);
    }
    return d;
}

int hdmd_grid_create(hdmd_grid **out, double lx, double ly, double cell, char *err, size_t errlen)
{
    *out = NULL;
    if (!(lx > 0) || !(ly > 0) || !(cell > 0) || !isfinite(lx) || !isfinite(ly)) {
        snprintf(err, errlen, "grid: box %g x %g with cell %g is not valid", lx, ly, cell);
        return HDMD_EINVAL;
    }
    hdmd_grid *g = calloc(1, sizeof *g);
    if (!g) goto oom;
    double fx = floor(lx / cell), fy = floor(ly / cell);
    /* keep the grid at a sane size whatever the cell asked for */
    if (fx > 8192) fx = 8192;
    if (fy > 8192) fy = 8192;
    g->ncx = fx < 1 ? 1 : (long)fx;
    g->ncy = fy < 1 ? 1 : (long)fy;
    g->lx = lx;
    g->ly = ly;
    g->wx = lx / (double)g->ncx;
    g->wy = ly / (double)g->ncy;
    g->head = malloc(sizeof(int32_t) * (size_t)g->ncx * (size_t)g->ncy);
    if (!g->head) goto oom;
    memset(g->head, 0xff, sizeof(int32_t) * (size_t)g->ncx * (size_t)g->ncy);
    *out = g;
    return HDMD_OK;
oom:
    if (g) free(g->head);
    free(g);
    snprintf(err, errlen, "grid: out of memory");
    return HDMD_ENOMEM;
}

void hdmd_grid_free(hdmd_grid *g)
{
    if (!g) return;
    free(g->head);
    free(g->next);
    free(g->what);
    free(g->stamp);
    free(g);
}

static long grid_mod(long a, long n)
{
    long m = a % n;
    return m < 0 ? m + n : m;
}

/* cell range [i0, i1] along one axis covering [c - r, c + r], or all cells */
static void grid_span(double c, double r, double w, long n, long *i0, long *i1)
{
    double lo = floor((c - r) / w), hi = floor((c + r) / w);
    if (!(hi - lo + 1 < (double)n)) {
        *i0 = 0;
        *i1 = n - 1;
        return;
    }
    *i0 = (long)lo;
    *i1 = (long)hi;
}

int hdmd_grid_insert(hdmd_grid *g, size_t idx, double x, double y, double r)
{
    long ix0, ix1, iy0, iy1;
    grid_span(x, r, g->wx, g->ncx, &ix0, &ix1);
    grid_span(y, r, g->wy, g->ncy, &iy0, &iy1);
    size_t need = g->nent + (size_t)(ix1 - ix0 + 1) * (size_t)(iy1 - iy0 + 1);
    if (need > INT32_MAX) return HDMD_ENOMEM;
    if (need > g->cap) {
        size_t cap = g->cap ? g->cap : 1024;
        while (cap < need) cap *= 2;
        int32_t *nx = realloc(g->next, cap * sizeof *nx);
        if (!nx) return HDMD_ENOMEM;
        g->next = nx;
        int32_t *wh = realloc(g->what, cap * sizeof *wh);
        if (!wh) return HDMD_ENOMEM;
        g->what = wh;
        g->cap = cap;
    }
    if (idx >= g->nstamp) {
        size_t ns = g->nstamp ? g->nstamp : 1024;
        while (ns <= idx) ns *= 2;
        uint32_t *st = realloc(g->stamp, ns * sizeof *st);
        if (!st) return HDMD_ENOMEM;
        memset(st + g->nstamp, 0, (ns - g->nstamp) * sizeof *st);
        g->stamp = st;
        g->nstamp = ns;
    }
    for (long iy = iy0; iy <= iy1; iy++) {
        long cy = grid_mod(iy, g->ncy);
        for (long ix = ix0; ix <= ix1; ix++) {
            long c = cy * g->ncx + grid_mod(ix, g->ncx);
            size_t e = g->nent++;
            g->what[e] = (int32_t)idx;
            g->next[e] = g->head[c];
            g->head[c] = (int32_t)e;
        }
    }
    return HDMD_OK;
}

int hdmd_grid_query(hdmd_grid *g, double x, double y, double reach, int (*fn)(void *ctx, size_t idx), void *ctx)
{
    long ix0, ix1, iy0, iy1;
    grid_span(x, reach, g->wx, g->ncx, &ix0, &ix1);
    grid_span(y, reach, g->wy, g->ncy, &iy0, &iy1);
    if (++g->query == 0) { /* stamp wrapped: clear so old stamps cannot match */
        memset(g->stamp, 0, g->nstamp * sizeof *g->stamp);
        g->query = 1;
    }
    for (long iy = iy0; iy <= iy1; iy++) {
        long cy = grid_mod(iy, g->ncy);
        for (long ix = ix0; ix <= ix1; ix++) {
            long c = cy * g->ncx + grid_mod(ix, g->ncx);
            for (int32_t e = g->head[c]; e >= 0; e = g->next[e]) {
                int32_t k = g->what[e];
                if (g->stamp[k] == g->query) continue;
                g->stamp[k] = g->query;
                if (fn(ctx, (size_t)k)) return 1;
            }
        }
    }
    return 0;
}
