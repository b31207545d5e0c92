/* dynamics/growth.c -- continuous growth of every disk (issue 13): the
 * Lubachevsky-Stillinger compression, r_i(t) = r_i(0) (1 + G t), t from the
 * simulation's creation, size ratios kept.
 *
 * The run is cut into intervals (growth steps).  At a step, at time t_k:
 *   - every clock is brought to t_k and the time origin moved there (as
 *     reset_origin in events.c), so that b[i].r is the radius at time 0 of
 *     the interval and grow_g = G / F(t_k), F(t) = 1 + G t, its growth per
 *     time unit: r_i(tau) = b[i].r (1 + grow_g tau) = r_i(0) F(t_k + tau)
 *     exactly (b[i].r is recomputed from r_i(0), never accumulated);
 *   - the kinetic energy in the centre-of-mass frame is brought back to its
 *     value at creation (v_i = u + lambda (v_i - u)): collisions under
 *     growth heat the system, the rescale takes the heat out, and keeps the
 *     momentum;
 *   - the reduced pressure of the interval just ended (the window) is
 *     Z = 1 + W / (2 N kT dt), W = sum over its collisions of |r_ij| |dp|
 *     (the collisional virial in 2D), kT = the mean of the window's first
 *     and last kinetic energies over N, dt its length; --until-pressure
 *     stops the run at the first window with Z above the target;
 *   - the cells are made ready for the radii at the END of the next
 *     interval, so that no pair is missed during it: the standard method
 *     rebuilds its grid when the largest disk at the end would outgrow a
 *     cell (grid_rebuilds); the generalized method rebuilds its geometries
 *     for those radii (rounded up to 1/64 cell), with the smallest radius
 *     they assume lowered by the largest growth in the interval, so that
 *     the interior cells (Lmax < R + R0) stay free of every disk that can
 *     touch the smaller disk of the interval's start; a disk that will be
 *     wider than a cell by the end takes the large path already (the
 *     rounding applies to large disks only);
 *   - every event is predicted again (same arithmetic in every method).
 * A step comes when the next event is later than the interval's end (the
 * radii then grew by step_frac) or, earlier, after coll_cap collisions in
 * the interval (near jamming collisions crowd in and heat fast); both
 * depend only on the collision sequence, so every method steps at the same
 * collision and stays bit-identical.  Between steps the contact time is
 * kernel.h's hdmd_predict_grow and the collision rule is
 * hdmd_growth_impulse_b below.
 *
 * Invariants:
 *   1. b[i].r = r0[i] F(origin - T0) at every step (T0: the creation's
 *      absolute time); grow_g = G / F(origin - T0).  Between steps the true
 *      radius at now is b[i].r (1 + grow_g now) (hdmd_sim_sync writes it).
 *   2. The cells and geometries were made at the last step for radii at
 *      least those at grow_at (the interval's planned end).
 *   3. A static simulation has growth == NULL, grow_at = INFINITY,
 *      grow_g = 0: none of this runs (events.c tests grow_at once per
 *      event, kernel.h tests g once per prediction).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "dynamics/sim.h"

typedef struct hdmd_growth hdmd_growth;
struct hdmd_growth {
    double G, until_p;
    double T0;        /* absolute time of F = 1 */
    double *r0;       /* radii at T0, internal order */
    double *rg;       /* scratch: the radii the geometries are built for */
    int32_t *inv;     /* internal index of state disk i */
    double ke0_rel;   /* kinetic energy in the centre-of-mass frame at T0 */
    double step_frac; /* relative growth of the radii per interval */
    int64_t coll_cap; /* collisions per interval at most */
    int64_t in_interval;
    double virial;   /* the window's sum of |r_ij| |dp| */
    double ke_start; /* kinetic energy at the window's start */
    double Z;        /* the last complete window's reduced pressure */
    int64_t rescales, rebuilds;
    int stopped; /* 1: --until-pressure reached, 2: jammed */
    /* collisions at the clock value jam_t; more than JAM_LIMIT: jammed.  Both
     * are in the checkpoint (block HDMDGRW2), so a run cut within its final
     * jam stops at the same collision.  A jam found and not yet stopped is
     * stopped == 0 with grow_at == -inf (jam_pending), so that a checkpoint
     * taken between the two keeps it. */
    hdmd_real jam_t;
    int64_t jam_count;
};

