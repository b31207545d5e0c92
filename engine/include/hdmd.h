/*
 * hdmd.h -- the one public header of the hdmd engine.
 *
 * Event-driven molecular dynamics of elastic hard disks in a periodic
 * rectangular box, with three interchangeable candidate searches:
 *   HDMD_ALLPAIRS     every other disk is a candidate (the reference);
 *   HDMD_STANDARD     square-ish cells of side >= the largest diameter, 3x3 block;
 *   HDMD_GENERALIZED  Bulut & Camata's generalized cell method (unit cells,
 *                     neighbour / host / projection offset lists per diameter);
 *   HDMD_HGRID        the hierarchical grid of Ogarko & Luding (levels of cells
 *                     sized for the disks, a search over every level).
 *
 * Conventions (every exported name follows them; CI rejects others):
 *   - functions and types start with hdmd_, macros and enum values with HDMD_;
 *   - all state lives in structs passed by pointer: there are no globals;
 *   - functions that can fail return 0 on success and a negative HDMD_E* code
 *     otherwise, with a human-readable message in the caller's err buffer that
 *     names the offending field and value.
 *
 * Units: the engine works in the state's own units (lengths, masses, times as
 * stored in the state file).  The scaling factor s only decides how many cells
 * the box is cut into (cells of side 1/s state units for the generalized
 * method); it never changes the physics or the numbers that are written out.
 */
#ifndef HDMD_H
#define HDMD_H

#include <stddef.h>
#include <stdint.h>
#include <float.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- precision: one source, three builds (make all-precisions) ---------- */
#if defined(HDMD_PRECISION_FLOAT)
typedef float hdmd_real;
#define HDMD_PRECISION_NAME "float"
#define HDMD_REAL_EPSILON FLT_EPSILON
#elif defined(HDMD_PRECISION_LONGDOUBLE)
typedef long double hdmd_real;
#define HDMD_PRECISION_NAME "longdouble"
#define HDMD_REAL_EPSILON LDBL_EPSILON
#else
typedef double hdmd_real;
#define HDMD_PRECISION_NAME "double"
#define HDMD_REAL_EPSILON DBL_EPSILON
#endif

#define HDMD_VERSION "0.1.0"
#define HDMD_PI 3.14159265358979323846

/* ---- error codes -------------------------------------------------------- */
enum {
    HDMD_OK = 0,
    HDMD_EINVAL = -1,  /* bad argument or bad input value              */
    HDMD_EIO = -2,     /* file could not be read or written            */
    HDMD_ENOMEM = -3,  /* allocation failed                            */
    HDMD_EFORMAT = -4, /* malformed file                               */
    HDMD_ESTATE = -5   /* physically invalid state (overlap, ...)      */
};

/* ---- a state: what a state file holds ----------------------------------- */
/* Positions are those at `time`; ids are the file's ids (any integers,
 * unique).  Metadata is carried through unchanged from file to file. */
typedef struct hdmd_state {
    size_t n;
    double lx, ly; /* box, periodic in x and y               */
    double time;   /* simulated time of the positions         */
    int64_t *id;
    hdmd_real *x, *y, *vx, *vy, *radius, *mass;
    /* metadata (header of the state file); has_seed = 0 when unknown */
    int has_seed;
    uint64_t seed;
    char population[128]; /* population name or file, "" if unknown */
    double unit_length_m; /* metres per length unit, 0 if unknown   */
    double temperature_K; /* set-up temperature, 0 if unknown       */
    double density_kg_m3; /* particle material density, 0 if unknown*/
    double kT;            /* energy unit: kT in state units, 0 if unknown */
    char extra[512];      /* other header key=value pairs, verbatim */
} hdmd_state;

int hdmd_state_alloc(hdmd_state *st, size_t n, char *err, size_t errlen);
void hdmd_state_free(hdmd_state *st);
/* The per-disk values (x, y, vx, vy, radius, mass) alone, for st->n disks;
 * n, the box, the ids and the header stay (hdmd_sim_create_taking). */
