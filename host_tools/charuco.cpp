// ChArUco boards through OpenCV 4.6's aruco module: markers (detectMarkers),
// markers the first pass missed (refineDetectedMarkers, from the board's
// layout), then the chessboard corners between them (interpolateCornersCharuco,
// by the homography of each neighbouring marker, refined by OpenCV with
// cornerSubPix, then again here: refine_corners). A corner is returned only
// when both markers beside it were found. OpenCV is given the board with a unit
// square (only the marker-to-square ratio matters to it); the corners' board
// coordinates are computed here.
#include "charuco.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>

#include "corners.hpp"

namespace zc {

namespace {

struct DictName {
    const char *name;  // without "DICT_"
    int id;
};

const DictName kDicts[] = {
    {"4X4_50", cv::aruco::DICT_4X4_50},       {"4X4_100", cv::aruco::DICT_4X4_100},
    {"4X4_250", cv::aruco::DICT_4X4_250},     {"4X4_1000", cv::aruco::DICT_4X4_1000},
    {"5X5_50", cv::aruco::DICT_5X5_50},       {"5X5_100", cv::aruco::DICT_5X5_100},
    {"5X5_250", cv::aruco::DICT_5X5_250},     {"5X5_1000", cv::aruco::DICT_5X5_1000},
    {"6X6_50", cv::aruco::DICT_6X6_50},       {"6X6_100", cv::aruco::DICT_6X6_100},
    {"6X6_250", cv::aruco::DICT_6X6_250},     {"6X6_1000", cv::aruco::DICT_6X6_1000},
    {"7X7_50", cv::aruco::DICT_7X7_50},       {"7X7_100", cv::aruco::DICT_7X7_100},
    {"7X7_250", cv::aruco::DICT_7X7_250},     {"7X7_1000", cv::aruco::DICT_7X7_1000},
    {"ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
    {"APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5}, {"APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
    {"APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10}, {"APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
};

const char *kSyntax =
    "a ChArUco pattern is charuco:COLSxROWS:SQUARE:MARKER:DICT, e.g. charuco:11x8:0.03:0.022:DICT_5X5_100";

std::string upper(std::string s) {
    for (char &c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

std::string dict_list() {
    std::string s;
    for (const DictName &d : kDicts) s += std::string(s.empty() ? "" : ", ") + "DICT_" + d.name;
    return s;
}

// A plain decimal number (no inf, nan or hex), finite.
bool parse_number(const std::string &s, double *d) {
    if (s.empty() || s.find_first_not_of("0123456789.eE+-") != std::string::npos) return false;
    char *end = nullptr;
    *d = std::strtod(s.c_str(), &end);
    return *end == '\0' && std::isfinite(*d);
}

bool parse_squares(const std::string &s, int *x, int *y) {
    int a = 0, b = 0;
    char sep = 0, extra = 0;
    if (s.find_first_not_of("0123456789xX") != std::string::npos) return false;
    if (std::sscanf(s.c_str(), "%d%c%d%c", &a, &sep, &b, &extra) != 3 || (sep != 'x' && sep != 'X')) return false;
    if (a < 3 || a > 100 || b < 3 || b > 100) return false;
    *x = a;
    *y = b;
    return true;
}

bool find_dict(const std::string &text, CharucoSpec *spec) {
    std::string u = upper(text);
    if (u.compare(0, 5, "DICT_") == 0) u = u.substr(5);
    for (const DictName &d : kDicts) {
        if (upper(d.name) != u) continue;
        spec->dict = std::string("DICT_") + d.name;
        spec->dict_id = d.id;
        return true;
    }
    return false;
}

std::vector<std::string> split(const std::string &s, char sep) {
    std::vector<std::string> out(1);
    for (char c : s) {
        if (c == sep) out.emplace_back();
        else out.back() += c;
    }
    return out;
}


cv::Ptr<cv::aruco::CharucoBoard> make_board(const CharucoSpec &spec) {
    cv::Ptr<cv::aruco::Dictionary> dict =
        cv::aruco::getPredefinedDictionary(static_cast<cv::aruco::PREDEFINED_DICTIONARY_NAME>(spec.dict_id));
    return cv::aruco::CharucoBoard::create(spec.squares_x, spec.squares_y, 1.0f,
                                           static_cast<float>(spec.marker / spec.square), dict);
}

// OpenCV 4.6 moves each ChArUco corner by half a pixel (+0.5, +0.5) around the
// cornerSubPix it runs (a pixel-centre convention applied twice), stops that
// refinement at 0.1 px, and sizes its window by the Euclidean distance to the
// nearest marker corner, which lets a marker corner lying diagonally into the
// square window. So each corner is refined again here, from OpenCV's answer:
// window half side = the Chebyshev distance to the nearest marker corner less
// 2 px, in 1..10 (no marker corner inside the window), and the classic
// detector's stop (30 iterations or 0.001 px). cornerSubPix converges to the
// saddle point from anywhere in its window, so the result does not depend on
// the OpenCV version's offset. Measured on the rendered views of
// tests/host/charuco.sh: OpenCV's corners less 0.5 px, RMS 0.075 px, max
// 0.57 px; refined here, RMS 0.040 px, max 0.17 px (docs/CHARUCO.md).
void refine_corners(const cv::Mat &gray, const CharucoMarkers &m, std::vector<cv::Point2f> *cc) {
    for (cv::Point2f &c : *cc) {
        double d = 1e30;  // to the nearest marker corner, in the window's (Chebyshev) metric
        for (const std::vector<cv::Point2f> &q : m.corners)
            for (const cv::Point2f &p : q)
                d = std::min(d, static_cast<double>(std::max(std::fabs(p.x - c.x), std::fabs(p.y - c.y))));
        const int w = std::max(1, std::min(10, static_cast<int>(d - 2)));
        std::vector<cv::Point2f> one{c};
        cv::cornerSubPix(gray, one, cv::Size(w, w), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001));
        c = one[0];
    }
}

// All points on one line of the board (exact, on the corners' integer grid).
bool collinear(const std::vector<int> &ids, int per_row) {
    if (ids.size() < 3) return true;
    const long x0 = ids[0] % per_row, y0 = ids[0] / per_row;
    const long dx = ids[1] % per_row - x0, dy = ids[1] / per_row - y0;
    for (std::size_t i = 2; i < ids.size(); ++i) {
        const long ex = ids[i] % per_row - x0, ey = ids[i] / per_row - y0;
        if (dx * ey - dy * ex != 0) return false;
    }
    return true;
}

}  // namespace

bool is_charuco_pattern(const std::string &pattern) { return pattern.compare(0, 8, "charuco:") == 0; }

bool parse_charuco(const std::string &pattern, CharucoSpec *spec, std::string *err) {
    std::vector<std::string> f = split(pattern, ':');
    if (f.size() != 5 || f[0] != "charuco") {
        *err = "'" + pattern + "': " + kSyntax;
        return false;
    }
    CharucoSpec s;
    if (!parse_squares(f[1], &s.squares_x, &s.squares_y)) {
        *err = "'" + pattern + "': squares '" + f[1] + "': COLSxROWS with 3..100 squares each, e.g. 11x8";
        return false;
    }
    if (!parse_number(f[2], &s.square) || s.square < 1e-6 || s.square > 1e5) {
        *err = "'" + pattern + "': square '" + f[2] + "': a decimal number in 1e-6..1e5 (board units)";
        return false;
    }
    if ((s.squares_x - 1) * (s.squares_y - 1) < kCharucoMinCorners) {
        *err = "'" + pattern + "': squares '" + f[1] + "': " + std::to_string((s.squares_x - 1) * (s.squares_y - 1)) +
               " inner corners, fewer than the " + std::to_string(kCharucoMinCorners) +
               " a view needs; take at least 4x3 squares";
        return false;
    }
    // OpenCV lays the board out from float(marker / square); leave a white border of 5% of the square.
    if (!parse_number(f[3], &s.marker) || !(s.marker > 0) || !(static_cast<float>(s.marker / s.square) <= 0.95f)) {
        *err = "'" + pattern + "': marker '" + f[3] + "': a decimal number above 0 and at most 0.95 of the square side " +
               f[2];
        return false;
    }
    if ((std::max(s.squares_x, s.squares_y) - 2) * s.square > kMaxBoardCoord) {
        *err = "'" + pattern + "': the board's corners would reach beyond the corner file's 1e6 board units; "
               "take a smaller square";
        return false;
    }
    if (!find_dict(f[4], &s)) {
        *err = "'" + pattern + "': dictionary '" + f[4] + "' unknown; OpenCV's are " + dict_list() +
               " (the DICT_ prefix may be left out, any case)";
        return false;
    }
    const int needed = s.squares_x * s.squares_y / 2;
    const int held = cv::aruco::getPredefinedDictionary(s.dict_id)->bytesList.rows;
    if (held < needed) {
        *err = "'" + pattern + "': " + s.dict + " holds " + std::to_string(held) + " markers, a " + f[1] +
               " board needs " + std::to_string(needed) + "; take a dictionary of at least " + std::to_string(needed) +
               " markers or a smaller board";
        return false;
    }
    *spec = s;
    return true;
}

std::string charuco_name(const CharucoSpec &spec) {
    return "charuco:" + std::to_string(spec.squares_x) + "x" + std::to_string(spec.squares_y) + ":" +
           format_shortest(spec.square) + ":" + format_shortest(spec.marker) + ":" + spec.dict;
}

void charuco_corner_xy(const CharucoSpec &spec, int id, double *X, double *Y) {
    const int per_row = spec.squares_x - 1;
    *X = board_coord(id % per_row, spec.square);
    *Y = board_coord(id / per_row, spec.square);
}

bool detect_charuco(const cv::Mat &gray, const CharucoSpec &spec, std::vector<CornerPoint> *pts, std::string *why,
                    std::vector<int> *ids_out, CharucoMarkers *markers_out) {
    pts->clear();
    cv::Ptr<cv::aruco::CharucoBoard> board = make_board(spec);
    CharucoMarkers m;
    std::vector<std::vector<cv::Point2f>> rejected;
    cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
    cv::aruco::detectMarkers(gray, board->dictionary, m.corners, m.ids, params, rejected);
    if (!m.ids.empty())
        cv::aruco::refineDetectedMarkers(gray, board, m.corners, m.ids, rejected, cv::noArray(), cv::noArray(), 10.f,
                                         3.f, true, cv::noArray(), params);
    if (markers_out != nullptr) *markers_out = m;
    if (m.ids.empty()) {
        *why = "no " + spec.dict + " marker found";
        return false;
    }
    std::vector<cv::Point2f> cc;
    std::vector<int> cid;
    cv::aruco::interpolateCornersCharuco(m.corners, m.ids, gray, board, cc, cid);
    refine_corners(gray, m, &cc);
    std::vector<std::size_t> order(cid.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return cid[a] < cid[b]; });
    std::vector<int> ids;
    for (std::size_t k : order) ids.push_back(cid[k]);
    if (ids.size() < static_cast<std::size_t>(kCharucoMinCorners)) {
        *why = std::to_string(ids.size()) + " ChArUco corners (fewer than " + std::to_string(kCharucoMinCorners) +
               ") from " + std::to_string(m.ids.size()) + " markers";
        return false;
    }
    if (collinear(ids, spec.squares_x - 1)) {
        *why = std::to_string(ids.size()) + " ChArUco corners, all on one line of the board (corners collinear)";
        return false;
    }
    for (std::size_t k : order) {
        CornerPoint p;
        charuco_corner_xy(spec, cid[k], &p.X, &p.Y);
        p.u = cc[k].x;
        p.v = cc[k].y;
        pts->push_back(p);
    }
    if (ids_out != nullptr) *ids_out = ids;
    return true;
}

void draw_charuco(cv::Mat &color, const CharucoMarkers &markers, const std::vector<CornerPoint> &pts,
                  const std::vector<int> &ids) {
    if (!markers.ids.empty())
        cv::aruco::drawDetectedMarkers(color, markers.corners, markers.ids, cv::Scalar(0, 200, 0));
    std::vector<cv::Point2f> c;
    for (const CornerPoint &p : pts) c.emplace_back(static_cast<float>(p.u), static_cast<float>(p.v));
    if (!c.empty()) cv::aruco::drawDetectedCornersCharuco(color, c, ids, cv::Scalar(0, 0, 255));
}

cv::Mat charuco_image(const CharucoSpec &spec, int px_per_square) {
    cv::Mat img;
    make_board(spec)->draw(cv::Size(spec.squares_x * px_per_square, spec.squares_y * px_per_square), img, 0, 1);
    return img;
}

}  // namespace zc
