// zcal-bench: zcal against cv::calibrateCamera, timed side by side in one
// process. Shared declarations of the measuring side (measure.cpp),
// the report (report.cpp) and the plot (plot.cpp).
//
// The solvers are run through host_tools' own wrappers (zc::run_zcal,
// zc::run_opencv), which time the calibration alone: for zcal session init,
// every zcal_calib_add_view (homography per view) and zcal_calib_solve; for
// OpenCV one cv::calibrateCamera call, which likewise starts from the corners.
#ifndef ZCAL_BENCH_HPP
#define ZCAL_BENCH_HPP

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib.hpp"
#include "corners.hpp"

namespace zb {

// Accuracy of an estimate against the true camera.
struct TruthError {
    bool valid = false;
    // Worst parameter error, the metric of README.md / test_calib: relative to
    // the true value for fx fy cx cy, and for each distortion coefficient its
    // effect on the relative displacement of the farthest image corner
    // (|dk1| r^2, |dk2| r^4, |dp1| r, |dp2| r, |dk3| r^6).
    double worst_param = 0;
    double focal_rel = 0;   // max |dfx|/fx, |dfy|/fy
    double pp_px = 0;       // max |dcx|, |dcy|, pixels
    // The camera as a map: for a 33 x 25 grid of pixels over the image, the
    // true ray through each pixel re-projected by the estimate; distance to
    // the pixel. RMS and max, pixels. Independent of the parameterisation.
    double map_rms_px = 0, map_max_px = 0;
};

// One solver on one problem, repeated.
struct Timing {
    bool ran = false;          // false: not run (gated), see note
    std::string note;          // why not run, or the failure
    bool ok = false;
    int reps = 0;
    int threads = 0;           // OpenCV: cv::getNumThreads() during the runs
    double wall_ms = 0;        // median wall-clock time of one solve
    double cpu_ms = 0;         // median CPU time of the calling thread (single-threaded runs)
    double min_wall_ms = 0, max_wall_ms = 0;
    std::vector<double> walls;  // every repeat, ms
    double rms = 0;            // px, as the solver reports it
    double rms_check = 0;      // px, recomputed here (zc::project, double) from the returned camera and poses
    unsigned iterations = 0;   // zcal only
    std::string stop;          // zcal only
    std::size_t workspace = 0; // zcal only, bytes
    zc::Camera camera;
    TruthError err;
};

// One problem (a number of views), every solver.
struct Record {
    std::string label;         // "synthetic" or the corner file name
    std::string model;         // k1k2p1p2, k1k2p1p2k3
    int views = 0, points = 0;
    bool have_truth = false;
    Timing zcal;               // this build's zcal (double or float)
    Timing cv1;                // OpenCV, cv::setNumThreads(1), default TermCriteria
    Timing cvd;                // OpenCV, its default number of threads
    Timing cvlu;               // OpenCV with CALIB_USE_LU, 1 thread (real data only)
    std::size_t workspace_grid = 0;  // ZCAL_WORKSPACE_BYTES_GRID for this problem
};

struct RunInfo {
    std::string precision;     // "double" / "float"
    std::string opencv_version;
    int default_threads = 0;
    double noise = 0;
    unsigned long long seed = 0;
    std::string lens;
    int cv_term_count = 30;
    double load_before[3] = {0, 0, 0}, load_after[3] = {0, 0, 0};
    double seconds = 0;
};

nlohmann::json to_json(const Record &r);
nlohmann::json to_json(const RunInfo &r);
Record record_from_json(const nlohmann::json &j);
RunInfo runinfo_from_json(const nlohmann::json &j);

// sqrt(sum |e|^2 / N) of a result over the views it used, from its camera and
// poses, against the pixels of set (which the caller has float32-rounded).
double independent_rms(const zc::CornerSet &set, const zc::CalibResult &r);

TruthError truth_error(const zc::Camera &truth, const zc::Camera &est, int width, int height);

bool load_corner_file(const std::string &path, zc::CornerSet *set, std::string *err);

// Pixels rounded to float32 in place: what cv::calibrateCamera works on, so
// that both solvers get exactly the same numbers.
void round_to_float32(zc::CornerSet *set);

// callgrind.cpp: a callgrind output file (optionally with --dump-instr=yes
// and `objdump -d` of the program, for the executed floating-point operations).
struct CallgrindFunction {
    std::string name;
    unsigned long long self_ir = 0, flops = 0;
    unsigned long long call_ir = 0;  // instructions in the calls it makes (inclusive = self_ir + call_ir)
};
struct CallgrindProfile {
    bool ok = false, instr_level = false, have_flops = false;
    unsigned long long total_ir = 0, total_flops = 0;
    std::vector<CallgrindFunction> functions;  // by self Ir, largest first
};
CallgrindProfile read_callgrind(const std::string &out_path, const std::string &objdump_path);

// report.cpp: RESULTS.md from the JSON files of one run.
struct ReportInputs {
    std::string sweep64, sweep32, real64, real32, callgrind, outdir, command;
    std::string machine, compiler, commit, flags;
    bool full = false;
};
int write_report(const ReportInputs &in);

// plot.cpp: log-log PNG of solve time against views.
struct Series {
    std::string name;
    unsigned bgr = 0;         // 0xBBGGRR
    int marker = 0;           // 0 circle, 1 square, 2 triangle, 3 diamond
    bool dashed = false;
    std::vector<double> x, y; // views, ms
    std::vector<std::string> tags;  // text beside each point ("" for none)
};
bool write_plot(const std::string &path, const std::string &title, const std::vector<Series> &series,
                const std::vector<std::string> &footnotes);

}  // namespace zb

#endif
