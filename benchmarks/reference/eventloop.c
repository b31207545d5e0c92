/* benchmarks/reference/eventloop.c -- the memory touches of the engine's
 * event alone, for the floor argument of docs/ENGINE.md ("Where the floors
 * are"; the seventh pass of docs/PERFORMANCE-LOG.md).
 *
 * Not part of the engine.  benchmarks/floor.py compiles it (the reference
 * flags of hdmdpy.bench) and runs it.  It lays out n disks as the engine does
 * at row 1's density (a 64-byte body and a 64-byte record a disk, numbered in
 * the order of their cells; a 12-byte cell of two slots and a list head per
 * unit of area; a 24-byte calendar node a disk and a list head a bucket, the
 * disks in doubly linked bucket lists) and runs a stream of events, each at a
 * disk drawn at random (events come in time order, which is random in
 * space): read the disk's body and record, read its 3x3 block of cells,
 * predict a collision with each disk registered there (the engine's
 * arithmetic), write the record, and move the disk's calendar node to a
 * random bucket (unlink: its neighbours' nodes; link: the head and the old
 * first node).  There is no real dynamics: it measures what the memory costs.
 *
 * Two modes:
 *   chain      no software prefetch: every miss waits in turn, as in an event
 *              loop that knows nothing ahead;
 *   pipeline   the ideal in-order look-ahead, fed by the known stream: the
 *              records of the event R ahead, the cells and calendar
 *              neighbours of the event C ahead, the bodies in the cells of the
 *              event B ahead (R, C, B = 4, 2, 1 unless given), each stage
 *              reading only what the stage before asked for.
 * The engine's calendar knows the next events only partly (queue.h
 * hdmd_queue_soon), so its pipeline sits between the two.  Why the depths
 * matter: a stage reads what the stage before asked for (C - B events ago for
 * the cells, B events ago for the bodies), so with a gap of one event an
 * event cannot take less than one memory latency; deeper stages let the
 * misses of several events overlap, up to what the core can keep in flight.
 * The engine names the next event and the one after with some certainty (the
 * deep look-ahead's 96 % and 93 % at 2e6), the events beyond less and less.
 *
 * usage: eventloop N chain|pipeline EVENTS [R C B]
 *   prints one JSON line: n, mode, events, the depths, cpu_seconds (this
 *   process's CPU time of the timed loop), ns_per_event, checksum (so nothing
 *   is optimised away).  The arrays are 2 MB aligned and madvise'd for transparent huge
 *   pages, as the engine's big arrays are (memory/bigalloc.c).
 */
#define _DEFAULT_SOURCE 1
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "refutil.h"

typedef struct {
    double x, y, vx, vy, t, r, ivx, ivy;
} body;
typedef struct {
    double ct, xt, rt, m;
    int32_t cj;
    uint32_t ccnt, cnt;
    int32_t geom, cx, cy;
    int16_t kx, ky;
    uint8_t xd;
} disk;
typedef struct {
    int32_t slot[2];
    int32_t list;
} cell;
typedef struct {
    double t;
    int32_t partner, next, prev;
    uint8_t where;
} qnode;

static void *big(size_t len)
{
    size_t A = 2 << 20;
    len = (len + A - 1) / A * A;
    void *p = NULL;
    if (posix_memalign(&p, A, len)) exit(1);
    madvise(p, len, MADV_HUGEPAGE);
    memset(p, 0, len);
    return p;
}

static size_t N, W, NC, NB;
static body *b;
static disk *d;
static cell *cl;
static qnode *nd;
static int32_t *head;
static int32_t *ev, *hb;

