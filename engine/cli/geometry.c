/* cli/geometry.c -- `hdmd geometry`: the offset lists of one disk size as
 * JSON, for tests and for redrawing the paper's Fig. 2. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "hdmd.h"
#include "cli/args.h"
#include "cli/cli.h"
#include "io/atomic.h"
#include "io/json.h"

static void geometry_help(FILE *out)
{
    fputs("usage: hdmd geometry --diameter D [--r0 R0] [--cell H] [--cell-y HY] [--hosts symmetric|dense|sparse]\n"
          "                     [--out OUT.json]\n"
          "\n"
          "Prints (or writes) the generalized cell method's cell roles around a disk of\n"
          "diameter D whose centre lies in cell (0,0), for cells H by HY (default 1 x 1)\n"
          "and smallest radius R0 in the system (default 0.495, Table 1's small disks),\n"
          "with the host rule of --hosts (default: hdmd run's; see docs/ENGINE.md).\n"
          "JSON keys: diameter, r0, cell, cell_y, small, hosts, neighbour, host, interior,\n"
          "forward_px, forward_mx, forward_py, forward_my, backward_px, ... (lists of [dx, dy]).\n"
          "\n"
          "usage: hdmd geometry --hgrid STATE.xyz [--levels K] [--level-ratio R] [--out OUT.json]\n"
          "\n"
          "Prints the hierarchical grid's levels for that state (hdmd run --method hgrid: the\n"
          "recipe's, or as --levels / --level-ratio ask): levels, level_ratio, hgrid_cells\n"
          "(per level, finest first: cell, cells_x, cells_y, cells, disks).\n",
          out);
}

/* hgrid (issue 12): the levels hdmd run --method hgrid would build for a state */
static int hgrid_levels(const char *state, int levels, double ratio, const char *out)
{
    hdmd_state st;
    char err[512];
    int rc = hdmd_xyz_read(state, &st, err, sizeof err);
    if (rc) {
        hdmd_cli_err("hdmd geometry: --hgrid %s: %s\n", state, err);
        return rc == HDMD_EIO ? 1 : 2;
    }
    hdmd_options opt;
    hdmd_options_default(&opt);
    opt.method = HDMD_HGRID;
    opt.hgrid_levels = levels;
    opt.hgrid_ratio = ratio;
    hdmd_sim *s;
    if ((rc = hdmd_sim_create(&s, &st, &opt, err, sizeof err))) {
        hdmd_cli_err("hdmd geometry: --hgrid %s: %s\n", state, err);
        hdmd_state_free(&st);
        return rc == HDMD_ENOMEM ? 1 : 2;
    }
    char *tmp = NULL;
    FILE *f = stdout;
    if (out && hdmd_atomic_open(out, &f, &tmp, err, sizeof err)) {
        hdmd_cli_err("hdmd geometry: --out %s: %s\n", out, err);
        hdmd_sim_free(s);
        hdmd_state_free(&st);
        return 1;
    }
    hdmd_json j;
    hdmd_json_begin(&j, f);
    hdmd_json_str(&j, "state", state);
    hdmd_json_int(&j, "n", (long long)st.n);
    hdmd_json_int(&j, "levels", hdmd_sim_hgrid_levels(s));
    hdmd_json_num(&j, "level_ratio", hdmd_sim_hgrid_ratio(s));
    hdmd_json_open(&j, "hgrid_cells", '[');
    for (int k = 0; k < hdmd_sim_hgrid_levels(s); k++) {
        size_t nx, ny, disks;
        double cell;
        hdmd_sim_hgrid_level(s, k, &nx, &ny, &cell, &disks);
        hdmd_json_open(&j, NULL, '{');
        hdmd_json_num(&j, "cell", cell);
        hdmd_json_int(&j, "cells_x", (long long)nx);
        hdmd_json_int(&j, "cells_y", (long long)ny);
        hdmd_json_int(&j, "cells", (long long)(nx * ny));
        hdmd_json_int(&j, "disks", (long long)disks);
        hdmd_json_close(&j, '}');
    }
    hdmd_json_close(&j, ']');
    hdmd_json_end(&j);
    hdmd_sim_free(s);
    hdmd_state_free(&st);
    if (out) {
        rc = hdmd_atomic_commit(f, tmp, out, err, sizeof err);
        free(tmp);
        if (rc) {
            hdmd_cli_err("hdmd geometry: --out %s: %s\n", out, err);
            return 1;
        }
    }
    return 0;
}

static void put_offsets(hdmd_json *j, const char *key, const hdmd_offsets *o)
{
    hdmd_json_open(j, key, '[');
    for (size_t k = 0; k < o->n; k++) {
        hdmd_json_key(j, NULL);
        fprintf(j->f, "[%d, %d]", (int)o->dx[k], (int)o->dy[k]);
    }
    hdmd_json_close(j, ']');
}

static int num(const char *flag, const char *v, double *out) { return hdmd_arg_real("geometry", flag, v, 0, 1, out); }

