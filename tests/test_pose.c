/* test_pose.c - pose of a calibrated camera (zcal_pose.h): recovery of planar
 * and 3-D poses through strong distortion, IPPE's two solutions, the
 * ambiguity flag, the covariance against the spread over noise draws, the
 * guess path, and every status with outputs untouched. */
#include "ztest.h"

#include <string.h>

#include "zcal_pose.h"

#define NPTS ZCAL_TEST_POINTS

/* Noise-free recovery: rotation (radians) and translation (relative). */
#define ZT_TOL_POSE_ROT ZT_TOL_RECOVER
#define ZT_TOL_POSE_T ZT_TOL_RECOVER

/* A scene: the camera (reference and as zcal sees it), the pose, its points. */
typedef struct scene {
    zt_camera c;
    zcal_camera zc;
    zt_pose p;
    zcal_point2 board[NPTS];
    zcal_point2 image[NPTS];
} scene;

/* A call refused with want, the result (res) byte for byte as before (ref). */
#define FAILS(call, want)                                                                        \
    do {                                                                                         \
        ZT_STATUS(call, want);                                                                   \
        assert_memory_equal(&res, &ref, sizeof res);                                             \
    } while (0)

/* The camera as the library sees it, with the valid radius the solver would set. */
static void to_zcal(scene *s)
{
    zcal_real vr;
    zt_to_zcal(&s->c, &s->zc);
    assert_int_equal(zcal_camera_valid_radius(&s->zc, &vr, NULL), ZCAL_OK);
    s->zc.valid_radius = vr;
}

/* Normalised radius of the farthest image corner. */
static double corner_radius(const zt_camera *c)
{
    const double hx = fmax(c->cx + 0.5, c->width - 0.5 - c->cx) / c->fx;
    const double hy = fmax(c->cy + 0.5, c->height - 0.5 - c->cy) / c->fy;
    return sqrt(hx * hx + hy * hy);
}

/* A random camera: a realistic lens (radial, tangential, k3, skew), or k1 = -0.4
 * alone with a field of view whose corners stay inside its fold (0.91). */
static void random_camera(zt_rng *r, int k1_only, zt_camera *c)
{
    unsigned tries;
    for (tries = 0; tries < 1000u; ++tries) {
        unsigned k;
        zt_random_camera(r, ZT_RADIAL | ZT_TANGENTIAL | ZT_K3 | ZT_SKEW, c);
        if (!k1_only) {
            return;
        }
        for (k = 0; k < 5; ++k) {
            c->dist[k] = 0.0;
        }
        c->dist[0] = -0.4;
        if (corner_radius(c) < 0.8) {
            return;
        }
    }
    fail_msg("no camera with its corners inside the fold");
}

/* A random view of the board at `far` times the distance zt_random_pose gives
 * (the same direction: a smaller board, still in the image). */
static void random_view(zt_rng *r, int k1_only, double far, double sigma, scene *s)
{
    unsigned k;
    random_camera(r, k1_only, &s->c);
    assert_true(zt_random_pose(r, &s->c, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 2.0, &s->p));
    for (k = 0; k < 3; ++k) {
        s->p.tvec[k] *= far;
    }
    assert_true(zt_make_view(&s->c, &s->p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, sigma, r,
                             s->board, s->image));
    to_zcal(s);
}

/* Rotation error (angle, radians, from the Frobenius distance) and relative
 * translation error of a pose against the truth. */
static double rot_error(const zcal_pose *e, const zt_pose *t)
{
    const double rv[3] = {e->rvec[0], e->rvec[1], e->rvec[2]};
    double A[9], B[9], f = 0.0;
    unsigned k;
    zt_rodrigues(rv, A);
    zt_rodrigues(t->rvec, B);
    for (k = 0; k < 9; ++k) {
        f += (A[k] - B[k]) * (A[k] - B[k]);
    }
    return sqrt(0.5 * f);
}

