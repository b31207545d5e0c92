/* dynamics/sim.c -- building a simulation from a state, resizing disks,
 * reading observables back.  The event loop itself is in events.c;
 * invariants in sim.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "dynamics/sim.h"
#include "memory/bigalloc.h"
#include "dynamics/kernel.h"
#include "hgrid/hgrid.h"

void hdmd_options_default(hdmd_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->method = HDMD_GENERALIZED;
    opt->scale = 1.0;
    opt->cell_factor = 1.0;
    opt->multiplicity = HDMD_MULT_DEDUP;
    opt->root = HDMD_ROOT_STABLE;
    opt->crossing_scan = HDMD_SCAN_AUTO; /* forward with symmetric hosts (complete there) */
    opt->queue = HDMD_QUEUE_CALENDAR;
    opt->hosts = HDMD_HOSTS_SYMMETRIC;
    opt->reset_every = 0;
    opt->observe_pressure = 1;
}

static const char *const method_names[] = { "allpairs", "standard", "generalized", "hgrid" };

const char *hdmd_method_name(hdmd_method m)
{
    return (m >= HDMD_ALLPAIRS && m <= HDMD_HGRID) ? method_names[m] : "unknown";
}

int hdmd_method_parse(const char *str, hdmd_method *m)
{
    for (int k = 0; k < 4; k++)
        if (!strcmp(str, method_names[k])) {
            *m = (hdmd_method)k;
            return 0;
        }
    return -1;
}

static int span_cmp(const void *a, const void *b)
{
    const int32_t *p = a, *q = b;
    return p[0] != q[0] ? (p[0] > q[0]) - (p[0] < q[0]) : (p[1] > q[1]) - (p[1] < q[1]);
}

/* The offsets o as row spans (sim.h hdmd_spans): sorted, then runs of
 * consecutive dx in one row merged.  0, or -1 when out of memory. */
static int spans_of(const hdmd_offsets *o, hdmd_spans *sp)
{
    sp->n = 0;
    sp->v = malloc((3 * o->n + 3) * sizeof *sp->v);
    int32_t *pt = malloc((2 * o->n + 2) * sizeof *pt);
    if (!sp->v || !pt) {
        free(pt);
        return -1;
    }
    for (size_t k = 0; k < o->n; k++) {
        pt[2 * k] = o->dy[k];
        pt[2 * k + 1] = o->dx[k];
    }
    qsort(pt, o->n, 2 * sizeof *pt, span_cmp);
    for (size_t k = 0; k < o->n; k++) {
        int32_t *last = sp->n ? &sp->v[3 * (sp->n - 1)] : NULL;
        if (last && last[0] == pt[2 * k] && last[2] + 1 == pt[2 * k + 1]) {
            last[2]++;
        } else if (!last || last[0] != pt[2 * k] || last[2] < pt[2 * k + 1]) { /* (repeats: none, but harmless) */
            sp->v[3 * sp->n] = pt[2 * k];
            sp->v[3 * sp->n + 1] = sp->v[3 * sp->n + 2] = pt[2 * k + 1];
            sp->n++;
        }
    }
    free(pt);
    return 0;
}

/* Free geometry k of the cache and its spans. */
static void geometry_free(hdmd_sim *s, size_t k)
{
    hdmd_geometry_free(&s->geo[k]);
    for (int q = 0; q < 5; q++) {
        free(s->geo_span[5 * k + q].v);
        s->geo_span[5 * k + q].v = NULL;
        s->geo_span[5 * k + q].n = 0;
    }
}

/* geometry cache: one entry per distinct radius of a large disk */
int32_t hdmd_sim_geometry_for(hdmd_sim *s, double r, char *err, size_t errlen)
{
    if (!s->use_cells || s->opt.method == HDMD_STANDARD) return -1;
    if (2.0 * r < (double)(s->hx < s->hy ? s->hx : s->hy)) return -1;
    /* sizes usually arrive sorted or repeated: look at the last few first */
    for (size_t k = s->ngeo; k-- > 0 && s->ngeo - k <= 4;)
        if (s->geo[k].radius == r) return (int32_t)k;
    for (size_t k = 0; k < s->ngeo; k++)
        if (s->geo[k].radius == r) return (int32_t)k;
    if (s->ngeo == s->capgeo) {
        size_t cap = s->capgeo ? 2 * s->capgeo : 16;
        hdmd_geometry *ng = realloc(s->geo, cap * sizeof *ng);
        if (!ng) {
            snprintf(err, errlen, "out of memory (geometries)");
            return -2;
        }
        s->geo = ng;
        uint8_t *na = realloc(s->geo_alias, cap);
        if (!na) {
            snprintf(err, errlen, "out of memory (geometries)");
            return -2;
        }
        s->geo_alias = na;
        int32_t *ne = realloc(s->geo_ext, 2 * cap * sizeof *ne);
        if (!ne) {
            snprintf(err, errlen, "out of memory (geometries)");
            return -2;
        }
        s->geo_ext = ne;
        hdmd_spans *sp = realloc(s->geo_span, 5 * cap * sizeof *sp);
        if (!sp) {
            snprintf(err, errlen, "out of memory (geometries)");
            return -2;
        }
        s->geo_span = sp;
        s->capgeo = cap;
    }
    hdmd_geometry *g = &s->geo[s->ngeo];
    if (hdmd_geometry_build(g, r, s->R0, (double)s->hx, (double)s->hy, s->opt.hosts, err, errlen)) return -2;
    /* does N reach around the periodic box onto itself? */
    int32_t minx = 0, maxx = 0, miny = 0, maxy = 0;
    for (size_t k = 0; k < g->neighbour.n; k++) {
        if (g->neighbour.dx[k] < minx) minx = g->neighbour.dx[k];
        if (g->neighbour.dx[k] > maxx) maxx = g->neighbour.dx[k];
        if (g->neighbour.dy[k] < miny) miny = g->neighbour.dy[k];
        if (g->neighbour.dy[k] > maxy) maxy = g->neighbour.dy[k];
    }
    s->geo_alias[s->ngeo] = (maxx - minx + 1 > s->ncx) || (maxy - miny + 1 > s->ncy);
    s->geo_ext[2 * s->ngeo] = maxx > -minx ? maxx : -minx;
    s->geo_ext[2 * s->ngeo + 1] = maxy > -miny ? maxy : -miny;
    hdmd_spans *sp = &s->geo_span[5 * s->ngeo];
    memset(sp, 0, 5 * sizeof *sp);
    int bad = spans_of(&g->neighbour, &sp[0]);
    for (int d = 0; d < 4; d++) bad |= spans_of(&g->forward[d], &sp[1 + d]);
    if (bad) {
        geometry_free(s, s->ngeo);
        snprintf(err, errlen, "out of memory (geometries)");
        return -2;
    }
    return (int32_t)s->ngeo++;
}

