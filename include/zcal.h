/**
 * @file zcal.h
 * @brief zcal: fixed-memory camera calibration (Zhang's method) in C99.
 *
 * Conventions (OpenCV-compatible, see docs/DESIGN.md section 2):
 *  - pixels: u right, v down, (0,0) is the centre of the top-left pixel;
 *  - pose: Xc = R X + t, R carried as a Rodrigues vector (rvec, radians);
 *  - distortion: Brown-Conrady in OpenCV order k1 k2 p1 p2 k3;
 *  - intrinsics: u = fx xd + skew yd + cx, v = fy yd + cy.
 *
 * Every function that can fail returns a zcal_status (ZCAL_OK = 0, errors
 * negative). Outputs are written only on success. No function allocates,
 * and none keeps state outside the objects the caller passes in. The status
 * policy (what each status means, what a failed call leaves) is
 * docs/DESIGN.md section 7; the workspace layout, section 4.
 *
 * Precision: built with ZCAL_REAL_FLOAT everything is float32. Its domain,
 * tested in both precisions (tests/test_session_rules.c, 640 x 480, 12 views,
 * 0.2 px noise, 10 scenes each): focal lengths up to 4000 px (6.25 times the
 * image width, a 9.1 degree field of view) and board squares from 1e-6 to
 * 1e12 units solve, within 6 standard deviations of the truth. Narrower
 * fields of view lose the intrinsics to rounding in the Schur complement
 * (the poses explain almost all of a focal change): there float may return
 * ZCAL_ERR_PARALLEL_VIEWS where double succeeds. Use the double build for
 * telephoto lenses.
 */
#ifndef ZCAL_H
#define ZCAL_H

#include <stddef.h>
#include <stdint.h>

#include "zcal_config.h"

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__) || defined(__clang__)
#define ZCAL_NODISCARD __attribute__((warn_unused_result))
#else
#define ZCAL_NODISCARD
#endif

/* ========================================================================== */
/* Status codes                                                                */
/* ========================================================================== */

/** Status of every fallible zcal call. Names are stable; so are the values. */
typedef enum zcal_status {
    ZCAL_OK = 0,                      /**< success */
    ZCAL_ERR_NULL = -1,               /**< a required pointer is NULL */
    ZCAL_ERR_ARG = -2,                /**< an argument is outside its documented range */
    ZCAL_ERR_WORKSPACE_TOO_SMALL = -3,/**< workspace shorter than ZCAL_WORKSPACE_BYTES() */
    ZCAL_ERR_NONFINITE = -4,          /**< an input value is NaN or infinite */
    ZCAL_ERR_TOO_FEW_POINTS = -5,     /**< fewer than 4 points in a view */
    ZCAL_ERR_DUPLICATE_POINTS = -6,   /**< two points of a view coincide */
    ZCAL_ERR_COLLINEAR = -7,          /**< the board points of a view are (nearly) collinear */
    ZCAL_ERR_EDGE_ON = -8,            /**< the image points are collinear: board seen edge-on */
    ZCAL_ERR_OUTSIDE_IMAGE = -9,      /**< an image point lies outside the image */
    ZCAL_ERR_DEGENERATE_VIEW = -10,   /**< the view does not determine a homography */
    ZCAL_ERR_BEHIND_CAMERA = -11,     /**< a point lies on or behind the camera plane */
    ZCAL_ERR_TOO_MANY_VIEWS = -12,    /**< the session already holds max_views views */
    ZCAL_ERR_TOO_FEW_VIEWS = -13,     /**< too few views for the chosen model */
    ZCAL_ERR_PARALLEL_VIEWS = -14,    /**< board planes (nearly) parallel: intrinsics not determined */
    ZCAL_ERR_PURE_TRANSLATION = -15,  /**< views differ by a translation only: intrinsics not determined */
    ZCAL_ERR_NO_CONVERGENCE = -16,    /**< an iteration reached its bound without converging */
    ZCAL_ERR_SINGULAR = -17,          /**< a linear system was numerically singular */
    ZCAL_ERR_DISTORTION_NOT_INVERTIBLE = -18, /**< the fitted distortion folds the image */
    ZCAL_ERR_STATE = -19,             /**< session not initialised, or call out of order */
    ZCAL_ERR_TOO_MANY_OUTLIERS = -20, /**< robust mode rejected too much to go on */
    ZCAL_ERR_BLOB_SIZE = -21,         /**< stored calibration: wrong length */
    ZCAL_ERR_BLOB_MAGIC = -22,        /**< stored calibration: not a zcal blob */
    ZCAL_ERR_BLOB_VERSION = -23,      /**< stored calibration: unknown format version */
    ZCAL_ERR_BLOB_CRC = -24,          /**< stored calibration: checksum mismatch */
    ZCAL_ERR_BLOB_CONTENT = -25,      /**< stored calibration: checksum fine, fields invalid */
    ZCAL_ERR_BEYOND_VALID_RADIUS = -26, /**< a point lies beyond the camera's valid_radius, where
                                             the lens model folds and gives no true answer */
    ZCAL_ERR_CORRUPT = -27,           /**< the session or its workspace holds what zcal never
                                           writes there (a count, flag or stored value): it was
                                           changed from outside the library */
    ZCAL_ERR_OPTIONS_MISMATCH = -28,  /**< zcal_calib_refine() given ZCAL_FLAG_USE_GUESS with a
                                           guess the session's estimate did not start from */
    ZCAL_ERR_NOT_BUILT = -29,         /**< the call needs a stage this build compiled out
                                           (a ZCAL_WITH_* knob of zcal_config.h set to 0) */
    ZCAL_ERR_FLASH_GEOMETRY = -30,    /**< store: the zcal_flash geometry is invalid (unit, erase
                                           block, slot placement or size; zcal_store.h) */
    ZCAL_ERR_FLASH_IO = -31,          /**< store: a flash callback reported a failure */
    ZCAL_ERR_FLASH_VERIFY = -32,      /**< store: the flash did not read back as erased or
                                           programmed (worn or stuck bits) */
    ZCAL_ERR_STORE_EMPTY = -33,       /**< store: both slots empty, nothing was ever saved */
    ZCAL_ERR_STORE_CORRUPT = -34,     /**< store: no slot holds a valid record, and one is not
                                           empty (an interrupted first save, or damaged flash) */
    ZCAL_STATUS_FORCE_INT32 = 0x7FFFFFFF /**< not a status: keeps the enum int-sized under
                                              -fshort-enums (arm-none-eabi's default ABI) */
} zcal_status;

