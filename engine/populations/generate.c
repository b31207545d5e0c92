/* populations/generate.c -- `hdmd generate`: a population by name or file
 * becomes a state file (docs/POPULATIONS.md, docs/INTERFACE.md).
 *
 * Invariants of every state this writes:
 *   - the diameters are exactly the population's (components in file order,
 *     ids 0..n-1 in that order);
 *   - no two disks overlap or touch: distance >= (r_i + r_j)(1 + HDMD_POP_GAP)
 *     in the stored numbers, checked independently just before writing;
 *   - total momentum zero (to rounding), kinetic energy sum 3/2 kT;
 *   - the same seed gives the same bytes: every random number comes from the
 *     seed through rng.c, one stream per purpose;
 *   - a failure writes nothing: the state (and the report) are written to
 *     FILE.tmp and renamed only when complete, and the report, which names
 *     the state, is renamed only after the state is in place.
 * Exit status: 0 ok, 2 bad input (message names the field and value), 1 any
 * other failure (including a packing that could not be reached).
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hdmd.h"
#include "cli/cli.h"
#include "io/json.h"
#include "populations/pop.h"

void hdmd_cli_generate_help(FILE *out)
{
    fputs(
"usage: hdmd generate --population NAME|FILE --seed K --out STATE.xyz [options]\n"
"\n"
"Makes a state: sizes from the population, positions by random sequential\n"
"insertion (largest disks first) or, where that cannot reach the density, by\n"
"compression under event-driven MD; speeds sqrt(3 kT/m) in random directions,\n"
"zero total momentum.  Units: docs/INTERFACE.md; populations: docs/POPULATIONS.md.\n"
"\n"
"  --population P        a built-in (mono, mono+1x50, mono+30lin, mono+200lin,\n"
"                        lognormal: Table 1 at scaling factor 1) or a population file\n"
"  --seed K              seed, an integer 0 .. 2^64-1; the same seed gives the same file\n"
"  --out FILE            the state, extended XYZ\n"
"  --placement M         auto (default: insertion, compression if that fails),\n"
"                        insert, or compress\n"
"  --max-insertion-attempts N   trials per disk in random insertion (default 100000;\n"
"                        10000 under auto before it turns to compression)\n"
"  --max-compression-collisions N   bound on the compression's effort\n"
"                        (default 4000 n + 1e7 collisions)\n"
"  --verify-growth       check for overlaps after every compression growth step\n"
"  --report FILE         JSON: area fraction reached, placement, compression cost\n"
"  --progress SEC        compression progress on stderr every SEC seconds (default 10, 0: off)\n"
"  --print-population    print the population as population-file text and exit\n"
"  --quiet               nothing on stderr but errors\n"
"\n"
"Exit status: 0 ok, 2 bad input (the message names the field), 1 other failure;\n"
"on failure no output file is written.\n", out);
}

static int parse_u64(const char *flag, const char *v, uint64_t lo, uint64_t *out)
{
    char *end;
    errno = 0;
    if (!*v || *v == '-' || *v == '+' || *v == ' ') goto bad;
    unsigned long long x = strtoull(v, &end, 10);
    if (end == v || *end || errno || x < lo) goto bad;
    *out = x;
    return 0;
bad:
    fprintf(stderr, "hdmd generate: %s = '%s' must be an integer in %llu .. 2^64-1\n", flag, v,
            (unsigned long long)lo);
    return -1;
}

static int parse_real(const char *flag, const char *v, double lo, double *out)
{
    char *end;
    errno = 0;
    double x = strtod(v, &end);
    if (end == v || *end || errno || !isfinite(x) || x < lo) {
        fprintf(stderr, "hdmd generate: %s = '%s' must be a number >= %g\n", flag, v, lo);
        return -1;
    }
    *out = x;
    return 0;
}

typedef struct {
    const char *population, *out, *report, *placement;
    uint64_t seed;
    int have_seed, quiet, verify, print;
    uint64_t max_insert, max_coll;
    double progress;
} gen_args;

static int parse_args(int argc, char **argv, gen_args *a)
{
    memset(a, 0, sizeof *a);
    a->placement = "auto";
    a->progress = 10;
    for (int k = 0; k < argc; k++) {
        const char *f = argv[k];
        if (!strcmp(f, "--help") || !strcmp(f, "-h")) { hdmd_cli_generate_help(stdout); return 1; }
        if (!strcmp(f, "--quiet")) { a->quiet = 1; continue; }
        if (!strcmp(f, "--verify-growth")) { a->verify = 1; continue; }
        if (!strcmp(f, "--print-population")) { a->print = 1; continue; }
        const char *takes[] = {"--population", "--seed", "--out", "--report", "--placement",
                               "--max-insertion-attempts", "--max-compression-collisions", "--progress"};
        int known = 0;
        for (size_t q = 0; q < sizeof takes / sizeof takes[0]; q++) known |= !strcmp(f, takes[q]);
        if (!known) {
            fprintf(stderr, "hdmd generate: unknown option '%s' (see hdmd generate --help)\n", f);
            return 2;
        }
        if (k + 1 >= argc) { fprintf(stderr, "hdmd generate: %s needs a value\n", f); return 2; }
        const char *v = argv[++k];
        if (!strcmp(f, "--population")) a->population = v;
        else if (!strcmp(f, "--out")) a->out = v;
        else if (!strcmp(f, "--report")) a->report = v;
        else if (!strcmp(f, "--placement")) {
            if (strcmp(v, "auto") && strcmp(v, "insert") && strcmp(v, "compress")) {
                fprintf(stderr, "hdmd generate: --placement = '%s' must be auto, insert or compress\n", v);
                return 2;
            }
            a->placement = v;
        } else if (!strcmp(f, "--seed")) {
            if (parse_u64(f, v, 0, &a->seed)) return 2;
            a->have_seed = 1;
        } else if (!strcmp(f, "--max-insertion-attempts")) {
            if (parse_u64(f, v, 1, &a->max_insert)) return 2;
        } else if (!strcmp(f, "--max-compression-collisions")) {
            if (parse_u64(f, v, 1, &a->max_coll) || a->max_coll > (uint64_t)INT64_MAX) return 2;
        } else if (!strcmp(f, "--progress")) {
            if (parse_real(f, v, 0, &a->progress)) return 2;
        }
    }
    if (!a->population) { fprintf(stderr, "hdmd generate: --population is required (see --help)\n"); return 2; }
    if (a->print) return 0;
    if (!a->have_seed) { fprintf(stderr, "hdmd generate: --seed is required (see --help)\n"); return 2; }
    if (!a->out) { fprintf(stderr, "hdmd generate: --out is required (see --help)\n"); return 2; }
    return 0;
}

/* Sample statistics of the diameters, for the report. */
typedef struct { double dmin, dmax, median, geo_mean, sigma_g; } dstats;

