/* cli/generate.c -- `hdmd generate`: a population by name or file becomes a
 * state file (docs/POPULATIONS.md, docs/INTERFACE.md).  The state itself is
 * made by the population library (populations/make.c states its
 * invariants); this is the command: options, outputs, exit status.
 *
 * Invariant: a failure writes nothing: the state (and the report) are
 * written to FILE.tmp and renamed only when complete, and the report, which
 * names the state, is renamed only after the state is in place.
 * Exit status: 0 ok, 2 bad input (message names the field and value), 1 any
 * other failure (including a packing that could not be reached).
 */
#include <stdlib.h>
#include <string.h>

#include "hdmd.h"
#include "cli/args.h"
#include "cli/cli.h"
#include "io/atomic.h"
#include "io/json.h"
#include "populations/pop.h"

void hdmd_cli_generate_help(FILE *out)
{
    fputs("usage: hdmd generate --population NAME|FILE --seed K --out STATE.xyz [options]\n"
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
          "on failure no output file is written.\n",
          out);
}

typedef struct {
    const char *population, *out, *report;
    uint64_t seed;
    int have_seed, print;
    hdmd_pop_make_opts make;
} gen_args;

/* The command line: 0, -1 (help printed: exit 0) or 2 (bad input). */
static int parse_args(int argc, char **argv, gen_args *a)
{
    static const char *const takes_value[] = { "--population",
                                               "--seed",
                                               "--out",
                                               "--report",
                                               "--placement",
                                               "--max-insertion-attempts",
                                               "--max-compression-collisions",
                                               "--progress",
                                               NULL };
    memset(a, 0, sizeof *a);
    a->make.placement = "auto";
    a->make.progress = 10;
    for (int k = 0; k < argc; k++) {
        const char *f = argv[k];
        if (!strcmp(f, "--help") || !strcmp(f, "-h")) {
            hdmd_cli_generate_help(stdout);
            return -1;
        }
        if (!strcmp(f, "--quiet")) {
            a->make.quiet = 1;
            continue;
        }
        if (!strcmp(f, "--verify-growth")) {
            a->make.verify = 1;
            continue;
        }
        if (!strcmp(f, "--print-population")) {
            a->print = 1;
            continue;
        }
        if (!hdmd_arg_known(f, takes_value)) {
            hdmd_cli_err("hdmd generate: unknown option '%s' (see hdmd generate --help)\n", f);
            return 2;
        }
        if (k + 1 >= argc) {
            hdmd_cli_err("hdmd generate: %s needs a value\n", f);
            return 2;
        }
        const char *v = argv[++k];
        if ((!strcmp(f, "--out") || !strcmp(f, "--report")) && hdmd_arg_file("generate", f, v)) return 2;
        if (!strcmp(f, "--population")) a->population = v;
        else if (!strcmp(f, "--out")) a->out = v;
        else if (!strcmp(f, "--report")) a->report = v;
        else if (!strcmp(f, "--placement")) {
            if (strcmp(v, "auto") && strcmp(v, "insert") && strcmp(v, "compress")) {
                hdmd_cli_err("hdmd generate: --placement = '%s' must be auto, insert or compress\n", v);
                return 2;
            }
            a->make.placement = v;
        } else if (!strcmp(f, "--seed")) {
            if (hdmd_arg_u64("generate", f, v, 0, &a->seed)) return 2;
            a->have_seed = 1;
        } else if (!strcmp(f, "--max-insertion-attempts")) {
            if (hdmd_arg_u64("generate", f, v, 1, &a->make.max_insert)) return 2;
        } else if (!strcmp(f, "--max-compression-collisions")) {
            int64_t mc; /* an int64 bound: hdmd_arg_i64 names a value past 2^63-1 (make fuzz) */
            if (hdmd_arg_i64("generate", f, v, 1, &mc)) return 2;
            a->make.max_coll = (uint64_t)mc;
        } else if (!strcmp(f, "--progress")) {
            if (hdmd_arg_real("generate", f, v, 0, 0, &a->make.progress)) return 2;
        }
    }
    if (!a->population) {
        hdmd_cli_err("hdmd generate: --population is required (see --help)\n");
        return 2;
    }
    if (a->print) return 0;
    if (!a->have_seed) {
        hdmd_cli_err("hdmd generate: --seed is required (see --help)\n");
        return 2;
    }
    if (!a->out) {
        hdmd_cli_err("hdmd generate: --out is required (see --help)\n");
        return 2;
    }
    return 0;
}

