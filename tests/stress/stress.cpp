// Stress test: zcal against the reference minimum on random hard problems.
//
//   stress [--count N] [--first I] [--seed S] [--threads T] [--out FILE] [--ref FILE] [--shallow] [--quiet]
//
// For each problem (gen.hpp) the double build runs cv::calibrateCamera twice,
// from its own start and started at the true camera (CALIB_USE_INTRINSIC_GUESS);
// the reference minimum is the lower of the two. zcal is then run through its
// public API from its own start, and judged on whether it reached that
// minimum (RMS within 1e-5 px, or lower). The float build (stress-f32) runs
// only zcal and takes the reference and the double results from --ref.
// One line per problem goes to --out (tab-separated, with a header). The
// judging is done by stress-report on the files, so a run whose solves fail
// still writes them and exits 0; exit 1 when a problem could not be generated
// (the sample would shrink unseen), 2 on a wrong argument.
#include <algorithm>
#include <atomic>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#ifndef ZCAL_STRESS_NO_OPENCV
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#endif

#include "gen.hpp"
#include "zcal.h"

namespace {

struct Row {
    // problem
    std::uint64_t id = 0;
    int width = 0, height = 0, views = 0, points = 0;
    std::string model;
    double fx = 0, k1 = 0, k2 = 0, r_fold = 0, r_obs = 0, max_tilt = 0, pp_off = 0;
    // OpenCV (double build only; read back by the float build)
    double cv_rms = NAN, cv_fx = NAN, cvt_rms = NAN, cvt_fx = NAN, cv_sfx = NAN, ref_rms = NAN, ref_fx = NAN;
    double ref_rel_sfx = NAN;
    // zcal in this build
    std::string status;
    double z_rms = NAN, z_fx = NAN, z_fy = NAN, z_cx = NAN, z_cy = NAN, z_k1 = NAN, z_sfx = NAN;
    double z_ms = NAN;
    int z_iter = -1;
    std::string z_init, z_stop;
    unsigned z_flags = 0;
    double z_valid_r = NAN;
    int z_starts = 0;
    bool shallow = false;
    // float build: the double build's values
    std::string d_status;
    double d_fx = NAN, d_rms = NAN;
};

const char *kHeader =
    "id\twidth\theight\tviews\tpoints\tmodel\tfx\tk1\tk2\tr_fold\tr_obs\tmax_tilt\tpp_off\t"
    "cv_rms\tcv_fx\tcvt_rms\tcvt_fx\tcv_sfx\tref_rms\tref_fx\tref_rel_sfx\t"
    "status\tz_rms\tz_fx\tz_fy\tz_cx\tz_cy\tz_k1\tz_sfx\tz_ms\tz_iter\tz_init\tz_stop\tz_flags\tz_valid_r\t"
    "d_status\td_fx\td_rms\tz_starts\tshallow";

std::string num(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}

void write_row(std::ostream &os, const Row &r) {
    os << r.id << '\t' << r.width << '\t' << r.height << '\t' << r.views << '\t' << r.points << '\t' << r.model
       << '\t' << num(r.fx) << '\t' << num(r.k1) << '\t' << num(r.k2) << '\t' << num(r.r_fold) << '\t'
       << num(r.r_obs) << '\t' << num(r.max_tilt) << '\t' << num(r.pp_off) << '\t' << num(r.cv_rms) << '\t'
       << num(r.cv_fx) << '\t' << num(r.cvt_rms) << '\t' << num(r.cvt_fx) << '\t' << num(r.cv_sfx) << '\t'
       << num(r.ref_rms) << '\t' << num(r.ref_fx) << '\t' << num(r.ref_rel_sfx) << '\t' << r.status << '\t'
       << num(r.z_rms) << '\t' << num(r.z_fx) << '\t' << num(r.z_fy) << '\t' << num(r.z_cx) << '\t'
       << num(r.z_cy) << '\t' << num(r.z_k1) << '\t' << num(r.z_sfx) << '\t' << num(r.z_ms) << '\t' << r.z_iter
       << '\t' << r.z_init << '\t' << r.z_stop << '\t' << r.z_flags << '\t' << num(r.z_valid_r) << '\t'
       << (r.d_status.empty() ? "-" : r.d_status) << '\t' << num(r.d_fx) << '\t' << num(r.d_rms) << '\t'
       << r.z_starts << '\t' << (r.shallow ? 1 : 0) << '\n';
}

#ifdef ZCAL_STRESS_NO_OPENCV
// The reference columns and the double build's zcal result, by problem id.
bool read_ref(const std::string &path, std::map<std::uint64_t, Row> *out) {
    std::ifstream in(path);
    if (!in) return false;
    std::string line;
    std::getline(in, line);
    if (line != kHeader) {
        std::cerr << "stress: " << path << ": not a stress result file (header differs)\n";
        return false;
    }
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        std::string x;
        while (std::getline(ss, x, '\t')) f.push_back(x);
        if (f.size() < 40) continue;
        Row r;
        r.id = std::stoull(f[0]);
        r.cv_rms = std::stod(f[13]);
        r.cv_fx = std::stod(f[14]);
        r.cvt_rms = std::stod(f[15]);
        r.cvt_fx = std::stod(f[16]);
        r.cv_sfx = std::stod(f[17]);
        r.ref_rms = std::stod(f[18]);
        r.ref_fx = std::stod(f[19]);
        r.ref_rel_sfx = std::stod(f[20]);
        r.d_status = f[21];
        r.d_rms = std::stod(f[22]);
        r.d_fx = std::stod(f[23]);
        (*out)[r.id] = r;
    }
    return true;
}
#endif

