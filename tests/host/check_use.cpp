// Acceptance of the calls that use a calibration (include/zcal_pose.h,
// include/zcal_undistort.h) against OpenCV 4.6: every figure measured here,
// printed with its bound, and the program fails when a bound is missed.
//
//   check_use [BUILD]     (BUILD/data/left.corners, right.corners, opencv/left01.jpg)
//
// Built twice by mk/host.mk: check_use on build/libzcal.a (double) and
// check_use_f32 on build/libzcal_f32.a with -DZCAL_REAL_FLOAT; the bounds in
// brackets below are the float ones. Everything OpenCV computes is in double
// and from the same (rounded) inputs zcal gets.
//
//  1. Pose. zcal_pose_planar() against OpenCV's planar pipeline on OpenCV's
//     sample views (camera: zcal's own calibration of the corners, through the
//     library) and on synthetic views of a strongly distorted camera (k1 = -0.4,
//     folding inside the image) and of a realistic 5-term lens. OpenCV:
//     solvePnPGeneric(SOLVEPNP_IPPE) for both planar solutions, each refined by
//     solvePnP(SOLVEPNP_ITERATIVE, useExtrinsicGuess) and then by
//     solvePnPRefineLM(COUNT + EPS, 100, 1e-15), run again from its own answer
//     until a run moves it less than 1e-12 (the last move is printed and
//     bounded). Best solution: rotation within 1e-6 rad [1e-4], translation
//     within 1e-6 [1e-4] relative. Second solution, where both sides have two
//     distinct ones, and every solution of a weakly determined (distant,
//     near-frontal) pose: within 0.01 [0.1] of zcal's standard deviations, the
//     units of its LM stop (pose_report); the angles are printed. The standard
//     deviations of zcal's covariance against the spread of 300 noise draws:
//     ratio in [0.8, 1.25] per parameter.
//  2. Undistorted points. zcal_undistort_points() against cv::undistortPoints
//     run to convergence, over a dense pixel grid inside the valid radius, in
//     pixels of K: 1e-6 px [1e-3]. OpenCV's answer is checked by distorting it
//     forward; where its fixed-point iteration stalls (near a fold) that is said,
//     and zcal is also measured against the forward model itself (a Newton
//     inverse in long double written here), over every point. Float: the bound
//     holds where the lens magnifies a pixel change at most 10 times (closer to
//     a fold the float rounding of the input alone exceeds it); all printed.
//  3. Map and remap. zcal's map nodes, interpolated bilinearly in double as
//     zcal_remap does, against cv::initUndistortRectifyMap: max and 99.9th
//     percentile over output pixels inside the valid radius; the max within
//     0.05 px (sample camera) and 0.1 px (strong camera) at step 16 with the
//     source's own K as output camera (cv::undistort's default), and at step 8
//     for the wider new cameras of alpha 0 and 1 (their steps 16 and 32
//     reported: the corners' curvature needs the finer grid). Remap:
//     zcal_remap_row() row by row against cv::remap(INTER_LINEAR,
//     BORDER_CONSTANT) fed the float version of the same interpolated map: at
//     most 1 grey level on at least 99.9 % of the pixels; cv::remap with
//     OpenCV's own map for information.
//
// Exit 0 when every bound holds, 1 when one is missed, 2 on unusable input.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "zcal.h"
#include "zcal_pose.h"
#include "zcal_undistort.h"