int hdmd_state_alloc_values(hdmd_state *st, char *err, size_t errlen);
void hdmd_state_free_values(hdmd_state *st);
/* hdmd_state_validate's magnitude limits, in the state's units (populations/
 * checks its own input against them, so that its messages name its fields). */
#define HDMD_STATE_LIMIT 1e50       /* lengths, speeds, |Time| within 1/LIMIT .. LIMIT */
#define HDMD_STATE_MIN_RADIUS 1e-12 /* a radius at least this much of the longer box side */
/* Checks finiteness, positive radii and masses, unique ids, box sizes,
 * magnitudes the event loop computes with safely (lengths, speeds and |Time|
 * within 1e-50 .. 1e50, finite kinetic energy and momentum, radii at least
 * 1e-12 of the box side),
 * disks no wider than half the box, and (when check_overlap) that no two
 * disks overlap by more than tol (relative to the sum of radii). */
int hdmd_state_validate(const hdmd_state *st, int check_overlap, double tol, char *err, size_t errlen);
double hdmd_state_area_fraction(const hdmd_state *st);
/* A state read into a lower precision than it was written in: pairs that
 * overlap by no more than the rounding of the box's coordinates (pairs that
 * had just collided) are moved apart along their line of centres by the
 * least amount that separates them (io/precision.c).  *pairs and *worst say
 * how many moves and the deepest overlap removed; a no-op in the double and
 * long double builds.  0, or HDMD_ENOMEM. */
int hdmd_state_separate_rounded(hdmd_state *st, size_t *pairs, double *worst);
/* Calls fn(ctx, i, j) once for every pair i < j whose bounding boxes meet
 * (the candidates for an overlap), found with the independent grid of
 * check/grid.c; coordinates are wrapped into the box.  0, or HDMD_ENOMEM. */
int hdmd_state_each_near(const hdmd_state *st, void (*fn)(void *ctx, size_t i, size_t j), void *ctx);
/* Largest overlap r_i + r_j - |r_ij| over all pairs (0 if none), checked with
 * the independent grid of check/grid.c; the pair's indices in wi, wj. */
int hdmd_state_max_overlap(const hdmd_state *st, double *worst, size_t *wi, size_t *wj);

/* Extended XYZ I/O (io/xyz.c).  Writing goes to PATH.tmp, then rename(). */
int hdmd_xyz_read(const char *path, hdmd_state *st, char *err, size_t errlen);
int hdmd_xyz_write(const char *path, const hdmd_state *st, char *err, size_t errlen);
/* One state block (count line, header, rows) to an open stream; `more` adds
 * key=value pairs to the header (NULL: none).  Used by hdmd_xyz_write and by
 * trajectory frames. */
void hdmd_xyz_fprint(FILE *f, const hdmd_state *st, const char *more);

/* ---- options of a run --------------------------------------------------- */
/* HDMD_HGRID (issue 12): the hierarchical grid of Ogarko & Luding (hgrid/hgrid.c) */
typedef enum { HDMD_ALLPAIRS = 0, HDMD_STANDARD = 1, HDMD_GENERALIZED = 2, HDMD_HGRID = 3 } hdmd_method;
/* Paper sec. 4: a large disk may appear several times among another's
 * candidates.  DEDUP skips repeats within one scan; RECHECK predicts again. */
typedef enum { HDMD_MULT_DEDUP = 0, HDMD_MULT_RECHECK = 1 } hdmd_multiplicity;
/* Collision-time root: STABLE is c / (-b + sqrt(b^2 - a c)), TEXTBOOK is
 * (-b - sqrt(b^2 - a c)) / a; they differ by cancellation near contact. */
typedef enum { HDMD_ROOT_STABLE = 0, HDMD_ROOT_TEXTBOOK = 1 } hdmd_root;
/* What a large disk scans after crossing a cell boundary: FULL rescans its
 * whole neighbour set (always correct), FORWARD only the forward projection
 * cells (the paper's economy; see geometry/cells.c for when it is unsafe). */
/* AUTO (the default): FORWARD with symmetric hosts, where it is complete,
 * FULL with the other rules. */
