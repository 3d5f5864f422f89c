/* test_robust.c - outlier rejection on Bouguet-style data with displaced corners. */
#include "ztest.h"

#include <string.h>

#ifdef ZCAL_TEST_SMALL
#define RB_VIEWS 5
#define RB_COLS 9
#define RB_ROWS 6
#else
/* Bouguet's calib_example: 20 views of a 13 x 12 corner board, 30 mm squares. */
#define RB_VIEWS 20
#define RB_COLS 13
#define RB_ROWS 12
#endif
#define RB_POINTS (RB_COLS * RB_ROWS)

static unsigned char ws[ZCAL_WORKSPACE_BYTES(RB_VIEWS, RB_POINTS)];
static zcal_point2 board[RB_VIEWS][RB_POINTS], image[RB_VIEWS][RB_POINTS];
static unsigned char displaced[RB_VIEWS][RB_POINTS];

/* A camera like Bouguet's example result (640 x 480, fc ~ 657 px, kc ~ (-0.25, 0.12, ...)). */
static const zt_camera bouguet = {657.4, 657.8, 303.0, 242.6, 0, {-0.2535, 0.1187, -2.8e-4, 5.0e-5, 0}, 640, 480};

static void make_data(zt_rng *r)
{
    unsigned v;
    for (v = 0; v < RB_VIEWS; ++v) {
        zt_pose p;
        assert_true(zt_random_pose(r, &bouguet, RB_COLS, RB_ROWS, 30.0, 25.0, &p));
        assert_true(zt_make_view(&bouguet, &p, RB_COLS, RB_ROWS, 30.0, 0.12, r, board[v], image[v]));
    }
}

/* Displace `count` distinct corners by 5-20 px in a random direction, staying in the image. */
static unsigned displace(zt_rng *r, unsigned count)
{
    unsigned done = 0, guard = 0;
    memset(displaced, 0, sizeof displaced);
    while (done < count && guard++ < 100000u) {
        const unsigned v = (unsigned)(zt_next(r) % RB_VIEWS), j = (unsigned)(zt_next(r) % RB_POINTS);
        const double d = zt_uniform(r, 5.0, 20.0), a = zt_uniform(r, 0, 6.283185307179586);
        const double u = image[v][j].x + d * cos(a), w = image[v][j].y + d * sin(a);
        if (displaced[v][j] || u < 0 || w < 0 || u > 639 || w > 479) {
            continue;
        }
        image[v][j].x = (zcal_real)u;
        image[v][j].y = (zcal_real)w;
        displaced[v][j] = 1;
        ++done;
    }
    return done;
}

static zcal_status solve(zcal_calib *s, uint32_t flags, zcal_result *res)
{
    const zcal_calib_config cfg = {RB_VIEWS, RB_POINTS, 640, 480, NULL};
    zcal_options o;
    unsigned v;
    zcal_status st = zcal_calib_init(s, &cfg, ws, sizeof ws);
    if (st != ZCAL_OK) {
        return st;
    }
    for (v = 0; v < RB_VIEWS; ++v) {
        st = zcal_calib_add_view(s, board[v], image[v], RB_POINTS, NULL);
        if (st != ZCAL_OK) {
            return st;
        }
    }
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_K1K2P1P2;
    o.flags = flags;
    return zcal_calib_solve(s, &o, res);
}

/* A build without robust mode (ZCAL_WITH_ROBUST 0) refuses the flag with
 * ZCAL_ERR_NOT_BUILT and solves without it; the tests of robust mode are
 * then skipped, visibly. */
static void needs_robust(void)
{
#if !ZCAL_WITH_ROBUST
    zcal_calib s;
    zcal_result res;
    zt_rng r;
    zt_seed(&r, 60);
    make_data(&r);
    ZT_STATUS(solve(&s, ZCAL_FLAG_ROBUST, &res), ZCAL_ERR_NOT_BUILT);
    ZT_STATUS(solve(&s, 0, &res), ZCAL_OK);
#endif
    ZT_NEEDS(ZCAL_WITH_ROBUST);
}

/* Acceptance: with 2% of the corners displaced 5-20 px, robust
 * mode recovers the clean focal within 0.05% and the principal point within
 * 0.5 px, and flags at least 90% of the displaced corners. */
