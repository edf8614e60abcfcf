/* flexascent command line: what cli/main.c (the commands example, run, validate) shares with
 * the other commands' files. */
#ifndef FLEXASCENT_CLI_H
#define FLEXASCENT_CLI_H

#include <stddef.h>
#include <stdio.h>

#include "engine/flexascent.h"

/* `flexascent plot ...`: rendered by cli/cmd_plot.c in flexascent-plot; in flexascent,
 * cli/plot_exec.c runs flexascent-plot with the same arguments (no return on success).  argv[0] is "plot", argv[1..argc-1] the arguments
 * after it.  Returns the process exit code: 0 ok, 1 rendering failed, 2 bad usage or input. */
int cli_plot(int argc, char **argv);

/* `flexascent campaign ...` (cli/cmd_campaign.c); argv[0] is "campaign".  Returns the exit
 * code: 0 ok, 1 the run could not complete, 2 bad usage or a bad campaign. */
int cli_campaign(int argc, char **argv);

/* `flexascent wind FILE ...` (cli/cmd_wind.c): a sounding's QC report and profile as JSON.
 * Returns the exit code: 0 usable, 1 unusable (too few levels, refused), 2 bad usage/file. */
int cli_wind(int argc, char **argv);
/* Prints the QC summary of a result's wind_qc object (JSON text, api_result_wind_qc) to f;
 * L: the result's length unit.  Returns 0, or -1 when the text is not JSON. */
int cli_print_wind_qc(FILE *f, const char *qc_json, const char *L);

/* Whole file (or stdin for "-") into a malloc'd, NUL-terminated buffer of *len bytes; NULL
 * with a message on stderr on failure (cli/io.c). */
char *cli_read_all(const char *path, size_t *len);

/* Write text to path ("-": stdout, flushed); 0, or -1 with a message on stderr. */
int cli_write_text(const char *path, const char *text);

/* Print the verdict of r to f (cli/verdict.c): a GO / NO-GO line with the least margin, one
 * line per violation; a line saying so when nothing was assessed.  Returns 1 for NO-GO, else
 * 0. */
int cli_print_verdict(FILE *f, const fa_result *r);

#endif
