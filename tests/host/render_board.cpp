// Synthetic camera images of a ChArUco board and of a chessboard, with their
// truth, for the ChArUco acceptance test (tests/host/charuco.sh).
//
//   render_board charuco PATTERN DIR [SEED]   15 views: DIR/charuco_NN.png, DIR/charuco.truth
//   render_board chess CxR SQUARE DIR [SEED]  4 views:  DIR/chess_NN.png, DIR/chess.truth
//   render_board perturb IN OUT SIGMA SEED    Gaussian noise of SIGMA px on every corner of IN
//   render_board compare TRUTH DETECTED [--flip]  detected corners against the truth
//   render_board mask IN OUT X0 Y0 X1 Y1      keep only that rectangle of IN, the rest white
//   render_board range IN X0 Y0 X1 Y1         least and largest grey level in that rectangle
//   render_board scale IN OUT FACTOR          IN resized by FACTOR (area averaging)
//
// The camera (below) is pinhole + Brown-Conrady k1 k2 p1 p2 k3 on 1280x960.
// Each output pixel is the mean of 4x4 sub-pixel samples; each sample is
// undistorted to a ray (Newton's method on the forward model, to 1e-13),
// intersected with the board plane, and looks up the board texture drawn by
// OpenCV at 400 pixels per square (bilinear). Then a Gaussian blur (sigma 0.7
// px) and additive Gaussian noise (sigma 2 grey levels, seeded). The truth is
// the forward model's projection of every inner corner inside the image
// (-0.5 <= u <= W-0.5, -0.5 <= v <= H-0.5), written as a corner file whose
// comments carry the camera and, per view, how many corners lie inside.
//
// Corner ids: the renderer places corner k where OpenCV's board layout says
// (CharucoBoard::chessboardCorners, square (1,1) to (COLS-1, ROWS-1)), not by
// the tool's own formula, so that a mislabelled corner shows as a pixel error.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "charuco.hpp"
#include "corners.hpp"

