/* tests/c/test_queue.c -- the calendar (queue/calendar.c) must give the events
 * in the order of the plain 4-ary heap, whatever its current bucket holds: a
 * few entries (the sorted run), more than HDMD_QUEUE_RUN (the heap it turns
 * into and back), ties, infinities, and a current bucket read back from a
 * checkpoint written when it was always a heap (hdmd_queue_restored); and
 * queue.h's invariants, checked by hdmd_queue_broken all along and broken
 * on purpose (damage: each kind named).
 * Linked against engine/build/double/libhdmd.a; reaches into queue/queue.h.
 * Prints `check NAME ok|FAIL detail` lines (tests/test_engine_queue.py). */
#include <inttypes.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "hdmd.h"
#include "queue/queue.h"

static uint64_t rng = 88172645463325252ull;
static double urand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) * 0x1.0p-53;
}

static uint64_t key_of(const hdmd_queue *q, hdmd_qentry e)
{
    return hdmd_event_key(q->orig[e.id], e.partner < 0 ? -1 : q->orig[e.partner]);
}

/* The calendar's current bucket as queue.h states it: a run sorted latest
 * first up to HDMD_QUEUE_RUN entries, a heap beyond, positions in nd[].prev. */
static int bucket_ok(const hdmd_queue *q)
{
    for (size_t k = 0; k < q->m; k++) {
        if (q->nd[q->e[k].id].prev != (int32_t)k) return 0;
        if (q->m <= HDMD_QUEUE_RUN) {
            if (k + 1 < q->m && hdmd_qless(q, &q->e[k], &q->e[k + 1])) return 0;
        } else if (k > 0 && hdmd_qless(q, &q->e[k], &q->e[(k - 1) / 4])) {
            return 0;
        }
    }
    return 1;
}

/* What an older engine's checkpoint held: the current bucket as a heap
 * (an ascending run is one), to be put back by hdmd_queue_restored. */
static void as_old_checkpoint(hdmd_queue *q)
{
    if (q->m > HDMD_QUEUE_RUN) return;
    for (size_t a = 0, b = q->m ? q->m - 1 : 0; a < b; a++, b--) {
        hdmd_qentry t = q->e[a];
        q->e[a] = q->e[b];
        q->e[b] = t;
    }
    for (size_t k = 0; k < q->m; k++) q->nd[q->e[k].id].prev = (int32_t)k;
    hdmd_queue_restored(q);
}

/* Whether def, which holds links back (hdmd_queue_set_defer), is cal once
 * they are made (queue.h "pending"): the same current bucket, and every
 * node and list head as hdmd_queue_settled_node / _head say, bit for bit
 * (but the next link of a disk in the current bucket, which nothing reads). */
static int settles_to(const hdmd_queue *def, const hdmd_queue *cal, char *why, size_t len)
{
    if (def->m != cal->m || def->cur != cal->cur || def->year_end != cal->year_end || def->nlist != cal->nlist ||
        def->nover_finite != cal->nover_finite || def->w != cal->w) {
        snprintf(why, len, "the calendars' state differs (m %zu / %zu, cur %lld / %lld, nlist %zu / %zu)", def->m,
                 cal->m, (long long)def->cur, (long long)cal->cur, def->nlist, cal->nlist);
        return 0;
    }
    for (size_t k = 0; k < cal->m; k++)
        if (def->e[k].t != cal->e[k].t || def->e[k].id != cal->e[k].id || def->e[k].partner != cal->e[k].partner) {
            snprintf(why, len, "entry %zu of the current bucket differs", k);
            return 0;
        }
    for (int32_t id = 0; id < (int32_t)cal->n; id++) {
        const hdmd_qnode a = hdmd_queue_settled_node(def, id), *b = &cal->nd[id];
        /* a disk in the current bucket keeps a stale next (queue.h): not compared */
        if (a.t != b->t || a.partner != b->partner || (b->where != HDMD_QUEUE_IN_HEAP && a.next != b->next) ||
            a.prev != b->prev || a.where != b->where) {
            snprintf(why, len, "disk %d's node settles to (next %d, prev %d, where %d), not (%d, %d, %d)", (int)id,
                     (int)a.next, (int)a.prev, (int)a.where, (int)b->next, (int)b->prev, (int)b->where);
            return 0;
        }
    }
    for (size_t slot = 0; slot <= cal->nb; slot++)
        if (hdmd_queue_settled_head(def, slot) != cal->head[slot]) {
            snprintf(why, len, "slot %zu's head settles to %d, not %d", slot, (int)hdmd_queue_settled_head(def, slot),
                     (int)cal->head[slot]);
            return 0;
        }
    return 1;
}

