// Pictures (PNG through OpenCV): per-view RMS bars, residual vectors, the
// distortion field, and undistorted images. Projections go through zcal's
// public API (zcal_camera_project, zcal_camera_distort), so the pictures show
// zcal's model, skew included.
#ifndef ZCAL_HOST_PLOTS_HPP
#define ZCAL_HOST_PLOTS_HPP

#include <string>

#include "calib.hpp"
#include "corners.hpp"

namespace zc {

// Each returns false and sets *err when the picture cannot be made or written.
bool plot_view_rms(const std::string &path, const CalibResult &r, const std::string &title,
                   std::string *err);
// Residual vectors (observed minus reprojected), magnified, over the image of
// the first view found in image_dir (or a blank canvas), plus a scatter panel.
bool plot_residuals(const std::string &path, const CornerSet &set, const CalibResult &r,
                    const std::string &image_dir, std::string *err);
// Displacement the lens model applies to each ideal pixel (arrows) and its
// magnitude (colours, contours every few pixels).
bool plot_distortion(const std::string &path, const Camera &cam, int width, int height,
                     const std::string &title, std::string *err);
// Remove the lens distortion of an image (same camera matrix, no cropping).
bool undistort_image(const std::string &in, const std::string &out, const Camera &cam,
                     int expect_width, int expect_height, std::string *err);

}  // namespace zc

#endif
