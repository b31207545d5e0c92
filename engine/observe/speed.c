/* observe/speed.c -- histogram of reduced speeds against 2D Maxwell-Boltzmann.
 *
 * u_i = |v_i| sqrt(m_i / kT), kT = KE / N (the kinetic temperature of each
 * sample, 2D).  In equilibrium every disk's u follows the Rayleigh density
 * p(u) = u exp(-u^2/2) with CDF 1 - exp(-u^2/2), whatever its mass, so one
 * histogram serves mono- and polydisperse systems.  Moments: <u^2> = 2,
 * <u^4> = 8, so <u^4> / <u^2>^2 = 2.
 *
 * Invariants: count[] sums to total - over; bins are [k du, (k+1) du),
 * du = umax / nbins; ks[] holds one Kolmogorov distance per sample.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/atomic.h"
#include "observe/observe.h"
#include "io/json.h"

static double rayleigh_cdf(double u) { return 1.0 - exp(-0.5 * u * u); }

int hdmd_speed_hist_init(hdmd_speed_hist *h, size_t nbins, double umax, char *err, size_t errlen)
{
    memset(h, 0, sizeof *h);
    if (nbins < 1 || nbins > 1000000) {
        snprintf(err, errlen, "velocity bins = %zu must be in 1 .. 1000000", nbins);
        return HDMD_EINVAL;
    }
    if (!(umax > 0) || !isfinite(umax)) {
        snprintf(err, errlen, "velocity range = %g must be positive", umax);
        return HDMD_EINVAL;
    }
    h->nbins = nbins;
    h->umax = umax;
    h->count = calloc(nbins, sizeof *h->count);
    h->scratch = calloc(nbins, sizeof *h->scratch);
    if (!h->count || !h->scratch) {
        hdmd_speed_hist_free(h);
        snprintf(err, errlen, "out of memory (velocity histogram)");
        return HDMD_ENOMEM;
    }
    return HDMD_OK;
}

/* Kolmogorov distance of binned counts c[] (total tot, over beyond range). */
static double ks_binned(const double *c, size_t nbins, double du, double tot)
{
    if (!(tot > 0)) return NAN;
    double cum = 0, d = 0;
    for (size_t k = 0; k < nbins; k++) {
        cum += c[k];
        double e = fabs(cum / tot - rayleigh_cdf((double)(k + 1) * du));
        if (e > d) d = e;
    }
    return d;
}

int hdmd_speed_hist_add(hdmd_speed_hist *h, const hdmd_state *st, char *err, size_t errlen)
{
    if (st->n == 0) return HDMD_OK;
    double ke = 0;
    for (size_t i = 0; i < st->n; i++)
        ke +=
            0.5 * (double)st->mass[i] * ((double)st->vx[i] * (double)st->vx[i] + (double)st->vy[i] * (double)st->vy[i]);
    double kT = ke / (double)st->n;
    if (!(kT > 0) || !isfinite(kT)) {
        snprintf(err, errlen, "velocity: kinetic temperature %g is not positive and finite", kT);
        return HDMD_ESTATE;
    }
    const double du = h->umax / (double)h->nbins;
    memset(h->scratch, 0, h->nbins * sizeof *h->scratch);
    double over = 0;
    for (size_t i = 0; i < st->n; i++) {
        double v2 = (double)st->vx[i] * (double)st->vx[i] + (double)st->vy[i] * (double)st->vy[i];
        double u2 = v2 * (double)st->mass[i] / kT;
        double u = sqrt(u2);
        h->m2 += u2;
        h->m4 += u2 * u2;
        double b = floor(u / du);
        if (b < (double)h->nbins) h->scratch[(size_t)b] += 1;
        else over += 1;
    }
    for (size_t k = 0; k < h->nbins; k++) h->count[k] += h->scratch[k];
    h->over += over;
    h->total += (double)st->n;
    h->samples++;
    if (h->nks == h->capks) {
        size_t cap = h->capks ? 2 * h->capks : 64;
        double *a = realloc(h->ks, cap * sizeof *a);
        if (!a) goto oom;
        h->ks = a;
        double *b = realloc(h->ks_time, cap * sizeof *b);
        if (!b) goto oom;
        h->ks_time = b;
        h->capks = cap;
    }
    h->ks[h->nks] = ks_binned(h->scratch, h->nbins, du, (double)st->n);
    h->ks_time[h->nks] = st->time;
    h->nks++;
    return HDMD_OK;
oom:
    snprintf(err, errlen, "out of memory (velocity samples)");
    return HDMD_ENOMEM;
}