typedef enum { HDMD_SCAN_FULL = 0, HDMD_SCAN_FORWARD = 1, HDMD_SCAN_AUTO = 2 } hdmd_crossing_scan;
/* Host cells of a large disk (geometry/cells.c).  SYMMETRIC: a sparse cover
 * (the paper's host count) with N the cells within one cell of a host, so
 * "A sees a host of B" is symmetric and complete in both directions (the
 * exhaustive check); DENSE registers it in every immersed cell of Eq. (1)'s
 * N; SPARSE is the paper's greedy cover with Eq. (1)'s N, which fails the
 * invariant for some large-large pairs (docs/ENGINE.md). */
typedef enum { HDMD_HOSTS_DENSE = 0, HDMD_HOSTS_SPARSE = 1, HDMD_HOSTS_SYMMETRIC = 2 } hdmd_host_policy;
/* Event calendar (queue/queue.h): bucketed calendar (default) or 4-ary heap. */
typedef enum { HDMD_QUEUE_CALENDAR = 0, HDMD_QUEUE_HEAP4 = 1 } hdmd_queue_kind;

/* The candidate kernel (dynamics/kernel.h), a speed-only knob: AUTO picks
 * the widest the CPU runs; every kernel gives the same bits. */
typedef enum { HDMD_KERNEL_AUTO = 0, HDMD_KERNEL_SCALAR = 1, HDMD_KERNEL_AVX2 = 2, HDMD_KERNEL_AVX512 = 3 } hdmd_kernel;
/* The kernel's name as --kernel spells it ("unknown" for no kernel). */
const char *hdmd_kernel_name(hdmd_kernel k);
/* 0 and *k set, or -1 when str names no kernel. */
int hdmd_kernel_parse(const char *str, hdmd_kernel *k);

/* A small disk's full scan (its 3x3 block, after a collision): each
 * candidate predicted at once (DIRECT), or gathered and predicted by the
 * kernel in batches (BATCH); AUTO takes the batch where the blocks are
 * crowded (dynamics/sim.c choose_small_scan).  Speed only: the same
 * candidates, the same bits. */
typedef enum { HDMD_SMALL_AUTO = 0, HDMD_SMALL_DIRECT = 1, HDMD_SMALL_BATCH = 2 } hdmd_small_scan;

typedef struct hdmd_options {
    hdmd_method method;
    double scale;       /* generalized: cells per state length unit */
    double cell_factor; /* standard: cell side >= factor * D_max    */
    hdmd_multiplicity multiplicity;
    hdmd_root root;
    hdmd_crossing_scan crossing_scan;
    hdmd_queue_kind queue;
    hdmd_host_policy hosts;
    int64_t reset_every;        /* collisions between time-origin resets (0: never) */
    int observe_pressure;       /* accumulate the collisional virial       */
    hdmd_kernel kernel;         /* candidate kernel (speed only)           */
    hdmd_small_scan small_scan; /* small disks' full scans (speed only) */
    /* hgrid (issue 12): 0 and 0 take the Krijgsman-Ogarko-Luding recipe */
    int hgrid_levels;   /* levels (1 .. 32), 0: from the recipe or the ratio */
    double hgrid_ratio; /* cell side of a level over the next finer (> 1), 0: from the recipe */
    /* growth (issue 13, dynamics/growth.c): 0 = a static run, which pays
     * nothing for it */
    double grow;           /* G: r_i(t) = r_i(0) (1 + G t), t from the creation */
    double until_pressure; /* > 0: stop at the first growth step whose window's Z exceeds it */
} hdmd_options;

void hdmd_options_default(hdmd_options *opt);
const char *hdmd_method_name(hdmd_method m);
int hdmd_method_parse(const char *s, hdmd_method *m);

/* ---- the simulation ----------------------------------------------------- */
typedef struct hdmd_sim hdmd_sim; /* defined in dynamics/sim.h */

/* The event loop's phases that a build with -DHDMD_PHASE_TICKS times
 * (hdmd_counters.phase_ticks): the calendar's top with its look-ahead, a
 * crossing, a collision's first and second rescan (after the impulse), and
 * the rescan of a stale collision or a clock refresh. */
