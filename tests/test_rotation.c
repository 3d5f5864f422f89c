/* test_rotation.c - Rodrigues vector <-> matrix, and both Jacobians. */
#include "ztest.h"

static void reference_check(const double rv[3])
{
    zcal_real r[3], R[9], back[3];
    double Rref[9];
    unsigned i;
    for (i = 0; i < 3; ++i) {
        r[i] = (zcal_real)rv[i];
    }
    zt_rodrigues(rv, Rref);
    ZT_STATUS(zcal_rodrigues_to_matrix(r, R, NULL), ZCAL_OK);
    for (i = 0; i < 9; ++i) {
        ZT_NEAR(R[i], Rref[i], ZT_TOL_ROT * 10);
    }
    ZT_STATUS(zcal_rodrigues_from_matrix(R, back, NULL), ZCAL_OK);
    for (i = 0; i < 3; ++i) {
        ZT_NEAR(back[i], rv[i], ZT_TOL_ROT * 1e3 * (1.0 + fabs(rv[i])));
    }
}

/* Against an independent axis-angle formula, over the whole range of angles
 * (tiny, the Taylor switch, moderate, close to pi). */
static void test_matches_reference_and_round_trips(void **state)
{
    static const double angles[] = {0.0, 1e-9, 1e-5, 0.05, 0.0999, 0.1001, 0.49, 0.51,
                                    1.0, 2.0, 3.0, 3.14};
    zt_rng r;
    unsigned a, t;
    (void)state;
    zt_seed(&r, 10);
    for (a = 0; a < sizeof angles / sizeof angles[0]; ++a) {
        for (t = 0; t < 20; ++t) {
            double ax[3] = {zt_normal(&r), zt_normal(&r), zt_normal(&r)}, n, rv[3];
            unsigned i;
            n = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
            for (i = 0; i < 3; ++i) {
                rv[i] = ax[i] / n * angles[a];
            }
            reference_check(rv);
        }
    }
}

static void test_exact_quarter_turns(void **state)
{
    const zcal_real rz[3] = {0, 0, (zcal_real)1.5707963267948966};
    zcal_real R[9];
    (void)state;
    ZT_STATUS(zcal_rodrigues_to_matrix(rz, R, NULL), ZCAL_OK);
    /* Rz(90): x -> y */
    ZT_NEAR(R[0], 0, ZT_TOL_ROT * 10);
    ZT_NEAR(R[1], -1, ZT_TOL_ROT * 10);
    ZT_NEAR(R[3], 1, ZT_TOL_ROT * 10);
    ZT_NEAR(R[8], 1, ZT_TOL_ROT * 10);
}

/* dR/drvec against central differences. */
static void test_jacobian_to_matrix(void **state)
{
    static const double angles[] = {1e-6, 0.05, 0.3, 1.0, 2.5};
    zt_rng r;
    unsigned a, i, k;
    (void)state;
    zt_seed(&r, 11);
    for (a = 0; a < sizeof angles / sizeof angles[0]; ++a) {
        zcal_real rv[3], R[9], dR[27];
        double ax[3] = {zt_normal(&r), zt_normal(&r), zt_normal(&r)};
        const double n = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
        for (i = 0; i < 3; ++i) {
            rv[i] = (zcal_real)(ax[i] / n * angles[a]);
        }
        ZT_STATUS(zcal_rodrigues_to_matrix(rv, R, dR), ZCAL_OK);
        for (k = 0; k < 3; ++k) {
            double rp[3], rm[3], Rp[9], Rm[9];
            const double h = 1e-6;
            for (i = 0; i < 3; ++i) {
                rp[i] = rm[i] = (double)rv[i];
            }
            rp[k] += h;
            rm[k] -= h;
            zt_rodrigues(rp, Rp);
            zt_rodrigues(rm, Rm);
            for (i = 0; i < 9; ++i) {
                ZT_NEAR(dR[i * 3 + k], (Rp[i] - Rm[i]) / (2 * h), ZT_TOL_JAC);
            }
        }
    }
}

/* drvec/dR composed with dR/drvec is the identity (the two Jacobians are
 * inverse along the rotation manifold). */
static void test_jacobian_from_matrix_inverts(void **state)
{
    static const double angles[] = {1e-7, 0.005, 0.05, 0.3, 1.0, 2.0, 3.0};
    zt_rng r;
    unsigned a, i, j, k;
    (void)state;
    zt_seed(&r, 12);
    for (a = 0; a < sizeof angles / sizeof angles[0]; ++a) {
        zcal_real rv[3], R[9], dR[27], back[3], drdR[27];
        double ax[3] = {zt_normal(&r), zt_normal(&r), zt_normal(&r)};
        const double n = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
        for (i = 0; i < 3; ++i) {
            rv[i] = (zcal_real)(ax[i] / n * angles[a]);
        }
        ZT_STATUS(zcal_rodrigues_to_matrix(rv, R, dR), ZCAL_OK);
        ZT_STATUS(zcal_rodrigues_from_matrix(R, back, drdR), ZCAL_OK);
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                double v = 0.0;
                for (k = 0; k < 9; ++k) {
                    v += (double)drdR[i * 9 + k] * dR[k * 3 + j];
                }
                ZT_NEAR(v, i == j ? 1.0 : 0.0, ZT_TOL_ROT * 1e3);
            }
        }
    }
}

static void test_statuses(void **state)
{
    zcal_real rv[3] = {0, 0, 0}, R[9], out[3], drdR[27];
    zcal_real notrot[9] = {1, 0, 0, 0, 2, 0, 0, 0, 1};
    zcal_real reflect[9] = {1, 0, 0, 0, 1, 0, 0, 0, -1};
    zcal_real pi_rot[9] = {1, 0, 0, 0, -1, 0, 0, 0, -1}; /* 180 degrees about x */
    (void)state;
    ZT_STATUS(zcal_rodrigues_to_matrix(NULL, R, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_rodrigues_to_matrix(rv, NULL, NULL), ZCAL_ERR_NULL);
    rv[1] = (zcal_real)NAN;
    ZT_STATUS(zcal_rodrigues_to_matrix(rv, R, NULL), ZCAL_ERR_NONFINITE);
    rv[1] = (zcal_real)1e30; /* theta^2 overflows in float, finite but meaningless in double */
#ifdef ZCAL_REAL_FLOAT
    ZT_STATUS(zcal_rodrigues_to_matrix(rv, R, NULL), ZCAL_ERR_NONFINITE);
#endif
    ZT_STATUS(zcal_rodrigues_from_matrix(NULL, out, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_rodrigues_from_matrix(notrot, out, NULL), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_rodrigues_from_matrix(reflect, out, NULL), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_rodrigues_from_matrix(pi_rot, out, NULL), ZCAL_OK);
    ZT_NEAR(fabs((double)out[0]), 3.141592653589793, ZT_TOL_ROT * 1e3);
    ZT_NEAR(out[1], 0, ZT_TOL_ROT * 1e3);
    ZT_STATUS(zcal_rodrigues_from_matrix(pi_rot, out, drdR), ZCAL_ERR_SINGULAR);
    notrot[4] = (zcal_real)INFINITY;
    ZT_STATUS(zcal_rodrigues_from_matrix(notrot, out, NULL), ZCAL_ERR_NONFINITE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matches_reference_and_round_trips),
        cmocka_unit_test(test_exact_quarter_turns),
        cmocka_unit_test(test_jacobian_to_matrix),
        cmocka_unit_test(test_jacobian_from_matrix_inverts),
        cmocka_unit_test(test_statuses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
