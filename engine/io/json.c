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

/* Length of the well-formed UTF-8 sequence at s (RFC 3629: no overlong
 * forms, no surrogates, nothing past U+10FFFF), 0 if there is none. */
static int utf8_len(const unsigned char *s)
{
    unsigned char c = s[0];
    int n = c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
    if (!n) return 0;
    for (int k = 1; k < n; k++)
        if ((s[k] & 0xC0) != 0x80) return 0; /* (a NUL ends the string here too) */
    if (c == 0xE0 && s[1] < 0xA0) return 0;  /* overlong */
    if (c == 0xED && s[1] > 0x9F) return 0;  /* a surrogate */
    if (c == 0xF0 && s[1] < 0x90) return 0;  /* overlong */
    if (c == 0xF4 && s[1] > 0x8F) return 0;  /* past U+10FFFF */
    return n;
}

/* A JSON string.  JSON is UTF-8 (RFC 8259), and the strings written here come
 * from outside (file names are bytes, a state's header values are what its
 * file says): a byte that is not part of well-formed UTF-8 is written as
 * U+FFFD, so that the file stays JSON (a path with byte 0xff made the
 * summary unreadable; the checkpoint fuzzer, session 15). */
static void put_string(FILE *f, const char *s)
{
    const unsigned char *u = (const unsigned char *)s;
    fputc('"', f);
    while (*u) {
        unsigned char c = *u;
        if (c == '"' || c == '\\') {
            fputc('\\', f);
            fputc(c, f);
            u++;
        } else if (c < 0x20) {
            fprintf(f, "\\u%04x", c);
            u++;
        } else if (c < 0x80) {
            fputc(c, f);
            u++;
        } else {
            int n = utf8_len(u);
            if (n) fwrite(u, 1, (size_t)n, f);
            else fputs("\xEF\xBF\xBD", f); /* U+FFFD for the one byte */
            u += n ? n : 1;
        }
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
