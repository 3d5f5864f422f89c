/* calib.c - the calibration session: workspace, views, and the pipeline
 * (homographies -> closed form -> extrinsics -> k1 k2 -> LM -> checks). */
#include "session.h"

#include <string.h>

#include "lens.h"
#include "linalg.h"
#include "refine.h"
#include "start.h"
#include "robust.h"
#include "zhang.h"

/* Session stages (zcal_calib.priv.stage). */
#define STAGE_VIEWS 0u   /* views only: no estimate */
#define STAGE_INIT 1u    /* initialised: intrinsics, poses, k1 k2 */
#define STAGE_REFINED 2u /* refined by the LM */

/* Most starts one solve tries (see make_attempts). */
#define MAX_ATTEMPTS 4u

/* The public size constants must describe the private layout exactly. */
typedef char zcal_check_global[(sizeof(zcal_ws_global) ==
                                 ZCAL_WS_GLOBAL_REALS * sizeof(zcal_real)) ? 1 : -1];
typedef char zcal_check_hdr[(sizeof(view_hdr) == ZCAL_WS_VIEW_HEADER) ? 1 : -1];
typedef char zcal_check_point[(sizeof(zcal_point2) == 2u * sizeof(zcal_real)) ? 1 : -1];
typedef char zcal_check_lm[(VIEW_R_E + 6u == ZCAL_WS_VIEW_REALS) ? 1 : -1];

static void zero_camera(zcal_camera *c)
{
    unsigned k;
    c->fx = c->fy = c->cx = c->cy = c->skew = ZR(0);
    for (k = 0; k < 5; ++k) {
        c->dist[k] = ZR(0);
    }
    c->valid_radius = ZR(0);
}

size_t zcal_workspace_bytes(uint32_t max_views, uint32_t max_points, int grid)
{
    const size_t k = grid ? 2u : 4u;
    size_t per;
    if (max_views < 1u || max_views > ZCAL_MAX_VIEWS || max_points < 4u ||
        max_points > ZCAL_MAX_POINTS_PER_VIEW) {
        return 0;
    }
    /* With both limits at most 65535 none of this can overflow a 32-bit
     * size_t except the final product, which is checked. */
    per = ZCAL_WS_VIEW_BYTES(max_points, k);
    if (per > ((size_t)-1 - ZCAL_WS_ALIGN - sizeof(zcal_real) * ZCAL_WS_GLOBAL_REALS) /
                  (size_t)max_views) {
        return 0;
    }
    return ZCAL_WS_ALIGN + sizeof(zcal_real) * ZCAL_WS_GLOBAL_REALS + (size_t)max_views * per;
}

void zcal_options_default(zcal_options *opt)
{
    unsigned k;
    if (opt == 0) {
        return;
    }
    opt->dist = ZCAL_DIST_K1K2P1P2K3;
    opt->flags = 0;
    opt->guess.fx = opt->guess.fy = ZR(0);
    opt->guess.cx = opt->guess.cy = opt->guess.skew = ZR(0);
    for (k = 0; k < 5; ++k) {
        opt->guess.dist[k] = ZR(0);
    }
    opt->guess.valid_radius = ZR(0);
    opt->max_iterations = ZCAL_LM_DEFAULT_MAX_ITER;
#ifdef ZCAL_REAL_FLOAT
    opt->ftol = ZR(1e-7);
    opt->xtol = ZR(1e-6);
    opt->gtol = ZR(1e-6);
#else
    opt->ftol = ZR(1e-12);
    opt->xtol = ZR(1e-11);
    opt->gtol = ZR(1e-12);
#endif
    opt->robust_k = ZR(4);
    opt->robust_rounds = 4;
    opt->weak_focal = ZR(0.01);
    opt->weak_center = ZR(0.01);
    opt->retry_rms = ZR(1);
}

