/* zhang.h - private: Zhang's initialisation, zhang.c (closed-form intrinsics,
 * fixed values), zhang_extrinsics.c (pose from H) and zhang_dist.c (linear
 * k1 k2); the public entry points are declared in zcal.h. */
#ifndef ZCAL_ZHANG_H
#define ZCAL_ZHANG_H

#include "camera.h"

/* The closed form's 6 x 6 matrices (108 reals): the constraint rows (then
 * the reduced system's factor) R, the null basis Q, and the right singular
 * vectors V of an SVD. The caller's: on the stack of zcal_zhang_intrinsics(),
 * in the session's idle global block for a start (start.c). */
typedef struct zcal_zhang_scratch {
    zcal_real R[36], Q[36], V[36];
} zcal_zhang_scratch;

/* zcal_zhang_intrinsics() over homographies stored every `stride` reals
 * (arguments already validated by the caller), with the scratch w. */
zcal_status zcal_zhang_intrinsics_strided(const zcal_real *H, size_t stride, uint32_t n,
                                          uint32_t width, uint32_t height, uint32_t flags,
                                          const zcal_camera *guess, zcal_camera *cam,
                                          zcal_init_kind *kind, zcal_zhang_scratch *w);

/* The values ZCAL_FLAG_FIX_ASPECT and ZCAL_FLAG_FIX_PRINCIPAL_POINT fix (the
 * rule of zcal.h): aspect guess->fx / guess->fy when both are positive, else
 * 1; principal point (guess->cx, guess->cy) unless both are 0, else the image
 * centre ((width - 1) / 2, (height - 1) / 2). guess may be NULL. */
void zcal_fixed_values(uint32_t flags, const zcal_camera *guess, uint32_t width, uint32_t height,
                       zcal_real *aspect, zcal_real *cx, zcal_real *cy);

/* Whether a fixed aspect ratio fx / fy can be used: positive, and its square
 * and the square's reciprocal finite and non-zero in zcal_real. */
int zcal_aspect_usable(zcal_real aspect);

/* fx, fy, cx, cy and skew of cam all finite (the pinhole part; the
 * distortion and valid radius are not looked at). In zhang.c, for
 * zhang_extrinsics.c and zhang_dist.c. */
int zcal_pinhole_finite(const zcal_camera *cam);

/* Add one board point (X, Y, 0) observed at (u, v) to the k1 k2 least
 * squares (zhang_dist.c). */
zcal_status zcal_radial_add_point(zcal_radial_acc *acc, const zcal_camera *cam,
                                  const zcal_pose_geom *g, zcal_real X, zcal_real Y, zcal_real u,
                                  zcal_real v);

#endif /* ZCAL_ZHANG_H */
