/* dynamics/checkpoint.c -- saving a simulation and continuing it bit for bit.
 *
 * What is saved is what the event loop reads (sim.h): every disk's body
 * (x, y, vx, vy, t, r, ivx, ivy: its lazy clock included) and event record
 * (ct, xt, rt, m, cj, ccnt, cnt, cx, cy, kx, ky, xd), the internal order
 * orig[], the options, origin and now, refresh_len, R0, the counters and the
 * loop's own counters.  Not saved, because it is rebuilt from the above:
 * geom (from r), the registry (from cx, cy and the geometry), the calendar
 * (each disk's one entry is a pure function of ct, cj, rt and xt: events.c
 * schedule), the multiplicity stamps (a stamp is only compared within one
 * scan).  The calendar's bucket width does not matter: it orders by
 * (t, key) whatever the width (queue.h).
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

#define SIM_TAG 0x48444d4453494d31ULL /* "HDMDSIM1" */
#define PUT(x) hdmd_buf_put(out, &(x), sizeof(x))
#define GET(x) hdmd_buf_get(in, &(x), sizeof(x))

void hdmd_sim_options(const hdmd_sim *s, hdmd_options *opt) { *opt = s->opt; }

static void put_options(hdmd_buf *out, const hdmd_options *o)
{
    int32_t e[6] = { (int32_t)o->method, (int32_t)o->multiplicity, (int32_t)o->root,
                     (int32_t)o->crossing_scan, (int32_t)o->queue, (int32_t)o->hosts };
    hdmd_buf_put(out, e, sizeof e);
    PUT(o->scale); PUT(o->cell_factor); PUT(o->reset_every); PUT(o->observe_pressure);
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
    GET(o->scale); GET(o->cell_factor); GET(o->reset_every); GET(o->observe_pressure);
}

static void put_counters(hdmd_buf *out, const hdmd_counters *c)
{
    PUT(c->collisions); PUT(c->cell_crossings); PUT(c->events); PUT(c->pair_checks);
    PUT(c->resets); PUT(c->refreshes); PUT(c->virial); PUT(c->sim_time);
}

static void get_counters(hdmd_buf *in, hdmd_counters *c)
{
    GET(c->collisions); GET(c->cell_crossings); GET(c->events); GET(c->pair_checks);
    GET(c->resets); GET(c->refreshes); GET(c->virial); GET(c->sim_time);
}

int hdmd_sim_save(const hdmd_sim *s, hdmd_buf *out)
{
    uint64_t tag = SIM_TAG, n = s->n;
    PUT(tag); PUT(n);
    put_options(out, &s->opt);
    PUT(s->lx); PUT(s->ly); PUT(s->ncx); PUT(s->ncy);
    PUT(s->refresh_len); PUT(s->R0);
    PUT(s->origin); PUT(s->now); PUT(s->last_time);
    PUT(s->since_reset); PUT(s->same_time_events); PUT(s->events_since_collision);
    put_counters(out, &s->c);
    hdmd_buf_put(out, s->orig, s->n * sizeof *s->orig);
    for (size_t k = 0; k < s->n; k++) {
        const hdmd_body *b = &s->b[k];
        PUT(b->x); PUT(b->y); PUT(b->vx); PUT(b->vy); PUT(b->t); PUT(b->r); PUT(b->ivx); PUT(b->ivy);
    }
    for (size_t k = 0; k < s->n; k++) {
        const hdmd_disk *d = &s->d[k];
        PUT(d->ct); PUT(d->xt); PUT(d->rt); PUT(d->m);
        PUT(d->cj); PUT(d->ccnt); PUT(d->cnt); PUT(d->cx); PUT(d->cy); PUT(d->kx); PUT(d->ky); PUT(d->xd);
    }
    return out->bad ? HDMD_ENOMEM : HDMD_OK;
}

