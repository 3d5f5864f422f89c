/* fuzz_calib.c - libFuzzer harness for a whole calibration session:
 * zcal_calib_init(), zcal_calib_add_view() for each view, zcal_calib_solve()
 * (or zcal_calib_initialize() then zcal_calib_refine()), zcal_calib_view().
 *
 * Input layout (every byte optional, see fuzz_common.h):
 *   [cfg: 8 bytes] max_views, max_points, image size, grid, workspace slack
 *   [options: ~8 bytes] dist model, flags, iteration bound, call sequence
 *   then per view: [kind] [count] and the points, either a synthetic
 *   projection of the board (a camera drawn once per input, a pose per
 *   view, noise and a few wild points) or fz_real() values.
 * Contract checked (include/zcal.h): every status is documented for its
 * call; a refused view leaves the view count unchanged; on a successful
 * solve every reported number is finite and in range (rms, sigma and the
 * standard deviations >= 0, distortion terms the model does not estimate
 * exactly 0, counts consistent) and the result can be stored as a blob;
 * on failure the result is untouched. Also, on a refined result: the init
 * kind and the number of starts are among those the call can make (a stop
 * before the last start means a solution within retry_rms), the flags stay
 * within the ZCAL_RESULT_* bits and say what the numbers say (WEAK from the
 * std and the thresholds, FOLD_IN_DATA only with NO_DIST_CHECK), the valid
 * radius is the fold of the returned camera (zcal_camera_valid_radius) and
 * lies beyond every used point by ZCAL_FOLD_MARGIN, and the returned camera
 * projects every used point (never BEYOND_VALID_RADIUS) and undistorts its
 * pixel with a documented status, to within the valid radius. The option
 * bytes also put NaN, infinite, negative and zero values in weak_focal,
 * weak_center and retry_rms (refused with NONFINITE / ARG, or accepted).
 */
#include "fuzz_common.h"

#include "zcal_blob.h"

#define FZ_VIEWS 6u
#define FZ_POINTS 49u

/* Workspace for the largest session this harness makes, plus alignment slack. */
static unsigned char ws[ZCAL_WORKSPACE_BYTES(FZ_VIEWS, FZ_POINTS) + 16u];
static zcal_point2 board[FZ_POINTS + 8u];
static zcal_point2 image[FZ_POINTS + 8u];

/* The accepted views, kept to print a reproducer (fz_on_fail). */
static zcal_point2 kept_board[FZ_VIEWS][FZ_POINTS + 8u];
static zcal_point2 kept_image[FZ_VIEWS][FZ_POINTS + 8u];
static uint32_t kept_n[FZ_VIEWS];
static uint32_t kept_views;
static const zcal_calib_config *dump_cfg;
static const zcal_options *dump_opt;

static void dump_session(void)
{
    uint32_t v, i;
    const zcal_calib_config *c = dump_cfg;
    const zcal_options *o = dump_opt;
    if (c == NULL) return;
    fprintf(stderr, "/* cfg: max_views %u max_points %u image %u x %u grid %s */\n", c->max_views,
            c->max_points, c->image_width, c->image_height,
            c->grid ? "yes" : "no");
    if (c->grid) {
        fprintf(stderr, "/* grid %u x %u pitch ", c->grid->cols, c->grid->rows);
        fz_print_real(c->grid->pitch);
        fputs(" */\n", stderr);
    }
    if (o != NULL) {
        fprintf(stderr, "/* opt: dist %d flags 0x%x max_iterations %u robust_rounds %u ftol ", (int)o->dist,
                (unsigned)o->flags, o->max_iterations, o->robust_rounds);
        fz_print_real(o->ftol);
        fputs(" weak_focal ", stderr);
        fz_print_real(o->weak_focal);
        fputs(" weak_center ", stderr);
        fz_print_real(o->weak_center);
        fputs(" retry_rms ", stderr);
        fz_print_real(o->retry_rms);
        fputs(" guess fx ", stderr);
        fz_print_real(o->guess.fx);
        fputs(" fy ", stderr);
        fz_print_real(o->guess.fy);
        fputs(" */\n", stderr);
    }
    for (v = 0; v < kept_views; v++) {
        fprintf(stderr, "static const zcal_point2 board%u[%u] = {", v, kept_n[v]);
        for (i = 0; i < kept_n[v]; i++) {
            fputs(i % 2 ? " {" : "\n    {", stderr);
            fz_print_real(kept_board[v][i].x); fputs(", ", stderr);
            fz_print_real(kept_board[v][i].y); fputs("},", stderr);
        }
        fprintf(stderr, "\n};\nstatic const zcal_point2 image%u[%u] = {", v, kept_n[v]);
        for (i = 0; i < kept_n[v]; i++) {
            fputs(i % 2 ? " {" : "\n    {", stderr);
            fz_print_real(kept_image[v][i].x); fputs(", ", stderr);
            fz_print_real(kept_image[v][i].y); fputs("},", stderr);
        }
        fputs("\n};\n", stderr);
    }
}