namespace {

// Pose differences in zcal's standard deviations (pose_report): double, 10 x
// ZCAL_LM_SIGMA_STEP (its LM stops once a step is below 1e-3 of them); float,
// 0.1 (it stops when the cost no longer resolves a relative decrease of
// ZCAL_TOL_STEP = 2e-6, a step of sqrt(2e-6 (2n - 6)) = 0.015 of them for n = 54).
#ifdef ZCAL_REAL_FLOAT
const double kPoseSd = 0.1;
#else
const double kPoseSd = 10 * ZCAL_LM_SIGMA_STEP;
#endif
#ifdef ZCAL_REAL_FLOAT
const char *const kPrecision = "float";
const double kPoseRot = 1e-4;     // rad
const double kPoseTrans = 1e-4;   // relative
const double kUndistPx = 1e-3;    // pixels of K, where the lens magnifies at most kMagnification
#else
const char *const kPrecision = "double";
const double kPoseRot = 1e-6;
const double kPoseTrans = 1e-6;
const double kUndistPx = 1e-6;
#endif
const double kMagnification = 10;  // float undistortion bound: where the lens magnifies at most this (undistort_check)
const double kSigmaLo = 0.8, kSigmaHi = 1.25;  // spread / predicted standard deviation
const double kCvConverged = 1e-10;  // OpenCV's last refinement may move its answer this much
const double kMapSample = 0.05;    // px, step 16
const double kMapStrong = 0.1;     // px, step 16
const double kRemapShare = 0.999;  // share of pixels within 1 grey level

int g_figures = 0;
int g_missed = 0;

void vline(const char *tag, const char *fmt, va_list ap) {
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    std::printf("  %-5s %s\n", tag, buf);
}

// A measured figure against its bound.
void figure(bool ok, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void figure(bool ok, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vline(ok ? "ok" : "FAIL", fmt, ap);
    va_end(ap);
    ++g_figures;
    if (!ok) ++g_missed;
}

// A figure reported for information (no bound).
void info(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void info(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vline("info", fmt, ap);
    va_end(ap);
}

[[noreturn]] void die(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void die(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    std::fprintf(stderr, "check_use: ");
    std::vfprintf(stderr, fmt, ap);
    std::fprintf(stderr, "\n");
    va_end(ap);
    std::exit(2);
}

zcal_real zr(double v) { return static_cast<zcal_real>(v); }

const char *st(zcal_status s) { return zcal_status_str(s); }

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0;
    size_t k = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
    k = std::min(k, v.size() - 1);
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
}

// ---- cameras ---------------------------------------------------------------

struct Camera {
    std::string name;
    zcal_camera z;  // what zcal is given (valid_radius set)
    int width = 640, height = 480;
};

cv::Matx33d K_of(const zcal_camera &c) {
    return cv::Matx33d(static_cast<double>(c.fx), static_cast<double>(c.skew), static_cast<double>(c.cx), 0,
                       static_cast<double>(c.fy), static_cast<double>(c.cy), 0, 0, 1);
}

cv::Mat D_of(const zcal_camera &c) {
    cv::Mat d(1, 5, CV_64F);
    for (int i = 0; i < 5; ++i) d.at<double>(i) = static_cast<double>(c.dist[i]);
    return d;
}

// The valid radius the program's own reference uses: infinity when not limited.
double radius_limit(const zcal_camera &c) {
    return c.valid_radius > 0 ? static_cast<double>(c.valid_radius) : std::numeric_limits<double>::infinity();
}

// Forward lens model (OpenCV's order k1 k2 p1 p2 k3), any floating type.
template <typename T>
void distort(const zcal_camera &c, T x, T y, T *u, T *v, T J[4] = nullptr) {
    const T k1 = static_cast<T>(c.dist[0]), k2 = static_cast<T>(c.dist[1]), p1 = static_cast<T>(c.dist[2]),
            p2 = static_cast<T>(c.dist[3]), k3 = static_cast<T>(c.dist[4]);
    const T fx = static_cast<T>(c.fx), fy = static_cast<T>(c.fy), sk = static_cast<T>(c.skew);
    T r2 = x * x + y * y;
    T L = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    T xd = x * L + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    T yd = y * L + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    *u = fx * xd + sk * yd + static_cast<T>(c.cx);
    *v = fy * yd + static_cast<T>(c.cy);
    if (J) {
        T dL = k1 + r2 * (2 * k2 + 3 * k3 * r2);  // dL/d(r2)
        T dxdx = L + 2 * x * x * dL + 2 * p1 * y + 6 * p2 * x;
        T dxdy = 2 * x * y * dL + 2 * p1 * x + 2 * p2 * y;
        T dydx = 2 * x * y * dL + 2 * p1 * x + 2 * p2 * y;
        T dydy = L + 2 * y * y * dL + 6 * p1 * y + 2 * p2 * x;
        J[0] = fx * dxdx + sk * dydx;
        J[1] = fx * dxdy + sk * dydy;
        J[2] = fy * dydx;
        J[3] = fy * dydy;
    }
}

// Reference inverse of the lens model: Newton in long double from (x, y).
// True when it converged (step below 1e-17 of the radius scale).
bool undistort_ref(const zcal_camera &c, double u, double v, double *x, double *y) {
    long double X = *x, Y = *y;
    for (int it = 0; it < 60; ++it) {
        long double pu, pv, J[4];
        distort<long double>(c, X, Y, &pu, &pv, J);
        long double eu = pu - u, ev = pv - v;
        long double det = J[0] * J[3] - J[1] * J[2];
        if (!(std::fabs(det) > 0)) return false;
        long double dx = (J[3] * eu - J[1] * ev) / det, dy = (J[0] * ev - J[2] * eu) / det;
        X -= dx;
        Y -= dy;
        if (std::fabs(dx) + std::fabs(dy) <= 1e-17L * (1 + std::fabs(X) + std::fabs(Y))) {
            *x = static_cast<double>(X);
            *y = static_cast<double>(Y);
            return std::isfinite(*x) && std::isfinite(*y);
        }
    }
    return false;
}

// How much the undistortion magnifies a change of the pixel, in pixels of K per
// pixel: the spectral norm of [fx skew; 0 fy] J^-1, J the lens Jacobian at (x, y).
// 1 without distortion; unbounded at the fold. A float input carries a rounding
// of about 2^-24 of its size, which the answer then carries times this.
double magnification(const zcal_camera &c, double x, double y) {
    double u, v, J[4];
    distort<double>(c, x, y, &u, &v, J);
    double det = J[0] * J[3] - J[1] * J[2];
    double fx = static_cast<double>(c.fx), fy = static_cast<double>(c.fy), sk = static_cast<double>(c.skew);
    // M = [fx sk; 0 fy] * [J3 -J1; -J2 J0] / det
    double m00 = (fx * J[3] - sk * J[2]) / det, m01 = (-fx * J[1] + sk * J[0]) / det;
    double m10 = -fy * J[2] / det, m11 = fy * J[0] / det;
    double a = m00 * m00 + m01 * m01 + m10 * m10 + m11 * m11, d = m00 * m11 - m01 * m10;
    return std::sqrt(0.5 * (a + std::sqrt(std::max(0.0, a * a - 4 * d * d))));
}

// The valid radius in double, from the radial terms: the first r > 0 with
// 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6 <= 0 (scan and bisection), else infinity.
double fold_radius(double k1, double k2, double k3) {
    auto g = [&](double r) { double s = r * r; return 1 + s * (3 * k1 + s * (5 * k2 + s * 7 * k3)); };
    double prev = 0;
    for (int i = 1; i <= 10000; ++i) {
        double r = 10.0 * i / 10000;
        if (g(r) <= 0) {
            double lo = prev, hi = r;
            for (int k = 0; k < 100; ++k) {
                double mid = 0.5 * (lo + hi);
                (g(mid) <= 0 ? hi : lo) = mid;
            }
            return lo;
        }
        prev = r;
    }
    return std::numeric_limits<double>::infinity();
}

Camera synthetic_camera(const char *name, double fx, double fy, double cx, double cy, const double d[5]) {
    Camera c;
    c.name = name;
    c.z = zcal_camera{};
    c.z.fx = zr(fx);
    c.z.fy = zr(fy);
    c.z.cx = zr(cx);
    c.z.cy = zr(cy);
    for (int i = 0; i < 5; ++i) c.z.dist[i] = zr(d[i]);
    zcal_real r = 0;
    zcal_status s = zcal_camera_valid_radius(&c.z, &r, nullptr);
    if (s != ZCAL_OK) die("zcal_camera_valid_radius(%s): %s", name, st(s));
    c.z.valid_radius = r;  // the guard the solver would have set
    return c;
}

Camera strong_camera() {
    const double d[5] = {-0.4, 0, 0, 0, 0};
    return synthetic_camera("strong (k1 = -0.4)", 600, 600, 319.5, 239.5, d);
}

Camera lens5_camera() {
    const double d[5] = {-0.265, 0.095, 0.0012, -0.0004, -0.018};
    return synthetic_camera("5-term lens", 536.1, 535.7, 342.3, 235.5, d);
}

// ---- corner files and zcal's calibration -------------------------------------

struct View {
    std::string name;
    std::vector<zcal_point2> board, image;
};

struct CornerFile {
    int width = 0, height = 0;
    std::vector<View> views;
};

CornerFile read_corners(const std::string &path) {
    std::ifstream f(path);
    if (!f) die("cannot read %s", path.c_str());
    CornerFile cf;
    std::map<std::string, size_t> index;
    std::string line;
    int lineno = 0;
    while (std::getline(f, line)) {
        ++lineno;
        if (line.empty() || line[0] == '#') continue;
        std::istringstream in(line);
        std::string first;
        in >> first;
        if (first == "image_size") {
            if (!(in >> cf.width >> cf.height)) die("%s:%d: bad image_size", path.c_str(), lineno);
            continue;
        }
        double X, Y, u, v;
        if (!(in >> X >> Y >> u >> v)) die("%s:%d: expected <view> <X> <Y> <u> <v>", path.c_str(), lineno);
        auto it = index.find(first);
        if (it == index.end()) {
            it = index.emplace(first, cf.views.size()).first;
            cf.views.push_back(View{first, {}, {}});
        }
        cf.views[it->second].board.push_back(zcal_point2{zr(X), zr(Y)});
        cf.views[it->second].image.push_back(zcal_point2{zr(u), zr(v)});
    }
    if (cf.width <= 0 || cf.height <= 0 || cf.views.empty()) die("%s: no image_size or no views", path.c_str());
    return cf;
}

// zcal's own calibration of the corners (k1 k2 p1 p2 k3, the defaults), through the library.
Camera calibrate(const std::string &name, const CornerFile &cf, double *rms) {
    uint32_t max_points = 0;
    for (const View &v : cf.views) max_points = std::max<uint32_t>(max_points, static_cast<uint32_t>(v.board.size()));
    zcal_calib_config cfg{};
    cfg.max_views = static_cast<uint32_t>(cf.views.size());
    cfg.max_points = max_points;
    cfg.image_width = static_cast<uint32_t>(cf.width);
    cfg.image_height = static_cast<uint32_t>(cf.height);
    cfg.grid = nullptr;
    std::vector<unsigned char> ws(zcal_workspace_bytes(cfg.max_views, cfg.max_points, 0));
    if (ws.empty()) die("%s: workspace size", name.c_str());
    zcal_calib s;
    zcal_status stt = zcal_calib_init(&s, &cfg, ws.data(), ws.size());
    if (stt != ZCAL_OK) die("zcal_calib_init: %s", st(stt));
    for (const View &v : cf.views) {
        stt = zcal_calib_add_view(&s, v.board.data(), v.image.data(), static_cast<uint32_t>(v.board.size()), nullptr);
        if (stt != ZCAL_OK) die("zcal_calib_add_view(%s): %s", v.name.c_str(), st(stt));
    }
    zcal_options opt;
    zcal_options_default(&opt);
    zcal_result res;
    stt = zcal_calib_solve(&s, &opt, &res);
    if (stt != ZCAL_OK) die("zcal_calib_solve(%s): %s", name.c_str(), st(stt));
    Camera c;
    c.name = name;
    c.z = res.camera;
    c.width = cf.width;
    c.height = cf.height;
    *rms = static_cast<double>(res.rms);
    return c;
}

// ---- 1. pose -------------------------------------------------------------------

struct Pose {
    cv::Vec3d r, t;
};

Pose pose_of(const zcal_pose &p) {
    Pose q;
    for (int i = 0; i < 3; ++i) {
        q.r[i] = static_cast<double>(p.rvec[i]);
        q.t[i] = static_cast<double>(p.tvec[i]);
    }
    return q;
}

// Angle of the rotation between two Rodrigues vectors, radians.
double rot_diff(const cv::Vec3d &a, const cv::Vec3d &b) {
    cv::Matx33d Ra, Rb;
    cv::Rodrigues(a, Ra);
    cv::Rodrigues(b, Rb);
    cv::Matx33d D = Ra.t() * Rb;
    // angle from the antisymmetric part (accurate for small angles) and the trace
    double s = 0.5 * std::sqrt(std::pow(D(2, 1) - D(1, 2), 2) + std::pow(D(0, 2) - D(2, 0), 2) +
                               std::pow(D(1, 0) - D(0, 1), 2));
    double c = 0.5 * (D(0, 0) + D(1, 1) + D(2, 2) - 1);
    return std::atan2(s, c);
}

double trans_rel(const cv::Vec3d &a, const cv::Vec3d &b) { return cv::norm(a - b) / cv::norm(b); }

struct CvPose {
    Pose p;
    double rms = 0;
    double moved_r = 0, moved_t = 0;  // change made by the second refinement (convergence check)
};

struct Obs {
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
};

Obs obs_of(const View &v) {
    Obs o;
    for (size_t i = 0; i < v.board.size(); ++i) {
        o.obj.emplace_back(static_cast<double>(v.board[i].x), static_cast<double>(v.board[i].y), 0.0);
        o.img.emplace_back(static_cast<double>(v.image[i].x), static_cast<double>(v.image[i].y));
    }
    return o;
}

double cv_rms(const Obs &o, const cv::Matx33d &K, const cv::Mat &D, const Pose &p) {
    std::vector<cv::Point2d> proj;
    cv::projectPoints(o.obj, p.r, p.t, K, D, proj);
    double s = 0;
    for (size_t i = 0; i < proj.size(); ++i) {
        cv::Point2d d = proj[i] - o.img[i];
        s += d.dot(d);
    }
    return std::sqrt(s / static_cast<double>(proj.size()));
}

const cv::TermCriteria kLmCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-15);
const int kLmRuns = 10;           // solvePnPRefineLM runs at most, each from the previous answer
const double kLmStill = 1e-12;    // a run that moves the pose less than this (rad, relative) ends them

Pose pose_of(const cv::Mat &r, const cv::Mat &t) {
    return Pose{cv::Vec3d(r.at<double>(0), r.at<double>(1), r.at<double>(2)),
                cv::Vec3d(t.at<double>(0), t.at<double>(1), t.at<double>(2))};
}

// OpenCV's planar pipeline: IPPE's solutions, each refined by solvePnP(ITERATIVE,
// useExtrinsicGuess) and then by solvePnPRefineLM, run again from its own answer
// until a run moves it less than kLmStill (one run stops short: on these views
// a second run still moved the pose by up to 6e-9 rad); the last move is kept
// as the check.
std::vector<CvPose> cv_planar(const Obs &o, const cv::Matx33d &K, const cv::Mat &D, int *runs) {
    std::vector<cv::Mat> rv, tv;
    cv::solvePnPGeneric(o.obj, o.img, K, D, rv, tv, false, cv::SOLVEPNP_IPPE);
    std::vector<CvPose> out;
    for (size_t k = 0; k < rv.size(); ++k) {
        cv::Mat r = rv[k].clone(), t = tv[k].clone();
        cv::solvePnP(o.obj, o.img, K, D, r, t, true, cv::SOLVEPNP_ITERATIVE);
        CvPose c;
        c.p = pose_of(r, t);
        for (int run = 1; run <= kLmRuns; ++run) {
            cv::solvePnPRefineLM(o.obj, o.img, K, D, r, t, kLmCriteria);
            Pose next = pose_of(r, t);
            c.moved_r = rot_diff(next.r, c.p.r);
            c.moved_t = trans_rel(next.t, c.p.t);
            c.p = next;
            *runs = std::max(*runs, run);
            if (c.moved_r < kLmStill && c.moved_t < kLmStill) break;
        }
        c.rms = cv_rms(o, K, D, c.p);
        out.push_back(c);
    }
    std::sort(out.begin(), out.end(), [](const CvPose &a, const CvPose &b) { return a.rms < b.rms; });
    return out;
}

struct PoseStats {
    int views = 0, failed = 0;
    int zcal_two = 0, cv_two = 0, cv_collapsed = 0, second_compared = 0;
    double best_r = 0, best_t = 0, second_r = 0, second_t = 0;
    double cv_moved_r = 0, cv_moved_t = 0;  // the last solvePnPRefineLM run's move
    int cv_runs = 0;                         // solvePnPRefineLM runs needed at most
    double drms = 0;  // |RMS zcal - RMS OpenCV| of the best solution
    double best_sd = 0, second_sd = 0;  // the differences in zcal's standard deviations (Mahalanobis)
    int ambiguous = 0;                  // compared views zcal flags ZCAL_POSE_AMBIGUOUS
    double amb_r = 0, amb_t = 0;        // their second solutions' differences
    std::string worst_view, second_worst;  // second_worst: that view's RMS, zcal's iterations and stop
};

// The difference between two poses in zcal's standard deviations: sqrt(d' C^-1 d)
// over the 6 parameters, d = (rvec, tvec) difference, C zcal's covariance.
double in_sd(const zcal_pose_solution &z, const Pose &c) {
    cv::Matx66d C;
    cv::Vec6d d;
    for (int i = 0; i < 36; ++i) C(i / 6, i % 6) = static_cast<double>(z.cov[i]);
    Pose p = pose_of(z.pose);
    for (int i = 0; i < 3; ++i) {
        d[i] = p.r[i] - c.r[i];
        d[i + 3] = p.t[i] - c.t[i];
    }
    cv::Matx66d Ci = C.inv(cv::DECOMP_SVD);
    return std::sqrt(std::max(0.0, (d.t() * Ci * d)(0)));
}

void pose_view(const Camera &cam, const View &v, PoseStats *ps) {
    Obs o = obs_of(v);
    cv::Matx33d K = K_of(cam.z);
    cv::Mat D = D_of(cam.z);
    zcal_pose_result res;
    zcal_status s = zcal_pose_planar(&cam.z, v.board.data(), v.image.data(), static_cast<uint32_t>(v.board.size()),
                                     nullptr, &res);
    ++ps->views;
    if (s != ZCAL_OK) {
        ++ps->failed;
        std::printf("  note  %s, view %s: zcal_pose_planar returned %s\n", cam.name.c_str(), v.name.c_str(), st(s));
        return;
    }
    std::vector<CvPose> c = cv_planar(o, K, D, &ps->cv_runs);
    if (c.empty()) {
        ++ps->failed;
        std::printf("  note  %s, view %s: OpenCV's IPPE returned no solution\n", cam.name.c_str(), v.name.c_str());
        return;
    }
    for (const CvPose &x : c) {
        ps->cv_moved_r = std::max(ps->cv_moved_r, x.moved_r);
        ps->cv_moved_t = std::max(ps->cv_moved_t, x.moved_t);
    }
    Pose z0 = pose_of(res.sol[0].pose);
    double dr = rot_diff(z0.r, c[0].p.r), dt = trans_rel(z0.t, c[0].p.t);
    if (dr > ps->best_r || dt > ps->best_t) ps->worst_view = v.name;
    ps->best_r = std::max(ps->best_r, dr);
    ps->best_t = std::max(ps->best_t, dt);
    ps->best_sd = std::max(ps->best_sd, in_sd(res.sol[0], c[0].p));
    ps->drms = std::max(ps->drms, std::fabs(static_cast<double>(res.sol[0].rms) - c[0].rms));
    if (res.count == 2) ++ps->zcal_two;
    bool cv_distinct = c.size() == 2 && rot_diff(c[0].p.r, c[1].p.r) > 1e-3;
    if (c.size() == 2 && !cv_distinct) ++ps->cv_collapsed;
    if (cv_distinct) ++ps->cv_two;
    if (res.count == 2 && cv_distinct) {
        Pose z1 = pose_of(res.sol[1].pose);
        ++ps->second_compared;
        double r1 = rot_diff(z1.r, c[1].p.r);
        if (r1 > ps->second_r) {
            char buf[200];
            std::snprintf(buf, sizeof buf, "%s (RMS zcal %.4f px, OpenCV %.4f px; zcal %u iterations, stop %s)",
                          v.name.c_str(), static_cast<double>(res.sol[1].rms), c[1].rms, res.sol[1].iterations,
                          zcal_stop_str(res.sol[1].stop));
            ps->second_worst = buf;
        }
        ps->second_r = std::max(ps->second_r, r1);
        ps->second_t = std::max(ps->second_t, trans_rel(z1.t, c[1].p.t));
        ps->second_sd = std::max(ps->second_sd, in_sd(res.sol[1], c[1].p));
        if (res.flags & ZCAL_POSE_AMBIGUOUS) {
            ++ps->ambiguous;
            ps->amb_r = std::max(ps->amb_r, r1);
            ps->amb_t = std::max(ps->amb_t, trans_rel(z1.t, c[1].p.t));
        }
    }
}

// absolute: the bounds in radians and relative translation hold for the best
// solution (well-determined boards); otherwise (a weakly determined pose) the
// bound is in zcal's standard deviations and the angles are printed.
void pose_report(const std::string &what, const PoseStats &ps, bool absolute) {
    figure(ps.failed == 0, "pose, %s: %d views, solved by both: %d (all)", what.c_str(), ps.views,
           ps.views - ps.failed);
    figure(ps.cv_moved_r <= kCvConverged && ps.cv_moved_t <= kCvConverged,
           "pose, %s: OpenCV converged: solvePnPRefineLM run up to %d times, the last run moved it by %.1e rad, "
           "%.1e relative (<= %.0e)",
           what.c_str(), ps.cv_runs, ps.cv_moved_r, ps.cv_moved_t, kCvConverged);
    if (absolute) {
        figure(ps.best_r <= kPoseRot, "pose, %s: best solution, rotation: max %.2e rad (<= %.0e), worst view %s",
               what.c_str(), ps.best_r, kPoseRot, ps.worst_view.c_str());
        figure(ps.best_t <= kPoseTrans, "pose, %s: best solution, translation: max %.2e relative (<= %.0e)",
               what.c_str(), ps.best_t, kPoseTrans);
        info("pose, %s: best solution, |RMS zcal - RMS OpenCV| max %.1e px; the difference in zcal's standard "
             "deviations max %.1e",
             what.c_str(), ps.drms, ps.best_sd);
    } else {
        info("pose, %s: best solution, rotation max %.2e rad, translation max %.2e relative, |RMS zcal - RMS OpenCV| "
             "max %.1e px",
             what.c_str(), ps.best_r, ps.best_t, ps.drms);
        figure(ps.best_sd <= kPoseSd, "pose, %s: best solution vs OpenCV's, in zcal's standard deviations: max %.1e "
               "(<= %.0e)",
               what.c_str(), ps.best_sd, kPoseSd);
    }
    info("pose, %s: two solutions: zcal in %d views, OpenCV (distinct after refinement) in %d, OpenCV's two "
         "refined into one in %d",
         what.c_str(), ps.zcal_two, ps.cv_two, ps.cv_collapsed);
    if (ps.second_compared > 0) {
        // A clear view's second solution is a poor minimum (RMS of several pixels):
        // there the cost is flat and Gauss-Newton converges only linearly, and
        // zcal's LM stops, by its policy, once a step is below ZCAL_LM_SIGMA_STEP
        // standard deviations (in float, once the cost no longer resolves the
        // decrease). The bound is put in those units; the angle and the
        // translation are printed. (An ambiguous view's poses are weakly
        // determined, so the same fraction of a standard deviation is a larger angle.)
        info("pose, %s: second solution (%d views where both have two): rotation max %.2e rad, translation max "
             "%.2e relative; largest rotation difference in %s",
             what.c_str(), ps.second_compared, ps.second_r, ps.second_t, ps.second_worst.c_str());
        figure(ps.second_sd <= kPoseSd,
               "pose, %s: second solution vs OpenCV's second, in zcal's standard deviations: max %.1e (<= %.0e)",
               what.c_str(), ps.second_sd, kPoseSd);
        info("pose, %s: of them flagged ZCAL_POSE_AMBIGUOUS by zcal: %d, their second solutions off by rotation max "
             "%.2e rad, translation max %.2e relative",
             what.c_str(), ps.ambiguous, ps.amb_r, ps.amb_t);
    }
}

struct Rng {
    std::mt19937_64 g;
    explicit Rng(uint64_t seed) : g(seed) {}
    double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); }
    double gauss(double s) { return std::normal_distribution<double>(0.0, s)(g); }
};

