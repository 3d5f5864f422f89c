/* pose_init3d.c - the linear start for general (not coplanar) 3-D points:
 * the normalised DLT of the 3 x 4 matrix [R | t].
 *
 * On undistorted normalised points x ~ [R | t] (X, 1), the normalised
 * system is streamed and solved by pose_dlt.c (12 unknowns, 4 per row of
 * P); its answer is P_n, and P = Ti^-1 P_n To undoes the two
 * normalisations (image x -> si (x - mi), object X -> sm (X - m)). P is
 * lambda [R | t] up to noise: its sign is fixed by putting the centroid in
 * front, R is the rotation nearest to its left 3 x 3 block M (Kabsch), and
 * lambda = trace(R^T M) / 3, the least-squares scale between the two, gives
 * t = p4 / lambda. Six points in general position determine P; the
 * refinement then fits the lens model properly.
 */
#include "pose.h"

#include "linalg.h"
#include "rotation.h"

/* P = Ti^-1 P_n To with To = [sm I, -sm m; 0 1], Ti^-1 = [I / si, mi; 0 1]. */
static void denormalise_rt(const zcal_real pn[12], const zcal_pose_norm *nm, zcal_real P[12])
{
    zcal_real Q[12];
    unsigned r, c;
    for (r = 0; r < 3; ++r) {
        zcal_real off = ZR(0);
        for (c = 0; c < 3; ++c) {
            Q[r * 4 + c] = nm->sm * pn[r * 4 + c];
            off += Q[r * 4 + c] * nm->m[c];
        }
        Q[r * 4 + 3] = pn[r * 4 + 3] - off;
    }
    for (c = 0; c < 4; ++c) {
        P[0 + c] = Q[0 + c] / nm->si + nm->mi[0] * Q[8 + c];
        P[4 + c] = Q[4 + c] / nm->si + nm->mi[1] * Q[8 + c];
        P[8 + c] = Q[8 + c];
    }
}

zcal_status zcal_pose_dlt3d(const zcal_real *F, const zcal_pose_norm *nm, zcal_pose *start)
{
    zcal_real pn[12], P[12], M[9], Rot[9], lambda = ZR(0), depth;
    unsigned r, c;
    zcal_status st = zcal_pose_dlt_solve(F, ZCAL_POSE_DLT_SPACE, pn);
    if (st != ZCAL_OK) {
        return st;
    }
    denormalise_rt(pn, nm, P);
    depth = P[8] * nm->m[0] + P[9] * nm->m[1] + P[10] * nm->m[2] + P[11];
    if (depth < ZR(0)) {
        for (c = 0; c < 12; ++c) {
            P[c] = -P[c];
        }
    }
    for (r = 0; r < 3; ++r) {
        for (c = 0; c < 3; ++c) {
            M[r * 3 + c] = P[r * 4 + c];
        }
    }
    st = zcal_nearest_rotation(M, Rot);
    if (st != ZCAL_OK) {
        return st;
    }
    for (c = 0; c < 9; ++c) {
        lambda += Rot[c] * M[c];
    }
    lambda /= ZR(3);
    if (!(lambda > ZR(0)) || !zfinite(lambda)) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    for (r = 0; r < 3; ++r) {
        start->tvec[r] = P[r * 4 + 3] / lambda;
    }
    return zcal_rotation_to_rvec(Rot, start->rvec) == ZCAL_OK ? ZCAL_OK
                                                              : ZCAL_ERR_DEGENERATE_VIEW;
}
