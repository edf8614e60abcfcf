/* api_job_parse: a data-driven table of bad specs (each mutation of the built-in example
 * with the JSON paths it must be reported at, several problems per spec all reported), the
 * unit systems, the three wind forms including CSV with unit suffixes, the defaults echo,
 * the hash (stable under member order, sensitive to values) and SHA-256 test vectors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/internal.h"
#include "tests/unit/testutil.h"

/* ---- helpers ----------------------------------------------------------------------------- */

static cJSON *example_tree(void)
{
    char *s = api_example_spec(NULL);
    assert_non_null(s);
    cJSON *t = cJSON_Parse(s);
    free(s);
    assert_non_null(t);
    return t;
}

/* Item at a path like "vehicle.tanks[1].radius"; with parent_out, the parent and the last
 * key (or index) are returned instead. */
static cJSON *walk(cJSON *root, const char *path, cJSON **parent_out, char *last_key,
                   int *last_index)
{
    cJSON *cur = root, *parent = NULL;
    const char *p = path;
    char key[128];
    int idx = -1;
    while (*p) {
        parent = cur;
        idx = -1;
        if (*p == '[') {
            idx = (int)strtol(p + 1, (char **)&p, 10);
            p++; /* ']' */
            key[0] = 0;
            cur = cur ? cJSON_GetArrayItem(cur, idx) : NULL;
        } else {
            if (*p == '.') p++;
            size_t n = strcspn(p, ".[");
            memcpy(key, p, n);
            key[n] = 0;
            p += n;
            cur = cur ? cJSON_GetObjectItemCaseSensitive(cur, key) : NULL;
        }
    }
    if (parent_out) *parent_out = parent;
    if (last_key) strcpy(last_key, key);
    if (last_index) *last_index = idx;
    return cur;
}

/* Apply "path=JSON" (set or add) or "-path" (delete). */
static void edit(cJSON *root, const char *e)
{
    char path[256];
    cJSON *parent;
    char key[128];
    int idx;
    if (e[0] == '-') {
        walk(root, e + 1, &parent, key, &idx);
        if (!parent) fail_msg("edit %s: no parent", e);
        if (idx >= 0) cJSON_DeleteItemFromArray(parent, idx);
        else cJSON_DeleteItemFromObjectCaseSensitive(parent, key);
        return;
    }
    const char *eq = strchr(e, '=');
    assert_non_null(eq);
    memcpy(path, e, (size_t)(eq - e));
    path[eq - e] = 0;
    cJSON *v = cJSON_Parse(eq + 1);
    if (!v) fail_msg("bad JSON in edit %s", e);
    cJSON *old = walk(root, path, &parent, key, &idx);
    if (!parent) fail_msg("edit %s: no parent", e);
    if (idx >= 0) cJSON_ReplaceItemInArray(parent, idx, v);
    else if (old) cJSON_ReplaceItemInObjectCaseSensitive(parent, key, v);
    else cJSON_AddItemToObject(parent, key, v);
}

static char *print(const cJSON *t)
{
    api_sb b;
    api_sb_init(&b);
    api_sb_cjson(&b, t);
    return api_sb_take(&b);
}

static int parse_text(const char *text, api_job **job, api_issues *is)
{
    api_issues_init(is);
    return api_job_parse(text, strlen(text), job, is);
}

static const api_issue *find_issue(const api_issues *is, const char *path)
{
    for (size_t i = 0; i < is->n; i++)
        if (strcmp(is->items[i].path, path) == 0) return &is->items[i];
    return NULL;
}

static void dump(const api_issues *is)
{
    for (size_t i = 0; i < is->n; i++)
        print_message("    %s: %s\n", is->items[i].path, is->items[i].message);
}

/* ---- the table of bad specs -------------------------------------------------------------- */

typedef struct {
    const char *name;
    const char *edits[6];   /* applied to the example, in order */
    const char *paths[6];   /* every one must be reported */
    const char *message;    /* substring of the first path's message (or NULL) */
} bad_case;