/** Number of distinct status codes (0 down to the last error). */
#define ZCAL_STATUS_COUNT 35

/**
 * @brief Name of a status code ("ZCAL_OK", "ZCAL_ERR_COLLINEAR", ...).
 * @param[in] st any value
 * @return a static string; "ZCAL_ERR_UNKNOWN" for values outside the enum.
 */
const char *zcal_status_str(zcal_status st);

/** @brief One-line English description of a status code (static string); the
 *  name instead when built with ZCAL_STATUS_MESSAGES 0. */
const char *zcal_status_message(zcal_status st);

/* ========================================================================== */
/* Camera model                                                                */
/* ========================================================================== */

/** Distortion model: which of k1 k2 p1 p2 k3 are estimated (the rest stay 0). */
typedef enum zcal_dist_model {
    ZCAL_DIST_NONE = 0,       /**< pinhole only */
    ZCAL_DIST_K1 = 1,         /**< k1 */
    ZCAL_DIST_K1K2 = 2,       /**< k1 k2 */
    ZCAL_DIST_K1K2P1P2 = 4,   /**< k1 k2 p1 p2 */
    ZCAL_DIST_K1K2P1P2K3 = 5, /**< k1 k2 p1 p2 k3 (OpenCV's default) */
    ZCAL_DIST_FORCE_INT32 = 0x7FFFFFFF /**< not a model: int-sized enum on every ABI */
} zcal_dist_model;

/**
 * Pinhole camera with skew and Brown-Conrady distortion.
 *
 * valid_radius bounds the domain of the lens model. A polynomial lens fitted
 * to data is only trustworthy where r (1 + k1 r^2 + k2 r^4 + k3 r^6) still
 * increases with the undistorted radius r: beyond its first maximum (the
 * fold) two different rays map to the same pixel, and projection or
 * undistortion there gives a plausible but wrong answer. The solver sets
 * valid_radius to that fold radius (at most ZCAL_VALID_RADIUS_MAX);
 * zcal_camera_project(), zcal_camera_distort() and zcal_camera_undistort()
 * refuse a point beyond it with ZCAL_ERR_BEYOND_VALID_RADIUS. 0 means "not
 * limited", which is what a camera written by hand (trailing member left out
 * of an initialiser) gets. The radius is judged on the radial terms; the
 * tangential terms are small enough in practice not to move the fold.
 */
typedef struct zcal_camera {
    zcal_real fx;      /**< focal length along u, pixels */
    zcal_real fy;      /**< focal length along v, pixels */
    zcal_real cx;      /**< principal point u, pixels */
    zcal_real cy;      /**< principal point v, pixels */
    zcal_real skew;    /**< Zhang's gamma, pixels (0 unless estimated) */
    zcal_real dist[5]; /**< k1 k2 p1 p2 k3 (dimensionless) */
    zcal_real valid_radius; /**< undistorted normalised radius |(Xc/Zc, Yc/Zc)| within which the
                                 lens model holds; 0 = not limited; >= 0 */
} zcal_camera;

/** Index of each intrinsic parameter in the 10-vector (fx fy cx cy skew k1 k2 p1 p2 k3). */
enum {
    ZCAL_P_FX = 0, ZCAL_P_FY, ZCAL_P_CX, ZCAL_P_CY, ZCAL_P_SKEW,
    ZCAL_P_K1, ZCAL_P_K2, ZCAL_P_P1, ZCAL_P_P2, ZCAL_P_K3,
    ZCAL_NUM_INTRINSICS /* = 10 */
};

/** Board pose: Xc = R(rvec) X + tvec. */
typedef struct zcal_pose {
    zcal_real rvec[3]; /**< Rodrigues vector, radians */
    zcal_real tvec[3]; /**< translation, board units */
} zcal_pose;

/** A 2-D point: board-plane coordinates (board units) or pixels. */
typedef struct zcal_point2 {
    zcal_real x;
    zcal_real y;
} zcal_point2;

/** Jacobian of one projection: rows u, v. */
typedef struct zcal_proj_jacobian {
    zcal_real d_intr[2][ZCAL_NUM_INTRINSICS]; /**< d(u,v)/d(fx fy cx cy skew k1 k2 p1 p2 k3) */
    zcal_real d_pose[2][6];                   /**< d(u,v)/d(rvec, tvec) */
    zcal_real d_point[2][3];                  /**< d(u,v)/d(X, Y, Z) */
} zcal_proj_jacobian;

/**
 * @brief Project a 3-D point through a pose and camera.
 * @param[in]  cam   camera (distortion applied as given, all five terms)
 * @param[in]  pose  board pose
 * @param[in]  X     point in board coordinates (board units)
 * @param[out] uv    pixel coordinates
 * @param[out] jac   analytic Jacobian, or NULL
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_NONFINITE (input or result not
 *         finite); ZCAL_ERR_ARG (cam->valid_radius negative);
 *         ZCAL_ERR_BEHIND_CAMERA (Zc not positive);
 *         ZCAL_ERR_BEYOND_VALID_RADIUS (the point's undistorted radius
 *         exceeds cam->valid_radius).
 */
ZCAL_NODISCARD zcal_status zcal_camera_project(const zcal_camera *cam, const zcal_pose *pose,
                                               const zcal_real X[3], zcal_real uv[2],
                                               zcal_proj_jacobian *jac);

