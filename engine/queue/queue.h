/* queue/queue.h -- the event calendar: one entry per disk (internal).
 *
 * Each disk holds exactly one entry: its earliest pending event (a collision,
 * a cell crossing or a clock refresh), which may be stale (a collision whose partner has
 * moved on since it was predicted).  A stale entry is a lower bound of the
 * disk's true next event, so popping it early is safe: the disk is simply
 * re-predicted.  This is the "one event per particle with lazy invalidation"
 * scheme of Marin, Risso & Cordero (1993); it needs O(N) memory and no
 * deletions of pair events.
 *
 * Ordering is by (t, key), where a collision of i < j has key
 * ((i + 1) << 32) | j and a crossing of i has key i, i and j being the disks'
 * indices in the STATE (orig[], since the simulation renumbers disks in cell
 * order for locality), so equal-time events come out in the same order in
 * every method and every structure.  The key is not stored: an entry keeps
 * the disk and its partner (-1 for a crossing) and the key is rebuilt on the
 * rare ties.
 *
 * Two structures (a speed-only knob, --queue):
 *
 *   HEAP4     a 4-ary min-heap of all n entries (depth log4 n; the four
 *             children of a node are 64 contiguous bytes, one or two cache
 *             lines).
 *   CALENDAR  (default) G. Paul's O(1) queue (J. Comput. Phys. 221, 615,
 *             2007), also the heart of Smallenburg's mdSingle.c: time is cut
 *             into buckets of width w; events of the current bucket `cur`
 *             live in a small sorted run (a heap if it grows past
 *             HDMD_QUEUE_RUN entries), events of the next nb - 1 buckets in
 *             unsorted doubly linked lists, later ones (and never-events,
 *             t = inf) in an overflow list that is sorted out once per nb
 *             buckets.  Most updates are O(1) list moves.  w is chosen from
 *             the measured event rate (about 4 events a bucket, 8 from 8,192
 *             disks, 32 in large systems: hdmd_queue_set_per_bucket, set by
 *             dynamics/events.c hdmd_sim_lookahead) and re-tuned as the rate
 *             changes, so the current bucket holds a handful of entries (a
 *             few dozen in large systems).  Large systems hold an update's
 *             list link back until the next update (hdmd_queue_set_defer),
 *             so that the list head it needs, a miss, can arrive meanwhile.
 *
 * Invariants:
 *   nodes:    CALENDAR: nd[id] holds disk id's event (t, partner) and its
 *             place, one 32-byte record a disk, two to a cache line, so that
 *             filing an event or walking a list touches one line a node, not
 *             four as with separate arrays (at N = 2e6 each is a miss); at
 *             21 bytes packed to 24 a quarter of the nodes straddled two
 *             lines, and the padding (8 bytes in the double build) paid x1.04 at 2e6
 *             (docs/PERFORMANCE-LOG.md, sixteenth pass); HEAP4 keeps the event in
 *             e[] only and nd[id].prev is its position there (nd[id].t is not
 *             kept: read e[nd[id].prev]);
 *   heap:     HEAP4, and CALENDAR when m > HDMD_QUEUE_RUN: e[0 .. m-1] is a
 *             heap by (t, key): e[(k-1)/4] <= e[k]; CALENDAR when m <=
 *             HDMD_QUEUE_RUN: e[0 .. m-1] is a run sorted latest first,
 *             e[k+1] <= e[k], the top at e[m-1] (calendar.c says why);
 *             either way nd[e[k].id].prev == k for entries held there (the
 *             position and the list link share the field: an id is in the
 *             heap or in a list, never both);
 *   calendar: nd[id].where says which of heap / list / overflow holds id; an id
 *             in the list of slot (b mod nb) has floor(t / w) == b, and
 *             cur < b < cur + nb; an id in the heap has floor(t / w) <= cur;
 *             an id in overflow has floor(t / w) >= year_end, i.e. it is not
 *             due before cur reaches year_end, when overflow is sorted out
 *             again; cur < year_end <= cur + nb (year_end saturates at
 *             INT64_MAX, "beyond any calendar", where it may equal cur);
 *             nlist counts the ids in lists and pending, nover_finite those
 *             in overflow at a finite time; w > 0 and iw == 1 / w.
 *   pending:  CALENDAR with defer > 0: pend[0 .. npend-1] (npend <= defer <=
 *             HDMD_QUEUE_PEND, oldest first) are ids whose list link waits
 *             (hdmd_queue_set_defer): where == HDMD_QUEUE_IN_PEND, their
 *             event's bucket b has cur < b < cur + nb and pend_slot[r] ==
 *             b mod nb, their next / prev are stale; making the links in
 *             ring order (oldest first) gives exactly the lists of a calendar
 *             that never deferred (hdmd_queue_settled_node says which), so
 *             a deferral changes how the lists are held, never the order of
 *             events, their ties included.
 *   Checked by hdmd_queue_broken (below), which says which one is broken.
 */
