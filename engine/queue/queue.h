/* queue/queue.h -- the event calendar: a binary min-heap with one entry per
 * disk (internal).
 *
 * Each disk holds exactly one entry: its earliest pending event (a collision
 * or a cell crossing), which may be stale (a collision whose partner has
 * moved on since it was predicted).  A stale entry is a lower bound of the
 * disk's true next event, so popping it early is safe: the disk is simply
 * re-predicted.  This is the "one event per particle with lazy invalidation"
 * calendar of Rapaport / Marin et al., chosen over per-pair event lists
 * (Smallenburg's mdSingle.c) because it needs O(N) memory and no deletions.
 *
 * Invariants: e[1..n] is a heap ordered by (t, key); pos[id] is the index of
 * disk id's entry in e.  Keys make the order total and independent of the
 * method: a collision of i < j has key ((i + 1) << 32) | j, a crossing of i
 * has key i, so equal-time events come out in the same order in every method.
 */
#ifndef HDMD_QUEUE_H
#define HDMD_QUEUE_H
#include <stddef.h>
#include <stdint.h>
#include "hdmd.h"

typedef struct hdmd_qentry {
    hdmd_real t;
    uint64_t key;
    int32_t id;
} hdmd_qentry;

typedef struct hdmd_queue {
    size_t n;
    hdmd_qentry *e;   /* 1-based */
    int32_t *pos;
} hdmd_queue;

int hdmd_queue_init(hdmd_queue *q, size_t n);
void hdmd_queue_free(hdmd_queue *q);
void hdmd_queue_update(hdmd_queue *q, int32_t id, hdmd_real t, uint64_t key);

static inline int hdmd_qless(const hdmd_qentry *a, const hdmd_qentry *b)
{
    return a->t < b->t || (a->t == b->t && a->key < b->key);
}
#endif
