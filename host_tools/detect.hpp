// Chessboard detection with OpenCV, producing a CornerSet.
#ifndef ZCAL_HOST_DETECT_HPP
#define ZCAL_HOST_DETECT_HPP

#include <string>
#include <vector>

#include "corners.hpp"

namespace zc {

class OutputFiles;  // io.hpp
struct CharucoSpec;  // charuco.hpp

// cornerSubPix window, auto mode: the half side for a corner is
// kSubpixFraction of its smallest image distance to a grid neighbour (from the
// detector's coarse corners), between 2 and DetectOptions::subpix_max.
constexpr double kSubpixFraction = 0.3;

struct DetectOptions {
    int cols = 9, rows = 6;     // inner corners per row, per column
    double square = 1.0;        // board units per square
    bool sector_based = false;  // cv::findChessboardCornersSB instead of the classic detector
    bool larger = false;        // sb: CALIB_CB_LARGER: the board may be larger than cols x rows; all its corners kept
    bool view_check = true;     // refuse views that fail check_view() (merged corners, grid order)
    int subpix_window = 0;      // classic: cornerSubPix half side (window 2w+1) for every corner; 0: auto
    int subpix_max = 11;        // auto: the largest half side (OpenCV's samples use 11 for all)
    int width = 0, height = 0;  // expected image size (--size); 0: the size most readable images have
    std::string size_note;      // detect_boards(): where the size came from, for the messages
    std::string draw_dir;       // <name>.png with the corners drawn into this folder, when set,
    OutputFiles *drawings = nullptr;  // staged here (the caller commits them or not)
    bool quiet = false;         // no progress on stderr
    const CharucoSpec *charuco = nullptr;  // set: a ChArUco board (detect_charuco), cols/rows unused
};

struct DetectReport {
    std::vector<std::string> skipped;      // "<image>: <why>": no board found, or (ChArUco) too few corners
    std::vector<std::string> unreadable;   // images OpenCV could not read
    std::vector<std::string> other_size;   // images of another size than the reference
    std::vector<std::string> refused;      // "<image>: <cause>: <detail>": a board found, its corners faulty
    std::vector<std::string> draw_failed;  // overlay pictures that could not be made or written, with why
    std::size_t images = 0;                // images considered
    std::size_t corners = 0;               // corners in the views kept
};

// Detect the board in each image. The view name is the image's file name
// (the path when two images share a file name). Returns the views found;
// image size is the expected one, or the one most readable images have.
// Images that cannot be read or are of another size are skipped, each named
// in the report (and on stderr unless quiet); views whose corners fail
// check_view() (viewcheck.hpp) are refused, with the cause.
CornerSet detect_boards(const std::vector<std::string> &images, const DetectOptions &opt,
                        DetectReport *rep);

}  // namespace zc

#endif