/**
 * @brief Apply the lens model to normalised coordinates: (x, y) -> pixels.
 * @param[in]  cam camera
 * @param[in]  xy  undistorted normalised coordinates (Xc/Zc, Yc/Zc)
 * @param[out] uv  pixels
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_NONFINITE; ZCAL_ERR_ARG
 *         (cam->valid_radius negative); ZCAL_ERR_BEYOND_VALID_RADIUS (|xy|
 *         exceeds cam->valid_radius).
 */
ZCAL_NODISCARD zcal_status zcal_camera_distort(const zcal_camera *cam, const zcal_real xy[2],
                                               zcal_real uv[2]);

/**
 * @brief Invert the lens model: pixels -> undistorted normalised coordinates.
 *
 * Newton's method on the 2x2 distortion map, started at the distorted
 * coordinates, at most ZCAL_UNDISTORT_MAX_ITER iterations. With a valid
 * radius set, a pixel whose distorted radius lies beyond the one the lens
 * reaches at valid_radius, or whose solution lies beyond valid_radius, is
 * refused: there the model has no unique inverse.
 * @param[in]  cam camera (fx, fy must be non-zero)
 * @param[in]  uv  pixels
 * @param[out] xy  normalised coordinates (x, y) with distortion removed
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_NONFINITE; ZCAL_ERR_ARG (fx or
 *         fy zero, or valid_radius negative); ZCAL_ERR_SINGULAR (the map
 *         folds at this point); ZCAL_ERR_NO_CONVERGENCE;
 *         ZCAL_ERR_BEYOND_VALID_RADIUS.
 */
ZCAL_NODISCARD zcal_status zcal_camera_undistort(const zcal_camera *cam, const zcal_real uv[2],
                                                 zcal_real xy[2]);

/**
 * @brief Valid radius of a lens: where r (1 + k1 r^2 + k2 r^4 + k3 r^6) stops increasing.
 *
 * The smallest r > 0 with 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6 <= 0, found by a
 * scan in steps of ZCAL_VALID_RADIUS_MAX / 1024 and bisection; when there is
 * none up to ZCAL_VALID_RADIUS_MAX, that bound. The solver stores this in
 * zcal_camera.valid_radius; call it to give a hand-made camera the same guard.
 * @param[in]  cam    camera (only dist[0], dist[1], dist[4] are used)
 * @param[out] r      undistorted normalised radius, in (0, ZCAL_VALID_RADIUS_MAX]
 * @param[out] rd     distorted normalised radius it maps to, r L(r), or NULL
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_NONFINITE (a coefficient not
 *         finite, or r L(r) overflows: coefficients beyond any lens).
 */
ZCAL_NODISCARD zcal_status zcal_camera_valid_radius(const zcal_camera *cam, zcal_real *r,
                                                    zcal_real *rd);

/* ========================================================================== */
/* Rotations                                                                   */
/* ========================================================================== */

/**
 * @brief Rodrigues vector -> rotation matrix.
 * @param[in]  rvec    rotation vector, radians (any length)
 * @param[out] R       3x3 row-major rotation
 * @param[out] dR      27 values, dR[9*0..]: dR[i*3 + k] = d R[i] / d rvec[k]
 *                     (R flattened row-major, 9x3), or NULL
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_NONFINITE.
 */
ZCAL_NODISCARD zcal_status zcal_rodrigues_to_matrix(const zcal_real rvec[3], zcal_real R[9],
                                                    zcal_real dR[27]);

/**
 * @brief Rotation matrix -> Rodrigues vector (angle in [0, pi]).
 * @param[in]  R     3x3 row-major rotation (checked: |R^T R - I| small, det > 0)
 * @param[out] rvec  rotation vector, radians
 * @param[out] drdR  27 values: drdR[k*9 + i] = d rvec[k] / d R[i], or NULL
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_NONFINITE; ZCAL_ERR_ARG (not a
 *         rotation); ZCAL_ERR_SINGULAR (Jacobian asked for at an angle
 *         within 1e-3 rad of pi, where it is unbounded).
 */
ZCAL_NODISCARD zcal_status zcal_rodrigues_from_matrix(const zcal_real R[9], zcal_real rvec[3],
                                                      zcal_real drdR[27]);

/* ========================================================================== */
/* Homography                                                                  */
/* ========================================================================== */

/** Diagnostics of one homography estimate. */
typedef struct zcal_homography_info {
    uint32_t svd_sweeps;     /**< Jacobi sweeps of the DLT SVD */
    uint32_t ml_iterations;  /**< LM iterations of the maximum-likelihood refinement (0 in a
                                  build with ZCAL_WITH_HOMOGRAPHY_ML 0) */
    zcal_real rcond;         /**< sigma_8 / sigma_1 of the normalised DLT (0..1, larger is better) */
    zcal_real rms;           /**< image RMS of the final H, pixels */
} zcal_homography_info;

/**
 * @brief Homography board -> image by normalised DLT and ML refinement.
 *
 * Points are centred and scaled (Hartley) on both sides, the 2n x 9 DLT
 * system is folded row by row into a 9x9 triangular factor by Givens
 * rotations (memory does not grow with n), its null vector comes from a
 * one-sided Jacobi SVD, and Levenberg-Marquardt then minimises the image
 * error (not in a build with ZCAL_WITH_HOMOGRAPHY_ML 0, zcal_config.h: the
 * DLT's H is then the answer, and ZCAL_ERR_NO_CONVERGENCE comes only from
 * the SVD). H maps (X, Y, 1) to (u, v, 1) up to scale and is scaled so that
 * H[8] = 1, unless the board origin lies (nearly) on the vanishing line
 * (w = H[6] X + H[7] Y + H[8] at the origin below 1e-3 of its largest
 * value over the points): then |H| = 1.
 *
 * @param[in]  board  n board points (board units)
 * @param[in]  image  n pixel points
 * @param[in]  n      number of points, 4..ZCAL_MAX_POINTS_PER_VIEW
 * @param[out] H      3x3 row-major
 * @param[out] info   diagnostics, or NULL
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_ARG (n too large);
 *         ZCAL_ERR_TOO_FEW_POINTS; ZCAL_ERR_NONFINITE;
 *         ZCAL_ERR_DUPLICATE_POINTS; ZCAL_ERR_COLLINEAR (board points);
 *         ZCAL_ERR_EDGE_ON (image points collinear);
 *         ZCAL_ERR_DEGENERATE_VIEW (H not determined: all points but one
 *         collinear on either side, a rank-deficient DLT, or a board point
 *         mapped to or beyond infinity); ZCAL_ERR_NO_CONVERGENCE.
 */
