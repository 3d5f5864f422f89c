/*
 * test_contract.c: the argument contract of the public API (docs/RELIABILITY.md item 4).
 *
 * For every public function: each pointer NULL in turn, each count at 0,
 * min-1, min, max, max+1, each short workspace. Each case must return the
 * status zcal.h documents for it, and every output must be byte-identical
 * to what it held before the call (outputs are pre-filled with a pattern).
 * One argument is wrong at a time, the others valid, so the expected status
 * is never a question of which check runs first. Where zcal.h leaves the
 * choice between two statuses open, the test accepts either and says so.
 * Also: guard bytes around the workspace and the output structs (item 9),
 * and a refused view or a refused solve leaves the session as it was.
 *
 * The expected statuses come from the @return lists in include/zcal.h;
 * a failure here means the library and its header disagree.
 *
 * Uses only the CMocka subset that also runs on Cortex-M under QEMU. The
 * data are a few synthetic views computed here in double (independent of
 * the library and of tests/support).
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "scene4.h"
#include "simflash.h"
#include "zcal.h"
#include "zcal_store.h"
#include "ztest.h"

/* ==== The scene: tests/support/scene4.c =================================== */

/* ==== Helpers ================================================================ */

#define PAT 0xA7 /* what outputs hold before a call that must fail */

#define CHECK_ST(expr, want)                                                                    \
    do {                                                                                        \
        zcal_status st_ = (expr);                                                               \
        if (st_ != (want)) {                                                                    \
            fail_msg("%s returned %s, documented %s", #expr, zcal_status_str(st_),             \
                     zcal_status_str(want));                                                    \
        }                                                                                       \
    } while (0)

/* zcal.h allows either of two statuses here: see the comment at the call. */
#define CHECK_ST2(expr, want1, want2)                                                           \
    do {                                                                                        \
        zcal_status st_ = (expr);                                                               \
        if (st_ != (want1) && st_ != (want2)) {                                                 \
            fail_msg("%s returned %s, documented %s or %s", #expr, zcal_status_str(st_),       \
                     zcal_status_str(want1), zcal_status_str(want2));                           \
        }                                                                                       \
    } while (0)

