/* registry/registry.h -- who is registered in which cell (internal).
 *
 * A cell is 8 bytes: an inline slot for a small disk and a word `more` that
 * holds either a second small disk inline or the head of a linked list of
 * nodes.  At Table 1 densities a cell holds 0.2 small disks on average (row
 * 1 at s = 1; 0.8 for row 5 at its best s = 0.5, where one cell in five holds
 * two), so the two inline disks almost always suffice (P(more than 2) = 0.1 %
 * at 0.2, 5 % at 0.8), a scan reads one cache line per eight cells and
 * follows no pointer.  Host registrations of large disks go to the list,
 * and so do all small disks of a cell but its first when it holds three or
 * more, or two and a host (tests/c/test_registry.c checks all of this
 * against a model).
 *
 * Why not three words (two slots and a list head, the layout before): the
 * cell array is the largest thing a small system reads at random (58 of row
 * 1's ~230 bytes a disk at 12 bytes a cell).  One slot and a list (8 bytes)
 * ran row 1 x1.05-x1.13 but cost row 5 its inline pairs (x0.90-x0.93); this
 * layout keeps them (docs/PERFORMANCE-LOG.md, eighth and ninth passes).
 *
 * `more` encodes three cases in one word:
 *     more == -1   nothing more;
 *     more >= 0    the head of the cell's list (a node index);
 *     more <= -2   a second small disk, -2 - more (hdmd_cell_second).
 * So a list walk `for (k = cl->more; k >= 0; ...)` is right in every case,
 * and hdmd_cell_second() is >= 0 exactly when there is a second inline disk.
 *
 * Invariants (kept by registry.c and the inline functions below):
 *   - first is a small disk or -1; more <= -2 only when first >= 0 (filled
 *     from the front, no holes), and then the cell has no list;
 *   - settled: a small disk is in a list only when the cell's first slot is
 *     taken and the cell holds a host or three small disks or more (after a
 *     removal, hdmd_registry_settle brings disks from the list inline; without
 *     it the lists grew with every large disk that passed: row 4 x0.88);
 *   - list nodes form a doubly linked list from cell.more (when >= 0); node
 *     k is in the list of cell node[k].cell, or in none when node[k].cell < 0
 *     (free nodes, and host nodes not linked, have cell -1);
 *   - nodes are host registrations of large disks (one block per large disk)
 *     or single nodes of small disks that do not fit inline (taken from and
 *     returned to a free list, so no memory is spent on small disks that fit,
 *     which is nearly all of them);
 *   - node[k].owner is the small disk registered by node k, or ~d (negative)
 *     for a host of large disk d, so a scan tells the two apart for free; a
 *     small disk has at most one node, so (cell, owner) finds it;
 *   - disk and node indices are below INT32_MAX, so -2 - x never overflows.
 * The order within a cell carries no meaning: the event loop breaks ties by
 * (time, ids), never by scan order.
 *
 * Crowded mode (crowd != NULL): the standard method with cells much larger
 * than the disks (row 2: 16 cells of ~625 disks) keeps each cell's disks in
 * one array instead, because following a list of 600 nodes is a chain of
 * dependent loads that no kernel can hide, while an array of indices hands
 * the kernel independent loads.  Invariants: crowd[c].m[0 .. n-1] are the
 * (small) disks registered in cell c, each once, and at[i] is i's position
 * there; cap >= n + HDMD_CROWD_PAD once the cell has held a disk (one that
 * never has: m == NULL, cap == 0, and a scan of it writes nothing), and the
 * entries past n are scratch: a
 * scan writes its own padding there for the kernel's read-ahead (the
 * slots and lists are then unused; large disks do not exist in the
 * standard method).
 */
#ifndef HDMD_REGISTRY_H
#define HDMD_REGISTRY_H
#include <stdint.h>
#include <stddef.h>

#define HDMD_CELL_INLINE 2 /* at most this many small disks inline in a cell */
#define HDMD_CROWD_PAD 8   /* >= the kernels' read-ahead (dynamics/kernel.h) */

typedef struct hdmd_cell {
    int32_t first; /* a small disk, or -1                                */
    int32_t more;  /* -1 nothing; >= 0 list head; <= -2 a second disk   */
} hdmd_cell;

/* The cell's second inline small disk, or a negative number when it has
 * none (-1 when more is -1, below -1 when more heads a list). */
static inline int32_t hdmd_cell_second(const hdmd_cell *c) { return -2 - c->more; }

typedef struct hdmd_node {
    int32_t next, prev, owner, cell;
} hdmd_node;

typedef struct hdmd_crowd {
    int32_t *m;
    int32_t n, cap;
} hdmd_crowd;

typedef struct hdmd_registry {
    int32_t ncx, ncy;
    hdmd_cell *cell;
    hdmd_crowd *crowd; /* crowded mode, else NULL            */
    int32_t *at;       /* crowded mode: position in its cell */
    hdmd_node *node;
    size_t nnode, cap;
    int32_t free1; /* free single nodes, linked by next */
} hdmd_registry;

