/* cli/run.c -- `hdmd run`: warm up, measure, write summary / log / dump.
 *
 * Output files are written as FILE.tmp and renamed only once the whole run
 * succeeded, so a failed run leaves nothing that looks like a result. */
#define _GNU_SOURCE
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include <signal.h>
#include <time.h>
#include <sys/resource.h>

#include "hdmd.h"
#include "cli/args.h"
#include "cli/cli.h"
#include "io/atomic.h"
#include "io/json.h"
#include "observe/observe.h"

static void run_help(FILE *out)
{
    fputs(
        "usage: hdmd run --state IN.xyz --method allpairs|standard|generalized|hgrid --collisions N [options]\n"
        "\n"
        "Simulates the state with the chosen candidate search.  Given no warm-up it\n"
        "simulates exactly that state: nothing is rescaled or reshuffled.\n"
        "\n"
        "  --state FILE          initial state, extended XYZ (docs/INTERFACE.md)\n"
        "  --method M            allpairs (reference), standard, generalized, hgrid (hierarchical grid)\n"
        "  --collisions N        collisions in the measurement phase (N >= 0)\n"
        "  --warmup N            collisions before measuring (default 0)\n"
        "  --scale S|auto        generalized: floor(L*S) cells per side (default 1); auto: the cost model's pick\n"
        "  --cell-factor F|auto  standard: cell side >= F * largest diameter, F >= 1 (default 1); auto: the model's\n"
        "  --levels K            hgrid: levels, 1 .. 32 (default: the Krijgsman-Ogarko-Luding recipe)\n"
        "  --level-ratio R       hgrid: cell side of a level over the next finer one, R > 1 (default:\n"
        "                        the recipe; the top level's cells hold the largest diameter)\n"
        "  --multiplicity P      dedup (default) or recheck: repeated large-disk candidates\n"
        "  --root R              stable (default) or textbook collision-time root\n"
        "  --crossing-scan C     what a large disk scans after a crossing: auto (default: forward with\n"
        "                        symmetric hosts, where it is complete, full with the others), forward\n"
        "                        or full\n"
        "  --reset-every N       collisions between time-origin resets (default 0: never)\n"
        "  --hosts H             large-disk host cells: symmetric (default: the paper's sparse hosts, N =\n"
        "                        the cells next to a host; safe), dense (every immersed cell; safe) or\n"
        "                        sparse (the paper's rule: misses some large-large collisions)\n"
        "  --queue Q             event calendar: calendar (default, bucketed O(1)) or heap4\n"
        "  --kernel K            candidate kernel: auto (default: the widest this CPU runs), scalar,\n"
        "                        avx2 or avx512; speed only, every kernel gives the same bits\n"
        "  --small-scan S        a small disk's scan of its 3x3 block after a collision: auto (default:\n"
        "                        batch when the small disks' blocks hold 3.5 others or more on average),\n"
        "                        direct (each candidate predicted at once) or batch (gathered, then\n"
        "                        predicted by the kernel); speed only, the same bits\n"
        "  --observe LIST        comma list of observables (default pressure):\n"
        "                          pressure  collisional virial -> pressure_Z in the summary\n"
        "                          velocity  reduced-speed histogram vs 2D Maxwell-Boltzmann -> PREFIX.velocity.json\n"
        "                          gr        pair correlation g(r), averaged over samples -> PREFIX.gr.json\n"
        "                          overlap   overlaps (count by depth, deepest) at every sample -> "
        "PREFIX.overlap.json\n"
        "                          frames    trajectory frames -> PREFIX.frames.xyz or PREFIX.frames.gsd\n"
        "                          series    a row per sample: time, collisions, events, CPU/wall seconds, disks,\n"
        "                                    largest diameter, area fraction, KE, pressure over the interval\n"
        "                                    -> PREFIX.series.csv (implies the virial, as pressure)\n"
        "                          events    the event log -> PREFIX.events.csv (or --event-log FILE)\n"
        "                          none      nothing (a pure collision-rate run)\n"
        "  --observe-out PREFIX  where the observables' files go (required by velocity, gr, overlap, frames,\n"
        "                        series)\n"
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
        "  --grow G              grow every disk: r_i(t) = r_i(0) (1 + G t), G > 0 (Lubachevsky-Stillinger;\n"
        "                        docs/ENGINE.md, \"Growth\"): kinetic energy restored at every growth step\n"
        "  --until-pressure P    with --grow: stop at the first growth step whose window's reduced\n"
        "                        pressure Z exceeds P (P > 0)\n"
        "  --coagulate           every contact merges the pair into one disk at their centre of mass (mass,\n"
        "                        momentum and D^3 conserved, cascades until no overlap); starts after the\n"
        "                        warm-up; --collisions then counts contacts; the standard method rebuilds\n"
        "                        its grid when a disk outgrows the cells (docs/COAGULATION.md)\n"
        "  --thermostat          with --coagulate: a merged disk gets a Maxwell-Boltzmann velocity at the\n"
        "                        kinetic temperature of the measurement's start (a carrier gas)\n"
        "  --seed S              the thermostat's random stream (default: the state's seed, else 0)\n"
        "  --until-disks M       with --coagulate: stop once M disks are left (1 <= M < n; --collisions\n"
        "                        may then be left out)\n"
        "  --merge-log FILE      with --coagulate: CSV time,i,j,diameter, one row per merge (i the survivor,\n"
        "                        j the disk it absorbed: ids of the initial state file)\n"
        "  --checkpoint FILE     keep a checkpoint in FILE (written atomically every --checkpoint-every\n"
        "                        collisions of the run, and when SIGTERM or SIGINT arrives: the run\n"
        "                        then stops cleanly, see exit status 3); removed when the run completes\n"
        "  --checkpoint-every K  collisions of the run (warm-up included) between checkpoints (default 0:\n"
        "                        only at a signal or --stop-after)\n"
        "  --stop-after N        stop, as at a signal, once the run (warm-up included, all processes) has\n"
        "                        N collisions\n"
        "  --resume FILE         continue the run saved in FILE toward its original targets: the same\n"
        "                        events, bit for bit; the event log continues in its file (docs/INTERFACE.md).\n"
        "                        Give only outputs and checkpoint flags with it (--summary, --dump,\n"
        "                        --checkpoint [default FILE], --checkpoint-every [default: as saved],\n"
        "                        --stop-after, --progress, --max-wall, --quiet), --kernel and\n"
        "                        --small-scan (speed only)\n"
        "\n"
        "Exit status: 0 ok, 2 bad input (the message names the field), 1 other failure,\n"
        "3 stopped before the targets by a signal or --stop-after, checkpoint written.\n",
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

typedef struct {
    FILE *f;
    const int64_t *id;
    int64_t rows;
} event_log;

/* coagulation (issue 13): the merge log; id is a copy of the initial
 * state's ids (hdmd_sim_sync compacts the state's own as disks merge) */
typedef struct {
    FILE *f;
    int64_t *id;
    int64_t rows;
} merge_log;

static void log_merge(void *ctx, double t, size_t i, size_t j, double d_new)
{
    merge_log *l = ctx;
    if (l->f) fprintf(l->f, "%.17g,%lld,%lld,%.17g\n", t, (long long)l->id[i], (long long)l->id[j], d_new);
    l->rows++;
}

static void log_collision(void *ctx, double t, size_t i, size_t j)
{
    event_log *l = ctx;
    int64_t a = l->id[i], b = l->id[j];
    fprintf(l->f, "%.17g,%lld,%lld\n", t, (long long)(a < b ? a : b), (long long)(a < b ? b : a));
    l->rows++;
}

/* ---- observables (engine/observe/) --------------------------------------
 * Only what --observe names is set up; with none of velocity, gr, overlap,
 * frames the measurement runs exactly as without this code.  Samples are
 * taken between calls of hdmd_sim_run (run in chunks), which does not change
 * the event sequence. */
enum {
    OBS_PRESSURE = 1,
    OBS_VELOCITY = 2,
    OBS_GR = 4,
    OBS_OVERLAP = 8,
    OBS_FRAMES = 16,
    OBS_EVENTS = 32,
    OBS_SERIES = 64
};
#define OBS_SAMPLED (OBS_VELOCITY | OBS_GR | OBS_OVERLAP | OBS_FRAMES | OBS_SERIES)
/* the files: velocity, gr, overlap, frames, series (bits 1..4 and 6) */
enum { OBS_FILES = 5 };
static const unsigned OBS_FILE_BIT[OBS_FILES] = { OBS_VELOCITY, OBS_GR, OBS_OVERLAP, OBS_FRAMES, OBS_SERIES };

typedef struct observers {
    unsigned want;
    const char *prefix;
    char *prefix_owned; /* a resumed run's prefix, from its checkpoint */
    int64_t every;      /* 0: n                                  */
    hdmd_frames_format frames_format;
    double gr_rmax;
    int64_t gr_bins, velocity_bins;
    /* live */
    hdmd_sim *s;
    hdmd_state *st;
    char *path[OBS_FILES]; /* velocity, gr, overlap, frames, series */
    hdmd_speed_hist vel;
    hdmd_gr gr;
    hdmd_overlap_series ov;
    hdmd_frames fr;
    hdmd_series se;
    int have_vel, have_gr, have_ov, have_fr, have_se;
    int written[OBS_FILES]; /* files renamed into place            */
    int64_t samples, last_sample;
    double seconds, cpu_seconds; /* wall / CPU time spent sampling (over the run's processes) */
    /* the measurement's seconds so far, for the series: earlier processes'
     * (base), this one's since t0 / cpu0, less the time spent on checkpoints */
    double wall_base, cpu_base, t0, cpu0;
    const double *ck_wall, *ck_cpu; /* NULL without checkpoints */
} observers;

static const char *const OBS_SUFFIX[OBS_FILES] = { ".velocity.json", ".gr.json", ".overlap.json", ".frames",
                                                   ".series.csv" };

static char *join(const char *a, const char *b, const char *c)
{
    size_t la = strlen(a), lb = strlen(b), lc = c ? strlen(c) : 0;
    char *r = malloc(la + lb + lc + 1);
    if (r) {
        memcpy(r, a, la);
        memcpy(r + la, b, lb);
        if (c) memcpy(r + la + lb, c, lc);
        r[la + lb + lc] = 0;
    }
    return r;
}

static int obs_parse(observers *o, const char *v, int *pressure)
{
    char buf[256];
    if (strlen(v) >= sizeof buf) {
        hdmd_cli_err("hdmd run: --observe: list too long\n");
        return -1;
    }
    snprintf(buf, sizeof buf, "%s", v);
    o->want = 0;
    *pressure = 0;
    static const struct {
        const char *name;
        unsigned bit;
    } known[] = { { "pressure", OBS_PRESSURE },
                  { "velocity", OBS_VELOCITY },
                  { "gr", OBS_GR },
                  { "overlap", OBS_OVERLAP },
                  { "frames", OBS_FRAMES },
                  { "events", OBS_EVENTS },
                  { "series", OBS_SERIES },
                  { "none", 0 } };
    char *save = NULL;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        int found = 0;
        for (size_t k = 0; k < sizeof known / sizeof known[0]; k++)
            if (!strcmp(t, known[k].name)) {
                o->want |= known[k].bit;
                found = 1;
            }
        if (!found) {
            hdmd_cli_err("hdmd run: --observe: '%s' is not an observable this engine models "
                         "(known: pressure, velocity, gr, overlap, frames, events, series, none)\n",
                         t);
            return -1;
        }
    }
    /* the series' pressure column needs the virial */
    *pressure = (o->want & (OBS_PRESSURE | OBS_SERIES)) != 0;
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
    if (o->have_se) {
        hdmd_counters c;
        hdmd_sim_counters(o->s, &c);
        double wall = o->wall_base + t0 - o->t0 - (o->ck_wall ? *o->ck_wall : 0);
        double cpu = o->cpu_base + c0 - o->cpu0 - (o->ck_cpu ? *o->ck_cpu : 0);
        if ((rc = hdmd_series_add(&o->se, o->st, &c, cpu, wall, err, errlen))) goto done;
    }
    o->samples++;
    o->last_sample = collisions;
done:
    o->seconds += now_monotonic() - t0;
    o->cpu_seconds += now_cpu() - c0;
    return rc;
}

/* The observables' file names from the prefix: 0, or 1 (out of memory,
 * message printed). */
static int obs_paths(observers *o)
{
    for (int k = 0; k < OBS_FILES; k++) {
        if (!(o->want & OBS_FILE_BIT[k]) || o->path[k]) continue;
        o->path[k] =
            join(o->prefix, OBS_SUFFIX[k], k == 3 ? (o->frames_format == HDMD_FRAMES_GSD ? ".gsd" : ".xyz") : NULL);
        if (!o->path[k]) {
            hdmd_cli_err("hdmd run: out of memory\n");
            return 1;
        }
    }
    return 0;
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
    if (obs_paths(o)) return 1;
    int rc = 0;
    if ((o->want & OBS_VELOCITY) &&
        !(rc = hdmd_speed_hist_init(&o->vel, (size_t)o->velocity_bins, 6.0, err, sizeof err)))
        o->have_vel = 1;
    if (!rc && (o->want & OBS_GR) && !(rc = hdmd_gr_init(&o->gr, st, o->gr_rmax, (size_t)o->gr_bins, err, sizeof err)))
        o->have_gr = 1;
    if (!rc && (o->want & OBS_OVERLAP)) {
        hdmd_overlap_init(&o->ov);
        o->have_ov = 1;
    }
    if (!rc && (o->want & OBS_FRAMES) &&
        !(rc = hdmd_frames_open(&o->fr, o->path[3], o->frames_format, err, sizeof err)))
        o->have_fr = 1;
    if (!rc && (o->want & OBS_SERIES) && !(rc = hdmd_series_open(&o->se, o->path[4], err, sizeof err))) o->have_se = 1;
    if (rc) {
        hdmd_cli_err("hdmd run: --observe: %s\n", err);
        return rc == HDMD_EINVAL ? 2 : 1;
    }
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
    if (o->have_se) {
        o->have_se = 0;
        if ((rc = hdmd_series_finish(&o->se, err, sizeof err))) goto fail;
        o->written[4] = 1;
    }
    return 0;
fail:
    hdmd_cli_err("hdmd run: --observe: %s\n", err);
    return -1;
}

/* Free everything; files this run renamed into place are removed when it
 * failed later (remove_files), so a failed run leaves no result behind. */
static void obs_free(observers *o, int remove_files)
{
    if (o->have_fr) hdmd_frames_abort(&o->fr);
    if (o->have_se) hdmd_series_abort(&o->se);
    if (o->have_vel) hdmd_speed_hist_free(&o->vel);
    if (o->have_gr) hdmd_gr_free(&o->gr);
    if (o->have_ov) hdmd_overlap_free(&o->ov);
    for (int k = 0; k < OBS_FILES; k++) {
        if (remove_files && o->written[k]) remove(o->path[k]);
        free(o->path[k]);
        o->path[k] = NULL;
    }
    free(o->prefix_owned);
    o->prefix_owned = NULL;
    o->have_fr = o->have_vel = o->have_gr = o->have_ov = o->have_se = 0;
}

/* A run stopped at a checkpoint: the growing files are closed and their
 * PATH.tmp kept for the resume (as the event log's). */
static void obs_keep(observers *o)
{
    if (o->have_fr) hdmd_frames_close(&o->fr);
    if (o->have_se) hdmd_series_close(&o->se);
    o->have_fr = o->have_se = 0;
}

/* ---- the observables in a checkpoint (section "observe") ----------------
 * Settings always (a run stopped in the warm-up sets its observables up when
 * the measurement starts); once the measurement has started, the sample
 * count and every observable's accumulators (observe/checkpoint.c). */
#define OBS_SECTION_VERSION 1u

static void obs_save(observers *o, hdmd_buf *b, int measuring, int *rc)
{
    uint32_t version = OBS_SECTION_VERSION, want = o->want, prefix_len = o->prefix ? (uint32_t)strlen(o->prefix) : 0;
    int32_t format = (int32_t)o->frames_format, opened = measuring && (o->want & OBS_SAMPLED);
    hdmd_buf_put(b, &version, sizeof version);
    hdmd_buf_put(b, &want, sizeof want);
    hdmd_buf_put(b, &prefix_len, sizeof prefix_len);
    hdmd_buf_put(b, o->prefix, prefix_len);
    hdmd_buf_put(b, &o->every, sizeof o->every);
    hdmd_buf_put(b, &format, sizeof format);
    hdmd_buf_put(b, &o->gr_rmax, sizeof o->gr_rmax);
    hdmd_buf_put(b, &o->gr_bins, sizeof o->gr_bins);
    hdmd_buf_put(b, &o->velocity_bins, sizeof o->velocity_bins);
    hdmd_buf_put(b, &opened, sizeof opened);
    *rc = HDMD_OK;
    if (!opened) return;
    hdmd_buf_put(b, &o->samples, sizeof o->samples);
    hdmd_buf_put(b, &o->last_sample, sizeof o->last_sample);
    hdmd_buf_put(b, &o->seconds, sizeof o->seconds);
    hdmd_buf_put(b, &o->cpu_seconds, sizeof o->cpu_seconds);
    if (!*rc && o->have_vel) *rc = hdmd_speed_hist_save(&o->vel, b);
    if (!*rc && o->have_gr) *rc = hdmd_gr_save(&o->gr, b);
    if (!*rc && o->have_ov) *rc = hdmd_overlap_save(&o->ov, b);
    if (!*rc && o->have_fr) *rc = hdmd_frames_save(&o->fr, b);
    if (!*rc && o->have_se) *rc = hdmd_series_save(&o->se, b);
    if (!*rc && b->bad) *rc = HDMD_ENOMEM;
}

/* The settings from a checkpoint's section (empty: a version-1 file, no
 * sampled observables); *opened: the accumulators follow.  0 or
 * HDMD_EFORMAT / HDMD_ENOMEM with the message in err. */
static int obs_load_settings(observers *o, hdmd_buf *b, int *opened, char *err, size_t errlen)
{
    *opened = 0;
    if (b->len == 0) {
        if (o->want & OBS_SAMPLED) goto bad;
        return 0;
    }
    uint32_t version = 0, want = 0, prefix_len = 0;
    int32_t format = 0, op = 0;
    hdmd_buf_get(b, &version, sizeof version);
    if (!b->bad && version != OBS_SECTION_VERSION) {
        snprintf(err, errlen, "the 'observe' section has version %u; this engine reads version %u", version,
                 OBS_SECTION_VERSION);
        return HDMD_EFORMAT;
    }
    hdmd_buf_get(b, &want, sizeof want);
    hdmd_buf_get(b, &prefix_len, sizeof prefix_len);
    if (b->bad || want != o->want || prefix_len > b->len - b->pos) goto bad;
    if (!(o->prefix_owned = malloc((size_t)prefix_len + 1))) {
        snprintf(err, errlen, "out of memory");
        return HDMD_ENOMEM;
    }
    hdmd_buf_get(b, o->prefix_owned, prefix_len);
    o->prefix_owned[prefix_len] = 0;
    o->prefix = prefix_len ? o->prefix_owned : NULL;
    hdmd_buf_get(b, &o->every, sizeof o->every);
    hdmd_buf_get(b, &format, sizeof format);
    hdmd_buf_get(b, &o->gr_rmax, sizeof o->gr_rmax);
    hdmd_buf_get(b, &o->gr_bins, sizeof o->gr_bins);
    hdmd_buf_get(b, &o->velocity_bins, sizeof o->velocity_bins);
    hdmd_buf_get(b, &op, sizeof op);
    o->frames_format = format == HDMD_FRAMES_GSD ? HDMD_FRAMES_GSD : HDMD_FRAMES_XYZ;
    if (b->bad || o->every < 0 || (format != HDMD_FRAMES_XYZ && format != HDMD_FRAMES_GSD) ||
        ((o->want & OBS_SAMPLED) && !o->prefix))
        goto bad;
    *opened = op != 0;
    if (*opened && !(o->want & OBS_SAMPLED)) goto bad;
    return 0;
bad:
    snprintf(err, errlen, "the 'observe' section is malformed or does not match the run's observables");
    return HDMD_EFORMAT;
}

/* A resumed measurement's observables: accumulators from the section,
 * the growing files continued.  0 or the exit status (message printed). */
static int obs_continue(observers *o, hdmd_sim *s, hdmd_state *st, hdmd_buf *b, const char *ckpt)
{
    char err[512];
    o->s = s;
    o->st = st;
    if (obs_paths(o)) return 1;
    hdmd_buf_get(b, &o->samples, sizeof o->samples);
    hdmd_buf_get(b, &o->last_sample, sizeof o->last_sample);
    hdmd_buf_get(b, &o->seconds, sizeof o->seconds);
    hdmd_buf_get(b, &o->cpu_seconds, sizeof o->cpu_seconds);
    int rc = b->bad ? HDMD_EFORMAT : HDMD_OK;
    if (rc) snprintf(err, sizeof err, "the 'observe' section is short");
    if (!rc && (o->want & OBS_VELOCITY) && !(rc = hdmd_speed_hist_load(&o->vel, b, err, sizeof err))) o->have_vel = 1;
    if (!rc && (o->want & OBS_GR) && !(rc = hdmd_gr_load(&o->gr, b, err, sizeof err))) o->have_gr = 1;
    if (!rc && (o->want & OBS_OVERLAP) && !(rc = hdmd_overlap_load(&o->ov, b, err, sizeof err))) o->have_ov = 1;
    if (!rc && (o->want & OBS_FRAMES) && !(rc = hdmd_frames_continue(&o->fr, o->path[3], b, err, sizeof err)))
        o->have_fr = 1;
    if (!rc && (o->want & OBS_SERIES) && !(rc = hdmd_series_continue(&o->se, o->path[4], b, err, sizeof err)))
        o->have_se = 1;
    if (!rc && b->pos != b->len) {
        snprintf(err, sizeof err, "the 'observe' section has %zu bytes too many", b->len - b->pos);
        rc = HDMD_EFORMAT;
    }
    if (rc) {
        hdmd_cli_err("hdmd run: --resume %s: %s\n", ckpt, err);
        return rc == HDMD_ENOMEM ? 1 : 2;
    }
    return 0;
}

static void obs_summary(const observers *o, hdmd_json *j)
{
    static const char *names[] = { "pressure", "velocity", "gr", "overlap", "frames", "events", "series" };
    hdmd_json_open(j, "observe", '[');
    for (int k = 0; k < 7; k++)
        if (o->want & (1u << k)) hdmd_json_str(j, NULL, names[k]);
    hdmd_json_close(j, ']');
    hdmd_json_int(j, "observe_every", (long long)o->every);
    hdmd_json_int(j, "observe_samples", (long long)o->samples);
    hdmd_json_num(j, "observe_seconds", o->seconds);
    hdmd_json_num(j, "observe_cpu_seconds", o->cpu_seconds);
    hdmd_json_open(j, "observe_files", '{');
    static const char *keys[OBS_FILES] = { "velocity", "gr", "overlap", "frames", "series" };
    for (int k = 0; k < OBS_FILES; k++)
        if (o->path[k]) hdmd_json_str(j, keys[k], o->path[k]);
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

/* ---- checkpoints (cli/checkpoint.c) --------------------------------------
 * The one global of the engine: a signal handler can reach nothing else.
 * The handler only records the signal; run_phase looks at it between
 * chunks, writes the checkpoint and stops. */
static volatile sig_atomic_t run_signal = 0;
static void on_signal(int sig) { run_signal = sig; }

typedef struct ckpt_ctx {
    const char *path;
    int64_t every, stop_after;
    int64_t base; /* collisions of the run before this phase  */
    int64_t last; /* the run's collisions at the last write   */
    hdmd_run_record *rec;
    const hdmd_state *st;
    event_log *elog;
    observers *obs;
    double t0, cpu0; /* this process's measurement start         */
    int64_t written;
    double seconds, cpu_seconds; /* spent writing in this process's measurement */
    const char *stopped_by;      /* NULL, "SIGTERM", "SIGINT", "stop-after"  */
} ckpt_ctx;

static int ckpt_write(ckpt_ctx *ck, hdmd_sim *s, int64_t run_collisions, char *err, size_t errlen)
{
    hdmd_run_record r = *ck->rec;
    double w0 = now_monotonic(), c0 = now_cpu();
    if (ck->elog && ck->elog->f) { /* the log so far: what a resume keeps */
        if (fflush(ck->elog->f)) {
            snprintf(err, errlen, "--event-log: write failed");
            return HDMD_EIO;
        }
        r.log_bytes = (int64_t)ftell(ck->elog->f);
        r.log_rows = ck->elog->rows;
    }
    /* the measurement's time so far, without the time spent writing checkpoints */
    if (r.phase == 1) {
        r.wall += w0 - ck->t0 - ck->seconds;
        r.cpu += c0 - ck->cpu0 - ck->cpu_seconds;
    }
    hdmd_buf ob;
    memset(&ob, 0, sizeof ob);
    int rc;
    obs_save(ck->obs, &ob, r.phase == 1, &rc);
    if (rc)
        snprintf(err, errlen, "checkpoint: the observables' files: %s",
                 rc == HDMD_EIO ? "write failed" : "out of memory");
    else rc = hdmd_cli_checkpoint_write(ck->path, &r, s, ck->st, &ob, err, errlen);
    hdmd_buf_free(&ob);
    if (!rc) {
        ck->written++;
        ck->last = run_collisions;
    }
    if (r.phase == 1) {
        ck->seconds += now_monotonic() - w0;
        ck->cpu_seconds += now_cpu() - c0;
    }
    return rc;
}

/* Run ncoll collisions in chunks, printing progress, honouring the wall
 * limit and sampling the observables (obs may be NULL) every obs->every
 * collisions; done0 of them are done already (a resumed run).  With ck,
 * checkpoints every ck->every collisions of the run, and at a signal or
 * ck->stop_after, after which it stops (ck->stopped_by).  Returns 0, or
 * the engine's error code. */
static int run_phase(hdmd_sim *s, const char *phase, int64_t ncoll, int64_t done0, double progress, double max_wall,
                     double t0, int *stopped, observers *obs, ckpt_ctx *ck, char *err, size_t errlen)
{
    int64_t done = done0;
    double last = t0;
    hdmd_counters c0;
    hdmd_sim_counters(s, &c0);
    const int sampling = obs && (obs->want & OBS_SAMPLED);
    while (done < ncoll) {
        int64_t chunk = ncoll - done;
        if ((progress > 0 || max_wall > 0 || ck) && chunk > 20000) chunk = 20000;
        if (ck) {
            int64_t run = ck->base + done;
            int sig = run_signal;
            if (sig || (ck->stop_after > 0 && run >= ck->stop_after)) {
                int rc = ckpt_write(ck, s, run, err, errlen);
                if (rc) return rc;
                ck->stopped_by = sig == SIGTERM ? "SIGTERM" : sig == SIGINT ? "SIGINT" : "stop-after";
                break;
            }
            if (ck->every > 0 && run % ck->every == 0 && run != ck->last) {
                int rc = ckpt_write(ck, s, run, err, errlen);
                if (rc) return rc;
            }
            if (ck->every > 0 && chunk > ck->every - run % ck->every) chunk = ck->every - run % ck->every;
            if (ck->stop_after > 0 && chunk > ck->stop_after - run) chunk = ck->stop_after - run;
        }
        if (sampling) {
            int64_t to_next = obs->every - done % obs->every;
            if (chunk > to_next) chunk = to_next;
        }
        hdmd_counters cb, ca;
        hdmd_sim_counters(s, &cb);
        int rc = hdmd_sim_run(s, chunk, 0, err, errlen);
        if (rc) return rc;
        hdmd_sim_counters(s, &ca);
        done += ca.collisions - cb.collisions; /* fewer than chunk if the event limit hit */
        if (hdmd_sim_growth_stopped(s)) break; /* growth: --until-pressure reached */
        if (hdmd_sim_coag_done(s)) break;      /* --until-disks reached (or one disk left) */
        if (sampling && done % obs->every == 0 && (rc = obs_sample(obs, done, err, errlen))) return rc;
        double t = now_monotonic();
        if (progress > 0 && t - last >= progress) {
            hdmd_counters c;
            hdmd_sim_counters(s, &c);
            hdmd_cli_err("hdmd run: %s %lld/%lld collisions (%.1f%%), %.3g collisions/s, t = %.6g\n", phase,
                         (long long)done, (long long)ncoll, 100.0 * (double)done / (double)ncoll,
                         (double)(c.collisions - c0.collisions) / (t - t0), hdmd_sim_time(s));
            last = t;
        }
        if (max_wall > 0 && t - t0 >= max_wall && done < ncoll) {
            *stopped = 1;
            break;
        }
    }
    return 0;
}

/* ---- the command, step by step --------------------------------------------
 * parse_args -> check_args -> load -> run_measurement -> write_outputs; the
 * run's state lives in one run_ctx so that every step can fail into the one
 * clean-up at the end of hdmd_cli_run. */
typedef struct {
    const char *state_path, *log_path, *dump_path, *summary_path;
    int64_t ncoll, warmup;
    double progress, max_wall;
    int have_method, quiet;
    hdmd_options opt;
    observers obs;
    char *events_path; /* owned: --observe events without --event-log */
    /* checkpoints; defining: the first flag that a resumed run takes from its checkpoint */
    const char *ckpt_path, *resume_path, *defining;
    int64_t ckpt_every, stop_after;
    /* coagulation (issue 13) */
    int coagulate, thermostat, have_seed;
    int64_t until_disks;
    uint64_t seed;
    const char *merge_log_path;
    /* cost model (issue 12): "--scale" or "--cell-factor" given as auto, and its choice */
    const char *auto_knob;
    hdmd_cost_table auto_table;
} run_args;

/* What the measurement gives the summary. */
typedef struct {
    hdmd_counters warm, c;
    double wall, cpu, ke0, ke1, p0[2], p1[2], overlap, kT, Z, rate;
    size_t oi, oj, cells_x, cells_y;
    /* hgrid (issue 12): levels (0: another method), ratio, per level cells x, y, side, disks */
    int hg_levels;
    double hg_ratio, hg_cell[32];
    size_t hg_nx[32], hg_ny[32], hg_disks[32];
    int stopped;
    int64_t ckpt_written, resumes;
    double ckpt_seconds;
    hdmd_growth_info growth;       /* growth (issue 13) */
    int64_t merges, grid_rebuilds; /* coagulation */
    size_t disks0;
    double coag_kT;
} run_result;

typedef struct {
    run_args a;
    hdmd_state st;
    int have_state;
    hdmd_sim *s;
    event_log elog;
    char *log_tmp, *sum_tmp;
    run_result r;
    hdmd_run_record rec;  /* what a checkpoint carries beside the simulation */
    hdmd_buf obs_section; /* a resumed run's observables (cli/checkpoint.c)   */
    int obs_opened;       /* ... with accumulators: the measurement had begun */
    ckpt_ctx ck;
    merge_log mlog; /* coagulation */
    char *mlog_tmp;
    hdmd_state st_ck; /* what checkpoints record of the state: all n ids (st holds the live disks) */
    char err[512];
} run_ctx;

/* One of a fixed set of words (--root stable|textbook, ...): its index, or -1
 * with the message printed. */
static int choice(const char *flag, const char *v, const char *w0, const char *w1)
{
    if (!strcmp(v, w0)) return 0;
    if (!strcmp(v, w1)) return 1;
    hdmd_cli_err("hdmd run: %s = '%s' is not %s or %s\n", flag, v, w0, w1);
    return -1;
}

/* One option that takes a value: 0, or 2 (bad value, message printed). */
static int parse_option(run_args *r, const char *a, const char *v)
{
    hdmd_options *opt = &r->opt;
    observers *obs = &r->obs;
    int c;
    static const char *const files[] = { "--checkpoint", "--resume", "--merge-log", "--state",
                                         "--event-log",  "--dump",   "--summary",   NULL };
    if (hdmd_arg_known(a, files) && hdmd_arg_file("run", a, v)) return 2;
    if (!strcmp(a, "--checkpoint")) r->ckpt_path = v;
    else if (!strcmp(a, "--resume")) r->resume_path = v;
    else if (!strcmp(a, "--checkpoint-every")) {
        if (hdmd_arg_i64("run", a, v, 0, &r->ckpt_every)) return 2;
    } else if (!strcmp(a, "--stop-after")) {
        if (hdmd_arg_i64("run", a, v, 1, &r->stop_after)) return 2;
    } else if (!strcmp(a, "--until-disks")) {
        if (hdmd_arg_i64("run", a, v, 1, &r->until_disks)) return 2;
    } else if (!strcmp(a, "--seed")) {
        if (hdmd_arg_u64("run", a, v, 0, &r->seed)) return 2;
        r->have_seed = 1;
    } else if (!strcmp(a, "--merge-log")) r->merge_log_path = v;
    else if (!strcmp(a, "--state")) r->state_path = v;
    else if (!strcmp(a, "--event-log")) r->log_path = v;
    else if (!strcmp(a, "--dump")) r->dump_path = v;
    else if (!strcmp(a, "--summary")) r->summary_path = v;
    else if (!strcmp(a, "--method")) {
        if (hdmd_method_parse(v, &opt->method)) {
            hdmd_cli_err("hdmd run: --method = '%s' is not one of allpairs, standard, generalized, hgrid\n", v);
            return 2;
        }
        r->have_method = 1;
    } else if (!strcmp(a, "--collisions")) {
        if (hdmd_arg_i64("run", a, v, 0, &r->ncoll)) return 2;
    } else if (!strcmp(a, "--warmup")) {
        if (hdmd_arg_i64("run", a, v, 0, &r->warmup)) return 2;
    } else if (!strcmp(a, "--reset-every")) {
        if (hdmd_arg_i64("run", a, v, 0, &opt->reset_every)) return 2;
    } else if (!strcmp(a, "--scale")) {
        if (!strcmp(v, "auto")) r->auto_knob = "--scale"; /* cost model (issue 12) */
        else if (hdmd_arg_real("run", a, v, 0, 1, &opt->scale)) return 2;
    } else if (!strcmp(a, "--cell-factor")) {
        if (!strcmp(v, "auto")) r->auto_knob = "--cell-factor";
        else if (hdmd_arg_real("run", a, v, 1, 0, &opt->cell_factor)) return 2;
    } else if (!strcmp(a, "--levels")) { /* hgrid (issue 12) */
        int64_t k;
        if (hdmd_arg_i64("run", a, v, 1, &k)) return 2;
        if (k > 32) {
            hdmd_cli_err("hdmd run: --levels = '%s' must be 1 .. 32\n", v);
            return 2;
        }
        opt->hgrid_levels = (int)k;
    } else if (!strcmp(a, "--level-ratio")) {
        if (hdmd_arg_real("run", a, v, 1, 1, &opt->hgrid_ratio)) return 2;
    } else if (!strcmp(a, "--progress")) {
        if (hdmd_arg_real("run", a, v, 0, 0, &r->progress)) return 2;
    } else if (!strcmp(a, "--max-wall")) {
        if (hdmd_arg_real("run", a, v, 0, 0, &r->max_wall)) return 2;
    } else if (!strcmp(a, "--multiplicity")) {
        if ((c = choice(a, v, "dedup", "recheck")) < 0) return 2;
        opt->multiplicity = c ? HDMD_MULT_RECHECK : HDMD_MULT_DEDUP;
    } else if (!strcmp(a, "--root")) {
        if ((c = choice(a, v, "stable", "textbook")) < 0) return 2;
        opt->root = c ? HDMD_ROOT_TEXTBOOK : HDMD_ROOT_STABLE;
    } else if (!strcmp(a, "--crossing-scan")) {
        if (!strcmp(v, "auto")) opt->crossing_scan = HDMD_SCAN_AUTO;
        else if ((c = choice(a, v, "full", "forward")) < 0) return 2;
        else opt->crossing_scan = c ? HDMD_SCAN_FORWARD : HDMD_SCAN_FULL;
    } else if (!strcmp(a, "--hosts")) {
        if (hdmd_host_policy_parse(v, &opt->hosts)) {
            hdmd_cli_err("hdmd run: --hosts = '%s' is not symmetric, dense or sparse\n", v);
            return 2;
        }
    } else if (!strcmp(a, "--kernel")) {
        if (hdmd_kernel_parse(v, &opt->kernel)) {
            hdmd_cli_err("hdmd run: --kernel = '%s' is not auto, scalar, avx2 or avx512\n", v);
            return 2;
        }
    } else if (!strcmp(a, "--small-scan")) {
        if (!strcmp(v, "auto")) opt->small_scan = HDMD_SMALL_AUTO;
        else if (!strcmp(v, "direct")) opt->small_scan = HDMD_SMALL_DIRECT;
        else if (!strcmp(v, "batch")) opt->small_scan = HDMD_SMALL_BATCH;
        else {
            hdmd_cli_err("hdmd run: --small-scan = '%s' is not auto, direct or batch\n", v);
            return 2;
        }
    } else if (!strcmp(a, "--queue")) {
        if ((c = choice(a, v, "calendar", "heap4")) < 0) return 2;
        opt->queue = c ? HDMD_QUEUE_HEAP4 : HDMD_QUEUE_CALENDAR;
    } else if (!strcmp(a, "--observe")) {
        if (obs_parse(obs, v, &opt->observe_pressure)) return 2;
    } else if (!strcmp(a, "--observe-out")) {
        if (!*v) {
            hdmd_cli_err("hdmd run: --observe-out needs a non-empty prefix\n");
            return 2;
        }
        obs->prefix = v;
    } else if (!strcmp(a, "--observe-every")) {
        if (hdmd_arg_i64("run", a, v, 1, &obs->every)) return 2;
    } else if (!strcmp(a, "--gr-bins")) {
        if (hdmd_arg_i64("run", a, v, 1, &obs->gr_bins)) return 2;
    } else if (!strcmp(a, "--velocity-bins")) {
        if (hdmd_arg_i64("run", a, v, 1, &obs->velocity_bins)) return 2;
    } else if (!strcmp(a, "--gr-rmax")) {
        if (hdmd_arg_real("run", a, v, 0, 1, &obs->gr_rmax)) return 2;
    } else if (!strcmp(a, "--grow")) { /* growth (issue 13) */
        if (hdmd_arg_real("run", a, v, 0, 1, &opt->grow)) return 2;
    } else if (!strcmp(a, "--until-pressure")) {
        if (hdmd_arg_real("run", a, v, 0, 1, &opt->until_pressure)) return 2;
    } else if (!strcmp(a, "--frames-format")) {
        if ((c = choice(a, v, "xyz", "gsd")) < 0) return 2;
        obs->frames_format = c ? HDMD_FRAMES_GSD : HDMD_FRAMES_XYZ;
    }
    return 0;
}

/* The command line: 0, -1 (help printed: exit 0) or 2 (bad input). */
static int parse_args(int argc, char **argv, run_args *r)
{
    static const char *const takes_value[] = { "--state",          "--method",
                                               "--collisions",     "--warmup",
                                               "--scale",          "--cell-factor",
                                               "--multiplicity",   "--root",
                                               "--crossing-scan",  "--reset-every",
                                               "--queue",          "--kernel",
                                               "--small-scan",     "--hosts",
                                               "--observe",        "--event-log",
                                               "--dump",           "--summary",
                                               "--progress",       "--max-wall",
                                               "--observe-out",    "--observe-every",
                                               "--frames-format",  "--gr-rmax",
                                               "--gr-bins",        "--velocity-bins",
                                               "--checkpoint",     "--checkpoint-every",
                                               "--stop-after",     "--resume",
                                               "--levels",         "--level-ratio",
                                               "--until-disks",    "--seed",
                                               "--merge-log",      "--grow",
                                               "--until-pressure", NULL };
    /* what a resumed run may be given: the rest comes from its checkpoint */
    /* --kernel too: a speed-only knob, every kernel gives the same bits
     * (tests/test_engine_kernels.py), so a run may resume on another */
    /* the flags that take no value (--help, -h aside) */
    static const char *const no_value[] = { "--quiet", "--coagulate", "--thermostat", NULL };
    static const char *const outputs[] = {
        "--summary", "--dump",   "--progress",   "--max-wall", "--checkpoint", "--checkpoint-every", "--stop-after",
        "--resume",  "--kernel", "--small-scan", NULL
    };
    memset(r, 0, sizeof *r);
    r->ncoll = -1;
    r->ckpt_every = -1;
    hdmd_options_default(&r->opt);
    r->obs.want = OBS_PRESSURE;
    r->obs.gr_bins = 200;
    r->obs.velocity_bins = 60;
    for (int k = 0; k < argc; k++) {
        const char *a = argv[k];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            run_help(stdout);
            return -1;
        }
        if (!strcmp(a, "--quiet")) {
            r->quiet = 1;
            continue;
        }
        if (!strcmp(a, "--coagulate") || !strcmp(a, "--thermostat")) {
            if (!r->defining) r->defining = a;
            *(a[2] == 'c' ? &r->coagulate : &r->thermostat) = 1;
            continue;
        }
        if (strncmp(a, "--", 2) != 0) {
            hdmd_cli_err("hdmd run: unexpected argument '%s' (see hdmd run --help)\n", a);
            return 2;
        }
        if (!hdmd_arg_known(a, takes_value)) {
            hdmd_cli_err("hdmd run: unknown option '%s' (see hdmd run --help)\n", a);
            return 2;
        }
        if (k + 1 >= argc) {
            hdmd_cli_err("hdmd run: option '%s' needs a value\n", a);
            return 2;
        }
        if (hdmd_arg_known(argv[k + 1], takes_value) || hdmd_arg_known(argv[k + 1], no_value)) {
            /* '--collisions --summary s.json': the value was forgotten */
            hdmd_cli_err("hdmd run: option '%s' needs a value, not the option '%s'\n", a, argv[k + 1]);
            return 2;
        }
        if (!r->defining && !hdmd_arg_known(a, outputs)) r->defining = a;
        int rc = parse_option(r, a, argv[++k]);
        if (rc) return rc;
    }
    return 0;
}

/* Every output the options name can be written (hdmd_atomic_writable):
 * checked before the state is read, because the summary, the dump and the
 * observables are written only at the end of a run that may take hours.
 * 0, 2 (bad input) or 1 (out of memory). */
static int check_outputs(const run_args *r)
{
    const struct {
        const char *flag, *path;
        int prefix;
    } out[] = { { "--summary", r->summary_path, 0 },     { "--dump", r->dump_path, 0 },
                { "--checkpoint", r->ckpt_path, 0 },     { "--event-log", r->log_path, 0 },
                { "--merge-log", r->merge_log_path, 0 }, { "--observe-out", r->obs.prefix, 1 } };
    char err[512];
    for (size_t k = 0; k < sizeof out / sizeof out[0]; k++) {
        if (!out[k].path) continue;
        int rc = hdmd_atomic_writable(out[k].path, out[k].prefix, err, sizeof err);
        if (rc) {
            hdmd_cli_err("hdmd run: %s %s\n", out[k].flag, err);
            return rc == HDMD_ENOMEM ? 1 : 2;
        }
    }
    return 0;
}

/* What the options need of each other: 0, 2 (bad input) or 1 (out of memory). */
static int check_args(run_args *r)
{
    observers *obs = &r->obs;
    if (r->resume_path && r->defining) {
        hdmd_cli_err(
            "hdmd run: %s comes from the checkpoint: with --resume give only --summary, --dump, "
            "--checkpoint, --checkpoint-every, --stop-after, --progress, --max-wall, --kernel, --small-scan, --quiet\n",
            r->defining);
        return 2;
    }
    if (r->resume_path && !r->ckpt_path) r->ckpt_path = r->resume_path;
    if (!r->ckpt_path && (r->ckpt_every > 0 || r->stop_after > 0)) {
        hdmd_cli_err("hdmd run: --checkpoint-every and --stop-after need --checkpoint FILE\n");
        return 2;
    }
    int out_rc = check_outputs(r); /* a resumed run's outputs too: those it was given */
    if (out_rc) return out_rc;
    if (r->resume_path) return 0; /* the rest is the checkpoint's */
    {                             /* coagulation (issue 13) */
        const char *needs = r->until_disks > 0 ? "--until-disks"
            : r->thermostat                    ? "--thermostat"
            : r->merge_log_path                ? "--merge-log"
                                               : NULL;
        if (needs && !r->coagulate) {
            hdmd_cli_err("hdmd run: %s needs --coagulate\n", needs);
            return 2;
        }
        if (r->have_seed && !r->thermostat) {
            hdmd_cli_err("hdmd run: --seed = %llu: only --thermostat draws random numbers\n",
                         (unsigned long long)r->seed);
            return 2;
        }
        if (r->merge_log_path && r->ckpt_path) {
            hdmd_cli_err("hdmd run: --merge-log %s with --checkpoint: a resumed run does not continue the "
                         "merge log yet (the coagulation itself is checkpointed)\n",
                         r->merge_log_path);
            return 2;
        }
        if (r->coagulate && (obs->want & (OBS_VELOCITY | OBS_GR))) {
            hdmd_cli_err("hdmd run: --coagulate with --observe velocity or gr: their normalisation assumes "
                         "a fixed number of equal-mass disks\n");
            return 2;
        }
        if (r->coagulate && r->opt.method == HDMD_HGRID) {
            /* a merged disk soon outgrows the levels the recipe built, and
             * re-levelling inside a merge is not written yet */
            hdmd_cli_err("hdmd run: --coagulate with --method hgrid: not supported yet (merged disks "
                         "outgrow the levels); use allpairs, standard or generalized\n");
            return 2;
        }
        if (r->coagulate && r->until_disks > 0 && r->ncoll < 0) r->ncoll = INT64_MAX / 4; /* until M are left */
    }
    if (!r->state_path) {
        hdmd_cli_err("hdmd run: --state is required (see hdmd run --help)\n");
        return 2;
    }
    if (!r->have_method) {
        hdmd_cli_err("hdmd run: --method is required (allpairs, standard, generalized, hgrid)\n");
        return 2;
    }
    if ((r->opt.hgrid_levels || r->opt.hgrid_ratio) && r->opt.method != HDMD_HGRID) {
        hdmd_cli_err("hdmd run: %s is a knob of --method hgrid, not of --method %s\n",
                     r->opt.hgrid_levels ? "--levels" : "--level-ratio", hdmd_method_name(r->opt.method));
        return 2;
    }
    if (r->auto_knob && r->opt.method != (strcmp(r->auto_knob, "--scale") ? HDMD_STANDARD : HDMD_GENERALIZED)) {
        hdmd_cli_err(
            "hdmd run: %s auto with --method %s: auto is --scale for generalized, --cell-factor for standard\n",
            r->auto_knob, hdmd_method_name(r->opt.method));
        return 2;
    }
    if (r->ncoll < 0) {
        hdmd_cli_err("hdmd run: --collisions is required\n");
        return 2;
    }
    if ((obs->want & OBS_SAMPLED) && !obs->prefix) {
        hdmd_cli_err("hdmd run: --observe velocity, gr, overlap, frames and series write files: "
                     "give --observe-out PREFIX\n");
        return 2;
    }
    if ((obs->want & OBS_EVENTS) && !r->log_path) {
        if (!obs->prefix) {
            hdmd_cli_err("hdmd run: --observe events needs --observe-out PREFIX or --event-log FILE\n");
            return 2;
        }
        if (!(r->events_path = join(obs->prefix, ".events.csv", NULL))) return 1;
        r->log_path = r->events_path;
    }
    if (r->log_path) obs->want |= OBS_EVENTS;
    if (r->opt.until_pressure > 0 && !(r->opt.grow > 0)) { /* growth (issue 13) */
        hdmd_cli_err("hdmd run: --until-pressure %g needs --grow G (a static run's pressure does not rise)\n",
                     r->opt.until_pressure);
        return 2;
    }
    if (r->opt.grow > 0) {
        if (r->coagulate) {
            hdmd_cli_err("hdmd run: --grow %g with --coagulate: growth and coagulation do not go together yet\n",
                         r->opt.grow);
            return 2;
        }
        if (r->opt.root == HDMD_ROOT_TEXTBOOK) {
            hdmd_cli_err("hdmd run: --grow %g with --root textbook: growing disks use the stable root only\n",
                         r->opt.grow);
            return 2;
        }
        if (r->opt.reset_every > 0) {
            hdmd_cli_err("hdmd run: --grow %g with --reset-every %lld: growth steps move the time origin themselves\n",
                         r->opt.grow, (long long)r->opt.reset_every);
            return 2;
        }
    }
    return 0;
}

/* A resumed run: simulation, state and record from the checkpoint, and the
 * run's settings with them.  0 or the exit status. */
static int load_checkpoint(run_ctx *x)
{
    run_args *a = &x->a;
    hdmd_kernel kernel = a->opt.kernel; /* the two flags beside --resume that set an option */
    hdmd_small_scan small = a->opt.small_scan;
    int rc = hdmd_cli_checkpoint_read(a->resume_path, &x->rec, &x->s, &x->st, &x->obs_section, x->err, sizeof x->err);
    if (rc) {
        hdmd_cli_err("hdmd run: --resume %s\n", x->err);
        x->s = NULL;
        return rc == HDMD_ENOMEM ? 1 : 2;
    }
    x->have_state = 1;
    if ((rc = hdmd_sim_set_kernel(x->s, kernel, x->err, sizeof x->err))) {
        hdmd_cli_err("hdmd run: --kernel: %s\n", x->err);
        return 2;
    }
    hdmd_sim_set_small_scan(x->s, small);
    hdmd_sim_options(x->s, &a->opt);
    hdmd_coag_options co; /* coagulation (issue 13): the settings are the checkpoint's */
    if (hdmd_sim_coag_options(x->s, &co)) {
        a->coagulate = 1;
        a->thermostat = co.thermostat;
        a->seed = co.seed;
        a->until_disks = (int64_t)co.until_disks;
    }
    a->warmup = x->rec.warmup;
    a->ncoll = x->rec.ncoll;
    a->obs.want = x->rec.observe;
    if ((rc = obs_load_settings(&a->obs, &x->obs_section, &x->obs_opened, x->err, sizeof x->err))) {
        hdmd_cli_err("hdmd run: --resume %s: %s\n", a->resume_path, x->err);
        return rc == HDMD_ENOMEM ? 1 : 2;
    }
    a->state_path = x->rec.state_path;
    a->log_path = x->rec.log_path[0] ? x->rec.log_path : NULL;
    if (a->ckpt_every < 0) a->ckpt_every = x->rec.every;
    x->rec.resumes++;
    return 0;
}

/* A state that can never give a collision asked for is bad input, not a
 * run that fails (or never ends) later: fewer than two disks, no motion
 * relative to the centre of mass, relative speeds so small against the
 * box that the times of its collisions leave the double range, or a kinetic
 * energy so small that it is a subnormal number (its sums lose digits, and
 * energy_drift_rel measures the rounding).  0 and a message naming the
 * field if so. */
static int can_collide(const hdmd_state *st, char *err, size_t errlen)
{
    if (st->n < 2) {
        snprintf(err, errlen, "number of disks %zu: a collision needs at least 2", st->n);
        return 0;
    }
    double M = 0, px = 0, py = 0, ke = 0;
    for (size_t i = 0; i < st->n; i++) {
        M += (double)st->mass[i];
        px += (double)st->mass[i] * (double)st->vx[i];
        py += (double)st->mass[i] * (double)st->vy[i];
    }
    /* speeds relative to the centre of mass, scaled by the largest so that
     * squares of tiny speeds do not underflow to a system at rest */
    double ux = px / M, uy = py / M, vmax = 0;
    for (size_t i = 0; i < st->n; i++)
        vmax = fmax(vmax, fmax(fabs((double)st->vx[i] - ux), fabs((double)st->vy[i] - uy)));
    for (size_t i = 0; vmax > 0 && i < st->n; i++) {
        double dx = ((double)st->vx[i] - ux) / vmax, dy = ((double)st->vy[i] - uy) / vmax;
        ke += 0.5 * (double)st->mass[i] * (dx * dx + dy * dy);
    }
    double vrms = vmax * sqrt(2.0 * ke / M), lmin = st->lx < st->ly ? st->lx : st->ly;
    if (!(ke > 0)) {
        snprintf(err, errlen,
                 "velo: no disk moves relative to the others (kinetic energy in the "
                 "centre-of-mass frame is 0): nothing can collide");
        return 0;
    }
    if (!(lmin / vrms <= 1e50)) {
        snprintf(err, errlen,
                 "velo: relative speeds (rms %g) so small against the box (%g) that "
                 "collision times exceed 1e50 (change the time unit)",
                 vrms, lmin);
        return 0;
    }
    if (!(ke * vmax * vmax >= DBL_MIN)) { /* make fuzz: masses 1e-300 at speeds 1e-9 drifted by 3e-6 */
        snprintf(err, errlen,
                 "velo, mass: the kinetic energy in the centre-of-mass frame (%g) is below the smallest normal "
                 "number (%g), where its sums lose digits (change the mass or time unit)",
                 ke * vmax * vmax, DBL_MIN);
        return 0;
    }
    return 1;
}

/* The state, validated, and the simulation on it: 0 or the exit status. */
static int load(run_ctx *x)
{
    run_args *a = &x->a;
    int rc;
    if (a->resume_path) {
        if ((rc = load_checkpoint(x))) return rc;
        goto loaded;
    }
    rc = hdmd_xyz_read(a->state_path, &x->st, x->err, sizeof x->err);
    /* a state that cannot be read -- missing, unreadable, malformed -- is bad input */
    if (rc) {
        hdmd_cli_err("hdmd run: %s\n", x->err);
        return rc == HDMD_ENOMEM ? 1 : 2;
    }
    x->have_state = 1;
    { /* a double state in the float build: touching pairs overlap by rounding */
        size_t moved;
        double worst;
        if ((rc = hdmd_state_separate_rounded(&x->st, &moved, &worst))) {
            hdmd_cli_err("hdmd run: out of memory\n");
            return 1;
        }
        if (moved)
            hdmd_cli_err("hdmd run: %s: %zu pairs overlapped by rounding to this build's precision "
                         "(at most %.3g) and were moved apart by that much\n",
                         a->state_path, moved, worst);
    }
    if ((rc = hdmd_state_validate(&x->st, 1, 1e-9, x->err, sizeof x->err))) {
        hdmd_cli_err("hdmd run: %s: %s\n", a->state_path, x->err);
        return 2;
    }
    if (a->until_disks > 0 && (size_t)a->until_disks >= x->st.n) {
        hdmd_cli_err("hdmd run: --until-disks = %lld must be below the number of disks (%zu in %s)\n",
                     (long long)a->until_disks, x->st.n, a->state_path);
        return 2;
    }
    if (a->ncoll + a->warmup > 0 && !can_collide(&x->st, x->err, sizeof x->err)) {
        hdmd_cli_err("hdmd run: %s: %s (--collisions %lld, --warmup %lld)\n", a->state_path, x->err,
                     (long long)a->ncoll, (long long)a->warmup);
        return 2;
    }
    if (a->auto_knob) { /* the cost model picks the grid (geometry/costmodel.c) */
        if ((rc = hdmd_costmodel_choose(&x->st, &a->opt, &a->auto_table, x->err, sizeof x->err))) {
            hdmd_cli_err("hdmd run: %s auto: %s\n", a->auto_knob, x->err);
            return rc == HDMD_ENOMEM ? 1 : 2;
        }
        double v = a->auto_table.p[a->auto_table.best].value;
        if (a->opt.method == HDMD_STANDARD) a->opt.cell_factor = v;
        else a->opt.scale = v;
    }
    /* the state's values are needed again only at the end (hdmd_sim_finish)
     * unless the observables sample it or coagulation reads it */
    if ((rc = !(a->obs.want & OBS_SAMPLED) && !a->coagulate
             ? hdmd_sim_create_taking(&x->s, &x->st, &a->opt, x->err, sizeof x->err)
             : hdmd_sim_create(&x->s, &x->st, &a->opt, x->err, sizeof x->err))) {
        hdmd_cli_err("hdmd run: %s\n", x->err);
        x->s = NULL;
        return rc == HDMD_ENOMEM ? 1 : 2;
    }
    x->rec.warmup = a->warmup;
    x->rec.ncoll = a->ncoll;
    x->rec.observe = a->obs.want;
    snprintf(x->rec.state_path, sizeof x->rec.state_path, "%s", a->state_path);
    if (a->log_path) snprintf(x->rec.log_path, sizeof x->rec.log_path, "%s", a->log_path);
loaded:
    /* the summary names what ran, auto choices resolved */
    a->opt.kernel = hdmd_sim_kernel(x->s);
    a->opt.crossing_scan = hdmd_sim_crossing_scan(x->s);
    if (a->ckpt_every < 0) a->ckpt_every = 0;
    x->rec.every = a->ckpt_every;
    /* return to run_phase now and then even when nothing collides, so that
     * --max-wall and --progress are honoured; with either, more often: a
     * large disk's crossing can scan thousands of cells, and 2^20 such events
     * ran 90 s past --max-wall 0.3 (found by tests/test_fuzz.py) */
    hdmd_sim_set_event_limit(x->s, a->progress > 0 || a->max_wall > 0 ? 1 << 14 : 1 << 20);
    return 0;
}

/* Coagulation from the start of the measurement (issue 13): the thermostat
 * at the kinetic temperature now, the merge log opened.  0 or the exit status. */
static int coag_start(run_ctx *x)
{
    run_args *a = &x->a;
    hdmd_coag_options co = { a->thermostat, 0.0, a->seed, (size_t)a->until_disks };
    if (!a->have_seed && x->st.has_seed && !a->resume_path) a->seed = co.seed = x->st.seed;
    /* a resumed run coagulates already (the checkpoint's) */
    int rc = hdmd_sim_coag_options(x->s, &co) ? 0 : hdmd_sim_coagulate(x->s, &x->st, &co, x->err, sizeof x->err);
    if (rc) {
        hdmd_cli_err("hdmd run: --coagulate: %s\n", x->err);
        return rc == HDMD_EINVAL ? 2 : 1;
    }
    size_t n0 = hdmd_sim_live(x->s) + (size_t)hdmd_sim_merges(x->s); /* a resumed run's st holds the live ones */
    x->r.disks0 = n0;
    if (!(x->mlog.id = malloc((n0 ? n0 : 1) * sizeof *x->mlog.id))) return 1;
    memcpy(x->mlog.id, hdmd_sim_coag_ids(x->s), n0 * sizeof *x->mlog.id);
    x->st_ck = x->st; /* a view: the header and all n ids, nothing of its own to free */
    x->st_ck.n = n0;
    x->st_ck.id = x->mlog.id;
    if (x->ck.path) x->ck.st = &x->st_ck;
    if (a->merge_log_path) {
        if (hdmd_atomic_open(a->merge_log_path, &x->mlog.f, &x->mlog_tmp, x->err, sizeof x->err)) {
            hdmd_cli_err("hdmd run: --merge-log %s: %s\n", a->merge_log_path, x->err);
            return 1;
        }
        fputs("time,i,j,diameter\n", x->mlog.f);
    }
    hdmd_sim_set_merge_hook(x->s, log_merge, &x->mlog);
    return 0;
}

/* Warm-up, then the measurement with the event log and the observables;
 * the simulation is freed at the end.  0, the exit status, or 3 when a
 * signal or --stop-after stopped the run at a checkpoint (x->s kept). */
static int run_measurement(run_ctx *x)
{
    run_args *a = &x->a;
    run_result *r = &x->r;
    hdmd_run_record *rec = &x->rec;
    hdmd_sim *s = x->s;
    int rc;
    double t_start = now_monotonic();
    ckpt_ctx *ck = NULL;
    const int resumed_measuring = a->resume_path && rec->phase == 1;
    hdmd_counters cnow;
    hdmd_sim_counters(s, &cnow);
    if (a->ckpt_path) {
        ckpt_ctx c0 = { a->ckpt_path, a->ckpt_every, a->stop_after, 0, 0, rec, &x->st, &x->elog, &a->obs, 0, 0, 0, 0, 0,
                        NULL };
        x->ck = c0;
        ck = &x->ck;
        ck->last = (rec->phase == 1 ? rec->cw.collisions : 0) + cnow.collisions;
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGTERM, &sa, NULL);
        sigaction(SIGINT, &sa, NULL);
    }
    x->elog.id = x->st.id;
    if (rec->phase == 0) {
        if (a->warmup > 0 &&
            (rc = run_phase(s, "warm-up", a->warmup, cnow.collisions, a->progress, 0, t_start, &r->stopped, NULL, ck,
                            x->err, sizeof x->err))) {
            hdmd_cli_err("hdmd run: warm-up: %s\n", x->err);
            return 1;
        }
        if (ck && ck->stopped_by) return 3;
        hdmd_sim_counters(s, &rec->cw);
        hdmd_sim_reset_counters(s);
        rec->phase = 1;
        rec->ke0 = hdmd_sim_kinetic_energy(s);
        hdmd_sim_momentum(s, rec->p0);
        rec->t_meas0 = hdmd_sim_time(s);
    }
    r->warm = rec->cw;
    if (ck) ck->base = rec->cw.collisions;
    if (a->coagulate && (rc = coag_start(x))) return rc;
    if (a->log_path) {
        if (resumed_measuring) { /* the log so far, cut to the checkpoint */
            if (!(x->log_tmp = hdmd_atomic_tmp_name(a->log_path))) return 1;
            if (!(x->elog.f = hdmd_checkpoint_continue(x->log_tmp, rec->log_bytes, "a", x->err, sizeof x->err))) {
                hdmd_cli_err("hdmd run: --resume: %s\n", x->err);
                free(x->log_tmp);
                x->log_tmp = NULL; /* not ours to remove */
                return 2;
            }
            x->elog.rows = rec->log_rows;
        } else {
            if (hdmd_atomic_open(a->log_path, &x->elog.f, &x->log_tmp, x->err, sizeof x->err)) {
                hdmd_cli_err("hdmd run: --event-log %s: %s\n", a->log_path, x->err);
                return 1;
            }
            fputs("time,i,j\n", x->elog.f);
        }
        hdmd_sim_set_collision_hook(s, log_collision, &x->elog);
    }
    /* a resumed measurement continues its observables; otherwise they start here */
    const int resumed_sampling = resumed_measuring && x->obs_opened;
    if (resumed_sampling) rc = obs_continue(&a->obs, s, &x->st, &x->obs_section, a->resume_path);
    else rc = obs_open(&a->obs, s, &x->st);
    if (rc) return rc;
    r->ke0 = rec->ke0;
    r->p0[0] = rec->p0[0];
    r->p0[1] = rec->p0[1];
    double t0 = now_monotonic(), cpu0 = now_cpu();
    if (ck) {
        ck->t0 = t0;
        ck->cpu0 = cpu0;
    }
    a->obs.wall_base = rec->wall;
    a->obs.cpu_base = rec->cpu;
    a->obs.t0 = t0;
    a->obs.cpu0 = cpu0;
    a->obs.ck_wall = ck ? &ck->seconds : NULL;
    a->obs.ck_cpu = ck ? &ck->cpu_seconds : NULL;
    if ((a->obs.want & OBS_SAMPLED) && !resumed_sampling && (rc = obs_sample(&a->obs, 0, x->err, sizeof x->err))) {
        hdmd_cli_err("hdmd run: --observe: %s\n", x->err);
        return 1;
    }
    hdmd_sim_counters(s, &cnow);
    rc = run_phase(s, "measure", a->ncoll, cnow.collisions, a->progress, a->max_wall, t0, &r->stopped, &a->obs, ck,
                   x->err, sizeof x->err);
    if (!rc && ck && ck->stopped_by) return 3;
    if (!rc && (a->obs.want & OBS_SAMPLED)) {
        hdmd_counters cs;
        hdmd_sim_counters(s, &cs);
        if (cs.collisions != a->obs.last_sample) rc = obs_sample(&a->obs, cs.collisions, x->err, sizeof x->err);
    }
    /* summed over the run's processes, without the time spent on checkpoints */
    r->wall = rec->wall + now_monotonic() - t0 - (ck ? ck->seconds : 0);
    r->cpu = rec->cpu + now_cpu() - cpu0 - (ck ? ck->cpu_seconds : 0);
    if (ck) {
        r->ckpt_written = ck->written;
        r->ckpt_seconds = ck->seconds;
    }
    r->resumes = rec->resumes;
    if (rc) {
        hdmd_cli_err("hdmd run: %s\n", x->err);
        return 1;
    }
    hdmd_sim_set_collision_hook(s, NULL, NULL);
    if (hdmd_sim_growth_finish(s, x->err, sizeof x->err)) { /* growth: radii and energy at the end */
        hdmd_cli_err("hdmd run: %s\n", x->err);
        return 1;
    }
    hdmd_sim_growth_info(s, &r->growth);
    if (r->growth.jammed && !x->a.quiet)
        hdmd_cli_err("hdmd run: growth stopped at t = %.17g: the packing jammed (collisions closer together "
                     "than the clock resolves; stopped_by_jamming in the summary)\n",
                     hdmd_sim_time(s));
    hdmd_sim_counters(s, &r->c);
    /* the measured time span, whatever the chunks (a resumed run's differ) */
    r->c.sim_time = hdmd_sim_time(s) - rec->t_meas0;
    r->ke1 = hdmd_sim_kinetic_energy(s);
    hdmd_sim_momentum(s, r->p1);
    r->merges = hdmd_sim_merges(s);
    r->coag_kT = hdmd_sim_coag_kT(s);
    r->grid_rebuilds = hdmd_sim_coag_rebuilds(s);
    x->a.opt.small_scan = hdmd_sim_small_scan(s); /* as it ran last: auto chooses again at every rebuild */
    /* the state now, the event loop's memory freed first (coagulating: the
     * live disks only, n the final count) */
    if (hdmd_sim_finish(s, &x->st, x->err, sizeof x->err)) {
        hdmd_cli_err("hdmd run: %s\n", x->err);
        return 1;
    }
    r->cells_x = hdmd_sim_cells_x(s);
    r->cells_y = hdmd_sim_cells_y(s);
    r->hg_levels = hdmd_sim_hgrid_levels(s);
    r->hg_ratio = hdmd_sim_hgrid_ratio(s);
    for (int k = 0; k < r->hg_levels && k < 32; k++)
        hdmd_sim_hgrid_level(s, k, &r->hg_nx[k], &r->hg_ny[k], &r->hg_cell[k], &r->hg_disks[k]);
    /* the simulation is done: free it before the final overlap check, which
     * builds its own grid, so that the two never sit in memory together */
    hdmd_sim_free(s);
    x->s = NULL;
    r->overlap = NAN;
    r->oi = r->oj = 0;
    if (hdmd_state_max_overlap(&x->st, &r->overlap, &r->oi, &r->oj)) r->overlap = NAN;
    r->kT = r->ke1 / (double)x->st.n; /* 2D: KE = N kT */
    r->Z = NAN;
    if (a->opt.observe_pressure && r->c.sim_time > 0)
        r->Z = 1.0 + r->c.virial / (2.0 * (double)x->st.n * r->kT * r->c.sim_time);
    r->rate = r->wall > 0 ? (double)r->c.collisions / r->wall : NAN;
    return 0;
}

