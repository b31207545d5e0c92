/* tests/c/test_clock.c -- hdmd_sim_run's t_stop and hdmd_sim_next_event: a run
 * can stop between two events, with every disk brought to that time, and
 * doing so changes nothing of the dynamics.  Run by tests/test_engine_interface.py
 * (the c_unit fixture).
 *
 * Scene: 200 disks of radius 0.3 on a square lattice in a 20 x 20 periodic
 * box, random directions, unit speeds.  For each of allpairs, standard,
 * generalized (s = 1), hgrid, and generalized with growing disks (--grow
 * 0.002: the growth interval's end is the next change, too): run A takes
 * 3000 collisions in one call;
 * run B takes them one at a time, and after each moves its clock halfway to
 * the next event (hdmd_sim_run(s, 1, t_mid)).  Checked, one
 * `check NAME ok|FAIL detail` line each:
 *
 *   clock_at_t_stop   after the stop, hdmd_sim_time == t_mid, exactly
 *   stop_runs_nothing the stop processed no event (the events counter)
 *   sync_between      hdmd_sim_sync's positions at t_mid are the positions of
 *                     the sync before it advanced by v (t_mid - t) (1e-12)
 *   next_is_next      the next event processed (event limit 1) happens at the
 *                     time hdmd_sim_next_event named, exactly
 *   stop_in_the_past  a t_stop before the clock moves nothing
 *   same_sequence     run B logs the same collisions as run A, bit for bit,
 *                     and ends with the same velocities and events counted
 *   resize_after_stop (generalized) a disk grown at the stop by 0.45 of its
 *                     gap then (the compression's use, populations/compress.c)
 *                     is accepted, the run goes on without an overlap or a
 *                     collision found late
 *   after_finish      hdmd_sim_next_event is INFINITY after hdmd_sim_finish
 *
 * Exit status 0 when all hold, 1 otherwise.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hdmd.h"

#define N 200
#define L 20.0
#define COLL 3000

typedef struct {
    double t[COLL + 8];
    size_t i[COLL + 8], j[COLL + 8];
    size_t n;
} events;

static void on_collision(void *ctx, double t, size_t i, size_t j)
{
    events *e = ctx;
    if (e->n < COLL + 8) {
        e->t[e->n] = t;
        e->i[e->n] = i;
        e->j[e->n] = j;
    }
    e->n++;
}

static int failures = 0;

static void check(const char *name, int ok, const char *detail)
{
    printf("check %s %s %s\n", name, ok ? "ok" : "FAIL", detail);
    if (!ok) failures++;
}

static void make_state(hdmd_state *st)
{
    char err[256];
    if (hdmd_state_alloc(st, N, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        exit(2);
    }
    st->lx = st->ly = L;
    uint64_t seed = 777;
    const int side = 15; /* 15 x 15 >= 200 sites, spacing 1.33 > 0.6 */
    const double a = L / side;
    double px = 0, py = 0;
    for (size_t k = 0; k < N; k++) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        double ang = 2 * HDMD_PI * (double)(seed >> 11) / 9007199254740992.0;
        st->id[k] = (int64_t)k;
        st->x[k] = (hdmd_real)((double)(k % side) * a + 0.5 * a);
        st->y[k] = (hdmd_real)((double)(k / side) * a + 0.5 * a);
        st->vx[k] = (hdmd_real)cos(ang);
        st->vy[k] = (hdmd_real)sin(ang);
        st->radius[k] = (hdmd_real)0.3;
        st->mass[k] = 1;
        px += (double)st->vx[k];
        py += (double)st->vy[k];
    }
    for (size_t k = 0; k < N; k++) {
        st->vx[k] -= (hdmd_real)(px / N);
        st->vy[k] -= (hdmd_real)(py / N);
    }
}

static double wrapd(double d)
{
    if (d > 0.5 * L) d -= L;
    if (d < -0.5 * L) d += L;
    return d;
}

