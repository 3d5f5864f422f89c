/* test_calib.c - the calibration session end to end: recovery of random
 * cameras, behaviour under noise, calibrated uncertainty, degenerate input,
 * the workspace contract. */
#include "ztest.h"

#include <string.h>

#define NV ZCAL_TEST_MAX_VIEWS
#define NP ZCAL_TEST_POINTS

static unsigned char ws[ZCAL_WORKSPACE_BYTES(NV, NP) + 64];

static void init_session(zcal_calib *s, const zt_camera *c, uint32_t nv)
{
    const zcal_calib_config cfg = {nv, NP, c->width, c->height, NULL};
    ZT_STATUS(zcal_calib_init(s, &cfg, ws, ZCAL_WORKSPACE_BYTES(NV, NP)), ZCAL_OK);
}

/* Noise-free data from random cameras (focal 300-3000 px, aspect 0.9-1.1,
 * principal point up to 8% off centre, k1 -0.5..0.3, k2, p1, p2, k3, and
 * skew on every other camera, estimated there): every parameter recovered
 * within ZT_TOL_RECOVER (1e-9 double, 1e-4 float) by the metric of
 * zt_camera_error(): fx fy cx cy relative to their value, skew relative to
 * fx, distortion coefficients by their effect at the image corner. */
static void test_recovery_noise_free(void **state)
{
    const unsigned nviews = NV < 12 ? NV : 12;
    const unsigned cameras = ZT_COUNT(ZCAL_TEST_CAMERAS, ZCAL_TEST_QUICK_CAMERAS);
    double worst[10] = {0}, worst_all = 0.0;
    unsigned c, k, max_it = 0, sum_it = 0;
    zt_rng r;
    (void)state;
    zt_seed(&r, 50);
    for (c = 0; c < cameras; ++c) {
        const int skew = (c % 2) == 1;
        zt_camera cam;
        zcal_calib s;
        zcal_options o;
        zcal_result res;
        double err[10], e;
        zt_random_camera(&r, ZT_RADIAL | ZT_TANGENTIAL | ZT_K3 | (skew ? ZT_SKEW : 0u), &cam);
        init_session(&s, &cam, nviews);
        assert_int_equal(zt_add_views(&s, &cam, nviews, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 0.0, &r, NULL),
                         nviews);
        zcal_options_default(&o);
        if (skew) {
            o.flags |= ZCAL_FLAG_SKEW;
        }
        ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
        e = zt_camera_error(&res.camera, &cam, err);
        if (!(e <= ZT_TOL_RECOVER)) {
            fail_msg("camera %u (f %.0f, %ux%u, k1 %.3f, skew %d): worst error %.3g > %.1g "
                     "(fx %.2g fy %.2g cx %.2g cy %.2g s %.2g k %.2g %.2g %.2g %.2g %.2g)",
                     c, cam.fx, cam.width, cam.height, cam.dist[0], skew, e, ZT_TOL_RECOVER, err[0],
                     err[1], err[2], err[3], err[4], err[5], err[6], err[7], err[8], err[9]);
        }
        for (k = 0; k < 10; ++k) {
            worst[k] = fmax(worst[k], err[k]);
        }
        worst_all = fmax(worst_all, e);
        max_it = res.iterations > max_it ? res.iterations : max_it;
        sum_it += res.iterations;
        assert_int_equal(res.points_used, nviews * NP);
        assert_int_equal(res.views_used, nviews);
        assert_true(res.init == ZCAL_INIT_ZHANG);
        assert_true(res.stop != ZCAL_STOP_NONE && res.stop != ZCAL_STOP_MAX_ITER);
    }
    print_message("%s, %u cameras x %u views, noise-free: worst error %.2g (fx %.1g fy %.1g cx %.1g "
                  "cy %.1g skew %.1g k1 %.1g k2 %.1g p1 %.1g p2 %.1g k3 %.1g); LM iterations mean %.1f max %u\n",
                  ZT_PREC, cameras, nviews, worst_all, worst[0], worst[1], worst[2], worst[3],
                  worst[4], worst[5], worst[6], worst[7], worst[8], worst[9],
                  (double)sum_it / cameras, max_it);
}

/* With 0.1-1 px noise the error shrinks as views are added, and the
 * reported standard deviations match the spread over trials (RMS of the
 * z-scores near 1). */
