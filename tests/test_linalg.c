/* test_linalg.c - streaming QR (square and packed), one-sided Jacobi SVD, Cholesky, nearest rotation. */
#include "ztest.h"

#include "linalg.h"
#include "rotation.h"

#ifdef ZCAL_REAL_FLOAT
#define TOL_LA 2e-5
#else
#define TOL_LA 1e-12
#endif

static void random_matrix(zt_rng *r, unsigned m, unsigned n, zcal_real *A)
{
    unsigned i;
    for (i = 0; i < m * n; ++i) {
        A[i] = (zcal_real)zt_uniform(r, -1.0, 1.0);
    }
}

/* R^T R equals A^T A when the rows of A are folded in one by one. */
static void test_qr_matches_normal_matrix(void **state)
{
    zcal_real A[40 * 9], R[81];
    zt_rng r;
    unsigned i, j, k;
    (void)state;
    zt_seed(&r, 1);
    random_matrix(&r, 40, 9, A);
    zcal_qr_reset(R, 9);
    for (i = 0; i < 40; ++i) {
        zcal_qr_add_row(R, 9, &A[i * 9]);
    }
    for (i = 0; i < 9; ++i) {
        for (j = 0; j < 9; ++j) {
            double ata = 0.0, rtr = 0.0;
            for (k = 0; k < 40; ++k) {
                ata += (double)A[k * 9 + i] * A[k * 9 + j];
            }
            for (k = 0; k < 9; ++k) {
                rtr += (double)R[k * 9 + i] * R[k * 9 + j];
            }
            ZT_NEAR(rtr, ata, TOL_LA * 40.0);
            if (j < i) {
                assert_true(R[i * 9 + j] == 0); /* strictly upper triangular */
            }
        }
    }
}

/* The packed update keeps the same factor bit for bit, for every order the
 * library uses and rows with exact zeros (the skip), and writes nothing
 * past its ZCAL_TRI_REALS(n) reals. */
static void test_qr_packed_matches_square(void **state)
{
    static const unsigned orders[] = {1, 3, 6, 9, 12};
    zt_rng r;
    unsigned t;
    (void)state;
    zt_seed(&r, 11);
    for (t = 0; t < sizeof orders / sizeof orders[0]; ++t) {
        const unsigned n = orders[t];
        zcal_real A[30 * 12], R[144], P[ZCAL_TRI_REALS(12u) + 1u];
        unsigned i, j;
        random_matrix(&r, 30, n, A);
        for (i = 0; i < 30u * n; i += 5u) {
            A[i] = ZR(0);
        }
        zcal_qr_reset(R, n);
        zcal_qr_reset_packed(P, n);
        P[ZCAL_TRI_REALS(n)] = ZR(12345); /* guard */
        for (i = 0; i < 30; ++i) {
            zcal_qr_add_row(R, n, &A[i * n]);
            zcal_qr_add_row_packed(P, n, &A[i * n]);
        }
        for (i = 0; i < n; ++i) {
            for (j = i; j < n; ++j) {
                assert_memory_equal(&R[i * n + j], &P[ZCAL_TRI_ROW(n, i) + (j - i)],
                                    sizeof(zcal_real));
            }
        }
        assert_true(P[ZCAL_TRI_REALS(n)] == ZR(12345));
    }
}

/* A = U S V^T with orthonormal V, decreasing S, for several shapes. */
static void test_svd_reconstructs(void **state)
{
    static const unsigned shapes[][2] = {{3, 3}, {6, 6}, {9, 9}, {12, 12}, {20, 9}, {7, 3}};
    zt_rng r;
    unsigned t;
    (void)state;
    zt_seed(&r, 2);
    for (t = 0; t < sizeof shapes / sizeof shapes[0]; ++t) {
        const unsigned m = shapes[t][0], n = shapes[t][1];
        zcal_real A[20 * 12], B[20 * 12], V[144], sv[12];
        unsigned i, j, k, sweeps = 0;
        random_matrix(&r, m, n, A);
        for (i = 0; i < m * n; ++i) {
            B[i] = A[i];
        }
        ZT_STATUS(zcal_svd_jacobi(B, m, n, V, sv, &sweeps), ZCAL_OK);
        assert_true(sweeps >= 1 && sweeps <= ZCAL_SVD_MAX_SWEEPS);
        for (i = 0; i + 1 < n; ++i) {
            assert_true(sv[i] >= sv[i + 1]);
        }
        for (i = 0; i < m; ++i) { /* B = U S, so A = B V^T */
            for (j = 0; j < n; ++j) {
                double v = 0.0;
                for (k = 0; k < n; ++k) {
                    v += (double)B[i * n + k] * V[j * n + k];
                }
                ZT_NEAR(v, A[i * n + j], TOL_LA * 10.0);
            }
        }
        for (i = 0; i < n; ++i) { /* V^T V = I */
            for (j = 0; j < n; ++j) {
                double v = 0.0;
                for (k = 0; k < n; ++k) {
                    v += (double)V[k * n + i] * V[k * n + j];
                }
                ZT_NEAR(v, i == j ? 1.0 : 0.0, TOL_LA * 10.0);
            }
        }
    }
}