int hdmd_sim_register(hdmd_sim *s, int32_t i, char *err, size_t errlen)
{
    if (s->hg) { /* hgrid (issue 12): one cell of the disk's level */
        int rc = hdmd_hgrid_register(s, i);
        if (rc == -2) {
            snprintf(err, errlen, "disk %d: radius %.17g is wider than the hierarchical grid's top level holds (%.17g)",
                     (int)s->orig[i], (double)s->b[i].r, s->hg->lev[s->hg->nlev - 1].rb);
            return HDMD_EINVAL;
        }
        if (rc) {
            snprintf(err, errlen, "out of memory (cell registrations)");
            return HDMD_ENOMEM;
        }
        return 0;
    }
    if (!s->use_cells) return 0;
    int32_t g = hdmd_geom_of(s, i);
    if (g < 0) {
        if (hdmd_registry_add_small(&s->reg, i, s->d[i].cy * s->ncx + s->d[i].cx)) {
            snprintf(err, errlen, "out of memory (cell registrations)");
            return HDMD_ENOMEM;
        }
        return 0;
    }
    const hdmd_geometry *ge = &s->geo[g];
    if (!s->hostnode) { /* the first large disk: host blocks and multiplicity stamps */
        s->hostnode = calloc(s->n, sizeof *s->hostnode);
        s->hostcap = calloc(s->n, sizeof *s->hostcap);
        s->stamp = calloc(s->n, sizeof *s->stamp);
        if (!s->hostnode || !s->hostcap || !s->stamp) {
            snprintf(err, errlen, "out of memory (host registrations)");
            return HDMD_ENOMEM;
        }
    }
    if ((size_t)s->hostcap[i] < ge->host.n) {
        int32_t first = hdmd_registry_block(&s->reg, ge->host.n, ~i);
        if (first < 0) {
            snprintf(err, errlen, "out of memory (host registrations)");
            return HDMD_ENOMEM;
        }
        s->hostnode[i] = first;
        s->hostcap[i] = (int32_t)ge->host.n;
    }
    for (size_t k = 0; k < ge->host.n; k++)
        if (hdmd_registry_link_host(&s->reg, s->hostnode[i] + (int32_t)k,
                                    hdmd_wrap_index(s->d[i].cy + ge->host.dy[k], s->ncy) * s->ncx +
                                        hdmd_wrap_index(s->d[i].cx + ge->host.dx[k], s->ncx))) {
            snprintf(err, errlen, "out of memory (cell registrations)");
            return HDMD_ENOMEM;
        }
    return 0;
}

void hdmd_sim_unregister(hdmd_sim *s, int32_t i)
{
    if (s->hg) hdmd_hgrid_unregister(s, i);
    if (!s->use_cells) return;
    int32_t g = hdmd_geom_of(s, i);
    if (g < 0) {
        hdmd_registry_del_small(&s->reg, i, s->d[i].cy * s->ncx + s->d[i].cx);
        return;
    }
    for (size_t k = 0; k < s->geo[g].host.n; k++) hdmd_registry_unlink_host(&s->reg, s->hostnode[i] + (int32_t)k);
}

void hdmd_sim_free(hdmd_sim *s)
{
    if (!s) return;
    free(s->orig);
    free(s->inv);
    hdmd_big_free(s->b);
    hdmd_big_free(s->d);
    free(s->hostnode);
    free(s->hostcap);
    free(s->stamp);
    hdmd_queue_free(&s->q);
    hdmd_growth_free(s);
    if (s->use_cells) hdmd_registry_free(&s->reg);
    for (size_t k = 0; k < s->ngeo; k++) geometry_free(s, k);
    free(s->geo);
    free(s->geo_alias);
    free(s->geo_ext);
    free(s->geo_span);
    if (s->hg) hdmd_hgrid_free(s->hg);
    free(s->hg);
    free(s->dead);
    hdmd_coag_free(s->coag);
    free(s);
}

/* The mean number of registrations other than its own in a live small
 * disk's block (0 without small disks); cell methods only. */
static double block_mean(const hdmd_sim *s)
{
    double sum = 0;
    size_t nsmall = 0;
    for (size_t i = 0; i < s->n; i++) {
        if (s->d[i].geom >= 0 || hdmd_sim_dead(s, (int32_t)i)) continue;
        nsmall++;
        for (int o = 0; o < s->nsb; o++) {
            int32_t cx = hdmd_wrap_index(s->d[i].cx + s->sbx[o], s->ncx),
                    cy = hdmd_wrap_index(s->d[i].cy + s->sby[o], s->ncy);
            int32_t c = cy * s->ncx + cx;
            if (s->reg.crowd) {
                sum += s->reg.crowd[c].n;
                continue;
            }
            const hdmd_cell *cl = &s->reg.cell[c];
            sum += (cl->first >= 0) + (hdmd_cell_second(cl) >= 0);
            for (int32_t k = cl->more; k >= 0; k = s->reg.node[k].next) sum++;
        }
    }
    return nsmall ? sum / (double)nsmall - 1 : 0;
}