namespace {

constexpr int kW = 1280, kH = 960, kSub = 4, kTexPx = 400;
constexpr double kBlurSigma = 0.7, kNoiseSigma = 2.0;
constexpr double kBlack = 25, kWhite = 215, kBackground = 120;

struct Cam {
    double fx = 800, fy = 800, cx = 645, cy = 478;
    double k1 = -0.25, k2 = 0.08, p1 = 0.0012, p2 = -0.0008, k3 = -0.01;
};
const Cam kCam;

// Random numbers that are the same on every platform: splitmix64, Box-Muller.
struct Rng {
    std::uint64_t s;
    explicit Rng(std::uint64_t seed) : s(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform() { return (static_cast<double>(next() >> 11) + 0.5) / 9007199254740992.0; }
    double gauss() { return std::sqrt(-2.0 * std::log(uniform())) * std::cos(6.283185307179586 * uniform()); }
};

void distort(const Cam &c, double x, double y, double *xd, double *yd) {
    const double r2 = x * x + y * y, rad = 1 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
    *xd = x * rad + 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x);
    *yd = y * rad + c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y;
}

// The undistorted normalised point whose distortion is (xd, yd): Newton's
// method with a numerical Jacobian. False when it does not converge.
bool undistort(const Cam &c, double xd, double yd, double *x, double *y) {
    double a = xd, b = yd;
    for (int it = 0; it < 50; ++it) {
        double fx, fy, ax, ay, bx, by;
        distort(c, a, b, &fx, &fy);
        const double ex = fx - xd, ey = fy - yd;
        if (ex * ex + ey * ey < 1e-26) {
            *x = a;
            *y = b;
            return true;
        }
        const double h = 1e-7;
        distort(c, a + h, b, &ax, &ay);
        distort(c, a, b + h, &bx, &by);
        const double j11 = (ax - fx) / h, j21 = (ay - fy) / h, j12 = (bx - fx) / h, j22 = (by - fy) / h;
        const double det = j11 * j22 - j12 * j21;
        if (!(std::fabs(det) > 1e-12)) return false;
        a -= (j22 * ex - j12 * ey) / det;
        b -= (-j21 * ex + j11 * ey) / det;
    }
    return false;
}

// The rays of every sub-pixel sample, computed once: x, y (z = 1) per sample.
struct RayMap {
    std::vector<float> x, y;
};

bool make_rays(const Cam &c, RayMap *m) {
    const int sw = kW * kSub, sh = kH * kSub;
    m->x.assign(static_cast<std::size_t>(sw) * sh, 0.f);
    m->y.assign(m->x.size(), 0.f);
    std::vector<int> bad_rows(sh, 0);
    cv::parallel_for_(cv::Range(0, sh), [&](const cv::Range &r) {
        for (int j = r.start; j < r.end; ++j) {
            const double v = (j + 0.5) / kSub - 0.5;
            for (int i = 0; i < sw; ++i) {
                const double u = (i + 0.5) / kSub - 0.5;
                double x = 0, y = 0;
                if (!undistort(c, (u - c.cx) / c.fx, (v - c.cy) / c.fy, &x, &y)) bad_rows[j] = 1;
                m->x[static_cast<std::size_t>(j) * sw + i] = static_cast<float>(x);
                m->y[static_cast<std::size_t>(j) * sw + i] = static_cast<float>(y);
            }
        }
    });
    return std::count(bad_rows.begin(), bad_rows.end(), 1) == 0;
}

// A view: rotation Rz(g) Ry(b) Rx(a) in degrees, the board centre on the
// pinhole ray of pixel (uc, vc) at depth d board widths.
struct Pose {
    double a, b, g, uc, vc, d;
};

const Pose kCharucoPoses[] = {
    {0, 0, 0, 645, 478, 1.0},        {30, 0, 5, 645, 470, 1.05},      {-30, 0, -5, 640, 490, 1.05},
    {0, 35, 0, 650, 478, 1.05},      {0, -35, 10, 630, 470, 1.05},    {25, 25, 20, 600, 450, 1.15},
    {-25, -25, -15, 690, 500, 1.15}, {20, -30, 30, 560, 520, 1.25},   {-20, 30, -30, 720, 430, 1.25},
    {40, 10, 0, 645, 478, 1.2},      {10, 20, 5, 1130, 500, 0.8},     {-15, 10, 0, 640, 80, 0.75},
    {15, -20, -10, 120, 880, 0.8},   {5, -30, 15, 60, 440, 0.8},      {10, 10, 0, 645, 478, 0.42},
};
const Pose kChessPoses[] = {
    {0, 0, 0, 645, 478, 1.15}, {30, 10, 10, 640, 470, 1.25}, {-20, -30, -10, 650, 490, 1.25},
    {10, 35, 20, 645, 478, 1.3},
};

struct Board {
    int squares_x = 0, squares_y = 0;
    double square = 1;               // board units
    cv::Mat texture;                 // (squares + 2) * kTexPx a side: one square of white around the board
    std::vector<cv::Point2d> corners;  // inner corner k, in squares from the top-left outer corner
    std::string prefix;              // file names: prefix_NN.png, prefix.truth
    std::string what;                // the truth file's comment
};

// Rotation and translation of a pose; the board frame's origin is inner corner 0.
void pose_rt(const Board &bd, const Pose &p, double R[9], double t[3]) {
    const double d2r = 3.141592653589793 / 180, a = p.a * d2r, b = p.b * d2r, g = p.g * d2r;
    const double Rx[9] = {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)};
    const double Ry[9] = {std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b)};
    const double Rz[9] = {std::cos(g), -std::sin(g), 0, std::sin(g), std::cos(g), 0, 0, 0, 1};
    double T[9];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            T[3 * i + j] = 0;
            for (int k = 0; k < 3; ++k) T[3 * i + j] += Ry[3 * i + k] * Rx[3 * k + j];
        }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            R[3 * i + j] = 0;
            for (int k = 0; k < 3; ++k) R[3 * i + j] += Rz[3 * i + k] * T[3 * k + j];
        }
    const double width = bd.squares_x * bd.square, z = p.d * width;
    const double centre[3] = {(p.uc - kCam.cx) / kCam.fx * z, (p.vc - kCam.cy) / kCam.fy * z, z};
    // The board's centre, in the board frame (origin at inner corner 0, one square in from the outer corner).
    const double bx = (bd.squares_x / 2.0 - 1) * bd.square, by = (bd.squares_y / 2.0 - 1) * bd.square;
    for (int i = 0; i < 3; ++i) t[i] = centre[i] - (R[3 * i] * bx + R[3 * i + 1] * by);
}

