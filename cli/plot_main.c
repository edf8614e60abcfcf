/* flexascent-plot: the figures of a result (cli/cmd_plot.c), the one command that links the
 * renderer.  `flexascent plot ARGS` runs `flexascent-plot ARGS` (cli/plot_exec.c). */
#include "cli/cli.h"
#include "render/render.h"

int main(int argc, char **argv)
{
    render_global_init(); /* before any thread: render's process-wide setup */
    return cli_plot(argc, argv);
}
