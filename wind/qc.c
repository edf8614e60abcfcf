/* The level builder every reader feeds, and the quality control of WINDS.md §3: value checks
 * as levels arrive, then at the end the below-ground rule, the height order (the longest
 * strictly increasing run of heights is kept, the earliest level winning a tie, so one
 * spurious height costs one level, not every level after it), gaps, surface note. */
#include "wind/internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

double wind_geometric_height(double h) { return WIND_EARTH_RADIUS * h / (WIND_EARTH_RADIUS - h); }

double wl_height(double h, int geo) { return geo ? wind_geometric_height(h) : h; }

int wl_build_init(wl_build *b, wind_profile *p, size_t cap, const wind_read_opts *o)
{
    memset(b, 0, sizeof *b);
    b->p = p;
    b->o = o;
    b->height_factor = 1.0;
    if (cap == 0) cap = 1;
    b->cap = cap;
    if (wl_profile_alloc(p, cap) != WIND_OK) return WIND_ENOMEM;
    p->n = 0;
    b->h_raw = malloc(cap * sizeof *b->h_raw);
    b->qc = malloc(cap);
    if (!b->h_raw || !b->qc) {
        wl_build_release(b);
        return WIND_ENOMEM;
    }
    p->qc.gap_threshold = o->gap_threshold;
    return WIND_OK;
}

void wl_build_release(wl_build *b)
{
    free(b->h_raw);
    free(b->qc);
    b->h_raw = NULL;
    b->qc = NULL;
}

static int count_read(wl_build *b)
{
    if (b->p->qc.levels_read >= WIND_MAX_LEVELS) return WIND_ETOOMANY;
    b->p->qc.levels_read++;
    return WIND_OK;
}

static int cmp_drop(const void *a, const void *b)
{
    const wind_drop *x = a, *y = b;
    return (x->line > y->line) - (x->line < y->line);
}

/* Counts drop d and keeps it among the first WIND_QC_MAX_DROPPED by line: the list grows to
 * twice the limit, then is sorted and cut back to it (drops arrive in line order within each
 * of the three passes of wl_finish, not across them), so memory stays bounded. */
static int push_drop(wind_qc *q, size_t *cap, const wind_drop *d)
{
    q->dropped_total++;
    q->dropped_by_reason[d->reason]++;
    if (q->n_dropped == 2 * WIND_QC_MAX_DROPPED) {
        qsort(q->dropped, q->n_dropped, sizeof *q->dropped, cmp_drop);
        q->n_dropped = WIND_QC_MAX_DROPPED;
    }
    if (q->n_dropped == *cap) {
        size_t nc = *cap ? *cap * 2 : 16;
        if (nc > 2 * WIND_QC_MAX_DROPPED) nc = 2 * WIND_QC_MAX_DROPPED;
        wind_drop *x = realloc(q->dropped, nc * sizeof *x);
        if (!x) return WIND_ENOMEM;
        q->dropped = x;
        *cap = nc;
    }
    q->dropped[q->n_dropped++] = *d;
    return WIND_OK;
}

static int add_drop(wl_build *b, size_t line, wind_drop_reason r, const char *field, double value,
                    double ref, size_t ref_line, const char *tb, const char *te)
{
    wind_drop d;
    memset(&d, 0, sizeof d);
    d.line = line;
    d.reason = r;
    d.field = field;
    d.value = value;
    d.ref = ref;
    d.ref_line = ref_line;
    if (tb) wl_copy(d.token, sizeof d.token, tb, te);
    return push_drop(&b->p->qc, &b->drop_cap, &d);
}

int wl_drop(wl_build *b, size_t line, wind_drop_reason r, const char *field, double value,
            double ref, const char *tb, const char *te)
{
    int rc = count_read(b);
    if (rc != WIND_OK) return rc;
    return add_drop(b, line, r, field, value, ref, 0, tb, te);
}