// A random pose of a 9x6 board (pitch 1) whose points all lie inside the image
// and inside 0.95 of the valid radius; exact projections in double.
struct SynthView {
    Pose truth;
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> exact;
};

SynthView synth_view(const Camera &cam, Rng &rng, double tilt_lo, double tilt_hi, double z_lo = 9, double z_hi = 24) {
    const double lim = 0.95 * radius_limit(cam.z);
    cv::Matx33d K = K_of(cam.z);
    cv::Mat D = D_of(cam.z);
    for (int attempt = 0; attempt < 100000; ++attempt) {
        SynthView sv;
        double tilt = rng.uni(tilt_lo, tilt_hi) * CV_PI / 180, az = rng.uni(0, 2 * CV_PI);
        double spin = rng.uni(-CV_PI, CV_PI);
        cv::Vec3d axis(std::cos(az), std::sin(az), 0);
        cv::Matx33d Rt, Rs;
        cv::Rodrigues(axis * tilt, Rt);
        cv::Rodrigues(cv::Vec3d(0, 0, spin), Rs);
        cv::Matx33d R = Rt * Rs;
        double z = rng.uni(z_lo, z_hi);
        cv::Vec3d T(rng.uni(-0.45, 0.45) * z, rng.uni(-0.35, 0.35) * z, z);
        cv::Vec3d c(4, 2.5, 0);
        cv::Vec3d t = T - R * c;
        cv::Rodrigues(R, sv.truth.r);
        sv.truth.t = t;
        bool ok = true;
        for (int j = 0; j < 6 && ok; ++j) {
            for (int i = 0; i < 9 && ok; ++i) {
                cv::Vec3d X(i, j, 0), Xc = R * X + t;
                double xn = Xc[0] / Xc[2], yn = Xc[1] / Xc[2];
                ok = Xc[2] > 0 && std::hypot(xn, yn) < lim;
                sv.obj.emplace_back(i, j, 0);
            }
        }
        if (!ok) continue;
        cv::projectPoints(sv.obj, sv.truth.r, sv.truth.t, K, D, sv.exact);
        for (const cv::Point2d &p : sv.exact) {
            ok = ok && p.x >= 0 && p.y >= 0 && p.x <= cam.width - 1 && p.y <= cam.height - 1;
        }
        if (ok) return sv;
    }
    die("no board pose fits inside the image of %s", cam.name.c_str());
}

