/* dynamics/checkpoint.c -- saving a simulation and continuing it bit for bit.
 *
 * What is saved is what the event loop reads (sim.h): every disk's body
 * (x, y, vx, vy, t, r, ivx, ivy: its lazy clock included) and event record
 * (ct, xt, rt, m, cj, ccnt, cnt, cx, cy, kx, ky, xd), the internal order
 * orig[], the options, origin and now, refresh_len, R0, the counters and the
 * loop's own counters, and the calendar as it is (below; the list links it
 * holds back as made, queue.h "pending").  Not saved,
 * because it is rebuilt from the above: geom (from r), the registry (from
 * cx, cy and the geometry; the order of a cell's registrations only changes
 * the order of a scan, whose result is a minimum by (t, key)), the
 * multiplicity stamps (a stamp is only compared within one scan).
 *
 * Why the calendar is saved verbatim and not rebuilt by filing every
 * disk's event again (events.c schedule, a pure function of ct, cj, rt, xt):
 * two disks i and j can hold events of the same pair at the same time, one
 * of them stale (j's clock was refreshed, and j predicted i again at the
 * same t).  Both have the same (t, key), so which is popped first depends
 * on the heap's history; popping the stale one first costs one more event
 * and a rescan.  The collisions are the same either way, but the counters
 * are not: a rebuilt calendar gave 26672 events where the run never cut
 * gave 26676 (tests/test_checkpoint.py, allpairs on one huge disk, where
 * refreshes are frequent).  Saving the heap order, the lists and the
 * bucket state keeps even those ties.  The bucket width itself never
 * changes the order (queue.h: by (t, key)); the test compares calendar and
 * heap too.
 *
 * A growing run (growth.c) adds its growth block after the disks: the
 * radii at the start, the step's window, grow_at, grow_g and the radii the
 * geometries are built for; restore re-attaches it (grid, geometries, R0)
 * before its checks.  A static run's section is unchanged.
 * A coagulating simulation appends its own part (dynamics/coagulate.c, C5);
 * a coagulating standard run restores the grid it had rebuilt to.
 *
 * Invariant: restore(save(s)) processes the same events in the same order
 * with the same bits as s would have, and its counters continue s's.
 *
 * The section is raw bytes of this build, field by field (no struct
 * padding); io/checkpoint.c guards the precision and byte order. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "dynamics/sim.h"
#include "hgrid/hgrid.h"
#include "dynamics/kernel.h"

#define SIM_TAG 0x48444d4453494d31ULL /* "HDMDSIM1" */
#define PUT(x) hdmd_buf_put(out, &(x), sizeof(x))
#define GET(x) hdmd_buf_get(in, &(x), sizeof(x))

void hdmd_sim_options(const hdmd_sim *s, hdmd_options *opt) { *opt = s->opt; }

/* A restored simulation runs the kernel its resumer asks for (the kernel is
 * not saved: every kernel gives the same bits, tests/test_engine_kernels.py). */
int hdmd_sim_set_kernel(hdmd_sim *s, hdmd_kernel k, char *err, size_t errlen)
{
    hdmd_kernel kernel = k == HDMD_KERNEL_AUTO ? hdmd_kernel_auto() : k;
    if (kernel < HDMD_KERNEL_SCALAR || kernel > HDMD_KERNEL_AVX512 || !((hdmd_kernels_available() >> kernel) & 1)) {
        snprintf(err, errlen, "kernel = %s is not available in this build on this CPU (scalar always is)",
                 hdmd_kernel_name(k));
        return HDMD_EINVAL;
    }
    s->kernel = kernel;
    s->opt.kernel = k;
    return HDMD_OK;
}

static void put_options(hdmd_buf *out, const hdmd_options *o)
{
    int32_t e[6] = { (int32_t)o->method,        (int32_t)o->multiplicity, (int32_t)o->root,
                     (int32_t)o->crossing_scan, (int32_t)o->queue,        (int32_t)o->hosts };
    hdmd_buf_put(out, e, sizeof e);
    PUT(o->scale);
    PUT(o->cell_factor);
    PUT(o->reset_every);
    PUT(o->observe_pressure);
}

