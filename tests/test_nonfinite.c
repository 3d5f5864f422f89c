/*
 * test_nonfinite.c: non-finite and extreme input (docs/RELIABILITY.md item 5).
 *
 * Each input scalar of each public function is replaced in turn by NaN,
 * +Inf, -Inf, +huge, -huge, a subnormal and -0.0, the others staying valid.
 * Checked for every call:
 *   - the status is one that zcal.h documents for the function;
 *   - status ok => every output is finite;
 *   - a NaN or infinite value in an input the function uses is never ok
 *     (zcal.h: ZCAL_ERR_NONFINITE "an input value is NaN or infinite");
 *   - on failure the outputs are byte-identical to before.
 * The calibration session gets the same treatment for the grid pitch, a
 * sample of board and image coordinates (first, middle and last point of
 * the first and the last view) and every real of zcal_options that the
 * chosen flags make it use; the store's save gets every real of the
 * calibration it stores. Under emulation and valgrind (zt_quick) each
 * value and coordinate is put at one of those six places, a different one
 * for each pair, so that every value, coordinate and place is still used.
 *
 * Uses only the CMocka subset that also runs on Cortex-M under QEMU. The
 * data are synthetic views computed here in double.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "scene4.h"
#include "ztest.h"
#include "zcal.h"
#include "simflash.h"
#include "zcal_pose.h"
#include "zcal_store.h"
#include "zcal_undistort.h"

/* ==== The scene (tests/support/scene4.c), with a full lens for projection ==== */

static void tn_camera(zcal_camera *c)
{
    zs_camera(c);
    c->dist[1] = (zcal_real)0.03;
    c->dist[2] = (zcal_real)0.001;
    c->dist[3] = (zcal_real)-0.0005;
    c->dist[4] = (zcal_real)0.002;
    c->valid_radius = (zcal_real)2; /* a limit the test points are well inside */
}

/* ==== The injected values ================================================== */

#define NVALS 7
static const char *const val_name[NVALS] = {"NaN", "+Inf", "-Inf", "+huge", "-huge", "subnormal", "-0.0"};

static zcal_real val(int k)
{
    volatile zcal_real zero = 0;
    switch (k) {
    case 0: return zero / zero;
    case 1: return (zcal_real)1 / zero;
    case 2: return (zcal_real)-1 / zero;
    case 3: return ZCAL_REAL_MAX;
    case 4: return -ZCAL_REAL_MAX;
    case 5: return ZCAL_REAL_MIN / (zcal_real)4;
    default: return -zero;
    }
}

static int nonfinite_val(int k)
{
    return k <= 2;
}

static int finite_r(zcal_real x)
{
    return isfinite(x) != 0;
}

static int all_finite(const zcal_real *x, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (!finite_r(x[i])) return 0;
    }
    return 1;
}

static int in_list(zcal_status st, const zcal_status *list, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (list[i] == st) return 1;
    }
    return st == ZCAL_OK;
}

#define NLIST(a) (sizeof(a) / sizeof((a)[0]))
#define PAT 0xA7

/* Violations are printed as they are found and counted; each test fails at
 * its end if it saw any, so that one run lists them all. */
static int violations;

#define VIOLATION(...)                                                                          \
    do {                                                                                        \
        print_message("VIOLATION: " __VA_ARGS__);                                               \
        violations++;                                                                           \
    } while (0)

static void begin(void)
{
    violations = 0;
}

static void end(void)
{
    if (violations != 0) fail_msg("%d violation(s), listed above", violations);
}

/* The common verdict on one call. used: the function reads the injected input. */
static void verdict(const char *fn, const char *what, int k, int used, zcal_status st,
                    const zcal_status *doc, size_t ndoc, int outputs_finite, int outputs_unchanged)
{
    if (!in_list(st, doc, ndoc)) {
        VIOLATION("%s, %s = %s: undocumented status %s\n", fn, what, val_name[k], zcal_status_str(st));
    }
    if (st == ZCAL_OK && !outputs_finite) {
        VIOLATION("%s, %s = %s: ok with a non-finite output\n", fn, what, val_name[k]);
    }
    if (st == ZCAL_OK && used && nonfinite_val(k)) {
        VIOLATION("%s, %s = %s: non-finite input accepted\n", fn, what, val_name[k]);
    }
    if (st != ZCAL_OK && !outputs_unchanged) {
        VIOLATION("%s, %s = %s: outputs written on failure (%s)\n", fn, what, val_name[k],
                  zcal_status_str(st));
    }
}

/* Pointers to the 11 reals of a camera: zcal's parameter order, then the valid radius. */
#define CAM_REALS 11
static void camera_slots(zcal_camera *c, zcal_real *p[CAM_REALS])
{
    int k;
    p[0] = &c->fx; p[1] = &c->fy; p[2] = &c->cx; p[3] = &c->cy; p[4] = &c->skew;
    for (k = 0; k < 5; k++) p[5 + k] = &c->dist[k];
    p[10] = &c->valid_radius;
}

static const char *const cam_name[CAM_REALS] = {"fx", "fy", "cx", "cy", "skew", "k1",
                                                "k2", "p1", "p2", "k3", "valid_radius"};

/* ==== Camera model ============================================================ */

