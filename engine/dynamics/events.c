/* dynamics/events.c -- the event loop: prediction, collisions, crossings.
 *
 * The calendar (queue/queue.h) holds one event per disk.  One step:
 *
 *   pop disk i with the earliest (time, key)
 *   crossing:   move i's registrations to the new centre cell, scan the cells
 *               that entered its neighbour set (forward projection; for a
 *               large disk the whole set only with --crossing-scan full, or
 *               auto with dense hosts), keep the earlier collision found,
 *               predict the next crossing;
 *   refresh:    bring i's clock to now, bump its counter and rescan it (a
 *               collision without a change of velocity: next_refresh says why);
 *   collision:  if the partner j changed since the prediction (counter), the
 *               event is stale: rescan i; else bring i and j to the contact
 *               time, exchange momentum along the line of centres, bump both
 *               counters and rescan both.
 *
 * Zero-time successive collisions are nothing special: after i-j, a disk k
 * touching i is predicted at dt = 0 and processed as the next binary
 * collision (paper sec. 3.1); the pair i-j itself is receding and is not
 * predicted again.  Events at equal times are ordered by key (queue.h), the
 * same in every method, so identical states give identical sequences.
 *
 * Invariants: dynamics/sim.h.
 */
#include <math.h>
#include <string.h>
#include <stdio.h>

#include "dynamics/sim.h"
#include "dynamics/kernel.h"
#include "hgrid/hgrid.h"

#define INF ((hdmd_real)INFINITY)

/* The phases' clocks (hdmd.h HDMD_PHASE_*), in a -DHDMD_PHASE_TICKS build
 * only: x86's time-stamp counter (no fence: a phase lasts hundreds of ticks
 * and the sums are what is read), elsewhere CLOCK_MONOTONIC's nanoseconds.
 * A clock moves no state, so the event log is the same bits
 * (tests/test_engine_phase_ticks.py); the default build compiles it away.
 * It replaces the throwaway rdtsc builds of issue 9's eighteenth pass: perf
 * with cpu-clock in a VM puts samples where the guest was interrupted. */
#ifdef HDMD_PHASE_TICKS
#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
static inline uint64_t phase_clock(void) { return __rdtsc(); }
const char *hdmd_build_phase_unit(void) { return "tsc"; }
#else
#include <time.h>
static inline uint64_t phase_clock(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}
const char *hdmd_build_phase_unit(void) { return "ns"; }
#endif
int hdmd_build_phase_ticks(void) { return 1; }
#define PHASE_BEGIN(v) const uint64_t v = phase_clock()
#define PHASE_END(s, p, v)                                                                                             \
    do {                                                                                                               \
        (s)->c.phase_ticks[p] += phase_clock() - (v);                                                                  \
        (s)->c.phase_runs[p]++;                                                                                        \
    } while (0)
#else
int hdmd_build_phase_ticks(void) { return 0; }
const char *hdmd_build_phase_unit(void) { return "tsc"; }
#define PHASE_BEGIN(v) ((void)0)
#define PHASE_END(s, p, v) ((void)0)
#endif

/* tie-break key of the pair (i, j) in state indices (queue.h) */
static inline uint64_t pair_key(const hdmd_sim *s, int32_t i, int32_t j)
{
    return hdmd_event_key(s->orig[i], j < 0 ? -1 : s->orig[j]);
}

/* The box and the root formula, as the kernels take them. */
static inline hdmd_kparams kparams(const hdmd_sim *s)
{
    hdmd_kparams k = { s->lx, s->ly, s->hlx, s->hly, s->opt.root == HDMD_ROOT_TEXTBOOK };
    return k;
}

/* A scan of disk i: candidates are gathered from the cells into a buffer
 * (the disk itself and dedup repeats left out), their contact times computed
 * by the kernel in batches, and the earliest kept, ties broken by the pair
 * key -- the minimum of a total order, so neither the order of the cells nor
 * the batching can change the result.  The best starts as i's current
 * prediction (a crossing keeps what it had). */
enum { SCAN_CAP = 256 };
typedef struct {
    hdmd_kparams kp;
    hdmd_body bi;
    hdmd_real t; /* best so far */
    int32_t j;
    int64_t checks;
    size_t n; /* candidates waiting in cand[] */
    int32_t cand[SCAN_CAP + HDMD_KERNEL_PAD];
} scan_state;

/* The direct scan of a small disk: its 3x3 block holds about two candidates,
 * too few for a batch to pay (measured: 0.84 of the direct rate on row 1),
 * so each is predicted as it is found and the best kept in registers.  The
 * same hdmd_predict, the same selection: the same bits. */
typedef struct {
    hdmd_kparams kp;
    hdmd_body bi;
    hdmd_real t;
    int32_t j;
    int64_t checks;
} scan_direct;

/* A batch scan of disk i begins: empty, its best so far i's prediction. */
static inline void scan_begin_best(const hdmd_sim *s, int32_t i, scan_state *sc)
{
    sc->kp = kparams(s);
    sc->bi = s->b[i];
    sc->t = s->d[i].ct;
    sc->j = s->d[i].cj;
    sc->checks = 0;
    sc->n = 0;
}

/* Keep partner j at time t if it is earlier than the best (*bt, *bj) so far,
 * ties broken by the pair key: the one selection rule of every scan. */
static inline __attribute__((always_inline)) void keep_earlier(const hdmd_sim *s, int32_t i, hdmd_real t, int32_t j,
                                                               hdmd_real *bt, int32_t *bj)
{
    if (t < *bt || (t == *bt && t < INF && pair_key(s, i, j) < pair_key(s, i, *bj))) {
        *bt = t;
        *bj = j;
    }
}

/* Keep the earliest of the n candidates cand[] with times t[]. */
static inline void scan_select(const hdmd_sim *s, int32_t i, scan_state *sc, const int32_t *cand, const hdmd_real *t,
                               size_t n)
{
    for (size_t q = 0; q < n; q++) keep_earlier(s, i, t[q], cand[q], &sc->t, &sc->j);
}

/* Predict the waiting candidates and keep the best. */
static void scan_flush(const hdmd_sim *s, int32_t i, scan_state *sc)
{
    size_t n = sc->n;
    if (!n) return;
    hdmd_real t[SCAN_CAP + HDMD_KERNEL_PAD];
    int32_t j[SCAN_CAP + HDMD_KERNEL_PAD];
    /* the self pair (INFINITY) in the kernels' read-ahead: a whole pad's
     * worth, whatever n is (cand has the room), so that the loop's count is
     * a constant (as n mod 8 it mispredicted, 2.4 a collision on row 4) */
    for (size_t q = 0; q < HDMD_KERNEL_PAD; q++) sc->cand[n + q] = i;
    size_t m = s->growth /* growth.c */
        ? hdmd_kernel_below_grow(&sc->kp, s->grow_g, s->b, &sc->bi, sc->cand, n, sc->t, t, j)
        : hdmd_kernel_below(s->kernel, &sc->kp, s->b, &sc->bi, sc->cand, n, sc->t, t, j);
    scan_select(s, i, sc, j, t, m);
    sc->checks += (int64_t)n;
    sc->n = 0;
}

/* A crowded cell c (registry.h): the kernel reads the cell's own array, in
 * pieces of SCAN_CAP.  i itself is there when c is its centre cell (small
 * disks only live in crowded cells): it predicts INFINITY and is not counted
 * as a check. */
static void scan_crowd(hdmd_sim *s, int32_t i, int32_t c, scan_state *sc)
{
    hdmd_crowd *cr = &s->reg.crowd[c];
    hdmd_real t[SCAN_CAP + HDMD_KERNEL_PAD];
    int32_t j[SCAN_CAP + HDMD_KERNEL_PAD];
    for (int32_t off = 0; off < cr->n; off += SCAN_CAP) {
        size_t n = (size_t)(cr->n - off < SCAN_CAP ? cr->n - off : SCAN_CAP);
        /* the read-ahead past the last member: the self pair, in the
         * array's scratch room (cap >= n + HDMD_CROWD_PAD) */
        for (size_t q = n; q % HDMD_KERNEL_PAD; q++) cr->m[off + (int32_t)q] = i;
        size_t m = s->growth ? hdmd_kernel_below_grow(&sc->kp, s->grow_g, s->b, &sc->bi, cr->m + off, n, sc->t, t, j)
                             : hdmd_kernel_below(s->kernel, &sc->kp, s->b, &sc->bi, cr->m + off, n, sc->t, t, j);
        scan_select(s, i, sc, j, t, m);
    }
    sc->checks += cr->n - (c == s->d[i].cy * s->ncx + s->d[i].cx);
}