/* One scenario: n disks, `steps` events; `clump` of them share one time
 * every so often (equal times: a bucket far past HDMD_QUEUE_RUN).  Beside
 * the calendar and the heap, a calendar holding up to `defer` links back
 * (the knob cycling through 0 .. HDMD_QUEUE_PEND now and then) must give
 * the same events, (t, disk, partner), and settle to the calendar's lists. */
static int scenario(const char *name, size_t n, int steps, size_t clump, double p_inf, int tune, double per_bucket,
                    unsigned defer, double *run_mean_out)
{
    int32_t *orig = malloc(n * sizeof *orig);
    for (size_t k = 0; k < n; k++) orig[k] = (int32_t)((k * 7919) % n); /* n prime to 7919 */
    hdmd_queue cal, ref, def;
    if (hdmd_queue_init(&cal, n, HDMD_QUEUE_CALENDAR, orig) || hdmd_queue_init(&ref, n, HDMD_QUEUE_HEAP4, orig) ||
        hdmd_queue_init(&def, n, HDMD_QUEUE_CALENDAR, orig)) {
        printf("check %s FAIL init\n", name);
        return 1;
    }
    if (per_bucket > 0) { /* large systems' wider buckets */
        hdmd_queue_set_per_bucket(&cal, per_bucket);
        hdmd_queue_set_per_bucket(&def, per_bucket);
    }
    hdmd_queue_set_defer(&def, defer);
    size_t held = 0; /* steps at which def held a link back */
    double run_sum = 0;
    double now = 0;
    size_t at_zero = 0;
    for (size_t k = 0; k < n; k++) {
        double t = k % 101 == 0 ? 0 : urand(); /* a few touching pairs */
        at_zero += t == 0;
        int32_t p = urand() < 0.5 ? -1 : (int32_t)((k + 1) % n);
        hdmd_queue_update(&cal, (int32_t)k, t, p);
        hdmd_queue_update(&ref, (int32_t)k, t, p);
        hdmd_queue_update(&def, (int32_t)k, t, p);
    }
    int bad = 0, big = 0;
    /* before a width is chosen only the events at t = 0 are in the current
     * bucket (queue.h HDMD_QUEUE_W_UNFILED): the first predictions of all n
     * disks must not grow e[] to n entries */
    if (cal.m != at_zero) {
        printf("check %s FAIL: %zu of the first %zu predictions in the current bucket (%zu at t = 0)\n", name, cal.m, n,
               at_zero);
        bad = 1;
    }
    if (tune) { /* the engine's way; untuned, the first top chooses the width */
        hdmd_queue_tune(&cal, now);
        hdmd_queue_tune(&def, now);
    }
    for (int step = 0; step < steps && !bad; step++) {
        if (step % 4999 == 4998) hdmd_queue_set_defer(&def, (def.defer + 1) % (HDMD_QUEUE_PEND + 1));
        hdmd_qentry a = hdmd_queue_top(&cal), b = hdmd_queue_top(&ref), c = hdmd_queue_top(&def);
        if (a.t != c.t || a.id != c.id || a.partner != c.partner) {
            printf("check %s FAIL step %d: calendar (%.17g, %d, %d), holding %u links back (%.17g, %d, %d)\n", name,
                   step, a.t, a.id, a.partner, def.defer, c.t, c.id, c.partner);
            bad = 1;
            break;
        }
        held += def.npend > 0;
        if (isinf(a.t) && isinf(b.t)) { /* nothing left (the engine stops): start them all again */
            for (size_t k = 0; k < n; k++) {
                double t = now + urand();
                hdmd_queue_update(&cal, (int32_t)k, t, -1);
                hdmd_queue_update(&ref, (int32_t)k, t, -1);
                hdmd_queue_update(&def, (int32_t)k, t, -1);
            }
            continue;
        }
        if (a.t != b.t || key_of(&cal, a) != key_of(&ref, b)) {
            printf("check %s FAIL step %d: calendar (%.17g, %d, %d), heap (%.17g, %d, %d)\n", name, step, a.t, a.id,
                   a.partner, b.t, b.id, b.partner);
            bad = 1;
            break;
        }
        char why[256];
        if (step % (n < 100 ? 1 : 61) == 0 &&
            (hdmd_queue_broken(&cal, why, sizeof why) || hdmd_queue_broken(&ref, why, sizeof why) ||
             hdmd_queue_broken(&def, why, sizeof why) || !settles_to(&def, &cal, why, sizeof why))) {
            printf("check %s FAIL step %d: hdmd_queue_broken: %s\n", name, step, why);
            bad = 1;
            break;
        }
        if (!bucket_ok(&cal)) {
            printf("check %s FAIL step %d: the current bucket breaks queue.h's invariant (m = %zu)\n", name, step,
                   cal.m);
            bad = 1;
            break;
        }
        big |= cal.m > HDMD_QUEUE_RUN;
        run_sum += (double)cal.m;
        now = a.t;
        /* the popped disk's next event, and now and then its partner's or a
         * random disk's (a collision reschedules two, a stale one is redone) */
        int32_t ids[3] = { a.id, a.partner >= 0 ? a.partner : -1, urand() < 0.3 ? (int32_t)(urand() * n) : -1 };
        double tclump = now + 0.5 * urand() / (double)n;
        int clumping = clump && step % 997 == 0;
        for (size_t c = 0; clumping && c < clump; c++) { /* equal times, one bucket */
            int32_t id = (int32_t)(urand() * n);
            hdmd_queue_update(&cal, id, tclump, -1);
            hdmd_queue_update(&ref, id, tclump, -1);
            hdmd_queue_update(&def, id, tclump, -1);
        }
        for (int r = 0; r < 3; r++) {
            if (ids[r] < 0) continue;
            double u = urand(), t = u < p_inf ? INFINITY : now + (u < 0.05 ? 0 : 3.0 * urand() / (double)n * 4.0);
            if (urand() < 0.01 && isfinite(t)) /* past the coming buckets: overflow, sorted out a year on */
                t = now + (1.0 + urand()) * (double)cal.nb * cal.w;
            int32_t p = urand() < 0.4 ? -1 : (int32_t)(urand() * n);
            if (p == ids[r]) p = -1;
            hdmd_queue_update(&cal, ids[r], t, p);
            hdmd_queue_update(&ref, ids[r], t, p);
            hdmd_queue_update(&def, ids[r], t, p);
        }
        if (step % 1009 == 0) {
            as_old_checkpoint(&cal);
            as_old_checkpoint(&def);
        }
    }
    if (!bad && defer && steps > 1000 && held < (size_t)steps / 4) {
        printf("check %s FAIL: a link was held back at only %zu of %d steps\n", name, held, steps);
        bad = 1;
    }
    if (!bad && clump > HDMD_QUEUE_RUN && !big) {
        printf("check %s FAIL: the current bucket never held more than %d entries\n", name, HDMD_QUEUE_RUN);
        bad = 1;
    }
    double run_mean = run_sum / steps;
    if (run_mean_out) *run_mean_out = run_mean;
    if (!bad)
        printf("check %s ok (%d events, %.2f in the current bucket on average, links held back at %zu)\n", name, steps,
               run_mean, held);
    hdmd_queue_free(&cal);
    hdmd_queue_free(&ref);
    hdmd_queue_free(&def);
    free(orig);
    return bad;
}

