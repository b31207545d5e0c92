/* dynamics/sim.h -- the simulation struct (internal to the engine).
 *
 * Invariants (kept by dynamics/events.c and dynamics/sim.c, and by
 * growth.c and coagulate.c where disks grow or merge):
 *   1. Lazy clocks.  Disk i moved freely since b[i].t: its position at time
 *      t is (b[i].x + b[i].vx (t - b[i].t), ...).  b[i].t changes only when
 *      the velocity or size changes (collision, resize, growth step, merge),
 *      at a clock refresh (a collision without a change of velocity) or at a
 *      time-origin reset, never at a cell crossing, so a collision time is a
 *      pure function of the two disks' records and every method computes the
 *      same bits.
 *   2. Counters.  d[i].cnt grows whenever disk i's trajectory changes.  A
 *      predicted collision (i, d[i].cj) is valid iff d[d[i].cj].cnt ==
 *      d[i].ccnt.
 *   3. One event per disk.  The queue holds, for each disk, the earliest of
 *      its best predicted collision (ct, cj), its next cell crossing (xt, xd)
 *      and its clock refresh (rt; events.c schedule); a stale collision is a
 *      lower bound of the disk's true next event.
 *   4. Cells (standard, generalized).  The centre cell of disk i is
 *      (d[i].cx, d[i].cy); its unwrapped column cxu = cx + kx ncx keeps
 *      b[i].x within [cxu hx, (cxu + 1) hx] (b[i].x is wrapped into [0, Lx)
 *      at every velocity change, and kx moves with it; |kx| stays tiny
 *      because no disk flies farther than refresh_len < L/2 unrefreshed).
 *      A small disk is registered in its centre cell (inline in the cell's
 *      word, or in a node where the cell is full: registry/registry.h); a
 *      large disk in its host cells (nodes hostnode[i] ..), offsets from its
 *      geometry.
 *   5. Times are relative to `origin`; absolute time = origin + now.
 *   6. Disks are renumbered: internal disk k is disk orig[k] of the state and
 *      inv[orig[k]] == k (inv is built on the first resize or merge).  The cell methods number disks in the order of their
 *      centre cells at creation, so that disks near in space are near in
 *      memory (at N = 2e6 a random order costs a cache miss per candidate).
 *      Everything that leaves the engine (hooks, sync, tie-break keys) speaks
 *      state indices, so the order never shows, not even in ties.
 *   7. Retired disks (coagulation, dynamics/coagulate.c).  dead == NULL in a
 *      run that never merges, and nothing else changes.  Once a disk merged
 *      into another, dead[i] = 1 for ever: it is in no cell, its calendar
 *      entry is at INFINITY, its counter was bumped (every prediction naming
 *      it is stale), and every loop over disks skips it (hdmd_sim_dead).
 *   8. Geometry cache.  geo[g] is the geometry of every large disk with
 *      d[i].geom == g; geo_span[5 g] holds exactly the cells of its
 *      neighbour set N and geo_span[5 g + 1 + d] those of forward[d], as row
 *      spans (events.c scan_spans reads them instead of the offsets).
 *   9. After hdmd_sim_finish the calendar and the cells are gone (q.nd and
 *      reg.cell NULL): only the read-only queries, hdmd_sim_sync and
 *      hdmd_sim_free remain.
 */
#ifndef HDMD_SIM_H
#define HDMD_SIM_H
#include <math.h>

#include "hdmd.h"
#include "queue/queue.h"
#include "registry/registry.h"

/* What a prediction reads of a disk, in one 64-byte line (for double).
 * ivx, ivy = 1/vx, 1/vy (inf for 0) serve the crossing times only, so they
 * never touch the bits of a collision time. */
typedef struct hdmd_body {
    hdmd_real x, y, vx, vy, t, r, ivx, ivy;
} hdmd_body;

/* Everything else an event of disk i reads or writes, in one more 64-byte
 * line (for double): at N = 2e6 every event starts with a cache miss on its
 * disk, and a dozen separate arrays meant a dozen misses.  Candidates read
 * only the body; the stale test reads the partner's cnt. */
typedef struct hdmd_disk {
    hdmd_real ct;   /* best collision time (INFINITY: none)          */
    hdmd_real xt;   /* next crossing time                            */
    hdmd_real rt;   /* next clock refresh (events.c: next_refresh)   */
    hdmd_real m;    /* mass                                          */
    int32_t cj;     /* partner of ct, -1 if none                     */
    uint32_t ccnt;  /* partner's counter when predicted              */
    uint32_t cnt;   /* this disk's counter (invariant 2)             */
    int32_t geom;   /* index into geo[], -1: small (the 3x3 path)    */
    int32_t cx, cy; /* centre cell (invariant 4)                     */
    int16_t kx, ky; /* unwrapped cell = cx + kx ncx (invariant 4)    */
    uint8_t xd;     /* next crossing's direction 0..3: +x, -x, +y, -y */
} hdmd_disk;