/* A run stopped at a checkpoint (signal or --stop-after): the event log so
 * far stays in its temp file for the resume; the summary, if asked for,
 * says where the run stands, with the physics checks at the checkpoint.
 * Returns 3, or 1 when the summary cannot be written. */
static int stop_at_checkpoint(run_ctx *x)
{
    run_args *a = &x->a;
    const ckpt_ctx *ck = &x->ck;
    const hdmd_run_record *rec = &x->rec;
    hdmd_sim *s = x->s;
    if (x->elog.f) {
        fclose(x->elog.f);
        x->elog.f = NULL;
    }
    free(x->log_tmp);
    x->log_tmp = NULL;
    obs_keep(&a->obs);
    hdmd_counters c;
    hdmd_sim_counters(s, &c);
    long long run = (long long)((rec->phase == 1 ? rec->cw.collisions : 0) + c.collisions);
    hdmd_cli_err("hdmd run: stopped (%s) after %lld collisions of the run (%s): checkpoint written to %s; "
                 "continue with: hdmd run --resume %s\n",
                 ck->stopped_by, run, rec->phase == 1 ? "measurement" : "warm-up", ck->path, ck->path);
    if (!a->summary_path) return 3;
    FILE *f;
    if (hdmd_atomic_open(a->summary_path, &f, &x->sum_tmp, x->err, sizeof x->err)) {
        hdmd_cli_err("hdmd run: --summary %s: %s\n", a->summary_path, x->err);
        return 1;
    }
    size_t oi = 0, oj = 0;
    double ov = hdmd_sim_max_overlap(s, &oi, &oj), ke = hdmd_sim_kinetic_energy(s), p[2];
    hdmd_sim_momentum(s, p);
    hdmd_json j;
    hdmd_json_begin(&j, f);
    hdmd_json_bool(&j, "completed", 0);
    hdmd_json_str(&j, "stopped_by", ck->stopped_by);
    hdmd_json_str(&j, "checkpoint", ck->path);
    hdmd_json_str(&j, "phase", rec->phase == 1 ? "measurement" : "warm-up");
    hdmd_json_int(&j, "run_collisions", run);
    hdmd_json_int(&j, "warmup_target", (long long)a->warmup);
    hdmd_json_int(&j, "collisions_target", (long long)a->ncoll);
    hdmd_json_num(&j, "time", hdmd_sim_time(s));
    hdmd_json_int(&j, "n", (long long)x->st.n);
    /* the physics checks at the checkpoint (a soak looks at every one) */
    hdmd_json_num(&j, "max_overlap", ov);
    hdmd_json_open(&j, "max_overlap_pair", '[');
    hdmd_json_int(&j, NULL, (long long)x->st.id[oi]);
    hdmd_json_int(&j, NULL, (long long)x->st.id[oj]);
    hdmd_json_close(&j, ']');
    hdmd_json_num(&j, "kinetic_energy", ke);
    hdmd_json_num(&j, "energy_drift_rel", rec->phase == 1 && rec->ke0 > 0 ? (ke - rec->ke0) / rec->ke0 : NAN);
    hdmd_json_open(&j, "momentum", '[');
    hdmd_json_num(&j, NULL, p[0]);
    hdmd_json_num(&j, NULL, p[1]);
    hdmd_json_close(&j, ']');
    hdmd_json_int(&j, "late_collisions",
                  (long long)(c.late_collisions + (rec->phase == 1 ? rec->cw.late_collisions : 0)));
    hdmd_json_int(&j, "checkpoints_written", (long long)ck->written);
    hdmd_json_int(&j, "resumes", (long long)rec->resumes);
    hdmd_json_end(&j);
    if (hdmd_atomic_commit(f, x->sum_tmp, a->summary_path, x->err, sizeof x->err)) {
        hdmd_cli_err("hdmd run: --summary: %s\n", x->err);
        return 1;
    }
    free(x->sum_tmp);
    x->sum_tmp = NULL;
    return 3;
}

