#ifndef FLEXASCENT_CLI_H
#define FLEXASCENT_CLI_H
int cli_plot(int argc, char **argv);
#endif