/* Whether the small disks' full scans go as a batch (events.c
 * scan_block_batch) or predict each candidate at once: AUTO takes the batch
 * when the blocks hold SMALL_BATCH_MEAN others or more on average, read from
 * the registry whenever the cells are made.  Why: the kernel predicts 4 or 8
 * pairs in the time of one, but gathering first costs what a block of one or
 * two candidates saves (docs/PERFORMANCE-LOG.md, fifth pass: the batch everywhere ran
 * row 4 x1.19 and row 5 x1.31, row 1 x0.90 and row 2 x0.92).  Speed only. */
#define SMALL_BATCH_MEAN 3.5
static void choose_small_scan(hdmd_sim *s)
{
    s->small_batch = s->use_cells &&
        (s->opt.small_scan == HDMD_SMALL_AUTO ? block_mean(s) >= SMALL_BATCH_MEAN
                                              : s->opt.small_scan == HDMD_SMALL_BATCH);
}

void hdmd_sim_set_small_scan(hdmd_sim *s, hdmd_small_scan m)
{
    s->opt.small_scan = m;
    choose_small_scan(s);
}

hdmd_small_scan hdmd_sim_small_scan(const hdmd_sim *s)
{
    if (!s->use_cells) return HDMD_SMALL_AUTO; /* allpairs, hgrid: no blocks to scan */
    return s->small_batch ? HDMD_SMALL_BATCH : HDMD_SMALL_DIRECT;
}

/* The small 3x3 block and its forward projections, as distinct cells of a
 * grid that may have fewer than 3 cells per side. */
static void small_block(hdmd_sim *s)
{
    int nx = s->ncx >= 3 ? 3 : (int)s->ncx, ny = s->ncy >= 3 ? 3 : (int)s->ncy;
    /* ncx == 2: offsets -1 and +1 are one cell; keep {-1, 0} */
    static const int32_t off[3][3] = { { 0, 0, 0 }, { -1, 0, 0 }, { -1, 0, 1 } };
    s->nsb = 0;
    for (int b = 0; b < ny; b++)
        for (int a = 0; a < nx; a++) {
            s->sbx[s->nsb] = off[nx - 1][a];
            s->sby[s->nsb] = off[ny - 1][b];
            s->nsb++;
        }
    for (int d = 0; d < 4; d++) s->nsf[d] = 0;
    if (s->ncx >= 3)
        for (int b = 0; b < ny; b++) {
            s->sfx[0][b] = 1;
            s->sfy[0][b] = off[ny - 1][b];
            s->sfx[1][b] = -1;
            s->sfy[1][b] = off[ny - 1][b];
            s->nsf[0] = s->nsf[1] = ny;
        }
    if (s->ncy >= 3)
        for (int a = 0; a < nx; a++) {
            s->sfx[2][a] = off[nx - 1][a];
            s->sfy[2][a] = 1;
            s->sfx[3][a] = off[nx - 1][a];
            s->sfy[3][a] = -1;
            s->nsf[2] = s->nsf[3] = nx;
        }
    for (int k = 0; k < s->nsb; k++) s->sbo[k] = s->sby[k] * (int32_t)s->ncx + s->sbx[k];
    for (int d = 0; d < 4; d++)
        for (int k = 0; k < s->nsf[d]; k++) s->sfo[d][k] = s->sfy[d][k] * (int32_t)s->ncx + s->sfx[d][k];
}

#define ALLOC(p, k)                                                                                                    \
    do {                                                                                                               \
        (p) = calloc((k) ? (k) : 1, sizeof *(p));                                                                      \
        if (!(p)) goto oom;                                                                                            \
    } while (0)

/* A coordinate wrapped into [0, l). */
static hdmd_real wrapped(hdmd_real v, double l)
{
    hdmd_real x = (hdmd_real)fmod((double)v, l), lr = (hdmd_real)l;
    if (x < 0) x += lr;
    if (x >= lr) x = 0;
    return x;
}

static int create(hdmd_sim **out, const hdmd_state *st, const hdmd_options *opt, const int32_t *order, hdmd_state *take,
                  char *err, size_t errlen);

int hdmd_sim_create(hdmd_sim **out, const hdmd_state *st, const hdmd_options *opt, char *err, size_t errlen)
{
    return create(out, st, opt, NULL, NULL, err, errlen);
}

int hdmd_sim_create_ordered(hdmd_sim **out, const hdmd_state *st, const hdmd_options *opt, const int32_t *order,
                            char *err, size_t errlen)
{
    return create(out, st, opt, order, NULL, err, errlen);
}

int hdmd_sim_create_taking(hdmd_sim **out, hdmd_state *st, const hdmd_options *opt, char *err, size_t errlen)
{
    int rc = create(out, st, opt, NULL, st, err, errlen);
    hdmd_state_free_values(st); /* taken on success; on failure too, as said */
    return rc;
}

int hdmd_sim_finish(hdmd_sim *s, hdmd_state *st, char *err, size_t errlen)
{
    hdmd_queue_free(&s->q);
    if (s->use_cells) hdmd_registry_free(&s->reg);
    if (!st->x && hdmd_state_alloc_values(st, err, errlen)) return HDMD_ENOMEM;
    hdmd_sim_sync(s, st);
    return HDMD_OK;
}