#ifndef HDMD_QUEUE_H
#define HDMD_QUEUE_H
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include "hdmd.h"

/* The current bucket of the calendar is a sorted run up to this many
 * entries, a heap beyond (calendar.c): twice the 32 events a bucket of large
 * systems (hdmd_queue_set_per_bucket), so that their buckets stay runs. */
#define HDMD_QUEUE_RUN 64

/* The width a new calendar starts with, until hdmd_queue_tune chooses one
 * from the first predictions of all n disks: so narrow that every event at
 * t > 0 goes to the overflow list (linked through nd[], no memory of its
 * own).  With a guessed width (it was 1.0) the first predictions could all
 * land in the current bucket and grow e[] to n entries: 20 of the 300 bytes
 * a disk at the peak, measured at N = 2e6. */
#define HDMD_QUEUE_W_UNFILED 1e-300

typedef struct hdmd_qentry {
    hdmd_real t;
    int32_t id;
    int32_t partner; /* -1: crossing, -2: clock refresh, else the partner */
} hdmd_qentry;

/* Disk id's event and its place in the calendar (see the invariants). */
/* hdmd_qnode.where: which part of the calendar holds a disk's event. */
enum { HDMD_QUEUE_IN_HEAP = 0, HDMD_QUEUE_IN_LIST = 1, HDMD_QUEUE_IN_OVER = 2, HDMD_QUEUE_IN_PEND = 3 };

/* The most list links a calendar holds back (hdmd_queue_set_defer). */
#define HDMD_QUEUE_PEND 4

/* The walkers of the coming buckets, walker w on bucket cur + 1 + w
 * (hdmd_queue_ahead); a -D for A/B builds. */
#ifndef HDMD_QUEUE_WALKERS
#define HDMD_QUEUE_WALKERS 4
#endif

/* 32-byte nodes (the _Alignas), so that none straddles a line (invariant
 * "nodes") */
typedef struct hdmd_qnode {
    _Alignas(32) hdmd_real t;
    int32_t partner;    /* as in hdmd_qentry                         */
    int32_t next, prev; /* list links (slot heads: -(slot+1)); prev
                                  is the heap position while in the heap    */
    uint8_t where;      /* HDMD_QUEUE_IN_HEAP, _IN_LIST, _IN_OVER or
                           _IN_PEND                                 */
} hdmd_qnode;
_Static_assert(sizeof(hdmd_qnode) == 32, "a calendar node is half a cache line (invariant \"nodes\")");

