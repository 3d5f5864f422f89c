// cv::calibrateCamera with the flags equivalent to zcal's options.
//
// Equivalences:
//   --dist none        CALIB_FIX_K1 | FIX_K2 | FIX_K3 | ZERO_TANGENT_DIST
//   --dist k1          CALIB_FIX_K2 | FIX_K3 | ZERO_TANGENT_DIST
//   --dist k1k2        CALIB_FIX_K3 | ZERO_TANGENT_DIST
//   --dist k1k2p1p2    CALIB_FIX_K3
//   --fix-aspect       CALIB_FIX_ASPECT_RATIO (ratio 1: the start matrix is the identity)
//   --fix-principal-point  CALIB_FIX_PRINCIPAL_POINT (OpenCV's start: the image centre)
//   --skew             no equivalent: OpenCV runs without skew, and the tools say so.
//   --robust           no equivalent: compare gives OpenCV only the points zcal kept.
// OpenCV's own stop rule is TermCriteria(COUNT + EPS, 30, DBL_EPSILON); we pass
// COUNT = opt.cv_max_iterations (default 100) so it is not cut short, and print it.
#include <cfloat>
#include <chrono>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "calib.hpp"

namespace zc {

namespace {

constexpr double kMaxDenseBytes = 1024.0 * 1024 * 1024;

int cv_flags(const SolveOptions &opt) {
    int f = 0;
    switch (opt.dist) {
    case Dist::None: f |= cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST; break;
    case Dist::K1: f |= cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST; break;
    case Dist::K1K2: f |= cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST; break;
    case Dist::K1K2P1P2: f |= cv::CALIB_FIX_K3; break;
    case Dist::K1K2P1P2K3: break;
    }
    if (opt.fix_aspect) f |= cv::CALIB_FIX_ASPECT_RATIO;
    if (opt.fix_principal_point) f |= cv::CALIB_FIX_PRINCIPAL_POINT;
    return f;
}

using ObjectPoints = std::vector<std::vector<cv::Point3f>>;
using ImagePoints = std::vector<std::vector<cv::Point2f>>;

// What cv::calibrateCamera returns.
struct CvSolution {
    cv::Mat K, D, std_in, std_ex, per_view;
    std::vector<cv::Mat> rvecs, tvecs;
    double rms = 0;
};

// The given views as OpenCV's float point lists.
void to_cv_points(const CornerSet &set, const std::vector<std::size_t> &views, ObjectPoints *obj,
                  ImagePoints *img) {
    for (std::size_t i : views) {
        const CornerView &v = set.views[i];
        obj->emplace_back();
        img->emplace_back();
        for (const CornerPoint &p : v.points) {
            obj->back().emplace_back(static_cast<float>(p.X), static_cast<float>(p.Y), 0.0f);
            img->back().emplace_back(static_cast<float>(p.u), static_cast<float>(p.v));
        }
    }
}

// True (with r's status set) when OpenCV's dense solver for this many views
// would need more memory than this tool gives it.
bool too_large_for_opencv(std::size_t nviews, CalibResult *r) {
    // OpenCV 4.6 solves the normal equations densely: (6 views + 18)^2 doubles.
    const double dense_bytes = 8.0 * (6.0 * nviews + 18) * (6.0 * nviews + 18);
    if (!(dense_bytes > kMaxDenseBytes)) return false;
    r->status = kStatusTooLargeForOpenCv;
    r->status_message = "its dense normal matrix for " + std::to_string(nviews) + " views would take " +
                        std::to_string(static_cast<long long>(dense_bytes / (1 << 20))) + " MiB, more than the " +
                        std::to_string(static_cast<long long>(kMaxDenseBytes / (1 << 20))) +
                        " MiB this tool gives it";
    return true;
}

// cv::calibrateCamera opt.repeat times (each timed into r->times_ms), with
// threads threads if > 0; false, with r's status set, if OpenCV throws.
bool timed_solves(const ObjectPoints &obj, const ImagePoints &img, cv::Size size, int flags,
                  const SolveOptions &opt, int threads, CvSolution *sol, CalibResult *r) {
    int old_threads = cv::getNumThreads();
    if (threads > 0) cv::setNumThreads(threads);
    r->threads = cv::getNumThreads();
    cv::TermCriteria crit(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, opt.cv_max_iterations,
                          DBL_EPSILON);
    int repeat = opt.repeat < 1 ? 1 : opt.repeat;
    try {
        for (int rep = 0; rep < repeat; ++rep) {
            sol->K = cv::Mat::eye(3, 3, CV_64F);
            sol->D = cv::Mat::zeros(1, 5, CV_64F);
            auto t0 = std::chrono::steady_clock::now();
            sol->rms = cv::calibrateCamera(obj, img, size, sol->K, sol->D, sol->rvecs, sol->tvecs, sol->std_in,
                                           sol->std_ex, sol->per_view, flags, crit);
            auto t1 = std::chrono::steady_clock::now();
            r->times_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        }
    } catch (const std::exception &e) {  // cv::Exception, or std::bad_alloc
        if (threads > 0) cv::setNumThreads(old_threads);
        r->status = "opencv_error";
        r->status_message = e.what();
        return false;
    }
    if (threads > 0) cv::setNumThreads(old_threads);
    return true;
}

// OpenCV's intrinsics and their standard deviations into r.
void copy_camera(const CvSolution &sol, CalibResult *r) {
    const cv::Mat &K = sol.K, &D = sol.D, &std_in = sol.std_in;
    r->camera.fx = K.at<double>(0, 0);
    r->camera.fy = K.at<double>(1, 1);
    r->camera.cx = K.at<double>(0, 2);
    r->camera.cy = K.at<double>(1, 2);
    r->camera.skew = 0;
    for (int i = 0; i < 5 && i < static_cast<int>(D.total()); ++i) r->camera.dist[i] = D.at<double>(i);
    // stdDeviationsIntrinsics: fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6 s1..s4 tx ty.
    if (std_in.total() >= 9) {
        r->std.fx = std_in.at<double>(0);
        r->std.fy = std_in.at<double>(1);
        r->std.cx = std_in.at<double>(2);
        r->std.cy = std_in.at<double>(3);
        for (int i = 0; i < 5; ++i) r->std.dist[i] = std_in.at<double>(4 + i);
        r->have_std = true;
    }
}

// The per-view RMS and poses, and the point and view counts, into r.
void copy_views(const CvSolution &sol, const CornerSet &set, const std::vector<std::size_t> &views,
                const ImagePoints &img, CalibResult *r) {
    std::size_t n = 0;
    for (std::size_t k = 0; k < views.size(); ++k) {
        ViewResult v;
        v.name = set.views[views[k]].name;
        v.rms = sol.per_view.at<double>(static_cast<int>(k));
        for (int j = 0; j < 3; ++j) {
            v.rvec[j] = sol.rvecs[k].at<double>(j);
            v.tvec[j] = sol.tvecs[k].at<double>(j);
        }
        v.points = static_cast<std::uint32_t>(img[k].size());
        n += img[k].size();
        r->views.push_back(v);
    }
    r->used_index = views;
    r->points_used = static_cast<std::uint32_t>(n);
    r->views_used = static_cast<std::uint32_t>(views.size());
}

}  // namespace

CalibResult run_opencv(const CornerSet &set, const std::vector<std::size_t> &views,
                       const SolveOptions &opt, int threads, bool use_lu) {
    CalibResult r;
    r.solver = "OpenCV " CV_VERSION;
    const int flags = cv_flags(opt) | (use_lu ? cv::CALIB_USE_LU : 0);
    ObjectPoints obj;
    ImagePoints img;
    to_cv_points(set, views, &obj, &img);
    if (obj.empty()) {
        r.status = "no_views";
        r.status_message = "no views to calibrate";
        return r;
    }
    if (too_large_for_opencv(obj.size(), &r)) return r;
    CvSolution sol;
    if (!timed_solves(obj, img, cv::Size(set.width, set.height), flags, opt, threads, &sol, &r)) return r;
    r.solve_ms = median(r.times_ms);

    copy_camera(sol, &r);
    r.rms = sol.rms;
    copy_views(sol, set, views, img, &r);
    bool finite = std::isfinite(sol.rms) && cv::checkRange(sol.K) && cv::checkRange(sol.D);
    r.ok = finite;
    r.status = finite ? "ok" : "nonfinite_result";
    r.status_message = finite ? "success" : "OpenCV returned non-finite values";
    return r;
}

}  // namespace zc
