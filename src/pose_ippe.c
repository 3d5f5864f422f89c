/* pose_ippe.c - the two poses of a plane from its homography: IPPE
 * (Collins and Bartoli, "Infinitesimal Plane-based Pose Estimation", IJCV
 * 2014).
 *
 * The homography H maps plane coordinates P (centred on the points'
 * centroid and scaled) to undistorted normalised image points, scaled so that
 * H22 = 1. Its value at the centroid P = 0 is the image point v = (H02, H12);
 * its Jacobian there is
 *     J = [H00 - H20 v0, H01 - H21 v0; H10 - H20 v1, H11 - H21 v1].
 * For a pose (R, t) of the plane, u(P) = q_xy / q_z with q = R (P, 0) + t, so
 * v = t_xy / t_z and J = [I | -v] R[:, 0:2] / t_z. Let Rv be the rotation
 * taking the optical axis e3 to the ray (v, 1) / s, s = |(v, 1)|, and write
 * R = Rv R'. Since [I | -v] (v, 1) = 0, the third column of Rv drops out:
 *     J = B R'22 / t_z,   B = [I | -v] Rv[:, 0:2]   (2 x 2, invertible),
 * so A = B^-1 J = R'22 / t_z. A 2 x 2 block of a rotation has largest
 * singular value 1, hence t_z = 1 / gamma with gamma the largest singular
 * value of A, and R'22 = A / gamma. The block completes to a rotation in
 * exactly two ways: its columns (c0, c1) get third entries (b0, b1) with
 * b0^2 = 1 - |c0|^2, b1^2 = 1 - |c1|^2, b0 b1 = -c0.c1 (consistent because
 * det(I - R'22^T R'22) = 0 when a singular value is 1), once with +b and once
 * with -b; the third column is the cross product of the first two. These are
 * the two solutions of the planar ambiguity, and both share t = (v, 1) / gamma.
 * With Rv written through s alone (rotation angle acos(1 / s) about
 * (-v1, v0, 0)), no division by |v| is needed even on the axis:
 *     Rv = [1 - v0^2 / (s (s + 1)), -v0 v1 / (s (s + 1)), v0 / s;
 *           -v0 v1 / (s (s + 1)), 1 - v1^2 / (s (s + 1)), v1 / s;
 *           -v0 / s, -v1 / s, 1 / s].
 */
#include "pose.h"

#include "linalg.h"
#include "rotation.h"

/* H in normalised camera coordinates: the image normalisation undone,
 * x = mi + u / si, and H22 = 1. The centroid of the plane points (P = 0)
 * must not lie on or near the vanishing line (H22 = w there). */
static zcal_status camera_homography(const zcal_real h[9], const zcal_pose_norm *nm, zcal_real H[9])
{
    const zcal_real w = h[8];
    zcal_real n2 = ZR(0);
    unsigned j;
    for (j = 0; j < 9; ++j) {
        n2 += h[j] * h[j];
    }
    if (!(zfabs(w) > ZCAL_TOL_RANK * zsqrt(n2))) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    for (j = 0; j < 3; ++j) {
        H[0 + j] = (h[0 + j] / nm->si + nm->mi[0] * h[6 + j]) / w;
        H[3 + j] = (h[3 + j] / nm->si + nm->mi[1] * h[6 + j]) / w;
        H[6 + j] = h[6 + j] / w;
    }
    return zcal_all_finite(H, 9) ? ZCAL_OK : ZCAL_ERR_DEGENERATE_VIEW;
}

/* The rotation Rv taking e3 to (v, 1) / s (see the top of the file). */
static void ray_rotation(zcal_real v0, zcal_real v1, zcal_real Rv[9])
{
    const zcal_real s = zsqrt(ZR(1) + v0 * v0 + v1 * v1);
    const zcal_real is = ZR(1) / s, k = ZR(1) / (s * (s + ZR(1)));
    Rv[0] = ZR(1) - v0 * v0 * k;
    Rv[1] = -v0 * v1 * k;
    Rv[2] = v0 * is;
    Rv[3] = Rv[1];
    Rv[4] = ZR(1) - v1 * v1 * k;
    Rv[5] = v1 * is;
    Rv[6] = -v0 * is;
    Rv[7] = -v1 * is;
    Rv[8] = is;
}