/* |a - b| <= tol, both printed on failure. */
#define ZT_NEAR_C(a, b, tol)                                                                    \
    do {                                                                                        \
        const double a_ = (double)(a), b_ = (double)(b), t_ = (double)(tol);                    \
        if (!(fabs(a_ - b_) <= t_)) {                                                           \
            fail_msg("%s = %.17g, %s = %.17g, |diff| %.3g > %.3g", #a, a_, #b, b_, fabs(a_ - b_), t_); \
        }                                                                                       \
    } while (0)

/* Byte-identical to a copy taken before the call. */
#define UNCHANGED(obj, copy) assert_memory_equal(&(obj), &(copy), sizeof(obj))

static int all_bytes(const void *p, size_t n, unsigned char v)
{
    const unsigned char *b = (const unsigned char *)p;
    size_t i;
    for (i = 0; i < n; i++) {
        if (b[i] != v) return 0;
    }
    return 1;
}

/* A session of nv views (board points given), workspace at ws. */
static zcal_status tc_session(zcal_calib *s, unsigned char *ws, size_t bytes, unsigned nv)
{
    const zcal_calib_config cfg = {ZS_NV, ZS_NP, ZS_W, ZS_H, NULL};
    zcal_point2 b[ZS_NP], im[ZS_NP];
    zcal_status st = zcal_calib_init(s, &cfg, ws, bytes);
    unsigned v;
    for (v = 0; v < nv && st == ZCAL_OK; v++) {
        zs_view(v, b, im);
        st = zcal_calib_add_view(s, b, im, ZS_NP, NULL);
    }
    return st;
}

#define TC_WS_BYTES ZCAL_WORKSPACE_BYTES(ZS_NV, ZS_NP)
static unsigned char tc_ws[TC_WS_BYTES + 64];
static unsigned char tc_ws2[TC_WS_BYTES + 64];

/* ==== Status names ============================================================== */

static void test_status_names(void **state)
{
    static const char *const names[ZCAL_STATUS_COUNT] = {
        "ZCAL_OK", "ZCAL_ERR_NULL", "ZCAL_ERR_ARG", "ZCAL_ERR_WORKSPACE_TOO_SMALL",
        "ZCAL_ERR_NONFINITE", "ZCAL_ERR_TOO_FEW_POINTS", "ZCAL_ERR_DUPLICATE_POINTS",
        "ZCAL_ERR_COLLINEAR", "ZCAL_ERR_EDGE_ON", "ZCAL_ERR_OUTSIDE_IMAGE",
        "ZCAL_ERR_DEGENERATE_VIEW", "ZCAL_ERR_BEHIND_CAMERA", "ZCAL_ERR_TOO_MANY_VIEWS",
        "ZCAL_ERR_TOO_FEW_VIEWS", "ZCAL_ERR_PARALLEL_VIEWS", "ZCAL_ERR_PURE_TRANSLATION",
        "ZCAL_ERR_NO_CONVERGENCE", "ZCAL_ERR_SINGULAR", "ZCAL_ERR_DISTORTION_NOT_INVERTIBLE",
        "ZCAL_ERR_STATE", "ZCAL_ERR_TOO_MANY_OUTLIERS", "ZCAL_ERR_BLOB_SIZE",
        "ZCAL_ERR_BLOB_MAGIC", "ZCAL_ERR_BLOB_VERSION", "ZCAL_ERR_BLOB_CRC",
        "ZCAL_ERR_BLOB_CONTENT", "ZCAL_ERR_BEYOND_VALID_RADIUS", "ZCAL_ERR_CORRUPT",
        "ZCAL_ERR_OPTIONS_MISMATCH", "ZCAL_ERR_NOT_BUILT",
        "ZCAL_ERR_FLASH_GEOMETRY", "ZCAL_ERR_FLASH_IO",
        "ZCAL_ERR_FLASH_VERIFY", "ZCAL_ERR_STORE_EMPTY", "ZCAL_ERR_STORE_CORRUPT"};
    /* Values outside the enum that every ABI can hold: arm-none-eabi (AAPCS)
     * makes zcal_status one signed byte, so 1000 would not survive the
     * conversion there. The int extremes are tried only where the enum is an
     * int ("any value", zcal.h). */
    static const int outside[] = {1, 2, 100, 127, -ZCAL_STATUS_COUNT, -ZCAL_STATUS_COUNT - 1, -100, -128};
    static const int outside_int[] = {1000, -1000, INT32_MAX, INT32_MIN, INT32_MIN + 1};
    int i;
    (void)state;
    for (i = 0; i < ZCAL_STATUS_COUNT; i++) {
        const char *s = zcal_status_str((zcal_status)-i);
        const char *m = zcal_status_message((zcal_status)-i);
        assert_non_null(s);
        assert_string_equal(s, names[i]);
        assert_non_null(m);
        assert_true(m[0] != '\0');
    }
    for (i = 0; i < (int)(sizeof outside / sizeof outside[0]); i++) {
        assert_string_equal(zcal_status_str((zcal_status)outside[i]), "ZCAL_ERR_UNKNOWN");
        assert_non_null(zcal_status_message((zcal_status)outside[i]));
    }
    if (sizeof(zcal_status) == sizeof(int)) {
        for (i = 0; i < (int)(sizeof outside_int / sizeof outside_int[0]); i++) {
            assert_string_equal(zcal_status_str((zcal_status)outside_int[i]), "ZCAL_ERR_UNKNOWN");
            assert_non_null(zcal_status_message((zcal_status)outside_int[i]));
        }
    }
    assert_string_equal(zcal_init_str(ZCAL_INIT_NONE), "none");
    assert_string_equal(zcal_init_str(ZCAL_INIT_ZHANG), "zhang");
    assert_string_equal(zcal_init_str(ZCAL_INIT_FALLBACK), "fallback");
    assert_string_equal(zcal_init_str(ZCAL_INIT_GUESS), "guess");
    assert_string_equal(zcal_init_str(ZCAL_INIT_SEARCH), "search");
    assert_string_equal(zcal_init_str(ZCAL_INIT_RADIAL), "radial");
    assert_non_null(zcal_init_str((zcal_init_kind)99));
    assert_string_equal(zcal_stop_str(ZCAL_STOP_SMALL_COST), "small_cost");
    assert_string_equal(zcal_stop_str(ZCAL_STOP_GTOL), "gtol");
    for (i = 0; i <= (int)ZCAL_STOP_MAX_ITER; i++) {
        int j;
        assert_non_null(zcal_stop_str((zcal_stop_reason)i));
        for (j = 0; j < i; j++) {
            if (strcmp(zcal_stop_str((zcal_stop_reason)i), zcal_stop_str((zcal_stop_reason)j)) == 0) {
                fail_msg("stop reasons %d and %d have the same name", i, j);
            }
        }
    }
    assert_non_null(zcal_stop_str((zcal_stop_reason)99));
}

/* ==== Camera model ================================================================ */

static void test_camera_project_contract(void **state)
{
    zcal_camera cam;
    zcal_pose pose;
    zcal_real X[3] = {10, 20, 0}, uv[2], uv0[2], uv2[2];
    zcal_proj_jacobian jac, jac0;
    (void)state;
    zs_camera(&cam);
    zs_pose(0, &pose);
    memset(uv, PAT, sizeof uv);
    memset(&jac, PAT, sizeof jac);
    memcpy(uv0, uv, sizeof uv);
    memcpy(&jac0, &jac, sizeof jac);
    CHECK_ST(zcal_camera_project(NULL, &pose, X, uv, &jac), ZCAL_ERR_NULL);
    CHECK_ST(zcal_camera_project(&cam, NULL, X, uv, &jac), ZCAL_ERR_NULL);
    CHECK_ST(zcal_camera_project(&cam, &pose, NULL, uv, &jac), ZCAL_ERR_NULL);
    UNCHANGED(uv, uv0);
    UNCHANGED(jac, jac0);
    CHECK_ST(zcal_camera_project(&cam, &pose, X, NULL, &jac), ZCAL_ERR_NULL);
    UNCHANGED(jac, jac0);
    /* a point on the camera plane and one behind it */
    {
        zcal_pose p = pose;
        int k;
        for (k = 0; k < 3; k++) p.rvec[k] = 0;
        p.tvec[0] = p.tvec[1] = 0;
        p.tvec[2] = 0; /* Zc = 0 at X = (x, y, 0) */
        CHECK_ST(zcal_camera_project(&cam, &p, X, uv, &jac), ZCAL_ERR_BEHIND_CAMERA);
        p.tvec[2] = -5;
        CHECK_ST(zcal_camera_project(&cam, &p, X, uv, &jac), ZCAL_ERR_BEHIND_CAMERA);
        UNCHANGED(uv, uv0);
        UNCHANGED(jac, jac0);
    }
    /* the Jacobian is optional and does not change the projection */
    CHECK_ST(zcal_camera_project(&cam, &pose, X, uv, &jac), ZCAL_OK);
    CHECK_ST(zcal_camera_project(&cam, &pose, X, uv2, NULL), ZCAL_OK);
    assert_memory_equal(uv, uv2, sizeof uv);
}

static void test_camera_distort_undistort_contract(void **state)
{
    zcal_camera cam;
    zcal_real xy[2] = {0.1, -0.05}, uv[2], uv0[2], back[2], back0[2];
    (void)state;
    zs_camera(&cam);
    memset(uv, PAT, sizeof uv);
    memcpy(uv0, uv, sizeof uv);
    CHECK_ST(zcal_camera_distort(NULL, xy, uv), ZCAL_ERR_NULL);
    CHECK_ST(zcal_camera_distort(&cam, NULL, uv), ZCAL_ERR_NULL);
    UNCHANGED(uv, uv0);
    CHECK_ST(zcal_camera_distort(&cam, xy, NULL), ZCAL_ERR_NULL);
    CHECK_ST(zcal_camera_distort(&cam, xy, uv), ZCAL_OK);

    memset(back, PAT, sizeof back);
    memcpy(back0, back, sizeof back);
    CHECK_ST(zcal_camera_undistort(NULL, uv, back), ZCAL_ERR_NULL);
    CHECK_ST(zcal_camera_undistort(&cam, NULL, back), ZCAL_ERR_NULL);
    CHECK_ST(zcal_camera_undistort(&cam, uv, NULL), ZCAL_ERR_NULL);
    {
        zcal_camera c = cam;
        c.fx = 0;
        CHECK_ST(zcal_camera_undistort(&c, uv, back), ZCAL_ERR_ARG);
        c.fx = -(zcal_real)0;
        CHECK_ST(zcal_camera_undistort(&c, uv, back), ZCAL_ERR_ARG);
        c = cam;
        c.fy = 0;
        CHECK_ST(zcal_camera_undistort(&c, uv, back), ZCAL_ERR_ARG);
    }
    UNCHANGED(back, back0);
    CHECK_ST(zcal_camera_undistort(&cam, uv, back), ZCAL_OK);
}

/* zcal_camera_valid_radius: the fold of r L(r), L = 1 + k1 r^2 + k2 r^4 + k3 r^6. */
static void test_camera_valid_radius_contract(void **state)
{
#ifdef ZCAL_REAL_FLOAT
    const double tol = 1e-5;
#else
    const double tol = 1e-6;
#endif
    zcal_camera cam;
    zcal_real r, rd, r0, rd0, r2;
    volatile zcal_real zero = 0;
    int k;
    (void)state;
    zs_camera(&cam);
    memset(&r, PAT, sizeof r);
    memset(&rd, PAT, sizeof rd);
    memcpy(&r0, &r, sizeof r);
    memcpy(&rd0, &rd, sizeof rd);
    CHECK_ST(zcal_camera_valid_radius(NULL, &r, &rd), ZCAL_ERR_NULL);
    CHECK_ST(zcal_camera_valid_radius(&cam, NULL, &rd), ZCAL_ERR_NULL);
    CHECK_ST(zcal_camera_valid_radius(&cam, NULL, NULL), ZCAL_ERR_NULL);
    CHECK_ST(zcal_camera_valid_radius(NULL, &r, NULL), ZCAL_ERR_NULL);
    UNCHANGED(r, r0);
    UNCHANGED(rd, rd0);
    /* a radial coefficient that is not finite (only k1, k2, k3 are used) */
    {
        static const int used[3] = {0, 1, 4};
        for (k = 0; k < 3; k++) {
            zcal_camera c = cam;
            c.dist[used[k]] = zero / zero;
            CHECK_ST(zcal_camera_valid_radius(&c, &r, &rd), ZCAL_ERR_NONFINITE);
            CHECK_ST(zcal_camera_valid_radius(&c, &r, NULL), ZCAL_ERR_NONFINITE);
            c.dist[used[k]] = (zcal_real)1 / zero;
            CHECK_ST(zcal_camera_valid_radius(&c, &r, &rd), ZCAL_ERR_NONFINITE);
            c.dist[used[k]] = -(zcal_real)1 / zero;
            CHECK_ST(zcal_camera_valid_radius(&c, &r, &rd), ZCAL_ERR_NONFINITE);
            UNCHANGED(r, r0);
            UNCHANGED(rd, rd0);
        }
    }
    /* fields it does not use: zcal.h says only dist[0], dist[1], dist[4] are
     * used, and lists NONFINITE without saying for which input, so a NaN
     * elsewhere may be either ignored (OK) or refused (NONFINITE) */
    {
        zcal_camera c = cam;
        c.fx = zero / zero;
        CHECK_ST2(zcal_camera_valid_radius(&c, &r2, NULL), ZCAL_OK, ZCAL_ERR_NONFINITE);
        c = cam;
        c.dist[2] = zero / zero;
        CHECK_ST2(zcal_camera_valid_radius(&c, &r2, NULL), ZCAL_OK, ZCAL_ERR_NONFINITE);
        c = cam;
        c.valid_radius = zero / zero;
        CHECK_ST2(zcal_camera_valid_radius(&c, &r2, NULL), ZCAL_OK, ZCAL_ERR_NONFINITE);
    }
    /* known value: k1 = -0.6 alone folds where 1 - 1.8 r^2 = 0, r = 1/sqrt(1.8),
     * and reaches r L(r) = r (1 - 0.6 / 1.8) = 2 r / 3 there */
    cam.dist[0] = (zcal_real)-0.6;
    cam.dist[1] = cam.dist[2] = cam.dist[3] = cam.dist[4] = 0;
    CHECK_ST(zcal_camera_valid_radius(&cam, &r, &rd), ZCAL_OK);
    ZT_NEAR_C(r, 1.0 / sqrt(1.8), tol);
    ZT_NEAR_C(rd, 2.0 / 3.0 / sqrt(1.8), tol);
    /* rd consistent with r: r L(r) of the returned r, in double */
    ZT_NEAR_C(rd, (double)r * (1.0 + (double)cam.dist[0] * (double)r * (double)r), tol * 1e-2);
    /* rd is optional and does not change r */
    CHECK_ST(zcal_camera_valid_radius(&cam, &r2, NULL), ZCAL_OK);
    assert_memory_equal(&r2, &r, sizeof r);
    /* k1 > 0, k2 < 0: 1 + 3 k1 s + 5 k2 s^2 = 0 in s = r^2 */
    cam.dist[0] = (zcal_real)0.1;
    cam.dist[1] = (zcal_real)-0.05;
    CHECK_ST(zcal_camera_valid_radius(&cam, &r, &rd), ZCAL_OK);
    {
        const double a = 5.0 * (double)cam.dist[1], b = 3.0 * (double)cam.dist[0];
        const double sr = (-b - sqrt(b * b - 4.0 * a)) / (2.0 * a);
        ZT_NEAR_C(r, sqrt(sr), tol * sqrt(sr));
        ZT_NEAR_C(rd, (double)r * (1.0 + (double)cam.dist[0] * r * r + (double)cam.dist[1] * r * r * r * r),
                  tol * 1e-2 * (1.0 + fabs((double)rd)));
    }
    /* monotonic lenses: exactly ZCAL_VALID_RADIUS_MAX, and rd = MAX L(MAX) */
    {
        static const double mono[][3] = {{0, 0, 0}, {0.1, 0, 0}, {0.2, 0.05, 0.01}, {-1e-3, 0, 0}};
        for (k = 0; k < (int)(sizeof mono / sizeof mono[0]); k++) {
            const double m = (double)ZCAL_VALID_RADIUS_MAX;
            double want;
            cam.dist[0] = (zcal_real)mono[k][0];
            cam.dist[1] = (zcal_real)mono[k][1];
            cam.dist[4] = (zcal_real)mono[k][2];
            CHECK_ST(zcal_camera_valid_radius(&cam, &r, &rd), ZCAL_OK);
            CHECK_ST(zcal_camera_valid_radius(&cam, &r2, NULL), ZCAL_OK);
            if (r != (zcal_real)ZCAL_VALID_RADIUS_MAX || r2 != r) {
                fail_msg("monotonic lens %d: r = %.17g, documented exactly %d", k, (double)r,
                         (int)ZCAL_VALID_RADIUS_MAX);
            }
            want = m * (1.0 + m * m * ((double)cam.dist[0] + m * m * ((double)cam.dist[1] + m * m * (double)cam.dist[4])));
            ZT_NEAR_C(rd, want, tol * 1e-2 * want);
        }
    }
    /* a fold closer than the first scan step (MAX / 1024): still inside (0, fold] */
    cam.dist[0] = (zcal_real)-1e6;
    cam.dist[1] = cam.dist[4] = 0;
    CHECK_ST(zcal_camera_valid_radius(&cam, &r, &rd), ZCAL_OK);
    assert_true(r > 0);
    ZT_NEAR_C(r, 1.0 / sqrt(3e6), tol / sqrt(3e6));
}

/* A camera's valid_radius in project / distort / undistort. */
static void test_camera_valid_radius_in_use(void **state)
{
    const zcal_real vr = (zcal_real)0.6; /* the scene's lens (k1 -0.12) folds at 1/sqrt(0.36) */
    zcal_camera cam, c;
    zcal_pose pose;
    zcal_real X[3], uv[2], uv0[2], xy[2], back[2], back0[2];
    zcal_proj_jacobian jac, jac0;
    volatile zcal_real zero = 0;
    const double in = 1.0 - 1e-3, out = 1.0 + 1e-3;
    (void)state;
    zs_camera(&cam);
    cam.valid_radius = vr;
    /* pose: camera frame = board frame shifted 1 along Z, so (X, Y, 0) has normalised (X, Y) */
    memset(&pose, 0, sizeof pose);
    pose.tvec[2] = 1;
    memset(uv, PAT, sizeof uv);
    memset(&jac, PAT, sizeof jac);
    memset(back, PAT, sizeof back);
    memcpy(uv0, uv, sizeof uv);
    memcpy(&jac0, &jac, sizeof jac);
    memcpy(back0, back, sizeof back);
    X[0] = (zcal_real)0.1; /* well inside */
    X[1] = (zcal_real)-0.2;
    X[2] = 0;
    xy[0] = X[0];
    xy[1] = X[1];

    /* valid_radius negative: ARG; not finite: NONFINITE; outputs untouched */
    c = cam;
    c.valid_radius = (zcal_real)-0.5;
    CHECK_ST(zcal_camera_project(&c, &pose, X, uv, &jac), ZCAL_ERR_ARG);
    CHECK_ST(zcal_camera_project(&c, &pose, X, uv, NULL), ZCAL_ERR_ARG);
    CHECK_ST(zcal_camera_distort(&c, xy, uv), ZCAL_ERR_ARG);
    c.valid_radius = -ZCAL_REAL_MIN; /* the smallest negative normal */
    CHECK_ST(zcal_camera_project(&c, &pose, X, uv, &jac), ZCAL_ERR_ARG);
    CHECK_ST(zcal_camera_distort(&c, xy, uv), ZCAL_ERR_ARG);
    c.valid_radius = -ZCAL_REAL_MAX;
    CHECK_ST(zcal_camera_distort(&c, xy, uv), ZCAL_ERR_ARG);
    c.valid_radius = zero / zero;
    CHECK_ST(zcal_camera_project(&c, &pose, X, uv, &jac), ZCAL_ERR_NONFINITE);
    CHECK_ST(zcal_camera_distort(&c, xy, uv), ZCAL_ERR_NONFINITE);
    c.valid_radius = (zcal_real)1 / zero;
    CHECK_ST(zcal_camera_project(&c, &pose, X, uv, &jac), ZCAL_ERR_NONFINITE);
    CHECK_ST(zcal_camera_distort(&c, xy, uv), ZCAL_ERR_NONFINITE);
    UNCHANGED(uv, uv0);
    UNCHANGED(jac, jac0);
    /* undistort needs a pixel: the one of a point well inside */
    {
        zcal_real pin[2], uvin[2];
        pin[0] = (zcal_real)0.1;
        pin[1] = (zcal_real)-0.2;
        CHECK_ST(zcal_camera_distort(&cam, pin, uvin), ZCAL_OK);
        c.valid_radius = (zcal_real)-0.5;
        CHECK_ST(zcal_camera_undistort(&c, uvin, back), ZCAL_ERR_ARG);
        c.valid_radius = -ZCAL_REAL_MIN;
        CHECK_ST(zcal_camera_undistort(&c, uvin, back), ZCAL_ERR_ARG);
        c.valid_radius = zero / zero;
        CHECK_ST(zcal_camera_undistort(&c, uvin, back), ZCAL_ERR_NONFINITE);
        c.valid_radius = -(zcal_real)1 / zero;
        CHECK_ST(zcal_camera_undistort(&c, uvin, back), ZCAL_ERR_NONFINITE);
        UNCHANGED(back, back0);
        /* -0 is 0: not limited */
        c.valid_radius = -(zcal_real)0;
        CHECK_ST(zcal_camera_undistort(&c, uvin, back), ZCAL_OK);
        CHECK_ST(zcal_camera_distort(&c, pin, uvin), ZCAL_OK);
        memcpy(back, back0, sizeof back);
    }

    /* just outside and just inside the radius: vr (1 +- 1e-3) along the
     * direction (0.6, 0.8), so |(0.6 s, 0.8 s)| = s */
    {
        zcal_real ou[2];
        const double sin_ = (double)vr * in, sout = (double)vr * out;
        /* outside: refused by project (with and without Jacobian) and distort */
        X[0] = (zcal_real)(0.6 * sout);
        X[1] = (zcal_real)(0.8 * sout);
        xy[0] = X[0];
        xy[1] = X[1];
        CHECK_ST(zcal_camera_project(&cam, &pose, X, uv, &jac), ZCAL_ERR_BEYOND_VALID_RADIUS);
        CHECK_ST(zcal_camera_project(&cam, &pose, X, uv, NULL), ZCAL_ERR_BEYOND_VALID_RADIUS);
        CHECK_ST(zcal_camera_distort(&cam, xy, uv), ZCAL_ERR_BEYOND_VALID_RADIUS);
        UNCHANGED(uv, uv0);
        UNCHANGED(jac, jac0);
        /* its pixel (computed without the limit) is refused by undistort */
        c = cam;
        c.valid_radius = 0;
        CHECK_ST(zcal_camera_distort(&c, xy, ou), ZCAL_OK);
        CHECK_ST(zcal_camera_undistort(&cam, ou, back), ZCAL_ERR_BEYOND_VALID_RADIUS);
        UNCHANGED(back, back0);
        /* 0 means not limited: the same point and pixel are fine */
        CHECK_ST(zcal_camera_project(&c, &pose, X, uv, &jac), ZCAL_OK);
        CHECK_ST(zcal_camera_undistort(&c, ou, back), ZCAL_OK);
        ZT_NEAR_C(back[0], xy[0], 1e-4);
        ZT_NEAR_C(back[1], xy[1], 1e-4);
        memcpy(uv, uv0, sizeof uv);
        memcpy(&jac, &jac0, sizeof jac);
        memcpy(back, back0, sizeof back);
        /* inside: accepted by all three, same answers as without the limit */
        X[0] = (zcal_real)(0.6 * sin_);
        X[1] = (zcal_real)(0.8 * sin_);
        xy[0] = X[0];
        xy[1] = X[1];
        {
            zcal_real uvl[2], uvn[2], bl[2], bn[2];
            zcal_proj_jacobian jl, jn;
            CHECK_ST(zcal_camera_project(&cam, &pose, X, uvl, &jl), ZCAL_OK);
            CHECK_ST(zcal_camera_project(&c, &pose, X, uvn, &jn), ZCAL_OK);
            assert_memory_equal(uvl, uvn, sizeof uvl);
            assert_memory_equal(&jl, &jn, sizeof jl);
            CHECK_ST(zcal_camera_distort(&cam, xy, uvl), ZCAL_OK);
            CHECK_ST(zcal_camera_distort(&c, xy, uvn), ZCAL_OK);
            assert_memory_equal(uvl, uvn, sizeof uvl);
            CHECK_ST(zcal_camera_undistort(&cam, uvl, bl), ZCAL_OK);
            CHECK_ST(zcal_camera_undistort(&c, uvl, bn), ZCAL_OK);
            assert_memory_equal(bl, bn, sizeof bl);
            ZT_NEAR_C(bl[0], xy[0], 1e-4);
            ZT_NEAR_C(bl[1], xy[1], 1e-4);
        }
        /* exactly on the radius is not beyond it ("exceeds"): (vr, 0), Zc = 1 */
        X[0] = vr;
        X[1] = 0;
        xy[0] = vr;
        xy[1] = 0;
        CHECK_ST(zcal_camera_project(&cam, &pose, X, uv, &jac), ZCAL_OK);
        CHECK_ST(zcal_camera_distort(&cam, xy, uv), ZCAL_OK);
        memcpy(uv, uv0, sizeof uv);
        memcpy(&jac, &jac0, sizeof jac);
    }
    /* undistort by the distorted radius: a pixel just inside / just outside
     * the radius the lens reaches at vr, rdv = vr (1 + k1 vr^2) (no tangential terms) */
    {
        const double rdv = (double)vr * (1.0 + (double)cam.dist[0] * (double)vr * (double)vr);
        zcal_real pix[2];
        pix[1] = cam.cy;
        pix[0] = (zcal_real)((double)cam.cx + (double)cam.fx * rdv * in);
        CHECK_ST(zcal_camera_undistort(&cam, pix, back), ZCAL_OK);
        assert_true(back[0] > 0 && back[0] < vr);
        memcpy(back, back0, sizeof back);
        pix[0] = (zcal_real)((double)cam.cx + (double)cam.fx * rdv * out);
        CHECK_ST(zcal_camera_undistort(&cam, pix, back), ZCAL_ERR_BEYOND_VALID_RADIUS);
        pix[0] = (zcal_real)((double)cam.cx - (double)cam.fx * rdv * out);
        CHECK_ST(zcal_camera_undistort(&cam, pix, back), ZCAL_ERR_BEYOND_VALID_RADIUS);
        pix[0] = cam.cx; /* straight down */
        pix[1] = (zcal_real)((double)cam.cy + (double)cam.fy * rdv * out);
        CHECK_ST(zcal_camera_undistort(&cam, pix, back), ZCAL_ERR_BEYOND_VALID_RADIUS);
        /* a pixel far out, that the lens never reaches at all */
        pix[0] = (zcal_real)1e5;
        CHECK_ST(zcal_camera_undistort(&cam, pix, back), ZCAL_ERR_BEYOND_VALID_RADIUS);
        UNCHANGED(back, back0);
    }
    /* with tangential terms: a point just beyond vr whose pixel is within
     * reach of the lens (distorted radius about rdv) is refused on the
     * undistorted result; one just inside is not */
    {
        zcal_real p[2], pix[2];
        c = cam;
        c.dist[2] = (zcal_real)1e-3;
        c.dist[3] = (zcal_real)-5e-4;
        c.valid_radius = 0;
        p[0] = (zcal_real)(0.6 * (double)vr * (1.0 + 1e-4));
        p[1] = (zcal_real)(0.8 * (double)vr * (1.0 + 1e-4));
        CHECK_ST(zcal_camera_distort(&c, p, pix), ZCAL_OK);
        c.valid_radius = vr;
        CHECK_ST(zcal_camera_undistort(&c, pix, back), ZCAL_ERR_BEYOND_VALID_RADIUS);
        UNCHANGED(back, back0);
        p[0] = (zcal_real)(0.6 * (double)vr * in);
        p[1] = (zcal_real)(0.8 * (double)vr * in);
        CHECK_ST(zcal_camera_distort(&c, p, pix), ZCAL_OK);
        CHECK_ST(zcal_camera_undistort(&c, pix, back), ZCAL_OK);
        ZT_NEAR_C(back[0], p[0], 1e-4);
        ZT_NEAR_C(back[1], p[1], 1e-4);
    }
    /* 0 means not limited: a point far beyond any radius projects */
    c = cam;
    c.valid_radius = 0;
    X[0] = 5;
    X[1] = -3;
    xy[0] = X[0];
    xy[1] = X[1];
    CHECK_ST(zcal_camera_project(&c, &pose, X, uv, &jac), ZCAL_OK);
    CHECK_ST(zcal_camera_distort(&c, xy, uv), ZCAL_OK);
    /* and a behind-camera point with a radius set is still BEHIND_CAMERA */
    pose.tvec[2] = -1;
    X[0] = (zcal_real)0.01;
    X[1] = 0;
    CHECK_ST(zcal_camera_project(&cam, &pose, X, uv, &jac), ZCAL_ERR_BEHIND_CAMERA);
}

/* ==== Rotations ===================================================================== */

static void test_rodrigues_contract(void **state)
{
    zcal_real r[3] = {0.3, -0.2, 0.1}, R[9], R0[9], R2[9], dR[27], dR0[27];
    zcal_real rv[3], rv0[3], d[27], d0[27];
    (void)state;
    memset(R, PAT, sizeof R);
    memset(dR, PAT, sizeof dR);
    memcpy(R0, R, sizeof R);
    memcpy(dR0, dR, sizeof dR);
    CHECK_ST(zcal_rodrigues_to_matrix(NULL, R, dR), ZCAL_ERR_NULL);
    CHECK_ST(zcal_rodrigues_to_matrix(r, NULL, dR), ZCAL_ERR_NULL);
    UNCHANGED(R, R0);
    UNCHANGED(dR, dR0);
    CHECK_ST(zcal_rodrigues_to_matrix(r, R, dR), ZCAL_OK);
    CHECK_ST(zcal_rodrigues_to_matrix(r, R2, NULL), ZCAL_OK);
    assert_memory_equal(R, R2, sizeof R);

    memset(rv, PAT, sizeof rv);
    memset(d, PAT, sizeof d);
    memcpy(rv0, rv, sizeof rv);
    memcpy(d0, d, sizeof d);
    CHECK_ST(zcal_rodrigues_from_matrix(NULL, rv, d), ZCAL_ERR_NULL);
    CHECK_ST(zcal_rodrigues_from_matrix(R, NULL, d), ZCAL_ERR_NULL);
    /* not rotations: a scaled identity, a reflection, a shear */
    {
        static const zcal_real twoI[9] = {2, 0, 0, 0, 2, 0, 0, 0, 2};
        static const zcal_real refl[9] = {1, 0, 0, 0, 1, 0, 0, 0, -1};
        static const zcal_real shear[9] = {1, 0.5, 0, 0, 1, 0, 0, 0, 1};
        CHECK_ST(zcal_rodrigues_from_matrix(twoI, rv, d), ZCAL_ERR_ARG);
        CHECK_ST(zcal_rodrigues_from_matrix(refl, rv, d), ZCAL_ERR_ARG);
        CHECK_ST(zcal_rodrigues_from_matrix(shear, rv, NULL), ZCAL_ERR_ARG);
    }
    /* angle pi: the Jacobian is unbounded (SINGULAR), the vector itself is fine */
    {
        static const zcal_real rpi[9] = {1, 0, 0, 0, -1, 0, 0, 0, -1}; /* pi about x */
        zcal_real near[9], rn[3] = {(zcal_real)(3.14159265358979 - 5e-4), 0, 0};
        CHECK_ST(zcal_rodrigues_from_matrix(rpi, rv, d), ZCAL_ERR_SINGULAR);
        CHECK_ST(zcal_rodrigues_to_matrix(rn, near, NULL), ZCAL_OK);
        CHECK_ST(zcal_rodrigues_from_matrix(near, rv, d), ZCAL_ERR_SINGULAR); /* within 1e-3 of pi */
        UNCHANGED(rv, rv0);
        UNCHANGED(d, d0);
        CHECK_ST(zcal_rodrigues_from_matrix(rpi, rv, NULL), ZCAL_OK);
        rn[0] = (zcal_real)(3.14159265358979 - 5e-3);
        CHECK_ST(zcal_rodrigues_to_matrix(rn, near, NULL), ZCAL_OK);
        CHECK_ST(zcal_rodrigues_from_matrix(near, rv, d), ZCAL_OK);
    }
    CHECK_ST(zcal_rodrigues_from_matrix(R, rv, d), ZCAL_OK);
}

/* ==== Homography ===================================================================== */

static void test_homography_contract(void **state)
{
    zcal_point2 b[ZS_NP], im[ZS_NP];
    zcal_real H[9], H0[9];
    zcal_homography_info info, info0;
    uint32_t n;
    (void)state;
    zs_view(0, b, im);
    memset(H, PAT, sizeof H);
    memset(&info, PAT, sizeof info);
    memcpy(H0, H, sizeof H);
    memcpy(&info0, &info, sizeof info);
    CHECK_ST(zcal_homography_estimate(NULL, im, ZS_NP, H, &info), ZCAL_ERR_NULL);
    CHECK_ST(zcal_homography_estimate(b, NULL, ZS_NP, H, &info), ZCAL_ERR_NULL);
    CHECK_ST(zcal_homography_estimate(b, im, ZS_NP, NULL, &info), ZCAL_ERR_NULL);
    UNCHANGED(info, info0);
    /* counts 0, 1, 2, 3 (min - 1) */
    for (n = 0; n < 4u; n++) {
        CHECK_ST(zcal_homography_estimate(b, im, n, H, &info), ZCAL_ERR_TOO_FEW_POINTS);
    }
    /* max + 1 and far beyond: refused before any point is read (the arrays hold 20) */
    CHECK_ST(zcal_homography_estimate(b, im, ZCAL_MAX_POINTS_PER_VIEW + 1u, H, &info), ZCAL_ERR_ARG);
    CHECK_ST(zcal_homography_estimate(b, im, UINT32_MAX, H, &info), ZCAL_ERR_ARG);
    UNCHANGED(H, H0);
    UNCHANGED(info, info0);
    /* min: 4 points of the grid's corners; info optional */
    {
        zcal_point2 b4[4], i4[4];
        static const unsigned corner[4] = {0, ZS_COLS - 1u, ZS_NP - ZS_COLS, ZS_NP - 1u};
        int k;
        for (k = 0; k < 4; k++) {
            b4[k] = b[corner[k]];
            i4[k] = im[corner[k]];
        }
        CHECK_ST(zcal_homography_estimate(b4, i4, 4, H, &info), ZCAL_OK);
        CHECK_ST(zcal_homography_estimate(b4, i4, 4, H, NULL), ZCAL_OK);
    }
    CHECK_ST(zcal_homography_estimate(b, im, ZS_NP, H, NULL), ZCAL_OK);
}

/* max: ZCAL_MAX_POINTS_PER_VIEW points, a 256-column grid under a mild homography. */
static void test_homography_max_points(void **state)
{
    const uint32_t n = ZCAL_MAX_POINTS_PER_VIEW, cols = 256u;
    zcal_point2 *b, *im;
    zcal_real H[9];
    uint32_t i;
    (void)state;
#ifdef ZCAL_TEST_SMALL
    skip();
#endif
    /* The valgrind run sets ZCAL_TEST_QUICK (zt_quick): it skips the one multi-second
     * case (n = ZCAL_MAX_POINTS_PER_VIEW), which the plain and ASan runs cover. */
    if (zt_quick()) {
        print_message("ZCAL_TEST_QUICK: n = %u skipped\n", (unsigned)n);
        skip();
    }
    b = (zcal_point2 *)malloc(n * sizeof *b);
    im = (zcal_point2 *)malloc(n * sizeof *im);
    if (b == NULL || im == NULL) {
        free(b);
        free(im);
        print_message("no memory for %u points: skipped\n", (unsigned)n);
        skip();
        return;
    }
    for (i = 0; i < n; i++) {
        double X = (double)(i % cols), Y = (double)(i / cols), w = 1.0 + 4e-4 * X + 3e-4 * Y;
        b[i].x = (zcal_real)X;
        b[i].y = (zcal_real)Y;
        im[i].x = (zcal_real)((2.0 * X + 0.1 * Y + 10.0) / w);
        im[i].y = (zcal_real)((1.9 * Y - 0.05 * X + 20.0) / w);
    }
    CHECK_ST(zcal_homography_estimate(b, im, n, H, NULL), ZCAL_OK);
    free(b);
    free(im);
}

/* ==== Zhang closed form, extrinsics, radial ============================================ */

static void test_zhang_intrinsics_contract(void **state)
{
    zcal_real H[ZS_NV][9];
    zcal_camera cam, cam0, guess;
    zcal_init_kind kind, kind0;
    unsigned v;
    (void)state;
    for (v = 0; v < ZS_NV; v++) zs_homography(v, H[v]);
    zs_camera(&guess);
    memset(&cam, PAT, sizeof cam);
    memset(&kind, PAT, sizeof kind);
    memcpy(&cam0, &cam, sizeof cam);
    memcpy(&kind0, &kind, sizeof kind);
    CHECK_ST(zcal_zhang_intrinsics(NULL, ZS_NV, ZS_W, ZS_H, 0, NULL, &cam, &kind), ZCAL_ERR_NULL);
    CHECK_ST(zcal_zhang_intrinsics((const zcal_real(*)[9])H, ZS_NV, ZS_W, ZS_H, 0, NULL, NULL, &kind),
             ZCAL_ERR_NULL);
    /* n = 0 is below the documented range (n >= 1): ARG by the letter of
     * ZCAL_ERR_ARG, TOO_FEW_VIEWS by its name; zcal.h lists both */
    CHECK_ST2(zcal_zhang_intrinsics((const zcal_real(*)[9])H, 0, ZS_W, ZS_H, 0, NULL, &cam, &kind),
              ZCAL_ERR_ARG, ZCAL_ERR_TOO_FEW_VIEWS);
    CHECK_ST(zcal_zhang_intrinsics((const zcal_real(*)[9])H, ZS_NV, 0, ZS_H, 0, NULL, &cam, &kind),
             ZCAL_ERR_ARG);
    CHECK_ST(zcal_zhang_intrinsics((const zcal_real(*)[9])H, ZS_NV, ZS_W, 0, 0, NULL, &cam, &kind),
             ZCAL_ERR_ARG);
    /* flags other than SKEW | FIX_ASPECT | FIX_PRINCIPAL_POINT */
    CHECK_ST(zcal_zhang_intrinsics((const zcal_real(*)[9])H, ZS_NV, ZS_W, ZS_H, 0x40u, NULL, &cam, &kind),
             ZCAL_ERR_ARG);
    CHECK_ST(zcal_zhang_intrinsics((const zcal_real(*)[9])H, ZS_NV, ZS_W, ZS_H, 0x80000000u, NULL, &cam,
                                   &kind),
             ZCAL_ERR_ARG);
    UNCHANGED(cam, cam0);
    UNCHANGED(kind, kind0);
    /* valid: kind optional; guess optional even with the FIX flags (then 1 and the centre) */
    CHECK_ST(zcal_zhang_intrinsics((const zcal_real(*)[9])H, ZS_NV, ZS_W, ZS_H, 0, NULL, &cam, NULL),
             ZCAL_OK);
    CHECK_ST(zcal_zhang_intrinsics((const zcal_real(*)[9])H, ZS_NV, ZS_W, ZS_H, 0, NULL, &cam, &kind),
             ZCAL_OK);
    assert_true(kind == ZCAL_INIT_ZHANG || kind == ZCAL_INIT_FALLBACK);
    CHECK_ST(zcal_zhang_intrinsics((const zcal_real(*)[9])H, ZS_NV, ZS_W, ZS_H,
                                   ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT, NULL, &cam, &kind),
             ZCAL_OK);
    CHECK_ST(zcal_zhang_intrinsics((const zcal_real(*)[9])H, ZS_NV, ZS_W, ZS_H,
                                   ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT, &guess, &cam, &kind),
             ZCAL_OK);
    /* n = 1 (the minimum): a result or one of its documented refusals */
    {
        zcal_status st = zcal_zhang_intrinsics((const zcal_real(*)[9])H, 1, ZS_W, ZS_H, 0, NULL, &cam, &kind);
        if (st != ZCAL_OK && st != ZCAL_ERR_TOO_FEW_VIEWS && st != ZCAL_ERR_PARALLEL_VIEWS) {
            fail_msg("n = 1: %s", zcal_status_str(st));
        }
    }
}

static void test_zhang_extrinsics_contract(void **state)
{
    zcal_camera cam;
    zcal_real H[9];
    zcal_pose pose, pose0;
    (void)state;
    zs_camera(&cam);
    zs_homography(1, H);
    memset(&pose, PAT, sizeof pose);
    memcpy(&pose0, &pose, sizeof pose);
    CHECK_ST(zcal_zhang_extrinsics(NULL, H, &pose), ZCAL_ERR_NULL);
    CHECK_ST(zcal_zhang_extrinsics(&cam, NULL, &pose), ZCAL_ERR_NULL);
    CHECK_ST(zcal_zhang_extrinsics(&cam, H, NULL), ZCAL_ERR_NULL);
    {
        zcal_camera c = cam;
        c.fx = 0;
        CHECK_ST(zcal_zhang_extrinsics(&c, H, &pose), ZCAL_ERR_ARG);
        c.fx = -600;
        CHECK_ST(zcal_zhang_extrinsics(&c, H, &pose), ZCAL_ERR_ARG);
        c = cam;
        c.fy = 0;
        CHECK_ST(zcal_zhang_extrinsics(&c, H, &pose), ZCAL_ERR_ARG);
    }
    {
        zcal_real Z[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
        CHECK_ST(zcal_zhang_extrinsics(&cam, Z, &pose), ZCAL_ERR_DEGENERATE_VIEW);
    }
    UNCHANGED(pose, pose0);
    CHECK_ST(zcal_zhang_extrinsics(&cam, H, &pose), ZCAL_OK);
}

static void test_radial_contract(void **state)
{
    zcal_radial_acc acc, acc0;
    zcal_camera cam;
    zcal_pose pose;
    zcal_point2 b[ZS_NP], im[ZS_NP];
    zcal_real k[2], k0[2];
    (void)state;
    zs_camera(&cam);
    cam.dist[0] = 0;
    zs_pose(2, &pose);
    zs_view(2, b, im);
    CHECK_ST(zcal_radial_init(NULL), ZCAL_ERR_NULL);
    CHECK_ST(zcal_radial_init(&acc), ZCAL_OK);
    memcpy(&acc0, &acc, sizeof acc);
    CHECK_ST(zcal_radial_add(NULL, &cam, &pose, b, im, ZS_NP), ZCAL_ERR_NULL);
    CHECK_ST(zcal_radial_add(&acc, NULL, &pose, b, im, ZS_NP), ZCAL_ERR_NULL);
    CHECK_ST(zcal_radial_add(&acc, &cam, NULL, b, im, ZS_NP), ZCAL_ERR_NULL);
    CHECK_ST(zcal_radial_add(&acc, &cam, &pose, NULL, im, ZS_NP), ZCAL_ERR_NULL);
    CHECK_ST(zcal_radial_add(&acc, &cam, &pose, b, NULL, ZS_NP), ZCAL_ERR_NULL);
    UNCHANGED(acc, acc0);
    /* behind the camera: refused, accumulator untouched */
    {
        zcal_pose p = pose;
        p.tvec[2] = -p.tvec[2];
        CHECK_ST(zcal_radial_add(&acc, &cam, &p, b, im, ZS_NP), ZCAL_ERR_BEHIND_CAMERA);
        UNCHANGED(acc, acc0);
    }
    /* nothing accumulated yet: k1, k2 not determined */
    memset(k, PAT, sizeof k);
    memcpy(k0, k, sizeof k);
    CHECK_ST(zcal_radial_solve(&acc, 2, k), ZCAL_ERR_SINGULAR);
    CHECK_ST(zcal_radial_solve(&acc, 1, k), ZCAL_ERR_SINGULAR);
    UNCHANGED(k, k0);
    /* n = 0 adds nothing */
    CHECK_ST(zcal_radial_add(&acc, &cam, &pose, b, im, 0), ZCAL_OK);
    CHECK_ST(zcal_radial_solve(&acc, 2, k), ZCAL_ERR_SINGULAR);
    CHECK_ST(zcal_radial_add(&acc, &cam, &pose, b, im, ZS_NP), ZCAL_OK);
    CHECK_ST(zcal_radial_solve(NULL, 2, k), ZCAL_ERR_NULL);
    CHECK_ST(zcal_radial_solve(&acc, 2, NULL), ZCAL_ERR_NULL);
    CHECK_ST(zcal_radial_solve(&acc, 0, k), ZCAL_ERR_ARG);
    CHECK_ST(zcal_radial_solve(&acc, 3, k), ZCAL_ERR_ARG);
    CHECK_ST(zcal_radial_solve(&acc, UINT32_MAX, k), ZCAL_ERR_ARG);
    UNCHANGED(k, k0);
    /* nk = 1 writes k[0] only */
    CHECK_ST(zcal_radial_solve(&acc, 1, k), ZCAL_OK);
    assert_memory_equal(&k[1], &k0[1], sizeof k[1]);
    CHECK_ST(zcal_radial_solve(&acc, 2, k), ZCAL_OK);
}

/* ==== Workspace size ======================================================================= */

/* The documented formula, in 64-bit integers:
 * 8 + R * GLOBAL + v * round8(HEADER + R * (VIEW + k p) + ceil(p / 8)),
 * R = sizeof(zcal_real), k = 4 (2 for a grid session). */
static uint64_t formula(uint64_t v, uint64_t p, uint64_t k)
{
    uint64_t per = ZCAL_WS_VIEW_HEADER + sizeof(zcal_real) * (ZCAL_WS_VIEW_REALS + k * p) + (p + 7u) / 8u;
    per = (per + 7u) / 8u * 8u;
    return ZCAL_WS_ALIGN + sizeof(zcal_real) * (uint64_t)ZCAL_WS_GLOBAL_REALS + v * per;
}

static void test_workspace_bytes(void **state)
{
    static const uint32_t views[] = {1u, 2u, 20u, ZCAL_MAX_VIEWS};
    static const uint32_t points[] = {4u, 5u, 54u, ZCAL_MAX_POINTS_PER_VIEW};
    size_t i, j;
    int g;
    (void)state;
    for (g = 0; g < 2; g++) {
        assert_int_equal(zcal_workspace_bytes(0u, 54u, g), 0u);
        assert_int_equal(zcal_workspace_bytes(ZCAL_MAX_VIEWS + 1u, 54u, g), 0u);
        assert_int_equal(zcal_workspace_bytes(UINT32_MAX, 54u, g), 0u);
        assert_int_equal(zcal_workspace_bytes(4u, 3u, g), 0u);
        assert_int_equal(zcal_workspace_bytes(4u, 0u, g), 0u);
        assert_int_equal(zcal_workspace_bytes(4u, ZCAL_MAX_POINTS_PER_VIEW + 1u, g), 0u);
        assert_int_equal(zcal_workspace_bytes(4u, UINT32_MAX, g), 0u);
        for (i = 0; i < sizeof views / sizeof views[0]; i++) {
            for (j = 0; j < sizeof points / sizeof points[0]; j++) {
                uint64_t want = formula(views[i], points[j], g ? 2u : 4u);
                size_t got = zcal_workspace_bytes(views[i], points[j], g);
                if (want > (uint64_t)SIZE_MAX) {
                    assert_int_equal(got, 0u); /* overflows size_t: 0 */
                } else if ((uint64_t)got != want) {
                    fail_msg("zcal_workspace_bytes(%u, %u, %d) = %lu, formula %lu", (unsigned)views[i],
                             (unsigned)points[j], g, (unsigned long)got, (unsigned long)want);
                }
            }
        }
    }
    /* the macros agree with the function */
    assert_int_equal(ZCAL_WORKSPACE_BYTES(20, 54), zcal_workspace_bytes(20, 54, 0));
    assert_int_equal(ZCAL_WORKSPACE_BYTES_GRID(20, 54), zcal_workspace_bytes(20, 54, 1));
    assert_int_equal(ZCAL_WORKSPACE_BYTES(1, 4), zcal_workspace_bytes(1, 4, 0));
    /* any non-zero grid argument means a grid session */
    assert_int_equal(zcal_workspace_bytes(20, 54, 7), zcal_workspace_bytes(20, 54, 1));
    assert_int_equal(zcal_workspace_bytes(20, 54, -1), zcal_workspace_bytes(20, 54, 1));
}

/* ==== Session: init ========================================================================= */

static void init_expect(const zcal_calib_config *cfg, void *ws, size_t bytes, zcal_status want)
{
    zcal_calib s, s0;
    zcal_status st;
    memset(&s, PAT, sizeof s);
    memcpy(&s0, &s, sizeof s);
    st = zcal_calib_init(&s, cfg, ws, bytes);
    if (st != want) {
        fail_msg("init(views %u, points %u, %ux%u, grid %s, %lu bytes) = %s, documented %s",
                 (unsigned)cfg->max_views, (unsigned)cfg->max_points, (unsigned)cfg->image_width,
                 (unsigned)cfg->image_height, cfg->grid ? "yes" : "no", (unsigned long)bytes,
                 zcal_status_str(st), zcal_status_str(want));
    }
    if (want != ZCAL_OK) UNCHANGED(s, s0);
}

static void test_calib_init_contract(void **state)
{
    zcal_calib_config cfg = {ZS_NV, ZS_NP, ZS_W, ZS_H, NULL};
    const size_t need = zcal_workspace_bytes(ZS_NV, ZS_NP, 0);
    zcal_calib s;
    size_t off;
    (void)state;
    assert_int_equal(need, TC_WS_BYTES);
    memset(tc_ws, 0x5C, sizeof tc_ws);
    CHECK_ST(zcal_calib_init(NULL, &cfg, tc_ws, need), ZCAL_ERR_NULL);
    init_expect(&cfg, NULL, need, ZCAL_ERR_NULL);
    {
        zcal_calib s0;
        memset(&s, PAT, sizeof s);
        memcpy(&s0, &s, sizeof s);
        CHECK_ST(zcal_calib_init(&s, NULL, tc_ws, need), ZCAL_ERR_NULL);
        UNCHANGED(s, s0);
    }
    /* workspace: 0, need - 1 refused at every alignment, need accepted at every alignment */
    for (off = 0; off < 8u; off++) {
        init_expect(&cfg, tc_ws + off, 0u, ZCAL_ERR_WORKSPACE_TOO_SMALL);
        init_expect(&cfg, tc_ws + off, need - 1u, ZCAL_ERR_WORKSPACE_TOO_SMALL);
        init_expect(&cfg, tc_ws + off, need, ZCAL_OK);
    }
    /* a refused init writes nothing into the workspace */
    memset(tc_ws, 0x5C, sizeof tc_ws);
    init_expect(&cfg, tc_ws, need - 1u, ZCAL_ERR_WORKSPACE_TOO_SMALL);
    assert_true(all_bytes(tc_ws, sizeof tc_ws, 0x5C));

    /* max_views: 0 (min - 1), 1 (min), max (needs more than we pass), max + 1 */
    cfg.max_views = 0;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    cfg.max_views = 1;
    init_expect(&cfg, tc_ws, zcal_workspace_bytes(1, ZS_NP, 0), ZCAL_OK);
    cfg.max_views = ZCAL_MAX_VIEWS;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_WORKSPACE_TOO_SMALL);
    cfg.max_views = ZCAL_MAX_VIEWS + 1u;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    cfg.max_views = UINT32_MAX;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    cfg.max_views = ZS_NV;
    /* max_points: 3, 4, max, max + 1 */
    cfg.max_points = 3;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    cfg.max_points = 0;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    cfg.max_points = 4;
    init_expect(&cfg, tc_ws, zcal_workspace_bytes(ZS_NV, 4, 0), ZCAL_OK);
    cfg.max_points = ZCAL_MAX_POINTS_PER_VIEW;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_WORKSPACE_TOO_SMALL);
    cfg.max_points = ZCAL_MAX_POINTS_PER_VIEW + 1u;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    cfg.max_points = ZS_NP;
    /* image size */
    cfg.image_width = 0;
    init_expect(&cfg, tc_ws, need, ZCAL_ERR_ARG);
    cfg.image_width = ZS_W;
    cfg.image_height = 0;
    init_expect(&cfg, tc_ws, need, ZCAL_ERR_ARG);
    cfg.image_height = ZS_H;
    cfg.image_width = 1;
    cfg.image_height = 1;
    init_expect(&cfg, tc_ws, need, ZCAL_OK);
    cfg.image_width = ZS_W;
    cfg.image_height = ZS_H;
}

