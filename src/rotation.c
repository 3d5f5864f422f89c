/* rotation.c - Rodrigues vector <-> rotation matrix, with Jacobians.
 *
 * With K = [r]x (the cross-product matrix of r) and theta = |r|:
 *     R = I + a K + b K^2,   a = sin(theta)/theta,  b = (1 - cos(theta))/theta^2.
 * Differentiating, with E_k = [e_k]x and c = a'(theta)/theta,
 * d = b'(theta)/theta (so that da/dr_k = c r_k, db/dr_k = d r_k):
 *     dR/dr_k = a E_k + b (E_k K + K E_k) + c r_k K + d r_k K^2.
 * a, b, c, d lose digits to cancellation at small angles, so there they come
 * from their Taylor series (4 terms each; the first omitted term is below
 * 1e-14 relative for theta < 0.1 in double, 1e-9 for theta < 0.5 in float).
 * The inverse map and its Jacobian are described at rotation_log(); the
 * nearest rotation to a 3x3 matrix (Frobenius norm) is U V^T from its SVD
 * with the sign of det fixed (Zhang, MSR-TR-98-71, appendix C).
 */
#include "rotation.h"

#include "linalg.h"

/* K = [v]x, the cross-product matrix of v (K w = v x w). */
static void skew3(const zcal_real v[3], zcal_real K[9])
{
    K[0] = ZR(0);
    K[1] = -v[2];
    K[2] = v[1];
    K[3] = v[2];
    K[4] = ZR(0);
    K[5] = -v[0];
    K[6] = -v[1];
    K[7] = v[0];
    K[8] = ZR(0);
}

zcal_status zcal_rodrigues_to_matrix(const zcal_real rvec[3], zcal_real R[9], zcal_real dR[27])
{
    zcal_real K[9], K2[9], th2, a, b, c, d;
    unsigned i, k;

    if (rvec == 0 || R == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zcal_all_finite(rvec, 3)) {
        return ZCAL_ERR_NONFINITE;
    }
    th2 = rvec[0] * rvec[0] + rvec[1] * rvec[1] + rvec[2] * rvec[2];
    if (!zfinite(th2)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (th2 < ZCAL_TOL_SMALL_ANGLE * ZCAL_TOL_SMALL_ANGLE) {
        a = ZR(1) - th2 / ZR(6) * (ZR(1) - th2 / ZR(20) * (ZR(1) - th2 / ZR(42)));
        b = ZR(0.5) - th2 / ZR(24) * (ZR(1) - th2 / ZR(30) * (ZR(1) - th2 / ZR(56)));
        c = ZR(-1) / ZR(3) + th2 / ZR(30) - th2 * th2 / ZR(840) + th2 * th2 * th2 / ZR(45360);
        d = ZR(-1) / ZR(12) + th2 / ZR(180) - th2 * th2 / ZR(6720) + th2 * th2 * th2 / ZR(453600);
    } else {
        const zcal_real th = zsqrt(th2);
        const zcal_real s = zsin(th);
        const zcal_real co = zcos(th);
        a = s / th;
        b = (ZR(1) - co) / th2;
        c = (th * co - s) / (th2 * th);
        d = (th * s - ZR(2) * (ZR(1) - co)) / (th2 * th2);
    }
    skew3(rvec, K);
    zcal_mat3_mul(K, K, K2);
    for (i = 0; i < 9; ++i) {
        R[i] = a * K[i] + b * K2[i];
    }
    R[0] += ZR(1);
    R[4] += ZR(1);
    R[8] += ZR(1);
    if (dR != 0) {
        for (k = 0; k < 3; ++k) {
            zcal_real e[3] = {ZR(0), ZR(0), ZR(0)};
            zcal_real E[9];
            e[k] = ZR(1);
            skew3(e, E);
            for (i = 0; i < 9; ++i) {
                /* (E K)[i] and (K E)[i] as zcal_mat3_mul() forms them, one
                 * entry at a time: no 3 x 3 products on the stack */
                const unsigned row = (i / 3u) * 3u, col = i % 3u;
                const zcal_real ek = E[row] * K[col] + E[row + 1u] * K[3u + col] +
                                     E[row + 2u] * K[6u + col];
                const zcal_real ke = K[row] * E[col] + K[row + 1u] * E[3u + col] +
                                     K[row + 2u] * E[6u + col];
                dR[i * 3 + k] = a * E[i] + b * (ek + ke) + c * rvec[k] * K[i] +
                                d * rvec[k] * K2[i];
            }
        }
    }
    return ZCAL_OK;
}

/* 1 when R^T R = I within ZCAL_TOL_ORTHO and det R > 0. */
static int is_rotation(const zcal_real R[9])
{
    unsigned i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            const zcal_real v = R[0 * 3 + i] * R[0 * 3 + j] + R[1 * 3 + i] * R[1 * 3 + j] +
                                R[2 * 3 + i] * R[2 * 3 + j];
            const zcal_real want = (i == j) ? ZR(1) : ZR(0);
            if (!(zfabs(v - want) <= ZCAL_TOL_ORTHO)) {
                return 0;
            }
        }
    }
    return zcal_det3(R) > ZR(0);
}