/* take: the state whose values are freed once copied (hdmd_sim_create_taking), or NULL */
static int create(hdmd_sim **out, const hdmd_state *st, const hdmd_options *opt, const int32_t *order, hdmd_state *take,
                  char *err, size_t errlen)
{
    *out = NULL;
    int rc = hdmd_state_validate(st, 0, 0, err, errlen);
    if (rc) return rc;
    if (st->n > (size_t)INT32_MAX / 2) {
        snprintf(err, errlen, "n = %zu disks: more than this engine indexes", st->n);
        return HDMD_EINVAL;
    }
    if (opt->method < HDMD_ALLPAIRS || opt->method > HDMD_HGRID) {
        snprintf(err, errlen, "method = %d is not allpairs, standard, generalized or hgrid", (int)opt->method);
        return HDMD_EINVAL;
    }
    if (!(opt->scale > 0) || !isfinite(opt->scale)) {
        snprintf(err, errlen, "scale = %g must be a positive number", opt->scale);
        return HDMD_EINVAL;
    }
    if (!(opt->cell_factor >= 1) || !isfinite(opt->cell_factor)) {
        snprintf(err, errlen, "cell-factor = %g must be a number >= 1", opt->cell_factor);
        return HDMD_EINVAL;
    }
    if (opt->reset_every < 0) {
        snprintf(err, errlen, "reset-every = %lld must be >= 0", (long long)opt->reset_every);
        return HDMD_EINVAL;
    }
    hdmd_kernel kernel = opt->kernel == HDMD_KERNEL_AUTO ? hdmd_kernel_auto() : opt->kernel;
    if (kernel < HDMD_KERNEL_SCALAR || kernel > HDMD_KERNEL_AVX512 || !((hdmd_kernels_available() >> kernel) & 1)) {
        snprintf(err, errlen, "kernel = %s is not available in this build on this CPU (scalar always is)",
                 hdmd_kernel_name(opt->kernel));
        return HDMD_EINVAL;
    }
    hdmd_sim *s = calloc(1, sizeof *s);
    if (!s) goto oom;
    s->kernel = kernel;
    size_t n = st->n;
    s->n = n;
    s->opt = *opt;
    if (s->opt.crossing_scan == HDMD_SCAN_AUTO) /* forward is complete only with symmetric hosts */
        s->opt.crossing_scan = opt->hosts == HDMD_HOSTS_SYMMETRIC ? HDMD_SCAN_FORWARD : HDMD_SCAN_FULL;
    if (opt->method == HDMD_HGRID && opt->crossing_scan == HDMD_SCAN_AUTO) /* symmetric reach (hgrid.c H4) */
        s->opt.crossing_scan = HDMD_SCAN_FORWARD;
    s->lx = (hdmd_real)st->lx;
    s->ly = (hdmd_real)st->ly;
    s->hlx = s->lx / 2;
    s->hly = s->ly / 2;
    s->origin = st->time;
    s->now = 0;
    s->b = hdmd_big_alloc((n ? n : 1) * sizeof *s->b);
    s->d = hdmd_big_alloc((n ? n : 1) * sizeof *s->d);
    if (!s->b || !s->d) goto oom;
    ALLOC(s->orig, n);
    double rmax = 0, rmin = INFINITY;
    for (size_t i = 0; i < n; i++) {
        if ((double)st->radius[i] > rmax) rmax = (double)st->radius[i];
        if ((double)st->radius[i] < rmin) rmin = (double)st->radius[i];
    }
    s->R0 = n ? rmin : 1;
    { /* flight between clock refreshes (events.c: next_refresh) */
        double lmin = st->lx < st->ly ? st->lx : st->ly;
        s->refresh_len = (hdmd_real)(0.45 * (0.5 * lmin - 2.0 * rmax));
    }
    /* the grid */
    double ncx = 1, ncy = 1;
    if (opt->method == HDMD_STANDARD) {
        double side = opt->cell_factor * 2.0 * rmax;
        ncx = floor(st->lx / side);
        ncy = floor(st->ly / side);
    } else if (opt->method == HDMD_GENERALIZED) {
        ncx = floor(st->lx * opt->scale);
        ncy = floor(st->ly * opt->scale);
    } else if (opt->method == HDMD_HGRID) { /* issue 12: the levels; disks ordered by the finest one's cells */
        int nlev;
        double ratio, cell[HDMD_HGRID_MAXLEV];
        s->hg = calloc(1, sizeof *s->hg);
        if (!s->hg) goto oom;
        if ((rc = hdmd_hgrid_plan(st->lx, st->ly, st->radius, n, opt->hgrid_levels, opt->hgrid_ratio, &nlev, &ratio,
                                  cell, err, errlen)) ||
            (rc = hdmd_hgrid_init(s->hg, st->lx, st->ly, n, nlev, ratio, cell, err, errlen))) {
            free(s->hg);
            s->hg = NULL;
            hdmd_sim_free(s);
            return rc;
        }
        s->hg->want_levels = opt->hgrid_levels;
        s->hg->want_ratio = opt->hgrid_ratio;
        s->opt.hgrid_levels = nlev;
        s->opt.hgrid_ratio = ratio;
        ncx = s->hg->lev[0].ncx;
        ncy = s->hg->lev[0].ncy;
    }
    if (ncx < 1) ncx = 1;
    if (ncy < 1) ncy = 1;
    if (ncx * ncy > 1.0e9) {
        /* named by the command-line flag, as hgrid.c does: the CLI passes this on */
        if (opt->method == HDMD_STANDARD)
            snprintf(err, errlen,
                     "--cell-factor = %g with the largest diameter %g cuts the box into %.0f x %.0f cells: "
                     "more than 1e9",
                     opt->cell_factor, 2.0 * rmax, ncx, ncy);
        else
            snprintf(err, errlen, "--scale = %g cuts the box into %.0f x %.0f cells: more than 1e9", opt->scale, ncx,
                     ncy);
        hdmd_sim_free(s);
        return HDMD_EINVAL;
    }
    /* wrapped positions, and the order of disks by centre cell (a counting
     * sort, stable in the state's order) */
    size_t ncell = (size_t)ncx * (size_t)ncy;
    int32_t *key = malloc((n ? n : 1) * sizeof *key);
    uint32_t *count = calloc(ncell + 1, sizeof *count);
    if (!key || !count) {
        free(key);
        free(count);
        goto oom;
    }
    for (size_t i = 0; i < n; i++) {
        hdmd_real x = wrapped(st->x[i], st->lx), y = wrapped(st->y[i], st->ly);
        long cxi = (long)floor((double)x / (st->lx / ncx)), cyi = (long)floor((double)y / (st->ly / ncy));
        if (cxi >= (long)ncx) cxi = (long)ncx - 1;
        if (cyi >= (long)ncy) cyi = (long)ncy - 1;
        key[i] = (int32_t)((size_t)cyi * (size_t)ncx + (size_t)cxi);
        count[key[i] + 1]++;
    }
    for (size_t c = 0; c < ncell; c++) count[c + 1] += count[c];
    for (size_t i = 0; i < n; i++) {
        size_t k = count[key[i]]++;
        s->orig[k] = (int32_t)i;
    }
    if (order) memcpy(s->orig, order, n * sizeof *s->orig); /* a restored run's order */
    free(key);
    free(count);
    for (size_t k = 0; k < n; k++) {
        size_t i = (size_t)s->orig[k];
        hdmd_body *bk = &s->b[k];
        bk->x = wrapped(st->x[i], st->lx); /* computed twice rather than kept: */
        bk->y = wrapped(st->y[i], st->ly); /* 16 bytes a disk at the peak    */
        bk->vx = st->vx[i];
        bk->vy = st->vy[i];
        bk->ivx = (hdmd_real)1 / bk->vx;
        bk->ivy = (hdmd_real)1 / bk->vy;
        bk->t = 0;
        bk->r = st->radius[i];
        s->d[k].m = st->mass[i];
        s->d[k].cj = -1;
    }
    /* everything below reads the simulation's own copy: st's values can go
     * before the cells and the calendar come (the peak, measured at 2e6) */
    if (take) hdmd_state_free_values(take);
    s->use_cells = opt->method != HDMD_ALLPAIRS && opt->method != HDMD_HGRID; /* hgrid: its own levels (s->hg) */
    s->ncx = (int32_t)ncx;
    s->ncy = (int32_t)ncy;
    s->hx = s->lx / (hdmd_real)s->ncx;
    s->hy = s->ly / (hdmd_real)s->ncy;
    /* with fewer than 3 cells along an axis every disk is small and its block
     * covers that whole axis: crossings along it change nothing */
    s->cross_x = s->use_cells && s->ncx >= 3;
    s->cross_y = s->use_cells && s->ncy >= 3;
    small_block(s);
    if (hdmd_queue_init(&s->q, n, opt->queue, s->orig)) goto oom;
    hdmd_sim_lookahead(s);
    /* crowded cells (registry.h) when the standard method's cells hold many
     * disks each: a speed-only choice, the candidates are the same */
    int crowded = opt->method == HDMD_STANDARD && (double)n > 4.0 * (double)s->ncx * (double)s->ncy;
    if (s->use_cells && hdmd_registry_init(&s->reg, s->ncx, s->ncy, n, crowded)) goto oom;
    for (size_t i = 0; i < n; i++) {
        int32_t cx = (int32_t)floor((double)s->b[i].x / (double)s->hx);
        int32_t cy = (int32_t)floor((double)s->b[i].y / (double)s->hy);
        if (cx >= s->ncx) cx = s->ncx - 1;
        if (cy >= s->ncy) cy = s->ncy - 1;
        s->d[i].cx = cx;
        s->d[i].cy = cy;
        int32_t g = hdmd_sim_geometry_for(s, (double)s->b[i].r, err, errlen);
        if (g < -1) {
            hdmd_sim_free(s);
            return HDMD_ENOMEM;
        }
        s->d[i].geom = g;
        if ((rc = hdmd_sim_register(s, (int32_t)i, err, errlen))) {
            hdmd_sim_free(s);
            return rc;
        }
    }
    s->grow_at = (hdmd_real)INFINITY; /* static unless growth.c says otherwise */
    choose_small_scan(s);
    hdmd_sim_predict_all(s);
    hdmd_queue_tune(&s->q, 0);
    if (opt->grow != 0 && (rc = hdmd_growth_init(s, err, errlen))) {
        hdmd_sim_free(s);
        return rc;
    }
    *out = s;
    return HDMD_OK;
oom:
    hdmd_sim_free(s);
    snprintf(err, errlen, "out of memory for %zu disks", st->n);
    return HDMD_ENOMEM;
}

