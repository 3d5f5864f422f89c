/* calib.c - the calibration session: workspace, views, and the pipeline
 * (homographies -> closed form -> extrinsics -> k1 k2 -> LM -> checks).
 * The entry checks of every call are in calib_check.c. */
#include "calib.h"

#include <string.h>

#include "lens.h"
#include "linalg.h"
#include "refine.h"
#include "start.h"
#include "robust.h"
#include "zhang.h"

/* The public size constants must describe the private layout exactly. */
typedef char zcal_check_global[(sizeof(zcal_ws_global) ==
                                 ZCAL_WS_GLOBAL_REALS * sizeof(zcal_real)) ? 1 : -1];
typedef char zcal_check_hdr[(sizeof(view_hdr) == ZCAL_WS_VIEW_HEADER) ? 1 : -1];
typedef char zcal_check_point[(sizeof(zcal_point2) == 2u * sizeof(zcal_real)) ? 1 : -1];
typedef char zcal_check_lm[(VIEW_R_E + ZCAL_POSE_REALS == ZCAL_WS_VIEW_REALS &&
                            VIEW_R_LM + VIEW_LM_REALS == ZCAL_WS_VIEW_REALS) ? 1 : -1];
typedef char zcal_check_dist[(ZCAL_P_K1 + ZCAL_DIST_TERMS == ZCAL_NUM_INTRINSICS) ? 1 : -1];
typedef char zcal_check_result[(sizeof(zcal_result) <= sizeof(zcal_ws_global)) ? 1 : -1];
typedef char zcal_check_hom[(sizeof(zcal_hom_scratch) <= sizeof(zcal_ws_global)) ? 1 : -1];
typedef char zcal_check_zhang[(sizeof(zcal_zhang_scratch) <= sizeof(zcal_ws_global)) ? 1 : -1];
typedef char zcal_check_geom[(sizeof(zcal_view_geom) <=
                              ZCAL_P_MAX * ZCAL_P_MAX * sizeof(zcal_real)) ? 1 : -1];