View view_of(const SynthView &sv, Rng &rng, double noise, const char *name) {
    View v;
    v.name = name;
    for (size_t i = 0; i < sv.obj.size(); ++i) {
        v.board.push_back(zcal_point2{zr(sv.obj[i].x), zr(sv.obj[i].y)});
        v.image.push_back(zcal_point2{zr(sv.exact[i].x + rng.gauss(noise)), zr(sv.exact[i].y + rng.gauss(noise))});
    }
    return v;
}

void pose_synthetic(const Camera &cam, uint64_t seed, int views, double tilt_lo, double tilt_hi, double z_lo,
                    double z_hi, const char *kind, bool absolute) {
    Rng rng(seed);
    PoseStats ps;
    for (int k = 0; k < views; ++k) {
        SynthView sv = synth_view(cam, rng, tilt_lo, tilt_hi, z_lo, z_hi);
        char name[32];
        std::snprintf(name, sizeof name, "synth%02d", k);
        pose_view(cam, view_of(sv, rng, 0.1, name), &ps);
    }
    char what[160];
    std::snprintf(what, sizeof what, "%s, %d %s views (tilt %.0f..%.0f deg, 0.1 px noise)", cam.name.c_str(), views,
                  kind, tilt_lo, tilt_hi);
    pose_report(what, ps, absolute);
}

