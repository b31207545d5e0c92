/* observe/gr.c -- pair correlation g(r) of disk centres.
 *
 * g(r) = <pairs with distance in [r, r + dr)> / (N (N - 1) / (2 A) * pi ((r + dr)^2 - r^2)),
 * averaged over samples; each pair counted once, minimum image, r < rmax <=
 * min(Lx, Ly) / 2 so the minimum image is the only one within reach.  Pairs
 * are found with the independent grid of check/grid.c (centres inserted as
 * points, cells of side rmax): O(N) per sample at fixed density.
 *
 * Monodisperse systems: the contact value g(sigma+) is the linear fit to the
 * first four bins entirely beyond sigma, evaluated at sigma, and the pressure
 * it implies is Z = 1 + 2 eta g(sigma+) (2D, eta = area fraction).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/atomic.h"
#include "observe/observe.h"
#include "io/json.h"

int hdmd_gr_init(hdmd_gr *g, const hdmd_state *st, double rmax, size_t nbins, char *err, size_t errlen)
{
    memset(g, 0, sizeof *g);
    double half = 0.5 * (st->lx < st->ly ? st->lx : st->ly);
    if (rmax <= 0) {
        double mean = 0;
        for (size_t i = 0; i < st->n; i++) mean += 2.0 * (double)st->radius[i];
        mean = st->n ? mean / (double)st->n : 1.0;
        rmax = 5.0 * mean;
        if (rmax > half) rmax = half;
    }
    if (!isfinite(rmax) || rmax > half) {
        snprintf(err, errlen, "gr range = %g must be at most half the shorter box side (%g)", rmax, half);
        return HDMD_EINVAL;
    }
    if (nbins < 1 || nbins > 1000000) {
        snprintf(err, errlen, "gr bins = %zu must be in 1 .. 1000000", nbins);
        return HDMD_EINVAL;
    }
    g->nbins = nbins;
    g->rmax = rmax;
    g->dr = rmax / (double)nbins;
    g->n = st->n;
    g->count = calloc(nbins, sizeof *g->count);
    if (!g->count) {
        snprintf(err, errlen, "out of memory (g(r))");
        return HDMD_ENOMEM;
    }
    g->sigma = st->n ? 2.0 * (double)st->radius[0] : 0;
    for (size_t i = 1; i < st->n; i++)
        if (st->radius[i] != st->radius[0]) {
            g->sigma = 0;
            break;
        }
    g->area_fraction = hdmd_state_area_fraction(st);
    return HDMD_OK;
}

typedef struct {
    hdmd_gr *g;
    const hdmd_state *st;
    size_t i;
    double xi, yi;
} gr_ctx;

static int gr_visit(void *vctx, size_t j)
{
    gr_ctx *c = vctx;
    if (j <= c->i) return 0;
    const hdmd_state *st = c->st;
    double dx = hdmd_wrap_delta((double)st->x[j] - c->xi, st->lx);
    double dy = hdmd_wrap_delta((double)st->y[j] - c->yi, st->ly);
    double r = sqrt(dx * dx + dy * dy);
    double b = floor(r / c->g->dr);
    if (b < (double)c->g->nbins) c->g->count[(size_t)b] += 1;
    return 0;
}

int hdmd_gr_add(hdmd_gr *g, const hdmd_state *st, char *err, size_t errlen)
{
    if (st->n != g->n) {
        snprintf(err, errlen, "gr: state has %zu disks, expected %zu", st->n, g->n);
        return HDMD_EINVAL;
    }
    hdmd_grid *grid;
    int rc = hdmd_grid_create(&grid, st->lx, st->ly, g->rmax, err, errlen);
    if (rc) return rc;
    for (size_t i = 0; i < st->n; i++)
        if ((rc = hdmd_grid_insert(grid, i, (double)st->x[i], (double)st->y[i], 0.0))) {
            hdmd_grid_free(grid);
            snprintf(err, errlen, "out of memory (g(r) grid)");
            return rc;
        }
    gr_ctx c = { g, st, 0, 0, 0 };
    for (size_t i = 0; i < st->n; i++) {
        c.i = i;
        c.xi = (double)st->x[i];
        c.yi = (double)st->y[i];
        hdmd_grid_query(grid, c.xi, c.yi, g->rmax, gr_visit, &c);
    }
    hdmd_grid_free(grid);
    g->norm += (double)st->n * ((double)st->n - 1.0) / (2.0 * st->lx * st->ly);
    g->samples++;
    return HDMD_OK;
}

static double gr_value(const hdmd_gr *g, size_t k)
{
    double r0 = (double)k * g->dr, r1 = r0 + g->dr;
    double shell = HDMD_PI * (r1 * r1 - r0 * r0);
    return g->norm > 0 ? g->count[k] / (g->norm * shell) : NAN;
}

double hdmd_gr_contact(const hdmd_gr *g)
{
    if (!(g->sigma > 0) || g->samples == 0) return NAN;
    size_t k0 = (size_t)ceil(g->sigma / g->dr - 1e-9);
    if (k0 + 4 > g->nbins) return NAN;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t k = k0; k < k0 + 4; k++) {
        double r = ((double)k + 0.5) * g->dr, y = gr_value(g, k);
        sx += r;
        sy += y;
        sxx += r * r;
        sxy += r * y;
    }
    double slope = (4 * sxy - sx * sy) / (4 * sxx - sx * sx);
    double icpt = (sy - slope * sx) / 4;
    return icpt + slope * g->sigma;
}

int hdmd_gr_write(const hdmd_gr *g, const char *path, char *err, size_t errlen)
{
    FILE *f;
    char *tmp;
    int orc = hdmd_atomic_open(path, &f, &tmp, err, errlen);
    if (orc) return orc;
    hdmd_json j;
    hdmd_json_begin(&j, f);
    hdmd_json_str(&j, "observable", "gr");
    hdmd_json_int(&j, "samples", (long long)g->samples);
    hdmd_json_int(&j, "n", (long long)g->n);
    hdmd_json_num(&j, "r_max", g->rmax);
    hdmd_json_num(&j, "bin_width", g->dr);
    hdmd_json_num(&j, "area_fraction", g->area_fraction);
    if (g->sigma > 0) {
        double gc = hdmd_gr_contact(g);
        hdmd_json_num(&j, "sigma", g->sigma);
        hdmd_json_num(&j, "g_contact", gc);
        hdmd_json_num(&j, "pressure_Z_from_contact", 1.0 + 2.0 * g->area_fraction * gc);
    } else {
        hdmd_json_null(&j, "sigma");
        hdmd_json_null(&j, "g_contact");
        hdmd_json_null(&j, "pressure_Z_from_contact");
    }
    hdmd_json_open(&j, "r", '[');
    for (size_t k = 0; k < g->nbins; k++) hdmd_json_num(&j, NULL, ((double)k + 0.5) * g->dr);
    hdmd_json_close(&j, ']');
    hdmd_json_open(&j, "g", '[');
    for (size_t k = 0; k < g->nbins; k++) hdmd_json_num(&j, NULL, gr_value(g, k));
    hdmd_json_close(&j, ']');
    hdmd_json_open(&j, "pairs", '[');
    for (size_t k = 0; k < g->nbins; k++) hdmd_json_num(&j, NULL, g->count[k]);
    hdmd_json_close(&j, ']');
    hdmd_json_end(&j);
    int rc = hdmd_atomic_commit(f, tmp, path, err, errlen);
    free(tmp);
    return rc;
}

void hdmd_gr_free(hdmd_gr *g)
{
    free(g->count);
    memset(g, 0, sizeof *g);
}
