/* cli/args.c -- numbers and option names on the command line (cli/args.h). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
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
    if (isinf(lo)) hdmd_cli_err("hdmd %s: %s = '%s' is not a finite number\n", cmd, flag, v);
    else if (strict && lo == 0) hdmd_cli_err("hdmd %s: %s = '%s' must be a positive number\n", cmd, flag, v);
    else hdmd_cli_err("hdmd %s: %s = '%s' must be a number %s %g\n", cmd, flag, v, strict ? ">" : ">=", lo);
    return -1;
}

int hdmd_arg_i64(const char *cmd, const char *flag, const char *v, int64_t lo, int64_t *out)
{
    char *end;
    errno = 0;
    long long x = strtoll(v, &end, 10);
    if (end == v || *end || errno || x < lo) {
        hdmd_cli_err("hdmd %s: %s = '%s' must be an integer in %lld .. 2^63-1\n", cmd, flag, v, (long long)lo);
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
    hdmd_cli_err("hdmd %s: %s = '%s' must be an integer in %llu .. 2^64-1\n", cmd, flag, v, (unsigned long long)lo);
    return -1;
}

int hdmd_arg_known(const char *flag, const char *const *names)
{
    for (int q = 0; names[q]; q++)
        if (!strcmp(flag, names[q])) return 1;
    return 0;
}

int hdmd_arg_file(const char *cmd, const char *flag, const char *v)
{
    if (*v) return 0;
    hdmd_cli_err("hdmd %s: %s needs a file name, not an empty string\n", cmd, flag);
    return -1;
}

void hdmd_cli_err(const char *fmt, ...)
{
    char small[1024], *buf = small;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(small, sizeof small, fmt, ap);
    va_end(ap);
    if (n < 0) {
        fputs("hdmd: (a message could not be formatted)\n", stderr);
        return;
    }
    if ((size_t)n >= sizeof small) { /* a long message: format it again in full */
        if (!(buf = malloc((size_t)n + 1))) buf = small, n = (int)sizeof small - 1; /* the part that fits */
        else {
            va_start(ap, fmt);
            vsnprintf(buf, (size_t)n + 1, fmt, ap);
            va_end(ap);
        }
    }
    /* escaped into one buffer (at most 6 bytes for one), written in one call */
    char *outb = malloc(6 * (size_t)n + 1);
    if (!outb) {
        if (buf != small) free(buf);
        fputs("hdmd: out of memory for a message\n", stderr);
        return;
    }
    size_t m = 0, keep = (size_t)n; /* keep: where the trailing newlines start */
    while (keep > 0 && buf[keep - 1] == '\n') keep--;
    for (size_t k = 0; k < (size_t)n; k++) {
        unsigned char c = (unsigned char)buf[k], c1 = k + 1 < (size_t)n ? (unsigned char)buf[k + 1] : 0;
        if ((c < 0x20 || c == 0x7f) && !(c == '\n' && k >= keep)) {
            m += (size_t)sprintf(outb + m, "\\x%02x", c);
        } else if (c == 0xc2 && c1 >= 0x80 && c1 <= 0x9f) { /* UTF-8 of a C1 control (U+0085: next line) */
            m += (size_t)sprintf(outb + m, "\\u%04x", c1);
            k++;
        } else if (c == 0xe2 && c1 == 0x80 && k + 2 < (size_t)n &&
                   ((unsigned char)buf[k + 2] == 0xa8 || (unsigned char)buf[k + 2] == 0xa9)) { /* U+2028, U+2029 */
            m += (size_t)sprintf(outb + m, "\\u%04x", 0x2000 + (unsigned char)buf[k + 2] - 0x80);
            k += 2;
        } else {
            outb[m++] = (char)c;
        }
    }
    fwrite(outb, 1, m, stderr);
    free(outb);
    if (buf != small) free(buf);
}
