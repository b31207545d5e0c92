/* io/state.c -- the state (what a state file holds): allocation, validation.
 *
 * Validation is the single gate that every state passes before the engine
 * touches it, so its messages name the field, the disk id and the value. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "hdmd.h"

int hdmd_state_alloc(hdmd_state *st, size_t n, char *err, size_t errlen)
{
    memset(st, 0, sizeof *st);
    st->n = n;
    st->id = calloc(n ? n : 1, sizeof *st->id);
    if (!st->id || hdmd_state_alloc_values(st, err, errlen)) {
        hdmd_state_free(st);
        snprintf(err, errlen, "out of memory for %zu disks", n);
        return HDMD_ENOMEM;
    }
    return HDMD_OK;
}

int hdmd_state_alloc_values(hdmd_state *st, char *err, size_t errlen)
{
    size_t m = st->n ? st->n : 1;
    st->x = calloc(m, sizeof(hdmd_real));
    st->y = calloc(m, sizeof(hdmd_real));
    st->vx = calloc(m, sizeof(hdmd_real));
    st->vy = calloc(m, sizeof(hdmd_real));
    st->radius = calloc(m, sizeof(hdmd_real));
    st->mass = calloc(m, sizeof(hdmd_real));
    if (!st->x || !st->y || !st->vx || !st->vy || !st->radius || !st->mass) {
        hdmd_state_free_values(st);
        snprintf(err, errlen, "out of memory for %zu disks", st->n);
        return HDMD_ENOMEM;
    }
    return HDMD_OK;
}

void hdmd_state_free_values(hdmd_state *st)
{
    free(st->x);
    free(st->y);
    free(st->vx);
    free(st->vy);
    free(st->radius);
    free(st->mass);
    st->x = st->y = st->vx = st->vy = st->radius = st->mass = NULL;
}

void hdmd_state_free(hdmd_state *st)
{
    free(st->id);
    st->id = NULL;
    hdmd_state_free_values(st);
    st->n = 0;
}

double hdmd_state_area_fraction(const hdmd_state *st)
{
    double a = 0;
    for (size_t i = 0; i < st->n; i++) a += HDMD_PI * (double)st->radius[i] * (double)st->radius[i];
    return a / (st->lx * st->ly);
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

typedef struct {
    void (*fn)(void *ctx, size_t i, size_t j);
    void *ctx;
    size_t i;
} near_ctx;

static int near_visit(void *vctx, size_t j)
{
    near_ctx *c = vctx;
    if (j > c->i) c->fn(c->ctx, c->i, j);
    return 0;
}

static double wrapped(double v, double l)
{
    v = fmod(v, l);
    return v < 0 ? v + l : v;
}

int hdmd_state_each_near(const hdmd_state *st, void (*fn)(void *ctx, size_t i, size_t j), void *ctx)
{
    if (st->n < 2) return HDMD_OK;
    char err[128];
    double mean = 0;
    for (size_t i = 0; i < st->n; i++) mean += 2.0 * (double)st->radius[i];
    mean /= (double)st->n;
    double cell = mean;
    double minside = sqrt(st->lx * st->ly / (double)st->n) * 0.25;
    if (cell < minside) cell = minside; /* keep cells * n bounded */
    hdmd_grid *g;
    int rc = hdmd_grid_create(&g, st->lx, st->ly, cell, err, sizeof err);
    if (rc) return rc;
    for (size_t i = 0; i < st->n; i++)
        if ((rc = hdmd_grid_insert(g, i, wrapped((double)st->x[i], st->lx), wrapped((double)st->y[i], st->ly),
                                   (double)st->radius[i]))) {
            hdmd_grid_free(g);
            return rc;
        }
    near_ctx c = { fn, ctx, 0 };
    for (size_t i = 0; i < st->n; i++) {
        c.i = i;
        hdmd_grid_query(g, wrapped((double)st->x[i], st->lx), wrapped((double)st->y[i], st->ly), (double)st->radius[i],
                        near_visit, &c);
    }
    hdmd_grid_free(g);
    return HDMD_OK;
}

typedef struct {
    const hdmd_state *st;
    double worst;
    size_t wi, wj;
} overlap_ctx;

static void overlap_visit(void *vctx, size_t i, size_t j)
{
    overlap_ctx *c = vctx;
    const hdmd_state *st = c->st;
    double dx = hdmd_wrap_delta((double)st->x[j] - (double)st->x[i], st->lx);
    double dy = hdmd_wrap_delta((double)st->y[j] - (double)st->y[i], st->ly);
    double ov = (double)st->radius[i] + (double)st->radius[j] - sqrt(dx * dx + dy * dy);
    if (ov > c->worst) {
        c->worst = ov;
        c->wi = i;
        c->wj = j;
    }
}