static void test_nonfinite_camera(void **state)
{
    static const zcal_status doc_project[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG,
                                              ZCAL_ERR_BEHIND_CAMERA, ZCAL_ERR_BEYOND_VALID_RADIUS};
    static const zcal_status doc_distort[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG,
                                              ZCAL_ERR_BEYOND_VALID_RADIUS};
    static const zcal_status doc_undistort[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG,
                                                ZCAL_ERR_SINGULAR, ZCAL_ERR_NO_CONVERGENCE,
                                                ZCAL_ERR_BEYOND_VALID_RADIUS};
    int k, i;
    (void)state;
    begin();
    for (k = 0; k < NVALS; k++) {
        /* inputs: camera (11), pose (6), point (3) */
        for (i = 0; i < CAM_REALS + 9; i++) {
            zcal_camera cam;
            zcal_pose pose;
            zcal_real X[3] = {20, 40, 0}, uv[2], jac_uv[2];
            zcal_proj_jacobian jac, jac0;
            zcal_real *cs[CAM_REALS];
            zcal_real uv0[2];
            zcal_status st;
            const char *what;
            char buf[16];
            tn_camera(&cam);
            zs_pose(1, &pose);
            camera_slots(&cam, cs);
            if (i < CAM_REALS) {
                *cs[i] = val(k);
                what = cam_name[i];
            } else if (i < CAM_REALS + 6) {
                const int q = i - CAM_REALS;
                zcal_real *p = (q < 3) ? &pose.rvec[q] : &pose.tvec[q - 3];
                *p = val(k);
                buf[0] = (q < 3) ? 'r' : 't';
                buf[1] = (char)('0' + (q < 3 ? q : q - 3));
                buf[2] = '\0';
                what = buf;
            } else {
                X[i - CAM_REALS - 6] = val(k);
                buf[0] = 'X';
                buf[1] = (char)('0' + i - CAM_REALS - 6);
                buf[2] = '\0';
                what = buf;
            }
            memset(uv, PAT, sizeof uv);
            memset(&jac, PAT, sizeof jac);
            memcpy(uv0, uv, sizeof uv);
            memcpy(&jac0, &jac, sizeof jac);
            st = zcal_camera_project(&cam, &pose, X, uv, &jac);
            verdict("zcal_camera_project", what, k, 1, st, doc_project, NLIST(doc_project),
                    all_finite(uv, 2) && all_finite(&jac.d_intr[0][0], 2 * ZCAL_NUM_INTRINSICS) &&
                        all_finite(&jac.d_pose[0][0], 12) && all_finite(&jac.d_point[0][0], 6),
                    memcmp(uv, uv0, sizeof uv) == 0 && memcmp(&jac, &jac0, sizeof jac) == 0);
            memset(jac_uv, PAT, sizeof jac_uv);
            st = zcal_camera_project(&cam, &pose, X, jac_uv, NULL);
            verdict("zcal_camera_project (no jacobian)", what, k, 1, st, doc_project, NLIST(doc_project),
                    all_finite(jac_uv, 2), 1);
        }
        /* distort / undistort: camera (11) and the 2 coordinates */
        for (i = 0; i < CAM_REALS + 2; i++) {
            zcal_camera cam;
            zcal_real *cs[CAM_REALS], xy[2] = {0.12, -0.08}, pix[2] = {400.5, 180.25}, out[2], out0[2];
            const char *what = i < CAM_REALS ? cam_name[i] : (i == CAM_REALS ? "coordinate 0" : "coordinate 1");
            zcal_status st;
            tn_camera(&cam);
            camera_slots(&cam, cs);
            if (i < CAM_REALS) {
                *cs[i] = val(k);
            } else {
                xy[i - CAM_REALS] = val(k);
                pix[i - CAM_REALS] = val(k);
            }
            memset(out, PAT, sizeof out);
            memcpy(out0, out, sizeof out);
            st = zcal_camera_distort(&cam, xy, out);
            verdict("zcal_camera_distort", what, k, 1, st, doc_distort, NLIST(doc_distort), all_finite(out, 2),
                    memcmp(out, out0, sizeof out) == 0);
            memset(out, PAT, sizeof out);
            st = zcal_camera_undistort(&cam, pix, out);
            verdict("zcal_camera_undistort", what, k, 1, st, doc_undistort, NLIST(doc_undistort),
                    all_finite(out, 2), memcmp(out, out0, sizeof out) == 0);
        }
    }
    end();
}

/* ==== Rotations ================================================================== */

static void test_nonfinite_rodrigues(void **state)
{
    static const zcal_status doc_to[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE};
    static const zcal_status doc_from[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG, ZCAL_ERR_SINGULAR};
    static const char *const idx[9] = {"0", "1", "2", "3", "4", "5", "6", "7", "8"};
    int k, i, j;
    (void)state;
    begin();
    for (k = 0; k < NVALS; k++) {
        for (i = 0; i < 3; i++) {
            zcal_real r[3] = {0.3, -0.2, 0.1}, R[9], dR[27], R0[9], dR0[27];
            zcal_status st;
            r[i] = val(k);
            memset(R, PAT, sizeof R);
            memset(dR, PAT, sizeof dR);
            memcpy(R0, R, sizeof R);
            memcpy(dR0, dR, sizeof dR);
            st = zcal_rodrigues_to_matrix(r, R, dR);
            verdict("zcal_rodrigues_to_matrix", idx[i], k, 1, st, doc_to, NLIST(doc_to),
                    all_finite(R, 9) && all_finite(dR, 27),
                    memcmp(R, R0, sizeof R) == 0 && memcmp(dR, dR0, sizeof dR) == 0);
        }
        for (i = 0; i < 9; i++) {
            for (j = 0; j < 2; j++) {
                zcal_real r[3] = {0.3, -0.2, 0.1}, R[9], rv[3], d[27], rv0[3], d0[27];
                zcal_status st;
                assert_int_equal(zcal_rodrigues_to_matrix(r, R, NULL), ZCAL_OK);
                R[i] = val(k);
                memset(rv, PAT, sizeof rv);
                memset(d, PAT, sizeof d);
                memcpy(rv0, rv, sizeof rv);
                memcpy(d0, d, sizeof d);
                st = zcal_rodrigues_from_matrix(R, rv, j ? d : NULL);
                verdict(j ? "zcal_rodrigues_from_matrix (jacobian)" : "zcal_rodrigues_from_matrix", idx[i], k, 1,
                        st, doc_from, NLIST(doc_from), all_finite(rv, 3) && (!j || all_finite(d, 27)),
                        memcmp(rv, rv0, sizeof rv) == 0 && memcmp(d, d0, sizeof d) == 0);
            }
        }
    }
    end();
}

/* ==== Homography ==================================================================== */

