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
 *      measured on the independent grid (again between events if nothing
 *      could grow: the run stopped at a collision, whose pair is in contact,
 *      and it held every growing disk; between_events), and the disk grows by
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
 * side 1 = scale 1: the paper's cells).  In a dilute box it is doubled until
 * the cells number at most 64 n + 4096 (Table 1's scenes have under 5 a disk,
 * so their cells do not change): two disks of D = 1 in a box of 47,383 had
 * 5.6e8 cells, rebuilt at every step (44 s), and in a box of 63,246 more
 * than the engine's 1e9 (make fuzz, session 14). */
static double cell_side(double lx, double ly, size_t n, const double *r)
{
    double med = 2.0 * median_radius(n, r);
    double c = 1.0;
    while (c <= med) c *= 2.0;
    while (c / 2.0 > med) c /= 2.0;
    while ((lx / c) * (ly / c) > 64.0 * (double)n + 4096.0) c *= 2.0;
    return c;
}

/* One compression: its settings, working arrays, state and simulation. */
typedef struct {
    double lx, ly;
    size_t n;
    const double *r;
    const hdmd_pop_compress_opts *opt;
    hdmd_pop_compress_stats *stats;
    double t0, alpha, beta, pos_tol, cell;
    int64_t per_step, max_coll;
    double *rt, *rc, *cap, *h, *rtmp; /* target, current, growth caps, gaps, scratch */
    hdmd_state st;
    int have_state;
    hdmd_sim *sim;
    hdmd_options o;
    char *err;
    size_t errlen;
} compressor;

/* 1. insertion of shrunk disks.  Every disk loses the same length delta (but
 * at most half its radius): growth is limited by absolute gaps, so equal
 * absolute deficits let all sizes arrive together, and large disks, which
 * random insertion places well, start near their size.  delta starts at half
 * the median radius and grows until insertion succeeds; a common factor (the
 * Lubachevsky-Stillinger start) is the last resort. */
static int shrunk_insert(compressor *k, hdmd_rng *rng, double *x, double *y)
{
    const size_t n = k->n;
    double delta = 0.5 * median_radius(n, k->r);
    hdmd_pop_insert_stats is;
    int ret = 1;
    for (int tries = 0; tries < 12 && ret == 1; tries++, delta *= 1.5) {
        for (size_t i = 0; i < n; i++) {
            double v = k->rt[i] - delta;
            k->rc[i] = (double)(hdmd_real)(v > 0.5 * k->rt[i] ? v : 0.5 * k->rt[i]);
        }
        ret = hdmd_pop_insert(k->lx, k->ly, n, k->rc, rng, 10000, 200 * (uint64_t)n + 1000000, x, y, &is, k->err,
                              k->errlen);
        k->stats->shrink_delta = delta;
    }
    for (double f = 0.5; ret == 1 && f > 0.05; f *= 0.8) {
        for (size_t i = 0; i < n; i++) k->rc[i] = (double)(hdmd_real)(f * k->rt[i]);
        ret = hdmd_pop_insert(k->lx, k->ly, n, k->rc, rng, 10000, 200 * (uint64_t)n + 1000000, x, y, &is, k->err,
                              k->errlen);
        k->stats->shrink_delta = 0;
        k->stats->shrink = f;
    }
    return ret;
}

