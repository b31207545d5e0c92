/* queue/calendar.c -- the two event calendars of queue.h (invariants there). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "queue/queue.h"
#include "memory/bigalloc.h"

/* ---- the 4-ary heap ------------------------------------------------------ */

/* Put x at position k and restore the heap order around it. */
static inline void heap_place(hdmd_queue *q, size_t k, hdmd_qentry x)
{
    hdmd_qentry *e = q->e;
    hdmd_qnode *nd = q->nd;
    const size_t m = q->m;
    while (k > 0) { /* up */
        size_t p = (k - 1) >> 2;
        if (!hdmd_qless(q, &x, &e[p])) break;
        e[k] = e[p];
        nd[e[k].id].prev = (int32_t)k;
        k = p;
    }
    for (;;) { /* down */
        size_t c = 4 * k + 1;
        if (c >= m) break;
        size_t best = c, end = c + 4 < m ? c + 4 : m;
        for (size_t j = c + 1; j < end; j++)
            if (hdmd_qless(q, &e[j], &e[best])) best = j;
        if (!hdmd_qless(q, &e[best], &x)) break;
        e[k] = e[best];
        nd[e[k].id].prev = (int32_t)k;
        k = best;
    }
    e[k] = x;
    nd[x.id].prev = (int32_t)k;
}

/* Remove the heap's entry at position k (the last one takes its place). */
static inline void heap_remove(hdmd_queue *q, size_t k)
{
    hdmd_qentry last = q->e[--q->m];
    if (k < q->m) heap_place(q, k, last);
}

/* ---- the calendar's current bucket: a sorted run, or a heap --------------
 *
 * The current bucket holds about four events (choose_width; 32 in large
 * systems, hdmd_queue_set_per_bucket), and every event of the run passes
 * through it: it is filled by advance() and emptied from its earliest end.
 * As a heap that cost 13 % of row 1's instructions (callgrind: a sift per
 * insert and per removal of the top, the positions
 * written at every level).  Up to HDMD_QUEUE_RUN entries it is therefore a
 * run sorted latest first, e[m-1] the earliest: taking the top moves nothing,
 * and an insert shifts the few later entries by one.  Beyond that (many events
 * in one bucket: equal times, a lattice) it is the heap, so that no bucket
 * costs O(m) an operation.  The mode is a function of m alone (queue.h). */

/* Sort e[0 .. m-1] latest first (insertion: m <= HDMD_QUEUE_RUN) and record
 * the positions. */
static void run_sort(hdmd_queue *q)
{
    hdmd_qentry *e = q->e;
    for (size_t k = 1; k < q->m; k++) {
        hdmd_qentry x = e[k];
        size_t j = k;
        while (j > 0 && hdmd_qless(q, &e[j - 1], &x)) {
            e[j] = e[j - 1];
            j--;
        }
        e[j] = x;
    }
    for (size_t k = 0; k < q->m; k++) q->nd[e[k].id].prev = (int32_t)k;
}

/* Room for one more entry in e[]: 0, or -1 (oom set) when none can be had. */
static inline int grow_entries(hdmd_queue *q)
{
    if (q->m < q->ecap) return 0;
    size_t cap = 2 * q->ecap;
    hdmd_qentry *ne = realloc(q->e, cap * sizeof *ne);
    if (!ne) {
        q->oom = 1; /* reported by the loop; entry lost */
        return -1;
    }
    q->e = ne;
    q->ecap = cap;
    return 0;
}

/* Add x to the sorted run (m < HDMD_QUEUE_RUN, room in e[]). */
static inline __attribute__((always_inline)) void run_insert(hdmd_queue *q, hdmd_qentry x)
{
    hdmd_qentry *e = q->e;
    size_t k = q->m++;
    while (k > 0 && hdmd_qless(q, &e[k - 1], &x)) { /* the earlier ones move down by one */
        e[k] = e[k - 1];
        q->nd[e[k].id].prev = (int32_t)k;
        k--;
    }
    e[k] = x;
    q->nd[x.id].prev = (int32_t)k;
}

/* cur_insert's rare cases, out of line: e[] full, or a bucket of more than
 * HDMD_QUEUE_RUN entries (equal times, lattices), which is a heap. */
