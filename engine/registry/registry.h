/* registry/registry.h -- who is registered in which cell (internal).
 *
 * Invariants (kept by registry.c):
 *   - every cell c holds a doubly linked list of nodes starting at head[c]
 *     (-1 when empty); node k is in the list of cell node[k].cell, or in no
 *     list when node[k].cell == -1;
 *   - nodes 0 .. nsmall-1 belong to disks 0 .. nsmall-1 (a small disk has
 *     exactly one registration, its centre cell, and its node is its index);
 *     nodes >= nsmall are host registrations of large disks, allocated in
 *     blocks (one block per large disk, reused while big enough);
 *   - node[k].owner is the disk registered by node k.
 * The order of a list carries no meaning: the event loop breaks ties by
 * (time, ids), never by scan order.
 */
#ifndef HDMD_REGISTRY_H
#define HDMD_REGISTRY_H
#include <stdint.h>
#include <stddef.h>

typedef struct hdmd_node {
    int32_t next, prev, owner, cell;
} hdmd_node;

typedef struct hdmd_registry {
    int32_t ncx, ncy;
    int32_t *head;
    hdmd_node *node;
    size_t nsmall, nnode, cap;
} hdmd_registry;

int hdmd_registry_init(hdmd_registry *r, int32_t ncx, int32_t ncy, size_t nsmall);
void hdmd_registry_free(hdmd_registry *r);
/* Reserve k consecutive nodes for a large disk; returns the first, or -1. */
int32_t hdmd_registry_block(hdmd_registry *r, size_t k, int32_t owner);

static inline void hdmd_registry_insert(hdmd_registry *r, int32_t k, int32_t cell)
{
    hdmd_node *nd = &r->node[k];
    int32_t h = r->head[cell];
    nd->cell = cell; nd->prev = -1; nd->next = h;
    if (h >= 0) r->node[h].prev = k;
    r->head[cell] = k;
}

static inline void hdmd_registry_remove(hdmd_registry *r, int32_t k)
{
    hdmd_node *nd = &r->node[k];
    if (nd->cell < 0) return;
    if (nd->prev >= 0) r->node[nd->prev].next = nd->next;
    else r->head[nd->cell] = nd->next;
    if (nd->next >= 0) r->node[nd->next].prev = nd->prev;
    nd->cell = -1; nd->next = nd->prev = -1;
}
#endif