/* This process's peak resident memory in bytes: Linux's VmHWM, which belongs
 * to the program's own address space.  getrusage's ru_maxrss is kept across
 * exec, so a run started from a large process (pytest: ~70 MB) reported that
 * process's peak; it is the fallback where /proc is missing. */
static long long peak_rss_bytes(void)
{
    long long kb = -1;
    FILE *f = fopen("/proc/self/status", "r");
    if (f) {
        char line[256];
        while (fgets(line, sizeof line, f))
            if (sscanf(line, "VmHWM: %lld kB", &kb) == 1) break;
        fclose(f);
    }
    if (kb < 0) {
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        kb = (long long)ru.ru_maxrss;
    }
    return kb * 1024LL;
}

/* The summary's keys (docs/INTERFACE.md), in their documented order. */
static void write_summary(hdmd_json *j, const run_args *a, const hdmd_state *st, const run_result *r)
{
    const hdmd_options *opt = &a->opt;
    const hdmd_counters *c = &r->c;
    hdmd_json_str(j, "method", hdmd_method_name(opt->method));
    hdmd_json_str(j, "multiplicity", opt->multiplicity == HDMD_MULT_DEDUP ? "dedup" : "recheck");
    hdmd_json_str(j, "root", opt->root == HDMD_ROOT_STABLE ? "stable" : "textbook");
    hdmd_json_str(j, "crossing_scan", opt->crossing_scan == HDMD_SCAN_FULL ? "full" : "forward");
    hdmd_json_str(j, "hosts", hdmd_host_policy_name(opt->hosts));
    hdmd_json_str(j, "queue", opt->queue == HDMD_QUEUE_CALENDAR ? "calendar" : "heap4");
    hdmd_json_str(j, "kernel", hdmd_kernel_name(opt->kernel));
    if (opt->small_scan == HDMD_SMALL_AUTO) hdmd_json_null(j, "small_scan"); /* allpairs, hgrid */
    else hdmd_json_str(j, "small_scan", opt->small_scan == HDMD_SMALL_BATCH ? "batch" : "direct");
    hdmd_json_int(j, "reset_every", (long long)opt->reset_every);
    hdmd_json_int(j, "n", (long long)st->n);
    hdmd_json_num(j, "scale", opt->scale);
    hdmd_json_num(j, "cell_factor", opt->cell_factor);
    if (a->auto_knob) { /* cost model (issue 12): the choice and the model's table */
        const hdmd_cost_table *t = &a->auto_table;
        hdmd_json_open(j, "scale_auto", '{');
        hdmd_json_str(j, "knob", opt->method == HDMD_STANDARD ? "cell_factor" : "scale");
        hdmd_json_num(j, "chosen", t->p[t->best].value);
        hdmd_json_open(j, "model", '[');
        for (int k = 0; k < t->n; k++) {
            const hdmd_cost_point *p = &t->p[k];
            hdmd_json_open(j, NULL, '{');
            hdmd_json_num(j, "value", p->value);
            hdmd_json_int(j, "cells_x", (long long)p->cells_x);
            hdmd_json_int(j, "cells_y", (long long)p->cells_y);
            hdmd_json_num(j, "cost", p->cost);
            hdmd_json_num(j, "events", p->events);
            hdmd_json_num(j, "crossings", p->crossings);
            hdmd_json_num(j, "pair_checks", p->pair_checks);
            hdmd_json_num(j, "cell_visits", p->cell_visits);
            hdmd_json_close(j, '}');
        }
        hdmd_json_close(j, ']');
        hdmd_json_close(j, '}');
    } else hdmd_json_null(j, "scale_auto");
    hdmd_json_int(j, "cells_per_side", (long long)r->cells_x);
    hdmd_json_int(j, "cells_x", (long long)r->cells_x);
    hdmd_json_int(j, "cells_y", (long long)r->cells_y);
    if (r->hg_levels) { /* hgrid (issue 12): the levels as run */
        hdmd_json_int(j, "levels", r->hg_levels);
        hdmd_json_num(j, "level_ratio", r->hg_ratio);
        hdmd_json_open(j, "hgrid_cells", '[');
        for (int k = 0; k < r->hg_levels && k < 32; k++) {
            hdmd_json_open(j, NULL, '{');
            hdmd_json_num(j, "cell", r->hg_cell[k]);
            hdmd_json_int(j, "cells_x", (long long)r->hg_nx[k]);
            hdmd_json_int(j, "cells_y", (long long)r->hg_ny[k]);
            hdmd_json_int(j, "cells", (long long)(r->hg_nx[k] * r->hg_ny[k]));
            hdmd_json_int(j, "disks", (long long)r->hg_disks[k]);
            hdmd_json_close(j, '}');
        }
        hdmd_json_close(j, ']');
    } else {
        hdmd_json_null(j, "levels");
        hdmd_json_null(j, "level_ratio");
        hdmd_json_null(j, "hgrid_cells");
    }
    hdmd_json_num(j, "box_x", st->lx);
    hdmd_json_num(j, "box_y", st->ly);
    hdmd_json_num(j, "area_fraction", hdmd_state_area_fraction(st));
    hdmd_json_int(j, "warmup_collisions", (long long)r->warm.collisions);
    hdmd_json_int(j, "collisions", (long long)c->collisions);
    hdmd_json_int(j, "cell_crossings", (long long)c->cell_crossings);
    hdmd_json_int(j, "events", (long long)c->events);
    hdmd_json_int(j, "pair_checks", (long long)c->pair_checks);
    hdmd_json_int(j, "resets", (long long)c->resets);
    hdmd_json_int(j, "refreshes", (long long)c->refreshes);
    hdmd_json_int(j, "late_collisions", (long long)c->late_collisions);
    hdmd_json_num(j, "late_collision_max", c->late_max);
    if (hdmd_build_phase_ticks()) { /* a -DHDMD_PHASE_TICKS build: the mean time of each phase */
        static const char *phase[HDMD_PHASES] = { "top", "crossing", "rescan_first", "rescan_second", "rescan_other" };
        hdmd_json_str(j, "phase_unit", hdmd_build_phase_unit());
        hdmd_json_open(j, "phase_ticks", '{');
        for (int p = 0; p < HDMD_PHASES; p++)
            hdmd_json_num(j, phase[p], c->phase_runs[p] ? (double)c->phase_ticks[p] / (double)c->phase_runs[p] : NAN);
        hdmd_json_close(j, '}');
        hdmd_json_open(j, "phase_runs", '{');
        for (int p = 0; p < HDMD_PHASES; p++) hdmd_json_int(j, phase[p], (long long)c->phase_runs[p]);
        hdmd_json_close(j, '}');
    } else {
        hdmd_json_null(j, "phase_unit");
        hdmd_json_null(j, "phase_ticks");
        hdmd_json_null(j, "phase_runs");
    }
    hdmd_json_num(j, "wall_seconds", r->wall);
    hdmd_json_num(j, "collisions_per_minute", 60.0 * r->rate);
    hdmd_json_num(j, "collisions_per_second", r->rate);
    hdmd_json_num(j, "cpu_seconds", r->cpu);
    hdmd_json_num(j, "collisions_per_cpu_second", r->cpu > 0 ? (double)c->collisions / r->cpu : NAN);
    hdmd_json_num(j, "sim_time", c->sim_time);
    hdmd_json_num(j, "time_final", st->time);
    hdmd_json_num(j, "kinetic_energy_initial", r->ke0);
    hdmd_json_num(j, "kinetic_energy_final", r->ke1);
    hdmd_json_num(j, "energy_drift_rel", r->ke0 > 0 ? (r->ke1 - r->ke0) / r->ke0 : NAN);
    hdmd_json_open(j, "momentum_initial", '[');
    hdmd_json_num(j, NULL, r->p0[0]);
    hdmd_json_num(j, NULL, r->p0[1]);
    hdmd_json_close(j, ']');
    hdmd_json_open(j, "momentum_final", '[');
    hdmd_json_num(j, NULL, r->p1[0]);
    hdmd_json_num(j, NULL, r->p1[1]);
    hdmd_json_close(j, ']');
    hdmd_json_num(j, "max_overlap", r->overlap);
    hdmd_json_open(j, "max_overlap_pair", '[');
    hdmd_json_int(j, NULL, (long long)st->id[r->oi]);
    hdmd_json_int(j, NULL, (long long)st->id[r->oj]);
    hdmd_json_close(j, ']');
    hdmd_json_num(j, "kT_kinetic", r->kT);
    hdmd_json_num(j, "pressure_Z", r->Z);
    /* growth (issue 13): 0 / null for a static run */
    hdmd_json_num(j, "growth_rate", r->growth.rate);
    hdmd_json_int(j, "rescales", (long long)r->growth.rescales);
    hdmd_json_num(j, "pressure_final", r->growth.pressure_Z);
    hdmd_json_bool(j, "stopped_by_pressure", r->growth.stopped);
    hdmd_json_bool(j, "stopped_by_jamming", r->growth.jammed);
    if (!a->coagulate) { /* coagulation writes its own two below */
        hdmd_json_int(j, "grid_rebuilds", (long long)r->growth.grid_rebuilds);
        hdmd_json_num(j, "area_fraction_final", hdmd_state_area_fraction(st));
    }
    obs_summary(&a->obs, j);
    if (a->coagulate) { /* coagulation (issue 13) */
        hdmd_json_bool(j, "coagulate", 1);
        hdmd_json_bool(j, "thermostat", a->thermostat);
        hdmd_json_int(j, "until_disks", (long long)a->until_disks);
        hdmd_json_int(j, "merges", (long long)r->merges);
        hdmd_json_int(j, "disks_initial", (long long)r->disks0);
        hdmd_json_int(j, "disks_final", (long long)st->n);
        hdmd_json_int(j, "grid_rebuilds", (long long)r->grid_rebuilds);
        hdmd_json_num(j, "kinetic_temperature_initial", r->coag_kT);
        hdmd_json_num(j, "kinetic_temperature_final", r->kT);
        hdmd_json_num(j, "area_fraction_final", hdmd_state_area_fraction(st));
        if (a->thermostat) hdmd_json_int(j, "thermostat_seed", (long long)a->seed);
        hdmd_json_str(j, "merge_log", a->merge_log_path);
    }
    if (st->has_seed) hdmd_json_int(j, "seed", (long long)st->seed);
    else hdmd_json_null(j, "seed");
    hdmd_json_str(j, "population", st->population[0] ? st->population : NULL);
    hdmd_json_str(j, "state", a->state_path);
    hdmd_json_int(j, "peak_rss_bytes", peak_rss_bytes());
    hdmd_json_bool(j, "stopped_by_wall_limit", r->stopped);
    hdmd_json_bool(j, "completed", 1);
    hdmd_json_int(j, "checkpoint_every", (long long)a->ckpt_every);
    hdmd_json_int(j, "checkpoints_written", (long long)r->ckpt_written);
    hdmd_json_num(j, "checkpoint_seconds", r->ckpt_seconds);
    hdmd_json_int(j, "resumes", (long long)r->resumes);
    hdmd_json_open(j, "build", '{');
    hdmd_json_str(j, "compiler", hdmd_build_compiler());
    hdmd_json_str(j, "flags", hdmd_build_flags());
    hdmd_json_str(j, "precision", HDMD_PRECISION_NAME);
    hdmd_json_str(j, "revision", hdmd_build_revision());
    hdmd_json_str(j, "version", HDMD_VERSION);
    hdmd_json_close(j, '}');
}