static __attribute__((noinline)) void cur_insert_rare(hdmd_queue *q, hdmd_qentry x)
{
    if (grow_entries(q)) return; /* before any change: a lost entry leaves the bucket in its form */
    if (q->m < HDMD_QUEUE_RUN) {
        run_insert(q, x);
        return;
    }
    if (q->m == HDMD_QUEUE_RUN) { /* the run becomes a heap: reversed, it is one (ascending) */
        for (size_t a = 0, b = q->m - 1; a < b; a++, b--) {
            hdmd_qentry t = q->e[a];
            q->e[a] = q->e[b];
            q->e[b] = t;
        }
        for (size_t k = 0; k < q->m; k++) q->nd[q->e[k].id].prev = (int32_t)k;
    }
    size_t k = q->m++; /* room made above */
    heap_place(q, k, x);
}

/* Add x to the current bucket.  Inlined into its callers with the rare
 * cases out of line: as one function it was 65 instructions an insert, a
 * quarter of them saving and restoring registers (callgrind, row 1). */
static inline __attribute__((always_inline)) void cur_insert(hdmd_queue *q, hdmd_qentry x)
{
    if (q->m >= HDMD_QUEUE_RUN || q->m >= q->ecap) {
        cur_insert_rare(q, x);
        return;
    }
    run_insert(q, x);
}

/* cur_remove from a bucket that is a heap (out of line: rare). */
static __attribute__((noinline)) void cur_remove_heap(hdmd_queue *q, size_t k)
{
    heap_remove(q, k);
    if (q->m == HDMD_QUEUE_RUN) run_sort(q); /* back to a run */
}

/* Remove the entry at position k of the current bucket. */
static inline void cur_remove(hdmd_queue *q, size_t k)
{
    if (q->m > HDMD_QUEUE_RUN) {
        cur_remove_heap(q, k);
        return;
    }
    hdmd_qentry *e = q->e;
    for (size_t j = k + 1; j < q->m; j++) { /* none when k is the top */
        e[j - 1] = e[j];
        q->nd[e[j - 1].id].prev = (int32_t)(j - 1);
    }
    q->m--;
}

void hdmd_queue_restored(hdmd_queue *q)
{
    if (q->kind == HDMD_QUEUE_CALENDAR && q->m <= HDMD_QUEUE_RUN) run_sort(q);
}

/* ---- the calendar's lists ------------------------------------------------ */

/* The bucket of time t, INT64_MAX for inf or beyond any calendar. */
static inline int64_t bucket_of(const hdmd_queue *q, hdmd_real t)
{
    double b = floor((double)t * q->iw);
    if (!(b < 9.0e18)) return INT64_MAX; /* inf, or beyond any calendar */
    return (int64_t)b;
}

/* Link id (in no list) at the head of slot's list (slot nb: overflow). */
static inline void link_slot(hdmd_queue *q, int32_t id, size_t slot)
{
    int32_t h = q->head[slot];
    q->nd[id].next = h;
    q->nd[id].prev = -1 - (int32_t)slot; /* negative: head of this slot */
    if (h >= 0) q->nd[h].prev = id;
    q->head[slot] = id;
}

/* Take id out of the list that holds it (its own links are left stale). */
static inline void unlink_slot(hdmd_queue *q, int32_t id)
{
    int32_t p = q->nd[id].prev, nx = q->nd[id].next;
    if (p >= 0) q->nd[p].next = nx;
    else q->head[-1 - p] = nx;
    if (nx >= 0) q->nd[nx].prev = p;
}

/* ---- the links held back (queue.h "pending", hdmd_queue_set_defer) ------- */

/* Forget ring entry r, the others keeping their order. */
static inline void pend_drop(hdmd_queue *q, unsigned r)
{
    for (unsigned k = r + 1; k < q->npend; k++) {
        q->pend[k - 1] = q->pend[k];
        q->pend_slot[k - 1] = q->pend_slot[k];
    }
    q->npend--;
}

/* Make ring entry r's link (its head has arrived by now). */
static inline void pend_link(hdmd_queue *q, unsigned r)
{
    const int32_t id = q->pend[r];
    q->nd[id].where = HDMD_QUEUE_IN_LIST;
    link_slot(q, id, q->pend_slot[r]);
    pend_drop(q, r);
}

