/* pose_dlt.c - the normalised DLT of a pose start, streamed: the plane's
 * homography (m = 3: rows of H act on (X, Y, 1)) or the 3 x 4 [R | t] of
 * general points (m = 4: on (X, Y, Z, 1)).
 *
 * With p the homogeneous model point and (x, y) the undistorted image point
 * (both normalised), the unknown rows h1, h2, h3 (m values each) satisfy
 *     p.h1 - x p.h3 = 0,    p.h2 - y p.h3 = 0,
 * the system A h = 0. The first equation never involves h2 nor the second
 * h1: A^T A has zero blocks, and everything it holds is in the moments of
 * the one row w = [p, -x p, -y p] per point. So w alone is folded into a
 * 3m x 3m triangular factor by Givens rotations (zcal_qr_add_row_packed:
 * memory independent of n, condition number not squared; 3m rotations a
 * point where A's two rows would take 4m; the triangle stored packed):
 *     R = [R11 R1x R1y; 0 Rxx Rxy; 0 0 Ryy],   R^T R = sum w w^T.
 * For any h3 the best h1 solves P^T P h1 = P^T X P h3, i.e.
 * h1 = -R11^-1 R1x h3, and h2 = -R11^-1 R1y h3 (P the matrix of the p, X and
 * Y the diagonals of the x and y). What is left, the Schur complement
 *     S = P^T (X^2 + Y^2) P - P^T X P (P^T P)^-1 P^T X P - (the same in Y),
 * is, block by block from R^T R, Rxx^T Rxx + Rxy^T Rxy + Ryy^T Ryy: the
 * rows of those three blocks are folded into an m x m factor, and h3 is its
 * right singular vector of the smallest singular value (zcal_svd_jacobi).
 * This is the DLT with the constraint |h3| = 1 instead of |h| = 1: the same
 * answer on exact data, an equally valid algebraic fit on noisy data (h3 is
 * the projective row, never near zero for points in front: its last value
 * is the depth, or w, at the centroid), and the refinement fits the pixels
 * afterwards. The SVD is m x m instead of 3m x 3m (for the plane, 3 x 3
 * instead of 9 x 9: a small fraction of the work).
 */
#include "pose.h"

#include "linalg.h"

void zcal_pose_dlt_reset(zcal_real *F, unsigned m)
{
    zcal_qr_reset_packed(F, 3u * m);
}

void zcal_pose_dlt_add(zcal_real *F, unsigned m, const zcal_real P[3], const zcal_real x[2])
{
    zcal_real row[12];
    unsigned k;
    for (k = 0; k < m; ++k) {
        const zcal_real p = (k + 1u < m) ? P[k] : ZR(1);
        row[k] = p;
        row[m + k] = -x[0] * p;
        row[2u * m + k] = -x[1] * p;
    }
    zcal_qr_add_row_packed(F, 3u * m, row);
}

/* Entry (i, j), j >= i, of the packed n x n factor R. */
static ZCAL_ALWAYS_INLINE zcal_real factor_at(const zcal_real *R, unsigned n, unsigned i, unsigned j)
{
    return R[ZCAL_TRI_ROW(n, i) + (j - i)];
}

/* Row r of R from column c0 on, m values, the zeros below the diagonal
 * included. */
static ZCAL_ALWAYS_INLINE void factor_row(const zcal_real *R, unsigned n, unsigned r, unsigned c0, unsigned m,
                    zcal_real w[4])
{
    unsigned k;
    for (k = 0; k < m; ++k) {
        w[k] = (c0 + k >= r) ? factor_at(R, n, r, c0 + k) : ZR(0);
    }
}

/* Solve the upper triangular R11 y = -R1b h3, R1b the m x m block of the
 * first block row at column offset off (R packed, of order n). */
static void block_solve(const zcal_real *R, unsigned m, unsigned n, unsigned off,
                        const zcal_real *h3, zcal_real *y)
{
    unsigned i, k;
    for (i = m; i-- > 0;) {
        zcal_real v = ZR(0);
        for (k = 0; k < m; ++k) {
            v -= factor_at(R, n, i, off + k) * h3[k];
        }
        for (k = i + 1; k < m; ++k) {
            v -= factor_at(R, n, i, k) * y[k];
        }
        y[i] = v / factor_at(R, n, i, i);
    }
}

zcal_status zcal_pose_dlt_solve(const zcal_real *F, unsigned m, zcal_real *h)
{
    const unsigned ld = 3u * m;
    zcal_real Rc[16], V[16], sv[4], w[4], f2 = ZR(0), scale;
    unsigned r, k;
    zcal_status st;
    if (!zcal_all_finite(F, ZCAL_TRI_REALS(ld))) {
        return ZCAL_ERR_NONFINITE;
    }
    for (k = 0; k < ZCAL_TRI_REALS(ld); ++k) { /* the norm of R, row by row */
        f2 += F[k] * F[k];
    }
    scale = zsqrt(f2);
    for (k = 0; k < m; ++k) {
        if (!(zfabs(factor_at(F, ld, k, k)) > ZCAL_TOL_RANK * scale)) {
            return ZCAL_ERR_DEGENERATE_VIEW;
        }
    }
    /* S = Rxx^T Rxx + Rxy^T Rxy + Ryy^T Ryy: fold the rows of the three blocks */
    zcal_qr_reset(Rc, m);
    for (r = m; r < 2u * m; ++r) {
        factor_row(F, ld, r, m, m, w);
        zcal_qr_add_row(Rc, m, w);
        factor_row(F, ld, r, 2u * m, m, w);
        zcal_qr_add_row(Rc, m, w);
        factor_row(F, ld, r + m, 2u * m, m, w);
        zcal_qr_add_row(Rc, m, w);
    }
    st = zcal_svd_jacobi(Rc, m, m, V, sv, 0);
    if (st != ZCAL_OK) {
        return st;
    }
    if (!(sv[m - 2u] > ZCAL_TOL_RANK * scale)) {
        return ZCAL_ERR_DEGENERATE_VIEW; /* null space of dimension >= 2 */
    }
    for (k = 0; k < m; ++k) {
        h[2u * m + k] = V[k * m + (m - 1u)];
    }
    block_solve(F, m, ld, m, &h[2u * m], h);
    block_solve(F, m, ld, 2u * m, &h[2u * m], &h[m]);
    return zcal_all_finite(h, 3u * m) ? ZCAL_OK : ZCAL_ERR_DEGENERATE_VIEW;
}