/* grow: a constant at every call (growing disks' own copy of the loop, so
 * the static one never tests it) */
static inline __attribute__((always_inline)) void direct_take(const hdmd_sim *s, int32_t i, scan_direct *sd, int32_t j,
                                                              const int grow)
{
    sd->checks++;
    hdmd_real t =
        grow ? hdmd_predict_grow(&sd->kp, s->grow_g, &sd->bi, &s->b[j]) : hdmd_predict(&sd->kp, &sd->bi, &s->b[j]);
    keep_earlier(s, i, t, j, &sd->t, &sd->j);
}

/* Candidate j into the batch (flushed through the kernel when full). */
static inline void scan_push(const hdmd_sim *s, int32_t i, scan_state *sc, int32_t j)
{
    if (sc->n >= SCAN_CAP) scan_flush(s, i, sc); /* n never exceeds SCAN_CAP */
    sc->cand[sc->n++] = j;
}

/* A scan's best (t, j) and its checks become disk i's prediction; the
 * partner's counter is read only when the prediction changed (a miss at
 * large N, which lookahead_deep asks for an event ahead). */
static inline __attribute__((always_inline)) void take_best(hdmd_sim *s, int32_t i, hdmd_real t, int32_t j,
                                                            int64_t checks)
{
    s->c.pair_checks += checks;
    if (j != s->d[i].cj || t != s->d[i].ct) {
        s->d[i].ct = t;
        s->d[i].cj = j;
        s->d[i].ccnt = s->d[j].cnt;
    }
}

/* A batch scan's end: the batch flushed, its best taken. */
static inline void scan_end(hdmd_sim *s, int32_t i, scan_state *sc)
{
    scan_flush(s, i, sc);
    take_best(s, i, sc->t, sc->j, sc->checks);
}

/* A new stamp for one scan of disk i (multiplicity dedup). */
static inline uint32_t scan_begin(hdmd_sim *s, int32_t i)
{
    /* no stamps without large disks: nothing can then appear twice */
    if (s->opt.multiplicity != HDMD_MULT_DEDUP || !s->stamp) return 0;
    if (++s->scan == 0) {
        memset(s->stamp, 0, s->n * sizeof *s->stamp);
        s->scan = 1;
    }
    s->stamp[i] = s->scan;
    return s->scan;
}

/* Gather the candidates registered in the given cells (i itself and dedup
 * repeats left out) into the batch sc, or predict each at once into sd
 * (exactly one of the two is given; the choice is a constant at every call,
 * so each caller gets its own loop). */
#define TAKE(j)                                                                                                        \
    do {                                                                                                               \
        if (sd) direct_take(s, i, sd, (j), grow);                                                                      \
        else scan_push(s, i, sc, (j));                                                                                 \
    } while (0)
/* Whether j was met already in this scan (stamped), stamping it if not. */
static inline int seen(hdmd_sim *s, int32_t j, uint32_t scan)
{
    if (s->stamp[j] == scan) return 1;
    s->stamp[j] = scan;
    return 0;
}
/* The lists noted by a scan (their heads lists[0 .. nl)): host registrations
 * of large disks, deduped by stamp (scan != 0), and small disks that do not
 * fit inline; i itself left out.  Each to the batch sc, or predicted at once
 * into sd (a constant at every call).  A large disk's spans (scan_spans)
 * and a small disk's gathered block (scan_cells) note them. */
static inline __attribute__((always_inline)) void take_lists(hdmd_sim *s, int32_t i, const int32_t *lists, int nl,
                                                             uint32_t scan, scan_state *sc, scan_direct *sd)
{
    const hdmd_node *node = s->reg.node;
    for (int q = 0; q < nl; q++)
        for (int32_t k = lists[q]; k >= 0; k = node[k].next) {
            int32_t j = node[k].owner;
            int large = j < 0;
            if (large) j = ~j;
            if (j == i) continue;
            if (scan && large) {
                if (s->stamp[j] == scan) continue;
                s->stamp[j] = scan;
            }
            if (sd) direct_take(s, i, sd, j, 0);
            else scan_push(s, i, sc, j);
        }
}

/* Append cell c's inline disks to g[*m..], each stored whatever it holds and
 * counted only when it is a disk (and, with self, not i): no branch on
 * whether the cell holds someone.  Returns the cell's list word. */
static inline __attribute__((always_inline)) int32_t gather_inline(const hdmd_cell *c, int32_t i, const int self,
                                                                   int32_t *g, uint32_t *m)
{
    const int32_t j0 = c->first, more = c->more, j1 = -2 - more; /* hdmd_cell_second */
    g[*m] = j0;
    *m += ((uint32_t)~j0 >> 31) & (uint32_t)(!self || j0 != i);
    g[*m] = j1;
    *m += ((uint32_t)~j1 >> 31) & (uint32_t)(!self || j1 != i);
    return more;
}

/* Scan the registrations of cells[0 .. nc) as collision partners of i, into
 * the batch sc or predicted at once into sd (TAKE above); form 9 or 3 (a
 * constant): the small disk's block or forward cells, gathered without a
 * branch on occupancy; form 0: any cells, one by one. */
static inline __attribute__((always_inline)) void scan_cells(hdmd_sim *s, int32_t i, size_t nc, const int32_t *cells,
                                                             int dedup_all, uint32_t scan, scan_state *sc,
                                                             scan_direct *sd, const int grow, const int form)
{
    const hdmd_node *node = s->reg.node;
    const hdmd_cell *cell = s->reg.cell;
    const int dedup = scan != 0;
    if (s->reg.crowd) { /* crowded cells always go as a batch (scan_small) */
        for (size_t o = 0; o < nc; o++) scan_crowd(s, i, cells[o], sc);
        return;
    }
    if (form && !(dedup && dedup_all)) {
        /* a small disk's block (form 9: 9 distinct cells, i in the centre
         * one, cells[4]) or forward projection (form 3: 3 distinct cells, i
         * in none): the inline disks gathered without a branch on whether a
         * cell holds someone (a coin toss for the predictor at 0.2 disks a
         * cell), then predicted one by one (direct: sd) or left in the batch
         * (sc), which they were gathered into */
        int32_t gbuf[2 * 9], lh[9];
        if (!sd && sc->n + 2 * 9 > SCAN_CAP) scan_flush(s, i, sc);
        int32_t *g = sd ? gbuf : sc->cand + sc->n;
        uint32_t m = 0;
        int32_t all = -1; /* direct: the AND of the list words, >= 0 iff some cell has a list */
        int nl = 0;       /* batch: the list heads, lh[0 .. nl) (a block by large disks' hosts has several) */
#pragma GCC unroll 9
        for (int o = 0; o < form; o++) { /* unrolled: o, and so self, constants */
            const int32_t more = gather_inline(&cell[cells[o]], i, form == 9 && o == 4, g, &m);
            if (sd) all &= more;
            else {
                lh[nl] = more;
                nl += more >= 0;
            }
        }
        if (sd)
            for (uint32_t q = 0; q < m; q++) TAKE(g[q]);
        else sc->n += m;
        if (!sd || __builtin_expect(all >= 0, 0)) { /* lists: hosts, or a third small disk */
            if (sd)
                for (int o = 0; o < form; o++) lh[nl++] = cell[cells[o]].more;
            take_lists(s, i, lh, nl, scan, sc, sd); /* scan != 0 exactly when dedup */
        }
    } else
        for (size_t o = 0; o < nc; o++) {
            const hdmd_cell *c = &cell[cells[o]];
            const int32_t j0 = c->first, more = c->more;
            if (!sd && !(dedup && dedup_all)) {
                /* the inline disks: small, each registered once, filled from
                 * the front; gathered without a branch, i left out wherever */
                if (sc->n + HDMD_CELL_INLINE > SCAN_CAP) scan_flush(s, i, sc);
                uint32_t m = (uint32_t)sc->n;
                gather_inline(c, i, 1, sc->cand, &m);
                sc->n = m;
            } else if (j0 >= 0) {
                if (j0 != i && !(dedup && dedup_all && seen(s, j0, scan))) TAKE(j0);
                if (more <= -2) { /* a second inline disk, and then no list */
                    const int32_t j1 = -2 - more;
                    if (j1 != i && !(dedup && dedup_all && seen(s, j1, scan))) TAKE(j1);
                    continue;
                }
            }
            /* the list: host registrations of large disks (and small disks
             * that do not fit inline).  A large disk may appear once per host
             * (paper sec. 4): dedup skips the repeats, recheck predicts them
             * again.  more < 0 (nothing, or a second inline disk): no list. */
            for (int32_t k = more; k >= 0; k = node[k].next) {
                int32_t j = node[k].owner;
                int large = j < 0;
                if (large) j = ~j;
                if (j == i) continue;
                if (dedup && (large || dedup_all)) {
                    if (s->stamp[j] == scan) continue;
                    s->stamp[j] = scan;
                }
                TAKE(j);
            }
        }
#ifdef HDMD_SLOW_EXTRA_PASS
    /* a deliberately wasteful second pass, for showing that the benchmark
     * gate catches a slower engine (make -C engine EXTRA_CFLAGS=-DHDMD_SLOW_EXTRA_PASS) */
    for (size_t o = 0; o < nc; o++) {
        const hdmd_cell *c = &cell[cells[o]];
        if (c->first >= 0 && c->first != i) TAKE(c->first);
        if (hdmd_cell_second(c) >= 0 && hdmd_cell_second(c) != i) TAKE(hdmd_cell_second(c));
        for (int32_t k = c->more; k >= 0; k = node[k].next) {
            int32_t j = node[k].owner < 0 ? ~node[k].owner : node[k].owner;
            if (j != i) TAKE(j);
        }
    }
#endif
}
#undef TAKE