/* Hold back id's link to slot (its bucket b: cur < b < cur + nb), making the
 * oldest held link first when the ring is full; counted as listed. */
static inline void pend_push(hdmd_queue *q, int32_t id, size_t slot)
{
    if (q->npend == q->defer) pend_link(q, 0);
    __builtin_prefetch(&q->head[slot], 1);
    q->pend[q->npend] = id;
    q->pend_slot[q->npend] = (uint32_t)slot;
    q->npend++;
    q->nd[id].where = HDMD_QUEUE_IN_PEND;
    q->nlist++;
}

/* Make every link held back (the calendar then holds what one that never
 * deferred would). */
static void settle(hdmd_queue *q)
{
    while (q->npend) pend_link(q, 0);
}

void hdmd_queue_set_defer(hdmd_queue *q, unsigned k)
{
    if (q->kind != HDMD_QUEUE_CALENDAR) k = 0;
    if (k > HDMD_QUEUE_PEND) k = HDMD_QUEUE_PEND;
    while (q->npend > k) pend_link(q, 0);
    q->defer = k;
}

/* The head of slot's list once ring entries 0 .. r-1 are linked. */
static int32_t head_before(const hdmd_queue *q, size_t slot, unsigned r)
{
    int32_t h = q->head[slot];
    for (unsigned u = 0; u < r; u++)
        if (q->pend_slot[u] == slot) h = q->pend[u];
    return h;
}

int32_t hdmd_queue_settled_head(const hdmd_queue *q, size_t slot) { return head_before(q, slot, q->npend); }

/* Replays pend_link over the ring: entry r's disk gets the head before it as
 * next and its slot as prev, and that head gets the disk as prev. */
hdmd_qnode hdmd_queue_settled_node(const hdmd_queue *q, int32_t id)
{
    hdmd_qnode nd = q->nd[id];
    for (unsigned r = 0; r < q->npend; r++) {
        const size_t slot = q->pend_slot[r];
        const int32_t h = head_before(q, slot, r);
        if (q->pend[r] == id) {
            nd.where = HDMD_QUEUE_IN_LIST;
            nd.next = h;
            nd.prev = -1 - (int32_t)slot;
        } else if (h == id) {
            nd.prev = q->pend[r];
        }
    }
    return nd;
}

/* The heap entry of id's event. */
static inline hdmd_qentry entry_of(const hdmd_queue *q, int32_t id)
{
    hdmd_qentry x = { q->nd[id].t, id, q->nd[id].partner };
    return x;
}

/* Remove id from wherever it is (its old event is still in nd[id]). */
static inline void take_out(hdmd_queue *q, int32_t id)
{
    switch (q->nd[id].where) {
    case HDMD_QUEUE_IN_HEAP: cur_remove(q, (size_t)q->nd[id].prev); break;
    case HDMD_QUEUE_IN_LIST:
        unlink_slot(q, id);
        q->nlist--;
        break;
    case HDMD_QUEUE_IN_PEND:
        for (unsigned r = 0; r < q->npend; r++)
            if (q->pend[r] == id) {
                pend_drop(q, r);
                break;
            }
        q->nlist--;
        break;
    default:
        unlink_slot(q, id);
        if (q->nd[id].t < (hdmd_real)INFINITY) q->nover_finite--;
        break;
    }
}

/* File nd[id]'s event (not held anywhere) in bucket b, its bucket. */
static inline void file_at(hdmd_queue *q, int32_t id, int64_t b)
{
    if (b <= q->cur) {
        q->nd[id].where = HDMD_QUEUE_IN_HEAP;
        cur_insert(q, entry_of(q, id));
    } else if (b - q->cur < (int64_t)q->nb) {
        q->nd[id].where = HDMD_QUEUE_IN_LIST;
        link_slot(q, id, (size_t)b & (q->nb - 1));
        q->nlist++;
    } else {
        q->nd[id].where = HDMD_QUEUE_IN_OVER;
        link_slot(q, id, q->nb);
        if (q->nd[id].t < (hdmd_real)INFINITY) q->nover_finite++;
    }
}

