/* memory/bigalloc.c -- see bigalloc.h. */
#define _DEFAULT_SOURCE 1 /* madvise, MADV_HUGEPAGE */
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#include "memory/bigalloc.h"

enum { HUGE_PAGE = 2 << 20, HUGE_FROM = 4 << 20 };

void *hdmd_big_alloc(size_t n)
{
    size_t align = n >= HUGE_FROM ? HUGE_PAGE : 64;
    size_t len = (n ? n : 1) + align - 1;
    len -= len % align;
    void *p = NULL;
    if (posix_memalign(&p, align, len)) return NULL;
#ifdef MADV_HUGEPAGE
    if (align == HUGE_PAGE) (void)madvise(p, len, MADV_HUGEPAGE); /* a hint: failure is harmless */
#endif
    memset(p, 0, len);
    return p;
}

void *hdmd_big_realloc(void *p, size_t old, size_t n)
{
    void *q = hdmd_big_alloc(n);
    if (!q) return NULL;
    if (p) memcpy(q, p, old < n ? old : n);
    hdmd_big_free(p);
    return q;
}

void hdmd_big_free(void *p) { free(p); }
