/* dynamics/kernel.h -- contact times of one disk against a batch of
 * candidates: the arithmetic every method's scans spend their time in
 * (internal).
 *
 * Contract: hdmd_kernel_times(kind, k, b, bi, cand, n, t) sets t[q] to the
 * contact time of body *bi with body b[cand[q]] for q < n, exactly as the scalar
 * hdmd_predict() below computes it: the same operations in the same order,
 * no FMA (-ffp-contract=off; the vector code uses separate mul and add), no
 * reassociation, IEEE sqrt and division, rint as round-to-nearest-even.
 * So every kernel gives the same bits and the event log never depends on
 * which one ran (tests/test_engine_kernels.py compares their event logs).
 * cand[] and t[] must have room for n rounded up to HDMD_KERNEL_PAD: the
 * vector kernels read cand[] and write t[] that far, and the caller pads
 * cand[] with the disk itself (the self pair is never approaching, so it
 * predicts INFINITY and is never chosen).
 *
 * Kernels: SCALAR (the plain loop, always there, and the only one for the
 * float and long double builds), AVX2 (4 pairs a step) and AVX512 (8 pairs
 * a step), chosen at run time where the CPU has them; the default build
 * stays x86-64-v2 (the vector code is compiled for its target only inside
 * those functions).
 */
#ifndef HDMD_KERNEL_H
#define HDMD_KERNEL_H
#include <math.h>
#include "hdmd.h"
#include "dynamics/sim.h"

#define HDMD_KERNEL_PAD 8
_Static_assert(HDMD_CROWD_PAD >= HDMD_KERNEL_PAD, "crowded cells must have room for the kernels' read-ahead");

/* What the arithmetic needs besides the two bodies. */
typedef struct hdmd_kparams {
    hdmd_real lx, ly, hlx, hly;
    int textbook; /* HDMD_ROOT_TEXTBOOK */
} hdmd_kparams;

/* A coordinate difference d in a periodic box of side l (hl = l / 2) as its
 * nearest image; the early return keeps the division off the common path. */
static inline hdmd_real hdmd_kwrap(hdmd_real d, hdmd_real l, hdmd_real hl)
{
    if (d > hl || d < -hl) d -= l * (hdmd_real)rint((double)(d / l));
    return d;
}

/* Growing disks (issue 13): contact when |dr + dv tau| = sigma + A tau, with
 * sigma = (r_p + r_q)(1 + g tr) the contact distance at t_ref and A =
 * (r_p + r_q) g its growth speed (r = the radii at time 0 of the interval,
 * growth.c).  Squared: a' tau^2 + 2 b' tau + c = 0 with
 *   a' = |dv|^2 - A^2,  b' = dr.dv - sigma A,  c = |dr|^2 - sigma^2.
 * Still a quadratic, but a' may be negative (the gap grows faster than the
 * disks move apart).  The root is chosen without cancellation:
 *   b' < 0 (the gap closes): c <= 0 touching now -> t_ref; else the smaller
 *        root tau = c / (-b' + sqrt(b'^2 - a' c)) (denominator > 0);
 *   b' >= 0 (the gap opens): only a' < 0 brings them back, at the larger
 *        root tau = (-b' - sqrt(disc)) / a' (both terms of one sign); a
 *        negative disc (rounded into overlap, barely separating) -> t_ref.
 * Same t_ref and sign symmetry as hdmd_predict, so every method gets the
 * same bits; --root textbook is refused with growth (hdmd run). */
static inline __attribute__((always_inline)) hdmd_real hdmd_predict_grow(const hdmd_kparams *k, hdmd_real g,
                                                                         const hdmd_body *p, const hdmd_body *q)
{
    hdmd_real tr = p->t > q->t ? p->t : q->t;
    hdmd_real dx = (q->x + q->vx * (tr - q->t)) - (p->x + p->vx * (tr - p->t));
    hdmd_real dy = (q->y + q->vy * (tr - q->t)) - (p->y + p->vy * (tr - p->t));
    dx = hdmd_kwrap(dx, k->lx, k->hlx);
    dy = hdmd_kwrap(dy, k->ly, k->hly);
    if (dx == 0 && dy == 0) return (hdmd_real)INFINITY; /* the self pair (scans pad with it) */
    hdmd_real dvx = q->vx - p->vx, dvy = q->vy - p->vy;
    hdmd_real s0 = p->r + q->r;
    hdmd_real A = s0 * g, sig = s0 + A * tr;
    hdmd_real b = dx * dvx + dy * dvy - sig * A;
    hdmd_real a = dvx * dvx + dvy * dvy - A * A;
    if (b >= 0 && !(a < 0)) return (hdmd_real)INFINITY; /* parting for good: most candidates */
    hdmd_real c = dx * dx + dy * dy - sig * sig;
    hdmd_real disc = b * b - a * c, dt;
    if (b < 0) {
        if (c <= 0) return tr;
        if (disc < 0) return (hdmd_real)INFINITY;
        dt = c / (-b + (hdmd_real)sqrt(disc));
    } else {
        if (disc < 0) return tr;
        dt = (-b - (hdmd_real)sqrt(disc)) / a;
    }
    if (dt < 0) dt = 0;
    return tr + dt;
}