/* 2. the working state: positions, shrunk radii, unit masses and speeds */
static int working_state(compressor *k, hdmd_rng *rng, const double *x, const double *y)
{
    const size_t n = k->n;
    int ret;
    if ((ret = hdmd_state_alloc(&k->st, n, k->err, k->errlen))) return ret;
    k->have_state = 1;
    k->st.lx = k->lx;
    k->st.ly = k->ly;
    k->cell = cell_side(k->lx, k->ly, n, k->r);
    k->stats->scale = 1.0 / k->cell;
    for (size_t i = 0; i < n; i++) {
        double ux, uy;
        hdmd_rng_direction(rng, &ux, &uy);
        k->st.id[i] = (int64_t)i;
        k->st.x[i] = (hdmd_real)x[i];
        k->st.y[i] = (hdmd_real)y[i];
        k->st.vx[i] = (hdmd_real)ux;
        k->st.vy[i] = (hdmd_real)uy;
        k->st.radius[i] = (hdmd_real)k->rc[i];
        k->st.mass[i] = 1;
        if (2.0 * k->rc[i] < k->cell && 2.0 * k->r[i] >= k->cell) k->stats->crossed_unit++;
    }
    k->stats->fraction_initial = hdmd_state_area_fraction(&k->st);
    hdmd_options_default(&k->o);
    k->o.method = HDMD_GENERALIZED;
    k->o.scale = k->stats->scale;
    k->o.observe_pressure = 0;
    return 0;
}

/* The new radii of one growth step: each growing disk by alpha of its gap,
 * at most beta of its target, exactly to the target when that is in reach.
 * Returns 2 when that is progress (a disk reaches its target or grows by
 * more than the position tolerance; less may be the rounding of a contact's
 * gap), 1 when disks grow by less, 0 when none grows. */
static int new_radii(compressor *k)
{
    int progress = 0;
    for (size_t i = 0; i < k->n; i++) {
        double ri = (double)k->st.radius[i];
        k->rc[i] = ri;
        if (!(k->cap[i] > 0)) continue;
        double need = k->rt[i] - ri, g = k->alpha * k->h[i], lim = k->beta * k->rt[i];
        if (g >= need && lim >= need) {
            k->rc[i] = k->rt[i]; /* exact target */
            progress = 2;
        } else {
            double dr = g < lim ? g : lim;
            /* rounding to the stored precision must not eat into the gap:
             * the largest stored value at most ri + dr.  Only float rounds
             * (double and long double hold ri + dr exactly); keeping ri
             * instead, as before, grew nothing for ever where every step
             * rounded up alike (two equal disks far apart). */
            hdmd_real nreal = (hdmd_real)(ri + dr);
#ifdef HDMD_PRECISION_FLOAT
            if ((double)nreal > ri + dr) nreal = nextafterf(nreal, 0.0f);
#endif
            double nr = (double)nreal;
            k->rc[i] = nr;
            if (nr - ri > k->pos_tol) progress = 2;
            else if (nr > ri && !progress) progress = 1;
        }
    }
    return progress;
}

/* The new radii into the simulation: few growing disks one by one (each
 * rescans only itself), many all at once (one prediction pass for everybody).
 * Counts the large-disk resizes towards the next rebuild. */
static int apply_radii(compressor *k, int64_t *since_rebuild)
{
    size_t changed = 0;
    int ret;
    for (size_t i = 0; i < k->n; i++)
        if (k->rc[i] != (double)k->st.radius[i]) {
            changed++;
            *since_rebuild += 2.0 * k->rc[i] >= k->cell;
        }
    if (changed * 8 < k->n) {
        for (size_t i = 0; i < k->n; i++)
            if (k->rc[i] != (double)k->st.radius[i] &&
                (ret = hdmd_sim_set_radius(k->sim, i, k->rc[i], k->err, k->errlen)))
                return ret;
    } else if ((ret = hdmd_sim_set_radii(k->sim, k->rc, k->err, k->errlen))) return ret;
    k->stats->growth_steps++;
    if (k->opt->verify) {
        size_t wi, wj;
        double ov = hdmd_sim_max_overlap(k->sim, &wi, &wj);
        double tol = CONTACT_REL * (k->rc[wi] + k->rc[wj]);
        if (!(ov <= (tol > k->pos_tol ? tol : k->pos_tol))) {
            snprintf(k->err, k->errlen, "compression: growth step %lld left disks %zu and %zu overlapping by %.3g",
                     (long long)k->stats->growth_steps, wi, wj, ov);
            return HDMD_ESTATE;
        }
        k->stats->verified_steps++;
    }
    return 0;
}

