/* registry/registry.h -- who is registered in which cell (internal).
 *
 * A cell is 12 bytes: two inline slots for small disks and the head of a
 * linked list of nodes.  At Table 1 densities a cell holds 0.2 small disks on
 * average, so the slots almost always suffice and a scan reads one cache
 * line per five cells, with no pointer chasing (P(more than 2) = 0.1%); host registrations
 * of large disks, and small disks beyond two in a cell, go to the list.
 *
 * Invariants (kept by registry.c and the inline functions below):
 *   - slot[0 .. k-1] of a cell hold small-disk indices and slot[k ..] are -1
 *     (filled from the front, no holes);
 *   - list nodes form a doubly linked list from cell.list (-1: empty); node k
 *     is in the list of cell node[k].cell, or in none when node[k].cell < 0;
 *   - nodes are host registrations of large disks (one block per large disk)
 *     or single nodes of small disks that overflow the slots of their cell
 *     (taken from and returned to a free list, so no memory is spent on
 *     small disks that fit, which is nearly all of them);
 *   - node[k].owner is the small disk registered by node k, or ~d (negative)
 *     for a host of large disk d, so a scan tells the two apart for free; a
 *     small disk has at most one node, so (cell, owner) finds it.
 * The order within a cell carries no meaning: the event loop breaks ties by
 * (time, ids), never by scan order.
 *
 * Crowded mode (crowd != NULL): the standard method with cells much larger
 * than the disks (row 2: 16 cells of ~625 disks) keeps each cell's disks in
 * one array instead, because following a list of 600 nodes is a chain of
 * dependent loads that no kernel can hide, while an array of indices hands
 * the kernel independent loads.  Invariants: crowd[c].m[0 .. n-1] are the
 * (small) disks registered in cell c, each once, and at[i] is i's position
 * there; cap >= n + HDMD_CROWD_PAD, and the entries past n are scratch: a
 * scan writes its own padding there for the kernel's read-ahead (the
 * slots and lists are then unused; large disks do not exist in the
 * standard method).
 */
#ifndef HDMD_REGISTRY_H
#define HDMD_REGISTRY_H
#include <stdint.h>
#include <stddef.h>

#define HDMD_CELL_SLOTS 2
#define HDMD_CROWD_PAD 8 /* >= the kernels' read-ahead (dynamics/kernel.h) */

typedef struct hdmd_cell {
    int32_t slot[HDMD_CELL_SLOTS];
    int32_t list;
} hdmd_cell;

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
void hdmd_registry_free(hdmd_registry *r);
/* Reserve k consecutive nodes for a large disk; returns the first, or -1. */
int32_t hdmd_registry_block(hdmd_registry *r, size_t k, int32_t owner);

static inline void hdmd_registry_link(hdmd_registry *r, int32_t k, int32_t c)
{
    hdmd_node *nd = &r->node[k];
    int32_t h = r->cell[c].list;
    nd->cell = c;
    nd->prev = -1;
    nd->next = h;
    if (h >= 0) r->node[h].prev = k;
    r->cell[c].list = k;
}

static inline void hdmd_registry_unlink(hdmd_registry *r, int32_t k)
{
    hdmd_node *nd = &r->node[k];
    if (nd->cell < 0) return;
    if (nd->prev >= 0) r->node[nd->prev].next = nd->next;
    else r->cell[nd->cell].list = nd->next;
    if (nd->next >= 0) r->node[nd->next].prev = nd->prev;
    nd->cell = -1;
    nd->next = nd->prev = -1;
}

/* Register small disk i in cell c.  Returns -1 when out of memory. */
static inline int hdmd_registry_add_small(hdmd_registry *r, int32_t i, int32_t c)
{
    if (r->crowd) return hdmd_registry_crowd_add(r, i, c);
    int32_t *sl = r->cell[c].slot;
    for (int k = 0; k < HDMD_CELL_SLOTS; k++)
        if (sl[k] < 0) {
            sl[k] = i;
            return 0;
        }
    int32_t nd = r->free1;
    if (nd >= 0) {
        r->free1 = r->node[nd].next;
        r->node[nd].owner = i;
        r->node[nd].cell = -1;
    } else if ((nd = hdmd_registry_block(r, 1, i)) < 0) {
        return -1;
    }
    r->node[nd].owner = i;
    hdmd_registry_link(r, nd, c);
    return 0;
}

/* Remove small disk i from cell c (where it is registered). */
static inline void hdmd_registry_del_small(hdmd_registry *r, int32_t i, int32_t c)
{
    if (r->crowd) {
        hdmd_registry_crowd_del(r, i, c);
        return;
    }
    int32_t *sl = r->cell[c].slot;
    for (int k = 0; k < HDMD_CELL_SLOTS; k++)
        if (sl[k] == i) {
            int last = k;
            while (last + 1 < HDMD_CELL_SLOTS && sl[last + 1] >= 0) last++;
            sl[k] = sl[last];
            sl[last] = -1;
            return;
        }
    for (int32_t nd = r->cell[c].list; nd >= 0; nd = r->node[nd].next)
        if (r->node[nd].owner == i) {
            hdmd_registry_unlink(r, nd);
            r->node[nd].next = r->free1;
            r->free1 = nd;
            return;
        }
}
#endif
