/* cli/checkpoint.c -- the sections of an `hdmd run` checkpoint beside the
 * simulation's own (dynamics/checkpoint.c): "run" (hdmd_run_record), "state"
 * (the state's ids and header metadata), "sim" and, from format version 2,
 * "observe" (cli/run.c's observables: settings and accumulators, built and
 * read there).  The file format is
 * io/checkpoint.c's; docs/INTERFACE.md describes the whole. */
#define _GNU_SOURCE
#include <errno.h>
#include <stdlib.h>
#include <math.h>
#include <string.h>
#include <stdio.h>
#include <unistd.h>
#include <sys/stat.h>

#include "cli/cli.h"

#define PUT(x) hdmd_buf_put(b, &(x), sizeof(x))
#define GET(x) hdmd_buf_get(b, &(x), sizeof(x))

static void put_str(hdmd_buf *b, const char *s)
{
    uint32_t n = (uint32_t)strlen(s);
    PUT(n);
    hdmd_buf_put(b, s, n);
}

static void get_str(hdmd_buf *b, char *s, size_t cap)
{
    uint32_t n = 0;
    GET(n);
    if (n >= cap) {
        b->bad = 1;
        s[0] = 0;
        return;
    }
    hdmd_buf_get(b, s, n);
    s[n] = 0;
}

int hdmd_cli_checkpoint_write(const char *path, const hdmd_run_record *rec, const hdmd_sim *s, const hdmd_state *st,
                              const hdmd_buf *observe, char *err, size_t errlen)
{
    hdmd_checkpoint ck;
    memset(&ck, 0, sizeof ck);
    ck.n = st->n;
    hdmd_buf *b = hdmd_checkpoint_add(&ck, "run");
    PUT(rec->warmup);
    PUT(rec->ncoll);
    PUT(rec->phase);
    hdmd_counters_put(b, &rec->cw);
    PUT(rec->ke0);
    PUT(rec->p0[0]);
    PUT(rec->p0[1]);
    PUT(rec->t_meas0);
    PUT(rec->wall);
    PUT(rec->cpu);
    PUT(rec->every);
    PUT(rec->log_bytes);
    PUT(rec->log_rows);
    PUT(rec->resumes);
    PUT(rec->observe);
    put_str(b, rec->state_path);
    put_str(b, rec->log_path);
    b = hdmd_checkpoint_add(&ck, "state");
    uint64_t n = st->n;
    PUT(n);
    PUT(st->lx);
    PUT(st->ly);
    int32_t has_seed = st->has_seed;
    PUT(has_seed);
    PUT(st->seed);
    put_str(b, st->population);
    PUT(st->unit_length_m);
    PUT(st->temperature_K);
    PUT(st->density_kg_m3);
    PUT(st->kT);
    put_str(b, st->extra);
    hdmd_buf_put(b, st->id, st->n * sizeof *st->id);
    int rc = hdmd_sim_save(s, hdmd_checkpoint_add(&ck, "sim"));
    b = hdmd_checkpoint_add(&ck, "observe");
    if (!rc && observe) {
        hdmd_buf_put(b, observe->p, observe->len);
        if (b->bad || observe->bad) rc = HDMD_ENOMEM;
    }
    if (rc) snprintf(err, errlen, "checkpoint %s: out of memory", path);
    else rc = hdmd_checkpoint_write(path, &ck, err, errlen);
    hdmd_checkpoint_free(&ck);
    return rc;
}

