/* cli/main.c -- `hdmd COMMAND ...`: dispatch to the sub-commands. */
#include <stdio.h>
#include <string.h>

#include "hdmd.h"
#include "cli/args.h"
#include "cli/cli.h"

static void usage(FILE *out)
{
    fputs("hdmd " HDMD_VERSION " -- event-driven hard-disk molecular dynamics (" HDMD_PRECISION_NAME ")\n"
          "\n"
          "usage: hdmd COMMAND [options]\n"
          "\n"
          "  run        simulate a state: allpairs, standard or generalized cells, or hgrid\n"
          "  generate   make a state: a Table 1 population or a population file\n"
          "  geometry   print the generalized cell method's offset lists for one diameter\n"
          "  version    print version and build information\n"
          "  help [CMD] this text, or a command's options (also: hdmd CMD --help)\n"
          "\n"
          "File formats and summary keys: docs/INTERFACE.md.\n",
          out);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "run")) return hdmd_cli_run(argc - 2, argv + 2);
    if (!strcmp(cmd, "generate")) return hdmd_cli_generate(argc - 2, argv + 2);
    if (!strcmp(cmd, "geometry")) return hdmd_cli_geometry(argc - 2, argv + 2);
    if (!strcmp(cmd, "version") || !strcmp(cmd, "--version")) {
        printf("hdmd %s\nprecision: %s\ncompiler: %s\nflags: %s\nrevision: %s\n", HDMD_VERSION, HDMD_PRECISION_NAME,
               hdmd_build_compiler(), hdmd_build_flags(), hdmd_build_revision());
        return 0;
    }
    if (!strcmp(cmd, "help") || !strcmp(cmd, "--help") || !strcmp(cmd, "-h")) {
        if (argc > 2) {
            char *h[] = { (char *)"--help" };
            if (!strcmp(argv[2], "run")) return hdmd_cli_run(1, h);
            if (!strcmp(argv[2], "generate")) return hdmd_cli_generate(1, h);
            if (!strcmp(argv[2], "geometry")) return hdmd_cli_geometry(1, h);
        }
        usage(stdout);
        return 0;
    }
    hdmd_cli_err("hdmd: unknown command '%s'\n\n", cmd);
    usage(stderr);
    return 2;
}
