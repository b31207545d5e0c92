/* benchmarks/reference/kernel.c -- the benchmark gate's fixed reference workload.
 *
 * Not part of the engine and never built with the engine's flags: the gate
 * compiles it itself (gcc -O2 -ffp-contract=off, fixed) in every session and
 * runs it next to each engine measurement.  Its speed tracks the machine at
 * that moment (load from other jobs, CPU frequency, cache contention), so the
 * gate judges  engine rate / kernel rate  rather than absolute seconds.
 *
 * The work imitates the engine's hot loop, so that a busy or slow machine
 * affects both alike: 10000 disks on a 100 x 100 periodic cell grid with
 * linked-list registrations; each step picks a disk (fixed LCG), predicts a
 * contact time (the same arithmetic as dynamics/events.c: wrap, b, c,
 * discriminant, stable root) against everything in its 3x3 block, then moves
 * the disk a little and re-registers it if it left its cell.  The work is a
 * fixed number of steps, identical on every run (the checksum proves it).
 *
 * usage: kernel [STEPS]      prints one JSON line: steps, pair_checks, seconds
 *   (wall), cpu_seconds (this process's CPU time), checks_per_second,
 *   checks_per_cpu_second, checksum.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

enum { N = 10000, G = 100 };
static const double L = 220.0;

typedef struct { double x, y, vx, vy, r, pad[3]; } body;

static uint64_t lcg(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return *s >> 17;
}

static double wrap(double d)
{
    if (d > 0.5 * L || d < -0.5 * L) d -= L * rint(d / L);
    return d;
}

static int cell_of(double x, double y)
{
    int cx = (int)(x * G / L), cy = (int)(y * G / L);
    if (cx >= G) cx = G - 1;
    if (cy >= G) cy = G - 1;
    return cy * G + cx;
}

int main(int argc, char **argv)
{
    long steps = argc > 1 ? atol(argv[1]) : 400000;
    static body b[N];
    static int head[G * G], next[N], prev[N], cell[N];
    uint64_t s = 12345;
    for (int c = 0; c < G * G; c++) head[c] = -1;
    for (int i = 0; i < N; i++) {
        b[i].x = L * (double)(lcg(&s) % 1000003) / 1000003.0;
        b[i].y = L * (double)(lcg(&s) % 1000003) / 1000003.0;
        b[i].vx = (double)(lcg(&s) % 2001) / 1000.0 - 1.0;
        b[i].vy = (double)(lcg(&s) % 2001) / 1000.0 - 1.0;
        b[i].r = 0.5;
        int c = cell_of(b[i].x, b[i].y);
        cell[i] = c; prev[i] = -1; next[i] = head[c];
        if (head[c] >= 0) prev[head[c]] = i;
        head[c] = i;
    }
    struct timespec t0, t1, c0, c1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
    double checksum = 0;
    long checks = 0;
    for (long st = 0; st < steps; st++) {
        int i = (int)(lcg(&s) % N);
        int cx = cell[i] % G, cy = cell[i] / G;
        double best = INFINITY;
        for (int oy = -1; oy <= 1; oy++)
            for (int ox = -1; ox <= 1; ox++) {
                int c = ((cy + oy + G) % G) * G + (cx + ox + G) % G;
                for (int k = head[c]; k >= 0; k = next[k]) {
                    if (k == i) continue;
                    checks++;
                    double dx = wrap(b[k].x - b[i].x), dy = wrap(b[k].y - b[i].y);
                    double dvx = b[k].vx - b[i].vx, dvy = b[k].vy - b[i].vy;
                    double bb = dx * dvx + dy * dvy;
                    if (bb >= 0) continue;
                    double sig = b[i].r + b[k].r;
                    double cc = dx * dx + dy * dy - sig * sig;
                    double a = dvx * dvx + dvy * dvy;
                    double disc = bb * bb - a * cc;
                    if (disc < 0) continue;
                    double t = cc > 0 ? cc / (-bb + sqrt(disc)) : 0;
                    if (t < best) best = t;
                }
            }
        if (best < INFINITY) checksum += best;
        /* move i by a fixed small step (no overlap bookkeeping: this is a
         * workload, not physics) and re-register it if it changed cell */
        b[i].x += 0.3 * b[i].vx; b[i].y += 0.3 * b[i].vy;
        if (b[i].x < 0) b[i].x += L; else if (b[i].x >= L) b[i].x -= L;
        if (b[i].y < 0) b[i].y += L; else if (b[i].y >= L) b[i].y -= L;
        int c = cell_of(b[i].x, b[i].y);
        if (c != cell[i]) {
            if (prev[i] >= 0) next[prev[i]] = next[i]; else head[cell[i]] = next[i];
            if (next[i] >= 0) prev[next[i]] = prev[i];
            cell[i] = c; prev[i] = -1; next[i] = head[c];
            if (head[c] >= 0) prev[head[c]] = i;
            head[c] = i;
        }
    }
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double sec = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    double cpu = (double)(c1.tv_sec - c0.tv_sec) + 1e-9 * (double)(c1.tv_nsec - c0.tv_nsec);
    printf("{\"steps\": %ld, \"pair_checks\": %ld, \"seconds\": %.9g, \"cpu_seconds\": %.9g, "
           "\"checks_per_second\": %.9g, \"checks_per_cpu_second\": %.9g, \"checksum\": %.17g}\n",
           steps, checks, sec, cpu, checks / sec, checks / cpu, checksum);
    return 0;
}
