/* io/atomic.c -- write to a temporary file, then rename: the one way every
 * output file of the engine is written (state files, summaries, event logs,
 * observables, reports, geometry tables).
 *
 * Invariant: an output appears under its final name only once it is
 * complete: it is written as PATH.tmp beside it (same file system, so the
 * rename is atomic) and renamed by hdmd_atomic_commit; on any failure the
 * temporary file is removed and PATH is left as it was. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "io/atomic.h"

char *hdmd_atomic_tmp_name(const char *path)
{
    size_t n = strlen(path);
    char *t = malloc(n + 5);
    if (t) {
        memcpy(t, path, n);
        memcpy(t + n, ".tmp", 5);
    }
    return t;
}

int hdmd_atomic_open(const char *path, FILE **f, char **tmp, char *err, size_t errlen)
{
    *f = NULL;
    *tmp = hdmd_atomic_tmp_name(path);
    if (!*tmp) {
        snprintf(err, errlen, "%s: out of memory", path);
        return HDMD_ENOMEM;
    }
    *f = fopen(*tmp, "w");
    if (!*f) {
        snprintf(err, errlen, "%s: cannot write: %s", *tmp, strerror(errno));
        free(*tmp);
        *tmp = NULL;
        return HDMD_EIO;
    }
    return HDMD_OK;
}

int hdmd_atomic_close(FILE *f, const char *tmp, char *err, size_t errlen)
{
    int bad = ferror(f);
    if (fclose(f) || bad) {
        snprintf(err, errlen, "%s: write failed: %s", tmp, strerror(errno));
        remove(tmp);
        return HDMD_EIO;
    }
    return HDMD_OK;
}

int hdmd_atomic_rename(const char *tmp, const char *path, char *err, size_t errlen)
{
    if (rename(tmp, path)) {
        snprintf(err, errlen, "%s: cannot rename from %s: %s", path, tmp, strerror(errno));
        remove(tmp);
        return HDMD_EIO;
    }
    return HDMD_OK;
}

int hdmd_atomic_commit(FILE *f, const char *tmp, const char *path, char *err, size_t errlen)
{
    int rc = hdmd_atomic_close(f, tmp, err, errlen);
    return rc ? rc : hdmd_atomic_rename(tmp, path, err, errlen);
}