static const bad_case bad_cases[] = {
    {"negative length", {"vehicle.length=-3"}, {"vehicle.length"}, "must be > 0, got -3"},
    {"wrong type", {"vehicle.tanks[1].radius=\"big\""}, {"vehicle.tanks[1].radius"},
     "must be a number, got a string"},
    {"missing required", {"-vehicle.diameter"}, {"vehicle.diameter"}, "required"},
    {"missing section", {"-control"}, {"control"}, "required"},
    {"unknown member", {"vehicle.bogus=1"}, {"vehicle.bogus"}, "unknown member \"bogus\""},
    {"unknown top-level", {"colour=\"red\""}, {"colour"}, "unknown member"},
    {"non-monotonic wind", {"wind.altitude[37]=0"}, {"wind.altitude[37]"}, "strictly increasing"},
    {"parallel arrays", {"-wind.headwind[5]"}, {"wind.headwind"}, "same length"},
    {"station off the vehicle", {"outputs.stations[0]=500"}, {"outputs.stations[0]"},
     "on the vehicle"},
    {"sensor off the vehicle", {"control.rate_sensor_station=-1"},
     {"control.rate_sensor_station"}, "got -1"},
    {"enum", {"integration.method=\"euler\""}, {"integration.method"}, "\"rk4-richardson\""},
    {"units enum", {"units=\"metric\""}, {"units"}, "\"SI\""},
    {"range", {"integration.rtol=0.5"}, {"integration.rtol"}, "(0, 0.1], got 0.5"},
    {"integer", {"vehicle.structure.elements=2.5"}, {"vehicle.structure.elements"}, "integer"},
    {"integer range", {"vehicle.structure.modes=9"}, {"vehicle.structure.modes"}, "[0, 8]"},
    {"table times start", {"vehicle.table_times[0]=5"}, {"vehicle.table_times[0]"}, "must be 0"},
    {"nose longer than vehicle", {"vehicle.nose_length=200"}, {"vehicle.nose_length"}, "< length"},
    {"segment reversed", {"vehicle.segments[0].to=0"}, {"vehicle.segments[0].to"},
     "> the segment's start (0), got 0"},
    {"flow fractions", {"vehicle.tanks[0].flow_fraction=0.7", "vehicle.tanks[1].flow_fraction=0.7"},
     {"vehicle.tanks"}, "sum to 1.4"},
    {"pitch kind", {"trajectory.pitch_program.kind=\"spiral\""}, {"trajectory.pitch_program.kind"},
     "\"zero_lift\""},
    {"pitch member of the other kind", {"trajectory.pitch_program.theta=[1,2]"},
     {"trajectory.pitch_program.theta"}, "unknown member"},
    {"filter both forms", {"control.filter.numerator=[1,0,0]"}, {"control.filter"}, "not both"},
    {"filter denominator length", {"control.filter={\"numerator\":[1,0,0],\"denominator\":[1]}"},
     {"control.filter.denominator"}, "at least 2"},
    {"aero component kind", {"vehicle.aerodynamics.normal[1].kind=\"wing\""},
     {"vehicle.aerodynamics.normal[1].kind"}, "\"afterbody\""},
    {"aero cn_alpha table", {"vehicle.aerodynamics.normal[1].cn_alpha.mach[2]=0.1"},
     {"vehicle.aerodynamics.normal[1].cn_alpha.mach[2]"}, "strictly increasing"},
    {"schedule type", {"control.gain_rate=\"fast\""}, {"control.gain_rate"},
     "number or {\"time\""},
    {"dt_min above dt_max", {"integration.dt_min=1"}, {"integration.dt_min"}, "<= dt_max"},
    /* the integration rules are the engine's (fa_spec_check_integration), its fields mapped
       to JSON paths; every problem of the section is listed, a type problem once */
    {"dt_min above dt_initial", {"integration.dt_min=0.01"}, {"integration.dt_min"},
     "<= dt_initial (0.001), got 0.01"},
    {"engine rules, all listed", {"integration.rtol=0.5", "integration.atol=-1",
                                  "integration.t_final=-1"},
     {"integration.rtol", "integration.atol", "integration.t_final"}, "(0, 0.1], got 0.5"},
    {"type problem beside an engine rule", {"integration.rtol=\"tight\"", "integration.dt_max=0"},
     {"integration.rtol", "integration.dt_max"}, "must be a number"},
    {"too many samples", {"integration.output_interval=1e-5"}, {"integration.output_interval"},
     "at most 1000000"},
    {"wind forms mixed", {"wind.speed=[1,2]"}, {"wind"}, "one form"},
    {"wind speed needs azimuth",
     {"wind={\"altitude\":[0,1000],\"speed\":[10,20],\"direction\":[0,90]}"},
     {"wind.flight_azimuth"}, "required"},
    {"wind headwind with azimuth",
     {"wind={\"altitude\":[0,1000],\"headwind\":[10,20],\"flight_azimuth\":90}"},
     {"wind.flight_azimuth"}, "only with speed"},
    {"wind negative speed",
     {"wind={\"altitude\":[0,1000],\"speed\":[10,-20],\"direction\":[0,90],\"flight_azimuth\":0}"},
     {"wind.speed[1]"}, ">= 0"},
    {"wind one level", {"wind={\"altitude\":[0],\"headwind\":[1]}"}, {"wind.altitude"},
     "at least 2"},
    {"wind csv unknown column", {"wind={\"csv\":\"altitude_ft,temp\\n0,1\\n10,2\\n\"}"},
     {"wind.csv"}, "needs a headwind column"},
    {"wind csv bad cell", {"wind={\"csv\":\"altitude,headwind\\n0,1\\n10,x\\n\"}"}, {"wind.csv"},
     "line 3"},
    {"wind csv needs azimuth", {"wind={\"csv\":\"altitude,speed,direction\\n0,1,0\\n10,2,0\\n\"}"},
     {"wind.flight_azimuth"}, "required"},
    {"given modes shape", {"vehicle.modes={\"time\":[0],\"station\":[0,180],\"frequency\":[[2]],"
                           "\"damping\":[[0.01]],\"generalized_mass\":[[100]],"
                           "\"shape\":[[[1,1,1]]],\"slope\":[[[0,0]]]}"},
     {"vehicle.modes.shape[0][0]"}, "expected 2 (one per station)"},
    {"given modes frequency", {"vehicle.modes={\"time\":[0,10],\"station\":[0,180],"
                               "\"frequency\":[[2],[-2]],\"damping\":[[0.01],[0.01]],"
                               "\"generalized_mass\":[[100],[100]],\"shape\":[[[1,1]],[[1,1]]],"
                               "\"slope\":[[[0,0]],[[0,0]]]}"},
     {"vehicle.modes.frequency[1][0]"}, "> 0"},
    /* bending-mode and slosh data (issue 3) */
    {"slosh mass not positive", {"vehicle.slosh=[{\"name\":\"x\",\"time\":[0,10],\"mass\":[5,0],"
                                 "\"station\":[30,30],\"frequency\":[0.5,0.5],\"damping\":[0.05,0.05]}]"},
     {"vehicle.slosh[0].mass[1]"}, "> 0"},
    {"slosh frequency not positive", {"vehicle.slosh=[{\"name\":\"x\",\"time\":[0],\"mass\":[5],"
                                      "\"station\":[30],\"frequency\":[-1],\"damping\":[0.05]}]"},
     {"vehicle.slosh[0].frequency[0]"}, "> 0"},
    {"slosh station off the vehicle", {"vehicle.slosh=[{\"name\":\"x\",\"time\":[0],\"mass\":[5],"
                                       "\"station\":[300],\"frequency\":[0.5],\"damping\":[0.05]}]"},
     {"vehicle.slosh[0].station[0]"}, "on the vehicle"},
    {"slosh arrays of different lengths", {"vehicle.slosh=[{\"name\":\"x\",\"time\":[0,10],\"mass\":[5],"
                                           "\"station\":[30,30],\"frequency\":[0.5,0.5],\"damping\":[0.05,0.05]}]"},
     {"vehicle.slosh[0].mass"}, "same length"},
    {"tank slosh damping out of range", {"vehicle.tanks[0].slosh_damping=1.5"},
     {"vehicle.tanks[0].slosh_damping"}, "1.5"},
    {"stiffness not positive", {"vehicle.structure.stiffness.EI[1]=0"},
     {"vehicle.structure.stiffness.EI[1]"}, "> 0"},
    {"given modes generalized mass", {"vehicle.modes={\"time\":[0],\"station\":[0,180],\"frequency\":[[2]],"
                                      "\"damping\":[[0.01]],\"generalized_mass\":[[-1]],"
                                      "\"shape\":[[[1,1]]],\"slope\":[[[0,0]]]}"},
     {"vehicle.modes.generalized_mass[0][0]"}, "> 0"},
    {"given modes times", {"vehicle.modes={\"time\":[0,10],\"station\":[0,180],\"frequency\":[[2]],"
                           "\"damping\":[[0.01]],\"generalized_mass\":[[100]],"
                           "\"shape\":[[[1,1]]],\"slope\":[[[0,0]]]}"},
     {"vehicle.modes.frequency"}, NULL},
    {"given modes station off the vehicle", {"vehicle.modes={\"time\":[0],\"station\":[0,181],\"frequency\":[[2]],"
                                             "\"damping\":[[0.01]],\"generalized_mass\":[[100]],"
                                             "\"shape\":[[[1,1]]],\"slope\":[[[0,0]]]}"},
     {"vehicle.modes.station[1]"}, NULL},
    {"engine check (liquid past the nose)", {"vehicle.tanks[1].propellant_mass=1e7"},
     {"vehicle.tanks"}, "nose"},
    /* the assessment and the yaw plane (issue 12) */
    {"allowables empty", {"allowables={}"}, {"allowables"}, "at least one member"},
    {"allowables range reversed",
     {"allowables={\"line_load\":[{\"from\":50,\"to\":40,\"compression\":100}]}"},
     {"allowables.line_load[0].to"}, "must be > from (50), got 40"},
    {"allowables range off the vehicle",
     {"allowables={\"bending_moment\":[{\"from\":0,\"to\":181,\"value\":1}]}"},
     {"allowables.bending_moment[0].to"}, "on the vehicle"},
    {"allowables line load without a value",
     {"allowables={\"line_load\":[{\"from\":0,\"to\":10}]}"}, {"allowables.line_load[0]"},
     "needs a compression or a tension allowable"},
    {"allowables values positive",
     {"allowables={\"factor_of_safety\":0,\"gimbal\":-1,\"q_alpha\":0,"
      "\"line_load\":[{\"from\":0,\"to\":10,\"tension\":-5}]}"},
     {"allowables.factor_of_safety", "allowables.gimbal", "allowables.q_alpha",
      "allowables.line_load[0].tension"}, "must be > 0"},
    {"allowables window forms", {"allowables={\"window\":{\"time\":[0,10],\"mach\":[1,2]}}"},
     {"allowables.window"}, "one of"},
    {"allowables window reversed", {"allowables={\"window\":{\"mach\":[2,1]}}"},
     {"allowables.window"}, "0 <= from < to, got [2, 1]"},
    {"allowables window past t_final (engine)", {"allowables={\"window\":{\"time\":[0,200]}}"},
     {"allowables.window"}, "must end by t_final (100 s)"},
    {"allowables unknown member", {"allowables={\"margin\":1}"}, {"allowables.margin"},
     "unknown member"},
    {"yaw control member", {"control.yaw={\"delta_max\":-2}"}, {"control.yaw.delta_max"},
     "must be > 0"},
    {"yaw control unknown member", {"control.yaw={\"attitude_sensor_station\":3}"},
     {"control.yaw.attitude_sensor_station"}, "unknown member"},
    {"axial distribution not summing to 1",
     {"vehicle.aerodynamics.axial_distribution={\"nose\":0.5,\"base\":0.2}"},
     {"vehicle.aerodynamics.axial_distribution"}, "must add up to 1, got 0.7"},
    {"tank ullage pressure negative", {"vehicle.tanks[0].ullage_pressure=-3"},
     {"vehicle.tanks[0].ullage_pressure.value[0]"}, ">= 0, got -3"},
    {"tank top below the liquid", {"vehicle.tanks[0].top=14"}, {"vehicle.tanks[0].top"},
     "above the liquid at lift-off (27.8647), got 14"},
    {"axial share out of range", {"vehicle.aerodynamics.axial_distribution={\"nose\":1.5}"},
     {"vehicle.aerodynamics.axial_distribution.nose"}, "[0, 1], got 1.5"},
    {"yaw filter denominator", {"control.yaw={\"filter\":{\"numerator\":[1,0,0],"
                                "\"denominator\":[-1,1]}}"},
     {"control.yaw.filter.denominator[0]"}, "> 0, got -1"},
    {"allowables station off the vehicle (engine, by index)",
     {"allowables={\"line_load\":[{\"from\":0,\"to\":10,\"compression\":1},"
      "{\"from\":-5,\"to\":10,\"compression\":1}]}"},
     {"allowables.line_load[1].from"}, "on the vehicle (0 <= station <= 180), got -5"},
    /* the member rules are the engine's (fa_spec_check_all): its fa_spec members and indices
       mapped to JSON paths, values quoted as the user gave them (angles in degrees) */
    {"engine: element index mapped", {"vehicle.tanks[1].bottom=-4"}, {"vehicle.tanks[1].bottom"},
     "on the vehicle (0 <= station <= 180), got -4"},
    {"engine: renamed member of an element", {"vehicle.point_masses[0].station=200"},
     {"vehicle.point_masses[0].station"}, "got 200"},
    {"engine: tank propellant mass", {"vehicle.tanks[0].propellant_mass=-1"},
     {"vehicle.tanks[0].propellant_mass"}, ">= 0, got -1"},
    {"engine: angle quoted in degrees", {"control.delta_max=-2"}, {"control.delta_max"},
     "must be > 0 deg, got -2 deg"},
    {"engine: elements range", {"vehicle.structure.elements=3"}, {"vehicle.structure.elements"},
     "[4, 2000], got 3"},
    {"parser: elements must be representable", {"vehicle.structure.elements=-3"},
     {"vehicle.structure.elements"}, ">= 0, got -3"},
    {"engine: nose component longer than its tip",
     {"vehicle.aerodynamics.normal[0]={\"kind\":\"nose\",\"tip\":180,\"length\":200,"
      "\"cn_alpha\":2}"},
     {"vehicle.aerodynamics.normal[0].length"}, "<= the tip station (180), got 200"},
    {"engine: band reversed", {"vehicle.aerodynamics.normal[2].to=0"},
     {"vehicle.aerodynamics.normal[2].to"}, "must be > the band's start"},
    {"engine: table ordinate", {"vehicle.propulsion.thrust.value[1]=-1"},
     {"vehicle.propulsion.thrust.value[1]"}, ">= 0, got -1"},
    {"engine: axial mach", {"vehicle.aerodynamics.axial.mach[0]=-1"},
     {"vehicle.aerodynamics.axial.mach[0]"}, ">= 0, got -1"},
    {"engine: pitch table times", {"trajectory.pitch_program={\"kind\":\"table\","
                                    "\"time\":[0,50,40],\"theta\":[90,60,30]}"},
     {"trajectory.pitch_program.time[2]"}, "strictly increasing: 40 follows 50"},
    {"engine: filter denominator", {"control.filter={\"numerator\":[1,0,0],"
                                     "\"denominator\":[-1,1]}"},
     {"control.filter.denominator[0]"}, "> 0, got -1"},
    {"engine: too many stations",
     {"outputs.stations=[0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22,23,24,25,26,"
      "27,28,29,30,31,32,33,34,35,36,37,38,39,40,41,42,43,44,45,46,47,48,49,50,51,52,53,54,55,56,"
      "57,58,59,60,61,62,63,64]"},
     {"outputs.stations"}, "at most 64 entries, got 65"},
    {"engine: slosh times", {"vehicle.slosh=[{\"name\":\"x\",\"time\":[0,0],\"mass\":[5,5],"
                             "\"station\":[30,30],\"frequency\":[0.5,0.5],\"damping\":[0.05,0.05]}]"},
     {"vehicle.slosh[0].time[1]"}, "strictly increasing"},
    {"engine: given modes damping", {"vehicle.modes={\"time\":[0],\"station\":[0,180],"
                                     "\"frequency\":[[2,3]],\"damping\":[[0.01,1.5]],"
                                     "\"generalized_mass\":[[100,100]],"
                                     "\"shape\":[[[1,1],[1,1]]],\"slope\":[[[0,0],[0,0]]]}"},
     {"vehicle.modes.damping[0][1]"}, "[0, 1), got 1.5"},
    {"engine: too many given modes",
     {"vehicle.modes={\"time\":[0],\"station\":[0,180],\"frequency\":[[1,2,3,4,5,6,7,8,9]],"
      "\"damping\":[[0,0,0,0,0,0,0,0,0]],\"generalized_mass\":[[1,1,1,1,1,1,1,1,1]],"
      "\"shape\":[[[1,1],[1,1],[1,1],[1,1],[1,1],[1,1],[1,1],[1,1],[1,1]]],"
      "\"slope\":[[[0,0],[0,0],[0,0],[0,0],[0,0],[0,0],[0,0],[0,0],[0,0]]]}"},
     {"vehicle.modes.frequency[0]"}, "needs 1 to 8 modes, got 9"},
    /* the example's 2 sloshing tanks and 7 given slosh masses: 9 slosh degrees of freedom */
    {"engine: too many slosh masses in all",
     {"vehicle.slosh=[{\"time\":[0],\"mass\":[5],\"station\":[30],\"frequency\":[0.5],\"damping\":[0.05]},{\"time\":[0],\"mass\":[5],\"station\":[30],\"frequency\":[0.5],\"damping\":[0.05]},{\"time\":[0],\"mass\":[5],\"station\":[30],\"frequency\":[0.5],\"damping\":[0.05]},{\"time\":[0],\"mass\":[5],\"station\":[30],\"frequency\":[0.5],\"damping\":[0.05]},{\"time\":[0],\"mass\":[5],\"station\":[30],\"frequency\":[0.5],\"damping\":[0.05]},{\"time\":[0],\"mass\":[5],\"station\":[30],\"frequency\":[0.5],\"damping\":[0.05]},{\"time\":[0],\"mass\":[5],\"station\":[30],\"frequency\":[0.5],\"damping\":[0.05]}]"},
     {"vehicle.tanks"}, "9 slosh masses (sloshing tanks and given slosh masses), at most 8"},
    {"engine rules of several sections, all listed",
     {"vehicle.diameter=0", "vehicle.tanks[0].radius=-1", "vehicle.structure.damping=1",
      "control.actuator.tau=0", "trajectory.vertical_rise=-1", "outputs.stations[1]=400"},
     {"vehicle.diameter", "vehicle.tanks[0].radius", "vehicle.structure.damping",
      "control.actuator.tau", "trajectory.vertical_rise", "outputs.stations[1]"},
     "must be > 0, got 0"},
    {"several problems at once",
     {"vehicle.length=-3", "vehicle.tanks[1].radius=\"big\"", "wind.altitude[37]=0",
      "-control.gain_attitude", "outputs.stations[1]=-5", "outputs.envelope=1"},
     {"vehicle.length", "vehicle.tanks[1].radius", "wind.altitude[37]", "control.gain_attitude",
      "outputs.envelope", "outputs.stations[1]"},
     NULL},
};

