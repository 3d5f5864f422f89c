/**
 * @file zcal_pose.h
 * @brief Pose of a calibrated camera: where a target is, from its points.
 *
 * The equivalents of OpenCV's solvePnP (IPPE for a plane, an initialisation
 * then Levenberg-Marquardt for general points) in fixed memory: no workspace,
 * a stack frame independent of the number of points, both precisions.
 *
 * Planar target: the image points are undistorted (the camera's own valid
 * radius rule applies), a homography from the board plane to the undistorted
 * points gives both solutions of the planar ambiguity (IPPE, Collins and
 * Bartoli 2014), and each is refined by LM over the 6 pose parameters with the
 * full lens model, in pixels. The two are returned best first with their RMS:
 * a clear pose has a second solution far worse than the first, an ambiguous
 * one (a small or distant target, seen nearly head-on) has two that fit the
 * points almost equally well (ZCAL_POSE_AMBIGUOUS).
 *
 * The refinement follows the library's single LM policy (damping, step
 * acceptance and stop tests, shared with the calibration), and its 6 x 6
 * normal matrix gives the covariance of the pose.
 */
#ifndef ZCAL_POSE_H
#define ZCAL_POSE_H

#include "zcal.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A 3-D point (board or object units). */
typedef struct zcal_point3 {
    zcal_real x;
    zcal_real y;
    zcal_real z;
} zcal_point3;

/** Pose flag: refine from zcal_pose_options.guess only (one solution), as a
 *  tracker does from the previous frame's pose. */
#define ZCAL_POSE_USE_GUESS 0x01u

/** Result flag: the second planar solution fits nearly as well as the first
 *  (its RMS is at most zcal_pose_options.ambiguity_ratio times the best RMS,
 *  noise floor included): the points do not tell the two apart. */
#define ZCAL_POSE_AMBIGUOUS 0x01u

/** Solutions a pose call returns at most. */
#define ZCAL_POSE_MAX_SOLUTIONS 2u

/** Pose options. Start from zcal_pose_options_default(). */
typedef struct zcal_pose_options {
    uint32_t flags;           /**< ZCAL_POSE_* */
    zcal_pose guess;          /**< with ZCAL_POSE_USE_GUESS: the start */
    uint32_t max_iterations;  /**< LM iterations per solution, 1..ZCAL_LM_HARD_MAX_ITER
                                   (default ZCAL_POSE_DEFAULT_MAX_ITER) */
    zcal_real sigma;          /**< pixel noise for the covariance, pixels, >= 0; 0 (default):
                                   estimated from the residuals, sqrt(cost / (2n - 6)) */
    zcal_real ambiguity_ratio;/**< ZCAL_POSE_AMBIGUOUS threshold on RMS2 / RMS1, >= 1
                                   (default ZCAL_POSE_AMBIGUITY_RATIO) */
} zcal_pose_options;

/** One refined pose. */
typedef struct zcal_pose_solution {
    zcal_pose pose;           /**< board -> camera: Xc = R(rvec) X + tvec */
    zcal_real rms;            /**< sqrt(sum |e|^2 / n), pixels */
    zcal_real cov[36];        /**< 6 x 6 covariance of (rvec, tvec), row-major: rad^2,
                                   rad x board units, board units^2 */
    uint32_t iterations;      /**< LM iterations */
    zcal_stop_reason stop;    /**< why LM stopped */
} zcal_pose_solution;

/** Result of a pose call. */
typedef struct zcal_pose_result {
    zcal_pose_solution sol[ZCAL_POSE_MAX_SOLUTIONS]; /**< best (lowest RMS) first */
    uint32_t count;           /**< solutions in sol[]: 1 or 2 */
    uint32_t flags;           /**< ZCAL_POSE_AMBIGUOUS */
} zcal_pose_result;

/** @brief Fill defaults: no flags, ZCAL_POSE_DEFAULT_MAX_ITER, sigma from the
 *  residuals, ambiguity ratio ZCAL_POSE_AMBIGUITY_RATIO. */
void zcal_pose_options_default(zcal_pose_options *opt);

/**
 * @brief Pose of a planar target (board points on Z = 0) seen by a calibrated camera.
 *
 * Both IPPE solutions, each refined; a solution that puts a point behind the
 * camera, or whose refinement fails, is dropped (count 1). With
 * ZCAL_POSE_USE_GUESS only the guess is refined.
 *
 * @param[in]  cam    calibrated camera (fx, fy non-zero; valid_radius as the solver set it)
 * @param[in]  board  n board points (board units, Z = 0)
 * @param[in]  image  n pixel points, distorted (as detected)
 * @param[in]  n      4..ZCAL_MAX_POINTS_PER_VIEW
 * @param[in]  opt    options, or NULL for the defaults
 * @param[out] res    the solutions, best first (untouched on failure)
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_ARG (n too large, fx or fy zero,
 *         an option out of range); ZCAL_ERR_TOO_FEW_POINTS; ZCAL_ERR_NONFINITE;
 *         ZCAL_ERR_DUPLICATE_POINTS (every point at one place: points are not
 *         compared pair by pair, a repeated one is a repeated measurement);
 *         ZCAL_ERR_COLLINEAR (board points);
 *         ZCAL_ERR_EDGE_ON (undistorted image points collinear);
 *         ZCAL_ERR_BEYOND_VALID_RADIUS (an image point the lens model cannot
 *         undistort); ZCAL_ERR_DEGENERATE_VIEW (no homography);
 *         ZCAL_ERR_BEHIND_CAMERA (no solution has every point in front);
 *         ZCAL_ERR_NO_CONVERGENCE (no refinement converged within max_iterations);
 *         ZCAL_ERR_SINGULAR (the pose is not determined: covariance singular).
 */
ZCAL_NODISCARD zcal_status zcal_pose_planar(const zcal_camera *cam, const zcal_point2 *board,
                                            const zcal_point2 *image, uint32_t n,
                                            const zcal_pose_options *opt, zcal_pose_result *res);

/**
 * @brief Pose from general 3-D points seen by a calibrated camera.
 *
 * Coplanar points (the smallest spread of the points below ZCAL_TOL_COLLINEAR
 * of the largest) are solved as a plane, with both solutions; others by a
 * linear initialisation followed by the same refinement (one solution).
 *
 * @param[in]  cam    calibrated camera
 * @param[in]  object n object points (object units)
 * @param[in]  image  n pixel points, distorted
 * @param[in]  n      4..ZCAL_MAX_POINTS_PER_VIEW (6 when not coplanar)
 * @param[in]  opt    options, or NULL for the defaults
 * @param[out] res    the solutions, best first (untouched on failure)
 * @return the statuses of zcal_pose_planar(); ZCAL_ERR_COLLINEAR also when the
 *         object points are collinear; ZCAL_ERR_TOO_FEW_POINTS for 4 or 5
 *         points that are not coplanar.
 */
ZCAL_NODISCARD zcal_status zcal_pose_points(const zcal_camera *cam, const zcal_point3 *object,
                                            const zcal_point2 *image, uint32_t n,
                                            const zcal_pose_options *opt, zcal_pose_result *res);

#ifdef __cplusplus
}
#endif

#endif /* ZCAL_POSE_H */
