// Chessboard detection. Classic: cv::findChessboardCorners (adaptive threshold,
// normalised image) then cv::cornerSubPix (30 iterations or 0.001 px) with a
// window sized per corner from its distance to its grid neighbours, so that it
// never reaches the next saddle (OpenCV's samples use 11 for every corner;
// --subpix-win N restores a fixed window). Sector-based:
// cv::findChessboardCornersSB (exhaustive, accurate), which is sub-pixel by
// itself. Board point k is ((k % cols) * square, (k / cols) * square).
// ChArUco boards: charuco.cpp (detect_charuco), views with part of the board.
// Every view found is then checked for merged corners and grid order
// (viewcheck.hpp).
#include "detect.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "charuco.hpp"
#include "io.hpp"
#include "viewcheck.hpp"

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

// The overlay picture of one view, captioned (in red when refused), staged in
// opt.drawings; false with *err.
bool stage_overlay(cv::Mat &color, const std::string &caption, bool refused, const std::string &name,
                   const DetectOptions &opt, std::string *err) {
    const cv::Scalar fg = refused ? cv::Scalar(60, 60, 255) : cv::Scalar(255, 255, 255);
    cv::putText(color, caption, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(color, caption, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, fg, 1, cv::LINE_AA);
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

// The half side of each corner's cornerSubPix window (auto mode): a fraction
// of its smallest image distance to a grid neighbour, within [2, opt.subpix_max].
std::vector<int> subpix_windows(const std::vector<cv::Point2f> &c, const DetectOptions &opt) {
    std::vector<int> w(c.size(), opt.subpix_window);
    if (opt.subpix_window > 0) return w;
    const int cols = opt.cols, rows = opt.rows;
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < cols; ++i) {
            const std::size_t k = static_cast<std::size_t>(j * cols + i);
            double s = 1e30;
            const int nb[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
            for (const auto &n : nb)
                if (n[0] >= 0 && n[0] < cols && n[1] >= 0 && n[1] < rows)
                    s = std::min(s, static_cast<double>(cv::norm(c[k] - c[static_cast<std::size_t>(n[1] * cols + n[0])])));
            w[k] = std::max(2, std::min(opt.subpix_max, static_cast<int>(std::floor(kSubpixFraction * s))));
        }
    return w;
}

// cornerSubPix on each corner with its own window (corners of one window size together).
void refine_corners(const cv::Mat &gray, std::vector<cv::Point2f> *c, const DetectOptions &opt) {
    const std::vector<int> w = subpix_windows(*c, opt);
    const cv::TermCriteria term(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001);
    for (int size = 2; size <= std::max(opt.subpix_max, opt.subpix_window); ++size) {
        std::vector<cv::Point2f> group;
        std::vector<std::size_t> at;
        for (std::size_t k = 0; k < w.size(); ++k)
            if (w[k] == size) {
                group.push_back((*c)[k]);
                at.push_back(k);
            }
        if (group.empty()) continue;
        cv::cornerSubPix(gray, group, cv::Size(size, size), cv::Size(-1, -1), term);
        for (std::size_t m = 0; m < at.size(); ++m) (*c)[at[m]] = group[m];
    }
}

// Reads one image: false (with the image named in the report) when it cannot
// be read, or is not of the set's size (opt.width x opt.height).
bool read_image(const std::string &path, const std::string &prefix, const DetectOptions &opt, DetectReport *rep,
                cv::Mat *color) {
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (f == nullptr) {
        const std::string why = std::strerror(errno);
        if (!opt.quiet) std::cerr << prefix << "cannot open: " << why << ", skipped\n";
        rep->unreadable.push_back(path + " (" + why + ")");
        return false;
    }
    std::fclose(f);
    std::string why = "not an image OpenCV can decode";
    try {
        *color = cv::imread(path, cv::IMREAD_COLOR);
    } catch (const cv::Exception &e) {  // a header claiming more pixels than OpenCV accepts, say
        color->release();
        why = "OpenCV refused it: " + std::string(e.what());
    }
    if (color->empty()) {
        if (!opt.quiet) std::cerr << prefix << "cannot read the image (" << why << "), skipped\n";
        rep->unreadable.push_back(path + " (" + why + ")");
        return false;
    }
    if (color->cols != opt.width || color->rows != opt.height) {
        if (!opt.quiet)
            std::cerr << prefix << color->cols << "x" << color->rows << ", not " << opt.width << "x" << opt.height
                      << " (" << opt.size_note << "), skipped\n";
        rep->other_size.push_back(path + " (" + std::to_string(color->cols) + "x" + std::to_string(color->rows) + ")");
        return false;
    }
    return true;
}

// Without --size: the size most readable images have (the first of them on a
// tie), whatever their order, so that one odd image first does not set it.
// A first pass decodes each image for its size (a few percent of detection's
// time); *note says how many share it. (0, 0) when none can be read.
cv::Size common_size(const std::vector<std::string> &images, std::string *note) {
    std::map<std::pair<int, int>, std::size_t> count;
    std::size_t readable = 0;
    cv::Size best(0, 0);
    for (const std::string &path : images) {
        cv::Mat m;
        try {
            m = cv::imread(path, cv::IMREAD_UNCHANGED);
        } catch (const cv::Exception &) {
            continue;  // the second pass names it
        }
        if (m.empty()) continue;
        ++readable;
        const std::size_t c = ++count[std::make_pair(m.cols, m.rows)];
        if (c > count[std::make_pair(best.width, best.height)]) best = cv::Size(m.cols, m.rows);
    }
    *note = std::to_string(count[std::make_pair(best.width, best.height)]) + " of the " + std::to_string(readable) +
            " readable images";
    return best;
}

// The chessboard's corners in gray, sub-pixel, row-major over *size corners;
// false when none is found. *size is the pattern, or with opt.larger the
// board found (at least the pattern; OpenCV's meta matrix gives its extent).
bool find_chessboard(const cv::Mat &gray, const DetectOptions &opt, std::vector<cv::Point2f> *c, cv::Size *size) {
    const cv::Size pattern(opt.cols, opt.rows);
    *size = pattern;
    bool found;
    if (opt.sector_based && opt.larger) {
        cv::Mat meta;
        found = cv::findChessboardCornersSB(gray, pattern, *c,
                                            cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY | cv::CALIB_CB_LARGER, meta);
        if (found) *size = cv::Size(meta.cols, meta.rows);
    } else if (opt.sector_based) {
        found = cv::findChessboardCornersSB(gray, pattern, *c, cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    } else {
        found = cv::findChessboardCorners(gray, pattern, *c, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
        if (found) refine_corners(gray, c, opt);
    }
    return found && c->size() == static_cast<std::size_t>(size->width) * static_cast<std::size_t>(size->height);
}

// One view's corners: the ChArUco corners seen, or the whole chessboard (its
// size in *found). False, with *why, when the image gives no usable board.
bool find_view(cv::Mat &gray, const DetectOptions &opt, CornerView *v, std::vector<cv::Point2f> *c, cv::Size *found,
               std::vector<int> *ids, CharucoMarkers *markers, std::string *why) {
    if (opt.charuco != nullptr) return detect_charuco(gray, *opt.charuco, &v->points, why, ids, markers);
    if (!find_chessboard(gray, opt, c, found)) {
        *why = "no " + std::to_string(opt.cols) + "x" + std::to_string(opt.rows) + " board found";
        return false;
    }
    for (std::size_t k = 0; k < c->size(); ++k) {
        const long col = static_cast<long>(k % static_cast<std::size_t>(found->width));
        const long row = static_cast<long>(k / static_cast<std::size_t>(found->width));
        v->points.push_back(CornerPoint{board_coord(col, opt.square), board_coord(row, opt.square), (*c)[k].x, (*c)[k].y});
    }
    return true;
}

// Why a view cannot go into a corner file (a corner outside the image, a board
// coordinate beyond the format's range: detect --larger, ChArUco refinement),
// or "".
std::string unwritable(const CornerView &v, const cv::Size &image) {
    for (const CornerPoint &p : v.points) {
        if (!(p.u >= -0.5 && p.u <= image.width - 0.5 && p.v >= -0.5 && p.v <= image.height - 0.5))
            return "a corner at (" + fmt("%.2f", p.u) + ", " + fmt("%.2f", p.v) + ") outside the image";
        if (!(std::fabs(p.X) <= kMaxBoardCoord && std::fabs(p.Y) <= kMaxBoardCoord))
            return "board coordinates beyond the corner file's 1e6 units";
    }
    return std::string();
}

// The progress line of a view kept.
std::string kept_line(const CornerView &v, const DetectOptions &opt, const cv::Size &found, const std::string &why) {
    std::string s = std::to_string(v.points.size()) + (opt.charuco != nullptr ? " ChArUco corners" : " corners");
    if (opt.charuco == nullptr && found != cv::Size(opt.cols, opt.rows))
        s += " (a " + std::to_string(found.width) + "x" + std::to_string(found.height) + " board)";
    if (!why.empty()) s += "; kept (--no-view-check) although: " + why;
    return s;
}

}  // namespace

CornerSet detect_boards(const std::vector<std::string> &images, const DetectOptions &options,
                        DetectReport *rep) {
    DetectOptions opt = options;
    opt.size_note = "--size";
    if (opt.width == 0) {
        const cv::Size z = common_size(images, &opt.size_note);
        opt.width = z.width;
        opt.height = z.height;
    }
    CornerSet set;
    set.width = opt.width;
    set.height = opt.height;
    std::vector<std::string> names = view_names(images);
    const std::size_t n = images.size();
    rep->images = n;
    for (std::size_t i = 0; i < n; ++i) {
        const std::string &path = images[i];
        std::string prefix = "detect: [" + std::to_string(i + 1) + "/" + std::to_string(n) + "] " + path + ": ";
        cv::Mat color, gray;
        if (!read_image(path, prefix, opt, rep, &color)) continue;
        cv::cvtColor(color, gray, cv::COLOR_BGR2GRAY);
        CornerView v;
        v.name = names[i];
        std::vector<cv::Point2f> c;
        cv::Size found;
        std::vector<int> ids;
        CharucoMarkers markers;
        std::string why;
        bool got = false;
        try {
            got = find_view(gray, opt, &v, &c, &found, &ids, &markers, &why);
        } catch (const cv::Exception &e) {  // an OpenCV assertion on an odd image: that image only
            why = "OpenCV failed on it: " + std::string(e.what());
        }
        if (!got) {
            if (!opt.quiet) std::cerr << prefix << why << ", skipped\n";
            rep->skipped.push_back(path + ": " + why);
            continue;
        }
        why = unwritable(v, color.size());
        if (!why.empty()) {
            if (!opt.quiet) std::cerr << prefix << why << ", skipped\n";
            rep->skipped.push_back(path + ": " + why);
            continue;
        }
        const ViewCheck chk = check_view(v);
        why = view_faulty(chk) ? chk.cause + ": " + chk.detail : std::string();
        const bool refused = !why.empty() && opt.view_check;
        if (refused) {
            if (!opt.quiet) std::cerr << prefix << "view refused: " << why << "\n";
            rep->refused.push_back(path + ": " + why);
        } else if (!opt.quiet) {
            std::cerr << prefix << kept_line(v, opt, found, why) << "\n";
        }
        // After the first failure no more pictures: the command fails, none is kept.
        if (!opt.draw_dir.empty() && opt.drawings != nullptr && rep->draw_failed.empty()) {
            std::string caption = names[i];
            if (opt.charuco != nullptr) {
                draw_charuco(color, markers, v.points, ids);
                caption += "  (ChArUco)";
            } else {
                cv::drawChessboardCorners(color, found, c, true);
                caption += opt.sector_based ? "  (sector-based)" : "  (classic + cornerSubPix)";
            }
            if (refused) caption += "  REFUSED: " + why;
            std::string err;
            if (!stage_overlay(color, caption, refused, names[i], opt, &err)) rep->draw_failed.push_back(err);
        }
        if (!refused) {
            rep->corners += v.points.size();
            set.views.push_back(std::move(v));
        }
    }
    return set;
}

}  // namespace zc
