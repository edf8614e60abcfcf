/* The built-in example: the paper's representative vehicle (a large liquid first stage,
 * T = 1.25 W at lift-off, cone-cylinder, 15 s vertical rise, zero-lift pitch program) flying
 * through a built-in detailed "smoke-trail-like" headwind profile.  Every number's origin is
 * in docs/example.md: the vehicle is MODEL.md's RV-1 with the V4 changes of §12.4 (a stiffer
 * aft structure, a larger fin, a gentler autopilot) that land on all the paper's facts. */
#include "api.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *const api_example_names[] = {"paper", "rigid", NULL};

#define G0 32.174 /* lb per slug (weights in the data are in lb) */

static cJSON *arr(const double *v, size_t n)
{
    return cJSON_CreateDoubleArray(v, (int)n);
}

static cJSON *table(const char *kx, const double *x, const char *ky, const double *y, size_t n)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, kx, arr(x, n));
    cJSON_AddItemToObject(o, ky, arr(y, n));
    return o;
}

static void num(cJSON *o, const char *k, double v) { cJSON_AddNumberToObject(o, k, v); }

/* Piecewise-linear jet-stream headwind (MODEL.md §12.4, V4), in (ft, ft/s). */
static const double wind_knots_h[] = {0,     3000,  8000,  15000, 22000, 30000,
                                      36000, 37000, 37500, 45000, 60000, 80000};
static const double wind_knots_v[] = {0, 40, 85, 120, 160, 235, 310, 312, 180, 110, 50, 20};

/* The detailed profile at altitude h: the jet stream, three near-steps (+15, -20, +20 ft/s at
 * 24,000, 29,000 and 33,000 ft, tanh over about 100 ft), and low turbulence: a fixed sum of
 * sinusoids with wavelengths 250-1,500 ft and an rms of about 1.5 ft/s (a "low turbulence"
 * smoke-trail record, MODEL.md §14). */
static double example_wind(double h)
{
    fa_table t = {sizeof wind_knots_h / sizeof wind_knots_h[0], wind_knots_h, wind_knots_v};
    double v = fa_table_eval(&t, h, NULL);
    static const double step_h[] = {24000, 29000, 33000}, step_v[] = {15, -20, 20};
    for (int i = 0; i < 3; i++) v += 0.5 * step_v[i] * (1 + tanh((h - step_h[i]) / 50.0));
    static const double lam[] = {1500, 910, 530, 370, 250};
    static const double amp[] = {1.2, 0.9, 0.7, 0.5, 0.35};
    static const double ph[] = {0.3, 1.9, 4.1, 2.6, 5.3};
    double turb = 0;
    for (int i = 0; i < 5; i++) turb += amp[i] * sin(2 * FA_PI * h / lam[i] + ph[i]);
    /* no turbulence on the ground (the profile starts calm) */
    return v + turb * fmin(1.0, h / 3000.0);
}

