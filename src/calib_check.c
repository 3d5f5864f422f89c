/* calib_check.c - the session's entry checks.
 *
 * Every public call checks what it will read before it reads it: the
 * session struct (its fields against what zcal_calib_init() and the library
 * ever write there, and the pointers against each other), the view records
 * it touches (counts within the limits, so every index derived from them
 * stays inside the workspace; known flag bits; the outlier mask against its
 * count; stored values finite and image points inside the image) and the
 * options. A session or workspace written from outside therefore gives
 * ZCAL_ERR_CORRUPT (or ZCAL_ERR_STATE when it was never initialised), never
 * an access outside the workspace. Nothing here computes a result: only
 * comparisons (and the aspect ratio of a guess, to judge it).
 */
#include "calib.h"

#include "linalg.h"
#include "zhang.h"

/* Every field of s->priv against what the library writes there (calib.h);
 * only the pointers cannot be checked beyond their consistency with each other. */
zcal_status zcal_calib_session_check(const zcal_calib *s)
{
    const zcal_calib *t = s;
    const int grid = t->priv.grid_cols != 0u;
    if (t->priv.magic != ZCAL_SESSION_MAGIC) {
        return ZCAL_ERR_STATE;
    }
    if (t->priv.max_views < 1u || t->priv.max_views > ZCAL_MAX_VIEWS || t->priv.max_points < 4u ||
        t->priv.max_points > ZCAL_MAX_POINTS_PER_VIEW || t->priv.n_views > t->priv.max_views ||
        t->priv.width < 1u || t->priv.width > ZCAL_MAX_IMAGE_SIZE || t->priv.height < 1u ||
        t->priv.height > ZCAL_MAX_IMAGE_SIZE || t->priv.stage > ZCAL_STAGE_REFINED ||
        t->priv.global == 0 || t->priv.reals_per_point != (grid ? 2u : 4u) ||
        t->priv.view_stride != ZCAL_WS_VIEW_BYTES(t->priv.max_points, t->priv.reals_per_point) ||
        t->priv.views != t->priv.global + sizeof(zcal_real) * ZCAL_WS_GLOBAL_REALS ||
        (t->priv.start_flags & ~ZCAL_FLAG_USE_GUESS) != 0u || t->priv.starts > ZCAL_MAX_STARTS ||
        (uint32_t)t->priv.init > (uint32_t)ZCAL_INIT_RADIAL) {
        return ZCAL_ERR_CORRUPT;
    }
    if (grid ? (t->priv.grid_rows < 2u || t->priv.grid_cols < 2u ||
                (uint64_t)t->priv.grid_cols * t->priv.grid_rows > t->priv.max_points ||
                !zfinite(t->priv.grid_pitch) || !(t->priv.grid_pitch > ZR(0)))
             : (t->priv.grid_rows != 0u || t->priv.grid_pitch != ZR(0))) {
        return ZCAL_ERR_CORRUPT;
    }
    if (t->priv.stage != ZCAL_STAGE_VIEWS &&
        (t->priv.init == ZCAL_INIT_NONE || !zcal_camera_finite(&t->priv.camera) ||
         !zfinite(t->priv.init_rms) ||
         !(t->priv.init_rms >= ZR(0)) || !zfinite(t->priv.structure))) {
        return ZCAL_ERR_CORRUPT;
    }
    return ZCAL_OK;
}

/* Number of bits set in b. */
static uint32_t bits_set(unsigned char b)
{
    uint32_t n = 0;
    unsigned k;
    for (k = 0; k < 8u; ++k) {
        n += ((unsigned)b >> k) & 1u;
    }
    return n;
}

/* View record i's header: a point count within the session's limits (so
 * every index derived from it stays inside the record), known flag bits,
 * outlier and used counts within the point count. O(1). */
static zcal_status view_header_check(const zcal_calib *s, uint32_t i)
{
    const view_hdr *h = zcal_view_hdr(s, i);
    const uint32_t known = ZCAL_VIEW_REJECTED | VIEW_H_VALID;
    if (h->n < 4u || h->n > s->priv.max_points ||
        (s->priv.grid_cols != 0u && h->n != s->priv.grid_cols * s->priv.grid_rows) ||
        (h->flags & ~known) != 0u ||
        h->outliers > h->n || h->used > h->n) {
        return ZCAL_ERR_CORRUPT;
    }
    return ZCAL_OK;
}

