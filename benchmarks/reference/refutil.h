/* benchmarks/reference/refutil.h -- what the reference programs share (not
 * part of the engine): a fixed xorshift64 generator, so that every run draws
 * the same numbers, and this process's CPU clock, so that a neighbour's load
 * on the machine is not counted as the program's time. */
#ifndef HDMD_REFUTIL_H
#define HDMD_REFUTIL_H
#include <stdint.h>
#include <time.h>

static uint64_t ref_rng = 88172645463325252u;
static inline uint64_t ref_next(void)
{
    ref_rng ^= ref_rng << 13;
    ref_rng ^= ref_rng >> 7;
    ref_rng ^= ref_rng << 17;
    return ref_rng;
}

static inline double ref_cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
#endif
