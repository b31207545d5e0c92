/* tests/c/test_resize.c -- a disk that grows and shrinks across the small/large
 * boundary during a run (hdmd_sim_set_radius), for tests/test_extremes.py.
 *
 * Built and run by tests/test_extremes.py:
 *   gcc -std=c11 -O2 -Iengine/include tests/c/test_resize.c \
 *       engine/build/double/libhdmd.a -lm -o test_resize
 *   ./test_resize
 *
 * Scene: 300 disks of radius 0.3 in a 30 x 30 periodic box (generalized cells
 * of side 1 at s = 1: a disk is "small" while D < 1, i.e. r < 0.5).  Between
 * chunks of 400 collisions disk 0 follows a radius schedule that crosses the
 * boundary both ways and goes below the smallest radius of the system (which
 * makes the engine rebuild every large geometry):
 *
 *   0.3 -> 0.45 -> 0.55 -> 1.2 -> 2.5 -> 0.8 -> 0.49 -> 0.2 -> 0.05 -> 0.3
 *
 * Each new radius is capped at 99.9% of the room the disk has (nearest surface,
 * computed here by brute force from hdmd_sim_sync), so no resize can create an
 * overlap by itself.  The same schedule runs with allpairs (the reference: no
 * cells), generalized at s = 1 and s = 2, and generalized with the recheck
 * multiplicity.  Checked, and printed one `check NAME ok|FAIL detail` line each:
 *
 *   resize_ok          every hdmd_sim_set_radius call returned 0
 *   no_overlap         hdmd_sim_max_overlap <= 1e-12 (relative) after every chunk
 *   energy             kinetic energy conserved to 1e-12 (a resize changes no velocity)
 *   same_sequence      every method logged the same collisions (pairs and times,
 *                      bit for bit) as allpairs
 *   refuses_overlap    growing disk 0 into its nearest neighbour is refused with
 *                      HDMD_ESTATE, as hdmd.h documents (then nothing changed)
 *   refuses_half_box   a radius wider than half the box is refused
 *   hgrid_resize_ok, hgrid_same_sequence
 *                      the polydisperse scene under hgrid (issue 12), disk 0 on
 *                      the generalized schedule (it outgrows the top level: new
 *                      levels) and disk 1 on the standard one: allpairs against
 *                      hgrid with the recipe's levels and with 3 levels of
 *                      ratio 2
 *   hgrid_moves_level  a disk grown past its level's cells is in the next level,
 *                      one grown past the top level's gets a new top level
 *   standard_resize_ok, standard_same_sequence, standard_refuses_wider_than_cells
 *                      the same on a polydisperse scene (radii 0.14 .. 0.3) with
 *                      two disks shrinking and growing back within the standard
 *                      cells (schedule_std): allpairs, standard at cell factors
 *                      1 and 1.5, generalized at s = 3 and 6 (recheck), then a
 *                      disk wider than the standard cells refused
 *
 * Exit status 0 when all hold, 1 otherwise.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hdmd.h"

#define N 300
#define L 30.0
#define CHUNK 400

typedef struct {
    double *t;
    int64_t *i, *j;
    size_t n, cap;
} events;

static void on_collision(void *ctx, double t, size_t i, size_t j)
{
    events *e = ctx;
    if (e->n == e->cap) {
        e->cap = e->cap ? 2 * e->cap : 4096;
        e->t = realloc(e->t, e->cap * sizeof *e->t);
        e->i = realloc(e->i, e->cap * sizeof *e->i);
        e->j = realloc(e->j, e->cap * sizeof *e->j);
        if (!e->t || !e->i || !e->j) {
            fprintf(stderr, "out of memory\n");
            exit(2);
        }
    }
    e->t[e->n] = t;
    e->i[e->n] = (int64_t)i;
    e->j[e->n] = (int64_t)j;
    e->n++;
}

static uint64_t lcg(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return *s >> 11;
}

static double uni(uint64_t *s) { return (double)lcg(s) / 9007199254740992.0; }

/* a square lattice with random velocities: reproducible, no overlaps */
static int poly = 0; /* 1: radii 0.3, 0.22, 0.14, 0.26, 0.18 by turns (the standard-method section) */