/* The value checks shared by every way of giving a wind; 1 if the level was dropped. */
static int check_wind(wl_build *b, size_t line, double speed, double dir, double spd_f, int *rc)
{
    *rc = WIND_OK;
    if (!isnan(dir) && (dir < 0 || dir > 360)) {
        *rc = add_drop(b, line, WIND_DROP_DIRECTION, "direction", dir, 0, 0, NULL, NULL);
        return 1;
    }
    if (speed < 0) {
        *rc = add_drop(b, line, WIND_DROP_SPEED_NEGATIVE, "speed", speed / spd_f, 0, 0, NULL, NULL);
        return 1;
    }
    if (speed > b->o->max_speed) {
        *rc = add_drop(b, line, WIND_DROP_SPEED_BOUND, "speed", speed / spd_f,
                       b->o->max_speed / spd_f, 0, NULL, NULL);
        return 1;
    }
    return 0;
}

static int push_level(wl_build *b, size_t line, double h_raw, double z, double u, double v,
                      double speed, double dir, int qc)
{
    wind_profile *p = b->p;
    if (p->n >= b->cap) return WIND_ETOOMANY; /* the reader sized cap from its line count */
    size_t i = p->n++;
    p->alt[i] = z;
    p->u[i] = u;
    p->v[i] = v;
    p->speed[i] = speed;
    p->direction[i] = dir;
    p->line[i] = line;
    b->h_raw[i] = h_raw;
    b->qc[i] = (unsigned char)qc;
    return WIND_OK;
}

int wl_level_polar(wl_build *b, size_t line, double h_raw, double z, double speed, double dir,
                   double spd_f, int qc)
{
    int rc = count_read(b);
    if (rc != WIND_OK) return rc;
    if (check_wind(b, line, speed, dir, spd_f, &rc)) return rc;
    double d = dir >= 360 ? dir - 360 : dir;
    double s = sin(d * WIND_DEG), c = cos(d * WIND_DEG);
    return push_level(b, line, h_raw, z, -speed * s, -speed * c, speed, d, qc);
}

int wl_level_uv(wl_build *b, size_t line, double h_raw, double z, double u, double v,
                double spd_f, int qc)
{
    int rc = count_read(b);
    if (rc != WIND_OK) return rc;
    double w = hypot(u, v);
    if (check_wind(b, line, w, NAN, spd_f, &rc)) return rc;
    return push_level(b, line, h_raw, z, u, v, w, wl_direction(u, v), qc);
}

int wl_level_head(wl_build *b, size_t line, double h_raw, double z, double head, double spd_f,
                  int qc)
{
    int rc = count_read(b);
    if (rc != WIND_OK) return rc;
    if (check_wind(b, line, fabs(head), NAN, spd_f, &rc)) return rc;
    /* a wind from 0° of speed head has headwind head for azimuth 0 (in_plane_only) */
    return push_level(b, line, h_raw, z, 0.0, -head, fabs(head), head >= 0 ? 0.0 : 180.0, qc);
}

int wl_note(wind_profile *p, size_t line, const char *fmt, ...)
{
    wind_qc *q = &p->qc;
    wind_note *x = realloc(q->notes, (q->n_notes + 1) * sizeof *x);
    if (!x) return WIND_ENOMEM;
    q->notes = x;
    wind_note *n = &x[q->n_notes++];
    n->line = line;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(n->text, sizeof n->text, fmt, ap);
    va_end(ap);
    return WIND_OK;
}

/* Keeps the longest strictly increasing subsequence of alt[0..n) (earliest index on ties):
 * keep[i] = 1 for kept levels.  len, tails, offs: scratch of n, n and n + 2 entries.
 * O(n log n): patience sorting for the lengths, then a backward walk that picks, at each
 * length, the earliest level of that length lying before and below the level chosen above
 * it.  Levels of one length have non-increasing heights in index order (a later, higher one
 * would have extended the earlier), so the candidates form a run found by binary search in
 * that length's list. */
