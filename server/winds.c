/* POST /winds/qc: a sounding file's QC report and profile before any job is submitted (the
 * UI shows them next to the editor).  The body is the file's text (text/plain, at most
 * --body-max bytes, the limit of the execute body that will carry it as wind.sounding); the
 * query arguments are the options of `flexascent wind FILE` by their long names, '-' as '_'
 * (format, azimuth, units, station_elevation, heights, ...; docs/server.md).  The answer is
 * the document that command prints, written by the same function (api_wind_report_make).
 * It runs on the HTTP thread: reading is linear in the file (about 0.3 s for 10^6 ESC levels,
 * ~130 MB; a 16 MiB body takes a few tens of ms). */
#include "server.h"

#include <string.h>

#define JSON_TYPE "application/json"

typedef struct {
    const char *names[SRV_QUERY_ARGS_MAX + 1], *values[SRV_QUERY_ARGS_MAX + 1];
    size_t n;
} arg_list;

static void add_arg(void *cls, const char *name, const char *value)
{
    arg_list *a = cls;
    if (a->n > SRV_QUERY_ARGS_MAX) return;
    a->names[a->n] = name;
    a->values[a->n++] = value ? value : "";
}

srv_handled srv_route_winds_qc(srv_request *rq)
{
    arg_list a = {.n = 0};
    srv_req_args(rq, add_arg, &a);
    size_t len = 0;
    const char *body = srv_req_body(rq, &len);
    api_wind_report r;
    int rc = api_wind_report_make(body, len, a.names, a.values, a.n, &r);
    if (rc == API_WIND_USABLE || rc == API_WIND_UNUSABLE) {
        srv_outcome_payload(srv_req_outcome(rq), SRV_OUT_OK, JSON_TYPE, r.json, strlen(r.json));
        return SRV_DONE; /* the outcome owns r.json */
    }
    if (rc == API_WIND_NO_MEMORY) return srv_req_fail(rq, SRV_OUT_NO_MEMORY, "%s", r.message);
    api_issues is;
    api_issues_init(&is);
    if (rc == API_WIND_BAD_OPTION) /* every bad option, by name */
        for (size_t i = 0; i < r.n_bad && i < API_WIND_BAD_MAX; i++)
            api_issues_add(&is, r.bad[i].option[0] ? r.bad[i].option : "(query)", "%s",
                           r.bad[i].message);
    else
        api_issues_add(&is, "body", "%s", len ? r.message : "empty: the body is the sounding file's text");
    srv_outcome_issues(srv_req_outcome(rq), rc == API_WIND_BAD_OPTION ? SRV_OUT_BAD_PARAMETERS
                                                                       : SRV_OUT_BAD_SOUNDING, &is);
    api_issues_free(&is);
    return SRV_DONE;
}