/* Scan the cells at offsets (ox[k], oy[k]) from i's centre cell, all within
 * ext[0], ext[1] of it: away from the box edges no wrap is needed. */
static void scan_offsets(hdmd_sim *s, int32_t i, size_t no, const int32_t *ox, const int32_t *oy, int dedup_all,
                         const int32_t *ext)
{
    enum { CHUNK = 256 };
    int32_t cells[CHUNK];
    const int32_t cx = s->d[i].cx, cy = s->d[i].cy, ncx = s->ncx, ncy = s->ncy;
    const int inside = cx >= ext[0] && cx + ext[0] < ncx && cy >= ext[1] && cy + ext[1] < ncy;
    const int32_t base = cy * ncx + cx;
    const uint32_t scan = scan_begin(s, i);
    scan_state sc;
    scan_begin_best(s, i, &sc);
    for (size_t o0 = 0; o0 < no; o0 += CHUNK) {
        size_t nc = no - o0 < CHUNK ? no - o0 : CHUNK;
        if (inside)
            for (size_t o = 0; o < nc; o++) cells[o] = base + oy[o0 + o] * ncx + ox[o0 + o];
        else
            for (size_t o = 0; o < nc; o++)
                cells[o] = hdmd_wrap_index(cy + oy[o0 + o], ncy) * ncx + hdmd_wrap_index(cx + ox[o0 + o], ncx);
        scan_cells(s, i, nc, cells, dedup_all, scan, &sc, NULL, 0, 0); /* one stamp for all chunks */
    }
    scan_end(s, i, &sc);
}

/* A large disk's scan of the cells sp names around its centre cell, span by
 * span, the cells of a span contiguous in the registry (a span across the
 * box's edge in two pieces): scan_offsets' candidates and checks.  A large
 * disk's neighbour set is ~170 cells a scan (row 4), and the general loop
 * (scan_cells) spent ~50 instructions a cell on it (callgrind).  Here the
 * slots, which hold small disks only -- never i, which is large -- each
 * registered once and filled from the front (registry.h), are copied without
 * a test and counted by sign, with one room check a piece; the cells that
 * have a list are noted and their lists walked at the end.  The order of the
 * candidates changes nothing: the selection is the minimum of a total order.
 * Not for a set that reaches around the box onto itself (geo_alias), where
 * a cell can be named twice. */
enum { SPAN_PIECE = 64, SPAN_LISTS = 256 };
static void scan_spans(hdmd_sim *s, int32_t i, const hdmd_spans *sp)
{
    const int32_t cx = s->d[i].cx, cy = s->d[i].cy, ncx = s->ncx, ncy = s->ncy;
    const hdmd_cell *cell = s->reg.cell;
    const uint32_t scan = scan_begin(s, i);
    scan_state sc;
    scan_begin_best(s, i, &sc);
    int32_t lists[SPAN_LISTS];
    int nl = 0;
    for (size_t k = 0; k < sp->n; k++) {
        const int32_t *v = &sp->v[3 * k];
        const int32_t row = hdmd_wrap_index(cy + v[0], ncy) * ncx, a = hdmd_wrap_index(cx + v[1], ncx);
        int32_t left = v[2] - v[1] + 1, col = a;
        while (left > 0) { /* pieces: at the box's edge, and of at most SPAN_PIECE cells */
            int32_t m = ncx - col < left ? ncx - col : left;
            if (m > SPAN_PIECE) m = SPAN_PIECE;
            if (sc.n + HDMD_CELL_INLINE * (size_t)m > SCAN_CAP) scan_flush(s, i, &sc);
            if (nl + m > SPAN_LISTS) {
                take_lists(s, i, lists, nl, scan, &sc, NULL);
                nl = 0;
                if (sc.n + HDMD_CELL_INLINE * (size_t)m > SCAN_CAP) scan_flush(s, i, &sc);
            }
            const hdmd_cell *c = &cell[row + col];
            size_t n = sc.n;
            for (int32_t q = 0; q < m; q++) {
                /* the second is stored after the first whether or not the
                 * first is there: with no first there is no second either */
                const int32_t j0 = c[q].first, j1 = hdmd_cell_second(&c[q]);
                sc.cand[n] = j0;
                sc.cand[n + 1] = j1;
                n += (size_t)(j0 >= 0) + (size_t)(j1 >= 0);
                lists[nl] = c[q].more;
                nl += c[q].more >= 0;
            }
            sc.n = n;
            left -= m;
            col = col + m == ncx ? 0 : col + m;
        }
    }
    take_lists(s, i, lists, nl, scan, &sc, NULL);
    scan_end(s, i, &sc);
}

/* A large disk g's scan of its set q (0: N, 1 + d: forward[d]). */
static inline void scan_large(hdmd_sim *s, int32_t i, int32_t g, int q)
{
    const hdmd_offsets *o = q == 0 ? &s->geo[g].neighbour : &s->geo[g].forward[q - 1];
    if (!s->geo_alias[g]) scan_spans(s, i, &s->geo_span[5 * g + q]);
    else scan_offsets(s, i, o->n, o->dx, o->dy, s->geo_alias[g], &s->geo_ext[2 * g]);
}

/* A direct scan's best becomes i's prediction (counted checks). */
static inline __attribute__((always_inline)) void direct_end(hdmd_sim *s, int32_t i, const scan_direct *sd)
{
    take_best(s, i, sd->t, sd->j, sd->checks);
}

/* A growing small disk's cells, each candidate predicted at once with
 * hdmd_predict_grow: the direct path below with its own copy of the loop.
 * Not inlined: inlined, a growth test here made the static path 2.7 % more
 * instructions (callgrind, row 1). */
static __attribute__((noinline)) void scan_small_grow(hdmd_sim *s, int32_t i, int nsb, const int32_t *cells,
                                                      uint32_t scan)
{
    scan_direct sd = { kparams(s), s->b[i], s->d[i].ct, s->d[i].cj, 0 };
    scan_cells(s, i, (size_t)nsb, cells, 0, scan, NULL, &sd, 1, 0);
    direct_end(s, i, &sd);
}

/* The standard method's crowded cells (registry.h) and crowded blocks
 * (scan_block_batch): batches pay. */
static __attribute__((noinline)) void scan_small_batch(hdmd_sim *s, int32_t i, int nsb, const int32_t *cells,
                                                       uint32_t scan)
{
    scan_state sc;
    scan_begin_best(s, i, &sc);
    if (nsb == 9) scan_cells(s, i, 9, cells, 0, scan, &sc, NULL, 0, 9); /* a 3 x 3 block, the centre cells[4] */
    else scan_cells(s, i, (size_t)nsb, cells, 0, scan, &sc, NULL, 0, 0);
    scan_end(s, i, &sc);
}

/* A small disk's scan of the given cells (its block or a forward
 * projection).  Inlined into its two callers, the crowded and the growing
 * cases out of line: as one function it spent 19 instructions a call saving
 * and restoring registers (callgrind, row 1: 1.7 million calls). */
static inline __attribute__((always_inline)) void scan_small_cells(hdmd_sim *s, int32_t i, int nsb,
                                                                   const int32_t *cells, const int form)
{
    const uint32_t scan = scan_begin(s, i);
    if (s->reg.crowd) {
        scan_small_batch(s, i, nsb, cells, scan);
        return;
    }
    if (s->growth) { /* growing disks: their own kernel, out of the static path's way */
        scan_small_grow(s, i, nsb, cells, scan);
        return;
    }
    scan_direct sd = { kparams(s), s->b[i], s->d[i].ct, s->d[i].cj, 0 };
    scan_cells(s, i, (size_t)nsb, cells, 0, scan, NULL, &sd, 0, form);
    direct_end(s, i, &sd);
}

