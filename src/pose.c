/* pose.c - pose of a calibrated camera (zcal_pose.h): the entry checks, the
 * path of each kind of target, and the choice among the refined solutions.
 *
 * Planar target: checks and normalisations (pose_points.c), one pass that
 * undistorts each image point and streams the normalised DLT of the
 * homography (pose_dlt.c), IPPE's two poses from it
 * (pose_ippe.c), each refined by LM (pose_lm.c). General points: coplanar
 * ones are solved as a plane in the frame of their plane; others get the
 * 12-unknown DLT of [R | t] (pose_init3d.c) and the same refinement.
 *
 * The solutions: a start with a point behind the camera, or whose
 * refinement fails (max_iterations reached, a singular covariance), is
 * dropped. The starts are refined in the order of their start cost, the
 * likelier first. When the flipped start of a strongly foreshortened view is
 * no minimum of its own, its refinement slides into the first solution's
 * basin: it stops there (pose_lm.c's basin test) and only one solution is
 * returned. Two survivors are sorted by RMS; ZCAL_POSE_AMBIGUOUS when the
 * second RMS is at most ambiguity_ratio times the first, the first taken at
 * least at the rounding floor of the pixel coordinates (two fits at the
 * floor are both exact).
 */
#include "pose.h"

#include "camera.h"
#include "linalg.h"

/* The defaults (zcal_pose_options_default()); a call given no options
 * reads them here rather than from a copy on its stack. */
static const zcal_pose_options pose_defaults = {
    0u, {{ZR(0), ZR(0), ZR(0)}, {ZR(0), ZR(0), ZR(0)}}, ZCAL_POSE_DEFAULT_MAX_ITER, ZR(0),
    ZR(ZCAL_POSE_AMBIGUITY_RATIO)};

void zcal_pose_options_default(zcal_pose_options *opt)
{
    if (opt != 0) {
        *opt = pose_defaults;
    }
}

