// Undistorted images through the library (zcal_undistort.h): output camera,
// fixed-point map, streaming remap row by row; and --check, OpenCV's
// initUndistortRectifyMap + remap for the same output camera. See undistort.hpp.
#include "undistort.hpp"
#include "io.hpp"
#include "plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "camera_zcal.hpp"
#include "zcal.h"
#include "zcal_undistort.h"

namespace zc {

namespace {


// "zcal_umap_init: ZCAL_ERR_ARG (an argument is outside its documented range)"
std::string lib_error(const char *call, zcal_status st) {
    return std::string(call) + ": " + zcal_status_str(st) + " (" + zcal_status_message(st) + ")";
}

bool have_writer(const std::string &ext, std::string *err) {
    if (cv::haveImageWriter("x" + ext)) return true;
    *err = "OpenCV has no image writer for '" + ext + "' (use .png, .jpg, .tif, ...)";
    return false;
}


int step_log2(int step) {
    int s = 0;
    while ((1 << s) < step) ++s;
    return s;
}

// The valid radius for undistortion: the camera's own when set and inside the
// fold of its coefficients, else the fold.
bool undistort_radius(const Camera &c, UndistortStats *st, std::string *err) {
    zcal_camera cam = to_zcal(c);
    cam.valid_radius = 0;
    zcal_real fold = 0;
    if (zcal_camera_valid_radius(&cam, &fold, nullptr) != ZCAL_OK) {
        *err = "the distortion coefficients are beyond any lens (the radial model overflows)";
        return false;
    }
    st->fold = fold;
    st->folds = fold < ZCAL_VALID_RADIUS_MAX;
    st->file_radius_used = c.valid_radius > 0 && c.valid_radius < st->fold;
    st->radius = st->file_radius_used ? c.valid_radius : st->fold;
    st->radius_px = c.fx * st->radius;
    return true;
}

// The output camera: zcal_undistort_new_camera with --alpha, else the
// calibrated camera's own fx fy cx cy without skew (what undistort drew
// before --alpha existed, for a camera without skew).
bool output_camera(const zcal_camera &cam, int w, int h, const UndistortOptions &opt, zcal_camera *nc,
                   UndistortStats *st, std::string *err) {
    if (opt.have_alpha) {
        zcal_rect valid;
        zcal_status s = zcal_undistort_new_camera(&cam, static_cast<uint32_t>(w), static_cast<uint32_t>(h),
                                                  static_cast<zcal_real>(opt.alpha), 0, 0, nc, &valid);
        if (s != ZCAL_OK) {
            *err = "--alpha " + format_shortest(opt.alpha) + ": no output camera: " +
                   lib_error("zcal_undistort_new_camera", s);
            return false;
        }
        st->have_valid_rect = true;
        st->valid_rect[0] = valid.x;
        st->valid_rect[1] = valid.y;
        st->valid_rect[2] = valid.width;
        st->valid_rect[3] = valid.height;
    } else {
        *nc = zcal_camera{};
        nc->fx = cam.fx;
        nc->fy = cam.fy;
        nc->cx = cam.cx;
        nc->cy = cam.cy;
    }
    st->new_cam = Camera{};
    st->new_cam.fx = nc->fx;
    st->new_cam.fy = nc->fy;
    st->new_cam.cx = nc->cx;
    st->new_cam.cy = nc->cy;
    return true;
}

// Where the ray of each output pixel lies: beyond the valid radius, or
// mapped outside the input (both drawn black). *beyond_mask: 1 beyond.
void count_pixels(const zcal_camera &cam, const Camera &nc, int w, int h, UndistortStats *st,
                  std::vector<unsigned char> *beyond_mask) {
    beyond_mask->assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
    for (int i = 0; i < h; ++i)
        for (int j = 0; j < w; ++j) {
            zcal_real xy[2] = {static_cast<zcal_real>((j - nc.cx) / nc.fx), static_cast<zcal_real>((i - nc.cy) / nc.fy)};
            zcal_real uv[2];
            if (zcal_camera_distort(&cam, xy, uv) != ZCAL_OK) {
                ++st->beyond;
                (*beyond_mask)[static_cast<std::size_t>(i) * static_cast<std::size_t>(w) + static_cast<std::size_t>(j)] = 1;
            } else if (!(uv[0] >= -0.5 && uv[0] <= w - 0.5 && uv[1] >= -0.5 && uv[1] <= h - 0.5)) {
                ++st->outside;
            }
        }
    st->pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
}

// Every grid row of the map (kept for --check), the invalid nodes counted,
// and the ring of source rows a streaming remap needs.
bool map_nodes(const zcal_umap &m, std::vector<zcal_map_node> *nodes, UndistortStats *st, std::string *err) {
    nodes->assign(static_cast<std::size_t>(m.nodes_x) * m.nodes_y, zcal_map_node{0, 0});
    st->nodes_x = m.nodes_x;
    st->nodes_y = m.nodes_y;
    st->invalid_nodes = 0;
    for (uint32_t j = 0; j < m.nodes_y; ++j) {
        uint32_t invalid = 0;
        zcal_status s = zcal_umap_row(&m, j, nodes->data() + static_cast<std::size_t>(j) * m.nodes_x, &invalid);
        if (s != ZCAL_OK) {
            *err = lib_error("zcal_umap_row", s);
            return false;
        }
        st->invalid_nodes += invalid;
    }
    std::vector<zcal_map_node> scratch(2 * static_cast<std::size_t>(m.nodes_x));
    zcal_status s = zcal_umap_strip_rows(&m, scratch.data(), &st->strip_rows);
    if (s != ZCAL_OK) {
        *err = lib_error("zcal_umap_strip_rows", s);
        return false;
    }
    return true;
}

// One 8-bit plane through the streaming remap, one output row per call; the
// row table handed to each call holds just the rows zcal_remap_span() names
// (pointers into the whole frame), so a remap that reads outside its span is
// caught as the library's ZCAL_ERR_ARG.
bool remap_plane(const zcal_umap &m, const cv::Mat &plane, cv::Mat *out, std::string *err) {
    std::vector<const uint8_t *> rows(static_cast<std::size_t>(plane.rows));
    for (int i = 0; i < plane.rows; ++i) rows[static_cast<std::size_t>(i)] = plane.ptr<uint8_t>(i);
    std::vector<zcal_map_node> nodes(2 * static_cast<std::size_t>(m.nodes_x));
    zcal_remap r;
    zcal_status s = zcal_remap_init(&r, &m, nodes.data(), nodes.size(), 0);
    if (s != ZCAL_OK) {
        *err = lib_error("zcal_remap_init", s);
        return false;
    }
    *out = cv::Mat(static_cast<int>(m.dst_height), static_cast<int>(m.dst_width), CV_8U);
    for (uint32_t y = 0; y < m.dst_height; ++y) {
        uint32_t first = 0, count = 0;
        s = zcal_remap_span(&r, &first, &count);
        if (s != ZCAL_OK) {
            *err = lib_error("zcal_remap_span", s) + " at output row " + std::to_string(y);
            return false;
        }
        if (count > 0 && (first >= m.src_height || count > m.src_height - first)) {
            *err = fmt("zcal_remap_span: output row %u reads source rows %u..%u, beyond the %u rows of the image",
                       y, first, first + count - 1, m.src_height);
            return false;
        }
        const uint8_t *const *table = count > 0 ? rows.data() + first : rows.data();
        s = zcal_remap_row(&r, table, count > 0 ? first : 0, count, out->ptr<uint8_t>(static_cast<int>(y)));
        if (s != ZCAL_OK) {
            *err = lib_error("zcal_remap_row", s) + " at output row " + std::to_string(y);
            return false;
        }
    }
    return true;
}

// ---- --check ----------------------------------------------------------------

// zcal's map at every output pixel, as the remap reads it: the four nodes of
// its grid cell interpolated bilinearly, exact in double (the library's
// fixed-point positions are integers times 2^-(F + 2k), F + 2k <= 28), in
// pixels. The last cell of a row or column reaches to the output's edge.
// Two forms: *mx, *my in float for the map error (-1e4, a source far outside
// any image, in a cell with a node that has no source: remap.c makes such a
// cell border), and *fixed (CV_16SC2 integer part, *frac CV_16UC1 index
// 32 fy + fx) rounded to 1/32 pixel as remap.c does, ties up (OpenCV's own
// conversion of float maps rounds ties to even and, in float, loses the last
// bits of a position), so that cv::remap on it does the same arithmetic on
// the same positions.
void expand_map(const zcal_umap &m, const std::vector<zcal_map_node> &nodes, cv::Mat *mx, cv::Mat *my,
                cv::Mat *fixed, cv::Mat *frac) {
    const int w = static_cast<int>(m.dst_width), h = static_cast<int>(m.dst_height);
    const int S = 1 << m.step_log2;
    const int last_i = std::max(0, static_cast<int>(m.nodes_x) - 2), last_j = std::max(0, static_cast<int>(m.nodes_y) - 2);
    const double unit = 1.0 / static_cast<double>(1 << ZCAL_MAP_FRAC_BITS);
    *mx = cv::Mat(h, w, CV_32F);
    *my = cv::Mat(h, w, CV_32F);
    *fixed = cv::Mat(h, w, CV_16SC2);
    *frac = cv::Mat(h, w, CV_16UC1);
    auto node = [&](int i, int j) -> const zcal_map_node & {
        i = std::min(i, static_cast<int>(m.nodes_x) - 1);
        j = std::min(j, static_cast<int>(m.nodes_y) - 1);
        return nodes[static_cast<std::size_t>(j) * m.nodes_x + static_cast<std::size_t>(i)];
    };
    for (int y = 0; y < h; ++y) {
        const int j = std::min(y / S, last_j), fy = y - j * S;
        for (int x = 0; x < w; ++x) {
            const int i = std::min(x / S, last_i), fx = x - i * S;
            const zcal_map_node &a = node(i, j), &b = node(i + 1, j), &c = node(i, j + 1), &d = node(i + 1, j + 1);
            if (a.u == ZCAL_MAP_INVALID || b.u == ZCAL_MAP_INVALID || c.u == ZCAL_MAP_INVALID || d.u == ZCAL_MAP_INVALID) {
                mx->at<float>(y, x) = -1e4f;
                my->at<float>(y, x) = -1e4f;
                fixed->at<cv::Vec2s>(y, x) = cv::Vec2s(-32000, -32000);
                frac->at<uint16_t>(y, x) = 0;
                continue;
            }
            const double wa = double(S - fx) * (S - fy), wb = double(fx) * (S - fy), wc = double(S - fx) * fy,
                         wd = double(fx) * fy, n = double(S) * S;
            const double u = (wa * a.u + wb * b.u + wc * c.u + wd * d.u) / n * unit;
            const double v = (wa * a.v + wb * b.v + wc * c.v + wd * d.v) / n * unit;
            mx->at<float>(y, x) = static_cast<float>(u);
            my->at<float>(y, x) = static_cast<float>(v);
            const long X = static_cast<long>(std::floor(32 * u + 0.5)), Y = static_cast<long>(std::floor(32 * v + 0.5));
            fixed->at<cv::Vec2s>(y, x) = cv::Vec2s(static_cast<short>(X >> 5), static_cast<short>(Y >> 5));
            frac->at<uint16_t>(y, x) = static_cast<uint16_t>((Y & 31) * 32 + (X & 31));
        }
    }
}

// zcal's image against OpenCV's over the pixels not beyond the valid radius.
ImageAgreement agreement(const cv::Mat &a, const cv::Mat &b, const std::vector<unsigned char> &beyond) {
    ImageAgreement g;
    std::size_t within = 0, same = 0;
    for (int y = 0; y < a.rows; ++y)
        for (int x = 0; x < a.cols; ++x) {
            if (beyond[static_cast<std::size_t>(y) * static_cast<std::size_t>(a.cols) + static_cast<std::size_t>(x)]) continue;
            const cv::Vec3b &p = a.at<cv::Vec3b>(y, x), &q = b.at<cv::Vec3b>(y, x);
            int d = 0;
            for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(p[k]) - int(q[k])));
            g.max_diff = std::max(g.max_diff, d);
            within += d <= 1;
            same += d == 0;
            ++g.pixels;
        }
    g.within1 = g.pixels ? static_cast<double>(within) / static_cast<double>(g.pixels) : 0;
    g.identical = g.pixels ? static_cast<double>(same) / static_cast<double>(g.pixels) : 0;
    return g;
}

