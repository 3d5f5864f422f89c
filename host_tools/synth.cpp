// Synthetic views: random but reproducible board poses (a seed gives the same
// file on every machine: our own uniform and Gaussian draws on mt19937_64,
// whose output sequence the C++ standard fixes).
#include "synth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace zc {

namespace {

struct Rng {
    std::mt19937_64 g;
    explicit Rng(std::uint64_t seed) : g(seed) {}
    double uniform() { return static_cast<double>(g() >> 11) * 0x1.0p-53; }  // [0, 1)
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
    double gauss() {  // Box-Muller
        double u1 = 1.0 - uniform(), u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    }
};

void rot_x(double a, double R[9]) {
    double c = std::cos(a), s = std::sin(a);
    double M[9] = {1, 0, 0, 0, c, -s, 0, s, c};
    for (int i = 0; i < 9; ++i) R[i] = M[i];
}
void rot_y(double a, double R[9]) {
    double c = std::cos(a), s = std::sin(a);
    double M[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    for (int i = 0; i < 9; ++i) R[i] = M[i];
}
void rot_z(double a, double R[9]) {
    double c = std::cos(a), s = std::sin(a);
    double M[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    for (int i = 0; i < 9; ++i) R[i] = M[i];
}
void mul(const double A[9], const double B[9], double C[9]) {
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

// Rotation matrix -> Rodrigues vector (angles well below pi here).
std::array<double, 3> to_rvec(const double R[9]) {
    double c = (R[0] + R[4] + R[8] - 1) * 0.5;
    c = c > 1 ? 1 : (c < -1 ? -1 : c);
    double th = std::acos(c);
    std::array<double, 3> w = {R[7] - R[5], R[2] - R[6], R[3] - R[1]};
    double s = std::sin(th);
    double k = th < 1e-12 ? 0.5 : th / (2 * s);
    return {w[0] * k, w[1] * k, w[2] * k};
}

void to_matrix(const std::array<double, 3> &r, double R[9]) {
    double th = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    if (th < 1e-15) {
        double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        for (int i = 0; i < 9; ++i) R[i] = I[i];
        return;
    }
    double x = r[0] / th, y = r[1] / th, z = r[2] / th, c = std::cos(th), s = std::sin(th), C = 1 - c;
    double M[9] = {c + x * x * C,     x * y * C - z * s, x * z * C + y * s,
                   y * x * C + z * s, c + y * y * C,     y * z * C - x * s,
                   z * x * C - y * s, z * y * C + x * s, c + z * z * C};
    for (int i = 0; i < 9; ++i) R[i] = M[i];
}

}  // namespace

const char *lens_preset_names() { return "opencv, pinhole, wide, tele"; }

bool lens_preset(const std::string &name, int width, int height, Camera *cam) {
    Camera c;
    double sx = width / 640.0;
    c.cx = 0.5 * (width - 1) + 10 * sx;
    c.cy = 0.5 * (height - 1) - 6 * sx;
    if (name == "opencv") {
        c.fx = 535 * sx;
        c.fy = 537 * sx;
        c.dist = {-0.28, 0.09, 0.001, -0.0005, 0.0};
    } else if (name == "pinhole") {
        c.fx = 600 * sx;
        c.fy = 600 * sx;
    } else if (name == "wide") {
        c.fx = 330 * sx;
        c.fy = 331 * sx;
        c.dist = {-0.22, 0.05, 0.0008, 0.0006, -0.002};
    } else if (name == "tele") {
        c.fx = 1800 * sx;
        c.fy = 1801 * sx;
        c.dist = {0.05, -0.2, 0.0002, -0.0001, 0.0};
    } else {
        return false;
    }
    *cam = c;
    return true;
}

bool project(const Camera &c, const std::array<double, 3> &rvec, const std::array<double, 3> &tvec,
             double X, double Y, double *u, double *v) {
    double R[9];
    to_matrix(rvec, R);
    double xc = R[0] * X + R[1] * Y + tvec[0];
    double yc = R[3] * X + R[4] * Y + tvec[1];
    double zc = R[6] * X + R[7] * Y + tvec[2];
    if (!(zc > 0)) return false;
    double x = xc / zc, y = yc / zc, r2 = x * x + y * y;
    const auto &d = c.dist;  // k1 k2 p1 p2 k3
    double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
    double xd = x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
    double yd = y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
    *u = c.fx * xd + c.skew * yd + c.cx;
    *v = c.fy * yd + c.cy;
    return std::isfinite(*u) && std::isfinite(*v);
}

// Whether the radial part r (1 + k1 r^2 + k2 r^4 + k3 r^6) keeps increasing
// until it reaches the distorted radius of every image corner: otherwise the
// lens model folds inside the image and no calibration tool can return it.
bool radial_invertible(const Camera &c, int width, int height) {
    double rd = 0;
    for (double u : {-0.5, width - 0.5})
        for (double v : {-0.5, height - 0.5}) {
            double y = (v - c.cy) / c.fy, x = (u - c.cx - c.skew * y) / c.fx;
            rd = std::max(rd, std::hypot(x, y));
        }
    const auto &d = c.dist;
    for (int k = 1; k <= 4096; ++k) {
        double r = rd * k / 256.0, r2 = r * r;
        double f = r * (1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4])));
        double df = 1 + r2 * (3 * d[0] + r2 * (5 * d[1] + 7 * d[4] * r2));
        if (!(df > 0)) return false;
        if (f >= rd) return true;
    }
    return false;
}

