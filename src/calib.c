/* calib.c - the calibration session: workspace, views, and the pipeline
 * (homographies -> closed form -> extrinsics -> k1 k2 -> LM -> checks). */
#include "session.h"

#include <string.h>

#include "linalg.h"
#include "zhang_priv.h"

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
}

zcal_status zcal_calib_init(zcal_calib *s, const zcal_calib_config *cfg, void *ws, size_t bytes)
{
    zcal_calib t;
    size_t need;
    uintptr_t base;
    if (s == 0 || cfg == 0 || ws == 0) {
        return ZCAL_ERR_NULL;
    }
    if (cfg->image_width == 0u || cfg->image_height == 0u || cfg->image_width > 1000000u ||
        cfg->image_height > 1000000u) {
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
    t.priv.stage = 0;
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

static int session_ok(const zcal_calib *s)
{
    return s->priv.magic == ZCAL_SESSION_MAGIC && s->priv.n_views <= s->priv.max_views;
}

uint32_t zcal_calib_view_count(const zcal_calib *s)
{
    return (s != 0 && session_ok(s)) ? s->priv.n_views : 0u;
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
    if (!session_ok(s)) {
        return ZCAL_ERR_STATE;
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
        bs.pts = board;
        bs.cols = 0;
        bs.pitch = ZR(0);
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
    s->priv.stage = 0; /* the new view has no pose yet */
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
        !zfinite(opt->robust_k)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (opt->ftol < ZR(0) || opt->xtol < ZR(0) || opt->gtol < ZR(0) ||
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
    }
    return ZCAL_OK;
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

/* Homographies are kept from add_view until LM overwrites them; recompute
 * those that are gone (deterministic: the same points give the same H). */
static zcal_status ensure_homographies(const zcal_calib *s)
{
    uint32_t i;
    for (i = 0; i < s->priv.n_views; ++i) {
        view_hdr *h = zcal_view_hdr(s, i);
        if ((h->flags & VIEW_H_VALID) == 0u) {
            zcal_board_src bs;
            zcal_real H[9];
            unsigned j;
            zcal_status st;
            zcal_view_board_src(s, i, &bs);
            st = zcal_homography_fit(&bs, zcal_view_image(s, i), h->n, H, 0); /* checked at add_view */
            if (st != ZCAL_OK) {
                return st;
            }
            for (j = 0; j < 9; ++j) {
                zcal_view_reals(s, i)[VIEW_R_H + j] = H[j];
            }
            h->flags |= VIEW_H_VALID;
        }
    }
    return ZCAL_OK;
}

/* Linear k1 (k2) from the current intrinsics and poses, over all points. */
static zcal_status init_radial(const zcal_calib *s, zcal_dist_model dist, zcal_camera *cam)
{
    zcal_radial_acc acc;
    zcal_real k[2];
    uint32_t i, j;
    zcal_status st;
    if (dist == ZCAL_DIST_NONE) {
        return ZCAL_OK;
    }
    st = zcal_radial_init(&acc);
    if (st != ZCAL_OK) {
        return st;
    }
    for (i = 0; i < s->priv.n_views; ++i) {
        const view_hdr *h = zcal_view_hdr(s, i);
        const zcal_point2 *img = zcal_view_image(s, i);
        zcal_board_src bs;
        zcal_view_geom g;
        zcal_pose pose;
        zcal_view_board_src(s, i, &bs);
        zcal_pose_load(zcal_view_reals(s, i), &pose);
        st = zcal_view_geom_init(&pose, &g, 0);
        if (st != ZCAL_OK) {
            return st;
        }
        for (j = 0; j < h->n; ++j) {
            zcal_point2 bp;
            zcal_board_get(&bs, j, &bp);
            st = zcal_radial_add_point(&acc, cam, &g, bp.x, bp.y, img[j].x, img[j].y);
            if (st != ZCAL_OK) {
                return st;
            }
        }
    }
    st = zcal_radial_solve(&acc, dist == ZCAL_DIST_K1 ? 1u : 2u, k);
    if (st != ZCAL_OK) {
        return ZCAL_OK; /* k1, k2 not determined linearly: start LM from zero */
    }
    cam->dist[0] = k[0];
    if (dist != ZCAL_DIST_K1) {
        cam->dist[1] = k[1];
    }
    return ZCAL_OK;
}

zcal_status zcal_calib_initialize(zcal_calib *s, const zcal_options *opt, zcal_result *res)
{
    zcal_camera cam;
    zcal_init_kind kind;
    zcal_real cost;
    uint32_t i, npts;
    zcal_status st;
    if (s == 0 || opt == 0 || res == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!session_ok(s)) {
        return ZCAL_ERR_STATE;
    }
    st = check_options(opt);
    if (st != ZCAL_OK) {
        return st;
    }
    if (s->priv.n_views < min_views(opt)) {
        return ZCAL_ERR_TOO_FEW_VIEWS;
    }
    for (i = 0; i < s->priv.n_views; ++i) { /* a fresh solve uses every view and point */
        view_hdr *h = zcal_view_hdr(s, i);
        unsigned char *mask = zcal_view_mask(s, i);
        uint32_t j;
        h->flags &= ~ZCAL_VIEW_REJECTED;
        h->outliers = 0;
        for (j = 0; j < (h->n + 7u) / 8u; ++j) {
            mask[j] = 0;
        }
    }
    st = ensure_homographies(s);
    if (st != ZCAL_OK) {
        return st;
    }
    if ((opt->flags & ZCAL_FLAG_USE_GUESS) != 0u) {
        cam = opt->guess;
        if ((opt->flags & ZCAL_FLAG_SKEW) == 0u) {
            cam.skew = ZR(0);
        }
        kind = ZCAL_INIT_GUESS;
    } else {
        const zcal_camera *guess =
            (opt->flags & (ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT)) != 0u ? &opt->guess : 0;
        zcal_camera gfix;
        if (guess != 0) { /* a zero guess means "no value given": aspect 1, image centre */
            gfix = *guess;
            if (!(gfix.fx > ZR(0)) || !(gfix.fy > ZR(0))) {
                gfix.fx = gfix.fy = ZR(1);
            }
            if ((opt->flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) != 0u && gfix.cx == ZR(0) &&
                gfix.cy == ZR(0)) {
                gfix.cx = ZR(0.5) * ((zcal_real)s->priv.width - ZR(1));
                gfix.cy = ZR(0.5) * ((zcal_real)s->priv.height - ZR(1));
            }
            guess = &gfix;
        }
        st = zcal_zhang_intrinsics_strided(zcal_view_reals(s, 0) + VIEW_R_H,
                                           s->priv.view_stride / sizeof(zcal_real), s->priv.n_views,
                                           s->priv.width, s->priv.height,
                                           opt->flags & (ZCAL_FLAG_SKEW | ZCAL_FLAG_FIX_ASPECT |
                                                         ZCAL_FLAG_FIX_PRINCIPAL_POINT),
                                           guess, &cam, &kind);
        if (st != ZCAL_OK) {
            return st;
        }
    }
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_pose pose;
        zcal_real *r = zcal_view_reals(s, i);
        st = zcal_zhang_extrinsics(&cam, r + VIEW_R_H, &pose);
        if (st != ZCAL_OK) {
            return st;
        }
        zcal_pose_store(r, &pose);
    }
    if ((opt->flags & ZCAL_FLAG_USE_GUESS) == 0u) {
        st = init_radial(s, opt->dist, &cam);
        if (st != ZCAL_OK) {
            return st;
        }
    }
    st = zcal_residual_pass(s, &cam, &cost, &npts);
    if (st != ZCAL_OK) {
        return st;
    }
    s->priv.camera = cam;
    s->priv.init = kind;
    s->priv.init_rms = zsqrt(cost / (zcal_real)npts);
    s->priv.stage = 1;
    {
        zcal_result out;
        (void)memset(&out, 0, sizeof out); /* padding too: results can be compared bytewise */
        out.camera = cam;
        zero_camera(&out.std);
        out.rms = s->priv.init_rms;
        out.sigma = ZR(0);
        out.points_used = npts;
        out.outliers = 0;
        out.views_used = s->priv.n_views;
        out.views_rejected = 0;
        out.params = 0;
        out.iterations = 0;
        out.stop = ZCAL_STOP_NONE;
        out.init = kind;
        out.init_rms = s->priv.init_rms;
        (void)memcpy(res, &out, sizeof out);
    }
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

/* Is r -> r (1 + k1 r^2 + k2 r^4 + k3 r^6) increasing from the centre out to
 * the farthest image corner? Walk r up in steps of r_max / 64, at most 1024
 * steps, checking the derivative at each. */
static int distortion_monotonic(const zcal_calib *s, const zcal_camera *c)
{
    const zcal_real k1 = c->dist[0], k2 = c->dist[1], k3 = c->dist[4];
    const zcal_real w = (zcal_real)s->priv.width - ZR(0.5), h = (zcal_real)s->priv.height - ZR(0.5);
    const zcal_real cu[4] = {ZR(-0.5), w, ZR(-0.5), w}, cv[4] = {ZR(-0.5), ZR(-0.5), h, h};
    zcal_real rd = ZR(0), step;
    unsigned k;
    for (k = 0; k < 4; ++k) { /* distorted normalised radius of each corner */
        const zcal_real yd = (cv[k] - c->cy) / c->fy;
        const zcal_real xd = (cu[k] - c->cx - c->skew * yd) / c->fx;
        rd = zmax(rd, zsqrt(xd * xd + yd * yd));
    }
    step = rd / ZR(64);
    for (k = 1; k <= 1024u; ++k) {
        const zcal_real r = step * (zcal_real)k, r2 = r * r;
        const zcal_real f = r * (ZR(1) + r2 * (k1 + r2 * (k2 + r2 * k3)));
        const zcal_real df = ZR(1) + r2 * (ZR(3) * k1 + r2 * (ZR(5) * k2 + ZR(7) * k3 * r2));
        if (!(df > ZR(0))) {
            return 0;
        }
        if (f >= rd) {
            return 1;
        }
    }
    return 0;
}

static void fill_result(const zcal_calib *s, const zcal_camera *cam, const lm_report *rep,
                        const param_map *pm, zcal_result *res)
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
    (void)memcpy(res, &out, sizeof out);
}

zcal_status zcal_calib_refine(zcal_calib *s, const zcal_options *opt, zcal_result *res)
{
    zcal_camera cam;
    param_map pm;
    lm_report rep;
    zcal_status st;
    uint32_t round;
    if (s == 0 || opt == 0 || res == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!session_ok(s) || s->priv.stage < 1u) {
        return ZCAL_ERR_STATE;
    }
    st = check_options(opt);
    if (st != ZCAL_OK) {
        return st;
    }
    cam = s->priv.camera;
    zcal_param_map_make(opt, &cam, &pm);
    for (round = 0;; ++round) {
        if (active_views(s) < min_views(opt)) {
            return ZCAL_ERR_TOO_FEW_VIEWS;
        }
        st = zcal_lm_run(s, opt, &pm, &cam, &rep);
        /* Intrinsics not determined by the views: a singular Schur complement,
         * or one whose variance inflation is beyond any real view set (an LM
         * wandering along such a valley is reported as the degeneracy, not as
         * non-convergence). */
        if (st == ZCAL_ERR_SINGULAR ||
            ((st == ZCAL_OK || st == ZCAL_ERR_NO_CONVERGENCE) &&
             !(rep.vif < ZR(1) / ZCAL_TOL_DEGENERATE))) {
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
    if ((opt->flags & ZCAL_FLAG_NO_DIST_CHECK) == 0u && !distortion_monotonic(s, &cam)) {
        return ZCAL_ERR_DISTORTION_NOT_INVERTIBLE;
    }
    s->priv.camera = cam;
    s->priv.stage = 2;
    fill_result(s, &cam, &rep, &pm, res);
    return ZCAL_OK;
}

zcal_status zcal_calib_solve(zcal_calib *s, const zcal_options *opt, zcal_result *res)
{
    zcal_result tmp;
    zcal_status st;
    if (res == 0) {
        return ZCAL_ERR_NULL;
    }
    st = zcal_calib_initialize(s, opt, &tmp);
    if (st != ZCAL_OK) {
        return st;
    }
    st = zcal_calib_refine(s, opt, &tmp);
    if (st != ZCAL_OK) {
        return st;
    }
    (void)memcpy(res, &tmp, sizeof tmp);
    return ZCAL_OK;
}

zcal_status zcal_calib_view(const zcal_calib *s, uint32_t i, zcal_view_result *out)
{
    const view_hdr *h;
    const zcal_real *r;
    zcal_view_result v;
    if (s == 0 || out == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!session_ok(s) || s->priv.stage < 1u) {
        return ZCAL_ERR_STATE;
    }
    if (i >= s->priv.n_views) {
        return ZCAL_ERR_ARG;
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
    if (s == 0 || outlier == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!session_ok(s) || s->priv.stage < 1u) {
        return ZCAL_ERR_STATE;
    }
    if (i >= s->priv.n_views) {
        return ZCAL_ERR_ARG;
    }
    h = zcal_view_hdr(s, i);
    if (j >= h->n) {
        return ZCAL_ERR_ARG;
    }
    *outlier = ((h->flags & ZCAL_VIEW_REJECTED) != 0u || zcal_is_outlier(zcal_view_mask(s, i), j)) ? 1 : 0;
    return ZCAL_OK;
}