// |zcal's map - OpenCV's| over output pixels whose ray is inside the valid radius.
void map_error(const cv::Mat &zx, const cv::Mat &zy, const cv::Mat &ox, const cv::Mat &oy,
               const std::vector<unsigned char> &beyond, UndistortCheck *c) {
    std::vector<double> e;
    e.reserve(beyond.size());
    double sum = 0;
    for (int y = 0; y < zx.rows; ++y)
        for (int x = 0; x < zx.cols; ++x) {
            if (beyond[static_cast<std::size_t>(y) * static_cast<std::size_t>(zx.cols) + static_cast<std::size_t>(x)]) continue;
            if (zx.at<float>(y, x) == -1e4f) {
                ++c->map_missing;
                continue;
            }
            double d = std::hypot(double(zx.at<float>(y, x)) - ox.at<float>(y, x),
                                  double(zy.at<float>(y, x)) - oy.at<float>(y, x));
            e.push_back(d);
            sum += d;
        }
    c->map_pixels = e.size();
    if (e.empty()) return;
    std::sort(e.begin(), e.end());
    c->map_max = e.back();
    c->map_p999 = e[static_cast<std::size_t>(std::ceil(0.999 * static_cast<double>(e.size()))) - 1];
    c->map_mean = sum / static_cast<double>(e.size());
}