static double t_error(const zcal_pose *e, const zt_pose *t)
{
    double d = 0.0, n = 0.0;
    unsigned k;
    for (k = 0; k < 3; ++k) {
        d += (e->tvec[k] - t->tvec[k]) * (e->tvec[k] - t->tvec[k]);
        n += t->tvec[k] * t->tvec[k];
    }
    return sqrt(d / n);
}

static void check_recovered(const zcal_pose *e, const zt_pose *t, double tol_r, double tol_t)
{
    const double er = rot_error(e, t), et = t_error(e, t);
    if (!(er <= tol_r) || !(et <= tol_t)) {
        fail_msg("%s: rotation error %.3g (tol %.3g), translation %.3g (tol %.3g)", ZT_PREC, er,
                 tol_r, et, tol_t);
    }
}

/* Noise-free views through strong distortion: the true pose first, to the
 * precision's tolerance, in a handful of iterations from IPPE's start. */
static void test_planar_recovery(void **state)
{
    const unsigned views = ZT_COUNT(40u, 6u);
    double worst_r = 0.0, worst_t = 0.0;
    unsigned v, lens;
    zt_rng r;
    (void)state;
    zt_seed(&r, 101);
    for (lens = 0; lens < 2; ++lens) {
        for (v = 0; v < views; ++v) {
            scene s;
            zcal_pose_result res;
            random_view(&r, lens == 1, 1.0, 0.0, &s);
            ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, &res), ZCAL_OK);
            assert_true(res.count >= 1u && res.count <= ZCAL_POSE_MAX_SOLUTIONS);
            check_recovered(&res.sol[0].pose, &s.p, ZT_TOL_POSE_ROT, ZT_TOL_POSE_T);
            worst_r = fmax(worst_r, rot_error(&res.sol[0].pose, &s.p));
            worst_t = fmax(worst_t, t_error(&res.sol[0].pose, &s.p));
            if (res.sol[0].iterations > 5u) {
                fail_msg("%s: view %u lens %u: %u iterations (%s), count %u", ZT_PREC, v, lens,
                         (unsigned)res.sol[0].iterations, zcal_stop_str(res.sol[0].stop),
                         (unsigned)res.count);
            }
            assert_true(res.sol[0].stop != ZCAL_STOP_NONE && res.sol[0].stop != ZCAL_STOP_MAX_ITER);
            assert_true((res.flags & ZCAL_POSE_AMBIGUOUS) == 0u);
        }
    }
    print_message("%s: %u views x 2 lenses: worst rotation error %.2g rad, translation %.2g\n",
                  ZT_PREC, views, worst_r, worst_t);
}

/* A board at three times zt_random_pose's distance, still tilted 15-50
 * degrees: the flipped solution is a local minimum of its own. Both are
 * returned, the true one first, the second clearly worse (not ambiguous). */
static void test_both_solutions(void **state)
{
    const unsigned views = ZT_COUNT(20u, 4u);
    unsigned v;
    zt_rng r;
    (void)state;
    zt_seed(&r, 202);
    for (v = 0; v < views; ++v) {
        scene s;
        zcal_pose_result res;
        random_view(&r, 0, 3.0, 0.0, &s);
        ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, &res), ZCAL_OK);
        assert_int_equal(res.count, 2);
        check_recovered(&res.sol[0].pose, &s.p, ZT_TOL_POSE_ROT, ZT_TOL_POSE_T);
        /* the second: the other side of the ambiguity, far from the truth */
        assert_true(rot_error(&res.sol[1].pose, &s.p) > 0.05);
        assert_true(res.sol[1].rms > 10.0 * res.sol[0].rms + 0.1);
        assert_true(res.sol[1].stop != ZCAL_STOP_MAX_ITER);
        assert_true((res.flags & ZCAL_POSE_AMBIGUOUS) == 0u);
    }
}

/* A small, distant board seen nearly head-on (tilted 15 degrees, about 110
 * px wide in a 640 x 480 image), 0.5 px of noise: the two solutions fit
 * almost equally well and the flag says so; the same board near and steep
 * does not. (Tilted less, 8 degrees, the flipped pose is no minimum of its
 * own any more under this noise: one solution, correctly.) */
