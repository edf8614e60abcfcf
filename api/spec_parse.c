/* Job spec JSON (docs/spec.md) -> fa_spec, reporting every problem with its JSON path.
 *
 * One pass over the document does three things per member: validate it as JSON (type, shape,
 * required, unknown; every problem is an issue, parsing continues), store it in the fa_spec
 * (degrees -> radians),
 * and add it -- or its default -- to the "spec as run" echo, built in schema order so the echo
 * (and its hash) does not depend on the order of the input's members.  Large arrays are echoed
 * by reference to the input tree, which lives until the echo is printed.
 *
 * The parser's files (private headers spec_job.h, spec_members.h, spec_sections.h; the rest of
 * api sees only api/internal.h):
 *   spec_parse.c       the document's top level (api_job_parse): name, units, the sections
 *   spec_job.c         the job: the fa_spec and the arrays it borrows
 *   spec_members.c     the parse context, the echo and the member readers every section uses
 *   spec_vehicle.c     vehicle: geometry, mass segments, point masses, tanks, slosh, propulsion
 *   spec_structure.c   vehicle.structure (beam) and vehicle.modes (given modes)
 *   spec_aero.c        vehicle.aerodynamics
 *   spec_control.c     control (gains, filter, actuator, sensors)
 *   spec_trajectory.c  trajectory (pitch program)
 *   spec_wind.c        wind (tables, or a sounding / csv read by libfawind)
 *   spec_run.c         integration, outputs, model (how the flight is run and reported)
 *   spec_allowables.c  allowables (factor of safety, line loads, moments, limits, window)
 */
#include "spec_sections.h"

#include <stdlib.h>
#include <string.h>

int api_job_parse(const char *json, size_t len, api_job **out, api_issues *issues)
{
    static const char *const keys[] = {"name", "units", "vehicle", "control", "trajectory",
                                       "wind", "integration", "outputs", "model",
                                       "allowables", NULL};
    static const char *const units[] = {"US", "SI", NULL};
    if (out) *out = NULL;
    api_issues local;
    api_issues_init(&local);
    api_issues *is = issues ? issues : &local;
    size_t n0 = is->n;

    cJSON *root = api_json_parse(json, len, is);
    if (!root) {
        api_issues_free(&local);
        return FA_ESPEC;
    }
    api_job *job = calloc(1, sizeof *job);
    /* validation only (out == NULL): no spec-as-run echo is built */
    cJSON *echo = out ? cJSON_CreateObject() : NULL;
    if (!job || (out && !echo)) {
        free(job);
        cJSON_Delete(echo);
        cJSON_Delete(root);
        api_issues_free(&local);
        return FA_ENOMEM;
    }
    aps_ctx p;
    memset(&p, 0, sizeof p);
    p.job = job;
    p.is = is;
    fa_spec *s = &job->spec;
    fa_spec_init(s);

    if (!cJSON_IsObject(root)) {
        aps_issue(&p, "the job spec must be a JSON object, got %s", aps_tname(root));
    } else {
        aps_check_keys(&p, root, keys);
        char name[256];
        aps_str_member(&p, root, echo, "name", "", name, sizeof name);
        int u = s->units == FA_UNITS_SI;
        if (aps_enum_member(&p, root, echo, "units", units, u, &u))
            s->units = u ? FA_UNITS_SI : FA_UNITS_US;
        p.units = s->units;
        aps_parse_vehicle(&p, root, echo, s);
        aps_parse_control(&p, root, echo, s);
        aps_parse_trajectory(&p, root, echo, s);
        aps_parse_wind(&p, root, echo, s);
        aps_parse_integration(&p, root, echo, s);
        aps_parse_outputs(&p, root, echo, s);
        aps_parse_model(&p, root, echo, s);
        aps_parse_allowables(&p, root, echo, s);
    }

    int rc = FA_OK;
    /* the engine's rules, every problem at its JSON path (beside the parser's) */
    if (!p.oom && !p.capped) fa_spec_check_all(s, aps_engine_problem, &p);
    if (p.oom) rc = FA_ENOMEM;
    else if (is->n > n0) rc = FA_ESPEC;
    if (rc == FA_OK && out) { /* out == NULL: validation only, no echo text or hash */
        api_sb b;
        api_sb_init(&b);
        api_sb_cjson(&b, echo);
        job->spec_json = api_sb_take(&b);
        if (!job->spec_json) rc = FA_ENOMEM;
        else api_sha256_hex(job->spec_json, strlen(job->spec_json), job->hash);
    }
    cJSON_Delete(echo);
    cJSON_Delete(root);
    api_issues_free(&local);
    if (rc != FA_OK) {
        api_job_free(&job);
        return rc;
    }
    if (out) *out = job;
    else api_job_free(&job);
    return FA_OK;
}
