/* libfawind: wind soundings as loads engineers have them (shared/WINDS.md) — native readers,
 * quality control, both components, profile statistics and design winds.
 *
 * Pure C11 library: libc and libm only, no I/O (readers parse a caller-given buffer and
 * length, which need not be NUL-terminated), no globals, re-entrant.  Every value in a
 * profile is SI: geometric altitude above mean sea level in m, u (toward east), v (toward
 * north), speed in m/s, direction in degrees, meteorological (where the wind blows FROM,
 * clockwise from true north).  Messages about a file quote its values in the file's own
 * units.  Functions return a wind_status (0 ok, > 0 informative, < 0 failure) and put the
 * detail a user needs into a caller-owned wind_error (which may be NULL).
 */
#ifndef FLEXASCENT_WIND_H
#define FLEXASCENT_WIND_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------- */
/* Constants, limits and defaults (their one home)                                           */
/* ---------------------------------------------------------------------------------------- */
#define WIND_EARTH_RADIUS 6356766.0 /* m: R in z = R*H/(R - H), geopotential H -> geometric z
                                     * (WINDS.md §1; the US Standard Atmosphere's radius) */
#define WIND_KT (1852.0 / 3600.0)   /* m/s per knot (exact) */
#define WIND_FT 0.3048              /* m per ft (exact) */

/* Plausibility bound on a wind speed (m/s).  The strongest jet-stream winds measured are
 * about 110-120 m/s; 150 m/s leaves a margin above them and stays far below every missing
 * marker of the formats (999 kt, 999.0 m/s, 999.9 m/s), so a marker is never flown. */
#define WIND_MAX_SPEED 150.0
/* Gap threshold (m) between used levels above which the gap is reported.  A 1 km layer is
 * the thickness over which the design shear law is anchored (ΔU99(1 km) = 25 m/s, §4) and
 * 3-15 times the 60-300 m gust wavelengths that tune to the bending modes: a gap that long
 * can hide a design-size shear or gust, so the engineer is told where it is. */
#define WIND_GAP_THRESHOLD 1000.0
/* Levels more than this far (m) below the station elevation are dropped as below ground:
 * heights are rounded to 1 m in UWyo/IGRA/SHARPpy, and the surface row of a geopotential
 * file converts to ~0.02-0.6 m above the station's (geometric) elevation. */
#define WIND_GROUND_TOLERANCE 1.0
/* Data records read per sounding, at most (10^6: one per second for 11 days; the bench
 * reads a 10^6-level ESC file). */
#define WIND_MAX_LEVELS 1000000
/* Dropped levels listed in a QC report, at most (the first ones by line).  Every drop is
 * still counted (wind_qc.dropped_total, dropped_by_reason): a file of 10^6 missing rows
 * reports its counts exactly but lists 200 lines, more than anyone reads, and the report
 * stays small (about 25 KB of JSON) wherever it goes (CLI output, result, UI). */
#define WIND_QC_MAX_DROPPED 200
/* A calm surface record followed, within 100 m, by a wind faster than this (m/s) is noted:
 * sondes and surface stations often report 0/0 as "no measurement" (an ESC quirk). */
#define WIND_SURFACE_JUMP 5.0
#define WIND_SURFACE_JUMP_HEIGHT 100.0
/* Samples per wavelength when a gust is added to a profile: the linear interpolation between
 * them misses the 1-cos shape by at most (A/2)(2π/64)²/8 = 6e-4·A (0.006 m/s at A = 9). */
#define WIND_GUST_SAMPLES 64
/* Turbulence is synthesised on a periodic grid at least this many scale lengths long, so
 * the variance lost below its lowest wavenumber is < 2L/(N dz) = 0.4 % of σ² (Dryden). */
#define WIND_TURB_MIN_PERIODS 512
/* Above 2000 ft the MIL-F-8785C scale lengths (WINDS.md §4), m. */
#define WIND_DRYDEN_SCALE (1750.0 * WIND_FT)
#define WIND_VON_KARMAN_SCALE (2500.0 * WIND_FT)
/* Altitude step of the generated design profiles unless the caller says otherwise (m):
 * 25 m resolves a 60 m gust with 3 points and the 533 m Dryden scale with 21. */
#define WIND_DESIGN_STEP 25.0
/* Samples on a turbulence grid at most (2^24 doubles = 128 MB per component). */
#define WIND_TURB_MAX_SAMPLES (1u << 24)

/* ---------------------------------------------------------------------------------------- */
/* Status                                                                                   */
/* ---------------------------------------------------------------------------------------- */
#define WIND_STATUS_LIST(X)                                                                   \
    X(WIND_END, 1, "no more soundings")                                                        \
    X(WIND_OK, 0, "ok")                                                                        \
    X(WIND_ENOMEM, -1, "out of memory")                                                        \
    X(WIND_EINVAL, -2, "invalid argument")                                                     \
    X(WIND_EFORMAT, -3, "not a wind file in a known format")                                   \
    X(WIND_ESYNTAX, -4, "malformed file")                                                      \
    X(WIND_ENOTFOUND, -5, "no sounding matches the selection")                                 \
    X(WIND_EAMBIGUOUS, -6, "several soundings match the selection")                            \
    X(WIND_ETOOFEW, -7, "fewer than 2 usable levels")                                          \
    X(WIND_ETOOMANY, -8, "too many levels")                                                    \
    X(WIND_EREFUSED, -9, "the profile does not reach the flight's highest altitude")

typedef enum {
#define WIND_X_ENUM(name, value, msg) name = value,
    WIND_STATUS_LIST(WIND_X_ENUM)
#undef WIND_X_ENUM
} wind_status;

/* Static message for a status code; never NULL. */
const char *wind_strerror(int status);

/* Caller-owned error detail.  line: the file's line (1-based) the problem is on, 0 if none. */
typedef struct {
    int status;
    size_t line;
    char message[320];
} wind_error;

/* ---------------------------------------------------------------------------------------- */
/* Formats, units, height references                                                        */
/* ---------------------------------------------------------------------------------------- */
typedef enum {
    WIND_FORMAT_AUTO = 0, /* detect (wind_detect) */
    WIND_FORMAT_CSV,      /* spreadsheet csv (docs/wind.md) */
    WIND_FORMAT_UWYO,     /* University of Wyoming TEXT:LIST, plain or HTML */
    WIND_FORMAT_ESC,      /* NCAR/EOL Sounding Composite ("CLASS", .cls) */
    WIND_FORMAT_SHARPPY,  /* SPC / SHARPpy %RAW% text sounding */
    WIND_FORMAT_IGRA,     /* IGRA v2 station file */
    WIND_FORMAT_SYNTHETIC /* made by this library (design winds, wind_profile_new) */
} wind_format;

/* "auto", "csv", "uwyo", "esc", "sharppy", "igra", "synthetic"; never NULL. */
const char *wind_format_name(wind_format f);
/* Format from its name (case-insensitive; also "class", "cls", "spc", "wyoming").  Returns
 * WIND_OK, or WIND_EINVAL naming the accepted names. */
int wind_format_parse(const char *name, wind_format *out, wind_error *err);

typedef enum { WIND_UNITS_SI = 0, WIND_UNITS_US } wind_units; /* m, m/s | ft, ft/s */

typedef enum {
    WIND_HEIGHTS_MSL = 0, /* heights above mean sea level (every native format) */
    WIND_HEIGHTS_AGL      /* heights above the station (csv only; needs station_elevation) */
} wind_heights;

/* Where the profile's station elevation came from. */
typedef enum {
    WIND_ELEV_NONE = 0, /* unknown */
    WIND_ELEV_OPTION,   /* the caller's station_elevation */
    WIND_ELEV_HEADER,   /* the file says it (UWyo station block, ESC release altitude) */
    WIND_ELEV_SURFACE   /* the file's surface record (IGRA LVLTYP2 = 1, the first UWyo or
                         * SHARPpy row with a temperature) */
} wind_elev_source;

/* Geometric height (m) from geopotential height H (m): R*H/(R - H), R = WIND_EARTH_RADIUS. */
double wind_geometric_height(double geopotential);

/* ---------------------------------------------------------------------------------------- */
/* Quality control report                                                                   */
/* ---------------------------------------------------------------------------------------- */
#define WIND_DROP_LIST(X)                                                                     \
    X(WIND_DROP_MISSING, "missing", "missing value")                                           \
    X(WIND_DROP_QC_BAD, "qc_bad", "QC flag bad")                                               \
    X(WIND_DROP_SYNTAX, "unreadable", "unreadable value")                                      \
    X(WIND_DROP_DIRECTION, "direction", "direction outside 0-360")                             \
    X(WIND_DROP_SPEED_NEGATIVE, "speed_negative", "speed negative")                            \
    X(WIND_DROP_SPEED_BOUND, "speed_bound", "speed above the plausibility bound")              \
    X(WIND_DROP_BELOW_GROUND, "below_ground", "below the station")                             \
    X(WIND_DROP_ORDER, "order", "height out of order")                                         \
    X(WIND_DROP_DUPLICATE, "duplicate", "duplicate height")

typedef enum {
#define WIND_X_DROP(name, code, msg) name,
    WIND_DROP_LIST(WIND_X_DROP)
#undef WIND_X_DROP
        WIND_DROP_COUNT
} wind_drop_reason;

/* Short code ("missing", "order", ...) and phrase ("missing value", ...) of a reason. */
const char *wind_drop_code(wind_drop_reason r);
const char *wind_drop_phrase(wind_drop_reason r);

/* One dropped level.  Values in the file's own units (the profile's height_unit and
 * speed_unit); wind_drop_message composes the sentence. */
typedef struct {
    size_t line;             /* the file's line, 1-based */
    wind_drop_reason reason;
    const char *field;       /* static name of the column concerned ("SKNT", "Alt", ...) */
    double value;            /* the offending value (height, speed, direction, flag) */
    double ref;              /* the rule's other value: previous height, bound, elevation */
    size_t ref_line;         /* the line of ref (order and duplicate), else 0 */
    char token[24];          /* the unreadable text (WIND_DROP_SYNTAX) */
} wind_drop;

/* A stretch between two used levels longer than the gap threshold (interpolated linearly
 * in u and v across it). */
typedef struct {
    double bottom, top;      /* m, geometric MSL: the levels on either side */
    size_t line_bottom, line_top;
} wind_gap;

/* Something the engineer should know that did not drop a level. */
typedef struct {
    size_t line; /* 0 if about the whole profile */
    char text[200];
} wind_note;

typedef struct {
    size_t levels_read;      /* data records of the sounding */
    size_t levels_used;      /* levels in the profile (== profile n) */
    size_t n_dropped;        /* levels listed in dropped (<= WIND_QC_MAX_DROPPED) */
    wind_drop *dropped;      /* the first n_dropped dropped levels, in line order */
    size_t dropped_total;    /* every dropped level (> n_dropped: the list was truncated) */
    size_t dropped_by_reason[WIND_DROP_COUNT]; /* every dropped level, by reason */
    double gap_threshold;    /* m, as applied */
    size_t n_gaps;
    wind_gap *gaps;
    size_t n_notes;
    wind_note *notes;
    size_t n_questionable;   /* used levels flagged "maybe" or "estimated" (ESC 2, 4) */
    size_t n_unchecked;      /* used levels never quality-checked (ESC 99, IGRA blank flag) */
} wind_qc;

/* ---------------------------------------------------------------------------------------- */
/* Profile                                                                                  */
/* ---------------------------------------------------------------------------------------- */
typedef struct wind_profile {
    size_t n;                 /* levels; alt strictly increasing */
    double *alt;              /* m, geometric above mean sea level */
    double *u, *v;            /* m/s, toward east and toward north */
    double *speed;            /* m/s, hypot(u, v) (as written when the file gives speed) */
    double *direction;        /* deg in [0, 360): where the wind blows from */
    size_t *line;             /* the file's line of each level (0: generated level) */

    /* A csv with only a headwind column: the file gives the in-plane component for whatever
     * azimuth the flight has.  Stored as a wind from 0° (u = 0, v = -headwind), and every
     * azimuth-dependent function treats the azimuth as 0 (headwind as given, no crosswind). */
    int in_plane_only;

    wind_format format;
    int geopotential;          /* the file's heights were geopotential (converted) */
    wind_heights heights;      /* the file's height reference */
    char height_unit[8];       /* the file's units, for messages: "m", "ft" */
    char speed_unit[8];        /* "kt", "m/s", "ft/s" */
    double station_elevation;  /* m MSL (geometric); NaN if unknown */
    wind_elev_source station_elevation_source;
    double latitude, longitude; /* deg, NaN if unknown */
    int year, month, day, hour, minute; /* UTC nominal time of the sounding; -1 if unknown */
    char station[64];          /* station id/name as the file gives it, "" if none */
    size_t first_line;         /* the sounding's first line in the buffer (1-based) */
    char extended_with[64];    /* wind_profile_extend: the extension's name, else "" */
    double extended_from;      /* m: where the extension starts (the measured top), or NaN */
    wind_qc qc;
} wind_profile;

/* Profile of n levels (n may be 0), every array allocated and zeroed, metadata unknown
 * (format synthetic, NaN elevation and position, -1 date).  Fill alt, u, v and call
 * wind_profile_update_polar.  Free with wind_profile_free.  WIND_OK, WIND_EINVAL (n above
 * WIND_MAX_LEVELS) or WIND_ENOMEM. */
int wind_profile_new(size_t n, wind_profile **out, wind_error *err);
/* speed[] and direction[] from u[] and v[] (dir = atan2(-u, -v), WINDS.md §1). */
void wind_profile_update_polar(wind_profile *p);
/* Checks n >= 2, every value finite, alt strictly increasing; WIND_OK or WIND_EINVAL naming
 * the first bad level. */
int wind_profile_check(const wind_profile *p, wind_error *err);
/* Deep copy (QC included).  WIND_OK or WIND_ENOMEM. */
int wind_profile_copy(const wind_profile *p, wind_profile **out, wind_error *err);
/* Frees the profile and its QC; accepts NULL and NULLs *pp. */
void wind_profile_free(wind_profile **pp);

/* u, v at altitude z (m MSL): linear in (u, v) between levels, end values held outside.
 * *hint (may be NULL) caches the interval for monotone sweeps (start it at 0). */
void wind_profile_eval(const wind_profile *p, double z, size_t *hint, double *u, double *v);

/* Headwind and crosswind of every level for flight azimuth azimuth_deg (clockwise from
 * north): headwind = W cos(dir - A) (positive against the flight), crosswind = W sin(dir - A)
 * (positive blowing from the right of the flight toward its left), WINDS.md §1.  alt, head,
 * cross (each may be NULL) receive p->n values: m and m/s (SI) or ft and ft/s (US). */
void wind_profile_components(const wind_profile *p, double azimuth_deg, wind_units units,
                             double *alt, double *head, double *cross);

/* Message for dropped level d of profile p, in the file's units, e.g.
 * "height out of order: 21330 m follows 21336 m (line 57)".  Writes at most size bytes
 * (NUL-terminated); returns what snprintf returns. */
int wind_drop_message(const wind_profile *p, const wind_drop *d, char *buf, size_t size);

/* ---------------------------------------------------------------------------------------- */
/* Reading                                                                                  */
/* ---------------------------------------------------------------------------------------- */
typedef struct {
    wind_format format;        /* WIND_FORMAT_AUTO */
    wind_heights heights;      /* WIND_HEIGHTS_MSL; AGL for csv only */
    double station_elevation;  /* m MSL; NaN (default): the file's, if it says */
    wind_units csv_units;      /* units of csv columns that do not state theirs: SI */
    const char *csv_header;    /* header line for a csv without one (first row numeric), or
                                * NULL (borrowed for the call) */
    double max_speed;          /* WIND_MAX_SPEED, m/s */
    double gap_threshold;      /* WIND_GAP_THRESHOLD, m */
    /* Selection and filters for files holding several soundings (IGRA station files,
     * concatenated ESC, UWyo pages, SHARPpy): 0 / -1 = any. */
    int year, month, day;      /* 0 = any */
    int hour;                  /* 0-23 nominal UTC hour, -1 = any */
    size_t index;              /* wind_read: the index-th matching sounding (1-based), 0 = the
                                * only one (several matching is WIND_EAMBIGUOUS) */
} wind_read_opts;

/* Defaults as commented above. */
void wind_read_opts_init(wind_read_opts *o);
/* Ranges (month 0-12, day 0-31, hour -1..23, max_speed and gap_threshold > 0, a finite or NaN
 * station elevation, AGL needs a station elevation); WIND_OK or WIND_EINVAL naming the field. */
int wind_read_opts_validate(const wind_read_opts *o, wind_error *err);

/* Format of buf by content: IGRA ('#' header in IGRA columns), ESC ("Data Type:"),
 * SHARPpy (%TITLE%/%RAW%), UWyo (the PRES HGHT ... SKNT column line), else csv.  Never
 * fails: returns the format (csv when nothing else fits). */
wind_format wind_detect(const char *buf, size_t len);

/* One sounding of the file as a listing entry (wind_list). */
typedef struct {
    size_t index;              /* 1-based position in the file */
    int year, month, day, hour, minute; /* -1 if unknown */
    size_t first_line;         /* 1-based */
    size_t records;            /* data records */
    char station[64];
} wind_sounding_info;

/* Every sounding of the file that passes the filters of o (year, month, day, hour), without
 * parsing their levels.  *out is malloc'd (free with wind_list_free), *n its count (may be
 * 0).  WIND_OK, WIND_EFORMAT, WIND_ESYNTAX, WIND_EINVAL or WIND_ENOMEM. */
int wind_list(const char *buf, size_t len, const wind_read_opts *o, wind_sounding_info **out,
              size_t *n, wind_error *err);
void wind_list_free(wind_sounding_info **pp);

/* Reads the one sounding of buf selected by o (the only one passing the filters, or the
 * index-th of them).  On WIND_OK *out is a profile with n >= 2 and its QC; on WIND_ETOOFEW
 * *out is still set (fewer than 2 levels survived; its QC says why) and must be freed; on
 * any other status *out is NULL.  Failures: WIND_EINVAL (options), WIND_EFORMAT,
 * WIND_ESYNTAX (header unreadable: names line and rule), WIND_ENOTFOUND, WIND_EAMBIGUOUS
 * (lists the matching soundings), WIND_ETOOMANY, WIND_ENOMEM. */
int wind_read(const char *buf, size_t len, const wind_read_opts *o, wind_profile **out,
              wind_error *err);

/* Iterating every sounding that passes the filters (campaigns).  buf must outlive the reader;
 * o is copied at open (its csv_header, if any, is borrowed until wind_reader_free).
 * wind_reader_next returns WIND_OK with *out set (caller frees), WIND_ETOOFEW with *out set
 * (an unusable sounding, reported; iteration may continue), WIND_END when done, or a
 * failure (*out NULL). */
typedef struct wind_reader wind_reader;
int wind_reader_open(const char *buf, size_t len, const wind_read_opts *o, wind_reader **out,
                     wind_error *err);
int wind_reader_next(wind_reader *r, wind_profile **out, wind_error *err);
/* Soundings passing the filters (known at open). */
size_t wind_reader_count(const wind_reader *r);
void wind_reader_free(wind_reader **pp);

/* ---------------------------------------------------------------------------------------- */
/* Coverage of the flight: bottom and top against launch and highest altitude                */
/* ---------------------------------------------------------------------------------------- */
typedef enum {
    WIND_ABOVE_HOLD = 0, /* the top level's wind is held above it */
    WIND_ABOVE_REFUSE,   /* a profile ending below the flight's highest altitude is refused */
    WIND_ABOVE_EXTEND    /* continued above its top by a named profile (wind_profile_extend) */
} wind_above_policy;

/* "hold", "refuse", "extend"; never NULL. */
const char *wind_above_name(wind_above_policy p);

typedef struct {
    double launch_altitude;   /* m MSL of the pad */
    double max_altitude;      /* m MSL: the highest altitude the flight reaches */
    wind_above_policy above;
    const char *extension;    /* name of the extension profile (WIND_ABOVE_EXTEND) */
} wind_coverage_opts;

typedef struct {
    double bottom, top;            /* m MSL of the profile */
    double launch_altitude, max_altitude;
    double held_below;             /* m of flight below the bottom (bottom value held), >= 0 */
    double above_top;              /* m of flight above the top, >= 0 */
    wind_above_policy above;       /* what is done over above_top */
    char extension[64];            /* its name with WIND_ABOVE_EXTEND */
    int refused;                   /* WIND_ABOVE_REFUSE and above_top > 0 */
    char message[256];             /* one sentence for the report ("" when fully covered) */
} wind_coverage;

/* Fills *c for profile p and the flight in o.  Returns WIND_OK, WIND_EREFUSED (refuse policy
 * and the top is below max_altitude; *c and err say by how much, in m), or WIND_EINVAL. */
int wind_coverage_check(const wind_profile *p, const wind_coverage_opts *o, wind_coverage *c,
                        wind_error *err);

/* New profile: base, then the levels of ext above base's top (linear in u, v from base's top
 * to ext's first level above it).  out->extended_with = name, extended_from = base's top; the
 * QC is base's.  WIND_OK, WIND_EINVAL (ext does not reach above base) or WIND_ENOMEM. */
int wind_profile_extend(const wind_profile *base, const wind_profile *ext, const char *name,
                        wind_profile **out, wind_error *err);

/* ---------------------------------------------------------------------------------------- */
/* Profile statistics                                                                       */
/* ---------------------------------------------------------------------------------------- */
typedef struct {
    double value; /* m/s (signed for crosswind) */
    double alt;   /* m MSL where it occurs (shear: the layer's bottom) */
} wind_peak;

typedef struct {
    wind_peak speed;           /* largest speed */
    wind_peak headwind;        /* largest headwind (most positive) */
    wind_peak tailwind;        /* most negative headwind (value <= 0 when there is one) */
    wind_peak crosswind;       /* largest |crosswind|, value signed */
    wind_peak shear_1km;       /* largest |V(h + 1 km) - V(h)|, vector (u, v), m/s */
    wind_peak shear_100m;      /* same over 100 m */
    wind_peak head_shear_1km;  /* largest |headwind(h + 1 km) - headwind(h)|, signed */
    wind_peak head_shear_100m;
} wind_stats;

/* Statistics of p for flight azimuth azimuth_deg.  The shears are exact maxima over every
 * layer position of the linearly interpolated profile (NaN values and alt when the profile
 * is thinner than the layer).  WIND_OK or WIND_EINVAL (fewer than 2 levels). */
int wind_profile_stats(const wind_profile *p, double azimuth_deg, wind_stats *s,
                       wind_error *err);

/* ---------------------------------------------------------------------------------------- */
/* Design winds (WINDS.md §4)                                                                */
/* ---------------------------------------------------------------------------------------- */

/* NASA synthetic scalar profile (Daniels, NASA TM X-53328; NASA-HDBK-1001).  The speed
 * envelope E(h): rises linearly from surface_speed at the ground to ref_speed at
 * band_bottom, is flat (ref_speed) over [band_bottom, band_top], falls above by decay per
 * km to floor_speed.  The profile: E(h) at and above ref_altitude; below it the "backed off"
 * speed ref_speed - ΔU(ref_altitude - h), ΔU(Δh) = shear_1km (Δh / 1 km)^shear_exponent
 * (Fichtl 1972 stand-in for the handbook's ΔU99 table), never above E(h) nor below 0; plus
 * an embedded 1-cosine gust of gust_amplitude and gust_wavelength centred on ref_altitude.
 * The scalar speed blows from direction (deg).  Defaults (wind_nasa_init) are our choices,
 * illustrative of the Cape's windiest month, 95th percentile (WINDS.md §4). */
typedef struct {
    double ref_altitude;    /* H_r, m: 12000 (sweep 9-15 km) */
    double ref_speed;       /* m/s at H_r: 76 (95th percentile); ≈ 95-100 for the 99th */
    double band_bottom;     /* m: 9000 (the high-wind band, 9-15 km at the Cape) */
    double band_top;        /* m: 15000 */
    double surface_speed;   /* m/s at the ground: 10 */
    double decay;           /* m/s per km above band_top: 4 */
    double floor_speed;     /* m/s: 10 */
    double shear_1km;       /* ΔU99(1 km), m/s: 25 */
    double shear_exponent;  /* 0.7 */
    double gust_amplitude;  /* m/s: 9 (0: none) */
    double gust_wavelength; /* m: 200 */
    double direction;       /* deg, where the wind blows from: 270 */
    double bottom, top;     /* m MSL of the generated profile: 0, 30000 */
    double step;            /* m: WIND_DESIGN_STEP */
} wind_nasa_params;

void wind_nasa_init(wind_nasa_params *p);
/* Ranges, naming the field (speeds >= 0, step > 0, band_bottom <= band_top, bottom < top,
 * shear_exponent in (0, 2], at most WIND_MAX_LEVELS levels).  WIND_OK or WIND_EINVAL. */
int wind_nasa_validate(const wind_nasa_params *p, wind_error *err);
/* The scalar speed (m/s) of the profile at altitude h (m), gust included. */
double wind_nasa_speed(const wind_nasa_params *p, double h);
/* The profile on bottom:step:top (top included).  WIND_OK, WIND_EINVAL or WIND_ENOMEM. */
int wind_nasa_profile(const wind_nasa_params *p, wind_profile **out, wind_error *err);

/* Discrete gust along altitude, added as a vector blowing from direction:
 *   1-cosine: g(s) = (A/2)(1 - cos(2πs/λ)), 0 <= s <= λ, s = h - bottom;
 *   quasi-square: 1-cos ramps of length ramp (0 < ramp <= λ/2) up to A, flat top, down:
 *   g = (A/2)(1 - cos(πs/ramp)) on [0, ramp], A on [ramp, λ - ramp], mirrored on the last
 *   ramp (ramp = λ/2 is the 1-cosine).  Zero outside [bottom, bottom + λ]. */
typedef enum { WIND_GUST_ONE_COSINE = 0, WIND_GUST_QUASI_SQUARE } wind_gust_shape;
typedef struct {
    wind_gust_shape shape;
    double bottom;     /* m MSL where the gust starts */
    double wavelength; /* λ, m: 60-300 tunes to the bending modes (Leahy) */
    double amplitude;  /* A, m/s (9: the classical value; negative reverses it) */
    double direction;  /* deg, where the gust blows from */
    double ramp;       /* m, quasi-square only */
} wind_gust;

/* Ranges (wavelength > 0, finite amplitude and direction, ramp in (0, λ/2]); WIND_OK or
 * WIND_EINVAL naming the field. */
int wind_gust_validate(const wind_gust *g, wind_error *err);
/* The gust's scalar value (m/s) at altitude h. */
double wind_gust_value(const wind_gust *g, double h);
/* New profile: p plus the gust, with WIND_GUST_SAMPLES levels per wavelength inserted over
 * the gust (the existing levels kept) within p's altitude range (a gust reaching past p's
 * ends is cut there: extend p first).  The QC is p's.  WIND_OK, WIND_EINVAL or WIND_ENOMEM. */
int wind_profile_add_gust(const wind_profile *p, const wind_gust *g, wind_profile **out,
                          wind_error *err);

/* Turbulence (MIL-F-8785C): a frozen realisation along altitude of both horizontal
 * components, independent, each with the transverse one-sided spectrum Φ_v of the model
 * (WINDS.md §4), scaled by σ(z).  Synthesised on a periodic uniform grid (a power of two of
 * samples, at least WIND_TURB_MIN_PERIODS scale lengths long) by an inverse FFT of complex
 * Gaussian amplitudes with E|X_k|² matching Φ_v(Ω_k) ΔΩ; the Gaussians come from
 * wind_rng (xoshiro256**, seeded by splitmix64) through Box-Muller, so one seed gives one
 * realisation on every machine (bit-identical wherever libm's sin, cos, log are correctly
 * rounded, as in glibc). */
typedef enum { WIND_TURB_DRYDEN = 0, WIND_TURB_VON_KARMAN } wind_turb_model;
typedef struct {
    wind_turb_model model;
    double poe;          /* probability of exceedance, 1e-6 .. 1e-2 (σ table, interpolated
                          * linearly in log10 POE): 1e-3 ("moderate") */
    double sigma;        /* m/s: > 0 for a constant σ instead of the table (studies, tests) */
    double scale_length; /* L, m: 0 = the model's MIL-F-8785C value above 2000 ft */
    double bottom, top;  /* m MSL of the realisation: 0, 30000 */
    double step;         /* m: 5 */
    uint64_t seed;
} wind_turb_params;

void wind_turb_init(wind_turb_params *p);
int wind_turb_validate(const wind_turb_params *p, wind_error *err);
/* The model's scale length when scale_length is 0, else scale_length (m). */
double wind_turb_scale(const wind_turb_params *p);
/* MIL-F-8785C Fig. 7 σ (m/s) at altitude z (m) for probability of exceedance poe: linear in
 * altitude between the table's altitudes (500 ft .. 80000 ft, held outside), linear in
 * log10(poe) between its rows (1e-2 .. 1e-6).  NaN for poe outside [1e-6, 1e-2]. */
double wind_turb_sigma(double z, double poe);
/* One-sided transverse spectrum Φ_v (m²/s² per rad/m) at Ω (rad/m) for σ (m/s), L (m). */
double wind_turb_spectrum(wind_turb_model model, double sigma, double L, double omega);

/* A periodic realisation of unit σ on n samples (n a power of two, 4 .. WIND_TURB_MAX_
 * SAMPLES) spaced dz: u, v receive n values each, with E|DFT_k|² = (nπ/dz)·Φ_v(Ω_k) at
 * Ω_k = 2πk/(n dz), 0 < k < n/2, zero mean and no Nyquist term.  The building block of
 * wind_turbulence (exposed so tests can check the spectrum without window effects). */
int wind_turb_field(const wind_turb_params *p, size_t n, double dz, double *u, double *v,
                    wind_error *err);
/* Turbulence alone on bottom:step:top (σ(z) from the table or p->sigma).  WIND_OK,
 * WIND_EINVAL or WIND_ENOMEM. */
int wind_turbulence(const wind_turb_params *p, wind_profile **out, wind_error *err);
/* New profile: base evaluated on bottom:step:top plus the turbulence of p (base's metadata
 * and QC; its file lines are not kept).  WIND_OK, WIND_EINVAL or WIND_ENOMEM. */
int wind_profile_add_turbulence(const wind_profile *base, const wind_turb_params *p,
                                wind_profile **out, wind_error *err);

/* The library's PRNG: xoshiro256** (Blackman & Vigna 2018), state seeded from a 64-bit seed
 * by four splitmix64 outputs; documented in docs/wind.md. */
typedef struct {
    uint64_t s[4];
} wind_rng;
void wind_rng_seed(wind_rng *r, uint64_t seed);
uint64_t wind_rng_next(wind_rng *r);
/* Uniform in [0, 1) with 53 random bits. */
double wind_rng_uniform(wind_rng *r);
/* splitmix64 step (Steele, Lea, Flood 2014): advances *state, returns the next output. */
uint64_t wind_splitmix64(uint64_t *state);

#ifdef __cplusplus
}
#endif
#endif