/* 1 (with err) when the compression stalled -- no real progress over the
 * last 8 x 64 steps -- or hit its effort bound; prints progress now and then. */
static int check_progress(compressor *k, int64_t step, double phi, size_t at, double *phi_hist, double *last_print)
{
    hdmd_pop_compress_stats *stats = k->stats;
    if (step % 64 == 0) {
        int q = (int)((step / 64) % 8);
        if (step >= 8 * 64 && phi - phi_hist[q] < 1e-6 * stats->fraction_target) {
            snprintf(k->err, k->errlen,
                     "compression stalled: area fraction %.6f reached of %.6f "
                     "(%zu of %zu disks at their target size) after %lld collisions, %.1f s",
                     phi, stats->fraction_target, at, k->n, (long long)stats->collisions, hdmd_pop_seconds() - k->t0);
            return 1;
        }
        phi_hist[q] = phi;
    }
    if (stats->collisions >= k->max_coll) {
        snprintf(k->err, k->errlen,
                 "compression: area fraction %.6f reached of %.6f "
                 "(%zu of %zu disks at their target size) within the bound of %lld collisions "
                 "(%.1f s); raise --max-compression-collisions",
                 phi, stats->fraction_target, at, k->n, (long long)k->max_coll, hdmd_pop_seconds() - k->t0);
        return 1;
    }
    double t = hdmd_pop_seconds();
    if (!k->opt->quiet && k->opt->progress_seconds > 0 && t - *last_print >= k->opt->progress_seconds) {
        fprintf(stderr,
                "generate: compression step %lld: area fraction %.6f of %.6f, "
                "%zu/%zu disks at size, %lld collisions, %.1f s\n",
                (long long)stats->growth_steps, phi, stats->fraction_target, at, k->n, (long long)stats->collisions,
                t - k->t0);
        *last_print = t;
    }
    return 0;
}

/* No progress (new_radii): the run stopped at a collision, whose pair is in
 * contact, and every disk still growing is in it (two disks, or a few where
 * one pair is all that grows), so the gaps are contacts' rounding.  Measure
 * again between events, halfway to the next one, where the pair has parted;
 * a gap within the position tolerance counts as none there (it may be the
 * stored positions' rounding), a wider one is real to 1/64 of it.  The gaps
 * are searched to cap + tolerance, so that a disk whose last growth is below
 * the tolerance still reaches its target.  If nothing grows, one more event
 * and again, up to 64 times.  Every attempt measures, so the radii returned
 * are those of the state as it is.  Only a step without progress comes here. */
static int between_events(compressor *k)
{
    int ret;
    for (size_t i = 0; i < k->n; i++)
        if (k->cap[i] > 0) k->cap[i] += k->pos_tol;
    for (int attempt = 0; attempt < 64; attempt++) {
        hdmd_counters c0, c1;
        hdmd_sim_counters(k->sim, &c0);
        if (attempt > 0) {
            hdmd_sim_set_event_limit(k->sim, 1);
            ret = hdmd_sim_run(k->sim, 1, 0, k->err, k->errlen);
            hdmd_sim_set_event_limit(k->sim, 0);
            if (ret) return ret;
        }
        double t0 = hdmd_sim_time(k->sim), t1 = hdmd_sim_next_event(k->sim);
        if (t1 > t0 && t1 < INFINITY && (ret = hdmd_sim_run(k->sim, 1, t0 + 0.5 * (t1 - t0), k->err, k->errlen)))
            return ret;
        hdmd_sim_counters(k->sim, &c1);
        k->stats->collisions += c1.collisions - c0.collisions;
        hdmd_sim_sync(k->sim, &k->st);
        if ((ret = disk_gaps(&k->st, k->cap, k->h, k->rtmp, k->pos_tol, k->err, k->errlen))) return ret;
        for (size_t i = 0; i < k->n; i++)
            if (k->cap[i] > 0 && !(k->h[i] > k->pos_tol)) k->h[i] = 0;
        if (new_radii(k)) return 0;
    }
    return 0; /* nothing grows: the step changes no radius (check_progress counts it) */
}