static void longest_increasing(const double *alt, size_t n, unsigned char *keep, uint32_t *len,
                               uint32_t *tails, uint32_t *offs)
{
    size_t L = 0; /* tails[k] = index of the smallest tail of an increasing run of length k+1 */
    for (size_t i = 0; i < n; i++) {
        size_t lo = 0, hi = L;
        if (L > 0 && alt[tails[L - 1]] < alt[i]) lo = L; /* the usual case: a new top */
        else
            while (lo < hi) {
                size_t mid = (lo + hi) / 2;
                if (alt[tails[mid]] < alt[i]) lo = mid + 1;
                else hi = mid;
            }
        tails[lo] = (uint32_t)i;
        len[i] = (uint32_t)(lo + 1);
        if (lo == L) L++;
    }
    memset(keep, 0, n);
    if (L == 0) return;
    /* bucket the indices by length: bucket k is tails[offs[k] .. offs[k+1]), in index order */
    memset(offs, 0, (L + 2) * sizeof *offs);
    for (size_t i = 0; i < n; i++) offs[len[i] + 1]++;
    for (size_t k = 1; k <= L + 1; k++) offs[k] += offs[k - 1];
    for (size_t i = 0; i < n; i++) tails[offs[len[i]]++] = (uint32_t)i;
    for (size_t k = L + 1; k > 0; k--) offs[k] = offs[k - 1]; /* restore the starts */
    offs[0] = 0;
    size_t before = n;      /* the chosen level's index (candidates lie before it) */
    double above = INFINITY; /* and its height (candidates lie below it) */
    for (size_t need = L; need > 0; need--) {
        const uint32_t *b = tails + offs[need];
        size_t cnt = offs[need + 1] - offs[need], ub = 0, hi = cnt;
        while (ub < hi) { /* indices before `before`: the prefix [0, ub) */
            size_t mid = (ub + hi) / 2;
            if (b[mid] < before) ub = mid + 1;
            else hi = mid;
        }
        size_t lo = 0;
        hi = ub;
        while (lo < hi) { /* heights non-increasing: the first one below `above` */
            size_t mid = (lo + hi) / 2;
            if (alt[b[mid]] < above) hi = mid;
            else lo = mid + 1;
        }
        /* lo < ub: a level of length need ending below the chosen one exists by definition */
        keep[b[lo]] = 1;
        before = b[lo];
        above = alt[b[lo]];
    }
}

/* Level i moves down to slot m (compaction). */
static void move_level(wl_build *b, size_t m, size_t i)
{
    wind_profile *p = b->p;
    p->alt[m] = p->alt[i];
    p->u[m] = p->u[i];
    p->v[m] = p->v[i];
    p->speed[m] = p->speed[i];
    p->direction[m] = p->direction[i];
    p->line[m] = p->line[i];
    b->h_raw[m] = b->h_raw[i];
    b->qc[m] = b->qc[i];
}

