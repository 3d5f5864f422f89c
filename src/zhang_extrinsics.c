/* zhang_extrinsics.c - the pose of a view from its homography and the
 * intrinsics (the start of the extrinsics before the LM).
 *
 * H = lambda A [r1 r2 t] (Zhang, MSR-TR-98-71, sec. 3.1), so with
 * q_j = A^-1 h_j:
 *     r1 = l q1,  r2 = l q2,  r3 = r1 x r2,  t = l q3.
 * Noise makes |q1| and |q2| differ; l = 2 / (|q1| + |q2|), one over their
 * mean, signed so that the board lies in front of the camera (t_z > 0).
 * [r1 r2 r3] is not exactly a rotation: the nearest one in the Frobenius
 * norm replaces it (Zhang, MSR-TR-98-71, appendix C; here by the SVD,
 * zcal_nearest_rotation()), and its Rodrigues vector is the pose.
 */
#include "zhang.h"

#include "linalg.h"
#include "rotation.h"

/* A^-1 of the camera matrix A = [[fx s cx] [0 fy cy] [0 0 1]] (fx, fy non-zero). */
static void camera_inverse(const zcal_camera *cam, zcal_real Ai[9])
{
    Ai[0] = ZR(1) / cam->fx;
    Ai[1] = -cam->skew / (cam->fx * cam->fy);
    Ai[2] = (cam->skew * cam->cy - cam->cx * cam->fy) / (cam->fx * cam->fy);
    Ai[3] = ZR(0);
    Ai[4] = ZR(1) / cam->fy;
    Ai[5] = -cam->cy / cam->fy;
    Ai[6] = ZR(0);
    Ai[7] = ZR(0);
    Ai[8] = ZR(1);
}

/* q_j = l A^-1 h_j for the three columns of H, l = +-2 / (|q1| + |q2|)
 * with the sign that puts the board in front of the camera. */
static zcal_status scaled_columns(const zcal_real Ai[9], const zcal_real H[9], zcal_real q[3][3])
{
    zcal_real n1, n2, l;
    unsigned i, j;
    for (j = 0; j < 3; ++j) {
        const zcal_real h[3] = {H[0 * 3 + j], H[1 * 3 + j], H[2 * 3 + j]};
        zcal_mat3_vec(Ai, h, q[j]);
    }
    n1 = zsqrt(zcal_dot3(q[0], q[0]));
    n2 = zsqrt(zcal_dot3(q[1], q[1]));
    if (!(n1 > ZR(0)) || !(n2 > ZR(0)) || !zfinite(n1 + n2)) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    l = ZR(2) / (n1 + n2);
    if (q[2][2] < ZR(0)) { /* the board must lie in front of the camera */
        l = -l;
    }
    for (i = 0; i < 3; ++i) {
        q[0][i] *= l;
        q[1][i] *= l;
        q[2][i] *= l;
    }
    return ZCAL_OK;
}


zcal_status zcal_zhang_extrinsics(const zcal_camera *cam, const zcal_real H[9], zcal_pose *pose)
{
    zcal_real Ai[9], q[3][3], Q[9], Rm[9], rvec[3];
    unsigned i;
    zcal_status st;
    if (cam == 0 || H == 0 || pose == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zcal_pinhole_finite(cam) || !zcal_all_finite(H, 9)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (!(cam->fx > ZR(0)) || !(cam->fy > ZR(0))) {
        return ZCAL_ERR_ARG;
    }
    camera_inverse(cam, Ai);
    st = scaled_columns(Ai, H, q);
    if (st != ZCAL_OK) {
        return st;
    }
    zcal_rotation_columns(q[0], q[1], Q); /* the estimate before projection */
    st = zcal_nearest_rotation(Q, Rm);
    if (st != ZCAL_OK) {
        return st;
    }
    st = zcal_rotation_to_rvec(Rm, rvec); /* Rm is a rotation by construction */
    if (st != ZCAL_OK) {
        return st;
    }
    if (!zcal_all_finite(q[2], 3)) {
        return ZCAL_ERR_NONFINITE; /* finite but extreme H overflowed */
    }
    for (i = 0; i < 3; ++i) {
        pose->rvec[i] = rvec[i];
        pose->tvec[i] = q[2][i];
    }
    return ZCAL_OK;
}
