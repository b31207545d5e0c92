/* dynamics/invariants.c -- sim.h's invariants, checked.
 *
 * hdmd_sim_disk_broken names the first invariant disk i breaks (cheap): the
 * debug build (make -C engine debug: bin/hdmd-debug, -DHDMD_DEBUG) calls it
 * at every event (on the disk popped, before it is processed) through
 * hdmd_sim_check_disk, and hdmd_sim_check_all
 * checks every disk, the numbering and the calendar (queue.h's invariants,
 * hdmd_queue_broken) (O(N), every n + 1 events); a
 * violation prints the invariant, the disk and the values, and aborts, so a
 * debug run either passes silently or stops at the first event that broke
 * the state.  A checkpoint's restore (dynamics/checkpoint.c) asks the same
 * question of every disk it read, in every build, and refuses the file with
 * the answer: a checksum catches accidents, not a wrong writer, and a state
 * that breaks these can hang or crash the event loop (a clock of -inf made
 * hdmd_sim_advance wrap a position for ever; make fuzz, session 15).  The
 * normal build's event loop calls none of this. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dynamics/sim.h"
#include "hgrid/hgrid.h"

#define FAIL(...)                                                                                                      \
    do {                                                                                                               \
        fprintf(stderr, "hdmd: invariant broken: ");                                                                   \
        fprintf(stderr, __VA_ARGS__);                                                                                  \
        fprintf(stderr, "\n");                                                                                         \
        abort();                                                                                                       \
    } while (0)

static int registered_small(const hdmd_sim *s, int32_t i, int32_t c)
{
    if (s->reg.crowd) {
        const hdmd_crowd *cr = &s->reg.crowd[c];
        return s->reg.at[i] >= 0 && s->reg.at[i] < cr->n && cr->m[s->reg.at[i]] == i;
    }
    return hdmd_registry_holds(&s->reg, i, c);
}

#define BROKEN(...)                                                                                                    \
    do {                                                                                                               \
        snprintf(msg, len, __VA_ARGS__);                                                                               \
        return 1;                                                                                                      \
    } while (0)

int hdmd_sim_disk_broken(const hdmd_sim *s, int32_t i, char *msg, size_t len)
{
    const hdmd_body *b = &s->b[i];
    const hdmd_disk *d = &s->d[i];
    const int id = s->orig ? (int)s->orig[i] : (int)i; /* the state's index (invariant 6) */
    /* 1: lazy clocks never run ahead of the simulation, and no disk has flown
     * half the box since its clock was set (next_refresh: the nearest image) */
    if (!(isfinite((double)b->t) && b->t <= s->now))
        BROKEN("1 (clock): disk %d has t = %.17g, now = %.17g", id, (double)b->t, (double)s->now);
    if (!(fabs((double)b->vx * ((double)s->now - (double)b->t)) <= (double)s->hlx &&
          fabs((double)b->vy * ((double)s->now - (double)b->t)) <= (double)s->hly))
        BROKEN("1 (clock): disk %d has flown (%.17g, %.17g) since its clock t = %.17g, more than half the box", id,
               (double)b->vx * ((double)s->now - (double)b->t), (double)b->vy * ((double)s->now - (double)b->t),
               (double)b->t);
    if (b->ivx != (hdmd_real)1 / b->vx || b->ivy != (hdmd_real)1 / b->vy)
        BROKEN("body: disk %d has ivx, ivy that are not 1/vx, 1/vy", id);
    /* 4: the position at the clock is wrapped into the box (hdmd_sim_advance;
     * a position of 5e19 made its wrap loop endless, make fuzz, session 15) */
    if (!(b->x >= 0 && b->x < s->lx && b->y >= 0 && b->y < s->ly))
        BROKEN("4 (box): disk %d at (%.17g, %.17g) at its clock is outside the box [0, %.17g) x [0, %.17g)", id,
               (double)b->x, (double)b->y, (double)s->lx, (double)s->ly);
    /* 3: the calendar holds the earliest of the disk's events */
    if (isnan((double)d->ct) || isnan((double)d->xt) || isnan((double)d->rt))
        BROKEN("3 (one event): disk %d has event times ct = %g, xt = %g, rt = %g", id, (double)d->ct, (double)d->xt,
               (double)d->rt);
    hdmd_real t = d->ct;
    if (d->rt <= t) t = d->rt;
    if (d->xt <= t) t = d->xt;
    /* (the 4-ary heap keeps the event in its entry, the calendar in the node) */
    hdmd_real filed = s->q.kind == HDMD_QUEUE_HEAP4 ? s->q.e[s->q.nd[i].prev].t : s->q.nd[i].t;
    if (filed != t)
        BROKEN("3 (one event): disk %d is filed at %.17g, its earliest event is %.17g", id, (double)filed, (double)t);
    if (s->hg) { /* hgrid (issue 12): its level, cell and registration (hgrid/hgrid.c H1, H2) */
        const char *m = hdmd_hgrid_check(s, i, msg, len);
        return m != NULL;
    }
    if (!s->use_cells) return 0;
    /* 4: the centre cell holds the position now (to rounding), the unwrapped
     * cell stays near the box, and the disk is registered where it should */
    if (d->cx < 0 || d->cx >= s->ncx || d->cy < 0 || d->cy >= s->ncy || abs(d->kx) > 2 || abs(d->ky) > 2)
        BROKEN("4 (cells): disk %d has cell (%d, %d), wraps (%d, %d)", id, d->cx, d->cy, d->kx, d->ky);
    double x = (double)(b->x + b->vx * (s->now - b->t)), y = (double)(b->y + b->vy * (s->now - b->t));
    double tol = hdmd_cell_tol(s, b);
    double cxu = (double)hdmd_cxu(s, i), cyu = (double)hdmd_cyu(s, i);
    if (s->cross_x && (x < cxu * (double)s->hx - tol || x > (cxu + 1) * (double)s->hx + tol))
        BROKEN("4 (cells): disk %d at x = %.17g now is outside its column %g (side %g)", id, x, cxu, (double)s->hx);
    if (s->cross_y && (y < cyu * (double)s->hy - tol || y > (cyu + 1) * (double)s->hy + tol))
        BROKEN("4 (cells): disk %d at y = %.17g now is outside its row %g (side %g)", id, y, cyu, (double)s->hy);
    int32_t g = d->geom;
    if (g < 0) {
        if (!registered_small(s, i, d->cy * s->ncx + d->cx))
            BROKEN("4 (registry): small disk %d is not registered in its centre cell (%d, %d)", id, d->cx, d->cy);
        const hdmd_cell *cl = s->reg.crowd ? NULL : &s->reg.cell[d->cy * s->ncx + d->cx];
        if (cl && cl->first < 0 && hdmd_cell_second(cl) >= 0)
            BROKEN("4 (registry): cell (%d, %d) holds a second disk %d without a first (registry.h)", d->cx, d->cy,
                   hdmd_cell_second(cl));
        return 0;
    }
    const hdmd_geometry *ge = &s->geo[g];
    for (size_t k = 0; k < ge->host.n; k++) {
        int32_t cx = (d->cx + ge->host.dx[k]) % s->ncx, cy = (d->cy + ge->host.dy[k]) % s->ncy;
        if (cx < 0) cx += s->ncx;
        if (cy < 0) cy += s->ncy;
        if (s->reg.node[s->hostnode[i] + (int32_t)k].cell != cy * s->ncx + cx)
            BROKEN("4 (registry): host %zu of large disk %d is not in cell (%d, %d)", k, id, cx, cy);
    }
    return 0;
}

void hdmd_sim_check_disk(const hdmd_sim *s, int32_t i)
{
    char msg[512];
    if (hdmd_sim_disk_broken(s, i, msg, sizeof msg)) FAIL("%s", msg);
}

void hdmd_sim_check_all(const hdmd_sim *s)
{
    for (int32_t i = 0; i < (int32_t)s->n; i++)
        if (!hdmd_sim_dead(s, i)) hdmd_sim_check_disk(s, i);
    if (s->orig && s->inv)
        for (size_t k = 0; k < s->n; k++)
            if (s->inv[s->orig[k]] != (int32_t)k) FAIL("6 (numbering): inv[orig[%zu]] != %zu", k, k);
    char msg[512];
    if (hdmd_queue_broken(&s->q, msg, sizeof msg)) FAIL("queue.h: %s", msg);
}