/* Event log, observables, summary and dump, each complete under its temporary
 * name, then renamed into place together: 0, or 1 with the message printed. */
static int write_outputs(run_ctx *x)
{
    run_args *a = &x->a;
    if (x->elog.f) {
        FILE *f = x->elog.f;
        x->elog.f = NULL;
        if (hdmd_atomic_close(f, x->log_tmp, x->err, sizeof x->err)) {
            hdmd_cli_err("hdmd run: --event-log: write failed\n");
            return 1;
        }
    }
    if (x->mlog.f) {
        FILE *f = x->mlog.f;
        x->mlog.f = NULL;
        if (hdmd_atomic_close(f, x->mlog_tmp, x->err, sizeof x->err)) {
            hdmd_cli_err("hdmd run: --merge-log: write failed\n");
            return 1;
        }
    }
    if (obs_finish(&a->obs)) return 1;
    if (a->summary_path) {
        FILE *f;
        if (hdmd_atomic_open(a->summary_path, &f, &x->sum_tmp, x->err, sizeof x->err)) {
            hdmd_cli_err("hdmd run: --summary %s: %s\n", a->summary_path, x->err);
            return 1;
        }
        hdmd_json j;
        hdmd_json_begin(&j, f);
        write_summary(&j, a, &x->st, &x->r);
        hdmd_json_end(&j);
        if (hdmd_atomic_close(f, x->sum_tmp, x->err, sizeof x->err)) {
            hdmd_cli_err("hdmd run: --summary: write failed\n");
            return 1;
        }
    }
    /* the dump last of the files that can fail, so that a failed summary or
     * log leaves no dump behind (hdmd_xyz_write renames it into place) */
    if (a->dump_path && hdmd_xyz_write(a->dump_path, &x->st, x->err, sizeof x->err)) {
        hdmd_cli_err("hdmd run: --dump: %s\n", x->err);
        return 1;
    }
    /* everything written: make it visible */
    if (x->log_tmp && hdmd_atomic_rename(x->log_tmp, a->log_path, x->err, sizeof x->err)) {
        hdmd_cli_err("hdmd run: --event-log: rename failed\n");
        return 1;
    }
    free(x->log_tmp);
    x->log_tmp = NULL;
    if (x->mlog_tmp && hdmd_atomic_rename(x->mlog_tmp, a->merge_log_path, x->err, sizeof x->err)) {
        hdmd_cli_err("hdmd run: --merge-log: rename failed\n");
        return 1;
    }
    free(x->mlog_tmp);
    x->mlog_tmp = NULL;
    if (x->sum_tmp && hdmd_atomic_rename(x->sum_tmp, a->summary_path, x->err, sizeof x->err)) {
        hdmd_cli_err("hdmd run: --summary: rename failed\n");
        return 1;
    }
    free(x->sum_tmp);
    x->sum_tmp = NULL;
    return 0;
}