/* The peek of hdmd_queue_soon (queue.h): walkers 0 and 1 step once an
 * event with track (as the deep look-ahead's two did before it had four), and when the current bucket's run is down to
 * its top and walker 0 has walked the whole next bucket, the peek must name
 * that bucket's two earliest disks, earliest first (a hint the event logs
 * cannot check: a wrong one only costs speed).  The popped disk goes far
 * ahead, so no disk moves into a bucket behind a walker. */
static int peek(void)
{
    const size_t n = 2003;
    int32_t *orig = malloc(n * sizeof *orig);
    for (size_t k = 0; k < n; k++) orig[k] = (int32_t)k;
    hdmd_queue q;
    if (hdmd_queue_init(&q, n, HDMD_QUEUE_CALENDAR, orig)) {
        printf("check peek FAIL init\n");
        return 1;
    }
    hdmd_queue_set_per_bucket(&q, 32);
    for (size_t k = 0; k < n; k++) hdmd_queue_update(&q, (int32_t)k, urand(), -1);
    hdmd_queue_tune(&q, 0);
    int bad = 0, checked = 0;
    for (int step = 0; step < 100000 && !bad; step++) {
        hdmd_qentry top = hdmd_queue_top(&q);
        hdmd_queue_ahead(&q, 0, 1);
        hdmd_queue_ahead(&q, 1, 1);
        if (q.m == 1 && q.pf_bucket[0] == q.cur + 1 && q.pf[0] < 0) {
            int32_t want[2] = { -1, -1 }, got[3];
            double wt[2] = { INFINITY, INFINITY };
            for (int32_t id = q.head[(size_t)(q.cur + 1) & (q.nb - 1)]; id >= 0; id = q.nd[id].next) {
                double t = q.nd[id].t;
                if (t < wt[0]) {
                    want[1] = want[0], wt[1] = wt[0];
                    want[0] = id, wt[0] = t;
                } else if (t < wt[1]) {
                    want[1] = id, wt[1] = t;
                }
            }
            size_t c = hdmd_queue_soon(&q, got, 3, 1), plain = hdmd_queue_soon(&q, got + 2, 1, 0);
            size_t expect = (want[0] >= 0) + (want[1] >= 0);
            if (plain != 0 || c != expect || (c > 0 && got[0] != want[0]) || (c > 1 && got[1] != want[1])) {
                printf("check peek FAIL step %d: the peek gave %zu disks (%d, %d), the next bucket's earliest are %d, "
                       "%d\n",
                       step, c, c > 0 ? got[0] : -1, c > 1 ? got[1] : -1, want[0], want[1]);
                bad = 1;
            }
            checked++;
        }
        hdmd_queue_update(&q, top.id, top.t + 0.5 + urand(), -1);
    }
    if (!bad && checked < 100) {
        printf("check peek FAIL: only %d bucket ends checked\n", checked);
        bad = 1;
    }
    if (!bad) printf("check peek ok (%d bucket ends)\n", checked);
    hdmd_queue_free(&q);
    free(orig);
    return bad;
}