ZCAL_NODISCARD zcal_status zcal_homography_estimate(const zcal_point2 *board,
                                                    const zcal_point2 *image, uint32_t n,
                                                    zcal_real H[9], zcal_homography_info *info);

/* ========================================================================== */
/* Zhang's closed form, extrinsics, linear radial distortion                   */
/* ========================================================================== */

/** Option flags (zcal_options.flags and the closed-form calls). */
#define ZCAL_FLAG_SKEW 0x01u                /**< estimate skew (Zhang's gamma) */
/** Keep fx/fy fixed: at guess.fx / guess.fy when both are positive, else at 1 (USE_GUESS not needed). */
#define ZCAL_FLAG_FIX_ASPECT 0x02u
/** Keep cx, cy fixed: at guess.cx, guess.cy unless both are 0, else at the image centre
 *  ((width - 1) / 2, (height - 1) / 2), as OpenCV does (USE_GUESS not needed). */
#define ZCAL_FLAG_FIX_PRINCIPAL_POINT 0x04u
#define ZCAL_FLAG_USE_GUESS 0x08u           /**< start from zcal_options.guess, skip the closed form */
/** Reject outlier points and views, then re-solve (rule in src/robust.c: |e| beyond
 *  robust_k robust sigmas). Only views of at least 6 points are judged; a view added
 *  with 4 or 5 points is used as it is. A judged view that loses more than half of its
 *  points, or keeps fewer than 6, is rejected whole. */
#define ZCAL_FLAG_ROBUST 0x10u
#define ZCAL_FLAG_NO_DIST_CHECK 0x20u       /**< skip the distortion-invertibility check */

/** How the intrinsics were initialised. */
typedef enum zcal_init_kind {
    ZCAL_INIT_NONE = 0,      /**< not initialised */
    ZCAL_INIT_ZHANG = 1,     /**< Zhang's closed form */
    ZCAL_INIT_FALLBACK = 2,  /**< principal point at the image centre (or fixed), focal from the same constraints */
    ZCAL_INIT_GUESS = 3,     /**< caller's guess */
    ZCAL_INIT_SEARCH = 4,    /**< focal-length search (principal point at the image centre or
                                  fixed, k1 k2 linear per candidate), when the closed form and its
                                  fallback fail or lead nowhere */
    ZCAL_INIT_RADIAL = 5,    /**< radial camera: principal point, poses and focal length from the
                                  directions of the points about the centre, which radial
                                  distortion does not change (for strongly distorted lenses) */
    ZCAL_INIT_FORCE_INT32 = 0x7FFFFFFF /**< not a kind: int-sized enum on every ABI */
} zcal_init_kind;

/** @brief Name of an init kind ("zhang", "fallback", "guess", "search", "radial", "none"). */
const char *zcal_init_str(zcal_init_kind k);

/**
 * @brief Intrinsics from homographies by Zhang's closed form.
 *
 * Two rows of V b = 0 per view, plus the zero-skew row unless
 * ZCAL_FLAG_SKEW, plus exact constraints for a fixed aspect ratio or
 * principal point; b is the null vector of the stacked system. When B is
 * not positive definite or the views do not determine b, falls back to the
 * principal point at the image centre and focal lengths from the same
 * constraints (*kind = ZCAL_INIT_FALLBACK). Distortion is set to zero.
 *
 * @param[in]  H       n homographies, 9 reals each, row-major
 * @param[in]  n       number of views, >= 1
 * @param[in]  width   image width, pixels (normalisation; centre for fallback)
 * @param[in]  height  image height, pixels
 * @param[in]  flags   ZCAL_FLAG_SKEW | ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT
 * @param[in]  guess   aspect ratio fx/fy and principal point when fixed, or NULL
 * @param[out] cam     intrinsics (distortion zero)
 * @param[out] kind    which initialisation was used, or NULL
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_ARG; ZCAL_ERR_NONFINITE;
 *         ZCAL_ERR_TOO_FEW_VIEWS; ZCAL_ERR_PARALLEL_VIEWS (not even the
 *         fallback is determined); ZCAL_ERR_DEGENERATE_VIEW (a homography
 *         is zero, or so large its normalisation overflows);
 *         ZCAL_ERR_NO_CONVERGENCE (SVD).
 */
ZCAL_NODISCARD zcal_status zcal_zhang_intrinsics(const zcal_real (*H)[9], uint32_t n,
                                                 uint32_t width, uint32_t height, uint32_t flags,
                                                 const zcal_camera *guess, zcal_camera *cam,
                                                 zcal_init_kind *kind);

/**
 * @brief Board pose from a homography and intrinsics (distortion ignored).
 *
 * r1 = l A^-1 h1, r2 = l A^-1 h2, r3 = r1 x r2, t = l A^-1 h3, with l chosen
 * so that the board lies in front (t_z > 0); [r1 r2 r3] is then projected on
 * the nearest rotation (SVD).
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_NONFINITE; ZCAL_ERR_ARG (fx, fy
 *         not positive); ZCAL_ERR_DEGENERATE_VIEW; ZCAL_ERR_NO_CONVERGENCE.
 */
ZCAL_NODISCARD zcal_status zcal_zhang_extrinsics(const zcal_camera *cam, const zcal_real H[9],
                                                 zcal_pose *pose);

/** Accumulator of the linear least squares for k1, k2 (2x2 normal equations). */
typedef struct zcal_radial_acc {
    zcal_real ata[3]; /**< normal matrix [a00 a01 a11] */
    zcal_real atb[2]; /**< right-hand side */
    zcal_real cost;   /**< sum of squared distorted-minus-ideal pixel differences */
    uint32_t n;       /**< points added */
} zcal_radial_acc;