static zcal_status check_options(const zcal_pose_options *o)
{
    if ((o->flags & ~ZCAL_POSE_USE_GUESS) != 0u || o->max_iterations < 1u ||
        o->max_iterations > ZCAL_LM_HARD_MAX_ITER) {
        return ZCAL_ERR_ARG;
    }
    if (!zfinite(o->sigma) || !zfinite(o->ambiguity_ratio)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (o->sigma < ZR(0) || !(o->ambiguity_ratio >= ZR(1))) {
        return ZCAL_ERR_ARG;
    }
    if ((o->flags & ZCAL_POSE_USE_GUESS) != 0u &&
        (!zcal_all_finite(o->guess.rvec, 3) || !zcal_all_finite(o->guess.tvec, 3))) {
        return ZCAL_ERR_NONFINITE;
    }
    return ZCAL_OK;
}

/* Entry checks common to both calls, in the header's order; *o gets the
 * options (the defaults for NULL). */
static zcal_status check_args(const zcal_camera *cam, const void *model, const zcal_point2 *image,
                              uint32_t n, const zcal_pose_options *opt, const zcal_pose_result *res,
                              const zcal_pose_options **o)
{
    zcal_status st;
    if (cam == 0 || model == 0 || image == 0 || res == 0) {
        return ZCAL_ERR_NULL;
    }
    if (n > ZCAL_MAX_POINTS_PER_VIEW) {
        return ZCAL_ERR_ARG;
    }
    if (n < 4u) {
        return ZCAL_ERR_TOO_FEW_POINTS;
    }
    *o = opt != 0 ? opt : &pose_defaults;
    st = check_options(*o);
    if (st != ZCAL_OK) {
        return st;
    }
    if (!zcal_camera_finite(cam)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (!(zfabs(cam->fx) > ZR(0)) || !(zfabs(cam->fy) > ZR(0)) || cam->valid_radius < ZR(0)) {
        return ZCAL_ERR_ARG;
    }
    return ZCAL_OK;
}

/* Rank of a refinement's failure: the status of the start that got
 * furthest is the call's. */
static unsigned failure_rank(zcal_status st)
{
    switch (st) {
    case ZCAL_ERR_BEHIND_CAMERA: return 1u;
    case ZCAL_ERR_NO_CONVERGENCE: return 3u;
    case ZCAL_ERR_SINGULAR: return 4u;
    default: return 2u;
    }
}

/* The cost at every start, and the order in which to refine them: the
 * lower start cost first (the likelier pose; the other then stops if it
 * slides into its basin). A start with a point behind the camera is dropped
 * with its status. Costs alone: holding both starts' normal equations would
 * put 176 more bytes (float) on the deepest stack path. Returns the number
 * kept, their indices in order[]. */
static unsigned start_order(const zcal_camera *cam, const zcal_pose_src *s, const zcal_pose *start,
                            unsigned ns, unsigned order[2], zcal_status *fail)
{
    zcal_real cost[ZCAL_POSE_MAX_SOLUTIONS] = {ZR(0), ZR(0)};
    unsigned k, kept = 0;
    for (k = 0; k < ns; ++k) {
        /* the second only needs to be known below the first */
        const zcal_real bound = kept > 0u ? cost[order[0]] : ZCAL_REAL_MAX;
        const zcal_status st = zcal_pose_cost(cam, s, &start[k], bound, &cost[k]);
        if (st == ZCAL_OK) {
            order[kept] = k;
            ++kept;
        } else if (failure_rank(st) > failure_rank(*fail)) {
            *fail = st;
        } else {
            /* a failure no further than one already recorded */
        }
    }
    if (kept == 2u && cost[1] < cost[0]) {
        order[0] = 1;
        order[1] = 0;
    }
    return kept;
}

/* Exchange the two solutions of res (its own frame: a solution is 352 bytes
 * in double, kept off the stack of the refinements). */
static ZCAL_NOINLINE void swap_solutions(zcal_pose_result *res)
{
    zcal_pose_solution t;
    t = res->sol[0];
    res->sol[0] = res->sol[1];
    res->sol[1] = t;
}

/* Refine every start, keep the survivors, order and judge them. Each
 * refinement writes its solution straight into res->sol[count], and only on
 * success, which makes the call a success (a later start can only be
 * dropped): a failed call leaves *res untouched. Not inlined: the basin is
 * not on the stack of the starts. */
static ZCAL_NOINLINE zcal_status finish(const zcal_camera *cam, const zcal_pose_src *s,
                                        zcal_real scale, const zcal_pose_options *o,
                                        const zcal_pose *start, unsigned ns, zcal_pose_result *res)
{
    zcal_pose_basin basin;
    zcal_status fail = ZCAL_ERR_BEHIND_CAMERA;
    unsigned order[ZCAL_POSE_MAX_SOLUTIONS], k, kept, count = 0;
    basin.set = 0;
    kept = start_order(cam, s, start, ns, order, &fail);
    for (k = 0; k < kept; ++k) {
        const unsigned j = order[k];
        const zcal_status st = zcal_pose_refine(cam, s, scale, o, &start[j], &basin, &res->sol[count]);
        if (st == ZCAL_OK && !basin.merged) {
            ++count;
        } else if (st != ZCAL_OK && failure_rank(st) > failure_rank(fail)) {
            fail = st;
        } else {
            /* merged into the first solution, or a lesser failure */
        }
    }
    if (count == 0u) {
        return fail;
    }
    res->count = count;
    res->flags = 0;
    if (count == 2u) {
        if (res->sol[1].rms < res->sol[0].rms) {
            swap_solutions(res);
        }
        if (res->sol[1].rms <=
            o->ambiguity_ratio * zmax(res->sol[0].rms, ZCAL_POSE_RMS_FLOOR(scale))) {
            res->flags |= ZCAL_POSE_AMBIGUOUS;
        }
    }
    return ZCAL_OK;
}

/* The starts of a plane: undistortion pass with the homography's DLT, then
 * IPPE (its 9 x 9 factor kept off the caller's frame). */
static ZCAL_NOINLINE zcal_status plane_starts(const zcal_camera *cam, const zcal_pose_src *s,
                                              const zcal_pose_norm *nm, zcal_pose start[2])
{
    zcal_real F[ZCAL_POSE_DLT_REALS(ZCAL_POSE_DLT_PLANE)];
    zcal_pose_tsums ts;
    zcal_status st = zcal_pose_undistort_pass(cam, s, nm, ZCAL_POSE_DLT_PLANE, F, &ts);
    if (st != ZCAL_OK) {
        return st;
    }
    return zcal_pose_ippe(F, &ts, s, nm, start);
}

/* The start of general points: undistortion pass with the DLT of [R | t]. */
static ZCAL_NOINLINE zcal_status space_start(const zcal_camera *cam, const zcal_pose_src *s,
                                             const zcal_pose_norm *nm, zcal_pose *start)
{
    zcal_real F[ZCAL_POSE_DLT_REALS(ZCAL_POSE_DLT_SPACE)];
    zcal_status st = zcal_pose_undistort_pass(cam, s, nm, ZCAL_POSE_DLT_SPACE, F, 0);
    if (st != ZCAL_OK) {
        return st;
    }
    return zcal_pose_dlt3d(F, nm, start);
}

/* The normalisations of a problem, and its starts (*ns of them); *scale
 * gets the rounding scale, all the refinement needs of the normalisations
 * (which stay in this frame, off the refinement's stack). */
static ZCAL_NOINLINE zcal_status make_starts(const zcal_camera *cam, const zcal_pose_src *s,
                                             int as_plane, const zcal_pose_options *o,
                                             zcal_pose start[2], unsigned *ns, zcal_real *scale)
{
    zcal_pose_norm nm;
    zcal_status st = zcal_pose_prepare(cam, s, as_plane, &nm);
    if (st != ZCAL_OK) {
        return st;
    }
    *scale = nm.scale;
    *ns = 1;
    if ((o->flags & ZCAL_POSE_USE_GUESS) != 0u) {
        st = zcal_pose_undistort_pass(cam, s, &nm, ZCAL_POSE_DLT_NONE, 0, 0);
        start[0] = o->guess;
    } else if (as_plane) {
        st = plane_starts(cam, s, &nm, start);
        *ns = 2;
    } else {
        st = space_start(cam, s, &nm, &start[0]);
    }
    return st;
}

/* Solve a problem once its points are known to be a plane (as_plane) or not. */
static zcal_status solve(const zcal_camera *cam, const zcal_pose_src *s, int as_plane,
                         const zcal_pose_options *o, zcal_pose_result *res)
{
    zcal_pose start[ZCAL_POSE_MAX_SOLUTIONS];
    zcal_real scale = ZR(1);
    unsigned ns = 1;
    const zcal_status st = make_starts(cam, s, as_plane, o, start, &ns, &scale);
    if (st != ZCAL_OK) {
        return st;
    }
    return finish(cam, s, scale, o, start, ns, res);
}

zcal_status zcal_pose_planar(const zcal_camera *cam, const zcal_point2 *board,
                             const zcal_point2 *image, uint32_t n, const zcal_pose_options *opt,
                             zcal_pose_result *res)
{
    const zcal_pose_options *o;
    zcal_pose_src s;
    zcal_status st = check_args(cam, board, image, n, opt, res, &o);
    if (st != ZCAL_OK) {
        return st;
    }
    s.board = board;
    s.object = 0;
    s.image = image;
    s.n = n;
    s.plane = 0;
    return solve(cam, &s, 1, o, res);
}

zcal_status zcal_pose_points(const zcal_camera *cam, const zcal_point3 *object,
                             const zcal_point2 *image, uint32_t n, const zcal_pose_options *opt,
                             zcal_pose_result *res)
{
    const zcal_pose_options *o;
    zcal_pose_src s;
    zcal_status st = check_args(cam, object, image, n, opt, res, &o);
    if (st != ZCAL_OK) {
        return st;
    }
    s.board = 0;
    s.object = object;
    s.image = image;
    s.n = n;
    s.plane = 0;
    st = zcal_pose_find_plane(&s);
    if (st != ZCAL_OK) {
        return st;
    }
    if (!s.plane && n < 6u) {
        return ZCAL_ERR_TOO_FEW_POINTS;
    }
    return solve(cam, &s, s.plane, o, res);
}
