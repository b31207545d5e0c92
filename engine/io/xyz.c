/* io/xyz.c -- extended XYZ state files (docs/INTERFACE.md).
 *
 * Numbers are written with enough digits (17 for double) that a file read
 * back gives the same bits, so a state can be re-run exactly.  Files are
 * written to PATH.tmp and renamed, so a reader never sees half a file. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include <sys/stat.h>

#include "hdmd.h"
#include "io/atomic.h"

#if defined(HDMD_PRECISION_LONGDOUBLE)
#define XYZ_FMT "%.21Lg"
#define XYZ_STRTO strtold
#else
#define XYZ_FMT "%.17g"
#define XYZ_STRTO strtod
#endif

/* Split the comment line into key=value pairs; values may be "quoted". */
typedef struct {
    char key[64];
    char val[512];
} kv;

static int parse_header(char *line, kv *out, int maxkv, char *err, size_t errlen)
{
    int n = 0;
    char *p = line;
    for (;;) {
        while (*p && isspace((unsigned char)*p)) p++;
        if (!*p) break;
        if (n == maxkv) {
            snprintf(err, errlen, "header: more than %d keys", maxkv);
            return -1;
        }
        size_t k = 0;
        while (*p && *p != '=' && !isspace((unsigned char)*p)) {
            if (k + 1 < sizeof out[n].key) out[n].key[k++] = *p;
            p++;
        }
        out[n].key[k] = 0;
        if (*p != '=') {
            /* after a key, name it: a bare word there is most often the rest
             * of its value (Lattice="" 0 0 ...: the quotes closed too early) */
            if (n > 0)
                snprintf(err, errlen,
                         "header: '%s' after %s=\"%.40s\" is not key=value "
                         "(a value with spaces goes in one pair of double quotes)",
                         out[n].key, out[n - 1].key, out[n - 1].val);
            else snprintf(err, errlen, "header: key '%s' has no '=value'", out[n].key);
            return -1;
        }
        p++;
        size_t v = 0;
        if (*p == '"') {
            p++;
            while (*p && *p != '"') {
                if (v + 1 < sizeof out[n].val) out[n].val[v++] = *p;
                p++;
            }
            if (*p != '"') {
                snprintf(err, errlen, "header: value of '%s' has no closing quote", out[n].key);
                return -1;
            }
            p++;
        } else {
            while (*p && !isspace((unsigned char)*p)) {
                if (v + 1 < sizeof out[n].val) out[n].val[v++] = *p;
                p++;
            }
        }
        out[n].val[v] = 0;
        n++;
    }
    return n;
}

enum { COL_ID, COL_POS, COL_VELO, COL_RADIUS, COL_MASS, NCOL };

static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    while (*end && isspace((unsigned char)*end)) end++;
    if (end == s || *end) return -1;
    *out = v;
    return 0;
}

/* One reading of a state file: the open file, its line buffer, and where each
 * column sits on a disk line (from the Properties header). */
typedef struct {
    const char *path;
    FILE *f;
    char *line;
    size_t cap;
    int colpos[NCOL], ncols;
    char *err;
    size_t errlen;
} xyz_reader;

/* Line 1: the number of disks. */
static int read_count(xyz_reader *r, long long *n)
{
    if (!fgets(r->line, (int)r->cap, r->f)) {
        snprintf(r->err, r->errlen, "%s: line 1: empty file", r->path);
        return HDMD_EFORMAT;
    }
    char *end;
    errno = 0;
    long long nn = strtoll(r->line, &end, 10);
    while (*end && isspace((unsigned char)*end)) end++;
    if (end == r->line || *end || nn < 0 || errno) {
        snprintf(r->err, r->errlen, "%s: line 1: number of disks '%.40s' is not a non-negative integer", r->path,
                 strtok(r->line, "\n"));
        return HDMD_EFORMAT;
    }
    *n = nn;
    return 0;
}

/* Lattice="Lx 0 0 0 Ly 0 0 0 Lz": a rectangular box. */
static int header_lattice(xyz_reader *r, const char *val, hdmd_state *st)
{
    double m[9];
    int got = 0;
    char buf[512];
    snprintf(buf, sizeof buf, "%s", val);
    for (char *t = strtok(buf, " \t"); t && got < 10; t = strtok(NULL, " \t")) {
        if (got < 9 && parse_double(t, &m[got])) {
            got = -1;
            break;
        }
        got++;
    }
    if (got != 9) {
        snprintf(r->err, r->errlen, "%s: header: Lattice=\"%s\" must have 9 numbers", r->path, val);
        return HDMD_EFORMAT;
    }
    if (m[1] != 0 || m[2] != 0 || m[3] != 0 || m[5] != 0) {
        snprintf(r->err, r->errlen, "%s: header: Lattice=\"%s\" is not a rectangular box", r->path, val);
        return HDMD_EFORMAT;
    }
    st->lx = m[0];
    st->ly = m[4];
    return 0;
}