/* Known singular values, and an exact null vector of a rank-deficient matrix. */
static void test_svd_known_values_and_null_space(void **state)
{
    /* diag(3, 2, 1) rotated on both sides has singular values 3, 2, 1. */
    zcal_real Q[9], Rm[9], D[9] = {3, 0, 0, 0, 2, 0, 0, 0, 1}, T[9], A[9], V[9], sv[3];
    const zcal_real rv1[3] = {(zcal_real)0.3, (zcal_real)-0.2, (zcal_real)0.5};
    const zcal_real rv2[3] = {(zcal_real)-1.1, (zcal_real)0.4, (zcal_real)0.9};
    zcal_real N[4 * 3] = {1, 2, 3, 2, 4, 6, 1, 0, 1, 3, 2, 5}; /* col3 = col1 + col2 */
    zcal_real VN[9], svn[3];
    (void)state;
    ZT_STATUS(zcal_rodrigues_to_matrix(rv1, Q, NULL), ZCAL_OK);
    ZT_STATUS(zcal_rodrigues_to_matrix(rv2, Rm, NULL), ZCAL_OK);
    zcal_mat3_mul(Q, D, T);
    zcal_mat3_mul(T, Rm, A);
    ZT_STATUS(zcal_svd_jacobi(A, 3, 3, V, sv, NULL), ZCAL_OK);
    ZT_NEAR(sv[0], 3.0, TOL_LA * 10);
    ZT_NEAR(sv[1], 2.0, TOL_LA * 10);
    ZT_NEAR(sv[2], 1.0, TOL_LA * 10);
    ZT_STATUS(zcal_svd_jacobi(N, 4, 3, VN, svn, NULL), ZCAL_OK);
    assert_true(svn[2] <= TOL_LA * 10 * svn[0]);
    /* null vector is +-(1, 1, -1)/sqrt(3) */
    ZT_NEAR(fabs((double)VN[0 * 3 + 2]), 1.0 / sqrt(3.0), TOL_LA * 100);
    ZT_NEAR((double)VN[0 * 3 + 2], (double)VN[1 * 3 + 2], TOL_LA * 100);
    ZT_NEAR((double)VN[0 * 3 + 2], -(double)VN[2 * 3 + 2], TOL_LA * 100);
}

/* Rank-deficient inputs converge (a null column must not be rotated forever). */
static void test_svd_rank_deficient_converges(void **state)
{
    zt_rng r;
    unsigned t, rank;
    (void)state;
    zt_seed(&r, 5);
    for (rank = 1; rank < 9; ++rank) {
        for (t = 0; t < 10; ++t) {
            zcal_real L[9 * 9], Rt[9 * 9], A[81], V[81], sv[9];
            unsigned i, j, k, sweeps = 0;
            random_matrix(&r, 9, rank, L);
            random_matrix(&r, rank, 9, Rt);
            for (i = 0; i < 9; ++i) {
                for (j = 0; j < 9; ++j) {
                    double v = 0;
                    for (k = 0; k < rank; ++k) {
                        v += (double)L[i * rank + k] * Rt[k * 9 + j];
                    }
                    A[i * 9 + j] = (zcal_real)v;
                }
            }
            ZT_STATUS(zcal_svd_jacobi(A, 9, 9, V, sv, &sweeps), ZCAL_OK);
            assert_true(sv[rank - 1] > 1e-3 * sv[0]);
            if (rank < 9) {
                assert_true(sv[rank] <= TOL_LA * 100 * sv[0]);
            }
        }
    }
}