static void test_noise_and_uncertainty(void **state)
{
    static const double sigmas[] = {0.1, 0.5, 1.0};
    /* under zt_quick every code path runs, the statistics are asserted by the
     * plain and ASan runs */
    const unsigned nsig = ZT_COUNT(sizeof sigmas / sizeof sigmas[0], ZCAL_TEST_QUICK_NOISE_LEVELS);
    const unsigned trials = ZT_COUNT(ZCAL_TEST_NOISE_TRIALS, ZCAL_TEST_QUICK_NOISE_TRIALS);
    const unsigned nviews[] = {5, NV >= 12 ? 10 : 6, NV};
    const zt_camera cam = {800, 810, 330, 235, 0, {-0.25, 0.08, 1e-3, -5e-4, 0}, 640, 480};
    unsigned si, vi, t, k;
    (void)state;
    for (si = 0; si < nsig; ++si) {
        double prev = 1e30;
        for (vi = 0; vi < sizeof nviews / sizeof nviews[0]; ++vi) {
            double e2 = 0.0, z2[8] = {0};
            zt_rng r;
            zt_seed(&r, 51 + si);
            for (t = 0; t < trials; ++t) {
                zcal_calib s;
                zcal_options o;
                zcal_result res;
                double est[8], sd[8];
                const double tr[8] = {cam.fx, cam.fy, cam.cx, cam.cy, cam.dist[0], cam.dist[1], cam.dist[2], cam.dist[3]};
                init_session(&s, &cam, NV);
                assert_int_equal(zt_add_views(&s, &cam, nviews[vi], ZCAL_TEST_COLS, ZCAL_TEST_ROWS, sigmas[si], &r, NULL),
                                 nviews[vi]);
                zcal_options_default(&o);
                o.dist = ZCAL_DIST_K1K2P1P2;
                ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
                est[0] = res.camera.fx; est[1] = res.camera.fy; est[2] = res.camera.cx; est[3] = res.camera.cy;
                sd[0] = res.std.fx; sd[1] = res.std.fy; sd[2] = res.std.cx; sd[3] = res.std.cy;
                for (k = 0; k < 4; ++k) {
                    est[4 + k] = res.camera.dist[k];
                    sd[4 + k] = res.std.dist[k];
                }
                for (k = 0; k < 8; ++k) {
                    assert_true(sd[k] > 0);
                    z2[k] += (est[k] - tr[k]) * (est[k] - tr[k]) / (sd[k] * sd[k]);
                }
                e2 += zt_rel(est[0], tr[0]) * zt_rel(est[0], tr[0]);
                ZT_NEAR(res.sigma, sigmas[si], 0.1 * sigmas[si]);
            }
            e2 = sqrt(e2 / trials);
            print_message("noise %.1f px, %2u views: RMS relative fx error %.2e; RMS z-scores fx %.2f fy %.2f cx %.2f cy %.2f k1 %.2f k2 %.2f p1 %.2f p2 %.2f\n",
                          sigmas[si], nviews[vi], e2, sqrt(z2[0] / trials),
                          sqrt(z2[1] / trials), sqrt(z2[2] / trials),
                          sqrt(z2[3] / trials), sqrt(z2[4] / trials),
                          sqrt(z2[5] / trials), sqrt(z2[6] / trials),
                          sqrt(z2[7] / trials));
            /* a statistical property: asserted only with enough trials (not in the
             * ZCAL_TEST_SMALL smoke build for 16 KiB targets) */
            if (trials >= 10) {
                assert_true(e2 < prev);
            }
            prev = e2;
            for (k = 0; k < 8; ++k) {
                /* chi-square with N trials: RMS z is 1 +- ~1/sqrt(2N); 0.6..1.5 is > 4 sigma for N = 20 */
                const double zr = sqrt(z2[k] / trials);
                if (trials >= 20 && !(zr > 0.6 && zr < 1.5)) {
                    fail_msg("parameter %u: RMS z-score %.2f: standard deviations not calibrated", k, zr);
                }
            }
        }
    }
}

static void add_pose_view(zcal_calib *s, const zt_camera *c, const zt_pose *p, zcal_status want)
{
    zcal_point2 b[NP], im[NP];
    assert_true(zt_make_view(c, p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.0, NULL, b, im));
    ZT_STATUS(zcal_calib_add_view(s, b, im, NP, NULL), want);
}

/* Pose with rotation rvec that puts the board centre at camera point C. */
static void centred_pose(const double rvec[3], double cx, double cy, double cz, zt_pose *p)
{
    const double bc[2] = {0.5 * (ZCAL_TEST_COLS - 1), 0.5 * (ZCAL_TEST_ROWS - 1)};
    const double C[3] = {cx, cy, cz};
    double R[9];
    unsigned i;
    zt_rodrigues(rvec, R);
    for (i = 0; i < 3; ++i) {
        p->rvec[i] = rvec[i];
        p->tvec[i] = C[i] - (R[i * 3] * bc[0] + R[i * 3 + 1] * bc[1]);
    }
}

