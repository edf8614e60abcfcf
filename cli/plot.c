/* flexascent plot RESULT.json --figure NAME -o FILE.png (stub; full version follows). */
#include "cli.h"

#include <stdio.h>

int cli_plot(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "flexascent plot: not implemented yet\n");
    return 2;
}