static void test_bad_specs(void **state)
{
    (void)state;
    size_t n = sizeof bad_cases / sizeof bad_cases[0];
    int failures = 0;
    for (size_t c = 0; c < n; c++) {
        const bad_case *bc = &bad_cases[c];
        cJSON *t = example_tree();
        for (int i = 0; i < 6 && bc->edits[i]; i++) edit(t, bc->edits[i]);
        char *text = print(t);
        cJSON_Delete(t);
        api_job *job = (api_job *)1;
        api_issues is;
        int rc = parse_text(text, &job, &is);
        free(text);
        int ok = rc == FA_ESPEC && job == NULL && is.n > 0;
        for (int i = 0; i < 6 && bc->paths[i]; i++) {
            const api_issue *it = find_issue(&is, bc->paths[i]);
            if (!it) {
                print_message("  case '%s': no issue at %s\n", bc->name, bc->paths[i]);
                ok = 0;
            } else if (i == 0 && bc->message && !strstr(it->message, bc->message)) {
                print_message("  case '%s': message \"%s\" lacks \"%s\"\n", bc->name,
                              it->message, bc->message);
                ok = 0;
            }
        }
        if (!ok) {
            print_message("  case '%s' failed (rc %d); issues:\n", bc->name, rc);
            dump(&is);
            failures++;
        }
        api_issues_free(&is);
    }
    assert_int_equal(failures, 0);
}

