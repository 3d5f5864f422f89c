/* pose.h - private: what the pose files share (pose.c: the public calls and
 * the choice among solutions; pose_points.c: the point checks, the
 * normalisations and the undistortion pass; pose_dlt.c: the streamed DLT;
 * pose_ippe.c: the planar start; pose_init3d.c: the start for general
 * points; pose_lm.c: the refinement). docs/POSE.md describes the method. */
#ifndef ZCAL_POSE_PRIV_H
#define ZCAL_POSE_PRIV_H

#include "linalg.h"
#include "zcal_math.h"
#include "zcal_pose.h"

/* The points of one pose problem: board points on Z = 0, or object points;
 * coplanar object points also carry the frame of their plane, in which they
 * are solved as a board: plane coordinates q = E (p - org), E's rows e1, e2
 * (in the plane) and e3 = e1 x e2 (its normal). */
typedef struct zcal_pose_src {
    const zcal_point2 *board;  /* planar problem, or NULL */
    const zcal_point3 *object; /* general problem, or NULL */
    const zcal_point2 *image;  /* pixels, distorted */
    uint32_t n;
    int plane;                 /* object points with a plane frame */
    zcal_real org[3];
    zcal_real E[9];
} zcal_pose_src;

/* Model point i (board points get Z = 0). */
static inline void zcal_pose_src_model(const zcal_pose_src *s, uint32_t i, zcal_real X[3])
{
    if (s->board != 0) {
        X[0] = s->board[i].x;
        X[1] = s->board[i].y;
        X[2] = ZR(0);
    } else {
        X[0] = s->object[i].x;
        X[1] = s->object[i].y;
        X[2] = s->object[i].z;
    }
}

/* Plane coordinates of point i: the board point, or (e1, e2) . (p - org). */
static inline void zcal_pose_src_plane(const zcal_pose_src *s, uint32_t i, zcal_real q[2])
{
    if (s->board != 0) {
        q[0] = s->board[i].x;
        q[1] = s->board[i].y;
    } else {
        const zcal_real d0 = s->object[i].x - s->org[0];
        const zcal_real d1 = s->object[i].y - s->org[1];
        const zcal_real d2 = s->object[i].z - s->org[2];
        q[0] = s->E[0] * d0 + s->E[1] * d1 + s->E[2] * d2;
        q[1] = s->E[3] * d0 + s->E[4] * d1 + s->E[5] * d2;
    }
}

/* Hartley-style normalisations of a problem: the model side (plane
 * coordinates when solved as a plane, else 3-D) centred on its centroid m
 * and scaled by sm; the image side, in normalised camera coordinates from the
 * linear inverse of the camera matrix (lens ignored: a normalisation needs no
 * accuracy), centred on mi and scaled by si. */
typedef struct zcal_pose_norm {
    zcal_real m[3], sm;
    zcal_real mi[2], si;
    zcal_real scale; /* largest |pixel coordinate|, at least 1: the rounding scale of the cost */
} zcal_pose_norm;

/* RMS of pixel residuals at the rounding floor of pixel coordinates of
 * magnitude scale: two fits at or below it are both exact. */
#define ZCAL_POSE_RMS_FLOOR(scale) (ZR(8) * ZCAL_REAL_EPS * (scale))

/* What the undistortion pass streams into the DLT factors (pose_dlt.c):
 * the block size m of the unknown rows. */
#define ZCAL_POSE_DLT_NONE 0u  /* nothing (a guess is refined) */
#define ZCAL_POSE_DLT_PLANE 3u /* the homography, rows acting on (X, Y, 1) */
#define ZCAL_POSE_DLT_SPACE 4u /* [R | t], rows acting on (X, Y, Z, 1) */

/* Reals of the DLT factor for block size m: a 3m x 3m triangle, packed
 * (linalg.h: ZCAL_TRI_REALS). */
#define ZCAL_POSE_DLT_REALS(m) (3u * (m) * (3u * (m) + 1u) / 2u)

/* Clear the factor; fold in one correspondence (the normalised model point
 * P, of which the first m - 1 values are used, and image point x); solve for
 * the 3m unknowns h (rows h1, h2, h3) from it (ZCAL_ERR_NONFINITE when it is
 * not finite, ZCAL_ERR_DEGENERATE_VIEW when it does not determine h). */
void zcal_pose_dlt_reset(zcal_real *F, unsigned m);
void zcal_pose_dlt_add(zcal_real *F, unsigned m, const zcal_real P[3], const zcal_real x[2]);
zcal_status zcal_pose_dlt_solve(const zcal_real *F, unsigned m, zcal_real *h);

/* Finite values, the normalisations, duplicates, and (solved as a plane)
 * collinear plane points (ZCAL_ERR_COLLINEAR) or all but one collinear
 * (ZCAL_ERR_DEGENERATE_VIEW), in that order (pose_points.c). */
zcal_status zcal_pose_prepare(const zcal_camera *cam, const zcal_pose_src *s, int as_plane,
                              zcal_pose_norm *nm);