/** @brief Clear a radial accumulator. @return ZCAL_OK; ZCAL_ERR_NULL. */
ZCAL_NODISCARD zcal_status zcal_radial_init(zcal_radial_acc *acc);

/**
 * @brief Add one view's points to the k1, k2 least squares (the linear system D k = d of docs/DESIGN.md 3.3).
 * @param[in,out] acc    accumulator
 * @param[in]     cam    intrinsics (distortion ignored)
 * @param[in]     pose   board pose of the view
 * @param[in]     board  n board points (Z = 0)
 * @param[in]     image  n observed pixels
 * @param[in]     n      number of points
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_NONFINITE; ZCAL_ERR_BEHIND_CAMERA.
 */
ZCAL_NODISCARD zcal_status zcal_radial_add(zcal_radial_acc *acc, const zcal_camera *cam,
                                           const zcal_pose *pose, const zcal_point2 *board,
                                           const zcal_point2 *image, uint32_t n);

/**
 * @brief Solve for k1, k2 (or k1 alone when nk = 1).
 * @param[out] k  k[0] = k1, k[1] = k2 (k[1] written only when nk = 2)
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_ARG (nk not 1 or 2);
 *         ZCAL_ERR_SINGULAR (too few or degenerate points).
 */
ZCAL_NODISCARD zcal_status zcal_radial_solve(const zcal_radial_acc *acc, uint32_t nk,
                                             zcal_real k[2]);

/* ========================================================================== */
/* Calibration session                                                         */
/* ========================================================================== */

/** Reals of the session-wide part of the workspace (LM matrices, scratch). */
#define ZCAL_WS_GLOBAL_REALS 272u
/** Reals of each view record besides its points (pose, RMS, LM blocks). */
#define ZCAL_WS_VIEW_REALS 73u
/** Bytes of each view record's fixed header (counts and flags). */
#define ZCAL_WS_VIEW_HEADER 16u
/** Slack for aligning a byte buffer to the alignment of zcal_real. */
#define ZCAL_WS_ALIGN 8u

#define ZCAL_WS_ROUND8(b) ((((size_t)(b)) + 7u) / 8u * 8u)
/** Bytes of one view record holding p points, k reals per point (4 explicit, 2 grid). */
#define ZCAL_WS_VIEW_BYTES(p, k)                                                                \
    ZCAL_WS_ROUND8(ZCAL_WS_VIEW_HEADER +                                                      \
                   sizeof(zcal_real) * (ZCAL_WS_VIEW_REALS + (size_t)(k) * (size_t)(p)) +      \
                   ((size_t)(p) + 7u) / 8u)

/**
 * Workspace bytes for a session of up to v views of up to p points each,
 * board points given per view:
 *   8 + sizeof(zcal_real) * 272 + v * round8(16 + sizeof(zcal_real) * (73 + 4 p) + ceil(p / 8)).
 * A constant expression: `static uint8_t ws[ZCAL_WORKSPACE_BYTES(20, 54)];`
 */
#define ZCAL_WORKSPACE_BYTES(v, p)                                                             \
    (ZCAL_WS_ALIGN + sizeof(zcal_real) * ZCAL_WS_GLOBAL_REALS +                                \
     (size_t)(v) * ZCAL_WS_VIEW_BYTES((p), 4u))

/** Same for a grid session (board points from a zcal_grid, not stored): 2 p instead of 4 p. */
#define ZCAL_WORKSPACE_BYTES_GRID(v, p)                                                        \
    (ZCAL_WS_ALIGN + sizeof(zcal_real) * ZCAL_WS_GLOBAL_REALS +                                \
     (size_t)(v) * ZCAL_WS_VIEW_BYTES((p), 2u))

/**
 * @brief Run-time twin of ZCAL_WORKSPACE_BYTES with overflow checking.
 * @param[in] max_views  views, 1..ZCAL_MAX_VIEWS
 * @param[in] max_points points per view, 4..ZCAL_MAX_POINTS_PER_VIEW
 * @param[in] grid       non-zero for a grid session
 * @return bytes, or 0 when an argument is out of range or the size overflows size_t.
 */
size_t zcal_workspace_bytes(uint32_t max_views, uint32_t max_points, int grid);

/** Largest image width and height a session accepts, pixels. */
#define ZCAL_MAX_IMAGE_SIZE 1000000u

/** Chessboard grid: point k is at ((k % cols) * pitch, (k / cols) * pitch, 0). */
typedef struct zcal_grid {
    uint32_t cols;   /**< inner corners per row */
    uint32_t rows;   /**< inner corners per column */
    zcal_real pitch; /**< square size, board units */
} zcal_grid;

/** Session configuration. */
typedef struct zcal_calib_config {
    uint32_t max_views;    /**< capacity, 1..ZCAL_MAX_VIEWS */
    uint32_t max_points;   /**< points per view at most, 4..ZCAL_MAX_POINTS_PER_VIEW */
    uint32_t image_width;  /**< pixels, 1..ZCAL_MAX_IMAGE_SIZE */
    uint32_t image_height; /**< pixels, 1..ZCAL_MAX_IMAGE_SIZE */
    const zcal_grid *grid; /**< NULL: board points given with each view; else grid session */
} zcal_calib_config;

/** Why the refinement stopped. */
typedef enum zcal_stop_reason {
    ZCAL_STOP_NONE = 0,       /**< not run */
    ZCAL_STOP_SMALL_COST = 1, /**< residuals at rounding level (noise-free data) */
    ZCAL_STOP_GTOL = 2,       /**< gradient orthogonal to the residual within gtol */
    ZCAL_STOP_FTOL = 3,       /**< relative cost reduction below ftol */
    ZCAL_STOP_XTOL = 4,       /**< relative step below xtol, or below ZCAL_LM_SIGMA_STEP standard deviations */
    ZCAL_STOP_NO_PROGRESS = 5,/**< no step lowers the cost any more (rounding floor) */
    ZCAL_STOP_MAX_ITER = 6,   /**< iteration limit reached (the call returns ZCAL_ERR_NO_CONVERGENCE) */
    ZCAL_STOP_FORCE_INT32 = 0x7FFFFFFF /**< not a reason: int-sized enum on every ABI */
} zcal_stop_reason;