/* The largest sessions, where memory allows (host): max views of 4 points, 1 view of max points. */
static void test_calib_init_max(void **state)
{
    zcal_calib_config cfg = {ZCAL_MAX_VIEWS, 4u, ZS_W, ZS_H, NULL};
    size_t need;
    unsigned char *ws;
    int i;
    (void)state;
#ifdef ZCAL_TEST_SMALL
    skip();
#endif
    for (i = 0; i < 2; i++) {
        if (i == 1) {
            cfg.max_views = 1u;
            cfg.max_points = ZCAL_MAX_POINTS_PER_VIEW;
        }
        need = zcal_workspace_bytes(cfg.max_views, cfg.max_points, 0);
        assert_true(need > 0u);
        ws = (unsigned char *)malloc(need);
        if (ws == NULL) {
            print_message("no memory for %lu bytes: skipped\n", (unsigned long)need);
            continue;
        }
        init_expect(&cfg, ws, need - 1u, ZCAL_ERR_WORKSPACE_TOO_SMALL);
        init_expect(&cfg, ws, need, ZCAL_OK);
        free(ws);
    }
}

static void test_calib_init_grid(void **state)
{
    zcal_grid grid = {ZS_COLS, ZS_ROWS, (zcal_real)ZS_PITCH};
    zcal_calib_config cfg = {ZS_NV, ZS_NP, ZS_W, ZS_H, &grid};
    const size_t need = zcal_workspace_bytes(ZS_NV, ZS_NP, 1);
    volatile zcal_real zero = 0;
    (void)state;
    assert_int_equal(need, ZCAL_WORKSPACE_BYTES_GRID(ZS_NV, ZS_NP));
    init_expect(&cfg, tc_ws, need - 1u, ZCAL_ERR_WORKSPACE_TOO_SMALL);
    init_expect(&cfg, tc_ws, need, ZCAL_OK);
    /* the grid must fit max_points and hold at least 4 points */
    grid.cols = ZS_COLS + 1u;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    grid.cols = 0;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    grid.cols = ZS_COLS;
    grid.rows = 0;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    grid.cols = 1;
    grid.rows = 3; /* 3 points */
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    grid.cols = 2;
    grid.rows = 2; /* 4 points: the minimum */
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_OK);
    /* cols * rows wraps around in 32 bits: 65536 * 65536 = 0, 65537 * 65535 = 65535 */
    grid.cols = 65536u;
    grid.rows = 65536u;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    grid.cols = 65537u;
    grid.rows = 65535u;
    cfg.max_points = ZCAL_MAX_POINTS_PER_VIEW;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    cfg.max_points = ZS_NP;
    grid.cols = ZS_COLS;
    grid.rows = ZS_ROWS;
    /* pitch: not finite is NONFINITE; zero or negative is outside its range */
    grid.pitch = zero / zero;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_NONFINITE);
    grid.pitch = (zcal_real)1 / zero;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_NONFINITE);
    grid.pitch = 0;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
    grid.pitch = -(zcal_real)ZS_PITCH;
    init_expect(&cfg, tc_ws, sizeof tc_ws, ZCAL_ERR_ARG);
}

