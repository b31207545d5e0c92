/* tests/c/test_invariants.c -- the debug checker (engine/dynamics/invariants.c)
 * must pass an untouched simulation and abort on a broken one.
 * Linked against engine/build/debug/libhdmd.a; reaches into the internal
 * struct on purpose (dynamics/sim.h) to break one invariant at a time.
 * Prints `check NAME ok|FAIL detail` lines (tests/test_engine_debug.py). */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hdmd.h"
#include "dynamics/sim.h"
#include "hgrid/hgrid.h"

static hdmd_sim *make(hdmd_method m, double scale)
{
    hdmd_state st;
    char err[256];
    size_t n = 400;
    if (hdmd_state_alloc(&st, n, err, sizeof err)) {
        puts(err);
        exit(1);
    }
    st.lx = st.ly = 40;
    for (size_t k = 0; k < n; k++) { /* a 20 x 20 lattice, spacing 2, D 1 (disk 0: D 4) */
        st.id[k] = (int64_t)k;
        st.x[k] = 1 + 2.0 * (double)(k % 20) + (k == 0 ? 0.5 : 0);
        st.y[k] = 1 + 2.0 * (double)(k / 20);
        st.radius[k] = 0.5;
        st.mass[k] = 1;
        st.vx[k] = cos(0.7 * (double)k);
        st.vy[k] = sin(0.7 * (double)k);
    }
    st.radius[0] = 0.5; /* kept small so the lattice does not overlap */
    hdmd_options opt;
    hdmd_options_default(&opt);
    opt.method = m;
    opt.scale = scale;
    hdmd_sim *s;
    if (hdmd_sim_create(&s, &st, &opt, err, sizeof err)) {
        puts(err);
        exit(1);
    }
    hdmd_state_free(&st);
    if (hdmd_sim_run(s, 2000, 0, err, sizeof err)) {
        puts(err);
        exit(1);
    }
    return s;
}

/* Run fn on a fresh simulation in a child; 1 if the child aborted. */
static int aborts(void (*fn)(hdmd_sim *), hdmd_method m)
{
    fflush(stdout);
    pid_t p = fork();
    if (p == 0) {
        hdmd_sim *s = make(m, 1);
        fn(s);
        hdmd_sim_check_all(s);
        _exit(0);
    }
    int st;
    waitpid(p, &st, 0);
    return WIFSIGNALED(st) && WTERMSIG(st) == SIGABRT;
}

static void nothing(hdmd_sim *s) { (void)s; }
static void wrong_cell(hdmd_sim *s) { s->d[7].cx = (s->d[7].cx + 5) % s->ncx; }
static void clock_ahead(hdmd_sim *s) { s->b[9].t = s->now + 1; }
static void unfiled(hdmd_sim *s)
{
    s->d[11].ct = s->d[11].ct * 0.5;
    s->d[11].xt = INFINITY;
    s->d[11].rt = INFINITY;
}
static void stale_inverse(hdmd_sim *s) { s->b[3].ivx = 2 * s->b[3].ivx; }
/* session 15 (make fuzz on checkpoints): a clock of -inf, a flight of more than
 * half the box since the clock, an event time NaN */
static void clock_minus_inf(hdmd_sim *s) { s->b[9].t = -INFINITY; }
static void flown_far(hdmd_sim *s) { s->b[9].t = s->now - 0.6 * s->lx / fabs(s->b[9].vx); }
static void nan_event(hdmd_sim *s) { s->d[11].rt = NAN; }
static void outside_box(hdmd_sim *s) { s->b[5].x = 3 * s->lx; }
/* hgrid (issue 12): a centre cell off by five columns of the disk's level */
static void wrong_cell_hgrid(hdmd_sim *s) { s->d[7].cx = (s->d[7].cx + 5) % s->hg->lev[s->hg->level[7]].ncx; }

static void check(const char *name, int ok) { printf("check %s %s\n", name, ok ? "ok" : "FAIL"); }

int main(void)
{
    check("clean_generalized", !aborts(nothing, HDMD_GENERALIZED));
    check("clean_standard", !aborts(nothing, HDMD_STANDARD));
    check("clean_allpairs", !aborts(nothing, HDMD_ALLPAIRS));
    check("wrong_cell", aborts(wrong_cell, HDMD_GENERALIZED));
    check("clock_ahead", aborts(clock_ahead, HDMD_GENERALIZED));
    check("unfiled_event", aborts(unfiled, HDMD_STANDARD));
    check("stale_inverse", aborts(stale_inverse, HDMD_ALLPAIRS));
    check("clock_minus_inf", aborts(clock_minus_inf, HDMD_ALLPAIRS));
    check("flown_far", aborts(flown_far, HDMD_ALLPAIRS));
    check("nan_event", aborts(nan_event, HDMD_GENERALIZED));
    check("outside_box", aborts(outside_box, HDMD_ALLPAIRS));
    check("clean_hgrid", !aborts(nothing, HDMD_HGRID));
    check("wrong_cell_hgrid", aborts(wrong_cell_hgrid, HDMD_HGRID));
    return 0;
}
