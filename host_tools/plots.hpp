// Pictures (PNG through OpenCV): per-view RMS bars, residual vectors, the
// distortion field (undistorted images: undistort.hpp). Projections go through zcal's
// public API (zcal_camera_project, zcal_camera_distort), so the pictures show
// zcal's model, skew included.
#ifndef ZCAL_HOST_PLOTS_HPP
#define ZCAL_HOST_PLOTS_HPP

#include <cstddef>
#include <string>
#include <vector>

namespace cv {
class Mat;
}

#include "calib.hpp"
#include "corners.hpp"

namespace zc {

// An encoded picture (PNG, or what undistort's output name asks for).
using ImageBytes = std::vector<unsigned char>;

// img encoded in the format of ext (".png", ".jpg", ...); false with *err when it cannot be.
bool encode(const cv::Mat &img, const std::string &ext, ImageBytes *out, std::string *err);

// Each fills *png and returns true, or returns false and sets *err when the
// picture cannot be made. Writing it is the caller's (io.hpp: all or nothing).
bool plot_view_rms(const CalibResult &r, const std::string &title, ImageBytes *png, std::string *err);
// Residual vectors (observed minus reprojected), magnified, over the image of
// the first view found in image_dir (or a blank canvas), plus a scatter panel.
bool plot_residuals(const CornerSet &set, const CalibResult &r, const std::string &image_dir, ImageBytes *png,
                    std::string *err);
// Displacement the lens model applies to each ideal pixel (arrows) and its
// magnitude (colours, contours every few pixels).
bool plot_distortion(const Camera &cam, int width, int height, const std::string &title, ImageBytes *png,
                     std::string *err);

}  // namespace zc

#endif
