// zcal-cli: detect, calibrate, compare, synth, undistort, pose, board (docs/DESIGN.md section 5;
// ChArUco boards and the board command: docs/CHARUCO.md).
//
// Exit status: 0 success, 1 compare, pose or undistort --check found zcal and
// OpenCV apart, 2 bad input
// (arguments, unreadable or malformed files) or an output that cannot be
// written, 3 a calibration failed (too few usable views, the solver gave up,
// or compare could not run OpenCV, or pose solved no view: no verdict).
// kRulesHelp says it for users.
#include <algorithm>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/logger.hpp>

#include "board.hpp"
#include "calib.hpp"
#include "charuco.hpp"
#include "corners.hpp"
#include "detect.hpp"
#include "io.hpp"
#include "plots.hpp"
#include "pose.hpp"
#include "report.hpp"
#include "synth.hpp"
#include "undistort.hpp"

namespace {

constexpr int kExitOk = 0, kExitDisagree = 1, kExitBadInput = 2, kExitCalibFailed = 3;

const char *kFormatHelp = R"(Corner file (one point per line; '#' starts a comment line):
  image_size W H              once, before the first point
  <view> <X> <Y> <u> <v>      X Y: board plane (Z = 0), u v: pixels, (0,0) = centre of
                              the top-left pixel; the lines of one view are contiguous
Accepted ranges (anything else refuses the whole file, exit 2, naming the line):
  W, H integers in 1..65535; |X|, |Y| <= 1e6 board units;
  -0.5 <= u <= W-0.5 and -0.5 <= v <= H-0.5 (the image's pixel area, no margin);
  finite decimal numbers only (no NaN/Inf/hex); lines <= 1024 characters of printable
  ASCII (UTF-8 allowed in comments), ending in LF, CRLF or CR (mixed too);
  view names 1..255 characters of [A-Za-z0-9._/-]; at most 65535 views and 65535
  points per view.
Views the library refuses on their own (fewer than 4 points, duplicate or collinear
points, no homography) are reported by name and left out.
)";

const char *kRulesHelp = R"(Inputs: a file, '-' (stdin), a FIFO or a character device, read as a stream of at
  most 1 GiB (the environment variable ZCAL_CLI_MAX_INPUT_BYTES=N lowers the limit);
  reading stops at the first bad line. An empty input, a directory, a block device
  or a socket is refused, named as what it is (exit 2).
Outputs (-o, --ros, --plots, --draw): all or nothing. Each file is written to a
  temporary file in its folder, every write checked, and renamed over its target
  only once every output of the command, stdout included, is complete; if one fails,
  none is written (exit 2). An existing device or FIFO given as an output (/dev/null)
  is written directly, every write checked. A failed write to stdout exits 2.
Exit status:
  0 ok (undistort: also when part of the picture lies beyond the lens's valid radius;
    stderr says how much, drawn black)
  1 compare, pose, undistort --check: zcal and OpenCV disagree: a difference beyond its
    tolerance, or a number OpenCV gives as NaN or inf (printed as n/a, never taken as
    agreement); undistort still writes its image
  2 bad input (arguments; an unreadable, empty or malformed input; undistort with no
    pixel of the image within the valid radius) or an output that cannot be written
  3 a calibration failed; compare: also when OpenCV was not run because the input is
    too large for its dense solver (no verdict); pose: no view could be solved)";

const char *kDetectHelp = R"(detect: images that cannot be used are skipped, each named with the reason (no
  board; a view refused for merged corners or grid order; unreadable; of another size
  than most readable images, or than --size), and the corner file is written for the
  rest. The last line on stderr says what was written where, or that nothing was.
detect exit status:
  0 a corner file was written, also when some images were skipped
  2 bad arguments; with --strict, an image that cannot be read or is of another size
    (nothing written); an output that cannot be written
  3 no image gave a usable board (nothing written)
)";

bool g_stdout_failed = false;  // reported once

// Flush stdout; report its failure once.
bool stdout_ok() {
    if (g_stdout_failed) return false;
    std::string err;
    if (zc::flush_stdout(&err)) return true;
    g_stdout_failed = true;
    std::cerr << "zcal-cli: " << err << "\n";
    return false;
}

// An output failed: nothing is written.
int output_failed(zc::OutputFiles &out, const std::string &err, bool files) {
    if (!err.empty()) std::cerr << "zcal-cli: " << err << "\n";
    out.discard();
    if (files) std::cerr << "zcal-cli: no output file written (the outputs of a command are all or nothing)\n";
    return kExitBadInput;
}

// Stdout first (flushed, checked), then the files into place; the "wrote" lines last.
int finish_outputs(zc::OutputFiles &out, const char *who, const std::vector<std::string> &announce) {
    bool files = !out.targets().empty();
    if (!stdout_ok()) return output_failed(out, "", files);
    std::string err;
    if (!out.commit(&err)) return output_failed(out, err, files);
    for (const std::string &a : announce) std::cerr << who << ": wrote " << a << "\n";
    return kExitOk;
}

// Stage the data made for path; made false: *err says why it could not be made.
template <class Data>
bool stage(zc::OutputFiles &out, const std::string &path, bool made, const Data &data, std::string *err) {
    if (!made) {
        *err = "cannot make " + path + ": " + *err;
        return false;
    }
    return out.add(path, data.data(), data.size(), err);
}

// The corner file, streamed through the parser: refused at its first bad line
// (or byte), with no more of it read.
bool load_corners(const std::string &path, zc::CornerSet *set) {
    zc::CornerParser parser;
    std::size_t bytes = 0;
    std::string err;
    auto sink = [&](const char *d, std::size_t n) { return parser.feed(d, n); };
    zc::ReadResult r = zc::read_input(path, sink, &bytes, &err);
    if (r == zc::ReadResult::Failed) {
        std::cerr << "zcal-cli: " << err << "\n";
        return false;
    }
    if (r == zc::ReadResult::Done && bytes == 0) {
        std::cerr << "zcal-cli: " << zc::input_name(path) << ": empty input (0 bytes), not a corner file; file refused\n";
        return false;
    }
    if (r == zc::ReadResult::Done && parser.finish(set)) return true;
    const zc::ParseError &pe = parser.error();
    std::cerr << "zcal-cli: " << path;
    if (pe.line) std::cerr << ":" << pe.line;
    std::cerr << ": " << pe.message << "; file refused\n";
    return false;
}