/* 3. alternate EDMD and growth until every disk is at its target size. */
static int grow(compressor *k)
{
    /* rebuild the simulation now and then: each new radius of a large disk
     * adds a geometry to the engine's cache, which is never pruned and is
     * searched linearly (and when the clock has run far, below) */
    const int64_t rebuild_after = 2048; /* large-disk resizes */
    const size_t n = k->n;
    double last_print = k->t0, phi = k->stats->fraction_initial;
    double phi_hist[8] = { 0 };
    int64_t since_rebuild = rebuild_after;
    int ret;
    /* The clock's rounding must stay far below the contact tolerance
     * (disk_gaps: max(CONTACT_REL (r_i + r_j), pos_tol)).  No disk's |vx| +
     * |vy| exceeds vb = sqrt(2 e2) (unit masses; energy is conserved), so
     * with t <= 4 span its rounding moves a disk by at most tol / 16.  A run
     * stops after span, and the simulation starts again at 0 (a rebuild) past
     * 3 span; the one-event runs of between_events are not cut, which the
     * margin of 16 covers.  In double span is 7 x 10^4 rmin / vb time units
     * (250 for row 4, whose compression takes a few), in float L / vb, which
     * few disks in a large box pass (two in a box of 60: thousands of time
     * units between collisions, where float's clock rounds by 1e-3). */
    double e2 = 0, rmin = INFINITY;
    for (size_t i = 0; i < n; i++) {
        e2 += (double)k->st.vx[i] * (double)k->st.vx[i] + (double)k->st.vy[i] * (double)k->st.vy[i];
        if (k->rt[i] < rmin) rmin = k->rt[i];
    }
    const double tol = CONTACT_REL * rmin > k->pos_tol ? CONTACT_REL * rmin : k->pos_tol; /* r_i + r_j >= rmin */
    const double span = tol / (64.0 * REAL_EPS * sqrt(2.0 * e2));
    for (int64_t step = 0;; step++) {
        if (since_rebuild >= rebuild_after || (k->sim && hdmd_sim_time(k->sim) > 3 * span)) {
            if (k->sim) {
                hdmd_sim_sync(k->sim, &k->st);
                hdmd_sim_free(k->sim);
                k->sim = NULL;
            }
            k->st.time = 0;
            if ((ret = hdmd_sim_create(&k->sim, &k->st, &k->o, k->err, k->errlen))) return ret;
            since_rebuild = 0;
        }
        hdmd_counters cn0, cn1;
        hdmd_sim_counters(k->sim, &cn0);
        if ((ret = hdmd_sim_run(k->sim, k->per_step, hdmd_sim_time(k->sim) + span, k->err, k->errlen))) return ret;
        hdmd_sim_counters(k->sim, &cn1);
        k->stats->collisions += cn1.collisions - cn0.collisions;
        hdmd_sim_sync(k->sim, &k->st);
        size_t at = 0;
        for (size_t i = 0; i < n; i++) {
            double need = k->rt[i] - (double)k->st.radius[i];
            k->cap[i] = need > 0 ? need / k->alpha : 0;
            if (need <= 0) at++;
        }
        k->stats->at_target = at;
        k->stats->fraction_reached = phi = hdmd_state_area_fraction(&k->st);
        if (at == n) return 0;
        if ((ret = disk_gaps(&k->st, k->cap, k->h, k->rtmp, k->pos_tol, k->err, k->errlen))) return ret;
        if (new_radii(k) < 2 && (ret = between_events(k))) return ret;
        if ((ret = apply_radii(k, &since_rebuild))) return ret;
        if ((ret = check_progress(k, step, phi, at, phi_hist, &last_print))) return ret;
    }
}

