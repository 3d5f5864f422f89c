/* test_zhang.c - Zhang's closed form, its fallback, extrinsics from H, linear k1 k2. */
#include "ztest.h"

#ifdef ZCAL_REAL_FLOAT
#define TOL_CF 2e-4     /* closed form from exact homographies, relative */
#define TOL_RADIAL 1e-4 /* k1 from the linear least squares; k2 gets 10 times */
#else
#define TOL_CF 1e-10
#define TOL_RADIAL 1e-11
#endif

/* The true H (tests/support/synth.c) scaled to H[8] = 1, as zcal_real. */
static void true_h(const zt_camera *c, const zt_pose *p, zcal_real H[9])
{
    double Hd[9];
    unsigned i;
    zt_homography(c, p, Hd);
    for (i = 0; i < 9; ++i) {
        H[i] = (zcal_real)(Hd[i] / Hd[8]);
    }
}

static void check_intrinsics(const zcal_camera *e, const zt_camera *c, double tol)
{
    ZT_NEAR(e->fx, c->fx, tol * c->fx);
    ZT_NEAR(e->fy, c->fy, tol * c->fy);
    ZT_NEAR(e->cx, c->cx, tol * c->fx);
    ZT_NEAR(e->cy, c->cy, tol * c->fx);
    ZT_NEAR(e->skew, c->skew, tol * c->fx);
}

/* Noise-free homographies give the camera exactly, with every flag combination. */
static void test_closed_form_exact(void **state)
{
    static const uint32_t flag_sets[] = {0, ZCAL_FLAG_SKEW, ZCAL_FLAG_FIX_ASPECT,
                                         ZCAL_FLAG_FIX_PRINCIPAL_POINT,
                                         ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT,
                                         ZCAL_FLAG_SKEW | ZCAL_FLAG_FIX_PRINCIPAL_POINT};
    zt_rng r;
    unsigned f, t;
    (void)state;
    zt_seed(&r, 40);
    for (f = 0; f < sizeof flag_sets / sizeof flag_sets[0]; ++f) {
        for (t = 0; t < 20; ++t) {
            const uint32_t flags = flag_sets[f];
            zcal_real H[8][9];
            zcal_camera est, guess;
            zcal_init_kind kind = ZCAL_INIT_NONE;
            zt_camera c;
            unsigned v;
            zt_random_camera(&r, (flags & ZCAL_FLAG_SKEW) ? ZT_SKEW : 0u, &c);
            for (v = 0; v < 8; ++v) {
                zt_pose p;
                assert_true(zt_random_pose(&r, &c, 9, 6, 1.0, 2.0, &p));
                true_h(&c, &p, H[v]);
            }
            zt_to_zcal(&c, &guess); /* supplies the fixed aspect / principal point */
            ZT_STATUS(zcal_zhang_intrinsics((const zcal_real(*)[9])H, 8, c.width, c.height, flags,
                                            &guess, &est, &kind),
                      ZCAL_OK);
            assert_int_equal(kind, ZCAL_INIT_ZHANG);
            check_intrinsics(&est, &c, TOL_CF * 10);
            for (v = 0; v < 5; ++v) {
                assert_true(est.dist[v] == 0);
            }
            if ((flags & ZCAL_FLAG_SKEW) == 0u) {
                assert_true(est.skew == 0);
            }
        }
    }
}

/* Views that differ by a translation only: V b = 0 is rank deficient, the
 * closed form is not supported, and the fallback (principal point at the
 * image centre) takes over; with the true principal point at the centre it
 * is exact. */
static void test_fallback_on_pure_translation(void **state)
{
    const zt_camera c = {820, 810, 319.5, 239.5, 0, {0, 0, 0, 0, 0}, 640, 480};
    zt_pose p = {{0.35, -0.25, 0.1}, {-4, -3, 14}};
    zcal_real H[4][9];
    zcal_camera est;
    zcal_init_kind kind = ZCAL_INIT_NONE;
    unsigned v;
    (void)state;
    for (v = 0; v < 4; ++v) {
        p.tvec[0] = -4.0 + 0.7 * v;
        p.tvec[2] = 14.0 + 1.5 * v;
        true_h(&c, &p, H[v]);
    }
    ZT_STATUS(zcal_zhang_intrinsics((const zcal_real(*)[9])H, 4, 640, 480, 0, NULL, &est, &kind),
              ZCAL_OK);
    assert_int_equal(kind, ZCAL_INIT_FALLBACK);
    check_intrinsics(&est, &c, TOL_CF * 1e3);
}

