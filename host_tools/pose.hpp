// `zcal-cli pose`: the pose of the board in each view of a corner file, by
// zcal_pose_planar (both planar solutions, their covariance) and by
// cv::solvePnP on the same distorted pixels, side by side (docs/CLI.md).
// Everything here is in double whatever zcal_real is, so that main.cpp need
// not care; pose.cpp is compiled once per precision.
#ifndef ZCAL_HOST_POSE_HPP
#define ZCAL_HOST_POSE_HPP

#include <array>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib.hpp"
#include "corners.hpp"

namespace zc {

// One refined planar solution of zcal_pose_planar.
struct PoseSolution {
    std::array<double, 3> rvec{}, tvec{};  // board -> camera: radians, board units
    double rms = 0;                        // pixels
    double sigma_rot = 0;                  // sqrt(trace of the rvec block of the covariance), radians
    double sigma_trans = 0;                // sqrt(trace of the tvec block), board units
    std::array<double, 36> cov{};          // 6 x 6, row-major (rvec, tvec)
    std::uint32_t iterations = 0;
    std::string stop;                      // zcal_stop_str
};

// OpenCV's pose of the same view: IPPE, then ITERATIVE from it, then the
// convergence check (pose.cpp says what it found).
struct CvPose {
    bool ok = false;
    std::string error;                     // why OpenCV gave no pose (its exception, or solvePnP false)
    std::array<double, 3> rvec{}, tvec{};  // SOLVEPNP_ITERATIVE with useExtrinsicGuess from IPPE
    double rms = 0;                        // pixels
    // How far cv::solvePnPRefineLM (TermCriteria COUNT+EPS, 100, DBL_EPSILON)
    // moves ITERATIVE's answer: rotation angle (rad) and |dt| / |t|.
    double refine_rot = 0, refine_trans = 0;
};

struct PoseView {
    std::string name;
    std::size_t points = 0;
    bool ok = false;                       // zcal gave a pose
    int status = 0;                        // zcal_status when refused
    std::string status_name, message;
    std::vector<PoseSolution> sol;         // best first
    bool ambiguous = false;                // ZCAL_POSE_AMBIGUOUS
    CvPose cv;                             // when ok
    // OpenCV returns one pose: it is compared with the zcal solution nearest to
    // it (matched). That is zcal's best unless OpenCV settled in the other
    // minimum of the planar ambiguity; then zcal's best must fit at least as
    // well as OpenCV's pose (its RMS not above OpenCV's).
    std::size_t matched = 0;               // index into sol
    double rot_diff = 0;                   // angle of R_zcal R_cv^T, radians (matched solution)
    double trans_rel = 0;                  // |t_zcal - t_cv| / |t_cv|
    bool agree = false;
};

struct PoseTolerances {
    double rot_rad;    // angle of R_zcal R_cv^T
    double trans_rel;  // |t_zcal - t_cv| / |t_cv|
};
// 1e-6 (double build), 1e-4 (float build).
PoseTolerances pose_tolerances_for_build();

struct PoseReport {
    std::string camera_path, corners_path;
    Camera cam;
    int width = 0, height = 0;             // of the corner file
    PoseTolerances tol{};
    std::vector<PoseView> views;           // in file order, refused ones too
    std::size_t solved = 0;                // views zcal gave a pose for
    bool judged = false;                   // false: no view solved, or the camera has skew
    std::string not_judged_why;
    bool agree = false;
    std::vector<std::string> failures;     // one line per view beyond tolerance
};

// Both solvers on every view; fills *rep (camera and paths set by the caller).
void run_pose(const CornerSet &set, PoseReport *rep);
void print_pose(std::ostream &os, const PoseReport &rep);
nlohmann::json pose_json(const PoseReport &rep);

}  // namespace zc

#endif