/* 4. the packing, checked strictly with the true target radii */
static int final_packing(compressor *k, double *x, double *y)
{
    for (size_t i = 0; i < k->n; i++) {
        x[i] = (double)k->st.x[i];
        y[i] = (double)k->st.y[i];
        k->st.radius[i] = (hdmd_real)k->r[i];
    }
    double gap;
    size_t wi, wj;
    int ret;
    if ((ret = hdmd_pop_min_gap(k->lx, k->ly, k->n, k->st.x, k->st.y, k->st.radius, &gap, &wi, &wj))) {
        snprintf(k->err, k->errlen, "out of memory in the final check");
        return ret;
    }
    if (!(gap >= HDMD_POP_GAP)) {
        snprintf(k->err, k->errlen,
                 "compression: final check failed: disks %zu and %zu at relative gap %.3g "
                 "(needed >= %.3g)",
                 wi, wj, gap, HDMD_POP_GAP);
        return HDMD_ESTATE;
    }
    k->stats->fraction_reached = hdmd_state_area_fraction(&k->st);
    return 0;
}

int hdmd_pop_compress(double lx, double ly, size_t n, const double *r, hdmd_rng *rng, const hdmd_pop_compress_opts *opt,
                      double *x, double *y, hdmd_pop_compress_stats *stats, char *err, size_t errlen)
{
    compressor k;
    memset(&k, 0, sizeof k);
    k.t0 = hdmd_pop_seconds();
    memset(stats, 0, sizeof *stats);
    k.lx = lx;
    k.ly = ly;
    k.n = n;
    k.r = r;
    k.opt = opt;
    k.stats = stats;
    k.err = err;
    k.errlen = errlen;
    k.alpha = 0.45; /* < 1/2: two neighbours never meet   */
    k.beta = 0.02;  /* gentleness: max relative growth per step */
    k.pos_tol = 64.0 * REAL_EPS * (lx > ly ? lx : ly);
    double rmin = r[0];
    for (size_t i = 1; i < n; i++)
        if (r[i] < rmin) rmin = r[i];
    /* twice the contact tolerance of the smallest pair, and no less than 1e-10 */
    double inflate = 2.0 * k.pos_tol / (2.0 * rmin);
    if (inflate < 1e-10) inflate = 1e-10;
    /* collisions between growth steps: 0.1 per disk measured fastest for
     * row 4 (fewer: the gaps have no time to reopen; more: wasted EDMD) */
    k.per_step = (int64_t)(0.1 * (double)n) + 1;
    k.max_coll = opt->max_collisions > 0 ? opt->max_collisions : (int64_t)(4000.0 * (double)n) + 10000000;

    const double box = lx * ly;
    double a_target = 0;
    for (size_t i = 0; i < n; i++) a_target += HDMD_POP_PI * r[i] * r[i];
    stats->fraction_target = a_target / box;

    k.rt = malloc(n * sizeof *k.rt);
    k.rc = malloc(n * sizeof *k.rc);
    k.cap = malloc(n * sizeof *k.cap);
    k.h = malloc(n * sizeof *k.h);
    k.rtmp = malloc(n * sizeof *k.rtmp);
    int ret = 0;
    if (!k.rt || !k.rc || !k.cap || !k.h || !k.rtmp) {
        snprintf(err, errlen, "out of memory for %zu disks", n);
        ret = HDMD_ENOMEM;
        goto done;
    }
    /* in the stored precision, so that "at target" is an exact comparison */
    for (size_t i = 0; i < n; i++) k.rt[i] = (double)(hdmd_real)(r[i] * (1.0 + inflate));
    if ((ret = shrunk_insert(&k, rng, x, y))) goto done;
    if ((ret = working_state(&k, rng, x, y))) goto done;
    if ((ret = grow(&k))) goto done;
    ret = final_packing(&k, x, y);
done:
    if (k.sim) hdmd_sim_free(k.sim);
    if (k.have_state) hdmd_state_free(&k.st);
    free(k.rt);
    free(k.rc);
    free(k.cap);
    free(k.h);
    free(k.rtmp);
    stats->seconds = hdmd_pop_seconds() - k.t0;
    return ret;
}