/* A set of cell offsets as spans of a row, (dy, x0 .. x1), sorted by dy then
 * x0: what a large disk's scan walks (events.c scan_spans), the cells of a
 * span contiguous in the registry.  The same cells as the offsets, no others. */
typedef struct hdmd_spans {
    size_t n;
    int32_t *v; /* 3 per span: dy, x0, x1 */
} hdmd_spans;

struct hdmd_sim {
    size_t n;
    int32_t *orig, *inv;
    hdmd_options opt;
    hdmd_real lx, ly, hlx, hly;
    hdmd_kernel kernel; /* resolved: never AUTO               */
    hdmd_body *b;
    hdmd_disk *d;
    hdmd_real refresh_len;
    hdmd_queue q;
    /* cells */
    int use_cells;
    int32_t ncx, ncy;
    hdmd_real hx, hy;
    int cross_x, cross_y;        /* crossings tracked along x / y      */
    int32_t *hostnode, *hostcap; /* large: first node, block capacity
                                      (allocated with the first large disk) */
    hdmd_registry reg;
    int nsb;         /* the small block, distinct mod grid */
    int small_batch; /* small disks' full scans as a batch (sim.c choose_small_scan) */
    int32_t sbx[9], sby[9];
    int nsf[4]; /* small forward projections          */
    int32_t sfx[4][3], sfy[4][3];
    /* the same cells as offsets of the centre cell's index, for a centre
     * cell away from the grid's edges (no wrap): the block when nsb == 9,
     * forward projection d when nsf[d] == 3 */
    int32_t sbo[9], sfo[4][3];
    hdmd_geometry *geo;   /* cache of large geometries          */
    uint8_t *geo_alias;   /* its N hits a cell twice (tiny box) */
    int32_t *geo_ext;     /* 2 per geometry: max |dx|, max |dy| of N */
    hdmd_spans *geo_span; /* 5 per geometry: N, forward[0 .. 3] as spans */
    size_t ngeo, capgeo;
    double R0; /* smallest radius the geometries assume */
    /* multiplicity */
    uint32_t *stamp;
    uint32_t scan;
    /* time */
    double origin;
    hdmd_real now;
    int64_t since_reset;
    int64_t same_time_events;
    int64_t event_limit; /* per call of hdmd_sim_run, 0: none   */
    int64_t events_since_collision;
    hdmd_real last_time;
    hdmd_counters c;
    int oom; /* a registration failed for memory    */
    hdmd_collision_fn hook;
    void *hook_ctx;
    struct hdmd_hgrid *hg; /* hgrid (issue 12): its levels (hgrid/hgrid.h); NULL for the other methods */
    /* coagulation (issue 13): NULL unless hdmd_sim_coagulate was called */
    uint8_t *dead;          /* invariant 7                              */
    struct hdmd_coag *coag; /* dynamics/coagulate.c                     */
    /* growth (issue 13, dynamics/growth.c; invariants there): a static run
     * has grow_at = INFINITY and grow_g = 0, and never reads the rest */
    hdmd_real grow_at;          /* the next growth step, in now's time  */
    hdmd_real grow_g;           /* radius growth per time unit, relative
                                   to b[].r (the radii at time 0)       */
    struct hdmd_growth *growth; /* NULL: a static run                   */
};

/* Disk i was retired by a merge (invariant 7). */
static inline int hdmd_sim_dead(const hdmd_sim *s, int32_t i) { return s->dead && s->dead[i]; }

/* Disk i's geometry index (invariant 8), -1 for a small disk. */
static inline int32_t hdmd_geom_of(const hdmd_sim *s, int32_t i) { return s->d[i].geom; }
/* Disk i's next crossing of a grid of cells hx by hy whose unwrapped centre
 * cell is (cxu, cyu), tracked along x / y where cross_x / cross_y, stored in
 * xt / xd (0..3: +x, -x, +y, -y); never before now (rounding at a
 * boundary: cross now).  The one crossing rule of the cell methods and of
 * hgrid's levels. */
