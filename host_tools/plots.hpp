// Pictures (PNG through OpenCV): per-view RMS bars, residual vectors, the
// distortion field, and undistorted images. Projections go through zcal's
// public API (zcal_camera_project, zcal_camera_distort), so the pictures show
// zcal's model, skew included.
#ifndef ZCAL_HOST_PLOTS_HPP
#define ZCAL_HOST_PLOTS_HPP

#include <cstddef>
#include <string>
#include <vector>

#include "calib.hpp"
#include "corners.hpp"

namespace zc {

// An encoded picture (PNG, or what undistort's output name asks for).
using ImageBytes = std::vector<unsigned char>;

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

// What undistort_image() drew: pixels beyond the lens's valid radius are black.
struct UndistortStats {
    double radius = 0;         // valid radius used, normalised (ZCAL_VALID_RADIUS_MAX: no fold)
    double radius_px = 0;      // the same in output pixels along u (fx r)
    double fold = 0;           // where the coefficients fold (zcal_camera_valid_radius)
    bool folds = false;        // fold < ZCAL_VALID_RADIUS_MAX: the lens does fold
    bool file_radius_used = false;  // the camera's valid_radius (smaller than the fold) was used
    std::size_t pixels = 0;    // in the output
    std::size_t beyond = 0;    // beyond the valid radius (black)
    std::size_t outside = 0;   // within it, but mapped outside the input image (black)
};

// Remove the lens distortion of an image (same camera matrix, no cropping).
// The valid radius is the camera's valid_radius when it is set and smaller
// than where the coefficients fold, else the fold (an OpenCV file has no
// valid_radius). Fails when nothing of the input would be drawn (the image
// entirely black), naming the radius. ext: the output's format, e.g. ".png".
bool undistort_image(const std::string &in, const Camera &cam, int expect_width, int expect_height,
                     const std::string &ext, ImageBytes *out, UndistortStats *stats, std::string *err);

}  // namespace zc

#endif