/* The report's keys (docs/POPULATIONS.md). */
static void report_json(hdmd_json *j, const gen_args *a, const hdmd_pop_spec *spec, const hdmd_state *st,
                        const hdmd_pop_made *made, double seconds)
{
    const hdmd_pop_units *u = &made->units;
    const hdmd_pop_dstats *ds = &made->diameters;
    hdmd_json_str(j, "population", spec->name);
    hdmd_json_str(j, "population_source", hdmd_pop_builtin(a->population) ? "builtin" : a->population);
    /* 2^64-1 fits neither a double nor a long long: written by hand */
    hdmd_json_key(j, "seed");
    fprintf(j->f, "%llu", (unsigned long long)a->seed);
    hdmd_json_str(j, "out", a->out);
    hdmd_json_int(j, "n", (long long)st->n);
    hdmd_json_num(j, "lx", st->lx);
    hdmd_json_num(j, "ly", st->ly);
    hdmd_json_num(j, "area_fraction", hdmd_state_area_fraction(st));
    hdmd_json_open(j, "diameters", '{');
    hdmd_json_num(j, "min", ds->dmin);
    hdmd_json_num(j, "max", ds->dmax);
    hdmd_json_num(j, "median", ds->median);
    hdmd_json_num(j, "geometric_mean", ds->geo_mean);
    hdmd_json_num(j, "sigma_g", ds->sigma_g);
    hdmd_json_close(j, '}');
    hdmd_json_str(j, "placement", made->placement);
    if (made->have_ins) {
        hdmd_json_open(j, "insertion", '{');
        hdmd_json_int(j, "placed", (long long)made->ins.placed);
        hdmd_json_int(j, "attempts", (long long)made->ins.attempts);
        hdmd_json_num(j, "seconds", made->ins.seconds);
        hdmd_json_str(j, "failure", made->insert_failure[0] ? made->insert_failure : NULL);
        hdmd_json_close(j, '}');
    } else hdmd_json_null(j, "insertion");
    if (made->have_comp) {
        const hdmd_pop_compress_stats *c = &made->comp;
        hdmd_json_open(j, "compression", '{');
        hdmd_json_num(j, "area_fraction_target", c->fraction_target);
        hdmd_json_num(j, "area_fraction_reached", c->fraction_reached);
        hdmd_json_num(j, "area_fraction_initial", c->fraction_initial);
        hdmd_json_num(j, "initial_shrink_length", c->shrink_delta);
        hdmd_json_num(j, "initial_shrink_factor", c->shrink);
        hdmd_json_int(j, "collisions", (long long)c->collisions);
        hdmd_json_int(j, "growth_steps", (long long)c->growth_steps);
        hdmd_json_int(j, "verified_steps", (long long)c->verified_steps);
        hdmd_json_int(j, "disks_crossing_cell_side", (long long)c->crossed_unit);
        hdmd_json_num(j, "scale", c->scale);
        hdmd_json_num(j, "seconds", c->seconds);
        hdmd_json_close(j, '}');
    } else hdmd_json_null(j, "compression");
    hdmd_json_num(j, "temperature_K", spec->temperature_K);
    hdmd_json_num(j, "kT", u->kT);
    hdmd_json_num(j, "kinetic_energy", made->kinetic_energy);
    hdmd_json_num(j, "kT_kinetic", made->kinetic_energy / (double)st->n);
    hdmd_json_open(j, "momentum", '[');
    hdmd_json_num(j, NULL, made->momentum[0]);
    hdmd_json_num(j, NULL, made->momentum[1]);
    hdmd_json_close(j, ']');
    hdmd_json_open(j, "units", '{');
    hdmd_json_num(j, "length_m", u->length_m);
    hdmd_json_num(j, "mass_kg", u->mass_kg);
    hdmd_json_num(j, "energy_J", u->energy_J);
    hdmd_json_num(j, "time_s", u->time_s);
    hdmd_json_num(j, "density_kg_m3", spec->density_kg_m3);
    hdmd_json_close(j, '}');
    hdmd_json_num(j, "seconds", seconds);
    hdmd_json_str(j, "version", HDMD_VERSION);
}

