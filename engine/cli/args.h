/* cli/args.h -- the sub-commands' one argument parser (internal).
 *
 * Every number on a command line goes through these, so every command rejects
 * the same things (empty, trailing text, out of range, NaN/inf) with the same
 * kind of message: "hdmd CMD: --flag = 'value' must be ...".  Each prints that
 * message on stderr and returns -1 when the value is bad, 0 when *out is set. */
#ifndef HDMD_CLI_ARGS_H
#define HDMD_CLI_ARGS_H
#include <stdint.h>

/* A finite number.  lo = -INFINITY: any finite number; strict: > lo. */
int hdmd_arg_real(const char *cmd, const char *flag, const char *v, double lo, int strict, double *out);
/* An integer >= lo. */
int hdmd_arg_i64(const char *cmd, const char *flag, const char *v, int64_t lo, int64_t *out);
/* An unsigned integer lo .. 2^64-1 (no sign). */
int hdmd_arg_u64(const char *cmd, const char *flag, const char *v, uint64_t lo, uint64_t *out);
/* A file name: not empty (an empty one failed only when the output was
 * renamed into place, after the work, exit 1). */
int hdmd_arg_file(const char *cmd, const char *flag, const char *v);
/* 1 when flag is one of names (NULL-terminated): the option tables. */
int hdmd_arg_known(const char *flag, const char *const *names);
/* The one way the commands write to stderr: printf's format, but a control
 * character in the text (a value echoed from the command line or a file:
 * a vertical tab, a carriage return) is written as \xNN (UTF-8's C1 controls
 * and line separators as \uNNNN), so that it cannot
 * split or overwrite the message on a terminal; only the trailing newlines
 * of each call stay newlines. */
void hdmd_cli_err(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
#endif