/* collisions at one clock value that make a jam */
#define JAM_LIMIT(n) (8 * (int64_t)(n) + 1000)

static int jam_pending(const hdmd_sim *s) { return !s->growth->stopped && s->grow_at == (hdmd_real)-INFINITY; }

void hdmd_growth_free(hdmd_sim *s)
{
    hdmd_growth_discard(s->growth);
    s->growth = NULL;
}

/* Lubachevsky & Stillinger (1990); Donev, Torquato & Stillinger, J. Comput.
 * Phys. 202 (2005): the gap |r_ij| - sigma grows at v_n - A (v_n = b/|r_ij|
 * the normal relative speed, A = d sigma / dt); the collision reflects THAT
 * speed, v_n' - A = -(v_n - A), i.e. the growth speed of the gap is added
 * to the normal relative velocity: v_n' = -v_n + 2A.  The impulse of
 * events.c's collide with b replaced by b - A |r_ij| = |r_ij| (v_n - A) does
 * exactly that.  Taken as -|.| so that a pair rounded into contact while
 * already parting (kernel.h: the t_ref case of an opening gap) is pushed
 * apart, never together. */
hdmd_real hdmd_growth_impulse_b(hdmd_sim *s, const hdmd_body *p, const hdmd_body *q, hdmd_real b, hdmd_real d2,
                                double mu)
{
    hdmd_growth *g = s->growth;
    /* the jam: JAM_LIMIT collisions without the clock moving (counted on
     * collisions, which every method has alike, not on events, which
     * crossings add to); the growth step it forces ends the run there */
    if (s->now == g->jam_t) {
        if (++g->jam_count > JAM_LIMIT(s->n))
            s->grow_at = (hdmd_real)-INFINITY; /* below any event: hdmd_growth_step next (jam_pending) */
    } else {
        g->jam_t = s->now;
        g->jam_count = 0;
    }
#ifdef HDMD_MUTANT_GROWTH_ELASTIC
    /* a deliberate bug: the static elastic rule, for showing that the
     * growth tests catch it (tests/test_growth.py builds it) */
    if (++g->in_interval >= g->coll_cap && s->grow_at > s->now) s->grow_at = s->now;
    g->virial += 2.0 * mu * fabs((double)b);
    (void)d2;
    return b;
#endif
    hdmd_real A = (p->r + q->r) * s->grow_g;
    hdmd_real bn = b - A * (hdmd_real)sqrt((double)d2);
    if (bn > 0) bn = -bn;
    g->virial += 2.0 * mu * fabs((double)bn); /* |r_ij| |dp| */
    if (++g->in_interval >= g->coll_cap && s->grow_at > s->now) s->grow_at = s->now;
    return bn;
}

/* Kinetic energy in the centre-of-mass frame, summed in state order (the
 * internal order differs between methods, and so would the rounding). */
static double ke_rel(const hdmd_sim *s, double *ux, double *uy)
{
    double M = 0, px = 0, py = 0, ke = 0;
    for (size_t si = 0; si < s->n; si++) {
        size_t i = (size_t)s->growth->inv[si];
        double m = (double)s->d[i].m;
        M += m;
        px += m * (double)s->b[i].vx;
        py += m * (double)s->b[i].vy;
        ke += 0.5 * m * ((double)s->b[i].vx * (double)s->b[i].vx + (double)s->b[i].vy * (double)s->b[i].vy);
    }
    *ux = px / M;
    *uy = py / M;
    return ke - 0.5 * M * (*ux * *ux + *uy * *uy);
}