/* Contact time of bodies p and q, INFINITY if they never touch on their
 * current lines (static disks; growing ones: hdmd_kernel_below_grow).
 * Evaluated at t_ref = the later of their clocks, so the result does not
 * depend on when (or by which method, or from which side)
 * it is asked: swapping p and q negates every difference exactly. */
static inline __attribute__((always_inline)) hdmd_real hdmd_predict(const hdmd_kparams *k, const hdmd_body *p,
                                                                    const hdmd_body *q)
{
    hdmd_real tr = p->t > q->t ? p->t : q->t;
    hdmd_real dx = (q->x + q->vx * (tr - q->t)) - (p->x + p->vx * (tr - p->t));
    hdmd_real dy = (q->y + q->vy * (tr - q->t)) - (p->y + p->vy * (tr - p->t));
    dx = hdmd_kwrap(dx, k->lx, k->hlx);
    dy = hdmd_kwrap(dy, k->ly, k->hly);
    hdmd_real dvx = q->vx - p->vx, dvy = q->vy - p->vy;
    hdmd_real b = dx * dvx + dy * dvy;
    if (b >= 0) return (hdmd_real)INFINITY; /* receding or parallel */
    hdmd_real sig = p->r + q->r;
    hdmd_real c = dx * dx + dy * dy - sig * sig;
    if (c <= 0)
        return tr; /* touching (or rounded into
                                                     overlap) and approaching */
    hdmd_real a = dvx * dvx + dvy * dvy;
    hdmd_real disc = b * b - a * c;
    if (disc < 0) return (hdmd_real)INFINITY; /* they miss */
    hdmd_real dt;
    if (!k->textbook) dt = c / (-b + (hdmd_real)sqrt(disc)); /* no cancellation */
    else dt = (-b - (hdmd_real)sqrt(disc)) / a;              /* textbook: cancels near contact */
    if (dt < 0) dt = 0;
    return tr + dt;
}

/* Which kernels this build and CPU can run (bit k set: hdmd_kernel k). */
unsigned hdmd_kernels_available(void);
/* The kernel `auto` means here: the widest available. */
hdmd_kernel hdmd_kernel_auto(void);
void hdmd_kernel_times(hdmd_kernel kind, const hdmd_kparams *k, const hdmd_body *b, const hdmd_body *bi,
                       const int32_t *cand, size_t n, hdmd_real *t);
/* The same times, but only those that could still win a scan whose best so
 * far is `bound`: in candidate order, each pair whose t is finite and
 * <= the least of bound and every t kept before it goes to t[0..m) and
 * j[0..m) (room for n); returns m.  Nothing else can be kept by the
 * selection rule (events.c keep_earlier: strictly earlier, or equal and
 * finite), so selecting over these gives the same partner as selecting over
 * all n; the scalar store-and-compare loop over thousands of candidates a
 * scan is what this saves (standard method, large disks).  Which pairs pass
 * may differ between kernels (a vector kernel tightens the bound once per
 * step), never the pair selected. */
size_t hdmd_kernel_below(hdmd_kernel kind, const hdmd_kparams *k, const hdmd_body *b, const hdmd_body *bi,
                         const int32_t *cand, size_t n, hdmd_real bound, hdmd_real *t, int32_t *j);
/* The same for disks growing at g (growth.c): hdmd_predict_grow, scalar. */
size_t hdmd_kernel_below_grow(const hdmd_kparams *k, hdmd_real g, const hdmd_body *b, const hdmd_body *bi,
                              const int32_t *cand, size_t n, hdmd_real bound, hdmd_real *t, int32_t *j);
#endif