bool parse_pair(const std::string &s, int *a, int *b, int lo, int hi) {
    int x = 0, y = 0;
    char sep = 0, extra = 0;
    if (std::sscanf(s.c_str(), "%d%c%d%c", &x, &sep, &y, &extra) != 3 || (sep != 'x' && sep != 'X')) return false;
    if (x < lo || x > hi || y < lo || y > hi) return false;
    *a = x;
    *b = y;
    return true;
}

bool parse_list(const std::string &s, std::vector<double> *out) {
    out->clear();
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) {
        char *end = nullptr;
        double d = std::strtod(item.c_str(), &end);
        if (item.empty() || *end != '\0' || !std::isfinite(d)) return false;
        out->push_back(d);
    }
    return true;
}

struct Common {
    std::string corners;
    std::string dist = "k1k2p1p2k3";
    zc::SolveOptions opt;
    bool json = false;
};

void add_common(CLI::App *c, Common *o) {
    c->add_option("CORNERS", o->corners, "corner file ('-' for stdin)")->required();
    c->add_option("--dist", o->dist, "distortion terms: none|k1|k1k2|k1k2p1p2|k1k2p1p2k3")
        ->capture_default_str()
        ->check(CLI::IsMember({"none", "k1", "k1k2", "k1k2p1p2", "k1k2p1p2k3"}));
    c->add_flag("--skew", o->opt.skew, "estimate skew (Zhang's gamma; OpenCV cannot)");
    c->add_flag("--fix-aspect", o->opt.fix_aspect, "keep fx/fy = 1");
    c->add_flag("--fix-principal-point", o->opt.fix_principal_point, "keep cx, cy at the image centre");
    c->add_flag("--robust", o->opt.robust, "reject outlier points and views, then re-solve");
    c->add_flag("--no-dist-check", o->opt.no_dist_check,
                "accept a distortion that folds before the image corners (ZCAL_FLAG_NO_DIST_CHECK)");
    c->add_option("--repeat", o->opt.repeat, "solve N times, report the median solve time")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    c->add_option("--max-iter", o->opt.max_iterations, "zcal LM iteration bound (default: the library's)")
        ->check(CLI::Range(1, 1000));
    c->add_flag("--json", o->json, "one JSON object on stdout instead of the table");
}

// --dist was checked by CLI11 (IsMember), so the name is always known.
void finish_common(Common *o) { zc::dist_from_name(o->dist, &o->opt.dist); }

struct CalibrateOutputs {
    std::string yml, ros, plots, images;
    bool any() const { return !yml.empty() || !ros.empty() || !plots.empty(); }
};

// The three pictures of --plots, staged into out.
bool stage_plots(zc::OutputFiles &out, const zc::CornerSet &set, const zc::CalibResult &r, const Common &o,
                 const CalibrateOutputs &w, std::vector<std::string> *announce, std::string *err) {
    if (!out.make_dir(w.plots, err)) return false;
    const std::string model = r.solver + ", " + zc::dist_name(o.opt.dist);
    const std::string p1 = w.plots + "/rms_per_view.png", p2 = w.plots + "/residuals.png",
                      p3 = w.plots + "/distortion.png";
    zc::ImageBytes png;
    if (!stage(out, p1, zc::plot_view_rms(r, model + ": " + o.corners, &png, err), png, err) ||
        !stage(out, p2, zc::plot_residuals(set, r, w.images, &png, err), png, err) ||
        !stage(out, p3, zc::plot_distortion(r.camera, set.width, set.height, "distortion field, " + model, &png, err),
               png, err))
        return false;
    announce->insert(announce->end(), {p1, p2, p3});
    return true;
}

bool stage_calibration(zc::OutputFiles &out, const zc::CornerSet &set, const zc::CalibResult &r,
                       const zc::RunInfo &info, const Common &o, const CalibrateOutputs &w,
                       std::vector<std::string> *announce, std::string *err) {
    std::string text;
    if (!w.yml.empty()) {
        if (!stage(out, w.yml, zc::opencv_yaml_text(r, info, &text, err), text, err)) return false;
        announce->push_back(w.yml);
    }
    if (!w.ros.empty()) {
        if (!stage(out, w.ros, zc::ros_yaml_text(r, info, "zcal", &text, err), text, err)) return false;
        announce->push_back(w.ros);
    }
    return w.plots.empty() || stage_plots(out, set, r, o, w, announce, err);
}

int cmd_calibrate(Common &o, const CalibrateOutputs &w) {
    finish_common(&o);
    zc::CornerSet set;
    if (!load_corners(o.corners, &set)) return kExitBadInput;
    zc::RunInfo info{o.corners, &set, o.opt};
    zc::CalibResult r = zc::run_zcal(set, o.opt);
    if (r.ok) zc::flag_views(set, &r);
    if (o.json) zc::print_refused(std::cerr, r);  // the table lists them itself
    if (o.json) zc::print_flags(std::cerr, r);
    if (o.json)
        std::cout << zc::result_json(r, info, false).dump(2) << "\n";
    else
        zc::print_calibration(std::cout, r, info);
    if (!r.ok) {
        std::cerr << "zcal-cli: calibration failed: " << r.status << " (" << r.status_message << ")\n";
        if (w.any()) std::cerr << "zcal-cli: no output file written\n";
        return kExitCalibFailed;
    }
    zc::OutputFiles out;
    std::vector<std::string> announce;
    std::string err;
    if (!stage_calibration(out, set, r, info, o, w, &announce, &err)) return output_failed(out, err, true);
    return finish_outputs(out, "zcal-cli", announce);
}