/** @brief Name of a stop reason ("small_cost", "gtol", ...). */
const char *zcal_stop_str(zcal_stop_reason r);

/** Solve options. Start from zcal_options_default(). */
typedef struct zcal_options {
    zcal_dist_model dist;     /**< distortion terms to estimate */
    uint32_t flags;           /**< ZCAL_FLAG_* */
    zcal_camera guess;        /**< with USE_GUESS: start (the distortion terms `dist` does not
                                   estimate, and skew without ZCAL_FLAG_SKEW, are taken as 0);
                                   with FIX_*: fixed values (valid_radius ignored) */
    uint32_t max_iterations;  /**< LM iteration bound, 1..ZCAL_LM_HARD_MAX_ITER */
    zcal_real ftol;           /**< relative cost reduction stop, >= 0 */
    zcal_real xtol;           /**< relative step stop, >= 0 */
    zcal_real gtol;           /**< gradient stop (cosine), >= 0 */
    zcal_real robust_k;       /**< robust: reject |e| > robust_k * sigma (sigma from the median),
                                   >= 2 (checked with ZCAL_FLAG_ROBUST) */
    uint32_t robust_rounds;   /**< robust: re-solve at most this many times, 1..100 (checked
                                   with ZCAL_FLAG_ROBUST) */
    zcal_real weak_focal;     /**< ZCAL_RESULT_WEAK when std(fx)/fx or std(fy)/fy exceeds this
                                   (default 0.01); >= 0 */
    zcal_real weak_center;    /**< ZCAL_RESULT_WEAK when std(cx)/width or std(cy)/height exceeds
                                   this (default 0.01); >= 0 */
    zcal_real retry_rms;      /**< zcal_calib_solve() tries its further starts when the first
                                   gives no solution, an RMS above this (pixels, default 1), or
                                   systematic residuals (ZCAL_RETRY_STRUCTURE); 0 tries them all
                                   unless the fit is exact (RMS below ZCAL_RETRY_EXACT_RMS) */
} zcal_options;

/** @brief Fill defaults: k1k2p1p2k3, no flags, ZCAL_LM_DEFAULT_MAX_ITER (200) iterations, precision-specific tolerances,
 *  weak-solution thresholds of 1% (focal) and 1% of the image size (principal point). */
void zcal_options_default(zcal_options *opt);

/** Result flags (zcal_result.flags): facts about a solution that was returned. */
/** The intrinsics are determined but weakly: std(fx)/fx or std(fy)/fy above
 *  zcal_options.weak_focal, or std(cx)/width or std(cy)/height above
 *  weak_center. The values and their std are right; whether they are good
 *  enough is the caller's decision (more views, steeper tilts help). */
#define ZCAL_RESULT_WEAK 0x01u
/** An image corner lies beyond the valid radius: the fitted lens folds inside
 *  the image, in a part no used point reached. Points there are refused by
 *  zcal_camera_undistort() (ZCAL_ERR_BEYOND_VALID_RADIUS); valid_area says how
 *  much of the image is inside. */
#define ZCAL_RESULT_CORNERS_BEYOND_VALID 0x02u
/** The lens folds inside the radius the used points cover (only returned with
 *  ZCAL_FLAG_NO_DIST_CHECK; without it this is ZCAL_ERR_DISTORTION_NOT_INVERTIBLE). */
#define ZCAL_RESULT_FOLD_IN_DATA 0x04u

/** Result of a solve (per-view results through zcal_calib_view()). */
typedef struct zcal_result {
    zcal_camera camera;       /**< estimate */
    zcal_camera std;          /**< standard deviation of each parameter (0 where fixed) */
    zcal_real rms;            /**< sqrt(sum |e|^2 / N) over points used, pixels */
    zcal_real sigma;          /**< sqrt(sum |e|^2 / (2N - p)), pixels */
    uint32_t points_used;     /**< N */
    uint32_t outliers;        /**< points rejected by robust mode (inside used views) */
    uint32_t views_used;      /**< views in the solution */
    uint32_t views_rejected;  /**< views rejected by robust mode */
    uint32_t params;          /**< p: free intrinsics + 6 per view */
    uint32_t iterations;      /**< LM iterations (last round) */
    zcal_stop_reason stop;    /**< why LM stopped */
    zcal_init_kind init;      /**< how the intrinsics were initialised */
    zcal_real init_rms;       /**< RMS after the closed-form initialisation, pixels */
    uint32_t flags;           /**< ZCAL_RESULT_* */
    uint32_t starts;          /**< starts zcal_calib_solve() tried (1 unless the first was not good enough) */
    zcal_real data_radius;    /**< largest undistorted normalised radius of a used point */
    zcal_real valid_radius;   /**< = camera.valid_radius: where the fitted lens folds, normalised
                                   (ZCAL_VALID_RADIUS_MAX if it does not) */
    zcal_real valid_radius_px;/**< the distorted radius the lens reaches there, in pixels along u
                                   (fx r L(r)); along v it is fy r L(r). When the lens does not
                                   fold (valid_radius = ZCAL_VALID_RADIUS_MAX) this lies far
                                   beyond any image */
    zcal_real valid_area;     /**< fraction of the image area inside the valid radius, 0..1 */
} zcal_result;

/** Per-view flags (zcal_view_result.flags). */
#define ZCAL_VIEW_REJECTED 0x01u /**< excluded by robust mode */

/** Result for one view. */
typedef struct zcal_view_result {
    zcal_pose pose;      /**< board pose */
    zcal_real rms;       /**< RMS over the view's used points, pixels */
    uint32_t points;     /**< points added */
    uint32_t outliers;   /**< points rejected */
    uint32_t flags;      /**< ZCAL_VIEW_* */
} zcal_view_result;

