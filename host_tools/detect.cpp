// Chessboard detection. Classic: cv::findChessboardCorners (adaptive threshold,
// normalised image) then cv::cornerSubPix (11x11 window, 30 iterations or
// 0.001 px), the settings of OpenCV's own calibration samples. Sector-based:
// cv::findChessboardCornersSB (exhaustive, accurate), which is sub-pixel by
// itself. Board point k is ((k % cols) * square, (k / cols) * square).
// ChArUco boards: charuco.cpp (detect_charuco), views with part of the board.
#include "detect.hpp"

#include <cctype>
#include <iostream>
#include <map>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "charuco.hpp"
#include "io.hpp"

namespace zc {

namespace {

std::string base_name(const std::string &p) {
    std::size_t s = p.find_last_of('/');
    return s == std::string::npos ? p : p.substr(s + 1);
}

std::string sanitize(const std::string &s) {
    std::string o;
    for (char c : s) o += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' || c == '/') ? c : '_';
    if (o.size() > kMaxNameChars) o = o.substr(o.size() - kMaxNameChars);
    return o.empty() ? std::string("view") : o;
}

// View names: file names, unless two images share one; then their paths.
std::vector<std::string> view_names(const std::vector<std::string> &images) {
    std::map<std::string, int> count;
    for (const std::string &p : images) ++count[sanitize(base_name(p))];
    std::vector<std::string> names;
    std::map<std::string, int> used;
    for (const std::string &p : images) {
        std::string n = sanitize(base_name(p));
        if (count[n] > 1) n = sanitize(p);
        if (used[n]++ > 0) n += "_" + std::to_string(used[n]);
        names.push_back(n);
    }
    return names;
}

std::string picture_name(const std::string &view) {
    std::string s = view;
    for (char &c : s)
        if (c == '/') c = '_';
    std::size_t dot = s.find_last_of('.');
    if (dot != std::string::npos && dot > 0) s = s.substr(0, dot);
    return s + ".png";
}

// The overlay picture of one view, captioned, staged in opt.drawings; false with *err.
bool stage_overlay(cv::Mat &color, const std::string &caption, const std::string &name, const DetectOptions &opt,
                   std::string *err) {
    cv::putText(color, caption, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(color, caption, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
    const std::string out = opt.draw_dir + "/" + picture_name(name);
    std::vector<unsigned char> png;
    try {
        if (!cv::imencode(".png", color, png)) {
            *err = out + ": cannot encode the picture";
            return false;
        }
    } catch (const cv::Exception &e) {
        *err = out + ": " + e.what();
        return false;
    }
    return opt.drawings->add(out, png.data(), png.size(), err);
}

// The overlay of one chessboard view, staged in opt.drawings; false with *err.
bool draw(cv::Mat &color, const cv::Size &pattern, const std::vector<cv::Point2f> &c, const std::string &name,
          const DetectOptions &opt, std::string *err) {
    cv::drawChessboardCorners(color, pattern, c, true);
    return stage_overlay(color, name + (opt.sector_based ? "  (sector-based)" : "  (classic + cornerSubPix)"), name,
                         opt, err);
}

// One ChArUco view: its corners into *set, or the reason it is skipped.
void charuco_view(cv::Mat &color, const cv::Mat &gray, const std::string &path, const std::string &name,
                  const std::string &prefix, const DetectOptions &opt, CornerSet *set, DetectReport *rep) {
    CornerView v;
    std::vector<int> ids;
    CharucoMarkers markers;
    std::string why;
    if (!detect_charuco(gray, *opt.charuco, &v.points, &why, &ids, &markers)) {
        if (!opt.quiet) std::cerr << prefix << why << ", skipped\n";
        rep->skipped.push_back(path);
        return;
    }
    if (!opt.quiet) std::cerr << prefix << v.points.size() << " ChArUco corners\n";
    v.name = name;
    if (!opt.draw_dir.empty() && opt.drawings != nullptr && rep->draw_failed.empty()) {
        draw_charuco(color, markers, v.points, ids);
        if (!stage_overlay(color, name + "  (ChArUco)", name, opt, &why)) rep->draw_failed.push_back(why);
    }
    set->views.push_back(std::move(v));
}

}  // namespace

CornerSet detect_boards(const std::vector<std::string> &images, const DetectOptions &opt,
                        DetectReport *rep) {
    CornerSet set;
    std::vector<std::string> names = view_names(images);
    const cv::Size pattern(opt.cols, opt.rows);
    std::size_t n = images.size();
    for (std::size_t i = 0; i < n; ++i) {
        const std::string &path = images[i];
        cv::Mat color = cv::imread(path, cv::IMREAD_COLOR);
        std::string prefix = "detect: [" + std::to_string(i + 1) + "/" + std::to_string(n) + "] " + path + ": ";
        if (color.empty()) {
            if (!opt.quiet) std::cerr << prefix << "cannot read the image\n";
            rep->unreadable.push_back(path);
            continue;
        }
        if (set.width == 0) {
            set.width = color.cols;
            set.height = color.rows;
        } else if (color.cols != set.width || color.rows != set.height) {
            if (!opt.quiet)
                std::cerr << prefix << color.cols << "x" << color.rows << ", not " << set.width << "x"
                          << set.height << " like the first image\n";
            rep->unreadable.push_back(path);
            continue;
        }
        cv::Mat gray;
        cv::cvtColor(color, gray, cv::COLOR_BGR2GRAY);
        if (opt.charuco != nullptr) {
            charuco_view(color, gray, path, names[i], prefix, opt, &set, rep);
            continue;
        }
        std::vector<cv::Point2f> c;
        bool found;
        if (opt.sector_based) {
            found = cv::findChessboardCornersSB(gray, pattern, c, cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
        } else {
            found = cv::findChessboardCorners(gray, pattern, c,
                                              cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
            if (found) {
                int w = opt.subpix_window;
                cv::cornerSubPix(gray, c, cv::Size(w, w), cv::Size(-1, -1),
                                 cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001));
            }
        }
        if (!found || c.size() != static_cast<std::size_t>(opt.cols * opt.rows)) {
            if (!opt.quiet) std::cerr << prefix << "no " << opt.cols << "x" << opt.rows << " board found, skipped\n";
            rep->skipped.push_back(path);
            continue;
        }
        CornerView v;
        v.name = names[i];
        for (std::size_t k = 0; k < c.size(); ++k) {
            double X = static_cast<double>(k % static_cast<std::size_t>(opt.cols)) * opt.square;
            double Y = static_cast<double>(k / static_cast<std::size_t>(opt.cols)) * opt.square;
            v.points.push_back(CornerPoint{X, Y, c[k].x, c[k].y});
        }
        set.views.push_back(std::move(v));
        if (!opt.quiet) std::cerr << prefix << c.size() << " corners\n";
        // After the first failure no more pictures: the command fails, none is kept.
        if (!opt.draw_dir.empty() && opt.drawings != nullptr && rep->draw_failed.empty()) {
            std::string err;
            if (!draw(color, pattern, c, names[i], opt, &err)) rep->draw_failed.push_back(err);
        }
    }
    return set;
}

}  // namespace zc