#ifndef ZCAL_STRESS_NO_OPENCV
int cv_flags(zc::Dist d) {
    switch (d) {
    case zc::Dist::None: return cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
    case zc::Dist::K1: return cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
    case zc::Dist::K1K2: return cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
    case zc::Dist::K1K2P1P2: return cv::CALIB_FIX_K3;
    case zc::Dist::K1K2P1P2K3: return 0;
    }
    return 0;
}

// cv::calibrateCamera; from the truth when `truth` is given. RMS NaN when it throws.
void run_cv(const zs::Problem &p, const zc::Camera *truth, double *rms, double *fx, double *sfx) {
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    for (const zc::CornerView &v : p.set.views) {
        obj.emplace_back();
        img.emplace_back();
        for (const zc::CornerPoint &q : v.points) {
            obj.back().emplace_back(static_cast<float>(q.X), static_cast<float>(q.Y), 0.0f);
            img.back().emplace_back(static_cast<float>(q.u), static_cast<float>(q.v));
        }
    }
    cv::Mat K = cv::Mat::eye(3, 3, CV_64F), D = cv::Mat::zeros(1, 5, CV_64F), sin, sex, pve;
    int flags = cv_flags(p.model);
    if (truth) {
        K.at<double>(0, 0) = truth->fx;
        K.at<double>(1, 1) = truth->fy;
        K.at<double>(0, 2) = truth->cx;
        K.at<double>(1, 2) = truth->cy;
        for (int i = 0; i < 5; ++i) D.at<double>(i) = truth->dist[i];
        if (p.model != zc::Dist::K1K2P1P2K3) D.at<double>(4) = 0;
        if (p.model == zc::Dist::K1K2) D.at<double>(2) = D.at<double>(3) = 0;
        flags |= cv::CALIB_USE_INTRINSIC_GUESS;
    }
    std::vector<cv::Mat> rv, tv;
    *rms = *fx = *sfx = NAN;
    try {
        double r = cv::calibrateCamera(obj, img, cv::Size(p.set.width, p.set.height), K, D, rv, tv, sin, sex, pve,
                                       flags, cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200,
                                                               DBL_EPSILON));
        if (std::isfinite(r) && cv::checkRange(K) && cv::checkRange(D)) {
            *rms = r;
            *fx = K.at<double>(0, 0);
            *sfx = sin.total() > 0 ? sin.at<double>(0) : NAN;
        }
    } catch (const std::exception &) {
    }
}
#endif

zcal_dist_model to_zcal(zc::Dist d) {
    switch (d) {
    case zc::Dist::None: return ZCAL_DIST_NONE;
    case zc::Dist::K1: return ZCAL_DIST_K1;
    case zc::Dist::K1K2: return ZCAL_DIST_K1K2;
    case zc::Dist::K1K2P1P2: return ZCAL_DIST_K1K2P1P2;
    case zc::Dist::K1K2P1P2K3: return ZCAL_DIST_K1K2P1P2K3;
    }
    return ZCAL_DIST_K1K2P1P2K3;
}