/* rvec = g(c) w with c = (tr R - 1)/2 = cos(theta), w = vee(R - R^T) = 2 sin(theta) k,
 * g = theta / (2 sin theta). Value: theta = atan2(|w|/2, c) (accurate at all
 * angles); for theta > pi/2 the axis comes from the symmetric part instead,
 * (R + R^T)/2 - c I = (1 - c) k k^T, which stays accurate up to theta = pi
 * where w vanishes.
 * Jacobian (as OpenCV's): r is treated as g(c) w with sin(theta) =
 * sqrt(1 - c^2), so d r_k / d R_ij = g dw_k/dR_ij + w_k g'(c) dc/dR_ij,
 * g'(c) = (theta c - s) / (2 s^3) = -1/6 - theta^2/15 - theta^4/63 - O(theta^6); the
 * closed form cancels (relative error ~eps/theta^2), so below GP_SERIES_ANGLE
 * the series is used (first omitted term ~1e-2 theta^6). */
#ifdef ZCAL_REAL_FLOAT
#define GP_SERIES_ANGLE ZR(0.1)
#else
#define GP_SERIES_ANGLE ZR(0.01)
#endif
/* The angle-axis of R (a rotation): theta = atan2(|w|/2, c), and the vector. */
static void rotation_log(const zcal_real R[9], zcal_real out[3], zcal_real w[3], zcal_real *c,
                         zcal_real *s, zcal_real *th)
{
    unsigned i, k;
    w[0] = R[7] - R[5];
    w[1] = R[2] - R[6];
    w[2] = R[3] - R[1];
    *c = zmax(ZR(-1), zmin(ZR(1), ZR(0.5) * (R[0] + R[4] + R[8] - ZR(1))));
    *s = ZR(0.5) * zsqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    *th = zatan2(*s, *c);
    if (*c >= ZR(0)) {
        /* 0/0 at theta = 0: g = 1/2 + theta^2/12 + O(theta^4) */
        const zcal_real g = (*th < ZR(1e-6)) ? ZR(0.5) + *th * *th / ZR(12) : *th / (ZR(2) * *s);
        for (k = 0; k < 3; ++k) {
            out[k] = g * w[k];
        }
    } else {
        /* Axis from the largest diagonal of (1 - c) k k^T; sign from w. */
        zcal_real S[9], kv[3], nrm;
        unsigned best = 0;
        for (i = 0; i < 3; ++i) {
            for (k = 0; k < 3; ++k) {
                S[i * 3 + k] = ZR(0.5) * (R[i * 3 + k] + R[k * 3 + i]);
            }
            S[i * 3 + i] -= *c;
        }
        for (i = 1; i < 3; ++i) {
            if (S[i * 3 + i] > S[best * 3 + best]) {
                best = i;
            }
        }
        for (k = 0; k < 3; ++k) {
            kv[k] = S[k * 3 + best];
        }
        /* c < 0 gives 1 - c > 1: the largest diagonal of (1 - c) k k^T is >= (1 - c) / 3 */
        nrm = zsqrt(kv[0] * kv[0] + kv[1] * kv[1] + kv[2] * kv[2]);
        if (zcal_dot3(kv, w) < ZR(0)) {
            nrm = -nrm;
        }
        for (k = 0; k < 3; ++k) {
            out[k] = *th * kv[k] / nrm;
        }
    }
}

zcal_status zcal_rotation_to_rvec(const zcal_real R[9], zcal_real rvec[3])
{
    zcal_real w[3], c, sn, th;
    rotation_log(R, rvec, w, &c, &sn, &th);
    return zcal_all_finite(rvec, 3) ? ZCAL_OK : ZCAL_ERR_ARG;
}