/* File nd[id]'s event (not held anywhere) by its bucket. */
static inline void file(hdmd_queue *q, int32_t id) { file_at(q, id, bucket_of(q, q->nd[id].t)); }

/* hdmd_queue_update's rare cases, out of line so that the common one (a
 * disk's event leaving the current bucket or a list for another bucket)
 * saves no registers: the plain heap, and an event that stays in the
 * current bucket. */
static __attribute__((noinline)) void update_heap4(hdmd_queue *q, int32_t id, hdmd_qentry x)
{
    heap_place(q, (size_t)q->nd[id].prev, x);
}

static __attribute__((noinline)) void update_in_bucket(hdmd_queue *q, int32_t id, hdmd_qentry x)
{
    q->nd[id].t = x.t;
    q->nd[id].partner = x.partner;
    if (q->m > HDMD_QUEUE_RUN) {
        heap_place(q, (size_t)q->nd[id].prev, x);
    } else {
        cur_remove(q, (size_t)q->nd[id].prev);
        cur_insert(q, x);
    }
}

void hdmd_queue_update(hdmd_queue *q, int32_t id, hdmd_real t, int32_t partner)
{
    hdmd_qentry x = { t, id, partner };
    if (q->kind == HDMD_QUEUE_HEAP4) {
        update_heap4(q, id, x);
        return;
    }
    q->since_tune++;
    const int64_t b = bucket_of(q, t);
    if (q->nd[id].where == HDMD_QUEUE_IN_HEAP && b <= q->cur) {
        update_in_bucket(q, id, x);
        return;
    }
    take_out(q, id);
    q->nd[id].t = t;
    q->nd[id].partner = partner;
    if (q->defer && b > q->cur && b - q->cur < (int64_t)q->nb) {
        pend_push(q, id, (size_t)b & (q->nb - 1));
        return;
    }
    file_at(q, id, b);
}

/* cur + nb, saturated at INT64_MAX: cur itself is INT64_MAX when every
 * event left is beyond any calendar (bucket_of), and the sum would overflow. */
static inline int64_t year_after(const hdmd_queue *q)
{
    return q->cur > INT64_MAX - (int64_t)q->nb ? INT64_MAX : q->cur + (int64_t)q->nb;
}

/* Sort the overflow list out into lists and heap (once per nb buckets). */
static void sort_overflow(hdmd_queue *q)
{
    int32_t id = q->head[q->nb];
    while (id >= 0) {
        int32_t nx = q->nd[id].next;
        int64_t b = bucket_of(q, q->nd[id].t);
        if (b - q->cur < (int64_t)q->nb) {
            unlink_slot(q, id);
            q->nover_finite--;
            file(q, id);
        }
        id = nx;
    }
    q->year_end = year_after(q);
}

static void rebuild(hdmd_queue *q, double now, double w);
static double choose_width(const hdmd_queue *q, double now);

/* Move on to the next bucket that holds events (tuning the width on the
 * first call) and make its list the current bucket's sorted run. */
static void advance(hdmd_queue *q)
{
    if (q->nlist == 0 && q->w == HDMD_QUEUE_W_UNFILED) {
        /* never tuned (queue.h): everything waits in overflow; the width
         * from the events held, counted from the earliest */
        double t0 = INFINITY;
        for (int32_t id = q->head[q->nb]; id >= 0; id = q->nd[id].next)
            if ((double)q->nd[id].t < t0) t0 = (double)q->nd[id].t;
        rebuild(q, t0, choose_width(q, t0));
        return; /* hdmd_queue_top takes the bucket filed now, or advances */
    }
    if (q->nlist == 0) {
        /* nothing in the coming buckets: jump to the earliest overflow event */
        int64_t bmin = INT64_MAX;
        for (int32_t id = q->head[q->nb]; id >= 0; id = q->nd[id].next) {
            int64_t b = bucket_of(q, q->nd[id].t);
            if (b < bmin) bmin = b;
        }
        q->cur = bmin - 1;
        q->year_end = q->cur + 1;
    }
    q->cur++;
    if (q->cur >= q->year_end) {
        settle(q); /* before overflow's links, which come after them */
        sort_overflow(q);
    }
    size_t slot = (size_t)q->cur & (q->nb - 1);
    for (unsigned r = 0; r < q->npend;) /* the links held back into this bucket, in their order */
        if (q->pend_slot[r] == slot) pend_link(q, r);
        else r++;
    int32_t id = q->head[slot];
    q->head[slot] = -1;
    while (id >= 0) {
        int32_t nx = q->nd[id].next;
        q->nlist--;
        q->nd[id].where = HDMD_QUEUE_IN_HEAP;
        cur_insert(q, entry_of(q, id));
        id = nx;
    }
}