/* The deep look-ahead's walk (queue.h hdmd_queue_walk_half), stepped as
 * lookahead_deep steps it, half the walkers an event: by the time the
 * calendar makes a bucket current, its disks must have been reached (their
 * records asked for).  A walker's place goes with the calendar when it
 * advances (hdmd_queue_walk_shift): a walk that started over at each advance
 * would reach only the first ~16 disks of a bucket of ~32, and that is what
 * this check would see.  Popped disks go far ahead, past the walked
 * buckets, so that none joins a bucket behind its walker.  A hint the event
 * logs cannot check (a disk not reached only costs a miss), so it is
 * checked here. */
static int walk(void)
{
    const size_t n = 2003;
    int32_t *orig = malloc(n * sizeof *orig);
    int64_t *reached = malloc(n * sizeof *reached), *filed = malloc(n * sizeof *filed);
    for (size_t k = 0; k < n; k++) {
        orig[k] = (int32_t)k;
        reached[k] = -1;
        filed[k] = 0;
    }
    hdmd_queue q;
    if (hdmd_queue_init(&q, n, HDMD_QUEUE_CALENDAR, orig)) {
        printf("check walk FAIL init\n");
        return 1;
    }
    hdmd_queue_set_per_bucket(&q, 32);
    for (size_t k = 0; k < n; k++) hdmd_queue_update(&q, (int32_t)k, urand(), -1);
    hdmd_queue_tune(&q, 0);
    int64_t last_cur = q.cur, advances = 0, due = 0, missed = 0;
    for (int64_t step = 1; step <= 200000; step++) {
        hdmd_qentry top = hdmd_queue_top(&q);
        if (q.cur != last_cur) { /* a bucket became current: its disks are e[0 .. m-1] */
            if (++advances > 8)  /* the first buckets were due before a walk could reach them */
                for (size_t j = 0; j < q.m; j++) {
                    due++;
                    missed += reached[q.e[j].id] <= filed[q.e[j].id];
                }
            last_cur = q.cur;
        }
        int32_t ids[HDMD_QUEUE_WALKERS];
        const int c = hdmd_queue_walk_half(&q, ids);
        for (int j = 0; j < c; j++) reached[ids[j]] = step;
        hdmd_queue_update(&q, top.id, top.t + 0.5 + urand(), -1);
        filed[top.id] = step;
    }
    int bad = 0;
    if (advances < 1000 || due < 100000 || missed * 1000 > due) {
        printf("check walk FAIL: %" PRId64 " of %" PRId64 " disks of %" PRId64
               " buckets not reached before their bucket was due\n",
               missed, due, advances);
        bad = 1;
    } else
        printf("check walk ok (%" PRId64 " of %" PRId64 " disks of %" PRId64 " buckets not reached in time)\n", missed,
               due, advances);
    hdmd_queue_free(&q);
    free(orig);
    free(reached);
    free(filed);
    return bad;
}