/* Degenerate view sets get their own status. */
static void test_degenerate_sessions(void **state)
{
    const zt_camera cam = {800, 800, 320, 240, 0, {0, 0, 0, 0, 0}, 640, 480};
    zcal_calib s;
    zcal_options o;
    zcal_result res, before;
    zcal_status st;
    zt_pose p;
    unsigned v;
    zt_rng r;
    (void)state;
    zt_seed(&r, 52);
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_K1K2;
    memset(&before, 0x5A, sizeof before);
    /* no view, then a single view */
    init_session(&s, &cam, 4);
    res = before;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_TOO_FEW_VIEWS);
    assert_memory_equal(&res, &before, sizeof res);
    assert_int_equal(zt_add_views(&s, &cam, 1, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 0.0, &r, NULL), 1);
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_TOO_FEW_VIEWS);
    assert_memory_equal(&res, &before, sizeof res);
    /* fronto-parallel views, spun and moved: board planes all parallel */
    init_session(&s, &cam, 4);
    for (v = 0; v < 4; ++v) {
        const double rv[3] = {0, 0, 0.4 * v};
        centred_pose(rv, -0.5 + 0.3 * v, 0.2, 16.0 + v, &p);
        add_pose_view(&s, &cam, &p, ZCAL_OK);
    }
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_PARALLEL_VIEWS);
    /* tilted but parallel planes (the same tilt, different spins about the normal) */
    init_session(&s, &cam, 4);
    for (v = 0; v < 4; ++v) {
        double Rt[9], Rs[9], R[9];
        const double tilt[3] = {0.5, 0.0, 0.0}, spin[3] = {0.0, 0.0, 0.5 * v};
        unsigned i, j;
        zt_rodrigues(tilt, Rt);
        zt_rodrigues(spin, Rs);
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                R[i * 3 + j] = Rt[i * 3] * Rs[j] + Rt[i * 3 + 1] * Rs[3 + j] + Rt[i * 3 + 2] * Rs[6 + j];
            }
        }
        {
            const double c = 0.5 * (R[0] + R[4] + R[8] - 1.0), th = acos(c), sn = sin(th);
            const double rv[3] = {(R[7] - R[5]) * th / (2 * sn), (R[2] - R[6]) * th / (2 * sn),
                                  (R[3] - R[1]) * th / (2 * sn)};
            centred_pose(rv, -0.5 + 0.4 * v, 0.3, 16.0 + v, &p);
        }
        add_pose_view(&s, &cam, &p, ZCAL_OK);
    }
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_PARALLEL_VIEWS);
    /* pure translation: one tilted rotation, several positions */
    init_session(&s, &cam, 4);
    for (v = 0; v < 4; ++v) {
        const double rv[3] = {0.4, -0.3, 0.2};
        centred_pose(rv, -1.0 + 0.6 * v, -0.5 + 0.3 * v, 15.0 + 1.5 * v, &p);
        add_pose_view(&s, &cam, &p, ZCAL_OK);
    }
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_PURE_TRANSLATION);
    assert_memory_equal(&res, &before, sizeof res);
    /* nearly so, with noise: rotations within 0.1 degree, 0.2 px; and board
     * normals within 0.1 degree but spun about them */
    for (v = 0; v < 2; ++v) {
        unsigned k;
        init_session(&s, &cam, 6);
        for (k = 0; k < 6; ++k) {
            const double a = 0.1 * 3.141592653589793 / 180.0;
            double rv[3] = {0.4 + a * zt_uniform(&r, -1, 1), -0.3 + a * zt_uniform(&r, -1, 1),
                            0.2 + a * zt_uniform(&r, -1, 1)};
            zcal_point2 b[NP], im[NP];
            if (v == 1) { /* a spin about the board normal: R = R0 Rz(spin) */
                double R0[9], Rz[9], R[9];
                const double sp[3] = {0, 0, 0.3 * k};
                unsigned i, j;
                zt_rodrigues(rv, R0);
                zt_rodrigues(sp, Rz);
                for (i = 0; i < 3; ++i) {
                    for (j = 0; j < 3; ++j) {
                        R[i * 3 + j] = R0[i * 3] * Rz[j] + R0[i * 3 + 1] * Rz[3 + j] + R0[i * 3 + 2] * Rz[6 + j];
                    }
                }
                {
                    const double c = 0.5 * (R[0] + R[4] + R[8] - 1.0), th = acos(c), sn = sin(th);
                    rv[0] = (R[7] - R[5]) * th / (2 * sn);
                    rv[1] = (R[2] - R[6]) * th / (2 * sn);
                    rv[2] = (R[3] - R[1]) * th / (2 * sn);
                }
            }
            centred_pose(rv, -1.0 + 0.4 * k, -0.5 + 0.2 * k, 15.0 + k, &p);
            assert_true(zt_make_view(&cam, &p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.2, &r, b, im));
            ZT_STATUS(zcal_calib_add_view(&s, b, im, NP, NULL), ZCAL_OK);
        }
        /* Rotations that differ by a tenth of a degree do determine the
         * intrinsics in exact arithmetic. The near-parallel views still do to
         * double's working precision (std(fx)/fx 15%): a solution, flagged
         * weak; not to float's, nor the near-pure translation to either's:
         * the named degeneracy. */
        st = zcal_calib_solve(&s, &o, &res);
        print_message("%s, near-%s views (0.1 deg, 0.2 px): %s, relative std(fx) %.2g\n", ZT_PREC,
                      v == 0 ? "pure-translation" : "parallel", zcal_status_str(st),
                      st == ZCAL_OK ? (double)(res.std.fx / res.camera.fx) : 0.0);
        if (v == 0) {
            ZT_STATUS(st, ZCAL_ERR_PURE_TRANSLATION);
        } else {
#ifdef ZCAL_REAL_FLOAT
            ZT_STATUS(st, ZCAL_ERR_PARALLEL_VIEWS);
#else
            ZT_STATUS(st, ZCAL_OK);
            assert_true((res.flags & ZCAL_RESULT_WEAK) != 0u);
            assert_true(res.std.fx > o.weak_focal * res.camera.fx);
#endif
        }
    }
}