zcal_status zcal_calib_init(zcal_calib *s, const zcal_calib_config *cfg, void *ws, size_t bytes)
{
    zcal_calib t;
    size_t need;
    uintptr_t base;
    if (s == 0 || cfg == 0 || ws == 0) {
        return ZCAL_ERR_NULL;
    }
    if (cfg->image_width == 0u || cfg->image_height == 0u ||
        cfg->image_width > ZCAL_MAX_IMAGE_SIZE || cfg->image_height > ZCAL_MAX_IMAGE_SIZE) {
        return ZCAL_ERR_ARG;
    }
    if (cfg->grid != 0) {
        if (!zfinite(cfg->grid->pitch)) {
            return ZCAL_ERR_NONFINITE;
        }
        if (cfg->grid->cols < 2u || cfg->grid->rows < 2u || !(cfg->grid->pitch > ZR(0)) ||
            (uint64_t)cfg->grid->cols * cfg->grid->rows > cfg->max_points) {
            return ZCAL_ERR_ARG;
        }
    }
    need = zcal_workspace_bytes(cfg->max_views, cfg->max_points, cfg->grid != 0);
    if (need == 0u) {
        return ZCAL_ERR_ARG;
    }
    if (bytes < need) {
        return ZCAL_ERR_WORKSPACE_TOO_SMALL;
    }
    base = ((uintptr_t)ws + (ZCAL_WS_ALIGN - 1u)) & ~(uintptr_t)(ZCAL_WS_ALIGN - 1u);
    (void)memset(&t, 0, sizeof t); /* padding too: the session compares bytewise */
    t.priv.magic = ZCAL_SESSION_MAGIC;
    t.priv.max_views = cfg->max_views;
    t.priv.max_points = cfg->max_points;
    t.priv.n_views = 0;
    t.priv.width = cfg->image_width;
    t.priv.height = cfg->image_height;
    t.priv.grid_cols = cfg->grid != 0 ? cfg->grid->cols : 0u;
    t.priv.grid_rows = cfg->grid != 0 ? cfg->grid->rows : 0u;
    t.priv.grid_pitch = cfg->grid != 0 ? cfg->grid->pitch : ZR(0);
    t.priv.stage = STAGE_VIEWS;
    t.priv.reals_per_point = cfg->grid != 0 ? 2u : 4u;
    t.priv.view_stride = ZCAL_WS_VIEW_BYTES(cfg->max_points, t.priv.reals_per_point);
    t.priv.global = (unsigned char *)base;
    t.priv.views = t.priv.global + sizeof(zcal_real) * ZCAL_WS_GLOBAL_REALS;
    zero_camera(&t.priv.camera);
    t.priv.init = ZCAL_INIT_NONE;
    t.priv.init_rms = ZR(0);
    (void)memcpy(s, &t, sizeof t); /* bytewise: padding included */
    return ZCAL_OK;
}

/* Is the session struct one zcal_calib_init() made and the library kept up?
 * ZCAL_ERR_STATE when it was never initialised, ZCAL_ERR_CORRUPT when a field
 * holds what the library never writes. Only the pointers cannot be checked
 * beyond their consistency with each other. */