/* Whether the centre cell (cx, cy) has a neighbour on every side without a
 * wrap: then its block and forward cells are the offsets sbo, sfo of its
 * index (sim.h), a few adds instead of wrapped columns and rows chosen by
 * direction (row 1: 1.3 mispredicted branches a crossing, callgrind). */
static inline int away_from_edges(int32_t cx, int32_t cy, int32_t ncx, int32_t ncy)
{
    return (uint32_t)(cx - 1) < (uint32_t)(ncx - 2) && (uint32_t)(cy - 1) < (uint32_t)(ncy - 2);
}

/* The cells of the small disk's block (or of its forward projection),
 * computed from three wrapped columns and rows. */
static inline __attribute__((always_inline)) void block_cells(const hdmd_sim *s, int32_t i, int nsb, const int32_t *ox,
                                                              const int32_t *oy, int32_t *cells)
{
    const int32_t cx = s->d[i].cx, cy = s->d[i].cy, ncx = s->ncx, ncy = s->ncy;
    if (nsb == 9 && away_from_edges(cx, cy, ncx, ncy)) {
        const int32_t base = cy * ncx + cx;
#pragma GCC unroll 9
        for (int o = 0; o < 9; o++) cells[o] = base + s->sbo[o];
        return;
    }
    const int32_t col[3] = { cx == 0 ? ncx - 1 : cx - 1, cx, cx + 1 == ncx ? 0 : cx + 1 };
    const int32_t row[3] = { (cy == 0 ? ncy - 1 : cy - 1) * ncx, cy * ncx, (cy + 1 == ncy ? 0 : cy + 1) * ncx };
    if (nsb == 9) /* the whole block of a grid of >= 3 x 3 cells (the set small_block lists), unrolled:
                     the table walk was 7 % of row 1's instructions (callgrind) */
        for (int b = 0; b < 3; b++)
            for (int a = 0; a < 3; a++) cells[3 * b + a] = row[b] + col[a];
    else
        for (int o = 0; o < nsb; o++) cells[o] = row[oy[o] + 1] + col[ox[o] + 1];
}

/* Small disk i's scan of the nsb cells at offsets (ox, oy) from its centre
 * cell (its 3 x 3 block, or another set on a small grid). */
static inline void scan_small(hdmd_sim *s, int32_t i, int nsb, const int32_t *ox, const int32_t *oy)
{
    int32_t cells[9];
    block_cells(s, i, nsb, ox, oy, cells);
    if (nsb == 9) scan_small_cells(s, i, 9, cells, 9); /* a block of 3 x 3 distinct cells, the centre cells[4] */
    else scan_small_cells(s, i, nsb, cells, 0);
}

/* A small disk's full scan as a batch (s->small_batch, sim.c
 * choose_small_scan): its block's candidates gathered, then predicted by the
 * kernel four or eight at a time -- the same candidates and selection as
 * the direct scan, the same bits.  Out of line: the direct path keeps its
 * registers (row 1). */
static __attribute__((noinline)) void scan_block_batch(hdmd_sim *s, int32_t i)
{
    int32_t cells[9];
    block_cells(s, i, s->nsb, s->sbx, s->sby, cells);
    scan_small_batch(s, i, s->nsb, cells, scan_begin(s, i));
}

/* The small disk's forward projection after a crossing in direction d (its
 * centre cell already moved): the column (+x, -x) or row (+y, -y) of three
 * cells beyond the new centre cell, computed alone -- the same cells as
 * sfx/sfy list for a grid of >= 3 cells across (small_block); the table
 * otherwise.  3.4 of row 1's 4.45 events a collision are crossings. */
static inline void scan_forward(hdmd_sim *s, int32_t i, int d)
{
    if (s->nsf[d] != 3) {
        scan_small(s, i, s->nsf[d], s->sfx[d], s->sfy[d]);
        return;
    }
    const int32_t cx = s->d[i].cx, cy = s->d[i].cy, ncx = s->ncx, ncy = s->ncy;
    int32_t cells[3];
    if (away_from_edges(cx, cy, ncx, ncy)) {
        const int32_t base = cy * ncx + cx;
        cells[0] = base + s->sfo[d][0];
        cells[1] = base + s->sfo[d][1];
        cells[2] = base + s->sfo[d][2];
    } else if (d < 2) { /* the column cx +- 1, rows cy - 1 .. cy + 1 */
        const int32_t c = d == 0 ? (cx + 1 == ncx ? 0 : cx + 1) : (cx == 0 ? ncx - 1 : cx - 1);
        cells[0] = (cy == 0 ? ncy - 1 : cy - 1) * ncx + c;
        cells[1] = cy * ncx + c;
        cells[2] = (cy + 1 == ncy ? 0 : cy + 1) * ncx + c;
    } else { /* the row cy +- 1, columns cx - 1 .. cx + 1 */
        const int32_t r = (d == 2 ? (cy + 1 == ncy ? 0 : cy + 1) : (cy == 0 ? ncy - 1 : cy - 1)) * ncx;
        cells[0] = r + (cx == 0 ? ncx - 1 : cx - 1);
        cells[1] = r + cx;
        cells[2] = r + (cx + 1 == ncx ? 0 : cx + 1);
    }
    scan_small_cells(s, i, 3, cells, 3);
}

/* Next cell crossing of disk i (cell methods), stored in xt/xd. */
static inline void next_crossing(hdmd_sim *s, int32_t i)
{
    hdmd_next_crossing_in(&s->d[i], &s->b[i], hdmd_cxu(s, i), hdmd_cyu(s, i), s->hx, s->hy, s->cross_x, s->cross_y,
                          s->now);
}

/* The time schedule files (without the choice of partner). */
static inline hdmd_real earliest(const hdmd_disk *di)
{
    hdmd_real t = di->ct < di->rt ? di->ct : di->rt;
    return di->xt < t ? di->xt : t;
}

/* The disk's one calendar entry: the earliest of its crossing (partner -1),
 * its clock refresh (partner -2) and its best collision. */
static inline void schedule(hdmd_sim *s, int32_t i)
{
    hdmd_real t = s->d[i].ct;
    int32_t what = s->d[i].cj;
    if (s->d[i].rt <= t) {
        t = s->d[i].rt;
        what = -2;
    }
    if (s->d[i].xt <= t) {
        t = s->d[i].xt;
        what = -1;
    }
    hdmd_queue_update(&s->q, i, t, what);
}

/* When disk i's clock must be refreshed: after a flight of refresh_len.
 * Why: a contact time is computed from the nearest periodic image at t_ref,
 * the later of the two clocks; that is the image that collides only while
 * neither disk has flown more than (L/2 - D_max)/2 since its clock was set.
 * A refresh is a collision without a change of velocity (clock to now,
 * counter bumped, re-predicted), the same in every method, so it keeps the
 * sequences identical; at Table 1 densities it never happens. */
static inline void next_refresh(hdmd_sim *s, int32_t i)
{
    const hdmd_body *bi = &s->b[i];
    hdmd_real v = (hdmd_real)sqrt((double)(bi->vx * bi->vx + bi->vy * bi->vy));
    s->d[i].rt = v > 0 ? bi->t + s->refresh_len / v : INF;
}

/* hgrid (issue 12): the candidates engine/hgrid gathers on every level
 * (dir < 0) or in the cells a crossing in direction dir brought into reach,
 * predicted and selected as in every scan. */
static void scan_hgrid(hdmd_sim *s, int32_t i, int dir)
{
    const int32_t *cand;
    size_t nc = hdmd_hgrid_gather(s, i, dir, &cand);
    if (nc <= 8) { /* a few: each predicted at once, as scan_small does (the same selection, the same bits) */
        scan_direct sd = { kparams(s), s->b[i], s->d[i].ct, s->d[i].cj, 0 };
        for (size_t q = 0; q < nc; q++) direct_take(s, i, &sd, cand[q], 0);
        direct_end(s, i, &sd);
        return;
    }
    scan_state sc;
    scan_begin_best(s, i, &sc);
    for (size_t q = 0; q < nc; q++) scan_push(s, i, &sc, cand[q]);
    scan_end(s, i, &sc);
}

/* scan_full without cells: hgrid's levels, or all pairs (out of line). */
static __attribute__((noinline)) void scan_full_other(hdmd_sim *s, int32_t i)
{
    if (s->hg) {
        scan_hgrid(s, i, -1);
        return;
    }
    scan_state sc;
    scan_begin_best(s, i, &sc);
    if (!s->dead)
        for (int32_t k = 0; k < (int32_t)s->n; k++)
            if (k != i) scan_push(s, i, &sc, k);
    if (s->dead) /* coagulation: retired disks are no candidates (sim.h, 7) */
        for (int32_t k = 0; k < (int32_t)s->n; k++)
            if (k != i && !s->dead[k]) scan_push(s, i, &sc, k);
    scan_end(s, i, &sc);
}

