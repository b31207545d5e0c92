/* populations/compress.c -- dense packings that random insertion cannot reach
 * (Table 1 row 4 at area fraction 0.865), by growth under event-driven MD.
 *
 * Method ("grow at rest points", an honest discrete relative of
 * Lubachevsky-Stillinger):
 *   1. every radius is shrunk by one common length (at most halving it), the
 *      least for which random sequential insertion places them all;
 *   2. the engine runs (generalized method, so disks may change size and
 *      cross from the small to the large path at run time) for a fixed
 *      number of collisions, then stops;
 *   3. at that instant each disk's free gap h_i = min_j (d_ij - r_i - r_j) is
 *      measured on the independent grid, and the disk grows by
 *      min(alpha h_i, beta r_target_i, r_target_i - r_i) with alpha < 1/2
 *      (hdmd_sim_set_radii), and steps 2-3 repeat until every disk has its
 *      target size.
 *   Per-disk rather than common-factor growth, because the smallest gap of
 *   all pairs at an instant is ~1/N of a typical one: a common factor would
 *   need ~N times more steps.
 *
 * Invariants:
 *   - growth never creates an overlap: for a pair (i, j), the growths add up
 *     to at most alpha (h_i + h_j) <= 2 alpha d_gap(i, j) < d_gap(i, j); each
 *     step's gap measurement doubles as an independent check that the engine
 *     left no overlap (a negative gap beyond rounding stops the run);
 *   - disks grow to r_target (1 + inflate), a hair above their target, so that
 *     with the true radii every pair keeps a relative gap >= ~inflate; the
 *     final positions are checked strictly against the true target radii;
 *   - the effort is bounded (collisions), and running out of it, or a stall,
 *     is a failure that reports the area fraction reached: never a state with
 *     wrong sizes;
 *   - velocities and masses during compression are a device (all masses 1,
 *     all speeds 1, so that large disks rearrange as fast as small ones); the
 *     caller assigns the physical ones afterwards (setup.c).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pop.h"

/* An overlap beyond max(CONTACT_REL * (r_i + r_j), pos_tol) is a real one,
 * not the rounding of a contact; pos_tol = 64 ulp of the largest coordinate
 * in the engine's precision (float builds round positions to ~1e-5). */
#define CONTACT_REL 1e-9
#define REAL_EPS (sizeof(hdmd_real) == sizeof(float) ? 1.1920929e-7 : 2.220446049250313e-16)

/* ---- per-disk gaps on the independent grid ------------------------------ */
typedef struct {
    const hdmd_state *st;
    size_t i;
    double h, worst; /* smallest gap, worst overlap beyond tolerance */
    double tol;      /* absolute contact tolerance                  */
    size_t wj;
} gap_ctx;

static int gap_visit(void *vc, size_t j)
{
    gap_ctx *c = vc;
    if (j == c->i) return 0;
    const hdmd_state *st = c->st;
    double dx = hdmd_wrap_delta((double)st->x[j] - (double)st->x[c->i], st->lx);
    double dy = hdmd_wrap_delta((double)st->y[j] - (double)st->y[c->i], st->ly);
    double s = (double)st->radius[c->i] + (double)st->radius[j];
    double g = sqrt(dx * dx + dy * dy) - s;
    if (g < c->h) c->h = g;
    double tol = CONTACT_REL * s > c->tol ? CONTACT_REL * s : c->tol;
    if (g < -tol && g / s < c->worst) {
        c->worst = g / s;
        c->wj = j;
    }
    return 0;
}

/* h[i] = min(cap[i], gaps of i) for every i with cap[i] > 0.  Returns
 * HDMD_ESTATE (message in err) if any pair overlaps by more than rounding. */