/* Outputs: the report complete under its temporary name, the state in place,
 * then the report renamed.  0 or an HDMD_E* code with err set. */
static int write_outputs(const gen_args *a, const hdmd_pop_spec *spec, const hdmd_state *st, const hdmd_pop_made *made,
                         double seconds, char *err, size_t errlen)
{
    char *report_tmp = NULL;
    int rc;
    if (a->report) {
        FILE *f;
        if ((rc = hdmd_atomic_open(a->report, &f, &report_tmp, err, errlen))) return rc;
        hdmd_json j;
        hdmd_json_begin(&j, f);
        report_json(&j, a, spec, st, made, seconds);
        hdmd_json_end(&j);
        if ((rc = hdmd_atomic_close(f, report_tmp, err, errlen))) {
            free(report_tmp);
            return rc;
        }
    }
    if ((rc = hdmd_xyz_write(a->out, st, err, errlen))) {
        if (report_tmp) remove(report_tmp);
    } else if (report_tmp && (rc = hdmd_atomic_rename(report_tmp, a->report, err, errlen))) {
        size_t k = strlen(err);
        snprintf(err + k, errlen - k, " (the state %s was written)", a->out);
    }
    free(report_tmp);
    return rc;
}

/* exit status of an HDMD_E* code: bad input 2, anything else 1 */
static int exit_of(int rc) { return rc == HDMD_EINVAL || rc == HDMD_EFORMAT ? 2 : 1; }

int hdmd_cli_generate(int argc, char **argv)
{
    const double t0 = hdmd_pop_seconds();
    gen_args a;
    int rc = parse_args(argc, argv, &a);
    if (rc) return rc < 0 ? 0 : rc;
    char err[1024];
    hdmd_pop_spec spec;
    if ((rc = hdmd_pop_load(a.population, &spec, err, sizeof err))) {
        hdmd_cli_err("hdmd generate: %s\n", err);
        return rc == HDMD_ENOMEM ? 1 : 2;
    }
    if (a.print) {
        hdmd_pop_print(stdout, &spec);
        hdmd_pop_free(&spec);
        return 0;
    }
    hdmd_state st;
    hdmd_pop_made made;
    if ((rc = hdmd_pop_make(&spec, a.seed, &a.make, &st, &made, err, sizeof err))) {
        hdmd_cli_err("hdmd generate: %s\n", err);
        hdmd_pop_free(&spec);
        return exit_of(rc);
    }
    int status = 0;
    if ((rc = write_outputs(&a, &spec, &st, &made, hdmd_pop_seconds() - t0, err, sizeof err))) {
        hdmd_cli_err("hdmd generate: %s\n", err);
        status = 1;
    } else if (!a.make.quiet) {
        hdmd_cli_err("hdmd generate: %s seed %llu: %zu disks, area fraction %.6f, %s", spec.name,
                     (unsigned long long)a.seed, st.n, hdmd_state_area_fraction(&st), made.placement);
        if (made.have_comp)
            hdmd_cli_err(" (%lld collisions, %lld growth steps, %.1f s)", (long long)made.comp.collisions,
                         (long long)made.comp.growth_steps, made.comp.seconds);
        hdmd_cli_err(", %.2f s -> %s\n", hdmd_pop_seconds() - t0, a.out);
    }
    hdmd_state_free(&st);
    hdmd_pop_free(&spec);
    return status;
}
