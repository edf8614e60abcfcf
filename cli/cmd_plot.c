/* flexascent plot RESULT.json --figure NAME -o FILE.png
 *     [--width W --height H --time T --t0 T0 --t1 T1 --normalize --exaggeration X]
 * Reads a result document (api_result_parse), or a campaign result (camp_doc_parse: its own
 * figures), renders one figure off-screen (render/) and writes the PNG.  RESULT.json may be "-" for standard input.
 * Exit status: 0 ok, 1 rendering failed, 2 bad usage or bad input. */
#include "cli/cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/api.h"
#include "campaign/campaign.h"
#include "render/render.h"

#define STR_(x) #x
#define STR(x) STR_(x)

static void usage(FILE *f)
{
    fputs("usage: flexascent plot RESULT.json --figure NAME -o FILE.png\n"
          "         [--width W] [--height H] [--time T] [--t0 T0] [--t1 T1] [--normalize]\n"
          "         [--exaggeration X]\n"
          "figures:", f);
    for (const char *const *n = render_figure_names; *n; n++) fprintf(f, " %s", *n);
    fputs("\nfigures of a campaign result (flexascent campaign -o OUT.json):", f);
    for (const char *const *n = render_campaign_figure_names; *n; n++) fprintf(f, " %s", *n);
    fputs("\n"
          "  --width/--height  pixels, " STR(RENDER_SIZE_MIN) ".." STR(RENDER_SIZE_MAX)
          " (default " STR(RENDER_DEFAULT_WIDTH) "x" STR(RENDER_DEFAULT_HEIGHT) ")\n"
          "  --time T          deformed: flight time in s (default: time of max q)\n"
          "  --t0/--t1         bending: time window in s (expanded view)\n"
          "  --normalize       bending: each station divided by its peak\n"
          "  --exaggeration X  deformed: deflection scale (default automatic)\n", f);
}

static int bad(const char *msg)
{
    if (msg) fprintf(stderr, "flexascent plot: %s\n", msg);
    usage(stderr);
    return 2;
}

static int num(const char *opt, const char *s, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (!s[0] || *end || errno || !isfinite(v)) {
        fprintf(stderr, "flexascent plot: %s: not a number: '%s'\n", opt, s);
        return 0;
    }
    *out = v;
    return 1;
}

int cli_plot(int argc, char **argv)
{
    const char *in = NULL, *out = NULL, *figure = NULL;
    render_params p;
    render_params_init(&p);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        double v;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
        else if (!strcmp(a, "--normalize")) p.normalize = 1;
        else if (!strcmp(a, "--figure") || !strcmp(a, "-f") || !strcmp(a, "-o") ||
                 !strcmp(a, "--output") || !strcmp(a, "--width") || !strcmp(a, "--height") ||
                 !strcmp(a, "--time") || !strcmp(a, "--t0") || !strcmp(a, "--t1") ||
                 !strcmp(a, "--exaggeration")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "flexascent plot: %s needs a value\n", a);
                return bad(NULL);
            }
            const char *val = argv[++i];
            if (!strcmp(a, "--figure") || !strcmp(a, "-f")) figure = val;
            else if (!strcmp(a, "-o") || !strcmp(a, "--output")) out = val;
            else {
                if (!num(a, val, &v)) return bad(NULL);
                if (!strcmp(a, "--width") || !strcmp(a, "--height")) {
                    if (v != floor(v) || fabs(v) > 1e6) {
                        fprintf(stderr, "flexascent plot: %s must be an integer: '%s'\n", a, val);
                        return bad(NULL);
                    }
                    if (!strcmp(a, "--width")) p.width = (int)v; else p.height = (int)v;
                } else if (!strcmp(a, "--time")) p.time = v;
                else if (!strcmp(a, "--t0")) p.t0 = v;
                else if (!strcmp(a, "--t1")) p.t1 = v;
                else p.exaggeration = v;
            }
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "flexascent plot: unknown option %s\n", a);
            return bad(NULL);
        } else if (!in) in = a;
        else return bad("more than one RESULT.json given");
    }
    if (!in) return bad("missing RESULT.json");
    if (!figure) return bad("missing --figure NAME");
    if (!out) return bad("missing -o FILE.png");

    size_t len = 0;
    char *json = cli_read_all(in, &len); /* says why on failure */
    if (!json) return 2;
    api_issues is;
    api_issues_init(&is);
    /* a campaign result begins {"format":"flexascent-campaign" (camp_doc_json) */
    char head[65];
    snprintf(head, sizeof head, "%.*s", (int)(len < 64 ? len : 64), json);
    if (strstr(head, "\"flexascent-campaign\"")) {
        camp_doc *d = NULL;
        int crc = camp_doc_parse(json, len, &d, &is);
        free(json);
        if (crc != FA_OK) {
            fprintf(stderr, "flexascent plot: %s is not a campaign result:\n", in);
            for (size_t i = 0; i < is.n && i < 20; i++)
                fprintf(stderr, "  %s: %s\n", is.items[i].path, is.items[i].message);
            api_issues_free(&is);
            return 2;
        }
        api_issues_free(&is);
        render_campaign cp;
        render_ctx *ctx = NULL;
        fa_error err = {0};
        unsigned char *png = NULL;
        size_t png_len = 0;
        crc = camp_doc_plot(d, &cp);
        if (crc == FA_OK) crc = render_ctx_create(&ctx, &err);
        else fa_error_set(&err, crc, "render", "out of memory");
        if (crc == FA_OK) crc = render_campaign_png(ctx, &cp, figure, &p, &png, &png_len, &err);
        if (crc == FA_OK) crc = render_write_file(out, png, png_len, &err);
        int code = 0;
        if (crc != FA_OK) {
            fprintf(stderr, "flexascent plot: %s: %s\n", err.path[0] ? err.path : "render",
                    err.message);
            code = (crc == FA_EINVAL && strncmp(err.path, "render", 6) != 0) ? 2 : 1;
        }
        free(png);
        render_ctx_free(&ctx);
        camp_plot_free(&cp);
        camp_doc_free(&d);
        return code;
    }
    fa_result *r = NULL;
    int rc = api_result_parse(json, len, &r, NULL, &is);
    free(json);
    if (rc != FA_OK || !r) {
        fprintf(stderr, "flexascent plot: %s is not a result document:\n", in);
        for (size_t i = 0; i < is.n && i < 20; i++)
            fprintf(stderr, "  %s: %s\n", is.items[i].path, is.items[i].message);
        api_issues_free(&is);
        fa_result_free(&r);
        return 2;
    }
    api_issues_free(&is);

    render_ctx *ctx = NULL;
    fa_error err = {0};
    unsigned char *png = NULL;
    size_t png_len = 0;
    int exit_code = 0;
    rc = render_ctx_create(&ctx, &err);
    if (rc == FA_OK) rc = render_figure_png(ctx, r, figure, &p, &png, &png_len, &err);
    if (rc == FA_OK) rc = render_write_file(out, png, png_len, &err);
    if (rc != FA_OK) {
        fprintf(stderr, "flexascent plot: %s: %s\n", err.path[0] ? err.path : "render", err.message);
        exit_code = (rc == FA_EINVAL && strncmp(err.path, "render", 6) != 0) ? 2 : 1;
    }
    free(png);
    render_ctx_free(&ctx);
    fa_result_free(&r);
    return exit_code;
}