/* Spec tree t (deleted) parsed: it must be valid. */
static api_job *valid_job(cJSON *t)
{
    char *text = print(t);
    cJSON_Delete(t);
    api_job *job = NULL;
    api_issues is;
    assert_int_equal(parse_text(text, &job, &is), FA_OK);
    free(text);
    api_issues_free(&is);
    return job;
}

/* fa_problem_fn collecting "field: message" lines. */
static void collect(void *ud, const char *field, const char *message)
{
    api_sb *b = ud;
    api_sb_printf(b, "%s: %s\n", field, message);
}

/* The engine's validator, called directly: every problem, each by its fa_spec member and
 * index, the value in the spec's units (angles in degrees); fa_spec_check keeps the first. */
static void test_engine_check_all(void **state)
{
    (void)state;
    api_job *job = valid_job(example_tree());
    fa_spec s = *api_job_spec(job);
    fa_tank tanks[2];
    assert_int_equal(s.n_tanks, 2);
    memcpy(tanks, s.tanks, sizeof tanks);
    tanks[1].radius = -2;
    tanks[0].flow_fraction = tanks[1].flow_fraction = 0.7;
    s.tanks = tanks;
    s.diameter = 0;
    s.delta_max = -3 * FA_DEG;
    s.n_elements = 2;
    s.ode.rtol = 1;
    api_sb b;
    api_sb_init(&b);
    assert_int_equal(fa_spec_check_all(&s, collect, &b), FA_ESPEC);
    assert_non_null(b.p);
    assert_non_null(strstr(b.p, "diameter: must be > 0, got 0\n"));
    assert_non_null(strstr(b.p, "tanks[1].radius: must be > 0, got -2\n"));
    assert_non_null(strstr(b.p, "delta_max: must be > 0 deg, got -3 deg\n"));
    assert_non_null(strstr(b.p, "n_elements: must be in [4, 2000], got 2\n"));
    assert_non_null(strstr(b.p, "ode.rtol: must be in (0, 0.1], got 1\n"));
    assert_non_null(strstr(b.p, "tanks: the tanks' flow_fraction values sum to 1.4, must be <= 1\n"));
    fa_error err;
    assert_int_equal(fa_spec_check(&s, &err), FA_ESPEC);
    assert_string_equal(err.path, "diameter"); /* the first, in the order of the spec */
    api_sb_free(&b);
    api_job_free(&job);
}

/* Engine fields (fa_spec members) -> JSON paths; JSON paths and unknown names unchanged. */
static void test_engine_paths(void **state)
{
    (void)state;
    static const char *const cases[][2] = {
        {"ode.rtol", "integration.rtol"},         {"tanks[1]", "vehicle.tanks[1]"},
        {"table_times[0]", "vehicle.table_times[0]"}, {"stiffness.y", "vehicle.structure.stiffness.EI"},
        {"wind.x", "wind.altitude"},              {"wind.altitude", "wind.altitude"},
        {"vehicle.tanks", "vehicle.tanks"},       {"thrust", "vehicle.propulsion.thrust"},
        {"thrust_x", "thrust_x"},                 {"", ""},
        {"tanks[2].mass0", "vehicle.tanks[2].propellant_mass"},
        {"tanks[12].radius", "vehicle.tanks[12].radius"},
        {"stiffness.y[4]", "vehicle.structure.stiffness.EI[4]"},
        {"slosh_given[1].frequency_hz.y[3]", "vehicle.slosh[1].frequency[3]"},
        {"slosh_given[0].mass.x[2]", "vehicle.slosh[0].time[2]"},
        {"modes_given.damping[1][0]", "vehicle.modes.damping[1][0]"},
        {"aero[3].cn_alpha.x[0]", "vehicle.aerodynamics.normal[3].cn_alpha.mach[0]"},
        {"tanks[x].mass0", "vehicle.tanks[x].mass0"},
    };
    char buf[160];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        assert_string_equal(api_spec_path(cases[i][0], buf, sizeof buf), cases[i][1]);

    /* a flight that cannot lift off: the engine names "thrust", api_job_run the JSON path */
    cJSON *t = example_tree();
    edit(t, "vehicle.propulsion.thrust.value=[10,10]");
    api_job *job = valid_job(t);
    fa_result *r = NULL;
    fa_error err;
    assert_int_equal(api_job_run(job, NULL, &r, &err), FA_ENOLIFTOFF);
    assert_null(r);
    assert_string_equal(err.path, "vehicle.propulsion.thrust");
    assert_non_null(strstr(err.message, "below the weight"));
    assert_int_equal(api_job_run(NULL, NULL, &r, &err), FA_EINVAL);
    api_job_free(&job);
}

