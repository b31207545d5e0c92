/* cli/run.c -- `hdmd run`: warm up, measure, write summary / log / dump.
 *
 * Output files are written as FILE.tmp and renamed only once the whole run
 * succeeded, so a failed run leaves nothing that looks like a result. */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include <time.h>
#include <sys/resource.h>

#include "hdmd.h"
#include "cli/cli.h"
#include "io/json.h"

static void run_help(FILE *out)
{
    fputs(
"usage: hdmd run --state IN.xyz --method allpairs|standard|generalized --collisions N [options]\n"
"\n"
"Simulates the state with the chosen candidate search.  Given no warm-up it\n"
"simulates exactly that state: nothing is rescaled or reshuffled.\n"
"\n"
"  --state FILE          initial state, extended XYZ (docs/INTERFACE.md)\n"
"  --method M            allpairs (reference), standard, generalized\n"
"  --collisions N        collisions in the measurement phase (N >= 0)\n"
"  --warmup N            collisions before measuring (default 0)\n"
"  --scale S             generalized: floor(L*S) cells per side (default 1)\n"
"  --cell-factor F       standard: cell side >= F * largest diameter, F >= 1 (default 1)\n"
"  --multiplicity P      dedup (default) or recheck: repeated large-disk candidates\n"
"  --root R              stable (default) or textbook collision-time root\n"
"  --crossing-scan C     full (default) or forward: what a large disk scans after a crossing\n"
"  --reset-every N       collisions between time-origin resets (default 0: never)\n"
"  --hosts H             large-disk host cells: dense (default, safe) or sparse (the paper's)\n"
"  --queue Q             event calendar: calendar (default, bucketed O(1)) or heap4\n"
"  --observe LIST        pressure (default) or none\n"
"  --event-log FILE      CSV time,i,j (file ids, i < j), one row per measured collision\n"
"  --dump FILE           final state, extended XYZ\n"
"  --summary FILE        JSON summary (keys in docs/INTERFACE.md)\n"
"  --progress SEC        a progress line on stderr every SEC wall seconds (default 0: off)\n"
"  --max-wall SEC        end the measurement after SEC wall seconds (default 0: no limit)\n"
"  --quiet               no closing line on stderr\n"
"\n"
"Exit status: 0 ok, 2 bad input (the message names the field), 1 other failure.\n",
        out);
}