/* Start the calendar again at time now with width w and file every disk's
 * event anew (the order of events does not change). */
static void rebuild(hdmd_queue *q, double now, double w)
{
    q->w = w;
    q->iw = 1.0 / w;
    q->m = 0;
    q->nlist = q->nover_finite = 0;
    q->npend = 0; /* every disk is filed anew below */
    for (size_t k = 0; k <= q->nb; k++) q->head[k] = -1;
    const double b = floor(now * q->iw);
    q->cur = b < 9.0e18 ? (int64_t)b : INT64_MAX; /* capped as bucket_of: no overflow in the cast */
    q->year_end = year_after(q);
    for (size_t id = 0; id < q->n; id++) file(q, (int32_t)id);
    q->since_tune = 0;
}

/* About per_bucket events a bucket (4 unless the caller chose otherwise):
 * w = per_bucket * (mean time to the next event) / k, over the k disks
 * whose next event is at a finite time. */
static double choose_width(const hdmd_queue *q, double now)
{
    double sum = 0;
    size_t k = 0;
    for (size_t id = 0; id < q->n; id++)
        if (q->nd[id].t < (hdmd_real)INFINITY) {
            sum += (double)q->nd[id].t - now;
            k++;
        }
    if (k == 0 || !(sum > 0)) return q->w > HDMD_QUEUE_W_UNFILED ? q->w : 1.0;
    return q->per_bucket * (sum / (double)k) / (double)k;
}

void hdmd_queue_tune(hdmd_queue *q, double now)
{
    if (q->kind == HDMD_QUEUE_HEAP4) return;
    rebuild(q, now, choose_width(q, now));
}

hdmd_qentry hdmd_queue_top(hdmd_queue *q)
{
    if (q->kind == HDMD_QUEUE_HEAP4) {
        if (q->look) q->look(q->look_ctx);
        return q->e[0];
    }
    while (q->m == 0) {
        if (q->nlist == 0 && q->nover_finite == 0) {
            hdmd_qentry none = { (hdmd_real)INFINITY, 0, -1 };
            return none;
        }
        advance(q);
    }
    /* re-tune now and then: the event rate changes as a run equilibrates */
    if (q->since_tune > 32 * (int64_t)q->n + 1024) {
        double now = (double)q->e[hdmd_queue_top_at(q)].t, w = choose_width(q, now);
        q->since_tune = 0;
        if (w > 1.5 * q->w || w < q->w / 1.5) {
            rebuild(q, now, w);
            while (q->m == 0) advance(q);
        }
    }
    if (q->look) q->look(q->look_ctx); /* after advance: the bucket holds what comes next */
    return q->e[hdmd_queue_top_at(q)];
}

/* ---- the invariants, checked (queue.h) ----------------------------------- */

#define BROKEN(...)                                                                                                    \
    do {                                                                                                               \
        snprintf(msg, len, __VA_ARGS__);                                                                               \
        free(seen);                                                                                                    \
        return 1;                                                                                                      \
    } while (0)