int cmd_compare(Common &o, int cv_iter) {
    finish_common(&o);
    o.opt.round_to_float = true;
    o.opt.cv_max_iterations = cv_iter;
    zc::CornerSet set;
    if (!load_corners(o.corners, &set)) return kExitBadInput;
    zc::RunInfo info{o.corners, &set, o.opt};
    zc::Comparison c;
    c.tol = zc::tolerances_for_build();
    c.default_threads = cv::getNumThreads();
    c.zcal = zc::run_zcal(set, o.opt);
    if (c.zcal.ok) zc::flag_views(set, &c.zcal);
    if (o.json) zc::print_refused(std::cerr, c.zcal);  // the table lists them itself
    zc::print_flags(std::cerr, c.zcal);
    // OpenCV gets the views zcal accepted; after a robust solve, only the points
    // zcal kept (OpenCV has no outlier rejection of its own).
    zc::CornerSet cv_set;
    std::vector<std::size_t> cv_views;
    if (c.zcal.ok && o.opt.robust) {
        cv_set = zc::kept_points(set, c.zcal);
        for (std::size_t k = 0; k < cv_set.views.size(); ++k) cv_views.push_back(k);
    } else {
        cv_set = set;
        cv_views = c.zcal.used_index;
    }
    if (!cv_views.empty()) {
        c.opencv = zc::run_opencv(cv_set, cv_views, o.opt, 1);  // for reference only when zcal failed
        if (c.zcal.ok && c.opencv.status != zc::kStatusTooLargeForOpenCv) {
            if (c.default_threads > 1) c.opencv_mt = zc::run_opencv(cv_set, cv_views, o.opt, c.default_threads);
            c.opencv_lu = zc::run_opencv(cv_set, cv_views, o.opt, 1, true);
        }
    }
    zc::judge(&c, o.opt);
    if (o.json)
        std::cout << zc::comparison_json(c, info).dump(2) << "\n";
    else
        zc::print_comparison(std::cout, c, info);
    if (!c.zcal.ok) {
        std::cerr << "zcal-cli: zcal calibration failed: " << c.zcal.status << "\n";
        return kExitCalibFailed;
    }
    if (c.opencv_not_run) {
        std::cerr << "zcal-cli: " << c.not_judged_why << "; no verdict (exit 3)\n";
        return kExitCalibFailed;
    }
    if (c.judged && !c.agree) {
        std::cerr << "zcal-cli: zcal and OpenCV disagree";
        for (const std::string &f : c.failures) std::cerr << "; " << f;
        std::cerr << "\n";
        return kExitDisagree;
    }
    return kExitOk;
}

// A corner file staged in out, or written to stdout when path is empty.
bool corner_output(zc::OutputFiles &out, const std::string &path, const zc::CornerSet &set,
                   const std::vector<std::string> &comments, int decimals, std::string *err) {
    if (path.empty()) {
        zc::write_corners(std::cout, set, comments, decimals);  // checked by finish_outputs
        return true;
    }
    std::ostringstream os;
    zc::write_corners(os, set, comments, decimals);
    return out.add(path, os.str(), err);
}

// What detect left out, after the progress lines: each image named with why.
void report_detect(const zc::DetectReport &rep, std::size_t kept) {
    std::cerr << "detect: board found and kept in " << kept << " of " << rep.images << " images";
    const std::size_t left_out = rep.unreadable.size() + rep.other_size.size();
    if (left_out + rep.refused.size() > 0)
        std::cerr << " (" << rep.skipped.size() << " without a board, " << rep.refused.size() << " refused, "
                  << rep.unreadable.size() << " unreadable, " << rep.other_size.size() << " of another size)";
    std::cerr << "\n";
    for (const std::string &s : rep.skipped) std::cerr << "detect: skipped " << s << "\n";
    for (const std::string &s : rep.refused) std::cerr << "detect: warning: view refused: " << s << "\n";
    for (const std::string &s : rep.unreadable) std::cerr << "detect: warning: cannot read " << s << " (skipped)\n";
    for (const std::string &s : rep.other_size) std::cerr << "detect: warning: image of another size: " << s << " (skipped)\n";
    for (const std::string &s : rep.draw_failed) std::cerr << "detect: " << s << "\n";
}

// "auto" (0) or a half side 2..50.
bool parse_subpix(const std::string &s, int *w) {
    if (s == "auto") {
        *w = 0;
        return true;
    }
    char *end = nullptr;
    long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || v < 2 || v > 50) return false;
    *w = static_cast<int>(v);
    return true;
}

// The arguments of detect, as CLI11 fills them.
struct DetectArgs {
    std::string pattern = "9x6", draw_dir, out, detector = "classic", subpix = "auto", size;
    bool strict = false;
    std::vector<std::string> images;
    zc::DetectOptions opt;
    zc::CharucoSpec charuco;           // opt.charuco points here for a charuco: pattern
    CLI::Option *square_opt = nullptr;  // --square, to tell it given from its default
};