static void get_options(hdmd_buf *in, hdmd_options *o)
{
    int32_t e[6];
    hdmd_buf_get(in, e, sizeof e);
    hdmd_options_default(o);
    o->method = (hdmd_method)e[0];
    o->multiplicity = (hdmd_multiplicity)e[1];
    o->root = (hdmd_root)e[2];
    o->crossing_scan = (hdmd_crossing_scan)e[3];
    o->queue = (hdmd_queue_kind)e[4];
    o->hosts = (hdmd_host_policy)e[5];
    GET(o->scale);
    GET(o->cell_factor);
    GET(o->reset_every);
    GET(o->observe_pressure);
}

/* The calendar, verbatim (see the top of the file). */
static void put_queue(hdmd_buf *out, const hdmd_queue *q)
{
    int32_t kind = (int32_t)q->kind;
    uint64_t m = q->m, nb = q->nb, nlist = q->nlist, nover = q->nover_finite;
    PUT(kind);
    PUT(m);
    PUT(nb);
    PUT(q->w);
    PUT(q->iw);
    PUT(q->cur);
    PUT(q->year_end);
    PUT(nlist);
    PUT(nover);
    PUT(q->since_tune);
    PUT(q->tune_t0);
    for (size_t k = 0; k < q->m; k++) {
        PUT(q->e[k].t);
        PUT(q->e[k].id);
        PUT(q->e[k].partner);
    }
    /* the links held back as made (queue.h "pending"): a checkpoint holds the
     * lists of a run that never deferred, whichever engine reads it (only the
     * stale next of a disk in the current bucket, read by nothing, may differ) */
    for (size_t k = 0; k < q->n; k++) {
        const hdmd_qnode nd = q->npend ? hdmd_queue_settled_node(q, (int32_t)k) : q->nd[k];
        PUT(nd.t);
        PUT(nd.partner);
        PUT(nd.next);
        PUT(nd.prev);
        PUT(nd.where);
    }
    if (q->kind == HDMD_QUEUE_HEAP4) return;
    if (!q->npend) {
        hdmd_buf_put(out, q->head, (q->nb + 1) * sizeof *q->head);
        return;
    }
    for (size_t slot = 0; slot <= q->nb; slot++) {
        int32_t h = hdmd_queue_settled_head(q, slot);
        PUT(h);
    }
}

/* Read the calendar into q (made by hdmd_queue_init for the same n and
 * kind) and check that it is one (hdmd_queue_broken: every disk held once,
 * each event in its bucket, the counts, the width and the current bucket).
 * Returns 0 or -1 (message in err). */
static int get_queue(hdmd_buf *in, hdmd_queue *q, char *err, size_t errlen)
{
    int32_t kind = 0;
    uint64_t m = 0, nb = 0, nlist = 0, nover = 0;
    GET(kind);
    GET(m);
    GET(nb);
    if (in->bad || kind != (int32_t)q->kind || nb != q->nb || m > q->n + 1) {
        snprintf(err, errlen,
                 "checkpoint: calendar of kind %d, %llu buckets, %llu in the heap does not fit "
                 "this run (kind %d, %zu buckets, n = %zu)",
                 (int)kind, (unsigned long long)nb, (unsigned long long)m, (int)q->kind, q->nb, q->n);
        return -1;
    }
    GET(q->w);
    GET(q->iw);
    GET(q->cur);
    GET(q->year_end);
    GET(nlist);
    GET(nover);
    GET(q->since_tune);
    GET(q->tune_t0);
    q->nlist = (size_t)nlist;
    q->nover_finite = (size_t)nover;
    q->npend = 0; /* what the run had held back was saved as linked (put_queue) */
    if (q->ecap < m) {
        hdmd_qentry *ne = realloc(q->e, (size_t)m * sizeof *ne);
        if (!ne) {
            snprintf(err, errlen, "checkpoint: out of memory for the calendar");
            return -1;
        }
        q->e = ne;
        q->ecap = (size_t)m;
    }
    q->m = (size_t)m;
    for (size_t k = 0; k < q->m; k++) {
        GET(q->e[k].t);
        GET(q->e[k].id);
        GET(q->e[k].partner);
    }
    for (size_t k = 0; k < q->n; k++) {
        hdmd_qnode *nd = &q->nd[k];
        GET(nd->t);
        GET(nd->partner);
        GET(nd->next);
        GET(nd->prev);
        GET(nd->where);
    }
    if (q->kind != HDMD_QUEUE_HEAP4) hdmd_buf_get(in, q->head, (q->nb + 1) * sizeof *q->head);
    if (in->bad) {
        snprintf(err, errlen, "checkpoint: the calendar is truncated");
        return -1;
    }
    /* what hdmd_queue_restored reads and writes first: the current bucket's
     * disks and partners in range; then every invariant of queue.h, by the
     * calendar's own checker (the debug build's too) */
    for (size_t k = 0; k < q->m; k++)
        if (q->e[k].id < 0 || (size_t)q->e[k].id >= q->n || q->e[k].partner < -2 || q->e[k].partner >= (int32_t)q->n) {
            snprintf(err, errlen, "checkpoint: the calendar is inconsistent (entry %zu: disk %d, partner %d)", k,
                     (int)q->e[k].id, (int)q->e[k].partner);
            return -1;
        }
    hdmd_queue_restored(q); /* a heap written by an older engine becomes this one's sorted run */
    char why[256];
    if (hdmd_queue_broken(q, why, sizeof why)) {
        snprintf(err, errlen, "checkpoint: the calendar is inconsistent: %s", why);
        return -1;
    }
    return 0;
}