static void test_displaced_corners(void **state)
{
    /* five data sets; under emulation and valgrind (zt_quick) one, every
     * assertion still made on it */
    const unsigned trials = ZT_COUNT(5u, 1u);
    zt_rng r;
    unsigned trial;
    (void)state;
    needs_robust();
    for (trial = 0; trial < trials; ++trial) {
        zcal_calib s;
        zcal_result clean, plain, robust;
        unsigned n, v, j, flagged = 0, false_pos = 0;
        double df, dpp, dfp;
        zt_seed(&r, 60 + trial);
        make_data(&r);
        ZT_STATUS(solve(&s, 0, &clean), ZCAL_OK);
        n = displace(&r, (RB_VIEWS * RB_POINTS * 2 + 99) / 100);
        ZT_STATUS(solve(&s, 0, &plain), ZCAL_OK);
        ZT_STATUS(solve(&s, ZCAL_FLAG_ROBUST, &robust), ZCAL_OK);
        for (v = 0; v < RB_VIEWS; ++v) {
            for (j = 0; j < RB_POINTS; ++j) {
                int out = 0;
                ZT_STATUS(zcal_calib_point_outlier(&s, v, j, &out), ZCAL_OK);
                if (out && displaced[v][j]) {
                    ++flagged;
                } else if (out) {
                    ++false_pos;
                }
            }
        }
        df = fmax(zt_rel(robust.camera.fx, clean.camera.fx), zt_rel(robust.camera.fy, clean.camera.fy));
        dpp = hypot((double)robust.camera.cx - clean.camera.cx, (double)robust.camera.cy - clean.camera.cy);
        dfp = fmax(zt_rel(plain.camera.fx, clean.camera.fx), zt_rel(plain.camera.fy, clean.camera.fy));
        print_message("trial %u: %u displaced; robust flags %u (%.1f%%) + %u clean points, "
                      "focal off %.4f%% (without robust %.3f%%), principal point off %.3f px (without %.2f px), "
                      "rms %.3f (without %.3f)\n",
                      trial, n, flagged, 100.0 * flagged / n, false_pos, 100 * df, 100 * dfp, dpp,
                      hypot((double)plain.camera.cx - clean.camera.cx, (double)plain.camera.cy - clean.camera.cy),
                      (double)robust.rms, (double)plain.rms);
        assert_true(df <= 5e-4);
        assert_true(dpp <= 0.5);
        assert_true(flagged * 10 >= n * 9);
        assert_true(false_pos * 100 <= RB_VIEWS * RB_POINTS); /* at most 1% of clean points */
        assert_int_equal(robust.outliers, flagged + false_pos);
        assert_true(robust.points_used == RB_VIEWS * RB_POINTS - robust.outliers);
    }
}

/* Clean data: robust mode changes (almost) nothing. */
static void test_clean_data_untouched(void **state)
{
    zcal_calib s;
    zcal_result plain, robust;
    zt_rng r;
    (void)state;
    needs_robust();
    zt_seed(&r, 70);
    make_data(&r);
    ZT_STATUS(solve(&s, 0, &plain), ZCAL_OK);
    ZT_STATUS(solve(&s, ZCAL_FLAG_ROBUST, &robust), ZCAL_OK);
    assert_true(robust.outliers * 200 <= RB_VIEWS * RB_POINTS); /* <= 0.5%: the 4-sigma tail */
    assert_true(zt_rel(robust.camera.fx, plain.camera.fx) < 1e-4);
    assert_int_equal(robust.views_rejected, 0);
}

/* A view whose points are mostly wrong is rejected whole, by name. */
static void test_bad_view_rejected(void **state)
{
    zcal_calib s;
    zcal_result res;
    zcal_view_result vr;
    zt_rng r;
    unsigned j;
    (void)state;
    needs_robust();
    zt_seed(&r, 71);
    make_data(&r);
    for (j = 0; j < RB_POINTS; ++j) { /* view 3: corners shuffled along rows by one square */
        if (j % RB_COLS != 0 && j % 3 != 0) {
            image[3][j] = image[3][j - 1];
            image[3][j].x += (zcal_real)(0.5 + (j % 7));
        }
    }
    ZT_STATUS(solve(&s, ZCAL_FLAG_ROBUST, &res), ZCAL_OK);
    ZT_STATUS(zcal_calib_view(&s, 3, &vr), ZCAL_OK);
    assert_true((vr.flags & ZCAL_VIEW_REJECTED) != 0);
    assert_int_equal(res.views_rejected, 1);
    assert_int_equal(res.views_used, RB_VIEWS - 1);
    ZT_NEAR(res.camera.fx, bouguet.fx, 0.01 * bouguet.fx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_displaced_corners),
        cmocka_unit_test(test_clean_data_untouched),
        cmocka_unit_test(test_bad_view_rejected),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