/* ==== Session: add_view ======================================================================= */

static void test_add_view_contract(void **state)
{
    zcal_calib s, s0, blank;
    zcal_point2 b[ZS_NP + 1], im[ZS_NP + 1];
    zcal_homography_info info, info0;
    unsigned v;
    (void)state;
    zs_view(0, b, im);
    b[ZS_NP] = b[0];
    im[ZS_NP] = im[0];
    CHECK_ST(tc_session(&s, tc_ws, TC_WS_BYTES, 0), ZCAL_OK);
    memset(&info, PAT, sizeof info);
    memcpy(&info0, &info, sizeof info);
    memcpy(&s0, &s, sizeof s);
    CHECK_ST(zcal_calib_add_view(NULL, b, im, ZS_NP, &info), ZCAL_ERR_NULL);
    CHECK_ST(zcal_calib_add_view(&s, NULL, im, ZS_NP, &info), ZCAL_ERR_NULL);
    CHECK_ST(zcal_calib_add_view(&s, b, NULL, ZS_NP, &info), ZCAL_ERR_NULL);
    /* counts: 0 .. 3 too few, max_points + 1 */
    CHECK_ST(zcal_calib_add_view(&s, b, im, 0, &info), ZCAL_ERR_TOO_FEW_POINTS);
    CHECK_ST(zcal_calib_add_view(&s, b, im, 3, &info), ZCAL_ERR_TOO_FEW_POINTS);
    CHECK_ST(zcal_calib_add_view(&s, b, im, ZS_NP + 1u, &info), ZCAL_ERR_ARG);
    CHECK_ST(zcal_calib_add_view(&s, b, im, UINT32_MAX, &info), ZCAL_ERR_ARG);
    /* a point outside the image */
    {
        zcal_point2 bad[ZS_NP];
        memcpy(bad, im, sizeof bad);
        bad[7].x = (zcal_real)(ZS_W + 10u);
        CHECK_ST(zcal_calib_add_view(&s, b, bad, ZS_NP, &info), ZCAL_ERR_OUTSIDE_IMAGE);
        memcpy(bad, im, sizeof bad);
        bad[3].y = -(zcal_real)20;
        CHECK_ST(zcal_calib_add_view(&s, b, bad, ZS_NP, &info), ZCAL_ERR_OUTSIDE_IMAGE);
    }
    UNCHANGED(info, info0);
    UNCHANGED(s, s0);
    assert_int_equal(zcal_calib_view_count(&s), 0u);
    /* an uninitialised session */
    memset(&blank, 0, sizeof blank);
    CHECK_ST(zcal_calib_add_view(&blank, b, im, ZS_NP, &info), ZCAL_ERR_STATE);
    memset(&blank, PAT, sizeof blank);
    CHECK_ST(zcal_calib_add_view(&blank, b, im, ZS_NP, &info), ZCAL_ERR_STATE);
    /* min (4: the board's corners) and max_points (ZS_NP) accepted, info optional */
    {
        zcal_point2 b4[4], i4[4];
        static const unsigned corner[4] = {0, ZS_COLS - 1u, ZS_NP - ZS_COLS, ZS_NP - 1u};
        int k;
        for (k = 0; k < 4; k++) {
            b4[k] = b[corner[k]];
            i4[k] = im[corner[k]];
        }
        CHECK_ST(zcal_calib_add_view(&s, b4, i4, 4u, NULL), ZCAL_OK);
    }
    CHECK_ST(zcal_calib_add_view(&s, b, im, ZS_NP, &info), ZCAL_OK);
    assert_int_equal(zcal_calib_view_count(&s), 2u);
    /* full: TOO_MANY_VIEWS, and nothing changes */
    for (v = 2; v < ZS_NV; v++) {
        zs_view(v, b, im);
        CHECK_ST(zcal_calib_add_view(&s, b, im, ZS_NP, NULL), ZCAL_OK);
    }
    memcpy(&s0, &s, sizeof s);
    memcpy(&info0, &info, sizeof info);
    CHECK_ST(zcal_calib_add_view(&s, b, im, ZS_NP, &info), ZCAL_ERR_TOO_MANY_VIEWS);
    UNCHANGED(s, s0);
    UNCHANGED(info, info0);
    assert_int_equal(zcal_calib_view_count(&s), ZS_NV);
}