// Standard deviations of zcal's covariance against the spread over noise draws.
void pose_sigma(const Camera &cam, uint64_t seed) {
    Rng rng(seed);
    SynthView sv = synth_view(cam, rng, 35, 45);
    const int draws = 300;
    const double noise = 0.3;
    double sum[6] = {0}, sum2[6] = {0}, var[6] = {0};
    int used = 0, amb = 0;
    for (int d = 0; d < draws; ++d) {
        View v = view_of(sv, rng, noise, "draw");
        zcal_pose_result res;
        zcal_status s = zcal_pose_planar(&cam.z, v.board.data(), v.image.data(),
                                         static_cast<uint32_t>(v.board.size()), nullptr, &res);
        if (s != ZCAL_OK) continue;
        if (res.flags & ZCAL_POSE_AMBIGUOUS) ++amb;
        ++used;
        const zcal_pose &p = res.sol[0].pose;
        for (int i = 0; i < 6; ++i) {
            double x = static_cast<double>(i < 3 ? p.rvec[i % 3] : p.tvec[i % 3]);
            sum[i] += x;
            sum2[i] += x * x;
            var[i] += static_cast<double>(res.sol[0].cov[i * 6 + i]);
        }
    }
    figure(used == draws && amb == 0, "pose sigma, %s: %d draws of %.1f px noise, solved %d, ambiguous %d", cam.name.c_str(),
           draws, noise, used, amb);
    if (used < 2) return;
    static const char *const names[6] = {"rx", "ry", "rz", "tx", "ty", "tz"};
    std::string line;
    double lo = 1e300, hi = 0;
    for (int i = 0; i < 6; ++i) {
        double mean = sum[i] / used;
        double spread = std::sqrt(std::max(0.0, (sum2[i] - used * mean * mean) / (used - 1)));
        double predicted = std::sqrt(var[i] / used);
        double ratio = spread / predicted;
        lo = std::min(lo, ratio);
        hi = std::max(hi, ratio);
        char buf[64];
        std::snprintf(buf, sizeof buf, "%s%s %.3f", i ? ", " : "", names[i], ratio);
        line += buf;
    }
    figure(lo >= kSigmaLo && hi <= kSigmaHi, "pose sigma, %s: spread / covariance sigma: %s (in [%.2f, %.2f])",
           cam.name.c_str(), line.c_str(), kSigmaLo, kSigmaHi);
}

// ---- 2. undistorted points ---------------------------------------------------------

void undistort_check(const Camera &cam, int step) {
    const zcal_camera &c = cam.z;
    const double rv = radius_limit(c);
    std::vector<zcal_point2> in;
    std::vector<cv::Point2d> src;
    for (int v = 0; v < cam.height; v += step) {
        for (int u = 0; u < cam.width; u += step) {
            in.push_back(zcal_point2{zr(u), zr(v)});
            src.emplace_back(u, v);
        }
    }
    const size_t n = in.size();
    std::vector<zcal_point2> out(n);
    std::vector<zcal_status> pst(n);
    uint32_t refused = 0;
    zcal_status s = zcal_undistort_points(&c, in.data(), static_cast<uint32_t>(n), nullptr, out.data(), &refused,
                                          pst.data());
    if (s != ZCAL_OK) {
        figure(false, "undistort, %s: zcal_undistort_points returned %s", cam.name.c_str(), st(s));
        return;
    }
    cv::Matx33d K = K_of(c);
    cv::Mat D = D_of(c);
    std::vector<cv::Point2d> dst;
    auto t0 = std::chrono::steady_clock::now();
    cv::undistortPoints(src, dst, K, D, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 1000, 1e-15));
    double cv_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double fx = static_cast<double>(c.fx), fy = static_cast<double>(c.fy), sk = static_cast<double>(c.skew);
    auto kpx = [&](double dx, double dy) { return std::hypot(fx * dx + sk * dy, fy * dy); };
    // Distorted normalised radius the lens reaches at its valid radius (radial terms).
    double rd_fold = std::numeric_limits<double>::infinity();
    if (std::isfinite(rv)) {
        double r2 = rv * rv;
        rd_fold = rv * (1 + r2 * (static_cast<double>(c.dist[0]) +
                                  r2 * (static_cast<double>(c.dist[1]) + r2 * static_cast<double>(c.dist[4]))));
    }
    size_t region = 0, cv_stalled = 0, ref_failed = 0, refused_in = 0, refused_deep = 0;
    // zcal's error, over every point and over the points the lens magnifies at most
    // kMagnification times (in float the bound applies there: closer to a fold the
    // rounding of the input alone, 2^-24 of the pixel, is magnified beyond it).
    double vs_cv = 0, vs_ref = 0, vs_cv_well = 0, vs_ref_well = 0, mag_max = 0, mag_worst = 0;
    size_t well = 0;
    double cv_vs_ref_conv = 0, cv_vs_ref_stalled = 0, cv_resid_conv = 0, cv_resid_stalled = 0;
    double stalled_rmin = std::numeric_limits<double>::infinity(), refused_rmin = stalled_rmin;
    for (size_t i = 0; i < n; ++i) {
        double rx = dst[i].x, ry = dst[i].y;
        double fu, fv;
        distort<double>(c, rx, ry, &fu, &fv);
        double resid = std::hypot(fu - src[i].x, fv - src[i].y);  // OpenCV's answer distorted forward
        double xr = rx, yr = ry;
        bool ref_ok = undistort_ref(c, src[i].x, src[i].y, &xr, &yr);
        if (!ref_ok && pst[i] == ZCAL_OK) {  // from zcal's answer instead
            xr = static_cast<double>(out[i].x);
            yr = static_cast<double>(out[i].y);
            ref_ok = undistort_ref(c, src[i].x, src[i].y, &xr, &yr);
        }
        if (!ref_ok) {
            // Beyond the distorted radius of the fold no undistorted point exists:
            // there a failure is the right answer; inside it the reference must converge.
            double yd = (src[i].y - static_cast<double>(c.cy)) / fy;
            double xd = (src[i].x - static_cast<double>(c.cx) - sk * yd) / fx;
            if (std::hypot(xd, yd) < 0.999 * rd_fold) ++ref_failed;
            continue;
        }
        double rr = std::hypot(xr, yr);
        if (!(rr < rv)) continue;  // outside the valid region
        ++region;
        if (pst[i] != ZCAL_OK) {
            ++refused_in;
            refused_rmin = std::min(refused_rmin, rr / rv);
            if (rr < 0.99 * rv) ++refused_deep;
            continue;
        }
        double zx = static_cast<double>(out[i].x), zy = static_cast<double>(out[i].y);
        double mag = magnification(c, xr, yr);
        bool conditioned = mag <= kMagnification;
        well += conditioned;
        mag_max = std::max(mag_max, mag);
        double e_ref = kpx(zx - xr, zy - yr);
        if (e_ref > vs_ref) mag_worst = mag;
        vs_ref = std::max(vs_ref, e_ref);
        if (conditioned) vs_ref_well = std::max(vs_ref_well, e_ref);
        bool converged = resid <= 1e-11;
        if (converged) {
            double e_cv = kpx(zx - rx, zy - ry);
            vs_cv = std::max(vs_cv, e_cv);
            if (conditioned) vs_cv_well = std::max(vs_cv_well, e_cv);
            cv_vs_ref_conv = std::max(cv_vs_ref_conv, kpx(rx - xr, ry - yr));
            cv_resid_conv = std::max(cv_resid_conv, resid);
        } else {
            ++cv_stalled;
            cv_vs_ref_stalled = std::max(cv_vs_ref_stalled, kpx(rx - xr, ry - yr));
            cv_resid_stalled = std::max(cv_resid_stalled, resid);
            stalled_rmin = std::min(stalled_rmin, rr / rv);
        }
    }
    const std::string w = "undistort, " + cam.name;
    info("%s: %zu grid pixels (every %d px), %zu inside the valid radius %.4f; cv::undistortPoints (1000 iterations, "
         "eps 1e-15) took %.0f ms",
         w.c_str(), n, step, region, static_cast<double>(c.valid_radius), cv_ms);
    figure(refused_deep == 0, "%s: points zcal refused inside 0.99 of the valid radius: %zu (<= 0); inside it: %zu%s",
           w.c_str(), refused_deep, refused_in,
           refused_in ? (", nearest at " + std::to_string(refused_rmin) + " of the radius").c_str() : "");
    figure(ref_failed == 0, "%s: reference Newton inverse (long double) converged on every pixel inside the fold's "
           "distorted radius: %zu failed",
           w.c_str(), ref_failed);
    info("%s: OpenCV converged (forward residual <= 1e-11 px) on %zu points, max residual %.1e px, "
         "vs the reference %.1e px",
         w.c_str(), region - refused_in - cv_stalled, cv_resid_conv, cv_vs_ref_conv);
    if (cv_stalled) {
        info("%s: OpenCV's iteration stalled on %zu points (all at >= %.4f of the valid radius): forward residual up "
             "to %.1e px, off the reference by %.1e px",
             w.c_str(), cv_stalled, stalled_rmin, cv_resid_stalled, cv_vs_ref_stalled);
    }
