/* Engine internals shared between model building, equations of motion, loads and the flight
 * driver.  Not part of the public API. */
#ifndef FA_INTERNAL_H
#define FA_INTERNAL_H

#include "flexascent.h"

/* Accelerations solved for in the baseline equations: Vy', theta'', q''[n], zeta''[m]. */
#define ENG_MAX_ACC (2 + FA_MAX_MODES + FA_MAX_SLOSH)
/* A bound on one time-table row's length (eng_row_layout.len, 3 + 7 n + 4 m + 2 m n). */
#define ENG_ROW_MAX (4 + 16 * FA_MAX_MODES + 4 * FA_MAX_SLOSH * (FA_MAX_MODES + 2))

/* Offsets into one time-table row (all time-dependent scalars, linearly interpolated). */
typedef struct {
    size_t ms0, ms1, ms2;                /* structure mass and its moments about station 0
                                            (linear in the element masses, so interpolating
                                            them keeps totals consistent with the loads) */
    size_t omega, zeta, gmass;           /* [n] */
    size_t phi_g, dphi_g, dphi_att, dphi_rate; /* [n] */
    size_t sl_mass, sl_x, sl_k, sl_zeta; /* [m]: sl_k = omega^2 / a_x (tank) or omega^2 */
    size_t sl_phi, sl_dphi;              /* [m * n]: phi_i(x_k) at [k * n + i] */
    size_t len;
} eng_row_layout;

/* Offsets into one aero record (per table time and Mach grid point). */
typedef struct {
    size_t a0, a1, a2, b, bx, c, cx, d, e; /* b, bx, c, cx: [n]; d, e: [n*n] (i*n + j) */
    size_t len;
} eng_aero_layout;

typedef struct {
    const fa_spec *spec;
    const fa_alloc *alloc;
    fa_units units;
    double g0;

    size_t n_modes, n_slosh;
    fa_layout lay;             /* one or two planes (fa_spec_flies_yaw) */
    fa_autopilot ap[FA_PLANES]; /* each plane's autopilot as flown (fa_spec_autopilot) */

    /* mesh: nodes x[0..nn-1], elements between consecutive nodes */
    size_t nn, ne;
    double *x;            /* [nn] */

    /* time tables */
    size_t nt;
    const double *tt;     /* [nt] table times (borrowed from the spec) */
    eng_row_layout rl;
    double *rows;         /* [nt * rl.len] */
    double *elem_mass;    /* [nt * ne] structure mass per length */
    double *modes;        /* [nt * n * 2 nn]: nodal (w, slope) of mode i at time j */
    int *slosh_scaled;    /* [m]: 1 = tank (omega^2 = kappa a_x), 0 = given frequency */
    char (*slosh_names)[32];

    /* aerodynamics: Mach grid and per-element hat-function coefficients */
    size_t nm;
    double *mach;         /* [nm] */
    double *aero_elem;    /* [nm * ne * 2]: int_e c N_a, int_e c N_b (per rad) */
    eng_aero_layout al;
    double *aero;         /* [(nt * nm) * al.len] */

    /* point masses (fixed in time) */
    size_t np;
    const fa_point_mass *pts;

    /* engine */
    double ig;            /* I_E + m_E l_E^2 */

    /* pitch reference (zero-lift) */
    size_t n_ref;
    double *ref_t, *ref_gamma;

    int view;             /* nonzero: a flight's view of a prepared vehicle's model (every
                             array above borrowed from it; eng_model_free frees nothing) */
} eng_model;

/* Build every table from the spec (mass distribution, slosh, modes, aero). */
int eng_model_build(eng_model *m, const fa_spec *s, const fa_alloc *a, fa_error *err);
/* The same, stopping with FA_CANCELLED between two table times once *cancel (may be NULL) is
 * nonzero (then m must still be freed). */
int eng_model_build_cancellable(eng_model *m, const fa_spec *s, const fa_alloc *a,
                                const atomic_int *cancel, fa_error *err);
