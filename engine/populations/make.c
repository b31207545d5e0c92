/* populations/make.c -- a population and a seed become a state: sizes,
 * placement, velocities, the final check (the library half of
 * `hdmd generate`; the command, its options and outputs are cli/generate.c).
 *
 * Invariants of every state this makes:
 *   - the diameters are exactly the population's (components in file order,
 *     ids 0..n-1 in that order);
 *   - no two disks overlap or touch: distance >= (r_i + r_j)(1 + HDMD_POP_GAP)
 *     in the stored numbers, checked independently before returning;
 *   - total momentum zero (to rounding), kinetic energy sum 3/2 kT;
 *   - the same seed gives the same numbers: every random number comes from
 *     the seed through rng.c, one stream per purpose.
 * Returns HDMD_OK; HDMD_EINVAL or HDMD_EFORMAT for a population that cannot
 * be made (bad input); HDMD_ESTATE when a packing could not be reached or the
 * final check failed; HDMD_ENOMEM.  err says why. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hdmd.h"
#include "populations/pop.h"

/* Sample statistics of the diameters, for the report. */
static int diameter_stats(size_t n, const double *d, hdmd_pop_dstats *s)
{
    double *c = malloc(n * sizeof *c);
    if (!c) return HDMD_ENOMEM;
    memcpy(c, d, n * sizeof *c);
    qsort(c, n, sizeof *c, hdmd_pop_cmp_double);
    s->dmin = c[0];
    s->dmax = c[n - 1];
    s->median = n % 2 ? c[n / 2] : 0.5 * (c[n / 2 - 1] + c[n / 2]);
    double m = 0, v = 0;
    for (size_t i = 0; i < n; i++) m += log(c[i]);
    m /= (double)n;
    for (size_t i = 0; i < n; i++) v += (log(c[i]) - m) * (log(c[i]) - m);
    v /= (double)(n > 1 ? n - 1 : 1);
    s->geo_mean = exp(m);
    s->sigma_g = exp(sqrt(v));
    free(c);
    return 0;
}

/* The working arrays of one make, freed together. */
typedef struct {
    double *d, *r, *m, *x, *y, *vx, *vy;
} arrays;

static void arrays_free(arrays *w)
{
    free(w->d);
    free(w->r);
    free(w->m);
    free(w->x);
    free(w->y);
    free(w->vx);
    free(w->vy);
}

static int arrays_alloc(arrays *w, size_t n)
{
    w->d = malloc(n * sizeof *w->d);
    w->r = malloc(n * sizeof *w->r);
    w->m = malloc(n * sizeof *w->m);
    w->x = malloc(n * sizeof *w->x);
    w->y = malloc(n * sizeof *w->y);
    w->vx = malloc(n * sizeof *w->vx);
    w->vy = malloc(n * sizeof *w->vy);
    return w->d && w->r && w->m && w->x && w->y && w->vx && w->vy ? 0 : HDMD_ENOMEM;
}

/* Sizes, in the stored precision from the start so that every check below is
 * a check of the numbers that will be written; masses m = D^3. */
static int make_sizes(const hdmd_pop_spec *spec, uint64_t seed, size_t n, arrays *w, char *err, size_t errlen)
{
    hdmd_rng rng;
    hdmd_rng_seed(&rng, seed, HDMD_RNG_SIZES);
    int rc = hdmd_pop_diameters(spec, &rng, w->d, err, errlen);
    if (rc) return rc;
    double area = 0;
    for (size_t i = 0; i < n; i++) {
        w->r[i] = (double)(hdmd_real)(0.5 * w->d[i]);
        w->d[i] = 2.0 * w->r[i];
        w->m[i] = (double)(hdmd_real)(w->d[i] * w->d[i] * w->d[i]); /* m = D^3 in the mass unit */
        area += HDMD_POP_PI * w->r[i] * w->r[i];
    }
    const double phi = area / (spec->lx * spec->ly);
    if (!(phi < 1)) {
        snprintf(err, errlen,
                 "%s: area fraction %.6f >= 1: the disks cannot fit in the box "
                 "(box = %.17g %.17g)",
                 spec->name, phi, spec->lx, spec->ly);
        return HDMD_EINVAL;
    }
    return 0;
}