/* Fronto-parallel views constrain nothing: not even the fallback works. */
static void test_parallel_views_fail(void **state)
{
    const zt_camera c = {800, 800, 319.5, 239.5, 0, {0, 0, 0, 0, 0}, 640, 480};
    zt_pose p = {{0, 0, 0.3}, {-4, -3, 10}};
    zcal_real H[3][9];
    zcal_camera est;
    unsigned v;
    (void)state;
    for (v = 0; v < 3; ++v) {
        p.rvec[2] = 0.3 * v;
        p.tvec[2] = 10.0 + v;
        true_h(&c, &p, H[v]);
    }
    ZT_STATUS(zcal_zhang_intrinsics((const zcal_real(*)[9])H, 3, 640, 480, 0, NULL, &est, NULL),
              ZCAL_ERR_PARALLEL_VIEWS);
}

static void test_extrinsics_exact(void **state)
{
    zt_rng r;
    unsigned t, i;
    (void)state;
    zt_seed(&r, 41);
    for (t = 0; t < 50; ++t) {
        zt_camera c;
        zcal_camera zc;
        zt_pose p;
        zcal_pose est;
        zcal_real H[9], Rz[9];
        double Rt[9];
        zt_random_camera(&r, ZT_SKEW, &c);
        assert_true(zt_random_pose(&r, &c, 9, 6, 1.0, 2.0, &p));
        true_h(&c, &p, H);
        if (t % 2 == 1) { /* the overall sign of H must not matter */
            for (i = 0; i < 9; ++i) {
                H[i] = -H[i];
            }
        }
        zt_to_zcal(&c, &zc);
        ZT_STATUS(zcal_zhang_extrinsics(&zc, H, &est), ZCAL_OK);
        ZT_STATUS(zcal_rodrigues_to_matrix(est.rvec, Rz, NULL), ZCAL_OK);
        zt_rodrigues(p.rvec, Rt);
        for (i = 0; i < 9; ++i) {
            ZT_NEAR(Rz[i], Rt[i], TOL_CF * 100);
        }
        for (i = 0; i < 3; ++i) {
            ZT_NEAR(est.tvec[i], p.tvec[i], TOL_CF * 100 * p.tvec[2]);
        }
    }
}

/* Radial-only lens, true intrinsics and poses: the linear D k = d is exact. */
static void test_radial_exact(void **state)
{
    zt_rng r;
    unsigned t;
    (void)state;
    zt_seed(&r, 42);
    for (t = 0; t < 20; ++t) {
        zt_camera c;
        zcal_camera zc;
        zcal_radial_acc acc;
        zcal_real k[2] = {0, 0};
        unsigned v;
        zt_random_camera(&r, ZT_RADIAL, &c);
        c.skew = 0.0;
        zt_to_zcal(&c, &zc);
        ZT_STATUS(zcal_radial_init(&acc), ZCAL_OK);
        for (v = 0; v < 6; ++v) {
            zcal_point2 b[ZCAL_TEST_POINTS], im[ZCAL_TEST_POINTS];
            zcal_pose zp;
            zt_pose p;
            unsigned i;
            assert_true(zt_random_pose(&r, &c, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 2.0, &p));
            assert_true(zt_make_view(&c, &p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.0, &r, b, im));
            for (i = 0; i < 3; ++i) {
                zp.rvec[i] = (zcal_real)p.rvec[i];
                zp.tvec[i] = (zcal_real)p.tvec[i];
            }
            ZT_STATUS(zcal_radial_add(&acc, &zc, &zp, b, im, ZCAL_TEST_POINTS), ZCAL_OK);
        }
        assert_int_equal(acc.n, 6 * ZCAL_TEST_POINTS);
        ZT_STATUS(zcal_radial_solve(&acc, 2, k), ZCAL_OK);
        ZT_NEAR(k[0], c.dist[0], TOL_RADIAL);
        ZT_NEAR(k[1], c.dist[1], TOL_RADIAL * 10);
    }
}

/* The closed form alone (homographies by DLT + ML, then V b = 0, no LM) on a
 * pinhole camera with 0.2 px noise: within 1% of the truth for 5 views or
 * more (RMS over trials of the worst of fx, fy, cx, cy, each relative to its
 * true value), and better with more views. */
