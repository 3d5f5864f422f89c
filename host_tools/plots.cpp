// Pictures. Drawing with OpenCV's imgproc, PNG with imgcodecs. (Undistorted
// images: undistort.cpp.)
#include "plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "camera_zcal.hpp"
#include "zcal.h"

namespace zc {

namespace {

const cv::Scalar kBlack(0, 0, 0), kWhite(255, 255, 255), kGrey(140, 140, 140), kRed(40, 40, 220);
const int kFont = cv::FONT_HERSHEY_SIMPLEX;

std::string fmt(const char *f, double a) {
    char b[256];
    std::snprintf(b, sizeof b, f, a);
    return b;
}

void text(cv::Mat &img, const std::string &s, cv::Point p, double scale = 0.5,
          cv::Scalar color = kBlack, int thick = 1) {
    cv::putText(img, s, p, kFont, scale, color, thick, cv::LINE_AA);
}

// Text with a contrasting halo, readable over any background.
void label(cv::Mat &img, const std::string &s, cv::Point p, double scale = 0.5) {
    cv::putText(img, s, p, kFont, scale, kBlack, 3, cv::LINE_AA);
    cv::putText(img, s, p, kFont, scale, kWhite, 1, cv::LINE_AA);
}


// 1, 2 or 5 times a power of ten, at least x.
double nice_ceil(double x) {
    if (!(x > 0)) return 1;
    double p = std::pow(10.0, std::floor(std::log10(x)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * p >= x * (1 - 1e-12)) return m * p;
    return 10 * p;
}

// An axis end at or above x on a grid of about n nice steps; *step gets the step.
double axis_top(double x, int n, double *step) {
    double st = nice_ceil(std::max(x, 1e-12) / n);
    if (step) *step = st;
    return std::ceil(x / st * (1 - 1e-12)) * st;
}

cv::Scalar view_color(std::size_t k, std::size_t n) {
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(static_cast<int>(170.0 * k / std::max<std::size_t>(n, 1)), 230, 210));
    cv::Mat bgr;
    cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
    cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
    return cv::Scalar(c[0], c[1], c[2]);
}

}  // namespace

bool encode(const cv::Mat &img, const std::string &ext, ImageBytes *out, std::string *err) {
    try {
        if (cv::imencode(ext, img, *out)) return true;
    } catch (const cv::Exception &e) {
        *err = "cannot encode the picture as " + ext + ": " + e.err;
        return false;
    }
    *err = "cannot encode the picture as " + ext;
    return false;
}

bool plot_view_rms(const CalibResult &r, const std::string &title, ImageBytes *png, std::string *err) {
    const int row = 26, left = 150, right = 90, top = 60, width = 900;
    const int n = static_cast<int>(r.views.size());
    const int height = top + row * n + 50;
    cv::Mat img(height, width, CV_8UC3, kWhite);
    double vmax = r.rms;
    for (const ViewResult &v : r.views) vmax = std::max(vmax, v.rms);
    double tick;
    vmax = axis_top(vmax * 1.02, 5, &tick);
    const int ticks = static_cast<int>(std::lround(vmax / tick));
    const int plot_w = width - left - right;
    auto xpos = [&](double v) { return left + static_cast<int>(std::lround(plot_w * v / vmax)); };
    text(img, title, cv::Point(12, 24), 0.6, kBlack, 1);
    text(img, "per-view RMS reprojection error, pixels (dashed: overall RMS " + fmt("%.4f", r.rms) +
                  " px; red: above 1.5x that)",
         cv::Point(12, 46), 0.45, kGrey);
    for (int t = 0; t <= ticks; ++t) {  // grid and axis labels
        double v = tick * t;
        int x = xpos(v);
        cv::line(img, cv::Point(x, top - 4), cv::Point(x, top + row * n), cv::Scalar(225, 225, 225), 1);
        text(img, fmt("%.3g", v), cv::Point(x - 12, top + row * n + 20), 0.42, kGrey);
    }
    for (int k = 0; k < n; ++k) {
        const ViewResult &v = r.views[static_cast<std::size_t>(k)];
        int y = top + row * k;
        cv::Scalar c = v.rms > 1.5 * r.rms ? kRed : cv::Scalar(180, 120, 40);
        cv::rectangle(img, cv::Point(left, y + 4), cv::Point(std::max(left + 1, xpos(v.rms)), y + row - 4), c, cv::FILLED);
        text(img, v.name.size() > 18 ? v.name.substr(v.name.size() - 18) : v.name, cv::Point(10, y + row - 8), 0.45);
        text(img, fmt("%.4f", v.rms), cv::Point(xpos(v.rms) + 6, y + row - 8), 0.42, kGrey);
    }
    int xr = xpos(r.rms);
    for (int y = top - 6; y < top + row * n + 2; y += 8) cv::line(img, cv::Point(xr, y), cv::Point(xr, y + 4), kBlack, 1);
    return encode(img, ".png", png, err);
}

namespace {

// A W x H canvas: the first view's image, faded, when image_dir has it at the
// set's size (*bg then names it), else plain light grey.
cv::Mat residual_canvas(const CornerSet &set, const CalibResult &r, const std::string &image_dir, int W, int H,
                        std::string *bg) {
    cv::Mat canvas(H, W, CV_8UC3, cv::Scalar(250, 250, 250));
    if (!image_dir.empty() && !r.views.empty()) {
        std::string p = image_dir + "/" + r.views[0].name;
        cv::Mat im = cv::imread(p, cv::IMREAD_GRAYSCALE);
        if (!im.empty() && im.cols == set.width && im.rows == set.height) {
            cv::Mat big, faded;
            cv::resize(im, big, cv::Size(W, H), 0, 0, cv::INTER_LINEAR);
            big.convertTo(faded, CV_8U, 0.35, 165);  // faded, so the arrows stand out
            cv::cvtColor(faded, canvas, cv::COLOR_GRAY2BGR);
            *bg = "background: " + r.views[0].name;
        }
    }
    return canvas;
}

// The image panel: each residual as an arrow from the reprojection to the
// detection, magnified so that the 95th percentile (p95) is about 12 canvas
// pixels, with a scale bar.
void draw_arrows(cv::Mat &canvas, const CalibResult &r, const std::vector<Residual> &res, double p95,
                 double scale) {
    const int H = canvas.rows;
    // Magnification relative to the image: the typical arrow is ~12 canvas px.
    double mag = nice_ceil(12.0 / std::max(p95 * scale, 1e-9));
    mag = std::max(1.0, std::min(mag, 1e6));
    const double k = mag * scale;  // canvas px per residual px
    for (const Residual &e : res) {
        cv::Point2d a(e.u * scale, e.v * scale);
        cv::Point2d b(a.x - e.eu * k, a.y - e.ev * k);  // the reprojection, magnified
        cv::Scalar c = view_color(e.view, r.views.size());
        cv::circle(canvas, a, 2, c, cv::FILLED, cv::LINE_AA);
        cv::arrowedLine(canvas, b, a, c, 1, cv::LINE_AA, 0, 0.25);
    }
    // Scale bar: 1 residual pixel (or the nearest nice length) at this magnification.
    double bar_px = nice_ceil(60.0 / k);
    int bl = static_cast<int>(std::lround(bar_px * k));
    cv::rectangle(canvas, cv::Point(10, H - 58), cv::Point(40 + std::max(bl, 300), H - 8), cv::Scalar(255, 255, 255), cv::FILLED);
    cv::line(canvas, cv::Point(20, H - 20), cv::Point(20 + bl, H - 20), kBlack, 2);
    text(canvas, fmt("%g px residual", bar_px), cv::Point(28 + bl, H - 15), 0.5);
    text(canvas, fmt("residuals x%g: arrow from reprojection to detection", mag), cv::Point(20, H - 40), 0.5);
}

// The scatter panel's legend: a colour swatch and name for each view that fits.
void scatter_legend(cv::Mat &sc, const CalibResult &r) {
    const int S = sc.rows;
    for (std::size_t vi = 0; vi < r.views.size(); ++vi) {  // legend: view colours
        int y = 90 + 20 * static_cast<int>(vi);
        if (y > S - 20) break;
        cv::rectangle(sc, cv::Point(S - 150, y - 10), cv::Point(S - 138, y + 2), view_color(vi, r.views.size()), cv::FILLED);
        const std::string &nm = r.views[vi].name;
        std::string n = nm.size() > 16 ? nm.substr(nm.size() - 16) : nm;
        text(sc, n, cv::Point(S - 132, y), 0.42);
    }
}

// Scatter panel (S x S): every residual (eu, ev), circle at the overall RMS.
// The axes cover 99% of the points (p99); the rest are drawn as rings on the border.
cv::Mat scatter_panel(const CalibResult &r, const std::vector<Residual> &res, double p99, int S) {
    cv::Mat sc(S, S, CV_8UC3, kWhite);
    double tick;
    double lim = axis_top(std::max(std::max(p99 * 1.15, r.rms * 1.5), 1e-9), 2, &tick);
    auto sp = [&](double x, double y) {
        return cv::Point2d(S / 2.0 + x / lim * (S / 2.0 - 40), S / 2.0 + y / lim * (S / 2.0 - 40));
    };
    for (int t = -2; t <= 2; ++t) {
        double v = tick * t;
        if (std::fabs(v) > lim * (1 + 1e-9)) continue;
        cv::line(sc, sp(v, -lim), sp(v, lim), cv::Scalar(230, 230, 230), 1);
        cv::line(sc, sp(-lim, v), sp(lim, v), cv::Scalar(230, 230, 230), 1);
        if (t != 0) text(sc, fmt("%.3g", v), sp(v, lim) + cv::Point2d(-14, 18), 0.42, kGrey);
    }
    cv::line(sc, sp(0, -lim), sp(0, lim), kGrey, 1);
    cv::line(sc, sp(-lim, 0), sp(lim, 0), kGrey, 1);
    int clipped = 0;
    for (const Residual &e : res) {
        double m = std::max(std::fabs(e.eu), std::fabs(e.ev));
        cv::Scalar c = view_color(e.view, r.views.size());
        if (m > lim) {
            ++clipped;
            cv::circle(sc, sp(e.eu * lim / m, e.ev * lim / m), 4, c, 1, cv::LINE_AA);
        } else {
            cv::circle(sc, sp(e.eu, e.ev), 3, c, cv::FILLED, cv::LINE_AA);
        }
    }
    double rr = r.rms / lim * (S / 2.0 - 40);
    cv::circle(sc, sp(0, 0), static_cast<int>(std::lround(rr)), kBlack, 1, cv::LINE_AA);
    text(sc, "residuals (u right, v down), px", cv::Point(12, 24), 0.55);
    text(sc, fmt("circle: RMS %.4f px over ", r.rms) + std::to_string(res.size()) + " points", cv::Point(12, 46), 0.5, kGrey);
    if (clipped)
        text(sc, std::to_string(clipped) + " beyond the axes, drawn as rings on the border", cv::Point(12, 66), 0.45, kGrey);
    scatter_legend(sc, r);
    return sc;
}

}  // namespace

bool plot_residuals(const CornerSet &set, const CalibResult &r, const std::string &image_dir, ImageBytes *png,
                    std::string *err) {
    const double scale = set.width < 1000 ? 2.0 : 1.0;  // canvas pixels per image pixel
    const int W = static_cast<int>(std::lround(set.width * scale)), H = static_cast<int>(std::lround(set.height * scale));
    std::vector<Residual> res = residuals(set, r);
    if (res.empty()) {
        *err = "no residuals to draw";
        return false;
    }
    std::vector<double> mags;
    for (const Residual &e : res) mags.push_back(std::hypot(e.eu, e.ev));
    std::sort(mags.begin(), mags.end());
    double p95 = mags[std::min(mags.size() - 1, static_cast<std::size_t>(0.95 * mags.size()))];
    double p99 = mags[std::min(mags.size() - 1, static_cast<std::size_t>(0.99 * mags.size()))];

    std::string bg;
    cv::Mat canvas = residual_canvas(set, r, image_dir, W, H, &bg);
    draw_arrows(canvas, r, res, p95, scale);
    cv::Mat sc = scatter_panel(r, res, p99, H);
    cv::Mat out;
    cv::hconcat(canvas, sc, out);
    label(out, "residual vectors of " + std::to_string(r.views.size()) + " views, " + r.solver +
                   (bg.empty() ? "" : " (" + bg + ")"),
          cv::Point(12, 24), 0.6);
    return encode(out, ".png", png, err);
}

bool plot_distortion(const Camera &c, int width, int height, const std::string &title, ImageBytes *png,
                     std::string *err) {
    zcal_camera cam = to_zcal(c);
    const double scale = width < 1000 ? 2.0 : 1.0;
    const int W = static_cast<int>(std::lround(width * scale)), H = static_cast<int>(std::lround(height * scale));
    // Displacement (distorted - ideal) of each ideal pixel; ideal = K x.
    auto displace = [&](double u, double v, double *du, double *dv) {
        double y = (v - c.cy) / c.fy, x = (u - c.cx - c.skew * y) / c.fx;
        zcal_real xy[2] = {static_cast<zcal_real>(x), static_cast<zcal_real>(y)}, uv[2];
        if (zcal_camera_distort(&cam, xy, uv) != ZCAL_OK) return false;
        *du = uv[0] - u;
        *dv = uv[1] - v;
        return true;
    };
    cv::Mat mag(H, W, CV_64F, cv::Scalar(-1));
    double mmax = 0;
    for (int i = 0; i < H; ++i)
        for (int j = 0; j < W; ++j) {
            double du, dv;
            if (displace(j / scale, i / scale, &du, &dv)) {
                double m = std::hypot(du, dv);
                mag.at<double>(i, j) = m;
                mmax = std::max(mmax, m);
            }
        }
    double step;  // contour spacing, pixels
    double top = axis_top(std::max(mmax, 1e-3), 8, &step);
    cv::Mat m8(H, W, CV_8U);
    for (int i = 0; i < H; ++i)
        for (int j = 0; j < W; ++j) {
            double m = mag.at<double>(i, j);
            m8.at<unsigned char>(i, j) = static_cast<unsigned char>(m < 0 ? 0 : std::lround(255.0 * std::min(m, top) / top));
        }
    cv::Mat img;
    cv::applyColorMap(m8, img, cv::COLORMAP_VIRIDIS);
    for (int i = 0; i + 1 < H; ++i)  // contours: where floor(m / step) changes
        for (int j = 0; j + 1 < W; ++j) {
            double a = mag.at<double>(i, j), b = mag.at<double>(i, j + 1), d = mag.at<double>(i + 1, j);
            if (a < 0) continue;
            long la = static_cast<long>(a / step), lb = static_cast<long>(b / step), ld = static_cast<long>(d / step);
            if (la != lb || la != ld) img.at<cv::Vec3b>(i, j) = cv::Vec3b(255, 255, 255);
        }
    const int grid = 40;  // image pixels between arrows
    for (int v = grid / 2; v < height; v += grid)
        for (int u = grid / 2; u < width; u += grid) {
            double du, dv;
            if (!displace(u, v, &du, &dv)) continue;
            cv::Point2d a(u * scale, v * scale), b((u + du) * scale, (v + dv) * scale);
            cv::arrowedLine(img, a, b, kWhite, 1, cv::LINE_AA, 0, std::hypot(du, dv) * scale > 8 ? 0.2 : 0.0);
            cv::circle(img, a, 1, kWhite, cv::FILLED);
        }
    cv::Point2d pp(c.cx * scale, c.cy * scale), ic((width - 1) * 0.5 * scale, (height - 1) * 0.5 * scale);
    cv::drawMarker(img, pp, cv::Scalar(0, 0, 255), cv::MARKER_CROSS, 22, 2);
    cv::drawMarker(img, ic, kWhite, cv::MARKER_SQUARE, 12, 1);
    label(img, title, cv::Point(12, 26), 0.6);
    label(img, "arrows: where the lens moves each ideal pixel (true length)", cv::Point(12, 50), 0.5);
    label(img, fmt("colour: displacement in px, contours every %g px; red cross: principal point,", step) +
                   " square: image centre",
          cv::Point(12, 72), 0.5);
    // Colour bar.
    const int bw = 360, bh = 14, bx = W - bw - 30, by = H - 40;
    cv::Mat ramp(1, 256, CV_8U);
    for (int k = 0; k < 256; ++k) ramp.at<unsigned char>(0, k) = static_cast<unsigned char>(k);
    cv::Mat ramp_c, ramp_big;
    cv::applyColorMap(ramp, ramp_c, cv::COLORMAP_VIRIDIS);
    cv::resize(ramp_c, ramp_big, cv::Size(bw, bh), 0, 0, cv::INTER_NEAREST);
    cv::rectangle(img, cv::Point(bx - 8, by - 24), cv::Point(bx + bw + 20, by + bh + 20), kWhite, cv::FILLED);
    ramp_big.copyTo(img(cv::Rect(bx, by, bw, bh)));
    text(img, "0", cv::Point(bx - 4, by - 6), 0.45);
    text(img, fmt("%g px", top), cv::Point(bx + bw - 30, by - 6), 0.45);
    text(img, fmt("max %.2f px", mmax), cv::Point(bx + bw / 2 - 40, by + bh + 15), 0.42);
    return encode(img, ".png", png, err);
}

}  // namespace zc