// Bilinear texture value at texture position (tx, ty), in texels from the top-left edge.
double texel(const cv::Mat &tex, double tx, double ty) {
    const double fx = tx - 0.5, fy = ty - 0.5;
    const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
    if (x0 < 0 || y0 < 0 || x0 + 1 >= tex.cols || y0 + 1 >= tex.rows) return -1;
    const double ax = fx - x0, ay = fy - y0;
    const unsigned char *r0 = tex.ptr<unsigned char>(y0), *r1 = tex.ptr<unsigned char>(y0 + 1);
    return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
}

// One view, before blur and noise: the mean of the kSub x kSub samples of each pixel.
cv::Mat render(const Board &bd, const Pose &p, const RayMap &rays) {
    double R[9], t[3];
    pose_rt(bd, p, R, t);
    // Ray (x, y, 1) = s (X r1 + Y r2 + t): (X, Y, 1) ~ H^-1 (x, y, 1), H = [r1 r2 t].
    cv::Matx33d H(R[0], R[1], t[0], R[3], R[4], t[1], R[6], R[7], t[2]);
    const cv::Matx33d Hi = H.inv();
    const double scale = kTexPx / bd.square, off = 2.0 * kTexPx;  // board frame -> texels
    cv::Mat img(kH, kW, CV_32F);
    const int sw = kW * kSub;
    cv::parallel_for_(cv::Range(0, kH), [&](const cv::Range &r) {
        for (int v = r.start; v < r.end; ++v)
            for (int u = 0; u < kW; ++u) {
                double sum = 0;
                for (int j = 0; j < kSub; ++j)
                    for (int i = 0; i < kSub; ++i) {
                        const std::size_t k = static_cast<std::size_t>(v * kSub + j) * sw + (u * kSub + i);
                        const double x = rays.x[k], y = rays.y[k];
                        const double w = Hi(2, 0) * x + Hi(2, 1) * y + Hi(2, 2);
                        double g = -1;
                        if (w > 0) {  // the plane is in front of the camera along this ray
                            const double X = (Hi(0, 0) * x + Hi(0, 1) * y + Hi(0, 2)) / w;
                            const double Y = (Hi(1, 0) * x + Hi(1, 1) * y + Hi(1, 2)) / w;
                            g = texel(bd.texture, X * scale + off, Y * scale + off);
                        }
                        sum += g < 0 ? kBackground : kBlack + (kWhite - kBlack) * g / 255.0;
                    }
                img.at<float>(v, u) = static_cast<float>(sum / (kSub * kSub));
            }
    });
    return img;
}

// Blur, noise, 8 bits.
cv::Mat finish(const cv::Mat &img, Rng *rng) {
    cv::Mat b;
    cv::GaussianBlur(img, b, cv::Size(0, 0), kBlurSigma);
    cv::Mat out(kH, kW, CV_8U);
    for (int v = 0; v < kH; ++v)
        for (int u = 0; u < kW; ++u) {
            const double g = b.at<float>(v, u) + kNoiseSigma * rng->gauss();
            out.at<unsigned char>(v, u) = static_cast<unsigned char>(std::lround(std::min(255.0, std::max(0.0, g))));
        }
    return out;
}

// 15 significant digits, as the tool writes board coordinates.
double round15(double d) {
    char b[32];
    std::snprintf(b, sizeof b, "%.15g", d);
    return std::strtod(b, nullptr);
}

