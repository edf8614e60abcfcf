/* flexascent campaign: one vehicle flown through many winds, and the statistics a loads engineer
 * draws from them (shared/LOADS.md §6, WINDS.md §5).  Schema: docs/campaign.md.
 *
 * Data flow:
 *   campaign JSON --camp_parse--> camp_campaign (the base job parsed once, member sources,
 *                                 azimuths, settings)
 *   camp_campaign --camp_run(threads, shard)--> camp_doc (one row per member, the design
 *                                 envelope, the flights kept)
 *   camp_doc... --camp_merge--> camp_doc;  camp_doc --camp_doc_json--> result text (with the
 *                                 statistics when the document holds every member)
 *
 * A member is one flight: an item of a member source (an explicit wind, a synthetic
 * realisation, one profile of a pair) flown at one of the campaign's azimuths.  Member index
 * m = item * n_azimuths + azimuth index, items numbered through the sources in order.  Nothing
 * depends on the thread count or the sharding: random members draw from a seed hashed from
 * (campaign seed, source seed, item index), rows are kept by index, and the statistics are
 * computed from the rows sorted by index.
 *
 * Uses api/, wind/ and engine/.  Thread-safe: a camp_campaign is read-only once parsed.
 */
#ifndef FLEXASCENT_CAMPAIGN_H
#define FLEXASCENT_CAMPAIGN_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "../api/api.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- limits and defaults (their one home; docs/campaign.md quotes them) ------------------ */
#define CAMP_MAX_MEMBERS 10000000   /* items x azimuths */
#define CAMP_MAX_AZIMUTHS 360
#define CAMP_MAX_SOURCES 64         /* entries of "members" */
#define CAMP_MAX_THREADS 256
#define CAMP_NAME_MAX 64            /* member names, including the NUL */
#define CAMP_DEFAULT_WORST 5        /* outputs.worst: flights kept of the worst members */
#define CAMP_MAX_WORST 100
#define CAMP_MAX_KEEP 100           /* outputs.flights: members whose flight is kept on request */
#define CAMP_DEFAULT_BOOTSTRAP 1000 /* outputs.bootstrap: resamples for confidence intervals */
#define CAMP_MAX_BOOTSTRAP 100000
#define CAMP_P_DESIGN 0.99865       /* the "3 sigma" design probability */
/* The design value is the empirical quantile only when the sample reaches that far: the
 * type-7 quantile at p interpolates between the two largest values unless n (1 - p) >= 1,
 * i.e. n >= 741; below that the fitted Gumbel value is the design value. */
#define CAMP_EMPIRICAL_MIN_N 741

/* synthetic members (turbulence realisations of the wind library on the base wind) */
#define CAMP_MAX_SYNTHETIC 1000000
#define CAMP_TURB_TOP_M 30000.0         /* top of the generated field above launch, m */
#define CAMP_TURB_SPACING_M 30.0        /* level spacing (m): shortest wavelength 60 m, the short end
                                         * of the gust band tuned to bending modes (WINDS.md §4);
                                         * finer spacing costs integrator steps at every level */
/* design-wind sweeps: NASA synthetic profile x 1-cos gust wavelength x direction */
#define CAMP_MAX_DESIGN 100000          /* cases of one sweep */

/* ---- seeds --------------------------------------------------------------------------------- */
/* A seed from two values (order matters): the wind library's splitmix64 of a ^ splitmix64(b). */
uint64_t camp_seed_mix(uint64_t a, uint64_t b);

/* ---- statistics primitives (campaign/stats.c; public for tests and the daemon) ------------ */
/* Hyndman & Fan (1996) type 7 quantile of sorted[0..n-1] (n >= 1) at p in [0, 1]:
 * h = (n - 1) p, Q = x[floor h] + (h - floor h) (x[floor h + 1] - x[floor h]). */
double camp_quantile7(const double *sorted, size_t n, double p);
/* Wilson score interval of k successes in n trials (n >= 1) at normal deviate z. */
void camp_wilson(size_t k, size_t n, double z, double *lo, double *hi);
/* Standard normal quantile Phi^-1(p), 0 < p < 1 (bisection on erfc, to round-off). */
double camp_normal_quantile(double p);
/* Gumbel (largest-value) fit by the method of moments: beta = s sqrt(6) / pi,
 * mu = mean - gamma beta (s: sample standard deviation, n - 1).  Returns 0, or -1 when
 * n < 2.  Quantile: mu - beta ln(-ln p). */
int camp_gumbel_moments(const double *x, size_t n, double *mu, double *beta);

/* ---- the campaign -------------------------------------------------------------------------- */
typedef struct camp_campaign camp_campaign;

/* Parse and validate a campaign (docs/campaign.md).  Every problem is appended to issues with
 * its JSON path ("base.vehicle.length", "members[1].synthetic.count", "azimuths[2]").  Returns
 * FA_OK and *out; FA_ESPEC (issues added); FA_ENOMEM.  *out is NULL on failure.  Free with
 * camp_free.  Paths of files named in the spec are not read here (the text is given). */
int camp_parse(const char *json, size_t len, camp_campaign **out, api_issues *issues);
void camp_free(camp_campaign **pp);

/* The integrator of the example campaign's base: the example flight's (`flexascent example`,
 * the paper's step doubling rk4-richardson) with this method at the same tolerances.  A
 * campaign flies each member as its base says (a member re-flown alone equals its row), so
 * the method is the study's choice, made here for the example: over the members of a
 * campaign dopri5 at rtol 1e-6 gives peak moments within 0.002 % of a dopri5 1e-9 reference
 * (rk4-richardson 0.0004 %), far inside the campaign's sampling scatter, at 55-65 % of the
 * cost per member (6 RHS evaluations per step, not 11; docs/campaign.md "Speed"). */