/* add_view checks each view on its own; a refused view changes nothing. */
static void test_add_view_refusals(void **state)
{
    const zt_camera cam = {800, 800, 320, 240, 0, {-0.1, 0, 0, 0, 0}, 640, 480};
    zcal_calib s, copy;
    zcal_point2 b[NP], im[NP];
    zcal_options o;
    zcal_result r1, r2;
    zt_pose p;
    zt_rng r;
    unsigned i;
    (void)state;
    zt_seed(&r, 53);
    init_session(&s, &cam, 4);
    assert_int_equal(zt_add_views(&s, &cam, 3, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 0.1, &r, NULL), 3);
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_K1K2;
    ZT_STATUS(zcal_calib_solve(&s, &o, &r1), ZCAL_OK);
    memcpy(&copy, &s, sizeof s); /* bytewise, padding included (a struct copy need not copy it) */
    assert_true(zt_random_pose(&r, &cam, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 2.0, &p));
    assert_true(zt_make_view(&cam, &p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.0, NULL, b, im));
    ZT_STATUS(zcal_calib_add_view(&s, b, im, 3, NULL), ZCAL_ERR_TOO_FEW_POINTS);
    ZT_STATUS(zcal_calib_add_view(&s, b, im, NP + 1, NULL), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_calib_add_view(&s, NULL, im, NP, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_calib_add_view(&s, b, NULL, NP, NULL), ZCAL_ERR_NULL);
    im[7].x = (zcal_real)NAN;
    ZT_STATUS(zcal_calib_add_view(&s, b, im, NP, NULL), ZCAL_ERR_NONFINITE);
    im[7].x = (zcal_real)INFINITY;
    ZT_STATUS(zcal_calib_add_view(&s, b, im, NP, NULL), ZCAL_ERR_NONFINITE);
    im[7].x = (zcal_real)700; /* right of the 640-px image */
    ZT_STATUS(zcal_calib_add_view(&s, b, im, NP, NULL), ZCAL_ERR_OUTSIDE_IMAGE);
    im[7].x = (zcal_real)-0.6;
    ZT_STATUS(zcal_calib_add_view(&s, b, im, NP, NULL), ZCAL_ERR_OUTSIDE_IMAGE);
    assert_true(zt_make_view(&cam, &p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.0, NULL, b, im));
    im[10] = im[11];
    ZT_STATUS(zcal_calib_add_view(&s, b, im, NP, NULL), ZCAL_ERR_DUPLICATE_POINTS);
    assert_true(zt_make_view(&cam, &p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.0, NULL, b, im));
    ZT_STATUS(zcal_calib_add_view(&s, b, im, ZCAL_TEST_COLS, NULL), ZCAL_ERR_COLLINEAR);
    for (i = 0; i < NP; ++i) { /* the board seen edge-on: every image point on one line */
        im[i].x = (zcal_real)(100 + 4 * i);
        im[i].y = (zcal_real)(50 + 3 * i);
    }
    ZT_STATUS(zcal_calib_add_view(&s, b, im, NP, NULL), ZCAL_ERR_EDGE_ON);
    assert_memory_equal(&s, &copy, sizeof s);
    assert_int_equal(zcal_calib_view_count(&s), 3);
    ZT_STATUS(zcal_calib_solve(&s, &o, &r2), ZCAL_OK);
    assert_memory_equal(&r1, &r2, sizeof r1);
    /* a full session refuses more */
    assert_true(zt_make_view(&cam, &p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.0, NULL, b, im));
    ZT_STATUS(zcal_calib_add_view(&s, b, im, NP, NULL), ZCAL_OK);
    ZT_STATUS(zcal_calib_add_view(&s, b, im, NP, NULL), ZCAL_ERR_TOO_MANY_VIEWS);
}

/* Bit-identical results whatever the workspace held before. */
static void test_workspace_contents_irrelevant(void **state)
{
    const zt_camera cam = {700, 690, 322, 241, 0, {-0.2, 0.05, 1e-3, 2e-4, 0.01}, 640, 480};
    zcal_result ref, res;
    zcal_view_result vref[NV], vres;
    unsigned fill, i;
    (void)state;
    for (fill = 0; fill < 5; ++fill) {
        zcal_calib s;
        zcal_options o;
        zt_rng r, noise;
        zt_seed(&r, 54); /* the same data every time */
        zt_seed(&noise, 1000 + fill);
        for (i = 0; i < sizeof ws; ++i) {
            switch (fill) {
            case 0: ws[i] = 0; break;
            case 1: ws[i] = (unsigned char)zt_next(&noise); break;
            case 2: ws[i] = 0xFF; break; /* all-ones: a NaN in float and double */
            case 3: ws[i] = (i % 8 == 7) ? 0x7F : ((i % 8 == 6) ? 0xF8 : 0); break; /* double NaN */
            default: ws[i] = (i % 4 == 3) ? 0x7F : ((i % 4 == 2) ? 0xC0 : 0x01); break; /* float NaN */
            }
        }
        init_session(&s, &cam, NV);
        assert_int_equal(zt_add_views(&s, &cam, NV, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 0.3, &r, NULL), NV);
        zcal_options_default(&o);
        ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
        if (fill == 0) {
            ref = res;
        } else {
            assert_memory_equal(&res, &ref, sizeof res);
        }
        for (i = 0; i < NV; ++i) {
            ZT_STATUS(zcal_calib_view(&s, i, fill == 0 ? &vref[i] : &vres), ZCAL_OK);
            if (fill != 0) {
                assert_memory_equal(&vres, &vref[i], sizeof vres);
            }
        }
    }
}

/* The documented formula, its values, and guard bytes after a workspace of
 * exactly that size in a session filled to capacity. */
static void test_workspace_formula(void **state)
{
    const zt_camera cam = {700, 700, 320, 240, 0, {-0.2, 0.05, 0, 0, 0}, 640, 480};
    const size_t need = ZCAL_WORKSPACE_BYTES(NV, NP);
    const size_t rec = (16 + sizeof(zcal_real) * (73 + 4 * NP) + (NP + 7) / 8 + 7) / 8 * 8;
    const size_t recg = (16 + sizeof(zcal_real) * (73 + 2 * NP) + (NP + 7) / 8 + 7) / 8 * 8;
    unsigned char *base;
    size_t i, first_touched = 0, last_touched = 0;
    zcal_calib s;
    zcal_options o;
    zcal_result res;
    zt_rng r;
    (void)state;
    /* the formula written out, against the macro and the run-time function */
    assert_true(need == 8 + sizeof(zcal_real) * 272 + NV * rec);
    assert_true(ZCAL_WORKSPACE_BYTES_GRID(NV, NP) == 8 + sizeof(zcal_real) * 272 + NV * recg);
    assert_true(zcal_workspace_bytes(NV, NP, 0) == need);
    assert_true(zcal_workspace_bytes(NV, NP, 1) == ZCAL_WORKSPACE_BYTES_GRID(NV, NP));
    assert_true(zcal_workspace_bytes(0, NP, 0) == 0);
    assert_true(zcal_workspace_bytes(NV, 3, 0) == 0);
    assert_true(zcal_workspace_bytes(ZCAL_MAX_VIEWS + 1u, NP, 0) == 0);
    print_message("%s: ZCAL_WORKSPACE_BYTES(20, 54) = %lu, (400, 54) = %lu; grid: %lu, %lu\n",
                  ZT_PREC, (unsigned long)ZCAL_WORKSPACE_BYTES(20, 54),
                  (unsigned long)ZCAL_WORKSPACE_BYTES(400, 54),
                  (unsigned long)ZCAL_WORKSPACE_BYTES_GRID(20, 54),
                  (unsigned long)ZCAL_WORKSPACE_BYTES_GRID(400, 54));
    /* too small by one byte */
    {
        const zcal_calib_config cfg = {NV, NP, 640, 480, NULL};
        ZT_STATUS(zcal_calib_init(&s, &cfg, ws, need - 1), ZCAL_ERR_WORKSPACE_TOO_SMALL);
    }
    /* exact size, 8-aligned start, guard bytes after: fill to capacity and solve */
    base = ws + ((8 - ((uintptr_t)ws % 8)) % 8);
    memset(ws, 0xA5, sizeof ws);
    {
        const zcal_calib_config cfg = {NV, NP, 640, 480, NULL};
        ZT_STATUS(zcal_calib_init(&s, &cfg, base, need), ZCAL_OK);
    }
    zt_seed(&r, 55);
    assert_int_equal(zt_add_views(&s, &cam, NV, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 0.2, &r, NULL), NV);
    zcal_options_default(&o);
#if ZCAL_WITH_ROBUST
    o.flags |= ZCAL_FLAG_ROBUST; /* its outlier masks are written too */
#endif
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    for (i = need; i < sizeof ws - (size_t)(base - ws); ++i) {
        assert_int_equal(base[i], 0xA5);
    }
    for (i = 0; i < need; ++i) {
        if (base[i] != 0xA5) {
            if (first_touched == 0 && last_touched == 0) {
                first_touched = i;
            }
            last_touched = i;
        }
    }
    /* The solver uses the workspace up to its last record's outlier mask:
     * only the alignment slack (8) and the record's rounding (< 8) are spare. */
    print_message("workspace %lu bytes; first byte written %lu, last %lu\n", (unsigned long)need,
                  (unsigned long)first_touched, (unsigned long)last_touched);
    assert_true(first_touched < 8);
    assert_true(need - 1 - last_touched < 16);
}

/* A grid session stores no board points and gives bit-identical results.
 * The two sessions run one after the other in the same workspace. */
static void test_grid_session(void **state)
{
    const zt_camera cam = {900, 905, 318, 244, 0, {-0.3, 0.1, 0, 0, 0}, 640, 480};
    const zcal_grid grid = {ZCAL_TEST_COLS, ZCAL_TEST_ROWS, (zcal_real)1};
    const zcal_calib_config cfg = {6, NP, 640, 480, &grid};
    static zcal_point2 im[6][NP];
    zcal_point2 b[NP];
    zcal_calib s, g;
    zcal_options o;
    zcal_result r1, r2;
    zt_rng r;
    unsigned v;
    (void)state;
    assert_true(ZCAL_WORKSPACE_BYTES_GRID(6, NP) <= sizeof ws);
    zt_seed(&r, 56);
    init_session(&s, &cam, 6);
    for (v = 0; v < 6; ++v) {
        zt_pose p;
        assert_true(zt_random_pose(&r, &cam, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 2.0, &p));
        assert_true(zt_make_view(&cam, &p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.3, &r, b, im[v]));
        ZT_STATUS(zcal_calib_add_view(&s, b, im[v], NP, NULL), ZCAL_OK);
    }
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_K1K2;
    ZT_STATUS(zcal_calib_solve(&s, &o, &r1), ZCAL_OK);
    ZT_STATUS(zcal_calib_init(&g, &cfg, ws, ZCAL_WORKSPACE_BYTES_GRID(6, NP)), ZCAL_OK);
    for (v = 0; v < 6; ++v) {
        ZT_STATUS(zcal_calib_add_view(&g, b, im[v], NP, NULL), ZCAL_ERR_ARG); /* no board in a grid session */
        ZT_STATUS(zcal_calib_add_view(&g, NULL, im[v], NP - 1, NULL), ZCAL_ERR_ARG);
    }
    ZT_STATUS(zcal_calib_init(&g, &cfg, ws, ZCAL_WORKSPACE_BYTES_GRID(6, NP) - 1),
              ZCAL_ERR_WORKSPACE_TOO_SMALL);
    ZT_STATUS(zcal_calib_init(&g, &cfg, ws, ZCAL_WORKSPACE_BYTES_GRID(6, NP)), ZCAL_OK);
    for (v = 0; v < 6; ++v) {
        ZT_STATUS(zcal_calib_add_view(&g, NULL, im[v], NP, NULL), ZCAL_OK);
    }
    ZT_STATUS(zcal_calib_solve(&g, &o, &r2), ZCAL_OK);
    assert_memory_equal(&r1, &r2, sizeof r1);
}

/* Fixed parameters stay fixed; skew is estimated only when asked; a guess converges to the same minimum. */
static void test_options(void **state)
{
    const zt_camera cam = {800, 760, 330, 235, 4.0, {-0.2, 0.05, 0, 0, 0}, 640, 480};
    zcal_calib s;
    zcal_options o;
    zcal_result res, ref;
    zt_rng r;
    (void)state;
    zt_seed(&r, 57);
    init_session(&s, &cam, 8);
    assert_int_equal(zt_add_views(&s, &cam, 8, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 0.0, &r, NULL), 8);
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_K1K2;
    o.flags = ZCAL_FLAG_SKEW;
    ZT_STATUS(zcal_calib_solve(&s, &o, &ref), ZCAL_OK);
    ZT_NEAR(ref.camera.skew, 4.0, ZT_TOL_RECOVER * 1e3 * cam.fx);
    ZT_NEAR(ref.camera.fx, cam.fx, ZT_TOL_RECOVER * 10 * cam.fx);
    o.flags = 0;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    assert_true(res.camera.skew == 0);
    assert_true(res.rms >= ref.rms); /* the zero-skew fit cannot beat the skewed one on skewed data */
    o.flags = ZCAL_FLAG_FIX_PRINCIPAL_POINT;
    o.guess.cx = 321;
    o.guess.cy = 239;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    assert_true(res.camera.cx == (zcal_real)321 && res.camera.cy == (zcal_real)239);
    assert_true(res.std.cx == 0 && res.std.cy == 0);
    o.flags = ZCAL_FLAG_FIX_ASPECT;
    o.guess.fx = 3;
    o.guess.fy = 2;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    ZT_NEAR(res.camera.fx / res.camera.fy, 1.5, 1e-6);
    o.flags = ZCAL_FLAG_USE_GUESS | ZCAL_FLAG_SKEW; /* start 3% off, end where the closed form ended */
    o.guess = ref.camera;
    o.guess.fx *= (zcal_real)1.03;
    o.guess.fy *= (zcal_real)0.97;
    o.guess.cx += 8;
    o.guess.dist[0] = 0;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    assert_int_equal(res.init, ZCAL_INIT_GUESS);
    ZT_NEAR(res.camera.fx, ref.camera.fx, ZT_TOL_RECOVER * 10 * cam.fx);
    ZT_NEAR(res.camera.cx, ref.camera.cx, ZT_TOL_RECOVER * 100 * cam.fx);
    /* invalid options */
    zcal_options_default(&o);
    o.dist = (zcal_dist_model)3;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_ARG);
    zcal_options_default(&o);
    o.flags = 0x8000u;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_ARG);
    zcal_options_default(&o);
    o.max_iterations = 0;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_ARG);
    zcal_options_default(&o);
    o.ftol = (zcal_real)NAN;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_NONFINITE);
    zcal_options_default(&o);
    o.xtol = -1;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_ARG);
    zcal_options_default(&o);
    o.flags = ZCAL_FLAG_USE_GUESS; /* guess left at zero */
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_ARG);
    /* iteration bound reached: reported, result untouched */
    zcal_options_default(&o);
    o.max_iterations = 2;
    memset(&ref, 0x33, sizeof ref);
    res = ref;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_NO_CONVERGENCE);
    assert_memory_equal(&res, &ref, sizeof res);
}

