/* ztest.h - shared helpers and named tolerances of the unit tests. */
#ifndef ZCAL_ZTEST_H
#define ZCAL_ZTEST_H

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>

#include "synth.h"
#include "test_config.h"
#include "zcal.h"

/* Named tolerances, side by side per precision. */
#ifdef ZCAL_REAL_FLOAT
#define ZT_TOL_RECOVER 1e-4  /* noise-free recovery, relative (see test_calib.c for the metric) */
#define ZT_TOL_PROJ 1e-6     /* projection vs the double reference, relative to |u| + 1 */
#define ZT_TOL_JAC 2e-2      /* analytic vs central-difference Jacobian, relative */
#define ZT_TOL_ROT 2e-6      /* rotation round trips */
#define ZT_TOL_H_PX 2e-3     /* noise-free homography reprojection, pixels (4000-px image) */
#define ZT_PREC "float"
#else
#define ZT_TOL_RECOVER 1e-9
#define ZT_TOL_PROJ 1e-12
#define ZT_TOL_JAC 1e-6
#define ZT_TOL_ROT 1e-13
#define ZT_TOL_H_PX 1e-8
#define ZT_PREC "double"
#endif

/* assert |a - b| <= tol, printing both on failure. */
#define ZT_NEAR(a, b, tol)                                                                       \
    do {                                                                                         \
        const double zt_a_ = (double)(a), zt_b_ = (double)(b), zt_t_ = (double)(tol);            \
        if (!(fabs(zt_a_ - zt_b_) <= zt_t_)) {                                                   \
            fail_msg("%s = %.17g, %s = %.17g, |diff| = %.3g > %.3g", #a, zt_a_, #b, zt_b_,      \
                     fabs(zt_a_ - zt_b_), zt_t_);                                                \
        }                                                                                        \
    } while (0)

#define ZT_STATUS(expr, want)                                                                    \
    do {                                                                                         \
        const zcal_status zt_s_ = (expr);                                                        \
        if (zt_s_ != (want)) {                                                                   \
            fail_msg("%s returned %s, expected %s", #expr, zcal_status_str(zt_s_),              \
                     zcal_status_str(want));                                                     \
        }                                                                                        \
    } while (0)

/* Non-zero when ZCAL_TEST_QUICK is set (to anything but "0"): under
 * emulation and valgrind, statistical cases run fewer draws. */
int zt_quick(void);

/* A loop count: full normally, quick under zt_quick() (test_config.h). */
#define ZT_COUNT(full, quick) (zt_quick() ? (unsigned)(quick) : (unsigned)(full))

/* Skip the running test, visibly (SKIPPED), when this build compiled out a
 * stage it needs: ZT_NEEDS(ZCAL_WITH_ROBUST) where that knob is 0
 * (zcal_config.h; make test-minimal builds every knob off). */
#define ZT_NEEDS(cond)                                                                           \
    do {                                                                                         \
        if (!(cond)) {                                                                           \
            print_message("needs %s (zcal_config.h), compiled out in this build: skipped\n",     \
                          #cond);                                                                \
            skip();                                                                              \
        }                                                                                        \
    } while (0)

/* The starts zcal_calib_solve() tries at most without a guess in this build:
 * the closed form, the radial camera, the focal search (zcal_config.h). */
#define ZT_STARTS (1u + (unsigned)ZCAL_WITH_RADIAL_START + (unsigned)ZCAL_WITH_FOCAL_SEARCH)

/* Add nviews random views of a cols x rows board (pitch 1) to a session.
 * Poses are written to poses[] when not NULL. Returns the number added. */
unsigned zt_add_views(zcal_calib *s, const zt_camera *cam, unsigned nviews, unsigned cols,
                      unsigned rows, double sigma, zt_rng *r, zt_pose *poses);

/* Largest relative error of the camera, parameter by parameter, with the
 * metric of the recovery tests: fx fy cx cy relative to their true value,
 * skew relative to fx, and each distortion coefficient by its effect at the
 * farthest image corner (|dk1| rc^2, |dk2| rc^4, |dp1| rc, |dp2| rc,
 * |dk3| rc^6, rc the corner's normalised radius): the change it makes in the
 * relative displacement of the corner. err[10] gets each. */
double zt_camera_error(const zcal_camera *est, const zt_camera *truth, double err[10]);

#endif
