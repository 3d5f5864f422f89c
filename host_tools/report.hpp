// Printing results: the readable tables, the JSON objects (docs/DESIGN.md section 5),
// the zcal-vs-OpenCV comparison, and the calibration files (OpenCV
// FileStorage YAML, ROS camera_info YAML).
#ifndef ZCAL_HOST_REPORT_HPP
#define ZCAL_HOST_REPORT_HPP

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "calib.hpp"
#include "corners.hpp"

namespace zc {

struct RunInfo {
    std::string input;        // corner file path, for the headings
    const CornerSet *set = nullptr;
    SolveOptions opt;
};

// One side's JSON object with the keys of docs/DESIGN.md section 5 (plus a few
// extra ones: solver, precision, model, image_size, stop, init, refused_views).
nlohmann::json result_json(const CalibResult &r, const RunInfo &info, bool opencv);

void print_calibration(std::ostream &os, const CalibResult &r, const RunInfo &info);

// Refused views, one line each, for stderr.
void print_refused(std::ostream &os, const CalibResult &r);

// Flagged views (ViewResult::flagged), one warning line each, for stderr.
void print_flags(std::ostream &os, const CalibResult &r);

// Tolerances of `compare`, per precision of zcal_real (acceptance criteria).
struct Tolerances {
    double f_rel;   // |dfx|/fx, |dfy|/fy
    double pp_px;   // |dcx|, |dcy|, pixels
    double k_abs;   // each of k1 k2 p1 p2 k3
    double rms_px;  // |dRMS|, pixels
};
Tolerances tolerances_for_build();

struct Comparison {
    CalibResult zcal, opencv;
    CalibResult opencv_mt;   // the same OpenCV solve, timed with OpenCV's default threads
    CalibResult opencv_lu;   // OpenCV with CALIB_USE_LU, 1 thread (its fastest solver)
    int default_threads = 0;
    Tolerances tol{};
    bool judged = false;     // false with --skew (no OpenCV equivalent), or OpenCV not run
    bool opencv_not_run = false;  // OpenCV was not run (input too large for it): no verdict
    std::string not_judged_why;
    bool agree = false;
    std::vector<std::string> failures;  // one line per quantity beyond tolerance
};

// Fill judged/agree/failures from the two results. A number OpenCV gives as
// NaN or inf (a parameter, the RMS, a standard deviation, a view's RMS or
// pose) never agrees: it is a failure, named with the reason when known.
void judge(Comparison *c, const SolveOptions &opt);
void print_comparison(std::ostream &os, const Comparison &c, const RunInfo &info);
nlohmann::json comparison_json(const Comparison &c, const RunInfo &info);

// cv::FileStorage YAML (camera_matrix, distortion_coefficients, image_width,
// image_height, rms / avg_reprojection_error, per-view errors, std devs), as text.
bool opencv_yaml_text(const CalibResult &r, const RunInfo &info, std::string *text, std::string *err);
// Read camera_matrix, distortion_coefficients, image_width/height back
// (ours, or any OpenCV-style calibration file), through read_input_text().
bool read_opencv_yaml(const std::string &path, Camera *cam, int *width, int *height,
                      std::string *err);
// ROS sensor_msgs/CameraInfo YAML (camera_calibration_parsers layout), as text.
bool ros_yaml_text(const CalibResult &r, const RunInfo &info, const std::string &camera_name, std::string *text,
                   std::string *err);

}  // namespace zc

#endif
