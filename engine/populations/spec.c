/* populations/spec.c -- population specifications: the built-in Table 1
 * populations, the user file format (docs/POPULATIONS.md) and the diameters
 * a specification stands for.
 *
 * The built-ins are stored as population text and go through the same parser
 * as user files, so the documentation can show them verbatim and there is one
 * code path to test.
 *
 * Invariants of a parsed spec (the parser refuses anything else, naming the
 * line, the field and the value):
 *   - box: 0 < lx, ly < inf; at least one component; total count in
 *     [2, HDMD_POP_MAX_DISKS];
 *   - every diameter the spec can produce is > 0 and < min(lx, ly) / 2
 *     (hdmd_state_validate's "no wider than half the box");
 *   - linear: dmin <= dmax, and count = 1 only with dmin = dmax;
 *   - lognormal: median > 0, sigma_g >= 1, 0 <= trunc_min < trunc_max, the
 *     truncated interval holds a non-negligible probability.
 */
#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pop.h"

/* ---- built-in populations (REPLICATION.md sec. 2) ------------------------ */
typedef struct {
    const char *name, *text;
} builtin;

#define SMALL_DISKS "[fixed]\ncount = 10000\ndiameter = 0.99\n"
#define TABLE1_BOX "box = 220 220\n"

static const builtin BUILTINS[] = {
    { "mono", "name = mono\n" TABLE1_BOX SMALL_DISKS },
    { "mono+1x50", "name = mono+1x50\n" TABLE1_BOX SMALL_DISKS "[fixed]\ncount = 1\ndiameter = 50\n" },
    { "mono+30lin", "name = mono+30lin\n" TABLE1_BOX SMALL_DISKS "[linear]\ncount = 30\ndmin = 1\ndmax = 25\n" },
    { "mono+200lin", "name = mono+200lin\n" TABLE1_BOX SMALL_DISKS "[linear]\ncount = 200\ndmin = 1\ndmax = 25\n" },
    { "lognormal",
      "name = lognormal\n" TABLE1_BOX "[lognormal]\ncount = 10000\nmedian = 1\nsigma_g = 1.45\n"
      "sampling = stratified\n" },
};
#define NBUILTIN (sizeof BUILTINS / sizeof BUILTINS[0])

const char *hdmd_pop_builtin(const char *name)
{
    for (size_t k = 0; k < NBUILTIN; k++)
        if (!strcmp(BUILTINS[k].name, name)) return BUILTINS[k].text;
    return NULL;
}

const char *hdmd_pop_builtin_names(void) { return "mono, mono+1x50, mono+30lin, mono+200lin, lognormal"; }

/* ---- the normal distribution ------------------------------------------- */
static double norm_cdf(double z) { return 0.5 * erfc(-z / sqrt(2.0)); }

/* Acklam's rational approximation (relative error 1.15e-9), refined by one
 * Halley step on erfc, which brings it to full double precision. */