// The truth of one view: every inner corner inside the image, by the forward model.
zc::CornerView truth_view(const Board &bd, const Pose &p, const std::string &name) {
    double R[9], t[3];
    pose_rt(bd, p, R, t);
    zc::CornerView v;
    v.name = name;
    for (const cv::Point2d &c : bd.corners) {
        const double X = round15((c.x - 1) * bd.square), Y = round15((c.y - 1) * bd.square);
        const double P[3] = {R[0] * X + R[1] * Y + t[0], R[3] * X + R[4] * Y + t[1], R[6] * X + R[7] * Y + t[2]};
        double xd, yd;
        distort(kCam, P[0] / P[2], P[1] / P[2], &xd, &yd);
        const double u = kCam.fx * xd + kCam.cx, vv = kCam.fy * yd + kCam.cy;
        if (P[2] > 0 && u >= -0.5 && u <= kW - 0.5 && vv >= -0.5 && vv <= kH - 0.5)
            v.points.push_back(zc::CornerPoint{X, Y, u, vv});
    }
    return v;
}

int render_all(const Board &bd, const Pose *poses, int n, const std::string &dir, std::uint64_t seed) {
    RayMap rays;
    if (!make_rays(kCam, &rays)) {
        std::cerr << "render_board: the distortion cannot be inverted everywhere in the image\n";
        return 1;
    }
    Rng rng(seed);
    zc::CornerSet truth;
    truth.width = kW;
    truth.height = kH;
    std::vector<std::string> comments = {bd.what, "render_board: 1280x960, 4x4 samples per pixel, blur sigma 0.7 px, "
                                                  "noise sigma 2 grey levels, seed " + std::to_string(seed)};
    char b[256];
    std::snprintf(b, sizeof b,
                  "truth fx fy cx cy k1 k2 p1 p2 k3: %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g",
                  kCam.fx, kCam.fy, kCam.cx, kCam.cy, kCam.k1, kCam.k2, kCam.p1, kCam.p2, kCam.k3);
    comments.push_back(b);
    for (int k = 0; k < n; ++k) {
        std::snprintf(b, sizeof b, "%s_%02d.png", bd.prefix.c_str(), k + 1);
        const std::string name = b, path = dir + "/" + name;
        if (!cv::imwrite(path, finish(render(bd, poses[k], rays), &rng))) {
            std::cerr << "render_board: cannot write " << path << "\n";
            return 1;
        }
        zc::CornerView v = truth_view(bd, poses[k], name);
        const bool cut = v.points.size() < bd.corners.size();
        comments.push_back("view " + name + ": " + std::to_string(v.points.size()) + " of " +
                           std::to_string(bd.corners.size()) + " corners inside the image" +
                           (cut ? ", cut by the frame" : ", whole"));
        std::cout << comments.back() << "\n";
        if (!v.points.empty()) truth.views.push_back(std::move(v));
    }
    std::ofstream os(dir + "/" + bd.prefix + ".truth");
    zc::write_corners(os, truth, comments, -1);
    os.close();
    if (!os) {
        std::cerr << "render_board: cannot write " << dir << "/" << bd.prefix << ".truth\n";
        return 1;
    }
    return 0;
}

int cmd_charuco(const std::string &pattern, const std::string &dir, std::uint64_t seed) {
    zc::CharucoSpec spec;
    std::string err;
    if (!zc::parse_charuco(pattern, &spec, &err)) {
        std::cerr << "render_board: " << err << "\n";
        return 2;
    }
    Board bd;
    bd.squares_x = spec.squares_x;
    bd.squares_y = spec.squares_y;
    bd.square = spec.square;
    cv::Mat board = zc::charuco_image(spec, kTexPx);
    bd.texture = cv::Mat((spec.squares_y + 2) * kTexPx, (spec.squares_x + 2) * kTexPx, CV_8U, cv::Scalar(255));
    board.copyTo(bd.texture(cv::Rect(kTexPx, kTexPx, board.cols, board.rows)));
    // OpenCV's layout (unit square): corner k at chessboardCorners[k] squares from the outer corner.
    cv::Ptr<cv::aruco::CharucoBoard> layout = cv::aruco::CharucoBoard::create(
        spec.squares_x, spec.squares_y, 1.0f, static_cast<float>(spec.marker / spec.square),
        cv::aruco::getPredefinedDictionary(spec.dict_id));
    for (const cv::Point3f &c : layout->chessboardCorners) bd.corners.emplace_back(c.x, c.y);
    bd.prefix = "charuco";
    bd.what = "render_board charuco: " + zc::charuco_name(spec);
    return render_all(bd, kCharucoPoses, static_cast<int>(std::size(kCharucoPoses)), dir, seed);
}