static void test_nonfinite_homography(void **state)
{
    static const zcal_status doc[] = {ZCAL_ERR_NULL, ZCAL_ERR_ARG, ZCAL_ERR_TOO_FEW_POINTS, ZCAL_ERR_NONFINITE,
                                      ZCAL_ERR_DUPLICATE_POINTS, ZCAL_ERR_COLLINEAR, ZCAL_ERR_EDGE_ON,
                                      ZCAL_ERR_DEGENERATE_VIEW, ZCAL_ERR_NO_CONVERGENCE};
    int k;
    unsigned i;
    (void)state;
    begin();
    for (k = 0; k < NVALS; k++) {
        for (i = 0; i < 4u * ZS_NP; i++) {
            zcal_point2 b[ZS_NP], im[ZS_NP];
            zcal_real H[9], H0[9];
            zcal_homography_info info, info0;
            zcal_status st;
            char what[32];
            unsigned p = i / 4u, c = i % 4u;
            zcal_real *slot = c == 0 ? &b[p].x : c == 1 ? &b[p].y : c == 2 ? &im[p].x : &im[p].y;
            zs_view(2, b, im);
            *slot = val(k);
            what[0] = c < 2 ? 'b' : 'i';
            what[1] = (char)('0' + p / 10u);
            what[2] = (char)('0' + p % 10u);
            what[3] = (c % 2u) ? 'y' : 'x';
            what[4] = '\0';
            memset(H, PAT, sizeof H);
            memset(&info, PAT, sizeof info);
            memcpy(H0, H, sizeof H);
            memcpy(&info0, &info, sizeof info);
            st = zcal_homography_estimate(b, im, ZS_NP, H, &info);
            verdict("zcal_homography_estimate", what, k, 1, st, doc, NLIST(doc),
                    all_finite(H, 9) && finite_r(info.rcond) && finite_r(info.rms),
                    memcmp(H, H0, sizeof H) == 0 && memcmp(&info, &info0, sizeof info) == 0);
        }
    }
    end();
}

/* ==== Zhang closed form, extrinsics, radial =============================================== */

static int camera_finite(const zcal_camera *c)
{
    return finite_r(c->fx) && finite_r(c->fy) && finite_r(c->cx) && finite_r(c->cy) && finite_r(c->skew) &&
           all_finite(c->dist, 5) && finite_r(c->valid_radius);
}

static void test_nonfinite_zhang(void **state)
{
    static const zcal_status doc_in[] = {ZCAL_ERR_NULL, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE, ZCAL_ERR_TOO_FEW_VIEWS,
                                         ZCAL_ERR_PARALLEL_VIEWS, ZCAL_ERR_DEGENERATE_VIEW,
                                         ZCAL_ERR_NO_CONVERGENCE};
    static const zcal_status doc_ex[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG, ZCAL_ERR_DEGENERATE_VIEW,
                                         ZCAL_ERR_NO_CONVERGENCE};
    const uint32_t fix = ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT;
    int k;
    unsigned i, v;
    (void)state;
    begin();
    for (k = 0; k < NVALS; k++) {
        /* intrinsics: every entry of every homography */
        for (i = 0; i < 9u * ZS_NV; i++) {
            zcal_real H[ZS_NV][9];
            zcal_camera cam, cam0;
            zcal_init_kind kind, kind0;
            zcal_status st;
            char what[8];
            for (v = 0; v < ZS_NV; v++) zs_homography(v, H[v]);
            H[i / 9u][i % 9u] = val(k);
            what[0] = 'H';
            what[1] = (char)('0' + i / 9u);
            what[2] = '[';
            what[3] = (char)('0' + i % 9u);
            what[4] = ']';
            what[5] = '\0';
            memset(&cam, PAT, sizeof cam);
            memset(&kind, PAT, sizeof kind);
            memcpy(&cam0, &cam, sizeof cam);
            memcpy(&kind0, &kind, sizeof kind);
            st = zcal_zhang_intrinsics((const zcal_real(*)[9])H, ZS_NV, ZS_W, ZS_H, 0, NULL, &cam, &kind);
            verdict("zcal_zhang_intrinsics", what, k, 1, st, doc_in, NLIST(doc_in), camera_finite(&cam),
                    memcmp(&cam, &cam0, sizeof cam) == 0 && memcmp(&kind, &kind0, sizeof kind) == 0);
        }
        /* intrinsics: the guess's fx, fy, cx, cy, with both FIX flags (it is used) */
        for (i = 0; i < 4u; i++) {
            zcal_real H[ZS_NV][9];
            zcal_camera guess, cam, cam0;
            zcal_real *gs[CAM_REALS];
            zcal_status st;
            for (v = 0; v < ZS_NV; v++) zs_homography(v, H[v]);
            tn_camera(&guess);
            camera_slots(&guess, gs);
            *gs[i] = val(k);
            memset(&cam, PAT, sizeof cam);
            memcpy(&cam0, &cam, sizeof cam);
            st = zcal_zhang_intrinsics((const zcal_real(*)[9])H, ZS_NV, ZS_W, ZS_H, fix, &guess, &cam, NULL);
            verdict("zcal_zhang_intrinsics (fixed aspect and centre)", cam_name[i], k, 1, st, doc_in, NLIST(doc_in),
                    camera_finite(&cam), memcmp(&cam, &cam0, sizeof cam) == 0);
        }
        /* extrinsics: camera (distortion ignored by definition) and H */
        for (i = 0; i < 19u; i++) {
            zcal_camera cam;
            zcal_real H[9], *cs[CAM_REALS];
            zcal_pose pose, pose0;
            zcal_status st;
            const char *what;
            static const char *const hn[9] = {"H0", "H1", "H2", "H3", "H4", "H5", "H6", "H7", "H8"};
            tn_camera(&cam);
            zs_homography(3, H);
            camera_slots(&cam, cs);
            if (i < 10u) {
                *cs[i] = val(k);
                what = cam_name[i];
            } else {
                H[i - 10u] = val(k);
                what = hn[i - 10u];
            }
            memset(&pose, PAT, sizeof pose);
            memcpy(&pose0, &pose, sizeof pose);
            st = zcal_zhang_extrinsics(&cam, H, &pose);
            verdict("zcal_zhang_extrinsics", what, k, i < 5u || i >= 10u, st, doc_ex, NLIST(doc_ex),
                    all_finite(pose.rvec, 3) && all_finite(pose.tvec, 3),
                    memcmp(&pose, &pose0, sizeof pose) == 0);
        }
    }
    end();
}

