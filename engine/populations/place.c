/* populations/place.c -- random sequential insertion and the generator's
 * own strict overlap check, both on the independent grid of check/grid.c.
 *
 * Invariants:
 *   - a disk is accepted only if, in the precision the state stores
 *     (hdmd_real), its distance to every placed disk j is at least
 *     (r_i + r_j) * (1 + HDMD_POP_GAP): the written file has no overlap and
 *     no exact contact, whatever rounding the reader does;
 *   - disks are placed largest first (ties by index), because a large disk
 *     finds no room once small ones are scattered everywhere;
 *   - positions lie in [0, lx) x [0, ly).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "pop.h"

double hdmd_pop_grid_cell(double lx, double ly, size_t n, const double *r)
{
    /* cells of about a mean diameter keep both the scan of a small disk and
     * the registrations of a large one short; the floor keeps the number of
     * cells near n when the disks are tiny and far apart */
    double mean = 0;
    for (size_t i = 0; i < n; i++) mean += 2.0 * r[i];
    mean = n ? mean / (double)n : 1.0;
    double spacing = 0.5 * sqrt(lx * ly / (double)(n ? n : 1));
    return mean > spacing ? mean : spacing;
}

typedef struct {
    const double *x, *y, *r;
    double lx, ly, cx, cy, cr;
} insert_ctx;

static int insert_hit(void *vc, size_t j)
{
    insert_ctx *c = vc;
    double dx = hdmd_wrap_delta(c->x[j] - c->cx, c->lx);
    double dy = hdmd_wrap_delta(c->y[j] - c->cy, c->ly);
    double s = (c->cr + c->r[j]) * (1.0 + HDMD_POP_GAP);
    return dx * dx + dy * dy < s * s;
}

typedef struct {
    double r;
    size_t i;
} by_size;

static int by_size_desc(const void *a, const void *b)
{
    const by_size *p = a, *q = b;
    if (p->r != q->r) return p->r > q->r ? -1 : 1;
    return (p->i > q->i) - (p->i < q->i);
}

double hdmd_pop_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int hdmd_pop_cmp_double(const void *p, const void *q)
{
    double a = *(const double *)p, b = *(const double *)q;
    return (a > b) - (a < b);
}

int hdmd_pop_insert(double lx, double ly, size_t n, const double *r, hdmd_rng *rng, uint64_t max_per_disk,
                    uint64_t max_total, double *x, double *y, hdmd_pop_insert_stats *stats, char *err, size_t errlen)
{
    double t0 = hdmd_pop_seconds();
    memset(stats, 0, sizeof *stats);
    by_size *order = malloc((n ? n : 1) * sizeof *order);
    if (!order) {
        snprintf(err, errlen, "out of memory for %zu disks", n);
        return HDMD_ENOMEM;
    }
    for (size_t i = 0; i < n; i++) order[i].r = r[i], order[i].i = i;
    qsort(order, n, sizeof *order, by_size_desc);
    hdmd_grid *g;
    int rc = hdmd_grid_create(&g, lx, ly, hdmd_pop_grid_cell(lx, ly, n, r), err, errlen);
    if (rc) {
        free(order);
        return rc;
    }
    insert_ctx c = { x, y, r, lx, ly, 0, 0, 0 };
    for (size_t k = 0; k < n && !rc; k++) {
        size_t i = order[k].i;
        int placed = 0;
        for (uint64_t a = 0; a < max_per_disk && stats->attempts < max_total && !placed; a++) {
            stats->attempts++;
            /* the candidate is rounded to the stored precision first, so the
             * check below is the check of what will be written */
            double px = (double)(hdmd_real)(hdmd_rng_uniform(rng) * lx);
            double py = (double)(hdmd_real)(hdmd_rng_uniform(rng) * ly);
            if (!(px < lx) || !(py < ly)) continue;
            c.cx = px;
            c.cy = py;
            c.cr = r[i];
            if (hdmd_grid_query(g, px, py, r[i] * (1.0 + HDMD_POP_GAP), insert_hit, &c)) continue;
            x[i] = px;
            y[i] = py;
            if (hdmd_grid_insert(g, i, px, py, r[i])) {
                snprintf(err, errlen, "out of memory in the placement grid");
                rc = HDMD_ENOMEM;
                break;
            }
            placed = 1;
            stats->placed++;
        }
        if (!placed && !rc) {
            double a = 0;
            for (size_t q = 0; q < k; q++) a += HDMD_POP_PI * order[q].r * order[q].r;
            snprintf(err, errlen,
                     "random insertion: disk %zu of %zu (diameter %.6g) found no room "
                     "(area fraction placed %.4f, %llu trials in all)",
                     k + 1, n, 2 * r[i], a / (lx * ly), (unsigned long long)stats->attempts);
            rc = 1;
        }
    }
    hdmd_grid_free(g);
    free(order);
    stats->seconds = hdmd_pop_seconds() - t0;
    return rc;
}

typedef struct {
    const hdmd_real *x, *y, *r;
    double lx, ly;
    size_t i;
    double best;
    size_t bi, bj;
} gap_ctx;

static int gap_visit(void *vc, size_t j)
{
    gap_ctx *c = vc;
    if (j <= c->i) return 0;
    double dx = hdmd_wrap_delta((double)c->x[j] - (double)c->x[c->i], c->lx);
    double dy = hdmd_wrap_delta((double)c->y[j] - (double)c->y[c->i], c->ly);
    double g = sqrt(dx * dx + dy * dy) / ((double)c->r[c->i] + (double)c->r[j]) - 1.0;
    if (g < c->best) {
        c->best = g;
        c->bi = c->i;
        c->bj = j;
    }
    return 0;
}

static double wrap_into(double v, double l)
{
    double w = fmod(v, l);
    if (w < 0) w += l;
    return w < l ? w : 0.0;
}

int hdmd_pop_min_gap(double lx, double ly, size_t n, const hdmd_real *x, const hdmd_real *y, const hdmd_real *r,
                     double *gap, size_t *wi, size_t *wj)
{
    char err[160];
    *gap = 1e300;
    *wi = *wj = 0;
    if (n < 2) return HDMD_OK;
    double *rd = malloc(n * sizeof *rd);
    if (!rd) return HDMD_ENOMEM;
    double rmax = 0;
    for (size_t i = 0; i < n; i++) {
        rd[i] = (double)r[i];
        if (rd[i] > rmax) rmax = rd[i];
    }
    hdmd_grid *g;
    int rc = hdmd_grid_create(&g, lx, ly, hdmd_pop_grid_cell(lx, ly, n, rd), err, sizeof err);
    for (size_t i = 0; !rc && i < n; i++)
        rc = hdmd_grid_insert(g, i, wrap_into((double)x[i], lx), wrap_into((double)y[i], ly), rd[i]);
    /* a reach of 1 % beyond contact sees every pair closer than that */
    gap_ctx c = { x, y, r, lx, ly, 0, 1e300, 0, 0 };
    for (size_t i = 0; !rc && i < n; i++) {
        c.i = i;
        hdmd_grid_query(g, wrap_into((double)x[i], lx), wrap_into((double)y[i], ly), rd[i] + 0.01 * (rd[i] + rmax),
                        gap_visit, &c);
    }
    if (!rc) {
        *gap = c.best;
        *wi = c.bi;
        *wj = c.bj;
    }
    hdmd_grid_free(g);
    free(rd);
    return rc;
}
