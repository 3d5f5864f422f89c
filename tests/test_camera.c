/* test_camera.c - projection, its analytic Jacobians, distortion and undistortion. */
#include "ztest.h"

#include <float.h>
#include <string.h>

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

/* The same round trip with a valid radius set: a point inside round-trips to
 * the same tolerance and gives bit for bit the answers of the unlimited
 * camera; a point outside is refused by distort and project, and its pixel
 * (computed without the limit) by undistort. */
static void test_round_trip_valid_radius(void **state)
{
    zt_rng r;
    unsigned t;
    (void)state;
    zt_seed(&r, 23);
    for (t = 0; t < 300; ++t) {
        zt_camera c;
        zcal_camera zc, un;
        zcal_pose pose;
        zcal_real fold, xy[2], uv[2], uvn[2], back[2], backn[2], X[3];
        double rc, a, rr, lim, vr;
        zt_random_camera(&r, ZT_RADIAL | ZT_TANGENTIAL | ZT_K3 | ZT_SKEW, &c);
        zt_to_zcal(&c, &zc);
        ZT_STATUS(zcal_camera_valid_radius(&zc, &fold, NULL), ZCAL_OK);
        rc = 0.5 * c.width / c.fx;
        lim = fmin((double)fold, rc);
        zc.valid_radius = (zcal_real)(zt_uniform(&r, 0.5, 0.9) * lim);
        vr = (double)zc.valid_radius;
        un = zc;
        un.valid_radius = 0;
        memset(&pose, 0, sizeof pose);
        pose.tvec[2] = 1; /* (X, Y, 0) -> normalised (X, Y) */
        /* inside */
        a = zt_uniform(&r, 0, 6.283185307179586);
        rr = zt_uniform(&r, 0, vr * (1 - 1e-3));
        xy[0] = (zcal_real)(rr * cos(a));
        xy[1] = (zcal_real)(rr * sin(a));
        ZT_STATUS(zcal_camera_distort(&zc, xy, uv), ZCAL_OK);
        ZT_STATUS(zcal_camera_distort(&un, xy, uvn), ZCAL_OK);
        assert_memory_equal(uv, uvn, sizeof uv);
        ZT_STATUS(zcal_camera_undistort(&zc, uv, back), ZCAL_OK);
        ZT_STATUS(zcal_camera_undistort(&un, uv, backn), ZCAL_OK);
        assert_memory_equal(back, backn, sizeof back);
        ZT_NEAR(back[0], xy[0], ZT_TOL_PROJ * 100 * (1 + rc));
        ZT_NEAR(back[1], xy[1], ZT_TOL_PROJ * 100 * (1 + rc));
        X[0] = xy[0];
        X[1] = xy[1];
        X[2] = 0;
        ZT_STATUS(zcal_camera_project(&zc, &pose, X, uv, NULL), ZCAL_OK);
        assert_memory_equal(uv, uvn, sizeof uv);
        /* outside, still where the lens is monotonic (below 0.99 of the fold) */
        rr = vr * zt_uniform(&r, 1 + 1e-3, 1.1);
        xy[0] = (zcal_real)(rr * cos(a));
        xy[1] = (zcal_real)(rr * sin(a));
        X[0] = xy[0];
        X[1] = xy[1];
        ZT_STATUS(zcal_camera_distort(&zc, xy, uv), ZCAL_ERR_BEYOND_VALID_RADIUS);
        ZT_STATUS(zcal_camera_project(&zc, &pose, X, uv, NULL), ZCAL_ERR_BEYOND_VALID_RADIUS);
        ZT_STATUS(zcal_camera_distort(&un, xy, uvn), ZCAL_OK);
        ZT_STATUS(zcal_camera_undistort(&zc, uvn, back), ZCAL_ERR_BEYOND_VALID_RADIUS);
        ZT_STATUS(zcal_camera_undistort(&un, uvn, backn), ZCAL_OK); /* the unlimited camera inverts it */
        ZT_NEAR(backn[0], xy[0], ZT_TOL_PROJ * 100 * (1 + rc));
        ZT_NEAR(backn[1], xy[1], ZT_TOL_PROJ * 100 * (1 + rc));
    }
}