/* Every member of c zero. */
static void zero_camera(zcal_camera *c)
{
    unsigned k;
    c->fx = c->fy = c->cx = c->cy = c->skew = ZR(0);
    for (k = 0; k < ZCAL_DIST_TERMS; ++k) {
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
    if (opt == 0) {
        return;
    }
    opt->dist = ZCAL_DIST_K1K2P1P2K3;
    opt->flags = 0;
    zero_camera(&opt->guess);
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
    t.priv.stage = ZCAL_STAGE_VIEWS;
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

uint32_t zcal_calib_view_count(const zcal_calib *s)
{
    return (s != 0 && zcal_calib_session_check(s) == ZCAL_OK) ? s->priv.n_views : 0u;
}

/* ZCAL_ERR_OUTSIDE_IMAGE unless every image point lies in the image (pixel
 * centres: the image spans [-0.5, size - 0.5]). */
static zcal_status points_inside(const zcal_calib *s, const zcal_point2 *image, uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        if (image[i].x < ZR(-0.5) || image[i].y < ZR(-0.5) ||
            image[i].x > (zcal_real)s->priv.width - ZR(0.5) ||
            image[i].y > (zcal_real)s->priv.height - ZR(0.5)) {
            return ZCAL_ERR_OUTSIDE_IMAGE;
        }
    }
    return ZCAL_OK;
}

/* The checks of zcal_calib_add_view(), in its documented order: pointers,
 * session, counts, room for the view, then the points (the homography's
 * checks, inside the image). *bs gets the view's board source, *norms the
 * normalisations of its point sets (for the fit). */
static zcal_status add_view_check(const zcal_calib *s, const zcal_point2 *board,
                                  const zcal_point2 *image, uint32_t n, zcal_board_src *bs,
                                  zcal_view_norms *norms)
{
    const int grid = s != 0 && s->priv.grid_cols != 0u;
    zcal_status st;
    if (s == 0 || image == 0 || (!grid && board == 0)) {
        return ZCAL_ERR_NULL;
    }
    st = zcal_calib_session_check(s);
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
    zcal_session_board_src(s, board, bs);
    st = zcal_homography_check_points(bs, image, n, norms);
    return st == ZCAL_OK ? points_inside(s, image, n) : st;
}

/* The next view record (index n_views) filled: its header, the reals zero
 * but for the homography, which the fit has written there (VIEW_R_H), the
 * image points, the board points (sessions without a grid), an empty
 * outlier mask. */
static void view_store(const zcal_calib *s, const zcal_point2 *board, const zcal_point2 *image,
                       uint32_t n)
{
    const uint32_t i = s->priv.n_views;
    view_hdr *h = zcal_view_hdr(s, i);
    zcal_real *r = zcal_view_reals(s, i);
    zcal_point2 *img = zcal_view_image(s, i);
    unsigned char *mask = zcal_view_mask(s, i);
    uint32_t j;
    h->n = n;
    h->flags = VIEW_H_VALID;
    h->outliers = 0;
    h->used = n;
    for (j = 0; j < ZCAL_WS_VIEW_REALS; ++j) {
        if (j < VIEW_R_H || j >= VIEW_R_H + 9u) {
            r[j] = ZR(0);
        }
    }
    for (j = 0; j < n; ++j) {
        img[j] = image[j];
    }
    if (s->priv.grid_cols == 0u) {
        zcal_point2 *bd = zcal_view_board(s, i);
        for (j = 0; j < n; ++j) {
            bd[j] = board[j];
        }
    }
    for (j = 0; j < (n + 7u) / 8u; ++j) {
        mask[j] = 0;
    }
}

/* The fit's scratch is on the stack: a refused view must leave the
 * workspace as it was, byte for byte, and the fit can still refuse one. H
 * and info are written only when the fit succeeds, H straight into the new
 * view record (not yet counted). */
zcal_status zcal_calib_add_view(zcal_calib *s, const zcal_point2 *board, const zcal_point2 *image,
                                uint32_t n, zcal_homography_info *info)
{
    zcal_hom_scratch w;
    zcal_board_src bs;
    zcal_view_norms norms;
    zcal_status st = add_view_check(s, board, image, n, &bs, &norms);
    if (st != ZCAL_OK) {
        return st;
    }
    st = zcal_homography_fit(&bs, image, n, &norms, zcal_view_reals(s, s->priv.n_views) + VIEW_R_H,
                             info, &w); /* points checked above */
    if (st != ZCAL_OK) {
        return st;
    }
    view_store(s, board, image, n);
    s->priv.n_views += 1u;
    s->priv.stage = ZCAL_STAGE_VIEWS; /* the new view has no pose yet */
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
    for (k = (unsigned)opt->dist; k < ZCAL_DIST_TERMS; ++k) {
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
    zcal_real v[ZCAL_NUM_INTRINSICS];
    const unsigned char *b;
    uint32_t h = 2166136261u;
    size_t k;
    zcal_camera_to_vec(g, v);
    for (k = 0; k < ZCAL_NUM_INTRINSICS; ++k) {
        if (v[k] == ZR(0)) {
            v[k] = ZR(0); /* -0 and +0: equal values, one hash */
        }
    }
    b = (const unsigned char *)v;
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

/* Views not rejected. */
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

/* The further starts this build has (zcal_config.h): the radial camera, the
 * focal search; each leaves its poses in the workspace. */
static zcal_status further_start(const zcal_calib *s, const zcal_options *opt, start_kind kind,
                                 zcal_camera *cam, zcal_init_kind *ik)
{
#if ZCAL_WITH_RADIAL_START
    if (kind == START_RADIAL) {
        *ik = ZCAL_INIT_RADIAL;
        return zcal_start_radial_camera(s, opt, cam);
    }
#endif
#if ZCAL_WITH_FOCAL_SEARCH
    if (kind == START_SEARCH) {
        *ik = ZCAL_INIT_SEARCH;
        return zcal_start_search(s, opt, cam);
    }
#endif
    (void)s;
    (void)opt;
    (void)kind;
    (void)cam;
    *ik = ZCAL_INIT_NONE;
    return ZCAL_ERR_NOT_BUILT; /* not reached: make_attempts() lists the starts built */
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
    } else {
        st = further_start(s, opt, kind, &cam, &ik);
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
    s->priv.stage = ZCAL_STAGE_INIT;
    s->priv.start_flags = opt->flags & ZCAL_FLAG_USE_GUESS;
    s->priv.guess_hash = (s->priv.start_flags != 0u) ? guess_hash(&opt->guess) : 0u;
    return ZCAL_OK;
}

/* What a call that failed while computing leaves: the views as added, no
 * estimate (stage ZCAL_STAGE_VIEWS), exactly what zcal_calib_add_view() leaves.
 * Nothing half-done can be read back or refined further. */
static zcal_status discard_estimate(zcal_calib *s, zcal_status st)
{
    uint32_t i;
    clear_rejections(s);
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_view_hdr(s, i)->used = zcal_view_hdr(s, i)->n;
    }
    zero_camera(&s->priv.camera);
    s->priv.stage = ZCAL_STAGE_VIEWS;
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
    const zcal_status st = zcal_calib_call_check(s, opt, res, 0);
    if (st != ZCAL_OK) {
        return st;
    }
    return s->priv.n_views < min_views(opt) ? ZCAL_ERR_TOO_FEW_VIEWS : ZCAL_OK;
}

/* The result of an initialisation: the start's camera and RMS, no std. */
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
#if ZCAL_WITH_FOCAL_SEARCH
        if (st == ZCAL_ERR_PARALLEL_VIEWS && run_start(s, opt, START_SEARCH) == ZCAL_OK) {
            st = ZCAL_OK;
        }
#endif
    }
    if (st != ZCAL_OK) {
        return discard_estimate(s, st);
    }
    s->priv.starts = 1;
    fill_init_result(s, res);
    return ZCAL_OK;
}

