// Running a calibration: zcal through its public API, and cv::calibrateCamera
// with the equivalent flags. Both fill the same CalibResult (in double,
// whatever zcal_real is) so that printing and comparing need not care.
#ifndef ZCAL_HOST_CALIB_HPP
#define ZCAL_HOST_CALIB_HPP

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "corners.hpp"

namespace zc {

enum class Dist { None, K1, K1K2, K1K2P1P2, K1K2P1P2K3 };

const char *dist_name(Dist d);
bool dist_from_name(const std::string &s, Dist *d);
int dist_terms(Dist d);  // how many of k1 k2 p1 p2 k3 are free (0, 1, 2, 4, 5)

struct SolveOptions {
    Dist dist = Dist::K1K2P1P2K3;
    bool skew = false;
    bool fix_aspect = false;
    bool fix_principal_point = false;
    bool robust = false;
    bool no_dist_check = false;   // ZCAL_FLAG_NO_DIST_CHECK: accept a lens that folds inside the data
    int repeat = 1;            // solve this many times, report the median time
    int max_iterations = 0;    // zcal LM bound; 0 = the library's default
    bool one_start = false;    // zcal: initialize + refine (the first start only), not solve
    bool round_to_float = false;  // feed zcal float32-rounded board points and pixels (what OpenCV sees)
    int cv_max_iterations = 100;  // OpenCV TermCriteria COUNT (with EPS = DBL_EPSILON)
};

struct Camera {
    double fx = 0, fy = 0, cx = 0, cy = 0, skew = 0;  // pixels
    std::array<double, 5> dist{};                      // k1 k2 p1 p2 k3
    double valid_radius = 0;  // normalised radius where the lens model holds (zcal); 0 = not limited
};

struct ViewResult {
    std::string name;
    double rms = 0;                    // pixels
    std::array<double, 3> rvec{}, tvec{};  // radians, board units
    std::uint32_t points = 0, outliers = 0;
    bool rejected = false;  // robust mode dropped the whole view
    std::vector<char> outlier;  // robust mode: 1 for each point it rejected (empty otherwise)
    // zcal only: flag_views(). A view is flagged when its RMS exceeds
    // kFlagRatio x the median view RMS (at least 3 views kept), or when its
    // corners fail check_view() (merged, out of order) whatever its RMS.
    double rms_ratio = 0;       // rms / median view RMS (0: fewer than 3 views)
    bool flagged = false;
    std::string cause;          // flagged: "merged corners", "grid order", "lens edge", "outlier points", "unknown"
    std::string cause_detail;   // what the cause is based on
    double spacing_ratio = -1;  // the view's smallest neighbour distance / local spacing (-1: not a lattice,
                                // or no neighbour pair measured)
};

// A view whose RMS is more than kFlagRatio times the median view RMS, and
// more than kFlagFloorPx (so that noise-free data at rounding level is not
// flagged), is flagged.
constexpr double kFlagRatio = 3.0;
constexpr double kFlagFloorPx = 0.01;

struct RefusedView {
    std::string name;
    int status = 0;       // zcal_status
    std::string status_name;
    std::string message;
};

struct CalibResult {
    bool ok = false;
    std::string status = "not run";  // "ok" or the status name
    std::string status_message;
    std::string solver;              // "zcal (double)", "zcal (float)", "OpenCV 4.6.0"
    Camera camera, std;
    bool have_std = false;
    double rms = 0, sigma = 0, init_rms = 0;
    std::uint32_t points_used = 0, outliers = 0, iterations = 0, views_used = 0;
    std::uint32_t params = 0;          // p: free intrinsics + 6 per view (zcal)
    bool have_iterations = false;
    std::string stop, init;
    std::vector<ViewResult> views;     // the views in the solution, in file order
    std::vector<RefusedView> refused;  // views the library refused on their own
    std::vector<std::size_t> used_index;  // index into CornerSet::views of each views[i]
    double solve_ms = 0;               // median over repeats
    std::vector<double> times_ms;      // every repeat
    std::size_t workspace_bytes = 0;
    bool have_workspace = false;
    // zcal only: what the solution says about itself (zcal_result)
    std::uint32_t flags = 0;           // ZCAL_RESULT_*
    std::uint32_t starts = 0;          // starts the solve tried
    double data_radius = 0;            // largest undistorted normalised radius of a used point
    double valid_radius = 0;           // where the fitted lens folds, normalised (10 if it does not)
    double valid_radius_px = 0;        // the same in pixels along u
    double valid_area = 0;             // fraction of the image inside it
    bool have_domain = false;
    // On ZCAL_ERR_DISTORTION_NOT_INVERTIBLE: the same solve with the check off,
    // so that the message can name where the lens folds and how far the points reach.
    bool have_fold = false;
    double fold_radius = 0, fold_radius_px = 0, fold_data_radius = 0, fold_data_radius_px = 0;
    int threads = 0;                   // OpenCV: cv::getNumThreads() during the timed runs
    double median_view_rms = 0;        // zcal: over the views kept (flag_views)
    std::uint32_t flagged_views = 0;   // zcal: views above kFlagRatio x median_view_rms
};

// zcal on every view of the set; views the library refuses are listed in
// result.refused and left out. Never throws.
CalibResult run_zcal(const CornerSet &set, const SolveOptions &opt);

// One residual: the detected point (u, v), detection minus reprojection (eu, ev),
// its index in r.views.
struct Residual {
    double u, v, eu, ev;
    std::size_t view;
};

// The residual of every point of the solution's views that projects
// (zcal_camera_project with r's camera and poses).
std::vector<Residual> residuals(const CornerSet &set, const CalibResult &r);

// Fills the flag fields of r's views (kFlagRatio), with the likely cause of
// each flag: the view's corners fail check_view() (viewcheck.hpp); or a few
// points carry its error (dropping the worst tenth brings it under the bar):
// "lens edge" when they are all in the outer quarter of the view's radii from
// the principal point, else "outlier points"; else "unknown". calibrate and
// compare call it after run_zcal() (which benchmarks time without it);
// r.flagged_views counts the flags.
void flag_views(const CornerSet &set, CalibResult *r);

// CalibResult::status of run_opencv() when it did not run OpenCV at all: its
// dense solver would need more memory than this tool gives it.
constexpr const char *kStatusTooLargeForOpenCv = "too_large_for_opencv";

// cv::calibrateCamera on the views given by index (normally those zcal kept).
// threads > 0: cv::setNumThreads(threads) around the timed solves.
// use_lu: add CALIB_USE_LU (LU instead of SVD in OpenCV's LM; faster).
CalibResult run_opencv(const CornerSet &set, const std::vector<std::size_t> &views,
                       const SolveOptions &opt, int threads, bool use_lu = false);

// The points zcal kept in a robust solve (views not rejected, inlier points
// only), as a corner set of their own, so OpenCV can be run on the same data.
CornerSet kept_points(const CornerSet &set, const CalibResult &zcal);

// "double" or "float": the precision of zcal_real this program was built with.
const char *zcal_precision();

double median(std::vector<double> v);

}  // namespace zc

#endif
