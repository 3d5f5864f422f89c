// zcal-bench: zcal against cv::calibrateCamera, timed side by side in one
// process. Subcommands (bench/run.sh drives them; `make bench` runs that):
//
//   sweep   synthetic scenes with known truth for a list of view counts
//   real    a corner file (OpenCV's left*.jpg sample views)
//   once    one solve of one solver, bracketed for callgrind
//           (--toggle-collect=bench_measured_solve)
//   report  bench/RESULTS.md and the plot from the JSON files of a run
//
// Progress goes to stderr, results to the JSON file named by --out.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "bench.hpp"
#include "synth.hpp"
#include "zcal.h"

namespace {

using nlohmann::json;

double thread_cpu_ms() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void loadavg(double out[3]) {
    std::ifstream f("/proc/loadavg");
    if (!(f >> out[0] >> out[1] >> out[2])) out[0] = out[1] = out[2] = -1;
}

// Odd repeat count near budget / t, within [lo, hi] (odd medians are a sample).
int odd_reps(double budget_ms, double t_ms, int lo, int hi) {
    int n = t_ms > 0 ? static_cast<int>(budget_ms / t_ms) : hi;
    n = std::max(lo, std::min(hi, n));
    if (n % 2 == 0) n = (n - 1 >= lo) ? n - 1 : n + 1;
    return n;
}

std::string fmt_ms(double ms) {
    char b[64];
    if (ms >= 1000)
        std::snprintf(b, sizeof b, "%.2f s", ms / 1000);
    else if (ms >= 10)
        std::snprintf(b, sizeof b, "%.1f ms", ms);
    else
        std::snprintf(b, sizeof b, "%.3f ms", ms);
    return b;
}

// One timed solve. The wall time is host_tools' own (the solve alone); the CPU
// time of this thread is taken around the call (it adds the wrappers' copying
// of the points, microseconds).
struct Sample {
    zc::CalibResult res;
    double wall_ms = 0, cpu_ms = 0;
};

Sample solve_zcal(const zc::CornerSet &set, zc::SolveOptions opt) {
    opt.repeat = 1;
    Sample s;
    double c0 = thread_cpu_ms();
    s.res = zc::run_zcal(set, opt);
    s.cpu_ms = thread_cpu_ms() - c0;
    s.wall_ms = s.res.solve_ms;
    return s;
}

Sample solve_cv(const zc::CornerSet &set, const std::vector<std::size_t> &views, zc::SolveOptions opt,
                int threads, bool lu) {
    opt.repeat = 1;
    Sample s;
    double c0 = thread_cpu_ms();
    s.res = zc::run_opencv(set, views, opt, threads, lu);
    s.cpu_ms = thread_cpu_ms() - c0;
    s.wall_ms = s.res.solve_ms;
    return s;
}

// Accumulates samples into a zb::Timing.
struct Acc {
    std::vector<double> walls, cpus;
    zc::CalibResult last;
    double rms_check = 0;
    void add(const Sample &s) {
        walls.push_back(s.wall_ms);
        cpus.push_back(s.cpu_ms);
        last = s.res;
    }
    void finish(zb::Timing *t, const zc::CornerSet &set, bool have_truth, const zc::Camera &truth) {
        const int w = set.width, h = set.height;
        rms_check = zb::independent_rms(set, last);
        t->ran = true;
        t->reps = static_cast<int>(walls.size());
        t->ok = last.ok;
        if (!last.ok) t->note = last.status + ": " + last.status_message;
        t->walls = walls;
        t->wall_ms = zc::median(walls);
        t->cpu_ms = zc::median(cpus);
        t->min_wall_ms = walls.empty() ? 0 : *std::min_element(walls.begin(), walls.end());
        t->max_wall_ms = walls.empty() ? 0 : *std::max_element(walls.begin(), walls.end());
        t->threads = last.threads;
        t->rms = last.rms;
        t->rms_check = rms_check;
        t->iterations = last.iterations;
        t->stop = last.stop;
        t->workspace = last.workspace_bytes;
        t->camera = last.camera;
        if (have_truth && last.ok) t->err = zb::truth_error(truth, last.camera, w, h);
    }
};

std::vector<std::size_t> used_views(const zc::CornerSet &set, const zc::CalibResult &z) {
    if (z.ok && !z.used_index.empty()) return z.used_index;
    std::vector<std::size_t> all(set.views.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    return all;
}

struct Budget {
    double zcal_ms = 400;   // zcal: about this much solving per problem (at least 11 repeats)
    double cv1_ms = 10000;  // OpenCV, 1 thread
    double cvd_ms = 5000;   // OpenCV, default threads
    int zcal_max = 201, cv_max = 11;
};

// zcal, OpenCV 1 thread and OpenCV default threads on one problem. zcal and
// OpenCV 1-thread repeats are interleaved so that load from other processes
// falls on both alike.
void measure(zb::Record *rec, const zc::CornerSet &set, const zc::SolveOptions &opt, bool run_cv,
             bool run_cvd, bool run_lu, const Budget &b, const zc::Camera *truth, const std::string &tag) {
    const zc::Camera none;
    const bool ht = truth != nullptr;
    const zc::Camera &tc = ht ? *truth : none;
    Sample warm = solve_zcal(set, opt);  // warm-up: first-call costs (lazy binding, page faults)
    std::vector<std::size_t> views = used_views(set, warm.res);
    int rz = odd_reps(b.zcal_ms, warm.wall_ms, 11, b.zcal_max);
    Acc az, a1, ad, al;
    int rc = 0;
    if (run_cv) {
        std::fprintf(stderr, "bench: %s: OpenCV, 1 thread, first solve...\n", tag.c_str());
        Sample s = solve_cv(set, views, opt, 1, false);
        a1.add(s);
        rc = odd_reps(b.cv1_ms, s.wall_ms, 1, b.cv_max);
        if (rc > 1)
            std::fprintf(stderr, "bench: %s: OpenCV, 1 thread: %s per solve, %d repeats (interleaved with %d of zcal)\n",
                         tag.c_str(), fmt_ms(s.wall_ms).c_str(), rc, rz);
    }
    for (int k = 0; k < std::max(rz, rc - 1); ++k) {
        if (k < rz) az.add(solve_zcal(set, opt));
        if (k < rc - 1) a1.add(solve_cv(set, views, opt, 1, false));
    }
    az.finish(&rec->zcal, set, ht, tc);
    if (run_cv) {
        a1.finish(&rec->cv1, set, ht, tc);
    }
    if (run_cvd) {
        Sample s = solve_cv(set, views, opt, 0, false);
        ad.add(s);
        int rd = odd_reps(b.cvd_ms, s.wall_ms, 1, b.cv_max);
        std::fprintf(stderr, "bench: %s: OpenCV, default threads (%d): %s per solve, %d repeat(s)\n", tag.c_str(),
                     s.res.threads, fmt_ms(s.wall_ms).c_str(), rd);
        for (int k = 1; k < rd; ++k) ad.add(solve_cv(set, views, opt, 0, false));
        ad.finish(&rec->cvd, set, ht, tc);
    }
    if (run_cv) {
        if (run_lu) {
            Sample l = solve_cv(set, views, opt, 1, true);
            al.add(l);
            int rl = odd_reps(b.cv1_ms / 2, l.wall_ms, 1, 2 * b.cv_max + 1);
            for (int k = 1; k < rl; ++k) al.add(solve_cv(set, views, opt, 1, true));
            al.finish(&rec->cvlu, set, ht, tc);
        }
    }
    std::size_t maxp = 4;
    for (const auto &v : set.views) maxp = std::max(maxp, v.points.size());
    rec->workspace_grid = zcal_workspace_bytes(static_cast<uint32_t>(set.views.size()), static_cast<uint32_t>(maxp), 1);
    rec->points = static_cast<int>(set.total_points());
    std::fprintf(stderr, "bench: %s: zcal (%s) %s median of %d (%u LM iterations, rms %.4f)%s\n", tag.c_str(),
                 zc::zcal_precision(), fmt_ms(rec->zcal.wall_ms).c_str(), rec->zcal.reps, rec->zcal.iterations,
                 rec->zcal.rms, rec->zcal.ok ? "" : (" FAILED " + rec->zcal.note).c_str());
    if (run_cv)
        std::fprintf(stderr, "bench: %s: OpenCV 1 thread %s: x%.0f (CPU time x%.0f)\n", tag.c_str(),
                     fmt_ms(rec->cv1.wall_ms).c_str(), rec->cv1.wall_ms / rec->zcal.wall_ms,
                     rec->cv1.cpu_ms / rec->zcal.cpu_ms);
    if (run_cvd)
        std::fprintf(stderr, "bench: %s: OpenCV default threads %s: x%.0f\n", tag.c_str(),
                     fmt_ms(rec->cvd.wall_ms).c_str(), rec->cvd.wall_ms / rec->zcal.wall_ms);
}

zc::Dist parse_dist(const std::string &s) {
    zc::Dist d;
    if (!zc::dist_from_name(s, &d)) throw CLI::ValidationError("--dist", "unknown model " + s);
    return d;
}

zb::RunInfo run_info() {
    zb::RunInfo ri;
    ri.precision = zc::zcal_precision();
    ri.opencv_version = CV_VERSION;
    ri.default_threads = cv::getNumThreads();
    loadavg(ri.load_before);
    return ri;
}

bool write_json(const std::string &path, const json &j) {
    std::ofstream f(path);
    f << j.dump(1) << "\n";
    if (!f) {
        std::cerr << "zcal-bench: cannot write " << path << "\n";
        return false;
    }
    return true;
}

zc::SolveOptions solve_options(const std::string &dist, int cv_iter) {
    zc::SolveOptions o;
    o.dist = parse_dist(dist);
    o.round_to_float = false;  // the sets are float32-rounded beforehand (zb::round_to_float32)
    o.cv_max_iterations = cv_iter;
    return o;
}

// ---- sweep -----------------------------------------------------------------
struct SweepArgs {
    std::vector<int> views{5, 10, 25, 50, 100, 200, 400};
    double noise = 0.1;
    unsigned long long seed = 1;
    std::string lens = "opencv", dist = "k1k2p1p2", out;
    int cv_max_views = 200, cvd_max_views = 100, cv_iter = 30;
    std::vector<int> scaling{100, 400};  // zcal alone, interleaved: the 400-vs-100 goal
    bool zcal_only = false;
};

bool make_scene(const SweepArgs &a, int n, zc::CornerSet *set, zc::Camera *truth) {
    zc::SynthOptions so;
    so.views = n;
    so.noise = a.noise;
    so.seed = a.seed;
    if (!zc::lens_preset(a.lens, so.width, so.height, &so.camera)) {
        std::cerr << "zcal-bench: unknown lens " << a.lens << "\n";
        return false;
    }
    std::vector<zc::SynthView> poses;
    std::string err;
    if (!zc::synthesize(so, set, &poses, &err)) {
        std::cerr << "zcal-bench: synth: " << err << "\n";
        return false;
    }
    zb::round_to_float32(set);
    *truth = so.camera;
    return true;
}

// zcal alone on the scenes of a.scaling, solves alternating between them so
// that the machine's load drifts over all alike: the growth from one view
// count to the next, without the drift between sweep steps.
json scaling_block(const SweepArgs &a, const zc::SolveOptions &opt) {
    json out = json::array();
    if (a.scaling.size() < 2) return out;
    std::vector<zc::CornerSet> sets(a.scaling.size());
    zc::Camera truth;
    for (std::size_t k = 0; k < sets.size(); ++k)
        if (!make_scene(a, a.scaling[k], &sets[k], &truth)) return out;
    std::vector<Acc> acc(sets.size());
    const int reps = 41;
    std::fprintf(stderr, "bench: scaling: zcal on %zu scenes, %d interleaved solves each\n", sets.size(), reps);
    for (std::size_t k = 0; k < sets.size(); ++k) solve_zcal(sets[k], opt);  // warm-up
    for (int r = 0; r < reps; ++r)
        for (std::size_t k = 0; k < sets.size(); ++k) acc[k].add(solve_zcal(sets[k], opt));
    for (std::size_t k = 0; k < sets.size(); ++k) {
        zb::Timing t;
        acc[k].finish(&t, sets[k], false, truth);
        out.push_back(json{{"views", a.scaling[k]}, {"wall_ms", t.wall_ms}, {"cpu_ms", t.cpu_ms}, {"reps", t.reps},
                           {"min_wall_ms", t.min_wall_ms}});
        std::fprintf(stderr, "bench: scaling: %d views: zcal %s (CPU %s)\n", a.scaling[k], fmt_ms(t.wall_ms).c_str(),
                     fmt_ms(t.cpu_ms).c_str());
    }
    return out;
}

int cmd_sweep(const SweepArgs &a) {
    zb::RunInfo ri = run_info();
    ri.noise = a.noise;
    ri.seed = a.seed;
    ri.lens = a.lens;
    ri.cv_term_count = a.cv_iter;
    double t0 = now_s();
    json recs = json::array();
    zc::SolveOptions opt = solve_options(a.dist, a.cv_iter);
    bool warmed = false;
    for (int n : a.views) {
        zc::CornerSet set;
        zc::Camera truth;
        if (!make_scene(a, n, &set, &truth)) return 2;
        zb::Record rec;
        rec.label = "synthetic";
        rec.model = a.dist;
        rec.views = n;
        rec.have_truth = true;
        bool cv = !a.zcal_only && n <= a.cv_max_views, cvd = !a.zcal_only && n <= a.cvd_max_views;
        if (cv && !warmed) {  // OpenCV's first call in a process sets up its thread pool
            zc::run_opencv(set, used_views(set, zc::CalibResult()), opt, 0, false);
            warmed = true;
        }
        char tag[64];
        std::snprintf(tag, sizeof tag, "%d views", n);
        measure(&rec, set, opt, cv, cvd, false, Budget(), &truth, tag);
        if (!cv && !a.zcal_only) rec.cv1.note = "not run above " + std::to_string(a.cv_max_views) + " views";
        if (!cvd && !a.zcal_only) rec.cvd.note = "not run above " + std::to_string(a.cvd_max_views) + " views";
        recs.push_back(zb::to_json(rec));
    }
    json scaling = a.zcal_only ? json::array() : scaling_block(a, opt);
    loadavg(ri.load_after);
    ri.seconds = now_s() - t0;
    json out{{"info", zb::to_json(ri)}, {"records", recs}, {"scaling", scaling}};
    return write_json(a.out, out) ? 0 : 2;
}

// ---- real ------------------------------------------------------------------
int cmd_real(const std::string &corners, const std::vector<std::string> &models, bool zcal_only,
             int cv_iter, const std::string &out) {
    zb::RunInfo ri = run_info();
    ri.cv_term_count = cv_iter;
    double t0 = now_s();
    zc::CornerSet set;
    std::string err;
    if (!zb::load_corner_file(corners, &set, &err)) {
        std::cerr << "zcal-bench: " << err << "\n";
        return 2;
    }
    zb::round_to_float32(&set);
    std::string label = corners.substr(corners.find_last_of('/') + 1);
    json recs = json::array();
    if (!zcal_only) zc::run_opencv(set, used_views(set, zc::CalibResult()), solve_options(models[0], cv_iter), 0, false);
    for (const std::string &m : models) {
        zb::Record rec;
        rec.label = label;
        rec.model = m;
        rec.views = static_cast<int>(set.views.size());
        Budget b;
        b.zcal_ms = 300;
        b.zcal_max = 301;
        b.cv1_ms = 3000;
        b.cvd_ms = 1500;
        b.cv_max = 31;
        measure(&rec, set, solve_options(m, cv_iter), !zcal_only, !zcal_only, true, b, nullptr, label + " " + m);
        recs.push_back(zb::to_json(rec));
    }
    loadavg(ri.load_after);
    ri.seconds = now_s() - t0;
    json o{{"info", zb::to_json(ri)}, {"records", recs}};
    return write_json(out, o) ? 0 : 2;
}

// ---- once (callgrind) --------------------------------------------------------
const zc::CornerSet *g_set;
const std::vector<std::size_t> *g_views;
zc::SolveOptions g_opt;
zc::CalibResult g_res;

}  // namespace

// The only code callgrind counts with --toggle-collect=bench_measured_solve:
// exactly what zcal-bench times (zc::run_zcal / zc::run_opencv with one solve).
extern "C" __attribute__((noinline)) void bench_measured_solve(int which) {
    if (which == 0)
        g_res = zc::run_zcal(*g_set, g_opt);
    else
        g_res = zc::run_opencv(*g_set, *g_views, g_opt, 1, which == 2);
}

namespace {

int cmd_once(const std::string &solver, const std::string &corners, int synth_views, double noise,
             unsigned long long seed, const std::string &dist, int cv_iter, int max_iter) {
    zc::CornerSet set;
    std::string err;
    if (!corners.empty()) {
        if (!zb::load_corner_file(corners, &set, &err)) {
            std::cerr << "zcal-bench: " << err << "\n";
            return 2;
        }
    } else {
        zc::SynthOptions so;
        so.views = synth_views;
        so.noise = noise;
        so.seed = seed;
        zc::lens_preset("opencv", so.width, so.height, &so.camera);
        std::vector<zc::SynthView> poses;
        if (!zc::synthesize(so, &set, &poses, &err)) {
            std::cerr << "zcal-bench: synth: " << err << "\n";
            return 2;
        }
    }
    zb::round_to_float32(&set);
    g_opt = solve_options(dist, cv_iter);
    g_opt.repeat = 1;
    g_opt.max_iterations = max_iter;
    // A bounded run ends unconverged, and solve would then try its further
    // starts: the per-iteration difference must count one LM run only.
    g_opt.one_start = max_iter > 0;
    zc::CalibResult z = zc::run_zcal(set, g_opt);  // warm-up, and the views zcal keeps
    std::vector<std::size_t> views = used_views(set, z);
    g_set = &set;
    g_views = &views;
    int which = solver == "zcal" ? 0 : solver == "opencv" ? 1 : solver == "opencv-lu" ? 2 : -1;
    if (which < 0) {
        std::cerr << "zcal-bench: --solver zcal|opencv|opencv-lu\n";
        return 2;
    }
    if (which > 0) zc::run_opencv(set, views, g_opt, 1, which == 2);  // warm-up
    bench_measured_solve(which);
    std::printf("%s %s views=%zu points=%zu ok=%d rms=%.10g iterations=%u\n", solver.c_str(), zc::zcal_precision(),
                set.views.size(), set.total_points(), g_res.ok ? 1 : 0, g_res.rms, g_res.iterations);
    return g_res.ok ? 0 : 3;
}

// ---- command line ------------------------------------------------------------
// The arguments of real, as CLI11 fills them.
struct RealArgs {
    std::string corners, out;
    std::vector<std::string> models{"k1k2p1p2k3", "k1k2p1p2"};
    bool zcal_only = false;
    int cv_iter = 30;
};

// The arguments of once, as CLI11 fills them.
struct OnceArgs {
    std::string solver = "zcal", corners, dist = "k1k2p1p2k3";
    int views = 13, cv_iter = 30, max_iter = 0;
    double noise = 0.1;
    unsigned long long seed = 1;
};

// The arguments of callgrind, as CLI11 fills them.
struct CallgrindArgs {
    std::string out, objdump;
    int top = 15;
};

// The sweep subcommand and its options, filling *a.
CLI::App *add_sweep(CLI::App &app, SweepArgs *a) {
    auto *sw = app.add_subcommand("sweep", "synthetic scenes with known truth, a list of view counts");
    sw->add_option("--views", a->views, "view counts")->delimiter(',');
    sw->add_option("--noise", a->noise, "pixel noise sigma");
    sw->add_option("--seed", a->seed, "scene seed");
    sw->add_option("--lens", a->lens, "lens preset of zcal-cli synth");
    sw->add_option("--dist", a->dist, "distortion model of both solvers");
    sw->add_option("--cv-max-views", a->cv_max_views, "run OpenCV (1 thread) up to this many views");
    sw->add_option("--cvd-max-views", a->cvd_max_views, "run OpenCV (default threads) up to this many views");
    sw->add_option("--scaling", a->scaling, "view counts timed interleaved, zcal alone")->delimiter(',');
    sw->add_option("--cv-iter", a->cv_iter, "OpenCV TermCriteria COUNT (default 30: OpenCV's own)");
    sw->add_flag("--zcal-only", a->zcal_only, "zcal alone (the float build)");
    sw->add_option("--out", a->out, "JSON output")->required();
    return sw;
}

// The real subcommand and its options, filling *a.
CLI::App *add_real(CLI::App &app, RealArgs *a) {
    auto *re = app.add_subcommand("real", "a corner file");
    re->add_option("corners", a->corners, "corner file")->required();
    re->add_option("--models", a->models, "distortion models")->delimiter(',');
    re->add_flag("--zcal-only", a->zcal_only, "zcal alone (the float build)");
    re->add_option("--cv-iter", a->cv_iter, "OpenCV TermCriteria COUNT");
    re->add_option("--out", a->out, "JSON output")->required();
    return re;
}

// The once subcommand and its options, filling *a.
CLI::App *add_once(CLI::App &app, OnceArgs *a) {
    auto *on = app.add_subcommand("once", "one solve, for callgrind --toggle-collect=bench_measured_solve");
    on->add_option("--solver", a->solver, "zcal | opencv | opencv-lu");
    on->add_option("--corners", a->corners, "corner file (else a synthetic scene)");
    on->add_option("--views", a->views, "synthetic views");
    on->add_option("--noise", a->noise, "synthetic noise");
    on->add_option("--seed", a->seed, "synthetic seed");
    on->add_option("--dist", a->dist, "distortion model");
    on->add_option("--cv-iter", a->cv_iter, "OpenCV TermCriteria COUNT");
    on->add_option("--max-iter", a->max_iter, "zcal LM iteration bound (0: the library's default)");
    return on;
}

// The callgrind subcommand and its options, filling *a.
CLI::App *add_callgrind(CLI::App &app, CallgrindArgs *a) {
    auto *cgc = app.add_subcommand("callgrind", "summarise a callgrind output: instructions, flops, top functions");
    cgc->add_option("out", a->out, "callgrind output file")->required();
    cgc->add_option("--objdump", a->objdump, "objdump -d of the program (with --dump-instr=yes runs: flops)");
    cgc->add_option("--top", a->top, "functions to list");
    return cgc;
}

// The report subcommand and its options, filling *ri.
CLI::App *add_report(CLI::App &app, zb::ReportInputs *ri) {
    auto *rp = app.add_subcommand("report", "bench/RESULTS.md and the plot from a run's JSON files");
    rp->add_option("--sweep", ri->sweep64)->required();
    rp->add_option("--sweep-f32", ri->sweep32)->required();
    rp->add_option("--real", ri->real64)->required();
    rp->add_option("--real-f32", ri->real32)->required();
    rp->add_option("--callgrind", ri->callgrind, "callgrind summary (JSON)")->required();
    rp->add_option("--outdir", ri->outdir, "where RESULTS.md and the PNG go")->required();
    rp->add_option("--command", ri->command, "the command that regenerates it");
    rp->add_option("--machine", ri->machine);
    rp->add_option("--compiler", ri->compiler);
    rp->add_option("--commit", ri->commit);
    rp->add_option("--flags", ri->flags);
    rp->add_flag("--full", ri->full, "OpenCV was run at every N (BENCH_FULL=1)");
    return rp;
}

// The callgrind subcommand: totals and the top functions of one output.
int cmd_callgrind(const CallgrindArgs &a) {
    zb::CallgrindProfile p = zb::read_callgrind(a.out, a.objdump);
    if (!p.ok) {
        std::cerr << "zcal-bench: cannot read " << a.out << "\n";
        return 2;
    }
    std::printf("%llu instructions, %llu flops\n", p.total_ir, p.total_flops);
    for (int k = 0; k < a.top && k < static_cast<int>(p.functions.size()); ++k)
        std::printf("%12llu %5.1f%% %12llu  %s\n", p.functions[k].self_ir,
                    100.0 * p.functions[k].self_ir / p.total_ir, p.functions[k].flops,
                    p.functions[k].name.c_str());
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    CLI::App app{"zcal-bench: zcal vs cv::calibrateCamera (bench/run.sh drives it)"};
    app.require_subcommand(1);
    SweepArgs sa;
    RealArgs ra;
    OnceArgs oa;
    CallgrindArgs ca;
    zb::ReportInputs ri;
    auto *sw = add_sweep(app, &sa);
    auto *re = add_real(app, &ra);
    auto *on = add_once(app, &oa);
    auto *cgc = add_callgrind(app, &ca);
    auto *rp = add_report(app, &ri);

    CLI11_PARSE(app, argc, argv);
    try {
        if (*sw) return cmd_sweep(sa);
        if (*re) return cmd_real(ra.corners, ra.models, ra.zcal_only, ra.cv_iter, ra.out);
        if (*on) return cmd_once(oa.solver, oa.corners, oa.views, oa.noise, oa.seed, oa.dist, oa.cv_iter, oa.max_iter);
        if (*rp) return zb::write_report(ri);
        if (*cgc) return cmd_callgrind(ca);
    } catch (const std::exception &e) {
        std::cerr << "zcal-bench: " << e.what() << "\n";
        return 2;
    }
    return 2;
}