/* A = B^-1 J of the homography H (H22 = 1) at P = 0; Rv and v. */
static zcal_status ippe_block(const zcal_real H[9], zcal_real Rv[9], zcal_real A[4])
{
    const zcal_real v0 = H[2], v1 = H[5];
    const zcal_real J[4] = {H[0] - H[6] * v0, H[1] - H[7] * v0, H[3] - H[6] * v1,
                            H[4] - H[7] * v1};
    zcal_real B[4], det;
    ray_rotation(v0, v1, Rv);
    B[0] = Rv[0] - v0 * Rv[6];
    B[1] = Rv[1] - v0 * Rv[7];
    B[2] = Rv[3] - v1 * Rv[6];
    B[3] = Rv[4] - v1 * Rv[7];
    det = B[0] * B[3] - B[1] * B[2];
    if (!(zfabs(det) > ZR(0))) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    A[0] = (B[3] * J[0] - B[1] * J[2]) / det;
    A[1] = (B[3] * J[1] - B[1] * J[3]) / det;
    A[2] = (B[0] * J[2] - B[2] * J[0]) / det;
    A[3] = (B[0] * J[3] - B[2] * J[1]) / det;
    return zcal_all_finite(A, 4) ? ZCAL_OK : ZCAL_ERR_DEGENERATE_VIEW;
}

/* Largest singular value of the 2 x 2 matrix A: the square root of the
 * larger eigenvalue of A^T A. */
static zcal_real largest_sv2(const zcal_real A[4])
{
    const zcal_real p = A[0] * A[0] + A[2] * A[2];
    const zcal_real q = A[0] * A[1] + A[2] * A[3];
    const zcal_real r = A[1] * A[1] + A[3] * A[3];
    return zsqrt(ZR(0.5) * (p + r) + zsqrt(ZR(0.25) * zsq(p - r) + q * q));
}

/* The rotation Rv R' of the block C = R'22 with third entries sign * (b0, b1). */
static void complete_rotation(const zcal_real Rv[9], const zcal_real C[4], zcal_real b0,
                              zcal_real b1, zcal_real sign, zcal_real R[9])
{
    const zcal_real c0[3] = {C[0], C[2], sign * b0};
    const zcal_real c1[3] = {C[1], C[3], sign * b1};
    zcal_real Rp[9];
    zcal_rotation_columns(c0, c1, Rp);
    zcal_mat3_mul(Rv, Rp, R);
}

/* The translation that fits rotation R best in the algebraic sense, as
 * IPPE does for each of its rotations: with a = R (P, 0) and x the
 * undistorted image point, each point gives the two equations
 * C t = -d, C = [1 0 -x0; 0 1 -x1], d = (a0 - x0 a2, a1 - x1 a2), linear in
 * t; the normal equations need only the sums ts (pose.h). t is left as it is
 * when they are singular (the homography's (v, 1) / gamma stays). */
static void ls_translation(const zcal_pose_tsums *ts, uint32_t n, const zcal_real R[9],
                           zcal_real t[3])
{
    const zcal_real *v = ts->v;
    zcal_real A[9], b[3], d[3];
    const zcal_real sdx = R[0] * v[3] + R[1] * v[4] - (R[6] * v[5] + R[7] * v[6]);
    const zcal_real sdy = R[3] * v[3] + R[4] * v[4] - (R[6] * v[7] + R[7] * v[8]);
    const zcal_real sxd = R[0] * v[5] + R[1] * v[6] + R[3] * v[7] + R[4] * v[8] -
                          (R[6] * v[9] + R[7] * v[10]);
    A[0] = A[4] = (zcal_real)n;
    A[3] = ZR(0);
    A[6] = -v[0];
    A[7] = -v[1];
    A[8] = v[2];
    b[0] = -sdx;
    b[1] = -sdy;
    b[2] = sxd;
    if (zcal_spd_solve_scaled(A, 3, 3, b, d) == ZCAL_OK) {
        t[0] = b[0];
        t[1] = b[1];
        t[2] = b[2];
    }
}