#define CAMP_EXAMPLE_METHOD "dopri5"

/* A runnable campaign of the example vehicle (`flexascent campaign example`, the daemon's
 * process description): 20 turbulence realisations at two azimuths, the base the example
 * flight with integration.method CAMP_EXAMPLE_METHOD.  malloc'd text ending in a newline;
 * NULL on no memory. */
char *camp_example_json(void);

/* Number of members (items x azimuths). */
size_t camp_member_count(const camp_campaign *c);
/* The base job (borrowed, valid until camp_free). */
const api_job *camp_base(const camp_campaign *c);

/* The job spec of member `index` as JSON text (the base as run with the member's wind as a
 * headwind table, no rigid comparison), to fly it alone with `flexascent run`.  malloc'd
 * (free()); NULL on a bad index or no memory. */
char *camp_member_spec_json(const camp_campaign *c, size_t index);

/* ---- running ------------------------------------------------------------------------------ */
typedef struct {
    unsigned threads;        /* worker threads, 1..CAMP_MAX_THREADS */
    unsigned shard_index;    /* this process runs the members m with m % shard_count == */
    unsigned shard_count;    /*   shard_index; 0 <= shard_index < shard_count */
    void (*progress)(size_t done, size_t total, void *ud); /* may be NULL; called under a lock */
    void *progress_ud;
    const atomic_int *cancel; /* may be NULL; nonzero stops the run (FA_CANCELLED) */
    /* may be NULL; skip[m] nonzero (m < camp_member_count): member m is not flown (it is held
     * elsewhere: the daemon's stored members after a restart) */
    const unsigned char *skip;
    /* may be NULL: called as each member finishes (from the thread that flew it, outside the
     * run's lock) with that member alone as a document: camp_doc_json of a one-member
     * document holding its row, its envelope along the body and, when it is among the worst
     * so far or asked for in outputs.flights, its flight.  Every member of the final worst
     * comes with its flight (it was among the worst of what had finished when it finished),
     * so camp_assemble of all the members' documents equals the one-process document.  A
     * nonzero return stops the run (FA_EINVAL, err "member"). */
    int (*member_done)(size_t index, const char *doc, size_t len, void *ud);
    void *member_ud;
} camp_run_opts;

void camp_run_opts_init(camp_run_opts *o); /* 1 thread, shard 0 of 1 */

typedef struct camp_doc camp_doc;

/* Fly the members of this shard.  Returns FA_OK with *out (failed flights are rows with their
 * status, not errors), FA_CANCELLED, FA_EINVAL (bad options; err names the field) or
 * FA_ENOMEM.  Free with camp_doc_free. */
int camp_run(const camp_campaign *c, const camp_run_opts *o, camp_doc **out, fa_error *err);

/* The result document (docs/campaign.md) as JSON text, malloc'd (free()); NULL on no memory.
 * The statistics are written only when the document holds every member. */
char *camp_doc_json(const camp_doc *d);

/* Read a document written by camp_doc_json back (for merging).  Returns FA_OK or FA_ESPEC /
 * FA_ENOMEM with issues. */
int camp_doc_parse(const char *json, size_t len, camp_doc **out, api_issues *issues);

/* Combine shard documents of one campaign into one.  Checks that they come from the same
 * campaign and shard count and that no member is missing or duplicated (issues name the
 * shard by its position in the list).  Returns FA_OK, FA_ESPEC or FA_ENOMEM. */
int camp_merge(const camp_doc *const *shards, size_t n, camp_doc **out, api_issues *issues);

/* Combine one-member documents (camp_run_opts.member_done), or any documents of one campaign
 * that together hold every member once, whatever their shards, into the complete document
 * (rows by index, the envelope, the worst members' flights; statistics when written).  Timing:
 * the documents' CPU time summed; wall time and threads as camp_doc_set_timing sets them.
 * Returns FA_OK, FA_ESPEC (issues: another campaign, a member missing or repeated) or
 * FA_ENOMEM. */
int camp_assemble(const camp_doc *const *docs, size_t n, camp_doc **out, api_issues *issues);
void camp_doc_set_timing(camp_doc *d, double wall_seconds, unsigned threads);

/* The member table as CSV (docs/results.md "Campaign member table"): a header row, then one
 * row per member by index; numbers shortest-exact, empty where null.  malloc'd; NULL on no
 * memory. */
char *camp_doc_csv(const camp_doc *d);

/* An upper bound (bytes) of the campaign's result document: the member rows and their
 * statistics, plus the flights kept (outputs.worst + outputs.flights, each bounded by
 * api_result_size_bound of the base).  *path names the member that sets most of it
 * ("members", "outputs.worst" or "outputs.flights"). */
double camp_result_size_bound(const camp_campaign *c, const char **path);

/* The document as the renderer's campaign figures read it (render/render.h): fills *out,
 * which borrows from d (keep d until camp_plot_free).  FA_OK or FA_ENOMEM. */
struct render_campaign;
int camp_doc_plot(const camp_doc *d, struct render_campaign *out);
void camp_plot_free(struct render_campaign *p);

/* Members held / members of the campaign. */
size_t camp_doc_rows(const camp_doc *d);
size_t camp_doc_members(const camp_doc *d);
void camp_doc_free(camp_doc **pp);

#ifdef __cplusplus
}
#endif
#endif
