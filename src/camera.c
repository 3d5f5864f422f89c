/* camera.c - projection through the pinhole + Brown-Conrady model, its
 * analytic Jacobians, and undistortion.
 *
 * Model (docs/DESIGN.md section 2), with x = Xc/Zc, y = Yc/Zc, r2 = x^2 + y^2:
 *   L  = 1 + k1 r2 + k2 r2^2 + k3 r2^3
 *   xd = x L + 2 p1 x y + p2 (r2 + 2 x^2)
 *   yd = y L + p1 (r2 + 2 y^2) + 2 p2 x y
 *   u  = fx xd + s yd + cx,   v = fy yd + cy.
 * Jacobian of the lens map, with L' = dL/dr2 = k1 + 2 k2 r2 + 3 k3 r2^2:
 *   dxd/dx = L + 2 x^2 L' + 2 p1 y + 6 p2 x     dxd/dy = 2 x y L' + 2 p1 x + 2 p2 y
 *   dyd/dx = 2 x y L' + 2 p1 x + 2 p2 y         dyd/dy = L + 2 y^2 L' + 6 p1 y + 2 p2 x
 * and of the distorted point with respect to the coefficients:
 *   dxd/d(k1 k2 p1 p2 k3) = (x r2, x r2^2, 2 x y, r2 + 2 x^2, x r2^3)
 *   dyd/d(k1 k2 p1 p2 k3) = (y r2, y r2^2, r2 + 2 y^2, 2 x y, y r2^3).
 */
#include "camera.h"

#include "lens.h"
#include "linalg.h"

