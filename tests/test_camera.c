/* test_camera.c - projection, its analytic Jacobians, distortion and undistortion. */
#include "ztest.h"

/* Reference projection of a general 3-D point, double. */
static void ref_project(const zt_camera *c, const double rv[3], const double tv[3],
                        const double X[3], double uv[2])
{
    double R[9], Xc[3], x, y, r2, L, xd, yd;
    unsigned i;
    zt_rodrigues(rv, R);
    for (i = 0; i < 3; ++i) {
        Xc[i] = R[i * 3] * X[0] + R[i * 3 + 1] * X[1] + R[i * 3 + 2] * X[2] + tv[i];
    }
    x = Xc[0] / Xc[2];
    y = Xc[1] / Xc[2];
    r2 = x * x + y * y;
    L = 1 + c->dist[0] * r2 + c->dist[1] * r2 * r2 + c->dist[4] * r2 * r2 * r2;
    xd = x * L + 2 * c->dist[2] * x * y + c->dist[3] * (r2 + 2 * x * x);
    yd = y * L + c->dist[2] * (r2 + 2 * y * y) + 2 * c->dist[3] * x * y;
    uv[0] = c->fx * xd + c->skew * yd + c->cx;
    uv[1] = c->fy * yd + c->cy;
}

static void setup(zt_rng *r, zt_camera *c, double rv[3], double tv[3], double X[3])
{
    zt_random_camera(r, ZT_RADIAL | ZT_TANGENTIAL | ZT_K3 | ZT_SKEW, c);
    rv[0] = zt_uniform(r, -0.6, 0.6);
    rv[1] = zt_uniform(r, -0.6, 0.6);
    rv[2] = zt_uniform(r, -3.0, 3.0);
    tv[0] = zt_uniform(r, -2, 2);
    tv[1] = zt_uniform(r, -2, 2);
    tv[2] = zt_uniform(r, 8, 20);
    X[0] = zt_uniform(r, -2, 2);
    X[1] = zt_uniform(r, -2, 2);
    X[2] = zt_uniform(r, -1, 1);
}

static void to_pose(const double rv[3], const double tv[3], zcal_pose *p)
{
    unsigned i;
    for (i = 0; i < 3; ++i) {
        p->rvec[i] = (zcal_real)rv[i];
        p->tvec[i] = (zcal_real)tv[i];
    }
}

static void test_project_matches_reference(void **state)
{
    zt_rng r;
    unsigned t;
    (void)state;
    zt_seed(&r, 20);
    for (t = 0; t < 500; ++t) {
        zt_camera c;
        zcal_camera zc;
        zcal_pose p;
        double rv[3], tv[3], X[3], ref[2];
        zcal_real Xr[3], uv[2];
        unsigned i;
        setup(&r, &c, rv, tv, X);
        for (i = 0; i < 3; ++i) { /* compare on the values zcal actually sees */
            rv[i] = (double)(zcal_real)rv[i];
            tv[i] = (double)(zcal_real)tv[i];
            X[i] = (double)(zcal_real)X[i];
            Xr[i] = (zcal_real)X[i];
        }
        zt_to_zcal(&c, &zc);
        c.fx = zc.fx; c.fy = zc.fy; c.cx = zc.cx; c.cy = zc.cy; c.skew = zc.skew;
        for (i = 0; i < 5; ++i) {
            c.dist[i] = zc.dist[i];
        }
        to_pose(rv, tv, &p);
        ref_project(&c, rv, tv, X, ref);
        ZT_STATUS(zcal_camera_project(&zc, &p, Xr, uv, NULL), ZCAL_OK);
        ZT_NEAR(uv[0], ref[0], ZT_TOL_PROJ * 10 * (1 + fabs(ref[0])));
        ZT_NEAR(uv[1], ref[1], ZT_TOL_PROJ * 10 * (1 + fabs(ref[1])));
    }
}

/* Every column of every Jacobian against a central difference of the
 * double reference. Entries are compared relative to the largest entry of
 * their row block, which is how they enter the normal equations. */