/* The fastest disks (the lightest: m = D^3, speed sqrt(3 kT / m)) within
 * io/state.c's limit on velocity components (1e50; 1e49 here, for the drift
 * removal and the rescale after it), so that a too hot or too fine
 * population is refused naming its fields, not a disk of the state made from
 * it (a diameter of 1.2e-38 in a box of 60 gave speeds of 1e57). */
static int check_speeds(const hdmd_pop_spec *spec, size_t n, const arrays *w, double kT, char *err, size_t errlen)
{
    size_t lo = 0;
    for (size_t i = 1; i < n; i++)
        if (w->m[i] < w->m[lo]) lo = i;
    const double v = sqrt(3.0 * kT / w->m[lo]);
    /* the float build's own range ends below 1e50 */
    const double lim = sizeof(hdmd_real) < sizeof(double) ? 0.1 * FLT_MAX : 0.1 * HDMD_STATE_LIMIT;
    if (n && !(v <= lim)) {
        snprintf(err, errlen,
                 "%s: the smallest disks (diameter %.6g, mass D^3 = %.3g) would move at %.3g at "
                 "temperature_K = %.6g, above a state's limit of %.0e length units per time unit: "
                 "larger diameters or a lower temperature_K",
                 spec->name, w->d[lo], w->m[lo], v, spec->temperature_K, 10 * lim);
        return HDMD_EINVAL;
    }
    return 0;
}

/* Positions: random insertion, compression where that fails (o->placement). */
static int make_positions(const hdmd_pop_spec *spec, uint64_t seed, size_t n, const hdmd_pop_make_opts *o, arrays *w,
                          hdmd_pop_made *made, char *err, size_t errlen)
{
    hdmd_rng rng;
    hdmd_rng_seed(&rng, seed, HDMD_RNG_PLACE);
    const int try_insert = strcmp(o->placement, "compress") != 0;
    const int may_compress = strcmp(o->placement, "insert") != 0;
    if (try_insert) {
        uint64_t per_disk = o->max_insert ? o->max_insert : may_compress ? 10000 : 100000;
        uint64_t total = 1000 * (uint64_t)n + 10000000;
        int rc = hdmd_pop_insert(spec->lx, spec->ly, n, w->r, &rng, per_disk, total, w->x, w->y, &made->ins,
                                 made->insert_failure, sizeof made->insert_failure);
        made->have_ins = 1;
        if (rc < 0) {
            snprintf(err, errlen, "%s", made->insert_failure);
            return rc == HDMD_ENOMEM ? rc : HDMD_ESTATE;
        }
        if (rc == 0) {
            made->insert_failure[0] = 0;
            made->placement = "insertion";
            return 0;
        }
        if (!may_compress) {
            snprintf(err, errlen, "%s; try --placement compress", made->insert_failure);
            return HDMD_ESTATE;
        }
    }
    hdmd_pop_compress_opts co;
    memset(&co, 0, sizeof co);
    co.max_collisions = (int64_t)o->max_coll;
    co.verify = o->verify;
    co.quiet = o->quiet;
    co.progress_seconds = o->progress;
    if (!o->quiet && made->have_ins) fprintf(stderr, "hdmd generate: %s; compressing instead\n", made->insert_failure);
    hdmd_rng_seed(&rng, seed, HDMD_RNG_COMPRESS);
    int rc = hdmd_pop_compress(spec->lx, spec->ly, n, w->r, &rng, &co, w->x, w->y, &made->comp, err, errlen);
    made->have_comp = 1;
    if (rc) return rc == HDMD_ENOMEM ? rc : HDMD_ESTATE;
    made->placement = "compression";
    return 0;
}

