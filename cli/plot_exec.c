/* `flexascent plot` in the flexascent binary: runs flexascent-plot, the one program that
 * links the renderer (OSMesa/LLVM, libpng, FreeType).  Mapping those libraries took ~40 ms at
 * every start of every command; now only figures pay it (docs/render.md). */
#include "cli/cli.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#define PLOT_PROGRAM "flexascent-plot"

int cli_plot(int argc, char **argv)
{
    (void)argc;
    /* beside this executable first (a build tree, an install), then on PATH */
    char self[PATH_MAX], path[PATH_MAX + sizeof PLOT_PROGRAM];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n > 0) {
        self[n] = 0;
        char *slash = strrchr(self, '/');
        if (slash) {
            *slash = 0;
            snprintf(path, sizeof path, "%s/%s", self, PLOT_PROGRAM);
            argv[0] = path;
            execv(path, argv);
        }
    }
    argv[0] = (char *)PLOT_PROGRAM;
    execvp(PLOT_PROGRAM, argv);
    fprintf(stderr, "flexascent: plot needs %s (the renderer) beside flexascent or on PATH: %s\n",
            PLOT_PROGRAM, strerror(errno));
    return 1;
}
