/* queue/heap.c -- binary min-heap with positions (invariants: queue.h). */
#include <math.h>
#include <stdlib.h>

#include "queue/queue.h"

int hdmd_queue_init(hdmd_queue *q, size_t n)
{
    q->n = n;
    q->e = malloc((n + 1) * sizeof *q->e);
    q->pos = malloc((n ? n : 1) * sizeof *q->pos);
    if (!q->e || !q->pos) { hdmd_queue_free(q); return -1; }
    for (size_t k = 0; k < n; k++) {
        q->e[k + 1].t = (hdmd_real)INFINITY;
        q->e[k + 1].key = (uint64_t)k;
        q->e[k + 1].id = (int32_t)k;
        q->pos[k] = (int32_t)(k + 1);
    }
    return 0;
}

void hdmd_queue_free(hdmd_queue *q)
{
    free(q->e); free(q->pos);
    q->e = NULL; q->pos = NULL;
}

void hdmd_queue_update(hdmd_queue *q, int32_t id, hdmd_real t, uint64_t key)
{
    size_t k = (size_t)q->pos[id];
    hdmd_qentry x = { t, key, id };
    hdmd_qentry *e = q->e;
    /* sift up */
    while (k > 1 && hdmd_qless(&x, &e[k >> 1])) {
        e[k] = e[k >> 1];
        q->pos[e[k].id] = (int32_t)k;
        k >>= 1;
    }
    /* sift down */
    for (;;) {
        size_t c = k << 1;
        if (c > q->n) break;
        if (c < q->n && hdmd_qless(&e[c + 1], &e[c])) c++;
        if (!hdmd_qless(&e[c], &x)) break;
        e[k] = e[c];
        q->pos[e[k].id] = (int32_t)k;
        k = c;
    }
    e[k] = x;
    q->pos[id] = (int32_t)k;
}