static inline void unlink_(int32_t id)
{
    int32_t p = nd[id].prev, nx = nd[id].next;
    if (p >= 0) nd[p].next = nx;
    else head[-1 - p] = nx;
    if (nx >= 0) nd[nx].prev = p;
}
static inline void link_(int32_t id, size_t s)
{
    int32_t h = head[s];
    nd[id].next = h;
    nd[id].prev = -1 - (int32_t)s;
    if (h >= 0) nd[h].prev = id;
    head[s] = id;
}
static inline double predict(const body *p, const body *q)
{
    double tr = p->t > q->t ? p->t : q->t;
    double dx = (q->x + q->vx * (tr - q->t)) - (p->x + p->vx * (tr - p->t));
    double dy = (q->y + q->vy * (tr - q->t)) - (p->y + p->vy * (tr - p->t));
    double dvx = q->vx - p->vx, dvy = q->vy - p->vy;
    double bb = dx * dvx + dy * dvy;
    if (bb >= 0) return INFINITY;
    double v2 = dvx * dvx + dvy * dvy, s = p->r + q->r;
    double disc = bb * bb - v2 * (dx * dx + dy * dy - s * s);
    if (disc < 0) return INFINITY;
    return tr + (dx * dx + dy * dy - s * s) / (-bb + sqrt(disc));
}

static inline size_t cellof(int32_t cx, int32_t cy) { return (size_t)cy * W + (size_t)cx; }