#ifdef ZCAL_REAL_FLOAT
    info("%s: zcal vs cv::undistortPoints (where it converged): max %.2e px; vs the forward model: max %.2e px, at a "
         "point magnified %.0fx (largest %.0fx)",
         w.c_str(), vs_cv, vs_ref, mag_worst, mag_max);
    figure(vs_cv_well <= kUndistPx && vs_ref_well <= kUndistPx,
           "%s: where the lens magnifies at most %.0fx (%zu of %zu points): zcal vs cv::undistortPoints max %.2e px, "
           "vs the forward model max %.2e px (<= %.0e)",
           w.c_str(), kMagnification, well, region - refused_in, vs_cv_well, vs_ref_well, kUndistPx);
#else
    (void)vs_cv_well;
    (void)vs_ref_well;
    figure(vs_cv <= kUndistPx, "%s: zcal vs cv::undistortPoints (where it converged): max %.2e px (<= %.0e)", w.c_str(),
           vs_cv, kUndistPx);
    figure(vs_ref <= kUndistPx,
           "%s: zcal vs the forward model (every point inside): max %.2e px (<= %.0e), at a point magnified %.0fx "
           "(largest %.0fx)",
           w.c_str(), vs_ref, kUndistPx, mag_worst, mag_max);
#endif

    // The same points straight to pixels of K (new_cam = the pinhole part of cam).
    zcal_camera pin = c;
    for (zcal_real &d : pin.dist) d = 0;
    pin.valid_radius = 0;
    std::vector<zcal_point2> outp(n);
    uint32_t refused2 = 0;
    s = zcal_undistort_points(&c, in.data(), static_cast<uint32_t>(n), &pin, outp.data(), &refused2, nullptr);
    double vs_norm = 0;
    for (size_t i = 0; s == ZCAL_OK && i < n; ++i) {
        if (pst[i] != ZCAL_OK) continue;
        double x = static_cast<double>(out[i].x), y = static_cast<double>(out[i].y);
        double u = fx * x + sk * y + static_cast<double>(c.cx), v = fy * y + static_cast<double>(c.cy);
        vs_norm = std::max(vs_norm, std::hypot(static_cast<double>(outp[i].x) - u, static_cast<double>(outp[i].y) - v));
    }
    figure(s == ZCAL_OK && refused2 == refused && vs_norm <= kUndistPx,
           "%s: output in pixels of K (new_cam) vs K (x, y): max %.2e px (<= %.0e), %s, refused %u and %u", w.c_str(),
           vs_norm, kUndistPx, st(s), refused2, refused);
}

// ---- 3. map and remap ---------------------------------------------------------------

struct Map {
    zcal_umap m;
    std::vector<zcal_map_node> nodes;  // nodes_y rows of nodes_x
    cv::Mat mx, my;                    // interpolated, CV_32FC1; invalid: -1e4 (border)
    cv::Mat valid;                     // CV_8U: the pixel's four nodes are valid
    uint32_t invalid_nodes = 0;
};

const double kInvalidPos = -1e4;

bool build_map(const Camera &cam, const zcal_camera &nc, uint32_t step_log2, Map *mp) {
    zcal_status s = zcal_umap_init(&mp->m, &cam.z, &nc, static_cast<uint32_t>(cam.width),
                                   static_cast<uint32_t>(cam.height), static_cast<uint32_t>(cam.width),
                                   static_cast<uint32_t>(cam.height), step_log2);
    if (s != ZCAL_OK) {
        figure(false, "map, %s, step %u: zcal_umap_init returned %s", cam.name.c_str(), 1u << step_log2, st(s));
        return false;
    }
    const uint32_t nx = mp->m.nodes_x, ny = mp->m.nodes_y;
    if (nx != ZCAL_MAP_NODES(cam.width, step_log2) || ny != ZCAL_MAP_NODES(cam.height, step_log2)) {
        figure(false, "map, %s: nodes %u x %u, ZCAL_MAP_NODES says %u x %u", cam.name.c_str(), nx, ny,
               ZCAL_MAP_NODES(cam.width, step_log2), ZCAL_MAP_NODES(cam.height, step_log2));
        return false;
    }
    mp->nodes.assign(static_cast<size_t>(nx) * ny, zcal_map_node{0, 0});
    for (uint32_t j = 0; j < ny; ++j) {
        uint32_t inv = 0;
        s = zcal_umap_row(&mp->m, j, &mp->nodes[static_cast<size_t>(j) * nx], &inv);
        if (s != ZCAL_OK) {
            figure(false, "map, %s: zcal_umap_row(%u) returned %s", cam.name.c_str(), j, st(s));
            return false;
        }
        mp->invalid_nodes += inv;
    }
    // Bilinear between the nodes, in double, at every output pixel (what zcal_remap does in integers).
    const int S = 1 << step_log2;
    const double scale = 1.0 / static_cast<double>(1u << ZCAL_MAP_FRAC_BITS);
    mp->mx.create(cam.height, cam.width, CV_32FC1);
    mp->my.create(cam.height, cam.width, CV_32FC1);
    mp->valid.create(cam.height, cam.width, CV_8U);
    for (int y = 0; y < cam.height; ++y) {
        int j = y >> step_log2;
        double b = static_cast<double>(y - j * S) / S;
        for (int x = 0; x < cam.width; ++x) {
            int i = x >> step_log2;
            double a = static_cast<double>(x - i * S) / S;
            const zcal_map_node *n00 = &mp->nodes[static_cast<size_t>(j) * nx + static_cast<size_t>(i)];
            const zcal_map_node *n10 = n00 + 1, *n01 = n00 + nx, *n11 = n01 + 1;
            bool ok = n00->u != ZCAL_MAP_INVALID && n10->u != ZCAL_MAP_INVALID && n01->u != ZCAL_MAP_INVALID &&
                      n11->u != ZCAL_MAP_INVALID;
            double u = kInvalidPos, v = kInvalidPos;
            if (ok) {
                u = ((1 - a) * (1 - b) * n00->u + a * (1 - b) * n10->u + (1 - a) * b * n01->u + a * b * n11->u) * scale;
                v = ((1 - a) * (1 - b) * n00->v + a * (1 - b) * n10->v + (1 - a) * b * n01->v + a * b * n11->v) * scale;
            }
            mp->mx.at<float>(y, x) = static_cast<float>(u);
            mp->my.at<float>(y, x) = static_cast<float>(v);
            mp->valid.at<uint8_t>(y, x) = ok ? 1 : 0;
        }
    }
    return true;
}

struct MapError {
    double max = 0, p999 = 0, node_max = 0;
    int max_x = 0, max_y = 0;
    size_t inside = 0, no_value = 0, invalid_inside = 0;
};