int cmd_chess(const std::string &size, double square, const std::string &dir, std::uint64_t seed) {
    int cols = 0, rows = 0;
    if (std::sscanf(size.c_str(), "%dx%d", &cols, &rows) != 2 || cols < 2 || rows < 2 || !(square > 0)) {
        std::cerr << "render_board: chess CxR SQUARE DIR [SEED], e.g. chess 9x6 0.025 out\n";
        return 2;
    }
    Board bd;
    bd.squares_x = cols + 1;
    bd.squares_y = rows + 1;
    bd.square = square;
    bd.texture = cv::Mat((rows + 3) * kTexPx, (cols + 3) * kTexPx, CV_8U, cv::Scalar(255));
    for (int y = 0; y <= rows; ++y)
        for (int x = 0; x <= cols; ++x)
            if ((x + y) % 2 == 0) bd.texture(cv::Rect((x + 1) * kTexPx, (y + 1) * kTexPx, kTexPx, kTexPx)).setTo(0);
    for (int y = 1; y <= rows; ++y)
        for (int x = 1; x <= cols; ++x) bd.corners.emplace_back(x, y);
    bd.prefix = "chess";
    bd.what = "render_board chess: " + size + " inner corners, square " + zc::format_shortest(square);
    return render_all(bd, kChessPoses, static_cast<int>(std::size(kChessPoses)), dir, seed);
}

bool load(const std::string &path, zc::CornerSet *set, std::string *text) {
    std::ifstream is(path, std::ios::binary);
    std::stringstream ss;
    ss << is.rdbuf();
    *text = ss.str();
    zc::ParseError pe;
    if (is && zc::parse_corners(text->data(), text->size(), set, &pe)) return true;
    std::cerr << "render_board: " << path << ":" << pe.line << ": " << (is ? pe.message : "cannot read") << "\n";
    return false;
}

int cmd_perturb(const std::string &in, const std::string &out, double sigma, std::uint64_t seed) {
    zc::CornerSet set;
    std::string text;
    if (!load(in, &set, &text)) return 2;
    Rng rng(seed);
    for (zc::CornerView &v : set.views)
        for (zc::CornerPoint &p : v.points) {
            p.u = std::min(set.width - 0.5, std::max(-0.5, p.u + sigma * rng.gauss()));
            p.v = std::min(set.height - 0.5, std::max(-0.5, p.v + sigma * rng.gauss()));
        }
    std::ofstream os(out);
    zc::write_corners(os, set,
                      {"render_board perturb: " + in + " + Gaussian noise sigma " + zc::format_shortest(sigma) +
                       " px on u and v, seed " + std::to_string(seed)});
    os.close();
    if (!os) {
        std::cerr << "render_board: cannot write " << out << "\n";
        return 1;
    }
    return 0;
}

struct ViewInfo {
    int inside = 0, total = 0;
    bool cut = false;
};

// The "view NAME: N of M corners inside the image, ..." comments of a truth file.
std::map<std::string, ViewInfo> view_infos(const std::string &text) {
    std::map<std::string, ViewInfo> m;
    std::istringstream is(text);
    std::string line;
    while (std::getline(is, line)) {
        char name[300];
        ViewInfo vi;
        if (std::sscanf(line.c_str(), "# view %299[^:]: %d of %d", name, &vi.inside, &vi.total) != 3) continue;
        vi.cut = line.find("cut by the frame") != std::string::npos;
        m[name] = vi;
    }
    return m;
}