static void ambiguity_scene(double tilt_deg, double dist, double sigma, zt_rng *r, scene *s)
{
    const double tilt = tilt_deg * 3.141592653589793 / 180.0;
    const double ax[3] = {tilt * 0.8, tilt * 0.6, 0.0};
    double R[9];
    unsigned k;
    memset(&s->c, 0, sizeof s->c);
    s->c.fx = s->c.fy = 800.0;
    s->c.cx = 319.5;
    s->c.cy = 239.5;
    s->c.width = 640;
    s->c.height = 480;
    s->c.dist[0] = -0.2;
    s->c.dist[1] = 0.05;
    for (k = 0; k < 3; ++k) {
        s->p.rvec[k] = ax[k];
    }
    zt_rodrigues(ax, R);
    for (k = 0; k < 3; ++k) { /* board centre (4, 2.5) on the optical axis at dist */
        s->p.tvec[k] = -(R[k * 3 + 0] * 4.0 + R[k * 3 + 1] * 2.5);
    }
    s->p.tvec[2] += dist;
    assert_true(zt_make_view(&s->c, &s->p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, sigma, r,
                             s->board, s->image));
    to_zcal(s);
}

static void test_ambiguity_flag(void **state)
{
    const unsigned draws = ZT_COUNT(10u, 3u);
    unsigned d, flagged = 0;
    zt_rng r;
    (void)state;
    zt_seed(&r, 303);
    for (d = 0; d < draws; ++d) {
        scene s;
        zcal_pose_result res;
        ambiguity_scene(15.0, 60.0, 0.5, &r, &s);
        ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, &res), ZCAL_OK);
        if (res.count == 2u && (res.flags & ZCAL_POSE_AMBIGUOUS) != 0u) {
            assert_true(res.sol[1].rms <= ZCAL_POSE_AMBIGUITY_RATIO * res.sol[0].rms);
            assert_true(res.sol[1].rms >= res.sol[0].rms);
            ++flagged;
        } else {
            print_message("draw %u: %u solution(s), not flagged\n", d, (unsigned)res.count);
        }
        /* clear view: same camera, board near and tilted 40 degrees */
        ambiguity_scene(40.0, 14.0, 0.5, &r, &s);
        ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, &res), ZCAL_OK);
        assert_true((res.flags & ZCAL_POSE_AMBIGUOUS) == 0u);
        assert_true(rot_error(&res.sol[0].pose, &s.p) < 0.01);
    }
    /* noise can remove the second minimum now and then; all but one draw
     * must show both (measured: every draw, in both precisions) */
    if (flagged + 1u < draws) {
        fail_msg("%s: %u of %u draws flagged ambiguous", ZT_PREC, flagged, draws);
    }
}

/* The reported standard deviations against the spread of the estimates over
 * noise draws of one clear view, parameter by parameter. Full count: 200
 * draws, ratio in [0.8, 1.25] (the sample deviation of 200 draws is within
 * about 5% of the truth, so the band is some 4 of its standard deviations).
 * Quick count (emulation): 30 draws, whose sample deviation is only known to
 * 13%: the band widens to [0.65, 1.6], the 99.9% range of sqrt(30 / chi2(30)),
 * still a real test (a covariance off by sqrt(2) fails it). */
