// The printable board (board.hpp). Every square is a whole number of pixels,
// so the print's squares are all alike; their side, square_px * 25.4 / dpi, can
// differ from the side asked for by up to half a pixel, and is printed in the
// caption (a uniform scale of the board changes no intrinsic parameter).
#include "board.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io.hpp"

namespace zc {

namespace {

std::uint32_t crc32(const unsigned char *p, std::size_t n) {
    static std::uint32_t table[256];
    static bool made = false;
    if (!made) {
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            table[i] = c;
        }
        made = true;
    }
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

void put_be32(std::vector<unsigned char> *v, std::uint32_t x) {
    for (int s = 24; s >= 0; s -= 8) v->push_back(static_cast<unsigned char>(x >> s));
}

std::uint32_t get_be32(const unsigned char *p) {
    return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

// "24.977": millimetres to 0.001, without trailing zeros.
std::string mm_text(double mm) {
    std::string s = fmt("%.3f", mm);
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
    return s;
}

cv::Mat chessboard_image(int squares_x, int squares_y, int px) {
    cv::Mat img(squares_y * px, squares_x * px, CV_8UC1, cv::Scalar(255));
    for (int y = 0; y < squares_y; ++y)
        for (int x = 0; x < squares_x; ++x)
            if ((x + y) % 2 == 0) img(cv::Rect(x * px, y * px, px, px)).setTo(0);
    return img;
}

std::string caption_text(const BoardSpec &b, const BoardImage &im) {
    std::string what = b.is_charuco ? charuco_name(b.charuco)
                                    : fmt("%dx%d inner corners (%dx%d squares)", b.cols, b.rows, b.cols + 1,
                                          b.rows + 1);
    return what + ", square " + mm_text(im.square_printed_mm) + " mm (" + std::to_string(im.square_px) + " px), " +
           mm_text(b.dpi) + " dpi";
}

// The caption's ink: text drawn on a white strip, cropped to its non-white pixels.
cv::Mat caption_ink(const std::string &text, double scale, int thick) {
    const int font = cv::FONT_HERSHEY_SIMPLEX;
    int base = 0;
    const cv::Size ts = cv::getTextSize(text, font, scale, thick, &base);
    cv::Mat strip(3 * (ts.height + base) + 4, ts.width + 4 * thick + 4, CV_8UC1, cv::Scalar(255));
    cv::putText(strip, text, cv::Point(2 * thick + 2, 2 * (ts.height + base)), font, scale, cv::Scalar(96), thick,
                cv::LINE_AA);
    std::vector<cv::Point> ink;
    cv::findNonZero(strip < 255, ink);
    return ink.empty() ? cv::Mat() : strip(cv::boundingRect(ink)).clone();
}

// The caption in the bottom margin, clear of the board: its ink at most 0.4 of
// the margin high (and 4 mm), no wider than the board, centred in the margin;
// none if that leaves it under 8 pixels high.
bool draw_caption(cv::Mat &page, const std::string &text, int margin_px, double dpi) {
    const int want = static_cast<int>(std::min(0.4 * margin_px, 4.0 / 25.4 * dpi));
    if (want < 8) return false;
    const int thick = std::max(1, want / 12);
    double scale = cv::getFontScaleFromHeight(cv::FONT_HERSHEY_SIMPLEX, want, thick);
    const int room = page.cols - 2 * margin_px;
    cv::Mat ink = caption_ink(text, scale, thick);
    for (int tries = 0; !ink.empty() && (ink.rows > want || ink.cols > room) && tries < 4; ++tries) {
        scale *= 0.97 * std::min(static_cast<double>(want) / ink.rows, static_cast<double>(room) / ink.cols);
        ink = caption_ink(text, scale, thick);
    }
    if (ink.empty() || ink.rows > want || ink.cols > room || ink.rows < 8) return false;
    const int y = page.rows - margin_px / 2 - ink.rows / 2;
    ink.copyTo(page(cv::Rect(margin_px, y, ink.cols, ink.rows)));
    return true;
}

// Whether the board's squares (and ChArUco markers) have pixels enough to print and detect.
bool check_pixels(const BoardSpec &b, int square_px, std::string *err) {
    if (square_px < 10) {
        *err = fmt("a square of %g mm at %g dpi is %d pixels; at least 10 are needed (a larger --square-mm or --dpi)",
                   b.square_mm, b.dpi, square_px);
        return false;
    }
    if (!b.is_charuco) return true;
    const int bits = cv::aruco::getPredefinedDictionary(b.charuco.dict_id)->markerSize + 2;  // with its black border
    const double marker_px = square_px * b.charuco.marker / b.charuco.square;
    if (marker_px < 2.0 * bits) {
        *err = fmt("a %s marker of %.1f pixels gives its %d cells under 2 pixels each; at least %d pixels are needed "
                   "(a larger --square-mm or --dpi, or a larger MARKER in the pattern)",
                   b.charuco.dict.c_str(), marker_px, bits, 2 * bits);
        return false;
    }
    return true;
}

}  // namespace

int board_squares_x(const BoardSpec &b) { return b.is_charuco ? b.charuco.squares_x : b.cols + 1; }
int board_squares_y(const BoardSpec &b) { return b.is_charuco ? b.charuco.squares_y : b.rows + 1; }

bool png_set_dpi(std::vector<unsigned char> *png, double dpi, std::string *err) {
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    const std::vector<unsigned char> &in = *png;
    if (in.size() < 33 || std::memcmp(in.data(), sig, 8) != 0 || std::memcmp(in.data() + 12, "IHDR", 4) != 0) {
        *err = "the encoder's output is not a PNG that starts with IHDR";
        return false;
    }
    std::vector<unsigned char> out(in.begin(), in.begin() + 33);  // signature + IHDR (13 bytes of data)
    std::vector<unsigned char> chunk = {'p', 'H', 'Y', 's'};
    const auto ppm = static_cast<std::uint32_t>(std::lround(dpi / 0.0254));
    put_be32(&chunk, ppm);
    put_be32(&chunk, ppm);
    chunk.push_back(1);  // unit: the metre
    put_be32(&out, 9);
    out.insert(out.end(), chunk.begin(), chunk.end());
    put_be32(&out, crc32(chunk.data(), chunk.size()));
    for (std::size_t at = 33; at < in.size();) {
        if (in.size() - at < 12 || get_be32(&in[at]) > in.size() - at - 12) {
            *err = "the encoder's PNG has a truncated chunk";
            return false;
        }
        const std::size_t len = get_be32(&in[at]) + 12;
        if (std::memcmp(&in[at + 4], "pHYs", 4) != 0) out.insert(out.end(), in.begin() + at, in.begin() + at + len);
        at += len;
    }
    *png = std::move(out);
    return true;
}

bool make_board_image(const BoardSpec &b, BoardImage *out, std::string *err) {
    BoardImage im;
    const double px_per_mm = b.dpi / 25.4;
    const double sq = b.square_mm * px_per_mm, mg = b.margin_mm * px_per_mm;
    const int sx = board_squares_x(b), sy = board_squares_y(b);
    // The size as drawn: whole pixels per square and margin.
    const double w = sx * std::round(sq) + 2 * std::round(mg), h = sy * std::round(sq) + 2 * std::round(mg);
    if (!(w <= kMaxBoardImageSide && h <= kMaxBoardImageSide)) {
        *err = fmt("the image would be %.0f x %.0f pixels (%.0f x %.0f mm at %g dpi); at most %d a side: "
                   "a smaller --square-mm, --margin-mm or --dpi",
                   w, h, w / px_per_mm, h / px_per_mm, b.dpi, kMaxBoardImageSide);
        return false;
    }
    im.square_px = static_cast<int>(std::lround(sq));
    im.margin_px = static_cast<int>(std::lround(mg));
    if (!check_pixels(b, im.square_px, err)) return false;
    im.square_printed_mm = im.square_px / px_per_mm;
    im.width = sx * im.square_px + 2 * im.margin_px;
    im.height = sy * im.square_px + 2 * im.margin_px;
    cv::Mat page(im.height, im.width, CV_8UC1, cv::Scalar(255));
    cv::Mat board = b.is_charuco ? charuco_image(b.charuco, im.square_px) : chessboard_image(sx, sy, im.square_px);
    board.copyTo(page(cv::Rect(im.margin_px, im.margin_px, board.cols, board.rows)));
    im.captioned = draw_caption(page, caption_text(b, im), im.margin_px, b.dpi);
    try {
        if (!cv::imencode(".png", page, im.png)) {
            *err = "OpenCV cannot encode the PNG";
            return false;
        }
    } catch (const cv::Exception &e) {
        *err = std::string("OpenCV cannot encode the PNG: ") + e.what();
        return false;
    }
    if (!png_set_dpi(&im.png, b.dpi, err)) return false;
    *out = std::move(im);
    return true;
}

}  // namespace zc