enum {
    HDMD_PHASE_TOP,
    HDMD_PHASE_CROSSING,
    HDMD_PHASE_RESCAN_FIRST,
    HDMD_PHASE_RESCAN_SECOND,
    HDMD_PHASE_RESCAN_OTHER,
    HDMD_PHASES
};
/* Whether this build times the phases (-DHDMD_PHASE_TICKS): 1 or 0. */
int hdmd_build_phase_ticks(void);
/* The unit of phase_ticks: "tsc" (x86's time-stamp counter) or "ns". */
const char *hdmd_build_phase_unit(void);

/* Work counters; all are reset by hdmd_sim_reset_counters(). */
typedef struct hdmd_counters {
    int64_t collisions;      /* binary collisions processed                 */
    int64_t cell_crossings;  /* centre-cell changes                         */
    int64_t events;          /* events popped from the queue (incl. stale)  */
    int64_t pair_checks;     /* candidate pair predictions computed         */
    int64_t resets;          /* time-origin resets                          */
    int64_t refreshes;       /* clock refreshes after long free flights     */
    int64_t late_collisions; /* collisions processed at a time already behind
                                the clock (found too late: a missed
                                candidate); 0 in a correct run             */
    double late_max;         /* the largest such lateness (time units)      */
    double virial;           /* sum over collisions of sigma_ij * |dp|      */
    double sim_time;         /* simulated time covered                      */
    /* the time spent in each phase (HDMD_PHASE_*) and how often it ran,
     * kept only by a -DHDMD_PHASE_TICKS build (0 otherwise): a measurement
     * tool (docs/ENGINE.md, "Where the time goes"), not saved in checkpoints */
    uint64_t phase_ticks[HDMD_PHASES];
    int64_t phase_runs[HDMD_PHASES];
} hdmd_counters;

/* Called after every processed collision (ids are state indices, i < j). */
typedef void (*hdmd_collision_fn)(void *ctx, double t, size_t i, size_t j);

int hdmd_sim_create(hdmd_sim **out, const hdmd_state *st, const hdmd_options *opt, char *err, size_t errlen);
/* hdmd_sim_create that takes st's per-disk values: they are freed as soon as
 * the simulation holds its own copy, before its cells and calendar are made,
 * so that the two never sit in memory together (N = 2e6: 48 of ~280 bytes a
 * disk at the peak).  st keeps n, the box, the ids and the header;
 * hdmd_sim_finish gives it values again.  On failure st's values are gone. */
int hdmd_sim_create_taking(hdmd_sim **out, hdmd_state *st, const hdmd_options *opt, char *err, size_t errlen);
/* The run is over: the calendar and the cells (the event loop's alone) are
 * freed, st's per-disk values allocated again if they were taken, and st
 * synced (hdmd_sim_sync).  Afterwards only the read-only queries and
 * hdmd_sim_free.  0 or HDMD_ENOMEM. */
int hdmd_sim_finish(hdmd_sim *s, hdmd_state *st, char *err, size_t errlen);
void hdmd_sim_free(hdmd_sim *s);
void hdmd_sim_set_collision_hook(hdmd_sim *s, hdmd_collision_fn fn, void *ctx);
/* Process events until `ncoll` more collisions have been processed (or the
 * simulated time reaches t_stop when t_stop > 0, or the event limit is hit).
 * Stopped by t_stop (no event, nor a growth interval's end, lies before it;
 * also when nothing is left to happen), the clock is at t_stop, rounded to
 * the precision, so hdmd_sim_sync gives every disk's position then;
 * otherwise the clock is at the last event's time.
 * Returns 0, or a negative code with the message in err: HDMD_ESTATE when
 * the dynamics breaks down (NaN, an endless zero-time loop, 1000 n + 1e8
 * events without a collision: disks that never meet), HDMD_ENOMEM when a
 * cell registration finds no memory, or the code of a growth step or a
 * merge that failed (HDMD_EINVAL, HDMD_ENOMEM, HDMD_ESTATE). */
int hdmd_sim_run(hdmd_sim *s, int64_t ncoll, double t_stop, char *err, size_t errlen);
/* At most n events per call of hdmd_sim_run (0: no limit), so that a caller
 * can look at the clock even when nothing collides; the call then returns 0
 * with fewer collisions than asked (see the counters). */
