/* dynamics/invariants.c -- the debug build's check of sim.h's invariants
 * (make -C engine debug: bin/hdmd-debug, -DHDMD_DEBUG).
 *
 * hdmd_sim_check_disk checks what the event just processed must satisfy for
 * its disk (cheap, after every event); hdmd_sim_check_all checks every disk
 * and the registry's counts (O(N), every n events).  A violation prints the
 * invariant, the disk and the values, and aborts: a debug run either passes
 * silently or stops at the first event that broke the state.  The normal
 * build compiles none of this into the loop. */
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

void hdmd_sim_check_disk(const hdmd_sim *s, int32_t i)
{
    const hdmd_body *b = &s->b[i];
    const hdmd_disk *d = &s->d[i];
    /* 1: lazy clocks never run ahead of the simulation */
    if (!(b->t <= s->now)) FAIL("1 (clock): disk %d has t = %.17g > now = %.17g", i, (double)b->t, (double)s->now);
    if (b->ivx != (hdmd_real)1 / b->vx || b->ivy != (hdmd_real)1 / b->vy)
        FAIL("body: disk %d has ivx, ivy that are not 1/vx, 1/vy", i);
    /* 3: the calendar holds the earliest of the disk's events */
    hdmd_real t = d->ct;
    if (d->rt <= t) t = d->rt;
    if (d->xt <= t) t = d->xt;
    /* (the 4-ary heap keeps the event in its entry, the calendar in the node) */
    hdmd_real filed = s->q.kind == HDMD_QUEUE_HEAP4 ? s->q.e[s->q.nd[i].prev].t : s->q.nd[i].t;
    if (filed != t)
        FAIL("3 (one event): disk %d is filed at %.17g, its earliest event is %.17g", i, (double)filed, (double)t);
    if (s->hg) { /* hgrid (issue 12): its level, cell and registration (hgrid/hgrid.c H1, H2) */
        char msg[256];
        if (hdmd_hgrid_check(s, i, msg, sizeof msg)) FAIL("%s", msg);
        return;
    }
    if (!s->use_cells) return;
    /* 4: the centre cell holds the position now (to rounding), the unwrapped
     * cell stays near the box, and the disk is registered where it should */
    if (d->cx < 0 || d->cx >= s->ncx || d->cy < 0 || d->cy >= s->ncy || abs(d->kx) > 2 || abs(d->ky) > 2)
        FAIL("4 (cells): disk %d has cell (%d, %d), wraps (%d, %d)", i, d->cx, d->cy, d->kx, d->ky);
    double x = (double)(b->x + b->vx * (s->now - b->t)), y = (double)(b->y + b->vy * (s->now - b->t));
    double tol = 1e-9 * ((double)s->lx + (double)s->ly);
    double cxu = (double)hdmd_cxu(s, i), cyu = (double)hdmd_cyu(s, i);
    if (s->cross_x && (x < cxu * (double)s->hx - tol || x > (cxu + 1) * (double)s->hx + tol))
        FAIL("4 (cells): disk %d at x = %.17g now is outside its column %g (side %g)", i, x, cxu, (double)s->hx);
    if (s->cross_y && (y < cyu * (double)s->hy - tol || y > (cyu + 1) * (double)s->hy + tol))
        FAIL("4 (cells): disk %d at y = %.17g now is outside its row %g (side %g)", i, y, cyu, (double)s->hy);
    int32_t g = d->geom;
    if (g < 0) {
        if (!registered_small(s, i, d->cy * s->ncx + d->cx))
            FAIL("4 (registry): small disk %d is not registered in its centre cell (%d, %d)", i, d->cx, d->cy);
        const hdmd_cell *cl = s->reg.crowd ? NULL : &s->reg.cell[d->cy * s->ncx + d->cx];
        if (cl && cl->first < 0 && hdmd_cell_second(cl) >= 0)
            FAIL("4 (registry): cell (%d, %d) holds a second disk %d without a first (registry.h)", d->cx, d->cy,
                 hdmd_cell_second(cl));
        return;
    }
    const hdmd_geometry *ge = &s->geo[g];
    for (size_t k = 0; k < ge->host.n; k++) {
        int32_t cx = (d->cx + ge->host.dx[k]) % s->ncx, cy = (d->cy + ge->host.dy[k]) % s->ncy;
        if (cx < 0) cx += s->ncx;
        if (cy < 0) cy += s->ncy;
        if (s->reg.node[s->hostnode[i] + (int32_t)k].cell != cy * s->ncx + cx)
            FAIL("4 (registry): host %zu of large disk %d is not in cell (%d, %d)", k, i, cx, cy);
    }
}

void hdmd_sim_check_all(const hdmd_sim *s)
{
    for (int32_t i = 0; i < (int32_t)s->n; i++)
        if (!hdmd_sim_dead(s, i)) hdmd_sim_check_disk(s, i);
    if (s->orig && s->inv)
        for (size_t k = 0; k < s->n; k++)
            if (s->inv[s->orig[k]] != (int32_t)k) FAIL("6 (numbering): inv[orig[%zu]] != %zu", k, k);
}
