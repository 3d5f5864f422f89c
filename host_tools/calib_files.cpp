// Calibration files: OpenCV FileStorage YAML (made and read back) and ROS
// camera_info YAML. Declared in report.hpp. The text is made in memory; the
// caller writes it (io.hpp: all or nothing).
#include <cmath>
#include <ctime>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "io.hpp"
#include "report.hpp"

namespace zc {

bool opencv_yaml_text(const CalibResult &r, const RunInfo &info, std::string *text, std::string *err) {
    try {
        cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
        if (!fs.isOpened()) {
            *err = "cv::FileStorage cannot make YAML";
            return false;
        }
        std::time_t now = std::time(nullptr);
        char when[64];
        std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
        const Camera &c = r.camera;
        cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, c.skew, c.cx, 0, c.fy, c.cy, 0, 0, 1);
        cv::Mat D = (cv::Mat_<double>(1, 5) << c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]);
        const Camera &s = r.std;
        cv::Mat S = (cv::Mat_<double>(1, 10) << s.fx, s.fy, s.cx, s.cy, s.skew, s.dist[0], s.dist[1],
                     s.dist[2], s.dist[3], s.dist[4]);
        cv::Mat per_view(static_cast<int>(r.views.size()), 1, CV_64F);
        for (std::size_t k = 0; k < r.views.size(); ++k) per_view.at<double>(static_cast<int>(k)) = r.views[k].rms;
        fs << "calibration_time" << when;
        fs << "solver" << r.solver;
        fs << "model" << dist_name(info.opt.dist);
        fs << "image_width" << info.set->width;
        fs << "image_height" << info.set->height;
        fs << "nr_of_frames" << static_cast<int>(r.views.size());
        fs << "camera_matrix" << K;
        fs << "distortion_coefficients" << D;
        // zcal's valid radius (normalised; the lens folds beyond it): read back by
        // undistort, ignored by OpenCV
        fs << "valid_radius" << c.valid_radius;
        fs << "rms" << r.rms;
        fs << "avg_reprojection_error" << r.rms;
        fs << "points_used" << static_cast<int>(r.points_used);
        fs << "std_devs_fx_fy_cx_cy_skew_k1_k2_p1_p2_k3" << S;
        fs << "per_view_reprojection_errors" << per_view;
        fs << "view_names" << "[";
        for (const ViewResult &v : r.views) fs << v.name;
        fs << "]";
        *text = fs.releaseAndGetString();
    } catch (const cv::Exception &e) {
        *err = e.what();
        return false;
    }
    return true;
}

bool read_opencv_yaml(const std::string &path, Camera *cam, int *width, int *height, std::string *err) {
    std::string text;
    if (!read_input_text(path, &text, err)) return false;
    try {
        cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
        if (!fs.isOpened()) {
            *err = path + ": not a cv::FileStorage file (YAML, XML or JSON)";
            return false;
        }
        cv::Mat K, D;
        fs["camera_matrix"] >> K;
        fs["distortion_coefficients"] >> D;
        int w = 0, h = 0;
        fs["image_width"] >> w;
        fs["image_height"] >> h;
        if (K.rows != 3 || K.cols != 3 || D.total() < 4 || D.total() > 14) {
            *err = path + ": no camera_matrix (3x3) / distortion_coefficients (4..14) in it";
            return false;
        }
        K.convertTo(K, CV_64F);
        D.convertTo(D, CV_64F);
        if (!cv::checkRange(K) || !cv::checkRange(D)) {
            *err = path + ": non-finite values";
            return false;
        }
        for (int i = 5; i < static_cast<int>(D.total()); ++i)
            if (D.at<double>(i) != 0) {
                *err = path + ": distortion beyond k1 k2 p1 p2 k3 is not supported";
                return false;
            }
        Camera c;
        c.fx = K.at<double>(0, 0);
        c.skew = K.at<double>(0, 1);
        c.cx = K.at<double>(0, 2);
        c.fy = K.at<double>(1, 1);
        c.cy = K.at<double>(1, 2);
        for (int i = 0; i < 5 && i < static_cast<int>(D.total()); ++i) c.dist[i] = D.at<double>(i);
        if (!fs["valid_radius"].empty()) {  // absent in OpenCV's own files: not limited
            fs["valid_radius"] >> c.valid_radius;
            if (!std::isfinite(c.valid_radius) || c.valid_radius < 0) {
                *err = path + ": valid_radius must be finite and >= 0";
                return false;
            }
        }
        if (!(c.fx > 0) || !(c.fy > 0)) {
            *err = path + ": focal lengths must be positive";
            return false;
        }
        *cam = c;
        *width = w;
        *height = h;
    } catch (const cv::Exception &e) {
        *err = e.what();
        return false;
    }
    return true;
}

bool ros_yaml_text(const CalibResult &r, const RunInfo &info, const std::string &camera_name, std::string *text,
                   std::string *err) {
    // Written by hand on purpose: cv::FileStorage starts its YAML with
    // "%YAML:1.0", which yaml-cpp and PyYAML (what ROS reads with) refuse.
    const Camera &c = r.camera;
    int w = info.set->width, h = info.set->height;
    cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, c.skew, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    cv::Mat D = (cv::Mat_<double>(1, 5) << c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]);
    // As ROS's camera_calibration does for a monocular camera: P from
    // getOptimalNewCameraMatrix with alpha 0 (only valid pixels).
    cv::Mat P;
    try {
        P = cv::getOptimalNewCameraMatrix(K, D, cv::Size(w, h), 0.0);
    } catch (const cv::Exception &e) {
        *err = e.what();
        return false;
    }
    std::ostringstream f;
    auto num = [](double d) { return format_shortest(d); };
    f << "image_width: " << w << "\nimage_height: " << h << "\ncamera_name: " << camera_name << "\n";
    f << "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << num(c.fx) << ", " << num(c.skew) << ", "
      << num(c.cx) << ", 0, " << num(c.fy) << ", " << num(c.cy) << ", 0, 0, 1]\n";
    f << "distortion_model: plumb_bob\n";
    f << "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [";
    for (int i = 0; i < 5; ++i) f << (i ? ", " : "") << num(c.dist[i]);
    f << "]\n";
    f << "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n";
    f << "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [" << num(P.at<double>(0, 0)) << ", "
      << num(P.at<double>(0, 1)) << ", " << num(P.at<double>(0, 2)) << ", 0, 0, " << num(P.at<double>(1, 1))
      << ", " << num(P.at<double>(1, 2)) << ", 0, 0, 0, 1, 0]\n";
    *text = f.str();
    return true;
}

}  // namespace zc
