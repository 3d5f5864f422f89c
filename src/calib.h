/* calib.h - private: what the session's files share (calib.c, calib_check.c):
 * its stages, the most starts one solve tries, and the entry checks. */
#ifndef ZCAL_CALIB_H
#define ZCAL_CALIB_H

#include "session.h"

/* Session stages (zcal_calib.priv.stage). */
#define ZCAL_STAGE_VIEWS 0u   /* views only: no estimate */
#define ZCAL_STAGE_INIT 1u    /* initialised: intrinsics, poses, k1 k2 */
#define ZCAL_STAGE_REFINED 2u /* refined by the LM */

/* Most starts one solve tries (zcal_calib.priv.starts; calib.c, make_attempts). */
#define ZCAL_MAX_STARTS 4u

/* Is the session struct one zcal_calib_init() made and the library kept up?
 * ZCAL_ERR_STATE when it was never initialised, ZCAL_ERR_CORRUPT when a field
 * holds what the library never writes. O(1). */
zcal_status zcal_calib_session_check(const zcal_calib *s);

/* The checks of initialize and solve, and with need_estimate of refine, in
 * this order: s, opt and res not NULL, the workspace, an estimate to refine
 * (need_estimate), the options (known model and flags, finite and in-range
 * values, a usable guess where the flags read it). The workspace is the
 * session and every view record against what add_view and the solver write
 * there: a stray write gives ZCAL_ERR_CORRUPT. O(points). */
zcal_status zcal_calib_call_check(const zcal_calib *s, const zcal_options *opt,
                                  const zcal_result *res, int need_estimate);

/* The checks of zcal_calib_view() (with_result) and zcal_calib_point_outlier():
 * s and out not NULL, a sound session struct with an estimate, view i within
 * it, and its record as far as the call reads it. O(1). */
zcal_status zcal_calib_view_query_check(const zcal_calib *s, uint32_t i, const void *out,
                                        int with_result);

#endif /* ZCAL_CALIB_H */