void zcal_distort_normalized(const zcal_real dist[5], zcal_real x, zcal_real y, zcal_real xd[2],
                             zcal_real D[4])
{
    const zcal_real k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
    const zcal_real r2 = x * x + y * y;
    const zcal_real L = ZR(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
    const zcal_real xy = x * y;
    xd[0] = x * L + ZR(2) * p1 * xy + p2 * (r2 + ZR(2) * x * x);
    xd[1] = y * L + p1 * (r2 + ZR(2) * y * y) + ZR(2) * p2 * xy;
    if (D != 0) {
        const zcal_real Lp = k1 + r2 * (ZR(2) * k2 + ZR(3) * k3 * r2);
        const zcal_real off = ZR(2) * xy * Lp + ZR(2) * p1 * x + ZR(2) * p2 * y;
        D[0] = L + ZR(2) * x * x * Lp + ZR(2) * p1 * y + ZR(6) * p2 * x;
        D[1] = off;
        D[2] = off;
        D[3] = L + ZR(2) * y * y * Lp + ZR(6) * p1 * y + ZR(2) * p2 * x;
    }
}

/* From camera coordinates Xc: pixels, and when d is not NULL the
 * derivatives every Jacobian of this file is built from: the lens part into
 * *d, d(u, v) / dXc into dX. */
static zcal_status project_core(const zcal_camera *cam, const zcal_real Xc[3], zcal_real uv[2],
                                zcal_lens_jac *d, zcal_real dX[2][3])
{
    zcal_real iz, x, y, p[2], D[4];
    if (!(Xc[2] > ZR(0))) {
        return zfinite(Xc[2]) ? ZCAL_ERR_BEHIND_CAMERA : ZCAL_ERR_NONFINITE;
    }
    iz = ZR(1) / Xc[2];
    x = Xc[0] * iz;
    y = Xc[1] * iz;
    zcal_distort_normalized(cam->dist, x, y, p, d != 0 ? D : 0);
    uv[0] = cam->fx * p[0] + cam->skew * p[1] + cam->cx;
    uv[1] = cam->fy * p[1] + cam->cy;
    if (!zfinite(uv[0]) || !zfinite(uv[1])) {
        return ZCAL_ERR_NONFINITE;
    }
    if (d != 0) {
        const zcal_real r2 = x * x + y * y, r4 = r2 * r2, xy2 = ZR(2) * x * y;
        /* d(u,v)/d(x,y) = [[fx, s], [0, fy]] D, then d(x,y)/dXc = iz [[1, 0, -x], [0, 1, -y]]. */
        const zcal_real a00 = cam->fx * D[0] + cam->skew * D[2];
        const zcal_real a01 = cam->fx * D[1] + cam->skew * D[3];
        const zcal_real a10 = cam->fy * D[2];
        const zcal_real a11 = cam->fy * D[3];
        d->xd = p[0];
        d->yd = p[1];
        d->dxk[0] = x * r2;
        d->dxk[1] = x * r4;
        d->dxk[2] = xy2;
        d->dxk[3] = r2 + ZR(2) * x * x;
        d->dxk[4] = x * r4 * r2;
        d->dyk[0] = y * r2;
        d->dyk[1] = y * r4;
        d->dyk[2] = r2 + ZR(2) * y * y;
        d->dyk[3] = xy2;
        d->dyk[4] = y * r4 * r2;
        dX[0][0] = a00 * iz;
        dX[0][1] = a01 * iz;
        dX[0][2] = -(a00 * x + a01 * y) * iz;
        dX[1][0] = a10 * iz;
        dX[1][1] = a11 * iz;
        dX[1][2] = -(a10 * x + a11 * y) * iz;
    }
    return ZCAL_OK;
}

int zcal_camera_finite(const zcal_camera *cam)
{
    return zfinite(cam->fx) && zfinite(cam->fy) && zfinite(cam->cx) && zfinite(cam->cy) &&
           zfinite(cam->skew) && zcal_all_finite(cam->dist, 5) && zfinite(cam->valid_radius);
}

/* A valid radius that is a radius (0 = not limited); zcal_camera_finite() has
 * already refused a NaN one. */
static int radius_ok(const zcal_camera *cam)
{
    return !(cam->valid_radius < ZR(0));
}

/* 1 when the undistorted normalised point (x, y) lies beyond the camera's
 * valid radius, where the lens model folds, by more than the relative
 * slack on r^2 (0, or a few ulps for undistortion's own answer: Newton may
 * land a rounding step beyond a point that distort() accepts on the radius
 * itself). */
static int beyond_valid(const zcal_camera *cam, zcal_real x, zcal_real y, zcal_real slack)
{
    const zcal_real vr = cam->valid_radius;
    return vr > ZR(0) && x * x + y * y > vr * vr * (ZR(1) + slack);
}

/* Pose Jacobian from d(u,v)/dXc and dXc/drvec_k = dR/drvec_k X, dXc/dt = I. */
static void pose_jacobian(zcal_real dX[2][3], const zcal_real dR[27], const zcal_real X[3],
                          zcal_real Jp[2][6])
{
    unsigned r, k, i;
    for (k = 0; k < 3; ++k) {
        zcal_real dXc[3];
        for (i = 0; i < 3; ++i) {
            dXc[i] = dR[(i * 3 + 0) * 3 + k] * X[0] + dR[(i * 3 + 1) * 3 + k] * X[1] +
                     dR[(i * 3 + 2) * 3 + k] * X[2];
        }
        for (r = 0; r < 2; ++r) {
            Jp[r][k] = dX[r][0] * dXc[0] + dX[r][1] * dXc[1] + dX[r][2] * dXc[2];
            Jp[r][3 + k] = dX[r][k];
        }
    }
}

zcal_status zcal_camera_project(const zcal_camera *cam, const zcal_pose *pose, const zcal_real X[3],
                                zcal_real uv[2], zcal_proj_jacobian *jac)
{
    zcal_real R[9], dR[27], Xc[3], out[2], dX[2][3];
    zcal_proj_jacobian J;
    zcal_lens_jac d;
    zcal_status st;
    unsigned i, r;
    if (cam == 0 || pose == 0 || X == 0 || uv == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zcal_camera_finite(cam) || !zcal_all_finite(pose->tvec, 3) || !zcal_all_finite(X, 3)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (!radius_ok(cam)) {
        return ZCAL_ERR_ARG;
    }
    st = zcal_rodrigues_to_matrix(pose->rvec, R, jac != 0 ? dR : 0);
    if (st != ZCAL_OK) {
        return st;
    }
    zcal_mat3_vec(R, X, Xc);
    for (i = 0; i < 3; ++i) {
        Xc[i] += pose->tvec[i];
    }
    if (Xc[2] > ZR(0) && beyond_valid(cam, Xc[0] / Xc[2], Xc[1] / Xc[2], ZR(0))) {
        return ZCAL_ERR_BEYOND_VALID_RADIUS;
    }
    if (jac == 0) {
        return project_core(cam, Xc, uv, 0, 0);
    }
    st = project_core(cam, Xc, out, &d, dX);
    if (st != ZCAL_OK) {
        return st;
    }
    for (r = 0; r < 2; ++r) {
        for (i = 0; i < ZCAL_NUM_INTRINSICS; ++i) {
            J.d_intr[r][i] = ZR(0);
        }
    }
    J.d_intr[0][ZCAL_P_FX] = d.xd;
    J.d_intr[0][ZCAL_P_CX] = ZR(1);
    J.d_intr[0][ZCAL_P_SKEW] = d.yd;
    J.d_intr[1][ZCAL_P_FY] = d.yd;
    J.d_intr[1][ZCAL_P_CY] = ZR(1);
    for (i = 0; i < 5; ++i) {
        J.d_intr[0][ZCAL_P_K1 + i] = cam->fx * d.dxk[i] + cam->skew * d.dyk[i];
        J.d_intr[1][ZCAL_P_K1 + i] = cam->fy * d.dyk[i];
    }
    pose_jacobian(dX, dR, X, J.d_pose);
    for (r = 0; r < 2; ++r) { /* dXc/dX = R */
        for (i = 0; i < 3; ++i) {
            J.d_point[r][i] = dX[r][0] * R[0 * 3 + i] + dX[r][1] * R[1 * 3 + i] +
                              dX[r][2] * R[2 * 3 + i];
        }
    }
    /* a finite point can still overflow the derivatives (huge coefficients) */
    if (!zcal_all_finite(&J.d_intr[0][0], 2u * ZCAL_NUM_INTRINSICS) ||
        !zcal_all_finite(&J.d_pose[0][0], 12u) || !zcal_all_finite(&J.d_point[0][0], 6u)) {
        return ZCAL_ERR_NONFINITE;
    }
    *jac = J;
    uv[0] = out[0];
    uv[1] = out[1];
    return ZCAL_OK;
}

zcal_status zcal_view_geom_init(const zcal_pose *pose, zcal_view_geom *g)
{
    unsigned i;
    if (!zcal_all_finite(pose->tvec, 3)) {
        return ZCAL_ERR_NONFINITE;
    }
    for (i = 0; i < 3; ++i) {
        g->t[i] = pose->tvec[i];
    }
    return zcal_rodrigues_to_matrix(pose->rvec, g->R, g->dR);
}

zcal_status zcal_pose_geom_init(const zcal_pose *pose, zcal_pose_geom *g)
{
    unsigned i;
    if (!zcal_all_finite(pose->tvec, 3)) {
        return ZCAL_ERR_NONFINITE;
    }
    for (i = 0; i < 3; ++i) {
        g->t[i] = pose->tvec[i];
    }
    return zcal_rodrigues_to_matrix(pose->rvec, g->R, 0);
}

zcal_status zcal_project_board(const zcal_camera *cam, const zcal_pose_geom *g, zcal_real X,
                               zcal_real Y, zcal_real uv[2])
{
    zcal_real Xc[3];
    unsigned i;
    for (i = 0; i < 3; ++i) {
        Xc[i] = g->R[i * 3 + 0] * X + g->R[i * 3 + 1] * Y + g->t[i];
    }
    return project_core(cam, Xc, uv, 0, 0);
}

zcal_status zcal_project_board_jac(const zcal_camera *cam, const zcal_view_geom *g, zcal_real X,
                                   zcal_real Y, zcal_real uv[2], zcal_board_jac *j)
{
    zcal_real Xc[3], dX[2][3];
    zcal_status st;
    unsigned i, k;
    for (i = 0; i < 3; ++i) {
        Xc[i] = g->R[i * 3 + 0] * X + g->R[i * 3 + 1] * Y + g->t[i];
    }
    st = project_core(cam, Xc, uv, &j->lens, dX);
    if (st != ZCAL_OK) {
        return st;
    }
    for (k = 0; k < 3; ++k) { /* dXc/drvec_k = dR/drvec_k (X, Y, 0); dXc/dt = I */
        const zcal_real c0 = g->dR[0 * 3 + k] * X + g->dR[1 * 3 + k] * Y;
        const zcal_real c1 = g->dR[3 * 3 + k] * X + g->dR[4 * 3 + k] * Y;
        const zcal_real c2 = g->dR[6 * 3 + k] * X + g->dR[7 * 3 + k] * Y;
        j->pu[k] = dX[0][0] * c0 + dX[0][1] * c1 + dX[0][2] * c2;
        j->pv[k] = dX[1][0] * c0 + dX[1][1] * c1 + dX[1][2] * c2;
        j->pu[3 + k] = dX[0][k];
        j->pv[3 + k] = dX[1][k];
    }
    return ZCAL_OK;
}

/* The projection both point calls share: Y = R X, the normalised point
 * (x, y) and iz = 1 / Zc in xyi, the lens Jacobian into D when not NULL.
 * Folded into each (ZCAL_ALWAYS_INLINE): a call per point costs the pose
 * about 5% of its instructions on the Cortex-M4F. */
static ZCAL_ALWAYS_INLINE zcal_status point_project(const zcal_camera *cam, const zcal_pose_geom *g,
                                 const zcal_real X[3], zcal_real uv[2], zcal_real Y[3],
                                 zcal_real xyi[3], zcal_real D[4])
{
    zcal_real p[2];
    unsigned i;
    for (i = 0; i < 3; ++i) {
        Y[i] = g->R[i * 3 + 0] * X[0] + g->R[i * 3 + 1] * X[1] + g->R[i * 3 + 2] * X[2];
    }
    if (!(Y[2] + g->t[2] > ZR(0))) {
        return zfinite(Y[2] + g->t[2]) ? ZCAL_ERR_BEHIND_CAMERA : ZCAL_ERR_NONFINITE;
    }
    xyi[2] = ZR(1) / (Y[2] + g->t[2]);
    xyi[0] = (Y[0] + g->t[0]) * xyi[2];
    xyi[1] = (Y[1] + g->t[1]) * xyi[2];
    zcal_distort_normalized(cam->dist, xyi[0], xyi[1], p, D);
    uv[0] = cam->fx * p[0] + cam->skew * p[1] + cam->cx;
    uv[1] = cam->fy * p[1] + cam->cy;
    return zfinite(uv[0]) && zfinite(uv[1]) ? ZCAL_OK : ZCAL_ERR_NONFINITE;
}

zcal_status zcal_project_point(const zcal_camera *cam, const zcal_pose_geom *g,
                               const zcal_real X[3], zcal_real uv[2])
{
    zcal_real Y[3], xyi[3];
    return point_project(cam, g, X, uv, Y, xyi, 0);
}

zcal_status zcal_project_point_local_jac(const zcal_camera *cam, const zcal_pose_geom *g,
                                         const zcal_real X[3], zcal_real uv[2], zcal_real pu[6],
                                         zcal_real pv[6])
{
    zcal_real Y[3], xyi[3], D[4], x, y, iz, a00, a01, a10, a11;
    const zcal_status st = point_project(cam, g, X, uv, Y, xyi, D);
    if (st != ZCAL_OK) {
        return st;
    }
    x = xyi[0];
    y = xyi[1];
    iz = xyi[2];
    /* d(u,v)/dXc = [[fx, s], [0, fy]] D iz [[1, 0, -x], [0, 1, -y]] (as project_core) */
    a00 = (cam->fx * D[0] + cam->skew * D[2]) * iz;
    a01 = (cam->fx * D[1] + cam->skew * D[3]) * iz;
    a10 = cam->fy * D[2] * iz;
    a11 = cam->fy * D[3] * iz;
    pu[3] = a00;
    pu[4] = a01;
    pu[5] = -(a00 * x + a01 * y);
    pv[3] = a10;
    pv[4] = a11;
    pv[5] = -(a10 * x + a11 * y);
    /* dXc/dw = -[Y]x, so du/dw = a_u^T (-[Y]x) = (Y x a_u)^T */
    pu[0] = Y[1] * pu[5] - Y[2] * pu[4];
    pu[1] = Y[2] * pu[3] - Y[0] * pu[5];
    pu[2] = Y[0] * pu[4] - Y[1] * pu[3];
    pv[0] = Y[1] * pv[5] - Y[2] * pv[4];
    pv[1] = Y[2] * pv[3] - Y[0] * pv[5];
    pv[2] = Y[0] * pv[4] - Y[1] * pv[3];
    return ZCAL_OK;
}

zcal_status zcal_camera_distort(const zcal_camera *cam, const zcal_real xy[2], zcal_real uv[2])
{
    zcal_real d[2], u, v;
    if (cam == 0 || xy == 0 || uv == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zcal_camera_finite(cam) || !zcal_all_finite(xy, 2)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (!radius_ok(cam)) {
        return ZCAL_ERR_ARG;
    }
    if (beyond_valid(cam, xy[0], xy[1], ZR(0))) {
        return ZCAL_ERR_BEYOND_VALID_RADIUS;
    }
    zcal_distort_normalized(cam->dist, xy[0], xy[1], d, 0);
    u = cam->fx * d[0] + cam->skew * d[1] + cam->cx;
    v = cam->fy * d[1] + cam->cy;
    if (!zfinite(u) || !zfinite(v)) {
        return ZCAL_ERR_NONFINITE;
    }
    uv[0] = u;
    uv[1] = v;
    return ZCAL_OK;
}

zcal_status zcal_camera_undistort_prepare(const zcal_camera *cam, zcal_real *lim2)
{
    if (!zcal_camera_finite(cam)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (!(zfabs(cam->fx) > ZR(0)) || !(zfabs(cam->fy) > ZR(0)) || !radius_ok(cam)) {
        return ZCAL_ERR_ARG;
    }
    *lim2 = ZR(0);
    if (cam->valid_radius > ZR(0)) {
        /* r L(r) at the valid radius, plus a margin for the tangential terms
         * (at most 3 (|p1| + |p2|) r^2 in either coordinate) */
        const zcal_real rdv = zcal_lens_radial(cam->dist, cam->valid_radius);
        const zcal_real tang = ZR(3) * (zfabs(cam->dist[2]) + zfabs(cam->dist[3])) *
                               cam->valid_radius * cam->valid_radius;
        *lim2 = zsq(rdv + tang);
    }
    return ZCAL_OK;
}

/* Newton on f(x, y) = distort(x, y) - (xd, yd), started at (xd, yd). With a
 * valid radius, a pixel the lens cannot reach inside it (distorted radius
 * beyond r L(r) at the valid radius, with a margin for the tangential terms
 * that Newton's own check below then settles: lim2 of
 * zcal_camera_undistort_prepare()) is refused before iterating, so Newton
 * never wanders onto the folded branch. The stop rule: a step below
 * ZCAL_TOL_STEP relative. Newton converges quadratically away from the fold,
 * so the point it returns is exact to rounding; at the fold itself (a
 * double root) it converges linearly with ratio 1/2 and the last step bounds
 * the error. */
zcal_status zcal_camera_undistort_one(const zcal_camera *cam, zcal_real lim2,
                                      const zcal_real uv[2], zcal_real xy[2])
{
    zcal_real td[2], x, y;
    unsigned it;
    if (!zcal_all_finite(uv, 2)) {
        return ZCAL_ERR_NONFINITE;
    }
    td[1] = (uv[1] - cam->cy) / cam->fy;
    td[0] = (uv[0] - cam->cx - cam->skew * td[1]) / cam->fx;
    if (cam->valid_radius > ZR(0) && !(td[0] * td[0] + td[1] * td[1] <= lim2)) {
        return ZCAL_ERR_BEYOND_VALID_RADIUS;
    }
    x = td[0];
    y = td[1];
    for (it = 0; it < (unsigned)ZCAL_UNDISTORT_MAX_ITER; ++it) {
        zcal_real d[2], D[4], det, ex, ey, dx, dy;
        zcal_distort_normalized(cam->dist, x, y, d, D);
        ex = d[0] - td[0];
        ey = d[1] - td[1];
        det = D[0] * D[3] - D[1] * D[2];
        if (!(zfabs(det) > ZCAL_REAL_EPS * (zfabs(D[0] * D[3]) + zfabs(D[1] * D[2])))) {
            return zfinite(det) ? ZCAL_ERR_SINGULAR : ZCAL_ERR_NO_CONVERGENCE;
        }
        dx = (D[3] * ex - D[1] * ey) / det;
        dy = (D[0] * ey - D[2] * ex) / det;
        x -= dx;
        y -= dy;
        if (!zfinite(x) || !zfinite(y)) {
            return ZCAL_ERR_NO_CONVERGENCE;
        }
        if (zfabs(dx) + zfabs(dy) <= ZCAL_TOL_STEP * (ZR(1) + zfabs(x) + zfabs(y))) {
            if (beyond_valid(cam, x, y, ZR(16) * ZCAL_REAL_EPS)) {
                return ZCAL_ERR_BEYOND_VALID_RADIUS;
            }
            xy[0] = x;
            xy[1] = y;
            return ZCAL_OK;
        }
    }
    return ZCAL_ERR_NO_CONVERGENCE;
}

/* A non-finite point is ZCAL_ERR_NONFINITE whatever the camera, as it always was. */
zcal_status zcal_camera_undistort(const zcal_camera *cam, const zcal_real uv[2], zcal_real xy[2])
{
    zcal_real lim2;
    zcal_status st;
    if (cam == 0 || uv == 0 || xy == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zcal_all_finite(uv, 2)) {
        return ZCAL_ERR_NONFINITE;
    }
    st = zcal_camera_undistort_prepare(cam, &lim2);
    if (st != ZCAL_OK) {
        return st;
    }
    return zcal_camera_undistort_one(cam, lim2, uv, xy);
}