static void test_nonfinite_radial(void **state)
{
    static const zcal_status doc_add[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_BEHIND_CAMERA};
    static const zcal_status doc_solve[] = {ZCAL_ERR_NULL, ZCAL_ERR_ARG, ZCAL_ERR_SINGULAR};
    int k;
    unsigned i;
    (void)state;
    begin();
    for (k = 0; k < NVALS; k++) {
        /* add: camera (distortion ignored), pose, board and image coordinates */
        for (i = 0; i < 16u + 4u * ZS_NP; i++) {
            zcal_radial_acc acc, acc0;
            zcal_camera cam;
            zcal_pose pose;
            zcal_point2 b[ZS_NP], im[ZS_NP];
            zcal_real *cs[CAM_REALS], kk[2], kk0[2];
            zcal_status st;
            const char *what = "?";
            int used = 1;
            tn_camera(&cam);
            zs_pose(2, &pose);
            zs_view(2, b, im);
            camera_slots(&cam, cs);
            if (i < 10u) {
                *cs[i] = val(k);
                what = cam_name[i];
                used = i < 5u;
            } else if (i < 16u) {
                *((i < 13u) ? &pose.rvec[i - 10u] : &pose.tvec[i - 13u]) = val(k);
                what = "pose";
            } else {
                unsigned p = (i - 16u) / 4u, c = (i - 16u) % 4u;
                *(c == 0 ? &b[p].x : c == 1 ? &b[p].y : c == 2 ? &im[p].x : &im[p].y) = val(k);
                what = c < 2 ? "board point" : "image point";
            }
            assert_int_equal(zcal_radial_init(&acc), ZCAL_OK);
            memcpy(&acc0, &acc, sizeof acc);
            st = zcal_radial_add(&acc, &cam, &pose, b, im, ZS_NP);
            verdict("zcal_radial_add", what, k, used, st, doc_add, NLIST(doc_add),
                    all_finite(acc.ata, 3) && all_finite(acc.atb, 2) && finite_r(acc.cost),
                    memcmp(&acc, &acc0, sizeof acc) == 0);
            if (st == ZCAL_OK) {
                memset(kk, PAT, sizeof kk);
                memcpy(kk0, kk, sizeof kk);
                st = zcal_radial_solve(&acc, 2, kk);
                verdict("zcal_radial_solve after add", what, k, 0, st, doc_solve, NLIST(doc_solve),
                        all_finite(kk, 2), memcmp(kk, kk0, sizeof kk) == 0);
            }
        }
        /* solve: each field of the accumulator */
        for (i = 0; i < 6u; i++) {
            zcal_radial_acc acc;
            zcal_camera cam;
            zcal_pose pose;
            zcal_point2 b[ZS_NP], im[ZS_NP];
            zcal_real kk[2], kk0[2];
            zcal_status st;
            static const char *const an[6] = {"ata0", "ata1", "ata2", "atb0", "atb1", "cost"};
            tn_camera(&cam);
            zs_pose(2, &pose);
            zs_view(2, b, im);
            assert_int_equal(zcal_radial_init(&acc), ZCAL_OK);
            assert_int_equal(zcal_radial_add(&acc, &cam, &pose, b, im, ZS_NP), ZCAL_OK);
            if (i < 3u) acc.ata[i] = val(k);
            else if (i < 5u) acc.atb[i - 3u] = val(k);
            else acc.cost = val(k);
            memset(kk, PAT, sizeof kk);
            memcpy(kk0, kk, sizeof kk);
            st = zcal_radial_solve(&acc, 2, kk);
            /* the cost is not an input of the solve */
            verdict("zcal_radial_solve", an[i], k, 0, st, doc_solve, NLIST(doc_solve), all_finite(kk, 2),
                    memcmp(kk, kk0, sizeof kk) == 0);
            if (st == ZCAL_OK && i < 5u && nonfinite_val(k)) {
                VIOLATION("zcal_radial_solve, %s = %s: ok with a non-finite accumulator\n", an[i], val_name[k]);
            }
        }
    }
    end();
}

/* ==== Calibration session ==================================================================== */

static const zcal_status doc_init[] = {ZCAL_ERR_NULL, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE,
                                       ZCAL_ERR_WORKSPACE_TOO_SMALL};
static const zcal_status doc_add[] = {ZCAL_ERR_NULL, ZCAL_ERR_STATE, ZCAL_ERR_ARG, ZCAL_ERR_TOO_MANY_VIEWS,
                                      ZCAL_ERR_OUTSIDE_IMAGE, ZCAL_ERR_TOO_FEW_POINTS, ZCAL_ERR_NONFINITE,
                                      ZCAL_ERR_DUPLICATE_POINTS, ZCAL_ERR_COLLINEAR, ZCAL_ERR_EDGE_ON,
                                      ZCAL_ERR_DEGENERATE_VIEW, ZCAL_ERR_NO_CONVERGENCE};
/* solve = initialize + refine */
static const zcal_status doc_solve[] = {ZCAL_ERR_NULL, ZCAL_ERR_STATE, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE,
                                        ZCAL_ERR_TOO_FEW_VIEWS, ZCAL_ERR_PARALLEL_VIEWS, ZCAL_ERR_DEGENERATE_VIEW,
                                        ZCAL_ERR_NO_CONVERGENCE, ZCAL_ERR_SINGULAR, ZCAL_ERR_PURE_TRANSLATION,
                                        ZCAL_ERR_BEHIND_CAMERA, ZCAL_ERR_DISTORTION_NOT_INVERTIBLE,
                                        ZCAL_ERR_TOO_MANY_OUTLIERS
#if !ZCAL_WITH_ROBUST
                                        , ZCAL_ERR_NOT_BUILT /* valid robust options, no robust mode */
#endif
};

static unsigned char tn_ws[ZCAL_WORKSPACE_BYTES(ZS_NV, ZS_NP)];

static int result_finite(const zcal_result *r)
{
    return camera_finite(&r->camera) && camera_finite(&r->std) && finite_r(r->rms) && finite_r(r->sigma) &&
           finite_r(r->init_rms) && finite_r(r->data_radius) && finite_r(r->valid_radius) &&
           finite_r(r->valid_radius_px) && finite_r(r->valid_area);
}