static void test_covariance_vs_spread(void **state)
{
    const unsigned draws = ZT_COUNT(200u, 30u);
    const double lo = zt_quick() ? 0.65 : 0.8, hi = zt_quick() ? 1.6 : 1.25;
    const double sigma = 0.5;
    double sq[6] = {0}, pred[6] = {0};
    unsigned d, k;
    scene s;
    zt_rng r;
    (void)state;
    zt_seed(&r, 404);
    random_view(&r, 0, 1.0, 0.0, &s);
    for (d = 0; d < draws; ++d) {
        zcal_pose_result res;
        assert_true(zt_make_view(&s.c, &s.p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, sigma, &r,
                                 s.board, s.image));
        ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, &res), ZCAL_OK);
        assert_true(rot_error(&res.sol[0].pose, &s.p) < 0.05);
        for (k = 0; k < 3; ++k) {
            const double dr = res.sol[0].pose.rvec[k] - s.p.rvec[k];
            const double dt = res.sol[0].pose.tvec[k] - s.p.tvec[k];
            sq[k] += dr * dr;
            sq[3 + k] += dt * dt;
        }
        for (k = 0; k < 6; ++k) {
            pred[k] += res.sol[0].cov[k * 6 + k];
        }
    }
    for (k = 0; k < 6; ++k) {
        const double ratio = sqrt(pred[k] / draws) / sqrt(sq[k] / draws);
        print_message("%s: parameter %u: predicted std / spread = %.3f (%u draws)\n", ZT_PREC, k,
                      ratio, draws);
        if (!(ratio >= lo && ratio <= hi)) {
            fail_msg("parameter %u: predicted std / spread %.3f outside [%.2f, %.2f]", k, ratio,
                     lo, hi);
        }
    }
}

/* The default options and the caller's sigma: the covariance scales with
 * sigma^2 (the estimated sigma is sqrt(cost / (2n - 6))). */
static void test_options_sigma(void **state)
{
    zcal_pose_options o;
    zcal_pose_result a, b;
    scene s;
    zt_rng r;
    double est2;
    unsigned k;
    (void)state;
    zcal_pose_options_default(&o);
    assert_int_equal(o.flags, 0);
    assert_int_equal(o.max_iterations, ZCAL_POSE_DEFAULT_MAX_ITER);
    assert_true(o.sigma == 0 && o.ambiguity_ratio == (zcal_real)ZCAL_POSE_AMBIGUITY_RATIO);
    zcal_pose_options_default(NULL); /* no effect, no crash */
    zt_seed(&r, 505);
    random_view(&r, 0, 1.0, 0.3, &s);
    ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &a), ZCAL_OK);
    o.sigma = 2;
    ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &b), ZCAL_OK);
    est2 = (double)a.sol[0].rms * a.sol[0].rms * NPTS / (2.0 * NPTS - 6.0);
    for (k = 0; k < 36; ++k) {
        ZT_NEAR(b.sol[0].cov[k], a.sol[0].cov[k] * 4.0 / est2,
                1e-3 * fabs(a.sol[0].cov[k] * 4.0 / est2) + 1e-30);
    }
    for (k = 0; k < 6; ++k) { /* symmetric, positive diagonal */
        unsigned j;
        assert_true(a.sol[0].cov[k * 6 + k] > 0);
        for (j = 0; j < 6; ++j) {
            assert_true(a.sol[0].cov[k * 6 + j] == a.sol[0].cov[j * 6 + k]);
        }
    }
}

/* A guess near the truth is refined to it (one solution, no flags); from a
 * far guess one iteration is not enough (ZCAL_ERR_NO_CONVERGENCE); a guess
 * with the board behind the camera is refused. */
static void test_use_guess(void **state)
{
    zcal_pose_options o;
    zcal_pose_result res, ref;
    scene s;
    zt_rng r;
    unsigned k;
    (void)state;
    zt_seed(&r, 606);
    random_view(&r, 1, 1.0, 0.0, &s);
    zcal_pose_options_default(&o);
    o.flags = ZCAL_POSE_USE_GUESS;
    for (k = 0; k < 3; ++k) {
        o.guess.rvec[k] = (zcal_real)(s.p.rvec[k] + 0.03);
        o.guess.tvec[k] = (zcal_real)(s.p.tvec[k] * 1.05);
    }
    ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res), ZCAL_OK);
    assert_int_equal(res.count, 1);
    assert_int_equal(res.flags, 0);
    check_recovered(&res.sol[0].pose, &s.p, ZT_TOL_POSE_ROT, ZT_TOL_POSE_T);
    assert_true(res.sol[0].iterations >= 1u);
    memset(&res, 0xA5, sizeof res);
    ref = res;
    for (k = 0; k < 3; ++k) {
        o.guess.rvec[k] = (zcal_real)(s.p.rvec[k] + 0.3);
        o.guess.tvec[k] = (zcal_real)(s.p.tvec[k] * 1.3);
    }
    o.max_iterations = 1;
    ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res),
              ZCAL_ERR_NO_CONVERGENCE);
    assert_memory_equal(&res, &ref, sizeof res);
    o.max_iterations = ZCAL_POSE_DEFAULT_MAX_ITER; /* the same start converges given time */
    ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res), ZCAL_OK);
    check_recovered(&res.sol[0].pose, &s.p, ZT_TOL_POSE_ROT, ZT_TOL_POSE_T);
    memset(&res, 0xA5, sizeof res);
    for (k = 0; k < 3; ++k) {
        o.guess.rvec[k] = (zcal_real)s.p.rvec[k];
        o.guess.tvec[k] = (zcal_real)-s.p.tvec[k];
    }
    ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res), ZCAL_ERR_BEHIND_CAMERA);
    assert_memory_equal(&res, &ref, sizeof res);
}

