// Random calibration problems for the stress test (see gen.hpp).
#include "gen.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include "synth.hpp"

namespace zs {

namespace {

struct Rng {
    std::mt19937_64 g;
    explicit Rng(std::uint64_t s) : g(s) {}
    double uniform() { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
    int integer(int a, int b) { return a + static_cast<int>(uniform() * (b - a + 1)) % (b - a + 1); }
    double gauss() {
        double u1 = 1.0 - uniform(), u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    }
};

// Rotation by angle a about the unit axis (x, y, z), as a matrix and as a Rodrigues vector.
void axis_angle(double x, double y, double z, double a, double R[9]) {
    double c = std::cos(a), s = std::sin(a), C = 1 - c;
    double M[9] = {c + x * x * C,     x * y * C - z * s, x * z * C + y * s,
                   y * x * C + z * s, c + y * y * C,     y * z * C - x * s,
                   z * x * C - y * s, z * y * C + x * s, c + z * z * C};
    for (int i = 0; i < 9; ++i) R[i] = M[i];
}

void mul3(const double A[9], const double B[9], double C[9]) {
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

std::array<double, 3> rvec_of(const double R[9]) {
    double c = std::clamp((R[0] + R[4] + R[8] - 1) * 0.5, -1.0, 1.0);
    double th = std::acos(c);
    std::array<double, 3> w = {R[7] - R[5], R[2] - R[6], R[3] - R[1]};
    if (th > M_PI - 1e-6) {  // half-turn: axis from the diagonal
        std::array<double, 3> a = {std::sqrt(std::max(0.0, (R[0] + 1) / 2)), std::sqrt(std::max(0.0, (R[4] + 1) / 2)),
                                   std::sqrt(std::max(0.0, (R[8] + 1) / 2))};
        if (R[1] < 0) a[1] = -a[1];
        if (R[2] < 0) a[2] = -a[2];
        return {a[0] * th, a[1] * th, a[2] * th};
    }
    double k = th < 1e-12 ? 0.5 : th / (2 * std::sin(th));
    return {w[0] * k, w[1] * k, w[2] * k};
}

// Undistorted normalised coordinates of pixel (u, v) under the true lens, by
// fixed-point iteration; false when it does not settle (beyond the fold).
bool undistort(const zc::Camera &c, double u, double v, double *x, double *y) {
    const double yd = (v - c.cy) / c.fy, xd = (u - c.cx - c.skew * yd) / c.fx;
    double px = xd, py = yd;
    const auto &d = c.dist;
    for (int it = 0; it < 200; ++it) {
        double r2 = px * px + py * py, L = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
        double tx = 2 * d[2] * px * py + d[3] * (r2 + 2 * px * px);
        double ty = d[2] * (r2 + 2 * py * py) + 2 * d[3] * px * py;
        if (!(L > 0.2)) return false;
        double nx = (xd - tx) / L, ny = (yd - ty) / L;
        if (std::fabs(nx - px) + std::fabs(ny - py) < 1e-12) {
            *x = nx;
            *y = ny;
            return true;
        }
        px = nx;
        py = ny;
    }
    return false;
}

}  // namespace

double fold_radius(const zc::Camera &c) {
    const auto &d = c.dist;
    const double step = 1e-4;
    for (double r = step; r < 10; r += step) {
        double r2 = r * r;
        double df = 1 + r2 * (3 * d[0] + r2 * (5 * d[1] + 7 * d[4] * r2));
        if (!(df > 0)) return r;
    }
    return 1e9;
}

namespace {

// The image, the true camera, the model and the radius the points must stay
// inside, drawn for problem p.
void draw_camera(Rng &rng, const GenOptions &opt, Problem *p) {
    // Image: width 640..4000, one of the usual aspect ratios.
    static const double aspects[] = {4.0 / 3.0, 16.0 / 9.0, 3.0 / 2.0, 5.0 / 4.0};
    const double ar = aspects[rng.integer(0, 3)];
    const int W = static_cast<int>(std::lround(rng.uniform(opt.min_width, opt.max_width)));
    const int H = std::max(480, static_cast<int>(std::lround(W / ar)));
    p->set.width = W;
    p->set.height = H;
    // Camera: the distorted half-width W/2 seen at a normalised radius 0.35..1.1.
    zc::Camera &c = p->truth;
    c.fx = 0.5 * W / rng.uniform(0.35, 1.1);
    c.fy = c.fx * rng.uniform(0.95, 1.05);
    c.cx = 0.5 * (W - 1) + rng.uniform(-opt.max_pp_offset, opt.max_pp_offset) * W;
    c.cy = 0.5 * (H - 1) + rng.uniform(-opt.max_pp_offset, opt.max_pp_offset) * H;
    c.dist = {rng.uniform(-0.6, 0.3), rng.uniform(-0.2, 0.2), rng.uniform(-0.002, 0.002),
              rng.uniform(-0.002, 0.002), 0.0};
    const double m = rng.uniform();
    p->model = m < 0.6 ? zc::Dist::K1K2P1P2K3 : (m < 0.8 ? zc::Dist::K1K2P1P2 : zc::Dist::K1K2);
    p->r_fold = fold_radius(c);
}

// What every view of a problem shares: the board's size, the tilt range,
// the radius the points stay inside and the margin from the image border.
struct Placement {
    double bw, bh, tilt_lo, tilt_hi, r_ok, margin;
};

// The board's corners seen from pose (R, t, rv) as view *v; false as soon as
// one lies behind the camera, beyond r_ok or within the margin of the border.
// *robs gets the largest undistorted normalised radius of a corner.
bool board_view(const Problem &p, const Placement &pl, const double R[9], const std::array<double, 3> &t,
                const std::array<double, 3> &rv, zc::CornerView *v, double *robs) {
    const zc::Camera &c = p.truth;
    const int W = p.set.width, H = p.set.height;
    bool good = true;
    for (int j = 0; j < p.cols * p.rows && good; ++j) {
        const double X = (j % p.cols) * p.square, Y = (j / p.cols) * p.square;
        const double xc = R[0] * X + R[1] * Y + t[0], yc = R[3] * X + R[4] * Y + t[1],
                     zc_ = R[6] * X + R[7] * Y + t[2];
        if (!(zc_ > 0)) {
            good = false;
            break;
        }
        const double r = std::hypot(xc / zc_, yc / zc_);
        *robs = std::max(*robs, r);
        double u, w;
        good = r < pl.r_ok && zc::project(c, rv, t, X, Y, &u, &w) && u >= pl.margin && u <= W - 1 - pl.margin &&
               w >= pl.margin && w <= H - 1 - pl.margin;
        v->points.push_back(zc::CornerPoint{X, Y, u, w});
    }
    return good;
}

// One attempt at placing view k (attempt number `attempt`): a random pose
// aimed at a random pixel; on success the view and its pose are added to *p.
bool place_view(Rng &rng, const GenOptions &opt, const Placement &pl, int k, int attempt, Problem *p) {
    const zc::Camera &c = p->truth;
    const int W = p->set.width, H = p->set.height;
    const double deg = M_PI / 180;
    const double shrink = attempt < 2000 ? 1.0 : 0.5;
    const double tilt = rng.uniform(pl.tilt_lo, pl.tilt_hi) * deg;
    const double phi = rng.uniform(0, 2 * M_PI), psi = rng.uniform(-M_PI, M_PI);
    double Rt[9], Rz[9], R[9];
    axis_angle(std::cos(phi), std::sin(phi), 0, tilt, Rt);
    axis_angle(0, 0, 1, psi, Rz);
    mul3(Rt, Rz, R);
    // Aim the board centre at a random pixel, at a distance that makes
    // the board fill 25..90% of the image diagonal (as seen undistorted).
    double xn, yn;
    if (!undistort(c, rng.uniform(0, W - 1), rng.uniform(0, H - 1), &xn, &yn)) return false;
    if (std::hypot(xn, yn) > pl.r_ok) return false;
    {
        // Seen from the camera the board must not be nearly edge-on: the
        // angle between its normal and the line of sight to its centre stays
        // below max_los_deg (a detector finds nothing beyond, and a 70-degree
        // tilt about the optical axis can add up to edge-on off axis).
        const double c_los = (R[2] * xn + R[5] * yn + R[8]) / std::sqrt(xn * xn + yn * yn + 1);
        if (c_los < std::cos(opt.max_los_deg * deg)) return false;
    }
    const double fill = shrink * rng.uniform(0.25, 0.9);
    const double Z = c.fx * std::hypot(pl.bw, pl.bh) / (fill * std::hypot(W, H));
    const double cb[2] = {0.5 * pl.bw, 0.5 * pl.bh};
    std::array<double, 3> t = {Z * xn - (R[0] * cb[0] + R[1] * cb[1]), Z * yn - (R[3] * cb[0] + R[4] * cb[1]),
                               Z - (R[6] * cb[0] + R[7] * cb[1])};
    std::array<double, 3> rv = rvec_of(R);
    zc::CornerView v;
    char name[32];
    std::snprintf(name, sizeof name, "v%02d", k + 1);
    v.name = name;
    double robs = 0;
    if (!board_view(*p, pl, R, t, rv, &v, &robs)) return false;
    p->r_obs = std::max(p->r_obs, robs);
    p->max_tilt = std::max(p->max_tilt, tilt / deg);
    p->rvec.push_back(rv);
    p->tvec.push_back(t);
    p->set.views.push_back(std::move(v));
    return true;
}

}  // namespace

bool generate(const GenOptions &opt, std::uint64_t seed, std::uint64_t index, Problem *out, std::string *err) {
    Rng rng(seed * 0x9E3779B97F4A7C15ull + index * 0xD1B54A32D192ED03ull + 1);
    Problem p;
    p.seed = index;
    draw_camera(rng, opt, &p);
    Placement pl;
    pl.r_ok = std::min(0.92 * p.r_fold, 3.0);  // points stay well inside the monotonic part
    p.cols = rng.integer(5, 12);
    p.rows = rng.integer(4, 9);
    static const double squares[] = {1.0, 20.0, 25.0, 30.0};
    p.square = squares[rng.integer(0, 3)];
    const int nviews = rng.integer(opt.min_views, opt.max_views);
    // A share opt.shallow_share of the problems is shallow (stress --shallow:
    // all): every board tilted only 3..12 degrees, so the focal length is
    // determined, but weakly (std(fx)/fx 0.1-13% on seed 1).
    const bool shallow = rng.uniform() < opt.shallow_share;
    pl.tilt_lo = shallow ? 3.0 : 5.0;
    pl.tilt_hi = shallow ? 12.0 : opt.max_tilt_deg;
    p.shallow = shallow;
    pl.bw = (p.cols - 1) * p.square;
    pl.bh = (p.rows - 1) * p.square;
    pl.margin = 1.0 + 5 * opt.noise;
    for (int k = 0; k < nviews; ++k) {
        bool placed = false;
        for (int attempt = 0; attempt < 4000 && !placed; ++attempt) placed = place_view(rng, opt, pl, k, attempt, &p);
        if (!placed) {
            *err = "view " + std::to_string(k + 1) + " could not be placed";
            return false;
        }
    }
    for (zc::CornerView &v : p.set.views)
        for (zc::CornerPoint &q : v.points) {
            // Noise, then float32 rounding (what cv::calibrateCamera works on).
            q.u = static_cast<double>(static_cast<float>(q.u + opt.noise * rng.gauss()));
            q.v = static_cast<double>(static_cast<float>(q.v + opt.noise * rng.gauss()));
        }
    *out = std::move(p);
    return true;
}

}  // namespace zs