static hdmd_sim *create(const hdmd_state *st, hdmd_method m, double grow, events *log)
{
    char err[256];
    hdmd_options o;
    hdmd_options_default(&o);
    o.method = m;
    o.grow = grow;
    o.scale = 1;
    o.observe_pressure = 0;
    hdmd_sim *s;
    if (hdmd_sim_create(&s, st, &o, err, sizeof err)) {
        fprintf(stderr, "create: %s\n", err);
        exit(2);
    }
    log->n = 0;
    hdmd_sim_set_collision_hook(s, on_collision, log);
    return s;
}

static void run_or_die(hdmd_sim *s, int64_t ncoll, double t_stop)
{
    char err[256];
    if (hdmd_sim_run(s, ncoll, t_stop, err, sizeof err)) {
        fprintf(stderr, "run: %s\n", err);
        exit(2);
    }
}

static events log_a, log_b;

static void one_method(hdmd_method m, double grow, const char *name)
{
    char what[512];
    hdmd_state st, sa, sb, s0;
    make_state(&st);
    make_state(&sa);
    make_state(&sb);
    make_state(&s0);

    hdmd_sim *a = create(&st, m, grow, &log_a);
    run_or_die(a, COLL, 0);
    hdmd_sim_sync(a, &sa);

    hdmd_sim *b = create(&st, m, grow, &log_b);
    int at_stop = 1, ran_nothing = 1, next_ok = 1, past_ok = 1;
    double worst_sync = 0;
    for (int k = 0; log_b.n < COLL; k++) {
        run_or_die(b, 1, 0);
        double t0 = hdmd_sim_time(b), t1 = hdmd_sim_next_event(b);
        if (!(t1 > t0)) continue; /* an event at this very time: nowhere to stop */
        double tm = t0 + 0.5 * (t1 - t0);
        hdmd_sim_sync(b, &s0);
        hdmd_counters c0, c1;
        hdmd_sim_counters(b, &c0);
        run_or_die(b, 1, tm);
        hdmd_sim_counters(b, &c1);
        if (hdmd_sim_time(b) != tm) at_stop = 0;
        if (c1.events != c0.events || c1.collisions != c0.collisions) ran_nothing = 0;
        hdmd_sim_sync(b, &sb);
        for (size_t i = 0; i < N; i++) {
            double ex = wrapd((double)s0.x[i] + (double)s0.vx[i] * (tm - t0) - (double)sb.x[i]);
            double ey = wrapd((double)s0.y[i] + (double)s0.vy[i] * (tm - t0) - (double)sb.y[i]);
            double e = fabs(ex) > fabs(ey) ? fabs(ex) : fabs(ey);
            if (e > worst_sync) worst_sync = e;
        }
        if (k % 97 == 0) { /* the next event itself, and a stop in the past */
            double tn = hdmd_sim_next_event(b);
            hdmd_sim_set_event_limit(b, 1);
            run_or_die(b, 1, 0);
            hdmd_sim_set_event_limit(b, 0);
            if (hdmd_sim_time(b) != tn) next_ok = 0;
            double now = hdmd_sim_time(b);
            hdmd_sim_counters(b, &c0);
            run_or_die(b, 1, now * 0.5 + 1e-300);
            hdmd_sim_counters(b, &c1);
            if (hdmd_sim_time(b) != now || c1.events != c0.events) past_ok = 0;
        }
    }
    hdmd_sim_sync(b, &sb);

    hdmd_counters ca, cb;
    hdmd_sim_counters(a, &ca);
    hdmd_sim_counters(b, &cb);
    int same = log_a.n == COLL && log_b.n == COLL && ca.events == cb.events;
    size_t first = 0;
    for (size_t e = 0; same && e < COLL; e++)
        if (memcmp(&log_a.t[e], &log_b.t[e], sizeof(double)) || log_a.i[e] != log_b.i[e] || log_a.j[e] != log_b.j[e]) {
            same = 0;
            first = e;
        }
    if (same)
        for (size_t i = 0; i < N; i++)
            if (memcmp(&sa.vx[i], &sb.vx[i], sizeof sa.vx[i]) || memcmp(&sa.vy[i], &sb.vy[i], sizeof sa.vy[i]))
                same = 0;

    snprintf(what, sizeof what, "%s", name);
    char nm[64];
    snprintf(nm, sizeof nm, "clock_at_t_stop_%s", name);
    check(nm, at_stop, what);
    snprintf(nm, sizeof nm, "stop_runs_nothing_%s", name);
    check(nm, ran_nothing, what);
    snprintf(nm, sizeof nm, "sync_between_%s", name);
    snprintf(what, sizeof what, "%s worst %.3g", name, worst_sync);
    check(nm, worst_sync <= 1e-12, what);
    snprintf(nm, sizeof nm, "next_is_next_%s", name);
    check(nm, next_ok, name);
    snprintf(nm, sizeof nm, "stop_in_the_past_%s", name);
    check(nm, past_ok, name);
    snprintf(nm, sizeof nm, "same_sequence_%s", name);
    snprintf(what, sizeof what, "%s: %zu and %zu collisions, %lld and %lld events, first difference at %zu", name,
             log_a.n, log_b.n, (long long)ca.events, (long long)cb.events, first);
    check(nm, same, what);

    char err[256];
    if (m == HDMD_GENERALIZED && grow == 0) { /* grow a disk at a stop between events, then run on */
        int ok = 1;
        double worst = 0;
        for (int k = 0; k < 200 && ok; k++) {
            run_or_die(b, 5, 0);
            double t0 = hdmd_sim_time(b), t1 = hdmd_sim_next_event(b);
            if (!(t1 > t0)) continue;
            run_or_die(b, 1, t0 + 0.5 * (t1 - t0));
            hdmd_sim_sync(b, &sb);
            size_t i = (size_t)(k * 37) % N;
            double gap = INFINITY;
            for (size_t j = 0; j < N; j++) {
                if (j == i) continue;
                double dx = wrapd((double)sb.x[j] - (double)sb.x[i]), dy = wrapd((double)sb.y[j] - (double)sb.y[i]);
                double g = sqrt(dx * dx + dy * dy) - (double)sb.radius[i] - (double)sb.radius[j];
                if (g < gap) gap = g;
            }
            double r = (double)sb.radius[i] + 0.45 * gap;
            if (r > 0.6) r = 0.6;
            if (hdmd_sim_set_radius(b, i, r, err, sizeof err)) ok = 0;
            size_t wi, wj;
            double ov = hdmd_sim_max_overlap(b, &wi, &wj);
            if (ov > worst) worst = ov;
        }
        run_or_die(b, 2000, 0);
        hdmd_counters c;
        hdmd_sim_counters(b, &c);
        snprintf(what, sizeof what, "worst overlap %.3g, late collisions %lld%s%s", worst, (long long)c.late_collisions,
                 ok ? "" : ", refused: ", ok ? "" : err);
        check("resize_after_stop", ok && worst <= 1e-12 && c.late_collisions == 0, what);
    }
    if (m == HDMD_GENERALIZED && grow == 0) {
        hdmd_state fin;
        make_state(&fin);
        if (hdmd_sim_finish(b, &fin, err, sizeof err)) {
            fprintf(stderr, "finish: %s\n", err);
            exit(2);
        }
        double t = hdmd_sim_next_event(b);
        check("after_finish", t == INFINITY, "");
        hdmd_state_free(&fin);
    }

    hdmd_sim_free(a);
    hdmd_sim_free(b);
    hdmd_state_free(&st);
    hdmd_state_free(&sa);
    hdmd_state_free(&sb);
    hdmd_state_free(&s0);
}

int main(void)
{
    one_method(HDMD_ALLPAIRS, 0, "allpairs");
    one_method(HDMD_STANDARD, 0, "standard");
    one_method(HDMD_GENERALIZED, 0, "generalized");
    one_method(HDMD_HGRID, 0, "hgrid");
    one_method(HDMD_GENERALIZED, 0.002, "grow");
    return failures ? 1 : 0;
}