static void test_example_parses(void **state)
{
    (void)state;
    for (size_t i = 0; api_example_names[i]; i++) {
        char *s = api_example_spec(api_example_names[i]);
        api_job *job = NULL;
        api_issues is;
        int rc = parse_text(s, &job, &is);
        if (rc) dump(&is);
        assert_int_equal(rc, FA_OK);
        assert_int_equal(is.n, 0);
        const fa_spec *sp = api_job_spec(job);
        assert_int_equal(sp->units, FA_UNITS_US);
        assert_true(sp->length > 0);
        assert_true(sp->wind.n >= 2);
        assert_int_equal(strlen(api_job_spec_hash(job)), 64);
        api_job_free(&job);
        assert_null(job);
        free(s);
    }
    assert_null(api_example_spec("no-such-example"));
}

/* Degrees in, radians in the engine; the echo keeps degrees. */
static void test_angles(void **state)
{
    (void)state;
    cJSON *t = example_tree();
    edit(t, "control.delta_max=6");
    edit(t, "control.delta_rate_max=20");
    edit(t, "trajectory.pitch_program={\"kind\":\"table\",\"time\":[0,50,100],"
            "\"theta\":[90,60,30]}");
    char *text = print(t);
    cJSON_Delete(t);
    api_job *job = NULL;
    api_issues is;
    assert_int_equal(parse_text(text, &job, &is), FA_OK);
    const fa_spec *s = api_job_spec(job);
    assert_close(s->delta_max, 6 * FA_DEG, 1e-15);
    assert_close(s->delta_rate_max, 20 * FA_DEG, 1e-15);
    assert_int_equal(s->pitch_kind, FA_PITCH_TABLE);
    assert_int_equal(s->pitch_table.n, 3);
    assert_close(s->pitch_table.y[1], 60 * FA_DEG, 1e-15);
    cJSON *echo = cJSON_Parse(api_job_spec_json(job));
    assert_close(walk(echo, "control.delta_max", NULL, NULL, NULL)->valuedouble, 6, 0);
    assert_close(walk(echo, "trajectory.pitch_program.theta[2]", NULL, NULL, NULL)->valuedouble,
                 30, 0);
    cJSON_Delete(echo);
    api_job_free(&job);
    free(text);
}

static void test_non_finite_and_syntax(void **state)
{
    (void)state;
    api_job *job = NULL;
    api_issues is;
    /* 1e999 overflows to infinity: a non-finite number */
    assert_int_equal(parse_text("{\"vehicle\": {\"length\": 1e999}}", &job, &is), FA_ESPEC);
    const api_issue *it = find_issue(&is, "vehicle.length");
    assert_non_null(it);
    assert_non_null(strstr(it->message, "finite"));
    assert_non_null(find_issue(&is, "control")); /* missing sections reported too */
    assert_non_null(find_issue(&is, "vehicle.diameter"));
    api_issues_free(&is);

    assert_int_equal(parse_text("{\"units\": \"US\",\n \"vehicle\": [1, 2,]}", &job, &is),
                     FA_ESPEC);
    assert_int_equal(is.n, 1);
    assert_string_equal(is.items[0].path, "");
    assert_non_null(strstr(is.items[0].message, "line 2"));
    api_issues_free(&is);

    assert_int_equal(parse_text("[1, 2]", &job, &is), FA_ESPEC);
    assert_non_null(strstr(is.items[0].message, "JSON object"));
    api_issues_free(&is);

    assert_int_equal(parse_text("{} trailing", &job, &is), FA_ESPEC);
    assert_non_null(strstr(is.items[0].message, "after the end"));
    api_issues_free(&is);

    assert_int_equal(parse_text("{\"units\": \"US\", \"units\": \"SI\"}", &job, &is), FA_ESPEC);
    it = find_issue(&is, "units");
    assert_non_null(it);
    assert_non_null(strstr(it->message, "duplicate"));
    api_issues_free(&is);
    assert_null(job);

    /* not NUL-terminated: the length bounds the parse */
    const char txt[] = "{\"units\": 3}XXXX";
    api_issues_init(&is);
    assert_int_equal(api_job_parse(txt, 12, &job, &is), FA_ESPEC);
    assert_non_null(find_issue(&is, "units"));
    api_issues_free(&is);
}

/* The same vehicle numbers read as SI: units SI in the spec and the echo. */
static void test_units(void **state)
{
    (void)state;
    cJSON *t = example_tree();
    edit(t, "units=\"SI\"");
    char *text = print(t);
    cJSON_Delete(t);
    api_job *job = NULL;
    api_issues is;
    int rc = parse_text(text, &job, &is);
    if (rc) dump(&is);
    assert_int_equal(rc, FA_OK);
    assert_int_equal(api_job_spec(job)->units, FA_UNITS_SI);
    assert_non_null(strstr(api_job_spec_json(job), "\"units\":\"SI\""));
    api_job_free(&job);
    free(text);

    t = example_tree();
    cJSON_DeleteItemFromObject(t, "units");
    text = print(t);
    cJSON_Delete(t);
    assert_int_equal(parse_text(text, &job, &is), FA_OK);
    assert_int_equal(api_job_spec(job)->units, FA_UNITS_US);
    assert_non_null(strstr(api_job_spec_json(job), "\"units\":\"US\""));
    api_job_free(&job);
    free(text);
}

static api_job *with_wind(const char *units, const char *wind_json)
{
    cJSON *t = example_tree();
    char e[4096];
    snprintf(e, sizeof e, "units=\"%s\"", units);
    edit(t, e);
    snprintf(e, sizeof e, "wind=%s", wind_json);
    edit(t, e);
    char *text = print(t);
    cJSON_Delete(t);
    api_job *job = NULL;
    api_issues is;
    int rc = parse_text(text, &job, &is);
    if (rc) dump(&is);
    assert_int_equal(rc, FA_OK);
    api_issues_free(&is);
    free(text);
    return job;
}