/**
 * Calibration session. A complete type so it can be placed statically; the fields are private.
 *
 * State rules, for every zcal_calib_* call:
 *  - A call refused on its arguments or on the session's state (ZCAL_ERR_NULL,
 *    ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE of an option, ZCAL_ERR_STATE,
 *    ZCAL_ERR_CORRUPT, ZCAL_ERR_OPTIONS_MISMATCH, ZCAL_ERR_TOO_FEW_VIEWS from
 *    the view count (for refine, the views robust mode has not rejected),
 *    ZCAL_ERR_TOO_MANY_VIEWS) changes nothing, byte for byte.
 *    So does a view that zcal_calib_add_view() refuses.
 *  - zcal_calib_initialize(), zcal_calib_refine() and zcal_calib_solve() that
 *    fail while computing discard the estimate: the session then holds its
 *    views and nothing else, as after zcal_calib_add_view(), and
 *    zcal_calib_view(), zcal_calib_point_outlier() and zcal_calib_refine()
 *    return ZCAL_ERR_STATE until an initialize or solve succeeds. No half-done
 *    pose or camera can be read back or refined further; keeping the previous
 *    estimate instead would cost a second copy of every pose and mask in the
 *    workspace. A later solve gives bit for bit what a fresh session with the
 *    same views gives.
 *  - Every call that reads the session first checks the struct and the
 *    workspace records it reads against what the library writes there (counts
 *    within max_views and max_points, known flags, outlier masks that agree
 *    with their counts, stored points finite and inside the image, stored poses
 *    finite): a session or workspace changed from outside gives
 *    ZCAL_ERR_CORRUPT, never an access outside the workspace. Only the
 *    workspace pointer itself cannot be checked. Only values the library
 *    cannot have written are recognised: a stored value changed to another
 *    plausible one (a point moved within the image, a finite pose) gives
 *    some other documented status or another answer, never an access
 *    outside the workspace. Two such changes show while computing, and are
 *    ZCAL_ERR_CORRUPT that discards the estimate: stored points whose
 *    homography no longer fits (initialize, solve), and a solve whose final
 *    re-run of its best start differs from the first run.
 *  - The same calls on the same data give bit-identical results.
 */
typedef struct zcal_calib {
    struct {
        uint32_t magic;
        uint32_t max_views, max_points, n_views;
        uint32_t width, height;
        uint32_t grid_cols, grid_rows;
        zcal_real grid_pitch;
        uint32_t stage;          /* ZCAL_STAGE_*: views only, initialised, refined (src/calib.h) */
        uint32_t reals_per_point;
        size_t view_stride;
        unsigned char *global;
        unsigned char *views;
        zcal_camera camera;      /* current estimate */
        zcal_init_kind init;
        zcal_real init_rms;
        uint32_t starts;         /* initialisations tried by the last solve */
        zcal_real structure;     /* residual structure of the last refine (refine.c) */
        uint32_t start_flags;    /* ZCAL_FLAG_USE_GUESS if the estimate started from a guess */
        uint32_t guess_hash;     /* hash of that guess (refine checks it) */
    } priv;
} zcal_calib;

/**
 * @brief Start a session in caller memory.
 * @param[out] s     session
 * @param[in]  cfg   configuration
 * @param[in]  ws    workspace, any alignment, contents irrelevant
 * @param[in]  bytes size of ws, >= zcal_workspace_bytes(cfg->max_views, cfg->max_points, grid)
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_ARG; ZCAL_ERR_NONFINITE (pitch);
 *         ZCAL_ERR_WORKSPACE_TOO_SMALL.
 */
ZCAL_NODISCARD zcal_status zcal_calib_init(zcal_calib *s, const zcal_calib_config *cfg, void *ws,
                                           size_t bytes);

/**
 * @brief Add one view, checked on its own.
 *
 * The view is validated (count, finiteness, inside the image, duplicates,
 * collinearity, edge-on, homography) and stored only if usable; a refused
 * view leaves the session as it was.
 * @param[in,out] s     session
 * @param[in]     board n board points (Z = 0, board units); NULL in a grid
 *                      session (then n must be cols * rows, row-major)
 * @param[in]     image n pixel points
 * @param[in]     n     number of points, 4..max_points
 * @param[out]    info  homography diagnostics, or NULL
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_STATE; ZCAL_ERR_CORRUPT (session
 *         struct); ZCAL_ERR_ARG; ZCAL_ERR_TOO_MANY_VIEWS; ZCAL_ERR_OUTSIDE_IMAGE;
 *         any status of zcal_homography_estimate().
 */
ZCAL_NODISCARD zcal_status zcal_calib_add_view(zcal_calib *s, const zcal_point2 *board,
                                               const zcal_point2 *image, uint32_t n,
                                               zcal_homography_info *info);

/** @brief Views currently held; 0 for NULL, an uninitialised or a corrupted session struct. */
uint32_t zcal_calib_view_count(const zcal_calib *s);

/**
 * @brief Initialise intrinsics, poses and k1, k2, without LM.
 *
 * The caller's guess with ZCAL_FLAG_USE_GUESS; else Zhang's closed form (or
 * its fallback), and where neither can answer (ZCAL_ERR_PARALLEL_VIEWS from
 * the closed form) a focal-length search about the image centre
 * (ZCAL_INIT_SEARCH; not in a build with ZCAL_WITH_FOCAL_SEARCH 0): whether
 * the views determine the intrinsics is decided by the refinement on its
 * Schur complement, not by a failed start.
 * @param[out] res  camera, init kind, init_rms (also as rms), views_used, points_used,
 *                  starts = 1; the others zero
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_STATE; ZCAL_ERR_CORRUPT; ZCAL_ERR_ARG;
 *         ZCAL_ERR_NONFINITE (guess or options); ZCAL_ERR_NOT_BUILT
 *         (ZCAL_FLAG_ROBUST in a build with ZCAL_WITH_ROBUST 0);
 *         ZCAL_ERR_TOO_FEW_VIEWS;
 *         ZCAL_ERR_PARALLEL_VIEWS; ZCAL_ERR_DEGENERATE_VIEW;
 *         ZCAL_ERR_BEHIND_CAMERA (with a guess that puts board points
 *         behind the camera); ZCAL_ERR_NO_CONVERGENCE.
 */