/* Solve the session and check it; then every view's result. */
static void solve_and_check(zcal_calib *s, const zcal_options *opt, const char *what, int k, int used)
{
    zcal_result res, res0;
    zcal_status st;
    uint32_t v, nv = zcal_calib_view_count(s);
    memset(&res, PAT, sizeof res);
    memcpy(&res0, &res, sizeof res);
    st = zcal_calib_solve(s, opt, &res);
    verdict("zcal_calib_solve", what, k, used, st, doc_solve, NLIST(doc_solve), result_finite(&res),
            memcmp(&res, &res0, sizeof res) == 0);
    if (st != ZCAL_OK) return;
    for (v = 0; v < nv; v++) {
        zcal_view_result vr;
        assert_int_equal(zcal_calib_view(s, v, &vr), ZCAL_OK);
        if (!all_finite(vr.pose.rvec, 3) || !all_finite(vr.pose.tvec, 3) || !finite_r(vr.rms)) {
            VIOLATION("zcal_calib_solve, %s = %s: ok with view %u not finite\n", what, val_name[k], (unsigned)v);
        }
    }
}

/* Board and image coordinates: points 0, 10 and 19 of views 0 and 3. */
static void test_nonfinite_session_points(void **state)
{
    static const unsigned pts[3] = {0u, 10u, ZS_NP - 1u};
    static const unsigned views[2] = {0u, ZS_NV - 1u};
    const zcal_calib_config cfg = {ZS_NV, ZS_NP, ZS_W, ZS_H, NULL};
    zcal_options opt;
    int k;
    unsigned vi, pi, c;
    (void)state;
    begin();
    zcal_options_default(&opt);
    for (k = 0; k < NVALS; k++) {
        for (vi = 0; vi < 2u; vi++) {
            for (pi = 0; pi < 3u; pi++) {
                for (c = 0; c < 4u; c++) {
                    zcal_calib s;
                    zcal_point2 b[ZS_NP], im[ZS_NP];
                    zcal_homography_info info, info0;
                    unsigned v;
                    const char *what = c == 0 ? "board x" : c == 1 ? "board y" : c == 2 ? "image x" : "image y";
                    if (zt_quick() && vi * 3u + pi != ((unsigned)k * 4u + c) % 6u) {
                        continue;
                    }
                    assert_int_equal(zcal_calib_init(&s, &cfg, tn_ws, sizeof tn_ws), ZCAL_OK);
                    for (v = 0; v < ZS_NV; v++) {
                        zcal_status st;
                        uint32_t before = zcal_calib_view_count(&s);
                        zs_view(v, b, im);
                        if (v == views[vi]) {
                            unsigned p = pts[pi];
                            *(c == 0 ? &b[p].x : c == 1 ? &b[p].y : c == 2 ? &im[p].x : &im[p].y) = val(k);
                        }
                        memset(&info, PAT, sizeof info);
                        memcpy(&info0, &info, sizeof info);
                        st = zcal_calib_add_view(&s, b, im, ZS_NP, &info);
                        verdict("zcal_calib_add_view", what, k, v == views[vi], st, doc_add, NLIST(doc_add),
                                finite_r(info.rcond) && finite_r(info.rms),
                                memcmp(&info, &info0, sizeof info) == 0);
                        assert_int_equal(zcal_calib_view_count(&s), before + (st == ZCAL_OK ? 1u : 0u));
                    }
                    solve_and_check(&s, &opt, what, k, 0);
                }
            }
        }
    }
    end();
}

/* The grid pitch of a grid session. */
static void test_nonfinite_session_pitch(void **state)
{
    int k;
    (void)state;
    begin();
    for (k = 0; k < NVALS; k++) {
        zcal_grid grid = {ZS_COLS, ZS_ROWS, 0};
        const zcal_calib_config cfg = {ZS_NV, ZS_NP, ZS_W, ZS_H, &grid};
        zcal_calib s, s0;
        zcal_status st;
        grid.pitch = val(k);
        memset(&s, PAT, sizeof s);
        memcpy(&s0, &s, sizeof s);
        st = zcal_calib_init(&s, &cfg, tn_ws, sizeof tn_ws);
        verdict("zcal_calib_init", "grid pitch", k, 1, st, doc_init, NLIST(doc_init), 1,
                memcmp(&s, &s0, sizeof s) == 0);
        if (st == ZCAL_OK) {
            /* accepted (huge, subnormal): the views of a pitch-20 board, the session must cope */
            zcal_point2 b[ZS_NP], im[ZS_NP];
            zcal_options opt;
            unsigned v;
            zcal_options_default(&opt);
            for (v = 0; v < ZS_NV; v++) {
                zs_view(v, b, im);
                st = zcal_calib_add_view(&s, NULL, im, ZS_NP, NULL);
                verdict("zcal_calib_add_view (grid)", "grid pitch", k, 0, st, doc_add, NLIST(doc_add), 1, 1);
            }
            solve_and_check(&s, &opt, "grid pitch", k, 0);
        }
    }
    end();
}

/* The reals of zcal_options, each with the flags that make it used. */
static void test_nonfinite_session_options(void **state)
{
    enum { N_OPT = 7 + 10 + 4 };
    zcal_calib s;
    int k, i;
    (void)state;
    begin();
    assert_int_equal(zcal_calib_init(&s, &(const zcal_calib_config){ZS_NV, ZS_NP, ZS_W, ZS_H, NULL}, tn_ws,
                                     sizeof tn_ws),
                     ZCAL_OK);
    {
        zcal_point2 b[ZS_NP], im[ZS_NP];
        unsigned v;
        for (v = 0; v < ZS_NV; v++) {
            zs_view(v, b, im);
            assert_int_equal(zcal_calib_add_view(&s, b, im, ZS_NP, NULL), ZCAL_OK);
        }
    }
    for (k = 0; k < NVALS; k++) {
        for (i = 0; i < N_OPT; i++) {
            zcal_options opt;
            zcal_real *gs[CAM_REALS];
            const char *what;
            zcal_options_default(&opt);
            tn_camera(&opt.guess);
            camera_slots(&opt.guess, gs);
            if (i == 0) {
                opt.ftol = val(k);
                what = "ftol";
            } else if (i == 1) {
                opt.xtol = val(k);
                what = "xtol";
            } else if (i == 2) {
                opt.gtol = val(k);
                what = "gtol";
            } else if (i == 3) {
                opt.flags = ZCAL_FLAG_ROBUST;
                opt.robust_k = val(k);
                what = "robust_k";
            } else if (i == 4) {
                opt.weak_focal = val(k);
                what = "weak_focal";
            } else if (i == 5) {
                opt.weak_center = val(k);
                what = "weak_center";
            } else if (i == 6) {
                opt.retry_rms = val(k);
                what = "retry_rms";
            } else if (i < 17) {
                /* USE_GUESS: the whole guess is the start */
                opt.flags = ZCAL_FLAG_USE_GUESS | ZCAL_FLAG_SKEW;
                *gs[i - 7] = val(k);
                what = cam_name[i - 7];
            } else {
                /* FIX_ASPECT | FIX_PRINCIPAL_POINT: fx, fy (their ratio), cx, cy fixed from the guess */
                opt.flags = ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT;
                *gs[i - 17] = val(k);
                what = cam_name[i - 17];
            }
            solve_and_check(&s, &opt, what, k, 1);
        }
    }
    end();
}