/* The cells for radii r0 F_end (invariant 2). */
static int cells_for(hdmd_sim *s, double F_start, double F_end, char *err, size_t errlen)
{
    hdmd_growth *g = s->growth;
    double rmax = 0, rmin = INFINITY;
    for (size_t i = 0; i < s->n; i++) {
        if (g->r0[i] > rmax) rmax = g->r0[i];
        if (g->r0[i] < rmin) rmin = g->r0[i];
    }
    double lmin = (double)(s->lx < s->ly ? s->lx : s->ly);
    if (!(4.0 * rmax * F_end < lmin)) {
        snprintf(err, errlen,
                 "growth: the largest disk (diameter %.6g at t = %.6g) reaches half the box (%.6g): "
                 "stop earlier (--collisions, --until-pressure) or start smaller",
                 2.0 * rmax * F_end, s->origin - g->T0, 0.5 * lmin);
        return HDMD_ESTATE;
    }
    /* the safe flight between clock refreshes, for the largest disk at the end */
    s->refresh_len = (hdmd_real)(0.45 * (0.5 * lmin - 2.0 * rmax * F_end));
    if (s->opt.method == HDMD_STANDARD) {
        double cell = (double)(s->hx < s->hy ? s->hx : s->hy);
        if (!(2.0 * rmax * F_end > cell)) return 0;
        g->rebuilds++; /* sim.c's rebuild, shared with coagulation */
        return hdmd_sim_regrid(s, 2.0 * rmax * F_end, err, errlen);
    }
    if (s->opt.method != HDMD_GENERALIZED) return 0;
    double cell = (double)(s->hx < s->hy ? s->hx : s->hy);
    double quantum = cell / 64.0, deficit = 0;
    if (quantum > 0.125 * rmin * F_start) quantum = 0.125 * rmin * F_start;
    for (size_t i = 0; i < s->n; i++) {
        double r = g->r0[i] * F_end;
        /* rounded only on the large path: rounding a disk just below a
         * cell up to one would send it there (a quarter of row 1's rate) */
        if (!(2.0 * r < cell)) r = ceil(r / quantum) * quantum;
        g->rg[i] = r;
        double d = r - (double)s->b[i].r;
        if (d > deficit) deficit = d;
    }
    s->R0 = rmin * F_start - deficit; /* > 0: step_frac <= rmin / (4 rmax) */
    return hdmd_sim_rebuild_geometries(s, g->rg, err, errlen);
}

/* A growth step at time t (now's clock); full: a window ends (not the
 * creation's or the finish's step). */
static int step_at(hdmd_sim *s, hdmd_real t, int full, char *err, size_t errlen)
{
    hdmd_growth *g = s->growth;
    const size_t n = s->n;
    for (size_t i = 0; i < n; i++) hdmd_sim_advance(s, (int32_t)i, t);
    double ux, uy, ke = ke_rel(s, &ux, &uy);
    if (full) {
        double kT = 0.5 * (g->ke_start + ke) / (double)n; /* 2D: KE = N kT */
        g->Z = t > 0 ? 1.0 + g->virial / (2.0 * (double)n * kT * (double)t) : NAN;
        g->rescales++;
    }
    g->virial = 0;
    g->in_interval = 0;
    g->jam_t = (hdmd_real)NAN; /* a new interval's clock starts at 0: count anew */
    g->jam_count = 0;
    /* radii at t, from the radii at T0 (invariant 1) */
    double F = 1.0 + g->G * (s->origin + (double)t - g->T0);
    for (size_t i = 0; i < n; i++) s->b[i].r = (hdmd_real)(g->r0[i] * F);
    /* the kinetic energy of the creation, in the centre-of-mass frame */
    double lam = ke > 0 ? sqrt(g->ke0_rel / ke) : 1.0;
    for (size_t i = 0; i < n; i++) {
        hdmd_body *bi = &s->b[i];
        bi->vx = (hdmd_real)(ux + lam * ((double)bi->vx - ux));
        bi->vy = (hdmd_real)(uy + lam * ((double)bi->vy - uy));
        bi->ivx = (hdmd_real)1 / bi->vx;
        bi->ivy = (hdmd_real)1 / bi->vy;
        bi->t = 0;
        s->d[i].cnt++; /* a new trajectory (sim.h invariant 2) */
    }
    g->ke_start = ke_rel(s, &ux, &uy);
    s->origin += (double)t;
    s->now = 0;
    s->last_time = 0;
    s->same_time_events = 0; /* the interval's clock starts at 0: not the last one's time */
    s->grow_g = (hdmd_real)(g->G / F);
    double dt = g->step_frac * F / g->G;
    s->grow_at = (hdmd_real)dt;
    int rc = cells_for(s, F, F + g->G * dt, err, errlen);
    if (rc) return rc;
    hdmd_queue_clear(&s->q, 0, 0);
    hdmd_sim_predict_all(s);
    if (full && g->until_p > 0 && g->Z > g->until_p) {
        g->stopped = 1;
        s->grow_at = (hdmd_real)-INFINITY; /* every later hdmd_sim_run returns at once */
        return 1;
    }
    return 0;
}