void judge_check(UndistortCheck *c) {
    c->failures.clear();
    if (c->map_pixels == 0) {
        c->failures.push_back("no output pixel has a source in zcal's map within the valid radius");
    } else if (!(c->map_max <= c->thr.map_px)) {
        c->failures.push_back(fmt("map error %.4g px > %.4g px", c->map_max, c->thr.map_px));
    }
    // Pixels inside the valid radius in a grid cell with a node beyond it are
    // black in zcal's output (map_missing): no failure of their own, they
    // count against the image agreement.
    if (!(c->remap_alone.within1 >= c->thr.remap_frac))
        c->failures.push_back(fmt("remap alone: %.4f%% of pixels within 1 grey level < %.4f%%",
                                  100 * c->remap_alone.within1, 100 * c->thr.remap_frac));
    if (!(c->map_and_remap.within1 >= c->thr.image_frac))
        c->failures.push_back(fmt("map + remap: %.4f%% of pixels within 1 grey level < %.4f%%",
                                  100 * c->map_and_remap.within1, 100 * c->thr.image_frac));
    c->agree = c->failures.empty();
}

void run_check(const cv::Mat &src, const cv::Mat &dst, const Camera &c, const zcal_umap &m,
               const std::vector<zcal_map_node> &nodes, const UndistortStats &st,
               const std::vector<unsigned char> &beyond, const UndistortOptions &opt, UndistortCheck *chk) {
    *chk = UndistortCheck();
    chk->run = true;
    const UndistortThresholds def = default_thresholds(opt.step);
    chk->thr = opt.thr;
    if (chk->thr.map_px < 0) chk->thr.map_px = def.map_px;
    if (chk->thr.remap_frac < 0) chk->thr.remap_frac = def.remap_frac;
    if (chk->thr.image_frac < 0) chk->thr.image_frac = def.image_frac;
    cv::Mat zx, zy, zfixed, zfrac, ox, oy, with_zmap, with_omap;
    expand_map(m, nodes, &zx, &zy, &zfixed, &zfrac);
    cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    cv::Matx33d NK(st.new_cam.fx, 0, st.new_cam.cx, 0, st.new_cam.fy, st.new_cam.cy, 0, 0, 1);
    cv::Mat D = (cv::Mat_<double>(1, 5) << c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]);
    cv::initUndistortRectifyMap(K, D, cv::noArray(), NK, src.size(), CV_32FC1, ox, oy);
    cv::remap(src, with_zmap, zfixed, zfrac, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
    cv::remap(src, with_omap, ox, oy, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
    map_error(zx, zy, ox, oy, beyond, chk);
    chk->remap_alone = agreement(dst, with_zmap, beyond);
    chk->map_and_remap = agreement(dst, with_omap, beyond);
    if (c.skew != 0) {
        chk->not_judged_why = "the camera has skew, which OpenCV's undistortion map ignores";
        return;
    }
    chk->judged = true;
    judge_check(chk);
}

std::string refusal(const UndistortStats &st, const std::string &in) {
    const std::string radius = "the lens's valid radius " + fmt("%.4f", st.radius) + " (normalised, " +
                               fmt("%.1f", st.radius_px) + " px from the principal point)";
    std::string e = st.beyond == st.pixels
                        ? "every pixel of the output lies beyond " + radius
                        : "no pixel of the output lies both within " + radius + " and inside " + in + " (" +
                              fmt("%.1f", 100.0 * st.beyond / st.pixels) + "% beyond the radius, the rest outside it)";
    return e + ": the picture would be entirely black";
}

}  // namespace