/* Every status of zcal_pose_planar, each with the result untouched. */
static void test_planar_statuses(void **state)
{
    zcal_pose_options o;
    zcal_pose_result res, ref;
    zcal_camera c;
    scene s;
    zt_rng r;
    unsigned k;
    (void)state;
    zt_seed(&r, 707);
    random_view(&r, 0, 1.0, 0.0, &s);
    memset(&res, 0xA5, sizeof res);
    ref = res;
    FAILS(zcal_pose_planar(NULL, s.board, s.image, NPTS, NULL, &res), ZCAL_ERR_NULL);
    FAILS(zcal_pose_planar(&s.zc, NULL, s.image, NPTS, NULL, &res), ZCAL_ERR_NULL);
    FAILS(zcal_pose_planar(&s.zc, s.board, NULL, NPTS, NULL, &res), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, NULL), ZCAL_ERR_NULL);
    /* n beyond the bound: refused before any point is read */
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, ZCAL_MAX_POINTS_PER_VIEW + 1u, NULL, &res),
          ZCAL_ERR_ARG);
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, 3, NULL, &res), ZCAL_ERR_TOO_FEW_POINTS);
    /* options out of range */
    zcal_pose_options_default(&o);
    o.max_iterations = 0;
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res), ZCAL_ERR_ARG);
    o.max_iterations = ZCAL_LM_HARD_MAX_ITER + 1u;
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res), ZCAL_ERR_ARG);
    zcal_pose_options_default(&o);
    o.sigma = -1;
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res), ZCAL_ERR_ARG);
    o.sigma = (zcal_real)NAN;
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res), ZCAL_ERR_NONFINITE);
    zcal_pose_options_default(&o);
    o.ambiguity_ratio = (zcal_real)0.5;
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res), ZCAL_ERR_ARG);
    o.ambiguity_ratio = (zcal_real)INFINITY;
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res), ZCAL_ERR_NONFINITE);
    zcal_pose_options_default(&o);
    o.flags = 0x80u;
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res), ZCAL_ERR_ARG);
    o.flags = ZCAL_POSE_USE_GUESS;
    o.guess.tvec[2] = (zcal_real)NAN;
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, &o, &res), ZCAL_ERR_NONFINITE);
    /* the camera */
    c = s.zc;
    c.fy = 0;
    FAILS(zcal_pose_planar(&c, s.board, s.image, NPTS, NULL, &res), ZCAL_ERR_ARG);
    c = s.zc;
    c.valid_radius = -1;
    FAILS(zcal_pose_planar(&c, s.board, s.image, NPTS, NULL, &res), ZCAL_ERR_ARG);
    c = s.zc;
    c.dist[1] = (zcal_real)NAN;
    FAILS(zcal_pose_planar(&c, s.board, s.image, NPTS, NULL, &res), ZCAL_ERR_NONFINITE);
    /* a lens limited to a radius the view's points go beyond */
    c = s.zc;
    c.valid_radius = (zcal_real)0.02;
    FAILS(zcal_pose_planar(&c, s.board, s.image, NPTS, NULL, &res),
          ZCAL_ERR_BEYOND_VALID_RADIUS);
    /* the points */
    {
        const zcal_point2 keep_b = s.board[7], keep_i = s.image[7];
        s.image[7].x = (zcal_real)NAN;
        FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, &res), ZCAL_ERR_NONFINITE);
        s.image[7] = keep_i;
        s.board[7].y = (zcal_real)INFINITY;
        FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, &res), ZCAL_ERR_NONFINITE);
        /* a repeated point is a repeated measurement, not refused */
        s.board[7] = s.board[30];
        s.image[7] = s.image[30];
        ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, &res), ZCAL_OK);
        res = ref;
        s.board[7] = keep_b;
        s.image[7] = keep_i;
    }
    {   /* every point at one place */
        zcal_point2 b1[4], i1[4];
        for (k = 0; k < 4; ++k) {
            b1[k] = s.board[3];
            i1[k] = s.image[3];
        }
        FAILS(zcal_pose_planar(&s.zc, b1, i1, 4, NULL, &res), ZCAL_ERR_DUPLICATE_POINTS);
    }
    /* board points on one line; then image points on one line (each array
     * rebuilt from the truth afterwards: no second copy on the stack) */
    for (k = 0; k < NPTS; ++k) {
        s.board[k].x = (zcal_real)k;
        s.board[k].y = (zcal_real)(2.0 * k);
    }
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, &res), ZCAL_ERR_COLLINEAR);
    assert_true(zt_make_view(&s.c, &s.p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.0, &r, s.board,
                             s.image));
    for (k = 0; k < NPTS; ++k) {
        s.image[k].x = (zcal_real)(s.c.cx + 3.0 * k - 80.0);
        s.image[k].y = (zcal_real)(s.c.cy + 1.5 * k - 40.0);
    }
    FAILS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, &res), ZCAL_ERR_EDGE_ON);
    assert_true(zt_make_view(&s.c, &s.p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.0, &r, s.board,
                             s.image));
    {
        /* three of four board points on a line: no homography */
        const zcal_point2 b4[4] = {{0, 0}, {1, 0}, {2, 0}, {0, 1}};
        const zcal_point2 i4[4] = {s.image[0], s.image[8], s.image[53], s.image[45]};
        FAILS(zcal_pose_planar(&s.zc, b4, i4, 4, NULL, &res), ZCAL_ERR_DEGENERATE_VIEW);
    }
    /* the fewest points: the board's four corners solve, noise-free, exactly */
    {
        const unsigned idx[4] = {0, ZCAL_TEST_COLS - 1u, NPTS - 1u, NPTS - ZCAL_TEST_COLS};
        zcal_point2 b4[4], i4[4];
        for (k = 0; k < 4; ++k) {
            b4[k] = s.board[idx[k]];
            i4[k] = s.image[idx[k]];
        }
        ZT_STATUS(zcal_pose_planar(&s.zc, b4, i4, 4, NULL, &res), ZCAL_OK);
        check_recovered(&res.sol[0].pose, &s.p, ZT_TOL_POSE_ROT, ZT_TOL_POSE_T);
    }
    /* and the view itself solves */
    ZT_STATUS(zcal_pose_planar(&s.zc, s.board, s.image, NPTS, NULL, &res), ZCAL_OK);
}

