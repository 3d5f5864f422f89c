/* lens.h - private: the valid domain of a fitted lens (lens.c). */
#ifndef ZCAL_LENS_H
#define ZCAL_LENS_H

#include "zcal_math.h"

/* r L(r): the distorted radius of the undistorted radius r (radial terms). */
zcal_real zcal_lens_radial(const zcal_real dist[5], zcal_real r);

/* 1 when all four image corners have a distorted normalised radius below rd. */
int zcal_lens_corners_inside(const zcal_camera *c, uint32_t width, uint32_t height, zcal_real rd);

/* Fraction of the image area (pixel areas, [-0.5, size - 0.5]) whose distorted
 * normalised radius is below rd. */
zcal_real zcal_lens_area_inside(const zcal_camera *c, uint32_t width, uint32_t height, zcal_real rd);

#endif /* ZCAL_LENS_H */