/* m is freed (or, for a view, forgotten) and zeroed; accepts NULL. */
void eng_model_free(eng_model *m);
/* A flight's view of the built model base for the spec s (base's spec but for the winds):
 * base's arrays borrowed read-only (they outlive the view), s and a as the flight's own, the
 * layout of the planes s flies.  Free with eng_model_free (which then frees nothing). */
void eng_model_view(eng_model *view, const eng_model *base, const fa_spec *s,
                    const fa_alloc *a);

/* A prepared vehicle (fa_vehicle_create): the spec as given (arrays borrowed, ref_area's
 * default filled) and its model, built once; read-only after creation. */
struct fa_vehicle {
    const fa_alloc *alloc;
    fa_spec spec;
    eng_model m;
};

/* Beam modes at one table time: fills modes_out [n * 2 nn] (w, slope per node),
 * omega2 [n], gmass [n].  prev (may be NULL) is the previous time's modes for tracking. */
int eng_beam_modes(const eng_model *m, const double *elem_mass, const double *ei_elem,
                   size_t n_modes, const double *prev, double *modes_out, double *omega2,
                   double *gmass, fa_error *err);

/* Hermite cubic shape functions of a beam element of length l at s in [0, l]: N1..N4 for
 * (w_a, slope_a, w_b, slope_b) and their derivatives. */
void eng_hermite(double s, double l, double N[4], double dN[4]);
/* Hermite interpolation of a nodal (w, slope) field at station xq: value and slope. */
void eng_field_eval(const eng_model *m, const double *field, double xq, double *w, double *dw);
/* Element index containing xq. */
size_t eng_mesh_element(const eng_model *m, double xq);
/* Mesh nodes m->x [m->nn] (malloc'd through m->alloc), m->ne elements; FA_OK or FA_ENOMEM. */
int eng_mesh_build(eng_model *m, const fa_spec *s);

/* Totals including the slosh masses at their interpolated stations: mass, c.g. station and
 * pitch inertia about the c.g. */
static inline void eng_row_totals(const eng_model *m, const double *row, double *M, double *xcg,
                                  double *inertia)
{
    double a = row[m->rl.ms0], b = row[m->rl.ms1], c = row[m->rl.ms2];
    for (size_t k = 0; k < m->n_slosh; k++) {
        double mk = row[m->rl.sl_mass + k], xk = row[m->rl.sl_x + k];
        a += mk;
        b += mk * xk;
        c += mk * xk * xk;
    }
    *M = a;
    *xcg = b / a;
    if (inertia) *inertia = c - b * b / a;
}

/* Diagnostics of one plane in one evaluation of the equations of motion. */
typedef struct {
    double wind;                  /* the wind component driving the plane: headwind (pitch),
                                     crosswind (yaw) */
    double alpha_r;               /* air-relative rigid-body angle: alpha or beta */
    double alpha;                 /* inertial rigid-body angle (theta - gamma in pitch) */
    double cmd, cmd_rate;         /* attitude command (0 in yaw) */
    double fy, mcg, normal;
    double fy_thrust, fy_engine;  /* side forces at the gimbal */
    double delta_c;
    double acc[ENG_MAX_ACC];       /* solved [Vy', theta'', q''[n], zeta''[m]] of the plane */
    double ny;                    /* Vy' + thetadot Vx + g cos theta (yaw: no gravity) */
    double slosh_force[FA_MAX_SLOSH], slosh_couple[FA_MAX_SLOSH];
} eng_aux_plane;

/* Diagnostics of one evaluation of the equations of motion. */
typedef struct {
    double mass, xcg, inertia;
    double rho, sound, pressure, vmw, q, mach;
    double gamma, velocity;
    double thrust, tc, fx, fx_thrust, ax, axial;
    double row[ENG_ROW_MAX];
    double tw;                    /* time used for tables (t, or 0 when frozen) */
    size_t n_planes;
    eng_aux_plane p[FA_PLANES];
} eng_aux;

/* The baseline mass matrix (MODEL.md §6.3) of one table time, factored by eng_mass_factor:
 * the rigid block of the vehicle without its slosh masses by its LDL^T (1/R00, R01/R00 and
 * the inverse of the second pivot), the generalized masses' and slosh masses' inverses (0:
 * a drained tank) and each slosh mass's station relative to the c.g. */
