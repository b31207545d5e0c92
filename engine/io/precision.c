/* io/precision.c -- a state read into a lower precision than it was written
 * in (the float build reading a double dump): pairs that touched exactly
 * (they just collided) can overlap by a rounding error once their
 * coordinates are rounded, and the state would be refused.  This moves each
 * such pair apart along its line of centres by the least amount that makes
 * it touch again (plus two units in the last place of the coordinates),
 * repeated a few times for chains.  Overlaps larger than the rounding of the
 * box's coordinates are left alone: they are real, and hdmd_state_validate
 * refuses them as before. */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "hdmd.h"

typedef struct {
    hdmd_state *st;
    size_t moved;
    double limit, worst, ulp;
} sep_ctx;

static void sep_visit(void *vctx, size_t i, size_t j)
{
    sep_ctx *c = vctx;
    hdmd_state *st = c->st;
    double dx = hdmd_wrap_delta((double)st->x[j] - (double)st->x[i], st->lx);
    double dy = hdmd_wrap_delta((double)st->y[j] - (double)st->y[i], st->ly);
    double d = sqrt(dx * dx + dy * dy);
    double ov = (double)st->radius[i] + (double)st->radius[j] - d;
    if (!(ov > 0) || ov > c->limit || !(d > 0)) return;
    double push = 0.5 * ov + 2 * c->ulp, ux = dx / d, uy = dy / d;
    st->x[i] = (hdmd_real)((double)st->x[i] - push * ux);
    st->y[i] = (hdmd_real)((double)st->y[i] - push * uy);
    st->x[j] = (hdmd_real)((double)st->x[j] + push * ux);
    st->y[j] = (hdmd_real)((double)st->y[j] + push * uy);
    c->moved++;
    if (ov > c->worst) c->worst = ov;
}

int hdmd_state_separate_rounded(hdmd_state *st, size_t *pairs, double *worst)
{
    *pairs = 0;
    *worst = 0;
    if (st->n < 2 || sizeof(hdmd_real) >= sizeof(double)) return HDMD_OK;
    const double eps = sizeof(hdmd_real) == sizeof(float) ? (double)FLT_EPSILON : (double)DBL_EPSILON;
    double lmax = st->lx > st->ly ? st->lx : st->ly, rmax = 0;
    for (size_t i = 0; i < st->n; i++)
        if ((double)st->radius[i] > rmax) rmax = (double)st->radius[i];
    sep_ctx c = { st, 0, 8 * eps * (lmax + 2 * rmax), 0, eps * lmax };
    for (int pass = 0; pass < 8; pass++) { /* chains of touching disks: a few passes */
        size_t before = c.moved;
        int rc = hdmd_state_each_near(st, sep_visit, &c);
        if (rc) return rc;
        if (c.moved == before) break;
    }
    *pairs = c.moved;
    *worst = c.worst;
    return HDMD_OK;
}