static void test_state_errors(void **state)
{
    zcal_calib s;
    zcal_options o;
    zcal_result res;
    zcal_view_result vr;
    zcal_point2 b[4] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}}, im[4] = {{10, 10}, {20, 10}, {10, 20}, {21, 21}};
    const zcal_calib_config bad = {4, NP, 0, 480, NULL};
    const zcal_calib_config ok = {4, NP, 640, 480, NULL};
    (void)state;
    memset(&s, 0, sizeof s);
    zcal_options_default(&o);
    ZT_STATUS(zcal_calib_add_view(&s, b, im, 4, NULL), ZCAL_ERR_STATE);
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_STATE);
    ZT_STATUS(zcal_calib_init(&s, &bad, ws, sizeof ws), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_calib_init(NULL, &ok, ws, sizeof ws), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_calib_init(&s, &ok, NULL, sizeof ws), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_calib_init(&s, &ok, ws, sizeof ws), ZCAL_OK);
    ZT_STATUS(zcal_calib_refine(&s, &o, &res), ZCAL_ERR_STATE);
    ZT_STATUS(zcal_calib_view(&s, 0, &vr), ZCAL_ERR_STATE);
    ZT_STATUS(zcal_calib_solve(&s, NULL, &res), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_calib_solve(&s, &o, NULL), ZCAL_ERR_NULL);
    assert_int_equal(zcal_calib_view_count(NULL), 0);
}