#define BAD(...) do { snprintf(err, errlen, __VA_ARGS__); rc = HDMD_EFORMAT; goto fail; } while (0)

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
    GET(tag); GET(n64);
    if (in->bad || tag != SIM_TAG) BAD("checkpoint: the simulation section is missing its tag");
    if (n64 > (uint64_t)INT32_MAX / 2 || n64 * (29 + 12 * sizeof(hdmd_real)) > (uint64_t)(in->len - in->pos))
        BAD("checkpoint: the simulation section announces n = %llu disks but holds %zu bytes",
            (unsigned long long)n64, in->len - in->pos);
    size_t n = (size_t)n64;
    if (n != n_expected) BAD("checkpoint: the simulation section has n = %zu disks, the file %zu", n, n_expected);
    get_options(in, &opt);
    GET(lx); GET(ly); GET(ncx); GET(ncy);
    GET(refresh_len); GET(R0);
    GET(origin); GET(now); GET(last_time);
    GET(since_reset); GET(same_time); GET(lonely);
    get_counters(in, &c);
    orig = malloc((n ? n : 1) * sizeof *orig);
    b = malloc((n ? n : 1) * sizeof *b);
    d = calloc(n ? n : 1, sizeof *d);
    if (!orig || !b || !d) { snprintf(err, errlen, "checkpoint: out of memory for %zu disks", n); rc = HDMD_ENOMEM; goto fail; }
    hdmd_buf_get(in, orig, n * sizeof *orig);
    for (size_t k = 0; k < n; k++) {
        hdmd_body *p = &b[k];
        GET(p->x); GET(p->y); GET(p->vx); GET(p->vy); GET(p->t); GET(p->r); GET(p->ivx); GET(p->ivy);
    }
    for (size_t k = 0; k < n; k++) {
        hdmd_disk *q = &d[k];
        GET(q->ct); GET(q->xt); GET(q->rt); GET(q->m);
        GET(q->cj); GET(q->ccnt); GET(q->cnt); GET(q->cx); GET(q->cy); GET(q->kx); GET(q->ky); GET(q->xd);
    }
    if (in->bad) BAD("checkpoint: the simulation section is truncated (n = %zu)", n);
    if (in->pos != in->len) BAD("checkpoint: %zu unexpected bytes after the simulation section", in->len - in->pos);
    /* what the event loop indexes with must be in range (the checksum
     * catches accidents; this catches a forged or foreign file) */
    if (!(isfinite((double)now) && isfinite(origin) && refresh_len > 0 && R0 > 0))
        BAD("checkpoint: now = %g, origin = %g, refresh_len = %g, R0 = %g are not a valid clock",
            (double)now, origin, (double)refresh_len, R0);
    {
        uint8_t *seen = calloc(n ? n : 1, 1);
        if (!seen) { snprintf(err, errlen, "checkpoint: out of memory"); rc = HDMD_ENOMEM; goto fail; }
        for (size_t k = 0; k < n; k++) {
            if (orig[k] < 0 || (size_t)orig[k] >= n || seen[orig[k]]) { free(seen); BAD("checkpoint: orig[%zu] = %d is not a permutation of 0..n-1", k, (int)orig[k]); }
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
        if (opt.method != HDMD_ALLPAIRS && (q->cx < 0 || q->cx >= ncx || q->cy < 0 || q->cy >= ncy))
            BAD("checkpoint: disk %d: cell (%d, %d) outside the %d x %d grid", (int)orig[k], (int)q->cx, (int)q->cy,
                (int)ncx, (int)ncy);
    }
    /* a state in state order, from which the simulation is built as at
     * creation (same grid, same geometries, the saved disk order) */
    if ((rc = hdmd_state_alloc(&st, n, err, errlen))) goto fail;
    st.lx = (double)lx; st.ly = (double)ly; st.time = origin;
    for (size_t k = 0; k < n; k++) {
        size_t i = (size_t)orig[k];
        st.id[i] = (int64_t)i;
        st.x[i] = b[k].x; st.y[i] = b[k].y; st.vx[i] = b[k].vx; st.vy[i] = b[k].vy;
        st.radius[i] = b[k].r; st.mass[i] = d[k].m;
    }
    if ((rc = hdmd_sim_create_ordered(&s, &st, &opt, orig, err, errlen))) goto fail;
    if (s->ncx != ncx || s->ncy != ncy)
        BAD("checkpoint: grid %d x %d, but these options and radii make %d x %d", (int)ncx, (int)ncy,
            (int)s->ncx, (int)s->ncy);
    if (s->R0 != R0)
        BAD("checkpoint: R0 = %.17g differs from the smallest radius %.17g (disks resized since creation "
            "cannot be restored)", R0, s->R0);
    for (size_t k = 0; k < n; k++) hdmd_sim_unregister(s, (int32_t)k);
    for (size_t k = 0; k < n; k++) {
        int32_t g = s->d[k].geom;           /* from the radius, as at creation */
        s->b[k] = b[k];
        s->d[k] = d[k];
        s->d[k].geom = g;
    }
    for (size_t k = 0; k < n; k++)
        if ((rc = hdmd_sim_register(s, (int32_t)k, err, errlen))) goto fail;
    s->refresh_len = refresh_len;
    s->origin = origin; s->now = now; s->last_time = last_time;
    s->since_reset = since_reset; s->same_time_events = same_time; s->events_since_collision = lonely;
    s->c = c;
    /* every disk's pending event, exactly as it was (not re-predicted) */
    hdmd_queue_clear(&s->q, (double)now, 0);
    for (size_t k = 0; k < n; k++) hdmd_sim_schedule(s, (int32_t)k);
    hdmd_queue_tune(&s->q, (double)now);
    if (s->q.oom) { snprintf(err, errlen, "checkpoint: out of memory for the calendar"); rc = HDMD_ENOMEM; goto fail; }
    free(orig); free(b); free(d);
    hdmd_state_free(&st);
    *out = s;
    return HDMD_OK;
fail:
    free(orig); free(b); free(d);
    hdmd_state_free(&st);
    hdmd_sim_free(s);
    return rc ? rc : HDMD_EFORMAT;
}