// The options of detect that need more than CLI11's checks; false (message printed) when bad.
bool detect_options(DetectArgs &a) {
    zc::DetectOptions &d = a.opt;
    std::string err;
    if (zc::is_charuco_pattern(a.pattern)) {
        if (!zc::parse_charuco(a.pattern, &a.charuco, &err)) {
            std::cerr << "zcal-cli: --pattern " << err << "\n";
            return false;
        }
        if (a.square_opt->count() > 0 || a.detector != "classic" || a.subpix != "auto" || d.larger) {
            std::cerr << "zcal-cli: --square, --detector, --subpix-win and --larger are for chessboards; a ChArUco "
                         "pattern gives its own square side and the ChArUco detection sizes its own refinement windows\n";
            return false;
        }
        d.charuco = &a.charuco;
    } else if (!parse_pair(a.pattern, &d.cols, &d.rows, 3, 200)) {
        std::cerr << "zcal-cli: --pattern must be CxR with 3..200 inner corners each (OpenCV's detectors need 3), "
                     "e.g. 9x6, or "
                     "charuco:COLSxROWS:SQUARE:MARKER:DICT\n";
        return false;
    }
    if (d.charuco == nullptr && (std::max(d.cols, d.rows) - 1) * d.square > zc::kMaxBoardCoord) {
        std::cerr << "zcal-cli: --square " << zc::format_shortest(d.square) << " with --pattern " << a.pattern
                  << " puts corners beyond the corner file's 1e6 board units; take a smaller unit\n";
        return false;
    }
    if (!parse_subpix(a.subpix, &d.subpix_window)) {
        std::cerr << "zcal-cli: --subpix-win must be auto or a half side 2..50, not '" << a.subpix << "'\n";
        return false;
    }
    if (!a.size.empty() && !parse_pair(a.size, &d.width, &d.height, 1, 65535)) {
        std::cerr << "zcal-cli: --size must be WxH with 1..65535 pixels each, e.g. 1280x720\n";
        return false;
    }
    d.sector_based = a.detector == "sb";
    if (d.sector_based && a.subpix != "auto") {
        std::cerr << "zcal-cli: --subpix-win is for the classic detector; findChessboardCornersSB (--detector sb) "
                     "refines its corners itself\n";
        return false;
    }
    if (d.larger && !d.sector_based) {
        std::cerr << "zcal-cli: --larger needs --detector sb (findChessboardCornersSB's CALIB_CB_LARGER)\n";
        return false;
    }
    return true;
}

int cmd_detect(DetectArgs &a) {
    if (!detect_options(a)) return kExitBadInput;
    const bool files = !a.draw_dir.empty() || !a.out.empty();
    const std::string dest = a.out.empty() ? std::string("stdout") : a.out;
    zc::OutputFiles out;
    std::string err;
    if (!a.draw_dir.empty() && !out.make_dir(a.draw_dir, &err)) return output_failed(out, err, files);
    zc::DetectOptions &dopt = a.opt;
    dopt.draw_dir = a.draw_dir;
    dopt.drawings = &out;
    zc::DetectReport rep;
    zc::CornerSet set = zc::detect_boards(a.images, dopt, &rep);
    report_detect(rep, set.views.size());
    if (!rep.draw_failed.empty()) return output_failed(out, "", files);
    const std::size_t left_out = rep.unreadable.size() + rep.other_size.size();
    if (a.strict && left_out > 0) {
        std::cerr << "zcal-cli: detect: nothing written: --strict, and " << left_out
                  << " image(s) could not be read or are of another size\n";
        out.discard();
        return kExitBadInput;
    }
    if (set.views.empty()) {
        std::cerr << "zcal-cli: detect: nothing written: no usable board in any of the " << rep.images << " images\n";
        out.discard();
        return kExitCalibFailed;
    }
    std::string sub = dopt.subpix_window > 0 ? "cornerSubPix window " + std::to_string(dopt.subpix_window)
                                             : "cornerSubPix window auto (" + zc::format_shortest(zc::kSubpixFraction) +
                                                   " x neighbour distance, 2.." + std::to_string(dopt.subpix_max) + ")";
    std::vector<std::string> comments = {
        std::string("zcal-cli detect: ") +
            (dopt.sector_based ? std::string(dopt.larger ? "findChessboardCornersSB, CALIB_CB_LARGER" : "findChessboardCornersSB")
                               : "findChessboardCorners + " + sub) +
            ", pattern " + a.pattern + ", square " + zc::format_shortest(dopt.square),
        "<view> <X> <Y> <u> <v>"};
    if (dopt.charuco != nullptr)
        comments[0] = "zcal-cli detect: ChArUco (detectMarkers, refineDetectedMarkers, interpolateCornersCharuco), pattern " +
                      zc::charuco_name(a.charuco) + ", corner k at ((k % " + std::to_string(a.charuco.squares_x - 1) +
                      ") * " + zc::format_shortest(a.charuco.square) + ", (k / " + std::to_string(a.charuco.squares_x - 1) +
                      ") * " + zc::format_shortest(a.charuco.square) + ")";
    std::vector<std::string> announce;
    if (!a.draw_dir.empty()) announce.push_back(std::to_string(rep.images - left_out - rep.skipped.size()) + " pictures into " + a.draw_dir);
    announce.push_back(std::to_string(set.views.size()) + " views (" + std::to_string(rep.corners) + " corners) to " + dest);
    if (!corner_output(out, a.out, set, comments, zc::kPixelsFloat, &err)) return output_failed(out, err, files);
    int rc = finish_outputs(out, "detect", announce);
    if (rc != kExitOk) std::cerr << "zcal-cli: detect: nothing written to " << dest << "\n";
    return rc;
}

