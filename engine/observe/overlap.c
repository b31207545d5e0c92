/* observe/overlap.c -- overlaps sampled over a run.
 *
 * At each sample every pair with depth = r_i + r_j - d > 0 is found with the
 * independent grid of check/grid.c (disks inserted with their radii, so two
 * disks that overlap share a cell) and counted at relative depths
 * depth / (r_i + r_j) > 0, 1e-12, 1e-9, 1e-6, 1e-3.  The deepest overlap,
 * absolute and relative, is kept per sample and over the run.
 *
 * Invariants: pairs[s * HDMD_OVERLAP_LEVELS + k] is non-increasing in k;
 * max_* are the maxima over the samples taken.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/atomic.h"
#include "observe/observe.h"
#include "io/json.h"

double hdmd_overlap_level(int k)
{
    switch (k) {
    case 0: return 0.0;
    case 1: return 1e-12;
    case 2: return 1e-9;
    case 3: return 1e-6;
    default: return 1e-3;
    }
}

void hdmd_overlap_init(hdmd_overlap_series *o) { memset(o, 0, sizeof *o); }

typedef struct {
    const hdmd_state *st;
    size_t i;
    double xi, yi;
    double deepest, deepest_rel;
    long long pairs[HDMD_OVERLAP_LEVELS];
} ov_ctx;

static int ov_visit(void *vctx, size_t j)
{
    ov_ctx *c = vctx;
    if (j <= c->i) return 0;
    const hdmd_state *st = c->st;
    double dx = hdmd_wrap_delta((double)st->x[j] - c->xi, st->lx);
    double dy = hdmd_wrap_delta((double)st->y[j] - c->yi, st->ly);
    double s = (double)st->radius[c->i] + (double)st->radius[j];
    double depth = s - sqrt(dx * dx + dy * dy);
    if (!(depth > 0)) return 0;
    double rel = depth / s;
    if (depth > c->deepest) c->deepest = depth;
    if (rel > c->deepest_rel) c->deepest_rel = rel;
    for (int k = 0; k < HDMD_OVERLAP_LEVELS; k++)
        if (rel > hdmd_overlap_level(k)) c->pairs[k]++;
    return 0;
}

static double wrap_into(double x, double l)
{
    x = fmod(x, l);
    if (x < 0) x += l;
    return x >= l ? 0 : x;
}

int hdmd_overlap_add(hdmd_overlap_series *o, const hdmd_state *st, long long collisions, char *err, size_t errlen)
{
    if (o->samples == o->cap) {
        size_t cap = o->cap ? 2 * o->cap : 64;
        double *t = realloc(o->time, cap * sizeof *t);
        if (!t) goto oom;
        o->time = t;
        double *d = realloc(o->deepest, cap * sizeof *d);
        if (!d) goto oom;
        o->deepest = d;
        double *dr = realloc(o->deepest_rel, cap * sizeof *dr);
        if (!dr) goto oom;
        o->deepest_rel = dr;
        long long *c = realloc(o->collisions, cap * sizeof *c);
        if (!c) goto oom;
        o->collisions = c;
        long long *p = realloc(o->pairs, cap * HDMD_OVERLAP_LEVELS * sizeof *p);
        if (!p) goto oom;
        o->pairs = p;
        o->cap = cap;
    }
    ov_ctx c;
    memset(&c, 0, sizeof c);
    c.st = st;
    if (st->n >= 2) {
        double mean = 0;
        for (size_t i = 0; i < st->n; i++) mean += 2.0 * (double)st->radius[i];
        mean /= (double)st->n;
        double cell = mean, minside = sqrt(st->lx * st->ly / (double)st->n) * 0.25;
        if (cell < minside) cell = minside;
        hdmd_grid *g;
        int rc = hdmd_grid_create(&g, st->lx, st->ly, cell, err, errlen);
        if (rc) return rc;
        for (size_t i = 0; i < st->n; i++)
            if (hdmd_grid_insert(g, i, wrap_into((double)st->x[i], st->lx), wrap_into((double)st->y[i], st->ly),
                                 (double)st->radius[i])) {
                hdmd_grid_free(g);
                goto oom;
            }
        for (size_t i = 0; i < st->n; i++) {
            c.i = i;
            c.xi = wrap_into((double)st->x[i], st->lx);
            c.yi = wrap_into((double)st->y[i], st->ly);
            hdmd_grid_query(g, c.xi, c.yi, (double)st->radius[i], ov_visit, &c);
        }
        hdmd_grid_free(g);
    }
    size_t s = o->samples++;
    o->time[s] = st->time;
    o->collisions[s] = collisions;
    o->deepest[s] = c.deepest;
    o->deepest_rel[s] = c.deepest_rel;
    for (int k = 0; k < HDMD_OVERLAP_LEVELS; k++) {
        o->pairs[s * HDMD_OVERLAP_LEVELS + (size_t)k] = c.pairs[k];
        if (c.pairs[k] > o->max_pairs[k]) o->max_pairs[k] = c.pairs[k];
    }
    if (c.deepest > o->max_depth) o->max_depth = c.deepest;
    if (c.deepest_rel > o->max_depth_rel) o->max_depth_rel = c.deepest_rel;
    return HDMD_OK;
oom:
    snprintf(err, errlen, "out of memory (overlap samples)");
    return HDMD_ENOMEM;
}

int hdmd_overlap_write(const hdmd_overlap_series *o, const char *path, char *err, size_t errlen)
{
    FILE *f;
    char *tmp;
    int orc = hdmd_atomic_open(path, &f, &tmp, err, errlen);
    if (orc) return orc;
    hdmd_json j;
    hdmd_json_begin(&j, f);
    hdmd_json_str(&j, "observable", "overlap");
    hdmd_json_int(&j, "samples", (long long)o->samples);
    hdmd_json_num(&j, "max_depth", o->max_depth);
    hdmd_json_num(&j, "max_depth_rel", o->max_depth_rel);
    hdmd_json_open(&j, "levels_rel", '[');
    for (int k = 0; k < HDMD_OVERLAP_LEVELS; k++) hdmd_json_num(&j, NULL, hdmd_overlap_level(k));
    hdmd_json_close(&j, ']');
    hdmd_json_open(&j, "max_pairs", '[');
    for (int k = 0; k < HDMD_OVERLAP_LEVELS; k++) hdmd_json_int(&j, NULL, o->max_pairs[k]);
    hdmd_json_close(&j, ']');
    hdmd_json_open(&j, "series", '[');
    for (size_t s = 0; s < o->samples; s++) {
        hdmd_json_open(&j, NULL, '{');
        hdmd_json_int(&j, "collisions", o->collisions[s]);
        hdmd_json_num(&j, "time", o->time[s]);
        hdmd_json_num(&j, "deepest", o->deepest[s]);
        hdmd_json_num(&j, "deepest_rel", o->deepest_rel[s]);
        hdmd_json_open(&j, "pairs", '[');
        for (int k = 0; k < HDMD_OVERLAP_LEVELS; k++)
            hdmd_json_int(&j, NULL, o->pairs[s * HDMD_OVERLAP_LEVELS + (size_t)k]);
        hdmd_json_close(&j, ']');
        hdmd_json_close(&j, '}');
    }
    hdmd_json_close(&j, ']');
    hdmd_json_end(&j);
    int rc = hdmd_atomic_commit(f, tmp, path, err, errlen);
    free(tmp);
    return rc;
}

void hdmd_overlap_free(hdmd_overlap_series *o)
{
    free(o->time);
    free(o->deepest);
    free(o->deepest_rel);
    free(o->collisions);
    free(o->pairs);
    memset(o, 0, sizeof *o);
}
