/* io/atomic.h -- write-to-temp-then-rename for every output file (internal).
 *
 *   FILE *f; char *tmp;
 *   if ((rc = hdmd_atomic_open(path, &f, &tmp, err, errlen))) return rc;
 *   ... write to f ...
 *   rc = hdmd_atomic_commit(f, tmp, path, err, errlen);   free(tmp);
 *
 * Outputs that must appear together are closed first (hdmd_atomic_close) and
 * renamed last, one after the other (hdmd_atomic_rename).  Every function
 * removes the temporary file when it fails; none frees tmp. */
#ifndef HDMD_IO_ATOMIC_H
#define HDMD_IO_ATOMIC_H
#include <stdio.h>

#include "hdmd.h"

/* PATH.tmp (malloc'd), NULL when out of memory. */
char *hdmd_atomic_tmp_name(const char *path);
/* Opens PATH.tmp for writing as *f, named *tmp: HDMD_OK, or HDMD_ENOMEM / HDMD_EIO
 * with *f and *tmp NULL and err set. */
int hdmd_atomic_open(const char *path, FILE **f, char **tmp, char *err, size_t errlen);
/* Closes f, checking every write: HDMD_OK or HDMD_EIO. */
int hdmd_atomic_close(FILE *f, const char *tmp, char *err, size_t errlen);
/* Renames the complete temporary file onto PATH: HDMD_OK or HDMD_EIO. */
int hdmd_atomic_rename(const char *tmp, const char *path, char *err, size_t errlen);
/* hdmd_atomic_close, then hdmd_atomic_rename. */
int hdmd_atomic_commit(FILE *f, const char *tmp, const char *path, char *err, size_t errlen);
/* Whether PATH (or, with prefix, every PATH<suffix>) can be written as above:
 * its directory exists and takes new files, and PATH is not a directory.
 * HDMD_OK, or HDMD_EINVAL with err naming the directory and what is wrong
 * (nothing is created).  For checking every output before a run begins. */
int hdmd_atomic_writable(const char *path, int prefix, char *err, size_t errlen);
#endif
