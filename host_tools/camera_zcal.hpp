// The tool's Camera (double) as the library's zcal_camera (zcal_real). Only
// for the sources compiled once per precision (HOST_PREC_SRCS in mk/host.mk):
// the header sees zcal_real.
#ifndef ZCAL_HOST_CAMERA_ZCAL_HPP
#define ZCAL_HOST_CAMERA_ZCAL_HPP

#include "calib.hpp"
#include "zcal.h"

namespace zc {

inline zcal_camera to_zcal(const Camera &c) {
    zcal_camera z;
    z.fx = static_cast<zcal_real>(c.fx);
    z.fy = static_cast<zcal_real>(c.fy);
    z.cx = static_cast<zcal_real>(c.cx);
    z.cy = static_cast<zcal_real>(c.cy);
    z.skew = static_cast<zcal_real>(c.skew);
    for (int i = 0; i < 5; ++i) z.dist[i] = static_cast<zcal_real>(c.dist[i]);
    z.valid_radius = static_cast<zcal_real>(c.valid_radius);  // beyond it the model is refused
    return z;
}

}  // namespace zc

#endif