int hdmd_cli_checkpoint_read(const char *path, hdmd_run_record *rec, hdmd_sim **s, hdmd_state *st, hdmd_buf *observe,
                             char *err, size_t errlen)
{
    hdmd_checkpoint ck;
    *s = NULL;
    memset(st, 0, sizeof *st);
    memset(rec, 0, sizeof *rec);
    int rc = hdmd_checkpoint_read(path, &ck, err, errlen);
    if (rc) return rc;
    hdmd_buf *b = hdmd_checkpoint_section(&ck, "run");
    if (!b) {
        snprintf(err, errlen, "checkpoint %s: no 'run' section (not written by hdmd run?)", path);
        rc = HDMD_EFORMAT;
        goto out;
    }
    GET(rec->warmup);
    GET(rec->ncoll);
    GET(rec->phase);
    int cw_bad = hdmd_counters_get(b, &rec->cw);
    GET(rec->ke0);
    GET(rec->p0[0]);
    GET(rec->p0[1]);
    GET(rec->t_meas0);
    GET(rec->wall);
    GET(rec->cpu);
    GET(rec->every);
    GET(rec->log_bytes);
    GET(rec->log_rows);
    GET(rec->resumes);
    GET(rec->observe);
    get_str(b, rec->state_path, sizeof rec->state_path);
    get_str(b, rec->log_path, sizeof rec->log_path);
    if (b->bad || b->pos != b->len || rec->warmup < 0 || rec->ncoll < 0 || rec->phase < 0 || rec->phase > 1 ||
        rec->log_bytes < 0 || rec->every < 0) {
        snprintf(err, errlen,
                 "checkpoint %s: the 'run' section is malformed (phase = %d, warmup = %lld, "
                 "collisions = %lld)",
                 path, (int)rec->phase, (long long)rec->warmup, (long long)rec->ncoll);
        rc = HDMD_EFORMAT;
        goto out;
    }
    /* what the summary reports from (the measurement's start, the earlier
     * processes' seconds): finite, so that the summary's numbers are */
    if (cw_bad || !(isfinite(rec->ke0) && rec->ke0 >= 0) || !isfinite(rec->p0[0]) || !isfinite(rec->p0[1]) ||
        !isfinite(rec->t_meas0) || !(isfinite(rec->wall) && rec->wall >= 0) || !(isfinite(rec->cpu) && rec->cpu >= 0) ||
        rec->log_rows < 0 || rec->resumes < 0) {
        snprintf(err, errlen,
                 "checkpoint %s: the 'run' section's measurement start is not valid (kinetic energy %g, momentum "
                 "(%g, %g), time %g, %g s wall, %g s CPU, %lld log rows, %lld resumes, warm-up counters %s)",
                 path, rec->ke0, rec->p0[0], rec->p0[1], rec->t_meas0, rec->wall, rec->cpu, (long long)rec->log_rows,
                 (long long)rec->resumes, cw_bad ? "negative or not finite" : "valid");
        rc = HDMD_EFORMAT;
        goto out;
    }
    b = hdmd_checkpoint_section(&ck, "state");
    uint64_t n = 0;
    if (!b || hdmd_buf_get(b, &n, sizeof n) || n != ck.n) {
        snprintf(err, errlen,
                 "checkpoint %s: the 'state' section is missing or its n differs from the header's n = %zu", path,
                 ck.n);
        rc = HDMD_EFORMAT;
        goto out;
    }
    if (n > (b->len - b->pos) / sizeof(int64_t)) {
        snprintf(err, errlen, "checkpoint %s: the 'state' section is too short for n = %llu disks", path,
                 (unsigned long long)n);
        rc = HDMD_EFORMAT;
        goto out;
    }
    if ((rc = hdmd_state_alloc(st, (size_t)n, err, errlen))) goto out;
    GET(st->lx);
    GET(st->ly);
    int32_t has_seed = 0;
    GET(has_seed);
    GET(st->seed);
    st->has_seed = has_seed;
    get_str(b, st->population, sizeof st->population);
    GET(st->unit_length_m);
    GET(st->temperature_K);
    GET(st->density_kg_m3);
    GET(st->kT);
    get_str(b, st->extra, sizeof st->extra);
    hdmd_buf_get(b, st->id, st->n * sizeof *st->id);
    if (b->bad || b->pos != b->len) {
        snprintf(err, errlen, "checkpoint %s: the 'state' section is malformed", path);
        rc = HDMD_EFORMAT;
        goto out;
    }
    b = hdmd_checkpoint_section(&ck, "sim");
    if (!b) {
        snprintf(err, errlen, "checkpoint %s: no 'sim' section", path);
        rc = HDMD_EFORMAT;
        goto out;
    }
    char e2[400];
    if ((rc = hdmd_sim_restore(s, b, st->n, e2, sizeof e2))) {
        snprintf(err, errlen, "%s: %s", path, e2);
        goto out;
    }
    hdmd_sim_sync(*s, st);
    /* the state section's box and ids with the disks restored: what the
     * dump and the summary will say (the sim section has its own box) */
    double blx, bly;
    hdmd_sim_box(*s, &blx, &bly);
    if ((hdmd_real)st->lx != (hdmd_real)blx ||
        (hdmd_real)st->ly != (hdmd_real)bly) { /* (a float build's box is rounded) */
        snprintf(err, errlen,
                 "checkpoint %s: the 'state' section's box %.17g x %.17g is not the simulation's %.17g x %.17g", path,
                 st->lx, st->ly, blx, bly);
        rc = HDMD_EFORMAT;
        goto out;
    }
    if ((rc = hdmd_state_validate(st, 0, 0, e2, sizeof e2))) {
        snprintf(err, errlen, "checkpoint %s: the saved state: %s", path, e2);
        rc = HDMD_EFORMAT;
        goto out;
    }
    if ((b = hdmd_checkpoint_section(&ck, "observe"))) {
        hdmd_buf_put(observe, b->p, b->len);
        if (observe->bad) {
            snprintf(err, errlen, "checkpoint %s: out of memory", path);
            rc = HDMD_ENOMEM;
        }
        observe->pos = 0;
    } else if (ck.version >= 2) {
        snprintf(err, errlen, "checkpoint %s: no 'observe' section (format version %d has one)", path, ck.version);
        rc = HDMD_EFORMAT;
    }
out:
    hdmd_checkpoint_free(&ck);
    if (rc) {
        hdmd_sim_free(*s);
        *s = NULL;
        hdmd_state_free(st);
    }
    return rc;
}