void hdmd_counters_put(hdmd_buf *out, const hdmd_counters *c)
{
    PUT(c->collisions);
    PUT(c->cell_crossings);
    PUT(c->events);
    PUT(c->pair_checks);
    PUT(c->resets);
    PUT(c->refreshes);
    PUT(c->late_collisions);
    PUT(c->late_max);
    PUT(c->virial);
    PUT(c->sim_time);
}

int hdmd_counters_get(hdmd_buf *in, hdmd_counters *c)
{
    /* the phases' times are not saved: a restored run times its own */
    memset(c->phase_ticks, 0, sizeof c->phase_ticks);
    memset(c->phase_runs, 0, sizeof c->phase_runs);
    GET(c->collisions);
    GET(c->cell_crossings);
    GET(c->events);
    GET(c->pair_checks);
    GET(c->resets);
    GET(c->refreshes);
    GET(c->late_collisions);
    GET(c->late_max);
    GET(c->virial);
    GET(c->sim_time);
    /* counts never go below 0 and sums of |dp| and of time never below 0 or
     * past finite (a NaN made the summary's pressure null; make fuzz) */
    const int64_t k[] = { c->collisions, c->cell_crossings, c->events,         c->pair_checks,
                          c->resets,     c->refreshes,      c->late_collisions };
    for (size_t q = 0; q < sizeof k / sizeof k[0]; q++)
        if (k[q] < 0) return -1;
    const double v[] = { c->late_max, c->virial, c->sim_time };
    for (size_t q = 0; q < sizeof v / sizeof v[0]; q++)
        if (!(v[q] >= 0 && isfinite(v[q]))) return -1;
    return 0;
}

int hdmd_sim_save(const hdmd_sim *s, hdmd_buf *out)
{
    uint64_t tag = SIM_TAG, n = s->n;
    PUT(tag);
    PUT(n);
    put_options(out, &s->opt);
    if (s->hg) { /* hgrid (issue 12): the levels as built, so that a restore builds the same cells */
        int32_t nlev = s->hg->nlev;
        PUT(nlev);
        PUT(s->hg->ratio);
        for (int l = 0; l < nlev; l++) PUT(s->hg->lev[l].cell);
    }
    PUT(s->lx);
    PUT(s->ly);
    PUT(s->ncx);
    PUT(s->ncy);
    PUT(s->refresh_len);
    PUT(s->R0);
    PUT(s->origin);
    PUT(s->now);
    PUT(s->last_time);
    PUT(s->since_reset);
    PUT(s->same_time_events);
    PUT(s->events_since_collision);
    hdmd_counters_put(out, &s->c);
    hdmd_buf_put(out, s->orig, s->n * sizeof *s->orig);
    for (size_t k = 0; k < s->n; k++) {
        const hdmd_body *b = &s->b[k];
        PUT(b->x);
        PUT(b->y);
        PUT(b->vx);
        PUT(b->vy);
        PUT(b->t);
        PUT(b->r);
        PUT(b->ivx);
        PUT(b->ivy);
    }
    for (size_t k = 0; k < s->n; k++) {
        const hdmd_disk *d = &s->d[k];
        PUT(d->ct);
        PUT(d->xt);
        PUT(d->rt);
        PUT(d->m);
        PUT(d->cj);
        PUT(d->ccnt);
        PUT(d->cnt);
        PUT(d->cx);
        PUT(d->cy);
        PUT(d->kx);
        PUT(d->ky);
        PUT(d->xd);
    }
    hdmd_growth_save(s, out); /* growth (issue 13): nothing for a static run */
    put_queue(out, &s->q);
    if (s->coag) hdmd_coag_save(s, out); /* coagulation: after everything else, so static sections keep their bytes */
    return out->bad ? HDMD_ENOMEM : HDMD_OK;
}

