/* io/json.h -- a tiny JSON writer for summaries (internal).  Writes to a
 * FILE; the caller handles temp-file-and-rename. */
#ifndef HDMD_JSON_H
#define HDMD_JSON_H
#include <stdio.h>
typedef struct hdmd_json {
    FILE *f;
    int depth;
    int first[16];
} hdmd_json;
void hdmd_json_begin(hdmd_json *j, FILE *f);
void hdmd_json_end(hdmd_json *j);
void hdmd_json_key(hdmd_json *j, const char *key);
void hdmd_json_str(hdmd_json *j, const char *key, const char *val); /* NULL -> null */
void hdmd_json_num(hdmd_json *j, const char *key, double val);      /* NaN -> null  */
void hdmd_json_int(hdmd_json *j, const char *key, long long val);
void hdmd_json_bool(hdmd_json *j, const char *key, int val);
void hdmd_json_null(hdmd_json *j, const char *key);
void hdmd_json_open(hdmd_json *j, const char *key, char bracket); /* '{' or '[' */
void hdmd_json_close(hdmd_json *j, char bracket);
#endif