/* What zcal_calib_view() reads: the header, and with an estimate the pose
 * and the sum of squares finite. O(1). */
static zcal_status view_result_check(const zcal_calib *s, uint32_t i)
{
    const zcal_real *r = zcal_view_reals(s, i);
    zcal_status st = view_header_check(s, i);
    if (st == ZCAL_OK && s->priv.stage != ZCAL_STAGE_VIEWS &&
        (!zcal_all_finite(r + VIEW_R_POSE, ZCAL_POSE_REALS) || !(r[VIEW_R_SSE] >= ZR(0)) ||
         !zfinite(r[VIEW_R_SSE]))) {
        st = ZCAL_ERR_CORRUPT;
    }
    return st;
}

/* The outlier mask agrees with its count, and no bit lies past the last point. */
static zcal_status view_mask_check(const zcal_calib *s, uint32_t i)
{
    const view_hdr *h = zcal_view_hdr(s, i);
    const unsigned char *mask = zcal_view_mask(s, i);
    const uint32_t nbytes = (h->n + 7u) / 8u;
    uint32_t j, set = 0;
    for (j = 0; j < nbytes; ++j) {
        set += bits_set(mask[j]);
    }
    return (set == h->outliers && (mask[nbytes - 1u] >> (h->n - 8u * (nbytes - 1u))) == 0u)
               ? ZCAL_OK
               : ZCAL_ERR_CORRUPT;
}

/* The stored points: image points finite and inside the image, board
 * points finite; and a stored homography finite. */
static zcal_status view_points_check(const zcal_calib *s, uint32_t i)
{
    const view_hdr *h = zcal_view_hdr(s, i);
    const zcal_point2 *img = zcal_view_image(s, i);
    const zcal_real umax = (zcal_real)s->priv.width - ZR(0.5);
    const zcal_real vmax = (zcal_real)s->priv.height - ZR(0.5);
    uint32_t j;
    for (j = 0; j < h->n; ++j) {
        if (!(img[j].x >= ZR(-0.5) && img[j].x <= umax && img[j].y >= ZR(-0.5) &&
              img[j].y <= vmax)) {
            return ZCAL_ERR_CORRUPT; /* NaN fails too */
        }
    }
    if (s->priv.grid_cols == 0u && !zcal_all_finite(&zcal_view_board(s, i)->x, 2u * h->n)) {
        return ZCAL_ERR_CORRUPT;
    }
    if ((h->flags & VIEW_H_VALID) != 0u && !zcal_all_finite(zcal_view_reals(s, i) + VIEW_R_H, 9u)) {
        return ZCAL_ERR_CORRUPT;
    }
    return ZCAL_OK;
}

/* View record i against everything add_view and the solver write there. A
 * stray write into the workspace gives ZCAL_ERR_CORRUPT, never an access
 * outside it; values it cannot tell from the library's own (a point moved
 * within the image) give some other documented status or another answer. */
static zcal_status view_check(const zcal_calib *s, uint32_t i)
{
    zcal_status st = view_result_check(s, i);
    if (st == ZCAL_OK) {
        st = view_mask_check(s, i);
    }
    if (st == ZCAL_OK) {
        st = view_points_check(s, i);
    }
    return st;
}

/* The session and every view record. */
static zcal_status workspace_check(const zcal_calib *s)
{
    uint32_t i;
    zcal_status st = zcal_calib_session_check(s);
    for (i = 0; st == ZCAL_OK && i < s->priv.n_views; ++i) {
        st = view_check(s, i);
    }
    return st;
}

/* The options: known model and flags, finite and in-range values, a usable
 * guess where the flags read it (calib.h); then whether this build has what
 * they ask for (ZCAL_WITH_ROBUST). */