#define BAD(...)                                                                                                       \
    do {                                                                                                               \
        snprintf(err, errlen, __VA_ARGS__);                                                                            \
        rc = HDMD_EFORMAT;                                                                                             \
        goto fail;                                                                                                     \
    } while (0)

int hdmd_sim_restore(hdmd_sim **out, hdmd_buf *in, size_t n_expected, char *err, size_t errlen)
{
    *out = NULL;
    int rc = HDMD_OK;
    uint64_t tag = 0, n64 = 0;
    hdmd_options opt;
    hdmd_real lx = 0, ly = 0, refresh_len = 0, now = 0, last_time = 0;
    int32_t ncx = 0, ncy = 0;
    double R0 = 0, origin = 0;
    int64_t since_reset = 0, same_time = 0, lonely = 0;
    hdmd_counters c;
    int32_t *orig = NULL;
    hdmd_body *b = NULL;
    hdmd_disk *d = NULL;
    hdmd_state st;
    memset(&st, 0, sizeof st);
    hdmd_sim *s = NULL;
    struct hdmd_growth *growth = NULL; /* growth (issue 13) */
    hdmd_real grow_at = 0, grow_g = 0;
    GET(tag);
    GET(n64);
    if (in->bad || tag != SIM_TAG) BAD("checkpoint: the simulation section is missing its tag");
    if (n64 > (uint64_t)INT32_MAX / 2 || n64 * (29 + 12 * sizeof(hdmd_real)) > (uint64_t)(in->len - in->pos))
        BAD("checkpoint: the simulation section announces n = %llu disks but holds %zu bytes", (unsigned long long)n64,
            in->len - in->pos);
    size_t n = (size_t)n64;
    if (n != n_expected) BAD("checkpoint: the simulation section has n = %zu disks, the file %zu", n, n_expected);
    get_options(in, &opt);
    int32_t hg_nlev = 0;
    double hg_ratio = 0, hg_cell[HDMD_HGRID_MAXLEV];
    if (opt.method == HDMD_HGRID) {
        GET(hg_nlev);
        GET(hg_ratio);
        if (in->bad || hg_nlev < 1 || hg_nlev > HDMD_HGRID_MAXLEV || !(hg_ratio >= 1))
            BAD("checkpoint: hgrid levels = %d, ratio = %g are not a hierarchical grid", (int)hg_nlev, hg_ratio);
        for (int l = 0; l < hg_nlev; l++) GET(hg_cell[l]);
        opt.hgrid_levels = hg_nlev;
        opt.hgrid_ratio = hg_ratio > 1 ? hg_ratio : 0; /* 1: one level, or all alike */
    }
    GET(lx);
    GET(ly);
    GET(ncx);
    GET(ncy);
    GET(refresh_len);
    GET(R0);
    GET(origin);
    GET(now);
    GET(last_time);
    GET(since_reset);
    GET(same_time);
    GET(lonely);
    if (hdmd_counters_get(in, &c) && !in->bad)
        BAD("checkpoint: the simulation's counters are not valid (collisions %lld, events %lld, virial %g, "
            "time %g)",
            (long long)c.collisions, (long long)c.events, c.virial, c.sim_time);
    orig = malloc((n ? n : 1) * sizeof *orig);
    b = malloc((n ? n : 1) * sizeof *b);
    d = calloc(n ? n : 1, sizeof *d);
    if (!orig || !b || !d) {
        snprintf(err, errlen, "checkpoint: out of memory for %zu disks", n);
        rc = HDMD_ENOMEM;
        goto fail;
    }
    hdmd_buf_get(in, orig, n * sizeof *orig);
    for (size_t k = 0; k < n; k++) {
        hdmd_body *p = &b[k];
        GET(p->x);
        GET(p->y);
        GET(p->vx);
        GET(p->vy);
        GET(p->t);
        GET(p->r);
        GET(p->ivx);
        GET(p->ivy);
    }
    for (size_t k = 0; k < n; k++) {
        hdmd_disk *q = &d[k];
        GET(q->ct);
        GET(q->xt);
        GET(q->rt);
        GET(q->m);
        GET(q->cj);
        GET(q->ccnt);
        GET(q->cnt);
        GET(q->cx);
        GET(q->cy);
        GET(q->kx);
        GET(q->ky);
        GET(q->xd);
    }
    if (!in->bad && (rc = hdmd_growth_load(in, n, &growth, &grow_at, &grow_g, err, errlen))) goto fail;
    if (in->bad) BAD("checkpoint: the simulation section is truncated (n = %zu)", n);
    /* what the event loop indexes with must be in range (the checksum
     * catches accidents; this catches a forged or foreign file) */
    if (!(isfinite((double)now) && isfinite(origin) && refresh_len > 0 && R0 > 0))
        BAD("checkpoint: now = %g, origin = %g, refresh_len = %g, R0 = %g are not a valid clock", (double)now, origin,
            (double)refresh_len, R0);
    {
        uint8_t *seen = calloc(n ? n : 1, 1);
        if (!seen) {
            snprintf(err, errlen, "checkpoint: out of memory");
            rc = HDMD_ENOMEM;
            goto fail;
        }
        for (size_t k = 0; k < n; k++) {
            if (orig[k] < 0 || (size_t)orig[k] >= n || seen[orig[k]]) {
                free(seen);
                BAD("checkpoint: orig[%zu] = %d is not a permutation of 0..n-1", k, (int)orig[k]);
            }
            seen[orig[k]] = 1;
        }
        free(seen);
    }
    for (size_t k = 0; k < n; k++) {
        const hdmd_disk *q = &d[k];
        if (q->cj < -1 || q->cj >= (int32_t)n || q->cj == (int32_t)k)
            BAD("checkpoint: disk %d: partner cj = %d out of range", (int)orig[k], (int)q->cj);
        if (q->cj == -1 && q->ct < (hdmd_real)INFINITY)
            BAD("checkpoint: disk %d: collision time %g without a partner", (int)orig[k], (double)q->ct);
        if (q->xd > 3) BAD("checkpoint: disk %d: crossing direction xd = %d (0..3)", (int)orig[k], (int)q->xd);
        if (opt.method != HDMD_ALLPAIRS && opt.method != HDMD_HGRID &&
            (q->cx < 0 || q->cx >= ncx || q->cy < 0 || q->cy >= ncy))
            BAD("checkpoint: disk %d: cell (%d, %d) outside the %d x %d grid", (int)orig[k], (int)q->cx, (int)q->cy,
                (int)ncx, (int)ncy);
    }
    /* a state in state order, from which the simulation is built as at
     * creation (same grid, same geometries, the saved disk order) */
    if ((rc = hdmd_state_alloc(&st, n, err, errlen))) goto fail;
    st.lx = (double)lx;
    st.ly = (double)ly;
    st.time = origin;
    for (size_t k = 0; k < n; k++) {
        size_t i = (size_t)orig[k];
        st.id[i] = (int64_t)i;
        st.x[i] = b[k].x;
        st.y[i] = b[k].y;
        st.vx[i] = b[k].vx;
        st.vy[i] = b[k].vy;
        st.radius[i] = b[k].r;
        st.mass[i] = d[k].m;
    }
    if ((rc = hdmd_sim_create_ordered(&s, &st, &opt, orig, err, errlen))) goto fail;
    if (growth) { /* its grid or geometries and R0, before the checks below */
        rc = hdmd_growth_attach(s, growth, grow_at, grow_g, ncx, ncy, R0, err, errlen);
        growth = NULL; /* s owns it */
        if (rc) goto fail;
    }
    /* a coagulating standard run may have rebuilt its grid (coagulate.c): the saved grid */
    if ((s->ncx != ncx || s->ncy != ncy) && opt.method == HDMD_STANDARD && ncx > 0 && ncy > 0 &&
        (double)ncx * (double)ncy <= 1e9 && (rc = hdmd_sim_regrid_cells(s, ncx, ncy, err, errlen)))
        goto fail;
    if (s->ncx != ncx || s->ncy != ncy)
        BAD("checkpoint: grid %d x %d, but these options and radii make %d x %d", (int)ncx, (int)ncy, (int)s->ncx,
            (int)s->ncy);
    if (s->R0 != R0)
        BAD("checkpoint: R0 = %.17g differs from the smallest radius %.17g (disks resized since creation "
            "cannot be restored)",
            R0, s->R0);
    if (s->hg) { /* the same levels and cells as saved, and every disk's cell inside its level's grid */
        int same = s->hg->nlev == hg_nlev;
        for (int l = 0; same && l < hg_nlev; l++) same = s->hg->lev[l].cell == hg_cell[l];
        if (!same)
            BAD("checkpoint: the hierarchical grid (%d levels, ratio %.17g) differs from the saved one (%d, %.17g)",
                s->hg->nlev, s->hg->ratio, (int)hg_nlev, hg_ratio);
        for (size_t k = 0; k < n; k++) {
            const hdmd_hlevel *L = &s->hg->lev[s->hg->level[k]];
            if (d[k].cx < 0 || d[k].cx >= L->ncx || d[k].cy < 0 || d[k].cy >= L->ncy)
                BAD("checkpoint: disk %d: cell (%d, %d) outside its level's %d x %d grid", (int)orig[k], (int)d[k].cx,
                    (int)d[k].cy, (int)L->ncx, (int)L->ncy);
        }
    }
    for (size_t k = 0; k < n; k++) hdmd_sim_unregister(s, (int32_t)k);
    for (size_t k = 0; k < n; k++) {
        int32_t g = s->d[k].geom; /* from the radius, as at creation */
        s->b[k] = b[k];
        s->d[k] = d[k];
        s->d[k].geom = g;
    }
    for (size_t k = 0; k < n; k++)
        if ((rc = hdmd_sim_register(s, (int32_t)k, err, errlen))) goto fail;
    s->refresh_len = refresh_len;
    s->origin = origin;
    s->now = now;
    s->last_time = last_time;
    s->since_reset = since_reset;
    s->same_time_events = same_time;
    s->events_since_collision = lonely;
    s->c = c;
    /* every disk's pending event, exactly as it was, in the calendar as it
     * was (not re-predicted: that drops stale events) */
    if (get_queue(in, &s->q, err, errlen)) {
        rc = HDMD_EFORMAT;
        goto fail;
    }
    if (in->pos < in->len && (rc = hdmd_coag_restore(s, in, err, errlen))) goto fail; /* coagulate.c */
    if (in->pos != in->len) BAD("checkpoint: %zu unexpected bytes after the simulation section", in->len - in->pos);
    for (size_t k = 0; k < n; k++) { /* each entry is the disk's own event */
        hdmd_real t = s->d[k].ct;
        int32_t what = s->d[k].cj;
        if (s->d[k].rt <= t) {
            t = s->d[k].rt;
            what = -2;
        }
        if (s->d[k].xt <= t) {
            t = s->d[k].xt;
            what = -1;
        }
        /* the heap keeps its entries in e[] only; the calendar in nd[] */
        hdmd_real qt = s->q.kind == HDMD_QUEUE_HEAP4 ? s->q.e[s->q.nd[k].prev].t : s->q.nd[k].t;
        int32_t qp = s->q.kind == HDMD_QUEUE_HEAP4 ? s->q.e[s->q.nd[k].prev].partner : s->q.nd[k].partner;
        if (!(qt == t || (isnan((double)t) && isnan((double)qt))) || qp != what)
            BAD("checkpoint: disk %d: its calendar entry (t = %g, partner %d) is not its event (t = %g, %d)",
                (int)orig[k], (double)qt, (int)qp, (double)t, (int)what);
    }
    /* sim.h's invariants, as the debug build checks them after every event:
     * what the event loop assumes of a disk and does not test (a clock of
     * -inf hung hdmd_sim_advance; make fuzz, session 15) */
    for (size_t k = 0; k < n; k++) {
        char why[512];
        if (!hdmd_sim_dead(s, (int32_t)k) && hdmd_sim_disk_broken(s, (int32_t)k, why, sizeof why))
            BAD("checkpoint: invariant %s", why);
    }
#ifdef HDMD_MUTANT_CKPT_REPREDICT
    /* the wrong way, for tests/test_checkpoint.py to show it catches it */
    hdmd_queue_clear(&s->q, (double)now, 0);
    hdmd_sim_predict_all(s);
    hdmd_queue_tune(&s->q, (double)now);
#endif
    free(orig);
    free(b);
    free(d);
    hdmd_state_free(&st);
    *out = s;
    return HDMD_OK;
fail:
    hdmd_growth_discard(growth);
    free(orig);
    free(b);
    free(d);
    hdmd_state_free(&st);
    hdmd_sim_free(s);
    return rc ? rc : HDMD_EFORMAT;
}
