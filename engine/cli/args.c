/* cli/args.c -- numbers and option names on the command line (cli/args.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/args.h"

int hdmd_arg_real(const char *cmd, const char *flag, const char *v, double lo, int strict, double *out)
{
    char *end;
    errno = 0;
    double x = strtod(v, &end);
    int ok = end != v && !*end && !errno && isfinite(x) && (strict ? x > lo : x >= lo);
    if (ok) {
        *out = x;
        return 0;
    }
    if (isinf(lo)) fprintf(stderr, "hdmd %s: %s = '%s' is not a finite number\n", cmd, flag, v);
    else if (strict && lo == 0) fprintf(stderr, "hdmd %s: %s = '%s' must be a positive number\n", cmd, flag, v);
    else fprintf(stderr, "hdmd %s: %s = '%s' must be a number %s %g\n", cmd, flag, v, strict ? ">" : ">=", lo);
    return -1;
}

int hdmd_arg_i64(const char *cmd, const char *flag, const char *v, int64_t lo, int64_t *out)
{
    char *end;
    errno = 0;
    long long x = strtoll(v, &end, 10);
    if (end == v || *end || errno || x < lo) {
        fprintf(stderr, "hdmd %s: %s = '%s' must be an integer >= %lld\n", cmd, flag, v, (long long)lo);
        return -1;
    }
    *out = x;
    return 0;
}

int hdmd_arg_u64(const char *cmd, const char *flag, const char *v, uint64_t lo, uint64_t *out)
{
    char *end;
    errno = 0;
    /* strtoull accepts a sign (and wraps "-1" to 2^64-1) and leading space */
    if (*v && *v != '-' && *v != '+' && *v != ' ') {
        unsigned long long x = strtoull(v, &end, 10);
        if (end != v && !*end && !errno && x >= lo) {
            *out = x;
            return 0;
        }
    }
    fprintf(stderr, "hdmd %s: %s = '%s' must be an integer in %llu .. 2^64-1\n", cmd, flag, v, (unsigned long long)lo);
    return -1;
}

int hdmd_arg_known(const char *flag, const char *const *names)
{
    for (int q = 0; names[q]; q++)
        if (!strcmp(flag, names[q])) return 1;
    return 0;
}
