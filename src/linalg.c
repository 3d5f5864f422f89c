/* linalg.c - small dense kernels: streaming Givens QR, one-sided Jacobi
 * SVD, Jacobi-scaled Cholesky, 3x3 helpers (sizes at most ZCAL_LA_MAX).
 *
 * QR: each new row w is folded into the triangular R by Givens rotations,
 * [c s; -s c] applied to (R_i., w) zeroing w_i, so R^T R + w w^T is kept
 * factored without the tall matrix (nor A^T A, whose condition is squared).
 * SVD (Hestenes' one-sided Jacobi): plane rotations of column pairs until
 * the columns are orthogonal; then A V = U S, the column norms are S.
 * SPD solves: with D = diag(A)^-1/2, D A D = L L^T has a unit diagonal, so
 * one relative pivot test serves parameters of any units; x = D L^-T L^-1 D b.
 */
#include "linalg.h"

void zcal_qr_reset(zcal_real *R, unsigned n)
{
    unsigned i;
    for (i = 0; i < n * n; ++i) {
        R[i] = ZR(0);
    }
}

/* Givens rotation that zeroes b against a: returns r = hypot(a, b), c, s
 * with c a + s b = r and -s a + c b = 0. Scaled so that neither square can
 * overflow or underflow. Folded into both QR updates (a call per rotation
 * costs the pose's DLT 4% more instructions on a Cortex-M4F). */
static ZCAL_ALWAYS_INLINE zcal_real givens(zcal_real a, zcal_real b, zcal_real *c, zcal_real *s)
{
    const zcal_real m = zmax(zfabs(a), zfabs(b));
    zcal_real an, bn, r;
    if (!(m > ZR(0))) {
        *c = ZR(1);
        *s = ZR(0);
        return ZR(0);
    }
    an = a / m;
    bn = b / m;
    r = zsqrt(an * an + bn * bn);
    *c = an / r;
    *s = bn / r;
    return r * m;
}

void zcal_qr_add_row(zcal_real *R, unsigned n, const zcal_real *row)
{
    zcal_real w[ZCAL_LA_MAX];
    unsigned i, j;
    ZCAL_ASSERT(n <= ZCAL_LA_MAX);
    for (i = 0; i < n; ++i) {
        w[i] = row[i];
    }
    for (i = 0; i < n; ++i) {
        zcal_real c, s;
        if (w[i] == ZR(0)) { /* nothing to eliminate (exact zero: a skip, not a rank decision) */
            continue;
        }
        R[i * n + i] = givens(R[i * n + i], w[i], &c, &s);
        for (j = i + 1; j < n; ++j) {
            const zcal_real t = R[i * n + j];
            R[i * n + j] = c * t + s * w[j];
            w[j] = c * w[j] - s * t;
        }
    }
}

void zcal_qr_reset_packed(zcal_real *R, unsigned n)
{
    unsigned i;
    for (i = 0; i < ZCAL_TRI_REALS(n); ++i) {
        R[i] = ZR(0);
    }
}

void zcal_qr_add_row_packed(zcal_real *R, unsigned n, const zcal_real *row)
{
    zcal_real w[ZCAL_LA_MAX];
    zcal_real *next = R; /* R(i, i) of the row i to come: R + ZCAL_TRI_ROW(n, i) */
    unsigned i, j;
    ZCAL_ASSERT(n <= ZCAL_LA_MAX);
    for (i = 0; i < n; ++i) {
        w[i] = row[i];
    }
    for (i = 0; i < n; ++i) {
        zcal_real *const Ri = next - i; /* Ri[j] = R(i, j), j >= i */
        zcal_real c, s;
        next += n - i;
        if (w[i] == ZR(0)) { /* nothing to eliminate (exact zero: a skip, not a rank decision) */
            continue;
        }
        Ri[i] = givens(Ri[i], w[i], &c, &s);
        for (j = i + 1; j < n; ++j) {
            const zcal_real t = Ri[j];
            Ri[j] = c * t + s * w[j];
            w[j] = c * w[j] - s * t;
        }
    }
}

int zcal_all_finite(const zcal_real *x, unsigned n)
{
    unsigned i;
    for (i = 0; i < n; ++i) {
        if (!zfinite(x[i])) {
            return 0;
        }
    }
    return 1;
}

/* Rotate columns i and j of the m x n matrix M by (c, s). */
static void rotate_cols(zcal_real *M, unsigned m, unsigned n, unsigned i, unsigned j, zcal_real c,
                        zcal_real s)
{
    unsigned k;
    for (k = 0; k < m; ++k) {
        const zcal_real a = M[k * n + i];
        const zcal_real b = M[k * n + j];
        M[k * n + i] = c * a - s * b;
        M[k * n + j] = s * a + c * b;
    }
}