/* hdmd_queue_broken names each kind of damage a checkpoint could carry
 * (dynamics/checkpoint.c asks it of every calendar it reads): a healthy
 * calendar, then one damage at a time, each undone after. */
static int damage(void)
{
    const size_t n = 1009;
    int32_t *orig = malloc(n * sizeof *orig);
    for (size_t k = 0; k < n; k++) orig[k] = (int32_t)k;
    hdmd_queue q;
    if (hdmd_queue_init(&q, n, HDMD_QUEUE_CALENDAR, orig)) return 1;
    for (size_t k = 0; k < n; k++) hdmd_queue_update(&q, (int32_t)k, k % 50 == 0 ? INFINITY : 10 * urand(), -1);
    hdmd_queue_tune(&q, 0);
    hdmd_queue_set_defer(&q, 2); /* and links held back */
    /* a calendar in mid-run: lists, overflow, a current bucket of two or
     * more, a link held back (stepped on until it has them all) */
    for (int step = 0; step < 3000 || (step < 100000 && (q.m < 2 || q.npend == 0)); step++) {
        hdmd_qentry a = hdmd_queue_top(&q);
        hdmd_queue_update(&q, a.id, a.t + (urand() < 0.05 ? 1000 : 10) * urand(), -1); /* some past the lists */
        (void)hdmd_queue_top(&q);
    }
    char why[256];
    int bad = 0;
    if (hdmd_queue_broken(&q, why, sizeof why)) {
        printf("check damage FAIL: a healthy calendar is called broken: %s\n", why);
        free(orig);
        return 1;
    }
    /* a disk in a list, and one in overflow with a finite time */
    int32_t inlist = -1, inover = -1;
    for (int32_t id = 0; id < (int32_t)n; id++) {
        if (inlist < 0 && q.nd[id].where == HDMD_QUEUE_IN_LIST) inlist = id;
        if (inover < 0 && q.nd[id].where == HDMD_QUEUE_IN_OVER && isfinite(q.nd[id].t)) inover = id;
    }
    if (inlist < 0 || inover < 0 || q.m < 2 || q.npend == 0) {
        printf("check damage FAIL: no list, overflow, current bucket or held-back link to damage (%d %d %zu %u)\n",
               inlist, inover, q.m, q.npend);
        free(orig);
        return 1;
    }
#define TRY(what, change, undo)                                                                                        \
    do {                                                                                                               \
        change;                                                                                                        \
        int broken = hdmd_queue_broken(&q, why, sizeof why);                                                           \
        undo;                                                                                                          \
        if (!broken) {                                                                                                 \
            printf("check damage FAIL: %s passes\n", what);                                                            \
            bad = 1;                                                                                                   \
        } else printf("check damage_%s ok (%s)\n", what, why);                                                         \
    } while (0)
    double w = q.w, iw = q.iw, t;
    int64_t cur = q.cur, ye = q.year_end;
    size_t nl = q.nlist, no = q.nover_finite;
    int32_t p;
    TRY("width", q.w = 2 * w, q.w = w);
    TRY("inverse_width", q.iw = 0.5 * iw, q.iw = iw);
    TRY("current_bucket_late", q.cur = cur + 3, q.cur = cur);
    TRY("current_bucket_early", q.cur = cur - 1, q.cur = cur);
    TRY("year_end", q.year_end = cur, q.year_end = ye);
    /* both moved by a multiple of nb near INT64_MIN: the slots stay, and
     * only differences that do not overflow see it (the review's forged
     * calendar: accepted with signed differences, events out of order) */
    const int64_t far = (INT64_MIN / (int64_t)q.nb) * (int64_t)q.nb;
    TRY("current_bucket_far", (q.cur = cur + far, q.year_end = ye + far), (q.cur = cur, q.year_end = ye));
    TRY("list_count", q.nlist = nl + 1, q.nlist = nl);
    TRY("overflow_count", q.nover_finite = no - 1, q.nover_finite = no);
    t = q.nd[inlist].t;
    TRY("list_event_moved", q.nd[inlist].t = t + 2 * w, q.nd[inlist].t = t);
    t = q.nd[inover].t;
    TRY("overflow_event_due", q.nd[inover].t = (double)(cur + 1) * w, q.nd[inover].t = t);
    t = q.e[0].t;
    TRY("current_entry_late", (q.e[0].t = t + 3 * w, q.nd[q.e[0].id].t = t + 3 * w),
        (q.e[0].t = t, q.nd[q.e[0].id].t = t));
    hdmd_qentry e0 = q.e[0], e1 = q.e[1];
    TRY("run_order", (q.e[0] = e1, q.e[1] = e0, q.nd[e1.id].prev = 0, q.nd[e0.id].prev = 1),
        (q.e[0] = e0, q.e[1] = e1, q.nd[e0.id].prev = 0, q.nd[e1.id].prev = 1));
    p = q.nd[inlist].partner;
    TRY("partner", q.nd[inlist].partner = (int32_t)n, q.nd[inlist].partner = p);
    int32_t nx = q.nd[inlist].next;
    TRY("list_link", q.nd[inlist].next = inlist, q.nd[inlist].next = nx);
    const int32_t held = q.pend[0];
    const uint32_t slot = q.pend_slot[0];
    const unsigned np = q.npend;
    TRY("held_slot", q.pend_slot[0] = (slot + 1) & (uint32_t)(q.nb - 1), q.pend_slot[0] = slot);
    TRY("held_where", q.nd[held].where = HDMD_QUEUE_IN_LIST, q.nd[held].where = HDMD_QUEUE_IN_PEND);
    TRY("held_twice", q.pend[0] = q.e[0].id, q.pend[0] = held);
    TRY("held_count", q.npend = q.defer + 1, q.npend = np);
    TRY("held_lost", q.npend = 0, q.npend = np);
#undef TRY
    if (!bad && hdmd_queue_broken(&q, why, sizeof why)) {
        printf("check damage FAIL: not undone: %s\n", why);
        bad = 1;
    }
    hdmd_queue_free(&q);
    /* beyond any calendar: the only event at t = 1e300 with a width of
     * order 1 puts cur at INT64_MAX (bucket_of), where cur + nb would
     * overflow; year_end saturates and the calendar is still whole */
    int32_t one = 0;
    if (hdmd_queue_init(&q, 1, HDMD_QUEUE_CALENDAR, &one)) return 1;
    hdmd_queue_update(&q, 0, 1.0, -1);
    hdmd_queue_tune(&q, 0);
    hdmd_queue_update(&q, 0, 1e300, -1);
    hdmd_qentry top = hdmd_queue_top(&q);
    if (top.t != 1e300 || hdmd_queue_broken(&q, why, sizeof why)) {
        printf("check damage FAIL: an event beyond any calendar (top t = %g, cur %lld): %s\n", top.t, (long long)q.cur,
               top.t != 1e300 ? "wrong top" : why);
        bad = 1;
    } else
        printf("check damage_beyond_any_calendar ok (cur %lld, sorted out to %lld)\n", (long long)q.cur,
               (long long)q.year_end);
    hdmd_queue_free(&q);
    free(orig);
    return bad;
}