static zcal_status session_check(const zcal_calib *s)
{
    const zcal_calib *t = s;
    const int grid = t->priv.grid_cols != 0u;
    if (t->priv.magic != ZCAL_SESSION_MAGIC) {
        return ZCAL_ERR_STATE;
    }
    if (t->priv.max_views < 1u || t->priv.max_views > ZCAL_MAX_VIEWS || t->priv.max_points < 4u ||
        t->priv.max_points > ZCAL_MAX_POINTS_PER_VIEW || t->priv.n_views > t->priv.max_views ||
        t->priv.width < 1u || t->priv.width > ZCAL_MAX_IMAGE_SIZE || t->priv.height < 1u ||
        t->priv.height > ZCAL_MAX_IMAGE_SIZE || t->priv.stage > STAGE_REFINED ||
        t->priv.global == 0 || t->priv.reals_per_point != (grid ? 2u : 4u) ||
        t->priv.view_stride != ZCAL_WS_VIEW_BYTES(t->priv.max_points, t->priv.reals_per_point) ||
        t->priv.views != t->priv.global + sizeof(zcal_real) * ZCAL_WS_GLOBAL_REALS ||
        (t->priv.start_flags & ~ZCAL_FLAG_USE_GUESS) != 0u || t->priv.starts > MAX_ATTEMPTS ||
        (uint32_t)t->priv.init > (uint32_t)ZCAL_INIT_RADIAL) {
        return ZCAL_ERR_CORRUPT;
    }
    if (grid ? (t->priv.grid_rows < 2u || t->priv.grid_cols < 2u ||
                (uint64_t)t->priv.grid_cols * t->priv.grid_rows > t->priv.max_points ||
                !zfinite(t->priv.grid_pitch) || !(t->priv.grid_pitch > ZR(0)))
             : (t->priv.grid_rows != 0u || t->priv.grid_pitch != ZR(0))) {
        return ZCAL_ERR_CORRUPT;
    }
    if (t->priv.stage != STAGE_VIEWS &&
        (t->priv.init == ZCAL_INIT_NONE || !zcal_camera_finite(&t->priv.camera) ||
         !zfinite(t->priv.init_rms) ||
         !(t->priv.init_rms >= ZR(0)) || !zfinite(t->priv.structure))) {
        return ZCAL_ERR_CORRUPT;
    }
    return ZCAL_OK;
}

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
    if (h->n < 4u || h->n > s->priv.max_points ||
        (s->priv.grid_cols != 0u && h->n != s->priv.grid_cols * s->priv.grid_rows) ||
        (h->flags & ~(uint32_t)(ZCAL_VIEW_REJECTED | VIEW_H_VALID)) != 0u ||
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
    if (st == ZCAL_OK && s->priv.stage != STAGE_VIEWS &&
        (!zcal_all_finite(r + VIEW_R_POSE, 6u) || !(r[VIEW_R_SSE] >= ZR(0)) ||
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
    zcal_status st = session_check(s);
    for (i = 0; st == ZCAL_OK && i < s->priv.n_views; ++i) {
        st = view_check(s, i);
    }
    return st;
}

uint32_t zcal_calib_view_count(const zcal_calib *s)
{
    return (s != 0 && session_check(s) == ZCAL_OK) ? s->priv.n_views : 0u;
}

zcal_status zcal_calib_add_view(zcal_calib *s, const zcal_point2 *board, const zcal_point2 *image,
                                uint32_t n, zcal_homography_info *info)
{
    const int grid = s != 0 && s->priv.grid_cols != 0u;
    zcal_real H[9];
    zcal_board_src bs;
    zcal_homography_info hi;
    zcal_status st;
    uint32_t i, j;
    if (s == 0 || image == 0 || (!grid && board == 0)) {
        return ZCAL_ERR_NULL;
    }
    st = session_check(s);
    if (st != ZCAL_OK) {
        return st;
    }
    if ((grid && board != 0) || n > s->priv.max_points ||
        (grid && n != s->priv.grid_cols * s->priv.grid_rows)) {
        return ZCAL_ERR_ARG;
    }
    if (s->priv.n_views >= s->priv.max_views) {
        return ZCAL_ERR_TOO_MANY_VIEWS;
    }
    if (grid) {
        bs.pts = 0;
        bs.cols = s->priv.grid_cols;
        bs.pitch = s->priv.grid_pitch;
    } else {
        zcal_board_src_points(&bs, board);
    }
    st = zcal_homography_check_points(&bs, image, n);
    if (st != ZCAL_OK) {
        return st;
    }
    for (i = 0; i < n; ++i) { /* pixel centres: the image spans [-0.5, size - 0.5] */
        if (image[i].x < ZR(-0.5) || image[i].y < ZR(-0.5) ||
            image[i].x > (zcal_real)s->priv.width - ZR(0.5) ||
            image[i].y > (zcal_real)s->priv.height - ZR(0.5)) {
            return ZCAL_ERR_OUTSIDE_IMAGE;
        }
    }
    st = zcal_homography_fit(&bs, image, n, H, &hi); /* points checked above */
    if (st != ZCAL_OK) {
        return st;
    }
    i = s->priv.n_views;
    {
        view_hdr *h = zcal_view_hdr(s, i);
        zcal_real *r = zcal_view_reals(s, i);
        zcal_point2 *img = zcal_view_image(s, i);
        unsigned char *mask = zcal_view_mask(s, i);
        h->n = n;
        h->flags = VIEW_H_VALID;
        h->outliers = 0;
        h->used = n;
        for (j = 0; j < ZCAL_WS_VIEW_REALS; ++j) {
            r[j] = ZR(0);
        }
        for (j = 0; j < 9; ++j) {
            r[VIEW_R_H + j] = H[j];
        }
        for (j = 0; j < n; ++j) {
            img[j] = image[j];
        }
        if (!grid) {
            zcal_point2 *bd = zcal_view_board(s, i);
            for (j = 0; j < n; ++j) {
                bd[j] = board[j];
            }
        }
        for (j = 0; j < (n + 7u) / 8u; ++j) {
            mask[j] = 0;
        }
    }
    s->priv.n_views = i + 1u;
    s->priv.stage = STAGE_VIEWS; /* the new view has no pose yet */
    if (info != 0) {
        *info = hi;
    }
    return ZCAL_OK;
}

static zcal_status check_options(const zcal_options *opt)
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
    if ((opt->flags & (ZCAL_FLAG_USE_GUESS | ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT)) != 0u) {
        const zcal_camera *g = &opt->guess;
        const int need_guess = (opt->flags & ZCAL_FLAG_USE_GUESS) != 0u;
        if (need_guess || (opt->flags & ZCAL_FLAG_FIX_ASPECT) != 0u ||
            (opt->flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) != 0u) {
            if (!zfinite(g->fx) || !zfinite(g->fy) || !zfinite(g->cx) || !zfinite(g->cy) ||
                !zfinite(g->skew) || !zcal_all_finite(g->dist, 5)) {
                return ZCAL_ERR_NONFINITE;
            }
        }
        if (need_guess && (!(g->fx > ZR(0)) || !(g->fy > ZR(0)))) {
            return ZCAL_ERR_ARG;
        }
        if ((opt->flags & ZCAL_FLAG_FIX_ASPECT) != 0u && g->fx > ZR(0) && g->fy > ZR(0) &&
            !zcal_aspect_usable(g->fx / g->fy)) {
            return ZCAL_ERR_ARG; /* a ratio whose square over- or underflows */
        }
    }
    return ZCAL_OK;
}

/* The model the options ask for, imposed on cam: the distortion terms it does
 * not estimate and the skew (without ZCAL_FLAG_SKEW) are 0, a fixed aspect
 * ratio or principal point takes its fixed value. Returns the fixed aspect
 * ratio fx / fy (1 when the options fix none). */
static zcal_real apply_model(const zcal_calib *s, const zcal_options *opt, zcal_camera *cam)
{
    zcal_real aspect, cx, cy;
    unsigned k;
    for (k = (unsigned)opt->dist; k < 5u; ++k) {
        cam->dist[k] = ZR(0);
    }
    if ((opt->flags & ZCAL_FLAG_SKEW) == 0u) {
        cam->skew = ZR(0);
    }
    zcal_fixed_values(opt->flags, &opt->guess, s->priv.width, s->priv.height, &aspect, &cx, &cy);
    if ((opt->flags & ZCAL_FLAG_FIX_ASPECT) != 0u) {
        cam->fx = aspect * cam->fy;
    }
    if ((opt->flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) != 0u) {
        cam->cx = cx;
        cam->cy = cy;
    }
    return aspect;
}

/* FNV-1a over the bytes of the guess's intrinsics and distortion (not
 * valid_radius, which the options ignore). */
static uint32_t guess_hash(const zcal_camera *g)
{
    zcal_real v[10] = {g->fx, g->fy, g->cx, g->cy, g->skew,
                       g->dist[0], g->dist[1], g->dist[2], g->dist[3], g->dist[4]};
    const unsigned char *b = (const unsigned char *)v;
    uint32_t h = 2166136261u;
    size_t k;
    for (k = 0; k < 10u; ++k) {
        if (v[k] == ZR(0)) {
            v[k] = ZR(0); /* -0 and +0: equal values, one hash */
        }
    }
    for (k = 0; k < sizeof v; ++k) {
        h = (h ^ b[k]) * 16777619u;
    }
    return h;
}

/* Fewest views the model needs: Zhang needs 2 (3 with skew) unless the
 * principal point is fixed. */
static uint32_t min_views(const zcal_options *opt)
{
    if ((opt->flags & ZCAL_FLAG_USE_GUESS) != 0u ||
        (opt->flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) != 0u) {
        return (opt->flags & ZCAL_FLAG_SKEW) != 0u ? 2u : 1u;
    }
    return (opt->flags & ZCAL_FLAG_SKEW) != 0u ? 3u : 2u;
}

static uint32_t active_views(const zcal_calib *s)
{
    uint32_t i, n = 0;
    for (i = 0; i < s->priv.n_views; ++i) {
        if ((zcal_view_hdr(s, i)->flags & ZCAL_VIEW_REJECTED) == 0u) {
            ++n;
        }
    }
    return n;
}

/* A fresh solve uses every view and point. */
static void clear_rejections(const zcal_calib *s)
{
    uint32_t i, j;
    for (i = 0; i < s->priv.n_views; ++i) {
        view_hdr *h = zcal_view_hdr(s, i);
        unsigned char *mask = zcal_view_mask(s, i);
        h->flags &= ~ZCAL_VIEW_REJECTED;
        h->outliers = 0;
        for (j = 0; j < (h->n + 7u) / 8u; ++j) {
            mask[j] = 0;
        }
    }
}

/* One start (start.c) into the workspace and s->priv: intrinsics, every
 * pose, k1 k2. */
static zcal_status run_start(zcal_calib *s, const zcal_options *opt, start_kind kind)
{
    zcal_camera cam;
    zcal_init_kind ik;
    zcal_real cost;
    uint32_t npts;
    zcal_status st;
    clear_rejections(s);
    st = zcal_start_homographies(s);
    if (st != ZCAL_OK) {
        return st;
    }
    if (kind == START_GUESS) {
        cam = opt->guess;
        cam.valid_radius = ZR(0);
        (void)apply_model(s, opt, &cam);
        ik = ZCAL_INIT_GUESS;
    } else if (kind == START_CLOSED) {
        st = zcal_start_closed(s, opt, &cam, &ik);
    } else if (kind == START_RADIAL) {
        st = zcal_start_radial_camera(s, opt, &cam);
        ik = ZCAL_INIT_RADIAL;
    } else {
        st = zcal_start_search(s, opt, &cam);
        ik = ZCAL_INIT_SEARCH;
    }
    if (st == ZCAL_OK && (kind == START_GUESS || kind == START_CLOSED)) {
        st = zcal_start_poses(s, &cam);
    }
    if (st == ZCAL_OK && (kind == START_CLOSED || kind == START_RADIAL)) {
        st = zcal_start_radial(s, opt->dist, &cam);
    }
    if (st == ZCAL_OK) {
        (void)apply_model(s, opt, &cam); /* idempotent for the starts that honour it already */
        st = zcal_residual_pass(s, &cam, &cost, &npts);
    }
    if (st != ZCAL_OK) {
        return st;
    }
    s->priv.camera = cam;
    s->priv.init = ik;
    s->priv.init_rms = zsqrt(cost / (zcal_real)npts);
    s->priv.stage = STAGE_INIT;
    s->priv.start_flags = opt->flags & ZCAL_FLAG_USE_GUESS;
    s->priv.guess_hash = (s->priv.start_flags != 0u) ? guess_hash(&opt->guess) : 0u;
    return ZCAL_OK;
}

/* What a call that failed while computing leaves: the views as added, no
 * estimate (stage STAGE_VIEWS), exactly what zcal_calib_add_view() leaves.
 * Nothing half-done can be read back or refined further. */
static zcal_status discard_estimate(zcal_calib *s, zcal_status st)
{
    uint32_t i;
    clear_rejections(s);
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_view_hdr(s, i)->used = zcal_view_hdr(s, i)->n;
    }
    zero_camera(&s->priv.camera);
    s->priv.stage = STAGE_VIEWS;
    s->priv.init = ZCAL_INIT_NONE;
    s->priv.init_rms = ZR(0);
    s->priv.starts = 0;
    s->priv.structure = ZR(0);
    s->priv.start_flags = 0;
    s->priv.guess_hash = 0;
    return st;
}

