// ChArUco boards (OpenCV's aruco module): the pattern text, detection and the overlay.
//
// A board of COLS x ROWS squares carries (COLS-1) x (ROWS-1) inner chessboard
// corners, numbered by OpenCV row by row from the top-left one: corner k is at
// column k % (COLS-1), row k / (COLS-1). Its board coordinates are
// (column * SQUARE, row * SQUARE), corner 0 at the origin (docs/CHARUCO.md).
#ifndef ZCAL_HOST_CHARUCO_HPP
#define ZCAL_HOST_CHARUCO_HPP

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "corners.hpp"

namespace zc {

struct CharucoSpec {
    int squares_x = 0, squares_y = 0;  // squares per row, per column (3..100 each)
    double square = 0, marker = 0;     // side lengths, board units; square > marker > 0
    std::string dict;                  // OpenCV's name, e.g. "DICT_5X5_100"
    int dict_id = 0;                   // cv::aruco::PREDEFINED_DICTIONARY_NAME
};

// The least number of corners a ChArUco view must give to be kept.
constexpr int kCharucoMinCorners = 6;

// True when pattern starts with "charuco:" (the caller then uses parse_charuco).
bool is_charuco_pattern(const std::string &pattern);

// "charuco:COLSxROWS:SQUARE:MARKER:DICT", DICT as "DICT_5X5_100" or "5X5_100"
// (any case). False with *err naming the field at fault and what is accepted.
bool parse_charuco(const std::string &pattern, CharucoSpec *spec, std::string *err);

// The pattern in canonical form: "charuco:11x8:0.03:0.022:DICT_5X5_100".
std::string charuco_name(const CharucoSpec &spec);

// Board coordinates of inner corner id (0 .. (squares_x-1)*(squares_y-1)-1),
// rounded to 15 significant digits so that they print in shortest form.
void charuco_corner_xy(const CharucoSpec &spec, int id, double *X, double *Y);

// The ChArUco corners seen in a grey image, ordered by corner id, each with its
// board coordinates. False with *why (e.g. "3 ChArUco corners (fewer than 6)",
// "corners collinear") when the view gives fewer than kCharucoMinCorners
// corners or all of them on one line of the board; *pts is then left empty.
// *ids gets the corner ids (may be null); *markers the markers found (may be
// null; for the overlay).
struct CharucoMarkers {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
};
bool detect_charuco(const cv::Mat &gray, const CharucoSpec &spec, std::vector<CornerPoint> *pts,
                    std::string *why, std::vector<int> *ids = nullptr, CharucoMarkers *markers = nullptr);

// The overlay: the markers found (outlined in green, ids in blue) and the
// ChArUco corners (red, with their ids), drawn into a colour image.
void draw_charuco(cv::Mat &color, const CharucoMarkers &markers, const std::vector<CornerPoint> &pts,
                  const std::vector<int> &ids);

// The board drawn by OpenCV: squares_x * px_per_square by squares_y *
// px_per_square pixels, 8-bit grey, square edges on pixel edges.
cv::Mat charuco_image(const CharucoSpec &spec, int px_per_square);

}  // namespace zc

#endif