/* Properties=name:type:count...: where each of the five columns sits. */
static int header_properties(xyz_reader *r, const char *val)
{
    char buf[512];
    snprintf(buf, sizeof buf, "%s", val);
    char *save = NULL;
    char *name = strtok_r(buf, ":", &save);
    while (name) {
        char *typ = strtok_r(NULL, ":", &save), *cnt = strtok_r(NULL, ":", &save);
        if (!typ || !cnt) {
            snprintf(r->err, r->errlen, "%s: header: Properties=%s is not name:type:count triples", r->path, val);
            return HDMD_EFORMAT;
        }
        int c = atoi(cnt), which = -1, okcnt = 0;
        if (!strcmp(name, "id")) which = COL_ID, okcnt = (c == 1);
        else if (!strcmp(name, "pos")) which = COL_POS, okcnt = (c == 2 || c == 3);
        else if (!strcmp(name, "velo")) which = COL_VELO, okcnt = (c == 2 || c == 3);
        else if (!strcmp(name, "radius")) which = COL_RADIUS, okcnt = (c == 1);
        else if (!strcmp(name, "mass")) which = COL_MASS, okcnt = (c == 1);
        if (which < 0) {
            snprintf(r->err, r->errlen, "%s: header: Properties: unknown column '%s'", r->path, name);
            return HDMD_EFORMAT;
        }
        if (!okcnt) {
            snprintf(r->err, r->errlen, "%s: header: Properties: column '%s' has %d components", r->path, name, c);
            return HDMD_EFORMAT;
        }
        if (r->colpos[which] >= 0) {
            snprintf(r->err, r->errlen, "%s: header: Properties: column '%s' twice", r->path, name);
            return HDMD_EFORMAT;
        }
        r->colpos[which] = r->ncols;
        r->ncols += c;
        name = strtok_r(NULL, ":", &save);
    }
    return 0;
}

/* Every other key: the state's metadata, or kept verbatim in st->extra. */
static int header_other(xyz_reader *r, const char *key, const char *val, hdmd_state *st)
{
    if (!strcmp(key, "Time")) {
        if (parse_double(val, &st->time)) {
            snprintf(r->err, r->errlen, "%s: header: Time=%s is not a number", r->path, val);
            return HDMD_EFORMAT;
        }
    } else if (!strcmp(key, "seed")) {
        char *se;
        errno = 0;
        unsigned long long sd = strtoull(val, &se, 10);
        if (se == val || *se || errno) {
            snprintf(r->err, r->errlen, "%s: header: seed=%s is not a non-negative integer", r->path, val);
            return HDMD_EFORMAT;
        }
        st->seed = sd;
        st->has_seed = 1;
    } else if (!strcmp(key, "population")) {
        size_t len = strlen(val);
        if (len >= sizeof st->population) {
            snprintf(r->err, r->errlen, "%s: header: population=\"%.40s...\" is longer than %zu characters", r->path,
                     val, sizeof st->population - 1);
            return HDMD_EFORMAT;
        }
        memcpy(st->population, val, len + 1);
    } else if (!strcmp(key, "unit_length_m") || !strcmp(key, "temperature_K") || !strcmp(key, "density_kg_m3") ||
               !strcmp(key, "kT")) {
        double v;
        if (parse_double(val, &v)) {
            snprintf(r->err, r->errlen, "%s: header: %s=%s is not a number", r->path, key, val);
            return HDMD_EFORMAT;
        }
        if (!strcmp(key, "unit_length_m")) st->unit_length_m = v;
        else if (!strcmp(key, "temperature_K")) st->temperature_K = v;
        else if (!strcmp(key, "density_kg_m3")) st->density_kg_m3 = v;
        else st->kT = v;
    } else if (!strcmp(key, "pbc") || !strcmp(key, "precision")) {
        /* pbc: always periodic in x and y; precision: rewritten by the
         * writer that writes the file next.  Both accepted, not kept. */
    } else {
        size_t len = strlen(st->extra);
        int needq = strchr(val, ' ') != NULL;
        snprintf(st->extra + len, sizeof st->extra - len, "%s%s=%s%s%s", len ? " " : "", key, needq ? "\"" : "", val,
                 needq ? "\"" : "");
    }
    return 0;
}