/* Every candidate of disk i, its best kept. */
static inline __attribute__((always_inline)) void scan_full(hdmd_sim *s, int32_t i)
{
    if (!s->use_cells) {
        scan_full_other(s, i);
        return;
    }
    int32_t g = hdmd_geom_of(s, i);
    if (g >= 0) scan_large(s, i, g, 0);
    else if (s->small_batch) scan_block_batch(s, i);
    else scan_small(s, i, s->nsb, s->sbx, s->sby);
}

/* The overlap r_i + r_k - |r_ik| of disks i and k at now, kept if deepest. */
static inline void overlap_with(const hdmd_sim *s, int32_t i, int32_t k, double *worst, int32_t *with)
{
    if (k == i) return;
    const hdmd_body *bi = &s->b[i], *bk = &s->b[k];
    hdmd_real xi = bi->x + bi->vx * (s->now - bi->t), yi = bi->y + bi->vy * (s->now - bi->t);
    double dx = (double)hdmd_kwrap(bk->x + bk->vx * (s->now - bk->t) - xi, s->lx, s->hlx);
    double dy = (double)hdmd_kwrap(bk->y + bk->vy * (s->now - bk->t) - yi, s->ly, s->hly);
    double ov = (double)bi->r + (double)bk->r - sqrt(dx * dx + dy * dy);
    /* equal depths: the lower state index, so no method's cell order shows */
    if (ov > *worst || (ov == *worst && *with >= 0 && ov > 0 && s->orig[k] < s->orig[*with])) {
        *worst = ov;
        *with = k;
    }
}

/* Deepest overlap of disk i with the disks registered in its neighbour
 * cells (all disks for allpairs), positions at now; 0 if none.  Used to
 * refuse a resize that would overlap. */
double hdmd_sim_overlap_of(const hdmd_sim *s, int32_t i, int32_t *with)
{
    double worst = 0;
    *with = -1;
    if (!s->use_cells) {
        if (s->hg) { /* hgrid: every disk within reach, on every level */
            const int32_t *cand;
            size_t nc = hdmd_hgrid_gather((hdmd_sim *)s, i, -1, &cand);
            for (size_t q = 0; q < nc; q++) overlap_with(s, i, cand[q], &worst, with);
            return worst;
        }
        for (int32_t k = 0; k < (int32_t)s->n; k++)
            if (!hdmd_sim_dead(s, k)) overlap_with(s, i, k, &worst, with);
        return worst;
    }
    size_t no;
    const int32_t *ox, *oy;
    int32_t g = hdmd_geom_of(s, i);
    if (g < 0) {
        no = (size_t)s->nsb;
        ox = s->sbx;
        oy = s->sby;
    } else {
        no = s->geo[g].neighbour.n;
        ox = s->geo[g].neighbour.dx;
        oy = s->geo[g].neighbour.dy;
    }
    for (size_t o = 0; o < no; o++) {
        int32_t c = hdmd_wrap_index(s->d[i].cy + oy[o], s->ncy) * s->ncx + hdmd_wrap_index(s->d[i].cx + ox[o], s->ncx);
        if (s->reg.crowd) {
            const hdmd_crowd *cr = &s->reg.crowd[c];
            for (int32_t k = 0; k < cr->n; k++) overlap_with(s, i, cr->m[k], &worst, with);
            continue;
        }
        const hdmd_cell *cl = &s->reg.cell[c];
        if (cl->first >= 0) overlap_with(s, i, cl->first, &worst, with);
        if (hdmd_cell_second(cl) >= 0) overlap_with(s, i, hdmd_cell_second(cl), &worst, with);
        for (int32_t k = cl->more; k >= 0; k = s->reg.node[k].next) {
            int32_t j = s->reg.node[k].owner;
            overlap_with(s, i, j < 0 ? ~j : j, &worst, with);
        }
    }
    return worst;
}

/* Forget i's prediction and predict its next event from scratch (inlined
 * into the event loop's collisions; hdmd_sim_rescan for the other files). */
static inline __attribute__((always_inline)) void rescan(hdmd_sim *s, int32_t i)
{
    s->d[i].ct = INF;
    s->d[i].cj = -1;
    if (s->use_cells) { /* crossing and refresh first (the scan reads neither), so that
                           the calendar's list head is asked for before the scan */
        next_crossing(s, i);
        next_refresh(s, i);
        hdmd_queue_prefetch(&s->q, earliest(&s->d[i]));
        scan_full(s, i);
    } else {
        scan_full(s, i);
        if (s->hg) hdmd_hgrid_next_crossing(s, i);
        else s->d[i].xt = INF;
        next_refresh(s, i);
    }
    schedule(s, i);
}

void hdmd_sim_rescan(hdmd_sim *s, int32_t i) { rescan(s, i); }

/* refresh_len changed (a disk grew): every refresh time again, from each
 * disk's own record, so that no method depends on when it last re-predicted */
void hdmd_sim_reschedule_refreshes(hdmd_sim *s)
{
    for (int32_t i = 0; i < (int32_t)s->n; i++) {
        if (hdmd_sim_dead(s, i)) continue;
        next_refresh(s, i);
        schedule(s, i);
    }
}

/* Every live disk's next event predicted from scratch and filed. */
void hdmd_sim_predict_all(hdmd_sim *s)
{
    for (int32_t i = 0; i < (int32_t)s->n; i++)
        if (!hdmd_sim_dead(s, i)) hdmd_sim_rescan(s, i);
}

/* Bring disk i's clock to t (free flight) and wrap it into the box. */
void hdmd_sim_advance(hdmd_sim *s, int32_t i, hdmd_real t)
{
    hdmd_body *bi = &s->b[i];
    bi->x += bi->vx * (t - bi->t);
    bi->y += bi->vy * (t - bi->t);
    bi->t = t;
    while (bi->x >= s->lx) {
        bi->x -= s->lx;
        s->d[i].kx--;
    }
    while (bi->x < 0) {
        bi->x += s->lx;
        s->d[i].kx++;
    }
    if (bi->x >= s->lx) bi->x = 0; /* -tiny + L rounded up to L */
    while (bi->y >= s->ly) {
        bi->y -= s->ly;
        s->d[i].ky--;
    }
    while (bi->y < 0) {
        bi->y += s->ly;
        s->d[i].ky++;
    }
    if (bi->y >= s->ly) bi->y = 0;
}

/* hgrid (issue 12): a crossing of disk i in its level's cells */
static void crossing_hgrid(hdmd_sim *s, int32_t i)
{
    int d = s->d[i].xd;
    s->c.cell_crossings++;
    hdmd_hgrid_move(s, i, d);
    scan_hgrid(s, i, s->opt.crossing_scan == HDMD_SCAN_FULL ? -1 : d);
    hdmd_hgrid_next_crossing(s, i);
    schedule(s, i);
}

/* Disk i's crossing into the next cell in direction d[i].xd: its
 * registrations moved, the cells that came into reach scanned, its next
 * event filed. */
static void crossing(hdmd_sim *s, int32_t i)
{
    if (s->hg) {
        crossing_hgrid(s, i);
        return;
    }
    int d = s->d[i].xd;
    const int32_t old_cell = s->d[i].cy * s->ncx + s->d[i].cx;
    s->c.cell_crossings++;
    hdmd_disk *di = &s->d[i];
    hdmd_cell_step(di, d, s->ncx, s->ncy); /* the unwrapped cell moves by one (invariant 4) */
    /* the next crossing first (it reads only the disk's cell and body), so
     * that the calendar's list head is asked for before the scan */
    next_crossing(s, i);
    hdmd_queue_prefetch(&s->q, earliest(di));
    int32_t g = hdmd_geom_of(s, i);
    if (g < 0) {
        hdmd_registry_del_small(&s->reg, i, old_cell);
        /* out of memory for an overflow node: the disk stays unregistered
         * and the error surfaces in hdmd_sim_run */
        if (hdmd_registry_add_small(&s->reg, i, s->d[i].cy * s->ncx + s->d[i].cx)) s->oom = 1;
#ifdef HDMD_MUTANT_SKIP_SCANS
        /* a deliberate bug, for showing that the late-collision check catches
         * a missed candidate (tests/test_engine_late.py builds it) */
        if (s->c.cell_crossings % 1000 != 0)
#endif
            scan_forward(s, i, d);
    } else {
        const hdmd_geometry *ge = &s->geo[g];
        for (size_t k = 0; k < ge->host.n; k++) {
            int32_t nd = s->hostnode[i] + (int32_t)k;
            hdmd_registry_unlink_host(&s->reg, nd);
            /* out of memory for a node of a small disk the host displaces
             * from its cell's inline word: surfaces in hdmd_sim_run */
            if (hdmd_registry_link_host(&s->reg, nd,
                                        hdmd_wrap_index(s->d[i].cy + ge->host.dy[k], s->ncy) * s->ncx +
                                            hdmd_wrap_index(s->d[i].cx + ge->host.dx[k], s->ncx)))
                s->oom = 1;
        }
        scan_large(s, i, g, s->opt.crossing_scan == HDMD_SCAN_FULL ? 0 : 1 + d);
    }
    schedule(s, i);
}