UndistortThresholds default_thresholds(int step) {
    // Measured on OpenCV's left*.jpg and right*.jpg with their calibrations
    // (26 images; the calibrated camera's own K, --alpha 0 and --alpha 1):
    // the worst map error 0.0101, 0.0385, 0.154, 0.622, 2.59 px at steps
    // 4..64 (the wider fields of --alpha 0 and 1 the worst), growing with the
    // square of the step as a bilinear grid's error does, and the least
    // agreement of OpenCV's map and remap 99.88, 99.56, 98.28, 92.7, 77.3% of
    // pixels within 1 grey level. The defaults leave a margin of about 1.3 on
    // both; the remap on zcal's own map is exact (every pixel equal), so any
    // pixel beyond 1 grey level there is a fault.
    const double q = (step / 16.0) * (step / 16.0);
    UndistortThresholds t;
    t.map_px = 0.2 * q;
    t.remap_frac = 1;
    t.image_frac = std::max(0.0, 1 - 0.025 * q);
    return t;
}

bool undistort_image(const std::string &in, const Camera &c, int expect_width, int expect_height,
                     const std::string &ext, const UndistortOptions &opt, ImageBytes *out, UndistortStats *st,
                     UndistortCheck *chk, std::string *err) {
    if (!have_writer(ext, err)) return false;
    cv::Mat src = cv::imread(in, cv::IMREAD_COLOR);
    if (src.empty()) {
        *err = "cannot read " + in;
        return false;
    }
    if (expect_width > 0 && (src.cols != expect_width || src.rows != expect_height)) {
        *err = in + " is " + std::to_string(src.cols) + "x" + std::to_string(src.rows) + ", the calibration is for " +
               std::to_string(expect_width) + "x" + std::to_string(expect_height);
        return false;
    }
    if (src.cols < 2 || src.rows < 2 || src.cols > int(ZCAL_MAP_MAX_SIZE) || src.rows > int(ZCAL_MAP_MAX_SIZE)) {
        *err = in + fmt(" is %dx%d: the library's map handles 2..%u pixels a side", src.cols, src.rows,
                        ZCAL_MAP_MAX_SIZE);
        return false;
    }
    *st = UndistortStats();
    st->step = opt.step;
    if (!undistort_radius(c, st, err)) return false;
    zcal_camera cam = to_zcal(c);
    cam.valid_radius = static_cast<zcal_real>(st->radius);
    zcal_camera nc;
    if (!output_camera(cam, src.cols, src.rows, opt, &nc, st, err)) return false;
    std::vector<unsigned char> beyond;
    count_pixels(cam, st->new_cam, src.cols, src.rows, st, &beyond);
    if (st->beyond + st->outside >= st->pixels) {
        *err = refusal(*st, in);
        return false;
    }
    zcal_umap m;
    zcal_status s = zcal_umap_init(&m, &cam, &nc, static_cast<uint32_t>(src.cols), static_cast<uint32_t>(src.rows),
                                   static_cast<uint32_t>(src.cols), static_cast<uint32_t>(src.rows),
                                   static_cast<uint32_t>(step_log2(opt.step)));
    if (s != ZCAL_OK) {
        *err = lib_error("zcal_umap_init", s);
        return false;
    }
    std::vector<zcal_map_node> nodes;
    if (!map_nodes(m, &nodes, st, err)) return false;
    std::vector<cv::Mat> planes, outs(3);
    cv::split(src, planes);
    for (int k = 0; k < 3; ++k)
        if (!remap_plane(m, planes[static_cast<std::size_t>(k)], &outs[static_cast<std::size_t>(k)], err)) return false;
    cv::Mat dst;
    cv::merge(outs, dst);
    if (opt.check) run_check(src, dst, c, m, nodes, *st, beyond, opt, chk);
    return encode(dst, ext, out, err);
}