void hdmd_sim_set_event_limit(hdmd_sim *s, int64_t n);
/* Change the radius of disk i (state index) now, without rebuilding the grid.
 * The disk is processed as if it had collided.  Fails with HDMD_ESTATE if the
 * grown disk would overlap a disk registered in its neighbour cells (deeper
 * overlaps than a growth step makes are the caller's to avoid), HDMD_EINVAL
 * if it would be wider than half the box.  After a failed set_radii some
 * disks may already have their new size: re-create the simulation. */
int hdmd_sim_set_radius(hdmd_sim *s, size_t i, double r, char *err, size_t errlen);
int hdmd_sim_set_radii(hdmd_sim *s, const double *r, char *err, size_t errlen);
/* Copy positions (brought to the current time, wrapped into the box),
 * velocities, radii and the time into st (same n and order as at creation). */
void hdmd_sim_sync(const hdmd_sim *s, hdmd_state *st);
void hdmd_sim_counters(const hdmd_sim *s, hdmd_counters *c);
void hdmd_sim_reset_counters(hdmd_sim *s);
double hdmd_sim_time(const hdmd_sim *s);
/* The periodic box the simulation runs in. */
void hdmd_sim_box(const hdmd_sim *s, double *lx, double *ly);
/* A lower bound of the next change: the time of the calendar's next entry
 * (a collision, perhaps a stale one, a crossing, a clock refresh) or of the
 * growth interval's end; INFINITY if nothing is left to happen or after
 * hdmd_sim_finish.  A run with t_stop between hdmd_sim_time and it processes
 * nothing and only moves the clock. */
double hdmd_sim_next_event(hdmd_sim *s);
size_t hdmd_sim_cells_x(const hdmd_sim *s);
/* The kernel the simulation runs (AUTO resolved).  hdmd_sim_create refuses
 * (HDMD_EINVAL) a kernel that this build or CPU cannot run. */
hdmd_kernel hdmd_sim_kernel(const hdmd_sim *s);
/* How the small disks' full scans run now: DIRECT or BATCH (AUTO resolved);
 * AUTO for allpairs and hgrid, which scan no cell blocks. */
hdmd_small_scan hdmd_sim_small_scan(const hdmd_sim *s);
/* The crossing scan the simulation runs (AUTO resolved). */
hdmd_crossing_scan hdmd_sim_crossing_scan(const hdmd_sim *s);
size_t hdmd_sim_cells_y(const hdmd_sim *s);
/* hgrid (issue 12): the levels of an hgrid simulation (0 for the other
 * methods), their ratio, and level k's cells along x and y, nominal cell
 * side and disks now. */
int hdmd_sim_hgrid_levels(const hdmd_sim *s);
double hdmd_sim_hgrid_ratio(const hdmd_sim *s);
void hdmd_sim_hgrid_level(const hdmd_sim *s, int k, size_t *nx, size_t *ny, double *cell, size_t *disks);
/* Diagnostics, O(N log N) with an independent grid: largest overlap
 * (sum of radii minus distance, 0 if none) among all pairs now. */
double hdmd_sim_max_overlap(const hdmd_sim *s, size_t *pi, size_t *pj);
double hdmd_sim_kinetic_energy(const hdmd_sim *s);
void hdmd_sim_momentum(const hdmd_sim *s, double p[2]);
/* Smallest ratio distance / (r_i + r_j) over pairs, found with the same
 * independent grid (used by compression); 1e300 if no pair is close. */
double hdmd_sim_min_gap_ratio(const hdmd_sim *s, double margin);

/* ---- coagulation (issue 13; dynamics/coagulate.c) ----------------------- */
/* Called for every merge at time t: the survivor i (state index, the lower
 * of the two) absorbs j, and its diameter is now d_new. */
