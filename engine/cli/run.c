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
#include "observe/observe.h"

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
"  --crossing-scan C     what a large disk scans after a crossing: forward (the default with\n"
"                        symmetric hosts: complete there) or full (the default with the others)\n"
"  --reset-every N       collisions between time-origin resets (default 0: never)\n"
"  --hosts H             large-disk host cells: symmetric (default: the paper's sparse hosts, N =\n"
"                        the cells next to a host; safe), dense (every immersed cell; safe) or\n"
"                        sparse (the paper's rule: misses some large-large collisions)\n"
"  --queue Q             event calendar: calendar (default, bucketed O(1)) or heap4\n"
"  --kernel K            candidate kernel: auto (default: the widest this CPU runs), scalar, avx2\n"
"                        or avx512;\n"
"                        speed only, every kernel gives the same bits\n"
"  --observe LIST        comma list of observables (default pressure):\n"
"                          pressure  collisional virial -> pressure_Z in the summary\n"
"                          velocity  reduced-speed histogram vs 2D Maxwell-Boltzmann -> PREFIX.velocity.json\n"
"                          gr        pair correlation g(r), averaged over samples -> PREFIX.gr.json\n"
"                          overlap   overlaps (count by depth, deepest) at every sample -> PREFIX.overlap.json\n"
"                          frames    trajectory frames -> PREFIX.frames.xyz or PREFIX.frames.gsd\n"
"                          events    the event log -> PREFIX.events.csv (or --event-log FILE)\n"
"                          none      nothing (a pure collision-rate run)\n"
"  --observe-out PREFIX  where the observables' files go (required by velocity, gr, overlap, frames)\n"
"  --observe-every K     collisions between samples (default: n); samples are taken at the\n"
"                        start of the measurement, every K collisions and at its end\n"
"  --frames-format F     xyz (default: extended XYZ, every frame a state file) or gsd (hoomd schema)\n"
"  --gr-rmax R           g(r) range (default: 5 mean diameters, at most half the box)\n"
"  --gr-bins N           g(r) bins (default 200)\n"
"  --velocity-bins N     speed-histogram bins over u = 0 .. 6 (default 60)\n"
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

/* CPU time of this process: a rate that other load on the machine does not
 * dilute (the summary gives both). */
static double now_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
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

/* ---- observables (engine/observe/) --------------------------------------
 * Only what --observe names is set up; with none of velocity, gr, overlap,
 * frames the measurement runs exactly as without this code.  Samples are
 * taken between calls of hdmd_sim_run (run in chunks), which does not change
 * the event sequence. */
enum { OBS_PRESSURE = 1, OBS_VELOCITY = 2, OBS_GR = 4, OBS_OVERLAP = 8, OBS_FRAMES = 16, OBS_EVENTS = 32 };
#define OBS_SAMPLED (OBS_VELOCITY | OBS_GR | OBS_OVERLAP | OBS_FRAMES)

typedef struct observers {
    unsigned want;
    const char *prefix;
    int64_t every;                  /* 0: n                                  */
    hdmd_frames_format frames_format;
    double gr_rmax;
    int64_t gr_bins, velocity_bins;
    /* live */
    hdmd_sim *s;
    hdmd_state *st;
    char *path[4];                  /* velocity, gr, overlap, frames         */
    hdmd_speed_hist vel;
    hdmd_gr gr;
    hdmd_overlap_series ov;
    hdmd_frames fr;
    int have_vel, have_gr, have_ov, have_fr;
    int written[4];                 /* files renamed into place              */
    int64_t samples, last_sample;
    double seconds, cpu_seconds;    /* wall / CPU time spent sampling        */
} observers;

static const char *OBS_SUFFIX[4] = { ".velocity.json", ".gr.json", ".overlap.json", ".frames" };

static char *join(const char *a, const char *b, const char *c)
{
    size_t la = strlen(a), lb = strlen(b), lc = c ? strlen(c) : 0;
    char *r = malloc(la + lb + lc + 1);
    if (r) { memcpy(r, a, la); memcpy(r + la, b, lb); if (c) memcpy(r + la + lb, c, lc); r[la + lb + lc] = 0; }
    return r;
}