int hdmd_growth_step(hdmd_sim *s, char *err, size_t errlen)
{
    if (s->growth->stopped) return 1;
    if (jam_pending(s)) {
        int rc = hdmd_growth_jammed(s, err, errlen);
        return rc ? rc : 1;
    }
    return step_at(s, s->grow_at, 1, err, errlen);
}

/* The stop at a jam: the finish's step (radii rebased at now, kinetic
 * energy restored), then no more growth.  stopped = 2 tells it from
 * --until-pressure's 1 (the checkpoint's growth block keeps the number). */
int hdmd_growth_jammed(hdmd_sim *s, char *err, size_t errlen)
{
    int rc = step_at(s, s->now, 0, err, errlen);
    if (rc) return rc;
    s->growth->rescales++;
    s->growth->stopped = 2;
    s->grow_at = (hdmd_real)-INFINITY; /* every later hdmd_sim_run returns at once */
    return 0;
}

int hdmd_growth_init(hdmd_sim *s, char *err, size_t errlen)
{
    const hdmd_options *o = &s->opt;
    if (!(o->grow > 0) || !isfinite(o->grow)) {
        snprintf(err, errlen, "grow = %g must be a positive number", o->grow);
        return HDMD_EINVAL;
    }
    if (!(o->until_pressure >= 0) || !isfinite(o->until_pressure)) {
        snprintf(err, errlen, "until-pressure = %g must be a positive number", o->until_pressure);
        return HDMD_EINVAL;
    }
    if (o->method != HDMD_ALLPAIRS && o->method != HDMD_STANDARD && o->method != HDMD_GENERALIZED) {
        /* a method added later (hgrid) must make its cells ready for the
         * interval's end (cells_for) before it can grow */
        snprintf(err, errlen, "grow with method = %s: growth knows allpairs, standard and generalized only",
                 hdmd_method_name(o->method));
        return HDMD_EINVAL;
    }
    if (o->root == HDMD_ROOT_TEXTBOOK) {
        snprintf(err, errlen, "grow with root = textbook: growing disks use the stable root only");
        return HDMD_EINVAL;
    }
    if (o->reset_every > 0) {
        snprintf(err, errlen, "grow with reset-every = %lld: growth steps move the time origin themselves",
                 (long long)o->reset_every);
        return HDMD_EINVAL;
    }
    hdmd_growth *g = calloc(1, sizeof *g);
    if (!g) goto oom;
    s->growth = g;
    g->r0 = malloc((s->n ? s->n : 1) * sizeof *g->r0);
    /* zeros: only the generalized method fills rg, and the checkpoint writes
     * it for every method (it wrote uninitialised bytes for the others) */
    g->rg = calloc(s->n ? s->n : 1, sizeof *g->rg);
    g->inv = malloc((s->n ? s->n : 1) * sizeof *g->inv);
    if (!g->r0 || !g->rg || !g->inv) goto oom;
    for (size_t k = 0; k < s->n; k++) g->inv[s->orig[k]] = (int32_t)k;
    double rmax = 0, rmin = INFINITY;
    for (size_t i = 0; i < s->n; i++) {
        g->r0[i] = (double)s->b[i].r;
        if (g->r0[i] > rmax) rmax = g->r0[i];
        if (g->r0[i] < rmin) rmin = g->r0[i];
    }
    g->G = o->grow;
    g->until_p = o->until_pressure;
    g->T0 = s->origin + (double)s->now;
    double ux, uy;
    g->ke0_rel = ke_rel(s, &ux, &uy);
    { /* the growth speed of the largest radius against the rms speed: far
       * above it the collisions' growth impulses (~G r) swamp the thermal
       * velocities and the rescale after them leaves rounding of their size
       * (make fuzz: G = 7e8 on speeds ~0.2, 3e9 times, drifted energy and
       * momentum by 1e-6); LS compressions run at 1e-3 .. 1 */
        double M = 0;
        for (size_t i = 0; i < s->n; i++) M += (double)s->d[i].m;
        double vrms = M > 0 ? sqrt(2.0 * g->ke0_rel / M) : 0;
        if (vrms > 0 && !(g->G * rmax <= 1e4 * vrms)) {
            snprintf(err, errlen,
                     "--grow = %g: the largest radius would grow at %.3g per time unit, %.3g times the rms speed "
                     "%.3g (at most 1e4)",
                     g->G, g->G * rmax, g->G * rmax / vrms, vrms);
            return HDMD_EINVAL;
        }
    }
    g->step_frac = 0.005;
    if (g->step_frac > 0.25 * rmin / rmax) g->step_frac = 0.25 * rmin / rmax;
    g->coll_cap = 20 * (int64_t)s->n + 1000;
    g->Z = NAN;
    return step_at(s, s->now, 0, err, errlen);
oom:
    snprintf(err, errlen, "out of memory (growth)");
    return HDMD_ENOMEM;
}