/* Elastic collision of i < j at time t.  Returns 0, or -1 on a NaN. */
static int collide(hdmd_sim *s, int32_t i, int32_t j, hdmd_real t)
{
    hdmd_sim_advance(s, i, t);
    hdmd_sim_advance(s, j, t);
    hdmd_body *p = &s->b[i], *q = &s->b[j];
    hdmd_real dx = hdmd_kwrap(q->x - p->x, s->lx, s->hlx);
    hdmd_real dy = hdmd_kwrap(q->y - p->y, s->ly, s->hly);
    hdmd_real dvx = q->vx - p->vx, dvy = q->vy - p->vy;
    hdmd_real b = dx * dvx + dy * dvy;
    hdmd_real d2 = dx * dx + dy * dy;
    hdmd_real mi = s->d[i].m, mj = s->d[j].m;
    /* growing disks (growth.c): they must part faster than the gap grows */
    if (s->growth) b = hdmd_growth_impulse_b(s, p, q, b, d2, (double)mi * ((double)mj / ((double)mi + (double)mj)));
    /* impulse along the line of centres; |dr|^2 rather than sigma^2 so that
     * the normal component is reversed exactly even if rounding moved the
     * disks off contact */
    hdmd_real f = (hdmd_real)2 * b / ((mi + mj) * d2);
    p->vx += mj * f * dx;
    p->vy += mj * f * dy;
    q->vx -= mi * f * dx;
    q->vy -= mi * f * dy;
    p->ivx = (hdmd_real)1 / p->vx;
    p->ivy = (hdmd_real)1 / p->vy;
    q->ivx = (hdmd_real)1 / q->vx;
    q->ivy = (hdmd_real)1 / q->vy;
    if (s->opt.observe_pressure) /* 2 mi (mj / (mi + mj)): no overflow for huge masses */
        s->c.virial += 2.0 * (double)mi * ((double)mj / ((double)mi + (double)mj)) * fabs((double)b);
    s->d[i].cnt++;
    s->d[j].cnt++;
    s->c.collisions++;
    if (!isfinite((double)p->vx) || !isfinite((double)p->vy) || !isfinite((double)q->vx) || !isfinite((double)q->vy))
        return -1;
    if (s->hook) s->hook(s->hook_ctx, s->origin + (double)t, (size_t)s->orig[i], (size_t)s->orig[j]);
    PHASE_BEGIN(t0);
    rescan(s, i);
    PHASE_END(s, HDMD_PHASE_RESCAN_FIRST, t0);
    PHASE_BEGIN(t1);
    rescan(s, j);
    PHASE_END(s, HDMD_PHASE_RESCAN_SECOND, t1);
    return 0;
}

/* Move the time origin to now: every disk's clock is brought to now and
 * every event predicted again, so all methods do the same arithmetic. */
static void reset_origin(hdmd_sim *s)
{
    for (int32_t i = 0; i < (int32_t)s->n; i++) {
        hdmd_sim_advance(s, i, s->now);
        s->b[i].t = 0;
    }
    s->origin += (double)s->now;
    s->now = 0;
    s->last_time = 0;
    s->since_reset = 0;
    s->c.resets++;
    hdmd_queue_clear(&s->q, 0, 0);
    hdmd_sim_predict_all(s);
}

/* The 3x3 block of cell (cx, cy), row by row, wrapped at the grid's edges
 * (0 cells where the grid is narrower than 3): a collision's block, for the
 * look-ahead (next_cells, and the partner's in lookahead_deep). */
static inline __attribute__((always_inline)) int block9(const hdmd_sim *s, int32_t cx, int32_t cy, int32_t *cells)
{
    const int32_t ncx = s->ncx, ncy = s->ncy;
    if (away_from_edges(cx, cy, ncx, ncy)) {
        const int32_t base = cy * ncx + cx;
        for (int a = -1; a <= 1; a++)
            for (int b = -1; b <= 1; b++) cells[3 * (a + 1) + b + 1] = base + a * ncx + b;
        return 9;
    }
    if (ncx < 3 || ncy < 3) return 0;
    const int32_t xs[3] = { cx == 0 ? ncx - 1 : cx - 1, cx, cx + 1 == ncx ? 0 : cx + 1 };
    const int32_t ys[3] = { cy == 0 ? ncy - 1 : cy - 1, cy, cy + 1 == ncy ? 0 : cy + 1 };
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) cells[3 * a + b] = ys[a] * ncx + xs[b];
    return 9;
}

/* The cells the next event of a small disk (record dn) will read, for the
 * look-ahead: a crossing's old and new centre cells and its three forward
 * cells (scan_forward's), or a collision's 3x3 block.  Returns how many (0:
 * a large disk, or a grid too small for scan_forward's shortcut). */
static inline __attribute__((always_inline)) int next_cells(const hdmd_sim *s, const hdmd_disk *dn, int32_t *cells)
{
    if (dn->geom >= 0) return 0;
    const int32_t ncx = s->ncx, ncy = s->ncy;
    int32_t cx = dn->cx, cy = dn->cy;
    const int cross = dn->xt <= dn->ct && dn->xt <= dn->rt;
    if (!cross) return block9(s, cx, cy, cells);
    const int d = dn->xd;
    if (s->nsf[d] != 3) return 0;
    /* two cells from every edge (a crossing's forward cells are two from its
     * old centre): scan_forward's offsets, no wraps; the wrapping path below
     * was half of the deep look-ahead's next_cells instructions (callgrind,
     * eighteenth pass) */
    if ((uint32_t)(cx - 2) < (uint32_t)(ncx - 4) && (uint32_t)(cy - 2) < (uint32_t)(ncy - 4)) {
        const int32_t base = cy * ncx + cx, nw = base + (d < 2 ? (d == 0 ? 1 : -1) : (d == 2 ? ncx : -ncx));
        cells[0] = base;
        cells[1] = nw;
        cells[2] = nw + s->sfo[d][0];
        cells[3] = nw + s->sfo[d][1];
        cells[4] = nw + s->sfo[d][2];
        return 5;
    }
    cells[0] = cy * ncx + cx;
    if (d < 2) cx = d == 0 ? (cx + 1 == ncx ? 0 : cx + 1) : (cx == 0 ? ncx - 1 : cx - 1);
    else cy = d == 2 ? (cy + 1 == ncy ? 0 : cy + 1) : (cy == 0 ? ncy - 1 : cy - 1);
    cells[1] = cy * ncx + cx;
    if (d < 2) {
        const int32_t c = d == 0 ? (cx + 1 == ncx ? 0 : cx + 1) : (cx == 0 ? ncx - 1 : cx - 1);
        cells[2] = (cy == 0 ? ncy - 1 : cy - 1) * ncx + c;
        cells[3] = cy * ncx + c;
        cells[4] = (cy + 1 == ncy ? 0 : cy + 1) * ncx + c;
    } else {
        const int32_t r = (d == 2 ? (cy + 1 == ncy ? 0 : cy + 1) : (cy == 0 ? ncy - 1 : cy - 1)) * ncx;
        cells[2] = r + (cx == 0 ? ncx - 1 : cx - 1);
        cells[3] = r + cx;
        cells[4] = r + (cx + 1 == ncx ? 0 : cx + 1);
    }
    return 5;
}

/* The lines of the 3x3 block of cell (cx, cy), away from the grid's edges:
 * a row's three 8-byte cells lie on one or two lines, so its first and last
 * cell are asked for (six prefetches, no cell list).  always_inline, as
 * every helper here made of prefetches alone (prefetch_walked says why). */