namespace {

// A random board pose: tilted by at least 10 degrees (or max_tilt_deg if less),
// turned by up to 30 degrees, filling 35-75% of the image diagonal, its centre
// within 20% of the image size from the principal point.
SynthView random_pose(Rng &rng, const SynthOptions &opt) {
    const Camera &cam = opt.camera;
    const double deg = M_PI / 180.0;
    const double bw = (opt.cols - 1) * opt.square, bh = (opt.rows - 1) * opt.square;
    const double board_diag = std::hypot(bw, bh), image_diag = std::hypot(opt.width, opt.height);
    // Tilt of at least 10 degrees so that no two views are near-parallel by chance.
    double ax, ay;
    do {
        ax = rng.uniform(-opt.max_tilt_deg, opt.max_tilt_deg);
        ay = rng.uniform(-opt.max_tilt_deg, opt.max_tilt_deg);
    } while (std::hypot(ax, ay) < std::min(10.0, opt.max_tilt_deg));
    double az = rng.uniform(-30, 30);
    double Rx[9], Ry[9], Rz[9], T[9], R[9];
    rot_x(ax * deg, Rx);
    rot_y(ay * deg, Ry);
    rot_z(az * deg, Rz);
    mul(Rx, Ry, T);
    mul(T, Rz, R);
    double fill = rng.uniform(0.35, 0.75);
    double Z = cam.fx * board_diag / (fill * image_diag);
    double tu = cam.cx + rng.uniform(-0.2, 0.2) * opt.width;
    double tv = cam.cy + rng.uniform(-0.2, 0.2) * opt.height;
    double pc[3] = {Z * (tu - cam.cx) / cam.fx, Z * (tv - cam.cy) / cam.fy, Z};
    double cb[3] = {0.5 * bw, 0.5 * bh, 0};
    SynthView sv;
    sv.rvec = to_rvec(R);
    for (int i = 0; i < 3; ++i) sv.tvec[i] = pc[i] - (R[3 * i] * cb[0] + R[3 * i + 1] * cb[1]);
    return sv;
}

// The board's corners seen from pose sv, as view number k (from 0) into *v;
// false as soon as one does not project at least margin pixels inside the image.
bool board_view(const SynthOptions &opt, const SynthView &sv, int k, double margin, CornerView *v) {
    char name[32];
    std::snprintf(name, sizeof name, "view%02d", k + 1);
    v->name = name;
    bool inside = true;
    for (int p = 0; p < opt.cols * opt.rows && inside; ++p) {
        double X = (p % opt.cols) * opt.square, Y = (p / opt.cols) * opt.square, u, w;
        inside = project(opt.camera, sv.rvec, sv.tvec, X, Y, &u, &w) && u >= margin &&
                 u <= opt.width - 1 - margin && w >= margin && w <= opt.height - 1 - margin;
        v->points.push_back(CornerPoint{X, Y, u, w});
    }
    return inside;
}

// Gaussian noise of sigma opt.noise on every pixel coordinate.
void add_noise(Rng &rng, const SynthOptions &opt, CornerSet *out) {
    for (CornerView &v : out->views)
        for (CornerPoint &p : v.points) {
            p.u += opt.noise * rng.gauss();
            p.v += opt.noise * rng.gauss();
        }
}

// opt.outliers random points moved by 15..30 px in a random direction.
void add_outliers(Rng &rng, const SynthOptions &opt, CornerSet *out) {
    for (int i = 0; i < opt.outliers; ++i) {
        CornerView &v = out->views[static_cast<std::size_t>(rng.uniform() * out->views.size()) % out->views.size()];
        CornerPoint &p = v.points[static_cast<std::size_t>(rng.uniform() * v.points.size()) % v.points.size()];
        double a = rng.uniform(0, 2 * M_PI), r = rng.uniform(15, 30);
        double u = p.u + r * std::cos(a), w = p.v + r * std::sin(a);
        // Keep the file valid: an outlier that would leave the image goes the other way.
        if (u < 0 || u > opt.width - 1) u = p.u - r * std::cos(a);
        if (w < 0 || w > opt.height - 1) w = p.v - r * std::sin(a);
        p.u = u;
        p.v = w;
    }
}

}  // namespace

bool synthesize(const SynthOptions &opt, CornerSet *set, std::vector<SynthView> *poses, std::string *err) {
    if (!radial_invertible(opt.camera, opt.width, opt.height)) {
        *err = "this lens folds inside the image (r (1 + k1 r^2 + k2 r^4 + k3 r^6) stops increasing before "
               "the image corners): choose milder distortion";
        return false;
    }
    Rng rng(opt.seed);
    CornerSet out;
    out.width = opt.width;
    out.height = opt.height;
    std::vector<SynthView> truth;
    const double margin = 2.0 + 5.0 * opt.noise;
    for (int k = 0; k < opt.views; ++k) {
        bool placed = false;
        for (int attempt = 0; attempt < 2000 && !placed; ++attempt) {
            SynthView sv = random_pose(rng, opt);
            CornerView v;
            if (!board_view(opt, sv, k, margin, &v)) continue;
            placed = true;
            truth.push_back(sv);
            out.views.push_back(std::move(v));
        }
        if (!placed) {
            *err = "could not place view " + std::to_string(k + 1) + " inside the image (board too large?)";
            return false;
        }
    }
    // Noise after placement, so the poses do not depend on it.
    add_noise(rng, opt, &out);
    add_outliers(rng, opt, &out);
    *set = std::move(out);
    *poses = std::move(truth);
    return true;
}

}  // namespace zc