/* Checks shared by initialize and solve. */
static zcal_status check_solve(const zcal_calib *s, const zcal_options *opt, const zcal_result *res)
{
    zcal_status st;
    if (s == 0 || opt == 0 || res == 0) {
        return ZCAL_ERR_NULL;
    }
    st = workspace_check(s);
    if (st != ZCAL_OK) {
        return st;
    }
    st = check_options(opt);
    if (st != ZCAL_OK) {
        return st;
    }
    return s->priv.n_views < min_views(opt) ? ZCAL_ERR_TOO_FEW_VIEWS : ZCAL_OK;
}

static void fill_init_result(const zcal_calib *s, zcal_result *res)
{
    zcal_result out;
    (void)memset(&out, 0, sizeof out); /* padding too: results can be compared bytewise */
    out.camera = s->priv.camera;
    zero_camera(&out.std);
    out.rms = s->priv.init_rms;
    out.sigma = ZR(0);
    out.points_used = 0;
    {
        uint32_t i;
        for (i = 0; i < s->priv.n_views; ++i) {
            out.points_used += zcal_view_hdr(s, i)->n;
        }
    }
    out.views_used = s->priv.n_views;
    out.stop = ZCAL_STOP_NONE;
    out.init = s->priv.init;
    out.init_rms = s->priv.init_rms;
    out.starts = 1;
    (void)memcpy(res, &out, sizeof out);
}