static void test_svd_rejects_nonfinite(void **state)
{
    zcal_real A[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9}, V[9], sv[3];
    (void)state;
    A[4] = (zcal_real)NAN;
    ZT_STATUS(zcal_svd_jacobi(A, 3, 3, V, sv, NULL), ZCAL_ERR_NONFINITE);
    A[4] = (zcal_real)INFINITY;
    ZT_STATUS(zcal_svd_jacobi(A, 3, 3, V, sv, NULL), ZCAL_ERR_NONFINITE);
}

static void test_cholesky_solves_and_detects_singular(void **state)
{
    zcal_real A[16], L[16], b[4], x[4], d[4];
    zcal_real S[9] = {1, 2, 3, 2, 4, 6, 3, 6, 9}; /* rank 1 */
    zt_rng r;
    unsigned i, j, k;
    (void)state;
    zt_seed(&r, 3);
    for (i = 0; i < 4; ++i) { /* SPD: M M^T + I, with very different scales */
        for (j = 0; j < 4; ++j) {
            A[i * 4 + j] = (zcal_real)0;
        }
    }
    {
        zcal_real M[16];
        const double sc[4] = {1.0, 1e2, 1e-2, 1e3};
        random_matrix(&r, 4, 4, M);
        for (i = 0; i < 4; ++i) {
            for (j = 0; j < 4; ++j) {
                double v = (i == j) ? 1.0 : 0.0;
                for (k = 0; k < 4; ++k) {
                    v += (double)M[i * 4 + k] * M[j * 4 + k];
                }
                A[i * 4 + j] = (zcal_real)(v * sc[i] * sc[j]);
            }
        }
    }
    for (i = 0; i < 4; ++i) {
        x[i] = (zcal_real)zt_uniform(&r, -1, 1);
    }
    for (i = 0; i < 4; ++i) {
        double v = 0;
        for (j = 0; j < 4; ++j) {
            v += (double)A[i * 4 + j] * x[j];
        }
        b[i] = (zcal_real)v;
    }
    for (i = 0; i < 16; ++i) {
        L[i] = A[i];
    }
    ZT_STATUS(zcal_spd_solve_scaled(L, 4, 4, b, d), ZCAL_OK);
    for (i = 0; i < 4; ++i) {
        ZT_NEAR(b[i], x[i], TOL_LA * 1e4 * (fabs((double)x[i]) + 1.0));
    }
    ZT_STATUS(zcal_cholesky(S, 3, 3), ZCAL_ERR_SINGULAR);
}

static void test_nearest_rotation(void **state)
{
    const zcal_real rv[3] = {(zcal_real)0.4, (zcal_real)-0.7, (zcal_real)1.2};
    zcal_real R[9], Q[9], Rn[9], rank1[9] = {1, 0, 0, 2, 0, 0, 3, 0, 0};
    unsigned i;
    zt_rng r;
    (void)state;
    zt_seed(&r, 4);
    ZT_STATUS(zcal_rodrigues_to_matrix(rv, R, NULL), ZCAL_OK);
    for (i = 0; i < 9; ++i) { /* scaled and perturbed */
        Q[i] = (zcal_real)(1.7 * R[i] + zt_uniform(&r, -1e-3, 1e-3));
    }
    ZT_STATUS(zcal_nearest_rotation(Q, Rn), ZCAL_OK);
    ZT_NEAR(zcal_det3(Rn), 1.0, TOL_LA * 10);
    for (i = 0; i < 9; ++i) {
        ZT_NEAR(Rn[i], R[i], 2e-3);
    }
    for (i = 0; i < 9; ++i) { /* a reflection is turned into the nearest rotation */
        Q[i] = R[i];
    }
    Q[2] = -Q[2];
    Q[5] = -Q[5];
    Q[8] = -Q[8];
    ZT_STATUS(zcal_nearest_rotation(Q, Rn), ZCAL_OK);
    assert_true(zcal_det3(Rn) > 0);
    ZT_STATUS(zcal_nearest_rotation(rank1, Rn), ZCAL_ERR_DEGENERATE_VIEW);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_qr_matches_normal_matrix),
        cmocka_unit_test(test_qr_packed_matches_square),
        cmocka_unit_test(test_svd_reconstructs),
        cmocka_unit_test(test_svd_known_values_and_null_space),
        cmocka_unit_test(test_svd_rank_deficient_converges),
        cmocka_unit_test(test_svd_rejects_nonfinite),
        cmocka_unit_test(test_cholesky_solves_and_detects_singular),
        cmocka_unit_test(test_nearest_rotation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