/* g(r) = d(r L(r))/dr = 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6, in double. */
static double bf_slope(const double k[3], double r)
{
    const double r2 = r * r;
    return 1.0 + 3.0 * k[0] * r2 + 5.0 * k[1] * r2 * r2 + 7.0 * k[2] * r2 * r2 * r2;
}

/* zcal_camera_valid_radius against a brute-force scan of g in double on a
 * grid 64 times finer than the library's documented one (steps of
 * ZCAL_VALID_RADIUS_MAX / 1024, then bisection): the expected answer is the
 * start of the first interval where g <= 0 that holds one of the
 * library's grid points (a dip narrower than its step is documented to be
 * missed), ZCAL_VALID_RADIUS_MAX exactly when there is none. The scan also
 * checks, on the fine grid, that r L(r) itself increases wherever g > 0. */
static void test_valid_radius_brute_force(void **state)
{
#define BF_FINE 64u
#define BF_STEPS (1024u * BF_FINE)
    const double M = (double)ZCAL_VALID_RADIUS_MAX, h = M / BF_STEPS;
    const unsigned n = ZT_COUNT(1500u, ZCAL_TEST_QUICK_LENSES);
    unsigned t, folds = 0, none = 0, narrow = 0, ambiguous = 0;
    double worst = 0.0;
    zt_rng rg;
    (void)state;
    zt_seed(&rg, 24);
    for (t = 0; t < n; ++t) {
        zcal_camera zc;
        zcal_real r, rd;
        double k[3], scale, want = M, prev_f = 0.0, S, dg;
        unsigned i, start = 0, dip_end = 0;
        int in_neg = 0, found = 0, skip = 0;
        memset(&zc, 0, sizeof zc);
        zc.fx = zc.fy = 500;
        scale = pow(10.0, zt_uniform(&rg, -3.0, 1.0)); /* folds from near 0 to beyond the bound */
        zc.dist[0] = (zcal_real)(scale * zt_uniform(&rg, -1.0, 0.5));
        zc.dist[1] = (zcal_real)((t % 3u) ? scale * zt_uniform(&rg, -0.3, 0.3) : 0.0);
        zc.dist[4] = (zcal_real)((t % 4u) ? scale * zt_uniform(&rg, -0.05, 0.05) : 0.0);
        zc.dist[2] = (zcal_real)zt_uniform(&rg, -1e-3, 1e-3); /* not used */
        if (t == 0u) {
            /* a dip narrower than the library's step: g(s) = (s - a)(s - b) / (a b),
             * s = r^2, negative only for r in (0.999, 1.003), between its
             * points 0.996 and 1.006: missed by design (zcal.h), so MAX */
            const double sa = 0.999 * 0.999, sb = 1.003 * 1.003;
            zc.dist[0] = (zcal_real)(-(sa + sb) / (sa * sb) / 3.0);
            zc.dist[1] = (zcal_real)(1.0 / (sa * sb) / 5.0);
            zc.dist[4] = 0;
        }
        k[0] = zc.dist[0];
        k[1] = zc.dist[1];
        k[2] = zc.dist[4];
        /* the scan: negative intervals [start h, i h) of g on the fine grid */
        for (i = 1; i <= BF_STEPS && !found; ++i) {
            const double ri = h * i, g = bf_slope(k, ri);
            const double f = ri * (1.0 + ri * ri * (k[0] + ri * ri * (k[1] + ri * ri * k[2])));
            if (g > 0.0) {
                /* (where the rise g h stands clear of the rounding of f) */
                if (!in_neg && g * h > 64.0 * DBL_EPSILON * (fabs(f) + 1.0) && !(f > prev_f)) {
                    fail_msg("lens %u: r L(r) does not increase at r = %g although g = %g", t, ri, g);
                }
                if (in_neg) { /* a dip that closed between two library points */
                    narrow++;
                    dip_end = i;
                }
                in_neg = 0;
            } else if (!in_neg) {
                in_neg = 1;
                start = i;
            }
            prev_f = f;
            if (i % BF_FINE == 0u) { /* one of the library's points */
                /* it evaluates g in zcal_real: skip a lens where the sign at
                 * one of its points is within rounding */
                S = 1.0 + 3.0 * fabs(k[0]) * ri * ri + 5.0 * fabs(k[1]) * pow(ri, 4) + 7.0 * fabs(k[2]) * pow(ri, 6);
                if (fabs(g) < 64.0 * ZCAL_REAL_EPS * S) {
                    skip = 1;
                    break;
                }
                if (in_neg) {
                    /* the library bisects between its previous point and this
                     * one: the answer is ambiguous if a narrow dip lies there too */
                    double lo = h * (start - 1u), hi = h * start;
                    unsigned b;
                    if (dip_end != 0u && dip_end + BF_FINE > i) {
                        skip = 1;
                        break;
                    }
                    for (b = 0; b < 200u; ++b) {
                        const double mid = 0.5 * (lo + hi);
                        if (!(mid > lo && mid < hi)) break;
                        if (bf_slope(k, mid) > 0.0) lo = mid; else hi = mid;
                    }
                    want = lo;
                    found = 1;
                }
            }
        }
        if (t == 0u && (skip || found || narrow != 1u)) {
            fail_msg("the narrow-dip lens: skip %d, found %d, narrow %u", skip, found, narrow);
        }
        if (skip) {
            ambiguous++;
            continue;
        }
        ZT_STATUS(zcal_camera_valid_radius(&zc, &r, &rd), ZCAL_OK);
        if (!found) {
            none++;
            if (r != (zcal_real)ZCAL_VALID_RADIUS_MAX) {
                fail_msg("lens %u (k1 %g k2 %g k3 %g): r = %.17g, brute force finds no fold up to %g", t,
                         k[0], k[1], k[2], (double)r, M);
            }
        } else {
            folds++;
            S = 1.0 + 3.0 * fabs(k[0]) * want * want + 5.0 * fabs(k[1]) * pow(want, 4) +
                7.0 * fabs(k[2]) * pow(want, 6);
            dg = fabs(6.0 * k[0] * want + 20.0 * k[1] * pow(want, 3) + 42.0 * k[2] * pow(want, 5));
            worst = fmax(worst, fabs((double)r - want) / (ZCAL_REAL_EPS * (want + S / dg)));
            if (!(fabs((double)r - want) <= 16.0 * ZCAL_REAL_EPS * (want + S / dg))) {
                fail_msg("lens %u (k1 %.17g k2 %.17g k3 %.17g): r = %.17g, brute force %.17g (tol %.3g)", t,
                         k[0], k[1], k[2], (double)r, want, 16.0 * ZCAL_REAL_EPS * (want + S / dg));
            }
        }
        {
            const double rr = (double)r;
            const double L = 1.0 + rr * rr * (k[0] + rr * rr * (k[1] + rr * rr * k[2]));
            const double La = 1.0 + rr * rr * (fabs(k[0]) + rr * rr * (fabs(k[1]) + rr * rr * fabs(k[2])));
            ZT_NEAR(rd, rr * L, 16.0 * ZCAL_REAL_EPS * rr * La);
        }
    }
    print_message("%s: %u lenses, %u folds (worst error %.2g of the 16 allowed), %u monotonic to %g, "
                  "%u skipped (sign within rounding), %u narrow dips\n", ZT_PREC, n, folds, worst, none, M,
                  ambiguous, narrow);
    assert_true(folds > n / 4u && none > n / 20u);
#undef BF_FINE
#undef BF_STEPS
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
        cmocka_unit_test(test_round_trip_valid_radius),
        cmocka_unit_test(test_valid_radius_brute_force),
        cmocka_unit_test(test_statuses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
