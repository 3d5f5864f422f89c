// The measuring side of zcal-bench: synthetic sweeps, the real corner file,
// and single solves for callgrind. Results go out as JSON (one file per run
// and precision); report.cpp turns them into bench/RESULTS.md and the plot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "bench.hpp"
#include "synth.hpp"
#include "zcal.h"

namespace zb {

using nlohmann::json;

// ---- JSON ------------------------------------------------------------------

namespace {

json cam_json(const zc::Camera &c) {
    return json{{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}, {"skew", c.skew}, {"dist", c.dist}};
}
zc::Camera cam_from(const json &j) {
    zc::Camera c;
    c.fx = j.at("fx");
    c.fy = j.at("fy");
    c.cx = j.at("cx");
    c.cy = j.at("cy");
    c.skew = j.at("skew");
    c.dist = j.at("dist").get<std::array<double, 5>>();
    return c;
}
json err_json(const TruthError &e) {
    return json{{"valid", e.valid},           {"worst_param", e.worst_param}, {"focal_rel", e.focal_rel},
                {"pp_px", e.pp_px},           {"map_rms_px", e.map_rms_px},   {"map_max_px", e.map_max_px}};
}
TruthError err_from(const json &j) {
    TruthError e;
    e.valid = j.at("valid");
    e.worst_param = j.at("worst_param");
    e.focal_rel = j.at("focal_rel");
    e.pp_px = j.at("pp_px");
    e.map_rms_px = j.at("map_rms_px");
    e.map_max_px = j.at("map_max_px");
    return e;
}
json timing_json(const Timing &t) {
    return json{{"ran", t.ran},         {"note", t.note},           {"ok", t.ok},
                {"reps", t.reps},       {"threads", t.threads},     {"wall_ms", t.wall_ms},
                {"cpu_ms", t.cpu_ms},   {"min_wall_ms", t.min_wall_ms}, {"max_wall_ms", t.max_wall_ms},
                {"walls", t.walls},     {"rms", t.rms},             {"rms_check", t.rms_check},             {"iterations", t.iterations},
                {"stop", t.stop},       {"workspace", t.workspace}, {"camera", cam_json(t.camera)},
                {"err", err_json(t.err)}};
}
Timing timing_from(const json &j) {
    Timing t;
    t.ran = j.at("ran");
    t.note = j.at("note");
    t.ok = j.at("ok");
    t.reps = j.at("reps");
    t.threads = j.at("threads");
    t.wall_ms = j.at("wall_ms");
    t.cpu_ms = j.at("cpu_ms");
    t.min_wall_ms = j.at("min_wall_ms");
    t.max_wall_ms = j.at("max_wall_ms");
    t.walls = j.at("walls").get<std::vector<double>>();
    t.rms = j.at("rms");
    t.rms_check = j.at("rms_check");
    t.iterations = j.at("iterations");
    t.stop = j.at("stop");
    t.workspace = j.at("workspace");
    t.camera = cam_from(j.at("camera"));
    t.err = err_from(j.at("err"));
    return t;
}

}  // namespace

json to_json(const Record &r) {
    return json{{"label", r.label},       {"model", r.model},       {"views", r.views},
                {"points", r.points},     {"have_truth", r.have_truth}, {"zcal", timing_json(r.zcal)},
                {"cv1", timing_json(r.cv1)}, {"cvd", timing_json(r.cvd)}, {"cvlu", timing_json(r.cvlu)},
                {"workspace_grid", r.workspace_grid}};
}
Record record_from_json(const json &j) {
    Record r;
    r.label = j.at("label");
    r.model = j.at("model");
    r.views = j.at("views");
    r.points = j.at("points");
    r.have_truth = j.at("have_truth");
    r.zcal = timing_from(j.at("zcal"));
    r.cv1 = timing_from(j.at("cv1"));
    r.cvd = timing_from(j.at("cvd"));
    r.cvlu = timing_from(j.at("cvlu"));
    r.workspace_grid = j.at("workspace_grid");
    return r;
}
json to_json(const RunInfo &r) {
    return json{{"precision", r.precision},
                {"opencv_version", r.opencv_version},
                {"default_threads", r.default_threads},
                {"noise", r.noise},
                {"seed", r.seed},
                {"lens", r.lens},
                {"cv_term_count", r.cv_term_count},
                {"load_before", std::vector<double>(r.load_before, r.load_before + 3)},
                {"load_after", std::vector<double>(r.load_after, r.load_after + 3)},
                {"seconds", r.seconds}};
}
RunInfo runinfo_from_json(const json &j) {
    RunInfo r;
    r.precision = j.at("precision");
    r.opencv_version = j.at("opencv_version");
    r.default_threads = j.at("default_threads");
    r.noise = j.at("noise");
    r.seed = j.at("seed");
    r.lens = j.at("lens");
    r.cv_term_count = j.at("cv_term_count");
    auto lb = j.at("load_before").get<std::vector<double>>(), la = j.at("load_after").get<std::vector<double>>();
    for (int i = 0; i < 3; ++i) {
        r.load_before[i] = lb.at(i);
        r.load_after[i] = la.at(i);
    }
    r.seconds = j.at("seconds");
    return r;
}

// ---- accuracy against the truth ------------------------------------------

namespace {

// Normalised coordinates (x, y) of the ray through pixel (u, v) under camera c:
// Newton on project(c, identity pose, (x, y) at depth 1) = (u, v), with a
// finite-difference Jacobian (double, independent of zcal).
bool ray_through(const zc::Camera &c, double u, double v, double *x, double *y) {
    const std::array<double, 3> r0{0, 0, 0}, t0{0, 0, 1};
    double yy = (v - c.cy) / c.fy, xx = (u - c.cx - c.skew * yy) / c.fx;
    for (int it = 0; it < 50; ++it) {
        double pu, pv, au, av, bu, bv;
        const double h = 1e-7;
        if (!zc::project(c, r0, t0, xx, yy, &pu, &pv) || !zc::project(c, r0, t0, xx + h, yy, &au, &av) ||
            !zc::project(c, r0, t0, xx, yy + h, &bu, &bv))
            return false;
        double J00 = (au - pu) / h, J10 = (av - pv) / h, J01 = (bu - pu) / h, J11 = (bv - pv) / h;
        double eu = u - pu, ev = v - pv, det = J00 * J11 - J01 * J10;
        if (!(std::fabs(det) > 0)) return false;
        double dx = (J11 * eu - J01 * ev) / det, dy = (J00 * ev - J10 * eu) / det;
        xx += dx;
        yy += dy;
        if (std::hypot(eu, ev) < 1e-11) break;
    }
    *x = xx;
    *y = yy;
    double pu, pv;
    return zc::project(c, r0, t0, xx, yy, &pu, &pv) && std::hypot(pu - u, pv - v) < 1e-8;
}

}  // namespace

TruthError truth_error(const zc::Camera &t, const zc::Camera &e, int width, int height) {
    TruthError out;
    if (!(std::isfinite(e.fx) && std::isfinite(e.fy) && e.fx > 0 && e.fy > 0)) return out;
    // farthest image corner, normalised distorted radius under the truth
    double rmax = 0;
    for (double u : {-0.5, width - 0.5})
        for (double v : {-0.5, height - 0.5}) {
            double y = (v - t.cy) / t.fy, x = (u - t.cx - t.skew * y) / t.fx;
            rmax = std::max(rmax, std::hypot(x, y));
        }
    const double r = rmax, r2 = r * r;
    out.focal_rel = std::max(std::fabs(e.fx - t.fx) / t.fx, std::fabs(e.fy - t.fy) / t.fy);
    out.pp_px = std::max(std::fabs(e.cx - t.cx), std::fabs(e.cy - t.cy));
    double w = std::max({out.focal_rel, std::fabs(e.cx - t.cx) / t.cx, std::fabs(e.cy - t.cy) / t.cy,
                         std::fabs(e.skew - t.skew) / t.fx});
    const double eff[5] = {r2, r2 * r2, r, r, r2 * r2 * r2};
    for (int k = 0; k < 5; ++k) w = std::max(w, std::fabs(e.dist[k] - t.dist[k]) * eff[k]);
    out.worst_param = w;
    // the camera as a map
    const std::array<double, 3> r0{0, 0, 0}, t0{0, 0, 1};
    double s2 = 0, mx = 0;
    int n = 0;
    for (int j = 0; j < 25; ++j)
        for (int i = 0; i < 33; ++i) {
            double u = (width - 1) * i / 32.0, v = (height - 1) * j / 24.0, x, y, pu, pv;
            if (!ray_through(t, u, v, &x, &y)) continue;
            if (!zc::project(e, r0, t0, x, y, &pu, &pv)) return out;
            double d = std::hypot(pu - u, pv - v);
            s2 += d * d;
            mx = std::max(mx, d);
            ++n;
        }
    if (n < 33 * 25 / 2) return out;  // the truth should invert everywhere
    out.map_rms_px = std::sqrt(s2 / n);
    out.map_max_px = mx;
    out.valid = true;
    return out;
}

double independent_rms(const zc::CornerSet &set, const zc::CalibResult &r) {
    if (!r.ok || r.views.size() != r.used_index.size()) return 0;
    double s2 = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < r.views.size(); ++k) {
        const zc::CornerView &v = set.views.at(r.used_index[k]);
        for (const zc::CornerPoint &p : v.points) {
            double u, w;
            if (!zc::project(r.camera, r.views[k].rvec, r.views[k].tvec, p.X, p.Y, &u, &w)) return 0;
            double du = u - p.u, dv = w - p.v;  // the set is already float32-rounded (round_to_float32)
            s2 += du * du + dv * dv;
            ++n;
        }
    }
    return n ? std::sqrt(s2 / n) : 0;
}

// Through a volatile float: g++ 12 at -O2 folds (double)(float)x back to x when
// its SLP vectoriser pairs two such conversions (u and v), so a plain cast is
// not a reliable rounding in C++ here (C++ is compiled with
// -fexcess-precision=fast, the only mode g++ 12 has).
static double to_float32(double x) {
    volatile float f = static_cast<float>(x);
    return f;
}

void round_to_float32(zc::CornerSet *set) {
    for (zc::CornerView &v : set->views)
        for (zc::CornerPoint &p : v.points) {
            p.u = to_float32(p.u);
            p.v = to_float32(p.v);
        }
}

bool load_corner_file(const std::string &path, zc::CornerSet *set, std::string *err) {
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        *err = "cannot open " + path;
        return false;
    }
    std::string buf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    zc::ParseError pe;
    if (!zc::parse_corners(buf.data(), buf.size(), set, &pe)) {
        *err = path + ":" + std::to_string(pe.line) + ": " + pe.message;
        return false;
    }
    return true;
}

}  // namespace zb