typedef struct hdmd_queue {
    hdmd_queue_kind kind;
    size_t n;
    const int32_t *orig; /* state index of each disk (tie-breaks)     */
    /* the heap (all entries for HEAP4, the current bucket for CALENDAR) */
    hdmd_qentry *e;
    size_t m, ecap; /* heap size and capacity (the calendar's
                                  heap grows on demand: it holds one bucket) */
    int oom;
    hdmd_qnode *nd; /* one per disk                              */
    /* the calendar */
    int32_t *head; /* nb slot heads, then the overflow head     */
    size_t nb;
    double w, iw; /* bucket width and its inverse              */
    int64_t cur, year_end;
    size_t nlist, nover_finite;
    int64_t since_tune;
    double tune_t0;    /* read by nothing: kept only as a field of the checkpoint's layout */
    double per_bucket; /* events a bucket the width aims at (hdmd_queue_set_per_bucket) */
    /* the links held back (hdmd_queue_set_defer), oldest first */
    int32_t pend[HDMD_QUEUE_PEND];
    uint32_t pend_slot[HDMD_QUEUE_PEND];
    unsigned npend, defer;
    /* the look-ahead walk (hdmd_queue_ahead) and the hook hdmd_queue_top
     * calls before it returns (hdmd_queue_set_lookahead): hints, never state */
    int32_t pf[HDMD_QUEUE_WALKERS];        /* the walkers' disks (hdmd_queue_ahead) */
    int64_t pf_bucket[HDMD_QUEUE_WALKERS]; /* and the buckets they walk: cur + 1 + w, or not started */
    int64_t pf_cur;                        /* the cur their places are for (hdmd_queue_ahead) */
    int32_t pk[HDMD_QUEUE_WALKERS][2];     /* the two earliest disks each walker passed in
                             its bucket (-1: none yet), for the peek of
                             hdmd_queue_soon; kept only by walks that track */
    hdmd_real pkt[HDMD_QUEUE_WALKERS][2];  /* and their times                          */
    uint8_t pf_turn;                       /* which half of them stepped last (hdmd_queue_walk_half) */
    void (*look)(void *ctx);
    void *look_ctx;
} hdmd_queue;

/* An empty calendar (or heap) of n disks, every entry at t = inf, ties
 * broken by the state indices orig[] (kept, not copied); 0, or -1 on out of
 * memory (q then needs no free). */
int hdmd_queue_init(hdmd_queue *q, size_t n, hdmd_queue_kind kind, const int32_t *orig);
/* Free what init took; q is left empty (freeing twice is harmless). */
void hdmd_queue_free(hdmd_queue *q);
/* Disk id's one event becomes (t, partner), wherever its old one was. */
void hdmd_queue_update(hdmd_queue *q, int32_t id, hdmd_real t, int32_t partner);
/* The earliest event (t = inf if there is none). */
hdmd_qentry hdmd_queue_top(hdmd_queue *q);
/* Where the top is in e[]: the end of a sorted run, else the heap's root. */
static inline size_t hdmd_queue_top_at(const hdmd_queue *q)
{
    return q->kind == HDMD_QUEUE_CALENDAR && q->m && q->m <= HDMD_QUEUE_RUN ? q->m - 1 : 0;
}

/* Up to k disks whose events are due soon after the top (the next ones of a
 * sorted run, the top's heap children): ids[] gets them, the count is
 * returned.  With peek (a constant at each call), a run that ends before k
 * is continued by the next bucket's two earliest disks as far as walker 0,
 * walking with track, has passed them.  Measured at 2e6 (32 events a
 * bucket; a count in a throwaway build): the run alone names the next event
 * at 95 % of the events and the one after at 90 %, the peek at all of them;
 * the named next event is the one that comes at 96 % instead of 92 %, the
 * one after at 93 % instead of 84 %.  For prefetching only: the answer
 * carries no ordering promise. */
static inline size_t hdmd_queue_soon(const hdmd_queue *q, int32_t *ids, size_t k, int peek)
{
    size_t c = 0;
    if (q->kind == HDMD_QUEUE_CALENDAR && q->m <= HDMD_QUEUE_RUN) {
        for (size_t j = q->m - (q->m > 0); j-- > 0 && c < k;) ids[c++] = q->e[j].id;
        /* walker 0, or 1 just after the calendar advanced (before a step shifted them) */
        const int w = q->cur == q->pf_cur ? 0 : q->cur - 1 == q->pf_cur ? 1 : HDMD_QUEUE_WALKERS;
        if (peek && c < k && w < HDMD_QUEUE_WALKERS && q->pf_bucket[w] == q->cur + 1)
            for (int a = 0; a < 2 && c < k; a++)
                if (q->pk[w][a] >= 0 && (size_t)q->pk[w][a] < q->n) ids[c++] = q->pk[w][a];
        return c;
    }
    size_t m = q->m < k + 1 ? q->m : k + 1;
    for (size_t j = 1; j < m; j++) ids[c++] = q->e[j].id;
    return c;
}

