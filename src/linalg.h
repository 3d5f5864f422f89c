/* linalg.h - private: small dense kernels (streaming Givens QR, one-sided
 * Jacobi SVD, Cholesky, 3x3 helpers). Matrices are row-major; sizes are
 * small (at most ZCAL_LA_MAX) and every iteration is bounded. */
#ifndef ZCAL_LINALG_H
#define ZCAL_LINALG_H

#include "zcal_math.h"

/* Largest order of the streaming QR and of the Jacobi SVD. */
#define ZCAL_LA_MAX 12u

/* Clear an n x n triangular factor (full n*n storage). */
void zcal_qr_reset(zcal_real *R, unsigned n);

/* Fold one row (n values) of a tall least-squares system into the upper
 * triangular factor R by Givens rotations: afterwards R^T R gains
 * row row^T, so R stays the triangular factor of everything added, without
 * ever storing the tall matrix (and without squaring its condition number,
 * which matters in float). */
void zcal_qr_add_row(zcal_real *R, unsigned n, const zcal_real *row);

/* The same factor stored packed: row i of the upper triangle (columns i to
 * n - 1) from ZCAL_TRI_ROW(n, i) on, ZCAL_TRI_REALS(n) reals in all, a little
 * over half of n*n (what the pose's DLT keeps on the stack). The rotations
 * and their order are those of zcal_qr_add_row(), so the factors agree bit
 * for bit. Cleared with zcal_qr_reset_packed(). */
#define ZCAL_TRI_REALS(n) ((n) * ((n) + 1u) / 2u)
#define ZCAL_TRI_ROW(n, i) ((i) * (2u * (n) - (i) + 1u) / 2u)

/* A symmetric matrix kept as its lower triangle packed row by row: entry
 * (r, c), c <= r, at ZCAL_TRI_LOWER(r, c), ZCAL_TRI_REALS(n) reals. */
#define ZCAL_TRI_LOWER(r, c) ((r) * ((r) + 1u) / 2u + (c))
void zcal_qr_reset_packed(zcal_real *R, unsigned n);
void zcal_qr_add_row_packed(zcal_real *R, unsigned n, const zcal_real *row);

/* One-sided (Hestenes) Jacobi SVD of the m x n matrix A (m >= n, n <= ZCAL_LA_MAX).
 * On return the columns of A hold U*diag(sv), V (n x n) the right singular
 * vectors, sv the singular values in decreasing order (columns permuted to
 * match). At most ZCAL_SVD_MAX_SWEEPS sweeps; *sweeps (may be NULL) gets
 * the count. Returns ZCAL_ERR_NO_CONVERGENCE if a sweep still rotated at
 * the bound, ZCAL_ERR_NONFINITE if A holds a non-finite value. */
zcal_status zcal_svd_jacobi(zcal_real *A, unsigned m, unsigned n, zcal_real *V, zcal_real *sv,
                            unsigned *sweeps);

/* Cholesky A = L L^T in place (lower triangle of the n x n block of A with
 * leading dimension ld). A pivot below ZCAL_TOL_PD times the largest
 * diagonal (or not positive) gives ZCAL_ERR_SINGULAR. */
zcal_status zcal_cholesky(zcal_real *A, unsigned n, unsigned ld);


/* Solve the symmetric positive definite system A x = b with Jacobi scaling
 * (D A D) y = D b, x = D y, D = diag(A)^-1/2: the scaled system has a unit
 * diagonal, so the pivot test is relative and parameters of different units
 * (pixels, radians, board units) are treated alike. A is overwritten by the
 * factor of D A D, b by x, d (n values) by D. */
zcal_status zcal_spd_solve_scaled(zcal_real *A, unsigned n, unsigned ld, zcal_real *b,
                                  zcal_real *d);

/* The two halves of zcal_spd_solve_scaled(), for several right-hand sides
 * with one factorisation: factor D A D in place (d gets D), then solve for
 * one b at a time. */
zcal_status zcal_spd_factor_scaled(zcal_real *A, unsigned n, unsigned ld, zcal_real *d);
void zcal_spd_solve_factored(const zcal_real *L, unsigned n, unsigned ld, const zcal_real *d,
                             zcal_real *b);

/* The two halves of zcal_spd_solve_factored, for callers that need the
 * intermediate y: lower b := L^-1 D b, upper b := D L^-T b. Inline, so that
 * a caller with a fixed n (the Schur engine's 6 x 6 blocks) gets them
 * specialised. */
static inline void zcal_spd_solve_lower(const zcal_real *L, unsigned n, unsigned ld,
                                        const zcal_real *d, zcal_real *b)
{
    unsigned i, k;
    for (i = 0; i < n; ++i) {
        b[i] *= d[i];
    }
    for (i = 0; i < n; ++i) { /* L y = D b */
        zcal_real v = b[i];
        for (k = 0; k < i; ++k) {
            v -= L[i * ld + k] * b[k];
        }
        b[i] = v / L[i * ld + i];
    }
}

static inline void zcal_spd_solve_upper(const zcal_real *L, unsigned n, unsigned ld,
                                        const zcal_real *d, zcal_real *b)
{
    unsigned i, k;
    for (i = n; i-- > 0;) { /* L^T x = y */
        zcal_real v = b[i];
        for (k = i + 1; k < n; ++k) {
            v -= L[k * ld + i] * b[k];
        }
        b[i] = v / L[i * ld + i];
    }
    for (i = 0; i < n; ++i) {
        b[i] *= d[i];
    }
}

/* 3x3 helpers. */
void zcal_mat3_mul(const zcal_real A[9], const zcal_real B[9], zcal_real C[9]);
void zcal_mat3_vec(const zcal_real A[9], const zcal_real x[3], zcal_real y[3]);
void zcal_cross3(const zcal_real a[3], const zcal_real b[3], zcal_real c[3]);
zcal_real zcal_dot3(const zcal_real a[3], const zcal_real b[3]);
zcal_real zcal_det3(const zcal_real A[9]);

/* 1 if all n values are finite. */
int zcal_all_finite(const zcal_real *x, unsigned n);

#endif /* ZCAL_LINALG_H */