static void test_closed_form_noise(void **state)
{
    static unsigned char ws[ZCAL_WORKSPACE_BYTES(ZCAL_TEST_MAX_VIEWS, ZCAL_TEST_POINTS)];
    const unsigned nviews[] = {5, ZCAL_TEST_MAX_VIEWS >= 12 ? 10 : 6, ZCAL_TEST_MAX_VIEWS};
    const zt_camera c = {800, 810, 330, 235, 0, {0, 0, 0, 0, 0}, 640, 480};
    double prev = 1.0;
    unsigned k;
    (void)state;
    for (k = 0; k < sizeof nviews / sizeof nviews[0]; ++k) {
        double sum2 = 0.0;
        unsigned t;
        zt_rng r;
        zt_seed(&r, 43);
        for (t = 0; t < ZCAL_TEST_NOISE_TRIALS; ++t) {
            const zcal_calib_config cfg = {ZCAL_TEST_MAX_VIEWS, ZCAL_TEST_POINTS, 640, 480, NULL};
            zcal_calib s;
            zcal_options o;
            zcal_result res;
            double e;
            ZT_STATUS(zcal_calib_init(&s, &cfg, ws, sizeof ws), ZCAL_OK);
            assert_int_equal(zt_add_views(&s, &c, nviews[k], ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 0.2, &r, NULL), nviews[k]);
            zcal_options_default(&o);
            o.dist = ZCAL_DIST_NONE;
            ZT_STATUS(zcal_calib_initialize(&s, &o, &res), ZCAL_OK);
            assert_int_equal(res.init, ZCAL_INIT_ZHANG);
            e = fmax(fmax(zt_rel(res.camera.fx, c.fx), zt_rel(res.camera.fy, c.fy)),
                     fmax(zt_rel(res.camera.cx, c.cx), zt_rel(res.camera.cy, c.cy)));
            sum2 += e * e;
        }
        sum2 = sqrt(sum2 / ZCAL_TEST_NOISE_TRIALS);
        print_message("closed form, %u views, 0.2 px: RMS of the worst relative error %.4f\n",
                      nviews[k], sum2);
        assert_true(sum2 <= 0.01);
        if (ZCAL_TEST_NOISE_TRIALS >= 10) { /* statistical: needs enough trials */
            assert_true(sum2 < prev);
        }
        prev = sum2;
    }
}

static void test_statuses(void **state)
{
    zcal_real H[2][9] = {{1, 0, 0, 0, 1, 0, 0, 0, 1}, {1, 0, 0, 0, 1, 0, 0, 0, 1}};
    zcal_camera est, cam = {500, 500, 320, 240, 0, {0, 0, 0, 0, 0}, 0};
    zcal_pose p;
    zcal_radial_acc acc;
    zcal_real k[2];
    (void)state;
    ZT_STATUS(zcal_zhang_intrinsics(NULL, 2, 640, 480, 0, NULL, &est, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_zhang_intrinsics((const zcal_real(*)[9])H, 2, 640, 480, 0, NULL, NULL, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_zhang_intrinsics((const zcal_real(*)[9])H, 0, 640, 480, 0, NULL, &est, NULL), ZCAL_ERR_TOO_FEW_VIEWS);
    ZT_STATUS(zcal_zhang_intrinsics((const zcal_real(*)[9])H, 2, 0, 480, 0, NULL, &est, NULL), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_zhang_intrinsics((const zcal_real(*)[9])H, 2, 640, 480, ZCAL_FLAG_ROBUST, NULL, &est, NULL), ZCAL_ERR_ARG);
    H[1][4] = (zcal_real)NAN;
    ZT_STATUS(zcal_zhang_intrinsics((const zcal_real(*)[9])H, 2, 640, 480, 0, NULL, &est, NULL), ZCAL_ERR_NONFINITE);
    ZT_STATUS(zcal_zhang_extrinsics(&cam, H[1], &p), ZCAL_ERR_NONFINITE);
    ZT_STATUS(zcal_zhang_extrinsics(NULL, H[0], &p), ZCAL_ERR_NULL);
    cam.fx = -1;
    ZT_STATUS(zcal_zhang_extrinsics(&cam, H[0], &p), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_radial_init(NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_radial_init(&acc), ZCAL_OK);
    ZT_STATUS(zcal_radial_solve(&acc, 2, k), ZCAL_ERR_SINGULAR);
    ZT_STATUS(zcal_radial_solve(&acc, 3, k), ZCAL_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_closed_form_exact),
        cmocka_unit_test(test_fallback_on_pure_translation),
        cmocka_unit_test(test_parallel_views_fail),
        cmocka_unit_test(test_extrinsics_exact),
        cmocka_unit_test(test_radial_exact),
        cmocka_unit_test(test_closed_form_noise),
        cmocka_unit_test(test_statuses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