static double now_monotonic(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int parse_i64(const char *flag, const char *v, int64_t lo, int64_t *out)
{
    char *end;
    errno = 0;
    long long x = strtoll(v, &end, 10);
    if (end == v || *end || errno || x < lo) {
        fprintf(stderr, "hdmd run: %s = '%s' must be an integer >= %lld\n", flag, v, (long long)lo);
        return -1;
    }
    *out = x;
    return 0;
}

static int parse_real(const char *flag, const char *v, double *out)
{
    char *end;
    errno = 0;
    double x = strtod(v, &end);
    if (end == v || *end || errno || !isfinite(x)) {
        fprintf(stderr, "hdmd run: %s = '%s' is not a finite number\n", flag, v);
        return -1;
    }
    *out = x;
    return 0;
}

typedef struct {
    FILE *f;
    const int64_t *id;
    int64_t rows;
} event_log;

static void log_collision(void *ctx, double t, size_t i, size_t j)
{
    event_log *l = ctx;
    int64_t a = l->id[i], b = l->id[j];
    fprintf(l->f, "%.17g,%lld,%lld\n", t, (long long)(a < b ? a : b), (long long)(a < b ? b : a));
    l->rows++;
}

static char *tmp_name(const char *path)
{
    size_t n = strlen(path);
    char *t = malloc(n + 5);
    if (t) { memcpy(t, path, n); memcpy(t + n, ".tmp", 5); }
    return t;
}

/* Run ncoll collisions in chunks, printing progress and honouring the wall
 * limit.  Returns 0, or the engine's error code. */
static int run_phase(hdmd_sim *s, const char *phase, int64_t ncoll, double progress, double max_wall,
                     double t0, int *stopped, char *err, size_t errlen)
{
    int64_t done = 0;
    double last = t0;
    hdmd_counters c0;
    hdmd_sim_counters(s, &c0);
    while (done < ncoll) {
        int64_t chunk = ncoll - done;
        if ((progress > 0 || max_wall > 0) && chunk > 20000) chunk = 20000;
        int rc = hdmd_sim_run(s, chunk, 0, err, errlen);
        if (rc) return rc;
        done += chunk;
        double t = now_monotonic();
        if (progress > 0 && t - last >= progress) {
            hdmd_counters c;
            hdmd_sim_counters(s, &c);
            fprintf(stderr, "hdmd run: %s %lld/%lld collisions (%.1f%%), %.3g collisions/s, t = %.6g\n",
                    phase, (long long)done, (long long)ncoll, 100.0 * (double)done / (double)ncoll,
                    (double)(c.collisions - c0.collisions) / (t - t0), hdmd_sim_time(s));
            last = t;
        }
        if (max_wall > 0 && t - t0 >= max_wall && done < ncoll) { *stopped = 1; break; }
    }
    return 0;
}

int hdmd_cli_run(int argc, char **argv)
{
    const char *state_path = NULL, *log_path = NULL, *dump_path = NULL, *summary_path = NULL;
    int64_t ncoll = -1, warmup = 0;
    double progress = 0, max_wall = 0;
    int have_method = 0, quiet = 0;
    hdmd_options opt;
    hdmd_options_default(&opt);
    for (int k = 0; k < argc; k++) {
        const char *a = argv[k];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { run_help(stdout); return 0; }
        if (!strcmp(a, "--quiet")) { quiet = 1; continue; }
        if (strncmp(a, "--", 2) != 0) {
            fprintf(stderr, "hdmd run: unexpected argument '%s' (see hdmd run --help)\n", a);
            return 2;
        }
        static const char *known[] = {"--state", "--method", "--collisions", "--warmup", "--scale",
                                      "--cell-factor", "--multiplicity", "--root", "--crossing-scan",
                                      "--reset-every", "--queue", "--hosts", "--observe", "--event-log", "--dump",
                                      "--summary", "--progress", "--max-wall", NULL};
        int ok = 0;
        for (int q = 0; known[q]; q++) if (!strcmp(a, known[q])) ok = 1;
        if (!ok) { fprintf(stderr, "hdmd run: unknown option '%s' (see hdmd run --help)\n", a); return 2; }
        if (k + 1 >= argc) { fprintf(stderr, "hdmd run: option '%s' needs a value\n", a); return 2; }
        const char *v = argv[++k];
        if (!strcmp(a, "--state")) state_path = v;
        else if (!strcmp(a, "--event-log")) log_path = v;
        else if (!strcmp(a, "--dump")) dump_path = v;
        else if (!strcmp(a, "--summary")) summary_path = v;
        else if (!strcmp(a, "--method")) {
            if (hdmd_method_parse(v, &opt.method)) {
                fprintf(stderr, "hdmd run: --method = '%s' is not one of allpairs, standard, generalized\n", v);
                return 2;
            }
            have_method = 1;
        } else if (!strcmp(a, "--collisions")) { if (parse_i64(a, v, 0, &ncoll)) return 2; }
        else if (!strcmp(a, "--warmup")) { if (parse_i64(a, v, 0, &warmup)) return 2; }
        else if (!strcmp(a, "--reset-every")) { if (parse_i64(a, v, 0, &opt.reset_every)) return 2; }
        else if (!strcmp(a, "--scale")) {
            if (parse_real(a, v, &opt.scale)) return 2;
            if (!(opt.scale > 0)) { fprintf(stderr, "hdmd run: --scale = '%s' must be positive\n", v); return 2; }
        } else if (!strcmp(a, "--cell-factor")) {
            if (parse_real(a, v, &opt.cell_factor)) return 2;
            if (!(opt.cell_factor >= 1)) { fprintf(stderr, "hdmd run: --cell-factor = '%s' must be >= 1\n", v); return 2; }
        } else if (!strcmp(a, "--progress")) {
            if (parse_real(a, v, &progress) || progress < 0) { fprintf(stderr, "hdmd run: --progress = '%s' must be >= 0\n", v); return 2; }
        } else if (!strcmp(a, "--max-wall")) {
            if (parse_real(a, v, &max_wall) || max_wall < 0) { fprintf(stderr, "hdmd run: --max-wall = '%s' must be >= 0\n", v); return 2; }
        } else if (!strcmp(a, "--multiplicity")) {
            if (!strcmp(v, "dedup")) opt.multiplicity = HDMD_MULT_DEDUP;
            else if (!strcmp(v, "recheck")) opt.multiplicity = HDMD_MULT_RECHECK;
            else { fprintf(stderr, "hdmd run: --multiplicity = '%s' is not dedup or recheck\n", v); return 2; }
        } else if (!strcmp(a, "--root")) {
            if (!strcmp(v, "stable")) opt.root = HDMD_ROOT_STABLE;
            else if (!strcmp(v, "textbook")) opt.root = HDMD_ROOT_TEXTBOOK;
            else { fprintf(stderr, "hdmd run: --root = '%s' is not stable or textbook\n", v); return 2; }
        } else if (!strcmp(a, "--crossing-scan")) {
            if (!strcmp(v, "full")) opt.crossing_scan = HDMD_SCAN_FULL;
            else if (!strcmp(v, "forward")) opt.crossing_scan = HDMD_SCAN_FORWARD;
            else { fprintf(stderr, "hdmd run: --crossing-scan = '%s' is not full or forward\n", v); return 2; }
        } else if (!strcmp(a, "--hosts")) {
            if (!strcmp(v, "dense")) opt.hosts = HDMD_HOSTS_DENSE;
            else if (!strcmp(v, "sparse")) opt.hosts = HDMD_HOSTS_SPARSE;
            else { fprintf(stderr, "hdmd run: --hosts = '%s' is not dense or sparse\n", v); return 2; }
        } else if (!strcmp(a, "--queue")) {
            if (!strcmp(v, "calendar")) opt.queue = HDMD_QUEUE_CALENDAR;
            else if (!strcmp(v, "heap4")) opt.queue = HDMD_QUEUE_HEAP4;
            else { fprintf(stderr, "hdmd run: --queue = '%s' is not calendar or heap4\n", v); return 2; }
        } else if (!strcmp(a, "--observe")) {
            opt.observe_pressure = 0;
            char buf[256];
            snprintf(buf, sizeof buf, "%s", v);
            for (char *t = strtok(buf, ","); t; t = strtok(NULL, ",")) {
                if (!strcmp(t, "pressure")) opt.observe_pressure = 1;
                else if (!strcmp(t, "none")) continue;
                else {
                    fprintf(stderr, "hdmd run: --observe: '%s' is not an observable this engine models "
                                    "(known: pressure, none; velocity histograms, pair correlation and "
                                    "GSD frames are not implemented)\n", t);
                    return 2;
                }
            }
        }
    }
    if (!state_path) { fprintf(stderr, "hdmd run: --state is required (see hdmd run --help)\n"); return 2; }
    if (!have_method) { fprintf(stderr, "hdmd run: --method is required (allpairs, standard, generalized)\n"); return 2; }
    if (ncoll < 0) { fprintf(stderr, "hdmd run: --collisions is required\n"); return 2; }

    char err[512];
    hdmd_state st;
    int rc = hdmd_xyz_read(state_path, &st, err, sizeof err);
    if (rc) { fprintf(stderr, "hdmd run: %s\n", err); return rc == HDMD_EIO ? 1 : 2; }
    if ((rc = hdmd_state_validate(&st, 1, 1e-9, err, sizeof err))) {
        fprintf(stderr, "hdmd run: %s: %s\n", state_path, err);
        hdmd_state_free(&st);
        return 2;
    }
    hdmd_sim *s;
    if ((rc = hdmd_sim_create(&s, &st, &opt, err, sizeof err))) {
        fprintf(stderr, "hdmd run: %s\n", err);
        hdmd_state_free(&st);
        return rc == HDMD_ENOMEM ? 1 : 2;
    }
    int status = 1;
    char *log_tmp = NULL, *sum_tmp = NULL;
    event_log elog = { NULL, st.id, 0 };
    double t_start = now_monotonic();
    int stopped = 0;
    if (warmup > 0 && (rc = run_phase(s, "warm-up", warmup, progress, 0, t_start, &stopped, err, sizeof err))) {
        fprintf(stderr, "hdmd run: warm-up: %s\n", err);
        goto out;
    }
    hdmd_counters cw;
    hdmd_sim_counters(s, &cw);
    hdmd_sim_reset_counters(s);
    if (log_path) {
        if (!(log_tmp = tmp_name(log_path)) || !(elog.f = fopen(log_tmp, "w"))) {
            fprintf(stderr, "hdmd run: --event-log %s: cannot write: %s\n", log_path, strerror(errno));
            goto out;
        }
        fputs("time,i,j\n", elog.f);
        hdmd_sim_set_collision_hook(s, log_collision, &elog);
    }
    double ke0 = hdmd_sim_kinetic_energy(s), p0[2];
    hdmd_sim_momentum(s, p0);
    double t0 = now_monotonic();
    rc = run_phase(s, "measure", ncoll, progress, max_wall, t0, &stopped, err, sizeof err);
    double wall = now_monotonic() - t0;
    if (rc) { fprintf(stderr, "hdmd run: %s\n", err); goto out; }
    hdmd_sim_set_collision_hook(s, NULL, NULL);
    hdmd_counters c;
    hdmd_sim_counters(s, &c);
    double ke1 = hdmd_sim_kinetic_energy(s), p1[2];
    hdmd_sim_momentum(s, p1);
    size_t oi = 0, oj = 0;
    hdmd_sim_sync(s, &st);
    size_t cells_x = hdmd_sim_cells_x(s), cells_y = hdmd_sim_cells_y(s);
    /* the simulation is done: free it before the final overlap check, which
     * builds its own grid, so that the two never sit in memory together */
    hdmd_sim_free(s);
    s = NULL;
    double overlap = NAN;
    if (hdmd_state_max_overlap(&st, &overlap, &oi, &oj)) overlap = NAN;
    double kT = ke1 / (double)st.n; /* 2D: KE = N kT */
    double Z = NAN;
    if (opt.observe_pressure && c.sim_time > 0)
        Z = 1.0 + c.virial / (2.0 * (double)st.n * kT * c.sim_time);
    double rate = wall > 0 ? (double)c.collisions / wall : NAN;

    if (elog.f) {
        int bad = ferror(elog.f);
        if (fclose(elog.f) || bad) { elog.f = NULL; fprintf(stderr, "hdmd run: --event-log: write failed\n"); goto out; }
        elog.f = NULL;
    }
    if (dump_path && (rc = hdmd_xyz_write(dump_path, &st, err, sizeof err))) {
        fprintf(stderr, "hdmd run: --dump: %s\n", err);
        goto out;
    }
    if (summary_path) {
        FILE *f;
        if (!(sum_tmp = tmp_name(summary_path)) || !(f = fopen(sum_tmp, "w"))) {
            fprintf(stderr, "hdmd run: --summary %s: cannot write: %s\n", summary_path, strerror(errno));
            goto out;
        }
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        hdmd_json j;
        hdmd_json_begin(&j, f);
        hdmd_json_str(&j, "method", hdmd_method_name(opt.method));
        hdmd_json_str(&j, "multiplicity", opt.multiplicity == HDMD_MULT_DEDUP ? "dedup" : "recheck");
        hdmd_json_str(&j, "root", opt.root == HDMD_ROOT_STABLE ? "stable" : "textbook");
        hdmd_json_str(&j, "crossing_scan", opt.crossing_scan == HDMD_SCAN_FULL ? "full" : "forward");
        hdmd_json_str(&j, "hosts", opt.hosts == HDMD_HOSTS_DENSE ? "dense" : "sparse");
        hdmd_json_str(&j, "queue", opt.queue == HDMD_QUEUE_CALENDAR ? "calendar" : "heap4");
        hdmd_json_int(&j, "reset_every", (long long)opt.reset_every);
        hdmd_json_int(&j, "n", (long long)st.n);
        hdmd_json_num(&j, "scale", opt.scale);
        hdmd_json_num(&j, "cell_factor", opt.cell_factor);
        hdmd_json_int(&j, "cells_per_side", (long long)cells_x);
        hdmd_json_int(&j, "cells_x", (long long)cells_x);
        hdmd_json_int(&j, "cells_y", (long long)cells_y);
        hdmd_json_num(&j, "box_x", st.lx);
        hdmd_json_num(&j, "box_y", st.ly);
        hdmd_json_num(&j, "area_fraction", hdmd_state_area_fraction(&st));
        hdmd_json_int(&j, "warmup_collisions", (long long)cw.collisions);
        hdmd_json_int(&j, "collisions", (long long)c.collisions);
        hdmd_json_int(&j, "cell_crossings", (long long)c.cell_crossings);
        hdmd_json_int(&j, "events", (long long)c.events);
        hdmd_json_int(&j, "pair_checks", (long long)c.pair_checks);
        hdmd_json_int(&j, "resets", (long long)c.resets);
        hdmd_json_num(&j, "wall_seconds", wall);
        hdmd_json_num(&j, "collisions_per_minute", 60.0 * rate);
        hdmd_json_num(&j, "collisions_per_second", rate);
        hdmd_json_num(&j, "sim_time", c.sim_time);
        hdmd_json_num(&j, "time_final", st.time);
        hdmd_json_num(&j, "kinetic_energy_initial", ke0);
        hdmd_json_num(&j, "kinetic_energy_final", ke1);
        hdmd_json_num(&j, "energy_drift_rel", ke0 > 0 ? (ke1 - ke0) / ke0 : NAN);
        hdmd_json_open(&j, "momentum_initial", '[');
        hdmd_json_num(&j, NULL, p0[0]); hdmd_json_num(&j, NULL, p0[1]);
        hdmd_json_close(&j, ']');
        hdmd_json_open(&j, "momentum_final", '[');
        hdmd_json_num(&j, NULL, p1[0]); hdmd_json_num(&j, NULL, p1[1]);
        hdmd_json_close(&j, ']');
        hdmd_json_num(&j, "max_overlap", overlap);
        hdmd_json_open(&j, "max_overlap_pair", '[');
        hdmd_json_int(&j, NULL, (long long)st.id[oi]); hdmd_json_int(&j, NULL, (long long)st.id[oj]);
        hdmd_json_close(&j, ']');
        hdmd_json_num(&j, "kT_kinetic", kT);
        hdmd_json_num(&j, "pressure_Z", Z);
        if (st.has_seed) hdmd_json_int(&j, "seed", (long long)st.seed); else hdmd_json_null(&j, "seed");
        hdmd_json_str(&j, "population", st.population[0] ? st.population : NULL);
        hdmd_json_str(&j, "state", state_path);
        hdmd_json_int(&j, "peak_rss_bytes", (long long)ru.ru_maxrss * 1024LL);
        hdmd_json_bool(&j, "stopped_by_wall_limit", stopped);
        hdmd_json_open(&j, "build", '{');
        hdmd_json_str(&j, "compiler", hdmd_build_compiler());
        hdmd_json_str(&j, "flags", hdmd_build_flags());
        hdmd_json_str(&j, "precision", HDMD_PRECISION_NAME);
        hdmd_json_str(&j, "revision", hdmd_build_revision());
        hdmd_json_str(&j, "version", HDMD_VERSION);
        hdmd_json_close(&j, '}');
        hdmd_json_end(&j);
        int bad = ferror(f);
        if (fclose(f) || bad) { fprintf(stderr, "hdmd run: --summary: write failed\n"); goto out; }
    }
    /* everything written: make it visible */
    if (log_tmp && rename(log_tmp, log_path)) { fprintf(stderr, "hdmd run: --event-log: rename failed\n"); goto out; }
    if (sum_tmp && rename(sum_tmp, summary_path)) { fprintf(stderr, "hdmd run: --summary: rename failed\n"); goto out; }
    free(log_tmp); free(sum_tmp);
    log_tmp = sum_tmp = NULL;
    if (!quiet)
        fprintf(stderr, "hdmd run: %s n=%zu cells=%zux%zu: %lld collisions in %.3f s = %.4g /s "
                        "(%.4g /min), max overlap %.3g%s\n",
                hdmd_method_name(opt.method), st.n, cells_x, cells_y,
                (long long)c.collisions, wall, rate, 60 * rate, overlap, stopped ? " [wall limit]" : "");
    status = 0;
out:
    if (elog.f) fclose(elog.f);
    if (log_tmp) remove(log_tmp);
    if (sum_tmp) remove(sum_tmp);
    free(log_tmp); free(sum_tmp);
    hdmd_sim_free(s);
    hdmd_state_free(&st);
    return status;
}
