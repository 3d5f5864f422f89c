/* start.c - initial estimates ("starts") for the Levenberg-Marquardt refinement.
 *
 * The LM converges to the reprojection minimum from a start that is close
 * enough; with strong distortion the classic start is not always close enough.
 * Three starts, each computed in the session's own workspace:
 *
 * 1. Zhang's closed form on the homographies, else its fallback (zhang.c),
 *    then each pose from its homography and k1 k2 by linear least squares.
 *    Under strong barrel distortion the homographies fit curved rows of
 *    corners, B comes out indefinite or the principal point far off.
 *
 * 2. A focal-length search: principal point at the image centre (or the fixed
 *    one), aspect 1 (or the fixed one), and for each focal length of a
 *    geometric grid the poses from the homographies and the linear k1 k2;
 *    the candidate of lowest reprojection cost wins, refined on a finer grid.
 *    It needs no positive definite B, only homographies, so it answers
 *    wherever the closed form cannot (OpenCV's own start is its first
 *    candidate family: principal point at the centre).
 *
 * 3. The radial camera (start_radial.c): principal point, rotations and focal
 *    length from the directions of the points about the centre, which
 *    radial distortion does not change. It answers where the two above lead
 *    the LM into a local minimum: measured on the stress test (tests/stress),
 *    the closed form's start under strong barrel distortion with the
 *    principal point far off centre ends several pixels above the true
 *    minimum, also when started at the true intrinsics with poses from the
 *    homographies, and the radial camera's start reaches it.
 *
 * The session (calib.c) runs the first start and the LM; only when that gives
 * no solution, an RMS above zcal_options.retry_rms, or residuals that look
 * systematic (ZCAL_RETRY_STRUCTURE) does it try the others, in the order
 * closed form, radial camera, focal search, keeping the lowest cost. So the
 * common case costs what it did (measured: 1% more instructions on OpenCV's
 * 13 sample views, the domain and structure bookkeeping).
 */
#include "start.h"

#include "linalg.h"
#include "refine.h"
#include "zhang.h"

/* Focal-length search: coarse grid f = hd 2^(k/2), k = SEARCH_K_LO..SEARCH_K_HI
 * (hd: half the image diagonal, pixels), then two refinements by 2^(+-1/4)
 * and 2^(+-1/8). */
#define SEARCH_K_LO (-4)
#define SEARCH_K_HI 6
#define SEARCH_REFINES 2u

zcal_status zcal_start_homographies(const zcal_calib *s)
{
    uint32_t i;
    for (i = 0; i < s->priv.n_views; ++i) {
        view_hdr *h = zcal_view_hdr(s, i);
        if ((h->flags & VIEW_H_VALID) == 0u) {
            zcal_board_src bs;
            zcal_status st;
            zcal_view_board_src(s, i, &bs);
            /* the fit's scratch in the global block, idle before a start */
            st = zcal_homography_refit(&bs, zcal_view_image(s, i), h->n,
                                       zcal_view_reals(s, i) + VIEW_R_H, zcal_global_hom(s));
            if (st != ZCAL_OK) {
                /* add_view fitted these points: only a workspace written
                 * from outside can make the refit fail */
                return ZCAL_ERR_CORRUPT;
            }
            h->flags |= VIEW_H_VALID;
        }
    }
    return ZCAL_OK;
}

zcal_status zcal_start_poses(const zcal_calib *s, const zcal_camera *cam)
{
    uint32_t i;
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_pose pose;
        zcal_real *r = zcal_view_reals(s, i);
        const zcal_status st = zcal_zhang_extrinsics(cam, r + VIEW_R_H, &pose);
        if (st != ZCAL_OK) {
            return st;
        }
        zcal_pose_store(r, &pose);
    }
    return ZCAL_OK;
}

zcal_status zcal_start_radial(const zcal_calib *s, zcal_dist_model dist, zcal_camera *cam)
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
        zcal_pose_geom g;
        st = zcal_view_prepare(s, i, &bs, &g);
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
    if (zcal_radial_solve(&acc, dist == ZCAL_DIST_K1 ? 1u : 2u, k) != ZCAL_OK) {
        return ZCAL_OK; /* k1, k2 not determined linearly: start LM from zero */
    }
    cam->dist[0] = k[0];
    if (dist != ZCAL_DIST_K1) {
        cam->dist[1] = k[1];
    }
    return ZCAL_OK;
}

