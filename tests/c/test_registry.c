/* tests/c/test_registry.c -- the cell registry (registry/registry.h) against a
 * plain model: random registrations, removals and moves of small disks and of
 * large disks' host nodes on a small grid, crowded enough that cells hold
 * three and more disks and hosts meet inline pairs.  After every operation
 * every cell is read back and compared with the model, and the invariants of
 * registry.h are checked:
 *
 *   contents      the disks a cell holds (first, the second inline disk, the
 *                 list's owners) are the model's, each once; and the encoding:
 *                 a second inline disk only behind a first one (and then no
 *                 list), every list node's cell and prev link right
 *   settled       a small disk is in a list only when the cell's first slot is
 *                 taken and the cell holds a host or three small disks or more
 *   hosts         every host node's cell is the model's (-1 when unlinked)
 *   free_list     the free nodes are in no list (cell -1), and the free list
 *                 ends (no cycle)
 *   nodes_reused  the node array stays bounded (freed nodes are taken again);
 *                 it starts past its first capacity and grows during the run,
 *                 so that a pointer held across its realloc would show
 *   oom_keeps_cell  out of memory (no node to be had) when a third small disk
 *                 comes to a cell of two inline, or a host does: -1, and the
 *                 cell as it was
 *
 * Linked against engine/build/double/libhdmd.a; reaches into registry.h.
 * Prints `check NAME ok|FAIL detail` lines (tests/test_engine_registry.py). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "registry/registry.h"

enum { NCX = 4, NCY = 3, NC = NCX * NCY, NSMALL = 40, NLARGE = 3, HOSTS = 4, STEPS = 200000 };
/* a block never linked, taken first: the nodes of the run start at 100, past
 * the registry's first capacity (64), and grow past 128 during it */
enum { PAD_NODES = 100 };

static uint64_t rng = 88172645463325252ull;
static uint32_t urand(uint32_t n)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (uint32_t)((rng >> 11) % n);
}

static int32_t small_at[NSMALL];       /* the model: cell of small disk i, -1 none */
static int32_t host_at[NLARGE][HOSTS]; /* cell of host node h of large disk d, -1 none */
static int32_t first_node[NLARGE];

static int fails;
static char why[256];

#define BAD(...)                                                                                                       \
    do {                                                                                                               \
        snprintf(why, sizeof why, __VA_ARGS__);                                                                        \
        return 0;                                                                                                      \
    } while (0)

/* One cell against the model; the reason in `why` when it fails. */
static int cell_ok(const hdmd_registry *r, int32_t c, int *settled)
{
    int seen_small[NSMALL] = { 0 }, seen_large[NLARGE] = { 0 };
    int nsmall = 0, nhost = 0, small_in_list = 0;
    const hdmd_cell *cl = &r->cell[c];
    if (cl->first < -1 || cl->first >= NSMALL) BAD("cell %d: first %d", c, cl->first);
    if (cl->more <= -2 && cl->first < 0) BAD("cell %d: a second disk %d without a first", c, hdmd_cell_second(cl));
    if (cl->first >= 0) seen_small[cl->first]++, nsmall++;
    if (hdmd_cell_second(cl) >= 0) {
        if (hdmd_cell_second(cl) >= NSMALL) BAD("cell %d: second %d", c, hdmd_cell_second(cl));
        seen_small[hdmd_cell_second(cl)]++, nsmall++;
    }
    int32_t prev = -1, steps = 0;
    for (int32_t k = cl->more; k >= 0; k = r->node[k].next) {
        if (++steps > 1000) BAD("cell %d: a cycle in its list", c);
        if (r->node[k].cell != c) BAD("cell %d: node %d says cell %d", c, k, r->node[k].cell);
        if (r->node[k].prev != prev) BAD("cell %d: node %d's prev %d, not %d", c, k, r->node[k].prev, prev);
        int32_t o = r->node[k].owner;
        if (o >= 0) seen_small[o]++, nsmall++, small_in_list++;
        else seen_large[~o]++, nhost++;
        prev = k;
    }
    for (int32_t i = 0; i < NSMALL; i++)
        if (seen_small[i] != (small_at[i] == c)) BAD("cell %d: small disk %d held %d times", c, i, seen_small[i]);
    for (int d = 0; d < NLARGE; d++) {
        int want = 0;
        for (int h = 0; h < HOSTS; h++) want += host_at[d][h] == c;
        if (seen_large[d] != want) BAD("cell %d: large disk %d %d hosts, not %d", c, d, seen_large[d], want);
    }
    if (small_in_list && !(cl->first >= 0 && (nhost > 0 || nsmall >= 3))) *settled = 0;
    return 1;
}

/* Every host node where the model has it; the free list's nodes in no list. */
static int nodes_ok(const hdmd_registry *r, int *hosts, int *freelist)
{
    for (int d = 0; d < NLARGE; d++)
        for (int h = 0; h < HOSTS; h++)
            if (r->node[first_node[d] + h].cell != host_at[d][h]) {
                *hosts = 0;
                BAD("host %d of large disk %d in cell %d, not %d", h, d, r->node[first_node[d] + h].cell,
                    host_at[d][h]);
            }
    size_t steps = 0;
    for (int32_t k = r->free1; k >= 0; k = r->node[k].next) {
        if (++steps > r->nnode) {
            *freelist = 0;
            BAD("the free list has a cycle");
        }
        if (r->node[k].cell != -1) {
            *freelist = 0;
            BAD("free node %d says cell %d", k, r->node[k].cell);
        }
    }
    return 1;
}

/* Out of memory on purpose: a node count at the limit, so that
 * hdmd_registry_block refuses without allocating, and one free node or none.
 * A third small disk for a cell of two inline (the free node taken by the
 * second disk's spill, none left for the third), and a host for such a cell
 * (no free node), must fail with the cell as it was. */