static const zcal_status init_documented[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE, ZCAL_ERR_WORKSPACE_TOO_SMALL,
};
static const zcal_status add_documented[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_STATE, ZCAL_ERR_ARG, ZCAL_ERR_TOO_MANY_VIEWS, ZCAL_ERR_OUTSIDE_IMAGE,
    /* and every status of zcal_homography_estimate() */
    ZCAL_ERR_TOO_FEW_POINTS, ZCAL_ERR_NONFINITE, ZCAL_ERR_DUPLICATE_POINTS, ZCAL_ERR_COLLINEAR,
    ZCAL_ERR_EDGE_ON, ZCAL_ERR_DEGENERATE_VIEW, ZCAL_ERR_NO_CONVERGENCE,
};
static const zcal_status initialize_documented[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_STATE, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE, ZCAL_ERR_TOO_FEW_VIEWS,
    ZCAL_ERR_PARALLEL_VIEWS, ZCAL_ERR_DEGENERATE_VIEW, ZCAL_ERR_BEHIND_CAMERA, ZCAL_ERR_NO_CONVERGENCE,
};
static const zcal_status refine_documented[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_STATE, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE, ZCAL_ERR_DEGENERATE_VIEW,
    ZCAL_ERR_TOO_FEW_VIEWS, ZCAL_ERR_NO_CONVERGENCE,
    ZCAL_ERR_SINGULAR, ZCAL_ERR_PARALLEL_VIEWS, ZCAL_ERR_PURE_TRANSLATION, ZCAL_ERR_BEHIND_CAMERA,
    ZCAL_ERR_DISTORTION_NOT_INVERTIBLE, ZCAL_ERR_TOO_MANY_OUTLIERS,
};
/* solve = initialize then refine */
static const zcal_status solve_documented[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_STATE, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE, ZCAL_ERR_TOO_FEW_VIEWS,
    ZCAL_ERR_PARALLEL_VIEWS, ZCAL_ERR_DEGENERATE_VIEW, ZCAL_ERR_NO_CONVERGENCE, ZCAL_ERR_SINGULAR,
    ZCAL_ERR_PURE_TRANSLATION, ZCAL_ERR_BEHIND_CAMERA, ZCAL_ERR_DISTORTION_NOT_INVERTIBLE,
    ZCAL_ERR_TOO_MANY_OUTLIERS,
};
/* zcal_camera_* on the solver's camera and the session's own points */
static const zcal_status project_documented[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG, ZCAL_ERR_BEHIND_CAMERA, ZCAL_ERR_BEYOND_VALID_RADIUS,
};
static const zcal_status undistort_documented[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG, ZCAL_ERR_SINGULAR, ZCAL_ERR_NO_CONVERGENCE,
    ZCAL_ERR_BEYOND_VALID_RADIUS,
};
static const zcal_status distort_documented[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG, ZCAL_ERR_BEYOND_VALID_RADIUS,
};
#define NDOC(a) (sizeof(a) / sizeof((a)[0]))
#define FZ_RESULT_BITS (ZCAL_RESULT_WEAK | ZCAL_RESULT_CORNERS_BEYOND_VALID | ZCAL_RESULT_FOLD_IN_DATA)

static const zcal_dist_model models[5] = {ZCAL_DIST_NONE, ZCAL_DIST_K1, ZCAL_DIST_K1K2,
                                          ZCAL_DIST_K1K2P1P2, ZCAL_DIST_K1K2P1P2K3};

static void check_camera(const zcal_camera *c, const char *what, int is_std)
{
    int k;
    fuzz_check(fz_finite(c->fx) && fz_finite(c->fy) && fz_finite(c->cx) && fz_finite(c->cy) &&
                   fz_finite(c->skew),
               "%s: ok with a non-finite intrinsic", what);
    for (k = 0; k < 5; k++) fuzz_check(fz_finite(c->dist[k]), "%s: ok with dist[%d] not finite", what, k);
    if (is_std) {
        fuzz_check(c->fx >= 0 && c->fy >= 0 && c->cx >= 0 && c->cy >= 0 && c->skew >= 0,
                   "%s: negative standard deviation", what);
        for (k = 0; k < 5; k++) fuzz_check(c->dist[k] >= 0, "%s: negative std of dist[%d]", what, k);
    } else {
        fuzz_check(c->fx > 0 && c->fy > 0, "%s: ok with fx %g fy %g", what, (double)c->fx, (double)c->fy);
    }
}