/* A lens whose true distortion folds inside the image, seen only near the
 * centre: the fit is exact where the points are and folds only in the image
 * corners no board reached. That is a solution, with its valid radius and
 * the corner flag; the corners are refused by undistortion. */
static void test_fold_beyond_data(void **state)
{
    /* k1 = -0.6: d(r L)/dr = 1 - 1.8 r^2 < 0 beyond r = 0.745; the image corner is at r ~ 0.9 */
    const zt_camera cam = {450, 450, 319.5, 239.5, 0, {-0.6, 0, 0, 0, 0}, 640, 480};
    const double fold = 1.0 / sqrt(1.8);
    zcal_calib s;
    zcal_options o;
    zcal_result res;
    zcal_real xy[2];
    unsigned v;
    (void)state;
    init_session(&s, &cam, 6);
    for (v = 0; v < 6; ++v) {
        const double ang = 6.283185307179586 * v / 6;
        zt_pose p = {{0.45 * cos(ang), 0.45 * sin(ang), 0.1 * v}, {-4, -2.5, 18}};
        add_pose_view(&s, &cam, &p, ZCAL_OK);
    }
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_K1;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    ZT_NEAR(res.camera.dist[0], -0.6, 1e-3);
    ZT_NEAR(res.valid_radius, fold, 2e-3);
    assert_true(res.camera.valid_radius == res.valid_radius);
    assert_true(res.data_radius * (1 + ZCAL_FOLD_MARGIN) < res.valid_radius);
    assert_true((res.flags & ZCAL_RESULT_CORNERS_BEYOND_VALID) != 0u);
    assert_true((res.flags & (ZCAL_RESULT_WEAK | ZCAL_RESULT_FOLD_IN_DATA)) == 0u);
    /* the valid region in pixels: fx r L(r) at the fold, an ellipse about (cx, cy) */
    ZT_NEAR(res.valid_radius_px, 450 * fold * (1 - 0.6 * fold * fold), 0.5);
    {
        /* area inside: the circle of radius valid_radius_px about the centre, cut by the image */
        const double R = 450 * fold * (1 - 0.6 * fold * fold);
        double area = 0;
        int row;
        for (row = 0; row < 4800; ++row) { /* independent integration, 0.1 px rows */
            const double y = -240 + 0.1 * (row + 0.5), q = R * R - y * y;
            area += q > 0 ? 0.1 * fmin(2 * sqrt(q), 640.0) : 0.0;
        }
        ZT_NEAR(res.valid_area, area / (640.0 * 480.0), 2e-3);
        assert_true(res.valid_area < 1.0 && res.valid_area > 0.5);
        print_message("%s, fold beyond the data: valid radius %.4f (true %.4f), %.1f px, %.2f%% of "
                      "the image; data radius %.4f\n", ZT_PREC, (double)res.valid_radius, fold,
                      (double)res.valid_radius_px, 100.0 * (double)res.valid_area,
                      (double)res.data_radius);
    }
    {
        const zcal_real corner[2] = {-0.5, -0.5}, centre[2] = {330, 250};
        ZT_STATUS(zcal_camera_undistort(&res.camera, corner, xy), ZCAL_ERR_BEYOND_VALID_RADIUS);
        ZT_STATUS(zcal_camera_undistort(&res.camera, centre, xy), ZCAL_OK);
    }
    {
        zcal_real uv[2];
        const zcal_real inside[2] = {(zcal_real)(0.9 * fold), 0}, outside[2] = {(zcal_real)(1.1 * fold), 0};
        ZT_STATUS(zcal_camera_distort(&res.camera, inside, uv), ZCAL_OK);
        ZT_STATUS(zcal_camera_distort(&res.camera, outside, uv), ZCAL_ERR_BEYOND_VALID_RADIUS);
    }
}

/* A lens the model cannot follow: true k1 = -0.7 with k2 = +0.3 (monotonic
 * everywhere), points out to r ~ 0.9, fitted with k1 alone. The k1 fit folds
 * inside the radius the points cover: refused, and with NO_DIST_CHECK
 * returned with ZCAL_RESULT_FOLD_IN_DATA. */