void print_undistort_check(std::ostream &os, const UndistortStats &st, const UndistortCheck &c) {
    const Camera &n = st.new_cam;
    os << fmt("zcal (%s) undistort vs OpenCV %s: %zu output pixels\n", zcal_precision(), CV_VERSION, st.pixels);
    os << fmt("  output camera fx %.4f fy %.4f cx %.4f cy %.4f\n", n.fx, n.fy, n.cx, n.cy);
    os << fmt("  zcal: map step %d px (%u x %u nodes, %u beyond the valid radius), zcal_remap_row row by row;\n"
              "  a streaming remap needs a ring of %u source rows\n",
              st.step, st.nodes_x, st.nodes_y, st.invalid_nodes, st.strip_rows);
    os << "  OpenCV: cv::initUndistortRectifyMap (same camera, distortion and output camera, CV_32FC1),\n"
          "  cv::remap INTER_LINEAR BORDER_CONSTANT\n"
       << fmt("  compared over the %zu output pixels whose ray is inside the valid radius", c.map_pixels + c.map_missing);
    if (c.map_missing)
        os << fmt(";\n  %zu of them lie in a map cell with a node beyond it: black in zcal's output", c.map_missing);
    os << "\n\n";
    const int w = 50;
    os << fmt("  %-*s %10s %12s\n", w, "", "measured", "threshold");
    os << fmt("  %-*s %10.5f %12s\n", w, "map error, max px", c.map_max, fmt("<= %.4g", c.thr.map_px).c_str());
    os << fmt("  %-*s %10.5f\n", w, "map error, 99.9th percentile px", c.map_p999);
    os << fmt("  %-*s %10.5f\n", w, "map error, mean px", c.map_mean);
    const ImageAgreement *g[2] = {&c.remap_alone, &c.map_and_remap};
    const char *title[2] = {"remap alone (cv::remap on zcal's own map)", "map + remap (OpenCV's map and cv::remap)"};
    const double thr[2] = {c.thr.remap_frac, c.thr.image_frac};
    for (int k = 0; k < 2; ++k) {
        os << "  " << title[k] << ":\n";
        os << fmt("  %-*s %9.4f%% %12s\n", w, "  pixels within 1 grey level", 100 * g[k]->within1,
                  fmt(">= %.4g%%", 100 * thr[k]).c_str());
        os << fmt("  %-*s %9.4f%%\n", w, "  pixels identical", 100 * g[k]->identical);
        os << fmt("  %-*s %10d\n", w, "  largest difference, grey levels", g[k]->max_diff);
    }
    os << "  (a pixel is within 1 when every channel is within 1 grey level of OpenCV's)\n\n";
    if (!c.judged)
        os << "  verdict: not judged: " << c.not_judged_why << "\n";
    else if (c.agree)
        os << "  verdict: AGREE: every figure within its threshold\n";
    else {
        os << "  verdict: DISAGREE:\n";
        for (const std::string &f : c.failures) os << "    " << f << "\n";
    }
}