/* The header's keys, then what must be there: Lattice, Properties, the five columns. */
static int read_header(xyz_reader *r, const kv *hdr, int nkv, hdmd_state *st)
{
    int have_lat = 0, have_props = 0, rc;
    for (int c = 0; c < NCOL; c++) r->colpos[c] = -1;
    r->ncols = 0;
    st->extra[0] = 0;
    for (int k = 0; k < nkv; k++) {
        const char *key = hdr[k].key, *val = hdr[k].val;
        if (!strcmp(key, "Lattice")) {
            if ((rc = header_lattice(r, val, st))) return rc;
            have_lat = 1;
        } else if (!strcmp(key, "Properties")) {
            if ((rc = header_properties(r, val))) return rc;
            have_props = 1;
        } else if ((rc = header_other(r, key, val, st))) {
            return rc;
        }
    }
    if (!have_lat) {
        snprintf(r->err, r->errlen, "%s: header: Lattice= is missing", r->path);
        return HDMD_EFORMAT;
    }
    if (!have_props) {
        snprintf(r->err, r->errlen, "%s: header: Properties= is missing", r->path);
        return HDMD_EFORMAT;
    }
    static const char *cname[NCOL] = { "id", "pos", "velo", "radius", "mass" };
    for (int c = 0; c < NCOL; c++)
        if (r->colpos[c] < 0) {
            snprintf(r->err, r->errlen, "%s: header: Properties lacks column '%s'", r->path, cname[c]);
            return HDMD_EFORMAT;
        }
    return 0;
}

/* One disk line into vals[0 .. ncols-1]. */
static int read_row(xyz_reader *r, size_t lineno, double *vals)
{
    int got = 0;
    char *p = r->line;
    for (;;) {
        while (*p == ' ' || *p == '\t') p++;
        if (!*p || *p == '\n' || *p == '\r') break;
        if (got == r->ncols) {
            snprintf(r->err, r->errlen, "%s: line %zu: more than %d columns", r->path, lineno, r->ncols);
            return HDMD_EFORMAT;
        }
        char *q;
        vals[got] = (double)XYZ_STRTO(p, &q);
        if (q == p || (*q && !isspace((unsigned char)*q))) {
            char tok[40];
            size_t tl = strcspn(p, " \t\r\n");
            if (tl > 39) tl = 39;
            memcpy(tok, p, tl);
            tok[tl] = 0;
            snprintf(r->err, r->errlen, "%s: line %zu: column %d: '%s' is not a number", r->path, lineno, got + 1, tok);
            return HDMD_EFORMAT;
        }
        got++;
        p = q;
    }
    if (got != r->ncols) {
        snprintf(r->err, r->errlen, "%s: line %zu: %d columns, expected %d", r->path, lineno, got, r->ncols);
        return HDMD_EFORMAT;
    }
    return 0;
}

/* The n disk lines, then nothing but blank lines. */
static int read_disks(xyz_reader *r, hdmd_state *st)
{
    double vals[16];
    int rc;
    for (size_t i = 0; i < st->n; i++) {
        size_t lineno = i + 3;
        if (!fgets(r->line, (int)r->cap, r->f)) {
            snprintf(r->err, r->errlen, "%s: line %zu: file ends after %zu of %zu disks", r->path, lineno, i, st->n);
            return HDMD_EFORMAT;
        }
        if ((rc = read_row(r, lineno, vals))) return rc;
        double idv = vals[r->colpos[COL_ID]];
        if (idv != floor(idv) || fabs(idv) > 9.0e15) {
            snprintf(r->err, r->errlen, "%s: line %zu: id '%g' is not an integer", r->path, lineno, idv);
            return HDMD_EFORMAT;
        }
        st->id[i] = (int64_t)idv;
        st->x[i] = (hdmd_real)vals[r->colpos[COL_POS]];
        st->y[i] = (hdmd_real)vals[r->colpos[COL_POS] + 1];
        st->vx[i] = (hdmd_real)vals[r->colpos[COL_VELO]];
        st->vy[i] = (hdmd_real)vals[r->colpos[COL_VELO] + 1];
        st->radius[i] = (hdmd_real)vals[r->colpos[COL_RADIUS]];
        st->mass[i] = (hdmd_real)vals[r->colpos[COL_MASS]];
    }
    /* anything after the last disk other than blank lines is an error */
    while (fgets(r->line, (int)r->cap, r->f)) {
        for (char *p = r->line; *p; p++)
            if (!isspace((unsigned char)*p)) {
                snprintf(r->err, r->errlen, "%s: more lines than the %zu disks announced on line 1", r->path, st->n);
                return HDMD_EFORMAT;
            }
    }
    return 0;
}