static void test_add_view_grid_contract(void **state)
{
    zcal_grid grid = {ZS_COLS, ZS_ROWS, (zcal_real)ZS_PITCH};
    const zcal_calib_config cfg = {ZS_NV, ZS_NP, ZS_W, ZS_H, &grid};
    zcal_calib s, s0;
    zcal_point2 b[ZS_NP], im[ZS_NP];
    (void)state;
    zs_view(0, b, im);
    CHECK_ST(zcal_calib_init(&s, &cfg, tc_ws, sizeof tc_ws), ZCAL_OK);
    memcpy(&s0, &s, sizeof s);
    /* board points given to a grid session, and n other than cols * rows */
    CHECK_ST(zcal_calib_add_view(&s, b, im, ZS_NP, NULL), ZCAL_ERR_ARG);
    CHECK_ST(zcal_calib_add_view(&s, NULL, im, ZS_NP - 1u, NULL), ZCAL_ERR_ARG);
    CHECK_ST(zcal_calib_add_view(&s, NULL, im, 4u, NULL), ZCAL_ERR_ARG);
    CHECK_ST(zcal_calib_add_view(&s, NULL, NULL, ZS_NP, NULL), ZCAL_ERR_NULL);
    UNCHANGED(s, s0);
    CHECK_ST(zcal_calib_add_view(&s, NULL, im, ZS_NP, NULL), ZCAL_OK);
    assert_int_equal(zcal_calib_view_count(&s), 1u);
}

/* ==== Session: initialize / refine / solve / view ==================================================== */

typedef zcal_status (*solve_fn)(zcal_calib *, const zcal_options *, zcal_result *);

/* opt must be refused with `want` by fn; res and the session unchanged. */
static void expect_opt_refused(solve_fn fn, const char *name, zcal_calib *s, const zcal_options *opt,
                               zcal_status want, const char *what)
{
    zcal_result res, res0;
    zcal_calib s0;
    zcal_status st;
    memset(&res, PAT, sizeof res);
    memcpy(&res0, &res, sizeof res);
    memcpy(&s0, s, sizeof *s);
    st = fn(s, opt, &res);
    if (st != want) fail_msg("%s with %s: %s, documented %s", name, what, zcal_status_str(st), zcal_status_str(want));
    UNCHANGED(res, res0);
    assert_memory_equal(s, &s0, sizeof *s);
}

/* refine after a good initialize: its own option checks (a tolerance that
 * is not finite: NONFINITE, "an option or the guess is not finite"). */
static void test_refine_options_contract(void **state)
{
    zcal_calib s;
    zcal_options opt, o;
    zcal_result res;
    volatile zcal_real zero = 0;
    (void)state;
    zcal_options_default(&opt);
    CHECK_ST(tc_session(&s, tc_ws, TC_WS_BYTES, ZS_NV), ZCAL_OK);
    CHECK_ST(zcal_calib_initialize(&s, &opt, &res), ZCAL_OK);
    o = opt; o.dist = (zcal_dist_model)3;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_ARG, "dist 3");
    o = opt; o.flags = 0x40u;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_ARG, "flags 0x40");
    o = opt; o.max_iterations = 0;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_ARG, "max_iterations 0");
    o = opt; o.max_iterations = ZCAL_LM_HARD_MAX_ITER + 1u;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_ARG, "max_iterations max + 1");
    o = opt; o.xtol = -(zcal_real)1;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_ARG, "xtol < 0");
    o = opt; o.ftol = zero / zero;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_NONFINITE, "ftol NaN");
    o = opt; o.gtol = (zcal_real)1 / zero;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_NONFINITE, "gtol +Inf");
    o = opt; o.weak_focal = -(zcal_real)1e-3;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_ARG, "weak_focal < 0");
    o = opt; o.weak_center = -(zcal_real)1e-3;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_ARG, "weak_center < 0");
    o = opt; o.retry_rms = -(zcal_real)1;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_ARG, "retry_rms < 0");
    o = opt; o.weak_focal = zero / zero;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_NONFINITE, "weak_focal NaN");
    o = opt; o.weak_center = (zcal_real)1 / zero;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_NONFINITE, "weak_center +Inf");
    o = opt; o.retry_rms = zero / zero;
    expect_opt_refused(zcal_calib_refine, "refine", &s, &o, ZCAL_ERR_NONFINITE, "retry_rms NaN");
    CHECK_ST(zcal_calib_refine(&s, &opt, &res), ZCAL_OK);
}

/* The new option fields at their boundary: 0 (and -0) accepted by all
 * three calls, and so is a huge value. */
static void test_new_options_boundaries(void **state)
{
    static const struct {
        solve_fn fn;
        const char *name;
    } fns[3] = {{zcal_calib_initialize, "initialize"}, {zcal_calib_refine, "refine"}, {zcal_calib_solve, "solve"}};
    zcal_calib s;
    zcal_options opt, o;
    zcal_result res;
    int f, which;
    (void)state;
    zcal_options_default(&opt);
    /* the defaults zcal.h names */
    ZT_NEAR_C(opt.weak_focal, 0.01, 1e-9);
    ZT_NEAR_C(opt.weak_center, 0.01, 1e-9);
    ZT_NEAR_C(opt.retry_rms, 1.0, 0.0);
    CHECK_ST(tc_session(&s, tc_ws, TC_WS_BYTES, ZS_NV), ZCAL_OK);
    for (which = 0; which < 5; which++) {
        o = opt;
        switch (which) {
        case 0: o.weak_focal = 0; break;
        case 1: o.weak_center = 0; break;
        case 2: o.retry_rms = 0; break;
        case 3: o.weak_focal = o.weak_center = o.retry_rms = -(zcal_real)0; break;
        default: o.weak_focal = o.weak_center = o.retry_rms = ZCAL_REAL_MAX; break;
        }
        for (f = 0; f < 3; f++) {
            zcal_status st = fns[f].fn(&s, &o, &res);
            if (st != ZCAL_OK) {
                fail_msg("%s with option case %d: %s", fns[f].name, which, zcal_status_str(st));
            }
        }
    }
}

