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
    r->cell = hdmd_big_alloc(nc * sizeof *r->cell); /* huge pages at N = 2e6: 100 MB read at random */
    r->cap = 64;
    r->node = malloc(r->cap * sizeof *r->node);
    if (!r->cell || !r->node) {
        hdmd_registry_free(r);
        return -1;
    }
    memset(r->cell, 0xff, nc * sizeof *r->cell); /* every slot and list -1 */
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