int main(int argc, char **argv)
{
    if ((argc != 4 && argc != 7) || (strcmp(argv[2], "chain") && strcmp(argv[2], "pipeline"))) {
        fprintf(stderr, "usage: eventloop N chain|pipeline EVENTS [R C B]\n");
        return 2;
    }
    char *end;
    double nn = strtod(argv[1], &end);
    if (*end || !(nn >= 16) || nn > 1e9 || nn != floor(nn)) {
        fprintf(stderr, "eventloop: N = %s: give a whole number of disks, 16 .. 1e9\n", argv[1]);
        return 2;
    }
    long E = strtol(argv[3], &end, 10);
    if (*end || E <= 0) {
        fprintf(stderr, "eventloop: EVENTS = %s: give a positive count\n", argv[3]);
        return 2;
    }
    N = (size_t)nn;
    const int mode = strcmp(argv[2], "pipeline") ? 0 : 2; /* 2: all three stages */
    int R = 4, C = 2, B = 1;                              /* records, cells, bodies: events ahead */
    if (argc == 7) {
        long v[3];
        for (int k = 0; k < 3; k++) {
            v[k] = strtol(argv[4 + k], &end, 10);
            if (*end || v[k] < 1 || v[k] > 60) {
                fprintf(stderr, "eventloop: %s = %s: give a depth of 1 .. 60 events\n", k ? k > 1 ? "B" : "C" : "R",
                        argv[4 + k]);
                return 2;
            }
        }
        if (!(v[0] > v[1] && v[1] > v[2])) {
            fprintf(stderr, "eventloop: depths R C B = %ld %ld %ld: give R > C > B (each stage reads the one before)\n",
                    v[0], v[1], v[2]);
            return 2;
        }
        R = (int)v[0], C = (int)v[1], B = (int)v[2];
    }
    double rho = 10000.0 / 48400.0;
    W = (size_t)floor(sqrt(N / rho));
    NC = W * W;
    NB = 16;
    while (NB < N) NB <<= 1;
    b = big(N * sizeof *b);
    d = big(N * sizeof *d);
    cl = big(NC * sizeof *cl);
    nd = big(N * sizeof *nd);
    head = big(NB * sizeof *head);
    for (size_t c = 0; c < NC; c++) cl[c].slot[0] = cl[c].slot[1] = cl[c].list = -1;
    /* disks in cell order: random cells, sorted */
    size_t *cs = malloc(N * sizeof *cs);
    for (size_t i = 0; i < N; i++) cs[i] = ref_next() % NC;
    /* counting sort */
    size_t *cnt = calloc(NC + 1, sizeof *cnt);
    for (size_t i = 0; i < N; i++) cnt[cs[i] + 1]++;
    for (size_t c = 0; c < NC; c++) cnt[c + 1] += cnt[c];
    size_t k = 0;
    for (size_t c = 0; c < NC; c++)
        for (size_t q = cnt[c]; q < cnt[c + 1]; q++, k++) {
            d[k].cx = (int32_t)(c % W);
            d[k].cy = (int32_t)(c / W);
            b[k].x = d[k].cx + 0.5;
            b[k].y = d[k].cy + 0.5;
            b[k].r = 0.495;
            double a = (ref_next() >> 11) * 0x1p-53 * 6.283;
            b[k].vx = cos(a);
            b[k].vy = sin(a);
            b[k].t = 0;
            if (cl[c].slot[0] < 0) cl[c].slot[0] = (int32_t)k;
            else if (cl[c].slot[1] < 0) cl[c].slot[1] = (int32_t)k;
        }
    for (size_t s = 0; s < NB; s++) head[s] = -1;
    for (size_t i = 0; i < N; i++) link_((int32_t)i, ref_next() & (NB - 1));
    ev = malloc((size_t)(E + 64) * sizeof *ev);
    hb = malloc((size_t)(E + 64) * sizeof *hb);
    for (long e = 0; e < E + 64; e++) {
        ev[e] = (int32_t)(ref_next() % N);
        hb[e] = (int32_t)(ref_next() & (NB - 1));
    }
    double t0 = ref_cpu_now(), acc = 0;
    for (long e = 0; e < E; e++) {
        if (mode) {
            int32_t a8 = ev[e + R];
            __builtin_prefetch(&b[a8], 1);
            __builtin_prefetch(&d[a8], 1);
            __builtin_prefetch(&nd[a8], 1);
            int32_t a4 = ev[e + C];
            const disk *dn = &d[a4];
            size_t c = cellof(dn->cx, dn->cy);
            __builtin_prefetch(&cl[c > 0 ? c - 1 : 0]);
            if (c + W - 1 < NC) __builtin_prefetch(&cl[c + W - 1]);
            if (c >= W + 1) __builtin_prefetch(&cl[c - W - 1]);
            int32_t p = nd[a4].prev, nx = nd[a4].next;
            if (p >= 0) __builtin_prefetch(&nd[p], 1);
            if (nx >= 0) __builtin_prefetch(&nd[nx], 1);
            __builtin_prefetch(&head[hb[e + C]], 1);
            if (mode > 1) {
                int32_t a2 = ev[e + B];
                int32_t cx = d[a2].cx, cy = d[a2].cy;
                for (int dy = -1; dy <= 1; dy++)
                    for (int dx = -1; dx <= 1; dx++) {
                        int32_t x = cx + dx, y = cy + dy;
                        if (x < 0 || y < 0 || x >= (int32_t)W || y >= (int32_t)W) continue;
                        const cell *cc = &cl[cellof(x, y)];
                        if (cc->slot[0] >= 0) __builtin_prefetch(&b[cc->slot[0]]);
                        if (cc->slot[1] >= 0) __builtin_prefetch(&b[cc->slot[1]]);
                    }
            }
        }
        int32_t i = ev[e];
        body bi = b[i];
        disk *di = &d[i];
        double best = INFINITY;
        int32_t bj = -1;
        int32_t cx = di->cx, cy = di->cy;
        for (int dy = -1; dy <= 1; dy++) {
            int32_t y = cy + dy;
            y = y < 0 ? (int32_t)W - 1 : y == (int32_t)W ? 0 : y;
            for (int dx = -1; dx <= 1; dx++) {
                int32_t x = cx + dx;
                x = x < 0 ? (int32_t)W - 1 : x == (int32_t)W ? 0 : x;
                const cell *cc = &cl[cellof(x, y)];
                for (int s = 0; s < 2; s++) {
                    int32_t j = cc->slot[s];
                    if (j < 0) break;
                    if (j == i) continue;
                    double t = predict(&bi, &b[j]);
                    if (t < best) {
                        best = t;
                        bj = j;
                    }
                }
            }
        }
        di->ct = best;
        di->cj = bj;
        di->cnt++;
        b[i].t += 1e-9;
        acc += best < INFINITY ? best : 0;
        unlink_(i);
        link_(i, (size_t)hb[e]);
    }
    double t1 = ref_cpu_now();
    printf("{\"n\": %zu, \"mode\": \"%s\", \"events\": %ld, \"depths\": [%d, %d, %d], \"cpu_seconds\": %.6f, "
           "\"ns_per_event\": %.3f, \"checksum\": %.17g}\n",
           N, argv[2], E, R, C, B, t1 - t0, 1e9 * (t1 - t0) / (double)E, acc);
    return 0;
}