/* Centroid and scatter of object points, the plane frame of coplanar ones
 * (s->plane set), ZCAL_ERR_COLLINEAR for collinear ones (pose_points.c). */
zcal_status zcal_pose_find_plane(zcal_pose_src *s);

/* Sums over the points of a plane for the least-squares translation of a
 * given rotation (pose_ippe.c): with x the undistorted normalised image
 * point, r2 = |x|^2 and P the normalised plane point, in this order
 * sum x0, x1, r2, P0, P1, x0 P0, x0 P1, x1 P0, x1 P1, r2 P0, r2 P1. */
typedef struct zcal_pose_tsums {
    zcal_real v[11];
} zcal_pose_tsums;

/* One pass over the points: each image point undistorted once (the valid-
 * radius rule), its DLT rows (dlt: ZCAL_POSE_DLT_*) folded into the factors
 * F, the translation sums of a plane into ts (when not NULL), and the spread
 * of the undistorted points judged (edge-on). */
zcal_status zcal_pose_undistort_pass(const zcal_camera *cam, const zcal_pose_src *s,
                                     const zcal_pose_norm *nm, unsigned dlt, zcal_real *F,
                                     zcal_pose_tsums *ts);

/* The two IPPE starts from the homography's DLT factors and the
 * translation sums, in the model frame (pose_ippe.c). */
zcal_status zcal_pose_ippe(const zcal_real *F, const zcal_pose_tsums *ts, const zcal_pose_src *s,
                           const zcal_pose_norm *nm, zcal_pose start[2]);

/* The start of general points from the factors of their [R | t] DLT
 * (pose_init3d.c). */
zcal_status zcal_pose_dlt3d(const zcal_real *F, const zcal_pose_norm *nm, zcal_pose *start);

/* The 6 x 6 normal matrices are kept as packed lower triangles
 * (ZCAL_TRI_LOWER, 21 reals): two and the basin's are live on the pose's
 * deepest stack path, and the upper triangles would add 360 bytes in
 * double. */
#define ZCAL_POSE_TRI_REALS ZCAL_TRI_REALS(6u)

/* Normal equations of the pose at one state: N = J^T J (packed lower
 * triangle), g = J^T e (e = observed - projected pixels), cost = |e|^2. */
typedef struct zcal_pose_normal {
    zcal_real N[ZCAL_POSE_TRI_REALS];
    zcal_real g[6];
    zcal_real cost;
    int complete; /* 0: the pass stopped once the cost reached its bound */
} zcal_pose_normal;

/* The normal equations at pose (pose_lm.c). The pass stops early
 * (complete = 0) once the partial cost reaches bound: a trial that cannot be
 * accepted costs only part of a pass. ZCAL_ERR_BEHIND_CAMERA when a point is
 * on or behind the camera plane. */
zcal_status zcal_pose_normal_pass(const zcal_camera *cam, const zcal_pose_src *s,
                                  const zcal_pose *pose, zcal_real bound, zcal_pose_normal *o);

/* The minimum a first refinement reached, for the refinement of a second
 * start: x, the normal matrix N there and the cost. x points at the pose of
 * the first solution, which stays where that refinement wrote it while the
 * second runs (a copy would be 48 more bytes on the deepest stack path). */
typedef struct zcal_pose_basin {
    const zcal_pose *x;
    zcal_real N[ZCAL_POSE_TRI_REALS]; /* packed lower triangle */
    zcal_real cost;
    int set;    /* filled by a successful refinement */
    int merged; /* the second refinement entered this basin (its run stopped) */
} zcal_pose_basin;

/* LM over the 6 pose parameters from start (its normal equations made
 * first), in pixels with the full lens model (pose_lm.c); scale is the
 * problem's rounding scale (zcal_pose_norm.scale); out gets the pose, RMS,
 * covariance, iterations and stop reason, and is written only on success.
 * ZCAL_ERR_NO_CONVERGENCE at max_iterations, ZCAL_ERR_SINGULAR when the
 * covariance is. With basin->set, the run stops as soon as it enters that
 * basin (basin->merged = 1, ZCAL_OK, out not filled); otherwise a success
 * fills basin. */
zcal_status zcal_pose_refine(const zcal_camera *cam, const zcal_pose_src *s, zcal_real scale,
                             const zcal_pose_options *opt,
                             const zcal_pose *start, zcal_pose_basin *basin,
                             zcal_pose_solution *out);

/* The cost at pose alone (the same value as the normal pass's, bit for bit;
 * pose_lm.c), for ordering the starts without holding their normal
 * equations; it stops once the sum reaches bound (*cost is then at least
 * bound). The statuses of zcal_pose_normal_pass(). */
zcal_status zcal_pose_cost(const zcal_camera *cam, const zcal_pose_src *s, const zcal_pose *pose,
                           zcal_real bound, zcal_real *cost);

#endif /* ZCAL_POSE_PRIV_H */
