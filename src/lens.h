/* lens.h - private: the valid domain of a fitted lens (lens.c). */
#ifndef ZCAL_LENS_H
#define ZCAL_LENS_H

#include "zcal_math.h"

/* Smallest r > 0 where r (1 + k1 r^2 + k2 r^4 + k3 r^6) stops increasing, or
 * ZCAL_VALID_RADIUS_MAX when it does not before that (dist finite). */
zcal_real zcal_lens_fold_radius(const zcal_real dist[5]);

/* r L(r): the distorted radius of the undistorted radius r (radial terms). */
zcal_real zcal_lens_radial(const zcal_real dist[5], zcal_real r);

/* 1 when all four image corners have a distorted normalised radius below rd. */
int zcal_lens_corners_inside(const zcal_camera *c, uint32_t width, uint32_t height, zcal_real rd);

/* Fraction of the image area (pixel areas, [-0.5, size - 0.5]) whose distorted
 * normalised radius is below rd. */
zcal_real zcal_lens_area_inside(const zcal_camera *c, uint32_t width, uint32_t height, zcal_real rd);

#endif /* ZCAL_LENS_H */