/* ==== Using a calibration: pose, points, new camera, map ===================== */

/* The points of a view that get each value: all of them normally; under
 * emulation and valgrind (zt_quick) the first, a middle and the last. */
static unsigned use_points(unsigned *idx)
{
    unsigned n = 0, p;
    for (p = 0; p < ZS_NP; p++) {
        if (!zt_quick() || p == 0u || p == ZS_NP / 2u || p == ZS_NP - 1u) idx[n++] = p;
    }
    return n;
}

static void use_camera(zcal_camera *c)
{
    zcal_real vr = 0;
    zs_camera(c);
    assert_int_equal(zcal_camera_valid_radius(c, &vr, NULL), ZCAL_OK);
    c->valid_radius = vr;
}

static int pose_result_finite(const zcal_pose_result *r)
{
    uint32_t s;
    if (r->count < 1u || r->count > ZCAL_POSE_MAX_SOLUTIONS) return 0;
    for (s = 0; s < r->count; s++) {
        const zcal_pose_solution *p = &r->sol[s];
        if (!all_finite(p->pose.rvec, 3) || !all_finite(p->pose.tvec, 3) || !finite_r(p->rms) ||
            !all_finite(p->cov, 36)) return 0;
    }
    return 1;
}

static const zcal_status doc_pose[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_ARG, ZCAL_ERR_TOO_FEW_POINTS, ZCAL_ERR_NONFINITE, ZCAL_ERR_DUPLICATE_POINTS,
    ZCAL_ERR_COLLINEAR, ZCAL_ERR_EDGE_ON, ZCAL_ERR_BEYOND_VALID_RADIUS, ZCAL_ERR_DEGENERATE_VIEW,
    ZCAL_ERR_BEHIND_CAMERA, ZCAL_ERR_NO_CONVERGENCE, ZCAL_ERR_SINGULAR};

/* Object points of view 2 lifted off the board plane (a 3-D target), and their pixels. */
static void use_object(zcal_point3 *obj, zcal_point2 *im)
{
    zcal_camera cam;
    zcal_pose pose;
    zcal_point2 b[ZS_NP], i2[ZS_NP];
    unsigned p;
    zs_camera(&cam);
    zs_pose(2, &pose);
    zs_view(2, b, i2);
    for (p = 0; p < ZS_NP; p++) {
        zcal_real X[3], uv[2];
        obj[p].x = b[p].x;
        obj[p].y = b[p].y;
        obj[p].z = (zcal_real)(((p * 7u) % 5u) * 8u) - (zcal_real)16;
        X[0] = obj[p].x;
        X[1] = obj[p].y;
        X[2] = obj[p].z;
        assert_int_equal(zcal_camera_project(&cam, &pose, X, uv, NULL), ZCAL_OK);
        im[p].x = uv[0];
        im[p].y = uv[1];
    }
}

/* One pose call (planar or 3-D) with value k at slot `what` (already placed). */
static void pose_call(int three_d, const zcal_camera *cam, const zcal_point2 *b, const zcal_point3 *obj,
                      const zcal_point2 *im, const zcal_pose_options *opt, const char *what, int k)
{
    zcal_pose_result res, res0;
    zcal_status st;
    memset(&res, PAT, sizeof res);
    memcpy(&res0, &res, sizeof res);
    st = three_d ? zcal_pose_points(cam, obj, im, ZS_NP, opt, &res) : zcal_pose_planar(cam, b, im, ZS_NP, opt, &res);
    verdict(three_d ? "zcal_pose_points" : "zcal_pose_planar", what, k, 1, st, doc_pose, NLIST(doc_pose),
            pose_result_finite(&res), memcmp(&res, &res0, sizeof res) == 0);
}

static void test_nonfinite_pose(void **state)
{
    static const char *const opt_name[8] = {"guess r0", "guess r1", "guess r2", "guess t0", "guess t1", "guess t2",
                                            "sigma", "ambiguity_ratio"};
    unsigned idx[ZS_NP], np = use_points(idx);
    int k, i, three_d;
    (void)state;
    begin();
    for (three_d = 0; three_d < 2; three_d++) {
        for (k = 0; k < NVALS; k++) {
            for (i = 0; i < CAM_REALS + 8 + (int)(np * 5u); i++) {
                zcal_camera cam;
                zcal_real *cs[CAM_REALS];
                zcal_point2 b[ZS_NP], im[ZS_NP];
                zcal_point3 obj[ZS_NP];
                zcal_pose_options opt;
                const char *what;
                char buf[16];
                use_camera(&cam);
                camera_slots(&cam, cs);
                zs_view(2, b, im);
                if (three_d) use_object(obj, im);
                zcal_pose_options_default(&opt);
                if (i < CAM_REALS) {
                    *cs[i] = val(k);
                    what = cam_name[i];
                } else if (i < CAM_REALS + 8) {
                    const int q = i - CAM_REALS;
                    if (q < 6) {
                        opt.flags = ZCAL_POSE_USE_GUESS;
                        zs_pose(2, &opt.guess);
                        if (q < 3) opt.guess.rvec[q] = val(k); else opt.guess.tvec[q - 3] = val(k);
                    } else if (q == 6) {
                        opt.sigma = val(k);
                    } else {
                        opt.ambiguity_ratio = val(k);
                    }
                    what = opt_name[q];
                } else {
                    const unsigned q = (unsigned)(i - CAM_REALS - 8), p = idx[q / 5u], c = q % 5u;
                    if (c == 4u && !three_d) continue; /* no Z on a plane */
                    if (c == 0u) { if (three_d) obj[p].x = val(k); else b[p].x = val(k); }
                    else if (c == 1u) { if (three_d) obj[p].y = val(k); else b[p].y = val(k); }
                    else if (c == 2u) im[p].x = val(k);
                    else if (c == 3u) im[p].y = val(k);
                    else obj[p].z = val(k);
                    buf[0] = c < 2u || c == 4u ? 'o' : 'i';
                    buf[1] = (char)('0' + p / 10u);
                    buf[2] = (char)('0' + p % 10u);
                    buf[3] = c == 4u ? 'z' : (c % 2u) ? 'y' : 'x';
                    buf[4] = '\0';
                    what = buf;
                }
                pose_call(three_d, &cam, b, obj, im, &opt, what, k);
            }
        }
    }
    end();
}

