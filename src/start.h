/* start.h - private: initial estimates for the refinement (start.c). */
#ifndef ZCAL_START_H
#define ZCAL_START_H

#include "session.h"

/* The starts a solve can try, in the order it tries them (calib.c). */
typedef enum start_kind {
    START_GUESS = 0,  /* the caller's guess (ZCAL_FLAG_USE_GUESS) */
    START_CLOSED = 1, /* Zhang's closed form, else its fallback */
    START_RADIAL = 2, /* the radial camera: centre, poses and focal, unaffected by radial distortion (start_radial.c) */
    START_SEARCH = 3  /* focal-length search about the image centre */
} start_kind;

/* Recompute the homographies the LM overwrote (deterministic). */
zcal_status zcal_start_homographies(const zcal_calib *s);

/* Pose of every view from its homography and the intrinsics of cam. */
zcal_status zcal_start_poses(const zcal_calib *s, const zcal_camera *cam);

/* Linear k1 (k2) for the model dist from the current poses, over all points
 * (cam->dist[0..1] set; unchanged when the system is singular). */
zcal_status zcal_start_radial(const zcal_calib *s, zcal_dist_model dist, zcal_camera *cam);

/* The fixed aspect ratio and principal point of the options (a zero guess
 * means aspect 1, image centre), or NULL when neither is fixed. */
const zcal_camera *zcal_start_fixed(const zcal_calib *s, const zcal_options *opt, zcal_camera *buf);

/* Intrinsics by the closed form (kind ZHANG or FALLBACK); distortion zero. */
zcal_status zcal_start_closed(const zcal_calib *s, const zcal_options *opt, zcal_camera *cam,
                              zcal_init_kind *kind);

/* Intrinsics, poses and k1 k2 by a focal-length search; the poses of the best
 * candidate are left in the workspace. */
zcal_status zcal_start_search(const zcal_calib *s, const zcal_options *opt, zcal_camera *cam);

/* Intrinsics (distortion zero) and every pose from the views' radial
 * cameras, which distortion cannot mislead (start_radial.c). */
zcal_status zcal_start_radial_camera(const zcal_calib *s, const zcal_options *opt, zcal_camera *cam);

#endif /* ZCAL_START_H */