int cmd_synth(zc::SynthOptions sopt, const std::string &board, const std::string &size, const std::string &lens,
              const std::string &cam_s, const std::string &dist_s, const std::string &syn_out) {
    if (!parse_pair(board, &sopt.cols, &sopt.rows, 2, 200) || !parse_pair(size, &sopt.width, &sopt.height, 16, 65535)) {
        std::cerr << "zcal-cli: --board CxR (2..200) and --size WxH (16..65535)\n";
        return kExitBadInput;
    }
    if (!zc::lens_preset(lens, sopt.width, sopt.height, &sopt.camera)) {
        std::cerr << "zcal-cli: unknown --lens " << lens << " (" << zc::lens_preset_names() << ")\n";
        return kExitBadInput;
    }
    std::vector<double> v;
    if (!cam_s.empty()) {
        if (!parse_list(cam_s, &v) || (v.size() != 4 && v.size() != 5) || !(v[0] > 0) || !(v[1] > 0)) {
            std::cerr << "zcal-cli: --camera fx,fy,cx,cy[,skew] with positive focal lengths\n";
            return kExitBadInput;
        }
        sopt.camera.fx = v[0];
        sopt.camera.fy = v[1];
        sopt.camera.cx = v[2];
        sopt.camera.cy = v[3];
        sopt.camera.skew = v.size() == 5 ? v[4] : 0.0;
    }
    if (!dist_s.empty()) {
        if (!parse_list(dist_s, &v) || v.empty() || v.size() > 5) {
            std::cerr << "zcal-cli: --dist k1[,k2[,p1,p2[,k3]]]\n";
            return kExitBadInput;
        }
        sopt.camera.dist = {};
        for (std::size_t i = 0; i < v.size(); ++i) sopt.camera.dist[i] = v[i];
    }
    zc::CornerSet set;
    std::vector<zc::SynthView> poses;
    std::string err;
    if (!zc::synthesize(sopt, &set, &poses, &err)) {
        std::cerr << "zcal-cli: synth: " << err << "\n";
        return kExitBadInput;
    }
    const zc::Camera &c = sopt.camera;
    std::vector<std::string> comments;
    comments.push_back("zcal-cli synth: seed " + std::to_string(sopt.seed) + ", views " + std::to_string(sopt.views) +
                       ", noise " + zc::format_shortest(sopt.noise) + " px, board " + board + ", square " +
                       zc::format_shortest(sopt.square) + ", lens " + lens + ", outliers " + std::to_string(sopt.outliers));
    std::string t = "truth fx fy cx cy skew k1 k2 p1 p2 k3:";
    for (double d : {c.fx, c.fy, c.cx, c.cy, c.skew, c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]})
        t += " " + zc::format_shortest(d);
    comments.push_back(t);
    for (std::size_t k = 0; k < poses.size(); ++k) {
        std::string p = "truth pose " + set.views[k].name + " rvec";
        for (double d : poses[k].rvec) p += " " + zc::format_shortest(d);
        p += " tvec";
        for (double d : poses[k].tvec) p += " " + zc::format_shortest(d);
        comments.push_back(p);
    }
    zc::OutputFiles out;
    if (!corner_output(out, syn_out, set, comments, zc::kPixelsShortest, &err)) return output_failed(out, err, true);
    return finish_outputs(out, "synth", {});
}

// The image format follows the output's extension; PNG when it has none.
std::string image_ext(const std::string &path) {
    std::size_t slash = path.find_last_of('/'), dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash) || dot + 1 == path.size())
        return ".png";
    return path.substr(dot);
}

// How much of the picture lies beyond the valid radius, and where that radius comes from.
void report_radius(const zc::UndistortStats &st, const std::string &cam_path, const zc::Camera &cam) {
    if (st.beyond == 0) return;
    char b[320];
    std::snprintf(b, sizeof b, "%.2f%% of the output lies beyond the lens's valid radius %.4f (normalised, %.1f px "
                               "from the principal point), drawn black; the radius is ",
                  100.0 * st.beyond / st.pixels, st.radius, st.radius_px);
    std::string from = cam_path + "'s valid_radius";
    if (!st.file_radius_used) {
        char v[64];
        std::snprintf(v, sizeof v, "%.6g", cam.valid_radius);
        from = "where the coefficients fold (" +
               (cam.valid_radius > 0 ? cam_path + "'s valid_radius " + v + " lies beyond it)"
                                     : cam_path + " has no valid_radius)");
    }
    std::cerr << "zcal-cli: undistort: " << b << from << "\n";
}

// The arguments of undistort, as CLI11 fills them.
struct UndistortArgs {
    std::string camera, in, out;
    zc::UndistortOptions opt;
    bool json = false;
};

int cmd_undistort(UndistortArgs &a, bool alpha_given) {
    zc::Camera cam;
    int w = 0, h = 0;
    std::string err;
    if (!zc::read_opencv_yaml(a.camera, &cam, &w, &h, &err)) {
        std::cerr << "zcal-cli: undistort: " << err << "\n";
        return kExitBadInput;
    }
    std::cerr << "zcal-cli: camera from " << a.camera << ": fx fy cx cy skew k1 k2 p1 p2 k3 =";
    for (double d : {cam.fx, cam.fy, cam.cx, cam.cy, cam.skew, cam.dist[0], cam.dist[1], cam.dist[2], cam.dist[3], cam.dist[4]})
        std::cerr << " " << zc::format_shortest(d);
    std::cerr << "\n";
    a.opt.have_alpha = alpha_given;
    zc::ImageBytes img;
    zc::UndistortStats st;
    zc::UndistortCheck chk;
    if (!zc::undistort_image(a.in, cam, w, h, image_ext(a.out), a.opt, &img, &st, &chk, &err)) {
        std::cerr << "zcal-cli: undistort: " << err << "\n";
        std::cerr << "zcal-cli: no output file written\n";
        return kExitBadInput;
    }
    const zc::Camera &n = st.new_cam;
    char b[256];
    std::snprintf(b, sizeof b, "fx %.4f fy %.4f cx %.4f cy %.4f", n.fx, n.fy, n.cx, n.cy);
    std::cerr << "zcal-cli: undistort: output camera " << b;
    if (alpha_given)
        std::cerr << " (zcal_undistort_new_camera, alpha " << zc::format_shortest(a.opt.alpha) << "; valid pixels x "
                  << st.valid_rect[0] << " y " << st.valid_rect[1] << ", " << st.valid_rect[2] << "x"
                  << st.valid_rect[3] << ")";
    else
        std::cerr << " (the calibrated camera's, without skew)";
    std::cerr << "; map step " << st.step << " px\n";
    report_radius(st, a.camera, cam);
    if (a.json)
        std::cout << zc::undistort_json(st, chk).dump(2) << "\n";
    else if (chk.run)
        zc::print_undistort_check(std::cout, st, chk);
    zc::OutputFiles out;
    if (!out.add(a.out, img.data(), img.size(), &err)) return output_failed(out, err, true);
    int rc = finish_outputs(out, "zcal-cli", {a.out});
    if (rc == kExitOk && chk.judged && !chk.agree) {
        std::cerr << "zcal-cli: undistort --check: zcal and OpenCV disagree";
        for (const std::string &f : chk.failures) std::cerr << "; " << f;
        std::cerr << "\n";
        return kExitDisagree;
    }
    return rc;
}

