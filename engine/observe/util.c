/* observe/util.c -- temp-file-and-rename for the observable writers.
 *
 * Invariant: an observable's output appears under its final name only once it
 * is complete (written as PATH.tmp, renamed by hdmd_obs_commit). */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "observe/observe.h"

char *hdmd_obs_tmp_name(const char *path)
{
    size_t n = strlen(path);
    char *t = malloc(n + 5);
    if (t) { memcpy(t, path, n); memcpy(t + n, ".tmp", 5); }
    return t;
}

int hdmd_obs_commit(FILE *f, const char *tmp, const char *path, char *err, size_t errlen)
{
    int bad = ferror(f);
    if (fclose(f) || bad) {
        snprintf(err, errlen, "%s: write failed: %s", tmp, strerror(errno));
        remove(tmp);
        return HDMD_EIO;
    }
    if (rename(tmp, path)) {
        snprintf(err, errlen, "%s: cannot rename from %s: %s", path, tmp, strerror(errno));
        remove(tmp);
        return HDMD_EIO;
    }
    return HDMD_OK;
}
