/* The spec's sections, one parser each (api/spec_<section>.c); api_job_parse (spec_parse.c)
 * calls them in schema order. */
#ifndef FA_API_SPEC_SECTIONS_H
#define FA_API_SPEC_SECTIONS_H

#include "spec_members.h"

/* Each parses root.<section> (vehicle parts: v.<member>) into s and its echo. */
void aps_parse_vehicle(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s);
/* vehicle.modes; *n_given = its number of modes, or -1 when absent or bad */
void aps_parse_modes_given(aps_ctx *p, const cJSON *v, cJSON *ev, fa_spec *s, double *n_given);
void aps_parse_structure(aps_ctx *p, const cJSON *v, cJSON *ev, fa_spec *s, double n_given);
void aps_parse_aero(aps_ctx *p, const cJSON *v, cJSON *ev, fa_spec *s);
void aps_parse_control(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s);
void aps_parse_trajectory(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s);
void aps_parse_wind(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s);
void aps_parse_integration(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s);
void aps_parse_outputs(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s);
void aps_parse_model(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s);
void aps_parse_allowables(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s);


#endif
