// Log-log plot of solve time against views, drawn with OpenCV's imgproc
// (already a dependency of the host tools) and written as PNG.
#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench.hpp"

namespace zb {

namespace {

const int kW = 1200, kH = 800;
const int kLeft = 120, kRight = 40, kTop = 78, kBottom = 160;
const int kFont = cv::FONT_HERSHEY_DUPLEX;

cv::Scalar bgr(unsigned c) { return cv::Scalar(c >> 16 & 255, c >> 8 & 255, c & 255); }

struct Axes {
    double x0, x1, y0, y1;  // log10 ranges
    cv::Point map(double x, double y) const {
        double fx = (std::log10(x) - x0) / (x1 - x0), fy = (std::log10(y) - y0) / (y1 - y0);
        return cv::Point(kLeft + static_cast<int>(std::lround(fx * (kW - kLeft - kRight))),
                         kH - kBottom - static_cast<int>(std::lround(fy * (kH - kTop - kBottom))));
    }
};

void text(cv::Mat &img, const std::string &s, cv::Point p, double scale, cv::Scalar c, int thick = 1,
          int align = 0 /* 0 left, 1 centre, 2 right */, bool vcentre = false) {
    int base = 0;
    cv::Size sz = cv::getTextSize(s, kFont, scale, thick, &base);
    if (align == 1) p.x -= sz.width / 2;
    if (align == 2) p.x -= sz.width;
    if (vcentre) p.y += sz.height / 2;
    cv::putText(img, s, p, kFont, scale, c, thick, cv::LINE_AA);
}

void marker(cv::Mat &img, cv::Point p, int kind, cv::Scalar c) {
    const int r = 7;
    switch (kind) {
    case 1: cv::rectangle(img, p - cv::Point(r - 1, r - 1), p + cv::Point(r - 1, r - 1), c, cv::FILLED, cv::LINE_AA); break;
    case 2: {
        std::vector<cv::Point> t{p + cv::Point(0, -r - 1), p + cv::Point(r, r - 2), p + cv::Point(-r, r - 2)};
        cv::fillConvexPoly(img, t, c, cv::LINE_AA);
        break;
    }
    case 3: {
        std::vector<cv::Point> d{p + cv::Point(0, -r - 1), p + cv::Point(r, 0), p + cv::Point(0, r + 1), p + cv::Point(-r, 0)};
        cv::fillConvexPoly(img, d, c, cv::LINE_AA);
        break;
    }
    default: cv::circle(img, p, r, c, cv::FILLED, cv::LINE_AA);
    }
    cv::circle(img, p, 2, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
}

// A line in data space, solid or dashed (dashes of constant pixel length).
void data_line(cv::Mat &img, const Axes &ax, double xa, double ya, double xb, double yb, cv::Scalar c, int thick,
               bool dashed) {
    cv::Point a = ax.map(xa, ya), b = ax.map(xb, yb);
    if (!dashed) {
        cv::line(img, a, b, c, thick, cv::LINE_AA);
        return;
    }
    double len = std::hypot(b.x - a.x, b.y - a.y);
    const double on = 12, off = 8;
    for (double s = 0; s < len; s += on + off) {
        double e = std::min(len, s + on);
        cv::Point p(a.x + static_cast<int>((b.x - a.x) * s / len), a.y + static_cast<int>((b.y - a.y) * s / len));
        cv::Point q(a.x + static_cast<int>((b.x - a.x) * e / len), a.y + static_cast<int>((b.y - a.y) * e / len));
        cv::line(img, p, q, c, thick, cv::LINE_AA);
    }
}

std::string y_label(double v) {
    char b[32];
    if (v >= 1000)
        std::snprintf(b, sizeof b, "%g s", v / 1000);
    else
        std::snprintf(b, sizeof b, "%g ms", v);
    return b;
}

// Colours of the frame and its grid lines.
const cv::Scalar kGrid(232, 232, 232), kMinor(244, 244, 244), kAxis(60, 60, 60), kInk(40, 40, 40);

// The plot area inside the margins.
cv::Rect plot_frame() { return cv::Rect(kLeft, kTop, kW - kLeft - kRight, kH - kTop - kBottom); }

// Log axes covering every positive point of the series with a margin; false if there is none.
bool fit_axes(const std::vector<Series> &series, Axes *ax) {
    double ymin = 1e300, ymax = 0, xmin = 1e300, xmax = 0;
    for (const Series &s : series)
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            if (!(s.y[i] > 0)) continue;
            ymin = std::min(ymin, s.y[i]);
            ymax = std::max(ymax, s.y[i]);
            xmin = std::min(xmin, s.x[i]);
            xmax = std::max(xmax, s.x[i]);
        }
    if (!(ymax > 0)) return false;
    ax->x0 = std::log10(xmin / 1.25);
    ax->x1 = std::log10(xmax * 1.25);
    ax->y0 = std::floor(std::log10(ymin) - 0.15);
    ax->y1 = std::ceil(std::log10(ymax) + 0.15);
    return true;
}

// The grid, ticks and tick labels: y decades and 2..9 between; x at 1-2-5 steps; then the frame.
void draw_grid(cv::Mat &img, const Axes &ax) {
    const cv::Rect frame = plot_frame();
    for (int d = static_cast<int>(ax.y0); d < static_cast<int>(ax.y1); ++d)
        for (int m = 2; m <= 9; ++m) {
            cv::Point p = ax.map(std::pow(10, ax.x0), m * std::pow(10.0, d));
            cv::line(img, cv::Point(frame.x, p.y), cv::Point(frame.x + frame.width, p.y), kMinor, 1);
        }
    for (int d = static_cast<int>(ax.y0); d <= static_cast<int>(ax.y1); ++d) {
        double v = std::pow(10.0, d);
        cv::Point p = ax.map(std::pow(10, ax.x0), v);
        cv::line(img, cv::Point(frame.x, p.y), cv::Point(frame.x + frame.width, p.y), kGrid, 1);
        cv::line(img, cv::Point(frame.x - 6, p.y), cv::Point(frame.x, p.y), kAxis, 1);
        text(img, y_label(v), cv::Point(frame.x - 10, p.y), 0.55, kInk, 1, 2, true);
    }
    for (int d = 0; d <= 4; ++d)
        for (int m : {1, 2, 5}) {
            double v = m * std::pow(10.0, d);
            if (std::log10(v) < ax.x0 || std::log10(v) > ax.x1) continue;
            cv::Point p = ax.map(v, std::pow(10, ax.y0));
            cv::line(img, cv::Point(p.x, frame.y), cv::Point(p.x, frame.y + frame.height), m == 1 ? kGrid : kMinor, 1);
            cv::line(img, cv::Point(p.x, frame.y + frame.height), cv::Point(p.x, frame.y + frame.height + 6), kAxis, 1);
            text(img, std::to_string(static_cast<int>(v)), cv::Point(p.x, frame.y + frame.height + 26), 0.55, kInk, 1, 1);
        }
    cv::rectangle(img, frame, kAxis, 1);
}

// The series: lines first, then markers and tags on top.
void draw_series(cv::Mat &img, const Axes &ax, const std::vector<Series> &series) {
    for (const Series &s : series)
        for (std::size_t i = 1; i < s.x.size(); ++i)
            if (s.y[i - 1] > 0 && s.y[i] > 0)
                data_line(img, ax, s.x[i - 1], s.y[i - 1], s.x[i], s.y[i], bgr(s.bgr), 2, s.dashed);
    for (const Series &s : series)
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            if (!(s.y[i] > 0)) continue;
            cv::Point p = ax.map(s.x[i], s.y[i]);
            if (s.marker >= 0) marker(img, p, s.marker, bgr(s.bgr));
            if (i < s.tags.size() && !s.tags[i].empty()) {
                int base = 0;
                cv::Size sz = cv::getTextSize(s.tags[i], kFont, 0.55, 1, &base);
                cv::Point o = p + cv::Point(12, 16 + sz.height / 2);
                cv::rectangle(img, cv::Rect(o.x - 3, o.y - sz.height - 3, sz.width + 6, sz.height + base + 4),
                              cv::Scalar(255, 255, 255), cv::FILLED);
                text(img, s.tags[i], o, 0.55, bgr(s.bgr));
            }
        }
}

// The legend, top left inside the frame: a line sample, marker and name per series.
void draw_legend(cv::Mat &img, const std::vector<Series> &series) {
    const cv::Rect frame = plot_frame();
    int ly = frame.y + 28, lx = frame.x + 18, lw = 0;
    for (const Series &s : series) lw = std::max(lw, cv::getTextSize(s.name, kFont, 0.55, 1, nullptr).width);
    cv::rectangle(img, cv::Rect(lx - 10, ly - 20, lw + 74, 28 * static_cast<int>(series.size()) + 8),
                  cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(img, cv::Rect(lx - 10, ly - 20, lw + 74, 28 * static_cast<int>(series.size()) + 8), kGrid, 1);
    for (const Series &s : series) {
        cv::Point a(lx, ly - 5), b(lx + 44, ly - 5);
        if (s.dashed) {
            cv::line(img, a, a + cv::Point(16, 0), bgr(s.bgr), 2, cv::LINE_AA);
            cv::line(img, b - cv::Point(16, 0), b, bgr(s.bgr), 2, cv::LINE_AA);
        } else {
            cv::line(img, a, b, bgr(s.bgr), 2, cv::LINE_AA);
        }
        if (s.marker >= 0) marker(img, cv::Point(lx + 22, ly - 5), s.marker, bgr(s.bgr));
        text(img, s.name, cv::Point(lx + 56, ly), 0.55, kInk);
        ly += 28;
    }
}

// The title, the axis labels (y rotated) and the footnotes, last one lowest.
void draw_labels(cv::Mat &img, const std::string &title, const std::vector<std::string> &footnotes) {
    const cv::Rect frame = plot_frame();
    text(img, title, cv::Point(kW / 2, 40), 0.75, kInk, 1, 1);
    text(img, "views of the 9 x 6 board (log scale)", cv::Point(frame.x + frame.width / 2, kH - kBottom + 58), 0.62,
         kInk, 1, 1);
    {
        const std::string yl = "solve time per calibration (log scale)";
        int base = 0;
        cv::Size sz = cv::getTextSize(yl, kFont, 0.62, 1, &base);
        cv::Mat t(sz.height + base + 8, sz.width + 8, CV_8UC3, cv::Scalar(255, 255, 255));
        cv::putText(t, yl, cv::Point(4, sz.height + 4), kFont, 0.62, kInk, 1, cv::LINE_AA);
        cv::Mat r;
        cv::rotate(t, r, cv::ROTATE_90_COUNTERCLOCKWISE);
        int x = 18, y = frame.y + frame.height / 2 - r.rows / 2;
        if (y >= 0 && y + r.rows <= kH) r.copyTo(img(cv::Rect(x, y, r.cols, r.rows)));
    }
    int fy = kH - 18;
    for (auto it = footnotes.rbegin(); it != footnotes.rend(); ++it) {
        text(img, *it, cv::Point(16, fy), 0.45, cv::Scalar(90, 90, 90));
        fy -= 20;
    }
}

}  // namespace

bool write_plot(const std::string &path, const std::string &title, const std::vector<Series> &series,
                const std::vector<std::string> &footnotes) {
    Axes ax;
    if (!fit_axes(series, &ax)) return false;
    cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
    draw_grid(img, ax);
    draw_series(img, ax, series);
    draw_legend(img, series);
    draw_labels(img, title, footnotes);
    return cv::imwrite(path, img);
}

}  // namespace zb