struct Match {
    int matched = 0, unmatched = 0, far = 0;  // far: more than 2 px from the truth
    double sum2 = 0, max = 0;
};

// Detected points of one view against its truth; flip: the chessboard's labels turned by 180 degrees.
Match match_view(const zc::CornerView &det, const zc::CornerView &tru, bool flip) {
    double xmax = 0, ymax = 0;
    for (const zc::CornerPoint &t : tru.points) {
        xmax = std::max(xmax, t.X);
        ymax = std::max(ymax, t.Y);
    }
    Match m;
    for (const zc::CornerPoint &p : det.points) {
        const double X = flip ? xmax - p.X : p.X, Y = flip ? ymax - p.Y : p.Y;
        const zc::CornerPoint *hit = nullptr;
        for (const zc::CornerPoint &t : tru.points)
            if (std::fabs(t.X - X) <= 1e-9 * (1 + std::fabs(X)) && std::fabs(t.Y - Y) <= 1e-9 * (1 + std::fabs(Y)))
                hit = &t;
        if (hit == nullptr) {
            ++m.unmatched;
            continue;
        }
        const double e = std::hypot(p.u - hit->u, p.v - hit->v);
        ++m.matched;
        m.sum2 += e * e;
        m.max = std::max(m.max, e);
        if (e > 2) ++m.far;
    }
    return m;
}

int cmd_compare(const std::string &truth_path, const std::string &det_path, bool allow_flip) {
    zc::CornerSet truth, det;
    std::string ttext, dtext;
    if (!load(truth_path, &truth, &ttext) || !load(det_path, &det, &dtext)) return 2;
    std::map<std::string, ViewInfo> info = view_infos(ttext);
    std::map<std::string, const zc::CornerView *> tv;
    for (const zc::CornerView &v : truth.views) tv[v.name] = &v;
    Match all;
    int views = 0, cut_truth = 0, cut_kept = 0, cut_fewer = 0, unknown = 0, truth_points = 0;
    for (const auto &kv : info) cut_truth += kv.second.cut;
    for (const zc::CornerView &v : truth.views) truth_points += static_cast<int>(v.points.size());
    for (const zc::CornerView &d : det.views) {
        auto it = tv.find(d.name);
        if (it == tv.end()) {
            std::printf("view %s: not in the truth\n", d.name.c_str());
            ++unknown;
            continue;
        }
        Match m = match_view(d, *it->second, false);
        if (allow_flip) {
            Match f = match_view(d, *it->second, true);
            if (f.matched > m.matched || (f.matched == m.matched && f.sum2 < m.sum2)) m = f;
        }
        const ViewInfo &vi = info[d.name];
        ++views;
        if (vi.cut) {
            ++cut_kept;
            if (static_cast<int>(d.points.size()) < vi.total) ++cut_fewer;
        }
        std::printf("view %s: %zu corners detected, %zu in the image, %d on the board%s; RMS %.4f px, max %.4f px\n",
                    d.name.c_str(), d.points.size(), it->second->points.size(), vi.total, vi.cut ? " (cut)" : "",
                    m.matched ? std::sqrt(m.sum2 / m.matched) : 0.0, m.max);
        all.matched += m.matched;
        all.unmatched += m.unmatched;
        all.far += m.far;
        all.sum2 += m.sum2;
        all.max = std::max(all.max, m.max);
    }
    std::printf("views=%d views_truth=%zu unknown_views=%d cut_truth=%d cut_kept=%d cut_fewer=%d corners=%d "
                "corners_truth=%d unmatched=%d far=%d rms_px=%.4f max_px=%.4f\n",
                views, truth.views.size(), unknown, cut_truth, cut_kept, cut_fewer, all.matched, truth_points,
                all.unmatched, all.far, all.matched ? std::sqrt(all.sum2 / all.matched) : 0.0, all.max);
    return 0;
}