void run_zcal(const zs::Problem &p, Row *r) {
    std::size_t maxp = 4;
    for (const zc::CornerView &v : p.set.views) maxp = std::max(maxp, v.points.size());
    zcal_calib_config cfg;
    std::memset(&cfg, 0, sizeof cfg);
    cfg.max_views = static_cast<uint32_t>(p.set.views.size());
    cfg.max_points = static_cast<uint32_t>(maxp);
    cfg.image_width = static_cast<uint32_t>(p.set.width);
    cfg.image_height = static_cast<uint32_t>(p.set.height);
    std::vector<unsigned char> ws(zcal_workspace_bytes(cfg.max_views, cfg.max_points, 0));
    zcal_calib s;
    auto t0 = std::chrono::steady_clock::now();
    zcal_status st = zcal_calib_init(&s, &cfg, ws.data(), ws.size());
    for (const zc::CornerView &v : p.set.views) {
        std::vector<zcal_point2> b, im;
        for (const zc::CornerPoint &q : v.points) {
            b.push_back(zcal_point2{static_cast<zcal_real>(q.X), static_cast<zcal_real>(q.Y)});
            im.push_back(zcal_point2{static_cast<zcal_real>(q.u), static_cast<zcal_real>(q.v)});
        }
        if (st == ZCAL_OK) {
            zcal_status vs = zcal_calib_add_view(&s, b.data(), im.data(), static_cast<uint32_t>(b.size()), nullptr);
            if (vs != ZCAL_OK) st = vs;  // a synthetic view is never unusable: report it
        }
    }
    zcal_options opt;
    zcal_options_default(&opt);
    opt.dist = to_zcal(p.model);
    zcal_result res;
    std::memset(&res, 0, sizeof res);
    if (st == ZCAL_OK) st = zcal_calib_solve(&s, &opt, &res);
    auto t1 = std::chrono::steady_clock::now();
    r->z_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    r->status = st == ZCAL_OK ? "ok" : zcal_status_str(st);
    if (st != ZCAL_OK) return;
    r->z_rms = res.rms;
    r->z_fx = res.camera.fx;
    r->z_fy = res.camera.fy;
    r->z_cx = res.camera.cx;
    r->z_cy = res.camera.cy;
    r->z_k1 = res.camera.dist[0];
    r->z_sfx = res.std.fx;
    r->z_iter = static_cast<int>(res.iterations);
    r->z_init = zcal_init_str(res.init);
    r->z_stop = zcal_stop_str(res.stop);
#ifndef ZCAL_STRESS_BASELINE  // tests/stress/baseline.sh: a library without these fields
    r->z_starts = static_cast<int>(res.starts);
    r->z_flags = res.flags;
    r->z_valid_r = res.valid_radius;
#endif
}

// The command line.
struct Args {
    std::uint64_t count = 100, first = 0, seed = 1;
    int threads = 2;
    std::string out_path, ref_path;
    bool quiet = false, shallow = false;
};

// Reads the command line into *a; false (after saying why) on a wrong argument.
bool parse_args(int argc, char **argv, Args *a) {
    for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::cerr << "stress: " << arg << " needs a value\n";
                std::exit(2);
            }
            return argv[++i];
        };
        if (arg == "--count") a->count = std::stoull(next());
        else if (arg == "--first") a->first = std::stoull(next());
        else if (arg == "--seed") a->seed = std::stoull(next());
        else if (arg == "--threads") a->threads = std::max(1, std::stoi(next()));
        else if (arg == "--out") a->out_path = next();
        else if (arg == "--ref") a->ref_path = next();
        else if (arg == "--quiet") a->quiet = true;
        else if (arg == "--shallow") a->shallow = true;
        else {
            std::cerr << "stress: unknown argument " << arg << "\n";
            return false;
        }
    }
    return true;
}

// The problem's own columns of its row.
Row problem_row(const zs::Problem &p, std::uint64_t id) {
    Row r;
    r.id = id;
    r.width = p.set.width;
    r.height = p.set.height;
    r.views = static_cast<int>(p.set.views.size());
    r.points = static_cast<int>(p.set.total_points());
    r.model = zc::dist_name(p.model);
    r.fx = p.truth.fx;
    r.k1 = p.truth.dist[0];
    r.k2 = p.truth.dist[1];
    r.r_fold = p.r_fold;
    r.r_obs = p.r_obs;
    r.max_tilt = p.max_tilt;
    r.shallow = p.shallow;
    r.pp_off = std::max(std::fabs(p.truth.cx - 0.5 * (p.set.width - 1)) / p.set.width,
                        std::fabs(p.truth.cy - 0.5 * (p.set.height - 1)) / p.set.height);
    return r;
}