static void test_jacobians(void **state)
{
    zt_rng r;
    unsigned t;
    (void)state;
    zt_seed(&r, 21);
    for (t = 0; t < 200; ++t) {
        zt_camera c;
        zcal_camera zc;
        zcal_pose p;
        zcal_proj_jacobian J;
        double rv[3], tv[3], X[3];
        zcal_real Xr[3], uv[2];
        unsigned i, k, row;
        setup(&r, &c, rv, tv, X);
        zt_to_zcal(&c, &zc);
        to_pose(rv, tv, &p);
        for (i = 0; i < 3; ++i) {
            Xr[i] = (zcal_real)X[i];
        }
        ZT_STATUS(zcal_camera_project(&zc, &p, Xr, uv, &J), ZCAL_OK);
        for (k = 0; k < 10 + 6 + 3; ++k) {
            double fd[2], scale[2] = {0, 0};
            const double h = (k < 5) ? 1e-4 * c.fx : 1e-6;
            zt_camera cp = c, cm = c;
            double rvp[3], rvm[3], tvp[3], tvm[3], Xp[3], Xm[3], up[2], um[2];
            for (i = 0; i < 3; ++i) {
                rvp[i] = rvm[i] = rv[i];
                tvp[i] = tvm[i] = tv[i];
                Xp[i] = Xm[i] = X[i];
            }
            if (k < 10) {
                double *pp[10] = {&cp.fx, &cp.fy, &cp.cx, &cp.cy, &cp.skew, &cp.dist[0],
                                  &cp.dist[1], &cp.dist[2], &cp.dist[3], &cp.dist[4]};
                double *pm[10] = {&cm.fx, &cm.fy, &cm.cx, &cm.cy, &cm.skew, &cm.dist[0],
                                  &cm.dist[1], &cm.dist[2], &cm.dist[3], &cm.dist[4]};
                *pp[k] += h;
                *pm[k] -= h;
            } else if (k < 13) {
                rvp[k - 10] += h;
                rvm[k - 10] -= h;
            } else if (k < 16) {
                tvp[k - 13] += h;
                tvm[k - 13] -= h;
            } else {
                Xp[k - 16] += h;
                Xm[k - 16] -= h;
            }
            ref_project(&cp, rvp, tvp, Xp, up);
            ref_project(&cm, rvm, tvm, Xm, um);
            for (row = 0; row < 2; ++row) {
                double an;
                fd[row] = (up[row] - um[row]) / (2 * h);
                for (i = 0; i < 10; ++i) {
                    scale[row] = fmax(scale[row], fabs((double)J.d_intr[row][i]) * (i < 5 ? c.fx : 1.0));
                }
                if (k < 10) {
                    an = J.d_intr[row][k];
                    ZT_NEAR(an * (k < 5 ? c.fx : 1.0), fd[row] * (k < 5 ? c.fx : 1.0), ZT_TOL_JAC * scale[row]);
                } else if (k < 16) {
                    double ps = 0;
                    for (i = 0; i < 6; ++i) {
                        ps = fmax(ps, fabs((double)J.d_pose[row][i]));
                    }
                    an = J.d_pose[row][k - 10];
                    ZT_NEAR(an, fd[row], ZT_TOL_JAC * ps);
                } else {
                    double ps = 0;
                    for (i = 0; i < 3; ++i) {
                        ps = fmax(ps, fabs((double)J.d_point[row][i]));
                    }
                    an = J.d_point[row][k - 16];
                    ZT_NEAR(an, fd[row], ZT_TOL_JAC * ps);
                }
            }
        }
    }
}

static void test_distort_undistort_round_trip(void **state)
{
    zt_rng r;
    unsigned t;
    (void)state;
    zt_seed(&r, 22);
    for (t = 0; t < 300; ++t) {
        zt_camera c;
        zcal_camera zc;
        zcal_real xy[2], uv[2], back[2];
        double rc, a, rr;
        zt_random_camera(&r, ZT_RADIAL | ZT_TANGENTIAL | ZT_K3 | ZT_SKEW, &c);
        zt_to_zcal(&c, &zc);
        /* a point inside the image's field (the generator keeps the map monotonic there) */
        rc = 0.5 * c.width / c.fx;
        a = zt_uniform(&r, 0, 6.283185307179586);
        rr = zt_uniform(&r, 0, rc);
        xy[0] = (zcal_real)(rr * cos(a));
        xy[1] = (zcal_real)(rr * sin(a) * 0.75);
        ZT_STATUS(zcal_camera_distort(&zc, xy, uv), ZCAL_OK);
        ZT_STATUS(zcal_camera_undistort(&zc, uv, back), ZCAL_OK);
        ZT_NEAR(back[0], xy[0], ZT_TOL_PROJ * 100 * (1 + rc));
        ZT_NEAR(back[1], xy[1], ZT_TOL_PROJ * 100 * (1 + rc));
    }
}

static void test_statuses(void **state)
{
    zcal_camera c = {500, 500, 320, 240, 0, {0, 0, 0, 0, 0}, 0};
    zcal_pose p = {{0, 0, 0}, {0, 0, 10}};
    zcal_real X[3] = {0, 0, 0}, uv[2], xy[2] = {0, 0};
    (void)state;
    ZT_STATUS(zcal_camera_project(NULL, &p, X, uv, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_camera_project(&c, NULL, X, uv, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_camera_project(&c, &p, NULL, uv, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_camera_project(&c, &p, X, NULL, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_camera_project(&c, &p, X, uv, NULL), ZCAL_OK);
    ZT_NEAR(uv[0], 320, 1e-4);
    X[2] = -10; /* on the camera plane */
    ZT_STATUS(zcal_camera_project(&c, &p, X, uv, NULL), ZCAL_ERR_BEHIND_CAMERA);
    X[2] = -20;
    ZT_STATUS(zcal_camera_project(&c, &p, X, uv, NULL), ZCAL_ERR_BEHIND_CAMERA);
    X[2] = (zcal_real)NAN;
    ZT_STATUS(zcal_camera_project(&c, &p, X, uv, NULL), ZCAL_ERR_NONFINITE);
    X[2] = 0;
    c.dist[4] = (zcal_real)INFINITY;
    ZT_STATUS(zcal_camera_project(&c, &p, X, uv, NULL), ZCAL_ERR_NONFINITE);
    ZT_STATUS(zcal_camera_undistort(&c, uv, xy), ZCAL_ERR_NONFINITE);
    c.dist[4] = 0;
    c.fx = 0;
    ZT_STATUS(zcal_camera_undistort(&c, uv, xy), ZCAL_ERR_ARG);
    c.fx = 500;
    /* a lens that folds: k1 = -1 at r = 1 has d(r L)/dr = 1 - 3 < 0 and no inverse nearby */
    c.dist[0] = -1;
    uv[0] = 320 + 500 * 0.5f; /* r_d = 0.5 > max of r (1 - r^2), which is 0.385 */
    uv[1] = 240;
    assert_int_not_equal(zcal_camera_undistort(&c, uv, xy), ZCAL_OK);
    ZT_STATUS(zcal_camera_undistort(NULL, uv, xy), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_camera_distort(&c, NULL, uv), ZCAL_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_project_matches_reference),
        cmocka_unit_test(test_jacobians),
        cmocka_unit_test(test_distort_undistort_round_trip),
        cmocka_unit_test(test_statuses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