typedef void (*hdmd_merge_fn)(void *ctx, double t, size_t i, size_t j, double d_new);
typedef struct hdmd_coag_options {
    int thermostat;     /* merged disks get a Maxwell-Boltzmann velocity at kT */
    double kT;          /* thermostat temperature; 0: the kinetic one (KE / n) now */
    uint64_t seed;      /* the thermostat's random stream                  */
    size_t until_disks; /* hdmd_sim_run stops once this many disks are left */
} hdmd_coag_options;
/* From now on every contact merges the pair (mass, momentum and D^3
 * conserved; a merged disk that overlaps others merges with them in turn).
 * st: the state the simulation was made from (its ids name the disks that
 * hdmd_sim_sync writes from then on: the live ones, in state order, st->n
 * set to their number).  HDMD_EINVAL, HDMD_ENOMEM. */
int hdmd_sim_coagulate(hdmd_sim *s, const hdmd_state *st, const hdmd_coag_options *o, char *err, size_t errlen);
void hdmd_sim_set_merge_hook(hdmd_sim *s, hdmd_merge_fn fn, void *ctx);
/* Disks left (n without coagulation); merges so far (cascades included). */
size_t hdmd_sim_live(const hdmd_sim *s);
int64_t hdmd_sim_merges(const hdmd_sim *s);
/* 1 when coagulating and at most until_disks (or 1) disks are left. */
int hdmd_sim_coag_done(const hdmd_sim *s);
/* The thermostat temperature (NaN without coagulation). */
double hdmd_sim_coag_kT(const hdmd_sim *s);
/* Standard method: grids rebuilt because a merged disk outgrew the cells. */
int64_t hdmd_sim_coag_rebuilds(const hdmd_sim *s);
/* 1 and *o set when the simulation coagulates (a restored one too), else 0. */
int hdmd_sim_coag_options(const hdmd_sim *s, hdmd_coag_options *o);
/* The ids hdmd_sim_coagulate was given (n of them, state order); NULL if not coagulating. */
const int64_t *hdmd_sim_coag_ids(const hdmd_sim *s);

/* ---- growth (issue 13, dynamics/growth.c) -------------------------------- */
/* What a growing run has done so far (all 0 / NaN for a static run). */
typedef struct hdmd_growth_info {
    double rate;           /* G as given                                       */
    int64_t rescales;      /* growth steps: radii rebased, kinetic energy restored */
    int64_t grid_rebuilds; /* standard method: grids rebuilt for larger disks  */
    double pressure_Z;     /* reduced pressure of the last complete window (NaN: none) */
    int stopped;           /* 1: --until-pressure reached, hdmd_sim_run returns at once */
    int jammed;            /* 1: the packing jammed (8 n + 1000 collisions without the clock
                              moving); hdmd_sim_run returns at once, as when stopped */
} hdmd_growth_info;
void hdmd_sim_growth_info(const hdmd_sim *s, hdmd_growth_info *g);
/* 1 when --until-pressure stopped the growth or the packing jammed
 * (hdmd_sim_run then does nothing). */
int hdmd_sim_growth_stopped(const hdmd_sim *s);
/* The largest disk radius now (the growing radius at the current time). */
double hdmd_sim_max_radius(const hdmd_sim *s);
/* End of a growing run: radii rebased at now, kinetic energy restored, every
 * event predicted again (a no-op for a static run).  0 or an HDMD_E* code. */
int hdmd_sim_growth_finish(hdmd_sim *s, char *err, size_t errlen);

/* ---- checkpoints (io/checkpoint.c: the file; dynamics/checkpoint.c: the
 * simulation's part).  Format in docs/INTERFACE.md, "Checkpoints". ------- */
/* version 2 (this one) adds the observables' section; version 1 files
 * (no sampled observables) are still read */
#define HDMD_CHECKPOINT_VERSION 2
#define HDMD_CHECKPOINT_MAXSEC 8
/* A growable byte buffer: put appends (bad = 1 on out of memory, later puts
 * do nothing), get reads from pos (-1 and bad = 1 when fewer than len bytes
 * remain; dst is then zeroed). */
typedef struct hdmd_buf {
    unsigned char *p;
    size_t len, cap, pos;
    int bad;
} hdmd_buf;
void hdmd_buf_put(hdmd_buf *b, const void *src, size_t len);
int hdmd_buf_get(hdmd_buf *b, void *dst, size_t len);
void hdmd_buf_free(hdmd_buf *b);
/* A checkpoint in memory: n disks and up to HDMD_CHECKPOINT_MAXSEC named
 * sections (names < 16 characters).  Zero-initialise before the first add. */
