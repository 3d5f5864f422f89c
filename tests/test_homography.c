/* test_homography.c - normalised DLT + ML refinement, and its named failures. */
#include "ztest.h"

#define BIG_N ZCAL_TEST_BIG_POINTS

/* Where H maps the board point (X, Y). */
static void map_h(const double H[9], double X, double Y, double *u, double *v)
{
    const double w = H[6] * X + H[7] * Y + H[8];
    *u = (H[0] * X + H[1] * Y + H[2]) / w;
    *v = (H[3] * X + H[4] * Y + H[5]) / w;
}

/* Largest pixel distance between two homographies over the board (and a
 * margin of one square around it). */
static double h_distance(const zcal_real Hz[9], const double H[9], unsigned cols, unsigned rows)
{
    double Hd[9], worst = 0.0, X, Y;
    unsigned i;
    for (i = 0; i < 9; ++i) {
        Hd[i] = Hz[i];
    }
    for (Y = -1.0; Y <= rows; Y += 0.5) {
        for (X = -1.0; X <= cols; X += 0.5) {
            double u1, v1, u2, v2;
            map_h(Hd, X, Y, &u1, &v1);
            map_h(H, X, Y, &u2, &v2);
            worst = fmax(worst, hypot(u1 - u2, v1 - v2));
        }
    }
    return worst;
}

/* Without the maximum-likelihood refinement (ZCAL_WITH_HOMOGRAPHY_ML 0) the
 * float DLT alone does not reach the noise-free tolerances, which are the
 * ML's: such a build prints the error it reaches and skips (test-minimal). */
#if !ZCAL_WITH_HOMOGRAPHY_ML && defined(ZCAL_REAL_FLOAT)
#define TH_DLT_ONLY_FLOAT 1
#else
#define TH_DLT_ONLY_FLOAT 0
#endif

static void dlt_only_skip(double worst_ratio)
{
    print_message("float, DLT alone (ZCAL_WITH_HOMOGRAPHY_ML 0): worst error %.3g times the ML's "
                  "tolerance, which is not claimed: skipped\n", worst_ratio);
    skip();
}

/* Noise-free views of c: H within tol (pixels) of the truth; returns the
 * worst error over tol. */
static double check_exact(const zt_camera *c, zt_rng *r, unsigned trials, double tol)
{
    double worst = 0.0;
    unsigned t;
    for (t = 0; t < trials; ++t) {
        zcal_point2 b[ZCAL_TEST_POINTS], im[ZCAL_TEST_POINTS];
        zcal_homography_info info;
        zcal_real H[9];
        double Ht[9], d;
        zt_pose p;
        assert_true(zt_random_pose(r, c, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 2.0, &p));
        assert_true(zt_make_view(c, &p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.0, r, b, im));
        ZT_STATUS(zcal_homography_estimate(b, im, ZCAL_TEST_POINTS, H, &info), ZCAL_OK);
        zt_homography(c, &p, Ht);
        d = h_distance(H, Ht, ZCAL_TEST_COLS, ZCAL_TEST_ROWS);
        worst = fmax(worst, d / tol);
        if (!TH_DLT_ONLY_FLOAT && !(d <= tol)) {
            fail_msg("%s: homography off by %.3g px (tol %.3g), image %ux%u", ZT_PREC, d, tol,
                     c->width, c->height);
        }
        assert_true(info.svd_sweeps >= 1 && info.svd_sweeps <= ZCAL_SVD_MAX_SWEEPS);
        assert_true(info.ml_iterations <= (ZCAL_WITH_HOMOGRAPHY_ML ? ZCAL_HOMOGRAPHY_MAX_ITER : 0));
        assert_true(info.rcond > 0 && info.rcond <= 1);
        ZT_NEAR(H[8], 1.0, 1e-6);
    }
    return worst;
}

static void test_exact_on_random_cameras(void **state)
{
    double worst = 0.0;
    zt_rng r;
    unsigned k;
    (void)state;
    zt_seed(&r, 30);
    for (k = 0; k < (ZCAL_TEST_H_TRIALS * 3 + 3) / 4; ++k) {
        zt_camera c;
        zt_random_camera(&r, ZT_SKEW, &c);
        worst = fmax(worst, check_exact(&c, &r, 5, ZT_TOL_H_PX * c.width / 4000.0 + ZT_TOL_H_PX * 0.1));
    }
    if (TH_DLT_ONLY_FLOAT) {
        dlt_only_skip(worst);
    }
}

/* 4000 x 3000 pixels: without Hartley normalisation the float DLT loses the
 * null vector (column scales differ by ~1e7); with it the error stays at the
 * float rounding level of the pixel coordinates. */
static void test_float_accuracy_4000px(void **state)
{
    const zt_camera c = {3600, 3610, 2010, 1490, 0, {0, 0, 0, 0, 0}, 4000, 3000};
    zt_rng r;
    double worst;
    (void)state;
    zt_seed(&r, 31);
    worst = check_exact(&c, &r, ZCAL_TEST_H_TRIALS, ZT_TOL_H_PX);
    if (TH_DLT_ONLY_FLOAT) {
        dlt_only_skip(worst);
    }
}

