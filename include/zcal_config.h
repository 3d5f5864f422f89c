/**
 * @file zcal_config.h
 * @brief Compile-time configuration of zcal. Every knob is #ifndef-defaulted.
 *
 * Override a knob on the compiler command line (-DZCAL_SVD_MAX_SWEEPS=40) or
 * put your overrides in a header of your own and build with
 * -DZCAL_USER_CONFIG='"my_zcal_config.h"'; that header is included first.
 */
#ifndef ZCAL_CONFIG_H
#define ZCAL_CONFIG_H

#ifdef ZCAL_USER_CONFIG
#include ZCAL_USER_CONFIG
#endif

#include <float.h>

/* ---- Precision ------------------------------------------------------------
 * ZCAL_REAL_FLOAT: zcal_real is float (single-precision FPUs such as the
 * Cortex-M4F). Default: double. The whole library is written against
 * zcal_real; no expression promotes to double in the float build. */
#ifdef ZCAL_REAL_FLOAT
typedef float zcal_real;
#define ZCAL_REAL_EPS FLT_EPSILON /**< machine epsilon of zcal_real */
#define ZCAL_REAL_MAX FLT_MAX     /**< largest finite zcal_real */
#define ZCAL_REAL_MIN FLT_MIN     /**< smallest normal zcal_real */
#else
typedef double zcal_real;
#define ZCAL_REAL_EPS DBL_EPSILON
#define ZCAL_REAL_MAX DBL_MAX
#define ZCAL_REAL_MIN DBL_MIN
#endif

/* ---- Iteration bounds (every loop in zcal has one) ------------------------ */

/** One-sided Jacobi SVD: maximum sweeps before ZCAL_ERR_NO_CONVERGENCE. */
#ifndef ZCAL_SVD_MAX_SWEEPS
#define ZCAL_SVD_MAX_SWEEPS 40
#endif

/** Maximum-likelihood homography refinement: maximum LM iterations. */
#ifndef ZCAL_HOMOGRAPHY_MAX_ITER
#define ZCAL_HOMOGRAPHY_MAX_ITER 50
#endif

/** Undistortion of one point: maximum Newton iterations. */
#ifndef ZCAL_UNDISTORT_MAX_ITER
#define ZCAL_UNDISTORT_MAX_ITER 30
#endif

/** Default and hard upper bound of LM iterations of the full refinement.
 *  The default leaves room: on the stress test (tests/stress, make stress)
 *  the slowest solution that converged took 116 iterations (154 in the
 *  shallow family, boards tilted only 3-12 degrees), the median 10. */
#ifndef ZCAL_LM_DEFAULT_MAX_ITER
#define ZCAL_LM_DEFAULT_MAX_ITER 200
#endif
#ifndef ZCAL_LM_HARD_MAX_ITER
#define ZCAL_LM_HARD_MAX_ITER 1000
#endif

/** LM also stops (ZCAL_STOP_XTOL) when every intrinsic's step is below this
 *  many standard deviations of it: the remaining change is far below what
 *  the data can resolve. 0 disables the rule. */
#ifndef ZCAL_LM_SIGMA_STEP
#define ZCAL_LM_SIGMA_STEP 1e-3
#endif

/** LM: how many rejected steps in a row before it stops (no progress). */
#ifndef ZCAL_LM_MAX_REJECTS
#define ZCAL_LM_MAX_REJECTS 40
#endif

/** zcal_calib_solve() also tries its further starts when the residuals of
 *  the first look systematic: mean |e|^2 over half the mean |e_j - e_j+1|^2
 *  of successive corners is about 1 for white noise and grows when
 *  neighbouring corners err alike, as in a local minimum. Measured: 0.9-1.2
 *  at the true minimum of synthetic problems; 1.48 on OpenCV's left sample
 *  images detected with a window per corner (0.9-1.2 with a fixed 11-px
 *  window, whose noise hides the smooth errors of the lens model and the
 *  detector); 1.5-1.9 on real wide-angle sets; 1.65-2.5 in local minima of
 *  the stress test. Above this value, more starts are tried (costing time,
 *  not accuracy: the lowest cost wins; the radial start costs about 25
 *  first solves on OpenCV's 13 views). At 1.6 the full stress run
 *  (make stress) reaches the reference minimum on the same problems as at
 *  1.4, with further starts on 36 problems instead of 45. */
#ifndef ZCAL_RETRY_STRUCTURE
#define ZCAL_RETRY_STRUCTURE 1.6
#endif
/** ... except below this RMS (pixels): no real corner data fit that well,
 *  so the data are noise-free and the residuals are rounding, whose
 *  structure means nothing. */
#ifndef ZCAL_RETRY_EXACT_RMS
#define ZCAL_RETRY_EXACT_RMS 1e-3
#endif

/* ---- Lens domain -------------------------------------------------------------- */