static void test_solve_contract(void **state)
{
    static const struct {
        solve_fn fn;
        const char *name;
    } fns[3] = {{zcal_calib_initialize, "initialize"}, {zcal_calib_refine, "refine"}, {zcal_calib_solve, "solve"}};
    zcal_calib s, blank;
    zcal_options opt, o;
    zcal_result res, res0;
    int f;
    volatile zcal_real zero = 0;
    (void)state;
    zcal_options_default(&opt);
    memset(&res, PAT, sizeof res);
    memcpy(&res0, &res, sizeof res);
    CHECK_ST(tc_session(&s, tc_ws, TC_WS_BYTES, ZS_NV), ZCAL_OK);
    memset(&blank, 0, sizeof blank);
    for (f = 0; f < 3; f++) {
        solve_fn fn = fns[f].fn;
        CHECK_ST(fn(NULL, &opt, &res), ZCAL_ERR_NULL);
        CHECK_ST(fn(&s, NULL, &res), ZCAL_ERR_NULL);
        CHECK_ST(fn(&s, &opt, NULL), ZCAL_ERR_NULL);
        CHECK_ST(fn(&blank, &opt, &res), ZCAL_ERR_STATE);
        UNCHANGED(res, res0);
        /* options outside their documented ranges */
        o = opt; o.dist = (zcal_dist_model)3;
        expect_opt_refused(fn, fns[f].name, &s, &o, f == 1 ? ZCAL_ERR_STATE : ZCAL_ERR_ARG, "dist 3");
        if (f == 1) continue; /* refine before initialize: STATE, checked below */
        o = opt; o.dist = (zcal_dist_model)6;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "dist 6");
        o = opt; o.flags = 0x40u;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "flags 0x40");
        o = opt; o.flags = 0x80000000u;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "flags 0x80000000");
        o = opt; o.max_iterations = 0;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "max_iterations 0");
        o = opt; o.max_iterations = ZCAL_LM_HARD_MAX_ITER + 1u;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "max_iterations max + 1");
        o = opt; o.ftol = -(zcal_real)1e-3;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "ftol < 0");
        o = opt; o.xtol = -(zcal_real)1e-3;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "xtol < 0");
        o = opt; o.gtol = -(zcal_real)1e-3;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "gtol < 0");
        /* a tolerance that is not finite: NONFINITE ("guess or options") */
        o = opt; o.ftol = zero / zero;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_NONFINITE, "ftol NaN");
        o = opt; o.gtol = (zcal_real)1 / zero;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_NONFINITE, "gtol +Inf");
        /* the weak-solution thresholds and retry_rms: >= 0 and finite */
        o = opt; o.weak_focal = -(zcal_real)1e-3;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "weak_focal < 0");
        o = opt; o.weak_center = -(zcal_real)1e-3;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "weak_center < 0");
        o = opt; o.retry_rms = -(zcal_real)1e-3;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "retry_rms < 0");
        o = opt; o.retry_rms = -ZCAL_REAL_MIN;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "retry_rms -min");
        o = opt; o.weak_focal = zero / zero;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_NONFINITE, "weak_focal NaN");
        o = opt; o.weak_center = zero / zero;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_NONFINITE, "weak_center NaN");
        o = opt; o.retry_rms = zero / zero;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_NONFINITE, "retry_rms NaN");
        o = opt; o.weak_focal = (zcal_real)1 / zero;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_NONFINITE, "weak_focal +Inf");
        o = opt; o.weak_center = -(zcal_real)1 / zero;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_NONFINITE, "weak_center -Inf");
        o = opt; o.retry_rms = (zcal_real)1 / zero;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_NONFINITE, "retry_rms +Inf");
        /* USE_GUESS with a guess that is not a camera */
        o = opt; o.flags = ZCAL_FLAG_USE_GUESS; zs_camera(&o.guess); o.guess.fx = zero / zero;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_NONFINITE, "guess fx NaN");
        o = opt; o.flags = ZCAL_FLAG_USE_GUESS; zs_camera(&o.guess); o.guess.fx = 0;
        expect_opt_refused(fn, fns[f].name, &s, &o, ZCAL_ERR_ARG, "guess fx 0");
    }
    /* refine before initialize: out of order */
    {
        zcal_calib fresh;
        CHECK_ST(tc_session(&fresh, tc_ws2, TC_WS_BYTES, ZS_NV), ZCAL_OK);
        expect_opt_refused(zcal_calib_refine, "refine", &fresh, &opt, ZCAL_ERR_STATE, "no initialize");
    }
    /* no views, then one view fewer than Zhang needs is the model's business: TOO_FEW_VIEWS */
    {
        zcal_calib empty;
        CHECK_ST(tc_session(&empty, tc_ws2, TC_WS_BYTES, 0), ZCAL_OK);
        for (f = 0; f < 3; f += 2) {
            expect_opt_refused(fns[f].fn, fns[f].name, &empty, &opt, ZCAL_ERR_TOO_FEW_VIEWS, "no views");
        }
    }
    /* max_iterations: 1 (min) and the hard bound (max) are accepted ranges */
    o = opt;
    o.max_iterations = 1;
    {
        zcal_status st = zcal_calib_solve(&s, &o, &res);
        if (st != ZCAL_OK && st != ZCAL_ERR_NO_CONVERGENCE) fail_msg("max_iterations 1: %s", zcal_status_str(st));
    }
    o.max_iterations = ZCAL_LM_HARD_MAX_ITER;
    CHECK_ST(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    CHECK_ST(zcal_calib_solve(&s, &opt, &res), ZCAL_OK);
    CHECK_ST(zcal_calib_refine(&s, &opt, &res), ZCAL_OK);
}

/* A session of the scene's views with deterministic pseudo-noise of up to
 * +-amp pixels on every image point (a fixed LCG, so both precisions and every
 * run see the same data). */
static zcal_status tc_noisy_session(zcal_calib *s, unsigned char *ws, size_t bytes, double amp)
{
    const zcal_calib_config cfg = {ZS_NV, ZS_NP, ZS_W, ZS_H, NULL};
    zcal_point2 b[ZS_NP], im[ZS_NP];
    uint32_t lcg = 12345u;
    zcal_status st = zcal_calib_init(s, &cfg, ws, bytes);
    unsigned v, i;
    for (v = 0; v < ZS_NV && st == ZCAL_OK; v++) {
        zs_view(v, b, im);
        for (i = 0; i < ZS_NP; i++) {
            lcg = lcg * 1664525u + 1013904223u;
            im[i].x += (zcal_real)(amp * ((double)(lcg >> 8) / 8388608.0 - 1.0));
            lcg = lcg * 1664525u + 1013904223u;
            im[i].y += (zcal_real)(amp * ((double)(lcg >> 8) / 8388608.0 - 1.0));
        }
        st = zcal_calib_add_view(s, b, im, ZS_NP, NULL);
    }
    return st;
}

/* The result fields zcal.h defines, for a successful refine or solve. */
static void check_refined_fields(const zcal_result *r, const zcal_options *opt, int solve, const char *what)
{
    const uint32_t known = ZCAL_RESULT_WEAK | ZCAL_RESULT_CORNERS_BEYOND_VALID | ZCAL_RESULT_FOLD_IN_DATA;
    const uint32_t max_starts = ZT_STARTS + ((opt->flags & ZCAL_FLAG_USE_GUESS) != 0u ? 1u : 0u);
    zcal_real vr, rd;
    int weak;
    if ((r->flags & ~known) != 0u) fail_msg("%s: flags 0x%x outside the defined bits", what, (unsigned)r->flags);
    if (r->starts < 1u || r->starts > 4u) fail_msg("%s: starts %u", what, (unsigned)r->starts);
    /* the starts are the guess (only with USE_GUESS), closed form, radial, search */
    if (solve && r->starts > max_starts) fail_msg("%s: starts %u > %u", what, (unsigned)r->starts, (unsigned)max_starts);
    if (!(r->valid_area > 0 && r->valid_area <= 1)) fail_msg("%s: valid_area %g", what, (double)r->valid_area);
    if (!(r->valid_radius > 0 && r->valid_radius <= (zcal_real)ZCAL_VALID_RADIUS_MAX)) {
        fail_msg("%s: valid_radius %g", what, (double)r->valid_radius);
    }
    if (memcmp(&r->valid_radius, &r->camera.valid_radius, sizeof r->valid_radius) != 0) {
        fail_msg("%s: valid_radius %.17g, camera.valid_radius %.17g", what, (double)r->valid_radius,
                 (double)r->camera.valid_radius);
    }
    if (!(r->data_radius > 0 && r->data_radius < (zcal_real)ZCAL_VALID_RADIUS_MAX)) {
        fail_msg("%s: data_radius %g", what, (double)r->data_radius);
    }
    if (!(r->valid_radius_px > 0 && r->valid_radius_px < ZCAL_REAL_MAX)) {
        fail_msg("%s: valid_radius_px %g", what, (double)r->valid_radius_px);
    }
    switch (r->init) {
    case ZCAL_INIT_ZHANG: case ZCAL_INIT_FALLBACK: case ZCAL_INIT_GUESS: case ZCAL_INIT_SEARCH: case ZCAL_INIT_RADIAL:
        break;
    default:
        fail_msg("%s: init kind %d", what, (int)r->init);
    }
    if ((opt->flags & ZCAL_FLAG_USE_GUESS) == 0u && r->init == ZCAL_INIT_GUESS) {
        fail_msg("%s: init guess without ZCAL_FLAG_USE_GUESS", what);
    }
    /* the fold: beyond the data by the margin, or flagged (NO_DIST_CHECK only) */
    if ((r->flags & ZCAL_RESULT_FOLD_IN_DATA) != 0u) {
        if ((opt->flags & ZCAL_FLAG_NO_DIST_CHECK) == 0u) fail_msg("%s: FOLD_IN_DATA without NO_DIST_CHECK", what);
    } else if (!(r->valid_radius > r->data_radius * (1 + (zcal_real)ZCAL_FOLD_MARGIN))) {
        fail_msg("%s: valid_radius %g within the data radius %g", what, (double)r->valid_radius,
                 (double)r->data_radius);
    }
    /* all four corners inside the valid ellipse: the whole image is */
    if ((r->flags & ZCAL_RESULT_CORNERS_BEYOND_VALID) == 0u && !(r->valid_area > 1 - 1e-4)) {
        fail_msg("%s: corners inside, valid_area %g", what, (double)r->valid_area);
    }
    /* the solver's valid radius is the camera's fold (zcal_camera_valid_radius) */
    CHECK_ST(zcal_camera_valid_radius(&r->camera, &vr, &rd), ZCAL_OK);
    if (vr != r->valid_radius) fail_msg("%s: valid_radius %.17g, fold of its camera %.17g", what,
                                        (double)r->valid_radius, (double)vr);
    ZT_NEAR_C(r->valid_radius_px, (double)rd * (double)r->camera.fx, 1e-5 * (double)r->valid_radius_px);
    /* WEAK: std(fx)/fx or std(fy)/fy above weak_focal, std(cx)/w or std(cy)/h above weak_center */
    weak = (double)r->std.fx > (double)opt->weak_focal * (double)r->camera.fx ||
           (double)r->std.fy > (double)opt->weak_focal * (double)r->camera.fy ||
           (double)r->std.cx > (double)opt->weak_center * ZS_W || (double)r->std.cy > (double)opt->weak_center * ZS_H;
    if (weak != ((r->flags & ZCAL_RESULT_WEAK) != 0u)) {
        fail_msg("%s: WEAK %s, std fx %g fy %g cx %g cy %g, thresholds %g %g", what,
                 (r->flags & ZCAL_RESULT_WEAK) != 0u ? "set" : "clear", (double)r->std.fx, (double)r->std.fy,
                 (double)r->std.cx, (double)r->std.cy, (double)opt->weak_focal, (double)opt->weak_center);
    }
}