void hdmd_sim_set_event_limit(hdmd_sim *s, int64_t n) { s->event_limit = n > 0 ? n : 0; }

void hdmd_sim_set_collision_hook(hdmd_sim *s, hdmd_collision_fn fn, void *ctx)
{
    s->hook = fn;
    s->hook_ctx = ctx;
}

/* Rebuild every large disk's geometry (after the smallest radius fell below
 * what the geometries assume; growth: for the radii rg[] at the end of the
 * next interval). */
int hdmd_sim_rebuild_geometries(hdmd_sim *s, const double *rg, char *err, size_t errlen)
{
    for (size_t i = 0; i < s->n; i++)
        if (!hdmd_sim_dead(s, (int32_t)i)) hdmd_sim_unregister(s, (int32_t)i);
    for (size_t k = 0; k < s->ngeo; k++) geometry_free(s, k);
    s->ngeo = 0;
    for (size_t i = 0; i < s->n; i++) {
        if (hdmd_sim_dead(s, (int32_t)i)) continue;
        int32_t g = hdmd_sim_geometry_for(s, rg ? rg[i] : (double)s->b[i].r, err, errlen);
        if (g < -1) return HDMD_ENOMEM;
        s->d[i].geom = g;
        int rc = hdmd_sim_register(s, (int32_t)i, err, errlen);
        if (rc) return rc;
    }
    choose_small_scan(s);
    return 0;
}

/* inv[] is needed only by resizes and merges: built on the first one */
int hdmd_sim_make_inverse(hdmd_sim *s, char *err, size_t errlen)
{
    s->inv = malloc((s->n ? s->n : 1) * sizeof *s->inv);
    if (!s->inv) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    for (size_t k = 0; k < s->n; k++) s->inv[s->orig[k]] = (int32_t)k;
    return 0;
}

/* hgrid (issue 12): new levels for the radii now (a disk outgrew the top
 * level): the plan as asked at creation (the recipe, or --levels /
 * --level-ratio) anchored at the new largest diameter, every disk registered
 * again from its position now.  The caller predicts every disk again. */
