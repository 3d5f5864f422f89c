// zcal-cli: detect, calibrate, compare, synth, undistort (docs/DESIGN.md section 5).
//
// Exit status: 0 success, 1 compare found zcal and OpenCV apart, 2 bad input
// (arguments, unreadable or malformed files, unwritable outputs), 3 the
// calibration failed (too few usable views, or the solver gave up).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>

#include "calib.hpp"
#include "corners.hpp"
#include "detect.hpp"
#include "plots.hpp"
#include "report.hpp"
#include "synth.hpp"

namespace {

constexpr int kExitOk = 0, kExitDisagree = 1, kExitBadInput = 2, kExitCalibFailed = 3;
constexpr std::size_t kMaxFileBytes = std::size_t(1) << 30;  // 1 GiB of corner text

const char *kFormatHelp = R"(Corner file (one point per line; '#' starts a comment line):
  image_size W H              once, before the first point
  <view> <X> <Y> <u> <v>      X Y: board plane (Z = 0), u v: pixels, (0,0) = centre of
                              the top-left pixel; the lines of one view are contiguous
Accepted ranges (anything else refuses the whole file, exit 2, naming the line):
  W, H integers in 1..65535; |X|, |Y| <= 1e6 board units;
  -0.5 <= u <= W-0.5 and -0.5 <= v <= H-0.5 (the image's pixel area, no margin);
  finite decimal numbers only (no NaN/Inf/hex); lines <= 1024 characters of printable
  ASCII (UTF-8 allowed in comments); view names 1..255 characters of [A-Za-z0-9._/-];
  at most 65535 views and 65535 points per view.
Views the library refuses on their own (fewer than 4 points, duplicate or collinear
points, no homography) are reported by name and left out.
Exit status: 0 ok, 1 compare: zcal and OpenCV disagree, 2 bad input, 3 calibration failed.)";

bool read_file(const std::string &path, std::string *out, std::string *err) {
    if (path == "-") {
        std::ostringstream ss;
        ss << std::cin.rdbuf();
        *out = ss.str();
        return true;
    }
    struct stat st;
    if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
        *err = "cannot read " + path + " (no such file)";
        return false;
    }
    if (static_cast<std::size_t>(st.st_size) > kMaxFileBytes) {
        *err = path + " is larger than 1 GiB";
        return false;
    }
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        *err = "cannot open " + path;
        return false;
    }
    out->assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    return true;
}