double hdmd_speed_hist_ks(const hdmd_speed_hist *h)
{
    return ks_binned(h->count, h->nbins, h->umax / (double)h->nbins, h->total);
}

int hdmd_speed_hist_write(const hdmd_speed_hist *h, const char *path, char *err, size_t errlen)
{
    FILE *f;
    char *tmp;
    int orc = hdmd_atomic_open(path, &f, &tmp, err, errlen);
    if (orc) return orc;
    const double du = h->umax / (double)h->nbins;
    hdmd_json j;
    hdmd_json_begin(&j, f);
    hdmd_json_str(&j, "observable", "velocity");
    hdmd_json_str(&j, "variable", "reduced speed u = |v| sqrt(m / kT_kin), kT_kin = KE / N");
    hdmd_json_str(&j, "reference", "2D Maxwell-Boltzmann (Rayleigh): p(u) = u exp(-u^2/2)");
    hdmd_json_int(&j, "samples", (long long)h->samples);
    hdmd_json_num(&j, "values", h->total);
    hdmd_json_num(&j, "bin_width", du);
    hdmd_json_num(&j, "u_max", h->umax);
    hdmd_json_num(&j, "beyond_range", h->over);
    double m2 = h->total > 0 ? h->m2 / h->total : NAN, m4 = h->total > 0 ? h->m4 / h->total : NAN;
    hdmd_json_num(&j, "mean_u2", m2);
    hdmd_json_num(&j, "mean_u4", m4);
    hdmd_json_num(&j, "kurtosis_ratio", m4 / (m2 * m2));
    hdmd_json_num(&j, "kurtosis_ratio_expected", 2.0);
    hdmd_json_num(&j, "ks_distance", hdmd_speed_hist_ks(h));
    hdmd_json_open(&j, "u_lo", '[');
    for (size_t k = 0; k < h->nbins; k++) hdmd_json_num(&j, NULL, (double)k * du);
    hdmd_json_close(&j, ']');
    hdmd_json_open(&j, "count", '[');
    for (size_t k = 0; k < h->nbins; k++) hdmd_json_num(&j, NULL, h->count[k]);
    hdmd_json_close(&j, ']');
    hdmd_json_open(&j, "density", '[');
    for (size_t k = 0; k < h->nbins; k++) hdmd_json_num(&j, NULL, h->total > 0 ? h->count[k] / (h->total * du) : NAN);
    hdmd_json_close(&j, ']');
    /* the reference density averaged over each bin (CDF difference / du) */
    hdmd_json_open(&j, "density_mb", '[');
    for (size_t k = 0; k < h->nbins; k++)
        hdmd_json_num(&j, NULL, (rayleigh_cdf((double)(k + 1) * du) - rayleigh_cdf((double)k * du)) / du);
    hdmd_json_close(&j, ']');
    hdmd_json_open(&j, "ks_by_sample", '[');
    for (size_t k = 0; k < h->nks; k++) hdmd_json_num(&j, NULL, h->ks[k]);
    hdmd_json_close(&j, ']');
    hdmd_json_open(&j, "time_by_sample", '[');
    for (size_t k = 0; k < h->nks; k++) hdmd_json_num(&j, NULL, h->ks_time[k]);
    hdmd_json_close(&j, ']');
    hdmd_json_end(&j);
    int rc = hdmd_atomic_commit(f, tmp, path, err, errlen);
    free(tmp);
    return rc;
}

void hdmd_speed_hist_free(hdmd_speed_hist *h)
{
    free(h->count);
    free(h->scratch);
    free(h->ks);
    free(h->ks_time);
    memset(h, 0, sizeof *h);
}