static int hgrid_rebuild(hdmd_sim *s, char *err, size_t errlen)
{
    hdmd_real *r = malloc((s->n ? s->n : 1) * sizeof *r);
    hdmd_hgrid *ng = calloc(1, sizeof *ng);
    int nlev, rc;
    double ratio, cell[HDMD_HGRID_MAXLEV];
    if (!r || !ng) {
        free(r);
        free(ng);
        snprintf(err, errlen, "out of memory (hierarchical grid)");
        return HDMD_ENOMEM;
    }
    for (size_t k = 0; k < s->n; k++) r[k] = s->b[k].r;
    rc = hdmd_hgrid_plan((double)s->lx, (double)s->ly, r, s->n, s->hg->want_levels, s->hg->want_ratio, &nlev, &ratio,
                         cell, err, errlen);
    free(r);
    if (!rc) rc = hdmd_hgrid_init(ng, (double)s->lx, (double)s->ly, s->n, nlev, ratio, cell, err, errlen);
    if (rc) {
        free(ng);
        return rc;
    }
    ng->want_levels = s->hg->want_levels;
    ng->want_ratio = s->hg->want_ratio;
    hdmd_hgrid_free(s->hg);
    free(s->hg);
    s->hg = ng;
    s->opt.hgrid_levels = nlev;
    s->opt.hgrid_ratio = ratio;
    for (size_t k = 0; k < s->n; k++)
        if ((rc = hdmd_sim_register(s, (int32_t)k, err, errlen))) return rc;
    return 0;
}

static int resize_one(hdmd_sim *s, size_t i, double r, char *err, size_t errlen)
{
    double half = 0.5 * (double)(s->lx < s->ly ? s->lx : s->ly);
    if (!(r > 0) || !isfinite(r) || 2.0 * r >= half) {
        snprintf(err, errlen, "disk %d: new radius %g must be positive and narrower than half the box", (int)s->orig[i],
                 r);
        return HDMD_EINVAL;
    }
    if (s->opt.method == HDMD_STANDARD && 2.0 * r > (double)(s->hx < s->hy ? s->hx : s->hy)) {
        snprintf(err, errlen,
                 "disk %d: new radius %g is wider than the standard method's cells (%g); "
                 "use the generalized method to grow disks",
                 (int)s->orig[i], r, (double)s->hx);
        return HDMD_EINVAL;
    }
    /* processed as if it had collided: clock to now, counter bumped (every
     * prediction involving it becomes stale), registrations swapped for
     * those of the new size, next event predicted afresh */
    hdmd_sim_advance(s, (int32_t)i, s->now);
    if (s->hg && hdmd_hgrid_level_of(s->hg, r) < 0) { /* hgrid: outgrew the top level */
        double r_old = (double)s->b[i].r;
        for (size_t k = 0; k < s->n; k++) hdmd_sim_unregister(s, (int32_t)k);
        s->b[i].r = (hdmd_real)r;
        s->d[i].cnt++;
        int rc = hgrid_rebuild(s, err, errlen);
        if (rc) return rc;
        int32_t k;
        double ov = hdmd_sim_overlap_of(s, (int32_t)i, &k);
        if (k >= 0 && ov > 1e-9 * (r + (double)s->b[k].r)) { /* refused: back to the old levels */
            snprintf(err, errlen, "disk %d: new radius %.17g would overlap disk %d by %.6g", (int)s->orig[i], r,
                     (int)s->orig[k], ov);
            for (size_t q = 0; q < s->n; q++) hdmd_sim_unregister(s, (int32_t)q);
            s->b[i].r = (hdmd_real)r_old;
            if ((rc = hgrid_rebuild(s, err + strlen(err), 0))) return rc;
            return HDMD_ESTATE;
        }
        double lmin = (double)(s->lx < s->ly ? s->lx : s->ly);
        hdmd_real len = (hdmd_real)(0.45 * (0.5 * lmin - 2.0 * r));
        if (len < s->refresh_len) s->refresh_len = len;
        return 1; /* every disk to be predicted again */
    }
    hdmd_sim_unregister(s, (int32_t)i);
    double r_old = (double)s->b[i].r;
    int32_t g_old = hdmd_geom_of(s, (int32_t)i);
    s->b[i].r = (hdmd_real)r;
    s->d[i].cnt++;
    int32_t g_new = hdmd_sim_geometry_for(s, r, err, errlen);
    if (g_new < -1) return HDMD_ENOMEM;
    s->d[i].geom = g_new;
    int rc = hdmd_sim_register(s, (int32_t)i, err, errlen);
    if (rc) return rc;
    { /* a larger disk shortens the safe flight between clock refreshes */
        double lmin = (double)(s->lx < s->ly ? s->lx : s->ly);
        hdmd_real len = (hdmd_real)(0.45 * (0.5 * lmin - 2.0 * r));
        if (len < s->refresh_len) s->refresh_len = len;
    }
    if (r > r_old) { /* growing: refuse an overlap (relative tolerance 1e-9) */
        int32_t k;
        double ov = hdmd_sim_overlap_of(s, (int32_t)i, &k);
        if (k >= 0 && ov > 1e-9 * (r + (double)s->b[k].r)) { /* k < 0: no neighbour at all */
            snprintf(err, errlen, "disk %d: new radius %.17g would overlap disk %d by %.6g", (int)s->orig[i], r,
                     (int)s->orig[k], ov);
            hdmd_sim_unregister(s, (int32_t)i);
            s->b[i].r = (hdmd_real)r_old;
            s->d[i].geom = g_old;
            if ((rc = hdmd_sim_register(s, (int32_t)i, err + strlen(err), 0))) return rc;
            return HDMD_ESTATE;
        }
    }
    return 0;
}

/* growth (issue 13) owns the radii of a growing simulation */
static int refuse_growing(const hdmd_sim *s, char *err, size_t errlen)
{
    if (!s->growth) return 0;
    snprintf(err, errlen, "set_radius: the simulation grows (grow = %g): its radii follow the growth", s->opt.grow);
    return HDMD_EINVAL;
}

