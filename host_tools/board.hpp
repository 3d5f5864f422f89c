// The printable board image of `zcal-cli board`: a chessboard or a ChArUco
// board on a white margin, as PNG with its resolution (pHYs) so that a print
// dialog gives the squares their size, and a caption in the bottom margin.
#ifndef ZCAL_HOST_BOARD_HPP
#define ZCAL_HOST_BOARD_HPP

#include <string>
#include <vector>

#include "charuco.hpp"

namespace zc {

constexpr int kMaxBoardImageSide = 20000;  // pixels, either side

struct BoardSpec {
    std::string pattern;       // as given: "9x6" (inner corners) or "charuco:..."
    bool is_charuco = false;
    int cols = 9, rows = 6;    // chessboard: inner corners per row, per column
    CharucoSpec charuco;       // ChArUco: squares, marker, dictionary
    double square_mm = 25;     // printed square side
    double dpi = 300;
    double margin_mm = -1;     // white border on every side; < 0: one square (chessboard), 10 mm (ChArUco)
};

struct BoardImage {
    std::vector<unsigned char> png;
    int width = 0, height = 0;   // pixels
    int square_px = 0;           // round(square_mm * dpi / 25.4)
    int margin_px = 0;           // round(margin_mm * dpi / 25.4)
    double square_printed_mm = 0;  // square_px * 25.4 / dpi: what the print measures
    bool captioned = false;      // false when the margin had no room for the caption
};

// Squares along x and y (chessboard: inner corners + 1).
int board_squares_x(const BoardSpec &b);
int board_squares_y(const BoardSpec &b);

// Draws the board. False with *err naming the problem: a side beyond
// kMaxBoardImageSide, squares or markers too few pixels to print, an encoder error.
bool make_board_image(const BoardSpec &b, BoardImage *out, std::string *err);

// PNG bytes with a pHYs chunk of dpi (pixels per metre, both axes) right after
// IHDR; an existing pHYs is dropped. False with *err when png is not a PNG.
bool png_set_dpi(std::vector<unsigned char> *png, double dpi, std::string *err);

}  // namespace zc

#endif