int hdmd_sim_growth_finish(hdmd_sim *s, char *err, size_t errlen)
{
    if (!s->growth || s->growth->stopped) return 0;
    if (jam_pending(s)) return hdmd_growth_jammed(s, err, errlen); /* found at the run's last collision */
    int rc = step_at(s, s->now, 0, err, errlen);
    if (!rc) s->growth->rescales++;
    return rc;
}

void hdmd_sim_growth_info(const hdmd_sim *s, hdmd_growth_info *out)
{
    memset(out, 0, sizeof *out);
    out->pressure_Z = NAN;
    if (!s->growth) return;
    out->rate = s->growth->G;
    out->rescales = s->growth->rescales;
    out->grid_rebuilds = s->growth->rebuilds;
    out->pressure_Z = s->growth->Z;
    out->stopped = s->growth->stopped == 1;
    out->jammed = s->growth->stopped == 2;
}

int hdmd_sim_growth_stopped(const hdmd_sim *s) { return s->growth && s->growth->stopped; }

double hdmd_sim_max_radius(const hdmd_sim *s)
{
    double r = 0, f = s->growth ? 1.0 + (double)s->grow_g * (double)s->now : 1.0;
    for (size_t i = 0; i < s->n; i++)
        if ((double)s->b[i].r * f > r) r = (double)s->b[i].r * f;
    return r;
}

/* ---- checkpoints (dynamics/checkpoint.c calls these) ---------------------
 * The growth block follows the disks in the sim section, only in a growing
 * run's checkpoint (a static run's checkpoint is unchanged): its tag, the
 * struct's scalars, grow_at, grow_g, the jam's clock value and count, r0[]
 * and rg[] (internal order).  Written as HDMDGRW2; a block HDMDGRW1 (the
 * same without the jam's two fields, session 14's engines) is still read,
 * its count starting anew. */
#define GROWTH_TAG1 0x48444d4447525731ULL /* "HDMDGRW1" */
#define GROWTH_TAG 0x48444d4447525732ULL  /* "HDMDGRW2" */
#define PUT(x) hdmd_buf_put(out, &(x), sizeof(x))
#define GET(x) hdmd_buf_get(in, &(x), sizeof(x))