int wl_finish(wl_build *b, wind_error *err)
{
    wind_profile *p = b->p;
    wind_qc *q = &p->qc;
    const wind_read_opts *o = b->o;
    size_t n = p->n;
    int rc = WIND_OK;
    uint32_t *len = NULL, *tails = NULL, *offs = NULL;
    unsigned char *keep = NULL;

    if (isfinite(o->station_elevation)) {
        if (isfinite(p->station_elevation) &&
            fabs(p->station_elevation - o->station_elevation) > WIND_GROUND_TOLERANCE &&
            p->heights == WIND_HEIGHTS_MSL) {
            rc = wl_note(p, 0, "station elevation %g m given; the file says %g m", o->station_elevation,
                         p->station_elevation);
            if (rc) goto fail;
        }
        p->station_elevation = o->station_elevation;
        p->station_elevation_source = WIND_ELEV_OPTION;
    }

    keep = malloc(n ? n : 1);
    len = malloc((n ? n : 1) * sizeof *len);
    tails = malloc((n ? n : 1) * sizeof *tails);
    offs = malloc((n + 2) * sizeof *offs);
    if (!keep || !len || !tails || !offs) {
        rc = WIND_ENOMEM;
        goto fail;
    }

    /* below ground */
    double elev = p->station_elevation;
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        if (isfinite(elev) && p->alt[i] < elev - WIND_GROUND_TOLERANCE) {
            double ref = p->heights == WIND_HEIGHTS_AGL ? 0.0 : elev / b->height_factor;
            rc = add_drop(b, p->line[i], WIND_DROP_BELOW_GROUND, "height", b->h_raw[i], ref, 0,
                          NULL, NULL);
            if (rc) goto fail;
            continue;
        }
        if (m != i) move_level(b, m, i);
        m++;
    }
    n = m;

    /* height order */
    longest_increasing(p->alt, n, keep, len, tails, offs);
    size_t last_kept = SIZE_MAX;
    m = 0;
    for (size_t i = 0; i < n; i++) {
        if (!keep[i]) {
            /* the kept level before it, else the next kept one */
            size_t r = last_kept;
            if (r == SIZE_MAX || p->alt[i] > p->alt[r]) {
                for (r = i + 1; r < n && !keep[r]; r++) {}
            }
            if (r >= n) r = last_kept; /* cannot happen with n kept >= 1; defensive */
            wind_drop_reason why = p->alt[i] == p->alt[r] ? WIND_DROP_DUPLICATE : WIND_DROP_ORDER;
            /* ref_line before line: "follows"; after it: "precedes" (wind_drop_message) */
            rc = add_drop(b, p->line[i], why, "height", b->h_raw[i], b->h_raw[r], p->line[r],
                          NULL, NULL);
            if (rc) goto fail;
            continue;
        }
        last_kept = m;
        if (m != i) move_level(b, m, i);
        m++;
    }
    p->n = n = m;
    q->levels_used = n;
    for (size_t i = 0; i < n; i++) {
        if (b->qc[i] == WL_QC_QUESTIONABLE) q->n_questionable++;
        else if (b->qc[i] == WL_QC_UNCHECKED) q->n_unchecked++;
    }

    /* gaps */
    size_t ngap = 0;
    for (size_t i = 1; i < n; i++)
        if (p->alt[i] - p->alt[i - 1] > o->gap_threshold) ngap++;
    if (ngap) {
        q->gaps = malloc(ngap * sizeof *q->gaps);
        if (!q->gaps) {
            rc = WIND_ENOMEM;
            goto fail;
        }
        for (size_t i = 1; i < n; i++)
            if (p->alt[i] - p->alt[i - 1] > o->gap_threshold)
                q->gaps[q->n_gaps++] = (wind_gap){p->alt[i - 1], p->alt[i], p->line[i - 1], p->line[i]};
    }

    /* a calm surface record under a strong wind */
    if (n >= 2 && p->speed[0] == 0) {
        for (size_t i = 1; i < n && p->alt[i] - p->alt[0] <= WIND_SURFACE_JUMP_HEIGHT; i++)
            if (p->speed[i] > WIND_SURFACE_JUMP) {
                rc = wl_note(p, p->line[0],
                             "the lowest level is calm (speed 0, direction 0) and line %zu, %.1f m "
                             "higher, has %.1f m/s: a calm surface record may mean 'not measured'",
                             p->line[i], p->alt[i] - p->alt[0], p->speed[i]);
                if (rc) goto fail;
                break;
            }
    }

    if (q->n_dropped > 1) qsort(q->dropped, q->n_dropped, sizeof *q->dropped, cmp_drop);
    if (q->n_dropped > WIND_QC_MAX_DROPPED) q->n_dropped = WIND_QC_MAX_DROPPED;

    /* give back what the drops left unused */
    if (n > 0 && n < b->cap / 2 + 1) {
        double **arr[5] = {&p->alt, &p->u, &p->v, &p->speed, &p->direction};
        for (int k = 0; k < 5; k++) {
            double *x = realloc(*arr[k], n * sizeof(double));
            if (x) *arr[k] = x;
        }
        size_t *l = realloc(p->line, n * sizeof *l);
        if (l) p->line = l;
    }

    if (n < 2) {
        char why[160] = "";
        size_t off = 0;
        for (int r = 0; r < WIND_DROP_COUNT && off < sizeof why; r++)
            if (q->dropped_by_reason[r])
                off += (size_t)snprintf(why + off, sizeof why - off, "%s%zu %s", off ? ", " : "",
                                        q->dropped_by_reason[r], wind_drop_phrase((wind_drop_reason)r));
        wl_set_error(err, WIND_ETOOFEW, 0, "%zu usable level%s of %zu read%s%s%s", n,
                     n == 1 ? "" : "s", q->levels_read, off ? " (dropped: " : "", why, off ? ")" : "");
        rc = WIND_ETOOFEW;
    }
fail:
    free(keep);
    free(len);
    free(tails);
    free(offs);
    wl_build_release(b);
    return rc;
}