// The arguments of pose, as CLI11 fills them.
struct PoseArgs {
    std::string camera, corners;
    bool json = false;
};

int cmd_pose(const PoseArgs &a) {
    zc::PoseReport rep;
    int w = 0, h = 0;
    std::string err;
    if (!zc::read_opencv_yaml(a.camera, &rep.cam, &w, &h, &err)) {
        std::cerr << "zcal-cli: pose: " << err << "\n";
        return kExitBadInput;
    }
    zc::CornerSet set;
    if (!load_corners(a.corners, &set)) return kExitBadInput;
    if (w > 0 && h > 0 && (set.width != w || set.height != h)) {
        std::cerr << "zcal-cli: pose: " << zc::input_name(a.corners) << " is for " << set.width << "x" << set.height
                  << " images, the calibration " << a.camera << " for " << w << "x" << h << "\n";
        return kExitBadInput;
    }
    rep.camera_path = a.camera;
    rep.corners_path = zc::input_name(a.corners);
    zc::run_pose(set, &rep);
    if (a.json) {
        for (const zc::PoseView &v : rep.views)  // the table lists them itself
            if (!v.ok) std::cerr << "zcal-cli: view " << v.name << " refused: " << v.status_name << " (" << v.message << ")\n";
        std::cout << zc::pose_json(rep).dump(2) << "\n";
    } else {
        zc::print_pose(std::cout, rep);
    }
    if (rep.solved == 0) {
        std::cerr << "zcal-cli: pose: zcal gave no pose for any view of " << rep.corners_path << "; no verdict (exit 3)\n";
        return kExitCalibFailed;
    }
    if (rep.judged && !rep.agree) {
        std::cerr << "zcal-cli: pose: zcal and OpenCV disagree";
        for (const std::string &f : rep.failures) std::cerr << "; " << f;
        std::cerr << "\n";
        return kExitDisagree;
    }
    return kExitOk;
}

// The arguments of board, as CLI11 fills them.
struct BoardArgs {
    std::string pattern = "9x6", out;
    zc::BoardSpec spec;
};

int cmd_board(BoardArgs &a) {
    zc::BoardSpec &b = a.spec;
    std::string err;
    b.pattern = a.pattern;
    b.is_charuco = zc::is_charuco_pattern(a.pattern);
    if (b.is_charuco ? !zc::parse_charuco(a.pattern, &b.charuco, &err) : !parse_pair(a.pattern, &b.cols, &b.rows, 3, 200)) {
        std::cerr << "zcal-cli: board: --pattern " << (b.is_charuco ? err : "must be CxR with 3..200 inner corners each, "
                                                       "e.g. 9x6, or charuco:COLSxROWS:SQUARE:MARKER:DICT") << "\n";
        return kExitBadInput;
    }
    if (b.margin_mm < 0) b.margin_mm = b.is_charuco ? 10.0 : b.square_mm;
    zc::BoardImage im;
    if (!zc::make_board_image(b, &im, &err)) {
        std::cerr << "zcal-cli: board: " << err << "\n";
        return kExitBadInput;
    }
    std::cerr << "board: " << zc::board_squares_x(b) << "x" << zc::board_squares_y(b) << " squares of " << im.square_px
              << " px = " << zc::fmt("%.3f", im.square_printed_mm) << " mm at " << zc::format_shortest(b.dpi)
              << " dpi, margin " << im.margin_px << " px" << (im.captioned ? "" : " (no room for the caption)") << "\n";
    if (!b.is_charuco && im.margin_px < im.square_px)
        std::cerr << "board: note: a margin of at least one square (" << zc::fmt("%.1f", im.square_printed_mm)
                  << " mm) helps the chessboard detector, which needs a white border around the board\n";
    zc::OutputFiles out;
    if (!out.add(a.out, im.png.data(), im.png.size(), &err)) return output_failed(out, err, true);
    const double mm = 25.4 / b.dpi;
    return finish_outputs(out, "board",
                          {a.out + zc::fmt(" (%d x %d px, %.1f x %.1f mm at %s dpi)", im.width, im.height,
                                           im.width * mm, im.height * mm, zc::format_shortest(b.dpi).c_str())});
}

// The arguments of synth, as CLI11 fills them.
struct SynthArgs {
    zc::SynthOptions opt;
    std::string board = "9x6", size = "640x480", lens = "opencv", camera, dist, out;
};

// The detect subcommand and its options, filling *a.
CLI::App *add_detect(CLI::App &app, DetectArgs *a) {
    CLI::App *detect = app.add_subcommand("detect", "find chessboard or ChArUco corners in images, write a corner file");
    detect->add_option("--pattern", a->pattern,
                       "chessboard: inner corners per row x per column, e.g. 9x6; ChArUco board: "
                       "charuco:COLSxROWS:SQUARE:MARKER:DICT (squares, side lengths in board units, OpenCV dictionary), "
                       "e.g. charuco:11x8:0.03:0.022:DICT_5X5_100")
        ->capture_default_str();
    a->square_opt = detect->add_option("--square", a->opt.square, "square size, board units")->capture_default_str()->check(CLI::Range(1e-6, 1e5));
    detect->add_option("--detector", a->detector, "classic (findChessboardCorners + cornerSubPix) or sb (findChessboardCornersSB)")
        ->capture_default_str()
        ->check(CLI::IsMember({"classic", "sb"}));
    detect->add_option("--subpix-win", a->subpix,
                       "classic: cornerSubPix half side; auto: per corner, 0.3 x its distance to the nearest grid "
                       "neighbour, 2..11 (a fixed N as in OpenCV's samples, 11, can merge corners of small squares)")
        ->capture_default_str();
    detect->add_option("--size", a->size, "expected image size WxH (default: the size most readable images have); "
                                          "images of another size are skipped");
    detect->add_flag("--larger", a->opt.larger,
                     "sb: the board may be larger than --pattern (CALIB_CB_LARGER); every corner found is written, "
                     "so with a --pattern smaller than the board, views that cut the board still count");
    detect->add_flag("!--no-view-check", a->opt.view_check,
                     "keep views whose corners are merged or out of order (refused by default)");
    detect->add_flag("--strict", a->strict, "write nothing (exit 2) if an image cannot be read or is of another size");
    detect->add_option("--draw", a->draw_dir, "write DIR/<image>.png with the corners drawn");
    detect->add_option("-o,--output", a->out, "corner file to write (default: stdout)");
    detect->add_flag("-q,--quiet", a->opt.quiet, "no progress on stderr");
    detect->add_option("IMAGES", a->images, "images")->required();
    detect->footer(std::string(kDetectHelp) + kRulesHelp);
    return detect;
}