/* The disk a walker passes counts for its bucket's earliest two (the peek
 * of hdmd_queue_soon); its node is in cache, asked for a step before. */
static inline void hdmd_queue_track(hdmd_queue *q, int w, int32_t id)
{
    const hdmd_real t = q->nd[id].t;
    int32_t p0 = q->pk[w][0], p1 = q->pk[w][1];
    hdmd_real t0 = q->pkt[w][0], t1 = q->pkt[w][1];
    if (t < t0) {
        p1 = p0;
        t1 = t0;
        p0 = id;
        t0 = t;
    } else if (t < t1) {
        p1 = id;
        t1 = t;
    }
    q->pk[w][0] = p0;
    q->pk[w][1] = p1;
    q->pkt[w][0] = t0;
    q->pkt[w][1] = t1;
}

/* The walkers' places follow the calendar: after it advanced by d buckets,
 * walker w takes walker w + d's place (its bucket is now cur + 1 + w), and a
 * walker with no such predecessor is on no bucket yet. */
static inline void hdmd_queue_walk_shift(hdmd_queue *q)
{
    /* by how many buckets the calendar advanced (0: it went back or jumped
     * further than the walkers reach; no subtraction that could overflow) */
    const int d = q->cur > q->pf_cur && q->cur - HDMD_QUEUE_WALKERS < q->pf_cur ? (int)(q->cur - q->pf_cur) : 0;
    q->pf_cur = q->cur;
    for (int w = 0; w < HDMD_QUEUE_WALKERS; w++) {
        const int src = w + d;
        if (d > 0 && src < HDMD_QUEUE_WALKERS && q->pf_bucket[src] == q->cur + 1 + w) {
            q->pf[w] = q->pf[src];
            q->pf_bucket[w] = q->pf_bucket[src];
            memcpy(q->pk[w], q->pk[src], sizeof q->pk[w]);
            memcpy(q->pkt[w], q->pkt[src], sizeof q->pkt[w]);
        } else q->pf_bucket[w] = -1;
    }
}

/* One step of a walk down the list of a coming bucket: walker w walks
 * bucket cur + 1 + w, w < HDMD_QUEUE_WALKERS.  Each call returns the next
 * disk of its walker's list (-1 at its end), so that a caller prefetching
 * the disks it is given has the bucket's records in cache by the time the
 * calendar moves them into its sorted run -- a list walk is a chain of
 * dependent loads, a miss each at N = 2e6, and steps spread over the events
 * overlap them with the work.  A step reads the node the walker's last step
 * asked for, so what counts is the time between two steps of one walker: at
 * one step an event (two walkers, until the seventeenth pass) the walkers'
 * chain was 26 % of the deep look-ahead's samples at 2e6.  The deep
 * look-ahead steps half of four walkers an event (hdmd_queue_walk_half):
 * each node has two events to arrive, and a bucket gets 4 x 16 steps before
 * it is due, twice its ~32 disks (2e6 x1.04 to x1.06 best, medians of the
 * rounds' ratios x1.05; docs/PERFORMANCE-LOG.md, seventeenth pass).  When
 * the calendar advances by d buckets, walker w goes on from where walker
 * w + d was (hdmd_queue_walk_shift) and the last d start on their new
 * buckets.  A hint only: a disk moved since a walker passed it leaves the
 * walk on a wrong (but valid) disk, which costs a useless prefetch; nothing
 * the simulation computes depends on it.  With track (a constant at each
 * call: the deep look-ahead's walks) the disks passed count for the bucket's
 * earliest two (hdmd_queue_track), which go with the walker's place; the
 * mid-sized systems' walk (walker 0 only, a step an event) does without
 * (row 1: +2.3 % of the loop's instructions, +9 % mispredictions, for
 * nothing at 10^4). */
