/* refine.h - private: the refinement of a session (refine.c): which
 * intrinsics are free, the Levenberg-Marquardt run over intrinsics and poses,
 * and the residual passes the session and the outlier rounds share. */
#ifndef ZCAL_REFINE_H
#define ZCAL_REFINE_H

#include "session.h"

/* Which intrinsics are free, and how the 10-vector follows from them. */
typedef struct param_map {
    unsigned p;               /* free intrinsics */
    unsigned idx[ZCAL_P_MAX]; /* their index in fx fy cx cy skew k1 k2 p1 p2 k3 */
    int fix_aspect;           /* fx = aspect * fy, fy free */
    zcal_real aspect;
} param_map;

/* Free parameters for the options; aspect is fx / fy when ZCAL_FLAG_FIX_ASPECT. */
void zcal_param_map_make(const zcal_options *opt, zcal_real aspect, param_map *pm);

/* Statistics of one LM run, filled by zcal_lm_run. */
typedef struct lm_report {
    uint32_t iterations;
    zcal_stop_reason stop;
    zcal_real cost;  /* final sum of squared residuals */
    uint32_t npts;   /* points used */
    zcal_camera std; /* standard deviations */
    zcal_real sigma;
    zcal_real structure; /* mean |e|^2 over half the mean |e_j - e_j'|^2 of successive points:
                            about 1 for white residuals, large for a systematic misfit */
    zcal_real vif;   /* largest variance inflation factor of fx fy cx cy skew */
} lm_report;

/* Levenberg-Marquardt over intrinsics and every pose (refine.c). On success
 * *cam, the poses and the per-view RMS in the workspace are updated. */
zcal_status zcal_lm_run(zcal_calib *s, const zcal_options *opt, const param_map *pm,
                        zcal_camera *cam, lm_report *rep);

/* Residual (observed - projected, pixels) of point j of view i at geom. */
zcal_status zcal_point_residual(const zcal_calib *s, uint32_t i, uint32_t j, const zcal_camera *cam,
                                const zcal_pose_geom *geom, zcal_real e[2]);

/* Sum of squared residuals over the inliers of view i at pose. */
zcal_status zcal_view_sse(const zcal_calib *s, uint32_t i, const zcal_camera *cam,
                          const zcal_pose *pose, zcal_real *sse, uint32_t *used);

/* Residual pass at the current state: sum of squares per view (into the
 * view's SSE slot) and in total; points behind the camera fail. */
zcal_status zcal_residual_pass(const zcal_calib *s, const zcal_camera *cam, zcal_real *cost,
                               uint32_t *npts);

#endif /* ZCAL_REFINE_H */
