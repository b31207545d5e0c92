/* io/json.c -- a tiny JSON writer (see json.h).  Numbers use 17 significant
 * digits; non-finite numbers become null, since JSON has no NaN. */
#include <math.h>
#include <stdio.h>

#include "io/json.h"

static void sep(hdmd_json *j)
{
    if (!j->first[j->depth]) fputs(",", j->f);
    j->first[j->depth] = 0;
    fputs("\n", j->f);
    for (int k = 0; k < j->depth; k++) fputs("  ", j->f);
}

static void put_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') {
            fputc('\\', f);
            fputc(c, f);
        } else if (c < 0x20) fprintf(f, "\\u%04x", c);
        else fputc(c, f);
    }
    fputc('"', f);
}

void hdmd_json_key(hdmd_json *j, const char *key)
{
    sep(j);
    if (key) {
        put_string(j->f, key);
        fputs(": ", j->f);
    }
}

void hdmd_json_begin(hdmd_json *j, FILE *f)
{
    j->f = f;
    j->depth = 0;
    j->first[0] = 1;
    fputs("{", f);
    j->depth = 1;
    j->first[1] = 1;
}

void hdmd_json_end(hdmd_json *j)
{
    fputs("\n}\n", j->f);
    j->depth = 0;
}

void hdmd_json_str(hdmd_json *j, const char *key, const char *val)
{
    hdmd_json_key(j, key);
    if (val) put_string(j->f, val);
    else fputs("null", j->f);
}

void hdmd_json_num(hdmd_json *j, const char *key, double val)
{
    hdmd_json_key(j, key);
    if (isfinite(val)) fprintf(j->f, "%.17g", val);
    else fputs("null", j->f);
}

void hdmd_json_int(hdmd_json *j, const char *key, long long val)
{
    hdmd_json_key(j, key);
    fprintf(j->f, "%lld", val);
}

void hdmd_json_bool(hdmd_json *j, const char *key, int val)
{
    hdmd_json_key(j, key);
    fputs(val ? "true" : "false", j->f);
}

void hdmd_json_null(hdmd_json *j, const char *key)
{
    hdmd_json_key(j, key);
    fputs("null", j->f);
}

void hdmd_json_open(hdmd_json *j, const char *key, char bracket)
{
    hdmd_json_key(j, key);
    fputc(bracket, j->f);
    j->depth++;
    j->first[j->depth] = 1;
}

void hdmd_json_close(hdmd_json *j, char bracket)
{
    j->depth--;
    fputs("\n", j->f);
    for (int k = 0; k < j->depth; k++) fputs("  ", j->f);
    fputc(bracket, j->f);
}