typedef struct hdmd_checkpoint {
    size_t n;
    int version; /* the file's format version (read)              */
    int nsec;
    char name[HDMD_CHECKPOINT_MAXSEC][16];
    hdmd_buf sec[HDMD_CHECKPOINT_MAXSEC];
} hdmd_checkpoint;
/* A new empty section (NULL if full or the name is too long). */
hdmd_buf *hdmd_checkpoint_add(hdmd_checkpoint *ck, const char *name);
/* The section of that name, rewound to its start; NULL if absent. */
hdmd_buf *hdmd_checkpoint_section(hdmd_checkpoint *ck, const char *name);
void hdmd_checkpoint_free(hdmd_checkpoint *ck);
/* Write atomically (PATH.tmp, then rename): either the old file or the
 * complete new one is on disk, never half of one. */
int hdmd_checkpoint_write(const char *path, const hdmd_checkpoint *ck, char *err, size_t errlen);
/* Read and verify a checkpoint: HDMD_EFORMAT, with a message naming what
 * is wrong, for another file type, format version, precision or byte
 * order, a truncated file, trailing bytes or a checksum mismatch;
 * HDMD_EIO if unreadable.  On failure ck is left empty. */
int hdmd_checkpoint_read(const char *path, hdmd_checkpoint *ck, char *err, size_t errlen);
/* A file a checkpointed run writes as it goes (event log, frames, series:
 * PATH.tmp until the run completes), reopened to continue after its first
 * `bytes` bytes, the length a checkpoint recorded: what a killed process
 * wrote after it is cut off.  mode "a" (append) or "r+b" (positioned at
 * `bytes`, for files whose header is rewritten at the end).  NULL with a
 * message if the file is missing or shorter. */
FILE *hdmd_checkpoint_continue(const char *tmp, int64_t bytes, const char *mode, char *err, size_t errlen);
/* Append everything the event loop needs to go on exactly as if never
 * stopped: every disk's record with its own lazy clock, the disk order,
 * the options, the time origin and now, the counters and the loop's own
 * counters (events since a collision, same-time events, since reset).
 * Call between calls of hdmd_sim_run.  Returns 0 or HDMD_ENOMEM. */
int hdmd_sim_save(const hdmd_sim *s, hdmd_buf *out);
/* A simulation that continues a saved one bit for bit: the registry is
 * rebuilt and every disk's pending event is filed again as it was (not
 * predicted again: a re-prediction would drop stale events and change the
 * event count).  n: the disks the caller expects.  HDMD_EFORMAT (message
 * names the field) if the section is short, inconsistent or not of n disks.  Hooks and the event limit are not saved: set
 * them again. */
int hdmd_sim_restore(hdmd_sim **out, hdmd_buf *in, size_t n, char *err, size_t errlen);
/* The work counters, field by field (the sim section and callers' own).
 * _get returns -1 if a count read is negative or a sum (late_max, virial,
 * sim_time) negative or not finite, else 0 (a short buffer sets in->bad). */
void hdmd_counters_put(hdmd_buf *out, const hdmd_counters *c);
int hdmd_counters_get(hdmd_buf *in, hdmd_counters *c);
/* The options the simulation runs with. */
void hdmd_sim_options(const hdmd_sim *s, hdmd_options *opt);
/* Run kernel k from now on (AUTO: the widest this CPU runs); HDMD_EINVAL if
 * this build or CPU cannot run it.  Speed only: the bits do not change. */
int hdmd_sim_set_kernel(hdmd_sim *s, hdmd_kernel k, char *err, size_t errlen);
/* Run the small disks' full scans as m says from now on.  Speed only. */
void hdmd_sim_set_small_scan(hdmd_sim *s, hdmd_small_scan m);

/* ---- cell geometry (geometry/cells.c), exposed for tests and plots ------- */
/* Offsets (dx, dy) relative to the centre cell, for one disk radius R. */
typedef struct hdmd_offsets {
    size_t n;
    int32_t *dx, *dy;
} hdmd_offsets;