static inline int32_t hdmd_queue_ahead(hdmd_queue *q, int w, int track)
{
    if (q->kind != HDMD_QUEUE_CALENDAR) return -1;
    if (q->pf_cur != q->cur) hdmd_queue_walk_shift(q);
    const int64_t want = q->cur + 1 + w;
    int32_t id;
    if (q->pf_bucket[w] == want) {
        id = q->pf[w];
        if (id >= 0) {
            if (track) hdmd_queue_track(q, w, id);
            id = q->nd[id].next;
        }
    } else {
        q->pf_bucket[w] = want;
        if (track) {
            q->pk[w][0] = q->pk[w][1] = -1;
            q->pkt[w][0] = q->pkt[w][1] = (hdmd_real)INFINITY;
        }
        id = q->head[(size_t)want & (q->nb - 1)];
    }
    if (id < 0 || (size_t)id >= q->n) id = -1;
    q->pf[w] = id;
    return id;
}

/* The deep look-ahead's walk of an event: a step of half the walkers, in
 * turn (0 and 2, then 1 and 3), with track: two disks an event, as two
 * walkers a step each would give, but a walker's next node has two events
 * to arrive, not one (hdmd_queue_ahead).  ids[] gets the disks the steps
 * reached (at most (HDMD_QUEUE_WALKERS + 1) / 2), the count is returned. */
static inline int hdmd_queue_walk_half(hdmd_queue *q, int32_t *ids)
{
    int c = 0;
    q->pf_turn ^= 1;
    for (int w = q->pf_turn; w < HDMD_QUEUE_WALKERS; w += 2) {
        const int32_t a = hdmd_queue_ahead(q, w, 1);
        if (a >= 0) ids[c++] = a;
    }
    return c;
}

/* Ask for the list head that an event at time t would be linked to
 * (hdmd_queue_update's first load, a miss at large N: the heads are 4 bytes
 * a bucket for n or more buckets, 8 MB at 2e6), so that a caller who knows
 * the time before its scans hides that miss behind them.  A hint only: no
 * state changes, and a time the caller then lowers costs a useless prefetch.
 * always_inline, as hdmd_queue_prefetch_neighbours: gcc deletes calls to a
 * function of prefetches alone (dynamics/events.c prefetch_walked). */
static inline __attribute__((always_inline)) void hdmd_queue_prefetch(const hdmd_queue *q, hdmd_real t)
{
    if (q->kind != HDMD_QUEUE_CALENDAR) return;
    double b = (double)t * q->iw; /* t >= 0: truncation is bucket_of's floor */
    if (!(b < 9.0e18)) return;
    int64_t k = (int64_t)b;
    if (k > q->cur && k - q->cur < (int64_t)q->nb) __builtin_prefetch(&q->head[(size_t)k & (q->nb - 1)], 1);
}

/* Ask for the calendar nodes next to id's in its bucket's list, which
 * unlinking id will write (its partner's update after a collision: two
 * random lines at large N).  id's own node should be on its way already.
 * A hint only. */
static inline __attribute__((always_inline)) void hdmd_queue_prefetch_neighbours(const hdmd_queue *q, int32_t id)
{
    if (q->kind != HDMD_QUEUE_CALENDAR || q->nd[id].where == HDMD_QUEUE_IN_HEAP ||
        q->nd[id].where == HDMD_QUEUE_IN_PEND) /* the current bucket, or no links yet */
        return;
    int32_t p = q->nd[id].prev, nx = q->nd[id].next;
    if (p >= 0 && (size_t)p < q->n) __builtin_prefetch(&q->nd[p], 1);
    if (nx >= 0 && (size_t)nx < q->n) __builtin_prefetch(&q->nd[nx], 1);
}

