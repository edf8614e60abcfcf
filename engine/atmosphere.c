/* U.S. Standard Atmosphere 1976 (identical to the 1962 standard below 51 km geopotential),
 * -5 km to 86 km geometric altitude.  Model: shared/MODEL.md section 3.1; NOAA-S/T 76-1562.
 *
 * The standard is defined in geopotential altitude H = r0 z / (r0 + z) by seven layers of
 * constant molecular-scale temperature gradient up to 84.852 km'.  In each layer
 *   T_M = T_b + L (H - H_b),
 *   p   = p_b (T_M / T_b)^(-g0 / (R L))      (L != 0)
 *   p   = p_b exp(-g0 (H - H_b) / (R T_b))   (L == 0),
 * with R = R* / M0.  Density and speed of sound use the molecular-scale temperature T_M
 * (rho = p / (R T_M), a = sqrt(gamma R T_M), equations 42 and 50 of the standard); the
 * reported kinetic temperature is T = T_M (M / M0), where M / M0 is 1 below 80 km and
 * Table 8 of the standard from 80 to 86 km geometric.
 *
 * Outside [-5 km, 86 km] the formulas of the boundary layer are continued: layer 0 below
 * (temperature keeps rising), the isothermal layer from 84.852 km' above (86 km geometric is
 * H = 84.85205 km', so it is that layer which holds the boundary) with M / M0 held at its
 * 86 km value.  Values stay finite and positive there (the pressure decays exponentially and
 * only underflows to 0 some 10^4 km up), and FA_REACHED_END is returned as a warning.
 *
 * Cost per call: one division for H, at most seven comparisons for the layer, one pow or exp,
 * one sqrt.  All constants are static const tables; nothing mutable.
 */
#include "flexascent.h"

#include <math.h>

#define R0_M FA_EARTH_RADIUS_M       /* effective Earth radius for geopotential, m */
#define RSTAR 8314.32               /* universal gas constant of the standard, J/(kmol K) */
#define M0 28.9644                  /* sea-level mean molecular weight, kg/kmol */
#define R_AIR (RSTAR / M0)          /* 287.0531 J/(kg K) */
#define GAMMA_AIR 1.4
#define GMR (FA_G0_SI / R_AIR)      /* hydrostatic constant g0/R, K/m' (34.1632 K/km') */

#define Z_MIN_M (-5000.0)           /* validity range of the tables, geometric m */
#define Z_MAX_M 86000.0

#define N_LAYERS 8

typedef struct {
    double h_base;   /* geopotential base altitude, m' */
    double t_base;   /* molecular-scale temperature at the base, K */
    double lapse;    /* dT_M/dH, K/m' */
    double p_base;   /* pressure at the base, Pa */
    double expo;     /* -g0/(R L) for L != 0 (unused when L == 0) */
} layer;

/* Base temperatures are the defining values of the standard (each is the previous one plus
 * L dH, exactly in decimal).  Base pressures are computed from the layer formulas above,
 * chained from 101325 Pa in extended precision and printed to 17 digits, so the pressure is
 * continuous across every boundary to rounding; they agree with the rounded values of
 * Table 4 of the standard (22632.06, 5474.889, 868.0187, 110.9063, 66.93887, 3.956420,
 * 0.3733836 Pa). */
static const layer LAYERS[N_LAYERS] = {
    {0.0, 288.15, -6.5e-3, 101325.0, GMR / 6.5e-3},
    {11000.0, 216.65, 0.0, 22632.06397346293, 0.0},
    {20000.0, 216.65, 1.0e-3, 5474.8886696777796, -GMR / 1.0e-3},
    {32000.0, 228.65, 2.8e-3, 868.01868475522733, -GMR / 2.8e-3},
    {47000.0, 270.65, 0.0, 110.90630555496588, 0.0},
    {51000.0, 270.65, -2.8e-3, 66.938873118687266, GMR / 2.8e-3},
    {71000.0, 214.65, -2.0e-3, 3.9564204280407287, GMR / 2.0e-3},
    {84852.0, 186.946, 0.0, 0.37338358997621578, 0.0},
};

/* Table 8 of the standard: M/M0 at geometric altitudes 80.0, 80.5, ..., 86.0 km; linear in
 * between (the ratio is 1 below 80 km). */
#define MW_Z0 80000.0
#define MW_DZ 500.0
#define MW_N 13
static const double MW_RATIO[MW_N] = {
    1.000000, 0.999996, 0.999989, 0.999971, 0.999941, 0.999909, 0.999870,
    0.999829, 0.999786, 0.999741, 0.999694, 0.999641, 0.999579,
};

/* M/M0 at geometric altitude z (m): O(1) index arithmetic on the uniform 0.5 km grid. */
static double molecular_weight_ratio(double z)
{
    if (z <= MW_Z0) return 1.0;
    double s = (z - MW_Z0) / MW_DZ;
    if (s >= (double)(MW_N - 1)) return MW_RATIO[MW_N - 1];
    size_t i = (size_t)s;
    double f = s - (double)i;
    return MW_RATIO[i] + f * (MW_RATIO[i + 1] - MW_RATIO[i]);
}

int fa_atmosphere(double h, fa_units u, fa_atmos *out)
{
    if (!out) return FA_EINVAL;
    double z = u == FA_UNITS_SI ? h : h * FA_FT; /* geometric altitude, m */
    /* The geopotential conversion is singular at the centre of the Earth and meaningless for
     * a non-finite altitude. */
    if (!isfinite(z) || z <= -R0_M) {
        out->temperature = out->pressure = out->density = out->speed_of_sound = NAN;
        return FA_EINVAL;
    }
    double hgp = R0_M * z / (R0_M + z);

    size_t k = 0;
    while (k + 1 < N_LAYERS && hgp >= LAYERS[k + 1].h_base) k++;
    const layer *b = &LAYERS[k];

    double dh = hgp - b->h_base;
    double tm, p;
    if (b->lapse == 0.0) {
        tm = b->t_base;
        p = b->p_base * exp(-GMR * dh / b->t_base);
    } else {
        tm = b->t_base + b->lapse * dh;
        p = b->p_base * pow(tm / b->t_base, b->expo);
    }
    double rho = p / (R_AIR * tm);
    double a = sqrt(GAMMA_AIR * R_AIR * tm);

    out->temperature = tm * molecular_weight_ratio(z);
    if (u == FA_UNITS_SI) {
        out->pressure = p;
        out->density = rho;
        out->speed_of_sound = a;
    } else {
        out->pressure = p * (FA_FT * FA_FT / FA_LBF);
        out->density = rho * (FA_FT * FA_FT * FA_FT / FA_SLUG);
        out->speed_of_sound = a / FA_FT;
    }
    return (z < Z_MIN_M || z > Z_MAX_M) ? FA_REACHED_END : FA_OK;
}