static int model_terms(zcal_dist_model m)
{
    switch (m) {
    case ZCAL_DIST_NONE: return 0;
    case ZCAL_DIST_K1: return 1;
    case ZCAL_DIST_K1K2: return 2;
    case ZCAL_DIST_K1K2P1P2: return 4;
    default: return 5;
    }
}

/* A ratio std / value against a threshold, in double: 1 clearly above, 0
 * clearly below, -1 within rounding of it (not judged). */
static int fz_above(double std, double thr, double scale)
{
    const double lim = thr * scale;
    if (std > lim * (1.0 + 1e-5) + 1e-300) return 1;
    if (std < lim * (1.0 - 1e-5)) return 0;
    return -1;
}

/* The valid-radius fields of a refined result, and the returned camera used
 * on the session's own points (view i of the session is kept_*[i]). */
static void check_domain(const zcal_calib *s, const zcal_options *opt, const zcal_result *r,
                         uint32_t width, uint32_t height)
{
    const zcal_real vr = r->valid_radius;
    zcal_real fr = -1, frd = -1;
    double rmax = 0.0;
    uint32_t i, j, nv = zcal_calib_view_count(s);
    zcal_status st;
    int w[4], weak_any = 0, weak_none = 1, k;
    fuzz_check((r->flags & ~FZ_RESULT_BITS) == 0u, "result flags 0x%x outside the defined bits", r->flags);
    fuzz_check((r->flags & ZCAL_RESULT_FOLD_IN_DATA) == 0u || (opt->flags & ZCAL_FLAG_NO_DIST_CHECK) != 0u,
               "FOLD_IN_DATA without ZCAL_FLAG_NO_DIST_CHECK");
    fuzz_check(fz_finite(vr) && vr > 0 && vr <= (zcal_real)ZCAL_VALID_RADIUS_MAX, "valid_radius %g", (double)vr);
    fuzz_check(memcmp(&r->camera.valid_radius, &vr, sizeof vr) == 0, "valid_radius %g, camera.valid_radius %g",
               (double)vr, (double)r->camera.valid_radius);
    fuzz_check(fz_finite(r->data_radius) && r->data_radius > 0, "data_radius %g", (double)r->data_radius);
    fuzz_check(fz_finite(r->valid_radius_px), "valid_radius_px %g", (double)r->valid_radius_px);
    fuzz_check(fz_finite(r->valid_area) && r->valid_area >= 0 && r->valid_area <= 1, "valid_area %g",
               (double)r->valid_area);
    if ((r->flags & ZCAL_RESULT_FOLD_IN_DATA) == 0u) {
        fuzz_check(vr > r->data_radius * (1 + (zcal_real)ZCAL_FOLD_MARGIN),
                   "no FOLD_IN_DATA, valid_radius %g within the data radius %g", (double)vr, (double)r->data_radius);
    }
    if ((r->flags & ZCAL_RESULT_CORNERS_BEYOND_VALID) == 0u) {
        fuzz_check(r->valid_area > 1 - 1e-3, "corners inside the valid radius, valid_area %g", (double)r->valid_area);
    }
    /* the solver's valid radius is the fold of its camera */
    st = zcal_camera_valid_radius(&r->camera, &fr, &frd);
    fuzz_check(st == ZCAL_OK, "zcal_camera_valid_radius of a solved camera: %s", zcal_status_str(st));
    fuzz_check(fr == vr, "valid_radius %.17g, fold of the returned camera %.17g", (double)vr, (double)fr);
    fuzz_check(fz_finite(frd), "zcal_camera_valid_radius: rd %g with ok", (double)frd);
    fuzz_check(fabs((double)frd * (double)r->camera.fx - (double)r->valid_radius_px) <=
                   8.0 * ZCAL_REAL_EPS * fabs((double)r->valid_radius_px),
               "valid_radius_px %.17g, fx rd = %.17g", (double)r->valid_radius_px, (double)frd * (double)r->camera.fx);
    /* WEAK: std(fx)/fx or std(fy)/fy above weak_focal, std(cx)/w or std(cy)/h above weak_center */
    w[0] = fz_above((double)r->std.fx, (double)opt->weak_focal, (double)r->camera.fx);
    w[1] = fz_above((double)r->std.fy, (double)opt->weak_focal, (double)r->camera.fy);
    w[2] = fz_above((double)r->std.cx, (double)opt->weak_center, (double)width);
    w[3] = fz_above((double)r->std.cy, (double)opt->weak_center, (double)height);
    for (k = 0; k < 4; k++) {
        weak_any |= (w[k] == 1);
        weak_none &= (w[k] == 0);
    }
    if (weak_any) fuzz_check((r->flags & ZCAL_RESULT_WEAK) != 0u, "std above a threshold, WEAK not set");
    if (weak_none) fuzz_check((r->flags & ZCAL_RESULT_WEAK) == 0u, "every std below its threshold, WEAK set");
    /* every used point: projected by the returned camera (inside its valid
     * radius, by the margin), and its pixel undistorted to within it */
    for (i = 0; i < nv && i < kept_views; i++) {
        zcal_view_result v;
        zcal_real R[9];
        if (zcal_calib_view(s, i, &v) != ZCAL_OK || (v.flags & ZCAL_VIEW_REJECTED) != 0u) continue;
        if (zcal_rodrigues_to_matrix(v.pose.rvec, R, NULL) != ZCAL_OK) continue;
        for (j = 0; j < v.points && j < kept_n[i]; j++) {
            int o = 1;
            zcal_real X[3], uv[2], xy[2], back[2], pix[2];
            double Xc[3];
            int c;
            if (zcal_calib_point_outlier(s, i, j, &o) != ZCAL_OK || o != 0) continue;
            X[0] = kept_board[i][j].x;
            X[1] = kept_board[i][j].y;
            X[2] = 0;
            for (c = 0; c < 3; c++) {
                Xc[c] = (double)R[3 * c] * (double)X[0] + (double)R[3 * c + 1] * (double)X[1] + (double)v.pose.tvec[c];
            }
            if (Xc[2] > 0) rmax = fmax(rmax, sqrt(Xc[0] * Xc[0] + Xc[1] * Xc[1]) / Xc[2]);
            st = zcal_camera_project(&r->camera, &v.pose, X, uv, NULL);
            fuzz_check(st == ZCAL_OK || fz_status_in(st, project_documented, NDOC(project_documented)),
                       "project: status %s", zcal_status_str(st));
            if ((r->flags & ZCAL_RESULT_FOLD_IN_DATA) == 0u) {
                fuzz_check(st == ZCAL_OK, "view %u point %u: used by the solve, projected with %s", i, j,
                           zcal_status_str(st));
            }
            xy[0] = xy[1] = (zcal_real)-7;
            pix[0] = kept_image[i][j].x;
            pix[1] = kept_image[i][j].y;
            st = zcal_camera_undistort(&r->camera, pix, xy);
            fuzz_check(st == ZCAL_OK || fz_status_in(st, undistort_documented, NDOC(undistort_documented)),
                       "undistort: status %s", zcal_status_str(st));
            if (st != ZCAL_OK) {
                fuzz_check(xy[0] == (zcal_real)-7 && xy[1] == (zcal_real)-7, "undistort: output written on %s",
                           zcal_status_str(st));
                continue;
            }
            fuzz_check(fz_finite(xy[0]) && fz_finite(xy[1]), "undistort: ok, not finite");
            fuzz_check(xy[0] * xy[0] + xy[1] * xy[1] <= vr * vr, "undistort: ok at radius %g beyond %g",
                       sqrt((double)xy[0] * xy[0] + (double)xy[1] * xy[1]), (double)vr);
            st = zcal_camera_distort(&r->camera, xy, back);
            fuzz_check(st == ZCAL_OK || st == ZCAL_ERR_NONFINITE, "distort of an undistorted point: %s",
                       zcal_status_str(st));
            fuzz_check(fz_status_in(st, distort_documented, NDOC(distort_documented)), "distort: status %s",
                       zcal_status_str(st));
        }
    }
    /* data_radius: the largest radius of a used point */
    if (kept_views >= nv && rmax > 0.0) {
        fuzz_check(rmax <= (double)r->data_radius * (1.0 + 1e-4) + 1e-12 &&
                       rmax >= (double)r->data_radius * (1.0 - 1e-4) - 1e-12,
                   "data_radius %.9g, largest radius of a used point %.9g", (double)r->data_radius, rmax);
    }
}