static inline void hdmd_next_crossing_in(hdmd_disk *di, const hdmd_body *bi, int32_t cxu, int32_t cyu, hdmd_real hx,
                                         hdmd_real hy, int cross_x, int cross_y, hdmd_real now)
{
    /* The signs of vx, vy are a coin toss an event, so the edge and the
     * direction are selected, not branched on (a mispredicted branch costs
     * more than the arithmetic): vx > 0 crosses at the cell's right edge
     * (d = 0), vx < 0 at its left (d = 1), vx = 0 never; the same for y
     * (d = 2, 3).  The same arithmetic as one branch per case: the same bits. */
    hdmd_real t = (hdmd_real)INFINITY;
    uint8_t d = 0;
    if (cross_x) {
        hdmd_real tx = bi->t + ((hdmd_real)(cxu + (bi->vx > 0)) * hx - bi->x) * bi->ivx;
        t = bi->vx != 0 ? tx : t;
        d = (uint8_t)(bi->vx < 0);
    }
    if (cross_y) {
        hdmd_real ty = bi->t + ((hdmd_real)(cyu + (bi->vy > 0)) * hy - bi->y) * bi->ivy;
        ty = bi->vy != 0 ? ty : (hdmd_real)INFINITY;
        uint8_t dy = (uint8_t)(2 + (bi->vy < 0));
        d = ty < t ? dy : d;
        t = ty < t ? ty : t;
    }
    t = t < now ? now : t;
    di->xt = t;
    di->xd = d;
}

/* Move disk record di one cell in direction d (0..3: +x, -x, +y, -y) on a
 * grid of ncx x ncy cells, wrapping the cell and counting the wrap in kx/ky,
 * so that the unwrapped cell cx + kx ncx moves by exactly one (invariant 4;
 * hgrid's H2 on each level).  The one cell step of every method. */
static inline void hdmd_cell_step(hdmd_disk *di, int d, int32_t ncx, int32_t ncy)
{
    /* the step from a table, not a switch on d: a crossing's direction is a
     * coin toss for the branch predictor; the wraps are rare and predicted */
    static const int8_t step_x[4] = { 1, -1, 0, 0 }, step_y[4] = { 0, 0, 1, -1 };
    int32_t cx = di->cx + step_x[d], cy = di->cy + step_y[d];
    if (cx == ncx) {
        cx = 0;
        di->kx++;
    } else if (cx < 0) {
        cx = ncx - 1;
        di->kx--;
    }
    if (cy == ncy) {
        cy = 0;
        di->ky++;
    } else if (cy < 0) {
        cy = ncy - 1;
        di->ky--;
    }
    di->cx = cx;
    di->cy = cy;
}
/* Column or row c (a few grid widths off at most: a loop, not a division)
 * wrapped into 0 .. n-1:
 * the one periodic wrap of a cell index, for offsets from a centre cell. */
static inline int32_t hdmd_wrap_index(int32_t c, int32_t n)
{
    while (c < 0) c += n;
    while (c >= n) c -= n;
    return c;
}
/* Unwrapped centre cell (invariant 4). */
static inline int32_t hdmd_cxu(const hdmd_sim *s, int32_t i) { return s->d[i].cx + s->d[i].kx * s->ncx; }
static inline int32_t hdmd_cyu(const hdmd_sim *s, int32_t i) { return s->d[i].cy + s->d[i].ky * s->ncy; }

/* events.c */
void hdmd_sim_predict_all(hdmd_sim *s);
void hdmd_sim_reschedule_refreshes(hdmd_sim *s);
void hdmd_sim_rescan(hdmd_sim *s, int32_t i);
/* Set up the calendar's look-ahead prefetching for this system's size. */
void hdmd_sim_lookahead(hdmd_sim *s);
void hdmd_sim_advance(hdmd_sim *s, int32_t i, hdmd_real t);
double hdmd_sim_overlap_of(const hdmd_sim *s, int32_t i, int32_t *with);
/* How far rounding may put disk b's position now outside its cell
 * (invariant 4; invariants.c, hgrid.c's H2): a part in 1e9 of the box or 64
 * units in the last place of the build's precision, whichever is larger,
 * and as much of the flight's rounding since the clock.  The float build
 * needs the second (a position near 191 is good to 1.5e-5 there). */
static inline double hdmd_cell_tol(const hdmd_sim *s, const hdmd_body *b)
{
    const double e = 64.0 * (double)HDMD_REAL_EPSILON, span = (double)s->lx + (double)s->ly;
    const double flight = (fabs((double)b->vx) + fabs((double)b->vy)) * (fabs((double)s->now) + fabs((double)b->t));
    return (e > 1e-9 ? e : 1e-9) * span + e * flight;
}
/* invariants.c: 0, or 1 and the first invariant disk i breaks in msg (the
 * disk named by its state index); the debug build's check, and a restore's */