static int disk_gaps(const hdmd_state *st, const double *cap, double *h, double *rtmp, double pos_tol, char *err,
                     size_t errlen)
{
    for (size_t i = 0; i < st->n; i++) rtmp[i] = (double)st->radius[i];
    hdmd_grid *g;
    int rc = hdmd_grid_create(&g, st->lx, st->ly, hdmd_pop_grid_cell(st->lx, st->ly, st->n, rtmp), err, errlen);
    if (rc) return rc;
    for (size_t i = 0; i < st->n && !rc; i++)
        if (hdmd_grid_insert(g, i, (double)st->x[i], (double)st->y[i], rtmp[i])) {
            snprintf(err, errlen, "out of memory in the gap grid");
            rc = HDMD_ENOMEM;
        }
    gap_ctx c = { st, 0, 0, 0, 0, 0 };
    for (size_t i = 0; i < st->n && !rc; i++) {
        if (!(cap[i] > 0)) continue;
        c.i = i;
        c.h = cap[i];
        c.worst = 0;
        c.tol = pos_tol;
        hdmd_grid_query(g, (double)st->x[i], (double)st->y[i], rtmp[i] + cap[i], gap_visit, &c);
        /* contact is exact only to rounding; anything beyond is a real overlap */
        if (c.worst < 0) {
            snprintf(err, errlen,
                     "compression: disks %zu and %zu overlap by %.3g of their radii "
                     "after the engine ran: stopping",
                     i, c.wj, -c.worst);
            rc = HDMD_ESTATE;
        }
        h[i] = c.h > 0 ? c.h : 0;
    }
    hdmd_grid_free(g);
    return rc;
}

static double median_radius(size_t n, const double *r)
{
    double *d = malloc(n * sizeof *d);
    if (!d) return r[0];
    memcpy(d, r, n * sizeof *d);
    qsort(d, n, sizeof *d, hdmd_pop_cmp_double);
    double med = d[n / 2];
    free(d);
    return med;
}

/* Cell side of the generalized method during compression: the smallest power
 * of two above the median target diameter, so the common disks take the
 * small (3x3) path and the cell count stays near the disk count (for Table 1,
 * side 1 = scale 1: the paper's cells). */
static double cell_side(size_t n, const double *r)
{
    double med = 2.0 * median_radius(n, r);
    double c = 1.0;
    while (c <= med) c *= 2.0;
    while (c / 2.0 > med) c /= 2.0;
    return c;
}

