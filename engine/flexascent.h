/* flexascent engine: pitch-plane response and bending loads of a flexible launch vehicle
 * ascending through a detailed wind profile.  Physics contract: shared/MODEL.md.
 *
 * Pure library: no I/O, no globals, re-entrant.  Every allocation goes through the allocator
 * hook of fa_alloc (default: malloc/free).  Units are consistent within a spec: US (ft, slug,
 * lbf, s) or SI (m, kg, N, s); angles are radians inside the engine (the JSON layer converts
 * degrees).  Only the atmosphere and g0 depend on the unit system.
 */
#ifndef FLEXASCENT_H
#define FLEXASCENT_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FA_VERSION "0.1.0"

/* ---------------------------------------------------------------------------------------- */
/* Status codes: positive informative, zero ok, negative failure (CVODE convention).        */
/* ---------------------------------------------------------------------------------------- */
#define FA_STATUS_LIST(X)                                                                     \
    X(FA_CANCELLED, 2, "cancelled by the caller")                                              \
    X(FA_REACHED_END, 1, "reached the end time")                                               \
    X(FA_OK, 0, "ok")                                                                          \
    X(FA_ENOMEM, -1, "out of memory")                                                          \
    X(FA_EINVAL, -2, "invalid argument")                                                       \
    X(FA_ESPEC, -3, "invalid specification")                                                   \
    X(FA_ESTEP_MIN, -4, "step size fell below dt_min")                                         \
    X(FA_ENONFINITE, -5, "non-finite state or derivative")                                     \
    X(FA_EMAX_STEPS, -6, "too many steps")                                                     \
    X(FA_EGROUND, -7, "vehicle hit the ground")                                                \
    X(FA_ERHS, -8, "right-hand side failed")                                                   \
    X(FA_ELINALG, -9, "linear algebra failure (matrix not positive definite)")                 \
    X(FA_EEIGEN, -10, "eigen-solver failure")                                                  \
    X(FA_ENOLIFTOFF, -11, "vehicle does not lift off (thrust below weight)")

typedef enum {
#define FA_X_ENUM(name, value, msg) name = value,
    FA_STATUS_LIST(FA_X_ENUM)
#undef FA_X_ENUM
} fa_status;

/* Static message for a status code; never NULL. */
const char *fa_strerror(int status);

/* Caller-owned error detail: which field, which value, which rule.  `path` names the field in
 * the reporting layer's own terms: the engine names fa_spec members ("length", "ode.rtol",
 * "tanks[1]", "thrust"), never the JSON schema (the api maps them to JSON paths:
 * api_spec_path); render names its parameters ("t0", "figure").  Empty: no single field. */
typedef struct {
    int status;
    char path[128];
    char message[384];
} fa_error;

/* A validator's report of one problem: the field as in fa_error.path, and a message stating
 * the rule and the value ("must be in (0, 0.1], got 0.5").  The validators that list every
 * problem (fa_ode_opts_check, fa_spec_check_all) call it once per problem. */