static inline __attribute__((always_inline)) void prefetch_block_rows(const hdmd_sim *s, int32_t cx, int32_t cy)
{
    const int32_t ncx = s->ncx;
    const hdmd_cell *c = &s->reg.cell[cy * ncx + cx];
    __builtin_prefetch(c - ncx - 1);
    __builtin_prefetch(c - ncx + 1);
    __builtin_prefetch(c - 1);
    __builtin_prefetch(c + 1);
    __builtin_prefetch(c + ncx - 1);
    __builtin_prefetch(c + ncx + 1);
}

/* The lines of the cells the next event of a small disk (record dn) will
 * read (next_cells): the 3x3 block around a crossing's new centre, which
 * holds its old centre and its forward cells, or around the disk's own cell
 * for a collision; at the grid's edges next_cells's cells one by one. */
static inline __attribute__((always_inline)) void prefetch_rows(const hdmd_sim *s, const hdmd_disk *dn)
{
    if (dn->geom >= 0) return;
    const int32_t ncx = s->ncx;
    int32_t cx = dn->cx, cy = dn->cy;
    if (dn->xt <= dn->ct && dn->xt <= dn->rt) {
        const int d = dn->xd;
        cx += d == 0 ? 1 : d == 1 ? -1 : 0;
        cy += d == 2 ? 1 : d == 3 ? -1 : 0;
    }
    if (away_from_edges(cx, cy, ncx, s->ncy)) {
        prefetch_block_rows(s, cx, cy);
        return;
    }
    int32_t cells[9];
    const int nc = next_cells(s, dn, cells);
    for (int o = 0; o < nc; o++) __builtin_prefetch(&s->reg.cell[cells[o]]);
}

/* The partner of the coming collision of record dn (a small disk's), or -1.
 * Reads dn only: the partner's record may not have arrived. */
static inline int32_t coming_partner(const hdmd_disk *dn)
{
    return dn->geom < 0 && dn->cj >= 0 && dn->ct <= dn->xt && dn->ct <= dn->rt ? dn->cj : -1;
}

/* A disk a walker of the coming buckets reached (queue.h hdmd_queue_ahead):
 * its records asked for, so that they are in cache when the calendar moves
 * its bucket into the sorted run.  always_inline, as every helper here made
 * of prefetches alone: to gcc such a function has no side effects, and its
 * early dead-code pass deletes a call whose result is unused (before the
 * inliner, and -fno-ipa-pure-const does not keep it); so lost,
 * prefetch_soon, the partner's prefetch and the partner's list neighbours'
 * never ran until the seventeenth pass found them missing by counting the
 * binary's prefetches (tests/test_engine_prefetch.py counts them since). */
static inline __attribute__((always_inline)) void prefetch_walked(const hdmd_sim *s, int32_t a)
{
    __builtin_prefetch(&s->d[a], 1);
    __builtin_prefetch(&s->b[a], 1);
    __builtin_prefetch(&s->q.nd[a], 1);
}

/* The partner of the next event's disk dn: its records, which its collision
 * will read and rescan, and its calendar node (hdmd_queue_prefetch_neighbours). */
static inline __attribute__((always_inline)) void prefetch_partner(const hdmd_sim *s, const hdmd_disk *dn)
{
    if (dn->cj >= 0) {
        __builtin_prefetch(&s->b[dn->cj]);
        __builtin_prefetch(&s->d[dn->cj]);
        __builtin_prefetch(&s->q.nd[dn->cj]);
    }
}

/* The look-ahead of mid-sized systems (hdmd_queue_top calls it, see
 * hdmd_sim_lookahead): the cells of the next event's disk, and one disk of
 * the next bucket a step.  Touches no state. */
static void lookahead(void *ctx)
{
    hdmd_sim *s = ctx;
    int32_t ids[1];
    if (hdmd_queue_soon(&s->q, ids, 1, 0) && s->use_cells) {
        const hdmd_disk *dn = &s->d[ids[0]];
        /* its 3x3 block's rows (at the box's edges a row of the other side
         * is the one missed: not worth the wrap) */
        const size_t nc = (size_t)s->ncx * (size_t)s->ncy, w = (size_t)s->ncx;
        const size_t c = (size_t)dn->cy * w + (size_t)dn->cx;
        __builtin_prefetch(&s->reg.cell[c > 0 ? c - 1 : 0]);
        if (c + w - 1 < nc) __builtin_prefetch(&s->reg.cell[c + w - 1]);
        if (c >= w + 1) __builtin_prefetch(&s->reg.cell[c - w - 1]);
    }
    const int32_t a = hdmd_queue_ahead(&s->q, 0, 0); /* one disk of the next bucket a step */
    if (a >= 0) prefetch_walked(s, a);
}

/* The look-ahead of large systems, a pipeline over the next events, each
 * stage reading only what a stage asked for events before:
 *
 *   the walkers (every event) ask for the records of the coming buckets'
 *     disks, a bucket or more before it is due (hdmd_queue_ahead);
 *   the event after next: the lines of its cells (its record has arrived);
 *   the next event: the bodies and records of the disks registered in its
 *     cells (a scan that finds a new earliest partner reads that partner's
 *     counter, scan_end), and its partner's records;
 *   a coming collision's partner, whose rescan reads a 3x3 block of its
 *     own: its record four events ahead, its block's lines two events ahead,
 *     the disks in that block with the next event's.  Before the eighteenth
 *     pass the partner's rescan took twice the event's own at 2e6 (about 690
 *     against 330 TSC ticks, rdtsc about each in a throwaway build); with
 *     these stages, two events apart, about 330 each.
 *
 * It needs the coming events to be known: large systems get 32 events a
 * bucket (hdmd_sim_lookahead), so that the sorted run names the next five,
 * and where the run ends before them the walkers' peek at the next bucket
 * names them (hdmd_queue_soon with peek): at 2e6 the named next event was
 * right at 96 % of the events instead of 92 %, the one after at 93 % instead
 * of 84 % (docs/PERFORMANCE-LOG.md, eleventh pass).
 *
 * Its own instructions count too: forced on at 10^4 it took 577 an event
 * (callgrind), more than half as many as the rest of the event.  78 of them
 * asked, every event, for the records of the eight coming disks, which the
 * walkers had brought to the L2 long before (97 % of the disks two events
 * ahead had first been asked for 32 to 127 events before); half of
 * next_cells's were wraps.  Without those and with the partner's stages:
 * 491 an event, and 2e6 x1.18 (median of the rounds' ratios; eighteenth
 * pass).  tests/test_engine_prefetch.py counts the prefetches.  Touches no
 * state but the walkers' hints. */
static void lookahead_deep(void *ctx)
{
    hdmd_sim *s = ctx;
    int32_t ids[5], cells[18];
    const size_t all = hdmd_queue_soon(&s->q, ids, 5, 1);
    const size_t k = s->use_cells && !s->reg.crowd ? all : 0; /* crowd: no slots */
    /* the fifth coming event's partner: its records */
    if (k >= 5) {
        const int32_t j = coming_partner(&s->d[ids[4]]);
        if (j >= 0) {
            __builtin_prefetch(&s->d[j]);
            __builtin_prefetch(&s->b[j]);
        }
    }
    /* the third's partner: the lines of its block */
    if (k >= 3) {
        const int32_t j = coming_partner(&s->d[ids[2]]);
        if (j >= 0 && s->d[j].geom < 0 && away_from_edges(s->d[j].cx, s->d[j].cy, s->ncx, s->ncy))
            prefetch_block_rows(s, s->d[j].cx, s->d[j].cy);
    }
    /* the event after next: the lines of its cells */
    if (k >= 2) prefetch_rows(s, &s->d[ids[1]]);
    /* the next event's cells, and its partner's block, read: their disks asked for */
    if (k >= 1) {
        const hdmd_disk *dn = &s->d[ids[0]];
        prefetch_partner(s, dn);
        int nc = next_cells(s, dn, cells);
        const int32_t j = coming_partner(dn);
        if (j >= 0 && s->d[j].geom < 0) nc += block9(s, s->d[j].cx, s->d[j].cy, cells + nc);
        for (int o = 0; o < nc; o++) {
            const hdmd_cell *c = &s->reg.cell[cells[o]];
            const int32_t inl[HDMD_CELL_INLINE] = { c->first, hdmd_cell_second(c) };
            for (int m = 0; m < HDMD_CELL_INLINE; m++)
                if (inl[m] >= 0) {
                    __builtin_prefetch(&s->b[inl[m]]);
                    __builtin_prefetch(&s->d[inl[m]]);
                }
        }
    }
    /* a step of half the walkers of the coming buckets, in turn */
    int32_t walked[(HDMD_QUEUE_WALKERS + 1) / 2];
    const int nw = hdmd_queue_walk_half(&s->q, walked);
    for (int j = 0; j < nw; j++) prefetch_walked(s, walked[j]);
}