/* zcal_undistort_points: a bad camera or new camera fails the call; a bad
 * point is that point's own status (NaN out), the others done. */
static void test_nonfinite_undistort_points(void **state)
{
    static const zcal_status doc_call[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG};
    unsigned idx[ZS_NP], np = use_points(idx);
    int k, i;
    (void)state;
    begin();
    for (k = 0; k < NVALS; k++) {
        for (i = 0; i < 2 * CAM_REALS + (int)(np * 2u); i++) {
            zcal_camera cam, ncam;
            zcal_real *cs[CAM_REALS], *ns[CAM_REALS];
            zcal_point2 b[ZS_NP], im[ZS_NP], out[ZS_NP], out0[ZS_NP];
            zcal_status pst[ZS_NP], st;
            uint32_t refused = 77, bad = 0, p;
            int point = -1;
            const char *what;
            use_camera(&cam);
            memset(&ncam, 0, sizeof ncam);
            ncam.fx = 500;
            ncam.fy = 500;
            ncam.cx = 320;
            ncam.cy = 240;
            camera_slots(&cam, cs);
            camera_slots(&ncam, ns);
            zs_view(1, b, im);
            if (i < CAM_REALS) {
                *cs[i] = val(k);
                what = cam_name[i];
            } else if (i < 2 * CAM_REALS) {
                *ns[i - CAM_REALS] = val(k);
                what = cam_name[i - CAM_REALS];
            } else {
                const unsigned q = (unsigned)(i - 2 * CAM_REALS);
                point = (int)idx[q / 2u];
                if (q % 2u) im[point].y = val(k); else im[point].x = val(k);
                what = q % 2u ? "point y" : "point x";
            }
            memset(out, PAT, sizeof out);
            memcpy(out0, out, sizeof out);
            st = zcal_undistort_points(&cam, im, ZS_NP, &ncam, out, &refused, pst);
            if (st != ZCAL_OK) {
                verdict("zcal_undistort_points", what, k, 1, st, doc_call, NLIST(doc_call), 1,
                        memcmp(out, out0, sizeof out) == 0);
                continue;
            }
            verdict("zcal_undistort_points", what, k, point < 0, st, doc_call, NLIST(doc_call), 1, 1);
            for (p = 0; p < ZS_NP; p++) {
                const int ok = pst[p] == ZCAL_OK;
                bad += !ok;
                if (ok != (finite_r(out[p].x) && finite_r(out[p].y)))
                    VIOLATION("zcal_undistort_points, %s = %s: point %u status %s with output %g %g\n", what,
                              val_name[k], (unsigned)p, zcal_status_str(pst[p]), (double)out[p].x, (double)out[p].y);
                if ((int)p == point && nonfinite_val(k) && ok)
                    VIOLATION("zcal_undistort_points, %s = %s: non-finite point accepted\n", what, val_name[k]);
                if (point >= 0 && (int)p != point && !ok)
                    VIOLATION("zcal_undistort_points, %s = %s: point %u refused (%s)\n", what, val_name[k],
                              (unsigned)p, zcal_status_str(pst[p]));
            }
            if (bad != refused)
                VIOLATION("zcal_undistort_points, %s = %s: %u refused, statuses say %u\n", what, val_name[k],
                          (unsigned)refused, (unsigned)bad);
        }
    }
    end();
}

static void test_nonfinite_new_camera_and_map(void **state)
{
    static const zcal_status doc_new[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG,
                                          ZCAL_ERR_BEYOND_VALID_RADIUS, ZCAL_ERR_DISTORTION_NOT_INVERTIBLE,
                                          ZCAL_ERR_NO_CONVERGENCE, ZCAL_ERR_SINGULAR};
    static const zcal_status doc_init[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG};
    static const zcal_status doc_row[] = {ZCAL_ERR_NULL, ZCAL_ERR_ARG, ZCAL_ERR_CORRUPT};
    static zcal_map_node row[ZCAL_MAP_NODES(ZS_W, 4)], row0[ZCAL_MAP_NODES(ZS_W, 4)];
    int k, i;
    (void)state;
    begin();
    for (k = 0; k < NVALS; k++) {
        for (i = 0; i < 3 * CAM_REALS + 1; i++) {
            zcal_camera cam, ncam, out, out0;
            zcal_real *cs[CAM_REALS], *ns[CAM_REALS], alpha = 0;
            zcal_rect roi, roi0;
            zcal_umap m, m0;
            zcal_status st;
            const char *what;
            use_camera(&cam);
            assert_int_equal(zcal_undistort_new_camera(&cam, ZS_W, ZS_H, 0, 0, 0, &ncam, NULL), ZCAL_OK);
            camera_slots(&cam, cs);
            camera_slots(&ncam, ns);
            if (i == 3 * CAM_REALS) {
                alpha = val(k);
                what = "alpha";
            } else if (i < CAM_REALS) {
                *cs[i] = val(k);
                what = cam_name[i];
            } else if (i < 2 * CAM_REALS) {
                *ns[i - CAM_REALS] = val(k);
                what = cam_name[i - CAM_REALS];
            } else {
                what = cam_name[i - 2 * CAM_REALS]; /* injected into the map after init, below */
            }
            if (i < CAM_REALS || i == 3 * CAM_REALS) {
                memset(&out, PAT, sizeof out);
                memset(&roi, PAT, sizeof roi);
                out0 = out;
                roi0 = roi;
                st = zcal_undistort_new_camera(&cam, ZS_W, ZS_H, alpha, 0, 0, &out, &roi);
                verdict("zcal_undistort_new_camera", what, k, 1, st, doc_new, NLIST(doc_new),
                        finite_r(out.fx) && finite_r(out.fy) && finite_r(out.cx) && finite_r(out.cy),
                        memcmp(&out, &out0, sizeof out) == 0 && memcmp(&roi, &roi0, sizeof roi) == 0);
                if (i == 3 * CAM_REALS) continue;
            }
            memset(&m, PAT, sizeof m);
            m0 = m;
            st = zcal_umap_init(&m, &cam, &ncam, ZS_W, ZS_H, ZS_W, ZS_H, 4);
            if (i < 2 * CAM_REALS) {
                verdict("zcal_umap_init", what, k, 1, st, doc_init, NLIST(doc_init), 1,
                        memcmp(&m, &m0, sizeof m) == 0);
                continue;
            }
            assert_int_equal(st, ZCAL_OK);
            {   /* a map changed from outside: its cameras' reals */
                zcal_real *ms[CAM_REALS];
                const int q = i - 2 * CAM_REALS;
                camera_slots(q % 2 ? &m.new_cam : &m.cam, ms);
                *ms[q] = val(k);
            }
            memset(row, PAT, sizeof row);
            memcpy(row0, row, sizeof row);
            st = zcal_umap_row(&m, 3, row, NULL);
            verdict("zcal_umap_row (map changed after init)", what, k, 1, st, doc_row, NLIST(doc_row), 1,
                    memcmp(row, row0, sizeof row) == 0);
        }
    }
    end();
}