zcal_status zcal_calib_initialize(zcal_calib *s, const zcal_options *opt, zcal_result *res)
{
    zcal_status st = check_solve(s, opt, res);
    if (st != ZCAL_OK) {
        return st;
    }
    if ((opt->flags & ZCAL_FLAG_USE_GUESS) != 0u) {
        st = run_start(s, opt, START_GUESS);
    } else {
        /* the closed form, or where it cannot answer, the focal search */
        st = run_start(s, opt, START_CLOSED);
        if (st == ZCAL_ERR_PARALLEL_VIEWS && run_start(s, opt, START_SEARCH) == ZCAL_OK) {
            st = ZCAL_OK;
        }
    }
    if (st != ZCAL_OK) {
        return discard_estimate(s, st);
    }
    s->priv.starts = 1;
    fill_init_result(s, res);
    return ZCAL_OK;
}

/* Which of the two named degeneracies: all rotations alike means the views
 * differ by a translation only. */
static zcal_status classify_degenerate(const zcal_calib *s)
{
    zcal_real R0[9], maxang = ZR(0);
    uint32_t i, first = s->priv.n_views;
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_real R[9], c;
        zcal_pose pose;
        if ((zcal_view_hdr(s, i)->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        zcal_pose_load(zcal_view_reals(s, i), &pose);
        if (zcal_rodrigues_to_matrix(pose.rvec, R, 0) != ZCAL_OK) {
            return ZCAL_ERR_PARALLEL_VIEWS;
        }
        if (first == s->priv.n_views) {
            unsigned k;
            for (k = 0; k < 9; ++k) {
                R0[k] = R[k];
            }
            first = i;
            continue;
        }
        /* cos of the relative angle: (trace(R0^T R) - 1) / 2 */
        c = ZR(0.5) * (R0[0] * R[0] + R0[1] * R[1] + R0[2] * R[2] + R0[3] * R[3] + R0[4] * R[4] +
                       R0[5] * R[5] + R0[6] * R[6] + R0[7] * R[7] + R0[8] * R[8] - ZR(1));
        maxang = zmax(maxang, zacos(zmax(ZR(-1), zmin(ZR(1), c))));
    }
    return maxang < ZR(0.01) ? ZCAL_ERR_PURE_TRANSLATION : ZCAL_ERR_PARALLEL_VIEWS;
}

/* Largest undistorted normalised radius of a used point at the current poses. */
static zcal_status data_radius(const zcal_calib *s, zcal_real *out)
{
    zcal_real r2max = ZR(0);
    uint32_t i, j;
    for (i = 0; i < s->priv.n_views; ++i) {
        const view_hdr *h = zcal_view_hdr(s, i);
        const unsigned char *mask = zcal_view_mask(s, i);
        zcal_board_src bs;
        zcal_view_geom g;
        zcal_pose pose;
        zcal_status st;
        if ((h->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        zcal_view_board_src(s, i, &bs);
        zcal_pose_load(zcal_view_reals(s, i), &pose);
        st = zcal_view_geom_init(&pose, &g, 0);
        if (st != ZCAL_OK) {
            return st;
        }
        for (j = 0; j < h->n; ++j) {
            zcal_point2 bp;
            zcal_real Xc[3];
            unsigned k;
            if (zcal_is_outlier(mask, j)) {
                continue;
            }
            zcal_board_get(&bs, j, &bp);
            for (k = 0; k < 3u; ++k) {
                Xc[k] = g.R[k * 3u] * bp.x + g.R[k * 3u + 1u] * bp.y + g.t[k];
            }
            if (!(Xc[2] > ZR(0))) {
                return ZCAL_ERR_BEHIND_CAMERA; /* the LM's last pass projected it: cannot happen */
            }
            {
                /* normalised first: squares of huge board coordinates would overflow */
                const zcal_real xn = Xc[0] / Xc[2], yn = Xc[1] / Xc[2];
                const zcal_real r2 = xn * xn + yn * yn;
                if (!zfinite(r2)) {
                    return ZCAL_ERR_NONFINITE;
                }
                r2max = zmax(r2max, r2);
            }
        }
    }
    *out = zsqrt(r2max);
    return ZCAL_OK;
}

/* What the solution says about its own domain and strength (result flags,
 * valid radius). The lens is refused only when it folds within the data. */
typedef struct domain_out {
    uint32_t flags;
    zcal_real data_r, valid_r, valid_px, area;
} domain_out;

static zcal_status judge_domain(const zcal_calib *s, const zcal_options *opt, zcal_camera *cam,
                                const lm_report *rep, domain_out *d)
{
    const zcal_real w = (zcal_real)s->priv.width, h = (zcal_real)s->priv.height;
    zcal_real rd;
    zcal_status st = data_radius(s, &d->data_r);
    if (st != ZCAL_OK) {
        return st;
    }
    d->flags = 0;
    st = zcal_camera_valid_radius(cam, &d->valid_r, &rd);
    if (st != ZCAL_OK) {
        return st;
    }
    if (!(d->valid_r > d->data_r * (ZR(1) + ZR(ZCAL_FOLD_MARGIN)))) {
        if ((opt->flags & ZCAL_FLAG_NO_DIST_CHECK) == 0u) {
            return ZCAL_ERR_DISTORTION_NOT_INVERTIBLE;
        }
        d->flags |= ZCAL_RESULT_FOLD_IN_DATA;
    }
    if (!zcal_lens_corners_inside(cam, s->priv.width, s->priv.height, rd)) {
        d->flags |= ZCAL_RESULT_CORNERS_BEYOND_VALID;
    }
    d->area = zcal_lens_area_inside(cam, s->priv.width, s->priv.height, rd);
    d->valid_px = rd * cam->fx;
    if (!zfinite(d->valid_px)) {
        return ZCAL_ERR_NONFINITE; /* so large a focal length that fx r L(r) overflows */
    }
    if (rep->std.fx > opt->weak_focal * cam->fx || rep->std.fy > opt->weak_focal * cam->fy ||
        rep->std.cx > opt->weak_center * w || rep->std.cy > opt->weak_center * h) {
        d->flags |= ZCAL_RESULT_WEAK;
    }
    cam->valid_radius = d->valid_r;
    return ZCAL_OK;
}

static void fill_result(const zcal_calib *s, const zcal_camera *cam, const lm_report *rep,
                        const param_map *pm, const domain_out *d, zcal_result *res)
{
    zcal_result out;
    uint32_t i;
    (void)memset(&out, 0, sizeof out); /* padding too: results can be compared bytewise */
    out.camera = *cam;
    out.std = rep->std;
    out.rms = zsqrt(rep->cost / (zcal_real)rep->npts);
    out.sigma = rep->sigma;
    out.points_used = rep->npts;
    out.outliers = 0;
    out.views_used = 0;
    out.views_rejected = 0;
    for (i = 0; i < s->priv.n_views; ++i) {
        const view_hdr *h = zcal_view_hdr(s, i);
        if ((h->flags & ZCAL_VIEW_REJECTED) != 0u) {
            out.views_rejected += 1u;
        } else {
            out.views_used += 1u;
            out.outliers += h->outliers;
        }
    }
    out.params = pm->p + 6u * out.views_used;
    out.iterations = rep->iterations;
    out.stop = rep->stop;
    out.init = s->priv.init;
    out.init_rms = s->priv.init_rms;
    out.flags = d->flags;
    out.starts = s->priv.starts;
    out.data_radius = d->data_r;
    out.valid_radius = d->valid_r;
    out.valid_radius_px = d->valid_px;
    out.valid_area = d->area;
    (void)memcpy(res, &out, sizeof out);
}

/* The refinement proper, on a checked session and options. */
static zcal_status refine_run(zcal_calib *s, const zcal_options *opt, zcal_result *res)
{
    zcal_camera cam;
    param_map pm;
    lm_report rep;
    domain_out dom;
    zcal_status st;
    uint32_t round;
    cam = s->priv.camera;
    cam.valid_radius = ZR(0); /* the solver's own projections are not limited */
    /* refine's own options decide the model */
    zcal_param_map_make(opt, apply_model(s, opt, &cam), &pm);
    for (round = 0;; ++round) {
        if (active_views(s) < min_views(opt)) {
            return ZCAL_ERR_TOO_FEW_VIEWS;
        }
        st = zcal_lm_run(s, opt, &pm, &cam, &rep);
        /* Intrinsics not determined by the views: the LM's covariance found
         * the Schur complement singular to working precision. A solution that
         * is determined, however weakly, is returned with its std
         * (ZCAL_RESULT_WEAK). Only an LM that did not converge while wandering
         * along a nearly flat valley (variance inflation beyond
         * ZCAL_VIF_VALLEY) is reported as that degeneracy rather than as
         * non-convergence. */
        if (st == ZCAL_ERR_SINGULAR ||
            (st == ZCAL_ERR_NO_CONVERGENCE && !(rep.vif < ZR(ZCAL_VIF_VALLEY)))) {
            return classify_degenerate(s);
        }
        if (st != ZCAL_OK) {
            return st;
        }
        if ((opt->flags & ZCAL_FLAG_ROBUST) == 0u || round >= opt->robust_rounds) {
            break;
        }
        {
            uint32_t changed = 0;
            st = zcal_robust_round(s, opt, &cam, &changed);
            if (st != ZCAL_OK) {
                return st;
            }
            if (changed == 0u) {
                break;
            }
        }
    }
    st = judge_domain(s, opt, &cam, &rep, &dom);
    if (st != ZCAL_OK) {
        return st;
    }
    s->priv.camera = cam;
    s->priv.stage = STAGE_REFINED;
    s->priv.structure = rep.structure;
    fill_result(s, &cam, &rep, &pm, &dom, res);
    return ZCAL_OK;
}

zcal_status zcal_calib_refine(zcal_calib *s, const zcal_options *opt, zcal_result *res)
{
    zcal_status st;
    if (s == 0 || opt == 0 || res == 0) {
        return ZCAL_ERR_NULL;
    }
    st = workspace_check(s);
    if (st != ZCAL_OK) {
        return st;
    }
    if (s->priv.stage == STAGE_VIEWS) {
        return ZCAL_ERR_STATE;
    }
    st = check_options(opt);
    if (st != ZCAL_OK) {
        return st;
    }
    if ((opt->flags & ZCAL_FLAG_USE_GUESS) != 0u &&
        (s->priv.start_flags == 0u || s->priv.guess_hash != guess_hash(&opt->guess))) {
        return ZCAL_ERR_OPTIONS_MISMATCH; /* refine starts from the state, not from this guess */
    }
    if (active_views(s) < min_views(opt)) {
        return ZCAL_ERR_TOO_FEW_VIEWS; /* known at entry: a refusal, nothing changed */
    }
    st = refine_run(s, opt, res);
    return st == ZCAL_OK ? ZCAL_OK : discard_estimate(s, st);
}

/* The starts a solve tries, in order: the caller's guess (if given), the
 * closed form, the radial camera, the focal search (start.c); MAX_ATTEMPTS
 * is defined at the top. */

static uint32_t make_attempts(const zcal_options *opt, start_kind kinds[MAX_ATTEMPTS])
{
    uint32_t n = 0;
    if ((opt->flags & ZCAL_FLAG_USE_GUESS) != 0u) {
        kinds[n] = START_GUESS;
        n += 1u;
    }
    kinds[n] = START_CLOSED;
    kinds[n + 1u] = START_RADIAL;
    kinds[n + 2u] = START_SEARCH;
    return n + 3u;
}

/* Is this result good enough to stop trying starts? Not when its RMS is
 * above opt->retry_rms or its residuals look systematic (structure above
 * ZCAL_RETRY_STRUCTURE): both what a local minimum looks like. */
static int good_enough(const zcal_calib *s, const zcal_options *opt, const zcal_result *r)
{
    if (r->rms < ZR(ZCAL_RETRY_EXACT_RMS)) {
        return 1; /* noise-free data fitted exactly: the residuals are rounding, not structure */
    }
    return !(r->rms > opt->retry_rms) && !(s->priv.structure > ZR(ZCAL_RETRY_STRUCTURE));
}

zcal_status zcal_calib_solve(zcal_calib *s, const zcal_options *opt, zcal_result *res)
{
    start_kind kinds[MAX_ATTEMPTS];
    zcal_result tmp; /* the last start's result; only the best RMS is kept (stack) */
    zcal_real best_rms = ZR(0);
    zcal_status st, first = ZCAL_OK, first_refined = ZCAL_OK;
    uint32_t n, a, best_a = MAX_ATTEMPTS, last = MAX_ATTEMPTS;
    st = check_solve(s, opt, res);
    if (st != ZCAL_OK) {
        return st;
    }
    n = make_attempts(opt, kinds);
    for (a = 0; a < n; ++a) {
        last = a;
        st = run_start(s, opt, kinds[a]);
        if (st == ZCAL_OK) {
            st = refine_run(s, opt, &tmp);
            if (first_refined == ZCAL_OK && st != ZCAL_OK) {
                first_refined = st;
            }
        }
        if (st == ZCAL_OK && (best_a == MAX_ATTEMPTS || tmp.rms < best_rms)) {
            best_rms = tmp.rms;
            best_a = a;
        }
        if (first == ZCAL_OK && st != ZCAL_OK) {
            first = st;
        }
        if (st == ZCAL_OK && good_enough(s, opt, &tmp)) {
            break; /* the common case stops at the first start */
        }
    }
    if (best_a == MAX_ATTEMPTS) {
        /* What a failed solve reports: the first verdict on a refined
         * solution (a fold in the data, degenerate views judged on the Schur
         * complement, no convergence), else the first start's failure. */
        return discard_estimate(s, first_refined != ZCAL_OK ? first_refined : first);
    }
    if (best_a != last) {
        /* Leave the workspace in the state of the best start: run it again
         * (deterministic: the same result bit for bit). */
        st = run_start(s, opt, kinds[best_a]);
        if (st == ZCAL_OK) {
            st = refine_run(s, opt, &tmp);
        }
        if (st == ZCAL_OK && tmp.rms != best_rms) {
            /* Deterministic on the library's own data: a different answer
             * means a stored point no longer matches the homography stored
             * with it (the workspace was written from outside). */
            st = ZCAL_ERR_CORRUPT;
        }
        if (st != ZCAL_OK) {
            return discard_estimate(s, st);
        }
    }
    s->priv.starts = last + 1u;
    tmp.starts = last + 1u;
    (void)memcpy(res, &tmp, sizeof tmp);
    return ZCAL_OK;
}

/* The checks zcal_calib_view() and zcal_calib_point_outlier() share: a
 * sound session struct with an estimate, and view i within it. */
static zcal_status view_query_check(const zcal_calib *s, uint32_t i)
{
    zcal_status st = session_check(s);
    if (st != ZCAL_OK) {
        return st;
    }
    if (s->priv.stage == STAGE_VIEWS) {
        return ZCAL_ERR_STATE;
    }
    return i < s->priv.n_views ? ZCAL_OK : ZCAL_ERR_ARG;
}

zcal_status zcal_calib_view(const zcal_calib *s, uint32_t i, zcal_view_result *out)
{
    const view_hdr *h;
    const zcal_real *r;
    zcal_view_result v;
    zcal_status st;
    if (s == 0 || out == 0) {
        return ZCAL_ERR_NULL;
    }
    st = view_query_check(s, i);
    if (st == ZCAL_OK) {
        st = view_result_check(s, i);
    }
    if (st != ZCAL_OK) {
        return st;
    }
    h = zcal_view_hdr(s, i);
    r = zcal_view_reals(s, i);
    (void)memset(&v, 0, sizeof v);
    zcal_pose_load(r, &v.pose);
    v.rms = (h->used > 0u) ? zsqrt(r[VIEW_R_SSE] / (zcal_real)h->used) : ZR(0);
    v.points = h->n;
    v.outliers = h->outliers;
    v.flags = h->flags & ZCAL_VIEW_REJECTED;
    (void)memcpy(out, &v, sizeof v);
    return ZCAL_OK;
}

zcal_status zcal_calib_point_outlier(const zcal_calib *s, uint32_t i, uint32_t j, int *outlier)
{
    const view_hdr *h;
    zcal_status st;
    if (s == 0 || outlier == 0) {
        return ZCAL_ERR_NULL;
    }
    st = view_query_check(s, i);
    if (st == ZCAL_OK) {
        st = view_header_check(s, i);
    }
    if (st != ZCAL_OK) {
        return st;
    }
    h = zcal_view_hdr(s, i);
    if (j >= h->n) {
        return ZCAL_ERR_ARG;
    }
    *outlier = ((h->flags & ZCAL_VIEW_REJECTED) != 0u ||
                zcal_is_outlier(zcal_view_mask(s, i), j)) ? 1 : 0;
    return ZCAL_OK;
}