static int obs_parse(observers *o, const char *v, int *pressure)
{
    char buf[256];
    if (strlen(v) >= sizeof buf) { fprintf(stderr, "hdmd run: --observe: list too long\n"); return -1; }
    snprintf(buf, sizeof buf, "%s", v);
    o->want = 0;
    *pressure = 0;
    static const struct { const char *name; unsigned bit; } known[] = {
        {"pressure", OBS_PRESSURE}, {"velocity", OBS_VELOCITY}, {"gr", OBS_GR}, {"overlap", OBS_OVERLAP},
        {"frames", OBS_FRAMES}, {"events", OBS_EVENTS}, {"none", 0}};
    char *save = NULL;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        int found = 0;
        for (size_t k = 0; k < sizeof known / sizeof known[0]; k++)
            if (!strcmp(t, known[k].name)) { o->want |= known[k].bit; found = 1; }
        if (!found) {
            fprintf(stderr, "hdmd run: --observe: '%s' is not an observable this engine models "
                            "(known: pressure, velocity, gr, overlap, frames, events, none)\n", t);
            return -1;
        }
    }
    *pressure = (o->want & OBS_PRESSURE) != 0;
    return 0;
}

static int obs_sample(observers *o, int64_t collisions, char *err, size_t errlen)
{
    double t0 = now_monotonic(), c0 = now_cpu();
    int rc = HDMD_OK;
    hdmd_sim_sync(o->s, o->st);
    if (o->have_vel && (rc = hdmd_speed_hist_add(&o->vel, o->st, err, errlen))) goto done;
    if (o->have_gr && (rc = hdmd_gr_add(&o->gr, o->st, err, errlen))) goto done;
    if (o->have_ov && (rc = hdmd_overlap_add(&o->ov, o->st, (long long)collisions, err, errlen))) goto done;
    if (o->have_fr && (rc = hdmd_frames_add(&o->fr, o->st, (long long)collisions, err, errlen))) goto done;
    o->samples++;
    o->last_sample = collisions;
done:
    o->seconds += now_monotonic() - t0;
    o->cpu_seconds += now_cpu() - c0;
    return rc;
}

/* Set up what was asked for; 0, or the exit status (2: bad input) with the
 * message already printed. */
static int obs_open(observers *o, hdmd_sim *s, hdmd_state *st)
{
    char err[512];
    o->s = s;
    o->st = st;
    if (o->every <= 0) o->every = st->n > 0 ? (int64_t)st->n : 1;
    if (!(o->want & OBS_SAMPLED)) return 0;
    for (int k = 0; k < 4; k++) {
        if (!(o->want & (OBS_VELOCITY << k))) continue;
        o->path[k] = join(o->prefix, OBS_SUFFIX[k],
                          k == 3 ? (o->frames_format == HDMD_FRAMES_GSD ? ".gsd" : ".xyz") : NULL);
        if (!o->path[k]) { fprintf(stderr, "hdmd run: out of memory\n"); return 1; }
    }
    int rc = 0;
    if ((o->want & OBS_VELOCITY) &&
        !(rc = hdmd_speed_hist_init(&o->vel, (size_t)o->velocity_bins, 6.0, err, sizeof err)))
        o->have_vel = 1;
    if (!rc && (o->want & OBS_GR) &&
        !(rc = hdmd_gr_init(&o->gr, st, o->gr_rmax, (size_t)o->gr_bins, err, sizeof err)))
        o->have_gr = 1;
    if (!rc && (o->want & OBS_OVERLAP)) { hdmd_overlap_init(&o->ov); o->have_ov = 1; }
    if (!rc && (o->want & OBS_FRAMES) &&
        !(rc = hdmd_frames_open(&o->fr, o->path[3], o->frames_format, err, sizeof err)))
        o->have_fr = 1;
    if (rc) { fprintf(stderr, "hdmd run: --observe: %s\n", err); return rc == HDMD_EINVAL ? 2 : 1; }
    return 0;
}

static int obs_finish(observers *o)
{
    char err[512];
    int rc = 0;
    if (o->have_vel) {
        if ((rc = hdmd_speed_hist_write(&o->vel, o->path[0], err, sizeof err))) goto fail;
        o->written[0] = 1;
    }
    if (o->have_gr) {
        if ((rc = hdmd_gr_write(&o->gr, o->path[1], err, sizeof err))) goto fail;
        o->written[1] = 1;
    }
    if (o->have_ov) {
        if ((rc = hdmd_overlap_write(&o->ov, o->path[2], err, sizeof err))) goto fail;
        o->written[2] = 1;
    }
    if (o->have_fr) {
        o->have_fr = 0;
        if ((rc = hdmd_frames_finish(&o->fr, err, sizeof err))) goto fail;
        o->written[3] = 1;
    }
    return 0;
fail:
    fprintf(stderr, "hdmd run: --observe: %s\n", err);
    return -1;
}