nlohmann::json undistort_json(const UndistortStats &st, const UndistortCheck &c) {
    using nlohmann::json;
    json j;
    j["precision"] = zcal_precision();
    const Camera &n = st.new_cam;
    j["output_camera"] = {{"fx", n.fx}, {"fy", n.fy}, {"cx", n.cx}, {"cy", n.cy}};
    j["valid_rect"] = st.have_valid_rect ? json::array({st.valid_rect[0], st.valid_rect[1], st.valid_rect[2],
                                                        st.valid_rect[3]})
                                         : json(nullptr);
    j["step"] = st.step;
    j["nodes"] = json::array({st.nodes_x, st.nodes_y});
    j["invalid_nodes"] = st.invalid_nodes;
    j["strip_rows"] = st.strip_rows;
    j["pixels"] = st.pixels;
    j["beyond_valid_radius"] = st.beyond;
    j["outside_input"] = st.outside;
    j["valid_radius"] = {{"normalised", st.radius}, {"from_file", st.file_radius_used}, {"fold", st.fold}};
    if (!c.run) {
        j["check"] = nullptr;
        return j;
    }
    auto agree_json = [](const ImageAgreement &g) {
        return json{{"pixels", g.pixels}, {"identical", g.identical}, {"within_1", g.within1}, {"max_diff", g.max_diff}};
    };
    json k;
    k["map_error"] = {{"max", c.map_max}, {"p99_9", c.map_p999}, {"mean", c.map_mean}, {"pixels", c.map_pixels},
                      {"missing", c.map_missing}};
    k["remap_alone"] = agree_json(c.remap_alone);
    k["map_and_remap"] = agree_json(c.map_and_remap);
    k["thresholds"] = {{"max_map_error", c.thr.map_px}, {"min_remap_agreement", c.thr.remap_frac},
                       {"min_image_agreement", c.thr.image_frac}};
    k["judged"] = c.judged;
    k["agree"] = c.judged ? json(c.agree) : json(nullptr);
    if (!c.judged) k["not_judged"] = c.not_judged_why;
    k["failures"] = c.failures;
    j["check"] = k;
    return j;
}

}  // namespace zc
