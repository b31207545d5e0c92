/* io/checkpoint.c -- the checkpoint file: a versioned container of named
 * binary sections with a checksum (docs/INTERFACE.md, "Checkpoints").
 *
 *   line 1   "hdmd-checkpoint 2\n"                      magic and format version
 *            (2 adds the "observe" section; 1 is still read)
 *   line 2   "precision=double real_bytes=8 endian=little n=N sections=K
 *             payload_bytes=L fnv1a64=HHHHHHHHHHHHHHHH\n"
 *   payload  K sections: name (16 bytes, NUL-padded), length (8 bytes,
 *            little-endian), then that many bytes
 *
 * Invariants: a file on disk is complete (io/atomic.h: PATH.tmp, then
 * rename); the checksum is FNV-1a 64 over the payload bytes exactly as
 * stored; a reader refuses, with a message naming what is wrong, any file
 * whose magic, version, precision, record size, length or checksum differs
 * from what this engine writes.  Values inside sections are raw bytes of
 * this build (hence the precision and endianness in the header), so they
 * come back bit for bit. */
#define _GNU_SOURCE
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include <unistd.h>
#include <sys/stat.h>

#include "hdmd.h"
#include "io/atomic.h"

void hdmd_buf_put(hdmd_buf *b, const void *src, size_t len)
{
    if (b->bad) return;
    if (b->len + len > b->cap) {
        size_t cap = b->cap ? b->cap : 256;
        while (cap < b->len + len) cap *= 2;
        unsigned char *np = realloc(b->p, cap);
        if (!np) {
            b->bad = 1;
            return;
        }
        b->p = np;
        b->cap = cap;
    }
    if (len) memcpy(b->p + b->len, src, len);
    b->len += len;
}

int hdmd_buf_get(hdmd_buf *b, void *dst, size_t len)
{
    if (b->bad || len > b->len - b->pos) {
        b->bad = 1;
        memset(dst, 0, len);
        return -1;
    }
    memcpy(dst, b->p + b->pos, len);
    b->pos += len;
    return 0;
}

void hdmd_buf_free(hdmd_buf *b)
{
    free(b->p);
    memset(b, 0, sizeof *b);
}

hdmd_buf *hdmd_checkpoint_add(hdmd_checkpoint *ck, const char *name)
{
    if (ck->nsec >= HDMD_CHECKPOINT_MAXSEC || strlen(name) >= sizeof ck->name[0]) return NULL;
    hdmd_buf *b = &ck->sec[ck->nsec];
    memset(b, 0, sizeof *b);
    memset(ck->name[ck->nsec], 0, sizeof ck->name[0]);
    memcpy(ck->name[ck->nsec], name, strlen(name));
    ck->nsec++;
    return b;
}

hdmd_buf *hdmd_checkpoint_section(hdmd_checkpoint *ck, const char *name)
{
    for (int k = 0; k < ck->nsec; k++)
        if (!strncmp(ck->name[k], name, sizeof ck->name[k])) {
            ck->sec[k].pos = 0;
            return &ck->sec[k];
        }
    return NULL;
}

void hdmd_checkpoint_free(hdmd_checkpoint *ck)
{
    for (int k = 0; k < ck->nsec; k++) hdmd_buf_free(&ck->sec[k]);
    ck->nsec = 0;
}

static uint64_t fnv1a(uint64_t h, const unsigned char *p, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        h ^= p[k];
        h *= 1099511628211ULL;
    }
    return h;
}
#define FNV_BASIS 14695981039346656037ULL

static void le64(unsigned char *p, uint64_t v)
{
    for (int k = 0; k < 8; k++) p[k] = (unsigned char)(v >> (8 * k));
}
static uint64_t rd64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int k = 0; k < 8; k++) v |= (uint64_t)p[k] << (8 * k);
    return v;
}

static int little_endian(void)
{
    const uint16_t one = 1;
    return *(const unsigned char *)&one == 1;
}