int hdmd_sim_set_radius(hdmd_sim *s, size_t si, double r, char *err, size_t errlen)
{
    if (refuse_growing(s, err, errlen)) return HDMD_EINVAL;
    if (si >= s->n) {
        snprintf(err, errlen, "disk index %zu out of range (n = %zu)", si, s->n);
        return HDMD_EINVAL;
    }
    if (!s->inv && hdmd_sim_make_inverse(s, err, errlen)) return HDMD_ENOMEM;
    size_t i = (size_t)s->inv[si];
    if (r < s->R0) {
        s->R0 = r;
        int rc = resize_one(s, i, r, err, errlen);
        if (rc < 0) return rc;
        if ((rc = hdmd_sim_rebuild_geometries(s, NULL, err, errlen))) return rc;
        hdmd_sim_predict_all(s);
        return 0;
    }
    hdmd_real len0 = s->refresh_len;
    int rc = resize_one(s, i, r, err, errlen);
    if (rc < 0) return rc;
    if (rc > 0) { /* hgrid rebuilt its levels */
        hdmd_sim_predict_all(s);
        return 0;
    }
    hdmd_sim_rescan(s, (int32_t)i);
    if (s->refresh_len != len0) hdmd_sim_reschedule_refreshes(s);
    return 0;
}

int hdmd_sim_set_radii(hdmd_sim *s, const double *r, char *err, size_t errlen)
{
    if (refuse_growing(s, err, errlen)) return HDMD_EINVAL;
    double rmin = INFINITY;
    for (size_t i = 0; i < s->n; i++)
        if (r[i] < rmin) rmin = r[i];
    int shrink = rmin < s->R0;
    for (size_t k = 0; k < s->n; k++) { /* r[] is in state order */
        if (hdmd_sim_dead(s, (int32_t)k)) continue;
        double rk = r[s->orig[k]];
        if ((double)s->b[k].r == rk) continue;
        int rc = resize_one(s, k, rk, err, errlen);
        if (rc < 0) return rc;
    }
    if (shrink) {
        s->R0 = rmin;
        int rc = hdmd_sim_rebuild_geometries(s, NULL, err, errlen);
        if (rc) return rc;
    }
    hdmd_sim_predict_all(s);
    return 0;
}

/* The standard method's grid again, for disks up to diameter dmax (cells of
 * side >= cell_factor * dmax), every live disk registered afresh in the cell
 * of its position now; the caller predicts every disk again.  Used by
 * coagulation (coagulate.c). */
int hdmd_sim_regrid(hdmd_sim *s, double dmax, char *err, size_t errlen)
{
    double side = s->opt.cell_factor * dmax;
    double ncx = floor((double)s->lx / side), ncy = floor((double)s->ly / side);
    return hdmd_sim_regrid_cells(s, ncx < 1 ? 1 : (int32_t)ncx, ncy < 1 ? 1 : (int32_t)ncy, err, errlen);
}

int hdmd_sim_regrid_cells(hdmd_sim *s, int32_t ncx, int32_t ncy, char *err, size_t errlen)
{
    hdmd_registry_free(&s->reg);
    s->ncx = (int32_t)ncx;
    s->ncy = (int32_t)ncy;
    s->hx = s->lx / (hdmd_real)s->ncx;
    s->hy = s->ly / (hdmd_real)s->ncy;
    s->cross_x = s->ncx >= 3;
    s->cross_y = s->ncy >= 3;
    small_block(s);
    size_t live = s->coag ? hdmd_sim_live(s) : s->n;
    int crowded = (double)live > 4.0 * (double)ncx * (double)ncy; /* as at creation: speed only */
    if (hdmd_registry_init(&s->reg, s->ncx, s->ncy, s->n, crowded)) {
        s->use_cells = 0; /* nothing to free twice */
        snprintf(err, errlen, "out of memory rebuilding the grid");
        return HDMD_ENOMEM;
    }
    for (size_t i = 0; i < s->n; i++) {
        if (hdmd_sim_dead(s, (int32_t)i)) { /* in no cell; a cell in the grid for checkpoints */
            s->d[i].cx = s->d[i].cy = 0;
            continue;
        }
        /* the cell of the position now (invariant 4), unwrapped from the
         * record without touching its clock (invariant 1) */
        const hdmd_body *bi = &s->b[i];
        int32_t cxu = (int32_t)floor((double)(bi->x + bi->vx * (s->now - bi->t)) / (double)s->hx);
        int32_t cyu = (int32_t)floor((double)(bi->y + bi->vy * (s->now - bi->t)) / (double)s->hy);
        int32_t cx = hdmd_wrap_index(cxu, s->ncx), cy = hdmd_wrap_index(cyu, s->ncy);
        s->d[i].cx = cx;
        s->d[i].cy = cy;
        s->d[i].kx = (int16_t)((cxu - cx) / s->ncx);
        s->d[i].ky = (int16_t)((cyu - cy) / s->ncy);
        int rc = hdmd_sim_register(s, (int32_t)i, err, errlen);
        if (rc) return rc;
    }
    choose_small_scan(s);
    return 0;
}

/* Row i of st from internal disk k: position now, wrapped into the box. */
void hdmd_sim_sync_one(const hdmd_sim *s, int32_t k, hdmd_state *st, size_t i)
{
    const hdmd_body *bi = &s->b[k];
    double x = (double)(bi->x + bi->vx * (s->now - bi->t));
    double y = (double)(bi->y + bi->vy * (s->now - bi->t));
    x = fmod(x, st->lx);
    if (x < 0) x += st->lx;
    if (x >= st->lx) x = 0;
    y = fmod(y, st->ly);
    if (y < 0) y += st->ly;
    if (y >= st->ly) y = 0;
    st->x[i] = (hdmd_real)x;
    st->y[i] = (hdmd_real)y;
    st->vx[i] = bi->vx;
    st->vy[i] = bi->vy;
    st->radius[i] = s->growth ? bi->r * (1 + s->grow_g * s->now) : bi->r; /* growth.c */
    st->mass[i] = s->d[k].m;
}