int hdmd_sim_disk_broken(const hdmd_sim *s, int32_t i, char *msg, size_t len);
/* invariants.c: abort with a message at the first broken invariant (debug build) */
void hdmd_sim_check_disk(const hdmd_sim *s, int32_t i);
void hdmd_sim_check_all(const hdmd_sim *s);
/* sim.c */
/* hdmd_sim_create with the internal order orig[] given (a permutation of
 * 0..n-1; NULL: the cell order), for restoring a checkpoint */
int hdmd_sim_create_ordered(hdmd_sim **out, const hdmd_state *st, const hdmd_options *opt, const int32_t *order,
                            char *err, size_t errlen);
/* Disk i registered in the cells its size and place ask for (its centre
 * cell, or a large disk's hosts; hgrid: one cell of its level): 0, or an
 * error code with the message in err. */
int hdmd_sim_register(hdmd_sim *s, int32_t i, char *err, size_t errlen);
/* Disk i's registrations taken out of every cell that holds them. */
void hdmd_sim_unregister(hdmd_sim *s, int32_t i);
/* The geometry index of a disk of radius r (-1: small), -2 on out of memory */
int32_t hdmd_sim_geometry_for(hdmd_sim *s, double r, char *err, size_t errlen);
/* standard method: the grid rebuilt for disks up to diameter dmax (sim.c) */
int hdmd_sim_regrid(hdmd_sim *s, double dmax, char *err, size_t errlen);
/* the same with the cells given (a restored checkpoint's grid) */
int hdmd_sim_regrid_cells(hdmd_sim *s, int32_t ncx, int32_t ncy, char *err, size_t errlen);
/* inv[] built (on the first resize or merge); -1 on out of memory */
int hdmd_sim_make_inverse(hdmd_sim *s, char *err, size_t errlen);
/* coagulate.c: the predicted contact of i and j at t merges them (and the
 * cascade); 0 or an error code with the message in err */
int hdmd_coag_merge(hdmd_sim *s, int32_t i, int32_t j, hdmd_real t, char *err, size_t errlen);
void hdmd_coag_free(struct hdmd_coag *c);
/* checkpoints: the coagulation part, appended to the sim section when
 * coagulating; restore after the disks are registered (it retires the dead) */
void hdmd_coag_save(const hdmd_sim *s, hdmd_buf *out);
int hdmd_coag_restore(hdmd_sim *s, hdmd_buf *in, char *err, size_t errlen);
/* row i of st from internal disk k (sim.c; hdmd_sim_sync's one row) */
void hdmd_sim_sync_one(const hdmd_sim *s, int32_t k, hdmd_state *st, size_t i);
/* hdmd_sim_sync of a run with retired disks: the live ones, in state order */
void hdmd_coag_sync(const hdmd_sim *s, hdmd_state *st);
/* every geometry again, disk i's for the radius rg[i] (NULL: b[i].r) */
int hdmd_sim_rebuild_geometries(hdmd_sim *s, const double *rg, char *err, size_t errlen);
/* growth.c (issue 13) */
int hdmd_growth_init(hdmd_sim *s, char *err, size_t errlen);
void hdmd_growth_free(hdmd_sim *s);
/* A growth step at time s->grow_at: 0, 1 (--until-pressure reached: stop)
 * or an HDMD_E* code with a message. */
int hdmd_growth_step(hdmd_sim *s, char *err, size_t errlen);
/* The packing jammed (found by hdmd_growth_impulse_b, stopped by the growth
 * step it forces or by the finish): radii and kinetic energy at now, growth
 * stopped as at --until-pressure (hdmd_growth_info.jammed). */
int hdmd_growth_jammed(hdmd_sim *s, char *err, size_t errlen);
/* checkpoints (dynamics/checkpoint.c): the growth block after the disks */
void hdmd_growth_save(const hdmd_sim *s, hdmd_buf *out);
int hdmd_growth_load(hdmd_buf *in, size_t n, struct hdmd_growth **g, hdmd_real *grow_at, hdmd_real *grow_g, char *err,
                     size_t errlen);
int hdmd_growth_attach(hdmd_sim *s, struct hdmd_growth *g, hdmd_real grow_at, hdmd_real grow_g, int32_t ncx,
                       int32_t ncy, double R0, char *err, size_t errlen);
void hdmd_growth_discard(struct hdmd_growth *g);
/* The collision of p and q (brought to contact) with b = dr.dv, d2 = |dr|^2:
 * the b of the impulse (Lubachevsky-Stillinger), and the window's virial. */
hdmd_real hdmd_growth_impulse_b(hdmd_sim *s, const hdmd_body *p, const hdmd_body *q, hdmd_real b, hdmd_real d2,
                                double mu);
#endif