const zcal_camera *zcal_start_fixed(const zcal_calib *s, const zcal_options *opt, zcal_camera *buf)
{
    zcal_real aspect;
    if ((opt->flags & (ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT)) == 0u) {
        return 0;
    }
    *buf = opt->guess;
    zcal_fixed_values(opt->flags, &opt->guess, s->priv.width, s->priv.height, &aspect, &buf->cx,
                      &buf->cy);
    buf->fx = aspect; /* read back as the ratio fx / fy */
    buf->fy = ZR(1);
    return buf;
}

zcal_status zcal_start_closed(const zcal_calib *s, const zcal_options *opt, zcal_camera *cam,
                              zcal_init_kind *kind)
{
    zcal_camera gfix;
    const zcal_camera *guess = zcal_start_fixed(s, opt, &gfix);
    return zcal_zhang_intrinsics_strided(zcal_view_reals(s, 0) + VIEW_R_H,
                                         s->priv.view_stride / sizeof(zcal_real), s->priv.n_views,
                                         s->priv.width, s->priv.height,
                                         opt->flags & (ZCAL_FLAG_SKEW | ZCAL_FLAG_FIX_ASPECT |
                                                       ZCAL_FLAG_FIX_PRINCIPAL_POINT),
                                         guess, cam, kind, zcal_global_zhang(s));
}

/* Cost of the candidate focal f: poses from the homographies, linear k1 k2,
 * reprojection; *cam gets the candidate with its k1 k2. Negative when the
 * candidate puts a point behind the camera or the poses fail. */
static zcal_real search_cost(const zcal_calib *s, const zcal_options *opt, const zcal_camera *base,
                             zcal_real f, zcal_camera *cam)
{
    zcal_real cost;
    uint32_t npts;
    *cam = *base;
    cam->fy = f;
    cam->fx = base->fx * f; /* base->fx holds the aspect ratio fx / fy */
    if (zcal_start_poses(s, cam) != ZCAL_OK || zcal_start_radial(s, opt->dist, cam) != ZCAL_OK ||
        zcal_residual_pass(s, cam, &cost, &npts) != ZCAL_OK || !zfinite(cost)) {
        return ZR(-1);
    }
    return cost;
}

zcal_status zcal_start_search(const zcal_calib *s, const zcal_options *opt, zcal_camera *cam)
{
    const zcal_real hd = zcal_image_half_diagonal(s->priv.width, s->priv.height);
    zcal_camera base, c, best;
    zcal_real fbest = ZR(0), cbest = ZR(-1), ratio = ZR(1.189207115002721); /* 2^(1/4) */
    const zcal_camera *fixed = zcal_start_fixed(s, opt, &base);
    int k;
    unsigned r;
    if (fixed == 0) {
        zcal_image_centre(s->priv.width, s->priv.height, &base.cx, &base.cy);
    }
    /* a fixed aspect implies fixed != 0: base.fx / base.fy is then its ratio */
    base.fx = ((opt->flags & ZCAL_FLAG_FIX_ASPECT) != 0u) ? base.fx / base.fy : ZR(1);
    base.fy = ZR(1);
    base.skew = ZR(0);
    for (r = 0; r < ZCAL_DIST_TERMS; ++r) {
        base.dist[r] = ZR(0);
    }
    base.valid_radius = ZR(0);
    for (k = SEARCH_K_LO; k <= SEARCH_K_HI; ++k) {
        zcal_real f = hd, cost;
        int j;
        for (j = 0; j < (k < 0 ? -k : k); ++j) { /* hd 2^(k/2), without pow() */
            f = (k < 0) ? f / ZR(1.4142135623730951) : f * ZR(1.4142135623730951);
        }
        cost = search_cost(s, opt, &base, f, &c);
        if (cost >= ZR(0) && (cbest < ZR(0) || cost < cbest)) {
            cbest = cost;
            fbest = f;
            best = c;
        }
    }
    if (cbest < ZR(0)) {
        return ZCAL_ERR_PARALLEL_VIEWS; /* no focal length gives a usable start */
    }
    for (r = 0; r < SEARCH_REFINES; ++r) {
        const zcal_real f0 = fbest;
        const zcal_real cand[2] = {f0 / ratio, f0 * ratio};
        unsigned j;
        for (j = 0; j < 2u; ++j) {
            const zcal_real cost = search_cost(s, opt, &base, cand[j], &c);
            if (cost >= ZR(0) && cost < cbest) {
                cbest = cost;
                fbest = cand[j];
                best = c;
            }
        }
        ratio = zsqrt(ratio);
    }
    /* leave the winner's poses in the workspace */
    if (search_cost(s, opt, &base, fbest, &c) < ZR(0)) {
        return ZCAL_ERR_PARALLEL_VIEWS; /* cannot happen: the same candidate passed */
    }
    *cam = best;
    return ZCAL_OK;
}