int hdmd_state_max_overlap(const hdmd_state *st, double *worst, size_t *wi, size_t *wj)
{
    overlap_ctx c = { st, 0, 0, 0 };
    int rc = hdmd_state_each_near(st, overlap_visit, &c);
    *worst = c.worst;
    if (wi) *wi = c.wi;
    if (wj) *wj = c.wj;
    return rc;
}

int hdmd_state_validate(const hdmd_state *st, int check_overlap, double tol, char *err, size_t errlen)
{
    if (!(st->lx > 0) || !isfinite(st->lx)) {
        snprintf(err, errlen, "box: Lx = %g must be a positive finite number", st->lx);
        return HDMD_EINVAL;
    }
    if (!(st->ly > 0) || !isfinite(st->ly)) {
        snprintf(err, errlen, "box: Ly = %g must be a positive finite number", st->ly);
        return HDMD_EINVAL;
    }
    if (!isfinite(st->time)) {
        snprintf(err, errlen, "Time = %g is not finite", st->time);
        return HDMD_EINVAL;
    }
    /* Magnitudes.  Every value above may be finite and still make the event
     * loop overflow or underflow: a collision time squares a length times a
     * speed, a contact divides by a sum of radii squared.  So lengths and speeds are kept within 1e-50 .. 1e50
     * of the units (any physical state fits after a change of units), the
     * kinetic energy and momentum must be finite, the masses with the radii
     * and speeds must keep a collision's impulse in range (below the loop;
     * masses are not bounded otherwise), and a radius must be resolvable by
     * the positions of its box. */
    const double LIM = HDMD_STATE_LIMIT;
    double lmax = st->lx > st->ly ? st->lx : st->ly;
    if (!(st->lx >= 1 / LIM && st->lx <= LIM) || !(st->ly >= 1 / LIM && st->ly <= LIM)) {
        snprintf(err, errlen,
                 "box: Lx = %g, Ly = %g: box sides must lie between 1e-50 and 1e50 "
                 "(change the length unit)",
                 st->lx, st->ly);
        return HDMD_EINVAL;
    }
    if (!(fabs(st->time) <= LIM)) {
        snprintf(err, errlen, "Time = %g: |Time| must be at most 1e50", st->time);
        return HDMD_EINVAL;
    }
    double half = 0.5 * (st->lx < st->ly ? st->lx : st->ly);
    double ke = 0, pabs = 0;
    size_t am = 0, bm = 0, ar = 0, br = 0, bv = 0; /* disks of the extremes: mass, radius, speed */
    for (size_t i = 0; i < st->n; i++) {
        const struct {
            const char *name;
            double v;
        } f[] = {
            { "pos x", (double)st->x[i] },   { "pos y", (double)st->y[i] },       { "velo x", (double)st->vx[i] },
            { "velo y", (double)st->vy[i] }, { "radius", (double)st->radius[i] }, { "mass", (double)st->mass[i] },
        };
        for (size_t k = 0; k < sizeof f / sizeof f[0]; k++)
            if (!isfinite(f[k].v)) {
                snprintf(err, errlen, "disk id %lld: %s = %g is not a finite number", (long long)st->id[i], f[k].name,
                         f[k].v);
                return HDMD_EINVAL;
            }
        if (!(st->radius[i] > 0)) {
            snprintf(err, errlen, "disk id %lld: radius = %g must be positive", (long long)st->id[i],
                     (double)st->radius[i]);
            return HDMD_EINVAL;
        }
        if (!(st->mass[i] > 0)) {
            snprintf(err, errlen, "disk id %lld: mass = %g must be positive", (long long)st->id[i],
                     (double)st->mass[i]);
            return HDMD_EINVAL;
        }
        { /* huge masses are fine as long as energy and momentum stay
             * finite (and the impulse, below the loop) */
            double m = (double)st->mass[i], vx = (double)st->vx[i], vy = (double)st->vy[i];
            ke += 0.5 * m * (vx * vx + vy * vy);
            pabs += m * (fabs(vx) + fabs(vy));
            if (!isfinite(ke) || !isfinite(pabs)) {
                snprintf(err, errlen,
                         "disk id %lld: mass = %g, velo = (%g, %g): the kinetic energy or "
                         "momentum (summed up to this disk) overflows (change the units)",
                         (long long)st->id[i], m, vx, vy);
                return HDMD_EINVAL;
            }
        }
        if (!(fabs((double)st->vx[i]) <= LIM && fabs((double)st->vy[i]) <= LIM)) {
            snprintf(err, errlen,
                     "disk id %lld: velo = (%g, %g): components must be at most 1e50 "
                     "(change the time unit)",
                     (long long)st->id[i], (double)st->vx[i], (double)st->vy[i]);
            return HDMD_EINVAL;
        }
        if (!((double)st->radius[i] >= HDMD_STATE_MIN_RADIUS * lmax)) {
            snprintf(err, errlen,
                     "disk id %lld: radius = %g is below 1e-12 of the box side %g, "
                     "finer than its positions resolve",
                     (long long)st->id[i], (double)st->radius[i], lmax);
            return HDMD_EINVAL;
        }
        if (2.0 * (double)st->radius[i] >= half) {
            snprintf(err, errlen, "disk id %lld: radius = %g makes it wider than half the box (%g x %g)",
                     (long long)st->id[i], (double)st->radius[i], st->lx, st->ly);
            return HDMD_EINVAL;
        }
        if (st->mass[i] < st->mass[am]) am = i;
        if (st->mass[i] > st->mass[bm]) bm = i;
        if (st->radius[i] < st->radius[ar]) ar = i;
        if (st->radius[i] > st->radius[br]) br = i;
        if (fmaxl(fabsl(st->vx[i]), fabsl(st->vy[i])) > fmaxl(fabsl(st->vx[bv]), fabsl(st->vy[bv]))) bv = i;
    }
    if (st->n > 0) {
        /* A collision's impulse (dynamics/events.c collide) divides 2 b by
         * (m_i + m_j) |dr|^2 and multiplies the quotient by a mass; over all
         * pairs both are bounded by the extremes (|dr| at contact >= 2 r_min,
         * |dv| <= 2 sqrt 2 v_max < 4 v_max, so the quotient <= 2 v_max /
         * (m_min r_min)).  Masses alone may be huge or tiny; with the sizes
         * they must keep these within the precision's range, or an impulse
         * comes out as 0 or NaN (fuzzed: masses 1e-300 in a box of 1e-29). */
        const hdmd_real two = 2, m0 = st->mass[am], m1 = st->mass[bm], r0 = st->radius[ar], r1 = st->radius[br];
        const hdmd_real v1 = fmaxl(fabsl(st->vx[bv]), fabsl(st->vy[bv]));
        const hdmd_real lo = (two * m0) * ((two * r0) * (two * r0)), hi = (two * m1) * ((two * r1) * (two * r1));
        const hdmd_real quo = (two * v1) / (m0 * r0);
        const int under = isfinite(lo) && !isnormal(lo), over = !isfinite(lo) || !isfinite(hi) || !isfinite(quo);
        if (under || over) {
            snprintf(err, errlen,
                     "mass = %g (disk id %lld) .. %g (disk id %lld) with radius = %g (disk id %lld) .. %g (disk id "
                     "%lld) and velo up to %g (disk id %lld): a collision's impulse would %s the %s range "
                     "(change the mass unit)",
                     (double)m0, (long long)st->id[am], (double)m1, (long long)st->id[bm], (double)r0,
                     (long long)st->id[ar], (double)r1, (long long)st->id[br], (double)v1, (long long)st->id[bv],
                     under ? "underflow" : "overflow", HDMD_PRECISION_NAME);
            return HDMD_EINVAL;
        }
    }
    if (st->n > 1) {
        int64_t *ids = malloc(st->n * sizeof *ids);
        if (!ids) {
            snprintf(err, errlen, "out of memory");
            return HDMD_ENOMEM;
        }
        memcpy(ids, st->id, st->n * sizeof *ids);
        qsort(ids, st->n, sizeof *ids, cmp_i64);
        for (size_t i = 1; i < st->n; i++)
            if (ids[i] == ids[i - 1]) {
                snprintf(err, errlen, "disk id %lld appears more than once (ids must be unique)", (long long)ids[i]);
                free(ids);
                return HDMD_EINVAL;
            }
        free(ids);
    }
    if (check_overlap) {
        double worst;
        size_t wi, wj;
        int rc = hdmd_state_max_overlap(st, &worst, &wi, &wj);
        if (rc) {
            snprintf(err, errlen, "out of memory in the overlap check");
            return rc;
        }
        double s = (double)st->radius[wi] + (double)st->radius[wj];
        if (worst > tol * s) {
            snprintf(err, errlen, "disks id %lld and id %lld overlap by %.6g (sum of radii %.6g)",
                     (long long)st->id[wi], (long long)st->id[wj], worst, s);
            return HDMD_ESTATE;
        }
    }
    return HDMD_OK;
}
