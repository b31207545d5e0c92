/* populations/rng.c -- the generator's only source of randomness.
 *
 * xoshiro256** 1.0 and its jump function, by David Blackman and Sebastiano
 * Vigna (2018, prng.di.unimi.it), dedicated to the public domain (CC0);
 * seeded through splitmix64 (Vigna, 2015, public domain), as its authors
 * recommend.  Written out here so that the same seed gives the same bits on
 * every platform and libc: no rand(), no random(), no libm in this file.
 *
 * Invariants: the state is never all zero (splitmix64 of any seed makes that
 * astronomically unlikely; seeding re-draws if it happens); streams of one
 * seed are 2^128 draws apart, so they never overlap.
 */
#include <math.h>

#include "pop.h"

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

uint64_t hdmd_rng_next(hdmd_rng *r)
{
    uint64_t *s = r->s;
    const uint64_t result = rotl(s[1] * 5, 7) * 9;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

/* Advance by 2^128 draws (the authors' jump polynomial). */
static void rng_jump(hdmd_rng *r)
{
    static const uint64_t JUMP[] = { 0x180ec6d33cfd0abaULL, 0xd5a61266f0c9392cULL, 0xa9582618e03fc9aaULL,
                                     0x39abdc4529b1661cULL };
    uint64_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    for (int i = 0; i < 4; i++)
        for (int b = 0; b < 64; b++) {
            if (JUMP[i] & ((uint64_t)1 << b)) {
                s0 ^= r->s[0];
                s1 ^= r->s[1];
                s2 ^= r->s[2];
                s3 ^= r->s[3];
            }
            hdmd_rng_next(r);
        }
    r->s[0] = s0;
    r->s[1] = s1;
    r->s[2] = s2;
    r->s[3] = s3;
}

void hdmd_rng_seed(hdmd_rng *r, uint64_t seed, unsigned stream)
{
    uint64_t x = seed;
    do {
        for (int i = 0; i < 4; i++) r->s[i] = splitmix64(&x);
    } while (!(r->s[0] | r->s[1] | r->s[2] | r->s[3]));
    for (unsigned k = 0; k < stream; k++) rng_jump(r);
}

double hdmd_rng_uniform(hdmd_rng *r) { return (double)(hdmd_rng_next(r) >> 11) * 0x1.0p-53; }

double hdmd_rng_open(hdmd_rng *r)
{
    /* (k + 1/2) / 2^52 for k in [0, 2^52): exactly representable, in
     * [2^-53, 1 - 2^-53], so neither log(u) nor log(1 - u) is infinite */
    return ((double)(hdmd_rng_next(r) >> 12) + 0.5) * 0x1.0p-52;
}

uint64_t hdmd_rng_below(hdmd_rng *r, uint64_t n)
{
    /* rejection of the short last block keeps every value equally likely */
    const uint64_t threshold = (0 - n) % n;
    for (;;) {
        uint64_t x = hdmd_rng_next(r);
        if (x >= threshold) return x % n;
    }
}

void hdmd_rng_direction(hdmd_rng *r, double *ux, double *uy)
{
    for (;;) {
        double a = 2.0 * hdmd_rng_uniform(r) - 1.0;
        double b = 2.0 * hdmd_rng_uniform(r) - 1.0;
        double s = a * a + b * b;
        /* the inner cut keeps the normalisation well conditioned */
        if (s <= 1.0 && s > 0x1.0p-20) {
            double q = sqrt(s);
            *ux = a / q;
            *uy = b / q;
            return;
        }
    }
}