static void test_wind_forms(void **state)
{
    (void)state;
    /* speed/direction: from the west (270) while flying east (90) is a tailwind */
    api_job *job = with_wind("US", "{\"altitude\":[0,1000,2000],\"speed\":[10,20,30],"
                                   "\"direction\":[90,270,180],\"flight_azimuth\":90}");
    const fa_table *w = &api_job_spec(job)->wind;
    assert_int_equal(w->n, 3);
    assert_close(w->y[0], 10, 1e-12);
    assert_close(w->y[1], -20, 1e-12);
    assert_close(w->y[2], 0, 1e-12);
    api_job_free(&job);

    /* CSV in metres and knots into a US spec: ft and ft/s */
    job = with_wind("US", "{\"csv\":\"# smoke trail\\naltitude_m, speed_kt, direction_deg\\r\\n"
                          "0,10,90\\n\\n1000,20,180\\n2000,30,0\\n\",\"flight_azimuth\":90}");
    w = &api_job_spec(job)->wind;
    assert_int_equal(w->n, 3);
    const double kt_fps = 1852.0 / 3600.0 / 0.3048;
    assert_close(w->x[1], 1000 / 0.3048, 1e-9);
    assert_close(w->y[0], 10 * kt_fps, 1e-12);
    assert_close(w->y[1], 0, 1e-12);
    assert_close(w->y[2], 0, 1e-12);
    /* the echo keeps the csv text */
    assert_non_null(strstr(api_job_spec_json(job), "altitude_m, speed_kt"));
    api_job_free(&job);

    /* CSV in feet into an SI spec; headwind column in ft/s */
    job = with_wind("SI", "{\"csv\":\"altitude_ft,headwind_fps\\n0,100\\n1000,-50\\n\"}");
    w = &api_job_spec(job)->wind;
    assert_close(w->x[1], 304.8, 1e-12);
    assert_close(w->y[0], 30.48, 1e-12);
    assert_close(w->y[1], -15.24, 1e-12);
    api_job_free(&job);

    /* no suffix: the spec's units */
    job = with_wind("SI", "{\"csv\":\"altitude,headwind\\n0,1\\n10,2\\n\"}");
    w = &api_job_spec(job)->wind;
    assert_close(w->x[1], 10, 0);
    assert_close(w->y[1], 2, 0);
    api_job_free(&job);

    /* the crosswind: speed sin(direction - azimuth), positive from the right of the flight
       (flying north, a wind from the east is from the right) */
    job = with_wind("US", "{\"altitude\":[0,1000,2000],\"speed\":[10,20,30],"
                          "\"direction\":[90,270,0],\"flight_azimuth\":0}");
    const fa_table *cw = &api_job_spec(job)->crosswind;
    assert_int_equal(cw->n, 3);
    assert_true(cw->x == api_job_spec(job)->wind.x);
    assert_close(cw->y[0], 10, 1e-12);
    assert_close(cw->y[1], -20, 1e-12);
    assert_close(cw->y[2], 0, 1e-12);
    assert_close(api_job_spec(job)->wind.y[2], 30, 1e-12);
    api_job_free(&job);
    /* from a csv of speed and direction too; a direction equal to the azimuth: 0 (to an ulp
       of the speed: libfawind keeps the wind as SI u, v, so the components and the ft/s
       round trip each round once) */
    job = with_wind("US", "{\"csv\":\"altitude_ft,speed_fps,direction_deg\\n0,10,45\\n100,20,45\\n\","
                          "\"flight_azimuth\":45}");
    cw = &api_job_spec(job)->crosswind;
    assert_int_equal(cw->n, 2);
    assert_close(cw->y[0], 0, 1e-14 * 10);
    assert_close(cw->y[1], 0, 1e-14 * 20);
    assert_close(api_job_spec(job)->wind.y[1], 20, 1e-14 * 20);
    api_job_free(&job);
    /* a headwind has no crosswind: the yaw plane is not flown */
    job = with_wind("US", "{\"altitude\":[0,1000],\"headwind\":[10,20]}");
    assert_int_equal(api_job_spec(job)->crosswind.n, 0);
    api_job_free(&job);
    job = with_wind("US", "{\"csv\":\"altitude,headwind\\n0,1\\n10,2\\n\"}");
    assert_int_equal(api_job_spec(job)->crosswind.n, 0);
    api_job_free(&job);

    /* calm: no wind member */
    cJSON *t = example_tree();
    cJSON_DeleteItemFromObject(t, "wind");
    char *text = print(t);
    cJSON_Delete(t);
    api_issues is;
    assert_int_equal(parse_text(text, &job, &is), FA_OK);
    assert_int_equal(api_job_spec(job)->wind.n, 0);
    api_job_free(&job);
    free(text);
}

static void test_wind_csv_direct(void **state)
{
    (void)state;
    api_issues is;
    api_issues_init(&is);
    size_t n;
    double *a, *h, *s, *d;
    int rc = api_wind_csv("altitude,headwind\n0,1\n5,2\n4,3\n", FA_UNITS_US, "wind.csv", &is, &n,
                          &a, &h, &s, &d);
    assert_int_equal(rc, FA_ESPEC);
    assert_int_equal(is.n, 1);
    assert_non_null(strstr(is.items[0].message, "line 4"));
    assert_non_null(strstr(is.items[0].message, "strictly increasing"));
    api_issues_free(&is);

    rc = api_wind_csv("altitude_mi,headwind\n0,1\n5,2\n", FA_UNITS_US, "wind.csv", &is, &n, &a,
                      &h, &s, &d);
    assert_int_equal(rc, FA_ESPEC);
    assert_non_null(strstr(is.items[0].message, "_mi"));
    api_issues_free(&is);

    rc = api_wind_csv("altitude,headwind\n0,1,3\n5,2\n", FA_UNITS_US, "wind.csv", &is, &n, &a, &h,
                      &s, &d);
    assert_int_equal(rc, FA_ESPEC);
    assert_non_null(strstr(is.items[0].message, "3 values"));
    api_issues_free(&is);

    rc = api_wind_csv("", FA_UNITS_US, "wind.csv", &is, &n, &a, &h, &s, &d);
    assert_int_equal(rc, FA_ESPEC);
    api_issues_free(&is);

    rc = api_wind_csv("altitude,speed,direction_deg\n0,1,0\n5,2,nan\n6,1e999,0\n", FA_UNITS_US,
                      "wind.csv", &is, &n, &a, &h, &s, &d);
    assert_int_equal(rc, FA_ESPEC);
    assert_int_equal(is.n, 2); /* nan and the overflow, both named */
    api_issues_free(&is);
}

/* 10^6 levels are accepted; 10^6 + 1 are not (and say so at the array's path). */
static char *big_wind_spec(size_t n)
{
    cJSON *t = example_tree();
    cJSON_DeleteItemFromObject(t, "wind");
    char *base = print(t);
    cJSON_Delete(t);
    api_sb b;
    api_sb_init(&b);
    api_sb_putn(&b, base, strlen(base) - 1);
    free(base);
    api_sb_puts(&b, ",\"wind\":{\"altitude\":[");
    for (size_t i = 0; i < n; i++) api_sb_printf(&b, i ? ",%zu" : "%zu", i);
    api_sb_puts(&b, "],\"headwind\":[");
    for (size_t i = 0; i < n; i++) api_sb_puts(&b, i ? ",1" : "1");
    api_sb_puts(&b, "]}}");
    return api_sb_take(&b);
}

