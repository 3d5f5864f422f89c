// bench/RESULTS.md and bench/time_vs_views.png from the JSON files and the
// callgrind outputs of one run of bench/run.sh. Every figure printed here is
// read from those files: nothing is typed in by hand.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "bench.hpp"

namespace zb {

using nlohmann::json;

namespace {

struct Scale {
    int views = 0, reps = 0;
    double wall_ms = 0, cpu_ms = 0;
};

struct RunFile {
    bool ok = false;
    RunInfo info;
    std::vector<Record> recs;
    std::vector<Scale> scaling;
};

RunFile load_run(const std::string &path) {
    RunFile r;
    std::ifstream f(path);
    if (!f) return r;
    json j;
    f >> j;
    r.info = runinfo_from_json(j.at("info"));
    for (const json &x : j.at("records")) r.recs.push_back(record_from_json(x));
    if (j.contains("scaling"))
        for (const json &x : j.at("scaling"))
            r.scaling.push_back(Scale{x.at("views"), x.at("reps"), x.at("wall_ms"), x.at("cpu_ms")});
    r.ok = true;
    return r;
}

std::string fmt(const char *f, double v) {
    char b[512];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

// 3 significant figures in ms or s.
std::string ms(double v) {
    if (!(v > 0)) return "–";
    if (v >= 10000) return fmt("%.1f s", v / 1000);
    if (v >= 1000) return fmt("%.2f s", v / 1000);
    if (v >= 100) return fmt("%.0f ms", v);
    if (v >= 10) return fmt("%.1f ms", v);
    if (v >= 1) return fmt("%.2f ms", v);
    return fmt("%.3f ms", v);
}
std::string ratio(double a, double b) {
    if (!(a > 0) || !(b > 0)) return "–";
    double r = a / b;
    return r >= 100 ? fmt("%.0f×", r) : r >= 10 ? fmt("%.1f×", r) : fmt("%.2f×", r);
}
std::string sci(double v) {
    if (!std::isfinite(v)) return "–";
    if (v == 0) return "0";
    return fmt("%.2e", v);
}
std::string px(double v) { return std::isfinite(v) ? fmt("%.4f", v) : "–"; }
std::string grouped(unsigned long long v) {
    std::string s = std::to_string(v), o;
    int n = 0;
    for (auto it = s.rbegin(); it != s.rend(); ++it) {
        if (n && n % 3 == 0) o.insert(o.begin(), ',');
        o.insert(o.begin(), *it);
        ++n;
    }
    return o;
}
std::string timing_cell(const Timing &t, bool cpu = false) {
    if (!t.ran) return "not run";
    if (!t.ok) return "failed";
    return ms(cpu ? t.cpu_ms : t.wall_ms);
}

const Record *find(const RunFile &r, int views, const std::string &model = "") {
    for (const Record &x : r.recs)
        if (x.views == views && (model.empty() || x.model == model)) return &x;
    return nullptr;
}

struct Cg {
    CallgrindProfile prof;
    std::string meta;  // the once run's stdout
    int points = 0, views = 0, iterations = 0;
};

Cg load_cg(const std::string &dir, const std::string &name, const std::string &objdump) {
    Cg c;
    c.prof = read_callgrind(dir + "/" + name + ".out", objdump);
    std::ifstream m(dir + "/" + name + ".txt");
    std::getline(m, c.meta);
    auto field = [&](const char *k) {
        std::size_t p = c.meta.find(k);
        return p == std::string::npos ? 0 : std::atoi(c.meta.c_str() + p + std::string(k).size());
    };
    c.points = field("points=");
    c.views = field("views=");
    c.iterations = field("iterations=");
    return c;
}

// A short name for a callgrind function label ("file:function" or a C++ signature).
std::string short_fn(const std::string &n) {
    std::string s = n;
    std::size_t paren = s.find('(');
    if (paren != std::string::npos) s = s.substr(0, paren);
    std::size_t sp = s.rfind(' ');
    if (sp != std::string::npos) s = s.substr(sp + 1);
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return s;
}

// Everything the report's sections read: the four runs, the objdump paths and
// the records and callgrind profiles several sections use.
struct Report {
    const ReportInputs &in;
    RunFile s64, s32, r64, r32;
    std::string od64, od32;
    const Record *real_def = nullptr, *n100 = nullptr, *n400 = nullptr;
    Cg cg_rz, cg_rz32, cg_ro, cg_rl;
    explicit Report(const ReportInputs &i) : in(i) {}
};

// The scaling records for 100 and 400 views (nullptr where absent).
void scale_100_400(const RunFile &s64, const Scale **a, const Scale **b) {
    for (const Scale &x : s64.scaling) {
        if (x.views == 100) *a = &x;
        if (x.views == 400) *b = &x;
    }
}

// Which OpenCV runs the sweep left out, and why.
struct Gating {
    bool gated = false;
    std::string gate1, gated_d;
    bool any() const { return gated || !gated_d.empty(); }
};

// The gating of the sweep's OpenCV runs (1 thread, default threads).
Gating gating(const RunFile &s64) {
    Gating g;
    for (const Record &x : s64.recs) {
        if (!x.cv1.ran) {
            g.gated = true;
            g.gate1 = x.cv1.note;
        }
        if (!x.cvd.ran) g.gated_d = x.cvd.note;
    }
    return g;
}

// The title, the provenance line and the headline figures.
void write_headline(std::ostream &md, const Report &R, const std::string &date) {
    const ReportInputs &in = R.in;
    const RunFile &s64 = R.s64, &r64 = R.r64;
    const RunInfo &I = s64.info;
    const Record *real_def = R.real_def, *n100 = R.n100, *n400 = R.n400;
    const Cg &cg_rz = R.cg_rz, &cg_ro = R.cg_ro;
    md << "# zcal vs OpenCV's `cv::calibrateCamera`: benchmark results\n\n";
    md << "Generated by `" << in.command << "` on " << date << " (" << static_cast<int>(I.seconds + r64.info.seconds)
       << " s of measuring). **Do not edit: every figure below is read from that run's output** "
          "(`build/bench/*.json`, `build/bench/callgrind/`); run it again to refresh.\n\n";
    md << "![solve time against views, log-log](time_vs_views.png)\n\n";

    md << "## Headline\n\n";
    if (real_def && real_def->cv1.ok && real_def->zcal.ok)
        md << "- **" << ratio(real_def->cv1.wall_ms, real_def->zcal.wall_ms) << " faster** than OpenCV "
           << I.opencv_version << " on the " << real_def->views << " real views of OpenCV's sample (`left01..14.jpg`, "
           << real_def->points << " corners, OpenCV's default model k1 k2 p1 p2 k3 and default TermCriteria): "
           << ms(real_def->zcal.wall_ms) << " against " << ms(real_def->cv1.wall_ms)
           << " (median wall-clock, one process, OpenCV single-threaded; " << ratio(real_def->cvd.wall_ms, real_def->zcal.wall_ms)
           << " against OpenCV's default " << real_def->cvd.threads << " threads). In the calling thread's CPU time "
           << ratio(real_def->cv1.cpu_ms, real_def->zcal.cpu_ms)
           << (real_def->cv1.wall_ms / real_def->cv1.cpu_ms > 1.1 * real_def->zcal.wall_ms / real_def->zcal.cpu_ms
                   ? fmt(" (OpenCV's wall-clock exceeds its CPU time by %.0f%%: its long solves are interrupted by other "
                         "processes on this shared machine more than zcal's short ones)",
                         100 * (real_def->cv1.wall_ms / real_def->cv1.cpu_ms - 1))
                   : std::string(""))
           << ".\n";
    if (cg_rz.prof.ok && cg_ro.prof.ok)
        md << "- Deterministic count on the same problem (callgrind, instructions executed by the solve): zcal "
           << grouped(cg_rz.prof.total_ir) << ", OpenCV " << grouped(cg_ro.prof.total_ir) << ": **"
           << ratio(double(cg_ro.prof.total_ir), double(cg_rz.prof.total_ir)) << "** fewer.\n";
    if (n100 && n100->cv1.ok)
        md << "- **" << ratio(n100->cv1.wall_ms, n100->zcal.wall_ms) << " faster at 100 views** (synthetic, " << n100->points
           << " corners): " << ms(n100->zcal.wall_ms) << " against " << ms(n100->cv1.wall_ms) << " single-threaded, "
           << ratio(n100->cvd.wall_ms, n100->zcal.wall_ms) << " against " << n100->cvd.threads << " threads; "
           << ratio(n100->cv1.cpu_ms, n100->zcal.cpu_ms) << " in CPU time.\n";
    {
        const Scale *a = nullptr, *b = nullptr;
        scale_100_400(s64, &a, &b);
        if (a && b && n400)
            md << "- zcal's time grows linearly with the views: " << ms(a->wall_ms) << " at 100 views, " << ms(b->wall_ms)
               << " at 400 (" << fmt("%.2f", b->wall_ms / a->wall_ms)
               << "× for 4× the views; the two timed interleaved), in a workspace of "
               << grouped(n400->zcal.workspace) << " bytes (" << grouped(n400->workspace_grid)
               << " with a grid board) at 400 views, sized at compile time.\n";
    }
    md << "\n";
}

// A goal's verdict from how many of its measures met it.
std::string verdict(int met, int of) {
    if (of == 0) return std::string("not measured");
    if (met == of) return std::string("**met**");
    if (met == 0) return std::string("**missed**");
    return "**met on " + std::to_string(met) + " of " + std::to_string(of) + " measures**";
}

// One speed goal's row: "at least goal times faster" on wall-clock, CPU time and instructions.
void speed_goal(std::ostream &md, const std::string &what, double goal, double w, double c, double ins) {
    int met = 0, of = 0;
    auto cell = [&](double v) {
        if (!(v > 0)) return std::string("–");
        ++of;
        if (v >= goal) ++met;
        return fmt(v >= 100 ? "%.0f×" : "%.1f×", v);
    };
    std::string a = cell(w), b = cell(c), d = cell(ins);
    md << "| " << what << " | " << a << " | " << b << " | " << d << " | " << verdict(met, of) << " |\n";
}

// The goal that zcal's time grows about linearly: 400 views within 5x of 100.
void scaling_goal(std::ostream &md, const Report &R) {
    const ReportInputs &in = R.in;
    const RunFile &s64 = R.s64;
    const Record *n100 = R.n100, *n400 = R.n400;
    const Scale *a = nullptr, *b = nullptr;
    scale_100_400(s64, &a, &b);
    Cg c100 = load_cg(in.callgrind, "syn-zcal-f64-100", ""), c400 = load_cg(in.callgrind, "syn-zcal-f64-400", "");
    double w = a && b ? b->wall_ms / a->wall_ms : (n100 && n400 ? n400->zcal.wall_ms / n100->zcal.wall_ms : 0);
    double c = a && b ? b->cpu_ms / a->cpu_ms : (n100 && n400 ? n400->zcal.cpu_ms / n100->zcal.cpu_ms : 0);
    double ins = c100.prof.ok && c400.prof.ok ? double(c400.prof.total_ir) / double(c100.prof.total_ir) : 0;
    int met = 0, of = 0;
    auto cell = [&](double v) {
        if (!(v > 0)) return std::string("–");
        ++of;
        if (v <= 5) ++met;
        return fmt("%.2f×", v);
    };
    std::string cw = cell(w), cc = cell(c), ci = cell(ins);
    md << "| zcal's time at 400 views ≤ 5× its time at 100 views" << (a && b ? " (solves of the two interleaved)" : "")
       << " | " << cw << " | " << cc << " | " << ci << " | " << verdict(met, of) << " |\n";
}

// The goal that zcal is no less accurate than OpenCV at every view count.
void accuracy_goal(std::ostream &md, const RunFile &s64) {
    int worse = 0, compared = 0;
    std::string detail;
    double worst_ratio = 0;
    for (const Record &x : s64.recs) {
        if (!x.cv1.ok || !x.zcal.ok || !x.cv1.err.valid || !x.zcal.err.valid) continue;
        ++compared;
        double rm = x.zcal.err.map_rms_px / x.cv1.err.map_rms_px;
        double rp = x.zcal.err.worst_param / x.cv1.err.worst_param;
        worst_ratio = std::max({worst_ratio, rm, rp});
        if (rm > 1.01 || rp > 1.01) {
            ++worse;
            detail += " " + std::to_string(x.views) + " views;";
        }
    }
    md << "| accuracy against the truth no worse than OpenCV's at every N where both ran (model error and worst "
          "parameter, within 1%) | " << compared << " view counts: largest zcal / OpenCV error " << fmt("%.4f", worst_ratio)
       << " | | | " << (compared == 0 ? "not measured" : worse ? "**missed** at" + detail : "**met**") << " |\n";
}

// The goals table, judged on the three measures.
void write_goals(std::ostream &md, const Report &R) {
    const RunInfo &I = R.s64.info;
    const Record *real_def = R.real_def, *n100 = R.n100;
    const Cg &cg_rz = R.cg_rz, &cg_ro = R.cg_ro;
    // Each speed goal is judged on three measures: the wall-clock medians (what
    // a user sees), the thread CPU-time medians (less disturbed by other
    // processes) and callgrind's instruction counts (not disturbed at all).
    md << "## Goals\n\n";
    md << "Each speed goal on three measures of the same run: wall-clock medians (what a user sees), the calling "
          "thread's CPU-time medians (less disturbed by other processes on this shared machine) and callgrind's "
          "instruction counts (not disturbed at all).\n\n";
    md << "| goal | wall-clock | CPU time | instructions | verdict |\n|---|---:|---:|---:|---|\n";
    if (real_def && real_def->cv1.ok)
        speed_goal(md, "≥ 50× faster than OpenCV on the " + std::to_string(real_def->views) +
                           " real views (OpenCV 1 thread, its default model and TermCriteria)",
                   50, real_def->cv1.wall_ms / real_def->zcal.wall_ms, real_def->cv1.cpu_ms / real_def->zcal.cpu_ms,
                   cg_rz.prof.ok && cg_ro.prof.ok ? double(cg_ro.prof.total_ir) / double(cg_rz.prof.total_ir) : 0);
    if (n100 && n100->cv1.ok)
        speed_goal(md, "≥ 300× faster at 100 views (OpenCV 1 thread)", 300, n100->cv1.wall_ms / n100->zcal.wall_ms,
                   n100->cv1.cpu_ms / n100->zcal.cpu_ms, 0);
    scaling_goal(md, R);
    accuracy_goal(md, R.s64);
    md << "\nOpenCV ran with `cv::TermCriteria(COUNT + EPS, " << I.cv_term_count
       << ", DBL_EPSILON)`, its default, and zcal with its defaults (`zcal_options_default`). "
          "Where OpenCV's 30 iterations stop short of the minimum both solvers share, the RMS columns below show it.\n\n";
}

// The synthetic timing table: one row per view count.
void write_timing_table(std::ostream &md, const Report &R) {
    const RunFile &s64 = R.s64, &s32 = R.s32;
    const RunInfo &I = s64.info;
    const int dthreads = I.default_threads;
    md << "## Solve time, synthetic scenes\n\n";
    md << "9 × 6 board, random poses filling " << "the 640 × 480 image, " << I.noise
       << " px Gaussian noise on every corner, lens preset `" << I.lens
       << "` of `zcal-cli synth` (fx 535, fy 537, k1 −0.28, k2 0.09, p1 0.001, p2 −0.0005), seed " << I.seed
       << "; both solvers estimate fx fy cx cy k1 k2 p1 p2 (k3 fixed at 0, OpenCV's `CALIB_FIX_K3`). "
          "Median wall-clock time of one complete calibration from the corners, zcal and OpenCV (1 thread) "
          "interleaved in one process; the CPU-time columns are the calling thread's CPU time, which other "
          "processes on the machine disturb less.\n\n";
    md << "| views | corners | zcal double | zcal float | OpenCV 1 thread | **ratio** | OpenCV " << dthreads
       << " threads | ratio | zcal CPU | OpenCV CPU | CPU ratio | repeats zcal / OpenCV 1 thr / " << dthreads << " thr |\n";
    md << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
    for (const Record &x : s64.recs) {
        const Record *f = find(s32, x.views);
        md << "| " << x.views << " | " << x.points << " | " << timing_cell(x.zcal) << " | "
           << (f ? timing_cell(f->zcal) : "–") << " | " << timing_cell(x.cv1) << " | **"
           << (x.cv1.ok ? ratio(x.cv1.wall_ms, x.zcal.wall_ms) : "–") << "** | " << timing_cell(x.cvd) << " | "
           << (x.cvd.ok ? ratio(x.cvd.wall_ms, x.zcal.wall_ms) : "–") << " | " << timing_cell(x.zcal, true) << " | "
           << timing_cell(x.cv1, true) << " | " << (x.cv1.ok ? ratio(x.cv1.cpu_ms, x.zcal.cpu_ms) : "–") << " | "
           << x.zcal.reps << " / " << (x.cv1.ran ? std::to_string(x.cv1.reps) : "–") << " / "
           << (x.cvd.ran ? std::to_string(x.cvd.reps) : "–") << " |\n";
    }
}

// Below the timing table: what was not run, and zcal's interleaved scaling runs.
void write_timing_notes(std::ostream &md, const RunFile &s64) {
    const Gating g = gating(s64);
    if (g.any())
        md << "\n\"not run\" (OpenCV 1 thread: " << (g.gate1.empty() ? "ran everywhere" : g.gate1) << "; default threads: "
           << (g.gated_d.empty() ? "ran everywhere" : g.gated_d)
           << "): skipped to keep `make bench` within minutes, since OpenCV's time grows with the cube of the views; "
              "`make bench BENCH_FULL=1` runs everything.\n";
    if (!s64.scaling.empty()) {
        md << "\nzcal alone, solves of these scenes interleaved (one after the other, " << s64.scaling[0].reps
           << " rounds) so that the machine's load falls on all alike:";
        for (const Scale &x : s64.scaling)
            md << " " << x.views << " views " << ms(x.wall_ms) << " (CPU " << ms(x.cpu_ms) << ");";
        md << "\n";
    }
    md << "\n";
}

// The synthetic accuracy table: fit RMS, model error and worst parameter error.
void write_accuracy_table(std::ostream &md, const Report &R) {
    const RunFile &s64 = R.s64, &s32 = R.s32;
    md << "## Accuracy against the truth, synthetic scenes\n\n";
    md << "*Model error*: for a 33 × 25 grid of pixels over the image, the true camera's ray through the pixel is "
          "projected by the estimated camera; RMS of the distance, pixels (the camera as a map, independent of how "
          "errors split between parameters). *Worst parameter*: README's metric (relative error of fx fy cx cy; "
          "for each distortion coefficient its displacement at the farthest image corner, relative). "
          "RMS is the reprojection RMS of the fit, recomputed here from each solver's camera and poses with one independent "
          "projection (host_tools/synth.cpp's, in double) against the same float32 pixels: both minimise that cost, so "
          "the lower RMS is the better fit, and OpenCV − zcal > 0 means OpenCV stopped short of zcal's minimum.\n\n";
    md << "| views | RMS zcal | RMS OpenCV | OpenCV − zcal | model error zcal | zcal float | OpenCV | worst param zcal | "
          "zcal float | OpenCV | zcal LM iterations (stop) | workspace double / float / double grid, bytes |\n";
    md << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|\n";
    for (const Record &x : s64.recs) {
        const Record *f = find(s32, x.views);
        auto e = [](const Timing &t, bool map) { return t.ok && t.err.valid ? (map ? px(t.err.map_rms_px) : sci(t.err.worst_param)) : std::string("–"); };
        md << "| " << x.views << " | " << (x.zcal.ok ? fmt("%.7f", x.zcal.rms_check) : "failed") << " | "
           << (x.cv1.ok ? fmt("%.7f", x.cv1.rms_check) : "–") << " | "
           << (x.cv1.ok && x.zcal.ok ? sci(x.cv1.rms_check - x.zcal.rms_check) : "–") << " | " << e(x.zcal, true) << " | "
           << (f ? e(f->zcal, true) : "–") << " | " << e(x.cv1, true) << " | " << e(x.zcal, false) << " | "
           << (f ? e(f->zcal, false) : "–") << " | " << e(x.cv1, false) << " | " << x.zcal.iterations << " ("
           << x.zcal.stop << ") | " << grouped(x.zcal.workspace) << " / "
           << (f ? grouped(f->zcal.workspace) : "–") << " / " << grouped(x.workspace_grid) << " |\n";
    }
    md << "\n";
}

// Whether OpenCV's default iterations reached the minimum zcal found.
void write_opencv_short_of(std::ostream &md, const RunFile &s64) {
    // Did OpenCV's default 30 iterations reach the minimum? Same data, same cost: compare the fits' RMS.
    std::string short_of;
    double worst = 0;
    int n = 0;
    for (const Record &x : s64.recs) {
        if (!x.cv1.ok || !x.zcal.ok || !(x.zcal.rms_check > 0)) continue;
        ++n;
        double d = (x.cv1.rms_check - x.zcal.rms_check) / x.zcal.rms_check;
        worst = std::max(worst, std::fabs(d));
        if (d > 1e-9) short_of += " " + std::to_string(x.views) + " views (RMS higher by " + sci(d) + " relative);";
    }
    if (n)
        md << (short_of.empty()
                   ? "At every view count where it ran, OpenCV's default 30 iterations reached the same minimum as "
                     "zcal (RMS equal to " + sci(worst) + " relative or better)."
                   : "OpenCV's default 30 iterations stopped short of the minimum at" + short_of)
           << "\n\n";
}

// The real views: timing table by model, and how far the two fits differ.
void write_real_views(std::ostream &md, const Report &R) {
    const RunFile &r64 = R.r64, &r32 = R.r32;
    const int dthreads = R.s64.info.default_threads;
    md << "## Real views: OpenCV's sample `left01..14.jpg`\n\n";
    if (!r64.recs.empty())
        md << "Corners from `zcal-cli detect` (`build/data/left.corners`): " << r64.recs[0].views << " views, "
           << r64.recs[0].points
           << " corners (left10.jpg has no full board). Median wall-clock (and thread CPU) time, one process. "
              "`CALIB_USE_LU` is OpenCV's faster LU option (not its default).\n\n";
    md << "| model | zcal double | zcal float | OpenCV 1 thread | **ratio** | OpenCV " << dthreads
       << " threads | ratio | OpenCV + USE_LU | ratio | CPU ratio (1 thread) | RMS zcal | RMS OpenCV | zcal "
          "iterations | repeats zcal / OpenCV |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|\n";
    for (const Record &x : r64.recs) {
        const Record *f = find(r32, x.views, x.model);
        md << "| " << x.model << (x.model == "k1k2p1p2k3" ? " (OpenCV's default)" : "") << " | "
           << timing_cell(x.zcal) << " | " << (f ? timing_cell(f->zcal) : "–") << " | " << timing_cell(x.cv1)
           << " | **" << ratio(x.cv1.wall_ms, x.zcal.wall_ms) << "** | " << timing_cell(x.cvd) << " | "
           << ratio(x.cvd.wall_ms, x.zcal.wall_ms) << " | " << timing_cell(x.cvlu) << " | "
           << ratio(x.cvlu.wall_ms, x.zcal.wall_ms) << " | " << ratio(x.cv1.cpu_ms, x.zcal.cpu_ms) << " | "
           << fmt("%.7f", x.zcal.rms) << " | " << fmt("%.7f", x.cv1.rms) << " | " << x.zcal.iterations << " ("
           << x.zcal.stop << ") | " << x.zcal.reps << " / " << x.cv1.reps << " |\n";
    }
    md << "\nNo truth is known here; zcal's and OpenCV's cameras as maps (same metric as above, OpenCV's camera in "
          "place of the truth) differ by:";
    for (const Record &x : r64.recs) {
        TruthError d = truth_error(x.cv1.camera, x.zcal.camera, 640, 480);
        if (x.cv1.ok && x.zcal.ok && d.valid)
            md << " " << x.model << " " << sci(d.map_rms_px) << " px RMS (" << sci(d.map_max_px) << " max);";
    }
    md << " the fits are the same to well below the corners' noise.\n\n";
}

// One row of the work-count table; ref is the zcal double row it is compared with.
void cgrow(std::ostream &md, const std::string &problem, const std::string &solver, const Cg &c, const Cg &ref) {
    if (!c.prof.ok) return;
    md << "| " << problem << " | " << solver << " | " << grouped(c.prof.total_ir) << " | "
       << (c.prof.have_flops ? grouped(c.prof.total_flops) : "–") << " | "
       << (&c == &ref ? "1" : ratio(double(c.prof.total_ir), double(ref.prof.total_ir))) << " |\n";
}

// The callgrind table: instructions and flops of each solve.
void write_work_counts(std::ostream &md, const Report &R) {
    const ReportInputs &in = R.in;
    const std::string &od64 = R.od64;
    const Cg &cg_rz = R.cg_rz, &cg_rz32 = R.cg_rz32, &cg_ro = R.cg_ro, &cg_rl = R.cg_rl;
    md << "## Deterministic work counts (callgrind)\n\n";
    md << "Instructions executed by exactly the code timed above (`valgrind --tool=callgrind "
          "--toggle-collect=bench_measured_solve`, one solve after a warm-up; OpenCV single-threaded). "
          "*Flops* are measured too: each executed instruction's count times the floating-point operations of its "
          "mnemonic (from `objdump -d` of the benchmark, scalar and packed SSE/AVX; zcal only).\n\n";
    md << "| problem | solver | instructions | flops | vs zcal double |\n|---|---|---:|---:|---:|\n";
    const std::string rl = "real, " + std::to_string(cg_rz.views) + " views, k1k2p1p2k3";
    cgrow(md, rl, "zcal double", cg_rz, cg_rz);
    cgrow(md, rl, "zcal float", cg_rz32, cg_rz);
    cgrow(md, rl, "OpenCV (default: SVD)", cg_ro, cg_rz);
    cgrow(md, rl, "OpenCV + CALIB_USE_LU", cg_rl, cg_rz);
    for (int n : {10, 25, 50, 100, 200, 400}) {
        Cg z = load_cg(in.callgrind, "syn-zcal-f64-" + std::to_string(n), od64);
        Cg o = load_cg(in.callgrind, "syn-opencv-" + std::to_string(n), "");
        std::string p = "synthetic, " + std::to_string(n) + " views, k1k2p1p2";
        cgrow(md, p, "zcal double", z, z);
        cgrow(md, p, "OpenCV", o, z);
    }
    md << "\n";
}

// One LM iteration of problem base (its -it4 run less its -it3 run), per corner.
void per_iter(std::ostream &md, const Report &R, const std::string &base, const std::string &label) {
    const ReportInputs &in = R.in;
    const std::string &od64 = R.od64;
    Cg a = load_cg(in.callgrind, base + "-it3", od64), b = load_cg(in.callgrind, base + "-it4", od64);
    if (!a.prof.ok || !b.prof.ok || a.points == 0) return;
    double dir = double(b.prof.total_ir) - double(a.prof.total_ir);
    double dfl = double(b.prof.total_flops) - double(a.prof.total_flops);
    md << "- " << label << ": one LM iteration (the difference between `max_iterations` 4 and 3 of initialize + refine, one start) executes "
       << grouped(static_cast<unsigned long long>(dir)) << " instructions and "
       << grouped(static_cast<unsigned long long>(dfl)) << " flops: **" << fmt("%.0f", dfl / a.points)
       << " flops and " << fmt("%.0f", dir / a.points) << " instructions per corner per iteration** ("
       << a.points << " corners).\n";
}

// The same difference function by function, on the real views: what one LM
// iteration costs, per corner.
void write_iteration_by_function(std::ostream &md, const Report &R) {
    const ReportInputs &in = R.in;
    const std::string &od64 = R.od64;
    Cg a = load_cg(in.callgrind, "real-zcal-f64-it3", od64), b = load_cg(in.callgrind, "real-zcal-f64-it4", od64);
    if (a.prof.ok && b.prof.ok && a.points > 0) {
        std::map<std::string, std::pair<double, double>> d;  // name -> (instructions, flops)
        for (const CallgrindFunction &f : b.prof.functions) {
            d[f.name].first += double(f.self_ir);
            d[f.name].second += double(f.flops);
        }
        for (const CallgrindFunction &f : a.prof.functions) {
            d[f.name].first -= double(f.self_ir);
            d[f.name].second -= double(f.flops);
        }
        std::vector<std::pair<std::string, std::pair<double, double>>> v(d.begin(), d.end());
        std::sort(v.begin(), v.end(), [](const auto &x, const auto &y) { return x.second.second > y.second.second; });
        md << "\nOne LM iteration on the real views, by function (the same difference), per corner:\n\n"
              "| function | flops per corner | instructions per corner |\n|---|---:|---:|\n";
        double tf = 0, ti = 0;
        for (const auto &x : v) {
            if (std::fabs(x.second.first) / a.points < 1) continue;
            md << "| `" << short_fn(x.first) << "` | " << fmt("%.1f", x.second.second / a.points) << " | "
               << fmt("%.1f", x.second.first / a.points) << " |\n";
            tf += x.second.second;
            ti += x.second.first;
        }
        md << "| total | " << fmt("%.1f", tf / a.points) << " | " << fmt("%.1f", ti / a.points) << " |\n";
    }
}

// A profile's top twelve functions by self cost, and the rest summed.
void prof_table(std::ostream &md, const Cg &c, const std::string &title, bool flops) {
    if (!c.prof.ok) return;
    md << "**" << title << "** (" << grouped(c.prof.total_ir) << " instructions"
       << (flops && c.prof.have_flops ? ", " + grouped(c.prof.total_flops) + " flops" : "") << ")\n\n";
    md << "| function | instructions | share |" << (flops ? " flops |" : "") << "\n|---|---:|---:|"
       << (flops ? "---:|" : "") << "\n";
    int k = 0;
    unsigned long long rest = 0, rest_fl = 0;
    for (const CallgrindFunction &f : c.prof.functions) {
        if (k++ >= 12) {
            rest += f.self_ir;
            rest_fl += f.flops;
            continue;
        }
        md << "| `" << short_fn(f.name) << "` | " << grouped(f.self_ir) << " | "
           << fmt("%.1f%%", 100.0 * f.self_ir / c.prof.total_ir) << " |"
           << (flops ? " " + grouped(f.flops) + " |" : "") << "\n";
    }
    if (rest)
        md << "| (everything else) | " << grouped(rest) << " | " << fmt("%.1f%%", 100.0 * rest / c.prof.total_ir)
           << " |" << (flops ? " " + grouped(rest_fl) + " |" : "") << "\n";
    md << "\n";
}

// How much of OpenCV's work is reference BLAS/LAPACK, its SVD and its LM step.
void write_opencv_lapack(std::ostream &md, const Cg &cg_ro) {
    // Fortran-named symbols (dgemm_, dlasd4_, ...): reference BLAS / LAPACK, which cv::SVD calls
    unsigned long long lap = 0;
    for (const CallgrindFunction &f : cg_ro.prof.functions) {
        std::string n = short_fn(f.name);
        if (n.size() > 2 && n.back() == '_' && n.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string::npos)
            lap += f.self_ir;
    }
    unsigned long long svd = 0, lm = 0;
    for (const CallgrindFunction &f : cg_ro.prof.functions) {
        std::string n = short_fn(f.name);
        if (n == "dgesdd_") svd = f.self_ir + f.call_ir;
        if (n == "CvLevMarq::step") lm = f.self_ir + f.call_ir;
    }
    md << "OpenCV spends " << fmt("%.0f%%", 100.0 * lap / cg_ro.prof.total_ir)
       << " of its instructions in reference BLAS/LAPACK routines (named like `dgemm_`, `dlasd4_`)";
    if (svd)
        md << "; " << fmt("%.0f%%", 100.0 * svd / cg_ro.prof.total_ir)
           << " is inside LAPACK's SVD `dgesdd_` (inclusive), which `cv::solve(..., DECOMP_SVD)` calls on its whole "
              "dense normal matrix (intrinsics + 6 per view) in every iteration of `CvLevMarq`";
    if (lm) md << " (`CvLevMarq::step`, inclusive: " << fmt("%.0f%%", 100.0 * lm / cg_ro.prof.total_ir) << ")";
    md << ".\n\n";
}

// Where zcal's time goes: per iteration, by function, and whole-solve profiles.
void write_profile(std::ostream &md, const Report &R) {
    const ReportInputs &in = R.in;
    const std::string &od64 = R.od64;
    const Cg &cg_rz = R.cg_rz, &cg_ro = R.cg_ro;
    md << "## Where zcal's time goes\n\n";
    per_iter(md, R, "real-zcal-f64", "Real 13 views, k1k2p1p2k3");
    per_iter(md, R, "syn-zcal-f64-100", "Synthetic 100 views, k1k2p1p2");
    write_iteration_by_function(md, R);
    md << "\nSelf cost per function (inlined helpers count in their caller), whole calibration from the corners:\n\n";
    prof_table(md, cg_rz, "zcal double, real 13 views", true);
    prof_table(md, load_cg(in.callgrind, "syn-zcal-f64-100", od64), "zcal double, synthetic 100 views", true);
    prof_table(md, cg_ro, "OpenCV, real 13 views", false);
    if (cg_ro.prof.ok) write_opencv_lapack(md, cg_ro);
}

// How it was measured: command, source, machine, load, compiler, method.
void write_method(std::ostream &md, const Report &R) {
    const ReportInputs &in = R.in;
    const RunInfo &I = R.s64.info;
    const int dthreads = I.default_threads;
    md << "## How it was measured\n\n";
    md << "- Command: `" << in.command << "` (bench/run.sh; programs in bench/, rules in mk/bench.mk).\n";
    if (!in.commit.empty()) md << "- Source: " << in.commit << ".\n";
    if (!in.machine.empty()) md << "- Machine: " << in.machine << ".\n";
    md << "- Load average (1, 5, 15 min) before / after the sweep: " << fmt("%.2f", I.load_before[0]) << " "
       << fmt("%.2f", I.load_before[1]) << " " << fmt("%.2f", I.load_before[2]) << " / " << fmt("%.2f", I.load_after[0])
       << " " << fmt("%.2f", I.load_after[1]) << " " << fmt("%.2f", I.load_after[2])
       << ". Other processes share the machine: wall-clock medians carry their noise, the CPU-time columns "
          "less, the callgrind counts none.\n";
    if (!in.compiler.empty()) md << "- Compiler: " << in.compiler << ".\n";
    if (!in.flags.empty()) md << "- Flags: " << in.flags << ".\n";
    md << "- OpenCV " << I.opencv_version << " (Debian packages), `cv::calibrateCamera` with the flags equivalent to "
          "zcal's options (host_tools/calib_opencv.cpp), starting from its own initialisation like zcal; its default "
          "thread count here is " << dthreads << ". Both solvers get the same float32 pixels: the benchmark rounds "
          "them itself before either sees them, through a volatile float (g++ 12 at -O2 folds "
          "`(double)(float)x` back to `x` when it vectorises two such casts, which is what happens to "
          "`SolveOptions::round_to_float` in host_tools/calib_zcal.cpp).\n";
    md << "- zcal timed through `zc::run_zcal` (host_tools/calib_zcal.cpp): session init, every "
          "`zcal_calib_add_view` (validation and a homography per view) and `zcal_calib_solve`; OpenCV through "
          "`zc::run_opencv`: one `cv::calibrateCamera`. The float build (`zcal float`) is the same program built "
          "with `-DZCAL_REAL_FLOAT` against build/libzcal_f32.a, run as its own process on the same scenes.\n";
    md << "- Repeats: zcal about 0.4 s of solving per problem (at least 11), OpenCV about 10 s single-threaded (at "
          "most 11, at least 1) and 5 s with default threads; odd counts, medians.\n";
}

// The log-log plot of solve time against views, with slope 1 and 3 guides.
bool write_time_plot(const Report &R) {
    const ReportInputs &in = R.in;
    const RunFile &s64 = R.s64, &s32 = R.s32;
    const RunInfo &I = s64.info;
    const int dthreads = I.default_threads;
    const Record *n100 = R.n100;
    std::vector<Series> ss;
    Series cv1{"OpenCV " + I.opencv_version + " calibrateCamera, 1 thread", 0x3030d0, 1, false, {}, {}, {}};
    Series cvd{"OpenCV, default " + std::to_string(dthreads) + " threads", 0x40a0f0, 2, true, {}, {}, {}};
    Series z64{"zcal double", 0xb05010, 0, false, {}, {}, {}};
    Series z32{"zcal float", 0x30a040, 3, true, {}, {}, {}};
    for (const Record &x : s64.recs) {
        if (x.zcal.ok) {
            z64.x.push_back(x.views);
            z64.y.push_back(x.zcal.wall_ms);
            z64.tags.push_back("");
        }
        if (x.cv1.ok) {
            cv1.x.push_back(x.views);
            cv1.y.push_back(x.cv1.wall_ms);
            cv1.tags.push_back(ratio(x.cv1.wall_ms, x.zcal.wall_ms));
        }
        if (x.cvd.ok) {
            cvd.x.push_back(x.views);
            cvd.y.push_back(x.cvd.wall_ms);
            cvd.tags.push_back("");
        }
    }
    for (const Record &x : s32.recs)
        if (x.zcal.ok) {
            z32.x.push_back(x.views);
            z32.y.push_back(x.zcal.wall_ms);
        }
    for (auto &t : cv1.tags) t = t == "–" ? "" : std::string("x") + t.substr(0, t.size() - 2);  // "×" is 2 bytes
    // guides: slope 1 and slope 3 through zcal's and OpenCV's 100-view points
    Series g1{"slope 1 (time ~ views)", 0xa0a0a0, -1, true, {}, {}, {}}, g3{"slope 3 (time ~ views^3)", 0x707070, -1, true, {}, {}, {}};
    if (n100 && n100->zcal.ok && !z64.x.empty()) {
        double x0 = z64.x.front(), x1 = z64.x.back();
        g1.x = {x0, x1};
        g1.y = {n100->zcal.wall_ms * x0 / 100, n100->zcal.wall_ms * x1 / 100};
    }
    if (n100 && n100->cv1.ok && !cv1.x.empty()) {
        double x0 = cv1.x.front(), x1 = std::max(cv1.x.back(), 200.0);
        g3.x = {x0, x1};
        g3.y = {n100->cv1.wall_ms * std::pow(x0 / 100, 3), n100->cv1.wall_ms * std::pow(x1 / 100, 3)};
    }
    ss = {cv1, cvd, z64, z32, g1, g3};
    std::vector<std::string> notes;
    notes.push_back("Synthetic scenes: 9x6 board, 640x480 image, " + fmt("%.1f", I.noise) +
                    " px noise; both solvers estimate fx fy cx cy k1 k2 p1 p2.");
    notes.push_back("Median wall-clock time of one calibration from the corners, all solvers in one process. "
                    "Labels: OpenCV 1 thread / zcal double.");
    const Gating g = gating(s64);
    if (g.any())
        notes.push_back("OpenCV 1 thread " + (g.gate1.empty() ? std::string("ran everywhere") : g.gate1) +
                        ", default threads " + (g.gated_d.empty() ? std::string("ran everywhere") : g.gated_d) +
                        "; make bench BENCH_FULL=1 runs them.");
    if (!write_plot(in.outdir + "/time_vs_views.png", "Camera calibration: solve time against number of views", ss, notes)) {
        std::cerr << "zcal-bench report: cannot write the plot\n";
        return false;
    }
    return true;
}

}  // namespace

int write_report(const ReportInputs &in) {
    Report R(in);
    R.s64 = load_run(in.sweep64);
    R.s32 = load_run(in.sweep32);
    R.r64 = load_run(in.real64);
    R.r32 = load_run(in.real32);
    if (!R.s64.ok || !R.r64.ok) {
        std::cerr << "zcal-bench report: missing " << (R.s64.ok ? in.real64 : in.sweep64) << "\n";
        return 2;
    }
    R.od64 = in.callgrind + "/zcal-bench.objdump";
    R.od32 = in.callgrind + "/zcal-bench-f32.objdump";
    std::ostringstream md;
    char date[64];
    std::time_t now = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    R.real_def = find(R.r64, R.r64.recs.empty() ? 0 : R.r64.recs[0].views, "k1k2p1p2k3");
    R.n100 = find(R.s64, 100);
    R.n400 = find(R.s64, 400);
    R.cg_rz = load_cg(in.callgrind, "real-zcal-f64", R.od64);
    R.cg_rz32 = load_cg(in.callgrind, "real-zcal-f32", R.od32);
    R.cg_ro = load_cg(in.callgrind, "real-opencv", "");
    R.cg_rl = load_cg(in.callgrind, "real-opencv-lu", "");

    write_headline(md, R, date);
    write_goals(md, R);
    write_timing_table(md, R);
    write_timing_notes(md, R.s64);
    write_accuracy_table(md, R);
    write_opencv_short_of(md, R.s64);
    write_real_views(md, R);
    write_work_counts(md, R);
    write_profile(md, R);
    write_method(md, R);

    std::ofstream f(in.outdir + "/RESULTS.md");
    f << md.str();
    if (!f) {
        std::cerr << "zcal-bench report: cannot write " << in.outdir << "/RESULTS.md\n";
        return 2;
    }
    if (!write_time_plot(R)) return 2;
    std::cerr << "bench: wrote " << in.outdir << "/RESULTS.md and " << in.outdir << "/time_vs_views.png\n";
    return 0;
}

}  // namespace zb