int hdmd_cli_geometry(int argc, char **argv)
{
    double D = -1, r0 = 0.495, h = 1, hy = -1;
    const char *out = NULL, *hgrid = NULL;
    int64_t levels = 0;
    double level_ratio = 0;
    hdmd_options defaults;
    hdmd_options_default(&defaults);
    hdmd_host_policy hosts = defaults.hosts; /* the same default as hdmd run */
    for (int k = 0; k < argc; k++) {
        const char *a = argv[k];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            geometry_help(stdout);
            return 0;
        }
        if (k + 1 >= argc) {
            hdmd_cli_err("hdmd geometry: '%s' needs a value (see --help)\n", a);
            return 2;
        }
        const char *v = argv[++k];
        if (!strcmp(a, "--diameter")) {
            if (num(a, v, &D)) return 2;
        } else if (!strcmp(a, "--r0")) {
            if (num(a, v, &r0)) return 2;
        } else if (!strcmp(a, "--cell")) {
            if (num(a, v, &h)) return 2;
        } else if (!strcmp(a, "--cell-y")) {
            if (num(a, v, &hy)) return 2;
        } else if (!strcmp(a, "--out")) {
            if (hdmd_arg_file("geometry", a, v)) return 2;
            out = v;
        } else if (!strcmp(a, "--hgrid")) hgrid = v;
        else if (!strcmp(a, "--levels")) {
            if (hdmd_arg_i64("geometry", a, v, 1, &levels)) return 2;
            if (levels > 32) {
                hdmd_cli_err("hdmd geometry: --levels = '%s' must be 1 .. 32\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--level-ratio")) {
            if (hdmd_arg_real("geometry", a, v, 1, 1, &level_ratio)) return 2;
        } else if (!strcmp(a, "--hosts")) {
            if (hdmd_host_policy_parse(v, &hosts)) {
                hdmd_cli_err("hdmd geometry: --hosts = '%s' is not symmetric, dense or sparse\n", v);
                return 2;
            }
        } else {
            hdmd_cli_err("hdmd geometry: unknown option '%s' (see --help)\n", a);
            return 2;
        }
    }
    if (hgrid) return hgrid_levels(hgrid, (int)levels, level_ratio, out);
    if (levels || level_ratio) {
        hdmd_cli_err("hdmd geometry: --levels and --level-ratio go with --hgrid STATE.xyz\n");
        return 2;
    }
    if (D < 0) {
        hdmd_cli_err("hdmd geometry: --diameter is required\n");
        return 2;
    }
    if (hy < 0) hy = h;
    if (r0 > D / 2) r0 = D / 2;
    /* geometry/cells.c refuses a disk of more than 20000 cells, but converts
     * the count to int first; a ratio past 1e6 is refused here, before that
     * conversion can overflow */
    if (!(D / h <= 1e6) || !(D / hy <= 1e6) || !(r0 / h <= 1e6)) {
        hdmd_cli_err("hdmd geometry: --diameter = %g is %g cells of --cell = %g: too large\n", D, D / (h < hy ? h : hy),
                     h < hy ? h : hy);
        return 2;
    }
    hdmd_geometry g;
    char err[256];
    if (hdmd_geometry_build(&g, D / 2, r0, h, hy, hosts, err, sizeof err)) {
        hdmd_cli_err("hdmd geometry: %s\n", err);
        return 2;
    }
    char *tmp = NULL;
    FILE *f = stdout;
    if (out && hdmd_atomic_open(out, &f, &tmp, err, sizeof err)) {
        hdmd_cli_err("hdmd geometry: --out %s: %s\n", out, err);
        hdmd_geometry_free(&g);
        return 1;
    }
    hdmd_json j;
    hdmd_json_begin(&j, f);
    hdmd_json_num(&j, "diameter", D);
    hdmd_json_num(&j, "r0", r0);
    hdmd_json_num(&j, "cell", h);
    hdmd_json_num(&j, "cell_y", hy);
    hdmd_json_bool(&j, "small", g.small);
    hdmd_json_str(&j, "hosts", hdmd_host_policy_name(hosts));
    put_offsets(&j, "neighbour", &g.neighbour);
    put_offsets(&j, "host", &g.host);
    put_offsets(&j, "interior", &g.interior);
    static const char *fn[4] = { "forward_px", "forward_mx", "forward_py", "forward_my" };
    static const char *bn[4] = { "backward_px", "backward_mx", "backward_py", "backward_my" };
    for (int d = 0; d < 4; d++) put_offsets(&j, fn[d], &g.forward[d]);
    for (int d = 0; d < 4; d++) put_offsets(&j, bn[d], &g.backward[d]);
    hdmd_json_end(&j);
    hdmd_geometry_free(&g);
    if (out) {
        int rc = hdmd_atomic_commit(f, tmp, out, err, sizeof err);
        free(tmp);
        if (rc) {
            hdmd_cli_err("hdmd geometry: --out %s: %s\n", out, err);
            return 1;
        }
    }
    return 0;
}