void hdmd_sim_sync(const hdmd_sim *s, hdmd_state *st)
{
    if (s->dead) { /* coagulation: the live disks only (coagulate.c) */
        hdmd_coag_sync(s, st);
        return;
    }
    for (size_t k = 0; k < s->n; k++) hdmd_sim_sync_one(s, (int32_t)k, st, (size_t)s->orig[k]);
    st->time = s->origin + (double)s->now;
}

void hdmd_sim_counters(const hdmd_sim *s, hdmd_counters *c) { *c = s->c; }

void hdmd_sim_box(const hdmd_sim *s, double *lx, double *ly)
{
    *lx = (double)s->lx;
    *ly = (double)s->ly;
}

void hdmd_sim_reset_counters(hdmd_sim *s) { memset(&s->c, 0, sizeof s->c); }

double hdmd_sim_time(const hdmd_sim *s) { return s->origin + (double)s->now; }
hdmd_kernel hdmd_sim_kernel(const hdmd_sim *s) { return s->kernel; }
hdmd_crossing_scan hdmd_sim_crossing_scan(const hdmd_sim *s) { return s->opt.crossing_scan; }
size_t hdmd_sim_cells_x(const hdmd_sim *s) { return (size_t)s->ncx; }
size_t hdmd_sim_cells_y(const hdmd_sim *s) { return (size_t)s->ncy; }
int hdmd_sim_hgrid_levels(const hdmd_sim *s) { return s->hg ? s->hg->nlev : 0; }
double hdmd_sim_hgrid_ratio(const hdmd_sim *s) { return s->hg ? s->hg->ratio : 0; }
void hdmd_sim_hgrid_level(const hdmd_sim *s, int k, size_t *nx, size_t *ny, double *cell, size_t *disks)
{
    const hdmd_hlevel *L = &s->hg->lev[k];
    *nx = (size_t)L->ncx;
    *ny = (size_t)L->ncy;
    *cell = L->cell;
    *disks = (size_t)L->count;
}

double hdmd_sim_kinetic_energy(const hdmd_sim *s)
{
    double e = 0;
    for (size_t i = 0; i < s->n; i++)
        if (!hdmd_sim_dead(s, (int32_t)i))
            e += 0.5 * (double)s->d[i].m *
                ((double)s->b[i].vx * (double)s->b[i].vx + (double)s->b[i].vy * (double)s->b[i].vy);
    return e;
}

void hdmd_sim_momentum(const hdmd_sim *s, double p[2])
{
    p[0] = p[1] = 0;
    for (size_t i = 0; i < s->n; i++) {
        if (hdmd_sim_dead(s, (int32_t)i)) continue;
        p[0] += (double)s->d[i].m * (double)s->b[i].vx;
        p[1] += (double)s->d[i].m * (double)s->b[i].vy;
    }
}

/* A scratch state of the current positions (for the independent checks). */
static int scratch_state(const hdmd_sim *s, hdmd_state *st)
{
    char err[64];
    if (hdmd_state_alloc(st, s->n, err, sizeof err)) return -1;
    st->lx = (double)s->lx;
    st->ly = (double)s->ly;
    for (size_t i = 0; i < s->n; i++) st->id[i] = (int64_t)i;
    hdmd_sim_sync(s, st);
    return 0;
}

double hdmd_sim_max_overlap(const hdmd_sim *s, size_t *pi, size_t *pj)
{
    hdmd_state st;
    double worst = NAN;
    if (scratch_state(s, &st)) return NAN;
    if (hdmd_state_max_overlap(&st, &worst, pi, pj)) worst = NAN;
    hdmd_state_free(&st);
    return worst;
}

typedef struct {
    const hdmd_state *st;
    size_t i;
    double best;
} gap_ctx;

static int gap_visit(void *vctx, size_t j)
{
    gap_ctx *c = vctx;
    if (j <= c->i) return 0;
    const hdmd_state *st = c->st;
    double dx = hdmd_wrap_delta((double)st->x[j] - (double)st->x[c->i], st->lx);
    double dy = hdmd_wrap_delta((double)st->y[j] - (double)st->y[c->i], st->ly);
    double ratio = sqrt(dx * dx + dy * dy) / ((double)st->radius[c->i] + (double)st->radius[j]);
    if (ratio < c->best) c->best = ratio;
    return 0;
}

double hdmd_sim_min_gap_ratio(const hdmd_sim *s, double margin)
{
    hdmd_state st;
    if (s->n < 2 || scratch_state(s, &st)) return 1e300;
    double rmax = 0, mean = 0;
    for (size_t i = 0; i < st.n; i++) {
        if ((double)st.radius[i] > rmax) rmax = (double)st.radius[i];
        mean += 2.0 * (double)st.radius[i];
    }
    mean /= (double)st.n;
    char err[64];
    hdmd_grid *g;
    double cell = mean + margin;
    double minside = sqrt(st.lx * st.ly / (double)st.n) * 0.25;
    if (cell < minside) cell = minside;
    if (hdmd_grid_create(&g, st.lx, st.ly, cell, err, sizeof err)) {
        hdmd_state_free(&st);
        return 1e300;
    }
    for (size_t i = 0; i < st.n; i++) hdmd_grid_insert(g, i, (double)st.x[i], (double)st.y[i], (double)st.radius[i]);
    /* a pair not visited is farther apart than r_i + r_j + margin */
    gap_ctx c = { &st, 0, 1.0 + margin / (2.0 * rmax) };
    for (size_t i = 0; i < st.n; i++) {
        c.i = i;
        hdmd_grid_query(g, (double)st.x[i], (double)st.y[i], (double)st.radius[i] + margin, gap_visit, &c);
    }
    hdmd_grid_free(g);
    hdmd_state_free(&st);
    return c.best;
}