static void test_solve_result_fields(void **state)
{
    zcal_calib s;
    zcal_options opt, o;
    zcal_result res;
    (void)state;
    zcal_options_default(&opt);
    /* noise-free: the first start fits to rounding and is good enough */
    CHECK_ST(tc_session(&s, tc_ws, TC_WS_BYTES, ZS_NV), ZCAL_OK);
    CHECK_ST(zcal_calib_solve(&s, &opt, &res), ZCAL_OK);
    check_refined_fields(&res, &opt, 1, "solve, noise-free");
    assert_int_equal(res.starts, 1u);
    assert_true(res.init == ZCAL_INIT_ZHANG || res.init == ZCAL_INIT_FALLBACK);
    /* the scene's lens (k1 -0.12) folds at 1/sqrt(0.36), far outside the 640 x 480 image */
    assert_true((res.flags & (ZCAL_RESULT_CORNERS_BEYOND_VALID | ZCAL_RESULT_FOLD_IN_DATA)) == 0u);
    ZT_NEAR_C(res.valid_area, 1.0, 1e-6);
    o = opt;
    o.retry_rms = 0; /* noise-free data still stop at the first start (ZCAL_RETRY_EXACT_RMS) */
    CHECK_ST(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    check_refined_fields(&res, &o, 1, "solve, noise-free, retry_rms 0");
    assert_int_equal(res.starts, 1u);
    /* refine after initialize: one start */
    CHECK_ST(zcal_calib_initialize(&s, &opt, &res), ZCAL_OK);
    CHECK_ST(zcal_calib_refine(&s, &opt, &res), ZCAL_OK);
    check_refined_fields(&res, &opt, 0, "refine");
    assert_int_equal(res.starts, 1u);
    /* thresholds 0: any std above zero makes the solution weak */
    o = opt;
    o.weak_focal = o.weak_center = 0;
    CHECK_ST(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    check_refined_fields(&res, &o, 1, "solve, weak thresholds 0");
    o.flags = ZCAL_FLAG_NO_DIST_CHECK;
    CHECK_ST(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    check_refined_fields(&res, &o, 1, "solve, NO_DIST_CHECK");

    /* noisy (0.3 px): with retry_rms 0 every start runs, ZT_STARTS without a guess (3 in
     * the default build) and one more with one */
    CHECK_ST(tc_noisy_session(&s, tc_ws, TC_WS_BYTES, 0.3), ZCAL_OK);
    CHECK_ST(zcal_calib_solve(&s, &opt, &res), ZCAL_OK);
    check_refined_fields(&res, &opt, 1, "solve, noisy");
    o = opt;
    o.retry_rms = 0;
    CHECK_ST(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    check_refined_fields(&res, &o, 1, "solve, noisy, retry_rms 0");
    /* integers only: on the 16 KiB target a printed float takes newlib's
     * dtoa heap, which this program cannot spare */
    print_message("noisy, retry_rms 0: %u starts, best %s, flags 0x%x\n", (unsigned)res.starts,
                  zcal_init_str(res.init), (unsigned)res.flags);
    assert_int_equal(res.starts, ZT_STARTS);
    o.flags = ZCAL_FLAG_USE_GUESS;
    zs_camera(&o.guess);
    o.guess.valid_radius = (zcal_real)-1; /* "valid_radius ignored" in the guess */
    CHECK_ST(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    check_refined_fields(&res, &o, 1, "solve, noisy, guess, retry_rms 0");
    assert_int_equal(res.starts, ZT_STARTS + 1u);
    /* a good guess and the default retry_rms: the guess is the only start */
    o.retry_rms = opt.retry_rms;
    CHECK_ST(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    check_refined_fields(&res, &o, 1, "solve, noisy, guess");
    assert_int_equal(res.starts, 1u);
    assert_int_equal(res.init, ZCAL_INIT_GUESS);
    assert_true(res.rms < 0.5);
}

/* initialize: "camera, init kind, init_rms (also as rms), views_used, points_used,
 * starts = 1; the others zero". */
static void test_initialize_result_fields(void **state)
{
    zcal_calib s;
    zcal_options opt;
    zcal_result res;
    int pass;
    (void)state;
    zcal_options_default(&opt);
    CHECK_ST(tc_session(&s, tc_ws, TC_WS_BYTES, ZS_NV), ZCAL_OK);
    for (pass = 0; pass < 2; pass++) { /* before and after a solve */
        memset(&res, PAT, sizeof res);
        CHECK_ST(zcal_calib_initialize(&s, &opt, &res), ZCAL_OK);
        assert_true(res.init == ZCAL_INIT_ZHANG || res.init == ZCAL_INIT_FALLBACK || res.init == ZCAL_INIT_SEARCH);
        assert_int_equal(res.views_used, ZS_NV);
        assert_int_equal(res.points_used, ZS_NV * ZS_NP);
        assert_int_equal(res.flags, 0u);
        assert_true(res.data_radius == 0 && res.valid_radius == 0 && res.valid_radius_px == 0 && res.valid_area == 0);
        /* zcal.h: "init_rms (also as rms) ... starts = 1" */
        assert_int_equal(res.starts, 1u);
        assert_true(res.rms == res.init_rms);
        assert_true(res.camera.valid_radius >= 0);
        CHECK_ST(zcal_calib_solve(&s, &opt, &res), ZCAL_OK);
    }
}

static void test_calib_view_contract(void **state)
{
    zcal_calib s;
    zcal_options opt;
    zcal_result res;
    zcal_view_result out, out0;
    (void)state;
    zcal_options_default(&opt);
    CHECK_ST(tc_session(&s, tc_ws, TC_WS_BYTES, ZS_NV), ZCAL_OK);
    memset(&out, PAT, sizeof out);
    memcpy(&out0, &out, sizeof out);
    CHECK_ST(zcal_calib_view(&s, 0, &out), ZCAL_ERR_STATE); /* before any solve */
    CHECK_ST(zcal_calib_solve(&s, &opt, &res), ZCAL_OK);
    CHECK_ST(zcal_calib_view(NULL, 0, &out), ZCAL_ERR_NULL);
    CHECK_ST(zcal_calib_view(&s, 0, NULL), ZCAL_ERR_NULL);
    CHECK_ST(zcal_calib_view(&s, ZS_NV, &out), ZCAL_ERR_ARG);
    CHECK_ST(zcal_calib_view(&s, UINT32_MAX, &out), ZCAL_ERR_ARG);
    UNCHANGED(out, out0);
    CHECK_ST(zcal_calib_view(&s, 0, &out), ZCAL_OK);
    CHECK_ST(zcal_calib_view(&s, ZS_NV - 1u, &out), ZCAL_OK);
    assert_int_equal(out.points, ZS_NP);
    assert_int_equal(zcal_calib_view_count(&s), ZS_NV);
}

static void test_point_outlier_contract(void **state)
{
    zcal_calib s;
    zcal_options opt;
    zcal_result res;
    int out = 77;
    uint32_t v, j;
    (void)state;
    zcal_options_default(&opt);
    CHECK_ST(tc_session(&s, tc_ws, TC_WS_BYTES, ZS_NV), ZCAL_OK);
    CHECK_ST(zcal_calib_point_outlier(&s, 0, 0, &out), ZCAL_ERR_STATE); /* no solve yet */
    opt.flags = ZCAL_FLAG_ROBUST;
#if !ZCAL_WITH_ROBUST
    CHECK_ST(zcal_calib_solve(&s, &opt, &res), ZCAL_ERR_NOT_BUILT);
    opt.flags = 0; /* no point is ever rejected in this build */
#endif
    CHECK_ST(zcal_calib_solve(&s, &opt, &res), ZCAL_OK);
    CHECK_ST(zcal_calib_point_outlier(NULL, 0, 0, &out), ZCAL_ERR_NULL);
    CHECK_ST(zcal_calib_point_outlier(&s, 0, 0, NULL), ZCAL_ERR_NULL);
    CHECK_ST(zcal_calib_point_outlier(&s, ZS_NV, 0, &out), ZCAL_ERR_ARG);
    CHECK_ST(zcal_calib_point_outlier(&s, UINT32_MAX, 0, &out), ZCAL_ERR_ARG);
    CHECK_ST(zcal_calib_point_outlier(&s, 0, ZS_NP, &out), ZCAL_ERR_ARG);
    CHECK_ST(zcal_calib_point_outlier(&s, ZS_NV - 1u, UINT32_MAX, &out), ZCAL_ERR_ARG);
    assert_int_equal(out, 77);
    /* noise-free data: nothing rejected */
    for (v = 0; v < ZS_NV; v++) {
        for (j = 0; j < ZS_NP; j++) {
            out = 77;
            CHECK_ST(zcal_calib_point_outlier(&s, v, j, &out), ZCAL_OK);
            assert_int_equal(out, 0);
        }
    }
    assert_int_equal(res.outliers, 0);
}

/* ==== Guard bytes and a session left as it was ========================================================== */

typedef struct {
    zcal_result r;
    unsigned char guard[64];
} guarded_result;

typedef struct {
    zcal_view_result v;
    unsigned char guard[64];
} guarded_view;

/* Results of a full session at workspace offset off with exactly the bytes it needs. */
static void solve_at(size_t off, unsigned char fill, zcal_result *out, zcal_view_result *v0)
{
    zcal_calib s;
    zcal_options opt;
    guarded_result gr;
    guarded_view gv;
    const size_t need = TC_WS_BYTES;
    memset(tc_ws, fill, sizeof tc_ws);
    memset(tc_ws, 0xE1, off); /* guard before */
    memset(tc_ws + off + need, 0xE2, sizeof tc_ws - off - need); /* guard after */
    memset(&gr, 0xE3, sizeof gr);
    memset(&gv, 0xE4, sizeof gv);
    zcal_options_default(&opt);
    CHECK_ST(tc_session(&s, tc_ws + off, need, ZS_NV), ZCAL_OK);
    CHECK_ST(zcal_calib_solve(&s, &opt, &gr.r), ZCAL_OK);
    CHECK_ST(zcal_calib_view(&s, 0, &gv.v), ZCAL_OK);
    if (!all_bytes(tc_ws, off, 0xE1)) fail_msg("offset %u: bytes before the workspace written", (unsigned)off);
    if (!all_bytes(tc_ws + off + need, sizeof tc_ws - off - need, 0xE2)) {
        fail_msg("offset %u: bytes after the workspace written", (unsigned)off);
    }
    assert_true(all_bytes(gr.guard, sizeof gr.guard, 0xE3));
    assert_true(all_bytes(gv.guard, sizeof gv.guard, 0xE4));
    *out = gr.r;
    *v0 = gv.v;
}

static int same_result(const zcal_result *a, const zcal_result *b)
{
    return memcmp(&a->camera, &b->camera, sizeof a->camera) == 0 &&
           memcmp(&a->std, &b->std, sizeof a->std) == 0 && memcmp(&a->rms, &b->rms, sizeof a->rms) == 0 &&
           memcmp(&a->sigma, &b->sigma, sizeof a->sigma) == 0 && a->points_used == b->points_used &&
           a->iterations == b->iterations && a->stop == b->stop && a->init == b->init &&
           a->views_used == b->views_used;
}

static void test_workspace_guards_and_alignment(void **state)
{
    zcal_result r0, r;
    zcal_view_result v0, v;
    size_t off;
    (void)state;
    solve_at(0, 0x00, &r0, &v0);
    for (off = 1; off < 8u; off++) {
        solve_at(off, (unsigned char)(0x11 * off), &r, &v);
        if (!same_result(&r, &r0)) fail_msg("offset %u: a different result", (unsigned)off);
        assert_memory_equal(&v.pose, &v0.pose, sizeof v.pose);
    }
    solve_at(3, 0xFF, &r, &v); /* NaN patterns in the workspace */
    assert_true(same_result(&r, &r0));
}

/* A refused view, or a refused solve, leaves the session as it was: the
 * final result is bit-identical to that of a session that never saw it. */
static void test_refusals_leave_session_intact(void **state)
{
    zcal_calib a, b;
    zcal_options opt, bad;
    zcal_result ra, rb;
    zcal_point2 pb[ZS_NP], pi[ZS_NP];
    unsigned v;
    (void)state;
    zcal_options_default(&opt);
    CHECK_ST(tc_session(&a, tc_ws, TC_WS_BYTES, ZS_NV), ZCAL_OK);
    CHECK_ST(zcal_calib_solve(&a, &opt, &ra), ZCAL_OK);

    {
        const zcal_calib_config cfg = {ZS_NV, ZS_NP, ZS_W, ZS_H, NULL};
        CHECK_ST(zcal_calib_init(&b, &cfg, tc_ws2, TC_WS_BYTES), ZCAL_OK);
    }
    for (v = 0; v < ZS_NV; v++) {
        zs_view(v, pb, pi);
        if (v == 1) {
            /* refused views in between: collinear board, a point outside, too few */
            zcal_point2 lb[ZS_NP], li[ZS_NP];
            unsigned i;
            for (i = 0; i < ZS_NP; i++) {
                lb[i].x = (zcal_real)i;
                lb[i].y = 0;
                li[i] = pi[i];
            }
            CHECK_ST(zcal_calib_add_view(&b, lb, li, ZS_NP, NULL), ZCAL_ERR_COLLINEAR);
            li[0].x = (zcal_real)-50;
            CHECK_ST(zcal_calib_add_view(&b, pb, li, ZS_NP, NULL), ZCAL_ERR_OUTSIDE_IMAGE);
            CHECK_ST(zcal_calib_add_view(&b, pb, pi, 3, NULL), ZCAL_ERR_TOO_FEW_POINTS);
        }
        CHECK_ST(zcal_calib_add_view(&b, pb, pi, ZS_NP, NULL), ZCAL_OK);
    }
    /* a refused solve first */
    bad = opt;
    bad.max_iterations = 0;
    CHECK_ST(zcal_calib_solve(&b, &bad, &rb), ZCAL_ERR_ARG);
    CHECK_ST(zcal_calib_solve(&b, &opt, &rb), ZCAL_OK);
    if (!same_result(&ra, &rb)) fail_msg("refused views or solve changed the result");
}

/* ==== Power-safe store (zcal_store.h) ============================================= */

/* The simulated flash lives in tc_ws, the copy to compare with in tc_ws2, the
 * store's work buffer after the flash (the session tests use them at other
 * times), so that this program still fits the 16 KiB board. */
#define TS_FLASH 1024u
#define ts_mem tc_ws
#define ts_work (tc_ws + TS_FLASH)
#define TS_WORK_BYTES (sizeof tc_ws - TS_FLASH)
typedef char ts_fits[(TC_WS_BYTES + 64u >= TS_FLASH + ZCAL_STORE_WORK_BYTES(ZCAL_STORE_MAX_UNIT / 16u)) ? 1 : -1];
static zt_flash *ts_sim; /* the running test's, on its stack (no room for it in .bss) */

/* A valid calibration to store. */
static void ts_calib(zcal_blob_calib *c)
{
    memset(c, 0, sizeof *c);
    zs_camera(&c->camera);
    c->std.fx = c->std.fy = (zcal_real)0.5;
    c->rms = (zcal_real)0.1;
    c->sigma = (zcal_real)0.11;
    c->image_width = ZS_W;
    c->image_height = ZS_H;
    c->dist = ZCAL_DIST_K1K2;
    c->init = ZCAL_INIT_ZHANG;
    c->stop = ZCAL_STOP_GTOL;
}

/* The good descriptor: unit 8, erase blocks of 256, slots of 512 at 0x08000000 and + 512;
 * the flash erased, one record saved in slot 0 when `one`. */
static zcal_flash ts_flash(int one)
{
    zcal_flash d;
    zt_flash_init(ts_sim, ts_mem, 0x08000000u, TS_FLASH, 256, 8);
    d = zt_flash_desc(ts_sim, 0, 512, 512);
    if (one) {
        zcal_blob_calib c;
        ts_calib(&c);
        CHECK_ST(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F32, ts_work, TS_WORK_BYTES, NULL), ZCAL_OK);
        zt_flash_reset(ts_sim);
    }
    return d;
}

/* A callback failing with a positive code (any non-zero is a failure). */
static int ts_read_fails(void *ctx, uint32_t addr, void *dst, uint32_t len)
{
    (void)ctx; (void)addr; (void)dst; (void)len;
    return 7;
}

/* Save and load with descriptor d (work of `bytes`) refused with `want`:
 * outputs untouched, no flash call made, the flash unchanged. */
static void ts_refused(const char *what, const zcal_flash *d, size_t bytes, zcal_status want)
{
    unsigned char *const before = tc_ws2;
    zcal_blob_calib c, out, out0;
    zcal_store_info info, info0;
    zcal_status st;
    ts_calib(&c);
    memcpy(before, ts_mem, TS_FLASH);
    memset(&out, PAT, sizeof out);
    memset(&info, PAT, sizeof info);
    out0 = out;
    info0 = info;
    zt_flash_reset(ts_sim);
    st = zcal_store_save(d, &c, ZCAL_BLOB_REAL_F64, ts_work, bytes, &info);
    if (st != want) fail_msg("%s: save returned %s, documented %s", what, zcal_status_str(st), zcal_status_str(want));
    st = zcal_store_load(d, ts_work, bytes, &out, &info);
    if (st != want) fail_msg("%s: load returned %s, documented %s", what, zcal_status_str(st), zcal_status_str(want));
    UNCHANGED(out, out0);
    UNCHANGED(info, info0);
    assert_int_equal(ts_sim->reads + ts_sim->programs + ts_sim->erases, 0);
    assert_memory_equal(ts_mem, before, TS_FLASH);
}

static void test_store_contract(void **state)
{
    const size_t wb = ZCAL_STORE_WORK_BYTES(8);
    zt_flash sim;
    zcal_flash good, d;
    zcal_blob_calib c, out, out0;
    zcal_store_info info, info0;
    static const uint32_t bad_units[] = {0, 3, 6, 12, 8192, 0x80000000u};
    static const uint32_t bad_fmts[] = {0, 1, 2, 3, 5, 16, 0xFFFFFFFFu};
    unsigned i;
    (void)state;
    ts_sim = &sim;
    good = ts_flash(1);
    ts_calib(&c);
    memset(&out, PAT, sizeof out);
    memset(&info, PAT, sizeof info);
    out0 = out;
    info0 = info;
    /* NULLs */
    CHECK_ST(zcal_store_save(NULL, &c, ZCAL_BLOB_REAL_F32, ts_work, wb, &info), ZCAL_ERR_NULL);
    CHECK_ST(zcal_store_save(&good, NULL, ZCAL_BLOB_REAL_F32, ts_work, wb, &info), ZCAL_ERR_NULL);
    CHECK_ST(zcal_store_save(&good, &c, ZCAL_BLOB_REAL_F32, NULL, wb, &info), ZCAL_ERR_NULL);
    CHECK_ST(zcal_store_load(NULL, ts_work, wb, &out, &info), ZCAL_ERR_NULL);
    CHECK_ST(zcal_store_load(&good, NULL, wb, &out, &info), ZCAL_ERR_NULL);
    CHECK_ST(zcal_store_load(&good, ts_work, wb, NULL, &info), ZCAL_ERR_NULL);
    UNCHANGED(out, out0);
    UNCHANGED(info, info0);
    assert_int_equal(ts_sim->reads + ts_sim->programs + ts_sim->erases, 0);
    d = good; d.read = NULL; ts_refused("read NULL", &d, wb, ZCAL_ERR_NULL);
    d = good; d.program = NULL; ts_refused("program NULL", &d, wb, ZCAL_ERR_NULL);
    d = good; d.erase = NULL; ts_refused("erase NULL", &d, wb, ZCAL_ERR_NULL);
    /* real format (save only) */
    for (i = 0; i < sizeof bad_fmts / sizeof bad_fmts[0]; i++) {
        CHECK_ST(zcal_store_save(&good, &c, bad_fmts[i], ts_work, wb, &info), ZCAL_ERR_ARG);
    }
    c.camera.fx = -1; /* outside the blob's content rules */
    CHECK_ST(zcal_store_save(&good, &c, ZCAL_BLOB_REAL_F32, ts_work, wb, &info), ZCAL_ERR_ARG);
    ts_calib(&c);
    UNCHANGED(info, info0);
    assert_int_equal(ts_sim->reads + ts_sim->programs + ts_sim->erases, 0);
    /* geometry: each rule broken alone */
    for (i = 0; i < sizeof bad_units / sizeof bad_units[0]; i++) {
        d = good; d.unit_bytes = bad_units[i]; ts_refused("unit", &d, TS_WORK_BYTES, ZCAL_ERR_FLASH_GEOMETRY);
    }
    d = good; d.erase_bytes = 0; ts_refused("erase 0", &d, wb, ZCAL_ERR_FLASH_GEOMETRY);
    d = good; d.erase_bytes = 260; d.slot_bytes = 260; d.slot_addr[1] = 0x08000000u + 520;
    ts_refused("erase block not whole units", &d, wb, ZCAL_ERR_FLASH_GEOMETRY);
    d = good; d.slot_bytes = 0; ts_refused("slot 0 bytes", &d, wb, ZCAL_ERR_FLASH_GEOMETRY);
    d = good; d.slot_bytes = 384; ts_refused("slot not whole blocks", &d, wb, ZCAL_ERR_FLASH_GEOMETRY);
    d = good; d.slot_bytes = 128; d.erase_bytes = 128; ts_refused("slot smaller than a binary32 record", &d, wb,
                                                                   ZCAL_ERR_FLASH_GEOMETRY);
    d = good; d.erase_bytes = 64; d.slot_bytes = 192; /* < 208, the binary32 record */
    ts_refused("slot smaller than a record", &d, wb, ZCAL_ERR_FLASH_GEOMETRY);
    d = good; d.slot_addr[0] += 8; ts_refused("slot 0 not at a block", &d, wb, ZCAL_ERR_FLASH_GEOMETRY);
    d = good; d.slot_addr[1] += 128; ts_refused("slot 1 not at a block", &d, wb, ZCAL_ERR_FLASH_GEOMETRY);
    d = good; d.slot_bytes = 1024; d.slot_addr[1] = d.slot_addr[0] + 768;
    ts_refused("slots overlap", &d, wb, ZCAL_ERR_FLASH_GEOMETRY);
    d = good; d.slot_bytes = 1024; d.slot_addr[1] = d.slot_addr[0] - 256;
    ts_refused("slots overlap (below)", &d, wb, ZCAL_ERR_FLASH_GEOMETRY);
    d = good; d.slot_addr[1] = d.slot_addr[0]; ts_refused("same slot", &d, wb, ZCAL_ERR_FLASH_GEOMETRY);
    d = good; d.slot_addr[1] = 0xFFFFFF00u; ts_refused("slot past 2^32", &d, wb, ZCAL_ERR_FLASH_GEOMETRY);
    /* the work buffer: one byte short, then exactly enough */
    ts_refused("work one byte short", &good, wb - 1u, ZCAL_ERR_WORKSPACE_TOO_SMALL);
    ts_refused("work 0 bytes", &good, 0, ZCAL_ERR_WORKSPACE_TOO_SMALL);
    CHECK_ST(zcal_store_load(&good, ts_work, wb, &out, NULL), ZCAL_OK);   /* info may be NULL */
    CHECK_ST(zcal_store_save(&good, &c, ZCAL_BLOB_REAL_F64, ts_work, wb, NULL), ZCAL_OK);
    /* a slot that holds a binary32 record but not a binary64 one: saves of binary32 only */
    good = ts_flash(0);
    d = good; d.slot_bytes = 256; d.slot_addr[1] = d.slot_addr[0] + 256;
    zt_flash_reset(ts_sim);
    CHECK_ST(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F64, ts_work, wb, &info), ZCAL_ERR_FLASH_GEOMETRY);
    assert_int_equal(ts_sim->reads + ts_sim->programs + ts_sim->erases, 0);
    CHECK_ST(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F32, ts_work, wb, &info), ZCAL_OK);
    CHECK_ST(zcal_store_load(&d, ts_work, wb, &out, &info), ZCAL_OK);
    /* slots at the top of the address space, unit 1 (the smallest) */
    zt_flash_init(ts_sim, ts_mem, 0xFFFFFC00u, TS_FLASH, 512, 1);
    d = zt_flash_desc(ts_sim, 512, 0, 512);
    CHECK_ST(zcal_store_load(&d, ts_work, ZCAL_STORE_WORK_BYTES(1), &out, &info), ZCAL_ERR_STORE_EMPTY);
    CHECK_ST(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F64, ts_work, ZCAL_STORE_WORK_BYTES(1), &info), ZCAL_OK);
    assert_int_equal(info.slot, 0);
    assert_int_equal(ts_sim->violations, 0);
}

/* Callbacks that fail: ZCAL_ERR_FLASH_IO, outputs untouched; any non-zero return counts. */
static void test_store_callback_contract(void **state)
{
    const size_t wb = ZCAL_STORE_WORK_BYTES(8);
    zt_flash sim;
    zcal_flash d;
    zcal_blob_calib c, out, out0;
    zcal_store_info info, info0;
    (void)state;
    ts_sim = &sim;
    d = ts_flash(1);
    ts_calib(&c);
    memset(&out, PAT, sizeof out);
    memset(&info, PAT, sizeof info);
    out0 = out;
    info0 = info;
    ts_sim->fail_read = 1;
    CHECK_ST(zcal_store_load(&d, ts_work, wb, &out, &info), ZCAL_ERR_FLASH_IO);
    zt_flash_reset(ts_sim);
    ts_sim->fail_read = 3; /* slot 1's header */
    CHECK_ST(zcal_store_load(&d, ts_work, wb, &out, &info), ZCAL_ERR_FLASH_IO);
    zt_flash_reset(ts_sim);
    ts_sim->fail_read = 2;
    CHECK_ST(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F32, ts_work, wb, &info), ZCAL_ERR_FLASH_IO);
    zt_flash_reset(ts_sim);
    ts_sim->fail_erase = 1;
    CHECK_ST(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F32, ts_work, wb, &info), ZCAL_ERR_FLASH_IO);
    zt_flash_reset(ts_sim);
    ts_sim->fail_program = 1;
    CHECK_ST(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F32, ts_work, wb, &info), ZCAL_ERR_FLASH_IO);
    zt_flash_reset(ts_sim);
    ts_sim->fail_program = 2;
    CHECK_ST(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F32, ts_work, wb, &info), ZCAL_ERR_FLASH_IO);
    d.read = ts_read_fails;
    CHECK_ST(zcal_store_load(&d, ts_work, wb, &out, &info), ZCAL_ERR_FLASH_IO);
    CHECK_ST(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F32, ts_work, wb, &info), ZCAL_ERR_FLASH_IO);
    UNCHANGED(out, out0);
    UNCHANGED(info, info0);
    assert_int_equal(ts_sim->violations, 0);
    /* the record of slot 0 survived every failed save */
    d = zt_flash_desc(ts_sim, 0, 512, 512);
    zt_flash_reset(ts_sim);
    CHECK_ST(zcal_store_load(&d, ts_work, wb, &out, &info), ZCAL_OK);
    assert_int_equal(info.slot, 0);
    assert_int_equal(info.sequence, 1);
}