/* The state from the arrays, with the population's header keys. */
static int make_state(const hdmd_pop_spec *spec, uint64_t seed, size_t n, const arrays *w, const hdmd_pop_made *made,
                      hdmd_state *st, char *err, size_t errlen)
{
    if (hdmd_state_alloc(st, n, err, errlen)) return HDMD_ENOMEM;
    st->lx = spec->lx;
    st->ly = spec->ly;
    st->time = 0;
    for (size_t i = 0; i < n; i++) {
        st->id[i] = (int64_t)i;
        st->x[i] = (hdmd_real)w->x[i];
        st->y[i] = (hdmd_real)w->y[i];
        st->vx[i] = (hdmd_real)w->vx[i];
        st->vy[i] = (hdmd_real)w->vy[i];
        st->radius[i] = (hdmd_real)w->r[i];
        st->mass[i] = (hdmd_real)w->m[i];
    }
    const hdmd_pop_units *u = &made->units;
    st->has_seed = 1;
    st->seed = seed;
    snprintf(st->population, sizeof st->population, "%s", spec->name);
    st->unit_length_m = u->length_m;
    st->temperature_K = spec->temperature_K;
    st->density_kg_m3 = spec->density_kg_m3;
    st->kT = u->kT;
    /* 2D kinetic temperature of the paper's 3D speeds: KE/N = 3/2 kT = kT_2D */
    snprintf(st->extra, sizeof st->extra,
             "unit_mass_kg=%.17g unit_time_s=%.17g unit_energy_J=%.17g "
             "kinetic_temperature_2d_K=%.17g placement=%s",
             u->mass_kg, u->time_s, u->energy_J, 1.5 * spec->temperature_K, made->placement);
    return 0;
}

/* The last gate: the engine's validation of the values, then the strict gap
 * check (stronger than validate's overlap test, so that one is off). */
static int final_check(const hdmd_state *st, char *err, size_t errlen)
{
    /* a value out of the engine's range (box 1e300, ...) is bad input: EINVAL, exit 2 */
    int rc = hdmd_state_validate(st, 0, 0.0, err, errlen);
    if (rc) return rc;
    double gap;
    size_t wi, wj;
    if (hdmd_pop_min_gap(st->lx, st->ly, st->n, st->x, st->y, st->radius, &gap, &wi, &wj)) {
        snprintf(err, errlen, "out of memory in the final check");
        return HDMD_ENOMEM;
    }
    if (!(gap >= HDMD_POP_GAP)) {
        snprintf(err, errlen,
                 "final check: disks %zu and %zu at relative gap %.3g (needed >= %.3g); "
                 "nothing written",
                 wi, wj, gap, HDMD_POP_GAP);
        return HDMD_ESTATE;
    }
    return 0;
}

int hdmd_pop_make(const hdmd_pop_spec *spec, uint64_t seed, const hdmd_pop_make_opts *o, hdmd_state *st,
                  hdmd_pop_made *made, char *err, size_t errlen)
{
    const size_t n = hdmd_pop_count(spec);
    memset(made, 0, sizeof *made);
    memset(st, 0, sizeof *st);
    arrays w;
    int rc = arrays_alloc(&w, n);
    int have_state = 0;
    if (rc) {
        snprintf(err, errlen, "out of memory for %zu disks", n);
        goto done;
    }
    if ((rc = make_sizes(spec, seed, n, &w, err, errlen))) goto done;
    hdmd_pop_units_of(spec, &made->units); /* before placement: a refusal should not wait for it */
    if ((rc = check_speeds(spec, n, &w, made->units.kT, err, errlen))) goto done;
    if ((rc = make_positions(spec, seed, n, o, &w, made, err, errlen))) goto done;
    hdmd_rng rng;
    hdmd_rng_seed(&rng, seed, HDMD_RNG_VELO);
    if ((rc = hdmd_pop_velocities(n, w.d, w.m, made->units.kT, &rng, w.vx, w.vy, err, errlen))) goto done;
    if ((rc = make_state(spec, seed, n, &w, made, st, err, errlen))) goto done;
    have_state = 1;
    if ((rc = final_check(st, err, errlen))) goto done;
    long double ke = 0, px = 0, py = 0;
    for (size_t i = 0; i < n; i++) {
        ke += 0.5L * st->mass[i] * ((long double)st->vx[i] * st->vx[i] + (long double)st->vy[i] * st->vy[i]);
        px += (long double)st->mass[i] * st->vx[i];
        py += (long double)st->mass[i] * st->vy[i];
    }
    made->kinetic_energy = (double)ke;
    made->momentum[0] = (double)px;
    made->momentum[1] = (double)py;
    if (diameter_stats(n, w.d, &made->diameters)) {
        snprintf(err, errlen, "out of memory");
        rc = HDMD_ENOMEM;
    }
done:
    if (rc && have_state) hdmd_state_free(st);
    arrays_free(&w);
    return rc;
}