bool load_corners(const std::string &path, zc::CornerSet *set) {
    std::string buf, err;
    if (!read_file(path, &buf, &err)) {
        std::cerr << "zcal-cli: " << err << "\n";
        return false;
    }
    zc::ParseError pe;
    if (!zc::parse_corners(buf.data(), buf.size(), set, &pe)) {
        std::cerr << "zcal-cli: " << path;
        if (pe.line) std::cerr << ":" << pe.line;
        std::cerr << ": " << pe.message << "; file refused\n";
        return false;
    }
    return true;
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

int cmd_calibrate(Common &o, const std::string &yml, const std::string &ros, const std::string &plots,
                  const std::string &images) {
    finish_common(&o);
    zc::CornerSet set;
    if (!load_corners(o.corners, &set)) return kExitBadInput;
    zc::RunInfo info{o.corners, &set, o.opt};
    zc::CalibResult r = zc::run_zcal(set, o.opt);
    if (o.json) zc::print_refused(std::cerr, r);  // the table lists them itself
    if (o.json)
        std::cout << zc::result_json(r, info, false).dump(2) << "\n";
    else
        zc::print_calibration(std::cout, r, info);
    if (!r.ok) {
        std::cerr << "zcal-cli: calibration failed: " << r.status << " (" << r.status_message << ")\n";
        return kExitCalibFailed;
    }
    std::string err;
    int rc = kExitOk;
    auto report = [&](bool ok, const std::string &what) {
        if (ok) {
            std::cerr << "zcal-cli: wrote " << what << "\n";
        } else {
            std::cerr << "zcal-cli: " << what << ": " << err << "\n";
            rc = kExitBadInput;
        }
    };
    if (!yml.empty()) report(zc::write_opencv_yaml(yml, r, info, &err), yml);
    if (!ros.empty()) report(zc::write_ros_yaml(ros, r, info, "zcal", &err), ros);
    if (!plots.empty()) {
        ::mkdir(plots.c_str(), 0777);  // an existing folder is fine; other failures show when writing
        std::string title = r.solver + ", " + zc::dist_name(o.opt.dist) + ": " + o.corners;
        std::string p1 = plots + "/rms_per_view.png", p2 = plots + "/residuals.png", p3 = plots + "/distortion.png";
        report(zc::plot_view_rms(p1, r, title, &err), p1);
        report(zc::plot_residuals(p2, set, r, images, &err), p2);
        report(zc::plot_distortion(p3, r.camera, set.width, set.height,
                                   "distortion field, " + r.solver + ", " + zc::dist_name(o.opt.dist), &err),
               p3);
    }
    return rc;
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
    if (o.json) zc::print_refused(std::cerr, c.zcal);  // the table lists them itself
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
        if (c.zcal.ok) {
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
    if (c.judged && !c.agree) {
        std::cerr << "zcal-cli: zcal and OpenCV disagree beyond the tolerances\n";
        return kExitDisagree;
    }
    return kExitOk;
}

// Write a corner file to path, or to stdout when path is empty.
int write_corner_output(const std::string &path, const zc::CornerSet &set, const std::vector<std::string> &comments,
                        int decimals) {
    if (path.empty()) {
        zc::write_corners(std::cout, set, comments, decimals);
        std::cout.flush();
        return std::cout ? kExitOk : kExitBadInput;
    }
    std::ofstream f(path);
    zc::write_corners(f, set, comments, decimals);
    f.close();
    if (!f) {
        std::cerr << "zcal-cli: cannot write " << path << "\n";
        return kExitBadInput;
    }
    return kExitOk;
}

int cmd_detect(const std::vector<std::string> &images, const std::string &pattern, const std::string &detector,
               const std::string &draw_dir, const std::string &det_out, zc::DetectOptions dopt) {
    if (!parse_pair(pattern, &dopt.cols, &dopt.rows, 2, 200)) {
        std::cerr << "zcal-cli: --pattern must be CxR with 2..200 inner corners each, e.g. 9x6\n";
        return kExitBadInput;
    }
    dopt.sector_based = detector == "sb";
    dopt.draw_dir = draw_dir;
    if (!draw_dir.empty()) {
        ::mkdir(draw_dir.c_str(), 0777);
    }
    zc::DetectReport rep;
    zc::CornerSet set = zc::detect_boards(images, dopt, &rep);
    std::cerr << "detect: board found in " << set.views.size() << " of " << images.size() << " images\n";
    for (const std::string &s : rep.skipped) std::cerr << "detect: no board in " << s << " (skipped)\n";
    for (const std::string &s : rep.unreadable) std::cerr << "detect: cannot use " << s << "\n";
    for (const std::string &s : rep.draw_failed) std::cerr << "detect: cannot write " << s << "\n";
    if (!rep.unreadable.empty() || !rep.draw_failed.empty()) return kExitBadInput;
    if (set.views.empty()) {
        std::cerr << "zcal-cli: no board found in any image\n";
        return kExitCalibFailed;
    }
    std::vector<std::string> comments = {
        std::string("zcal-cli detect: ") + (dopt.sector_based ? "findChessboardCornersSB" : "findChessboardCorners + cornerSubPix") +
            ", pattern " + pattern + ", square " + zc::format_shortest(dopt.square),
        "<view> <X> <Y> <u> <v>"};
    int rc = write_corner_output(det_out, set, comments, 6);
    if (rc == kExitOk && !det_out.empty()) std::cerr << "detect: wrote " << det_out << "\n";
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
    return write_corner_output(syn_out, set, comments, -1);
}

int cmd_undistort(const std::string &und_cam, const std::string &und_in, const std::string &und_out) {
    zc::Camera cam;
    int w = 0, h = 0;
    std::string err;
    if (!zc::read_opencv_yaml(und_cam, &cam, &w, &h, &err)) {
        std::cerr << "zcal-cli: undistort: " << err << "\n";
        return kExitBadInput;
    }
    std::cerr << "zcal-cli: camera from " << und_cam << ": fx fy cx cy skew k1 k2 p1 p2 k3 =";
    for (double d : {cam.fx, cam.fy, cam.cx, cam.cy, cam.skew, cam.dist[0], cam.dist[1], cam.dist[2], cam.dist[3], cam.dist[4]})
        std::cerr << " " << zc::format_shortest(d);
    std::cerr << "\n";
    if (!zc::undistort_image(und_in, und_out, cam, w, h, &err)) {
        std::cerr << "zcal-cli: undistort: " << err << "\n";
        return kExitBadInput;
    }
    std::cerr << "zcal-cli: wrote " << und_out << "\n";
    return kExitOk;
}

}  // namespace

int main(int argc, char **argv) {
    CLI::App app{"zcal-cli: chessboard detection, zcal calibration, comparison with OpenCV.\n"
                 "Library precision: " +
                 std::string(zc::zcal_precision())};
    app.require_subcommand(1);

    // detect
    CLI::App *detect = app.add_subcommand("detect", "find chessboard corners in images, write a corner file");
    std::string pattern = "9x6", draw_dir, det_out, detector = "classic";
    std::vector<std::string> images;
    zc::DetectOptions dopt;
    detect->add_option("--pattern", pattern, "inner corners per row x per column, e.g. 9x6")->capture_default_str();
    detect->add_option("--square", dopt.square, "square size, board units")->capture_default_str()->check(CLI::Range(1e-6, 1e5));
    detect->add_option("--detector", detector, "classic (findChessboardCorners + cornerSubPix) or sb (findChessboardCornersSB)")
        ->capture_default_str()
        ->check(CLI::IsMember({"classic", "sb"}));
    detect->add_option("--subpix-win", dopt.subpix_window, "classic: cornerSubPix winSize")->capture_default_str()->check(CLI::Range(2, 50));
    detect->add_option("--draw", draw_dir, "write DIR/<image>.png with the corners drawn");
    detect->add_option("-o,--output", det_out, "corner file to write (default: stdout)");
    detect->add_flag("-q,--quiet", dopt.quiet, "no progress on stderr");
    detect->add_option("IMAGES", images, "images")->required();

    // calibrate
    CLI::App *calibrate = app.add_subcommand("calibrate", "run zcal on a corner file");
    Common cal;
    add_common(calibrate, &cal);
    std::string yml, ros, plots, image_dir;
    calibrate->add_option("-o,--output", yml, "write the calibration as OpenCV FileStorage YAML");
    calibrate->add_option("--ros", ros, "write the calibration as ROS camera_info YAML");
    calibrate->add_option("--plots", plots, "write rms_per_view.png, residuals.png, distortion.png into DIR");
    calibrate->add_option("--images", image_dir, "directory of the view images (background of residuals.png)");
    calibrate->footer(kFormatHelp);

    // compare
    CLI::App *compare = app.add_subcommand("compare", "run zcal and cv::calibrateCamera on the same data");
    Common cmp;
    add_common(compare, &cmp);
    int cv_iter = 100;
    compare->add_option("--cv-iter", cv_iter, "OpenCV TermCriteria max count (EPS is DBL_EPSILON)")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    compare->footer(kFormatHelp);

    // synth
    CLI::App *synth = app.add_subcommand("synth", "write a synthetic corner file from a known camera");
    zc::SynthOptions sopt;
    std::string board = "9x6", size = "640x480", lens = "opencv", cam_s, dist_s, syn_out;
    synth->add_option("--views", sopt.views, "number of views")->capture_default_str()->check(CLI::Range(1, 65535));
    synth->add_option("--noise", sopt.noise, "Gaussian noise sigma, pixels")->capture_default_str()->check(CLI::Range(0.0, 20.0));
    synth->add_option("--seed", sopt.seed, "random seed")->capture_default_str();
    synth->add_option("--board", board, "inner corners, CxR")->capture_default_str();
    synth->add_option("--square", sopt.square, "square size, board units")->capture_default_str()->check(CLI::Range(1e-6, 1e5));
    synth->add_option("--size", size, "image size WxH")->capture_default_str();
    synth->add_option("--lens", lens, std::string("camera preset: ") + zc::lens_preset_names())->capture_default_str();
    synth->add_option("--camera", cam_s, "fx,fy,cx,cy[,skew] (overrides the preset)");
    synth->add_option("--dist", dist_s, "k1,k2,p1,p2,k3 (overrides the preset)");
    synth->add_option("--outliers", sopt.outliers, "move this many points by 15..30 px")->check(CLI::Range(0, 1000000));
    synth->add_option("--max-tilt", sopt.max_tilt_deg, "largest board tilt, degrees")->capture_default_str()->check(CLI::Range(0.0, 70.0));
    synth->add_option("-o,--output", syn_out, "corner file to write (default: stdout)");

    // undistort
    CLI::App *undist = app.add_subcommand("undistort", "write an undistorted image");
    std::string und_cam, und_in, und_out;
    undist->add_option("--camera", und_cam, "calibration YAML (from calibrate -o)")->required();
    undist->add_option("-o,--output", und_out, "output image (PNG)")->required();
    undist->add_option("IMAGE", und_in, "input image")->required();

    app.footer(kFormatHelp);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp &e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp &e) {
        return app.exit(e);
    } catch (const CLI::ParseError &e) {
        app.exit(e);
        return kExitBadInput;
    }

    // Nothing below should throw; if something does (out of memory, an OpenCV
    // error), say so and exit with a status instead of aborting.
    try {
        if (*detect) return cmd_detect(images, pattern, detector, draw_dir, det_out, dopt);
        if (*calibrate) return cmd_calibrate(cal, yml, ros, plots, image_dir);
        if (*compare) return cmd_compare(cmp, cv_iter);
        if (*synth) return cmd_synth(sopt, board, size, lens, cam_s, dist_s, syn_out);
        if (*undist) return cmd_undistort(und_cam, und_in, und_out);
    } catch (const std::bad_alloc &) {
        std::cerr << "zcal-cli: out of memory\n";
        return kExitCalibFailed;
    } catch (const std::exception &e) {
        std::cerr << "zcal-cli: " << e.what() << "\n";
        return kExitBadInput;
    }
    return kExitBadInput;
}