zcal_status zcal_rodrigues_from_matrix(const zcal_real R[9], zcal_real rvec[3], zcal_real drdR[27])
{
    zcal_real w[3], c, s, th, g, gp, out[3];
    unsigned k, i;

    if (R == 0 || rvec == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zcal_all_finite(R, 9)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (!is_rotation(R)) {
        return ZCAL_ERR_ARG;
    }
    rotation_log(R, out, w, &c, &s, &th);
    if (drdR != 0) {
        if (c < ZR(0) && !(s > ZR(1e-3))) {
            return ZCAL_ERR_SINGULAR; /* within ~1e-3 rad of pi: unbounded */
        }
        g = (th < ZR(1e-6)) ? ZR(0.5) + th * th / ZR(12) : th / (ZR(2) * s);
        if (th < GP_SERIES_ANGLE) {
            const zcal_real t2 = th * th;
            gp = ZR(-1) / ZR(6) - t2 / ZR(15) - t2 * t2 / ZR(63);
        } else {
            gp = (th * c - s) / (ZR(2) * s * s * s);
        }
        for (i = 0; i < 27; ++i) {
            drdR[i] = ZR(0);
        }
        /* dw/dR: w0 = R7 - R5, w1 = R2 - R6, w2 = R3 - R1. */
        drdR[0 * 9 + 7] += g;
        drdR[0 * 9 + 5] -= g;
        drdR[1 * 9 + 2] += g;
        drdR[1 * 9 + 6] -= g;
        drdR[2 * 9 + 3] += g;
        drdR[2 * 9 + 1] -= g;
        /* dc/dR_ii = 1/2. */
        for (k = 0; k < 3; ++k) {
            const zcal_real v = ZR(0.5) * w[k] * gp;
            drdR[k * 9 + 0] += v;
            drdR[k * 9 + 4] += v;
            drdR[k * 9 + 8] += v;
        }
    }
    for (k = 0; k < 3; ++k) {
        rvec[k] = out[k];
    }
    return ZCAL_OK;
}

/* Kabsch/Umeyama: R = U diag(1, 1, det(U V^T)) V^T. U's third column is
 * taken as u1 x u2 (so det U = +1); if det V = -1 the third column of V is
 * negated, which flips the direction belonging to the smallest singular
 * value, the one the rank-2 data says least about. */
zcal_status zcal_nearest_rotation(const zcal_real Q[9], zcal_real R[9])
{
    zcal_real A[9], V[9], sv[3], U[9];
    unsigned i, j;
    zcal_status st;
    for (i = 0; i < 9; ++i) {
        A[i] = Q[i];
    }
    st = zcal_svd_jacobi(A, 3, 3, V, sv, 0);
    if (st != ZCAL_OK) {
        return st;
    }
    if (!(sv[1] > ZCAL_TOL_RANK * sv[0])) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    for (i = 0; i < 3; ++i) {
        U[i * 3 + 0] = A[i * 3 + 0] / sv[0];
        U[i * 3 + 1] = A[i * 3 + 1] / sv[1];
    }
    {
        const zcal_real u1[3] = {U[0], U[3], U[6]};
        const zcal_real u2[3] = {U[1], U[4], U[7]};
        zcal_real u3[3];
        zcal_cross3(u1, u2, u3);
        U[2] = u3[0];
        U[5] = u3[1];
        U[8] = u3[2];
    }
    if (zcal_det3(V) < ZR(0)) {
        V[2] = -V[2];
        V[5] = -V[5];
        V[8] = -V[8];
    }
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            R[i * 3 + j] = U[i * 3 + 0] * V[j * 3 + 0] + U[i * 3 + 1] * V[j * 3 + 1] +
                           U[i * 3 + 2] * V[j * 3 + 2];
        }
    }
    return ZCAL_OK;
}

void zcal_rotation_columns(const zcal_real r1[3], const zcal_real r2[3], zcal_real Q[9])
{
    zcal_real r3[3];
    unsigned i;
    zcal_cross3(r1, r2, r3);
    for (i = 0; i < 3; ++i) {
        Q[i * 3 + 0] = r1[i];
        Q[i * 3 + 1] = r2[i];
        Q[i * 3 + 2] = r3[i];
    }
}