/* Swap columns i and j of the m x n matrix M. */
static void swap_cols(zcal_real *M, unsigned m, unsigned n, unsigned i, unsigned j)
{
    unsigned k;
    for (k = 0; k < m; ++k) {
        const zcal_real t = M[k * n + i];
        M[k * n + i] = M[k * n + j];
        M[k * n + j] = t;
    }
}

/* The Jacobi rotation (c, s) that makes columns i and j of the m x n matrix
 * A orthogonal; 0 (no rotation) when they already are to the tolerance tol,
 * or when either column is below tiny. */
static int jacobi_pair(const zcal_real *A, unsigned m, unsigned n, unsigned i, unsigned j,
                       zcal_real tol, zcal_real tiny, zcal_real *c, zcal_real *s)
{
    zcal_real alpha = ZR(0), beta = ZR(0), gamma = ZR(0), zeta, t;
    unsigned k;
    for (k = 0; k < m; ++k) {
        const zcal_real a = A[k * n + i];
        const zcal_real b = A[k * n + j];
        alpha += a * a;
        beta += b * b;
        gamma += a * b;
    }
    if (!(zfabs(gamma) > tol * zsqrt(alpha) * zsqrt(beta)) || !(alpha > tiny) ||
        !(beta > tiny)) {
        return 0;
    }
    zeta = (beta - alpha) / (ZR(2) * gamma);
    if (zfabs(zeta) > ZR(1) / ZCAL_REAL_EPS) {
        t = ZR(0.5) / zeta; /* 1 + zeta^2 would overflow; t ~ 1/(2 zeta) */
    } else {
        t = ZR(1) / (zfabs(zeta) + zsqrt(ZR(1) + zeta * zeta));
        if (zeta < ZR(0)) {
            t = -t;
        }
    }
    *c = ZR(1) / zsqrt(ZR(1) + t * t);
    *s = *c * t;
    return 1;
}

/* One Jacobi sweep over all column pairs (i < j, row by row), rotating A
 * and V alike; returns 1 if any pair was rotated. */
static int jacobi_sweep(zcal_real *A, unsigned m, unsigned n, zcal_real *V, zcal_real tol,
                        zcal_real tiny)
{
    unsigned i, j;
    int rotated = 0;
    for (i = 0; i + 1 < n; ++i) {
        for (j = i + 1; j < n; ++j) {
            zcal_real c, s;
            if (!jacobi_pair(A, m, n, i, j, tol, tiny, &c, &s)) {
                continue;
            }
            rotated = 1;
            rotate_cols(A, m, n, i, j, c, s);
            rotate_cols(V, n, n, i, j, c, s);
        }
    }
    return rotated;
}

/* sv = the column norms of the m x n matrix A, then all three sorted so that
 * sv decreases (selection sort, n is small; columns of A and V swapped to
 * match). */
static void sorted_singular_values(zcal_real *A, unsigned m, unsigned n, zcal_real *V,
                                   zcal_real *sv)
{
    unsigned i, j, k;
    for (i = 0; i < n; ++i) {
        zcal_real ss = ZR(0);
        for (k = 0; k < m; ++k) {
            ss += A[k * n + i] * A[k * n + i];
        }
        sv[i] = zsqrt(ss);
    }
    for (i = 0; i + 1 < n; ++i) {
        unsigned best = i;
        for (j = i + 1; j < n; ++j) {
            if (sv[j] > sv[best]) {
                best = j;
            }
        }
        if (best != i) {
            const zcal_real t = sv[i];
            sv[i] = sv[best];
            sv[best] = t;
            swap_cols(A, m, n, i, best);
            swap_cols(V, n, n, i, best);
        }
    }
}

/* One-sided Jacobi: rotate pairs of columns of A until all are mutually
 * orthogonal (to working precision); then A = U S and the accumulated
 * rotations are V. Each rotation zeroes the inner product gamma of columns
 * i, j: with alpha = |a_i|^2, beta = |a_j|^2, zeta = (beta - alpha) / (2 gamma),
 * t = sign(zeta) / (|zeta| + sqrt(1 + zeta^2)) is the smaller root of
 * t^2 + 2 zeta t - 1 = 0, c = 1 / sqrt(1 + t^2), s = c t. */