/* Have hdmd_queue_top call fn(ctx) before it returns (NULL: never), for a
 * caller's prefetching: inside the queue's out-of-line call it adds no
 * register pressure to the caller's event loop (a call in the loop itself,
 * even skipped, cost row 1 4 % more instructions: callgrind). */
static inline void hdmd_queue_set_lookahead(hdmd_queue *q, void (*fn)(void *), void *ctx)
{
    q->look = fn;
    q->look_ctx = ctx;
}

/* The number of events a bucket should hold on average, from the next
 * choice of width on (4 unless set): a speed-only knob, since the order of
 * events is (t, key) whatever the width.  A wider bucket makes the sorted run
 * longer, so hdmd_queue_soon sees further ahead (a look-ahead pipeline needs
 * the event after next to be known), at the price of longer shifts per
 * insert (calendar.c). */
static inline void hdmd_queue_set_per_bucket(hdmd_queue *q, double events) { q->per_bucket = events; }

/* Hold back up to k (<= HDMD_QUEUE_PEND; 0: none, the default) list links
 * of hdmd_queue_update: the list head an event is linked to is a miss at
 * large N (4 bytes a bucket, 8 MB of heads at 2e6), which the update would
 * wait for; held back, the head is asked for when the event is filed and
 * the link is made k updates later, when it has arrived.  A speed-only
 * knob: the lists come out as if linked at once (the invariant "pending").
 * Links held back when k shrinks are made first. */
void hdmd_queue_set_defer(hdmd_queue *q, unsigned k);
/* Disk id's node, and the head of list slot (nb: overflow), as they will be
 * once the links held back are made, without making them: what a checkpoint
 * saves (dynamics/checkpoint.c), so that it holds no pending state. */
hdmd_qnode hdmd_queue_settled_node(const hdmd_queue *q, int32_t id);
int32_t hdmd_queue_settled_head(const hdmd_queue *q, size_t slot);

/* After e[] was read back verbatim from a checkpoint (which may come from an
 * engine whose current bucket was always a heap): put it in this engine's
 * form (queue.h invariants; the order of events does not change). */
void hdmd_queue_restored(hdmd_queue *q);
/* Whether q breaks an invariant above: 0 if it keeps them all, else 1 with
 * msg naming the first one broken (O(n + nb), no change to q).  The one
 * checker of the calendar: the debug build asks it every n + 1 events
 * (dynamics/invariants.c hdmd_sim_check_all), a checkpoint's restore asks it
 * of the calendar it read (dynamics/checkpoint.c), in every build. */
int hdmd_queue_broken(const hdmd_queue *q, char *msg, size_t len);
/* Forget every entry (all at t = inf) and restart the calendar at time now;
 * w > 0 sets the bucket width, w = 0 keeps it. */
void hdmd_queue_clear(hdmd_queue *q, double now, double w);
/* Choose the bucket width from the entries now held (call after every disk
 * has been scheduled). */
void hdmd_queue_tune(hdmd_queue *q, double now);

/* The tie-break key of disk id's event with partner (< 0: a crossing or a
 * refresh), in state indices: the header says why. */
static inline uint64_t hdmd_event_key(int32_t id, int32_t partner)
{
    if (partner < 0) return (uint64_t)(uint32_t)id;
    int32_t lo = id < partner ? id : partner, hi = id < partner ? partner : id;
    return ((uint64_t)(uint32_t)(lo + 1) << 32) | (uint32_t)hi;
}

/* Whether event a comes before event b: by time, then by key. */
static inline int hdmd_qless(const hdmd_queue *q, const hdmd_qentry *a, const hdmd_qentry *b)
{
    if (a->t != b->t) return a->t < b->t;
    const int32_t *o = q->orig;
    return hdmd_event_key(o[a->id], a->partner < 0 ? -1 : o[a->partner]) <
        hdmd_event_key(o[b->id], b->partner < 0 ? -1 : o[b->partner]);
}
#endif