typedef void (*fa_problem_fn)(void *ud, const char *field, const char *message);
/* Format one problem and hand it to fn (NULL: dropped); counts it in *count (may be NULL). */
void fa_problem(fa_problem_fn fn, void *ud, int *count, const char *field, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;
/* An fa_problem_fn keeping the first problem in the fa_error *ud (status FA_ESPEC); the
 * caller sets its status to FA_OK before the check. */
void fa_problem_keep_first(void *ud, const char *field, const char *message);

void fa_error_set(fa_error *err, int status, const char *path, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* ---------------------------------------------------------------------------------------- */
/* Limits: what one flight can hold.  Their one home; the api validates specs against them.  */
/* ---------------------------------------------------------------------------------------- */
#define FA_MAX_MODES 8            /* bending modes */
#define FA_MAX_SLOSH 8            /* slosh masses (sloshing tanks and given slosh masses); also
                                     the number of tanks */
#define FA_MAX_STATIONS 64        /* bending-moment output stations */
#define FA_MAX_SAMPLES 1000000    /* output samples: t_final / output_interval */
#define FA_MAX_AERO 64            /* normal-force components */
#define FA_MIN_ELEMENTS 4         /* beam elements over the length */
#define FA_MAX_ELEMENTS 2000
#define FA_ARRAY_PROBLEMS 10      /* problems listed per array before "N more" */
/* Magnitudes beyond any launch vehicle, which keep every derived number representable (an
 * element's stiffness is EI / l^3; a length of 1e308 merged every station into one node). */
#define FA_MAX_LENGTH 1e4         /* vehicle length, ft or m */
#define FA_MAX_STIFFNESS 1e18     /* bending stiffness EI, lbf ft^2 or N m^2 */
#define FA_MAX_T_FINAL 1e5        /* seconds of flight */

/* ---------------------------------------------------------------------------------------- */
/* Allocator hook (Lua lua_Alloc style).  realloc semantics: ptr NULL = malloc, size 0 = free.*/
/* ---------------------------------------------------------------------------------------- */
typedef void *(*fa_alloc_fn)(void *ud, void *ptr, size_t size);
typedef struct {
    fa_alloc_fn fn;
    void *ud;
} fa_alloc;
/* The default allocator (malloc/realloc/free). */
const fa_alloc *fa_alloc_default(void);
void *fa_malloc(const fa_alloc *a, size_t size);          /* NULL on failure */
void *fa_calloc(const fa_alloc *a, size_t n, size_t size); /* zeroed; NULL on failure */
void *fa_realloc(const fa_alloc *a, void *p, size_t size);
void fa_free(const fa_alloc *a, void *p);                  /* accepts NULL */

/* ---------------------------------------------------------------------------------------- */
/* Units and constants                                                                       */
/* ---------------------------------------------------------------------------------------- */
typedef enum { FA_UNITS_US = 0, FA_UNITS_SI = 1 } fa_units;

#define FA_FT 0.3048            /* m per ft (exact) */
#define FA_SLUG 14.59390293720636 /* kg per slug */
#define FA_LBF 4.4482216152605  /* N per lbf (exact) */
#define FA_G0_SI 9.80665        /* m/s^2 (exact) */
#define FA_G0_US (FA_G0_SI / FA_FT) /* 32.17404855643 ft/s^2 */
#define FA_PI 3.14159265358979323846
#define FA_DEG (FA_PI / 180.0)
/* Effective Earth radius of the US Standard Atmosphere 1976 (NOAA-S/T 76-1562): geopotential
 * altitude, and the inverse-square gravity model. */
#define FA_EARTH_RADIUS_M 6356766.0

double fa_g0(fa_units u);

/* ---------------------------------------------------------------------------------------- */
/* US Standard Atmosphere 1976 (identical to 1962 below 51 km), 0..86 km geometric.          */
/* ---------------------------------------------------------------------------------------- */
typedef struct {
    double temperature;    /* K (both unit systems) */
    double pressure;       /* Pa or lbf/ft^2 */
    double density;        /* kg/m^3 or slug/ft^3 */
    double speed_of_sound; /* m/s or ft/s */
} fa_atmos;

/* Properties at geometric altitude h (m or ft by u).  Below -5 km or above 86 km the last
 * layer's formulas are continued (returns FA_REACHED_END as a warning there, FA_OK inside). */
int fa_atmosphere(double h, fa_units u, fa_atmos *out);

/* ---------------------------------------------------------------------------------------- */
/* 1-D tables: linear interpolation, end values held, cached bracketing (hunt search).       */
/* ---------------------------------------------------------------------------------------- */
typedef struct {
    size_t n;        /* number of points, >= 1 (n == 1: constant) */
    const double *x; /* strictly increasing, borrowed */
    const double *y;
} fa_table;

/* Index i with x[i] <= xq < x[i+1] (clamped to [0, n-2]); *hint is the cached bracket,
 * updated; O(1) for nearby queries, O(log n) otherwise. */
size_t fa_bracket(const double *x, size_t n, double xq, size_t *hint);
/* Linear interpolation with held end values. hint may be NULL. */
double fa_table_eval(const fa_table *t, double xq, size_t *hint);
/* Derivative dy/dx of the piece containing xq (0 outside the table). */
double fa_table_slope(const fa_table *t, double xq, size_t *hint);
/* Integral of the table from x[0] to xq: 0 for xq <= x[0], the last value held past the end. */
double fa_table_integral(const fa_table *t, double xq);

/* ---------------------------------------------------------------------------------------- */
/* ODE integration (GSL gsl_odeiv2 style)                                                    */
/* ---------------------------------------------------------------------------------------- */

/* RHS: dydt = f(t, y).  Returns 0 ok, > 0 recoverable (retry with a smaller step),
 * < 0 abort (the value is returned by the evolve functions as the status). */
typedef int (*fa_rhs_fn)(double t, const double *y, double *dydt, void *params);

typedef struct {
    fa_rhs_fn rhs;
    size_t dim;
    void *params;
} fa_ode_system;

typedef struct fa_stepper_type fa_stepper_type;
extern const fa_stepper_type *const fa_stepper_rk4_richardson; /* the paper's method */
extern const fa_stepper_type *const fa_stepper_dopri5;         /* Dormand-Prince 5(4) */
extern const fa_stepper_type *const fa_stepper_rk4;            /* plain RK4, fixed step */

/* The steppers in order (the first is the default), i = 0, 1, ...; NULL past the last. */
const fa_stepper_type *fa_stepper_at(size_t i);
/* NULL for an unknown name. Names: "rk4-richardson", "dopri5", "rk4". */
const fa_stepper_type *fa_stepper_lookup(const char *name);
const char *fa_stepper_name(const fa_stepper_type *t);
int fa_stepper_order(const fa_stepper_type *t); /* order of the accepted solution */

typedef struct {
    double rtol;       /* relative tolerance, > 0 */
    double atol;       /* absolute tolerance, > 0 (scaled per component by atol_scale) */
    const double *atol_scale; /* optional per-component multipliers of atol (borrowed), or NULL */
    double dt_initial; /* first step */
    double dt_min;     /* a step below this fails with FA_ESTEP_MIN */
    double dt_max;     /* upper bound of the step */
    unsigned long max_steps; /* 0 = unlimited */
    int fixed_step;    /* nonzero: never adapt, always dt_initial (still lands on stops) */
    size_t rms_split;  /* dopri5's RMS error norm: 0 = one RMS over every component; k > 0 =
                          the RMS over [0, k) and over [k, dim) taken apart, the larger one
                          controls the step (a block that stays exactly zero then leaves the
                          norm of the other as it was; the max-norm steppers ignore it) */
} fa_ode_opts;

/* Defaults (fa_ode_opts_init) and the bound on rtol: above 10 % the error estimates of these
 * explicit methods no longer mean anything (the asymptotic error expansion they rely on
 * fails). */
#define FA_ODE_RTOL_DEFAULT 1e-6
#define FA_ODE_ATOL_DEFAULT 1e-8
#define FA_ODE_DT_INITIAL_DEFAULT 1e-3
#define FA_ODE_DT_MIN_DEFAULT 1e-9
#define FA_ODE_DT_MAX_DEFAULT 1.0
#define FA_ODE_RTOL_MAX 0.1

/* Fill o with the defaults above (no atol_scale, max_steps unlimited, adaptive). */
void fa_ode_opts_init(fa_ode_opts *o);
/* Every problem of o's ranges and cross-field rules (rtol in (0, FA_ODE_RTOL_MAX], atol and
 * the steps finite and > 0, dt_min <= dt_max, dt_min <= dt_initial), each through fn (may be
 * NULL) with the fa_ode_opts member as field.  Returns FA_OK, FA_ESPEC (a problem) or
 * FA_EINVAL (o NULL). */
int fa_ode_opts_check(const fa_ode_opts *o, fa_problem_fn fn, void *ud);
/* The same rules; the first problem into err (may be NULL).  FA_OK, FA_ESPEC or FA_EINVAL. */
int fa_ode_opts_validate(const fa_ode_opts *o, fa_error *err);

typedef struct {
    unsigned long steps;          /* accepted */
    unsigned long rejected_steps;
    unsigned long rhs_evaluations;
    double last_dt;
    double min_dt_used;
    double max_dt_used;
} fa_ode_stats;

typedef struct fa_evolve fa_evolve;

/* Create an evolve object owning the work vectors for `type` on systems of dimension dim. */
int fa_evolve_create(const fa_alloc *a, const fa_stepper_type *type, size_t dim,
                     const fa_ode_opts *opts, fa_evolve **out);
void fa_evolve_free(fa_evolve **pp);
void fa_evolve_reset(fa_evolve *e); /* forget step-size history and counters */

/* Advance (t, y) toward t1 by one accepted step, never passing t1 and landing on it exactly
 * when reached (the last step is shortened).  On failure t and y stay at the last accepted
 * point and the status is returned: FA_ESTEP_MIN, FA_ENONFINITE, FA_EMAX_STEPS, or the RHS's
 * negative code.  Returns FA_OK after a step. */
int fa_evolve_step(fa_evolve *e, const fa_ode_system *sys, double *t, double t1, double *y);

/* Integrate from *t to t1 exactly (many steps).  cancel (may be NULL) is checked every step;
 * when it becomes nonzero the function returns FA_CANCELLED at the last accepted point. */
int fa_evolve_apply(fa_evolve *e, const fa_ode_system *sys, double *t, double t1, double *y,
                    const atomic_int *cancel);

/* Dense output inside the last accepted step [t_prev, t]: fills y_out at tq.  Supported by
 * dopri5 (4th-order continuous extension) and by the RK4 family (cubic Hermite).
 * Returns FA_EINVAL if tq is outside the last step or no step was taken. */
int fa_evolve_dense(const fa_evolve *e, double tq, double *y_out);

const fa_ode_stats *fa_evolve_stats(const fa_evolve *e);
double fa_evolve_next_dt(const fa_evolve *e);

/* The derivative f(t, y) at the current point as the integrator holds it (the RHS value the
 * next step starts from), or NULL before the first step. */
const double *fa_evolve_deriv(const fa_evolve *e);

/* ---------------------------------------------------------------------------------------- */
/* Job specification (plain data; the api layer fills it from JSON and owns the arrays).     */
/* ---------------------------------------------------------------------------------------- */

/* A scalar that may vary with time (or Mach): n == 1 means constant. */
typedef fa_table fa_sched;

typedef struct {
    double x0, x1;   /* station range (from the aft end), x0 < x1 */
    double mass;     /* total mass of the segment, spread uniformly */
} fa_mass_segment;

typedef struct {
    double x;        /* station */
    double mass;
    double inertia;  /* pitch moment of inertia about its own c.g. */
} fa_point_mass;

typedef struct {
    char name[32];
    double x_bottom;      /* station of the flat tank bottom */
    double radius;        /* tank radius */
    double density;       /* liquid density (mass per volume) */
    double mass0;         /* propellant mass at t = 0 */
    double flow_fraction; /* share of the engine mass flow drawn from this tank, 0..1 */
    double slosh_damping; /* damping ratio of the first slosh mode */
    int slosh;            /* nonzero: the first antisymmetric slosh mode is a DOF */
    double top;           /* station of the tank's top (0 = the top of the liquid at t = 0) */
    fa_sched ullage_pressure; /* vs time (n == 0: none): relieves the line loads over the
                                 tank's length (LOADS.md §3) */
} fa_tank;

/* Given slosh masses (instead of tank-derived ones): tables in time. */
typedef struct {
    char name[32];
    fa_table mass, station, frequency_hz, damping;
} fa_slosh_given;

typedef enum {
    FA_AERO_NOSE_LINEAR = 0,  /* linear build-up from the tip over length `length` */
    FA_AERO_EXP_DECAY = 1,    /* (CN/lambda) exp(-(x_start - x)/lambda) for x < x_start */
    FA_AERO_UNIFORM = 2       /* CN spread uniformly over [x0, x1] */
} fa_aero_kind;

typedef struct {
    fa_aero_kind kind;
    double x0, x1;          /* NOSE_LINEAR: x1 = tip, x0 = shoulder; EXP: x1 = start (x0 unused);
                               UNIFORM: range */
    double decay_length;    /* EXP_DECAY only */
    fa_table cn_alpha;      /* normal-force slope of this component (per rad) vs Mach */
} fa_aero_component;

/* Given bending modes (instead of computed): at nt times, shapes on ns stations. */
typedef struct {
    size_t n_modes, n_times, n_stations;
    const double *times;     /* [nt] */
    const double *stations;  /* [ns] */
    const double *frequency_hz;      /* [nt * n_modes] (time-major) */
    const double *damping;           /* [nt * n_modes] */
    const double *generalized_mass;  /* [nt * n_modes] */
    const double *shape;             /* [(nt * n_modes) * ns] */
    const double *slope;             /* [(nt * n_modes) * ns] */
} fa_modes_given;

/* The two planes of flight (LOADS.md §1): the trajectory (pitch) plane and the out-of-plane
 * (yaw) plane.  The yaw plane's lateral axis points to the left of the flight direction, so a
 * crosswind blowing from the right (WINDS.md §1: W sin(dir - A) > 0) drives it exactly as a
 * headwind drives the pitch plane near the vertical: sideslip beta > 0, psi the rotation of
 * the nose toward that axis. */
typedef enum { FA_PLANE_PITCH = 0, FA_PLANE_YAW = 1, FA_PLANES = 2 } fa_plane;
/* "pitch", "yaw"; "" for anything else. */
const char *fa_plane_name(int plane);

/* One plane's autopilot and actuator (MODEL.md §7.2-7.3). */
typedef struct {
    fa_sched gain_a;           /* K_A (rad/rad) vs time */
    fa_sched gain_r;           /* K_R (s) */
    fa_sched gain_i;           /* K_I (1/s); n == 0: none */
    double filter_num[3];      /* n0, n1, n2 */
    double filter_den[2];      /* d0, d1 */
    double actuator_tau, actuator_omega, actuator_zeta;
    double delta_max;          /* command limit (rad), > 0 */
    double delta_rate_max;     /* rate limit (rad/s), 0 = none */
} fa_autopilot;

/* Shares of the axial aerodynamic force (LOADS.md §2): on the nose (spread uniformly over the
 * nose cone), along the body aft of the nose (uniformly), and on the base (at x = 0). */
enum { FA_AXIAL_NOSE = 0, FA_AXIAL_BODY = 1, FA_AXIAL_BASE = 2, FA_AXIAL_PARTS = 3 };

/* Allowables (LOADS.md §3-5).  Station ranges [x0, x1] from the aft end; values in the spec's
 * units (line loads force per length, moments force times length).  A value 0 = not given. */
typedef struct {
    double x0, x1;
    double compression, tension; /* line-load allowables; 0 = none of that kind */
} fa_line_allowable;
typedef struct {
    double x0, x1, value;        /* bending-moment allowable (resultant) */
} fa_moment_allowable;
typedef enum { FA_WINDOW_FLIGHT = 0, FA_WINDOW_TIME = 1, FA_WINDOW_MACH = 2 } fa_window_kind;
typedef struct {
    int given;                   /* nonzero: assess the flight (the verdict) */
    double factor_of_safety;     /* on the structural allowables; > 0 */
    size_t n_line;     const fa_line_allowable *line;
    size_t n_moment;   const fa_moment_allowable *moment;
    double gimbal;               /* rad: resultant gimbal deflection limit; 0 = delta_max */
    double gimbal_rate;          /* rad/s: resultant actuator rate limit; 0 = the actuator's
                                    rate limit when it has one, else none */
    double q_alpha;              /* F/L2 * deg: limit of q times the total angle of attack;
                                    0 = none */
    fa_window_kind window;       /* assessment window: the whole flight, or [lo, hi] in time
                                    (s) or Mach, both ends included */
    double window_lo, window_hi;
    int wind_cover_flight;       /* nonzero: the wind tables must cover the whole flight (a
                                    measured profile with wind.above_top "refuse"): the first
                                    sample above their top, anywhere in the flight, is a
                                    wind_table violation, and the flight is assessed (a
                                    verdict) even when given is 0 */
} fa_allowables;
#define FA_DEFAULT_FACTOR_OF_SAFETY 1.4 /* ultimate on limit loads (LOADS.md §3, a choice) */

typedef enum { FA_PITCH_TABLE = 0, FA_PITCH_ZERO_LIFT = 1 } fa_pitch_kind;
typedef enum { FA_EQ_BASELINE = 0, FA_EQ_FULL = 1 } fa_equations;

typedef struct {
    fa_units units;

    /* geometry */
    double length, diameter, ref_area; /* ref_area 0 = pi d^2 / 4 */
    double nose_length;                /* cone length (for drawing and the default aero) */

    /* mass model (structure and fixed items; tanks add liquid) */
    size_t n_segments;   const fa_mass_segment *segments;
    size_t n_points;     const fa_point_mass *points;
    size_t n_tanks;      const fa_tank *tanks;
    size_t n_slosh_given; const fa_slosh_given *slosh_given;
    size_t n_table_times; const double *table_times; /* times at which mass/modes are tabulated */

    /* structure */
    fa_table stiffness;        /* EI vs station (linear between points) */
    size_t n_elements;         /* beam elements over the length */
    size_t n_modes;            /* bending modes used (0 = rigid) */
    double modal_damping;      /* structural damping ratio of computed modes */
    const fa_modes_given *modes_given; /* non-NULL: use these instead of the beam */

    /* propulsion */
    fa_table thrust;           /* vs time: vacuum thrust if nozzle_exit_area > 0, else actual */
    double nozzle_exit_area;   /* altitude compensation T = T_vac - p A_e when > 0 */
    fa_table mass_flow;        /* total propellant mass flow vs time (mass per s) */
    double burnout_time;       /* thrust and flow end here (0 = end of the thrust table) */
    double gimbal_station;     /* x_g */
    double gimbaled_fraction;  /* T_c / T */
    double engine_mass;        /* gimbaled mass m_E (part of the point masses at delta = 0) */
    double engine_cg_offset;   /* l_E: engine c.g. aft of the gimbal */
    double engine_inertia;     /* I_E about its own c.g. */

    /* aerodynamics */
    size_t n_aero;  const fa_aero_component *aero;
    fa_table axial_coeff;      /* C_A vs Mach */
    double axial_share[FA_AXIAL_PARTS]; /* where the axial force acts (FA_AXIAL_*), sum 1 */

    /* control */
    fa_sched gain_a;           /* K_A (rad/rad) vs time */
    fa_sched gain_r;           /* K_R (s) */
    fa_sched gain_i;           /* K_I (1/s) */
    double filter_num[3];      /* n0, n1, n2 */
    double filter_den[2];      /* d0, d1 */
    double actuator_tau, actuator_omega, actuator_zeta;
    double delta_max;          /* command limit (rad), > 0 */
    double delta_rate_max;     /* rate limit (rad/s), 0 = none */
    double sensor_attitude_station, sensor_rate_station;
    int command_rate_feedforward;
    int control_on;            /* 0 = open loop (delta_c = 0) */
    /* the yaw plane's autopilot and actuator: the pitch plane's (the fields above) unless
       yaw_control_given (fa_spec_autopilot); same sensors, attitude command 0 */
    int yaw_control_given;
    fa_autopilot yaw_control;

    /* trajectory */
    double launch_altitude;
    double vertical_rise_time;
    fa_pitch_kind pitch_kind;
    fa_table pitch_table;      /* theta command vs time (rad), when PITCH_TABLE */
    double kick_angle;         /* zero-lift: flight-path turn during the kick (rad) */
    double kick_duration;      /* zero-lift: kick from vertical_rise_time over this duration */

    /* wind: in-plane headwind component vs altitude */
    fa_table wind;
    /* out-of-plane (crosswind) component vs altitude, positive blowing from the right of the
       flight direction toward its left (WINDS.md §1: W sin(dir - A)); n == 0: none.  The yaw
       plane is flown when it is given (unless pitch_only) */
    fa_table crosswind;

    /* model switches */
    fa_equations equations;
    int aero_pitch_damping;    /* theta-dot xi / V term */
    int thrust_follower;       /* T u'_g terms */
    int tail_wags_dog;         /* engine inertia terms */
    int slosh_couple;          /* C_k = a_x m_k zeta_k */
    int gravity_on;
    int aero_on;
    int thrust_on;
    int gravity_inverse_square; /* g(h) = g0 (r0/(r0+h))^2 */
    int nominal_mach;          /* paper mode: aero coefficients from a nominal Mach-time table */
    fa_table nominal_mach_table;
    int frozen;                /* freeze mass/modal/atmosphere tables at t = 0 (tests) */
    int pitch_only;            /* fly the pitch plane alone even with a crosswind */

    /* initial conditions beyond the pad (tests): optional, length = state dim or NULL */
    const double *initial_state;
    size_t initial_state_len;

    /* integration */
    const char *method;        /* stepper name */
    fa_ode_opts ode;
    double t_final;
    double output_interval;

    /* outputs */
    size_t n_stations; const double *stations; /* bending-moment stations */
    int envelope;              /* compute the max/min envelope along the vehicle */
    int compare_rigid;         /* also fly the same flight rigid (no modes, no slosh) and report
                                  its station peaks beside the flexible ones */

    /* assessment: allowables, margins, verdict (given == 0: none) */
    fa_allowables allowables;
} fa_spec;

/* Fill every field with the engine's defaults (no vehicle: arrays empty). */
void fa_spec_init(fa_spec *s);
/* The autopilot of a plane (FA_PLANE_*) as flown: the pitch plane's from the control fields,
 * the yaw plane's from yaw_control when given, else the pitch plane's. */
void fa_spec_autopilot(const fa_spec *s, int plane, fa_autopilot *out);
/* Nonzero when the flight flies the yaw plane: a crosswind is given, or an initial state of
 * both planes' length (fa_layout_init_planes), and not pitch_only. */
int fa_spec_flies_yaw(const fa_spec *s, size_t n_modes, size_t n_slosh);
/* Defaults that belong to parts of a vehicle, which fa_spec_init cannot hold (it has none):
 * the number of beam modes when a structure is given, a tank's slosh damping ratio. */
#define FA_DEFAULT_BEAM_MODES 3
#define FA_DEFAULT_SLOSH_DAMPING 0.05
/* Every problem of the integration settings: the method's name, the ODE options (fields
 * "ode.<member>"), t_final > 0, output_interval in (0, t_final] and at most FA_MAX_SAMPLES
 * samples.  Each through fn (may be NULL); FA_OK or FA_ESPEC.  Part of fa_spec_check_all. */
int fa_spec_check_integration(const fa_spec *s, fa_problem_fn fn, void *ud);
/* Every range and cross-field rule of the spec, each written once (engine/spec_check.c): each
 * problem through fn (may be NULL) with its fa_spec member and index ("tanks[2].radius",
 * "stiffness.y[4]", "modes_given.damping[1][0]", "ode.rtol") and the value in the spec's
 * units (angles in degrees); at most FA_ARRAY_PROBLEMS per array, then their count.  Stations
 * are checked against the length only when the length is valid.  FA_OK or FA_ESPEC. */
int fa_spec_check_all(const fa_spec *s, fa_problem_fn fn, void *ud);
/* The first problem of fa_spec_check_all into err (may be NULL).  The engine's own guard:
 * fa_flight_run calls it.  FA_OK or FA_ESPEC. */
int fa_spec_check(const fa_spec *s, fa_error *err);

/* ---------------------------------------------------------------------------------------- */
/* State vector layout (MODEL.md §2)                                                          */
/* ---------------------------------------------------------------------------------------- */
enum {
    FA_Y_R = 0, FA_Y_H = 1, FA_Y_VX = 2, FA_Y_VY = 3, FA_Y_THETA = 4, FA_Y_THETADOT = 5,
    FA_Y_ELASTIC = 6 /* then q[n], qdot[n], zeta[m], zetadot[m], xf1, xf2, xI, d, dd, ddd */
};
/* One plane's block: lateral velocity, attitude and rate, then q[n], qdot[n], zeta[m],
 * zetadot[m], the filter, integrator and actuator states. */
typedef struct {
    size_t vy, th, thd;
    size_t q, qdot, zeta, zetadot, xf1, xf2, xi, delta, deltadot, deltaddot;
} fa_plane_layout;
typedef struct {
    size_t n_modes, n_slosh, dim;
    size_t q, qdot, zeta, zetadot, xf1, xf2, xi, delta, deltadot, deltaddot; /* pitch plane */
    size_t n_planes;           /* 1, or 2 with the yaw plane */
    size_t pitch_dim;          /* the states [0, pitch_dim) are the trajectory and the pitch
                                  plane; the yaw plane's block follows */
    fa_plane_layout plane[FA_PLANES];
} fa_layout;
/* The pitch plane alone (dim = 12 + 2 n + 2 m): the layout of MODEL.md §2. */
void fa_layout_init(fa_layout *l, size_t n_modes, size_t n_slosh);
/* n_planes 1 (as fa_layout_init) or 2: the yaw block [vz, psi, psi-dot, q[n], qdot[n],
 * zeta[m], zetadot[m], xf1, xf2, xI, d, dd, ddd] after the pitch plane's states. */
void fa_layout_init_planes(fa_layout *l, size_t n_modes, size_t n_slosh, size_t n_planes);

/* ---------------------------------------------------------------------------------------- */
/* Result: columnar histories sampled every output_interval, summary, solver stats.          */
/* ---------------------------------------------------------------------------------------- */

/* Scalar histories (order fixed; names in fa_hist_name). */
#define FA_HIST_LIST(X)                                            \
    X(FA_H_T, "t", "s")                                            \
    X(FA_H_ALTITUDE, "altitude", "L")                              \
    X(FA_H_RANGE, "range", "L")                                    \
    X(FA_H_VELOCITY, "velocity", "L/s")                            \
    X(FA_H_AIRSPEED, "airspeed", "L/s")                            \
    X(FA_H_MACH, "mach", "1")                                      \
    X(FA_H_Q, "dynamic_pressure", "F/L2")                          \
    X(FA_H_DENSITY, "density", "M/L3")                             \
    X(FA_H_SOUND, "speed_of_sound", "L/s")                         \
    X(FA_H_THETA, "theta", "deg")                                  \
    X(FA_H_THETA_CMD, "theta_command", "deg")                      \
    X(FA_H_GAMMA, "gamma", "deg")                                  \
    X(FA_H_ALPHA, "alpha", "deg")   /* air-relative: rigid + wind */ \
    X(FA_H_ALPHA_WIND, "alpha_wind", "deg")                        \
    X(FA_H_ALPHA_RIGID, "alpha_rigid", "deg") /* theta - gamma */   \
    X(FA_H_DELTA, "delta", "deg")                                  \
    X(FA_H_DELTA_CMD, "delta_command", "deg")                      \
    X(FA_H_WIND, "wind", "L/s")                                    \
    X(FA_H_THETADOT, "theta_rate", "deg/s")                        \
    X(FA_H_THRUST, "thrust", "F")                                  \
    X(FA_H_MASS, "mass", "M")                                      \
    X(FA_H_XCG, "x_cg", "L")                                       \
    X(FA_H_AXIAL_ACCEL, "axial_acceleration", "L/s2")              \
    X(FA_H_NORMAL_FORCE, "normal_force", "F")                      \
    X(FA_H_VX, "axial_velocity", "L/s")                            \
    X(FA_H_VY, "lateral_velocity", "L/s")                          \
    X(FA_H_CROSSWIND, "crosswind", "L/s")                          \
    X(FA_H_BETA, "beta", "deg")     /* air-relative sideslip */    \
    X(FA_H_PSI, "psi", "deg")       /* yaw attitude */             \
    X(FA_H_PSIDOT, "psi_rate", "deg/s")                            \
    X(FA_H_VZ, "lateral_velocity_yaw", "L/s")                      \
    X(FA_H_DELTA_YAW, "delta_yaw", "deg")                          \
    X(FA_H_DELTA_YAW_CMD, "delta_yaw_command", "deg")              \
    X(FA_H_DELTA_TOTAL, "delta_total", "deg") /* hypot of both planes */ \
    X(FA_H_ALPHA_TOTAL, "alpha_total", "deg") /* tan^2 = tan^2 alpha + tan^2 beta */ \
    X(FA_H_Q_ALPHA, "q_alpha", "F/L2*deg")

typedef enum {
#define FA_X_ENUM(id, name, unit) id,
    FA_HIST_LIST(FA_X_ENUM)
#undef FA_X_ENUM
    FA_H_COUNT
} fa_hist_id;

const char *fa_hist_name(int id);
/* Unit class: "L" length, "F" force, "M" mass, combos; resolved by fa_unit_label. */
const char *fa_hist_unit_class(int id);
/* Unit label for a class in a unit system, e.g. ("F/L2", US) -> "lbf/ft^2". */
const char *fa_unit_label(const char *unit_class, fa_units u);

/* Per-table-time modal data as flown. */
typedef struct {
    double time;
    double frequency_hz, damping, generalized_mass;
} fa_mode_point;

typedef struct {
    double station, max, min, time_of_max, time_of_min;
} fa_station_peak;

typedef struct {
    double value, time, mach, altitude;
} fa_peak;

/* ---- assessment (LOADS.md §3-5) ---------------------------------------------------------- */

/* Criteria of the verdict (names as in the result document). */
#define FA_CRITERION_LIST(X)                                                                  \
    X(FA_CRIT_LINE_COMPRESSION, "line_load_compression")                                     \
    X(FA_CRIT_LINE_TENSION, "line_load_tension")                                             \
    X(FA_CRIT_BENDING, "bending_moment")                                                     \
    X(FA_CRIT_GIMBAL, "gimbal")                                                              \
    X(FA_CRIT_SATURATION, "gimbal_saturation")                                               \
    X(FA_CRIT_GIMBAL_RATE, "gimbal_rate")                                                    \
    X(FA_CRIT_Q_ALPHA, "q_alpha")                                                            \
    X(FA_CRIT_FLIGHT, "flight")                                                              \
    X(FA_CRIT_WIND_TABLE, "wind_table")
typedef enum {
#define FA_X_ENUM(id, name) id,
    FA_CRITERION_LIST(FA_X_ENUM)
#undef FA_X_ENUM
    FA_CRIT_COUNT
} fa_criterion;
/* The criterion's name; "" for anything else. */
const char *fa_criterion_name(int criterion);

/* Line loads of a cylindrical shell of radius r > 0 (LOADS.md §3, force per unit
 * circumference): axial compression N (positive in compression), resultant bending moment M,
 * internal pressure p.  *nc = N/(2 pi r) + |M|/(pi r^2) - p r/2 (compression side),
 * *nt = |M|/(pi r^2) - N/(2 pi r) + p r/2 (tension side). */
void fa_line_loads(double N, double M, double p, double r, double *nc, double *nt);
/* Margin of safety allowable / (fs applied) - 1 (LOADS.md §3); +INFINITY when applied <= 0
 * (the structure is not loaded that way). */
double fa_margin_of_safety(double allowable, double fs, double applied);

/* A minimum margin: where, when and of what.  margin is +INFINITY when no allowable there is
 * loaded, NaN when no allowable covers the station (then the rest is NaN or -1). */
typedef struct {
    double station;
    double margin;
    double time;
    int plane;         /* FA_PLANE_*: the plane whose component dominates the resultant then */
    int criterion;     /* FA_CRIT_* */
    double applied;    /* the applied (limit) load, unfactored */
    double allowable;
} fa_margin;

/* One violated criterion, at its worst: for station criteria one entry per contiguous range
 * of violating nodes (station = the worst node, station_from..station_to the range); the
 * others have station NaN. */
typedef struct {
    int criterion;     /* FA_CRIT_* */
    double station, station_from, station_to;
    /* applied and allowable in the criterion's unit: the spec's force per length (line
       loads), force times length (bending), deg and deg/s (gimbal), F/L2 deg (q alpha),
       s (flight: its end; saturation: the time at the limit), length (wind table: the
       altitude and the table's top) */
    int plane;         /* FA_PLANE_*, or -1 (flight, wind table) */
    double time, applied, allowable, margin;
} fa_violation;

typedef struct {
    int assessed;      /* allowables were given, or the wind must cover the flight
                          (fa_allowables.wind_cover_flight) */
    double factor_of_safety;    /* as applied to the structural allowables (NaN: no
                                   allowables given, the verdict is the wind's cover alone) */
    int go;            /* assessed, the flight succeeded and nothing is violated */
    double window_t0, window_t1; /* the assessment window as flown (s; NaN: empty) */
    size_t n_violations;
    fa_violation *violations;   /* [n_violations], owned by the result */
    fa_margin controlling;      /* the least structural margin of the flight (its station is
                                   the controlling station; margin NaN: no structural
                                   allowable given) */
    size_t controlling_node;    /* index into env_station, or (size_t)-1 */
    fa_peak max_gimbal;         /* resultant |delta| in the window (deg, as the histories) */
    fa_peak max_gimbal_rate;    /* resultant |delta-dot| in the window (deg/s) */
    fa_peak max_q_alpha;        /* q alpha_t in the window (F/L2 deg) */
    int max_gimbal_plane;       /* dominant plane at the gimbal peak */
    int max_gimbal_rate_plane, max_q_alpha_plane;
    int saturation_plane;       /* the first plane whose command sat at its limit, or -1 */
    double gimbal_allowable, gimbal_rate_allowable, q_alpha_allowable; /* as applied, in deg,
                                   deg/s, F/L2 deg (0: none) */
    double saturation_time;     /* first time a command sat at its limit in the window (NaN
                                   none) */
    double saturation_duration; /* s: output samples at the limit times the interval */
} fa_verdict;

/* Interpolated wind gaps a result carries for its wind figure, at most (fa_result.wind_gaps):
 * a sounding with more gaps than this is mostly gaps, and the figure marks the first 32. */
#define FA_WIND_GAPS_MAX 32

typedef struct {
    const fa_alloc *alloc;
    fa_units units;
    int status;             /* FA_OK / FA_REACHED_END = success; < 0 failure */
    char reason[256];       /* empty on success */

    size_t n_out, cap_out;  /* samples stored / capacity */
    double *hist[FA_H_COUNT];
    size_t n_modes, n_slosh, n_stations;
    double *mode_q;         /* [n_modes][cap_out]: mode i at mode_q[i*cap_out + k] */
    double *mode_qdot;
    double *slosh;          /* [n_slosh][cap_out] */
    double *slosh_dot;      /* [n_slosh][cap_out] slosh velocity (not in the document) */
    double *bending;        /* [n_stations][cap_out] force-summation bending moment */
    double *shear;          /* [n_stations][cap_out] */
    double *bending_md;     /* [n_stations][cap_out] mode-displacement cross-check */
    double *closure_moment; /* [cap_out] residual M_b at the aft end (loads self-check) */
    double *closure_shear;  /* [cap_out] */
    double *closure_axial;  /* [cap_out] residual axial force at the aft end */

    /* the yaw plane (zeros when it is not flown: n_planes == 1) and the loads of both */
    size_t n_planes;
    double *mode_q_yaw, *mode_qdot_yaw; /* [n_modes][cap_out] */
    double *slosh_yaw, *slosh_dot_yaw;  /* [n_slosh][cap_out] */
    double *bending_yaw, *shear_yaw;    /* [n_stations][cap_out] */
    double *bending_res, *shear_res;    /* [n_stations][cap_out] hypot of the two planes */
    double *axial;          /* [n_stations][cap_out] axial force, positive in compression */
    double *line_comp, *line_tens;      /* [n_stations][cap_out] line loads (LOADS.md §3) */
    double *margin;         /* [n_stations][cap_out] least margin of safety of the station's
                               allowables (+INFINITY unloaded, NaN none: null in JSON) */
    char (*slosh_names)[32];
    double *stations;       /* [n_stations] copy */

    /* envelope along the vehicle: node stations */
    size_t n_env;
    double *env_station, *env_max, *env_min, *env_at_maxq;
    double *env_yaw_max, *env_yaw_min;  /* yaw-plane moment */
    double *env_res_max;                /* resultant moment */
    double *env_axial_max, *env_axial_min;
    double *env_line_comp, *env_line_tens; /* max line loads */
    fa_margin *env_margins; /* [n_env] each node's least margin over the window */
    double *allow_line_comp, *allow_line_tens, *allow_moment; /* allowables at the nodes (NaN
                                                                 none) */

    /* modes as flown */
    size_t n_mode_times;
    fa_mode_point *modes;   /* [n_mode_times * n_modes] */
    size_t n_shape_stations;
    double *shape_stations; /* [n_shape_stations] (the beam nodes) */
    double *shapes;         /* [(j * n_modes + i) * n_shape_stations + s]: phi_i at time j */

    /* per-sample extras for figures */
    double *slosh_station;  /* [n_slosh][cap_out] station of each slosh mass */
    double *bend_dist;      /* [k * n_env + s]: bending moment along the envelope stations at
                               sample k (NULL when loads are off) */
    double *bend_dist_yaw;  /* the same in the yaw plane (zeros when it is not flown) */

    /* geometry echo for drawing */
    double length, diameter, nose_length, gimbal_station;

    /* summary */
    /* angle peaks count from lift-off and where q >= FA_ALPHA_PEAK_Q_FRACTION of max q */
    fa_peak max_q, max_alpha, max_gimbal, max_alpha_rigid;
    fa_peak max_beta, max_alpha_total, max_q_alpha, max_gimbal_total;
    fa_station_peak *peaks; /* [n_stations] */
    fa_station_peak *peaks_yaw, *peaks_res, *peaks_axial; /* [n_stations] */
    fa_margin *margins;     /* [n_stations] least margin per station over the window */
    fa_verdict verdict;
    fa_station_peak *rigid_peaks; /* [n_stations] peaks of the rigid comparison flight, or
                                     NULL when it was not flown */
    fa_peak rigid_max_q;
    double max_mode_q[FA_MAX_MODES]; /* per mode max |q| */
    double max_slosh[FA_MAX_SLOSH];  /* per slosh mass max |zeta| */
    const char *method;     /* the stepper's name: static storage (fa_stepper_name), never
                               freed, valid after the result is freed */
    fa_ode_stats stats;
    double wall_seconds;    /* filled by the caller (the engine has no clock) */
    double wind_bottom, wind_top; /* the wind table's lowest and highest altitude (L); NaN
                                     without a wind table: the figures mark the held
                                     stretches below and above them */
    /* Stretches of the wind table interpolated across a gap between a measured profile's
     * levels (bottom, top in L), the first FA_WIND_GAPS_MAX of them, for the wind figure.  The
     * engine leaves none: the caller that read the profile sets them (api_job_run from the
     * wind library's QC, api_result_parse from wind_qc.gaps). */
    size_t n_wind_gaps;
    double wind_gaps[FA_WIND_GAPS_MAX][2];

    /* warnings: the fa_spec member concerned (as fa_error.path: "wind.x", "tanks") and the
       message; the result document names the JSON path (api_spec_path) */
    size_t n_warnings;
    struct { char path[96]; char message[224]; } warnings[16];
} fa_result;

/* The angle-of-attack peaks of the summary skip the pad and the first seconds, where any
 * wind makes the angle of an almost motionless vehicle meaningless (90 deg at rest): they
 * count samples after lift-off whose dynamic pressure is at least this fraction of max q. */
#define FA_ALPHA_PEAK_Q_FRACTION 0.01

void fa_result_free(fa_result **pp);
/* Mode i of sample k, etc. */
static inline double fa_result_mode(const fa_result *r, size_t i, size_t k)
{ return r->mode_q[i * r->cap_out + k]; }
static inline double fa_result_slosh(const fa_result *r, size_t i, size_t k)
{ return r->slosh[i * r->cap_out + k]; }
static inline double fa_result_bending(const fa_result *r, size_t i, size_t k)
{ return r->bending[i * r->cap_out + k]; }
static inline double fa_result_shear(const fa_result *r, size_t i, size_t k)
{ return r->shear[i * r->cap_out + k]; }

/* ---------------------------------------------------------------------------------------- */
/* Flight                                                                                     */
/* ---------------------------------------------------------------------------------------- */

/* Progress callback: simulated time t of t_final; called at most every output sample. */
typedef void (*fa_progress_fn)(double t, double t_final, void *ud);

typedef struct {
    const fa_alloc *alloc;         /* NULL = default */
    fa_progress_fn progress;       /* may be NULL */
    void *progress_ud;
    const atomic_int *cancel;      /* may be NULL; nonzero stops the flight within one step
                                      (FA_CANCELLED); written by another thread or a signal
                                      handler, read relaxed */
} fa_run_opts;

/* Fly the spec.  On success or numerical failure *out holds the result (partial history up to
 * the failure, status and reason inside) and the return value is the flight status; on a bad
 * spec or no memory, *out may be NULL and err says why.  Free with fa_result_free. */
int fa_flight_run(const fa_spec *spec, const fa_run_opts *opts, fa_result **out,
                  fa_error *err);

/* ---------------------------------------------------------------------------------------- */
/* A prepared vehicle: one spec's model built once, flown through many winds                 */
/* ---------------------------------------------------------------------------------------- */
/* What a flight builds before it flies and that does not depend on the wind (the mesh, the
 * mass, slosh, bending-mode and aerodynamic tables at every table time up to t_final, the
 * zero-lift pitch reference) is built once by fa_vehicle_create; fa_vehicle_fly then flies the
 * spec through a given wind without rebuilding it.  A flight through a vehicle gives the same
 * result, bit for bit, as fa_flight_run of the spec with that wind (fa_flight_run is
 * fa_vehicle_create + fa_vehicle_fly + fa_vehicle_free).
 *
 * Thread safety: a vehicle is immutable after fa_vehicle_create returns.  Any number of
 * threads may call fa_vehicle_fly on one vehicle at the same time without locking (each
 * flight owns its work space and result); fa_vehicle_free must not overlap any of them. */
typedef struct fa_vehicle fa_vehicle;

/* Check the spec (fa_spec_check) and build its vehicle.  s is copied, its arrays borrowed:
 * they must outlive the vehicle.  opts (may be NULL) gives the allocator of the vehicle and
 * the cancel flag, checked between table times (FA_CANCELLED); progress is not called.
 * FA_OK and *out (free with fa_vehicle_free), or the failure in err and *out NULL. */
int fa_vehicle_create(const fa_spec *s, const fa_run_opts *opts, fa_vehicle **out,
                      fa_error *err);
void fa_vehicle_free(fa_vehicle **pp); /* accepts NULL, NULLs the pointer */
/* The vehicle's spec (borrowed, valid until fa_vehicle_free); NULL for a NULL vehicle. */
const fa_spec *fa_vehicle_spec(const fa_vehicle *v);

/* Fly the vehicle's spec with its wind and crosswind tables replaced by *wind and *crosswind
 * (NULL: the spec's own; a table with n == 0: none; a crosswind flies the yaw plane as in
 * fa_spec_flies_yaw).  The tables are borrowed for the call and checked as fa_spec_check
 * checks a spec's (FA_ESPEC, err naming "wind.x" etc.).  opts (may be NULL): the allocator of
 * the result and the work space, progress, cancel.  Ownership, return value and partial
 * results as fa_flight_run. */
int fa_vehicle_fly(const fa_vehicle *v, const fa_table *wind, const fa_table *crosswind,
                   const fa_run_opts *opts, fa_result **out, fa_error *err);

/* ---------------------------------------------------------------------------------------- */
/* The equations of motion as an ODE system (for callers that evaluate or integrate them     */
/* themselves: benchmarks, tests, tools; fa_flight_run does all of this for a flight).       */
/* ---------------------------------------------------------------------------------------- */
typedef struct fa_system fa_system;

/* Check the spec (fa_spec_check) and build its model: mass, modes and aerodynamic tables at
 * every table time up to t_final, the zero-lift pitch reference.  s is borrowed (its arrays
 * must outlive the system).  FA_OK and *out (free with fa_system_free), or the failure in
 * err and *out NULL. */
int fa_system_create(const fa_spec *s, const fa_alloc *a, fa_system **out, fa_error *err);
void fa_system_free(fa_system **pp); /* accepts NULL, NULLs the pointer */
/* The system {rhs, dim, params} (borrowed, valid until fa_system_free) and its state layout.
 * The RHS caches per table time in the system: one evaluation at a time per system. */
const fa_ode_system *fa_system_ode(const fa_system *sys);
const fa_layout *fa_system_layout(const fa_system *sys);

#ifdef __cplusplus
}
#endif
#endif