static int diameter_stats(size_t n, const double *d, dstats *s)
{
    double *c = malloc(n * sizeof *c);
    if (!c) return HDMD_ENOMEM;
    memcpy(c, d, n * sizeof *c);
    qsort(c, n, sizeof *c, hdmd_pop_cmp_double);
    s->dmin = c[0]; s->dmax = c[n - 1];
    s->median = n % 2 ? c[n / 2] : 0.5 * (c[n / 2 - 1] + c[n / 2]);
    double m = 0, v = 0;
    for (size_t i = 0; i < n; i++) m += log(c[i]);
    m /= (double)n;
    for (size_t i = 0; i < n; i++) v += (log(c[i]) - m) * (log(c[i]) - m);
    v /= (double)(n > 1 ? n - 1 : 1);
    s->geo_mean = exp(m); s->sigma_g = exp(sqrt(v));
    free(c);
    return 0;
}

typedef struct {
    const char *placement;            /* "insertion" or "compression" */
    hdmd_pop_insert_stats ins;
    int have_ins, have_comp;
    const char *insert_failure;       /* why auto turned to compression */
    hdmd_pop_compress_stats comp;
} placement_result;

/* Writes the report to TMP (path + ".tmp"); the caller renames it. */
static int write_report(const char *tmp, const gen_args *a, const hdmd_pop_spec *spec,
                        const hdmd_state *st, const hdmd_pop_units *u, const dstats *ds,
                        const placement_result *pr, double ke, const double p[2],
                        double seconds, char *err, size_t errlen)
{
    FILE *f = fopen(tmp, "w");
    if (!f) { snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno)); return HDMD_EIO; }
    hdmd_json j;
    hdmd_json_begin(&j, f);
    hdmd_json_str(&j, "population", spec->name);
    hdmd_json_str(&j, "population_source", hdmd_pop_builtin(a->population) ? "builtin" : a->population);
    /* 2^64-1 fits neither a double nor a long long: written by hand */
    hdmd_json_key(&j, "seed");
    fprintf(f, "%llu", (unsigned long long)a->seed);
    hdmd_json_str(&j, "out", a->out);
    hdmd_json_int(&j, "n", (long long)st->n);
    hdmd_json_num(&j, "lx", st->lx);
    hdmd_json_num(&j, "ly", st->ly);
    hdmd_json_num(&j, "area_fraction", hdmd_state_area_fraction(st));
    hdmd_json_open(&j, "diameters", '{');
    hdmd_json_num(&j, "min", ds->dmin);
    hdmd_json_num(&j, "max", ds->dmax);
    hdmd_json_num(&j, "median", ds->median);
    hdmd_json_num(&j, "geometric_mean", ds->geo_mean);
    hdmd_json_num(&j, "sigma_g", ds->sigma_g);
    hdmd_json_close(&j, '}');
    hdmd_json_str(&j, "placement", pr->placement);
    if (pr->have_ins) {
        hdmd_json_open(&j, "insertion", '{');
        hdmd_json_int(&j, "placed", (long long)pr->ins.placed);
        hdmd_json_int(&j, "attempts", (long long)pr->ins.attempts);
        hdmd_json_num(&j, "seconds", pr->ins.seconds);
        hdmd_json_str(&j, "failure", pr->insert_failure);
        hdmd_json_close(&j, '}');
    } else hdmd_json_null(&j, "insertion");
    if (pr->have_comp) {
        const hdmd_pop_compress_stats *c = &pr->comp;
        hdmd_json_open(&j, "compression", '{');
        hdmd_json_num(&j, "area_fraction_target", c->fraction_target);
        hdmd_json_num(&j, "area_fraction_reached", c->fraction_reached);
        hdmd_json_num(&j, "area_fraction_initial", c->fraction_initial);
        hdmd_json_num(&j, "initial_shrink_length", c->shrink_delta);
        hdmd_json_num(&j, "initial_shrink_factor", c->shrink);
        hdmd_json_int(&j, "collisions", (long long)c->collisions);
        hdmd_json_int(&j, "growth_steps", (long long)c->growth_steps);
        hdmd_json_int(&j, "verified_steps", (long long)c->verified_steps);
        hdmd_json_int(&j, "disks_crossing_cell_side", (long long)c->crossed_unit);
        hdmd_json_num(&j, "scale", c->scale);
        hdmd_json_num(&j, "seconds", c->seconds);
        hdmd_json_close(&j, '}');
    } else hdmd_json_null(&j, "compression");
    hdmd_json_num(&j, "temperature_K", spec->temperature_K);
    hdmd_json_num(&j, "kT", u->kT);
    hdmd_json_num(&j, "kinetic_energy", ke);
    hdmd_json_num(&j, "kT_kinetic", ke / (double)st->n);
    hdmd_json_open(&j, "momentum", '[');
    hdmd_json_num(&j, NULL, p[0]);
    hdmd_json_num(&j, NULL, p[1]);
    hdmd_json_close(&j, ']');
    hdmd_json_open(&j, "units", '{');
    hdmd_json_num(&j, "length_m", u->length_m);
    hdmd_json_num(&j, "mass_kg", u->mass_kg);
    hdmd_json_num(&j, "energy_J", u->energy_J);
    hdmd_json_num(&j, "time_s", u->time_s);
    hdmd_json_num(&j, "density_kg_m3", spec->density_kg_m3);
    hdmd_json_close(&j, '}');
    hdmd_json_num(&j, "seconds", seconds);
    hdmd_json_str(&j, "version", HDMD_VERSION);
    hdmd_json_end(&j);
    int bad = ferror(f);
    if (fclose(f) || bad) {
        snprintf(err, errlen, "%s: write failed", tmp);
        remove(tmp);
        return HDMD_EIO;
    }
    return 0;
}