/* Checks common to a successful initialize, refine or solve (solve: 1 for zcal_calib_solve). */
static void check_result(const zcal_calib *s, const zcal_options *opt, const zcal_result *r,
                         uint32_t width, uint32_t height, int refined, int solve)
{
    uint32_t i, nv = zcal_calib_view_count(s), used = 0, pts = 0;
    const int guess = (opt->flags & ZCAL_FLAG_USE_GUESS) != 0u;
    int k;
    check_camera(&r->camera, "camera", 0);
    for (k = model_terms(opt->dist); k < 5; k++) {
        fuzz_check(r->camera.dist[k] == 0, "dist[%d] = %g outside the model", k, (double)r->camera.dist[k]);
    }
    fuzz_check(fz_finite(r->init_rms) && r->init_rms >= 0, "init_rms %g", (double)r->init_rms);
    fuzz_check(r->init >= ZCAL_INIT_ZHANG && r->init <= ZCAL_INIT_RADIAL, "init kind %d", (int)r->init);
    /* only a solve starts from the radial camera; only USE_GUESS from the guess, and initialize then only */
    if (!solve) fuzz_check(r->init != ZCAL_INIT_RADIAL, "init radial outside zcal_calib_solve");
    if (!guess) fuzz_check(r->init != ZCAL_INIT_GUESS, "init guess without ZCAL_FLAG_USE_GUESS");
    if (guess && !solve) fuzz_check(r->init == ZCAL_INIT_GUESS, "USE_GUESS, init kind %d", (int)r->init);
    fuzz_check(r->views_used >= 1u && r->views_used <= nv, "views_used %u of %u", r->views_used, nv);
    if (!refined) {
        /* initialize: "others zero" (the library sets starts 1 and rms = init_rms) */
        fuzz_check(r->flags == 0u && r->data_radius == 0 && r->valid_radius == 0 && r->valid_radius_px == 0 &&
                       r->valid_area == 0,
                   "initialize: flags 0x%x data_radius %g valid_radius %g valid_radius_px %g valid_area %g", r->flags,
                   (double)r->data_radius, (double)r->valid_radius, (double)r->valid_radius_px,
                   (double)r->valid_area);
        fuzz_check(r->starts <= 1u, "initialize: starts %u", r->starts);
    }
    if (refined) {
        /* the starts: the guess (USE_GUESS), closed form, radial camera, focal search */
        const uint32_t nstarts = guess ? 4u : 3u;
        fuzz_check(r->starts >= 1u && r->starts <= (solve ? nstarts : 4u), "starts %u (solve %d, guess %d)",
                   r->starts, solve, guess);
        if (solve && r->starts < nstarts) {
            /* it stopped early: the solution it stopped at was good enough, and the best is no worse */
            fuzz_check(!(r->rms > opt->retry_rms) || r->rms < (zcal_real)ZCAL_RETRY_EXACT_RMS,
                       "stopped after %u of %u starts with rms %g > retry_rms %g", r->starts, nstarts,
                       (double)r->rms, (double)opt->retry_rms);
        }
        check_domain(s, opt, r, width, height);
        check_camera(&r->std, "std", 1);
        fuzz_check(fz_finite(r->rms) && r->rms >= 0, "rms %g", (double)r->rms);
        fuzz_check(fz_finite(r->sigma) && r->sigma >= 0, "sigma %g", (double)r->sigma);
        fuzz_check(r->stop != ZCAL_STOP_NONE && r->stop != ZCAL_STOP_MAX_ITER, "stop %d with ok", (int)r->stop);
        fuzz_check(r->iterations <= opt->max_iterations, "iterations %u > %u", r->iterations,
                   opt->max_iterations);
        fuzz_check(r->views_used + r->views_rejected == nv, "views %u + %u != %u", r->views_used,
                   r->views_rejected, nv);
    }
    for (i = 0; i < nv; i++) {
        zcal_view_result v;
        zcal_status st = zcal_calib_view(s, i, &v);
        fuzz_check(st == ZCAL_OK, "zcal_calib_view(%u) after a solve: %s", i, zcal_status_str(st));
        for (k = 0; k < 3; k++) {
            fuzz_check(fz_finite(v.pose.rvec[k]) && fz_finite(v.pose.tvec[k]), "view %u: pose not finite", i);
        }
        fuzz_check(fz_finite(v.rms) && v.rms >= 0, "view %u: rms %g", i, (double)v.rms);
        fuzz_check(v.outliers <= v.points, "view %u: %u outliers of %u points", i, v.outliers, v.points);
        if ((v.flags & ZCAL_VIEW_REJECTED) == 0u) {
            used++;
            pts += v.points - v.outliers;
        }
        {
            /* per point: 1 for an outlier or any point of a rejected view */
            uint32_t j, nout = 0;
            int o = 5;
            for (j = 0; j < v.points; j++) {
                st = zcal_calib_point_outlier(s, i, j, &o);
                fuzz_check(st == ZCAL_OK && (o == 0 || o == 1), "point_outlier(%u, %u): %s, %d", i, j,
                           zcal_status_str(st), o);
                nout += (uint32_t)o;
            }
            fuzz_check(zcal_calib_point_outlier(s, i, v.points, &o) == ZCAL_ERR_ARG,
                       "point_outlier(%u, points) not ARG", i);
            if ((v.flags & ZCAL_VIEW_REJECTED) != 0u) {
                fuzz_check(nout == v.points, "view %u rejected, %u of %u points flagged", i, nout, v.points);
            } else {
                fuzz_check(nout == v.outliers, "view %u: %u points flagged, %u outliers", i, nout, v.outliers);
            }
        }
    }
    fuzz_check(used == r->views_used, "views_used %u, %u views not rejected", r->views_used, used);
    fuzz_check(pts == r->points_used, "points_used %u, views hold %u", r->points_used, pts);
    {
        zcal_view_result v;
        fuzz_check(zcal_calib_view(s, nv, &v) == ZCAL_ERR_ARG, "zcal_calib_view(count) not ARG");
    }
    if (refined) {
        /* firmware stores the result: it must be a valid blob */
        zcal_blob_calib b;
        unsigned char buf[ZCAL_BLOB_MAX_BYTES];
        zcal_status st = zcal_blob_from_result(r, opt, width, height, &b);
        fuzz_check(st == ZCAL_OK, "blob_from_result %d", (int)st);
        st = zcal_blob_write(&b, ZCAL_BLOB_REAL_F64, buf, sizeof buf, NULL);
        fuzz_check(st == ZCAL_OK, "a successful solve cannot be stored: %s", zcal_status_str(st));
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in;
    zcal_calib s;
    zcal_calib_config cfg;
    zcal_grid grid;
    zcal_options opt;
    zcal_result res, res0;
    zcal_status st;
    fz_cam cam;
    size_t need, bytes;
    unsigned char *w;
    uint32_t nviews, v, i, cols = 0, rows = 0;
    uint8_t b, seq;
    double pitch = 1.0;
    int opt_bad;

    fz_init(&in, data, size);
    kept_views = 0;
    dump_cfg = NULL;
    dump_opt = NULL;
    fz_on_fail = dump_session;
    /* ---- configuration ---- */
    memset(&cfg, 0, sizeof cfg);
    cfg.max_views = 1u + fz_u8(&in) % FZ_VIEWS;
    cfg.max_points = 4u + fz_u8(&in) % (FZ_POINTS - 3u);
    b = fz_u8(&in);
    if (b < 240u) {
        cfg.image_width = 64u + (uint32_t)b * 16u;
        cfg.image_height = 48u + (uint32_t)fz_u8(&in) * 12u;
    } else {
        cfg.image_width = fz_u32(&in);
        cfg.image_height = fz_u32(&in);
    }
    b = fz_u8(&in);
    if (b >= 128u) {
        cols = 2u + b % 8u;
        rows = 2u + fz_u8(&in) % 8u;
        pitch = fz_range(&in, 0.001, 100.0);
        grid.cols = cols;
        grid.rows = rows;
        grid.pitch = (fz_u8(&in) < 250u) ? (zcal_real)pitch : fz_special(fz_u8(&in));
        cfg.grid = &grid;
    } else {
        pitch = fz_range(&in, 0.001, 100.0);
    }
    need = zcal_workspace_bytes(cfg.max_views, cfg.max_points, cfg.grid != NULL);
    w = ws + fz_u8(&in) % 8u; /* any alignment */
    bytes = need;
    b = fz_u8(&in);
    if (b >= 248u && need > 0u) bytes = need - 1u - (b - 248u); /* short workspace */
    if (bytes > sizeof ws - 8u) bytes = sizeof ws - 8u;
    memset(ws, fz_u8(&in), sizeof ws); /* contents must not matter */

    dump_cfg = &cfg;
    st = zcal_calib_init(&s, &cfg, w, bytes);
    fuzz_check(st == ZCAL_OK || fz_status_in(st, init_documented, NDOC(init_documented)),
               "init: status %s", zcal_status_str(st));
    if (need != 0u && bytes < need) {
        fuzz_check(st != ZCAL_OK, "init accepted a workspace of %zu < %zu bytes", bytes, need);
    }
    if (st != ZCAL_OK) return 0;

    /* ---- options ---- */
    zcal_options_default(&opt);
    b = fz_u8(&in);
    opt.dist = (b < 250u) ? models[b % 5u] : (zcal_dist_model)(b - 247u); /* 3, 6, 7, 8: invalid */
    opt.flags = fz_u8(&in) & 0x3Fu;
    opt.max_iterations = 1u + fz_u8(&in) % 25u;
    b = fz_u8(&in);
    if (b == 255u) opt.max_iterations = 0u;               /* ARG */
    if (b == 254u) opt.max_iterations = ZCAL_LM_HARD_MAX_ITER + 1u; /* ARG */
    if (b == 253u) opt.ftol = fz_special(fz_u8(&in));
    /* the weak-solution thresholds and retry_rms: special values (NaN, +-Inf,
     * +-huge: refused; 0, -0, tiny: accepted), every start, always weak */
    if (b == 252u) opt.weak_focal = fz_special(fz_u8(&in));
    if (b == 251u) opt.weak_center = fz_special(fz_u8(&in));
    if (b == 250u) opt.retry_rms = fz_special(fz_u8(&in));
    if (b == 249u) opt.retry_rms = 0;
    if (b == 248u) opt.weak_focal = opt.weak_center = 0;
    opt_bad = !fz_finite(opt.weak_focal) || !fz_finite(opt.weak_center) || !fz_finite(opt.retry_rms) ||
              opt.weak_focal < 0 || opt.weak_center < 0 || opt.retry_rms < 0;
    opt.robust_rounds = fz_u8(&in) % 3u;
    if ((opt.flags & ZCAL_FLAG_USE_GUESS) != 0u || (opt.flags & 0x06u) != 0u) {
        opt.guess.fx = (zcal_real)fz_range(&in, 50.0, 5000.0);
        opt.guess.fy = (zcal_real)fz_range(&in, 50.0, 5000.0);
        opt.guess.cx = (zcal_real)(0.5 * (double)cfg.image_width);
        opt.guess.cy = (zcal_real)(0.5 * (double)cfg.image_height);
        if (fz_u8(&in) >= 250u) opt.guess.fx = fz_special(fz_u8(&in));
    }
    seq = fz_u8(&in);
    dump_opt = &opt;

    /* ---- views ---- */
    fz_camera(&in, cfg.image_width > 0u ? (cfg.image_width < 100000u ? cfg.image_width : 100000u) : 1u,
              cfg.image_height > 0u ? (cfg.image_height < 100000u ? cfg.image_height : 100000u) : 1u, &cam);
    nviews = fz_u8(&in) % (FZ_VIEWS + 2u);
    for (v = 0; v < nviews; v++) {
        uint32_t n, before = zcal_calib_view_count(&s), c;
        uint8_t kind = fz_u8(&in);
        const zcal_point2 *pb = board;
        zcal_homography_info info;
        c = (cfg.grid != NULL && kind < 200u) ? cols * rows : 0u;
        n = (c != 0u) ? c : fz_u8(&in) % (FZ_POINTS + 4u);
        if (n > FZ_POINTS + 8u) n = FZ_POINTS + 8u;
        if (kind < 200u) {
            /* synthetic: a grid seen by cam from a pose drawn from the input */
            double R[9], t[3], gc = (cfg.grid != NULL) ? (double)cols : 7.0;
            double bw = (gc - 1.0) * pitch, bh = ((double)((n + (uint32_t)gc - 1u) / (uint32_t)gc) - 1.0) * pitch;
            double noise = (kind < 100u) ? 0.0 : fz_range(&in, 0.0, 1.0);
            fz_pose(&in, bw > 0.0 ? bw : pitch, bh > 0.0 ? bh : pitch, R, t);
            for (i = 0; i < n; i++) {
                double X = (double)(i % (uint32_t)gc) * pitch, Y = (double)(i / (uint32_t)gc) * pitch;
                double uu = -1.0, vv = -1.0;
                board[i].x = (zcal_real)X;
                board[i].y = (zcal_real)Y;
                if (fz_project(&cam, R, t, X, Y, &uu, &vv)) {
                    uu += noise * fz_range(&in, -1.0, 1.0);
                    vv += noise * fz_range(&in, -1.0, 1.0);
                }
                image[i].x = (zcal_real)uu;
                image[i].y = (zcal_real)vv;
            }
            if (n > 0u && fz_u8(&in) >= 230u) { /* one wild value */
                uint32_t k = fz_u8(&in) % n;
                zcal_real *slot[4] = {&board[k].x, &board[k].y, &image[k].x, &image[k].y};
                *slot[fz_u8(&in) % 4u] = fz_real(&in);
            }
        } else {
            for (i = 0; i < n; i++) {
                board[i].x = fz_real(&in);
                board[i].y = fz_real(&in);
                image[i].x = fz_real(&in);
                image[i].y = fz_real(&in);
            }
        }
        if (cfg.grid != NULL) pb = (kind % 16u == 15u) ? board : NULL; /* board given to a grid session: ARG */
        st = zcal_calib_add_view(&s, pb, image, n, (kind & 1u) ? &info : NULL);
#ifdef FZ_TRACE
        fprintf(stderr, "trace: add_view n=%u kind=%u: %s\n", n, (unsigned)kind, zcal_status_str(st));
#endif
        if (st == ZCAL_OK && kept_views < FZ_VIEWS) {
            for (i = 0; i < n; i++) {
                if (cfg.grid != NULL) { /* the grid's own points, for the reproducer */
                    kept_board[kept_views][i].x = (zcal_real)(i % cols) * cfg.grid->pitch;
                    kept_board[kept_views][i].y = (zcal_real)(i / cols) * cfg.grid->pitch;
                } else {
                    kept_board[kept_views][i] = board[i];
                }
                kept_image[kept_views][i] = image[i];
            }
            kept_n[kept_views++] = n;
        }
        fuzz_check(st == ZCAL_OK || fz_status_in(st, add_documented, NDOC(add_documented)),
                   "add_view: status %s", zcal_status_str(st));
        if (before >= cfg.max_views) fuzz_check(st != ZCAL_OK, "add_view beyond max_views accepted");
        if (n > cfg.max_points || n < 4u) fuzz_check(st != ZCAL_OK, "add_view with n = %u accepted", n);
        fuzz_check(zcal_calib_view_count(&s) == before + (st == ZCAL_OK ? 1u : 0u),
                   "view count %u after %s (was %u)", zcal_calib_view_count(&s), zcal_status_str(st), before);
    }

    /* ---- solve ---- */
#ifdef FZ_TRACE /* build with -DFZ_TRACE to see where inputs end up */
    fprintf(stderr, "trace: %u views held, dist %d flags 0x%x seq %u\n", zcal_calib_view_count(&s),
            (int)opt.dist, (unsigned)opt.flags, (unsigned)seq);
#endif
    memset(&res, 0x3C, sizeof res);
    memcpy(&res0, &res, sizeof res);
    if ((seq & 3u) != 0u) {
        st = zcal_calib_solve(&s, &opt, &res);
#ifdef FZ_TRACE
        fprintf(stderr, "trace: solve %s rms %g starts %u init %s flags 0x%x\n", zcal_status_str(st), (double)res.rms,
                (unsigned)res.starts, zcal_init_str(res.init), (unsigned)res.flags);
#endif
        fuzz_check(st == ZCAL_OK || fz_status_in(st, solve_documented, NDOC(solve_documented)),
                   "solve: status %s", zcal_status_str(st));
        if (opt_bad) fuzz_check(st == ZCAL_ERR_NONFINITE || st == ZCAL_ERR_ARG, "solve: bad option, status %s",
                                zcal_status_str(st));
        if (st != ZCAL_OK) {
            fuzz_check(memcmp(&res, &res0, sizeof res) == 0, "solve: result written on failure (%s)",
                       zcal_status_str(st));
            return 0;
        }
        check_result(&s, &opt, &res, cfg.image_width, cfg.image_height, 1, 1);
    } else {
        st = zcal_calib_initialize(&s, &opt, &res);
        fuzz_check(st == ZCAL_OK || fz_status_in(st, initialize_documented, NDOC(initialize_documented)),
                   "initialize: status %s", zcal_status_str(st));
        if (opt_bad) fuzz_check(st == ZCAL_ERR_NONFINITE || st == ZCAL_ERR_ARG, "initialize: bad option, status %s",
                                zcal_status_str(st));
        if (st != ZCAL_OK) {
            fuzz_check(memcmp(&res, &res0, sizeof res) == 0, "initialize: result written on failure");
            return 0;
        }
        check_result(&s, &opt, &res, cfg.image_width, cfg.image_height, 0, 0);
        memset(&res, 0x3C, sizeof res);
        st = zcal_calib_refine(&s, &opt, &res);
        fuzz_check(st == ZCAL_OK || fz_status_in(st, refine_documented, NDOC(refine_documented)),
                   "refine: status %s", zcal_status_str(st));
        if (st != ZCAL_OK) {
            fuzz_check(memcmp(&res, &res0, sizeof res) == 0, "refine: result written on failure");
            return 0;
        }
        check_result(&s, &opt, &res, cfg.image_width, cfg.image_height, 1, 0);
    }
    /* a second add after a solve is allowed or refused with a documented status, never a crash */
    if ((seq & 4u) != 0u) {
        st = zcal_calib_add_view(&s, cfg.grid ? NULL : board, image, 4u, NULL);
        fuzz_check(st == ZCAL_OK || fz_status_in(st, add_documented, NDOC(add_documented)),
                   "add_view after solve: %s", zcal_status_str(st));
    }
    return 0;
}