/* Free everything; files this run renamed into place are removed when it
 * failed later (remove_files), so a failed run leaves no result behind. */
static void obs_free(observers *o, int remove_files)
{
    if (o->have_fr) hdmd_frames_abort(&o->fr);
    if (o->have_vel) hdmd_speed_hist_free(&o->vel);
    if (o->have_gr) hdmd_gr_free(&o->gr);
    if (o->have_ov) hdmd_overlap_free(&o->ov);
    for (int k = 0; k < 4; k++) {
        if (remove_files && o->written[k]) remove(o->path[k]);
        free(o->path[k]);
        o->path[k] = NULL;
    }
    o->have_fr = o->have_vel = o->have_gr = o->have_ov = 0;
}

static void obs_summary(const observers *o, hdmd_json *j)
{
    static const char *names[] = {"pressure", "velocity", "gr", "overlap", "frames", "events"};
    hdmd_json_open(j, "observe", '[');
    for (int k = 0; k < 6; k++) if (o->want & (1u << k)) hdmd_json_str(j, NULL, names[k]);
    hdmd_json_close(j, ']');
    hdmd_json_int(j, "observe_every", (long long)o->every);
    hdmd_json_int(j, "observe_samples", (long long)o->samples);
    hdmd_json_num(j, "observe_seconds", o->seconds);
    hdmd_json_num(j, "observe_cpu_seconds", o->cpu_seconds);
    hdmd_json_open(j, "observe_files", '{');
    static const char *keys[4] = {"velocity", "gr", "overlap", "frames"};
    for (int k = 0; k < 4; k++) if (o->path[k]) hdmd_json_str(j, keys[k], o->path[k]);
    hdmd_json_close(j, '}');
    if (o->have_vel) {
        hdmd_json_num(j, "velocity_ks_distance", hdmd_speed_hist_ks(&o->vel));
        double m2 = o->vel.m2 / o->vel.total, m4 = o->vel.m4 / o->vel.total;
        hdmd_json_num(j, "velocity_kurtosis_ratio", m4 / (m2 * m2));
    }
    if (o->have_gr) {
        double gc = hdmd_gr_contact(&o->gr);
        hdmd_json_num(j, "gr_contact", gc);
        hdmd_json_num(j, "gr_pressure_Z", 1.0 + 2.0 * o->gr.area_fraction * gc);
    }
    if (o->have_ov) {
        hdmd_json_num(j, "overlap_max_depth", o->ov.max_depth);
        hdmd_json_num(j, "overlap_max_depth_rel", o->ov.max_depth_rel);
        hdmd_json_open(j, "overlap_levels_rel", '[');
        for (int k = 0; k < HDMD_OVERLAP_LEVELS; k++) hdmd_json_num(j, NULL, hdmd_overlap_level(k));
        hdmd_json_close(j, ']');
        hdmd_json_open(j, "overlap_max_pairs", '[');
        for (int k = 0; k < HDMD_OVERLAP_LEVELS; k++) hdmd_json_int(j, NULL, o->ov.max_pairs[k]);
        hdmd_json_close(j, ']');
    }
    if (o->have_fr || (o->want & OBS_FRAMES)) hdmd_json_int(j, "frames_written", (long long)o->samples);
}

/* Run ncoll collisions in chunks, printing progress, honouring the wall
 * limit and sampling the observables (obs may be NULL) every obs->every
 * collisions.  Returns 0, or the engine's error code. */