static cJSON *vehicle(int flexible)
{
    cJSON *v = cJSON_CreateObject();
    num(v, "length", 180);
    num(v, "diameter", 21.4);
    num(v, "nose_length", 30);
    double tt[16];
    for (int i = 0; i < 16; i++) tt[i] = 10.0 * i;
    cJSON_AddItemToObject(v, "table_times", arr(tt, 16));

    static const double seg[][3] = {{0, 10, 22000},  {12, 32, 15000},  {32, 40, 6000},
                                    {40, 68, 20000}, {68, 80, 8000},   {80, 140, 133000},
                                    {140, 165, 22000}, {165, 180, 4000}};
    cJSON *segs = cJSON_AddArrayToObject(v, "segments");
    for (size_t i = 0; i < sizeof seg / sizeof seg[0]; i++) {
        cJSON *s = cJSON_CreateObject();
        num(s, "from", seg[i][0]);
        num(s, "to", seg[i][1]);
        num(s, "mass", seg[i][2] / G0);
        cJSON_AddItemToArray(segs, s);
    }
    cJSON *pts = cJSON_AddArrayToObject(v, "point_masses");
    cJSON *eng = cJSON_CreateObject();
    num(eng, "station", 6);
    num(eng, "mass", 16000 / G0);
    num(eng, "inertia", 2984);
    cJSON_AddItemToArray(pts, eng);

    /* tanks: R = 10.7 ft; RP-1 50.5 lb/ft^3, LOX 71.2 lb/ft^3; mixture ratio 2.25 */
    cJSON *tanks = cJSON_AddArrayToObject(v, "tanks");
    const char *names[2] = {"fuel", "lox"};
    double bottom[2] = {13, 41}, dens[2] = {50.5, 71.2}, mass[2] = {270000, 608000};
    double frac[2] = {1 / 3.25, 2.25 / 3.25};
    for (int i = 0; i < 2; i++) {
        cJSON *k = cJSON_CreateObject();
        cJSON_AddStringToObject(k, "name", names[i]);
        num(k, "bottom", bottom[i]);
        num(k, "radius", 10.7);
        num(k, "density", dens[i] / G0);
        num(k, "propellant_mass", mass[i] / G0);
        num(k, "flow_fraction", frac[i]);
        cJSON_AddBoolToObject(k, "slosh", flexible);
        num(k, "slosh_damping", 0.05);
        cJSON_AddItemToArray(tanks, k);
    }

    cJSON *st = cJSON_AddObjectToObject(v, "structure");
    static const double eis[] = {0, 78.5, 81.5, 180}, eiv[] = {3.351e10, 3.351e10, 1.843e10, 1.843e10};
    cJSON_AddItemToObject(st, "stiffness", table("station", eis, "EI", eiv, 4));
    num(st, "elements", 90);
    num(st, "modes", flexible ? 3 : 0);
    num(st, "damping", 0.01);

    cJSON *p = cJSON_AddObjectToObject(v, "propulsion");
    /* T_SL = 1.25 W0 = 1,405,000 lbf; vacuum = T_SL + p_SL A_e */
    double tvac = 1405000 + 2116.22 * 96.8;
    static const double tt2[] = {0, 150};
    double tv[2] = {tvac, tvac};
    cJSON_AddItemToObject(p, "thrust", table("time", tt2, "value", tv, 2));
    num(p, "nozzle_exit_area", 96.8);
    num(p, "mass_flow", 5854 / G0);
    num(p, "burnout_time", 150);
    num(p, "gimbal_station", 10);
    num(p, "gimbaled_fraction", 1);
    num(p, "engine_mass", 16000 / G0);
    num(p, "engine_cg_offset", 4);
    num(p, "engine_inertia", 2984);

    cJSON *a = cJSON_AddObjectToObject(v, "aerodynamics");
    static const double cm[] = {0, 0.6, 0.8, 0.9, 1.0, 1.1, 1.2, 1.5, 2.0, 3.0, 5.0};
    static const double ca[] = {0.30, 0.30, 0.36, 0.46, 0.62, 0.74, 0.78, 0.72, 0.60, 0.46, 0.36};
    cJSON_AddItemToObject(a, "axial", table("mach", cm, "ca", ca, 11));
    cJSON *nrm = cJSON_AddArrayToObject(a, "normal");
    cJSON *nose = cJSON_CreateObject();
    cJSON_AddStringToObject(nose, "kind", "nose");
    num(nose, "tip", 180);
    num(nose, "length", 30);
    num(nose, "cn_alpha", 2.0);
    cJSON_AddItemToArray(nrm, nose);
    cJSON *aft = cJSON_CreateObject();
    cJSON_AddStringToObject(aft, "kind", "afterbody");
    num(aft, "start", 150);
    num(aft, "decay_length", 20);
    static const double am[] = {0, 0.8, 1.2, 2.0, 3.0}, av[] = {0.5, 0.5, 1.2, 0.8, 0.6};
    cJSON_AddItemToObject(aft, "cn_alpha", table("mach", am, "value", av, 5));
    cJSON_AddItemToArray(nrm, aft);
    cJSON *fin = cJSON_CreateObject();
    cJSON_AddStringToObject(fin, "kind", "band");
    num(fin, "from", 0);
    num(fin, "to", 12);
    num(fin, "cn_alpha", 2.5);
    cJSON_AddItemToArray(nrm, fin);
    return v;
}

