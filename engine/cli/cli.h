/* cli/cli.h -- entry points of the hdmd sub-commands (internal, not public).
 * Each returns the process exit status: 0 ok, 2 bad input, 1 other failure. */
#ifndef HDMD_CLI_H
#define HDMD_CLI_H
int hdmd_cli_run(int argc, char **argv);
int hdmd_cli_generate(int argc, char **argv);
int hdmd_cli_geometry(int argc, char **argv);
void hdmd_cli_generate_help(FILE *out);
#endif