zcal_status zcal_svd_jacobi(zcal_real *A, unsigned m, unsigned n, zcal_real *V, zcal_real *sv,
                            unsigned *sweeps)
{
    const zcal_real tol = ZCAL_REAL_EPS * (zcal_real)m;
    zcal_real fro2 = ZR(0), tiny;
    unsigned i, sweep;
    int rotated = 1;

    ZCAL_ASSERT(n <= ZCAL_LA_MAX && m >= n);
    if (!zcal_all_finite(A, m * n)) {
        return ZCAL_ERR_NONFINITE;
    }
    for (i = 0; i < m * n; ++i) {
        fro2 += A[i] * A[i];
    }
    /* A column this small is zero to working precision: rotating it against
     * another only stirs rounding noise and would never settle. */
    tiny = zsq(ZCAL_REAL_EPS) * fro2;
    for (i = 0; i < n * n; ++i) {
        V[i] = ZR(0);
    }
    for (i = 0; i < n; ++i) {
        V[i * n + i] = ZR(1);
    }
    for (sweep = 0; sweep < (unsigned)ZCAL_SVD_MAX_SWEEPS && rotated; ++sweep) {
        rotated = jacobi_sweep(A, m, n, V, tol, tiny);
    }
    if (sweeps != 0) {
        *sweeps = sweep;
    }
    sorted_singular_values(A, m, n, V, sv);
    if (rotated) {
        return ZCAL_ERR_NO_CONVERGENCE;
    }
    return zcal_all_finite(sv, n) ? ZCAL_OK : ZCAL_ERR_NONFINITE;
}

zcal_status zcal_cholesky(zcal_real *A, unsigned n, unsigned ld)
{
    zcal_real dmax = ZR(0);
    unsigned i, j, k;
    for (i = 0; i < n; ++i) {
        dmax = zmax(dmax, A[i * ld + i]);
    }
    if (!(dmax > ZR(0)) || !zfinite(dmax)) {
        return ZCAL_ERR_SINGULAR;
    }
    for (j = 0; j < n; ++j) {
        zcal_real d = A[j * ld + j];
        for (k = 0; k < j; ++k) {
            d -= A[j * ld + k] * A[j * ld + k];
        }
        if (!(d > ZCAL_TOL_PD * dmax)) { /* also catches NaN */
            return ZCAL_ERR_SINGULAR;
        }
        d = zsqrt(d);
        A[j * ld + j] = d;
        for (i = j + 1; i < n; ++i) {
            zcal_real v = A[i * ld + j];
            for (k = 0; k < j; ++k) {
                v -= A[i * ld + k] * A[j * ld + k];
            }
            A[i * ld + j] = v / d;
        }
    }
    return ZCAL_OK;
}

zcal_status zcal_spd_factor_scaled(zcal_real *A, unsigned n, unsigned ld, zcal_real *d)
{
    unsigned i, j;
    for (i = 0; i < n; ++i) {
        const zcal_real a = A[i * ld + i];
        if (!(a > ZR(0)) || !zfinite(a)) {
            return ZCAL_ERR_SINGULAR;
        }
        d[i] = ZR(1) / zsqrt(a);
    }
    for (i = 0; i < n; ++i) {
        for (j = 0; j <= i; ++j) {
            A[i * ld + j] *= d[i] * d[j];
        }
    }
    return zcal_cholesky(A, n, ld);
}

void zcal_spd_solve_factored(const zcal_real *L, unsigned n, unsigned ld, const zcal_real *d,
                             zcal_real *b)
{
    zcal_spd_solve_lower(L, n, ld, d, b);
    zcal_spd_solve_upper(L, n, ld, d, b);
}

zcal_status zcal_spd_solve_scaled(zcal_real *A, unsigned n, unsigned ld, zcal_real *b,
                                  zcal_real *d)
{
    const zcal_status st = zcal_spd_factor_scaled(A, n, ld, d);
    if (st != ZCAL_OK) {
        return st;
    }
    zcal_spd_solve_factored(A, n, ld, d, b);
    return zcal_all_finite(b, n) ? ZCAL_OK : ZCAL_ERR_SINGULAR;
}

void zcal_mat3_mul(const zcal_real A[9], const zcal_real B[9], zcal_real C[9])
{
    unsigned i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            C[i * 3 + j] = A[i * 3 + 0] * B[0 * 3 + j] + A[i * 3 + 1] * B[1 * 3 + j] +
                           A[i * 3 + 2] * B[2 * 3 + j];
        }
    }
}

void zcal_mat3_vec(const zcal_real A[9], const zcal_real x[3], zcal_real y[3])
{
    unsigned i;
    for (i = 0; i < 3; ++i) {
        y[i] = A[i * 3 + 0] * x[0] + A[i * 3 + 1] * x[1] + A[i * 3 + 2] * x[2];
    }
}

void zcal_cross3(const zcal_real a[3], const zcal_real b[3], zcal_real c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

zcal_real zcal_dot3(const zcal_real a[3], const zcal_real b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

zcal_real zcal_det3(const zcal_real A[9])
{
    return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
           A[2] * (A[3] * A[7] - A[4] * A[6]);
}

