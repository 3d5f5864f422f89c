// `zcal-cli undistort`: an image undistorted by the library's map and
// streaming remap (zcal_undistort.h), and with --check the same output
// camera done by OpenCV (cv::initUndistortRectifyMap, cv::remap) for
// comparison (docs/CLI.md). Everything here is in double whatever zcal_real
// is; undistort.cpp is compiled once per precision.
#ifndef ZCAL_HOST_UNDISTORT_HPP
#define ZCAL_HOST_UNDISTORT_HPP

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib.hpp"
#include "plots.hpp"

namespace zc {

// The thresholds of --check; < 0: the default for the grid step
// (default_thresholds(); docs/CLI.md says how they were measured).
struct UndistortThresholds {
    double map_px = -1;       // largest map error allowed, px
    double remap_frac = 1;    // cv::remap on zcal's own map: least fraction of pixels within 1 grey level
    double image_frac = -1;   // OpenCV's map and cv::remap: the same
};
// The defaults for a grid step: map 0.2 (step/16)^2 px, image 1 - 0.025 (step/16)^2.
UndistortThresholds default_thresholds(int step);

struct UndistortOptions {
    bool have_alpha = false;  // false: the calibrated camera's own K, skew dropped
    double alpha = 0;         // zcal_undistort_new_camera
    int step = 16;            // map grid step, pixels (a power of two the library offers)
    bool check = false;
    UndistortThresholds thr;
};

// What undistort_image() drew: pixels beyond the lens's valid radius are black.
struct UndistortStats {
    double radius = 0;         // valid radius used, normalised (ZCAL_VALID_RADIUS_MAX: no fold)
    double radius_px = 0;      // the same in pixels of the calibrated camera along u (fx r)
    double fold = 0;           // where the coefficients fold (zcal_camera_valid_radius)
    bool folds = false;        // fold < ZCAL_VALID_RADIUS_MAX: the lens does fold
    bool file_radius_used = false;  // the camera's valid_radius (smaller than the fold) was used
    std::size_t pixels = 0;    // in the output
    std::size_t beyond = 0;    // whose ray lies beyond the valid radius (black)
    std::size_t outside = 0;   // within it, but mapped outside the input image (black)
    // The output camera and the map.
    Camera new_cam;            // pinhole: fx fy cx cy, no skew, no distortion
    bool have_valid_rect = false;  // with --alpha: zcal_undistort_new_camera's valid rectangle
    std::uint32_t valid_rect[4] = {0, 0, 0, 0};  // x y width height
    int step = 0;
    std::uint32_t nodes_x = 0, nodes_y = 0, invalid_nodes = 0;
    std::uint32_t strip_rows = 0;  // zcal_umap_strip_rows: the ring of source rows a streaming remap needs
};

// One image comparison: zcal's output against cv::remap's.
struct ImageAgreement {
    std::size_t pixels = 0;    // compared (those whose ray is inside the valid radius)
    double identical = 0;      // fraction with every channel equal
    double within1 = 0;        // fraction with every channel within 1 grey level
    int max_diff = 0;          // grey levels, over every channel
};

struct UndistortCheck {
    bool run = false;
    bool judged = false;
    std::string not_judged_why;
    std::size_t map_pixels = 0;    // output pixels compared (ray inside the valid radius, zcal's map has a source)
    std::size_t map_missing = 0;   // ray inside the valid radius but zcal's map has no source there
    double map_max = 0, map_p999 = 0, map_mean = 0;  // |zcal's map - OpenCV's|, px
    ImageAgreement remap_alone;    // cv::remap fed zcal's own map (fixed point): the remap arithmetic alone
    ImageAgreement map_and_remap;  // cv::initUndistortRectifyMap + cv::remap: map and remap
    UndistortThresholds thr;       // as applied (defaults resolved)
    bool agree = false;
    std::vector<std::string> failures;
};

// Remove the lens distortion of an image into the output camera opt asks for.
// The valid radius is the camera's valid_radius when it is set and smaller
// than where the coefficients fold, else the fold (an OpenCV file has no
// valid_radius). Fails when nothing of the input would be drawn (the image
// entirely black), naming the radius, or when the library refuses a call.
// ext: the output's format, e.g. ".png". check: filled with opt.check.
bool undistort_image(const std::string &in, const Camera &cam, int expect_width, int expect_height,
                     const std::string &ext, const UndistortOptions &opt, ImageBytes *out, UndistortStats *stats,
                     UndistortCheck *check, std::string *err);

void print_undistort_check(std::ostream &os, const UndistortStats &st, const UndistortCheck &c);
nlohmann::json undistort_json(const UndistortStats &st, const UndistortCheck &c);

}  // namespace zc

#endif
