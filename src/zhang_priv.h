/* zhang_priv.h - private entry points of zhang.c used by the session. */
#ifndef ZCAL_ZHANG_PRIV_H
#define ZCAL_ZHANG_PRIV_H

#include "camera.h"

/* zcal_zhang_intrinsics() over homographies stored every `stride` reals
 * (arguments already validated by the caller). */
zcal_status zcal_zhang_intrinsics_strided(const zcal_real *H, size_t stride, uint32_t n,
                                          uint32_t width, uint32_t height, uint32_t flags,
                                          const zcal_camera *guess, zcal_camera *cam,
                                          zcal_init_kind *kind);

/* Add one board point (X, Y, 0) observed at (u, v) to the k1 k2 least squares. */
zcal_status zcal_radial_add_point(zcal_radial_acc *acc, const zcal_camera *cam,
                                  const zcal_view_geom *g, zcal_real X, zcal_real Y, zcal_real u,
                                  zcal_real v);

#endif /* ZCAL_ZHANG_PRIV_H */
