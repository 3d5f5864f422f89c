/* zhang_dist.c - Zhang's linear least squares for the radial distortion
 * k1 k2, given the intrinsics and the poses (the start of the distortion
 * before the LM).
 *
 * With (x, y) the ideal normalised point of a board point, r^2 = x^2 + y^2,
 * (u, v) its ideal pixel and (u', v') the observed one, the radial model
 * u' = u + (u - u0) (k1 r^2 + k2 r^4) (and the same for v) is linear in k
 * (Zhang, MSR-TR-98-71, sec. 3.3): two rows per point of D k = d,
 *     [(u - u0) r^2  (u - u0) r^4] k = u' - u,
 *     [(v - v0) r^2  (v - v0) r^4] k = v' - v,
 * with u - u0 = fx x + s y, v - v0 = fy y. The normal equations
 * D^T D k = D^T d are accumulated point by point (three entries of the
 * symmetric D^T D, two of D^T d) and solved by Cramer's rule; with k2 left
 * out, k1 = (D^T d)_1 / (D^T D)_11.
 */
#include "zhang.h"

#include <string.h>

#include "linalg.h"

zcal_status zcal_radial_init(zcal_radial_acc *acc)
{
    if (acc == 0) {
        return ZCAL_ERR_NULL;
    }
    (void)memset(acc, 0, sizeof *acc); /* padding too: the accumulator compares bytewise */
    acc->ata[0] = acc->ata[1] = acc->ata[2] = ZR(0);
    acc->atb[0] = acc->atb[1] = ZR(0);
    acc->cost = ZR(0);
    acc->n = 0;
    return ZCAL_OK;
}

zcal_status zcal_radial_add_point(zcal_radial_acc *acc, const zcal_camera *cam,
                                  const zcal_pose_geom *g, zcal_real X, zcal_real Y, zcal_real u,
                                  zcal_real v)
{
    zcal_real Xc[3], x, y, r2, r4, du, dv, eu, ev;
    unsigned i;
    for (i = 0; i < 3; ++i) {
        Xc[i] = g->R[i * 3 + 0] * X + g->R[i * 3 + 1] * Y + g->t[i];
    }
    if (!(Xc[2] > ZR(0))) {
        return zfinite(Xc[2]) ? ZCAL_ERR_BEHIND_CAMERA : ZCAL_ERR_NONFINITE;
    }
    x = Xc[0] / Xc[2];
    y = Xc[1] / Xc[2];
    r2 = x * x + y * y;
    r4 = r2 * r2;
    du = cam->fx * x + cam->skew * y; /* ideal u - u0 */
    dv = cam->fy * y;                 /* ideal v - v0 */
    eu = u - (du + cam->cx);
    ev = v - (dv + cam->cy);
    acc->ata[0] += du * du * r4 + dv * dv * r4;
    acc->ata[1] += du * du * r2 * r4 + dv * dv * r2 * r4;
    acc->ata[2] += du * du * r4 * r4 + dv * dv * r4 * r4;
    acc->atb[0] += du * r2 * eu + dv * r2 * ev;
    acc->atb[1] += du * r4 * eu + dv * r4 * ev;
    acc->cost += eu * eu + ev * ev;
    acc->n += 1u;
    return (zcal_all_finite(acc->ata, 3) && zcal_all_finite(acc->atb, 2) && zfinite(acc->cost))
               ? ZCAL_OK
               : ZCAL_ERR_NONFINITE;
}

zcal_status zcal_radial_add(zcal_radial_acc *acc, const zcal_camera *cam, const zcal_pose *pose,
                            const zcal_point2 *board, const zcal_point2 *image, uint32_t n)
{
    zcal_pose_geom g;
    zcal_radial_acc tmp;
    zcal_status st;
    uint32_t i;
    if (acc == 0 || cam == 0 || pose == 0 || board == 0 || image == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zcal_pinhole_finite(cam)) {
        return ZCAL_ERR_NONFINITE;
    }
    st = zcal_pose_geom_init(pose, &g);
    if (st != ZCAL_OK) {
        return st;
    }
    (void)memcpy(&tmp, acc, sizeof tmp); /* the accumulator changes only if the whole view is good */
    for (i = 0; i < n; ++i) {
        if (!zfinite(board[i].x) || !zfinite(board[i].y) || !zfinite(image[i].x) ||
            !zfinite(image[i].y)) {
            return ZCAL_ERR_NONFINITE;
        }
        st = zcal_radial_add_point(&tmp, cam, &g, board[i].x, board[i].y, image[i].x, image[i].y);
        if (st != ZCAL_OK) {
            return st;
        }
    }
    (void)memcpy(acc, &tmp, sizeof tmp); /* bytewise: padding included */
    return ZCAL_OK;
}

zcal_status zcal_radial_solve(const zcal_radial_acc *acc, uint32_t nk, zcal_real k[2])
{
    if (acc == 0 || k == 0) {
        return ZCAL_ERR_NULL;
    }
    if (nk != 1u && nk != 2u) {
        return ZCAL_ERR_ARG;
    }
    if (nk == 1u) {
        if (!(acc->ata[0] > ZR(0))) {
            return ZCAL_ERR_SINGULAR;
        }
        k[0] = acc->atb[0] / acc->ata[0];
    } else {
        const zcal_real det = acc->ata[0] * acc->ata[2] - acc->ata[1] * acc->ata[1];
        zcal_real k1, k2;
        if (!(det > ZCAL_TOL_RANK * acc->ata[0] * acc->ata[2])) {
            return ZCAL_ERR_SINGULAR;
        }
        k1 = (acc->ata[2] * acc->atb[0] - acc->ata[1] * acc->atb[1]) / det;
        k2 = (acc->ata[0] * acc->atb[1] - acc->ata[1] * acc->atb[0]) / det;
        if (!zfinite(k1) || !zfinite(k2)) {
            return ZCAL_ERR_SINGULAR;
        }
        k[0] = k1;
        k[1] = k2;
    }
    return zfinite(k[0]) ? ZCAL_OK : ZCAL_ERR_SINGULAR;
}