void hdmd_growth_save(const hdmd_sim *s, hdmd_buf *out)
{
    const hdmd_growth *g = s->growth;
    if (!g) return;
    uint64_t tag = GROWTH_TAG;
    int32_t stopped = g->stopped;
    PUT(tag);
    PUT(g->G);
    PUT(g->until_p);
    PUT(g->T0);
    PUT(g->ke0_rel);
    PUT(g->step_frac);
    PUT(g->coll_cap);
    PUT(g->in_interval);
    PUT(g->virial);
    PUT(g->ke_start);
    PUT(g->Z);
    PUT(g->rescales);
    PUT(g->rebuilds);
    PUT(stopped);
    PUT(s->grow_at);
    PUT(s->grow_g);
    PUT(g->jam_t);
    PUT(g->jam_count);
    hdmd_buf_put(out, g->r0, s->n * sizeof *g->r0);
    hdmd_buf_put(out, g->rg, s->n * sizeof *g->rg);
}

void hdmd_growth_discard(hdmd_growth *g)
{
    if (!g) return;
    free(g->r0);
    free(g->rg);
    free(g->inv);
    free(g);
}

int hdmd_growth_load(hdmd_buf *in, size_t n, hdmd_growth **out, hdmd_real *grow_at, hdmd_real *grow_g, char *err,
                     size_t errlen)
{
    *out = NULL;
    uint64_t tag = 0;
    if (in->len - in->pos < sizeof tag) return 0;
    GET(tag);
    if (tag != GROWTH_TAG && tag != GROWTH_TAG1) { /* a static run's checkpoint: the calendar follows */
        in->pos -= sizeof tag;
        return 0;
    }
    hdmd_growth *g = calloc(1, sizeof *g);
    if (!g || !(g->r0 = malloc((n ? n : 1) * sizeof *g->r0)) || !(g->rg = malloc((n ? n : 1) * sizeof *g->rg))) {
        hdmd_growth_discard(g);
        snprintf(err, errlen, "checkpoint: out of memory (growth)");
        return HDMD_ENOMEM;
    }
    int32_t stopped = 0;
    GET(g->G);
    GET(g->until_p);
    GET(g->T0);
    GET(g->ke0_rel);
    GET(g->step_frac);
    GET(g->coll_cap);
    GET(g->in_interval);
    GET(g->virial);
    GET(g->ke_start);
    GET(g->Z);
    GET(g->rescales);
    GET(g->rebuilds);
    GET(stopped);
    GET(*grow_at);
    GET(*grow_g);
    g->jam_t = (hdmd_real)NAN; /* HDMDGRW1: the count starts anew */
    g->jam_count = 0;
    if (tag == GROWTH_TAG) {
        GET(g->jam_t);
        GET(g->jam_count);
    }
    hdmd_buf_get(in, g->r0, n * sizeof *g->r0);
    hdmd_buf_get(in, g->rg, n * sizeof *g->rg);
    g->stopped = stopped;
    /* every radius read and the window's sums in range (a NaN radius made the
     * summary's overlap null; make fuzz on checkpoints, session 15); the
     * message names the first field out of range */
    size_t bad_r = n;
    for (size_t k = 0; k < n && !in->bad && bad_r == n; k++)
        if (!(g->r0[k] > 0 && isfinite(g->r0[k]))) bad_r = k; /* (rg: hdmd_growth_attach, which knows the method) */
    const struct {
        int ok;
        const char *name;
        double v;
    } f[] = {
        { stopped >= 0 && stopped <= 2, "stop", (double)stopped },
        { g->G > 0 && isfinite(g->G), "growth rate G", g->G },
        { g->step_frac > 0 && isfinite(g->step_frac), "step", g->step_frac },
        { g->coll_cap >= 1, "collisions a step", (double)g->coll_cap },
        { g->jam_count >= 0, "jam count", (double)g->jam_count },
        { bad_r == n, "radius at the start", bad_r < n ? g->r0[bad_r] : 0 },
        { isfinite(g->T0), "start time T0", g->T0 },
        { g->until_p >= 0 && isfinite(g->until_p), "target pressure", g->until_p },
        { g->ke0_rel > 0 && isfinite(g->ke0_rel), "kinetic energy at the start", g->ke0_rel },
        { g->ke_start >= 0 && isfinite(g->ke_start), "kinetic energy of the window", g->ke_start },
        { g->virial >= 0 && isfinite(g->virial), "virial of the window", g->virial },
        { g->in_interval >= 0, "collisions in the step", (double)g->in_interval },
        { g->rescales >= 0, "steps", (double)g->rescales },
        { g->rebuilds >= 0, "rebuilds", (double)g->rebuilds },
        { !isnan((double)*grow_at), "step end", (double)*grow_at },
        { *grow_g >= 0 && isfinite((double)*grow_g), "rate now", (double)*grow_g },
    };
    if (in->bad) {
        hdmd_growth_discard(g);
        snprintf(err, errlen, "checkpoint: the growth block is truncated");
        return HDMD_EFORMAT;
    }
    for (size_t k = 0; k < sizeof f / sizeof f[0]; k++)
        if (!f[k].ok) {
            snprintf(err, errlen, "checkpoint: the growth block is invalid: its %s is %g", f[k].name, f[k].v);
            hdmd_growth_discard(g);
            return HDMD_EFORMAT;
        }
    *out = g;
    return 0;
}