MapError map_error(const Camera &cam, const zcal_camera &nc, uint32_t step_log2, const Map &mp, const cv::Mat &cx,
                   const cv::Mat &cy) {
    MapError e;
    const double rv = radius_limit(cam.z);
    const double nfx = static_cast<double>(nc.fx), nfy = static_cast<double>(nc.fy);
    const double ncx = static_cast<double>(nc.cx), ncy = static_cast<double>(nc.cy);
    std::vector<double> err;
    for (int y = 0; y < cam.height; ++y) {
        for (int x = 0; x < cam.width; ++x) {
            if (!(std::hypot((x - ncx) / nfx, (y - ncy) / nfy) < rv)) continue;
            ++e.inside;
            if (!mp.valid.at<uint8_t>(y, x)) {
                ++e.no_value;
                continue;
            }
            err.push_back(std::hypot(mp.mx.at<float>(y, x) - cx.at<float>(y, x),
                                     mp.my.at<float>(y, x) - cy.at<float>(y, x)));
            if (err.back() > e.max) {
                e.max = err.back();
                e.max_x = x;
                e.max_y = y;
            }
        }
    }
    // The nodes themselves, at the output pixels they stand for.
    const uint32_t nx = mp.m.nodes_x, ny = mp.m.nodes_y;
    const double scale = 1.0 / static_cast<double>(1u << ZCAL_MAP_FRAC_BITS);
    for (uint32_t j = 0; j < ny; ++j) {
        for (uint32_t i = 0; i < nx; ++i) {
            int x = static_cast<int>(i << step_log2), y = static_cast<int>(j << step_log2);
            if (x >= cam.width || y >= cam.height) continue;
            const zcal_map_node &n = mp.nodes[static_cast<size_t>(j) * nx + i];
            // (a node within 1e-4 of the radius may fall either side of it by rounding)
            bool inside = std::hypot((x - ncx) / nfx, (y - ncy) / nfy) < (1 - 1e-4) * rv;
            if (n.u == ZCAL_MAP_INVALID) {
                if (inside) ++e.invalid_inside;
                continue;
            }
            e.node_max = std::max(e.node_max, std::hypot(n.u * scale - cx.at<float>(y, x), n.v * scale - cy.at<float>(y, x)));
        }
    }
    if (!err.empty()) e.p999 = percentile(err, 0.999);
    return e;
}

// A sharp-edged test image: a checkerboard of 8 px squares, thin diagonal lines and disks, 0 and 255 only.
cv::Mat sharp_pattern(int w, int h) {
    cv::Mat img(h, w, CV_8U);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.at<uint8_t>(y, x) = (((x >> 3) + (y >> 3)) & 1) ? 255 : 0;
    for (int k = 0; k < 12; ++k) {
        cv::line(img, cv::Point(k * 60, 0), cv::Point(k * 60 - 300, h - 1), cv::Scalar(k & 1 ? 0 : 255), 1, cv::LINE_8);
    }
    for (int k = 0; k < 6; ++k) {
        cv::circle(img, cv::Point(80 + k * 100, 120 + (k & 1) * 240), 30, cv::Scalar(k & 1 ? 255 : 0), cv::FILLED,
                   cv::LINE_8);
    }
    return img;
}

struct RemapStats {
    double share = 0;
    int max = 0;
    double mean = 0;
};

// Over every pixel, or where mask is non-zero.
RemapStats compare_images(const cv::Mat &a, const cv::Mat &b, const cv::Mat &mask) {
    RemapStats r;
    size_t within = 0, total = 0;
    double sum = 0;
    for (int y = 0; y < a.rows; ++y) {
        for (int x = 0; x < a.cols; ++x) {
            if (!mask.empty() && !mask.at<uint8_t>(y, x)) continue;
            int d = std::abs(static_cast<int>(a.at<uint8_t>(y, x)) - static_cast<int>(b.at<uint8_t>(y, x)));
            r.max = std::max(r.max, d);
            within += d <= 1;
            sum += d;
            ++total;
        }
    }
    r.share = total ? static_cast<double>(within) / static_cast<double>(total) : 0;
    r.mean = total ? sum / static_cast<double>(total) : 0;
    return r;
}

// zcal_remap_* row by row, each output row given exactly the source rows zcal_remap_span() names.
bool zcal_remap_image(const Map &mp, const cv::Mat &src, cv::Mat *dst, uint32_t *max_span, std::string *why) {
    zcal_remap r;
    std::vector<zcal_map_node> nodes(2u * mp.m.nodes_x);
    zcal_status s = zcal_remap_init(&r, &mp.m, nodes.data(), nodes.size(), 0);
    if (s != ZCAL_OK) {
        *why = std::string("zcal_remap_init: ") + st(s);
        return false;
    }
    std::vector<const uint8_t *> rows(static_cast<size_t>(src.rows));
    for (int y = 0; y < src.rows; ++y) rows[static_cast<size_t>(y)] = src.ptr<uint8_t>(y);
    dst->create(src.rows, src.cols, CV_8U);
    *max_span = 0;
    for (int y = 0; y < dst->rows; ++y) {
        uint32_t first = 0, count = 0;
        s = zcal_remap_span(&r, &first, &count);
        if (s != ZCAL_OK || first + count > static_cast<uint32_t>(src.rows)) {
            *why = "zcal_remap_span, row " + std::to_string(y) + ": " + st(s) + ", rows " + std::to_string(first) +
                   " + " + std::to_string(count);
            return false;
        }
        *max_span = std::max(*max_span, count);
        const uint8_t *const *table = count ? &rows[first] : rows.data();
        s = zcal_remap_row(&r, table, first, count, dst->ptr<uint8_t>(y));
        if (s != ZCAL_OK) {
            *why = "zcal_remap_row, row " + std::to_string(y) + ": " + st(s);
            return false;
        }
    }
    uint32_t a = 0, b = 0;
    if (zcal_remap_span(&r, &a, &b) != ZCAL_ERR_STATE) {
        *why = "zcal_remap_span after the last row did not return ZCAL_ERR_STATE";
        return false;
    }
    return true;
}