/** Largest valid radius the solver reports (undistorted normalised radius;
 *  10 is 84 degrees off axis, beyond anything a pinhole model describes). */
#ifndef ZCAL_VALID_RADIUS_MAX
#define ZCAL_VALID_RADIUS_MAX 10
#endif

/** The solve is refused (ZCAL_ERR_DISTORTION_NOT_INVERTIBLE) when the fitted
 *  lens folds within (1 + ZCAL_FOLD_MARGIN) times the largest radius of the
 *  points used: a fold that close to the data bends the fit where it is
 *  measured. A fold farther out is reported (valid radius), not refused. */
#ifndef ZCAL_FOLD_MARGIN
#define ZCAL_FOLD_MARGIN 0.05
#endif

/** Pose (zcal_pose.h): default LM iterations per solution. From IPPE's start
 *  a pose converges in a few iterations; the bound only stops a hopeless one. */
#ifndef ZCAL_POSE_DEFAULT_MAX_ITER
#define ZCAL_POSE_DEFAULT_MAX_ITER 50
#endif

/** Pose: the second planar solution is called ambiguous (ZCAL_POSE_AMBIGUOUS)
 *  when its RMS is at most this many times the best one's. */
#ifndef ZCAL_POSE_AMBIGUITY_RATIO
#define ZCAL_POSE_AMBIGUITY_RATIO 2
#endif

/** Undistortion map (zcal_undistort.h): fractional bits of a map node's
 *  source coordinates (signed 32-bit fixed point). */
#ifndef ZCAL_MAP_FRAC_BITS
#define ZCAL_MAP_FRAC_BITS 12
#endif

/** Largest number of points per view (index fits the workspace layout). */
#ifndef ZCAL_MAX_POINTS_PER_VIEW
#define ZCAL_MAX_POINTS_PER_VIEW 65535u
#endif

/** Largest number of views a session accepts. */
#ifndef ZCAL_MAX_VIEWS
#define ZCAL_MAX_VIEWS 65535u
#endif

/* ---- Optional stages ---------------------------------------------------------
 * Pay only for what you use: each ZCAL_WITH_* knob is 1 (the stage is built:
 * the default, today's behaviour) or 0 (compiled out; with the firmware's
 * -ffunction-sections and --gc-sections its code is not linked). A call
 * that needs a stage the build left out returns ZCAL_ERR_NOT_BUILT. The
 * bytes each knob saves are those of a firmware that calibrates, on the
 * Cortex-M4F at -Os (float), measured by `make target-footprint-m4f`
 * (docs/FIRMWARE.md section 2). All of them off, with -DNDEBUG and
 * ZCAL_STATUS_MESSAGES 0, is the smallest configuration: 22.8 KB of flash
 * for init + add_view + solve instead of 30.1 KB. `make test-minimal` builds
 * and tests it on the host. */

/** Robust mode: the outlier rounds of ZCAL_FLAG_ROBUST (robust.c). 0 saves
 *  0.9 KB: zcal_calib_initialize(), _refine() and _solve() refuse the flag
 *  with ZCAL_ERR_NOT_BUILT; no point or view is ever rejected. */
#ifndef ZCAL_WITH_ROBUST
#define ZCAL_WITH_ROBUST 1
#endif

/** The maximum-likelihood refinement of each homography (LM on the image
 *  error after the normalised DLT; zcal_homography_estimate() and every
 *  view a session adds). 0 saves 1.5 KB: the normalised DLT's homography
 *  is used as it is (zcal_homography_info.ml_iterations 0). The session's
 *  own LM refines every pose and the intrinsics on the reprojection error,
 *  so a calibration loses little: on OpenCV's 13 sample views the double
 *  build ends within 2e-10 relative of the default result (the same
 *  minimum); the float build on the Cortex-M4F needs 11 LM iterations
 *  instead of 6 (19.4 M instructions instead of 12.8 M) and ends 9e-6
 *  relative from the host's fx instead of 6e-7, within the float build's
 *  tolerance. A caller of zcal_homography_estimate() gets the algebraic
 *  estimate: in float, noise-free, up to 1.7 times the error the ML build
 *  is held to at 4000 px, 13 times with 20,000 points
 *  (tests/test_homography.c under make test-minimal). */
#ifndef ZCAL_WITH_HOMOGRAPHY_ML
#define ZCAL_WITH_HOMOGRAPHY_ML 1
#endif

/** The radial-camera start of zcal_calib_solve() (start_radial.c): its
 *  second start, tried only when the first gives no solution or one that
 *  looks like a local minimum. 0 saves 4.1 KB: strongly distorted lenses
 *  with the principal point off centre can end in such a minimum (a higher
 *  RMS, or a failed solve) where the default build reaches the true one;
 *  with the focal search off too, a lens the closed form cannot start is
 *  not solved at all (tests/test_calib.c, the fold inside the data). */