ZCAL_NODISCARD zcal_status zcal_calib_initialize(zcal_calib *s, const zcal_options *opt,
                                                 zcal_result *res);

/**
 * @brief Levenberg-Marquardt over intrinsics, distortion and all poses.
 *
 * Starts from the state of zcal_calib_initialize() (or a previous refine),
 * with its own options deciding the model: the distortion terms opt->dist
 * does not estimate, and the skew without ZCAL_FLAG_SKEW, are set to 0, and
 * ZCAL_FLAG_FIX_ASPECT / ZCAL_FLAG_FIX_PRINCIPAL_POINT impose their fixed
 * values (rules at the flags) whatever initialize was given.
 * ZCAL_FLAG_USE_GUESS chooses the start, which refine does not do: it is
 * accepted only when the estimate came from an initialize or solve given
 * USE_GUESS with a guess equal in every value (whichever start won; compared
 * by a 32-bit hash of the ten values kept in the session), and
 * refused with ZCAL_ERR_OPTIONS_MISMATCH otherwise: the same options can be
 * given to solve and then to refine.
 * Refuses with ZCAL_ERR_PARALLEL_VIEWS or ZCAL_ERR_PURE_TRANSLATION only when
 * the intrinsics are not determined to working precision (the variance
 * inflation of fx, fy, cx, cy or skew in the Schur complement beyond 1e10 in
 * double, 2e4 in float), or when the LM did not converge along a valley that
 * flat (beyond 2e4); a determined but weak solution is ZCAL_OK with
 * ZCAL_RESULT_WEAK. Refuses with ZCAL_ERR_DISTORTION_NOT_INVERTIBLE only
 * when the fitted lens folds within (1 + ZCAL_FOLD_MARGIN) times the largest
 * radius of the used points (ZCAL_FLAG_NO_DIST_CHECK: returned with
 * ZCAL_RESULT_FOLD_IN_DATA instead); a fold farther out is the camera's
 * valid_radius (res->valid_radius, valid_radius_px, valid_area,
 * ZCAL_RESULT_CORNERS_BEYOND_VALID).
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_STATE; ZCAL_ERR_CORRUPT; ZCAL_ERR_ARG;
 *         ZCAL_ERR_OPTIONS_MISMATCH;
 *         ZCAL_ERR_NONFINITE (an option or the guess is not finite, or the
 *         state overflowed); ZCAL_ERR_NOT_BUILT (ZCAL_FLAG_ROBUST in a
 *         build with ZCAL_WITH_ROBUST 0); ZCAL_ERR_DEGENERATE_VIEW (a view's
 *         pose is not determined);
 *         ZCAL_ERR_TOO_FEW_VIEWS; ZCAL_ERR_NO_CONVERGENCE;
 *         ZCAL_ERR_SINGULAR; ZCAL_ERR_PARALLEL_VIEWS;
 *         ZCAL_ERR_PURE_TRANSLATION; ZCAL_ERR_BEHIND_CAMERA;
 *         ZCAL_ERR_DISTORTION_NOT_INVERTIBLE; ZCAL_ERR_TOO_MANY_OUTLIERS.
 */
ZCAL_NODISCARD zcal_status zcal_calib_refine(zcal_calib *s, const zcal_options *opt,
                                             zcal_result *res);

/**
 * @brief The whole pipeline: initialisation then refinement, from several starts if need be.
 *
 * The starts, in order: the caller's guess (ZCAL_FLAG_USE_GUESS), Zhang's
 * closed form (or its fallback), the radial camera (ZCAL_INIT_RADIAL) and the
 * focal search (ZCAL_INIT_SEARCH), each followed by zcal_calib_refine(); the
 * last two only when the build has them (ZCAL_WITH_RADIAL_START,
 * ZCAL_WITH_FOCAL_SEARCH in zcal_config.h). It
 * stops at the first solution whose RMS is at most opt->retry_rms and whose
 * residuals do not look systematic (ZCAL_RETRY_STRUCTURE); otherwise it tries
 * the next start and returns the solution of lowest RMS (res->starts says how
 * many ran). The workspace ends in that solution's state. All starts share
 * the one workspace: nothing is added to ZCAL_WORKSPACE_BYTES().
 * @return ZCAL_OK; the statuses of the two calls (but not
 *         ZCAL_ERR_OPTIONS_MISMATCH). When no start gives a
 *         solution: the first refinement's verdict (ZCAL_ERR_DISTORTION_NOT_INVERTIBLE,
 *         ZCAL_ERR_PARALLEL_VIEWS, ...), or if no start got that far the
 *         first start's status.
 */
ZCAL_NODISCARD zcal_status zcal_calib_solve(zcal_calib *s, const zcal_options *opt,
                                            zcal_result *res);

/**
 * @brief Result for view i after a solve (or initialize).
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_STATE (no estimate); ZCAL_ERR_CORRUPT;
 *         ZCAL_ERR_ARG (i out of range).
 */
ZCAL_NODISCARD zcal_status zcal_calib_view(const zcal_calib *s, uint32_t i,
                                           zcal_view_result *out);

/**
 * @brief Whether point j of view i was rejected as an outlier by the last robust solve.
 * @param[out] outlier 1 if rejected (or its whole view was), else 0
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_STATE (no estimate); ZCAL_ERR_CORRUPT;
 *         ZCAL_ERR_ARG (i or j out of range).
 */
ZCAL_NODISCARD zcal_status zcal_calib_point_outlier(const zcal_calib *s, uint32_t i, uint32_t j,
                                                    int *outlier);

#ifdef __cplusplus
}
#endif

#endif /* ZCAL_H */
