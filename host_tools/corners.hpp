// Corner files (docs/DESIGN.md section 5): parsing from a memory buffer and writing.
//
// The parser depends on nothing but the C++ standard library (no OpenCV, no
// zcal) so that it can be fuzzed on its own: parse_corners() takes any bytes
// and either fills a CornerSet or reports the first bad line.
#ifndef ZCAL_HOST_CORNERS_HPP
#define ZCAL_HOST_CORNERS_HPP

#include <cstddef>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace zc {

// Limits of the corner-file format, enforced by parse_corners(). They are the
// "sane ranges" printed by `zcal-cli --help`; keep the two in step.
constexpr std::size_t kMaxLineChars = 1024;   // characters per line, without its line end
constexpr std::size_t kMaxNameChars = 255;    // view name, characters of [A-Za-z0-9._/-]
constexpr long kMaxImageSide = 65535;         // image_size W H: integers in 1..65535
constexpr double kMaxBoardCoord = 1e6;        // |X|, |Y| <= 1e6 board units
constexpr std::size_t kMaxPointsPerView = 65535;  // = ZCAL_MAX_POINTS_PER_VIEW
constexpr std::size_t kMaxViews = 65535;          // = ZCAL_MAX_VIEWS
// Pixels: -0.5 <= u <= W - 0.5 and -0.5 <= v <= H - 0.5 (the area covered by
// the image's pixels, (0,0) being the centre of the top-left pixel); no margin.

struct CornerPoint {
    double X, Y;  // board plane, board units (Z = 0)
    double u, v;  // pixels
};

struct CornerView {
    std::string name;
    std::size_t first_line = 0;  // line number of the view's first point (1-based)
    std::vector<CornerPoint> points;
};

struct CornerSet {
    int width = 0, height = 0;  // pixels
    std::vector<CornerView> views;
    std::size_t total_points() const;
};

struct ParseError {
    std::size_t line = 0;  // 1-based line number; 0 when the problem is the file as a whole
    std::string message;
};

// Parse a whole corner file held in buf[0..len). Accepts "\n", "\r\n" and "\r"
// line ends (mixed too; each ends one line), blank lines, and comment lines
// whose first non-blank character is '#'. On success returns true and replaces
// *out; on the first problem returns false, leaves *out untouched and
// describes the problem in *err.
bool parse_corners(const char *buf, std::size_t len, CornerSet *out, ParseError *err);

// The same parser fed in pieces, for reading a stream without holding it:
// feed() the bytes as they arrive (split anywhere, even inside a "\r\n"),
// then finish(). feed() returns false at the first bad line (a line is judged
// as soon as its end, or its 1025th character, arrives), so the caller can
// stop reading at once; every later call returns false too. Memory: the
// parsed points and at most one line of text.
class CornerParser {
public:
    CornerParser();
    ~CornerParser();
    CornerParser(const CornerParser &) = delete;
    CornerParser &operator=(const CornerParser &) = delete;
    bool feed(const char *data, std::size_t len);
    // End of input: judges the last line and the file as a whole; on success
    // moves the set into *out (else *out is untouched).
    bool finish(CornerSet *out);
    const ParseError &error() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Whether s is a valid view name (1..kMaxNameChars characters of [A-Za-z0-9._/-]).
bool valid_view_name(const std::string &s);

// write_corners' pixel_decimals: pixels in shortest round-trip form, of the
// double (kPixelsShortest) or of the value rounded to float (kPixelsFloat: a
// float32 detector's corners, which read back, rounded to float, exactly).
constexpr int kPixelsShortest = -1, kPixelsFloat = -2;

// Write a corner file. Pixel coordinates with pixel_decimals decimals, or in
// one of the shortest forms above; board coordinates in shortest round-trip
// form. Comment lines are written first, each prefixed with "# ".
void write_corners(std::ostream &os, const CornerSet &set,
                   const std::vector<std::string> &comments, int pixel_decimals = 6);

// Board coordinate of grid index k (chessboard or ChArUco corner): k * square
// rounded to 15 significant digits, so that it prints in its shortest form
// (5 * 0.02423 is 0.12115, not 0.12115000000000001).
double board_coord(long k, double square);

// Shortest decimal text that reads back as exactly d.
std::string format_shortest(double d);

// Shortest decimal text that reads back, as a float, exactly f.
std::string format_shortest_float(float f);

}  // namespace zc

#endif