int hdmd_cli_run(int argc, char **argv)
{
    run_ctx *x = calloc(1, sizeof *x);
    if (!x) {
        hdmd_cli_err("hdmd run: out of memory\n");
        return 1;
    }
    run_args *a = &x->a;
    int status = parse_args(argc, argv, a);
    if (status) {
        free(x);
        return status < 0 ? 0 : status;
    }
    if ((status = check_args(a)) || (status = load(x)) || (status = run_measurement(x)) ||
        (status = write_outputs(x))) {
        if (status == 3) status = stop_at_checkpoint(x);
        goto out;
    }
    if (a->ckpt_path) remove(a->ckpt_path); /* the run is complete: nothing to resume */
    if (!a->quiet) {
        const run_result *r = &x->r;
        hdmd_cli_err("hdmd run: %s n=%zu cells=%zux%zu: %lld collisions in %.3f s = %.4g /s "
                     "(%.4g /min), max overlap %.3g%s\n",
                     hdmd_method_name(a->opt.method), x->st.n, r->cells_x, r->cells_y, (long long)r->c.collisions,
                     r->wall, r->rate, 60 * r->rate, r->overlap, r->stopped ? " [wall limit]" : "");
    }
    { /* the engine's own check: a candidate was missed and found later */
        const run_result *r = &x->r;
        long long late = (long long)(r->c.late_collisions + r->warm.late_collisions);
        if (late > 0)
            hdmd_cli_err("hdmd run: warning: %lld collisions were found too late (latest by %.3g time units): "
                         "the candidate search missed a pair\n",
                         late, r->c.late_max > r->warm.late_max ? r->c.late_max : r->warm.late_max);
    }
out:
    if (x->mlog.f) fclose(x->mlog.f);
    if (x->mlog_tmp) remove(x->mlog_tmp);
    free(x->mlog_tmp);
    free(x->mlog.id);
    if (x->elog.f) fclose(x->elog.f);
    if (x->log_tmp) remove(x->log_tmp);
    if (x->sum_tmp) remove(x->sum_tmp);
    free(x->log_tmp);
    free(x->sum_tmp);
    obs_free(&a->obs, status != 0);
    hdmd_buf_free(&x->obs_section);
    free(a->events_path);
    hdmd_sim_free(x->s);
    if (x->have_state) hdmd_state_free(&x->st);
    free(x);
    return status;
}