/* The list links the deep tier's calendar holds back (queue.h
 * hdmd_queue_set_defer): the list head a new event is linked to was 54 % of
 * the calendar update's samples at 2e6 (fourteenth pass); held back by one
 * update, the head has an event's time to arrive.  Measured at 2e6
 * (benchmarks/ab.py in turn, 10 rounds of 1M collisions; docs/PERFORMANCE-LOG.md,
 * fifteenth pass): one link x1.04 to x1.07 (median of the rounds' ratios), two
 * or three with the old head's node asked for too x1.04: no better, so one.
 * Below the deep tier the heads are in cache and nothing is held back.  0
 * turns it off (the same bits: tests/c/test_queue.c, benchmarks/samebits.py). */
#ifndef HDMD_DEFER_LINKS
#define HDMD_DEFER_LINKS 1
#endif
#ifndef HDMD_DEEP_FROM
#define HDMD_DEEP_FROM 32768
#endif
/* The look-ahead only where the disks' records leave the L2: 2^13 disks are
 * ~1.9 MB of bodies, records, cells and calendar at ~230 bytes a disk (the
 * Xeon's 2 MB L2 per core); below that it only costs instructions.
 * Measured (benchmarks/ab.py, mono, s = 1, against the old 2^16): N = 5,000
 * x0.96 with it, 10^4 x1.01, 2 x 10^4 x1.09, 4 x 10^4 x1.14; row 4 x1.04.
 * The deep pipeline (then with eight records ahead), its wider buckets and its walkers
 * from HDMD_DEEP_FROM disks: measured against the deep tier for every n >= 8192,
 * 10^4 x0.87, 2 x 10^4 x0.95, 4 x 10^4 x1.08 (docs/PERFORMANCE-LOG.md, seventh pass).
 * The middle tier's buckets hold eight events, not four: its look-ahead acts
 * only where the sorted run names the next event, which a wider bucket does
 * more often (+1.7 % instructions, row 1 x1.03 and row 2 x1.05 side by side;
 * ninth pass).  Without the middle tier's look-ahead row 1 runs x0.91. */
void hdmd_sim_lookahead(hdmd_sim *s)
{
    const int deep = s->n >= HDMD_DEEP_FROM, mid = s->n >= 8192;
    hdmd_queue_set_lookahead(&s->q, deep ? lookahead_deep : mid ? lookahead : NULL, s);
    hdmd_queue_set_per_bucket(&s->q, deep ? 32.0 : mid ? 8.0 : 4.0);
    hdmd_queue_set_defer(&s->q, deep ? HDMD_DEFER_LINKS : 0);
}

double hdmd_sim_next_event(hdmd_sim *s)
{
    if (!s->q.nd) return INFINITY; /* after hdmd_sim_finish (invariant 9) */
    hdmd_real t = hdmd_queue_top(&s->q).t;
    if (s->growth) {
        if (s->grow_at == -INF) return INFINITY; /* growth stopped: nothing happens any more */
        if (s->grow_at < t) t = s->grow_at;      /* the growth interval ends first */
    }
    return s->origin + (double)t;
}

int hdmd_sim_run(hdmd_sim *s, int64_t ncoll, double t_stop, char *err, size_t errlen)
{
    int64_t target = s->c.collisions + ncoll;
    double t_begin = s->origin + (double)s->now;
    /* more than this many events without time moving is an endless loop;
     * growth ends at a jam before (growth.c: 8 n + 1000 collisions at one
     * clock value), so its limit is only the net under that */
    const int64_t same_limit = s->growth ? 1024 * (int64_t)s->n + 16000 : 64 * (int64_t)s->n + 1000;
    /* this many events and no collision: the disks never meet */
    const int64_t lonely_limit = 1000 * (int64_t)s->n + 100000000;
    int64_t events_here = 0;
    while (s->c.collisions < target) {
        if (s->event_limit > 0 && events_here++ >= s->event_limit) break;
        PHASE_BEGIN(t_top);
        const hdmd_qentry top = hdmd_queue_top(&s->q);
        PHASE_END(s, HDMD_PHASE_TOP, t_top);
        if (t_stop > 0) {
            /* the next thing to happen is the top event or the end of the
             * growth interval (-inf once growth stopped: the branch below
             * returns); none lies before t_stop: bring the clock there (the
             * lazy clocks of invariant 1 need nothing else), so that a sync
             * shows the disks between events, not at the last one's contact */
            hdmd_real tn = top.t < s->grow_at ? top.t : s->grow_at;
            if (s->origin + (double)tn > t_stop) {
                hdmd_real t = (hdmd_real)(t_stop - s->origin);
                if (t > s->now && t <= tn) s->now = t;
                break;
            }
        }
        if (++s->events_since_collision > lonely_limit) {
            snprintf(err, errlen, "%lld events without a collision at t = %.17g: the disks never meet",
                     (long long)s->events_since_collision, s->origin + (double)s->now);
            return HDMD_ESTATE;
        }
        if (top.t > s->grow_at) { /* growth (issue 13): the interval ends first */
            int rc = hdmd_growth_step(s, err, errlen);
            if (rc < 0) return rc;
            if (rc > 0) break; /* --until-pressure reached */
            continue;
        }
        if (!(top.t < INF)) {
            snprintf(err, errlen, "no further events at t = %.17g: nothing can collide or move",
                     s->origin + (double)s->now);
            return HDMD_ESTATE;
        }
        int32_t i = top.id;
        s->c.events++;
        if (top.t == s->last_time) {
            if (++s->same_time_events > same_limit) {
                snprintf(err, errlen, "endless loop: %lld events at t = %.17g without time advancing (disk %d)",
                         (long long)s->same_time_events, s->origin + (double)top.t, (int)i);
                return HDMD_ESTATE;
            }
        } else {
            s->same_time_events = 0;
            s->last_time = top.t;
        }
        if (top.t > s->now) s->now = top.t;
        if (s->oom || s->q.oom) {
            snprintf(err, errlen, "out of memory for cell registrations");
            return HDMD_ENOMEM;
        }
#ifdef HDMD_DEBUG
        /* the debug build checks sim.h's invariants at every event (the
         * disk popped, before it is processed) and for all disks now and then */
        hdmd_sim_check_disk(s, i);
        if (s->c.events % (int64_t)(s->n + 1) == 0) hdmd_sim_check_all(s);
#endif
        if (top.partner == -1) {
            PHASE_BEGIN(t_cross);
            crossing(s, i);
            PHASE_END(s, HDMD_PHASE_CROSSING, t_cross);
            continue;
        }
        if (top.partner == -2) { /* clock refresh */
            hdmd_sim_advance(s, i, top.t);
            s->d[i].cnt++;
            s->c.refreshes++;
            PHASE_BEGIN(t_ref);
            hdmd_sim_rescan(s, i);
            PHASE_END(s, HDMD_PHASE_RESCAN_OTHER, t_ref);
            continue;
        }
        int32_t j = s->d[i].cj;
        if (s->d[j].cnt != s->d[i].ccnt) { /* stale: predict again */
            PHASE_BEGIN(t_stale);
            hdmd_sim_rescan(s, i);
            PHASE_END(s, HDMD_PHASE_RESCAN_OTHER, t_stale);
            continue;
        }
        if (top.t < s->now) { /* found too late: the dynamics went back in time */
            s->c.late_collisions++;
            if ((double)(s->now - top.t) > s->c.late_max) s->c.late_max = (double)(s->now - top.t);
        }
        int32_t lo = i < j ? i : j, hi = i < j ? j : i;
        /* the partner's list neighbours, which its update writes: misses in
         * the deep tier only (below it the calendar is in cache) */
        if (s->q.look == lookahead_deep) hdmd_queue_prefetch_neighbours(&s->q, j);
        if (s->coag) { /* coagulation: the contact merges the pair (coagulate.c) */
            int rc = hdmd_coag_merge(s, lo, hi, top.t, err, errlen);
            if (rc) return rc;
            s->events_since_collision = 0;
            if (s->opt.reset_every > 0 && ++s->since_reset >= s->opt.reset_every) reset_origin(s);
            if (hdmd_sim_coag_done(s)) break;
            continue;
        }
        if (collide(s, lo, hi, top.t)) {
            snprintf(err, errlen, "collision of disks %d and %d at t = %.17g produced NaN velocities", (int)lo, (int)hi,
                     s->origin + (double)top.t);
            return HDMD_ESTATE;
        }
        s->events_since_collision = 0;
        if (s->opt.reset_every > 0 && ++s->since_reset >= s->opt.reset_every) reset_origin(s);
    }
    s->c.sim_time += s->origin + (double)s->now - t_begin;
    return HDMD_OK;
}