static void test_fold_inside_data(void **state)
{
    const zt_camera cam = {300, 300, 319.5, 239.5, 0, {-0.7, 0.3, 0, 0, 0}, 640, 480};
    zcal_calib s;
    zcal_options o;
    zcal_result res;
    unsigned v;
    (void)state;
    /* the closed form cannot start this lens: a further start must */
    ZT_NEEDS(ZCAL_WITH_RADIAL_START || ZCAL_WITH_FOCAL_SEARCH);
    init_session(&s, &cam, 8);
    for (v = 0; v < 8; ++v) {
        const double ang = 6.283185307179586 * v / 8;
        const double rv[3] = {0.5 * cos(ang), 0.5 * sin(ang), 0.2 * v};
        zt_pose p;
        centred_pose(rv, 4.0 * cos(ang + 0.4), 2.92 * sin(ang + 0.4), 9.0, &p);
        add_pose_view(&s, &cam, &p, ZCAL_OK);
    }
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_K1;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_DISTORTION_NOT_INVERTIBLE);
    o.flags = ZCAL_FLAG_NO_DIST_CHECK;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    print_message("%s, fold inside the data (k1 model of a k1 k2 lens): k1 %.3f, valid radius %.3f, "
                  "data radius %.3f\n", ZT_PREC, (double)res.camera.dist[0], (double)res.valid_radius,
                  (double)res.data_radius);
    assert_true((res.flags & ZCAL_RESULT_FOLD_IN_DATA) != 0u);
    assert_true(res.valid_radius < res.data_radius); /* strictly inside, not only within the margin */
    /* the full model follows the lens: no fold anywhere near */
    o.flags = 0;
    o.dist = ZCAL_DIST_K1K2;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    assert_true((res.flags & ZCAL_RESULT_FOLD_IN_DATA) == 0u);
}

/* Fixed geometry, repeated noise: the spread of fx, fy, cx, cy, k1 over the
 * draws divided by the mean standard deviation zcal reports stays within
 * [0.8, 1.25] (200 draws: the ratio's own sampling error is about 5%). Two
 * geometries: a 640 x 480 camera like OpenCV's sample, and a strongly
 * distorted wide lens with its principal point 12% off centre, where the
 * solve may take its further starts. */
#define SIGMA_DRAWS 200u
static void sigma_ratios(const zt_camera *cam, unsigned nviews, double noise, const char *name)
{
    static const char *const pname[5] = {"fx", "fy", "cx", "cy", "k1"};
    zt_pose poses[NV];
    double sum[5] = {0}, sum2[5] = {0}, sdsum[5] = {0};
    unsigned v, t, k;
    zt_rng r;
    zt_seed(&r, 90);
    for (v = 0; v < nviews; ++v) {
        assert_true(zt_random_pose(&r, cam, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 3.0, &poses[v]));
    }
    for (t = 0; t < SIGMA_DRAWS; ++t) {
        zcal_calib s;
        zcal_options o;
        zcal_result res;
        double est[5], sd[5];
        init_session(&s, cam, nviews);
        for (v = 0; v < nviews; ++v) {
            zcal_point2 b[NP], im[NP];
            assert_true(zt_make_view(cam, &poses[v], ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, noise, &r, b, im));
            ZT_STATUS(zcal_calib_add_view(&s, b, im, NP, NULL), ZCAL_OK);
        }
        zcal_options_default(&o);
        o.dist = ZCAL_DIST_K1K2P1P2;
        ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
        est[0] = res.camera.fx; est[1] = res.camera.fy; est[2] = res.camera.cx; est[3] = res.camera.cy;
        est[4] = res.camera.dist[0];
        sd[0] = res.std.fx; sd[1] = res.std.fy; sd[2] = res.std.cx; sd[3] = res.std.cy; sd[4] = res.std.dist[0];
        for (k = 0; k < 5; ++k) {
            sum[k] += est[k];
            sum2[k] += est[k] * est[k];
            sdsum[k] += sd[k];
        }
    }
    for (k = 0; k < 5; ++k) {
        const double m = sum[k] / SIGMA_DRAWS;
        const double spread = sqrt((sum2[k] / SIGMA_DRAWS - m * m) * SIGMA_DRAWS / (SIGMA_DRAWS - 1.0));
        const double ratio = spread / (sdsum[k] / SIGMA_DRAWS);
        print_message("%s, %s, %u draws of %.1f px: %s spread / mean reported std = %.3f\n", ZT_PREC, name,
                      SIGMA_DRAWS, noise, pname[k], ratio);
        if (!(ratio >= 0.8 && ratio <= 1.25)) {
            fail_msg("%s: %s: spread / reported std %.3f outside [0.8, 1.25]", name, pname[k], ratio);
        }
    }
}

static void test_sigma_is_true(void **state)
{
    const zt_camera plain = {800, 810, 330, 235, 0, {-0.25, 0.08, 1e-3, -5e-4, 0}, 640, 480};
    const zt_camera wide = {560, 565, 715, 410, 0, {-0.42, 0.16, 8e-4, -6e-4, 0}, 1280, 960};
    (void)state;
    /* Under emulation and valgrind (ZCAL_TEST_QUICK, zt_quick) the statistical
     * tests that need hundreds of solves are skipped, visibly; the host run covers them. */
    if (zt_quick() || NV < 10) {
        print_message("ZCAL_TEST_QUICK or a small build: the %u-draw sigma test is skipped here\n", SIGMA_DRAWS);
        return;
    }
    sigma_ratios(&plain, 10, 0.3, "640x480, 10 views");
    sigma_ratios(&wide, 8, 0.3, "wide lens, pp 12% off centre, 8 views");
}

/* A weakly determined solution is returned with ZCAL_RESULT_WEAK and its
 * std; the thresholds are the options', and they change nothing else. */
