/* zcal_math.h - private: precision-generic math and the library's tolerances.
 *
 * Every expression in the library is written against zcal_real and these
 * macros, so the float build never promotes to double (checked by
 * -Wdouble-promotion and, on Cortex-M, by the absence of __aeabi_d*). */
#ifndef ZCAL_MATH_H
#define ZCAL_MATH_H

#include <math.h>

#include "zcal.h"

/* A literal of zcal_real type: ZR(0.5). */
#define ZR(x) ((zcal_real)(x))

#ifdef ZCAL_REAL_FLOAT
#define zsqrt sqrtf
#define zfabs fabsf
#define zsin sinf
#define zcos cosf
#define zatan2 atan2f
/* Precision-specific tolerances, side by side with their double twins. */
#define ZCAL_TOL_RANK ZR(2e-4)       /* relative singular value below which a system is rank-deficient */
#define ZCAL_TOL_DUP ZR(1e-5)        /* normalised distance below which two points coincide */
#define ZCAL_TOL_COLLINEAR ZR(1e-4)  /* min/max eigenvalue of the point spread: collinear */
#define ZCAL_TOL_SMALL_ANGLE ZR(0.5)  /* below this angle (rad), Rodrigues uses its Taylor series */
#define ZCAL_TOL_ORTHO ZR(1e-3)      /* |R^T R - I| accepted as a rotation */
#define ZCAL_TOL_STEP ZR(2e-6)       /* relative step at which Newton/LM iterations have converged */
#define ZCAL_TOL_PD ZR(1e-6)         /* Cholesky pivot relative to the largest diagonal */
/* 1 / (variance inflation) of fx fy cx cy skew below which the Schur complement is numerically
 * singular. In float the accumulated blocks carry ~1e-6 relative rounding and the pose
 * elimination cancels most of U: exactly degenerate view sets come out with a variance
 * inflation of ~1e5, good ones below 5e3 (3 views, k3). In double degenerate sets reach 1e16;
 * 1e10 leaves five orders of magnitude to rounding. */
#define ZCAL_TOL_SINGULAR_SCHUR ZR(5e-5)
#else
#define zsqrt sqrt
#define zfabs fabs
#define zsin sin
#define zcos cos
#define zatan2 atan2
#define ZCAL_TOL_RANK ZR(1e-9)
#define ZCAL_TOL_DUP ZR(1e-9)
#define ZCAL_TOL_COLLINEAR ZR(1e-8)
#define ZCAL_TOL_SMALL_ANGLE ZR(0.1)
#define ZCAL_TOL_ORTHO ZR(1e-6)
#define ZCAL_TOL_STEP ZR(1e-12)
#define ZCAL_TOL_PD ZR(1e-13)
#define ZCAL_TOL_SINGULAR_SCHUR ZR(1e-10)
#endif

/* Variance inflation beyond which an LM that did not converge is taken to have wandered along a
 * nearly flat valley: the views do not determine the intrinsics, whatever the precision.
 * Converged solutions this weak are returned (ZCAL_RESULT_WEAK). */
#define ZCAL_VIF_VALLEY 2e4

/* Non-finite test that survives any optimisation level (no fast-math flag is
 * ever used; see the Makefile). */
#define zfinite(x) (isfinite(x) != 0)

/* Keeps a helper out of its caller's stack frame: for helpers with large
 * locals that are not on the caller's deepest call path (the worst-case stack
 * is the sum of the frames along that path). */
#if defined(__GNUC__) || defined(__clang__)
#define ZCAL_NOINLINE __attribute__((noinline))
#else
#define ZCAL_NOINLINE
#endif

/* Folds a small helper into each caller even at -Os, where it sits on a
 * per-point loop shared by two callers (gcc would otherwise call it). */
#if defined(__GNUC__) || defined(__clang__)
#define ZCAL_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ZCAL_ALWAYS_INLINE inline
#endif

static inline zcal_real zmax(zcal_real a, zcal_real b) { return a > b ? a : b; }
static inline zcal_real zmin(zcal_real a, zcal_real b) { return a < b ? a : b; }
static inline zcal_real zsq(zcal_real a) { return a * a; }

#endif /* ZCAL_MATH_H */
