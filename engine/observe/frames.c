/* observe/frames.c -- trajectory frames, extended XYZ or GSD.
 *
 * XYZ: every frame is a complete state block in the format of io/xyz.c
 * (docs/INTERFACE.md), with `frame=K collisions=C` added to the comment line,
 * so any single frame cut out of the file is itself a valid state file.
 * GSD: observe/gsd.c.
 *
 * Invariant: the frames go to PATH.tmp; PATH appears only after
 * hdmd_frames_finish(); hdmd_frames_abort() removes the partial file.
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "io/atomic.h"
#include "observe/observe.h"


int hdmd_frames_open(hdmd_frames *fr, const char *path, hdmd_frames_format format, char *err, size_t errlen)
{
    memset(fr, 0, sizeof *fr);
    fr->format = format;
    size_t n = strlen(path);
    fr->path = malloc(n + 1);
    fr->tmp = hdmd_atomic_tmp_name(path);
    if (!fr->path || !fr->tmp) {
        free(fr->path);
        free(fr->tmp);
        snprintf(err, errlen, "out of memory");
        return HDMD_ENOMEM;
    }
    memcpy(fr->path, path, n + 1);
    int rc = HDMD_OK;
    if (format == HDMD_FRAMES_XYZ) {
        fr->xyz = fopen(fr->tmp, "w");
        if (!fr->xyz) {
            snprintf(err, errlen, "%s: cannot write: %s", fr->tmp, strerror(errno));
            rc = HDMD_EIO;
        }
    } else {
        rc = hdmd_gsd_open(&fr->gsd, fr->tmp, err, errlen);
    }
    if (rc) {
        free(fr->path);
        free(fr->tmp);
        fr->path = fr->tmp = NULL;
    }
    return rc;
}

static int xyz_frame(hdmd_frames *fr, const hdmd_state *st, long long collisions)
{
    char more[96];
    snprintf(more, sizeof more, "frame=%zu collisions=%lld", fr->frames, collisions);
    hdmd_xyz_fprint(fr->xyz, st, more);
    FILE *f = fr->xyz;
    return ferror(f) ? HDMD_EIO : HDMD_OK;
}

int hdmd_frames_add(hdmd_frames *fr, const hdmd_state *st, long long collisions, char *err, size_t errlen)
{
    int rc;
    if (fr->format == HDMD_FRAMES_XYZ) {
        rc = xyz_frame(fr, st, collisions);
        if (rc) snprintf(err, errlen, "%s: write failed: %s", fr->tmp, strerror(errno));
    } else {
        rc = hdmd_gsd_frame(fr->gsd, st, collisions, err, errlen);
    }
    if (!rc) fr->frames++;
    return rc;
}

int hdmd_frames_finish(hdmd_frames *fr, char *err, size_t errlen)
{
    int rc;
    if (fr->format == HDMD_FRAMES_XYZ) {
        rc = hdmd_atomic_commit(fr->xyz, fr->tmp, fr->path, err, errlen);
        fr->xyz = NULL;
    } else {
        rc = hdmd_gsd_close(fr->gsd, err, errlen);
        fr->gsd = NULL;
        if (!rc) rc = hdmd_atomic_rename(fr->tmp, fr->path, err, errlen);
        else remove(fr->tmp);
    }
    free(fr->path);
    free(fr->tmp);
    fr->path = fr->tmp = NULL;
    return rc;
}

void hdmd_frames_abort(hdmd_frames *fr)
{
    if (fr->xyz) fclose(fr->xyz);
    if (fr->gsd) hdmd_gsd_discard(fr->gsd);
    if (fr->tmp) remove(fr->tmp);
    free(fr->path);
    free(fr->tmp);
    memset(fr, 0, sizeof *fr);
}