int hdmd_queue_broken(const hdmd_queue *q, char *msg, size_t len)
{
    const int32_t n = (int32_t)q->n;
    const int cal = q->kind == HDMD_QUEUE_CALENDAR;
    uint8_t *seen = NULL;
    if (q->m > q->ecap) BROKEN("calendar: %zu entries in the current bucket, room for %zu", q->m, q->ecap);
    if (!cal && q->m != q->n) BROKEN("heap: %zu entries for %zu disks", q->m, q->n);
    if (cal) {
        if (!(q->w > 0 && isfinite(q->w)) || q->iw != 1.0 / q->w)
            BROKEN("calendar: bucket width w = %.17g, 1/w = %.17g", q->w, q->iw);
        /* differences taken unsigned: a forged cur must not overflow them (a
         * sanitizer run of the review's harness) */
        if (!((q->cur < q->year_end || q->year_end == INT64_MAX) &&
              (uint64_t)q->year_end - (uint64_t)q->cur <= (uint64_t)q->nb))
            BROKEN("calendar: current bucket %lld, sorted out to %lld (%zu buckets)", (long long)q->cur,
                   (long long)q->year_end, q->nb);
    }
    seen = calloc(q->n ? q->n : 1, 1);
    if (!seen) BROKEN("calendar: out of memory for the check");
    /* the current bucket (the whole heap for HEAP4): positions, and its order */
    for (size_t k = 0; k < q->m; k++) {
        const hdmd_qentry *e = &q->e[k];
        if (e->id < 0 || e->id >= n || seen[e->id] || e->partner < -2 || e->partner >= n || isnan((double)e->t))
            BROKEN("calendar: entry %zu of the current bucket (disk %d, partner %d, t = %g)", k, (int)e->id,
                   (int)e->partner, (double)e->t);
        seen[e->id] = 1;
        const hdmd_qnode *nd = &q->nd[e->id];
        if (nd->prev != (int32_t)k)
            BROKEN("calendar: disk %d is entry %zu but records %d", (int)e->id, k, (int)nd->prev);
        if (cal && (nd->where != HDMD_QUEUE_IN_HEAP || nd->t != e->t || nd->partner != e->partner))
            BROKEN("calendar: disk %d's node does not hold its entry in the current bucket", (int)e->id);
        if (cal && bucket_of(q, e->t) > q->cur)
            BROKEN("calendar: disk %d's event at t = %.17g is in the current bucket %lld, not its own", (int)e->id,
                   (double)e->t, (long long)q->cur);
    }
    const int run = cal && q->m <= HDMD_QUEUE_RUN;
    for (size_t k = 1; k < q->m; k++)
        if (run ? hdmd_qless(q, &q->e[k - 1], &q->e[k]) : hdmd_qless(q, &q->e[k], &q->e[(k - 1) / 4]))
            BROKEN("calendar: the current bucket is not a %s at entry %zu", run ? "run sorted latest first" : "heap",
                   k);
    if (!cal) {
        free(seen);
        return 0;
    }
    /* the lists: every other disk once, each in its bucket's slot */
    size_t nlist = 0, nover = 0;
    for (size_t slot = 0; slot <= q->nb; slot++) {
        int32_t prev = -1 - (int32_t)slot;
        /* the step to the next id reads nd[id]: checked before it (an id past
         * n read past the nodes, make fuzz, session 15) */
        for (int32_t id = q->head[slot]; id >= 0; id = q->nd[id].next) {
            if (id >= n || seen[id])
                BROKEN("calendar: slot %zu's list holds disk %d twice or out of range", slot, (int)id);
            seen[id] = 1;
            const hdmd_qnode *nd = &q->nd[id];
            if (nd->prev != prev)
                BROKEN("calendar: disk %d's back link is %d, not %d", (int)id, (int)nd->prev, (int)prev);
            if (nd->partner < -2 || nd->partner >= n || isnan((double)nd->t))
                BROKEN("calendar: disk %d's event (t = %g, partner %d)", (int)id, (double)nd->t, (int)nd->partner);
            const int64_t b = bucket_of(q, nd->t);
            if (slot < q->nb) {
                if (nd->where != HDMD_QUEUE_IN_LIST ||
                    !(b > q->cur && (uint64_t)b - (uint64_t)q->cur < (uint64_t)q->nb) ||
                    ((size_t)b & (q->nb - 1)) != slot)
                    BROKEN("calendar: disk %d's event at t = %.17g (bucket %lld) is in the list of slot %zu "
                           "(current bucket %lld)",
                           (int)id, (double)nd->t, (long long)b, slot, (long long)q->cur);
                nlist++;
            } else {
                if (nd->where != HDMD_QUEUE_IN_OVER || b < q->year_end)
                    BROKEN("calendar: disk %d's event at t = %.17g (bucket %lld) is in overflow, due before %lld",
                           (int)id, (double)nd->t, (long long)b, (long long)q->year_end);
                nover += nd->t < (hdmd_real)INFINITY;
            }
            prev = id;
        }
    }
    /* the links held back: each disk once, in its bucket's slot, counted as listed */
    if (q->npend > q->defer || q->defer > HDMD_QUEUE_PEND)
        BROKEN("calendar: %u links held back, at most %u (of %d)", q->npend, q->defer, HDMD_QUEUE_PEND);
    for (unsigned r = 0; r < q->npend; r++) {
        const int32_t id = q->pend[r];
        if (id < 0 || id >= n || seen[id])
            BROKEN("calendar: held-back link %u is disk %d, held twice or out of range", r, (int)id);
        seen[id] = 1;
        const hdmd_qnode *nd = &q->nd[id];
        const int64_t b = bucket_of(q, nd->t);
        if (nd->where != HDMD_QUEUE_IN_PEND || nd->partner < -2 || nd->partner >= n || isnan((double)nd->t) ||
            !(b > q->cur && (uint64_t)b - (uint64_t)q->cur < (uint64_t)q->nb) ||
            ((size_t)b & (q->nb - 1)) != q->pend_slot[r])
            BROKEN("calendar: disk %d's held-back link to slot %u (event at t = %.17g, bucket %lld, current %lld)",
                   (int)id, (unsigned)q->pend_slot[r], (double)nd->t, (long long)b, (long long)q->cur);
        nlist++;
    }
    for (int32_t id = 0; id < n; id++)
        if (!seen[id]) BROKEN("calendar: disk %d is held nowhere", (int)id);
    if (nlist != q->nlist || nover != q->nover_finite)
        BROKEN("calendar: %zu events in the lists and %zu finite in overflow, counted as %zu and %zu", nlist, nover,
               q->nlist, q->nover_finite);
    free(seen);
    return 0;
}
#undef BROKEN

