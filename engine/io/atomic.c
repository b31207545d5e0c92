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
#include <sys/stat.h>
#include <unistd.h>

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

/* The outputs are written at the end of a run, which may have taken hours:
 * a directory that does not exist (a typo) must be found before it starts. */
int hdmd_atomic_writable(const char *path, int prefix, char *err, size_t errlen)
{
    const char *slash = strrchr(path, '/');
    size_t n = slash ? (size_t)(slash - path) : 1;
    char *dir = malloc(n + 1);
    if (!dir) {
        snprintf(err, errlen, "%s: out of memory", path);
        return HDMD_ENOMEM;
    }
    if (!slash) memcpy(dir, ".", 2);
    else if (n == 0) memcpy(dir, "/", 2); /* a file at the root */
    else {
        memcpy(dir, path, n);
        dir[n] = 0;
    }
    struct stat st;
    int rc = HDMD_OK;
    if (stat(dir, &st)) {
        snprintf(err, errlen, "%s: directory %s: %s", path, dir, strerror(errno));
        rc = HDMD_EINVAL;
    } else if (!S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "%s: %s is not a directory", path, dir);
        rc = HDMD_EINVAL;
    } else if (access(dir, W_OK | X_OK)) {
        snprintf(err, errlen, "%s: directory %s takes no new files: %s", path, dir, strerror(errno));
        rc = HDMD_EINVAL;
    } else if (!prefix && !stat(path, &st) && S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "%s is a directory", path);
        rc = HDMD_EINVAL;
    }
    free(dir);
    return rc;
}