/* General points: NP3 points chosen in front of the camera (normalised
 * image coordinates within +-0.25 x +-0.18, depth 6..10), in a box or on a
 * tilted plane, carried to an object frame by a random pose (the truth):
 * object = R^T (Xc - t). Images through the double reference model. */
#define NP3 30u

typedef struct scene3 {
    zt_camera c;
    zcal_camera zc;
    zt_pose p;
    zcal_point3 obj[NP3];
    zcal_point2 image[NP3];
} scene3;

static void ref_project3(const zt_camera *c, const double Xc[3], double uv[2])
{
    const double x = Xc[0] / Xc[2], y = Xc[1] / Xc[2], r2 = x * x + y * y;
    const double L = 1 + c->dist[0] * r2 + c->dist[1] * r2 * r2 + c->dist[4] * r2 * r2 * r2;
    const double xd = x * L + 2 * c->dist[2] * x * y + c->dist[3] * (r2 + 2 * x * x);
    const double yd = y * L + c->dist[2] * (r2 + 2 * y * y) + 2 * c->dist[3] * x * y;
    uv[0] = c->fx * xd + c->skew * yd + c->cx;
    uv[1] = c->fy * yd + c->cy;
}

static void random_scene3(zt_rng *r, int planar, double sigma, scene3 *s)
{
    const double tilt = zt_uniform(r, 0.3, 0.8), az = zt_uniform(r, 0.0, 6.283185307179586);
    const double nrm[3] = {sin(tilt) * cos(az), sin(tilt) * sin(az), cos(tilt)};
    double R[9];
    unsigned i, k;
    random_camera(r, 0, &s->c);
    zt_to_zcal(&s->c, &s->zc);
    for (k = 0; k < 3; ++k) {
        s->p.rvec[k] = zt_uniform(r, -2.0, 2.0);
        s->p.tvec[k] = zt_uniform(r, -3.0, 3.0);
    }
    zt_rodrigues(s->p.rvec, R);
    for (i = 0; i < NP3; ++i) {
        double Xc[3], d[3], uv[2];
        if (planar) { /* on the plane through (0, 0, 8) with normal nrm */
            const double x = zt_uniform(r, -0.2, 0.2), y = zt_uniform(r, -0.15, 0.15);
            const double z = 8.0 / (nrm[0] * x + nrm[1] * y + nrm[2]) * nrm[2];
            Xc[0] = x * z;
            Xc[1] = y * z;
            Xc[2] = z;
        } else {
            const double z = zt_uniform(r, 6.0, 10.0);
            Xc[0] = zt_uniform(r, -0.25, 0.25) * z;
            Xc[1] = zt_uniform(r, -0.18, 0.18) * z;
            Xc[2] = z;
        }
        ref_project3(&s->c, Xc, uv);
        s->image[i].x = (zcal_real)(uv[0] + sigma * zt_normal(r));
        s->image[i].y = (zcal_real)(uv[1] + sigma * zt_normal(r));
        for (k = 0; k < 3; ++k) {
            d[k] = Xc[k] - s->p.tvec[k];
        }
        s->obj[i].x = (zcal_real)(R[0] * d[0] + R[3] * d[1] + R[6] * d[2]);
        s->obj[i].y = (zcal_real)(R[1] * d[0] + R[4] * d[1] + R[7] * d[2]);
        s->obj[i].z = (zcal_real)(R[2] * d[0] + R[5] * d[1] + R[8] * d[2]);
    }
}