/* With noise the ML estimate minimises the image error: its RMS can be no
 * larger than that of the true homography on the same noisy points. */
static void test_ml_is_optimal_under_noise(void **state)
{
    const zt_camera c = {800, 800, 320, 240, 0, {0, 0, 0, 0, 0}, 640, 480};
    zt_rng r;
    unsigned t;
    (void)state;
    ZT_NEEDS(ZCAL_WITH_HOMOGRAPHY_ML);
    zt_seed(&r, 32);
    for (t = 0; t < ZCAL_TEST_H_TRIALS; ++t) {
        zcal_point2 b[ZCAL_TEST_POINTS], im[ZCAL_TEST_POINTS];
        zcal_homography_info info;
        zcal_real H[9];
        double Ht[9], ss = 0.0, d;
        zt_pose p;
        unsigned i;
        assert_true(zt_random_pose(&r, &c, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 2.0, &p));
        assert_true(zt_make_view(&c, &p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.5, &r, b, im));
        ZT_STATUS(zcal_homography_estimate(b, im, ZCAL_TEST_POINTS, H, &info), ZCAL_OK);
        zt_homography(&c, &p, Ht);
        for (i = 0; i < ZCAL_TEST_POINTS; ++i) {
            double u, v;
            map_h(Ht, b[i].x, b[i].y, &u, &v);
            ss += (u - im[i].x) * (u - im[i].x) + (v - im[i].y) * (v - im[i].y);
        }
        if (!((double)info.rms <= sqrt(ss / ZCAL_TEST_POINTS) * (1 + 1e-5))) {
            fail_msg("ML rms %.6f > true-H rms %.6f", (double)info.rms, sqrt(ss / ZCAL_TEST_POINTS));
        }
        d = h_distance(H, Ht, ZCAL_TEST_COLS, ZCAL_TEST_ROWS);
        assert_true(d < 2.0); /* and close to the truth at this noise */
    }
}

static zcal_point2 big_b[BIG_N], big_i[BIG_N];

/* Many points: memory does not grow (fixed-size locals), the result stays exact. */
static void test_many_points(void **state)
{
    const zt_camera c = {1000, 1000, 640, 480, 0, {0, 0, 0, 0, 0}, 1280, 960};
    const zt_pose p = {{0.3, -0.2, 0.1}, {-60, -40, 150}};
    double Ht[9];
    zcal_real H[9];
    /* the duplicate check is O(n^2): fewer points under zt_quick */
    const unsigned n = ZT_COUNT(BIG_N, ZCAL_TEST_QUICK_BIG_POINTS);
    unsigned i;
    (void)state;
    for (i = 0; i < n; ++i) {
        double u, v;
        const double X = (i % 200) * 0.6, Y = (i / 200) * 0.8;
        assert_true(zt_project(&c, &p, X, Y, &u, &v));
        big_b[i].x = (zcal_real)X;
        big_b[i].y = (zcal_real)Y;
        big_i[i].x = (zcal_real)u;
        big_i[i].y = (zcal_real)v;
    }
    ZT_STATUS(zcal_homography_estimate(big_b, big_i, n, H, NULL), ZCAL_OK);
    zt_homography(&c, &p, Ht);
    if (TH_DLT_ONLY_FLOAT) {
        dlt_only_skip(h_distance(H, Ht, 120, 80) / (ZT_TOL_H_PX * 20));
    }
    assert_true(h_distance(H, Ht, 120, 80) < ZT_TOL_H_PX * 20);
}

static void make_grid(zcal_point2 *b, zcal_point2 *im, unsigned n)
{
    unsigned i;
    for (i = 0; i < n; ++i) {
        b[i].x = (zcal_real)(i % 4);
        b[i].y = (zcal_real)(i / 4);
        im[i].x = (zcal_real)(100 + 20 * (i % 4) + 0.5 * (i / 4));
        im[i].y = (zcal_real)(80 + 18 * (i / 4) + 0.3 * (i % 4));
    }
}