// The reference columns of r: OpenCV from its own start and from the truth
// (double build), or the double build's row from ref (float build; false
// when ref has no row for this problem).
bool reference(const zs::Problem &p, const std::map<std::uint64_t, Row> &ref, Row *r) {
#ifdef ZCAL_STRESS_NO_OPENCV
    (void)p;
    auto it = ref.find(r->id);
    if (it == ref.end()) return false;
    const Row &q = it->second;
    r->cv_rms = q.cv_rms;
    r->cv_fx = q.cv_fx;
    r->cvt_rms = q.cvt_rms;
    r->cvt_fx = q.cvt_fx;
    r->cv_sfx = q.cv_sfx;
    r->ref_rms = q.ref_rms;
    r->ref_fx = q.ref_fx;
    r->ref_rel_sfx = q.ref_rel_sfx;
    r->d_status = q.d_status;
    r->d_rms = q.d_rms;
    r->d_fx = q.d_fx;
#else
    (void)ref;
    run_cv(p, nullptr, &r->cv_rms, &r->cv_fx, &r->cv_sfx);
    double sfx_t;
    run_cv(p, &p.truth, &r->cvt_rms, &r->cvt_fx, &sfx_t);
    const bool own_lower = std::isfinite(r->cv_rms) && !(r->cvt_rms < r->cv_rms);
    r->ref_rms = own_lower ? r->cv_rms : r->cvt_rms;
    r->ref_fx = own_lower ? r->cv_fx : r->cvt_fx;
    r->ref_rel_sfx = (own_lower ? r->cv_sfx : sfx_t) / r->ref_fx;
#endif
    return true;
}

// The problems of one run, shared by the worker threads.
struct Run {
    const Args &a;
    const std::map<std::uint64_t, Row> &ref;
    std::vector<Row> rows;
    std::vector<char> have;
    std::atomic<std::uint64_t> next{0}, done{0}, gen_failed{0};
    std::mutex mu;
    std::chrono::steady_clock::time_point t_start = std::chrono::steady_clock::now();
    Run(const Args &args, const std::map<std::uint64_t, Row> &r)
        : a(args), ref(r), rows(args.count), have(args.count, 0) {}
};

// Problem k of the run: generated, referenced and solved into run->rows[k].
void solve_problem(Run *run, std::uint64_t k) {
    const Args &a = run->a;
    zs::Problem p;
    std::string err;
    zs::GenOptions go;
    if (a.shallow) go.shallow_share = 1;  // the weak family: every board tilted 3..12 degrees
    if (!zs::generate(go, a.seed, a.first + k, &p, &err)) {
        std::lock_guard<std::mutex> lock(run->mu);
        std::fprintf(stderr, "stress: problem %llu not generated: %s\n",
                     static_cast<unsigned long long>(a.first + k), err.c_str());
        ++run->gen_failed;
        return;
    }
    Row r = problem_row(p, a.first + k);
    if (!reference(p, run->ref, &r)) return;
    run_zcal(p, &r);
    std::lock_guard<std::mutex> lock(run->mu);
    run->rows[k] = r;
    run->have[k] = 1;
    std::uint64_t d = ++run->done;
    if (!a.quiet && (d % 50 == 0 || d == a.count)) {
        double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - run->t_start).count();
        std::fprintf(stderr, "stress: %llu/%llu problems, %.0f s\n", static_cast<unsigned long long>(d),
                     static_cast<unsigned long long>(a.count), s);
    }
}

// The header and the rows of the solved problems, to path (stdout if empty);
// false if path cannot be written.
bool write_rows(const std::string &path, const Run &run) {
    std::ofstream of;
    std::ostream *os = &std::cout;
    if (!path.empty()) {
        of.open(path);
        if (!of) {
            std::cerr << "stress: cannot write " << path << "\n";
            return false;
        }
        os = &of;
    }
    *os << kHeader << '\n';
    for (std::uint64_t k = 0; k < run.a.count; ++k)
        if (run.have[k]) write_row(*os, run.rows[k]);
    return true;
}

}  // namespace

int main(int argc, char **argv) {
    Args a;
    if (!parse_args(argc, argv, &a)) return 2;
    std::map<std::uint64_t, Row> ref;
#ifdef ZCAL_STRESS_NO_OPENCV
    if (a.ref_path.empty() || !read_ref(a.ref_path, &ref)) {
        std::cerr << "stress (float): --ref FILE from the double build is required and must be readable\n";
        return 2;
    }
#else
    cv::setNumThreads(1);
#endif
    Run run(a, ref);
    auto worker = [&run]() {
        for (;;) {
            std::uint64_t k = run.next.fetch_add(1);
            if (k >= run.a.count) return;
            solve_problem(&run, k);
        }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < a.threads; ++t) pool.emplace_back(worker);
    for (std::thread &t : pool) t.join();
    if (!write_rows(a.out_path, run)) return 2;
    return run.gen_failed == 0 ? 0 : 1;
}
