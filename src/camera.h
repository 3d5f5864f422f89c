/* camera.h - private: fast projection of board points for the solvers. */
#ifndef ZCAL_CAMERA_H
#define ZCAL_CAMERA_H

#include "zcal_math.h"

/* A pose prepared for projecting many points: R, dR/drvec, t, for the
 * board-point Jacobian of the session's LM (zcal_project_board_jac). */
typedef struct zcal_view_geom {
    zcal_real R[9];
    zcal_real dR[27]; /* dR[i*3+k] = dR_i / drvec_k */
    zcal_real t[3];
} zcal_view_geom;

zcal_status zcal_view_geom_init(const zcal_pose *pose, zcal_view_geom *g);

/* The same without dR, for projections without a pose Jacobian and those
 * whose pose Jacobian is taken in a rotation increment
 * (zcal_project_point_local_jac): 216 bytes less on the stack in double. */
typedef struct zcal_pose_geom {
    zcal_real R[9];
    zcal_real t[3];
} zcal_pose_geom;

zcal_status zcal_pose_geom_init(const zcal_pose *pose, zcal_pose_geom *g);

/* Every member of cam finite (valid_radius included). */
int zcal_camera_finite(const zcal_camera *cam);

/* The image centre in pixels ((0, 0) = centre of the top-left pixel), and
 * the half-diagonal of the image. */
static inline void zcal_image_centre(uint32_t width, uint32_t height, zcal_real *cx, zcal_real *cy)
{
    *cx = ZR(0.5) * ((zcal_real)width - ZR(1));
    *cy = ZR(0.5) * ((zcal_real)height - ZR(1));
}

static inline zcal_real zcal_image_half_diagonal(uint32_t width, uint32_t height)
{
    return ZR(0.5) * zsqrt(zsq((zcal_real)width) + zsq((zcal_real)height));
}

/* The 10-vector fx fy cx cy skew k1 k2 p1 p2 k3 (ZCAL_P_* order) of a camera,
 * and back; from_vec sets valid_radius to 0 (not limited). In camera_vec.c,
 * so that code which needs only these (the blob reader) links nothing else. */
void zcal_camera_to_vec(const zcal_camera *c, zcal_real x[ZCAL_NUM_INTRINSICS]);
void zcal_camera_from_vec(const zcal_real x[ZCAL_NUM_INTRINSICS], zcal_camera *c);

/* Project the board point (X, Y, 0) to uv. ZCAL_ERR_BEHIND_CAMERA when
 * Zc <= 0, ZCAL_ERR_NONFINITE on overflow. */
zcal_status zcal_project_board(const zcal_camera *cam, const zcal_pose_geom *g, zcal_real X,
                               zcal_real Y, zcal_real uv[2]);

/* The Jacobian of one board point in the structured form the LM
 * accumulates (the intrinsics Jacobian has fixed zeros and ones:
 * du/d(fx, cx, skew) = (xd, 1, yd), dv/d(fy, cy) = (yd, 1), and the
 * distortion columns are fx dxk + skew dyk and fy dyk). */
typedef struct zcal_lens_jac {
    zcal_real xd, yd;   /* distorted normalised coordinates */
    zcal_real dxk[5];   /* dxd / d(k1 k2 p1 p2 k3) */
    zcal_real dyk[5];   /* dyd / d(k1 k2 p1 p2 k3) */
} zcal_lens_jac;

typedef struct zcal_board_jac {
    zcal_lens_jac lens; /* written in place by the projection (no copy on its stack) */
    zcal_real pu[6];    /* du / d(rvec, tvec) */
    zcal_real pv[6];    /* dv / d(rvec, tvec) */
} zcal_board_jac;

/* Project the board point (X, Y, 0) and fill the structured Jacobian. */
zcal_status zcal_project_board_jac(const zcal_camera *cam, const zcal_view_geom *g, zcal_real X,
                                   zcal_real Y, zcal_real uv[2], zcal_board_jac *j);

/* zcal_camera_undistort() in two parts, so that a batch checks the camera
 * once. prepare: the camera checks (ZCAL_ERR_NONFINITE, then ZCAL_ERR_ARG)
 * and lim2, the squared distorted normalised radius beyond which a pixel is
 * refused before iterating (0 when valid_radius is 0: not used). one: the
 * rest for one pixel, given a camera prepare accepted (ZCAL_ERR_NONFINITE for
 * a non-finite pixel, then the statuses of zcal_camera_undistort()). */
zcal_status zcal_camera_undistort_prepare(const zcal_camera *cam, zcal_real *lim2);
zcal_status zcal_camera_undistort_one(const zcal_camera *cam, zcal_real lim2,
                                      const zcal_real uv[2], zcal_real xy[2]);

/* Project the point X (model frame, any Z): the pixels of
 * zcal_project_point_local_jac() bit for bit, without its Jacobian. */
zcal_status zcal_project_point(const zcal_camera *cam, const zcal_pose_geom *g,
                               const zcal_real X[3], zcal_real uv[2]);

/* Project the point X (model frame, any Z) and fill the rows pu, pv of
 * d(u, v) / d(w, tvec) for the pose perturbed as R <- exp([w]x) R,
 * t <- t + dt (a rotation increment on the left, in the camera frame):
 * du/dw = Y x a_u with Y = R X and a_u = du/dXc, du/dt = a_u (likewise v).
 * Cheaper than the Rodrigues chain per point; the pose refinement turns the
 * sums into rvec coordinates once per pass. g->dR is not needed. Statuses of
 * zcal_project_board(). */
zcal_status zcal_project_point_local_jac(const zcal_camera *cam, const zcal_pose_geom *g,
                                         const zcal_real X[3], zcal_real uv[2], zcal_real pu[6],
                                         zcal_real pv[6]);

/* Lens map on normalised coordinates: (x, y) -> (xd, yd), and its 2x2
 * Jacobian D (row-major) when D is not NULL. */
void zcal_distort_normalized(const zcal_real dist[5], zcal_real x, zcal_real y, zcal_real xd[2],
                             zcal_real D[4]);

#endif /* ZCAL_CAMERA_H */
