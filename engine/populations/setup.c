/* populations/setup.c -- units and initial velocities (REPLICATION.md sec. 3).
 *
 * Units (docs/INTERFACE.md): length unit = spec->unit_length_m (10 nm at
 * scaling factor 1); mass unit = a sphere of diameter 1 at the material
 * density, so a disk of diameter D has mass D^3 (the paper's sphere masses);
 * energy unit = k_B * 300 K, so kT = T / 300 (1 at the paper's 300 K); the
 * time unit follows: length * sqrt(mass / energy).
 *
 * Velocities, invariants on return:
 *   - total momentum is zero to rounding (|P| <= ~1e-15 * sum m |v|);
 *   - the kinetic energy is exactly (to rounding) sum_i 3/2 kT, the value it
 *     has when every disk moves at the paper's speed sqrt(3 kT / m) (its 3D
 *     formula: in 2D that is a kinetic temperature of 1.5 T, reported, not
 *     corrected);
 *   - directions are uniform; disks of equal size are paired with opposite
 *     velocities (the paper's momentum trick, exact for equal masses), and
 *     whatever momentum is left (odd disk out, unequal sizes) is removed as a
 *     centre-of-mass velocity, after which the kinetic energy is restored by
 *     one common factor (which keeps the momentum zero).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pop.h"

void hdmd_pop_units_of(const hdmd_pop_spec *spec, hdmd_pop_units *u)
{
    u->length_m = spec->unit_length_m;
    u->mass_kg = spec->density_kg_m3 * (HDMD_POP_PI / 6.0) * pow(spec->unit_length_m, 3);
    u->energy_J = HDMD_POP_BOLTZMANN * HDMD_POP_T_REF;
    u->time_s = u->length_m * sqrt(u->mass_kg / u->energy_J);
    u->kT = spec->temperature_K / HDMD_POP_T_REF;
}

typedef struct {
    double d;
    size_t i;
} by_size;

static int by_size_asc(const void *a, const void *b)
{
    const by_size *p = a, *q = b;
    if (p->d != q->d) return p->d < q->d ? -1 : 1;
    return (p->i > q->i) - (p->i < q->i);
}

/* Subtract the centre-of-mass velocity; sums in long double so that the
 * residual is set by the final rounding of each velocity, not by the sum. */
static void remove_drift(size_t n, const double *m, double *vx, double *vy)
{
    long double px = 0, py = 0, mt = 0;
    for (size_t i = 0; i < n; i++) {
        px += (long double)m[i] * vx[i];
        py += (long double)m[i] * vy[i];
        mt += m[i];
    }
    double cx = (double)(px / mt), cy = (double)(py / mt);
    for (size_t i = 0; i < n; i++) {
        vx[i] -= cx;
        vy[i] -= cy;
    }
}

int hdmd_pop_velocities(size_t n, const double *d, const double *m, double kT, hdmd_rng *rng, double *vx, double *vy,
                        char *err, size_t errlen)
{
    if (n < 2) {
        snprintf(err, errlen, "count: %zu disk(s): zero momentum needs at least 2", n);
        return HDMD_EINVAL;
    }
    by_size *o = malloc(n * sizeof *o);
    if (!o) {
        snprintf(err, errlen, "out of memory for %zu disks", n);
        return HDMD_ENOMEM;
    }
    for (size_t i = 0; i < n; i++) o[i].d = d[i], o[i].i = i;
    qsort(o, n, sizeof *o, by_size_asc);
    long double ke_target = 0;
    for (size_t k = 0; k < n;) {
        size_t i = o[k].i;
        double ux, uy, s = sqrt(3.0 * kT / m[i]);
        hdmd_rng_direction(rng, &ux, &uy);
        vx[i] = s * ux;
        vy[i] = s * uy;
        ke_target += 0.5L * m[i] * s * s;
        if (k + 1 < n && o[k + 1].d == o[k].d) {
            size_t j = o[k + 1].i; /* equal size, equal mass: exact cancellation */
            vx[j] = -vx[i];
            vy[j] = -vy[i];
            ke_target += 0.5L * m[j] * s * s;
            k += 2;
        } else {
            k += 1;
        }
    }
    free(o);
    remove_drift(n, m, vx, vy);
    long double ke = 0;
    for (size_t i = 0; i < n; i++) ke += 0.5L * m[i] * ((long double)vx[i] * vx[i] + (long double)vy[i] * vy[i]);
    if (!(ke > 0)) {
        snprintf(err, errlen, "velocities: no kinetic energy left after removing the drift");
        return HDMD_ESTATE;
    }
    double f = (double)sqrtl(ke_target / ke);
    for (size_t i = 0; i < n; i++) {
        vx[i] *= f;
        vy[i] *= f;
    }
    /* the scaling rounds each component anew: remove what that left */
    remove_drift(n, m, vx, vy);
    return 0;
}