static void make_state(hdmd_state *st)
{
    char err[256];
    if (hdmd_state_alloc(st, N, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        exit(2);
    }
    st->lx = st->ly = L;
    uint64_t seed = 12345;
    int side = 18; /* 18 x 18 >= 300 sites */
    double a = L / side;
    double px = 0, py = 0;
    for (size_t k = 0; k < N; k++) {
        st->id[k] = (int64_t)k;
        st->x[k] = (hdmd_real)((double)(k % side) * a + 0.5 * a);
        st->y[k] = (hdmd_real)((double)(k / side) * a + 0.5 * a);
        double ang = 2 * HDMD_PI * uni(&seed);
        st->vx[k] = (hdmd_real)cos(ang);
        st->vy[k] = (hdmd_real)sin(ang);
        static const double pr[5] = { 0.3, 0.22, 0.14, 0.26, 0.18 };
        st->radius[k] = (hdmd_real)(poly ? pr[k % 5] : 0.3);
        st->mass[k] = (hdmd_real)1.0;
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

/* room of disk i: the smallest distance to another disk's surface, and who */
static double room(const hdmd_state *st, size_t i, size_t *who)
{
    double best = 1e300;
    for (size_t k = 0; k < st->n; k++) {
        if (k == i) continue;
        double dx = wrapd((double)st->x[k] - (double)st->x[i]);
        double dy = wrapd((double)st->y[k] - (double)st->y[i]);
        double d = sqrt(dx * dx + dy * dy) - (double)st->radius[k];
        if (d < best) {
            best = d;
            if (who) *who = k;
        }
    }
    return best;
}

static int failures = 0;

static void check(const char *name, int ok, const char *detail)
{
    printf("check %s %s %s\n", name, ok ? "ok" : "FAIL", detail);
    if (!ok) failures++;
}

typedef struct {
    const char *name;
    hdmd_method method;
    double scale;
    hdmd_multiplicity mult;
    double cf;
    int levels;   /* hgrid: --levels (0: the recipe) */
    double ratio; /* hgrid: --level-ratio (0: the recipe) */
} variant;

static const double schedule_gen[] = { 0.45, 0.55, 1.2, 2.5, 0.8, 0.49, 0.2, 0.05, 0.3 };
/* the standard method's cells are sized for the largest disk at the start
 * (0.3: side 0.6), so under it disks only shrink and grow back within that;
 * disks 0 and 1 (radii 0.3, 0.22) follow these, below the smallest radius
 * (0.14) and back */
static const double schedule_std[] = { 0.2, 0.05, 0.28, 0.1, 0.3, 0.12, 0.25, 0.3, 0.08 };
static const double *schedule = schedule_gen;
static int resize_both = 0; /* also resize disk 1 (standard section) */
#define STEPS 18            /* two chunks per schedule entry */

static int run_variant(const variant *v, events *ev, double *max_ov, double *ke_drift, int *bad_resize, char *detail,
                       size_t dlen)
{
    char err[256];
    hdmd_state st;
    make_state(&st);
    hdmd_options opt;
    hdmd_options_default(&opt);
    opt.method = v->method;
    opt.scale = v->scale;
    opt.multiplicity = v->mult;
    if (v->cf >= 1) opt.cell_factor = v->cf;
    opt.hgrid_levels = v->levels;
    opt.hgrid_ratio = v->ratio;
    hdmd_sim *s;
    if (hdmd_sim_create(&s, &st, &opt, err, sizeof err)) {
        snprintf(detail, dlen, "%s: create: %s", v->name, err);
        hdmd_state_free(&st);
        return -1;
    }
    hdmd_sim_set_collision_hook(s, on_collision, ev);
    double ke0 = hdmd_sim_kinetic_energy(s);
    *max_ov = 0;
    *bad_resize = 0;
    for (int step = 0; step < STEPS; step++) {
        if (hdmd_sim_run(s, CHUNK, 0, err, sizeof err)) {
            snprintf(detail, dlen, "%s: run: %s", v->name, err);
            hdmd_sim_free(s);
            hdmd_state_free(&st);
            return -1;
        }
        size_t oi, oj;
        double ov = hdmd_sim_max_overlap(s, &oi, &oj);
        if (ov > *max_ov) *max_ov = ov;
        if (step % 2 == 1) {
            for (size_t who = 0; who <= (size_t)resize_both; who++) {
                double target = schedule[(step / 2 + 3 * who) % 9];
                hdmd_sim_sync(s, &st);
                double cap = 0.999 * room(&st, who, NULL);
                double r = target < cap ? target : cap;
                if (hdmd_sim_set_radius(s, who, r, err, sizeof err)) {
                    (*bad_resize)++;
                    fprintf(stderr, "%s: set_radius(%zu, %g): %s\n", v->name, who, r, err);
                }
            }
            ov = hdmd_sim_max_overlap(s, &oi, &oj);
            if (ov > *max_ov) *max_ov = ov;
        }
    }
    *ke_drift = fabs(hdmd_sim_kinetic_energy(s) - ke0) / ke0;
    hdmd_sim_free(s);
    hdmd_state_free(&st);
    return 0;
}

/* run every variant; the worst overlap and energy drift, resize and run failures */
static void run_all(const variant *vs, int nv, events *ev, double *worst_ov, double *worst_ke, int *bad_total,
                    int *run_fail)
{
    char detail[1024];
    *worst_ov = *worst_ke = 0;
    *bad_total = *run_fail = 0;
    for (int k = 0; k < nv; k++) {
        double ov, ke;
        int bad;
        detail[0] = 0;
        if (run_variant(&vs[k], &ev[k], &ov, &ke, &bad, detail, sizeof detail)) {
            printf("variant %s FAILED: %s\n", vs[k].name, detail);
            (*run_fail)++;
            continue;
        }
        printf("variant %s collisions=%zu max_overlap=%.3g ke_drift=%.3g resize_failures=%d\n", vs[k].name, ev[k].n, ov,
               ke, bad);
        if (ov > *worst_ov) *worst_ov = ov;
        if (ke > *worst_ke) *worst_ke = ke;
        *bad_total += bad;
    }
}

/* every variant logged the same collisions, bit for bit, as vs[0] */
static void check_same(const char *name, const variant *vs, events *ev, int nv)
{
    char detail[256];
    int same = 1;
    size_t first = 0;
    const char *who = "";
    for (int k = 1; k < nv && same; k++) {
        size_t n = ev[0].n < ev[k].n ? ev[0].n : ev[k].n;
        if (ev[0].n != ev[k].n) {
            same = 0;
            first = n;
            who = vs[k].name;
        }
        for (size_t q = 0; q < n; q++)
            if (ev[0].t[q] != ev[k].t[q] || ev[0].i[q] != ev[k].i[q] || ev[0].j[q] != ev[k].j[q]) {
                same = 0;
                first = q;
                who = vs[k].name;
                break;
            }
    }
    snprintf(detail, sizeof detail, same ? "collisions=%zu" : "first_difference=%zu variant=%s", same ? ev[0].n : first,
             who);
    check(name, same, detail);
}

/* Resizes under the standard method: a polydisperse scene, two disks
 * shrinking below the smallest radius and growing back (within the standard
 * cells), allpairs as the reference against standard (cell factors 1 and
 * 1.5) and generalized at s = 3 and 6; then a disk grown wider than the
 * standard cells is refused. */
static void standard_section(void)
{
    const variant vs[] = {
        { "std-allpairs", HDMD_ALLPAIRS, 1.0, HDMD_MULT_DEDUP, 0, 0, 0 },
        { "std-standard-cf1", HDMD_STANDARD, 1.0, HDMD_MULT_DEDUP, 1.0, 0, 0 },
        { "std-standard-cf1.5", HDMD_STANDARD, 1.0, HDMD_MULT_DEDUP, 1.5, 0, 0 },
        { "std-generalized-s3", HDMD_GENERALIZED, 3.0, HDMD_MULT_DEDUP, 0, 0, 0 },
        { "std-generalized-s6", HDMD_GENERALIZED, 6.0, HDMD_MULT_RECHECK, 0, 0, 0 },
    };
    enum { NV = sizeof vs / sizeof vs[0] };
    events ev[NV];
    memset(ev, 0, sizeof ev);
    char detail[1024];
    poly = 1;
    schedule = schedule_std;
    resize_both = 1;
    double worst_ov, worst_ke;
    int bad_total, run_fail;
    run_all(vs, NV, ev, &worst_ov, &worst_ke, &bad_total, &run_fail);
    snprintf(detail, sizeof detail, "runs_failed=%d resize_failures=%d max_overlap=%.3g ke_drift=%.3g", run_fail,
             bad_total, worst_ov, worst_ke);
    check("standard_resize_ok", run_fail == 0 && bad_total == 0 && worst_ov <= 1e-12 * 0.13 && worst_ke <= 1e-12,
          detail);
    check_same("standard_same_sequence", vs, ev, NV);
    {
        char err[256];
        hdmd_state st;
        make_state(&st);
        hdmd_options opt;
        hdmd_options_default(&opt);
        opt.method = HDMD_STANDARD;
        hdmd_sim *s;
        if (hdmd_sim_create(&s, &st, &opt, err, sizeof err)) {
            fprintf(stderr, "%s\n", err);
            exit(2);
        }
        int rc = hdmd_sim_set_radius(s, 2, 0.45, err, sizeof err);
        snprintf(detail, sizeof detail, "rc=%d: %s", rc, rc ? err : "accepted");
        check("standard_refuses_wider_than_cells", rc == HDMD_EINVAL, detail);
        hdmd_sim_free(s);
        hdmd_state_free(&st);
    }
    for (int k = 0; k < NV; k++) {
        free(ev[k].t);
        free(ev[k].i);
        free(ev[k].j);
    }
    poly = 0;
    schedule = schedule_gen;
    resize_both = 0;
}

/* hgrid (issue 12): resizes move a disk between levels, and past the top
 * level the levels are made again */
static void hgrid_section(void)
{
    const variant vs[] = {
        { "hg-allpairs", HDMD_ALLPAIRS, 1.0, HDMD_MULT_DEDUP, 0, 0, 0 },
        { "hg-recipe", HDMD_HGRID, 1.0, HDMD_MULT_DEDUP, 0, 0, 0 },
        { "hg-L3-r2", HDMD_HGRID, 1.0, HDMD_MULT_DEDUP, 0, 3, 2.0 },
    };
    enum { NV = sizeof vs / sizeof vs[0] };
    events ev[NV];
    memset(ev, 0, sizeof ev);
    char detail[1024];
    poly = 1;
    resize_both = 1;
    double worst_ov, worst_ke;
    int bad_total, run_fail;
    run_all(vs, NV, ev, &worst_ov, &worst_ke, &bad_total, &run_fail);
    snprintf(detail, sizeof detail, "runs_failed=%d resize_failures=%d max_overlap=%.3g ke_drift=%.3g", run_fail,
             bad_total, worst_ov, worst_ke);
    check("hgrid_resize_ok", run_fail == 0 && bad_total == 0 && worst_ov <= 1e-12 * 0.05 && worst_ke <= 1e-12, detail);
    check_same("hgrid_same_sequence", vs, ev, NV);
    {
        char err[256];
        hdmd_state st;
        make_state(&st);
        hdmd_options opt;
        hdmd_options_default(&opt);
        opt.method = HDMD_HGRID;
        opt.hgrid_levels = 3;
        opt.hgrid_ratio = 2.0; /* cells 0.15, 0.3, 0.6: radii none | 0.14 | 0.18 .. 0.3 */
        hdmd_sim *s;
        if (hdmd_sim_create(&s, &st, &opt, err, sizeof err)) {
            fprintf(stderr, "%s\n", err);
            exit(2);
        }
        size_t nx, ny, before[3], after[3];
        double cell;
        for (int k = 0; k < 3; k++) hdmd_sim_hgrid_level(s, k, &nx, &ny, &cell, &before[k]);
        int rc1 = hdmd_sim_set_radius(s, 2, 0.2, err, sizeof err); /* disk 2: 0.14, level 1 -> 2 */
        for (int k = 0; k < 3; k++) hdmd_sim_hgrid_level(s, k, &nx, &ny, &cell, &after[k]);
        int rc2 = hdmd_sim_set_radius(s, 3, 0.45, err, sizeof err); /* wider than the top level's 0.6 */
        int rc3 = hdmd_sim_run(s, 2000, 0, err, sizeof err);
        size_t oi, oj;
        double ov = hdmd_sim_max_overlap(s, &oi, &oj), top;
        int nlev = hdmd_sim_hgrid_levels(s);
        size_t topd;
        hdmd_sim_hgrid_level(s, nlev - 1, &nx, &ny, &top, &topd);
        snprintf(detail, sizeof detail,
                 "rc=%d,%d,%d level1 %zu->%zu level2 %zu->%zu levels=%d top_cell=%g overlap=%.3g: %s", rc1, rc2, rc3,
                 before[1], after[1], before[2], after[2], nlev, top, ov, (rc1 || rc2 || rc3) ? err : "");
        check("hgrid_moves_level",
              !rc1 && !rc2 && !rc3 && before[1] == after[1] + 1 && after[2] == before[2] + 1 && before[0] == 0 &&
                  nlev == 3 && top == 0.9 && ov <= 1e-12,
              detail);
        hdmd_sim_free(s);
        hdmd_state_free(&st);
    }
    for (int k = 0; k < NV; k++) {
        free(ev[k].t);
        free(ev[k].i);
        free(ev[k].j);
    }
    poly = 0;
    resize_both = 0;
}

int main(void)
{
    const variant vs[] = {
        { "allpairs", HDMD_ALLPAIRS, 1.0, HDMD_MULT_DEDUP, 0, 0, 0 },
        { "generalized-s1", HDMD_GENERALIZED, 1.0, HDMD_MULT_DEDUP, 0, 0, 0 },
        { "generalized-s2", HDMD_GENERALIZED, 2.0, HDMD_MULT_DEDUP, 0, 0, 0 },
        { "generalized-s1-recheck", HDMD_GENERALIZED, 1.0, HDMD_MULT_RECHECK, 0, 0, 0 },
    };
    enum { NV = sizeof vs / sizeof vs[0] };
    events ev[NV];
    memset(ev, 0, sizeof ev);
    char detail[1024];
    double worst_ov = 0, worst_ke = 0;
    int resize_fail = 0, run_fail = 0;
    run_all(vs, NV, ev, &worst_ov, &worst_ke, &resize_fail, &run_fail);
    snprintf(detail, sizeof detail, "runs_failed=%d", run_fail);
    check("runs", run_fail == 0, detail);
    snprintf(detail, sizeof detail, "failures=%d", resize_fail);
    check("resize_ok", resize_fail == 0, detail);
    /* relative to the smallest sum of radii that occurs (0.05 + 0.3) */
    snprintf(detail, sizeof detail, "max_overlap=%.3g", worst_ov);
    check("no_overlap", worst_ov <= 1e-12 * 0.35, detail);
    snprintf(detail, sizeof detail, "ke_drift=%.3g", worst_ke);
    check("energy", worst_ke <= 1e-12, detail);
    check_same("same_sequence", vs, ev, NV);
    standard_section();
    hgrid_section();

    /* past the edge: growing into a neighbour, wider than half the box */
    {
        char err[256];
        hdmd_state st;
        make_state(&st);
        hdmd_options opt;
        hdmd_options_default(&opt);
        hdmd_sim *s;
        if (hdmd_sim_create(&s, &st, &opt, err, sizeof err)) {
            fprintf(stderr, "%s\n", err);
            return 2;
        }
        hdmd_sim_run(s, 200, 0, err, sizeof err);
        hdmd_sim_sync(s, &st);
        size_t who_k = 0;
        double rm = room(&st, 0, &who_k);
        double r_before = (double)st.radius[0];
        int rc = hdmd_sim_set_radius(s, 0, rm + 0.1, err, sizeof err);
        size_t oi, oj;
        double ov = hdmd_sim_max_overlap(s, &oi, &oj);
        hdmd_sim_sync(s, &st);
        snprintf(detail, sizeof detail, "rc=%d (HDMD_ESTATE=%d) overlap_after=%.3g radius_after=%g (before %g): %s", rc,
                 HDMD_ESTATE, ov, (double)st.radius[0], r_before, rc ? err : "accepted");
        check("refuses_overlap", rc == HDMD_ESTATE && ov <= 1e-12 && (double)st.radius[0] == r_before, detail);
        rc = hdmd_sim_set_radius(s, 1, 0.6 * L, err, sizeof err);
        snprintf(detail, sizeof detail, "rc=%d: %s", rc, rc ? err : "accepted");
        check("refuses_half_box", rc != 0, detail);
        hdmd_sim_free(s);
        hdmd_state_free(&st);
    }
    for (int k = 0; k < NV; k++) {
        free(ev[k].t);
        free(ev[k].i);
        free(ev[k].j);
    }
    printf("%s\n", failures ? "FAILED" : "PASSED");
    return failures ? 1 : 0;
}