/* The largest program unit: a record of 8 KiB (header and blob in one unit, the
 * commit area in the next), where memory allows (host). */
static void test_store_max_unit(void **state)
{
    const uint32_t u = ZCAL_STORE_MAX_UNIT;
    const size_t wb = ZCAL_STORE_WORK_BYTES(ZCAL_STORE_MAX_UNIT);
    unsigned char *m, *w;
    zt_flash sim;
    zcal_flash d;
    zcal_blob_calib c, out;
    zcal_store_info info;
    (void)state;
#ifdef ZCAL_TEST_SMALL
    skip();
#endif
    assert_int_equal(wb, 2u * u);
    m = (unsigned char *)malloc(4u * u);
    w = (unsigned char *)malloc(wb);
    if (m == NULL || w == NULL) {
        free(m);
        free(w);
        print_message("no memory for the largest unit: skipped\n");
        skip();
        return;
    }
    ts_calib(&c);
    zt_flash_init(&sim, m, 0, 4u * u, u, u);
    d = zt_flash_desc(&sim, 0, 2u * u, 2u * u);
    CHECK_ST(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F64, w, wb - 1u, &info), ZCAL_ERR_WORKSPACE_TOO_SMALL);
    CHECK_ST(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F64, w, wb, &info), ZCAL_OK);
    CHECK_ST(zcal_store_load(&d, w, wb, &out, &info), ZCAL_OK);
    assert_int_equal(sim.violations, 0);
    d.unit_bytes = 2u * u;
    d.erase_bytes = 2u * u;
    CHECK_ST(zcal_store_load(&d, w, wb, &out, &info), ZCAL_ERR_FLASH_GEOMETRY);
    free(m);
    free(w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_status_names),
        cmocka_unit_test(test_camera_project_contract),
        cmocka_unit_test(test_camera_distort_undistort_contract),
        cmocka_unit_test(test_camera_valid_radius_contract),
        cmocka_unit_test(test_camera_valid_radius_in_use),
        cmocka_unit_test(test_rodrigues_contract),
        cmocka_unit_test(test_homography_contract),
        cmocka_unit_test(test_homography_max_points),
        cmocka_unit_test(test_zhang_intrinsics_contract),
        cmocka_unit_test(test_zhang_extrinsics_contract),
        cmocka_unit_test(test_radial_contract),
        cmocka_unit_test(test_workspace_bytes),
        cmocka_unit_test(test_calib_init_contract),
        cmocka_unit_test(test_calib_init_max),
        cmocka_unit_test(test_calib_init_grid),
        cmocka_unit_test(test_add_view_contract),
        cmocka_unit_test(test_add_view_grid_contract),
        cmocka_unit_test(test_solve_contract),
        cmocka_unit_test(test_refine_options_contract),
        cmocka_unit_test(test_new_options_boundaries),
        cmocka_unit_test(test_solve_result_fields),
        cmocka_unit_test(test_initialize_result_fields),
        cmocka_unit_test(test_calib_view_contract),
        cmocka_unit_test(test_point_outlier_contract),
        cmocka_unit_test(test_workspace_guards_and_alignment),
        cmocka_unit_test(test_refusals_leave_session_intact),
        cmocka_unit_test(test_store_contract),
        cmocka_unit_test(test_store_callback_contract),
        cmocka_unit_test(test_store_max_unit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