static void test_named_failures(void **state)
{
    zcal_point2 b[16], im[16];
    zcal_real H[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    const zcal_real H0[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    unsigned i;
    (void)state;
    make_grid(b, im, 16);
    ZT_STATUS(zcal_homography_estimate(b, im, 16, H, NULL), ZCAL_OK);
    for (i = 0; i < 9; ++i) {
        H[i] = 0;
    }
    ZT_STATUS(zcal_homography_estimate(NULL, im, 16, H, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_homography_estimate(b, NULL, 16, H, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_homography_estimate(b, im, 16, NULL, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_homography_estimate(b, im, 3, H, NULL), ZCAL_ERR_TOO_FEW_POINTS);
    ZT_STATUS(zcal_homography_estimate(b, im, 0, H, NULL), ZCAL_ERR_TOO_FEW_POINTS);
    ZT_STATUS(zcal_homography_estimate(b, im, ZCAL_MAX_POINTS_PER_VIEW + 1u, H, NULL), ZCAL_ERR_ARG);
    /* collinear board: the first row only */
    ZT_STATUS(zcal_homography_estimate(b, im, 4, H, NULL), ZCAL_ERR_COLLINEAR);
    /* duplicate board point */
    make_grid(b, im, 16);
    b[7] = b[3];
    ZT_STATUS(zcal_homography_estimate(b, im, 16, H, NULL), ZCAL_ERR_DUPLICATE_POINTS);
    /* duplicate image point (two board corners seen at one pixel) */
    make_grid(b, im, 16);
    im[9] = im[2];
    ZT_STATUS(zcal_homography_estimate(b, im, 16, H, NULL), ZCAL_ERR_DUPLICATE_POINTS);
    /* every point at one place */
    make_grid(b, im, 16);
    for (i = 0; i < 16; ++i) {
        im[i] = im[0];
    }
    ZT_STATUS(zcal_homography_estimate(b, im, 16, H, NULL), ZCAL_ERR_DUPLICATE_POINTS);
    /* edge-on: the image points on one line */
    make_grid(b, im, 16);
    for (i = 0; i < 16; ++i) {
        im[i].x = (zcal_real)(100 + 5 * i + (i % 4));
        im[i].y = (zcal_real)(50 + 2 * (5 * i + (i % 4)));
    }
    ZT_STATUS(zcal_homography_estimate(b, im, 16, H, NULL), ZCAL_ERR_EDGE_ON);
    /* four points, three of them collinear: H is not determined */
    b[0].x = 0; b[0].y = 0; b[1].x = 1; b[1].y = 0; b[2].x = 2; b[2].y = 0; b[3].x = 0; b[3].y = 1;
    im[0].x = 10; im[0].y = 10; im[1].x = 20; im[1].y = 11; im[2].x = 30; im[2].y = 12;
    im[3].x = 11; im[3].y = 20;
    ZT_STATUS(zcal_homography_estimate(b, im, 4, H, NULL), ZCAL_ERR_DEGENERATE_VIEW);
    /* five collinear points and one off the line: no four in general position
     * (found by fuzzing: float accepted it on the noise) */
    {
        const zcal_point2 b6[6] = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {0, 1}};
        const zcal_point2 i6[6] = {{(zcal_real)100.0, (zcal_real)200.0}, {(zcal_real)150.2, (zcal_real)201.1},
                                   {(zcal_real)199.7, (zcal_real)202.3}, {(zcal_real)250.4, (zcal_real)202.9},
                                   {(zcal_real)299.9, (zcal_real)204.2}, {(zcal_real)101.3, (zcal_real)250.6}};
        ZT_STATUS(zcal_homography_estimate(b6, i6, 6, H, NULL), ZCAL_ERR_DEGENERATE_VIEW);
    }
    /* points on both sides of the vanishing line: a mirror image cannot be a view */
    make_grid(b, im, 16);
    for (i = 0; i < 16; ++i) {
        if (i % 4 == 3) {
            im[i].x = (zcal_real)(100 - 20 * 3);
        }
    }
    assert_int_not_equal(zcal_homography_estimate(b, im, 16, H, NULL), ZCAL_OK);
    /* non-finite anywhere */
    for (i = 0; i < 4; ++i) {
        make_grid(b, im, 16);
        ((zcal_real *)(i < 2 ? (void *)&b[5] : (void *)&im[5]))[i % 2] =
            (zcal_real)(i == 1 ? INFINITY : NAN);
        ZT_STATUS(zcal_homography_estimate(b, im, 16, H, NULL), ZCAL_ERR_NONFINITE);
    }
    /* outputs untouched on every failure above */
    assert_memory_equal(H, H0, sizeof H);
}

/* H[8] = 1 also when the board origin projects far from pixel (0, 0) (4000-px
 * sensors; found by fuzzing: float fell back to unit norm beyond ~2900 px). */
static void test_scale_far_origin(void **state)
{
    zcal_point2 b[5] = {{0, 0}, {10, 0}, {0, 10}, {10, 10}, {5, 5}}, im[5];
    zcal_real H[9];
    unsigned i;
    (void)state;
    for (i = 0; i < 5; i++) {
        im[i].x = (zcal_real)(1.5 * b[i].x + 0.1 * b[i].y + 3000);
        im[i].y = (zcal_real)(1.4 * b[i].y + 1500);
    }
    ZT_STATUS(zcal_homography_estimate(b, im, 5, H, NULL), ZCAL_OK);
    assert_true(H[8] == 1);
    ZT_NEAR(H[2], 3000, 1e-2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_on_random_cameras),
        cmocka_unit_test(test_float_accuracy_4000px),
        cmocka_unit_test(test_ml_is_optimal_under_noise),
        cmocka_unit_test(test_many_points),
        cmocka_unit_test(test_named_failures),
        cmocka_unit_test(test_scale_far_origin),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