#ifndef ZCAL_WITH_RADIAL_START
#define ZCAL_WITH_RADIAL_START 1
#endif

/** The focal-length search (start.c): the start of zcal_calib_initialize()
 *  when Zhang's closed form and its fallback cannot answer, and the last
 *  start zcal_calib_solve() tries. 0 saves 0.7 KB: such view sets fail with
 *  ZCAL_ERR_PARALLEL_VIEWS (the closed form's status), and solve has one
 *  retry start fewer. The float build's documented domain (zcal.h) then
 *  ends below board squares of 1e9 units, where the other starts end in a
 *  wrong minimum (tests/test_session_rules.c). */
#ifndef ZCAL_WITH_FOCAL_SEARCH
#define ZCAL_WITH_FOCAL_SEARCH 1
#endif

/* ---- Status messages -------------------------------------------------------
 * ZCAL_STATUS_MESSAGES 1: zcal_status_message() returns an English sentence
 * per status (1.7 KB of .rodata, linked only where zcal_status_message() is
 * called); 0: it returns the status name, as zcal_status_str() does, and
 * the sentences are not compiled in. */
#ifndef ZCAL_STATUS_MESSAGES
#define ZCAL_STATUS_MESSAGES 1
#endif

/* ---- Assertions -------------------------------------------------------------
 * ZCAL_ASSERT(x) guards internal invariants only (never caller mistakes:
 * those return a status). Default: the C library's assert() (-DNDEBUG
 * removes it: 137 B of a calibrating firmware, and 811 B of newlib's
 * __assert_func, abort and signal on the Cortex-M4F). Define ZCAL_ASSERT(x)
 * yourself (e.g. to a fault handler) or to ((void)0). */
#ifndef ZCAL_ASSERT
#include <assert.h>
#define ZCAL_ASSERT(x) assert(x)
#endif

/* ---- Nonsense combinations -------------------------------------------------- */
#if ZCAL_POSE_DEFAULT_MAX_ITER < 1 || ZCAL_POSE_DEFAULT_MAX_ITER > ZCAL_LM_HARD_MAX_ITER
#error "ZCAL_POSE_DEFAULT_MAX_ITER must be in 1..ZCAL_LM_HARD_MAX_ITER"
#endif
#if ZCAL_MAP_FRAC_BITS < 5 || ZCAL_MAP_FRAC_BITS > 16
#error "ZCAL_MAP_FRAC_BITS must be in 5..16"
#endif
#if ZCAL_SVD_MAX_SWEEPS < 1
#error "ZCAL_SVD_MAX_SWEEPS must be at least 1"
#endif
#if ZCAL_HOMOGRAPHY_MAX_ITER < 1
#error "ZCAL_HOMOGRAPHY_MAX_ITER must be at least 1"
#endif
#if ZCAL_LM_DEFAULT_MAX_ITER < 1 || ZCAL_LM_DEFAULT_MAX_ITER > ZCAL_LM_HARD_MAX_ITER
#error "ZCAL_LM_DEFAULT_MAX_ITER must be in 1..ZCAL_LM_HARD_MAX_ITER"
#endif
#if ZCAL_MAX_POINTS_PER_VIEW < 4 || ZCAL_MAX_POINTS_PER_VIEW > 65535
#error "ZCAL_MAX_POINTS_PER_VIEW must be in 4..65535"
#endif
#if ZCAL_MAX_VIEWS < 1 || ZCAL_MAX_VIEWS > 65535
#error "ZCAL_MAX_VIEWS must be in 1..65535"
#endif
#if ZCAL_VALID_RADIUS_MAX < 1
#error "ZCAL_VALID_RADIUS_MAX must be at least 1"
#endif
#if ZCAL_STATUS_MESSAGES != 0 && ZCAL_STATUS_MESSAGES != 1
#error "ZCAL_STATUS_MESSAGES must be 0 or 1"
#endif
#if (ZCAL_WITH_ROBUST != 0 && ZCAL_WITH_ROBUST != 1) ||                 \
    (ZCAL_WITH_HOMOGRAPHY_ML != 0 && ZCAL_WITH_HOMOGRAPHY_ML != 1) ||   \
    (ZCAL_WITH_RADIAL_START != 0 && ZCAL_WITH_RADIAL_START != 1) ||     \
    (ZCAL_WITH_FOCAL_SEARCH != 0 && ZCAL_WITH_FOCAL_SEARCH != 1)
#error "each ZCAL_WITH_* knob must be 0 or 1"
#endif
#if defined(ZCAL_REAL_FLOAT) && defined(ZCAL_REAL_DOUBLE)
#error "define at most one of ZCAL_REAL_FLOAT and ZCAL_REAL_DOUBLE"
#endif

#endif /* ZCAL_CONFIG_H */