static int run_phase(hdmd_sim *s, const char *phase, int64_t ncoll, double progress, double max_wall,
                     double t0, int *stopped, observers *obs, char *err, size_t errlen)
{
    int64_t done = 0;
    double last = t0;
    hdmd_counters c0;
    hdmd_sim_counters(s, &c0);
    const int sampling = obs && (obs->want & OBS_SAMPLED);
    while (done < ncoll) {
        int64_t chunk = ncoll - done;
        if ((progress > 0 || max_wall > 0) && chunk > 20000) chunk = 20000;
        if (sampling) {
            int64_t to_next = obs->every - done % obs->every;
            if (chunk > to_next) chunk = to_next;
        }
        hdmd_counters cb, ca;
        hdmd_sim_counters(s, &cb);
        int rc = hdmd_sim_run(s, chunk, 0, err, errlen);
        if (rc) return rc;
        hdmd_sim_counters(s, &ca);
        done += ca.collisions - cb.collisions;   /* fewer than chunk if the event limit hit */
        if (sampling && done % obs->every == 0 && (rc = obs_sample(obs, done, err, errlen))) return rc;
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
    int have_method = 0, have_scan = 0, quiet = 0;
    hdmd_options opt;
    hdmd_options_default(&opt);
    observers obs;
    memset(&obs, 0, sizeof obs);
    obs.want = OBS_PRESSURE;
    obs.gr_bins = 200;
    obs.velocity_bins = 60;
    char *events_path = NULL;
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
                                      "--reset-every", "--queue", "--kernel", "--hosts", "--observe", "--event-log", "--dump",
                                      "--summary", "--progress", "--max-wall", "--observe-out", "--observe-every",
                                      "--frames-format", "--gr-rmax", "--gr-bins", "--velocity-bins", NULL};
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
            have_scan = 1;
        } else if (!strcmp(a, "--hosts")) {
            if (hdmd_host_policy_parse(v, &opt.hosts)) {
                fprintf(stderr, "hdmd run: --hosts = '%s' is not symmetric, dense or sparse\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--kernel")) {
            if (hdmd_kernel_parse(v, &opt.kernel)) {
                fprintf(stderr, "hdmd run: --kernel = '%s' is not auto, scalar, avx2 or avx512\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--queue")) {
            if (!strcmp(v, "calendar")) opt.queue = HDMD_QUEUE_CALENDAR;
            else if (!strcmp(v, "heap4")) opt.queue = HDMD_QUEUE_HEAP4;
            else { fprintf(stderr, "hdmd run: --queue = '%s' is not calendar or heap4\n", v); return 2; }
        } else if (!strcmp(a, "--observe")) {
            if (obs_parse(&obs, v, &opt.observe_pressure)) return 2;
        } else if (!strcmp(a, "--observe-out")) {
            if (!*v) { fprintf(stderr, "hdmd run: --observe-out needs a non-empty prefix\n"); return 2; }
            obs.prefix = v;
        } else if (!strcmp(a, "--observe-every")) { if (parse_i64(a, v, 1, &obs.every)) return 2; }
        else if (!strcmp(a, "--gr-bins")) { if (parse_i64(a, v, 1, &obs.gr_bins)) return 2; }
        else if (!strcmp(a, "--velocity-bins")) { if (parse_i64(a, v, 1, &obs.velocity_bins)) return 2; }
        else if (!strcmp(a, "--gr-rmax")) {
            if (parse_real(a, v, &obs.gr_rmax) || !(obs.gr_rmax > 0)) {
                fprintf(stderr, "hdmd run: --gr-rmax = '%s' must be a positive number\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--frames-format")) {
            if (!strcmp(v, "xyz")) obs.frames_format = HDMD_FRAMES_XYZ;
            else if (!strcmp(v, "gsd")) obs.frames_format = HDMD_FRAMES_GSD;
            else { fprintf(stderr, "hdmd run: --frames-format = '%s' is not xyz or gsd\n", v); return 2; }
        }
    }
    if (!state_path) { fprintf(stderr, "hdmd run: --state is required (see hdmd run --help)\n"); return 2; }
    if (!have_method) { fprintf(stderr, "hdmd run: --method is required (allpairs, standard, generalized)\n"); return 2; }
    /* forward-only crossing scans are complete only with symmetric visibility
     * (geometry/cells.c): the other host rules rescan in full unless asked */
    if (!have_scan && opt.hosts != HDMD_HOSTS_SYMMETRIC) opt.crossing_scan = HDMD_SCAN_FULL;
    if (ncoll < 0) { fprintf(stderr, "hdmd run: --collisions is required\n"); return 2; }
    if ((obs.want & OBS_SAMPLED) && !obs.prefix) {
        fprintf(stderr, "hdmd run: --observe velocity, gr, overlap and frames write files: "
                        "give --observe-out PREFIX\n");
        return 2;
    }
    if ((obs.want & OBS_EVENTS) && !log_path) {
        if (!obs.prefix) {
            fprintf(stderr, "hdmd run: --observe events needs --observe-out PREFIX or --event-log FILE\n");
            return 2;
        }
        if (!(events_path = join(obs.prefix, ".events.csv", NULL))) return 1;
        log_path = events_path;
    }
    if (log_path) obs.want |= OBS_EVENTS;

    char err[512];
    hdmd_state st;
    int rc = hdmd_xyz_read(state_path, &st, err, sizeof err);
    /* a state that cannot be read -- missing, unreadable, malformed -- is bad input */
    if (rc) { fprintf(stderr, "hdmd run: %s\n", err); free(events_path); return rc == HDMD_ENOMEM ? 1 : 2; }
    if ((rc = hdmd_state_validate(&st, 1, 1e-9, err, sizeof err))) {
        fprintf(stderr, "hdmd run: %s: %s\n", state_path, err);
        hdmd_state_free(&st);
        free(events_path);
        return 2;
    }
    hdmd_sim *s;
    if ((rc = hdmd_sim_create(&s, &st, &opt, err, sizeof err))) {
        fprintf(stderr, "hdmd run: %s\n", err);
        hdmd_state_free(&st);
        free(events_path);
        return rc == HDMD_ENOMEM ? 1 : 2;
    }
    opt.kernel = hdmd_sim_kernel(s); /* the summary names the kernel that ran */
    /* return to run_phase now and then even when nothing collides, so that
     * --max-wall and --progress are honoured */
    hdmd_sim_set_event_limit(s, 1 << 20);
    int status = 1;
    char *log_tmp = NULL, *sum_tmp = NULL;
    event_log elog = { NULL, st.id, 0 };
    double t_start = now_monotonic();
    int stopped = 0;
    if (warmup > 0 && (rc = run_phase(s, "warm-up", warmup, progress, 0, t_start, &stopped, NULL, err, sizeof err))) {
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
    if ((rc = obs_open(&obs, s, &st))) { status = rc; goto out; }
    double ke0 = hdmd_sim_kinetic_energy(s), p0[2];
    hdmd_sim_momentum(s, p0);
    double t0 = now_monotonic(), cpu0 = now_cpu();
    if ((obs.want & OBS_SAMPLED) && (rc = obs_sample(&obs, 0, err, sizeof err))) {
        fprintf(stderr, "hdmd run: --observe: %s\n", err);
        goto out;
    }
    rc = run_phase(s, "measure", ncoll, progress, max_wall, t0, &stopped, &obs, err, sizeof err);
    if (!rc && (obs.want & OBS_SAMPLED)) {
        hdmd_counters cs;
        hdmd_sim_counters(s, &cs);
        if (cs.collisions != obs.last_sample) rc = obs_sample(&obs, cs.collisions, err, sizeof err);
    }
    double wall = now_monotonic() - t0, cpu = now_cpu() - cpu0;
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
    if (obs_finish(&obs)) goto out;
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
        hdmd_json_str(&j, "hosts", hdmd_host_policy_name(opt.hosts));
        hdmd_json_str(&j, "queue", opt.queue == HDMD_QUEUE_CALENDAR ? "calendar" : "heap4");
        hdmd_json_str(&j, "kernel", hdmd_kernel_name(opt.kernel));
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
        hdmd_json_int(&j, "refreshes", (long long)c.refreshes);
        hdmd_json_num(&j, "wall_seconds", wall);
        hdmd_json_num(&j, "collisions_per_minute", 60.0 * rate);
        hdmd_json_num(&j, "collisions_per_second", rate);
        hdmd_json_num(&j, "cpu_seconds", cpu);
        hdmd_json_num(&j, "collisions_per_cpu_second", cpu > 0 ? (double)c.collisions / cpu : NAN);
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
        obs_summary(&obs, &j);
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
    /* the dump last of the files that can fail, so that a failed summary or
     * log leaves no dump behind (hdmd_xyz_write renames it into place) */
    if (dump_path && (rc = hdmd_xyz_write(dump_path, &st, err, sizeof err))) {
        fprintf(stderr, "hdmd run: --dump: %s\n", err);
        goto out;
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
    obs_free(&obs, status != 0);
    free(events_path);
    hdmd_sim_free(s);
    hdmd_state_free(&st);
    return status;
}