int hdmd_pop_compress(double lx, double ly, size_t n, const double *r, hdmd_rng *rng, const hdmd_pop_compress_opts *opt,
                      double *x, double *y, hdmd_pop_compress_stats *stats, char *err, size_t errlen)
{
    const double t0 = hdmd_pop_seconds();
    memset(stats, 0, sizeof *stats);
    const double alpha = 0.45; /* < 1/2: two neighbours never meet   */
    const double beta = 0.02;  /* gentleness: max relative growth per step */
    const double pos_tol = 64.0 * REAL_EPS * (lx > ly ? lx : ly);
    double rmin = r[0];
    for (size_t i = 1; i < n; i++)
        if (r[i] < rmin) rmin = r[i];
    /* twice the contact tolerance of the smallest pair, and no less than 1e-10 */
    double inflate = 2.0 * pos_tol / (2.0 * rmin);
    if (inflate < 1e-10) inflate = 1e-10;
    /* collisions between growth steps: 0.1 per disk measured fastest for
     * row 4 (fewer: the gaps have no time to reopen; more: wasted EDMD) */
    const int64_t per_step = (int64_t)(0.1 * (double)n) + 1;
    const int64_t max_coll = opt->max_collisions > 0 ? opt->max_collisions : (int64_t)(4000.0 * (double)n) + 10000000;
    /* rebuild the simulation now and then: each new radius of a large disk
     * adds a geometry to the engine's cache, which is never pruned and is
     * searched linearly */
    const int64_t rebuild_after = 2048; /* large-disk resizes */

    const double box = lx * ly;
    double a_target = 0;
    for (size_t i = 0; i < n; i++) a_target += HDMD_POP_PI * r[i] * r[i];
    stats->fraction_target = a_target / box;

    double *rt = malloc(n * sizeof *rt), *rc = malloc(n * sizeof *rc), *cap = malloc(n * sizeof *cap);
    double *h = malloc(n * sizeof *h), *rtmp = malloc(n * sizeof *rtmp);
    hdmd_state st;
    int have_state = 0, ret = 0;
    hdmd_sim *sim = NULL;
    if (!rt || !rc || !cap || !h || !rtmp) {
        snprintf(err, errlen, "out of memory for %zu disks", n);
        ret = HDMD_ENOMEM;
        goto done;
    }
    /* in the stored precision, so that "at target" is an exact comparison */
    for (size_t i = 0; i < n; i++) rt[i] = (double)(hdmd_real)(r[i] * (1.0 + inflate));

    /* 1. insertion of shrunk disks.  Every disk loses the same length delta
     * (but at most half its radius): growth is limited by absolute gaps, so
     * equal absolute deficits let all sizes arrive together, and large disks,
     * which random insertion places well, start near their size.  delta
     * starts at half the median radius and grows until insertion succeeds;
     * a common factor (the Lubachevsky-Stillinger start) is the last resort. */
    double delta = 0.5 * median_radius(n, r);
    hdmd_pop_insert_stats is;
    ret = 1;
    for (int tries = 0; tries < 12 && ret == 1; tries++, delta *= 1.5) {
        for (size_t i = 0; i < n; i++) {
            double v = rt[i] - delta;
            rc[i] = (double)(hdmd_real)(v > 0.5 * rt[i] ? v : 0.5 * rt[i]);
        }
        ret = hdmd_pop_insert(lx, ly, n, rc, rng, 10000, 200 * (uint64_t)n + 1000000, x, y, &is, err, errlen);
        stats->shrink_delta = delta;
    }
    for (double f = 0.5; ret == 1 && f > 0.05; f *= 0.8) {
        for (size_t i = 0; i < n; i++) rc[i] = (double)(hdmd_real)(f * rt[i]);
        ret = hdmd_pop_insert(lx, ly, n, rc, rng, 10000, 200 * (uint64_t)n + 1000000, x, y, &is, err, errlen);
        stats->shrink_delta = 0;
        stats->shrink = f;
    }
    if (ret) goto done;

    /* 2. the working state: positions, shrunk radii, unit masses and speeds */
    if ((ret = hdmd_state_alloc(&st, n, err, errlen))) goto done;
    have_state = 1;
    st.lx = lx;
    st.ly = ly;
    const double cell = cell_side(n, r);
    stats->scale = 1.0 / cell;
    for (size_t i = 0; i < n; i++) {
        double ux, uy;
        hdmd_rng_direction(rng, &ux, &uy);
        st.id[i] = (int64_t)i;
        st.x[i] = (hdmd_real)x[i];
        st.y[i] = (hdmd_real)y[i];
        st.vx[i] = (hdmd_real)ux;
        st.vy[i] = (hdmd_real)uy;
        st.radius[i] = (hdmd_real)rc[i];
        st.mass[i] = 1;
        if (2.0 * rc[i] < cell && 2.0 * r[i] >= cell) stats->crossed_unit++;
    }
    stats->fraction_initial = hdmd_state_area_fraction(&st);
    hdmd_options o;
    hdmd_options_default(&o);
    o.method = HDMD_GENERALIZED;
    o.scale = stats->scale;
    o.observe_pressure = 0;

    /* 3. alternate EDMD and growth */
    double last_print = t0, phi = stats->fraction_initial;
    double phi_hist[8] = { 0 };
    int64_t since_rebuild = rebuild_after;
    for (int64_t step = 0;; step++) {
        if (since_rebuild >= rebuild_after) {
            if (sim) {
                hdmd_sim_sync(sim, &st);
                hdmd_sim_free(sim);
                sim = NULL;
            }
            st.time = 0;
            if ((ret = hdmd_sim_create(&sim, &st, &o, err, errlen))) goto done;
            since_rebuild = 0;
        }
        hdmd_counters cn0, cn1;
        hdmd_sim_counters(sim, &cn0);
        if ((ret = hdmd_sim_run(sim, per_step, 0, err, errlen))) goto done;
        hdmd_sim_counters(sim, &cn1);
        stats->collisions += cn1.collisions - cn0.collisions;
        hdmd_sim_sync(sim, &st);
        size_t at = 0;
        for (size_t i = 0; i < n; i++) {
            double need = rt[i] - (double)st.radius[i];
            cap[i] = need > 0 ? need / alpha : 0;
            if (need <= 0) at++;
        }
        stats->at_target = at;
        stats->fraction_reached = phi = hdmd_state_area_fraction(&st);
        if (at == n) break;
        if ((ret = disk_gaps(&st, cap, h, rtmp, pos_tol, err, errlen))) goto done;
        for (size_t i = 0; i < n; i++) {
            double ri = (double)st.radius[i];
            rc[i] = ri;
            if (!(cap[i] > 0)) continue;
            double need = rt[i] - ri, g = alpha * h[i], lim = beta * rt[i];
            if (g >= need && lim >= need) rc[i] = rt[i]; /* exact target */
            else {
                double dr = g < lim ? g : lim;
                double nr = (double)(hdmd_real)(ri + dr);
                /* rounding to the stored precision must not eat into the gap */
                if (nr > ri + dr) nr = (double)(hdmd_real)ri;
                rc[i] = nr;
            }
        }
        /* few growing disks: resize them one by one (each rescans only
         * itself); many: all at once (one prediction pass for everybody) */
        size_t changed = 0;
        for (size_t i = 0; i < n; i++)
            if (rc[i] != (double)st.radius[i]) {
                changed++;
                since_rebuild += 2.0 * rc[i] >= cell;
            }
        if (changed * 8 < n) {
            for (size_t i = 0; i < n; i++)
                if (rc[i] != (double)st.radius[i] && (ret = hdmd_sim_set_radius(sim, i, rc[i], err, errlen))) goto done;
        } else if ((ret = hdmd_sim_set_radii(sim, rc, err, errlen))) goto done;
        stats->growth_steps++;
        if (opt->verify) {
            size_t wi, wj;
            double ov = hdmd_sim_max_overlap(sim, &wi, &wj);
            double tol = CONTACT_REL * (rc[wi] + rc[wj]);
            if (!(ov <= (tol > pos_tol ? tol : pos_tol))) {
                snprintf(err, errlen, "compression: growth step %lld left disks %zu and %zu overlapping by %.3g",
                         (long long)stats->growth_steps, wi, wj, ov);
                ret = HDMD_ESTATE;
                goto done;
            }
            stats->verified_steps++;
        }
        /* stall: no real progress over the last 8 x 64 steps */
        if (step % 64 == 0) {
            int k = (int)((step / 64) % 8);
            if (step >= 8 * 64 && phi - phi_hist[k] < 1e-6 * stats->fraction_target) {
                snprintf(err, errlen,
                         "compression stalled: area fraction %.6f reached of %.6f "
                         "(%zu of %zu disks at their target size) after %lld collisions, %.1f s",
                         phi, stats->fraction_target, at, n, (long long)stats->collisions, hdmd_pop_seconds() - t0);
                ret = 1;
                goto done;
            }
            phi_hist[k] = phi;
        }
        if (stats->collisions >= max_coll) {
            snprintf(err, errlen,
                     "compression: area fraction %.6f reached of %.6f "
                     "(%zu of %zu disks at their target size) within the bound of %lld collisions "
                     "(%.1f s); raise --max-compression-collisions",
                     phi, stats->fraction_target, at, n, (long long)max_coll, hdmd_pop_seconds() - t0);
            ret = 1;
            goto done;
        }
        double t = hdmd_pop_seconds();
        if (!opt->quiet && opt->progress_seconds > 0 && t - last_print >= opt->progress_seconds) {
            fprintf(stderr,
                    "generate: compression step %lld: area fraction %.6f of %.6f, "
                    "%zu/%zu disks at size, %lld collisions, %.1f s\n",
                    (long long)stats->growth_steps, phi, stats->fraction_target, at, n, (long long)stats->collisions,
                    t - t0);
            last_print = t;
        }
    }
    /* 4. the packing, checked strictly with the true target radii */
    for (size_t i = 0; i < n; i++) {
        x[i] = (double)st.x[i];
        y[i] = (double)st.y[i];
        st.radius[i] = (hdmd_real)r[i];
    }
    double gap;
    size_t wi, wj;
    if ((ret = hdmd_pop_min_gap(lx, ly, n, st.x, st.y, st.radius, &gap, &wi, &wj))) {
        snprintf(err, errlen, "out of memory in the final check");
        goto done;
    }
    if (!(gap >= HDMD_POP_GAP)) {
        snprintf(err, errlen,
                 "compression: final check failed: disks %zu and %zu at relative gap %.3g "
                 "(needed >= %.3g)",
                 wi, wj, gap, HDMD_POP_GAP);
        ret = HDMD_ESTATE;
        goto done;
    }
    stats->fraction_reached = hdmd_state_area_fraction(&st);
done:
    if (sim) hdmd_sim_free(sim);
    if (have_state) hdmd_state_free(&st);
    free(rt);
    free(rc);
    free(cap);
    free(h);
    free(rtmp);
    stats->seconds = hdmd_pop_seconds() - t0;
    return ret;
}