double hdmd_pop_norm_quantile(double p)
{
    static const double a[] = { -3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                                1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00 };
    static const double b[] = { -5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                6.680131188771972e+01, -1.328068155288572e+01 };
    static const double c[] = { -7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00 };
    static const double d[] = { 7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                3.754408661907416e+00 };
    const double plow = 0.02425;
    if (!(p > 0)) return -HUGE_VAL;
    if (!(p < 1)) return HUGE_VAL;
    double x, q, r;
    if (p < plow) {
        q = sqrt(-2 * log(p));
        x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    } else if (p <= 1 - plow) {
        q = p - 0.5;
        r = q * q;
        x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
            (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
    } else {
        q = sqrt(-2 * log1p(-p));
        x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    double e = norm_cdf(x) - p;
    double u = e * sqrt(2 * HDMD_POP_PI) * exp(0.5 * x * x);
    return x - u / (1 + 0.5 * x * u);
}

/* ---- parsing ------------------------------------------------------------ */
typedef struct {
    const char *source;
    int line;
    const char *section; /* "" before the first section */
    char *err;
    size_t errlen;
} ctx;

static int fail(ctx *c, const char *field, const char *value, const char *why)
{
    if (c->section[0])
        snprintf(c->err, c->errlen, "%s:%d: [%s] %s = '%s': %s", c->source, c->line, c->section, field, value, why);
    else snprintf(c->err, c->errlen, "%s:%d: %s = '%s': %s", c->source, c->line, field, value, why);
    return HDMD_EINVAL;
}

static int parse_real(ctx *c, const char *key, const char *val, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(val, &end);
    if (end == val || *end) return fail(c, key, val, "not a number");
    if (!isfinite(v) || errno == ERANGE) return fail(c, key, val, "not a finite number");
    *out = v;
    return 0;
}

static int parse_positive(ctx *c, const char *key, const char *val, double *out)
{
    int rc = parse_real(c, key, val, out);
    if (rc) return rc;
    if (!(*out > 0)) return fail(c, key, val, "must be positive");
    return 0;
}

static int parse_count(ctx *c, const char *key, const char *val, size_t *out)
{
    const char *p = val;
    if (!*p) return fail(c, key, val, "not a positive integer");
    for (; *p; p++)
        if (!isdigit((unsigned char)*p)) return fail(c, key, val, "not a positive integer");
    errno = 0;
    unsigned long long v = strtoull(val, NULL, 10);
    if (errno || v == 0) return fail(c, key, val, "not a positive integer");
    if (v > HDMD_POP_MAX_DISKS) return fail(c, key, val, "more disks than the generator's limit of 100000000");
    *out = (size_t)v;
    return 0;
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = 0;
    return s;
}

/* Keys seen in the current block, to refuse duplicates and find omissions;
 * KB_* are the bit positions (index of the line a key was given on). */
enum { KB_COUNT = 0, KB_DMAX = 3, KB_SIGMA = 5, KB_NKEYS = 13 };
enum {
    K_COUNT = 1 << 0,
    K_DIAMETER = 1 << 1,
    K_DMIN = 1 << 2,
    K_DMAX = 1 << 3,
    K_MEDIAN = 1 << 4,
    K_SIGMA = 1 << 5,
    K_SAMPLING = 1 << 6,
    K_NAME = 1 << 7,
    K_BOX = 1 << 8,
    K_TEMP = 1 << 9,
    K_DENS = 1 << 10,
    K_UNIT = 1 << 11,
    K_EXPONENT = 1 << 12
};

static const char *kind_name(hdmd_pop_kind k)
{
    return k == HDMD_POP_FIXED    ? "fixed"
        : k == HDMD_POP_LINEAR    ? "linear"
        : k == HDMD_POP_LOGNORMAL ? "lognormal"
                                  : "powerlaw";
}

/* Checks of one finished component that need only the component itself.
 * Messages point at the line of the offending field (keyline[bit index]),
 * or at the section header for a missing one. */
static int finish_component(ctx *c, const hdmd_pop_component *k, unsigned seen, const int *keyline)
{
    static const struct {
        unsigned bit;
        const char *name;
    } req[4][4] = {
        { { K_COUNT, "count" }, { K_DIAMETER, "diameter" }, { 0, 0 }, { 0, 0 } },
        { { K_COUNT, "count" }, { K_DMIN, "dmin" }, { K_DMAX, "dmax" }, { 0, 0 } },
        { { K_COUNT, "count" }, { K_MEDIAN, "median" }, { K_SIGMA, "sigma_g" }, { 0, 0 } },
        { { K_COUNT, "count" }, { K_DMIN, "dmin" }, { K_DMAX, "dmax" }, { K_EXPONENT, "exponent" } },
    };
    c->line = k->line;
    for (int q = 0; q < 4; q++)
        if (req[k->kind][q].bit && !(seen & req[k->kind][q].bit)) {
            snprintf(c->err, c->errlen, "%s:%d: [%s] field '%s' is missing", c->source, k->line, kind_name(k->kind),
                     req[k->kind][q].name);
            return HDMD_EINVAL;
        }
    char v[64];
    if (k->kind == HDMD_POP_LINEAR) {
        if (k->dmin > k->dmax) {
            c->line = keyline[KB_DMAX];
            snprintf(v, sizeof v, "%.17g", k->dmax);
            return fail(c, "dmax", v, "must not be smaller than dmin");
        }
        if (k->count == 1 && k->dmin != k->dmax) {
            c->line = keyline[KB_COUNT];
            snprintf(v, sizeof v, "%zu", k->count);
            return fail(c, "count", v, "a linear component of one disk needs dmin = dmax");
        }
    }
    if (k->kind == HDMD_POP_POWERLAW && !(k->dmin < k->dmax)) {
        c->line = keyline[KB_DMAX];
        snprintf(v, sizeof v, "%.17g", k->dmax);
        return fail(c, "dmax", v, "a power law needs dmin < dmax");
    }
    if (k->kind == HDMD_POP_LOGNORMAL) {
        if (k->sigma_g < 1) {
            c->line = keyline[KB_SIGMA];
            snprintf(v, sizeof v, "%.17g", k->sigma_g);
            return fail(c, "sigma_g", v, "a geometric standard deviation must be >= 1");
        }
        if ((seen & K_DMIN) && (seen & K_DMAX) && !(k->trunc_min < k->trunc_max)) {
            c->line = keyline[KB_DMAX];
            snprintf(v, sizeof v, "%.17g", k->trunc_max);
            return fail(c, "dmax", v, "truncation needs dmin < dmax");
        }
    }
    return 0;
}

/* Checks that need the box: sizes below half the box, truncation mass. */
static int check_against_box(ctx *c, hdmd_pop_component *k, double half)
{
    char v[64];
    c->line = k->line;
    c->section = kind_name(k->kind);
    const char *field = NULL;
    double val = 0;
    if (k->kind == HDMD_POP_FIXED && !(k->diameter < half)) field = "diameter", val = k->diameter;
    if ((k->kind == HDMD_POP_LINEAR || k->kind == HDMD_POP_POWERLAW) && !(k->dmax < half))
        field = "dmax", val = k->dmax;
    if (k->kind == HDMD_POP_LOGNORMAL) {
        if (k->trunc_max == 0) k->trunc_max = half; /* default: exclusive half box */
        else if (!(k->trunc_max < half)) field = "dmax", val = k->trunc_max;
        if (!field && k->sigma_g == 1 && !(k->median < half)) field = "median", val = k->median;
    }
    if (field) {
        snprintf(v, sizeof v, "%.17g", val);
        char why[160];
        snprintf(why, sizeof why, "disks must be narrower than half the box (%.17g)", half);
        return fail(c, field, v, why);
    }
    if (k->kind == HDMD_POP_LOGNORMAL && k->sigma_g > 1) {
        double ls = log(k->sigma_g), lm = log(k->median);
        double plo = k->trunc_min > 0 ? norm_cdf((log(k->trunc_min) - lm) / ls) : 0.0;
        double phi = norm_cdf((log(k->trunc_max) - lm) / ls);
        if (!(phi - plo > 1e-9)) {
            snprintf(v, sizeof v, "%.17g", k->median);
            return fail(c, "median", v, "the truncation interval [dmin, dmax] holds (almost) none of the distribution");
        }
    }
    if (k->kind == HDMD_POP_LOGNORMAL && k->sigma_g == 1 && (k->median < k->trunc_min || k->median > k->trunc_max)) {
        snprintf(v, sizeof v, "%.17g", k->median);
        return fail(c, "median", v, "sigma_g = 1 puts every disk at the median, outside [dmin, dmax]");
    }
    return 0;
}

/* One parse of a population file: the spec being filled, the component being
 * read, and which keys were seen where (for "given twice" and missing keys). */
typedef struct {
    ctx c;
    hdmd_pop_spec *spec;
    size_t cap;
    hdmd_pop_component *cur;
    unsigned seen_global, seen;
    int keyline[KB_NKEYS];
} parser;

/* "[fixed]", "[linear]" or "[lognormal]": the previous component is finished
 * and a new one begins. */
static int parse_section(parser *ps, char *s)
{
    ctx *c = &ps->c;
    hdmd_pop_spec *spec = ps->spec;
    char *close = strchr(s, ']');
    if (!close || trim(close + 1)[0]) {
        snprintf(c->err, c->errlen, "%s:%d: section header '%s' must look like [fixed]", c->source, c->line, s);
        return HDMD_EINVAL;
    }
    *close = 0;
    char *name = trim(s + 1);
    hdmd_pop_kind kind;
    if (!strcmp(name, "fixed")) kind = HDMD_POP_FIXED;
    else if (!strcmp(name, "linear")) kind = HDMD_POP_LINEAR;
    else if (!strcmp(name, "lognormal")) kind = HDMD_POP_LOGNORMAL;
    else if (!strcmp(name, "powerlaw")) kind = HDMD_POP_POWERLAW;
    else {
        snprintf(c->err, c->errlen,
                 "%s:%d: section '[%s]' is unknown (expected [fixed], [linear], [lognormal] or [powerlaw])", c->source,
                 c->line, name);
        return HDMD_EINVAL;
    }
    int rc;
    if (ps->cur && (rc = finish_component(c, ps->cur, ps->seen, ps->keyline))) return rc;
    if (spec->ncomp == ps->cap) {
        size_t nc = ps->cap ? 2 * ps->cap : 4;
        hdmd_pop_component *p = realloc(spec->comp, nc * sizeof *p);
        if (!p) {
            snprintf(c->err, c->errlen, "out of memory");
            return HDMD_ENOMEM;
        }
        spec->comp = p;
        ps->cap = nc;
    }
    ps->cur = &spec->comp[spec->ncomp++];
    memset(ps->cur, 0, sizeof *ps->cur);
    ps->cur->kind = kind;
    ps->cur->line = c->line;
    ps->cur->stratified = 1;
    c->section = kind_name(kind);
    ps->seen = 0;
    return 0;
}

/* box = Lx Ly (or one number for a square). */
static int parse_box(parser *ps, const char *key, char *val)
{
    ctx *c = &ps->c;
    char *end;
    errno = 0;
    double a = strtod(val, &end), bb;
    if (end == val) return fail(c, key, val, "expected 'Lx Ly' (or one number for a square)");
    char *rest = trim(end);
    if (!*rest) bb = a;
    else {
        char *end2;
        bb = strtod(rest, &end2);
        if (end2 == rest || *trim(end2)) return fail(c, key, val, "expected 'Lx Ly' (or one number for a square)");
    }
    if (!(a > 0) || !(bb > 0) || !isfinite(a) || !isfinite(bb))
        return fail(c, key, val, "box sides must be positive finite numbers");
    ps->spec->lx = a;
    ps->spec->ly = bb;
    return 0;
}

/* A key before the first section: name, box, temperature_K, density_kg_m3, unit_length_m. */
static int parse_global_key(parser *ps, const char *key, char *val)
{
    ctx *c = &ps->c;
    hdmd_pop_spec *spec = ps->spec;
    unsigned bit = 0;
    int rc = 0;
    if (!strcmp(key, "name")) {
        bit = K_NAME;
        size_t len = strlen(val);
        int ok = len > 0 && len < sizeof spec->name;
        for (const char *p = val; ok && *p; p++) ok = isalnum((unsigned char)*p) || strchr("+-_.", *p);
        if (!ok) return fail(c, key, val, "use 1 to 127 letters, digits or + - _ .");
        memcpy(spec->name, val, len + 1);
    } else if (!strcmp(key, "box")) {
        bit = K_BOX;
        rc = parse_box(ps, key, val);
    } else if (!strcmp(key, "temperature_K")) {
        bit = K_TEMP;
        rc = parse_positive(c, key, val, &spec->temperature_K);
    } else if (!strcmp(key, "density_kg_m3")) {
        bit = K_DENS;
        rc = parse_positive(c, key, val, &spec->density_kg_m3);
    } else if (!strcmp(key, "unit_length_m")) {
        bit = K_UNIT;
        rc = parse_positive(c, key, val, &spec->unit_length_m);
    } else {
        snprintf(c->err, c->errlen,
                 "%s:%d: '%s' is not a known field before the first section "
                 "(name, box, temperature_K, density_kg_m3, unit_length_m)",
                 c->source, c->line, key);
        return HDMD_EINVAL;
    }
    if (rc) return rc;
    if (ps->seen_global & bit) {
        snprintf(c->err, c->errlen, "%s:%d: field '%s' given twice", c->source, c->line, key);
        return HDMD_EINVAL;
    }
    ps->seen_global |= bit;
    return 0;
}

/* A key of the current component; which keys belong to which kind: docs/POPULATIONS.md. */
static int parse_component_key(parser *ps, const char *key, char *val)
{
    ctx *c = &ps->c;
    hdmd_pop_component *cur = ps->cur;
    unsigned bit = 0;
    int rc = 0, ok_kind = 1;
    if (!strcmp(key, "count")) {
        bit = K_COUNT;
        rc = parse_count(c, key, val, &cur->count);
    } else if (!strcmp(key, "diameter")) {
        bit = K_DIAMETER;
        ok_kind = cur->kind == HDMD_POP_FIXED;
        if (ok_kind) rc = parse_positive(c, key, val, &cur->diameter);
    } else if (!strcmp(key, "dmin")) {
        bit = K_DMIN;
        ok_kind = cur->kind != HDMD_POP_FIXED;
        if (ok_kind && (cur->kind == HDMD_POP_LINEAR || cur->kind == HDMD_POP_POWERLAW))
            rc = parse_positive(c, key, val, &cur->dmin);
        else if (ok_kind) {
            rc = parse_real(c, key, val, &cur->trunc_min);
            if (!rc && cur->trunc_min < 0) rc = fail(c, key, val, "must not be negative");
        }
    } else if (!strcmp(key, "dmax")) {
        bit = K_DMAX;
        ok_kind = cur->kind != HDMD_POP_FIXED;
        if (ok_kind) rc = parse_positive(c, key, val, cur->kind == HDMD_POP_LOGNORMAL ? &cur->trunc_max : &cur->dmax);
    } else if (!strcmp(key, "median")) {
        bit = K_MEDIAN;
        ok_kind = cur->kind == HDMD_POP_LOGNORMAL;
        if (ok_kind) rc = parse_positive(c, key, val, &cur->median);
    } else if (!strcmp(key, "sigma_g")) {
        bit = K_SIGMA;
        ok_kind = cur->kind == HDMD_POP_LOGNORMAL;
        if (ok_kind) rc = parse_positive(c, key, val, &cur->sigma_g);
    } else if (!strcmp(key, "exponent")) {
        bit = K_EXPONENT;
        ok_kind = cur->kind == HDMD_POP_POWERLAW;
        if (ok_kind) rc = parse_real(c, key, val, &cur->exponent);
    } else if (!strcmp(key, "sampling")) {
        bit = K_SAMPLING;
        ok_kind = cur->kind == HDMD_POP_LOGNORMAL || cur->kind == HDMD_POP_POWERLAW;
        if (ok_kind) {
            if (!strcmp(val, "stratified")) cur->stratified = 1;
            else if (!strcmp(val, "random")) cur->stratified = 0;
            else rc = fail(c, key, val, "expected 'stratified' or 'random'");
        }
    } else {
        static const char *known[] = { "count, diameter", "count, dmin, dmax",
                                       "count, median, sigma_g, dmin, dmax, sampling",
                                       "count, dmin, dmax, exponent, sampling" };
        snprintf(c->err, c->errlen, "%s:%d: [%s] '%s' is not a known field (%s)", c->source, c->line, c->section, key,
                 known[cur->kind]);
        return HDMD_EINVAL;
    }
    if (rc) return rc;
    if (!ok_kind) {
        snprintf(c->err, c->errlen, "%s:%d: [%s] field '%s' does not belong to this kind of component", c->source,
                 c->line, c->section, key);
        return HDMD_EINVAL;
    }
    if (ps->seen & bit) {
        snprintf(c->err, c->errlen, "%s:%d: [%s] field '%s' given twice", c->source, c->line, c->section, key);
        return HDMD_EINVAL;
    }
    ps->seen |= bit;
    for (int q = 0; q < KB_NKEYS; q++)
        if (bit == 1u << q) ps->keyline[q] = c->line;
    return 0;
}

/* One line: blank or comment, a [section], or key = value. */
static int parse_line(parser *ps, char *s)
{
    ctx *c = &ps->c;
    if (!*s) return 0;
    if (*s == '[') return parse_section(ps, s);
    char *eq = strchr(s, '=');
    if (!eq) {
        snprintf(c->err, c->errlen, "%s:%d: '%s' is not 'key = value' nor a [section]", c->source, c->line, s);
        return HDMD_EINVAL;
    }
    *eq = 0;
    char *key = trim(s), *val = trim(eq + 1);
    if (!*key) {
        snprintf(c->err, c->errlen, "%s:%d: '= %s' has no key", c->source, c->line, val);
        return HDMD_EINVAL;
    }
    return ps->cur ? parse_component_key(ps, key, val) : parse_global_key(ps, key, val);
}

/* What the whole file must have: a box, a component, each within the box, 2 .. max disks. */
static int check_spec(parser *ps)
{
    ctx *c = &ps->c;
    hdmd_pop_spec *spec = ps->spec;
    int rc = 0;
    if (ps->cur && (rc = finish_component(c, ps->cur, ps->seen, ps->keyline))) return rc;
    if (!(ps->seen_global & K_BOX)) {
        snprintf(c->err, c->errlen, "%s: field 'box' is missing (box = Lx Ly, before the first section)", c->source);
        return HDMD_EINVAL;
    }
    if (spec->ncomp == 0) {
        snprintf(c->err, c->errlen, "%s: no component: add a [fixed], [linear], [lognormal] or [powerlaw] section",
                 c->source);
        return HDMD_EINVAL;
    }
    double half = 0.5 * (spec->lx < spec->ly ? spec->lx : spec->ly);
    for (size_t k = 0; !rc && k < spec->ncomp; k++) rc = check_against_box(c, &spec->comp[k], half);
    if (rc) return rc;
    size_t n = 0;
    for (size_t k = 0; k < spec->ncomp; k++) n += spec->comp[k].count;
    if (n > HDMD_POP_MAX_DISKS) {
        snprintf(c->err, c->errlen, "%s: %zu disks in all: more than the generator's limit of %zu", c->source, n,
                 HDMD_POP_MAX_DISKS);
        return HDMD_EINVAL;
    }
    if (n < 2) {
        snprintf(c->err, c->errlen, "%s: count: 1 disk in all; zero momentum with kinetic energy needs at least 2",
                 c->source);
        return HDMD_EINVAL;
    }
    return 0;
}

int hdmd_pop_parse(const char *text, const char *source, hdmd_pop_spec *spec, char *err, size_t errlen)
{
    memset(spec, 0, sizeof *spec);
    spec->temperature_K = 300.0;
    spec->density_kg_m3 = 1000.0;
    spec->unit_length_m = 1e-8;
    parser ps;
    memset(&ps, 0, sizeof ps);
    ps.c = (ctx){ source, 0, "", err, errlen };
    ps.spec = spec;
    char *buf = strdup(text);
    if (!buf) {
        snprintf(err, errlen, "out of memory");
        return HDMD_ENOMEM;
    }
    int rc = 0;
    /* strtok would merge empty lines and shift the numbering, so split by hand */
    char *line = buf;
    while (line && !rc) {
        char *nl = strchr(line, '\n');
        if (nl) *nl = 0;
        ps.c.line++;
        char *hash = strchr(line, '#');
        if (hash) *hash = 0;
        char *s = trim(line);
        line = nl ? nl + 1 : NULL;
        rc = parse_line(&ps, s);
    }
    free(buf);
    if (!rc) rc = check_spec(&ps);
    if (rc) {
        hdmd_pop_free(spec);
        return rc;
    }
    if (!spec->name[0]) {
        /* default name: the file's base name, with characters that would need
         * quoting in a state header replaced */
        const char *b = strrchr(source, '/');
        b = b ? b + 1 : source;
        snprintf(spec->name, sizeof spec->name, "%s", b);
        for (char *p = spec->name; *p; p++)
            if (!(isalnum((unsigned char)*p) || strchr("+-_.", *p))) *p = '_';
    }
    return 0;
}

int hdmd_pop_load(const char *name_or_path, hdmd_pop_spec *spec, char *err, size_t errlen)
{
    const char *text = hdmd_pop_builtin(name_or_path);
    if (text) return hdmd_pop_parse(text, name_or_path, spec, err, errlen);
    FILE *f = fopen(name_or_path, "r");
    if (!f) {
        snprintf(err, errlen, "population '%s' is neither a built-in (%s) nor a readable file: %s", name_or_path,
                 hdmd_pop_builtin_names(), strerror(errno));
        return HDMD_EIO;
    }
    size_t cap = 4096, len = 0;
    char *buf = malloc(cap);
    int rc = 0;
    while (buf) {
        size_t got = fread(buf + len, 1, cap - len - 1, f);
        len += got;
        if (len < cap - 1) break;
        if (cap >= (1u << 20)) { /* a population is a few lines; refuse blobs */
            snprintf(err, errlen, "%s: larger than 1 MiB: not a population file", name_or_path);
            rc = HDMD_EINVAL;
            break;
        }
        char *nb = realloc(buf, cap * 2);
        if (!nb) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = nb;
        cap *= 2;
    }
    if (!buf) {
        fclose(f);
        snprintf(err, errlen, "out of memory");
        return HDMD_ENOMEM;
    }
    if (!rc && ferror(f)) {
        snprintf(err, errlen, "%s: read error", name_or_path);
        rc = HDMD_EIO;
    }
    fclose(f);
    if (!rc) {
        buf[len] = 0;
        if (memchr(buf, 0, len)) {
            snprintf(err, errlen, "%s: contains a NUL byte: not a population file", name_or_path);
            rc = HDMD_EINVAL;
        }
    }
    if (!rc) rc = hdmd_pop_parse(buf, name_or_path, spec, err, errlen);
    free(buf);
    return rc;
}

void hdmd_pop_free(hdmd_pop_spec *spec)
{
    free(spec->comp);
    spec->comp = NULL;
    spec->ncomp = 0;
}

size_t hdmd_pop_count(const hdmd_pop_spec *spec)
{
    size_t n = 0;
    for (size_t k = 0; k < spec->ncomp; k++) n += spec->comp[k].count;
    return n;
}

/* ---- diameters ---------------------------------------------------------- */
static void lognormal(const hdmd_pop_component *k, hdmd_rng *rng, double *d)
{
    size_t n = k->count;
    if (k->sigma_g == 1) {
        for (size_t i = 0; i < n; i++) d[i] = k->median;
        return;
    }
    const double ls = log(k->sigma_g), lm = log(k->median);
    const double plo = k->trunc_min > 0 ? norm_cdf((log(k->trunc_min) - lm) / ls) : 0.0;
    const double phi = norm_cdf((log(k->trunc_max) - lm) / ls);
    const double pmax = 1.0 - 0x1.0p-53;
    for (size_t i = 0; i < n; i++) {
        /* stratified: one uniform in each of n equal slices of (0, 1), so the
         * sample's quantiles are those of the distribution to within 1/n */
        double u = k->stratified ? ((double)i + hdmd_rng_open(rng)) / (double)n : hdmd_rng_open(rng);
        double p = plo + u * (phi - plo);
        if (p < DBL_MIN) p = DBL_MIN;
        if (p > pmax) p = pmax;
        double v = exp(lm + ls * hdmd_pop_norm_quantile(p));
        /* rounding must not push a disk out of the truncation interval */
        if (v < k->trunc_min) v = k->trunc_min;
        if (v >= k->trunc_max) v = nextafter(k->trunc_max, 0);
        d[i] = v;
    }
    if (k->stratified) {
        /* Fisher-Yates: ids are not sorted by size */
        for (size_t i = n; i > 1; i--) {
            size_t j = (size_t)hdmd_rng_below(rng, i);
            double t = d[i - 1];
            d[i - 1] = d[j];
            d[j] = t;
        }
    }
}

/* Power law: the number density p(D) ~ D^a on [dmin, dmax], by the inverse
 * distribution function (a = -1: log-uniform), stratified like lognormal(). */
static void powerlaw(const hdmd_pop_component *k, hdmd_rng *rng, double *d)
{
    size_t n = k->count;
    const double b = k->exponent + 1, lo = k->dmin, hi = k->dmax;
    const double lob = b != 0 ? pow(lo, b) : 0, hib = b != 0 ? pow(hi, b) : 0, lr = log(hi / lo);
    for (size_t i = 0; i < n; i++) {
        double u = k->stratified ? ((double)i + hdmd_rng_open(rng)) / (double)n : hdmd_rng_open(rng);
        double v = b != 0 ? pow(lob + u * (hib - lob), 1 / b) : lo * exp(u * lr);
        if (!(v >= lo)) v = lo; /* rounding must not leave [dmin, dmax] */
        if (!(v <= hi)) v = hi;
        d[i] = v;
    }
    if (k->stratified)
        for (size_t i = n; i > 1; i--) {
            size_t j = (size_t)hdmd_rng_below(rng, i);
            double t = d[i - 1];
            d[i - 1] = d[j];
            d[j] = t;
        }
}

int hdmd_pop_diameters(const hdmd_pop_spec *spec, hdmd_rng *rng, double *d, char *err, size_t errlen)
{
    size_t o = 0;
    for (size_t c = 0; c < spec->ncomp; c++) {
        const hdmd_pop_component *k = &spec->comp[c];
        switch (k->kind) {
        case HDMD_POP_FIXED:
            for (size_t i = 0; i < k->count; i++) d[o + i] = k->diameter;
            break;
        case HDMD_POP_LINEAR:
            /* the weighted form hits both ends exactly */
            for (size_t i = 0; i < k->count; i++)
                d[o + i] = k->count == 1
                    ? k->dmin
                    : (k->dmin * (double)(k->count - 1 - i) + k->dmax * (double)i) / (double)(k->count - 1);
            break;
        case HDMD_POP_LOGNORMAL: lognormal(k, rng, d + o); break;
        case HDMD_POP_POWERLAW: powerlaw(k, rng, d + o); break;
        }
        /* io/state.c's rule (radius >= 1e-12 of the longer box side, finer
         * than positions resolve), here so that the message names the
         * population file's section rather than a disk of a state never
         * written (a diameter of 1e-300 made masses D^3 of 0) */
        const double dlow = 2 * HDMD_STATE_MIN_RADIUS * (spec->lx > spec->ly ? spec->lx : spec->ly);
        for (size_t i = 0; i < k->count; i++) {
            if (!(d[o + i] > 0) || !isfinite(d[o + i])) {
                snprintf(err, errlen, "%s:%d: [%s] produced diameter %.17g", spec->name, k->line, kind_name(k->kind),
                         d[o + i]);
                return HDMD_EINVAL;
            }
            if (!(d[o + i] >= dlow)) {
                snprintf(err, errlen,
                         "%s:%d: [%s] diameter %.17g is below %.3g (2e-12 of the box side %.6g), "
                         "finer than positions resolve",
                         spec->name, k->line, kind_name(k->kind), d[o + i], dlow, dlow / (2 * HDMD_STATE_MIN_RADIUS));
                return HDMD_EINVAL;
            }
        }
        o += k->count;
    }
    return 0;
}

/* The shortest decimal that reads back as the same double ("0.99", not
 * "0.98999999999999999"). */
static const char *shortest(char *buf, size_t len, double v)
{
    for (int digits = 6; digits <= 17; digits++) {
        snprintf(buf, len, "%.*g", digits, v);
        if (strtod(buf, NULL) == v) break;
    }
    return buf;
}

void hdmd_pop_print(FILE *out, const hdmd_pop_spec *spec)
{
    char a[32], b[32], c[32];
    double half = 0.5 * (spec->lx < spec->ly ? spec->lx : spec->ly);
    fprintf(out, "name = %s\nbox = %s %s\n", spec->name, shortest(a, sizeof a, spec->lx),
            shortest(b, sizeof b, spec->ly));
    fprintf(out, "temperature_K = %s\ndensity_kg_m3 = %s\nunit_length_m = %s\n",
            shortest(a, sizeof a, spec->temperature_K), shortest(b, sizeof b, spec->density_kg_m3),
            shortest(c, sizeof c, spec->unit_length_m));
    for (size_t q = 0; q < spec->ncomp; q++) {
        const hdmd_pop_component *k = &spec->comp[q];
        fprintf(out, "\n[%s]\ncount = %zu\n", kind_name(k->kind), k->count);
        if (k->kind == HDMD_POP_FIXED) fprintf(out, "diameter = %s\n", shortest(a, sizeof a, k->diameter));
        if (k->kind == HDMD_POP_LINEAR)
            fprintf(out, "dmin = %s\ndmax = %s\n", shortest(a, sizeof a, k->dmin), shortest(b, sizeof b, k->dmax));
        if (k->kind == HDMD_POP_LOGNORMAL) {
            fprintf(out, "median = %s\nsigma_g = %s\nsampling = %s\n", shortest(a, sizeof a, k->median),
                    shortest(b, sizeof b, k->sigma_g), k->stratified ? "stratified" : "random");
            if (k->trunc_min > 0) fprintf(out, "dmin = %s\n", shortest(a, sizeof a, k->trunc_min));
            /* the default upper truncation (half the box) is implied, not written */
            if (k->trunc_max < half) fprintf(out, "dmax = %s\n", shortest(a, sizeof a, k->trunc_max));
        }
        if (k->kind == HDMD_POP_POWERLAW)
            fprintf(out, "dmin = %s\ndmax = %s\nexponent = %s\nsampling = %s\n", shortest(a, sizeof a, k->dmin),
                    shortest(b, sizeof b, k->dmax), shortest(c, sizeof c, k->exponent),
                    k->stratified ? "stratified" : "random");
    }
}