typedef struct {
    double r_inv, r_l, r_dinv;
    double gm_inv[FA_MAX_MODES];
    double sl_inv[FA_MAX_SLOSH], sl_xi[FA_MAX_SLOSH];
} eng_mass_factored;

/* The baseline mass matrix at a row with its totals (mass M, c.g. xcg, pitch inertia) into A
 * ((2+n+m)^2, row-major, rows and columns [Vy, theta, q[n], zeta[m]]), as MODEL.md §6.3
 * tabulates it. */
void eng_mass_matrix(const eng_model *m, const double *row, double M, double xcg,
                     double inertia, double *A);
/* Its factor: 0, or -1 when the matrix is not positive definite. */
int eng_mass_factor(const eng_model *m, const double *row, double M, double xcg,
                    double inertia, eng_mass_factored *f);
/* Solve in place: a = [f_Y, f_theta, f_q[n], f_zeta[m]] becomes the accelerations. */
void eng_mass_solve(const eng_model *m, const double *row, const eng_mass_factored *f,
                    double *a);

/* The equations' tables at one table time: the interpolated row, the mass totals and (the
 * baseline equations) the factored mass matrix, which depends only on the table time; and
 * the schedules of time (attitude command, gains). */
typedef struct {
    int valid;
    double tw;
    double row[ENG_ROW_MAX];
    eng_mass_factored fac;
    double mass, xcg, inertia;
    /* the time schedules, kept with the table time they were evaluated at (t = tw unless the
       tables are frozen) */
    int t_valid;
    double t, thc, thc_rate;     /* attitude command and its rate */
    double gain[FA_PLANES][3];   /* each plane's K_A, K_R, K_I */
} eng_eom_tables;

/* Table times cached per flight.  The RK stages revisit times: an RK4-Richardson attempt
 * evaluates at t + h/2 (x2), t + h, t + h/4 (x2), t + h/2 (x2), t + 3h/4 (x2), t + h (x2), so
 * four entries (first in, first out) compute the tables 4 times in 11 evaluations where one
 * entry computed them 6 times; dopri5's stages are at distinct times (one entry is enough
 * there, more cost nothing but a comparison). */
#define ENG_EOM_CACHE 4

/* Workspace of one flight's equations of motion: bracket hints of its tables and the table
 * times cached (each entry computed exactly as it would be afresh, so the cache changes no
 * result). */
typedef struct {
    const eng_model *m;
    size_t hint_t, hint_mach, hint_wind, hint_cross, hint_thrust, hint_pitch;
    size_t hint_axial, hint_nominal_mach, hint_gain[FA_PLANES][3];
    eng_eom_tables cache[ENG_EOM_CACHE];
    unsigned cache_next;         /* the entry replaced next */
    eng_eom_tables *cur;         /* the entry of the evaluation in progress */
} eng_eom;

/* The flight's RHS (fa_rhs_fn signature with params = eng_eom*). */
int eng_eom_rhs(double t, const double *y, double *dydt, void *params);
/* Same, filling diagnostics. */
int eng_eom_eval(eng_eom *w, double t, const double *y, double *dydt, eng_aux *aux);

/* Thrust and mass flow at time t and pressure p (after burnout: 0). */
double eng_thrust(const fa_spec *s, double t, double pressure, size_t *hint);
/* Propellant consumed from t = 0 to t. */
double eng_propellant_used(const fa_spec *s, double t);
/* Attitude command at t (rad) and its rate. */
double eng_theta_command(const eng_model *m, double t, double *rate, size_t *hint);
/* Compute the zero-lift reference attitude schedule (MODEL.md §12.3). */
int eng_pitch_reference(eng_model *m, fa_error *err);

