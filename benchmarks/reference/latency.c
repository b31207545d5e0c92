/* benchmarks/reference/latency.c -- this machine's memory latency, for the
 * floor argument of docs/ENGINE.md ("Where the floors are").
 *
 * Not part of the engine.  benchmarks/latency.py compiles it (the reference
 * flags of hdmdpy.bench) and runs it.  A pointer chase: the working set is
 * cut into 64-byte lines linked in one random cycle (Sattolo's shuffle, a
 * fixed xorshift seed), and every load's address is the value of the load
 * before, so no two loads overlap and the time per step is the latency of
 * the level the set lives in -- what an event of the engine pays for each
 * miss it could not ask for in advance.  The set is 2 MB aligned; with
 * "huge" it is madvise'd for transparent huge pages, as the engine's big
 * arrays are (memory/bigalloc.c), else it keeps 4 KB pages (TLB misses
 * included).
 *
 * With CHAINS > 1, that many chases run side by side through the same cycle
 * (from random lines, a step of each in turn): their loads are independent,
 * so the core overlaps them, and ns_per_load (time / STEPS, all chains'
 * loads counted) falls until the misses in flight reach what the core and
 * the memory allow -- the machine's memory parallelism, the other input of
 * the floor argument (an event that needs k lines it asked for in advance
 * takes at least k times the latency over the misses in flight).
 *
 * usage: latency BYTES huge|small [STEPS] [CHAINS]
 *   prints one JSON line: bytes, pages, steps, chains, cpu_seconds (this
 *   process's CPU time of the timed chase), ns_per_load, checksum (the lines
 *   reached, so the chase cannot be optimised away).
 */
#define _DEFAULT_SOURCE 1 /* madvise, MADV_HUGEPAGE */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "refutil.h"

enum { LINE = 64, WORDS = LINE / sizeof(size_t), ALIGN = 2 << 20, MAXCHAINS = 64 };

int main(int argc, char **argv)
{
    if (argc < 3 || (strcmp(argv[2], "huge") && strcmp(argv[2], "small"))) {
        fprintf(stderr, "usage: latency BYTES huge|small [STEPS] [CHAINS]\n");
        return 2;
    }
    char *end;
    double want = strtod(argv[1], &end);
    if (*end || !(want >= 2 * LINE) || want > 1e12) {
        fprintf(stderr, "latency: BYTES = %s: give a size of at least %d bytes\n", argv[1], 2 * LINE);
        return 2;
    }
    long steps = argc > 3 ? strtol(argv[3], &end, 10) : 20000000;
    if (steps <= 0 || (argc > 3 && *end)) {
        fprintf(stderr, "latency: STEPS = %s: give a positive count\n", argv[3]);
        return 2;
    }
    long chains = argc > 4 ? strtol(argv[4], &end, 10) : 1;
    if (chains < 1 || chains > MAXCHAINS || (argc > 4 && *end)) {
        fprintf(stderr, "latency: CHAINS = %s: give a count from 1 to %d\n", argv[4], MAXCHAINS);
        return 2;
    }
    size_t n = (size_t)want / LINE, len = (n * LINE + ALIGN - 1) / ALIGN * ALIGN;
    size_t *a = NULL;
    if (posix_memalign((void **)&a, ALIGN, len)) {
        fprintf(stderr, "latency: out of memory for %zu bytes\n", len);
        return 1;
    }
    int huge = !strcmp(argv[2], "huge");
#ifdef MADV_HUGEPAGE
    if (huge) (void)madvise(a, len, MADV_HUGEPAGE);
#endif
    /* Sattolo: a uniformly random single cycle through the n lines */
    size_t *next_of = malloc(n * sizeof *next_of);
    if (!next_of) {
        fprintf(stderr, "latency: out of memory\n");
        return 1;
    }
    for (size_t i = 0; i < n; i++) next_of[i] = i;
    for (size_t i = n - 1; i > 0; i--) {
        size_t j = (size_t)(ref_next() % i), t = next_of[i];
        next_of[i] = next_of[j];
        next_of[j] = t;
    }
    for (size_t i = 0; i < n; i++) a[i * WORDS] = next_of[i] * WORDS;
    free(next_of);
    size_t k = 0;
    for (size_t s = 0; s < n && s < 4000000; s++) k = a[k]; /* warm: pages in, TLB and caches filled */
    size_t kc[MAXCHAINS];
    for (long c = 0; c < chains; c++) kc[c] = (size_t)(ref_next() % n) * WORDS;
    long rounds = (steps + chains - 1) / chains;
    steps = rounds * chains;
    double t0 = ref_cpu_now();
    if (chains == 1)
        for (long s = 0; s < steps; s++) k = a[k];
    else
        for (long s = 0; s < rounds; s++)
            for (long c = 0; c < chains; c++) kc[c] = a[kc[c]];
    double dt = ref_cpu_now() - t0;
    if (chains > 1)
        for (long c = 0; c < chains; c++) k ^= kc[c];
    printf("{\"bytes\": %zu, \"pages\": \"%s\", \"steps\": %ld, \"chains\": %ld, \"cpu_seconds\": %.6f, "
           "\"ns_per_load\": %.3f, \"checksum\": %zu}\n",
           n * (size_t)LINE, huge ? "huge" : "small", steps, chains, dt, 1e9 * dt / (double)steps, k / WORDS);
    free(a);
    return 0;
}
