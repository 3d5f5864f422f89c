// Chessboard detection with OpenCV, producing a CornerSet.
#ifndef ZCAL_HOST_DETECT_HPP
#define ZCAL_HOST_DETECT_HPP

#include <string>
#include <vector>

#include "corners.hpp"

namespace zc {

class OutputFiles;  // io.hpp
struct CharucoSpec;  // charuco.hpp

struct DetectOptions {
    int cols = 9, rows = 6;     // inner corners per row, per column
    double square = 1.0;        // board units per square
    bool sector_based = false;  // cv::findChessboardCornersSB instead of the classic detector
    int subpix_window = 11;     // classic: cornerSubPix winSize (half side: the window is 2w+1)
    std::string draw_dir;       // <name>.png with the corners drawn into this folder, when set,
    OutputFiles *drawings = nullptr;  // staged here (the caller commits them or not)
    bool quiet = false;         // no progress on stderr
    const CharucoSpec *charuco = nullptr;  // set: a ChArUco board (detect_charuco), cols/rows unused
};

struct DetectReport {
    std::vector<std::string> skipped;      // images without a board
    std::vector<std::string> unreadable;   // images OpenCV could not read or of another size
    std::vector<std::string> draw_failed;  // overlay pictures that could not be made or written, with why
};

// Detect the board in each image. The view name is the image's file name
// (the path when two images share a file name). Returns the views found;
// image size is taken from the first readable image.
CornerSet detect_boards(const std::vector<std::string> &images, const DetectOptions &opt,
                        DetectReport *rep);

}  // namespace zc

#endif