/* Noise-free general points, not coplanar: the DLT start and the refinement
 * recover the pose; coplanar ones (a tilted plane, not Z = 0 in the object
 * frame) go the plane's way and recover it too, the true solution first. */
static void test_points_recovery(void **state)
{
    const unsigned views = ZT_COUNT(30u, 5u);
    double worst[2] = {0.0, 0.0};
    unsigned v, planar;
    zt_rng r;
    (void)state;
    zt_seed(&r, 808);
    for (planar = 0; planar < 2; ++planar) {
        for (v = 0; v < views; ++v) {
            scene3 s;
            zcal_pose_result res;
            random_scene3(&r, (int)planar, 0.0, &s);
            ZT_STATUS(zcal_pose_points(&s.zc, s.obj, s.image, NP3, NULL, &res), ZCAL_OK);
            if (!planar) {
                assert_int_equal(res.count, 1);
            }
            check_recovered(&res.sol[0].pose, &s.p, ZT_TOL_POSE_ROT, ZT_TOL_POSE_T);
            worst[planar] = fmax(worst[planar], rot_error(&res.sol[0].pose, &s.p));
            assert_true(res.sol[0].stop != ZCAL_STOP_MAX_ITER);
        }
    }
    print_message("%s: %u views: worst rotation error %.2g rad (3-D), %.2g rad (coplanar)\n",
                  ZT_PREC, views, worst[0], worst[1]);
}

