/* tests/c/test_kernels.c -- the batched kernels (engine/dynamics/kernel.h)
 * against the scalar hdmd_predict, on random bodies with many near and
 * exactly equal contact times.
 *
 * For every kernel this CPU runs:
 *   times  hdmd_kernel_times gives hdmd_predict's bits for every pair;
 *   below  hdmd_kernel_below keeps, in candidate order, only finite times
 *          <= the bound, never drops the earliest (time, then index) pair
 *          at or below the bound, and every (t, j) it writes is a true pair.
 * Linked against engine/build/double/libhdmd.a; prints `check NAME ok|FAIL
 * detail` lines (tests/test_engine_kernels.py). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hdmd.h"
#include "dynamics/kernel.h"

enum { NB = 600, NC = 256 };

static uint64_t rng = 88172645463325252ULL;
static double urand(void) /* xorshift64, [0, 1) */
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) * 0x1.0p-53;
}

int main(void)
{
    static hdmd_body b[NB] __attribute__((aligned(64)));
    const hdmd_kparams kp = { 30, 30, 15, 15, 0 };
    /* bodies on a coarse grid of positions and speeds, so that many pairs
     * have exactly equal times, some touching (t_ref), some far (wrap) */
    for (int k = 0; k < NB; k++) {
        b[k].x = floor(urand() * 60) * 0.5;
        b[k].y = floor(urand() * 60) * 0.5;
        b[k].vx = floor(urand() * 9) - 4;
        b[k].vy = floor(urand() * 9) - 4;
        b[k].t = floor(urand() * 4) * 0.25;
        b[k].r = 0.25 + floor(urand() * 3) * 0.25;
        b[k].ivx = 1 / b[k].vx;
        b[k].ivy = 1 / b[k].vy;
    }
    /* the periodic wrap at exact half-integers of the box (d / l = k + 1/2,
     * where rint rounds to even): body 0 at rest at the origin, the others
     * at x = +-(k + 1/2) L moving either way, so that a wrap to the wrong
     * image turns an approach into a recession (the vector kernels' quotient
     * by a multiplication must fall back to the division here; in a box of
     * 49, 73.5 / 49 and 171.5 / 49 round up by a multiplication with 1/49,
     * to the wrong integer) */
    const hdmd_kparams kpw = { 49, 49, 24.5, 24.5, 0 };
    enum { NW = 24 };
    int32_t wcand[NW + HDMD_KERNEL_PAD];
    b[0] = (hdmd_body){ 0, 0, 0, 0, 0, 1, INFINITY, INFINITY };
    for (int k = 1; k <= NW; k++) {
        double half = (double)((k - 1) / 4 % 6) + 1.5, sgn = (k & 1) ? 1 : -1, v = (k & 2) ? 1 : -1;
        b[k] = (hdmd_body){ sgn * half * kpw.lx, 0, v, 0, 0, 1, 1 / v, INFINITY };
        wcand[k - 1] = k;
    }
    for (int q = NW; q < NW + HDMD_KERNEL_PAD; q++) wcand[q] = 0;
    unsigned avail = hdmd_kernels_available();
    int fails = 0;
    for (int kind = HDMD_KERNEL_SCALAR; kind <= HDMD_KERNEL_AVX512; kind++) {
        if (!(avail >> kind & 1)) {
            printf("check times_%s skip (not on this CPU)\n", hdmd_kernel_name((hdmd_kernel)kind));
            continue;
        }
        int bad_times = 0, bad_below = 0;
        char why[200] = "";
        {
            double t[NW + HDMD_KERNEL_PAD];
            hdmd_kernel_times((hdmd_kernel)kind, &kpw, b, &b[0], wcand, NW, t);
            for (int q = 0; q < NW; q++) {
                double ref = hdmd_predict(&kpw, &b[0], &b[wcand[q]]);
                if (memcmp(&ref, &t[q], sizeof ref) && !bad_times++)
                    snprintf(why, sizeof why, "wrap at x = %.17g: %.17g vs scalar %.17g", b[wcand[q]].x, t[q], ref);
            }
        }
        for (int trial = 0; trial < 400; trial++) {
            int i = (int)(urand() * NB);
            size_t n = 1 + (size_t)(urand() * (NC - HDMD_KERNEL_PAD));
            int32_t cand[NC + HDMD_KERNEL_PAD];
            for (size_t q = 0; q < n; q++) {
                int32_t j;
                do j = (int32_t)(urand() * NB);
                while (j == i);
                cand[q] = j;
            }
            for (size_t q = n; q % HDMD_KERNEL_PAD; q++) cand[q] = i; /* the self pair, as events.c pads */
            double t[NC + HDMD_KERNEL_PAD], tb[NC + HDMD_KERNEL_PAD];
            int32_t jb[NC + HDMD_KERNEL_PAD];
            hdmd_kernel_times((hdmd_kernel)kind, &kp, b, &b[i], cand, n, t);
            for (size_t q = 0; q < n; q++) {
                double ref = hdmd_predict(&kp, &b[i], &b[cand[q]]);
                if (memcmp(&ref, &t[q], sizeof ref)) {
                    if (!bad_times++)
                        snprintf(why, sizeof why, "pair %d-%d: %.17g vs scalar %.17g", i, cand[q], t[q], ref);
                }
            }
            /* bounds: none, a time of the batch itself (ties), below all */
            double bound = trial % 3 == 0 ? INFINITY : trial % 3 == 1 ? t[(size_t)(urand() * n)] : -1;
            size_t m = hdmd_kernel_below((hdmd_kernel)kind, &kp, b, &b[i], cand, n, bound, tb, jb);
            /* the earliest (t, index) at or below the bound, over all n */
            double best = bound;
            int32_t bj = -1;
            for (size_t q = 0; q < n; q++)
                if (t[q] < INFINITY && (t[q] < best || (t[q] == best && (bj < 0 || cand[q] < bj)))) {
                    best = t[q];
                    bj = cand[q];
                }
            double best2 = bound;
            int32_t bj2 = -1;
            size_t at = 0;
            for (size_t p = 0; p < m; p++) {
                while (at < n && cand[at] != jb[p]) at++; /* in candidate order */
                double ref = at < n ? hdmd_predict(&kp, &b[i], &b[jb[p]]) : NAN;
                if (at == n || memcmp(&ref, &tb[p], sizeof ref) || !(tb[p] <= bound) || !(tb[p] < INFINITY)) {
                    if (!bad_below++)
                        snprintf(why, sizeof why, "kept %d at %.17g: not a pair of the batch at <= %.17g", jb[p], tb[p],
                                 bound);
                }
                at++;
                if (tb[p] < best2 || (tb[p] == best2 && (bj2 < 0 || jb[p] < bj2))) {
                    best2 = tb[p];
                    bj2 = jb[p];
                }
            }
            if (bj != bj2 || memcmp(&best, &best2, sizeof best)) {
                if (!bad_below++)
                    snprintf(why, sizeof why, "bound %.17g: best %d at %.17g, below kept %d at %.17g", bound, bj, best,
                             bj2, best2);
            }
        }
        printf("check times_%s %s %s\n", hdmd_kernel_name((hdmd_kernel)kind), bad_times ? "FAIL" : "ok",
               bad_times ? why : "");
        printf("check below_%s %s %s\n", hdmd_kernel_name((hdmd_kernel)kind), bad_below ? "FAIL" : "ok",
               bad_below ? why : "");
        fails += bad_times + bad_below;
    }
    return fails != 0;
}