/* Loads at every node (force summation and mode displacement) from one evaluation. */
typedef struct {
    double *em;      /* [ne] structure mass per length at tw */
    double *modes;   /* [n * 2 nn] mode shapes at tw */
    double *item_f, *item_p, *item_md, *item_mdf; /* [ne] point items per element */
    double *acc_w;     /* [2 nn] acceleration field (w, slope DOFs) */
    double *md_field;  /* [2 nn] mode-displacement field sum_i w_i^2 q_i phi_i */
    double *aero_g;    /* [nn] aerodynamic load per unit coefficient at each node */
} eng_loads_scratch;
int eng_loads_scratch_alloc(const eng_model *m, eng_loads_scratch *ws);
void eng_loads_scratch_free(const eng_model *m, eng_loads_scratch *ws);
/* The structure mass and mode shapes at the evaluation's table time into ws (once per
 * sample, before eng_loads_nodes and eng_loads_axial). */
void eng_loads_prepare(const eng_model *m, const eng_aux *aux, eng_loads_scratch *ws);
/* One plane's bending moment mb, shear sh and mode-displacement moment mb_md (may be NULL)
 * at every node (MODEL.md §8), from the evaluation aux of state y. */
void eng_loads_nodes(const eng_model *m, const double *y, const eng_aux *aux, int plane,
                    eng_loads_scratch *ws, double *mb, double *sh, double *mb_md);
/* Axial force at every node, positive in compression (LOADS.md §2): the inertia of the mass
 * forward of the node at the sensed axial acceleration, the axial aerodynamic force forward
 * of it (spec axial_share), and the thrust at nodes aft of the gimbal (so the gimbal node
 * carries the thrust structure's load, the value just forward of the gimbal).  nx[0] is the
 * aft-end closure residual. */
void eng_loads_axial(const eng_model *m, const eng_aux *aux, const eng_loads_scratch *ws,
                    double *nx);
/* Loads of both planes combined at every node of one sample (assess.c). */
typedef struct {
    double *mres, *sres;    /* [nn] resultant bending moment and shear (hypot of the planes) */
    double *lc, *lt;        /* [nn] line loads, compression and tension side */
    double *ms;             /* [nn] least margin of the node's allowables (NaN: none) */
    double *applied, *allowable; /* [nn] of that margin */
    int *crit, *plane;      /* [nn] its criterion; the plane dominating the resultant */
} eng_node_loads;
int eng_node_loads_alloc(const eng_model *m, eng_node_loads *nl);
void eng_node_loads_free(const eng_model *m, eng_node_loads *nl);
/* Resultants, line loads (ullage pressure of the tanks at time t) and margins from the
 * planes' moments and shears (mby, shy zero when the yaw plane is not flown) and the axial
 * force nx; margins against r's node allowables when the spec gives allowables. */
void eng_node_loads_eval(const eng_model *m, const fa_result *r, double t, const double *mb,
                        const double *sh, const double *mby, const double *shy,
                        const double *nx, eng_node_loads *nl);

/* The controllability quantities of one sample. */
typedef struct {
    double gimbal, gimbal_rate;   /* resultant |delta|, |delta-dot| (rad, rad/s) */
    int gimbal_plane, rate_plane, alpha_plane; /* dominant planes */
    int saturated;                /* the plane whose command sits at its limit, or -1 */
} eng_sample_ctl;

/* Lay the allowables on the nodes (r->allow_*), set every node's and station's margin to
 * "none yet" and the verdict to its start. */
void eng_assess_init(const eng_model *m, fa_result *r);
/* Nonzero when a sample at time t and Mach mach lies in the assessment window. */
int eng_assess_in_window(const fa_spec *s, double t, double mach);
/* Sample k (its histories written): the nodes' least margins and the criteria's peaks. */
void eng_assess_sample(const eng_model *m, fa_result *r, size_t k, const eng_node_loads *nl,
                      const eng_sample_ctl *c);
/* After the flight (r->status set): per-station margins, the controlling station, the
 * violations and the verdict.  FA_OK or FA_ENOMEM. */
int eng_assess_finish(const eng_model *m, fa_result *r, const size_t *station_node);

/* Interpolate the time row at tw into out (rl.len), using hint. */
void eng_model_row(const eng_model *m, double tw, size_t *hint, double *out, size_t *j0,
                  double *wt);
/* Modes at tw interpolated into out [n * 2 nn]. */
void eng_model_modes_at(const eng_model *m, double tw, double *out);
void eng_model_elem_mass_at(const eng_model *m, double tw, double *out);

#endif
