/* memory/bigalloc.h -- the engine's allocator for its big per-disk and
 * per-cell arrays (internal).
 *
 * Why: at N = 2e6 the arrays span hundreds of MB and every event lands on a
 * random part of them, so with 4 kB pages nearly every access also misses
 * the TLB (a page walk that itself misses the cache).  Arrays of 4 MB and
 * more are therefore aligned to 2 MB and marked for transparent huge pages
 * (madvise; a no-op where the kernel does not offer them).  Smaller ones are
 * aligned to a cache line.  The memory is zeroed.  Results never depend on
 * this: it only changes where the bytes live.
 */
#ifndef HDMD_BIGALLOC_H
#define HDMD_BIGALLOC_H
#include <stddef.h>

/* n bytes, zeroed, 64-byte aligned (2 MB and huge pages when large); NULL
 * when out of memory.  Free with hdmd_big_free. */
void *hdmd_big_alloc(size_t n);
/* Grow p (of old bytes) to n bytes, keeping the contents and zeroing the
 * rest; NULL (p untouched) when out of memory. */
void *hdmd_big_realloc(void *p, size_t old, size_t n);
void hdmd_big_free(void *p);
#endif