static cJSON *control(void)
{
    cJSON *c = cJSON_CreateObject();
    cJSON_AddBoolToObject(c, "enabled", 1);
    num(c, "gain_attitude", 1.5);
    num(c, "gain_rate", 0.5);
    num(c, "gain_integral", 0.15);
    cJSON *f = cJSON_AddObjectToObject(c, "filter");
    num(f, "frequency", 1.7);
    num(f, "damping", 0.6);
    cJSON *a = cJSON_AddObjectToObject(c, "actuator");
    num(a, "tau", 0.05);
    num(a, "omega", 50);
    num(a, "damping", 0.6);
    num(c, "delta_max", 8);
    num(c, "delta_rate_max", 0);
    num(c, "attitude_sensor_station", 140);
    num(c, "rate_sensor_station", 140);
    cJSON_AddBoolToObject(c, "command_rate_feedforward", 0);
    return c;
}

char *api_example_spec(const char *name)
{
    int flexible;
    if (!name || !strcmp(name, "paper")) flexible = 1;
    else if (!strcmp(name, "rigid")) flexible = 0;
    else return NULL;

    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "name", flexible ? "paper representative vehicle"
                                                   : "paper representative vehicle, rigid body");
    cJSON_AddStringToObject(root, "units", "US");
    cJSON_AddItemToObject(root, "vehicle", vehicle(flexible));
    cJSON_AddItemToObject(root, "control", control());
    cJSON *tr = cJSON_AddObjectToObject(root, "trajectory");
    num(tr, "launch_altitude", 0);
    num(tr, "vertical_rise", 15);
    cJSON *pp = cJSON_AddObjectToObject(tr, "pitch_program");
    cJSON_AddStringToObject(pp, "kind", "zero_lift");
    num(pp, "kick_angle", 3.5);
    num(pp, "kick_duration", 10);

    /* wind: every 50 ft from 0 to 80,000 ft (1,601 levels) */
    enum { NW = 1601 };
    double *hh = malloc(NW * sizeof *hh), *vv = malloc(NW * sizeof *vv);
    if (!hh || !vv) {
        free(hh);
        free(vv);
        cJSON_Delete(root);
        return NULL;
    }
    for (int i = 0; i < NW; i++) {
        hh[i] = 50.0 * i;
        /* round to 0.01 ft/s as a measured record would be */
        vv[i] = round(example_wind(hh[i]) * 100) / 100;
    }
    cJSON *w = cJSON_AddObjectToObject(root, "wind");
    cJSON_AddItemToObject(w, "altitude", arr(hh, NW));
    cJSON_AddItemToObject(w, "headwind", arr(vv, NW));
    free(hh);
    free(vv);

    cJSON *in = cJSON_AddObjectToObject(root, "integration");
    cJSON_AddStringToObject(in, "method", "rk4-richardson");
    num(in, "rtol", 1e-6);
    num(in, "atol", 1e-8);
    num(in, "dt_initial", 1e-3);
    num(in, "dt_min", 1e-9);
    num(in, "dt_max", 0.05);
    num(in, "t_final", 100);
    num(in, "output_interval", 0.1);
    cJSON *out = cJSON_AddObjectToObject(root, "outputs");
    double stn[2] = {27, 60}; /* 0.15 L and L/3 from the aft end */
    cJSON_AddItemToObject(out, "stations", arr(stn, 2));
    cJSON_AddBoolToObject(out, "envelope", 1);

    char *txt = cJSON_Print(root);
    cJSON_Delete(root);
    return txt;
}