/* Which of the two named degeneracies: all rotations alike means the views
 * differ by a translation only. Not inlined: its rotations stay off the
 * frame of the refinement. */
static ZCAL_NOINLINE zcal_status classify_degenerate(const zcal_calib *s)
{
    zcal_real R0[9] = {0}, cmin = ZR(1); /* every entry written at the first view kept; zeroed for GCC -O3 */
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
        cmin = zmin(cmin, c);
    }
    /* Every relative angle below 0.01 rad, compared as cosines: the cosine
     * falls as the angle grows, so the verdict is the angles' (but for
     * rounding at the threshold) and the firmware links no acos (692 B on
     * the Cortex-M4F). The constant is cos(0.01). */
    return cmin > ZR(0.99995000041666528) ? ZCAL_ERR_PURE_TRANSLATION : ZCAL_ERR_PARALLEL_VIEWS;
}

/* Largest undistorted normalised radius of a used point at the current poses
 * (not inlined: its pass stays off the frame of the refinement). */
static ZCAL_NOINLINE zcal_status data_radius(const zcal_calib *s, zcal_real *out)
{
    zcal_real r2max = ZR(0);
    uint32_t i, j;
    for (i = 0; i < s->priv.n_views; ++i) {
        const view_hdr *h = zcal_view_hdr(s, i);
        const unsigned char *mask = zcal_view_mask(s, i);
        zcal_board_src bs;
        zcal_pose_geom g;
        zcal_status st;
        if ((h->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        st = zcal_view_prepare(s, i, &bs, &g);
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

/* What the solution says about its own domain and strength. */
typedef struct domain_out {
    uint32_t flags;
    zcal_real data_r, valid_r, valid_px, area;
} domain_out;

/* The domain of cam (result flags, valid radius into cam). The lens is
 * refused only when it folds within the data. */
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

/* The result of a refinement from its camera, LM report and domain. Not
 * inlined: the result it builds is not on the stack while the LM runs. */
static ZCAL_NOINLINE void fill_result(const zcal_calib *s, const zcal_camera *cam, const lm_report *rep,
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
    out.params = pm->p + ZCAL_POSE_REALS * out.views_used;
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
#if ZCAL_WITH_ROBUST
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
#else
        break; /* no robust rounds in this build (the options check refused the flag) */
#endif
    }
    st = judge_domain(s, opt, &cam, &rep, &dom);
    if (st != ZCAL_OK) {
        return st;
    }
    s->priv.camera = cam;
    s->priv.stage = ZCAL_STAGE_REFINED;
    s->priv.structure = rep.structure;
    fill_result(s, &cam, &rep, &pm, &dom, res);
    return ZCAL_OK;
}

zcal_status zcal_calib_refine(zcal_calib *s, const zcal_options *opt, zcal_result *res)
{
    zcal_status st = zcal_calib_call_check(s, opt, res, 1);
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
 * closed form, the radial camera, the focal search (start.c), each of the
 * last two when the build has it (zcal_config.h); ZCAL_MAX_STARTS (calib.h)
 * bounds them. */
static uint32_t make_attempts(const zcal_options *opt, start_kind kinds[ZCAL_MAX_STARTS])
{
    uint32_t n = 0;
    if ((opt->flags & ZCAL_FLAG_USE_GUESS) != 0u) {
        kinds[n] = START_GUESS;
        n += 1u;
    }
    kinds[n] = START_CLOSED;
    n += 1u;
#if ZCAL_WITH_RADIAL_START
    kinds[n] = START_RADIAL;
    n += 1u;
#endif
#if ZCAL_WITH_FOCAL_SEARCH
    kinds[n] = START_SEARCH;
    n += 1u;
#endif
    return n;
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
    start_kind kinds[ZCAL_MAX_STARTS];
    zcal_result *tmp; /* the last start's result; only the best RMS is kept */
    zcal_real best_rms = ZR(0);
    zcal_status st, first = ZCAL_OK, first_refined = ZCAL_OK;
    uint32_t n, a, best_a = ZCAL_MAX_STARTS, last = ZCAL_MAX_STARTS;
    st = check_solve(s, opt, res);
    if (st != ZCAL_OK) {
        return st;
    }
    tmp = zcal_global_result(s);
    n = make_attempts(opt, kinds);
    for (a = 0; a < n; ++a) {
        last = a;
        st = run_start(s, opt, kinds[a]);
        if (st == ZCAL_OK) {
            st = refine_run(s, opt, tmp);
            if (first_refined == ZCAL_OK && st != ZCAL_OK) {
                first_refined = st;
            }
        }
        if (st == ZCAL_OK && (best_a == ZCAL_MAX_STARTS || tmp->rms < best_rms)) {
            best_rms = tmp->rms;
            best_a = a;
        }
        if (first == ZCAL_OK && st != ZCAL_OK) {
            first = st;
        }
        if (st == ZCAL_OK && good_enough(s, opt, tmp)) {
            break; /* the common case stops at the first start */
        }
    }
    if (best_a == ZCAL_MAX_STARTS) {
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
            st = refine_run(s, opt, tmp);
        }
        if (st == ZCAL_OK && tmp->rms != best_rms) {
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
    tmp->starts = last + 1u;
    (void)memcpy(res, tmp, sizeof *tmp);
    return ZCAL_OK;
}

zcal_status zcal_calib_view(const zcal_calib *s, uint32_t i, zcal_view_result *out)
{
    const view_hdr *h;
    const zcal_real *r;
    zcal_view_result v;
    const zcal_status st = zcal_calib_view_query_check(s, i, out, 1);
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
    const zcal_status st = zcal_calib_view_query_check(s, i, outlier, 0);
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