/* ==== Power-safe store ======================================================== */

/* Pointers to the 24 reals of a stored calibration: camera (with its valid
 * radius), standard deviations (with std.valid_radius, which is not stored),
 * rms, sigma. */
#define CALIB_REALS 24
static void calib_slots(zcal_blob_calib *c, zcal_real *p[CALIB_REALS])
{
    camera_slots(&c->camera, p);
    camera_slots(&c->std, p + CAM_REALS);
    p[22] = &c->rms;
    p[23] = &c->sigma;
}

/* zcal_store_save() with each real of the calibration in turn replaced, in
 * both real formats: a NaN or infinity is refused (the blob's rules), before
 * any flash call, and a save that succeeds loads back finite, as written. */
static void test_nonfinite_store(void **state)
{
    static const zcal_status doc_save[] = {ZCAL_ERR_NULL, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE,
                                           ZCAL_ERR_FLASH_GEOMETRY, ZCAL_ERR_WORKSPACE_TOO_SMALL,
                                           ZCAL_ERR_FLASH_IO, ZCAL_ERR_FLASH_VERIFY};
    static unsigned char flash_mem[1024];
    static unsigned char work[ZCAL_STORE_WORK_BYTES(8)];
    static const uint32_t fmts[2] = {ZCAL_BLOB_REAL_F32, ZCAL_BLOB_REAL_F64};
    int k, i, f;
    (void)state;
    begin();
    for (f = 0; f < 2; f++) {
        for (k = 0; k < NVALS; k++) {
            for (i = 0; i < CALIB_REALS; i++) {
                zt_flash sim;
                zcal_flash d;
                zcal_blob_calib c, back;
                zcal_real *slot[CALIB_REALS], *bslot[CALIB_REALS];
                zcal_store_info info, info0;
                zcal_status st;
                int j, fin = 1;
                char what[48];
                zt_flash_init(&sim, flash_mem, 0x08000000u, sizeof flash_mem, 256, 8);
                d = zt_flash_desc(&sim, 0, 512, 512);
                memset(&c, 0, sizeof c);
                tn_camera(&c.camera);
                c.std.fx = c.std.fy = (zcal_real)0.5;
                c.std.cx = c.std.cy = (zcal_real)0.25;
                for (j = 0; j < 5; j++) c.std.dist[j] = (zcal_real)0.001;
                c.rms = (zcal_real)0.2;
                c.sigma = (zcal_real)0.21;
                c.image_width = ZS_W;
                c.image_height = ZS_H;
                c.dist = ZCAL_DIST_K1K2P1P2K3;
                c.init = ZCAL_INIT_ZHANG;
                c.stop = ZCAL_STOP_FTOL;
                calib_slots(&c, slot);
                *slot[i] = val(k);
                snprintf(what, sizeof what, "%s%s (format %u)", i < CAM_REALS ? "camera." : (i < 22 ? "std." : ""),
                         i < 2 * CAM_REALS ? cam_name[i % CAM_REALS] : (i == 22 ? "rms" : "sigma"),
                         (unsigned)fmts[f]);
                memset(&info, PAT, sizeof info);
                info0 = info;
                st = zcal_store_save(&d, &c, fmts[f], work, sizeof work, &info);
                if (st != ZCAL_OK) {
                    verdict("zcal_store_save", what, k, 1, st, doc_save, NLIST(doc_save), 1,
                            memcmp(&info, &info0, sizeof info) == 0);
                    if (sim.reads + sim.programs + sim.erases != 0)
                        VIOLATION("zcal_store_save, %s = %s: refused after %lu flash calls\n", what, val_name[k],
                                  sim.reads + sim.programs + sim.erases);
                    continue;
                }
                /* std.valid_radius (i == 21) is not stored: any value is saved */
                verdict("zcal_store_save", what, k, i != 21, st, doc_save, NLIST(doc_save), 1, 1);
                st = zcal_store_load(&d, work, sizeof work, &back, &info);
                calib_slots(&back, bslot);
                for (j = 0; j < CALIB_REALS; j++) fin = fin && finite_r(*bslot[j]);
                if (st != ZCAL_OK || !fin || info.slot != 0)
                    VIOLATION("zcal_store_save, %s = %s: saved, then load %s, finite %d\n", what, val_name[k],
                              zcal_status_str(st), fin);
            }
        }
    }
    end();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_nonfinite_camera),
        cmocka_unit_test(test_nonfinite_rodrigues),
        cmocka_unit_test(test_nonfinite_homography),
        cmocka_unit_test(test_nonfinite_zhang),
        cmocka_unit_test(test_nonfinite_radial),
        cmocka_unit_test(test_nonfinite_session_points),
        cmocka_unit_test(test_nonfinite_session_pitch),
        cmocka_unit_test(test_nonfinite_session_options),
        cmocka_unit_test(test_nonfinite_pose),
        cmocka_unit_test(test_nonfinite_undistort_points),
        cmocka_unit_test(test_nonfinite_new_camera_and_map),
        cmocka_unit_test(test_nonfinite_store),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