/* crowded != 0: crowded mode for n disks (see above). */
int hdmd_registry_init(hdmd_registry *r, int32_t ncx, int32_t ncy, size_t n, int crowded);
/* Crowded mode: append i to cell c (-1 when out of memory) / remove it. */
int hdmd_registry_crowd_add(hdmd_registry *r, int32_t i, int32_t c);
static inline void hdmd_registry_crowd_del(hdmd_registry *r, int32_t i, int32_t c)
{
    hdmd_crowd *cr = &r->crowd[c];
    int32_t k = r->at[i], last = cr->m[--cr->n];
    cr->m[k] = last;
    r->at[last] = k;
}
/* Free the cells, the nodes and the crowded arrays (r may be partly made). */
void hdmd_registry_free(hdmd_registry *r);
/* Reserve k consecutive nodes (a large disk's hosts; k = 1: a small disk's
 * node where its cell is full) owned by owner; returns the first, or -1. */
int32_t hdmd_registry_block(hdmd_registry *r, size_t k, int32_t owner);

/* Link node k, which is in no list, at the head of cell c's list (linking
 * a linked node would corrupt both lists).  The cell must not hold a second
 * disk inline (callers: hdmd_registry_link_host, registry.c). */
static inline void hdmd_registry_link(hdmd_registry *r, int32_t k, int32_t c)
{
    hdmd_node *nd = &r->node[k];
    int32_t h = r->cell[c].more;
    nd->cell = c;
    nd->prev = -1;
    nd->next = h;
    if (h >= 0) r->node[h].prev = k;
    r->cell[c].more = k;
}

/* Unlink node k from its cell's list (nothing when it is in none). */
static inline void hdmd_registry_unlink(hdmd_registry *r, int32_t k)
{
    hdmd_node *nd = &r->node[k];
    if (nd->cell < 0) return;
    if (nd->prev >= 0) r->node[nd->prev].next = nd->next;
    else r->cell[nd->cell].more = nd->next;
    if (nd->next >= 0) r->node[nd->next].prev = nd->prev;
    nd->cell = -1;
    nd->next = nd->prev = -1;
}

/* Cold paths (registry.c): register small disk i in cell c's list, moving a
 * second inline disk there first; move cell c's second inline disk to its
 * list.  Both return -1 when out of memory with the cell as it was (i then
 * unregistered by add_listed). */
int hdmd_registry_add_listed(hdmd_registry *r, int32_t i, int32_t c);
int hdmd_registry_spill(hdmd_registry *r, int32_t c);
/* Cold path (registry.c), after a deletion from a cell that has a list:
 * bring small disks from the list inline where they now fit, so that the
 * lists stay as short as the cells' contents allow. */
void hdmd_registry_settle(hdmd_registry *r, int32_t c);

/* Unlink host node k (of a large disk) from its cell, settling the cell. */
static inline void hdmd_registry_unlink_host(hdmd_registry *r, int32_t k)
{
    int32_t c = r->node[k].cell;
    hdmd_registry_unlink(r, k);
    if (c >= 0 && r->cell[c].more >= 0) hdmd_registry_settle(r, c);
}

/* Link host node k (of a large disk), which is in no list, into cell c,
 * moving a second inline small disk to the list first.  Returns -1 when out
 * of memory (a node for that disk); node k is then in no list. */
static inline int hdmd_registry_link_host(hdmd_registry *r, int32_t k, int32_t c)
{
    if (r->cell[c].more <= -2 && hdmd_registry_spill(r, c)) return -1;
    hdmd_registry_link(r, k, c);
    return 0;
}

/* Whether small disk i is registered in cell c, inline or in the list (not
 * crowded mode): the debug build's and hgrid's checks. */
static inline int hdmd_registry_holds(const hdmd_registry *r, int32_t i, int32_t c)
{
    const hdmd_cell *cl = &r->cell[c];
    if (cl->first == i || hdmd_cell_second(cl) == i) return 1;
    for (int32_t k = cl->more; k >= 0; k = r->node[k].next)
        if (r->node[k].owner == i) return 1;
    return 0;
}

/* Register small disk i in cell c.  Returns -1 when out of memory. */
static inline int hdmd_registry_add_small(hdmd_registry *r, int32_t i, int32_t c)
{
    if (r->crowd) return hdmd_registry_crowd_add(r, i, c);
    hdmd_cell *cl = &r->cell[c];
    if (cl->first < 0) {
        cl->first = i;
        return 0;
    }
    if (cl->more == -1) {
        cl->more = -2 - i;
        return 0;
    }
    return hdmd_registry_add_listed(r, i, c);
}

/* Return single node k (a small disk's, in no list) to the free list. */
static inline void hdmd_registry_free_single(hdmd_registry *r, int32_t k)
{
    r->node[k].next = r->free1;
    r->free1 = k;
}

/* Remove small disk i from cell c (where it is registered). */
static inline void hdmd_registry_del_small(hdmd_registry *r, int32_t i, int32_t c)
{
    if (r->crowd) {
        hdmd_registry_crowd_del(r, i, c);
        return;
    }
    hdmd_cell *cl = &r->cell[c];
    if (cl->first == i) { /* the second inline disk, if any, moves up */
        int32_t j = hdmd_cell_second(cl);
        cl->first = j >= 0 ? j : -1;
        if (j >= 0) cl->more = -1;
        else if (cl->more >= 0) hdmd_registry_settle(r, c);
        return;
    }
    if (hdmd_cell_second(cl) == i) {
        cl->more = -1;
        return;
    }
    for (int32_t nd = cl->more; nd >= 0; nd = r->node[nd].next)
        if (r->node[nd].owner == i) {
            hdmd_registry_unlink(r, nd);
            hdmd_registry_free_single(r, nd);
            if (cl->more >= 0) hdmd_registry_settle(r, c);
            return;
        }
}
#endif