static zcal_status options_check(const zcal_options *opt)
{
    const uint32_t known = ZCAL_FLAG_SKEW | ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT |
                           ZCAL_FLAG_USE_GUESS | ZCAL_FLAG_ROBUST | ZCAL_FLAG_NO_DIST_CHECK;
    if (opt->dist != ZCAL_DIST_NONE && opt->dist != ZCAL_DIST_K1 && opt->dist != ZCAL_DIST_K1K2 &&
        opt->dist != ZCAL_DIST_K1K2P1P2 && opt->dist != ZCAL_DIST_K1K2P1P2K3) {
        return ZCAL_ERR_ARG;
    }
    if ((opt->flags & ~known) != 0u || opt->max_iterations < 1u ||
        opt->max_iterations > ZCAL_LM_HARD_MAX_ITER) {
        return ZCAL_ERR_ARG;
    }
    if (!zfinite(opt->ftol) || !zfinite(opt->xtol) || !zfinite(opt->gtol) ||
        !zfinite(opt->robust_k) || !zfinite(opt->weak_focal) || !zfinite(opt->weak_center) ||
        !zfinite(opt->retry_rms)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (opt->ftol < ZR(0) || opt->xtol < ZR(0) || opt->gtol < ZR(0) ||
        opt->weak_focal < ZR(0) || opt->weak_center < ZR(0) || opt->retry_rms < ZR(0) ||
        ((opt->flags & ZCAL_FLAG_ROBUST) != 0u &&
         (!(opt->robust_k >= ZR(2)) || opt->robust_rounds < 1u || opt->robust_rounds > 100u))) {
        return ZCAL_ERR_ARG;
    }
    if ((opt->flags &
         (ZCAL_FLAG_USE_GUESS | ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT)) != 0u) {
        const zcal_camera *g = &opt->guess;
        const int need_guess = (opt->flags & ZCAL_FLAG_USE_GUESS) != 0u;
        if (!zfinite(g->fx) || !zfinite(g->fy) || !zfinite(g->cx) || !zfinite(g->cy) ||
            !zfinite(g->skew) || !zcal_all_finite(g->dist, ZCAL_DIST_TERMS)) {
            return ZCAL_ERR_NONFINITE;
        }
        if (need_guess && (!(g->fx > ZR(0)) || !(g->fy > ZR(0)))) {
            return ZCAL_ERR_ARG;
        }
        if ((opt->flags & ZCAL_FLAG_FIX_ASPECT) != 0u && g->fx > ZR(0) && g->fy > ZR(0) &&
            !zcal_aspect_usable(g->fx / g->fy)) {
            return ZCAL_ERR_ARG; /* a ratio whose square over- or underflows */
        }
    }
#if !ZCAL_WITH_ROBUST
    if ((opt->flags & ZCAL_FLAG_ROBUST) != 0u) {
        return ZCAL_ERR_NOT_BUILT; /* valid options, but this build has no robust rounds */
    }
#endif
    return ZCAL_OK;
}

zcal_status zcal_calib_view_query_check(const zcal_calib *s, uint32_t i, const void *out,
                                        int with_result)
{
    zcal_status st;
    if (s == 0 || out == 0) {
        return ZCAL_ERR_NULL;
    }
    st = zcal_calib_session_check(s);
    if (st != ZCAL_OK) {
        return st;
    }
    if (s->priv.stage == ZCAL_STAGE_VIEWS) {
        return ZCAL_ERR_STATE;
    }
    if (i >= s->priv.n_views) {
        return ZCAL_ERR_ARG;
    }
    return with_result ? view_result_check(s, i) : view_header_check(s, i);
}

zcal_status zcal_calib_call_check(const zcal_calib *s, const zcal_options *opt,
                                  const zcal_result *res, int need_estimate)
{
    zcal_status st;
    if (s == 0 || opt == 0 || res == 0) {
        return ZCAL_ERR_NULL;
    }
    st = workspace_check(s);
    if (st != ZCAL_OK) {
        return st;
    }
    if (need_estimate && s->priv.stage == ZCAL_STAGE_VIEWS) {
        return ZCAL_ERR_STATE;
    }
    return options_check(opt);
}
