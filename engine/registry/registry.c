/* registry/registry.c -- cells with inline slots and lists (invariants:
 * registry.h). */
#include <stdlib.h>
#include <string.h>

#include "registry/registry.h"
#include "memory/bigalloc.h"

int hdmd_registry_init(hdmd_registry *r, int32_t ncx, int32_t ncy, size_t n, int crowded)
{
    memset(r, 0, sizeof *r);
    r->ncx = ncx;
    r->ncy = ncy;
    size_t nc = (size_t)ncx * (size_t)ncy;
    r->cell = hdmd_big_alloc(nc * sizeof *r->cell); /* huge pages at N = 2e6: 67 MB read at random */
    r->cap = 64;
    r->node = malloc(r->cap * sizeof *r->node);
    if (!r->cell || !r->node) {
        hdmd_registry_free(r);
        return -1;
    }
    memset(r->cell, 0xff, nc * sizeof *r->cell); /* every first and more -1: empty */
    r->nnode = 0;
    r->free1 = -1;
    if (crowded) {
        r->crowd = calloc(nc, sizeof *r->crowd);
        r->at = malloc((n ? n : 1) * sizeof *r->at);
        if (!r->crowd || !r->at) {
            hdmd_registry_free(r);
            return -1;
        }
    }
    return 0;
}

int hdmd_registry_crowd_add(hdmd_registry *r, int32_t i, int32_t c)
{
    hdmd_crowd *cr = &r->crowd[c];
    if (cr->n + HDMD_CROWD_PAD >= cr->cap) {
        int32_t cap = cr->cap ? 2 * cr->cap : 16;
        int32_t *m = realloc(cr->m, (size_t)cap * sizeof *m);
        if (!m) return -1;
        cr->m = m;
        cr->cap = cap;
    }
    r->at[i] = cr->n;
    cr->m[cr->n++] = i;
    return 0;
}

void hdmd_registry_free(hdmd_registry *r)
{
    if (r->crowd)
        for (size_t c = 0; c < (size_t)r->ncx * (size_t)r->ncy; c++) free(r->crowd[c].m);
    free(r->crowd);
    free(r->at);
    hdmd_big_free(r->cell);
    free(r->node);
    r->cell = NULL;
    r->node = NULL;
    r->crowd = NULL;
    r->at = NULL;
}

int32_t hdmd_registry_block(hdmd_registry *r, size_t k, int32_t owner)
{
    if (r->nnode + k > (size_t)INT32_MAX) return -1;
    if (r->nnode + k > r->cap) {
        size_t cap = r->cap * 2;
        while (cap < r->nnode + k) cap *= 2;
        hdmd_node *nn = realloc(r->node, cap * sizeof *nn);
        if (!nn) return -1;
        r->node = nn;
        r->cap = cap;
    }
    int32_t first = (int32_t)r->nnode;
    for (size_t e = 0; e < k; e++) {
        hdmd_node *nd = &r->node[r->nnode + e];
        nd->next = nd->prev = nd->cell = -1;
        nd->owner = owner;
    }
    r->nnode += k;
    return first;
}

/* A single node for small disk i, from the free list or a new block (the
 * node array may move), in no list yet; -1 when out of memory. */
static int32_t single_node(hdmd_registry *r, int32_t i)
{
    int32_t nd = r->free1;
    if (nd >= 0) r->free1 = r->node[nd].next;
    else if ((nd = hdmd_registry_block(r, 1, i)) < 0) return -1;
    r->node[nd].owner = i;
    r->node[nd].cell = -1;
    return nd;
}

int hdmd_registry_spill(hdmd_registry *r, int32_t c)
{
    int32_t j = hdmd_cell_second(&r->cell[c]);
    if (j < 0) return 0;
    int32_t nd = single_node(r, j);
    if (nd < 0) return -1;
    r->cell[c].more = -1;
    hdmd_registry_link(r, nd, c);
    return 0;
}

int hdmd_registry_add_listed(hdmd_registry *r, int32_t i, int32_t c)
{
    if (hdmd_registry_spill(r, c)) return -1;
    int32_t nd = single_node(r, i);
    if (nd < 0) { /* the spilled disk back inline (settle allocates nothing): the cell as it was */
        hdmd_registry_settle(r, c);
        return -1;
    }
    hdmd_registry_link(r, nd, c);
    return 0;
}

void hdmd_registry_settle(hdmd_registry *r, int32_t c)
{
    hdmd_cell *cl = &r->cell[c];
    if (cl->first < 0) /* a small disk of the list to the slot */
        for (int32_t k = cl->more; k >= 0; k = r->node[k].next)
            if (r->node[k].owner >= 0) {
                cl->first = r->node[k].owner;
                hdmd_registry_unlink(r, k);
                hdmd_registry_free_single(r, k);
                break;
            }
    int32_t k = cl->more;
    if (cl->first >= 0 && k >= 0 && r->node[k].next < 0 && r->node[k].owner >= 0) {
        /* the list is one small disk alone: it goes inline */
        int32_t j = r->node[k].owner;
        hdmd_registry_unlink(r, k);
        hdmd_registry_free_single(r, k);
        cl->more = -2 - j;
    }
}