int hdmd_checkpoint_write(const char *path, const hdmd_checkpoint *ck, char *err, size_t errlen)
{
    uint64_t h = FNV_BASIS, total = 0;
    unsigned char hdr[24];
    for (int k = 0; k < ck->nsec; k++) {
        if (ck->sec[k].bad) {
            snprintf(err, errlen, "checkpoint %s: out of memory", path);
            return HDMD_ENOMEM;
        }
        memset(hdr, 0, sizeof hdr);
        memcpy(hdr, ck->name[k], 16);
        le64(hdr + 16, (uint64_t)ck->sec[k].len);
        h = fnv1a(h, hdr, sizeof hdr);
        h = fnv1a(h, ck->sec[k].p, ck->sec[k].len);
        total += sizeof hdr + ck->sec[k].len;
    }
    FILE *f;
    char *tmp;
    int rc = hdmd_atomic_open(path, &f, &tmp, err, errlen);
    if (rc) return rc;
    fprintf(f, "hdmd-checkpoint %d\n", HDMD_CHECKPOINT_VERSION);
    fprintf(f, "precision=%s real_bytes=%zu endian=%s n=%zu sections=%d payload_bytes=%llu fnv1a64=%016llx\n",
            HDMD_PRECISION_NAME, sizeof(hdmd_real), little_endian() ? "little" : "big", ck->n, ck->nsec,
            (unsigned long long)total, (unsigned long long)h);
    for (int k = 0; k < ck->nsec; k++) {
        memset(hdr, 0, sizeof hdr);
        memcpy(hdr, ck->name[k], 16);
        le64(hdr + 16, (uint64_t)ck->sec[k].len);
        fwrite(hdr, 1, sizeof hdr, f);
        if (ck->sec[k].len) fwrite(ck->sec[k].p, 1, ck->sec[k].len, f);
    }
    rc = hdmd_atomic_commit(f, tmp, path, err, errlen);
    free(tmp);
    return rc;
}