typedef struct hdmd_geometry {
    double radius;           /* R, state units                          */
    int small;               /* D < cell side: the 3x3 fast path        */
    hdmd_offsets neighbour;  /* N                                        */
    hdmd_offsets host;       /* H (subset of N)                          */
    hdmd_offsets interior;   /* cells fully inside (excluded from N)     */
    hdmd_offsets forward[4]; /* forward projection: +x, -x, +y, -y       */
    hdmd_offsets backward[4];
} hdmd_geometry;

/* Build the geometry of a disk of radius R in a grid of cells hx by hy with
 * smallest radius R0 in the system, under host rule `hosts`: Eq. (1) of the
 * paper for N (SYMMETRIC: the cells within one cell of a host, which contain
 * it); hosts dense or by a greedy cover with the cell's symmetry (see
 * geometry/cells.c for the invariants). */
int hdmd_geometry_build(hdmd_geometry *g, double R, double R0, double hx, double hy, hdmd_host_policy hosts, char *err,
                        size_t errlen);
void hdmd_geometry_free(hdmd_geometry *g);
/* "symmetric", "dense", "sparse" (the --hosts values) */
const char *hdmd_host_policy_name(hdmd_host_policy p);
int hdmd_host_policy_parse(const char *s, hdmd_host_policy *p);

/* ---- cost model (issue 12, geometry/costmodel.c): --scale auto and
 * --cell-factor auto pick the candidate grid of least predicted work per
 * collision from the state's sizes, density and the geometry above. ------ */
#define HDMD_COSTMODEL_MAXCAND 48
typedef struct hdmd_cost_point {
    double value;            /* scale s (generalized) or cell factor F (standard) */
    double cells_x, cells_y; /* the grid it makes                                  */
    /* predicted per collision */
    double events, crossings, pair_checks, cell_visits;
    double cost; /* events + weighted visits and pair checks, in events' fixed work */
} hdmd_cost_point;
typedef struct hdmd_cost_table {
    int n, best; /* candidates, the index of the least cost */
    hdmd_cost_point p[HDMD_COSTMODEL_MAXCAND];
} hdmd_cost_table;
/* Every candidate of opt->method (standard or generalized) on st, by
 * increasing cell side; 0, or HDMD_EINVAL / HDMD_ENOMEM with a message. */
int hdmd_costmodel_choose(const hdmd_state *st, const hdmd_options *opt, hdmd_cost_table *t, char *err, size_t errlen);
/* The model at one value of the knob (for tests and calibration). */
int hdmd_costmodel_eval(const hdmd_state *st, const hdmd_options *opt, double value, hdmd_cost_point *p, char *err,
                        size_t errlen);

/* ---- an independent overlap grid (check/grid.c) -------------------------- */
/* A plain uniform grid in which each disk is registered in every cell its
 * bounding box touches.  It shares no code with the cell methods above, so
 * it can check them: overlap checks, gap queries, random insertion. */
typedef struct hdmd_grid hdmd_grid;
int hdmd_grid_create(hdmd_grid **out, double lx, double ly, double cell, char *err, size_t errlen);
void hdmd_grid_free(hdmd_grid *g);
int hdmd_grid_insert(hdmd_grid *g, size_t idx, double x, double y, double r);
/* Calls fn(ctx, idx) once for every registered disk whose bounding box meets
 * the square [x-reach, x+reach] x [y-reach, y+reach] (periodic); stops early
 * and returns 1 if fn returns non-zero, else returns 0. */
int hdmd_grid_query(hdmd_grid *g, double x, double y, double reach, int (*fn)(void *ctx, size_t idx), void *ctx);
/* Minimum-image separation in a periodic box. */
double hdmd_wrap_delta(double d, double l);

/* ---- summary and build info --------------------------------------------- */
/* "gcc 12.2.0; -O2 ...; double; <git rev>" as a JSON object string. */
const char *hdmd_build_compiler(void);
const char *hdmd_build_flags(void);
const char *hdmd_build_revision(void);

#ifdef __cplusplus
}
#endif
#endif /* HDMD_H */