// The calibrate subcommand and its options, filling *cal and *out.
CLI::App *add_calibrate(CLI::App &app, Common *cal, CalibrateOutputs *out, const std::string &footer) {
    CLI::App *calibrate = app.add_subcommand("calibrate", "run zcal on a corner file");
    add_common(calibrate, cal);
    calibrate->add_option("-o,--output", out->yml, "write the calibration as OpenCV FileStorage YAML");
    calibrate->add_option("--ros", out->ros, "write the calibration as ROS camera_info YAML");
    calibrate->add_option("--plots", out->plots, "write rms_per_view.png, residuals.png, distortion.png into DIR");
    calibrate->add_option("--images", out->images, "directory of the view images (background of residuals.png)");
    calibrate->footer(footer);
    return calibrate;
}

// The compare subcommand and its options, filling *cmp and *cv_iter.
CLI::App *add_compare(CLI::App &app, Common *cmp, int *cv_iter, const std::string &footer) {
    CLI::App *compare = app.add_subcommand("compare", "run zcal and cv::calibrateCamera on the same data");
    add_common(compare, cmp);
    compare->add_option("--cv-iter", *cv_iter, "OpenCV TermCriteria max count (EPS is DBL_EPSILON)")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    compare->footer(footer);
    return compare;
}

// The synth subcommand and its options, filling *a.
CLI::App *add_synth(CLI::App &app, SynthArgs *a) {
    CLI::App *synth = app.add_subcommand("synth", "write a synthetic corner file from a known camera");
    zc::SynthOptions &sopt = a->opt;
    synth->add_option("--views", sopt.views, "number of views")->capture_default_str()->check(CLI::Range(1, 65535));
    synth->add_option("--noise", sopt.noise, "Gaussian noise sigma, pixels")->capture_default_str()->check(CLI::Range(0.0, 20.0));
    synth->add_option("--seed", sopt.seed, "random seed")->capture_default_str();
    synth->add_option("--board", a->board, "inner corners, CxR")->capture_default_str();
    synth->add_option("--square", sopt.square, "square size, board units")->capture_default_str()->check(CLI::Range(1e-6, 1e5));
    synth->add_option("--size", a->size, "image size WxH")->capture_default_str();
    synth->add_option("--lens", a->lens, std::string("camera preset: ") + zc::lens_preset_names())->capture_default_str();
    synth->add_option("--camera", a->camera, "fx,fy,cx,cy[,skew] (overrides the preset)");
    synth->add_option("--dist", a->dist, "k1,k2,p1,p2,k3 (overrides the preset)");
    synth->add_option("--outliers", sopt.outliers, "move this many points by 15..30 px")->check(CLI::Range(0, 1000000));
    synth->add_option("--max-tilt", sopt.max_tilt_deg, "largest board tilt, degrees")->capture_default_str()->check(CLI::Range(0.0, 70.0));
    synth->add_option("-o,--output", a->out, "corner file to write (default: stdout)");
    synth->footer(kRulesHelp);
    return synth;
}