/* A restored simulation (created static from the saved bodies) takes its
 * growth back: the saved grid (standard) or geometries (generalized) and
 * the smallest radius they assume, so that restore's checks and
 * registrations see the cells the run had.  Owns g from here on. */
int hdmd_growth_attach(hdmd_sim *s, hdmd_growth *g, hdmd_real grow_at, hdmd_real grow_g, int32_t ncx, int32_t ncy,
                       double R0, char *err, size_t errlen)
{
    s->growth = g;
    if (!(g->inv = malloc((s->n ? s->n : 1) * sizeof *g->inv))) {
        snprintf(err, errlen, "checkpoint: out of memory (growth)");
        return HDMD_ENOMEM;
    }
    for (size_t k = 0; k < s->n; k++) g->inv[s->orig[k]] = (int32_t)k;
    s->opt.grow = g->G;
    s->opt.until_pressure = g->until_p;
    s->grow_at = grow_at;
    s->grow_g = grow_g;
    s->R0 = R0;
    /* rg: the generalized method's geometries are built for it; the others
     * never read it (engines before 2026-12-24 saved it uninitialised) */
    for (size_t k = 0; k < s->n; k++)
        if (s->opt.method != HDMD_GENERALIZED) g->rg[k] = 0;
        else if (!(g->rg[k] > 0 && isfinite(g->rg[k]))) {
            snprintf(err, errlen, "checkpoint: the growth block's geometry radius of disk %d is %g", (int)s->orig[k],
                     g->rg[k]);
            return HDMD_EFORMAT;
        }
    /* invariant 1, to the rounding of b.r to the build's precision (F is
     * computed again here, from the origin the step set; a float build's
     * radius is off by up to half its ulp, 4e-8 relative, from r0 F) */
    const double F = 1.0 + g->G * (s->origin - g->T0);
    const double rel = 4.0 * (double)HDMD_REAL_EPSILON > 1e-12 ? 4.0 * (double)HDMD_REAL_EPSILON : 1e-12;
    for (size_t k = 0; k < s->n; k++)
        if (!(fabs((double)s->b[k].r - g->r0[k] * F) <= rel * (double)s->b[k].r)) {
            snprintf(err, errlen,
                     "checkpoint: the growth block's radius %.17g at its start, grown by %.17g, is not disk %d's "
                     "radius %.17g",
                     g->r0[k], F, (int)s->orig[k], (double)s->b[k].r);
            return HDMD_EFORMAT;
        }
    (void)ncx; /* the standard method's saved grid: restore's own regrid, after this */
    (void)ncy;
    return s->opt.method == HDMD_GENERALIZED ? hdmd_sim_rebuild_geometries(s, g->rg, err, errlen) : 0;
}