void remap_images(const Camera &cam, const char *what, const Map &mp, const cv::Mat &cvx, const cv::Mat &cvy,
                  const std::vector<std::pair<std::string, cv::Mat>> &images) {
    std::vector<zcal_map_node> scratch(2u * mp.m.nodes_x);
    uint32_t ring = 0;
    zcal_status s = zcal_umap_strip_rows(&mp.m, scratch.data(), &ring);
    if (s != ZCAL_OK) {
        figure(false, "remap, %s: zcal_umap_strip_rows returned %s", what, st(s));
        return;
    }
    for (const auto &im : images) {
        if (im.second.cols != cam.width || im.second.rows != cam.height) die("%s: not %dx%d", im.first.c_str(), cam.width, cam.height);
        cv::Mat out, ref, own;
        uint32_t span = 0;
        std::string why;
        if (!zcal_remap_image(mp, im.second, &out, &span, &why)) {
            figure(false, "remap, %s, %s: %s", what, im.first.c_str(), why.c_str());
            continue;
        }
        figure(span <= ring, "remap, %s, %s: largest span of source rows %u, ring from zcal_umap_strip_rows %u "
               "(span <= ring)", what, im.first.c_str(), span, ring);
        cv::remap(im.second, ref, mp.mx, mp.my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
        RemapStats a = compare_images(out, ref, cv::Mat());
        figure(a.share >= kRemapShare, "remap, %s, %s: vs cv::remap on zcal's map: %.4f %% within 1 grey level "
               "(>= %.1f %%), max %d, mean %.4f", what, im.first.c_str(), 100 * a.share, 100 * kRemapShare, a.max, a.mean);
        cv::remap(im.second, own, cvx, cvy, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
        RemapStats b = compare_images(out, own, mp.valid);
        info("remap, %s, %s: vs cv::remap on OpenCV's own map (pixels with a zcal value): %.3f %% within 1 grey "
             "level, max %d, mean %.4f", what, im.first.c_str(), 100 * b.share, b.max, b.mean);
    }
}

void map_camera(const Camera &cam, double bound16, const std::vector<std::pair<std::string, cv::Mat>> &images) {
    // The new cameras of alpha 0 and 1 (bounded), then the source's own pinhole
    // K as the output camera (for information: no zoom, the usual test setting).
    for (int kind = 0; kind < 3; ++kind) {
        const bool own_k = kind == 2;
        const double alpha = kind;
        zcal_camera nc = cam.z;
        zcal_rect valid{0, 0, static_cast<uint32_t>(cam.width), static_cast<uint32_t>(cam.height)};
        char what[96];
        if (own_k) {
            for (zcal_real &d : nc.dist) d = 0;
            nc.valid_radius = 0;
            std::snprintf(what, sizeof what, "%s, new camera = its own K", cam.name.c_str());
        } else {
            zcal_status s = zcal_undistort_new_camera(&cam.z, static_cast<uint32_t>(cam.width),
                                                      static_cast<uint32_t>(cam.height), zr(alpha), 0, 0, &nc,
                                                      &valid);
            std::snprintf(what, sizeof what, "%s, alpha %.0f", cam.name.c_str(), alpha);
            if (s != ZCAL_OK) {
                figure(false, "map, %s: zcal_undistort_new_camera returned %s", what, st(s));
                continue;
            }
            info("map, %s: new camera fx %.2f fy %.2f cx %.2f cy %.2f, valid rectangle %ux%u at (%u, %u)", what,
                 static_cast<double>(nc.fx), static_cast<double>(nc.fy), static_cast<double>(nc.cx),
                 static_cast<double>(nc.cy), valid.width, valid.height, valid.x, valid.y);
        }
        cv::Matx33d Kn(static_cast<double>(nc.fx), 0, static_cast<double>(nc.cx), 0, static_cast<double>(nc.fy),
                       static_cast<double>(nc.cy), 0, 0, 1);
        cv::Mat cvx, cvy;
        cv::initUndistortRectifyMap(K_of(cam.z), D_of(cam.z), cv::noArray(), Kn, cv::Size(cam.width, cam.height),
                                    CV_32FC1, cvx, cvy);
        for (uint32_t lg : {3u, 4u, 5u}) {
            if (own_k && lg != 4) continue;
            Map mp;
            if (!build_map(cam, nc, lg, &mp)) continue;
            MapError e = map_error(cam, nc, lg, mp, cvx, cvy);
            char head[256];
            std::snprintf(head, sizeof head, "map, %s, step %2u: vs initUndistortRectifyMap over %zu pixels inside",
                          what, 1u << lg, e.inside - e.no_value);
            // The goal holds at step 16 for the source's own K (cv::undistort's
            // default output camera); the wider fields of alpha 0 and 1 reach the
            // high-curvature corners and meet it at step 8 (step 16 printed).
            if (own_k || lg == 3) {
                figure(e.max <= bound16, "%s: max %.4f px at (%d, %d), 99.9th percentile %.4f px (max <= %.2f)", head,
                       e.max, e.max_x, e.max_y, e.p999, bound16);
            } else {
                info("%s: max %.4f px at (%d, %d), 99.9th percentile %.4f px", head, e.max, e.max_x, e.max_y, e.p999);
            }
            if (own_k) continue;
            if (lg == 4) {
                figure(e.invalid_inside == 0, "map, %s, step 16: invalid nodes inside the valid radius: %zu (<= 0)",
                       what, e.invalid_inside);
                info("map, %s, step 16: the nodes vs OpenCV's map at their own pixels: max %.4f px (zcal lowers "
                     "each node by half its cell's curvature error)",
                     what, e.node_max);
                info("map, %s, step 16: %u invalid nodes, %zu pixels inside the radius without a value (a node of "
                     "their cell is beyond it)",
                     what, mp.invalid_nodes, e.no_value);
                remap_images(cam, what, mp, cvx, cvy, images);
            }
        }
    }
}

void print_camera(const Camera &c, const char *how) {
    const zcal_camera &z = c.z;
    info("camera %s (%s): fx %.4f fy %.4f cx %.4f cy %.4f, k1 %.5f k2 %.5f p1 %.6f p2 %.6f k3 %.5f, valid radius %.4f",
         c.name.c_str(), how, static_cast<double>(z.fx), static_cast<double>(z.fy), static_cast<double>(z.cx),
         static_cast<double>(z.cy), static_cast<double>(z.dist[0]), static_cast<double>(z.dist[1]),
         static_cast<double>(z.dist[2]), static_cast<double>(z.dist[3]), static_cast<double>(z.dist[4]),
         static_cast<double>(z.valid_radius));
}

}  // namespace

int main(int argc, char **argv) {
    if (argc > 2) die("usage: check_use [BUILD]");
    const std::string B = argc > 1 ? argv[1] : "build";
    const auto t0 = std::chrono::steady_clock::now();
    std::printf("use the calibration: zcal (%s) against OpenCV %s\n", kPrecision, CV_VERSION);
    cv::setNumThreads(1);

    CornerFile lf = read_corners(B + "/data/left.corners"), rf = read_corners(B + "/data/right.corners");
    double lrms = 0, rrms = 0;
    Camera left = calibrate("sample left", lf, &lrms), right = calibrate("sample right", rf, &rrms);
    Camera strong = strong_camera(), lens5 = lens5_camera();
    print_camera(left, ("zcal_calib_solve of left.corners, RMS " + std::to_string(lrms) + " px").c_str());
    print_camera(right, ("zcal_calib_solve of right.corners, RMS " + std::to_string(rrms) + " px").c_str());
    print_camera(strong, "synthetic, valid radius from zcal_camera_valid_radius");
    print_camera(lens5, "synthetic, valid radius from zcal_camera_valid_radius");
    {
        double want = fold_radius(-0.4, 0, 0);
        figure(std::fabs(static_cast<double>(strong.z.valid_radius) - want) <= 1e-4 * want,
               "zcal_camera_valid_radius, k1 = -0.4: %.6f, 1/sqrt(1.2) = %.6f (within 1e-4 relative)",
               static_cast<double>(strong.z.valid_radius), want);
    }

    std::printf("1. pose: zcal_pose_planar vs solvePnPGeneric(IPPE) + solvePnP(ITERATIVE, guess) + "
                "solvePnPRefineLM(COUNT+EPS, 100, 1e-15), re-run until it moves < 1e-12\n");
    for (const auto &side : {std::make_pair(&left, &lf), std::make_pair(&right, &rf)}) {
        PoseStats ps;
        for (const View &v : side.second->views) pose_view(*side.first, v, &ps);
        pose_report(side.first->name + " (OpenCV's sample views)", ps, true);
    }
    pose_synthetic(strong, 11, 20, 3, 60, 9, 24, "synthetic", true);
    pose_synthetic(lens5, 12, 20, 3, 60, 9, 24, "synthetic", true);
    // small in the image and nearly head-on: the planar ambiguity, two solutions
    // of similar RMS, and a weakly determined tilt
    pose_synthetic(lens5, 13, 10, 0, 4, 45, 70, "distant near-frontal", false);
    pose_sigma(strong, 21);
    pose_sigma(lens5, 22);

    std::printf("2. undistorted points: zcal_undistort_points vs cv::undistortPoints, in pixels of K\n");
    undistort_check(left, 4);
    undistort_check(strong, 2);

    std::printf("3. map (zcal_umap_*, bilinear between nodes) vs cv::initUndistortRectifyMap; remap (zcal_remap_*) "
                "vs cv::remap\n");
    cv::Mat photo = cv::imread(B + "/data/opencv/left01.jpg", cv::IMREAD_GRAYSCALE);
    if (photo.empty()) die("cannot read %s/data/opencv/left01.jpg", B.c_str());
    std::vector<std::pair<std::string, cv::Mat>> images = {{"left01.jpg", photo},
                                                          {"sharp pattern", sharp_pattern(640, 480)}};
    map_camera(left, kMapSample, images);
    map_camera(strong, kMapStrong, images);

    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (g_missed == 0) {
        std::printf("verdict: PASS, %d figures within their bounds (%.1f s)\n", g_figures, secs);
        return 0;
    }
    std::printf("verdict: FAIL, %d of %d figures missed their bound (%.1f s)\n", g_missed, g_figures, secs);
    return 1;
}