/* The guess path and the statuses of zcal_pose_points, outputs untouched. */
static void test_points_statuses(void **state)
{
    zcal_pose_options o;
    zcal_pose_result res, ref;
    scene3 s;
    zt_rng r;
    unsigned k;
    (void)state;
    zt_seed(&r, 909);
    random_scene3(&r, 0, 0.2, &s);
    zcal_pose_options_default(&o);
    o.flags = ZCAL_POSE_USE_GUESS;
    for (k = 0; k < 3; ++k) {
        o.guess.rvec[k] = (zcal_real)(s.p.rvec[k] + 0.02);
        o.guess.tvec[k] = (zcal_real)(s.p.tvec[k] + 0.1);
    }
    ZT_STATUS(zcal_pose_points(&s.zc, s.obj, s.image, NP3, &o, &res), ZCAL_OK);
    assert_int_equal(res.count, 1);
    assert_true(rot_error(&res.sol[0].pose, &s.p) < 0.01);
    memset(&res, 0xA5, sizeof res);
    ref = res;
    FAILS(zcal_pose_points(NULL, s.obj, s.image, NP3, NULL, &res), ZCAL_ERR_NULL);
    FAILS(zcal_pose_points(&s.zc, NULL, s.image, NP3, NULL, &res), ZCAL_ERR_NULL);
    FAILS(zcal_pose_points(&s.zc, s.obj, NULL, NP3, NULL, &res), ZCAL_ERR_NULL);
    FAILS(zcal_pose_points(&s.zc, s.obj, s.image, ZCAL_MAX_POINTS_PER_VIEW + 1u, NULL, &res),
          ZCAL_ERR_ARG);
    FAILS(zcal_pose_points(&s.zc, s.obj, s.image, 3, NULL, &res), ZCAL_ERR_TOO_FEW_POINTS);
    /* 5 points that are not coplanar: too few for the DLT of [R | t] */
    FAILS(zcal_pose_points(&s.zc, s.obj, s.image, 5, NULL, &res), ZCAL_ERR_TOO_FEW_POINTS);
    {
        const zcal_point3 keep = s.obj[4];
        const zcal_point2 keepi = s.image[4];
        s.obj[4].z = (zcal_real)NAN;
        FAILS(zcal_pose_points(&s.zc, s.obj, s.image, NP3, NULL, &res), ZCAL_ERR_NONFINITE);
        s.obj[4] = s.obj[11]; /* a repeated point: solved */
        s.image[4] = s.image[11];
        ZT_STATUS(zcal_pose_points(&s.zc, s.obj, s.image, NP3, NULL, &res), ZCAL_OK);
        res = ref;
        s.obj[4] = keep;
        s.image[4] = keepi;
    }
    for (k = 0; k < NP3; ++k) { /* object points on one line */
        s.obj[k].x = (zcal_real)(1.0 + k);
        s.obj[k].y = (zcal_real)(2.0 - 0.5 * k);
        s.obj[k].z = (zcal_real)(3.0 * k);
    }
    FAILS(zcal_pose_points(&s.zc, s.obj, s.image, NP3, NULL, &res), ZCAL_ERR_COLLINEAR);
    zt_seed(&r, 909); /* the scene again */
    random_scene3(&r, 0, 0.2, &s);
    ZT_STATUS(zcal_pose_points(&s.zc, s.obj, s.image, NP3, NULL, &res), ZCAL_OK);
    assert_true(rot_error(&res.sol[0].pose, &s.p) < 0.01);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_planar_recovery),
        cmocka_unit_test(test_both_solutions),
        cmocka_unit_test(test_ambiguity_flag),
        cmocka_unit_test(test_covariance_vs_spread),
        cmocka_unit_test(test_options_sigma),
        cmocka_unit_test(test_use_guess),
        cmocka_unit_test(test_planar_statuses),
        cmocka_unit_test(test_points_recovery),
        cmocka_unit_test(test_points_statuses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