/* exit status of an HDMD_E* code: bad input 2, anything else 1 */
static int exit_of(int rc) { return rc == HDMD_EINVAL || rc == HDMD_EFORMAT ? 2 : 1; }

int hdmd_cli_generate(int argc, char **argv)
{
    const double t0 = hdmd_pop_seconds();
    gen_args a;
    int rc = parse_args(argc, argv, &a);
    if (rc) return rc == 1 ? 0 : rc;
    char err[1024];
    hdmd_pop_spec spec;
    if ((rc = hdmd_pop_load(a.population, &spec, err, sizeof err))) {
        fprintf(stderr, "hdmd generate: %s\n", err);
        return rc == HDMD_ENOMEM ? 1 : 2;
    }
    if (a.print) { hdmd_pop_print(stdout, &spec); hdmd_pop_free(&spec); return 0; }

    const size_t n = hdmd_pop_count(&spec);
    int status = 1;
    hdmd_state st;
    int have_state = 0;
    char *report_tmp = NULL;
    double *d = malloc(n * sizeof *d), *r = malloc(n * sizeof *r), *m = malloc(n * sizeof *m);
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    double *vx = malloc(n * sizeof *vx), *vy = malloc(n * sizeof *vy);
    if (!d || !r || !m || !x || !y || !vx || !vy) { snprintf(err, sizeof err, "out of memory for %zu disks", n); goto fail; }

    /* sizes, in the stored precision from the start so that every check
     * below is a check of the numbers that will be written */
    hdmd_rng rng;
    hdmd_rng_seed(&rng, a.seed, HDMD_RNG_SIZES);
    if ((rc = hdmd_pop_diameters(&spec, &rng, d, err, sizeof err))) { status = exit_of(rc); goto fail; }
    double area = 0;
    for (size_t i = 0; i < n; i++) {
        r[i] = (double)(hdmd_real)(0.5 * d[i]);
        d[i] = 2.0 * r[i];
        m[i] = (double)(hdmd_real)(d[i] * d[i] * d[i]); /* m = D^3 in the mass unit */
        area += HDMD_POP_PI * r[i] * r[i];
    }
    const double phi = area / (spec.lx * spec.ly);
    if (!(phi < 1)) {
        snprintf(err, sizeof err, "%s: area fraction %.6f >= 1: the disks cannot fit in the box "
                 "(box = %.17g %.17g)", spec.name, phi, spec.lx, spec.ly);
        status = 2;
        goto fail;
    }

    /* positions */
    placement_result pr;
    memset(&pr, 0, sizeof pr);
    hdmd_rng_seed(&rng, a.seed, HDMD_RNG_PLACE);
    int try_insert = strcmp(a.placement, "compress") != 0;
    int may_compress = strcmp(a.placement, "insert") != 0;
    char insert_err[512] = "";
    int placed = 0;
    if (try_insert) {
        uint64_t per_disk = a.max_insert ? a.max_insert : may_compress ? 10000 : 100000;
        uint64_t total = 1000 * (uint64_t)n + 10000000;
        rc = hdmd_pop_insert(spec.lx, spec.ly, n, r, &rng, per_disk, total, x, y, &pr.ins,
                             insert_err, sizeof insert_err);
        pr.have_ins = 1;
        if (rc < 0) { snprintf(err, sizeof err, "%s", insert_err); goto fail; }
        if (rc == 0) { placed = 1; pr.placement = "insertion"; }
        else if (!may_compress) {
            snprintf(err, sizeof err, "%s; try --placement compress", insert_err);
            goto fail;
        } else pr.insert_failure = insert_err;
    }
    if (!placed) {
        hdmd_pop_compress_opts co;
        memset(&co, 0, sizeof co);
        co.max_collisions = (int64_t)a.max_coll;
        co.verify = a.verify;
        co.quiet = a.quiet;
        co.progress_seconds = a.progress;
        if (!a.quiet && pr.have_ins)
            fprintf(stderr, "hdmd generate: %s; compressing instead\n", insert_err);
        hdmd_rng_seed(&rng, a.seed, HDMD_RNG_COMPRESS);
        rc = hdmd_pop_compress(spec.lx, spec.ly, n, r, &rng, &co, x, y, &pr.comp, err, sizeof err);
        pr.have_comp = 1;
        if (rc) goto fail;
        pr.placement = "compression";
    }

    /* velocities and units */
    hdmd_pop_units u;
    hdmd_pop_units_of(&spec, &u);
    hdmd_rng_seed(&rng, a.seed, HDMD_RNG_VELO);
    if ((rc = hdmd_pop_velocities(n, d, m, u.kT, &rng, vx, vy, err, sizeof err))) { status = exit_of(rc); goto fail; }

    /* the state */
    if (hdmd_state_alloc(&st, n, err, sizeof err)) goto fail;
    have_state = 1;
    st.lx = spec.lx; st.ly = spec.ly; st.time = 0;
    for (size_t i = 0; i < n; i++) {
        st.id[i] = (int64_t)i;
        st.x[i] = (hdmd_real)x[i]; st.y[i] = (hdmd_real)y[i];
        st.vx[i] = (hdmd_real)vx[i]; st.vy[i] = (hdmd_real)vy[i];
        st.radius[i] = (hdmd_real)r[i]; st.mass[i] = (hdmd_real)m[i];
    }
    st.has_seed = 1;
    st.seed = a.seed;
    snprintf(st.population, sizeof st.population, "%s", spec.name);
    st.unit_length_m = u.length_m;
    st.temperature_K = spec.temperature_K;
    st.density_kg_m3 = spec.density_kg_m3;
    st.kT = u.kT;
    /* 2D kinetic temperature of the paper's 3D speeds: KE/N = 3/2 kT = kT_2D */
    snprintf(st.extra, sizeof st.extra,
             "unit_mass_kg=%.17g unit_time_s=%.17g unit_energy_J=%.17g "
             "kinetic_temperature_2d_K=%.17g placement=%s",
             u.mass_kg, u.time_s, u.energy_J, 1.5 * spec.temperature_K, pr.placement);

    /* the last gate: the engine's validation of the values, then the strict
     * gap check (stronger than validate's overlap test, so that one is off) */
    if ((rc = hdmd_state_validate(&st, 0, 0.0, err, sizeof err))) goto fail;
    double gap;
    size_t wi, wj;
    if (hdmd_pop_min_gap(st.lx, st.ly, n, st.x, st.y, st.radius, &gap, &wi, &wj)) {
        snprintf(err, sizeof err, "out of memory in the final check");
        goto fail;
    }
    if (!(gap >= HDMD_POP_GAP)) {
        snprintf(err, sizeof err, "final check: disks %zu and %zu at relative gap %.3g (needed >= %.3g); "
                 "nothing written", wi, wj, gap, HDMD_POP_GAP);
        goto fail;
    }
    long double ke = 0, px = 0, py = 0;
    for (size_t i = 0; i < n; i++) {
        ke += 0.5L * st.mass[i] * ((long double)st.vx[i] * st.vx[i] + (long double)st.vy[i] * st.vy[i]);
        px += (long double)st.mass[i] * st.vx[i];
        py += (long double)st.mass[i] * st.vy[i];
    }
    double p[2] = {(double)px, (double)py};
    dstats ds;
    if (diameter_stats(n, d, &ds)) { snprintf(err, sizeof err, "out of memory"); goto fail; }

    /* outputs: report to its tmp, state in place, then the report renamed */
    if (a.report) {
        size_t len = strlen(a.report);
        report_tmp = malloc(len + 5);
        if (!report_tmp) { snprintf(err, sizeof err, "out of memory"); goto fail; }
        memcpy(report_tmp, a.report, len); memcpy(report_tmp + len, ".tmp", 5);
        if (write_report(report_tmp, &a, &spec, &st, &u, &ds, &pr, (double)ke, p,
                         hdmd_pop_seconds() - t0, err, sizeof err)) {
            free(report_tmp); report_tmp = NULL;
            goto fail;
        }
    }
    if ((rc = hdmd_xyz_write(a.out, &st, err, sizeof err))) goto fail;
    if (report_tmp && rename(report_tmp, a.report)) {
        snprintf(err, sizeof err, "%s: cannot rename from %s: %s (the state %s was written)",
                 a.report, report_tmp, strerror(errno), a.out);
        goto fail;
    }
    if (!a.quiet) {
        fprintf(stderr, "hdmd generate: %s seed %llu: %zu disks, area fraction %.6f, %s",
                spec.name, (unsigned long long)a.seed, n, hdmd_state_area_fraction(&st), pr.placement);
        if (pr.have_comp)
            fprintf(stderr, " (%lld collisions, %lld growth steps, %.1f s)",
                    (long long)pr.comp.collisions, (long long)pr.comp.growth_steps, pr.comp.seconds);
        fprintf(stderr, ", %.2f s -> %s\n", hdmd_pop_seconds() - t0, a.out);
    }
    status = 0;
    goto done;
fail:
    fprintf(stderr, "hdmd generate: %s\n", err);
    if (report_tmp) remove(report_tmp);
done:
    free(report_tmp);
    if (have_state) hdmd_state_free(&st);
    hdmd_pop_free(&spec);
    free(d); free(r); free(m); free(x); free(y); free(vx); free(vy);
    return status;
}