int main(void)
{
    int bad = 0;
    double four = 0, wide = 0;
    bad |= scenario("few_per_bucket", 2003, 200000, 0, 0.0, 1, 0, 1, &four);
    bad |= scenario("wide_per_bucket", 2003, 200000, 0, 0.0, 1, 32, 2, &wide);
    /* the knob must reach the bucket: eight times the events a bucket, at
     * least twice the entries in the current one on average */
    if (!(wide > 2 * four)) {
        printf("check wider_buckets FAIL: %.2f entries in the current bucket with 32 events a bucket, %.2f with 4\n",
               wide, four);
        bad = 1;
    } else printf("check wider_buckets ok (%.2f entries against %.2f)\n", wide, four);
    bad |= scenario("clumps_past_the_run", 2003, 200000, 200, 0.0, 1, 0, 3, NULL);
    bad |= scenario("wide_and_clumps", 2003, 200000, 200, 0.0, 1, 32, HDMD_QUEUE_PEND, NULL);
    bad |= scenario("infinities", 509, 100000, 40, 0.05, 1, 0, HDMD_QUEUE_PEND, NULL);
    bad |= scenario("tiny", 3, 20000, 2, 0.1, 1, 0, 1, NULL);
    bad |= scenario("small", 61, 100000, 0, 0.0, 1, 0, 2, NULL); /* checked at every step */
    bad |= scenario("never_tuned", 2003, 200000, 0, 0.0, 0, 0, 2, NULL);
    bad |= peek();
    bad |= walk();
    bad |= damage();
    return bad;
}