static int oom_keeps_cell(void)
{
    hdmd_registry r;
    if (hdmd_registry_init(&r, 2, 2, 8, 0)) return 0;
    int32_t host = hdmd_registry_block(&r, 1, ~7), spare = hdmd_registry_block(&r, 1, 0);
    int ok = host >= 0 && spare >= 0 && !hdmd_registry_add_small(&r, 0, 1) && !hdmd_registry_add_small(&r, 1, 1);
    r.free1 = spare; /* the free list: that one node */
    r.node[spare].next = -1;
    size_t nnode = r.nnode;
    r.nnode = (size_t)INT32_MAX;
    ok = ok && hdmd_registry_add_small(&r, 2, 1) == -1;
    ok = ok && r.cell[1].first == 0 && hdmd_cell_second(&r.cell[1]) == 1;
    int32_t free1 = r.free1;
    r.free1 = -1; /* no free node */
    ok = ok && hdmd_registry_link_host(&r, host, 1) == -1;
    ok = ok && r.cell[1].first == 0 && hdmd_cell_second(&r.cell[1]) == 1 && r.node[host].cell == -1;
    r.free1 = free1;
    r.nnode = nnode;
    /* with memory again, both go to the list */
    ok = ok && !hdmd_registry_add_small(&r, 2, 1) && !hdmd_registry_link_host(&r, host, 1);
    int n = 0;
    for (int32_t k = r.cell[1].more; k >= 0; k = r.node[k].next) n++;
    ok = ok && r.cell[1].first >= 0 && n == 3; /* two small disks and the host */
    hdmd_registry_free(&r);
    return ok;
}

int main(void)
{
    hdmd_registry r;
    if (hdmd_registry_init(&r, NCX, NCY, NSMALL + NLARGE, 0)) {
        printf("check init FAIL out of memory\n");
        return 1;
    }
    for (int i = 0; i < NSMALL; i++) small_at[i] = -1;
    if (hdmd_registry_block(&r, PAD_NODES, ~(int32_t)(NSMALL + NLARGE)) < 0) {
        printf("check init FAIL out of memory\n");
        return 1;
    }
    size_t cap0 = r.cap;
    for (int d = 0; d < NLARGE; d++) {
        first_node[d] = hdmd_registry_block(&r, HOSTS, ~(int32_t)(NSMALL + d));
        for (int h = 0; h < HOSTS; h++) host_at[d][h] = -1;
    }
    /* owners of host nodes are ~(disk index); the model indexes large disks from 0 */
    for (int d = 0; d < NLARGE; d++)
        for (int h = 0; h < HOSTS; h++) r.node[first_node[d] + h].owner = ~(int32_t)d;
    int contents = 1, settled = 1, oom = 0, hosts = 1, freelist = 1;
    size_t most_nodes = 0;
    char first_why[320] = "";
    for (int step = 0; step < STEPS && contents; step++) {
        uint32_t op = urand(10);
        if (op < 6) { /* a small disk: register, remove or move */
            int32_t i = (int32_t)urand(NSMALL), c = (int32_t)urand(NC);
            if (small_at[i] >= 0) hdmd_registry_del_small(&r, i, small_at[i]);
            if (op < 4 || small_at[i] < 0) {
                if (hdmd_registry_add_small(&r, i, c)) oom = 1;
                small_at[i] = c;
            } else {
                small_at[i] = -1;
            }
        } else { /* a host node: move it or take it out */
            int d = (int)urand(NLARGE), h = (int)urand(HOSTS);
            int32_t k = first_node[d] + h, c = (int32_t)urand(NC);
            hdmd_registry_unlink_host(&r, k);
            if (op < 9) {
                if (hdmd_registry_link_host(&r, k, c)) oom = 1;
                host_at[d][h] = c;
            } else {
                host_at[d][h] = -1;
            }
        }
        if ((hosts && freelist) && !nodes_ok(&r, &hosts, &freelist))
            snprintf(first_why, sizeof first_why, "step %d: %s", step, why);
        for (int32_t c = 0; c < NC && contents; c++) {
            int st = 1;
            if (!cell_ok(&r, c, &st)) {
                contents = 0;
                snprintf(first_why, sizeof first_why, "step %d: %s", step, why);
            }
            if (!st && settled) {
                settled = 0;
                snprintf(first_why, sizeof first_why, "step %d: cell %d has a small disk in a list it need not", step,
                         c);
            }
        }
        if (r.nnode > most_nodes) most_nodes = r.nnode;
    }
    printf("check contents %s %s\n", contents && !oom ? "ok" : "FAIL", contents ? "" : first_why);
    printf("check settled %s %s\n", settled ? "ok" : "FAIL", settled ? "" : first_why);
    printf("check hosts %s %s\n", hosts ? "ok" : "FAIL", hosts ? "" : first_why);
    printf("check free_list %s %s\n", freelist ? "ok" : "FAIL", freelist ? "" : first_why);
    /* the padding and host blocks plus at most one node a small disk; grown during the run */
    int reused = most_nodes <= (size_t)(PAD_NODES + NLARGE * HOSTS + NSMALL) && r.cap > cap0;
    printf("check nodes_reused %s %zu nodes at most, capacity %zu -> %zu\n", reused ? "ok" : "FAIL", most_nodes, cap0,
           r.cap);
    int oomk = oom_keeps_cell();
    printf("check oom_keeps_cell %s\n", oomk ? "ok" : "FAIL");
    hdmd_registry_free(&r);
    fails = !(contents && !oom && settled && hosts && freelist && reused && oomk);
    return fails;
}