static void test_weak_flag(void **state)
{
    const zt_camera cam = {800, 800, 330, 245, 0, {-0.1, 0, 0, 0, 0}, 640, 480};
    zcal_calib s;
    zcal_options o;
    zcal_result weak, loose, good;
    unsigned v;
    zt_rng r;
    (void)state;
    zt_seed(&r, 93);
    init_session(&s, &cam, 6);
    for (v = 0; v < 6; ++v) { /* boards tilted only 7 degrees, about six axes */
        const double a = 6.283185307179586 * v / 6, tilt = 7.0 * 3.141592653589793 / 180.0;
        const double rv[3] = {tilt * cos(a), tilt * sin(a), 0.3 * v};
        zcal_point2 b[NP], im[NP];
        zt_pose p;
        centred_pose(rv, -0.3 + 0.1 * v, 0.2 - 0.08 * v, 20.0, &p);
        assert_true(zt_make_view(&cam, &p, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 1.0, 0.2, &r, b, im));
        ZT_STATUS(zcal_calib_add_view(&s, b, im, NP, NULL), ZCAL_OK);
    }
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_K1;
    ZT_STATUS(zcal_calib_solve(&s, &o, &weak), ZCAL_OK);
    print_message("%s, boards tilted 7 degrees: std(fx)/fx %.3g, std(cx) %.3g px, flags 0x%x\n", ZT_PREC,
                  (double)(weak.std.fx / weak.camera.fx), (double)weak.std.cx, (unsigned)weak.flags);
    assert_true((weak.flags & ZCAL_RESULT_WEAK) != 0u);
    assert_true(weak.std.fx > o.weak_focal * weak.camera.fx || weak.std.cx > o.weak_center * 640);
    o.weak_focal = 1e3;
    o.weak_center = 1e3;
    ZT_STATUS(zcal_calib_solve(&s, &o, &loose), ZCAL_OK);
    assert_true((loose.flags & ZCAL_RESULT_WEAK) == 0u);
    assert_memory_equal(&loose.camera, &weak.camera, sizeof weak.camera);
    /* well spread views: no flag */
    init_session(&s, &cam, 8);
    assert_int_equal(zt_add_views(&s, &cam, 8, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 0.2, &r, NULL), 8);
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_K1;
    ZT_STATUS(zcal_calib_solve(&s, &o, &good), ZCAL_OK);
    assert_true((good.flags & ZCAL_RESULT_WEAK) == 0u);
}

/* retry_rms = 0 makes the solve try every start (closed form, radial
 * camera, focal search, as many as the build has: ZT_STARTS); on a problem
 * they all solve, the lowest cost is the default's solution, and the
 * workspace ends in the state of that start (it is run again when a later
 * one was not better). */
static void test_every_start(void **state)
{
    const zt_camera cam = {700, 705, 335, 230, 0, {-0.3, 0.1, 5e-4, -3e-4, 0}, 640, 480};
    zcal_calib s;
    zcal_options o;
    zcal_result one, all;
    zcal_view_result vr;
    double sse = 0;
    unsigned v;
    zt_rng r;
    (void)state;
    zt_seed(&r, 94);
    init_session(&s, &cam, 8);
    assert_int_equal(zt_add_views(&s, &cam, 8, ZCAL_TEST_COLS, ZCAL_TEST_ROWS, 0.2, &r, NULL), 8);
    zcal_options_default(&o);
    ZT_STATUS(zcal_calib_solve(&s, &o, &one), ZCAL_OK);
    assert_int_equal(one.starts, 1);
    assert_int_equal(one.init, ZCAL_INIT_ZHANG);
    o.retry_rms = 0;
    ZT_STATUS(zcal_calib_solve(&s, &o, &all), ZCAL_OK);
    assert_int_equal(all.starts, ZT_STARTS);
    /* the same minimum, to the precision's own resolution of it */
    ZT_NEAR(all.rms, one.rms, ZT_TOL_RECOVER * (double)one.rms);
    ZT_NEAR(all.camera.fx, one.camera.fx, ZT_TOL_RECOVER * (double)one.camera.fx);
    for (v = 0; v < 8; ++v) {
        ZT_STATUS(zcal_calib_view(&s, v, &vr), ZCAL_OK);
        sse += (double)vr.rms * (double)vr.rms * (double)vr.points;
    }
    ZT_NEAR(sqrt(sse / (8.0 * NP)), all.rms, 1e-6 * (double)all.rms);
}

/* Views whose planes are all parallel: the closed form cannot start, the
 * focal search can; whether the intrinsics are determined is then decided
 * on the Schur complement (they are not). A build without the focal search
 * (ZCAL_WITH_FOCAL_SEARCH 0) answers with the closed form's own verdict. */
static void test_start_when_closed_form_fails(void **state)
{
    const zt_camera cam = {800, 800, 320, 240, 0, {0, 0, 0, 0, 0}, 640, 480};
    zcal_calib s;
    zcal_options o;
    zcal_result res;
    zt_pose p;
    unsigned v;
    (void)state;
    init_session(&s, &cam, 4);
    for (v = 0; v < 4; ++v) {
        const double rv[3] = {0, 0, 0.4 * v};
        centred_pose(rv, -0.5 + 0.3 * v, 0.2, 16.0 + v, &p);
        add_pose_view(&s, &cam, &p, ZCAL_OK);
    }
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_NONE;
#if ZCAL_WITH_FOCAL_SEARCH
    ZT_STATUS(zcal_calib_initialize(&s, &o, &res), ZCAL_OK);
    assert_int_equal(res.init, ZCAL_INIT_SEARCH);
    ZT_STATUS(zcal_calib_refine(&s, &o, &res), ZCAL_ERR_PARALLEL_VIEWS);
#else
    ZT_STATUS(zcal_calib_initialize(&s, &o, &res), ZCAL_ERR_PARALLEL_VIEWS);
    ZT_STATUS(zcal_calib_refine(&s, &o, &res), ZCAL_ERR_STATE); /* no estimate was made */
#endif
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_PARALLEL_VIEWS);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_recovery_noise_free),
        cmocka_unit_test(test_noise_and_uncertainty),
        cmocka_unit_test(test_degenerate_sessions),
        cmocka_unit_test(test_add_view_refusals),
        cmocka_unit_test(test_workspace_contents_irrelevant),
        cmocka_unit_test(test_workspace_formula),
        cmocka_unit_test(test_grid_session),
        cmocka_unit_test(test_options),
        cmocka_unit_test(test_state_errors),
        cmocka_unit_test(test_fold_beyond_data),
        cmocka_unit_test(test_fold_inside_data),
        cmocka_unit_test(test_sigma_is_true),
        cmocka_unit_test(test_weak_flag),
        cmocka_unit_test(test_every_start),
        cmocka_unit_test(test_start_when_closed_form_fails),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