int hdmd_checkpoint_read(const char *path, hdmd_checkpoint *ck, char *err, size_t errlen)
{
    memset(ck, 0, sizeof *ck);
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "checkpoint %s: cannot read: %s", path, strerror(errno));
        return HDMD_EIO;
    }
    char line[512];
    int rc = HDMD_EFORMAT;
    unsigned char *pay = NULL;
    int version = 0;
    if (!fgets(line, sizeof line, f) || sscanf(line, "hdmd-checkpoint %d", &version) != 1) {
        snprintf(err, errlen, "checkpoint %s: not an hdmd checkpoint (its first line is not 'hdmd-checkpoint VERSION')",
                 path);
        goto out;
    }
    if (version < 1 || version > HDMD_CHECKPOINT_VERSION) {
        snprintf(err, errlen, "checkpoint %s: format version %d; this engine reads versions 1 to %d", path, version,
                 HDMD_CHECKPOINT_VERSION);
        goto out;
    }
    char prec[32], endian[16];
    size_t rb = 0, n = 0;
    int nsec = 0;
    unsigned long long total = 0, sum = 0;
    if (!fgets(line, sizeof line, f) ||
        sscanf(line, "precision=%31s real_bytes=%zu endian=%15s n=%zu sections=%d payload_bytes=%llu fnv1a64=%llx",
               prec, &rb, endian, &n, &nsec, &total, &sum) != 7) {
        snprintf(err, errlen, "checkpoint %s: header line 2 is malformed (truncated file?)", path);
        goto out;
    }
    if (strcmp(prec, HDMD_PRECISION_NAME) || rb != sizeof(hdmd_real)) {
        snprintf(err, errlen,
                 "checkpoint %s: precision = %s (%zu-byte reals), but this engine is built for %s "
                 "(%zu bytes): resume with the engine build that wrote it",
                 path, prec, rb, HDMD_PRECISION_NAME, sizeof(hdmd_real));
        goto out;
    }
    if (strcmp(endian, little_endian() ? "little" : "big")) {
        snprintf(err, errlen, "checkpoint %s: endian = %s differs from this machine's", path, endian);
        goto out;
    }
    if (nsec < 0 || nsec > HDMD_CHECKPOINT_MAXSEC) {
        snprintf(err, errlen, "checkpoint %s: sections = %d (at most %d)", path, nsec, HDMD_CHECKPOINT_MAXSEC);
        goto out;
    }
    long start = ftell(f);
    if (fseek(f, 0, SEEK_END) || start < 0) {
        snprintf(err, errlen, "checkpoint %s: cannot seek", path);
        rc = HDMD_EIO;
        goto out;
    }
    unsigned long long have = (unsigned long long)(ftell(f) - start);
    if (have != total) {
        snprintf(err, errlen, "checkpoint %s: %s: payload is %llu bytes, the header says payload_bytes = %llu", path,
                 have < total ? "truncated" : "trailing bytes", have, total);
        goto out;
    }
    fseek(f, start, SEEK_SET);
    pay = malloc(total ? total : 1);
    if (!pay) {
        snprintf(err, errlen, "checkpoint %s: out of memory (%llu bytes)", path, total);
        rc = HDMD_ENOMEM;
        goto out;
    }
    if (fread(pay, 1, total, f) != total) {
        snprintf(err, errlen, "checkpoint %s: read failed", path);
        rc = HDMD_EIO;
        goto out;
    }
    uint64_t h = fnv1a(FNV_BASIS, pay, total);
    if (h != sum) {
        snprintf(err, errlen,
                 "checkpoint %s: corrupted: the payload's FNV-1a checksum is %016llx, the header says "
                 "fnv1a64 = %016llx",
                 path, (unsigned long long)h, sum);
        goto out;
    }
    size_t at = 0;
    for (int k = 0; k < nsec; k++) {
        if (total - at < 24) {
            snprintf(err, errlen, "checkpoint %s: section %d: header beyond the payload", path, k);
            goto out;
        }
        uint64_t len = rd64(pay + at + 16);
        if (len > total - at - 24) {
            snprintf(err, errlen, "checkpoint %s: section %d: length %llu beyond the payload", path, k,
                     (unsigned long long)len);
            goto out;
        }
        char name[17];
        memcpy(name, pay + at, 16);
        name[16] = 0;
        hdmd_buf *b = hdmd_checkpoint_add(ck, name);
        if (!b) {
            snprintf(err, errlen, "checkpoint %s: section %d: bad name", path, k);
            goto out;
        }
        hdmd_buf_put(b, pay + at + 24, (size_t)len);
        if (b->bad) {
            snprintf(err, errlen, "checkpoint %s: out of memory", path);
            rc = HDMD_ENOMEM;
            goto out;
        }
        at += 24 + (size_t)len;
    }
    if (at != total) {
        snprintf(err, errlen, "checkpoint %s: %llu bytes after the last section", path,
                 (unsigned long long)(total - at));
        goto out;
    }
    ck->n = n;
    ck->version = version;
    rc = HDMD_OK;
out:
    free(pay);
    fclose(f);
    if (rc) hdmd_checkpoint_free(ck);
    return rc;
}

FILE *hdmd_checkpoint_continue(const char *tmp, int64_t bytes, const char *mode, char *err, size_t errlen)
{
    struct stat sb;
    if (stat(tmp, &sb)) {
        /* paths are as the first run was given them: a resume elsewhere misses relative ones */
        snprintf(err, errlen,
                 "%s, written so far, is missing (%s): the run cannot continue it (paths are as given to the "
                 "first run: resume in its directory)",
                 tmp, strerror(errno));
        return NULL;
    }
    if ((int64_t)sb.st_size < bytes) {
        snprintf(err, errlen, "%s, written so far, has %lld bytes, fewer than the %lld the checkpoint recorded", tmp,
                 (long long)sb.st_size, (long long)bytes);
        return NULL;
    }
    if (truncate(tmp, (off_t)bytes)) {
        snprintf(err, errlen, "%s, written so far: cannot cut it to %lld bytes: %s", tmp, (long long)bytes,
                 strerror(errno));
        return NULL;
    }
    FILE *f = fopen(tmp, mode);
    if (f && strcmp(mode, "a") && fseek(f, (long)bytes, SEEK_SET)) {
        fclose(f);
        f = NULL;
    }
    if (!f) snprintf(err, errlen, "%s, written so far: cannot reopen it: %s", tmp, strerror(errno));
    return f;
}