// Only the rectangle [x0, x1) x [y0, y1) of the image kept, the rest white (paper).
int cmd_mask(const std::string &in, const std::string &out, int x0, int y0, int x1, int y1) {
    cv::Mat img = cv::imread(in, cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
        std::cerr << "render_board: cannot read " << in << "\n";
        return 2;
    }
    cv::Mat page(img.size(), CV_8U, cv::Scalar(255));
    const cv::Rect keep = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, img.cols, img.rows);
    img(keep).copyTo(page(keep));
    if (!cv::imwrite(out, page)) {
        std::cerr << "render_board: cannot write " << out << "\n";
        return 1;
    }
    return 0;
}

// The least and largest grey level in the rectangle [x0, x1) x [y0, y1).
int cmd_range(const std::string &in, int x0, int y0, int x1, int y1) {
    cv::Mat img = cv::imread(in, cv::IMREAD_GRAYSCALE);
    const cv::Rect r(x0, y0, x1 - x0, y1 - y0);
    if (img.empty() || r.empty() || (r & cv::Rect(0, 0, img.cols, img.rows)) != r) {
        std::cerr << "render_board: cannot read " << in << " or the rectangle is not inside it\n";
        return 2;
    }
    double lo = 0, hi = 0;
    cv::minMaxLoc(img(r), &lo, &hi);
    std::printf("%.0f %.0f\n", lo, hi);
    return 0;
}

// IN resized by FACTOR (area averaging): small squares from a real image.
int cmd_scale(const std::string &in, const std::string &out, double factor) {
    cv::Mat img = cv::imread(in, cv::IMREAD_COLOR), small;
    if (img.empty() || !(factor > 0 && factor <= 1)) {
        std::cerr << "render_board: cannot read " << in << " or the factor is not in (0, 1]\n";
        return 2;
    }
    cv::resize(img, small, cv::Size(), factor, factor, cv::INTER_AREA);
    if (!cv::imwrite(out, small)) {
        std::cerr << "render_board: cannot write " << out << "\n";
        return 1;
    }
    return 0;
}

int usage() {
    std::cerr << "usage: render_board charuco PATTERN DIR [SEED]\n"
                 "       render_board chess CxR SQUARE DIR [SEED]\n"
                 "       render_board perturb IN OUT SIGMA SEED\n"
                 "       render_board compare TRUTH DETECTED [--flip]\n"
                 "       render_board mask IN OUT X0 Y0 X1 Y1\n"
                 "       render_board range IN X0 Y0 X1 Y1\n"
                 "       render_board scale IN OUT FACTOR\n";
    return 2;
}

std::uint64_t seed_arg(int argc, char **argv, int i) { return i < argc ? std::strtoull(argv[i], nullptr, 10) : 1; }

}  // namespace

int main(int argc, char **argv) {
    const std::string mode = argc > 1 ? argv[1] : "";
    try {
        if (mode == "charuco" && (argc == 4 || argc == 5))
            return cmd_charuco(argv[2], argv[3], seed_arg(argc, argv, 4));
        if (mode == "chess" && (argc == 5 || argc == 6))
            return cmd_chess(argv[2], std::strtod(argv[3], nullptr), argv[4], seed_arg(argc, argv, 5));
        if (mode == "perturb" && argc == 6)
            return cmd_perturb(argv[2], argv[3], std::strtod(argv[4], nullptr), seed_arg(argc, argv, 5));
        if (mode == "compare" && (argc == 4 || (argc == 5 && std::string(argv[4]) == "--flip")))
            return cmd_compare(argv[2], argv[3], argc == 5);
        if (mode == "range" && argc == 7)
            return cmd_range(argv[2], std::atoi(argv[3]), std::atoi(argv[4]), std::atoi(argv[5]), std::atoi(argv[6]));
        if (mode == "scale" && argc == 5) return cmd_scale(argv[2], argv[3], std::strtod(argv[4], nullptr));
        if (mode == "mask" && argc == 8)
            return cmd_mask(argv[2], argv[3], std::atoi(argv[4]), std::atoi(argv[5]), std::atoi(argv[6]),
                            std::atoi(argv[7]));
    } catch (const std::exception &e) {
        std::cerr << "render_board: " << e.what() << "\n";
        return 1;
    }
    return usage();
}