int hdmd_xyz_read(const char *path, hdmd_state *st, char *err, size_t errlen)
{
    memset(st, 0, sizeof *st);
    xyz_reader r = { .path = path, .cap = 1 << 16, .err = err, .errlen = errlen };
    r.f = fopen(path, "r");
    if (!r.f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return HDMD_EIO;
    }
    r.line = malloc(r.cap);
    kv *hdr = malloc(64 * sizeof *hdr);
    int rc = HDMD_EFORMAT;
    long long nn;
    if (!r.line || !hdr) {
        snprintf(err, errlen, "out of memory");
        rc = HDMD_ENOMEM;
        goto done;
    }
    if ((rc = read_count(&r, &nn))) goto done;
    rc = HDMD_EFORMAT;
    if (!fgets(r.line, (int)r.cap, r.f)) {
        snprintf(err, errlen, "%s: line 2: missing header line", path);
        goto done;
    }
    r.line[strcspn(r.line, "\r\n")] = 0;
    int nkv = parse_header(r.line, hdr, 64, err, errlen);
    if (nkv < 0) goto done;
    if ((rc = read_header(&r, hdr, nkv, st))) goto done;
    rc = HDMD_EFORMAT;
    /* The count on line 1 is checked against the file's size before it is
     * allocated: a disk's line holds ncols numbers, so it takes at least
     * 2 ncols bytes (a digit and a separator each); a huge count with a few
     * lines is a short file (exit 2), not an attempt to allocate it. */
    struct stat sb;
    if (fstat(fileno(r.f), &sb) == 0 && S_ISREG(sb.st_mode) &&
        (unsigned long long)nn > (unsigned long long)sb.st_size / (2u * (unsigned)r.ncols)) {
        snprintf(err, errlen,
                 "%s: line 1: number of disks %lld, but the file (%lld bytes) has room for at most %lld disk lines",
                 path, nn, (long long)sb.st_size, (long long)(sb.st_size / (2 * r.ncols)));
        goto done;
    }
    hdmd_state hd = *st; /* the header's fields, kept across the allocation */
    if ((rc = hdmd_state_alloc(st, (size_t)nn, err, errlen))) goto done;
    hd.n = st->n;
    hd.id = st->id;
    hd.x = st->x;
    hd.y = st->y;
    hd.vx = st->vx;
    hd.vy = st->vy;
    hd.radius = st->radius;
    hd.mass = st->mass;
    *st = hd;
    rc = read_disks(&r, st);
done:
    if (rc) hdmd_state_free(st);
    free(r.line);
    free(hdr);
    fclose(r.f);
    return rc;
}

void hdmd_xyz_fprint(FILE *f, const hdmd_state *st, const char *more)
{
    fprintf(f, "%zu\n", st->n);
    fprintf(f,
            "Lattice=\"%.17g 0 0 0 %.17g 0 0 0 1\" "
            "Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1 Time=%.17g pbc=\"T T F\"",
            st->lx, st->ly, st->time);
    if (st->has_seed) fprintf(f, " seed=%llu", (unsigned long long)st->seed);
    if (st->population[0]) fprintf(f, " population=\"%s\"", st->population);
    if (st->unit_length_m > 0) fprintf(f, " unit_length_m=%.17g", st->unit_length_m);
    if (st->temperature_K > 0) fprintf(f, " temperature_K=%.17g", st->temperature_K);
    if (st->density_kg_m3 > 0) fprintf(f, " density_kg_m3=%.17g", st->density_kg_m3);
    if (st->kT > 0) fprintf(f, " kT=%.17g", st->kT);
    if (st->extra[0]) fprintf(f, " %s", st->extra);
    if (more && more[0]) fprintf(f, " %s", more);
    fprintf(f, " precision=%s\n", HDMD_PRECISION_NAME);
    for (size_t i = 0; i < st->n; i++)
        fprintf(f, "%lld " XYZ_FMT " " XYZ_FMT " 0 " XYZ_FMT " " XYZ_FMT " 0 " XYZ_FMT " " XYZ_FMT "\n",
                (long long)st->id[i], st->x[i], st->y[i], st->vx[i], st->vy[i], st->radius[i], st->mass[i]);
}

int hdmd_xyz_write(const char *path, const hdmd_state *st, char *err, size_t errlen)
{
    FILE *f;
    char *tmp;
    int orc = hdmd_atomic_open(path, &f, &tmp, err, errlen);
    if (orc) return orc;
    hdmd_xyz_fprint(f, st, NULL);
    int rc = hdmd_atomic_commit(f, tmp, path, err, errlen);
    free(tmp);
    return rc;
}