// The undistort subcommand and its options, filling *a; *alpha: the --alpha option.
CLI::App *add_undistort(CLI::App &app, UndistortArgs *a, CLI::Option **alpha) {
    CLI::App *undist = app.add_subcommand("undistort", "write an undistorted image (zcal's map and streaming remap)");
    undist->add_option("--camera", a->camera, "calibration YAML (from calibrate -o)")->required();
    undist->add_option("-o,--output", a->out, "output image; the format follows its extension (PNG when it has none)")
        ->required();
    undist->add_option("IMAGE", a->in, "input image")->required();
    *alpha = undist->add_option("--alpha", a->opt.alpha,
                                "output camera by zcal_undistort_new_camera: 0 only valid pixels .. 1 every source "
                                "pixel (default: the calibrated camera's fx fy cx cy, no skew)")
                 ->check(CLI::Range(0.0, 1.0));
    undist->add_option("--step", a->opt.step, "map grid step, pixels: 4, 8, 16, 32 or 64")
        ->capture_default_str()
        ->check(CLI::IsMember({4, 8, 16, 32, 64}));
    undist->add_flag("--check", a->opt.check,
                     "also undistort with OpenCV (initUndistortRectifyMap, remap) for the same output camera and "
                     "compare (table on stdout; exit 1 when beyond a threshold)");
    undist->add_option("--max-map-error", a->opt.thr.map_px,
                       "--check: largest map error allowed, px (default 0.2 (step/16)^2)")
        ->check(CLI::Range(0.0, 1e6));
    undist->add_option("--min-remap-agreement", a->opt.thr.remap_frac,
                       "--check: cv::remap on zcal's own map, least fraction of pixels within 1 grey level "
                       "(default 1: the remap is exact)")
        ->check(CLI::Range(0.0, 1.0));
    undist->add_option("--min-image-agreement", a->opt.thr.image_frac,
                       "--check: OpenCV's map and remap, least fraction of pixels within 1 grey level "
                       "(default 1 - 0.025 (step/16)^2)")
        ->check(CLI::Range(0.0, 1.0));
    undist->add_flag("--json", a->json, "one JSON object on stdout: output camera, map, and --check's figures");
    undist->footer(std::string(R"(Pixels beyond the lens's valid radius are drawn black: the file's valid_radius, or
where the coefficients fold if that is nearer (OpenCV's own files have none). stderr
says how much of the picture that is (exit 0); a picture that would be entirely
black is refused and not written (exit 2). The image is made by the library: the
map of zcal_umap_* on a grid of --step pixels, then zcal_remap_row one output row
at a time, each colour channel as its own 8-bit plane. --check writes the image
whatever the verdict.
)") + kRulesHelp);
    return undist;
}

// The pose subcommand and its options, filling *a.
CLI::App *add_pose(CLI::App &app, PoseArgs *a, const std::string &footer) {
    CLI::App *pose = app.add_subcommand("pose", "board pose in each view: zcal_pose_planar beside cv::solvePnP");
    pose->add_option("--camera", a->camera, "calibration YAML (from calibrate -o)")->required();
    pose->add_option("CORNERS", a->corners, "corner file ('-' for stdin)")->required();
    pose->add_flag("--json", a->json, "one JSON object on stdout instead of the table");
    pose->footer(footer);
    return pose;
}

// The board subcommand and its options, filling *a.
CLI::App *add_board(CLI::App &app, BoardArgs *a) {
    CLI::App *board = app.add_subcommand("board", "write a printable board image (PNG with its dpi)");
    board->add_option("--pattern", a->pattern,
                      "chessboard: inner corners per row x per column, e.g. 9x6; or a ChArUco board, "
                      "charuco:COLSxROWS:SQUARE:MARKER:DICT (as detect takes it)")
        ->capture_default_str();
    board->add_option("--square-mm", a->spec.square_mm, "printed square side, mm")->capture_default_str()->check(CLI::Range(1.0, 1000.0));
    board->add_option("--dpi", a->spec.dpi, "printer resolution, dots per inch")->capture_default_str()->check(CLI::Range(50.0, 4800.0));
    board->add_option("--margin-mm", a->spec.margin_mm,
                      "white margin on every side, mm (default: one square for a chessboard, whose detector needs "
                      "a white border, 10 mm for a ChArUco board)")
        ->check(CLI::Range(0.0, 1000.0));
    board->add_option("-o,--output", a->out, "PNG file to write")->required();
    board->footer(std::string(R"(Every square is a whole number of pixels, round(square-mm * dpi / 25.4), so the
printed side (in the caption and on stderr) can differ from --square-mm by up to half
a pixel. Print at 100 % (no fit to page). The pattern's SQUARE (ChArUco) is the corner
file's unit, --square-mm the paper's. Refused (exit 2): a bad pattern, an image over
20000 pixels a side, squares under 10 pixels, marker cells under 2 pixels.
)") + kRulesHelp);
    return board;
}

// Runs cmd; nothing in it should throw, but if something does (out of memory,
// an OpenCV error), says so and returns an exit status instead of aborting.
template <class Cmd>
int run_guarded(Cmd cmd) {
    try {
        return cmd();
    } catch (const std::bad_alloc &) {
        std::cerr << "zcal-cli: out of memory\n";
        return kExitCalibFailed;
    } catch (const std::exception &e) {
        std::cerr << "zcal-cli: " << e.what() << "\n";
        return kExitBadInput;
    }
}

}  // namespace

int main(int argc, char **argv) {
    // A closed pipe on stdout is a write error like any other (checked,
    // reported, outputs discarded), not a signal that leaves temporary files.
    std::signal(SIGPIPE, SIG_IGN);
    // The tools name every image they cannot use themselves; OpenCV's own
    // warnings (imread's "can't open/read file") would only repeat it.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
    zc::CheckedStdout checked_stdout;
    CLI::App app{"zcal-cli: chessboard and ChArUco detection, zcal calibration, comparison with OpenCV.\n"
                 "Library precision: " +
                 std::string(zc::zcal_precision())};
    app.require_subcommand(1);
    const std::string format_and_rules = std::string(kFormatHelp) + kRulesHelp;
    DetectArgs det;
    Common cal, cmp;
    CalibrateOutputs cal_out;
    int cv_iter = 100;
    SynthArgs syn;
    UndistortArgs und;
    CLI::Option *und_alpha = nullptr;
    PoseArgs pos;
    BoardArgs brd;
    CLI::App *detect = add_detect(app, &det);
    CLI::App *calibrate = add_calibrate(app, &cal, &cal_out, format_and_rules);
    CLI::App *compare = add_compare(app, &cmp, &cv_iter, format_and_rules);
    CLI::App *synth = add_synth(app, &syn);
    CLI::App *undist = add_undistort(app, &und, &und_alpha);
    CLI::App *pose = add_pose(app, &pos, format_and_rules);
    CLI::App *board = add_board(app, &brd);
    app.footer(format_and_rules);

    auto run = [&]() -> int {
        if (*detect) return cmd_detect(det);
        if (*calibrate) return cmd_calibrate(cal, cal_out);
        if (*compare) return cmd_compare(cmp, cv_iter);
        if (*synth) return cmd_synth(syn.opt, syn.board, syn.size, syn.lens, syn.camera, syn.dist, syn.out);
        if (*undist) return cmd_undistort(und, und_alpha->count() > 0);
        if (*pose) return cmd_pose(pos);
        if (*board) return cmd_board(brd);
        return kExitBadInput;
    };
    int rc = kExitBadInput;
    try {
        app.parse(argc, argv);
        rc = run_guarded(run);
    } catch (const CLI::CallForHelp &e) {
        rc = app.exit(e);
    } catch (const CLI::CallForAllHelp &e) {
        rc = app.exit(e);
    } catch (const CLI::ParseError &e) {
        app.exit(e);
        rc = kExitBadInput;
    }
    // Whatever went to stdout (a table, JSON, a corner file, --help) must have arrived.
    if (!stdout_ok() && rc == kExitOk) rc = kExitBadInput;
    return rc;
}