static void test_wind_levels(void **state)
{
    (void)state;
    char *text = big_wind_spec(API_MAX_WIND_LEVELS);
    api_job *job = NULL;
    api_issues is;
    assert_int_equal(parse_text(text, &job, &is), FA_OK);
    assert_int_equal(api_job_spec(job)->wind.n, API_MAX_WIND_LEVELS);
    api_job_free(&job);
    free(text);
    text = big_wind_spec(API_MAX_WIND_LEVELS + 1);
    assert_int_equal(parse_text(text, &job, &is), FA_ESPEC);
    const api_issue *it = find_issue(&is, "wind.altitude");
    assert_non_null(it);
    assert_non_null(strstr(it->message, "at most 1000000"));
    api_issues_free(&is);
    free(text);
}

/* The members of issue 12: control.yaw defaults member by member to the pitch plane's and
 * its echo writes them out; the axial distribution, tank pressure and allowables reach the
 * fa_spec in engine units; absent, allowables, control.yaw and the tank members are not echoed. */
static void test_assessment_members(void **state)
{
    (void)state;
    cJSON *t = example_tree();
    edit(t, "control.yaw={\"gain_attitude\":2.5,\"delta_max\":6,\"actuator\":{\"omega\":40}}");
    edit(t, "vehicle.aerodynamics.axial_distribution={\"nose\":0.25,\"body\":0.5,\"base\":0.25}");
    edit(t, "vehicle.tanks[1].ullage_pressure={\"time\":[0,100],\"value\":[3000,2500]}");
    edit(t, "vehicle.tanks[1].top=75");
    edit(t, "model={\"pitch_only\":true}");
    edit(t, "allowables={\"line_load\":[{\"from\":0,\"to\":90,\"compression\":2e4}],"
            "\"gimbal\":6.5,\"window\":{\"mach\":[0.8,2.5]}}");
    char *text = print(t);
    cJSON_Delete(t);
    api_job *job = NULL;
    api_issues is;
    int rc = parse_text(text, &job, &is);
    if (rc) dump(&is);
    assert_int_equal(rc, FA_OK);
    free(text);
    const fa_spec *s = api_job_spec(job);
    assert_true(s->yaw_control_given);
    fa_autopilot y, p;
    fa_spec_autopilot(s, FA_PLANE_YAW, &y);
    fa_spec_autopilot(s, FA_PLANE_PITCH, &p);
    assert_true(y.gain_a.n == 1 && y.gain_a.y[0] == 2.5);
    assert_true(y.gain_r.y == p.gain_r.y && y.gain_r.n == p.gain_r.n); /* the pitch plane's */
    assert_close(y.delta_max, 6 * FA_DEG, 1e-15);
    assert_true(y.actuator_omega == 40 && y.actuator_tau == p.actuator_tau);
    assert_true(y.filter_den[0] == p.filter_den[0] && y.filter_num[0] == p.filter_num[0]);
    assert_true(s->axial_share[FA_AXIAL_NOSE] == 0.25 && s->axial_share[FA_AXIAL_BASE] == 0.25);
    assert_true(s->tanks[1].top == 75 && s->tanks[1].ullage_pressure.n == 2);
    assert_true(s->pitch_only);
    const fa_allowables *a = &s->allowables;
    assert_true(a->given && a->factor_of_safety == FA_DEFAULT_FACTOR_OF_SAFETY);
    assert_true(a->n_line == 1 && a->line[0].x1 == 90 && a->line[0].compression == 2e4 &&
                a->line[0].tension == 0);
    assert_close(a->gimbal, 6.5 * FA_DEG, 1e-15);
    assert_true(a->window == FA_WINDOW_MACH && a->window_lo == 0.8 && a->window_hi == 2.5);
    cJSON *e = cJSON_Parse(api_job_spec_json(job));
    /* the echo: every yaw member written out, the given ones as given, in degrees */
    assert_true(walk(e, "control.yaw.delta_max", NULL, NULL, NULL)->valuedouble == 6);
    assert_true(walk(e, "control.yaw.gain_rate", NULL, NULL, NULL)->valuedouble == 0.5);
    assert_true(walk(e, "control.yaw.filter.frequency", NULL, NULL, NULL)->valuedouble == 1.7);
    assert_true(walk(e, "control.yaw.actuator.tau", NULL, NULL, NULL)->valuedouble == 0.05);
    assert_true(walk(e, "allowables.factor_of_safety", NULL, NULL, NULL)->valuedouble == 1.4);
    assert_true(walk(e, "allowables.gimbal", NULL, NULL, NULL)->valuedouble == 6.5);
    cJSON_Delete(e);
    /* the echo is a fixed point */
    const char *echo = api_job_spec_json(job);
    api_job *job2 = NULL;
    assert_int_equal(parse_text(echo, &job2, &is), FA_OK);
    assert_string_equal(api_job_spec_json(job2), echo);
    api_job_free(&job2);
    api_job_free(&job);
    /* absent: not echoed, and the defaults */
    t = example_tree();
    text = print(t);
    cJSON_Delete(t);
    assert_int_equal(parse_text(text, &job, &is), FA_OK);
    free(text);
    s = api_job_spec(job);
    assert_false(s->yaw_control_given || s->allowables.given || s->pitch_only);
    assert_true(s->axial_share[FA_AXIAL_NOSE] == 1 && s->axial_share[FA_AXIAL_BODY] == 0);
    e = cJSON_Parse(api_job_spec_json(job));
    assert_null(walk(e, "allowables", NULL, NULL, NULL));
    assert_null(walk(e, "control.yaw", NULL, NULL, NULL));
    assert_null(walk(e, "vehicle.tanks[0].ullage_pressure", NULL, NULL, NULL));
    assert_true(walk(e, "vehicle.aerodynamics.axial_distribution.nose", NULL, NULL, NULL)->valuedouble == 1);
    assert_true(cJSON_IsFalse(walk(e, "model.pitch_only", NULL, NULL, NULL)));
    cJSON_Delete(e);
    api_job_free(&job);
}