/* Pose of plane coordinates (R, t) carried to the model frame of s. */
static zcal_status pose_from_plane(const zcal_pose_src *s, const zcal_real R[9], const zcal_real t[3],
                                   zcal_pose *pose)
{
    zcal_real Rm[9];
    unsigned k;
    if (s->board != 0) {
        for (k = 0; k < 9; ++k) {
            Rm[k] = R[k];
        }
        for (k = 0; k < 3; ++k) {
            pose->tvec[k] = t[k];
        }
    } else {
        /* q = E (p - org): Xc = R E p + (t - R E org) */
        zcal_real o[3];
        zcal_mat3_mul(R, s->E, Rm);
        zcal_mat3_vec(Rm, s->org, o);
        for (k = 0; k < 3; ++k) {
            pose->tvec[k] = t[k] - o[k];
        }
    }
    return zcal_rotation_to_rvec(Rm, pose->rvec) == ZCAL_OK ? ZCAL_OK : ZCAL_ERR_DEGENERATE_VIEW;
}


/* The two starts from the normalised homography h. Not inlined: its
 * locals and those of the DLT's solve are never on the stack at once. */
static ZCAL_NOINLINE zcal_status ippe_starts(const zcal_real h[9], const zcal_pose_tsums *ts,
                                             const zcal_pose_src *s, const zcal_pose_norm *nm,
                                             zcal_pose start[2])
{
    zcal_real H[9], Rv[9], A[4], C[4], Rk[9], t[3], gamma, b0, b1;
    unsigned k;
    zcal_status st = camera_homography(h, nm, H);
    if (st == ZCAL_OK) {
        st = ippe_block(H, Rv, A);
    }
    if (st != ZCAL_OK) {
        return st;
    }
    gamma = largest_sv2(A);
    if (!(gamma > ZR(0)) || !zfinite(gamma)) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    for (k = 0; k < 4; ++k) {
        C[k] = A[k] / gamma;
    }
    b0 = zsqrt(zmax(ZR(0), ZR(1) - C[0] * C[0] - C[2] * C[2]));
    b1 = zsqrt(zmax(ZR(0), ZR(1) - C[1] * C[1] - C[3] * C[3]));
    if (C[0] * C[1] + C[2] * C[3] > ZR(0)) {
        b1 = -b1; /* b0 b1 = -c0 . c1 */
    }
    /* t in the scaled, centred plane frame P = sm (q - m), best for each
     * rotation (or (v, 1) / gamma); back in plane coordinates q the depth
     * scales by 1 / sm and the centroid moves to m */
    for (k = 0; k < 2; ++k) {
        complete_rotation(Rv, C, b0, b1, k == 0 ? ZR(1) : ZR(-1), Rk);
        t[0] = H[2] / gamma;
        t[1] = H[5] / gamma;
        t[2] = ZR(1) / gamma;
        ls_translation(ts, s->n, Rk, t);
        t[0] = t[0] / nm->sm - (Rk[0] * nm->m[0] + Rk[1] * nm->m[1]);
        t[1] = t[1] / nm->sm - (Rk[3] * nm->m[0] + Rk[4] * nm->m[1]);
        t[2] = t[2] / nm->sm - (Rk[6] * nm->m[0] + Rk[7] * nm->m[1]);
        st = pose_from_plane(s, Rk, t, &start[k]);
        if (st != ZCAL_OK) {
            return st;
        }
    }
    return ZCAL_OK;
}

zcal_status zcal_pose_ippe(const zcal_real *F, const zcal_pose_tsums *ts, const zcal_pose_src *s,
                           const zcal_pose_norm *nm, zcal_pose start[2])
{
    zcal_real h[9];
    const zcal_status st = zcal_pose_dlt_solve(F, ZCAL_POSE_DLT_PLANE, h);
    return st == ZCAL_OK ? ippe_starts(h, ts, s, nm, start) : st;
}