void hdmd_queue_clear(hdmd_queue *q, double now, double w)
{
    for (size_t id = 0; id < q->n; id++) {
        q->nd[id].t = (hdmd_real)INFINITY;
        q->nd[id].partner = -1;
    }
    if (q->kind == HDMD_QUEUE_HEAP4) {
        for (size_t k = 0; k < q->n; k++) {
            q->e[k] = entry_of(q, (int32_t)k);
            q->nd[k].prev = (int32_t)k;
        }
        q->m = q->n;
        return;
    }
    rebuild(q, now, w > 0 ? w : q->w);
}

int hdmd_queue_init(hdmd_queue *q, size_t n, hdmd_queue_kind kind, const int32_t *orig)
{
    memset(q, 0, sizeof *q);
    q->kind = kind;
    q->orig = orig;
    q->per_bucket = 4.0;
    for (int w = 0; w < HDMD_QUEUE_WALKERS; w++)
        q->pf_bucket[w] = -1; /* the walkers on no bucket yet: the peek names nothing */
    q->n = n;
    size_t nb = 16;
    while (nb < n) nb <<= 1;
    q->nb = nb;
    q->ecap = kind == HDMD_QUEUE_HEAP4 ? n + 1 : 1024;
    q->e = malloc(q->ecap * sizeof *q->e);
    q->nd = hdmd_big_alloc((n + 1) * sizeof *q->nd);
    if (!q->e || !q->nd) {
        hdmd_queue_free(q);
        return -1;
    }
    q->e[0].t = (hdmd_real)INFINITY;
    q->e[0].id = 0;
    q->e[0].partner = -1;
    if (kind != HDMD_QUEUE_HEAP4) {
        q->head = hdmd_big_alloc((nb + 1) * sizeof *q->head);
        if (!q->head) {
            hdmd_queue_free(q);
            return -1;
        }
    }
    /* no width yet: the first predictions wait in overflow (queue.h) */
    hdmd_queue_clear(q, 0, HDMD_QUEUE_W_UNFILED);
    return 0;
}

void hdmd_queue_free(hdmd_queue *q)
{
    free(q->e);
    hdmd_big_free(q->nd);
    hdmd_big_free(q->head);
    q->e = NULL;
    q->nd = NULL;
    q->head = NULL;
}