/* Defaults: a spec without optional members echoes every default, in degrees. */
static void test_defaults_echo(void **state)
{
    (void)state;
    cJSON *t = example_tree();
    cJSON_DeleteItemFromObject(t, "integration");
    cJSON_DeleteItemFromObject(t, "model");
    cJSON_DeleteItemFromObject(t, "name");
    edit(t, "-control.filter");
    edit(t, "-control.actuator");
    edit(t, "-control.delta_max");
    edit(t, "-trajectory.pitch_program");
    edit(t, "-vehicle.reference_area");
    api_job *job = valid_job(t);
    fa_spec d;
    fa_spec_init(&d);
    const fa_spec *s = api_job_spec(job);
    assert_string_equal(s->method, d.method);
    assert_true(s->ode.rtol == d.ode.rtol && s->t_final == d.t_final);
    assert_true(s->filter_num[0] == d.filter_num[0] && s->filter_den[1] == d.filter_den[1]);
    assert_true(s->delta_max == d.delta_max && s->kick_angle == d.kick_angle);
    assert_close(s->ref_area, FA_PI * s->diameter * s->diameter / 4, 0);

    cJSON *e = cJSON_Parse(api_job_spec_json(job));
    assert_string_equal(walk(e, "name", NULL, NULL, NULL)->valuestring, "");
    assert_string_equal(walk(e, "integration.method", NULL, NULL, NULL)->valuestring,
                        "rk4-richardson");
    assert_true(walk(e, "integration.rtol", NULL, NULL, NULL)->valuedouble == 1e-6);
    assert_true(walk(e, "integration.t_final", NULL, NULL, NULL)->valuedouble == 100);
    assert_true(walk(e, "control.delta_max", NULL, NULL, NULL)->valuedouble == 8);
    assert_true(walk(e, "control.filter.frequency", NULL, NULL, NULL)->valuedouble == 1.2);
    assert_true(walk(e, "control.filter.damping", NULL, NULL, NULL)->valuedouble == 0.6);
    assert_true(walk(e, "control.actuator.omega", NULL, NULL, NULL)->valuedouble == 50);
    assert_string_equal(walk(e, "trajectory.pitch_program.kind", NULL, NULL, NULL)->valuestring,
                        "zero_lift");
    assert_true(walk(e, "trajectory.pitch_program.kick_angle", NULL, NULL, NULL)->valuedouble ==
                3.5);
    assert_true(cJSON_IsTrue(walk(e, "model.gravity", NULL, NULL, NULL)));
    assert_true(cJSON_IsFalse(walk(e, "model.frozen", NULL, NULL, NULL)));
    assert_string_equal(walk(e, "model.equations", NULL, NULL, NULL)->valuestring, "baseline");
    assert_non_null(walk(e, "vehicle.propulsion.burnout_time", NULL, NULL, NULL));
    cJSON_Delete(e);

    /* the echo is a fixed point: parsing it gives the same echo */
    api_job *again = NULL;
    api_issues is;
    assert_int_equal(parse_text(api_job_spec_json(job), &again, &is), FA_OK);
    api_issues_free(&is);
    assert_string_equal(api_job_spec_json(again), api_job_spec_json(job));
    assert_string_equal(api_job_spec_hash(again), api_job_spec_hash(job));
    api_job_free(&again);
    api_job_free(&job);
}

/* Reverse the member order of every object (recursively). */
static void reverse_members(cJSON *o)
{
    if (!o) return;
    if (cJSON_IsObject(o) || cJSON_IsArray(o))
        for (cJSON *c = o->child; c; c = c->next) reverse_members(c);
    if (!cJSON_IsObject(o) || !o->child) return;
    cJSON *items[256];
    int n = 0;
    while (o->child && n < 256) items[n++] = cJSON_DetachItemViaPointer(o, o->child);
    for (int i = n - 1; i >= 0; i--) cJSON_AddItemToArray(o, items[i]); /* keeps ->string */
}

static void test_hash(void **state)
{
    (void)state;
    char *s = api_example_spec(NULL);
    api_job *a = NULL, *b = NULL, *c = NULL;
    api_issues is;
    assert_int_equal(parse_text(s, &a, &is), FA_OK);

    cJSON *t = cJSON_Parse(s);
    reverse_members(t);
    char *rev = print(t);
    cJSON_Delete(t);
    assert_string_not_equal(rev, s);
    assert_int_equal(parse_text(rev, &b, &is), FA_OK);
    assert_string_equal(api_job_spec_hash(a), api_job_spec_hash(b));
    assert_string_equal(api_job_spec_json(a), api_job_spec_json(b));

    t = cJSON_Parse(s);
    edit(t, "integration.rtol=2e-6");
    char *chg = print(t);
    cJSON_Delete(t);
    assert_int_equal(parse_text(chg, &c, &is), FA_OK);
    assert_string_not_equal(api_job_spec_hash(a), api_job_spec_hash(c));

    /* the hash is the SHA-256 of the echo text */
    char hex[65];
    api_sha256_hex(api_job_spec_json(a), strlen(api_job_spec_json(a)), hex);
    assert_string_equal(hex, api_job_spec_hash(a));
    api_job_free(&a);
    api_job_free(&b);
    api_job_free(&c);
    free(s);
    free(rev);
    free(chg);
}

static void test_sha256_vectors(void **state)
{
    (void)state;
    char hex[65];
    /* FIPS 180-2 appendix B */
    api_sha256_hex("abc", 3, hex);
    assert_string_equal(hex, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    api_sha256_hex("", 0, hex);
    assert_string_equal(hex, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    const char *two = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    api_sha256_hex(two, strlen(two), hex);
    assert_string_equal(hex, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    /* one million 'a', fed in uneven pieces through the streaming interface */
    api_sha256 c;
    api_sha256_init(&c);
    char buf[997];
    memset(buf, 'a', sizeof buf);
    size_t left = 1000000;
    while (left) {
        size_t k = left < sizeof buf ? left : sizeof buf;
        api_sha256_update(&c, buf, k);
        left -= k;
    }
    unsigned char d[32];
    api_sha256_final(&c, d);
    char h2[65];
    for (int i = 0; i < 32; i++) snprintf(h2 + 2 * i, 3, "%02x", d[i]);
    assert_string_equal(h2, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

static void test_issues_json(void **state)
{
    (void)state;
    api_issues is;
    api_issues_init(&is);
    api_issues_add(&is, "vehicle.length", "must be > 0, got %g", -3.0);
    api_issues_add(&is, "wind.csv", "line 2: \"quoted\"\tand tab");
    char *j = api_issues_json(&is);
    cJSON *t = cJSON_Parse(j);
    assert_non_null(t);
    assert_int_equal(cJSON_GetArraySize(t), 2);
    assert_string_equal(walk(t, "[0].path", NULL, NULL, NULL)->valuestring, "vehicle.length");
    assert_string_equal(walk(t, "[1].message", NULL, NULL, NULL)->valuestring,
                        "line 2: \"quoted\"\tand tab");
    cJSON_Delete(t);
    free(j);
    api_issues_free(&is);
    j = api_issues_json(&is);
    assert_string_equal(j, "[]");
    free(j);
}

/* A spec with hundreds of problems lists the first API_MAX_ISSUES and says so. */
static void test_issue_cap(void **state)
{
    (void)state;
    api_sb b;
    api_sb_init(&b);
    api_sb_puts(&b, "{");
    for (int i = 0; i < 2 * API_MAX_ISSUES; i++) api_sb_printf(&b, "%s\"x%d\":1", i ? "," : "", i);
    api_sb_puts(&b, "}");
    char *text = api_sb_take(&b);
    api_job *job = NULL;
    api_issues is;
    assert_int_equal(parse_text(text, &job, &is), FA_ESPEC);
    assert_int_equal(is.n, API_MAX_ISSUES + 1);
    assert_non_null(strstr(is.items[is.n - 1].message, "too many problems"));
    api_issues_free(&is);
    free(text);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_example_parses),
        cmocka_unit_test(test_bad_specs),
        cmocka_unit_test(test_engine_paths),
        cmocka_unit_test(test_engine_check_all),
        cmocka_unit_test(test_angles),
        cmocka_unit_test(test_non_finite_and_syntax),
        cmocka_unit_test(test_units),
        cmocka_unit_test(test_wind_forms),
        cmocka_unit_test(test_wind_csv_direct),
        cmocka_unit_test(test_wind_levels),
        cmocka_unit_test(test_defaults_echo),
        cmocka_unit_test(test_assessment_members),
        cmocka_unit_test(test_hash),
        cmocka_unit_test(test_sha256_vectors),
        cmocka_unit_test(test_issues_json),
        cmocka_unit_test(test_issue_cap),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
