// Tables, JSON and the zcal-vs-OpenCV comparison. See report.hpp; the
// calibration files are in calib_files.cpp.
#include "report.hpp"
#include "io.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "zcal.h"

namespace zc {

namespace {


const char *kParamNames[10] = {"fx", "fy", "cx", "cy", "skew", "k1", "k2", "p1", "p2", "k3"};

double param(const Camera &c, int i) {
    switch (i) {
    case 0: return c.fx;
    case 1: return c.fy;
    case 2: return c.cx;
    case 3: return c.cy;
    case 4: return c.skew;
    default: return c.dist[i - 5];
    }
}

// Whether parameter i is estimated under these options (else fixed).
bool is_free(const SolveOptions &o, int i) {
    if (i == 4) return o.skew;
    if (i == 2 || i == 3) return !o.fix_principal_point;
    if (i >= 5) {
        static const int order[5] = {1, 2, 4, 4, 5};  // k1 free from 1 term, k2 from 2, p1 p2 from 4, k3 from 5
        return dist_terms(o.dist) >= order[i - 5];
    }
    return true;
}

nlohmann::json camera_json(const Camera &c, bool skew_known) {
    nlohmann::json j;
    j["fx"] = c.fx;
    j["fy"] = c.fy;
    j["cx"] = c.cx;
    j["cy"] = c.cy;
    j["skew"] = skew_known ? nlohmann::json(c.skew) : nlohmann::json(nullptr);
    j["dist"] = nlohmann::json::array({c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]});
    return j;
}

std::string model_text(const SolveOptions &o) {
    std::string s = std::string("model ") + dist_name(o.dist) + (o.skew ? ", skew estimated" : ", skew fixed at 0");
    if (o.fix_aspect) s += ", fx/fy fixed at 1";
    if (o.fix_principal_point) s += ", principal point fixed";
    if (o.robust) s += ", robust";
    return s;
}

// The ZCAL_RESULT_* bits by name, in bit order.
nlohmann::json result_flag_names(std::uint32_t f) {
    nlohmann::json a = nlohmann::json::array();
    if (f & ZCAL_RESULT_WEAK) a.push_back("weak");
    if (f & ZCAL_RESULT_CORNERS_BEYOND_VALID) a.push_back("corners_beyond_valid_radius");
    if (f & ZCAL_RESULT_FOLD_IN_DATA) a.push_back("fold_in_data");
    return a;
}

std::string bar(double v, double vmax, int width) {
    int n = vmax > 0 ? static_cast<int>(std::lround(width * v / vmax)) : 0;
    if (n < 0) n = 0;
    if (n > width) n = width;
    return std::string(static_cast<std::size_t>(n), '#');
}

// "n/a (NaN)" / "n/a (inf)" for a number that is not finite, else printf'd.
std::string num_or_na(const char *f, double v) {
    if (std::isfinite(v)) return fmt(f, v);
    return std::isnan(v) ? "n/a (NaN)" : "n/a (inf)";
}

// Why OpenCV's standard deviations can be NaN: its sigma^2 divides by N - p.
std::string opencv_std_why(const Comparison &c) {
    double N = c.opencv.points_used, p = c.zcal.params;
    if (N <= p) return fmt("OpenCV's sigma^2 = sum|e|^2 / (N - p) with N - p = %.0f - %.0f <= 0", N, p);
    return "as OpenCV returned them";
}

// OpenCV's numbers that are NaN or inf, one line per kind: none can agree.
std::vector<std::string> nonfinite_opencv(const Comparison &c, const SolveOptions &opt) {
    std::vector<std::string> out;
    const CalibResult &o = c.opencv;
    std::string names;
    for (int i = 0; i < 10 && o.have_std; ++i)
        if (i != 4 && is_free(opt, i) && !std::isfinite(param(o.std, i)))
            names += std::string(names.empty() ? "" : " ") + kParamNames[i];
    if (!names.empty())
        out.push_back("OpenCV's standard deviations of " + names + " are not finite (" + opencv_std_why(c) + ")");
    for (const ViewResult &v : o.views) {
        bool finite = std::isfinite(v.rms);
        for (int j = 0; j < 3; ++j) finite = finite && std::isfinite(v.rvec[j]) && std::isfinite(v.tvec[j]);
        if (!finite) out.push_back("OpenCV's RMS or pose of view " + v.name + " is not finite");
    }
    return out;
}

}  // namespace

nlohmann::json result_json(const CalibResult &r, const RunInfo &info, bool opencv) {
    using nlohmann::json;
    json j;
    j["status"] = r.status;
    if (!r.ok) j["message"] = r.status_message;
    j["solver"] = r.solver;
    if (!opencv) j["precision"] = zcal_precision();
    j["model"] = dist_name(info.opt.dist);
    j["image_size"] = json::array({info.set->width, info.set->height});
    bool skew_known = !(opencv && info.opt.skew);  // OpenCV cannot estimate skew: null, not an invented 0
    if (r.ok) {
        j["rms"] = r.rms;
        j["camera"] = camera_json(r.camera, skew_known);
        j["std"] = r.have_std ? camera_json(r.std, skew_known) : json(nullptr);
        json views = json::array();
        for (const ViewResult &v : r.views) {
            json jv;
            jv["name"] = v.name;
            jv["rms"] = v.rms;
            jv["rvec"] = json::array({v.rvec[0], v.rvec[1], v.rvec[2]});
            jv["tvec"] = json::array({v.tvec[0], v.tvec[1], v.tvec[2]});
            if (!opencv) {
                jv["points"] = v.points;
                jv["outliers"] = v.outliers;
                jv["rejected"] = v.rejected;
                jv["rms_ratio"] = v.rms_ratio;
                jv["spacing_ratio"] = v.spacing_ratio >= 0 ? json(v.spacing_ratio) : json(nullptr);
                jv["flag"] = v.flagged ? json{{"cause", v.cause}, {"detail", v.cause_detail}} : json(nullptr);
            }
            views.push_back(jv);
        }
        j["views"] = views;
        if (!opencv) {
            j["median_view_rms"] = r.median_view_rms;
            j["flagged_views"] = r.flagged_views;
            j["flag_rule"] = fmt("view RMS > %g x median view RMS and > %g px, or corners merged or out of order",
                                 kFlagRatio, kFlagFloorPx);
        }
        j["points_used"] = r.points_used;
        j["outliers"] = r.outliers;
    } else {
        j["rms"] = nullptr;
        j["camera"] = nullptr;
        j["std"] = nullptr;
        j["views"] = json::array();
        j["points_used"] = nullptr;
        j["outliers"] = nullptr;
    }
    j["iterations"] = (r.ok && r.have_iterations) ? json(r.iterations) : json(nullptr);
    j["solve_ms"] = r.times_ms.empty() ? json(nullptr) : json(r.solve_ms);
    j["repeat"] = r.times_ms.size();
    j["workspace_bytes"] = r.have_workspace ? json(r.workspace_bytes) : json(nullptr);
    if (!opencv && r.ok) {
        j["sigma"] = r.sigma;
        j["stop"] = r.stop;
        j["init"] = r.init;
        j["init_rms"] = r.init_rms;
        j["views_used"] = r.views_used;
        j["starts"] = r.starts;
        j["flags"] = result_flag_names(r.flags);
        j["flags_value"] = r.flags;
        j["data_radius"] = r.data_radius;
        j["valid_radius"] = {{"normalised", r.valid_radius},
                             {"pixels", r.valid_radius_px},
                             {"image_fraction", r.valid_area},
                             {"corners_inside", (r.flags & ZCAL_RESULT_CORNERS_BEYOND_VALID) == 0}};
    }
    if (!opencv && !r.ok && r.have_fold) {
        j["fold"] = {{"radius", r.fold_radius},
                     {"radius_px", r.fold_radius_px},
                     {"data_radius", r.fold_data_radius},
                     {"data_radius_px", r.fold_data_radius_px}};
    }
    if (opencv) j["threads"] = r.threads;
    json refused = json::array();
    for (const RefusedView &v : r.refused)
        refused.push_back({{"name", v.name}, {"status", v.status_name}, {"message", v.message}});
    j["refused_views"] = refused;
    return j;
}

void print_refused(std::ostream &os, const CalibResult &r) {
    for (const RefusedView &v : r.refused)
        os << "zcal-cli: view " << v.name << " refused: " << v.status_name << " (" << v.message << ")\n";
}

namespace {

// Whether flagged view v is above the RMS bar (else only its corners are faulty).
bool above_bar(const ViewResult &v) { return v.flagged && v.rms_ratio > kFlagRatio; }

}  // namespace

void print_flags(std::ostream &os, const CalibResult &r) {
    for (const ViewResult &v : r.views) {
        if (!v.flagged) continue;
        os << "zcal-cli: warning: view " << v.name << " flagged: "
           << (above_bar(v) ? fmt("RMS %.4f px is %.1fx the median view RMS (%.4f px)", v.rms, v.rms_ratio,
                                  r.median_view_rms)
                            : fmt("RMS %.4f px", v.rms))
           << ": " << v.cause << ": " << v.cause_detail << "\n";
    }
}

void print_calibration(std::ostream &os, const CalibResult &r, const RunInfo &info) {
    const CornerSet &s = *info.set;
    os << r.solver << " calibration of " << info.input << "\n";
    os << fmt("  %zu views, %zu points, image %dx%d, ", s.views.size(), s.total_points(), s.width,
              s.height)
       << model_text(info.opt) << "\n";
    for (const RefusedView &v : r.refused)
        os << "  view " << v.name << " refused: " << v.status_name << " (" << v.message << ")\n";
    if (!r.ok) {
        os << "  status " << r.status << ": " << r.status_message << "\n";
        return;
    }
    os << fmt("  status ok: init %s (RMS %.4f px), LM stopped by %s after %u iterations",
              r.init.c_str(), r.init_rms, r.stop.c_str(), r.iterations);
    if (r.starts > 1) os << fmt(" (best of %u starts)", r.starts);
    os << "\n";
    if (r.flags & ZCAL_RESULT_WEAK)
        os << "  WEAK: the focal length or the principal point is poorly determined (std above 1% of it\n"
              "        or of the image); add views tilted more steeply, in several directions\n";
    if (r.flags & ZCAL_RESULT_FOLD_IN_DATA)
        os << "  WARNING: the lens folds inside the radius the points cover (accepted with --no-dist-check)\n";
    if (r.have_domain && !(r.valid_radius < ZCAL_VALID_RADIUS_MAX)) {
        os << fmt("  lens monotonic out to radius %d (no fold; the points reach %.4f)\n", ZCAL_VALID_RADIUS_MAX,
                  r.data_radius);
    } else if (r.have_domain) {
        os << fmt("  valid radius %.4f (%.1f px; the points reach %.4f): %.2f%% of the image",
                  r.valid_radius, r.valid_radius_px, r.data_radius, 100.0 * r.valid_area);
        if (r.flags & ZCAL_RESULT_CORNERS_BEYOND_VALID)
            os << ";\n  the image corners lie beyond it: the fitted lens folds there (no board reached them),\n"
                  "  so points in the corners are refused by undistortion";
        os << "\n";
    }
    os << "\n";
    os << "  parameter            value        std dev\n";
    for (int i = 0; i < 10; ++i) {
        if (!is_free(info.opt, i))
            os << fmt("  %-6s %16.8g   (fixed)\n", kParamNames[i], param(r.camera, i));
        else
            os << fmt("  %-6s %16.8g   %10.3g\n", kParamNames[i], param(r.camera, i), param(r.std, i));
    }
    os << fmt("\n  RMS %.6f px over %u points (sigma %.6f px)", r.rms, r.points_used, r.sigma);
    if (info.opt.robust) os << fmt(", %u outlier points rejected", r.outliers);
    os << "\n  per-view RMS, px:\n";
    double vmax = 0;
    std::size_t wname = 4;
    for (const ViewResult &v : r.views) {
        vmax = std::max(vmax, v.rms);
        wname = std::max(wname, v.name.size());
    }
    for (const ViewResult &v : r.views) {
        os << fmt("    %-*s %9.6f  %s", static_cast<int>(wname), v.name.c_str(), v.rms,
                  bar(v.rms, vmax, 30).c_str());
        if (v.rejected) os << "  (rejected by robust mode)";
        else if (v.outliers) os << fmt("  (%u outliers)", v.outliers);
        if (above_bar(v)) os << fmt("  << FLAGGED %.1fx median: %s", v.rms_ratio, v.cause.c_str());
        else if (v.flagged) os << "  << FLAGGED: " << v.cause;
        os << "\n";
    }
    if (r.flagged_views > 0) {
        os << fmt("  %u view(s) flagged: RMS above %g x the median view RMS (%.4f px), or corners merged or out of "
                  "order:\n", r.flagged_views, kFlagRatio, r.median_view_rms);
        for (const ViewResult &v : r.views)
            if (v.flagged) os << "    " << v.name << ": " << v.cause << ": " << v.cause_detail << "\n";
    }
    os << fmt("  solve %.3f ms (median of %zu), workspace %zu bytes\n", r.solve_ms, r.times_ms.size(),
              r.workspace_bytes);
}

Tolerances tolerances_for_build() {
    if (sizeof(zcal_real) == sizeof(float)) return Tolerances{1e-4, 5e-2, 1e-3, 1e-4};
    return Tolerances{1e-5, 5e-3, 1e-4, 1e-5};
}

void judge(Comparison *c, const SolveOptions &opt) {
    c->failures.clear();
    c->judged = false;
    c->agree = false;
    c->opencv_not_run = c->opencv.status == kStatusTooLargeForOpenCv;
    if (c->opencv_not_run) {
        c->not_judged_why = "OpenCV was not run: " + c->opencv.status_message;
        return;
    }
    if (opt.skew) {
        c->not_judged_why = "--skew has no OpenCV equivalent (OpenCV cannot estimate skew)";
        return;
    }
    c->judged = true;
    if (!c->zcal.ok || !c->opencv.ok) {
        c->failures.push_back(!c->zcal.ok ? "zcal failed: " + c->zcal.status
                                          : "OpenCV failed: " + c->opencv.status);
        return;
    }
    const Camera &z = c->zcal.camera, &o = c->opencv.camera;
    const Tolerances &t = c->tol;
    auto check = [&](const char *name, double d, double tol, const char *unit) {
        if (!(std::fabs(d) <= tol)) c->failures.push_back(fmt("%s: |diff| %.3g%s > %.3g%s", name, std::fabs(d), unit, tol, unit));
    };
    check("fx", (z.fx - o.fx) / o.fx, t.f_rel, " rel");
    check("fy", (z.fy - o.fy) / o.fy, t.f_rel, " rel");
    check("cx", z.cx - o.cx, t.pp_px, " px");
    check("cy", z.cy - o.cy, t.pp_px, " px");
    for (int i = 0; i < 5; ++i) check(kParamNames[5 + i], z.dist[i] - o.dist[i], t.k_abs, "");
    check("RMS", c->zcal.rms - c->opencv.rms, t.rms_px, " px");
    for (const std::string &f : nonfinite_opencv(*c, opt)) c->failures.push_back(f);
    c->agree = c->failures.empty();
}

namespace {

// OpenCV was not run: zcal's result alone, and no verdict.
void print_not_run(std::ostream &os, const Comparison &c) {
    const CalibResult &z = c.zcal;
    os << "  " << c.not_judged_why << "\n";
    if (z.ok) {
        const Camera &k = z.camera;
        os << fmt("  zcal alone: fx %.6f fy %.6f cx %.6f cy %.6f RMS %.6f px\n", k.fx, k.fy, k.cx, k.cy, z.rms)
           << fmt("    dist %.6g %.6g %.6g %.6g %.6g\n", k.dist[0], k.dist[1], k.dist[2], k.dist[3], k.dist[4]);
    }
    os << "\n  verdict: none: OpenCV was not run, so zcal's result is not checked against it\n";
}

// The comparison's heading: the data, the model, what both solvers were given,
// and what went wrong before any numbers (refused views, a failed zcal).
void print_comparison_head(std::ostream &os, const Comparison &c, const RunInfo &info) {
    const CornerSet &s = *info.set;
    const CalibResult &z = c.zcal, &o = c.opencv;
    os << "zcal vs OpenCV on " << info.input
       << fmt(": %zu views, %zu points, image %dx%d\n", z.used_index.size(), s.total_points(), s.width, s.height);
    os << "  " << model_text(info.opt) << "\n";
    os << "  same data for both: board points and pixels rounded to float32 (what cv::calibrateCamera takes);\n"
       << "  views zcal refused are left out of both\n";
    if (info.opt.robust && z.ok)
        os << fmt("  --robust: OpenCV (no outlier rejection of its own) gets the %u points zcal kept;", z.points_used)
           << fmt(" %u outlier points and %zu rejected views left out\n", z.outliers,
                  static_cast<std::size_t>(std::count_if(z.views.begin(), z.views.end(),
                                                         [](const ViewResult &v) { return v.rejected; })));
    os << fmt("  OpenCV: TermCriteria(COUNT+EPS, %d, DBL_EPSILON) (its default count is 30; raised so that\n"
              "  it cannot stop early)\n",
              info.opt.cv_max_iterations);
    for (const RefusedView &v : z.refused)
        os << "  view " << v.name << " refused by zcal: " << v.status_name << " (" << v.message << ")\n";
    if (!z.ok) os << "  zcal: " << z.status << ": " << z.status_message << "\n";
    if (!z.ok && o.ok) {
        const Camera &k = o.camera;
        os << fmt("  OpenCV on the same views, for reference: fx %.6f fy %.6f cx %.6f cy %.6f RMS %.6f px\n", k.fx,
                  k.fy, k.cx, k.cy, o.rms)
           << fmt("    dist %.6g %.6g %.6g %.6g %.6g\n", k.dist[0], k.dist[1], k.dist[2], k.dist[3], k.dist[4]);
    }
}

// The parameters side by side with their differences and tolerances, then the RMS.
void print_parameter_rows(std::ostream &os, const Comparison &c, const RunInfo &info) {
    const CalibResult &z = c.zcal, &o = c.opencv;
    os << "\n" << fmt("  %-10s %18s %18s %11s %11s %12s\n", "", z.solver.c_str(), o.solver.c_str(),
                      "|diff|", "rel diff", "tolerance");
    const Tolerances &t = c.tol;
    for (int i = 0; i < 10; ++i) {
        double zv = param(z.camera, i), ov = param(o.camera, i);
        bool zfree = is_free(info.opt, i);
        if (i == 4) {
            os << fmt("  %-10s %18s %18s\n", "skew",
                      info.opt.skew ? fmt("%.8g", zv).c_str() : "0 (fixed)",
                      info.opt.skew ? "n/a (no skew)" : "0 (fixed)");
            continue;
        }
        if (!zfree) {
            os << fmt("  %-10s %18.10g %18.10g %11s %11s %12s\n", kParamNames[i], zv, ov, "", "", "(fixed)");
            continue;
        }
        double d = std::fabs(zv - ov);
        double rel = ov != 0 ? d / std::fabs(ov) : 0;
        std::string tol;
        if (c.judged) {
            if (i <= 1) tol = fmt("%.0e rel", t.f_rel);
            else if (i <= 3) tol = fmt("%.0e px", t.pp_px);
            else tol = fmt("%.0e", t.k_abs);
        }
        os << fmt("  %-10s %18.10g %18.10g %11.3g %11.3g %12s\n", kParamNames[i], zv, ov, d, rel, tol.c_str());
    }
    os << fmt("  %-10s %18.10g %18.10g %11.3g %11.3g %12s\n", "RMS px", z.rms, o.rms,
              std::fabs(z.rms - o.rms), std::fabs(z.rms - o.rms) / o.rms,
              c.judged ? fmt("%.0e px", t.rms_px).c_str() : "");
}

// The standard deviations of both, and zcal's scaled to OpenCV's convention.
void print_std_rows(std::ostream &os, const Comparison &c, const RunInfo &info) {
    const CalibResult &z = c.zcal, &o = c.opencv;
    // OpenCV 4.6 divides by (N - p) with N the number of points, where zcal
    // (docs/DESIGN.md 3.6) divides by (2N - p), the number of residuals less the
    // parameters; OpenCV's standard deviations are therefore larger by
    // sqrt((2N - p) / (N - p)). The third column applies that factor to zcal's.
    double N = z.points_used, p = z.params;
    double factor = N > p ? std::sqrt((2 * N - p) / (N - p)) : 0;
    bool opencv_na = false;
    os << fmt("  std dev (1 sigma)  %18s %18s %20s\n", "", "", "zcal x sqrt((2N-p)/(N-p))");
    for (int i = 0; i < 10; ++i) {
        if (!is_free(info.opt, i)) continue;
        double ov = param(o.std, i);
        opencv_na = opencv_na || (i != 4 && !std::isfinite(ov));
        os << fmt("  %-10s %18.4g %18s %20s\n", kParamNames[i], param(z.std, i),
                  i == 4 ? "n/a" : num_or_na("%.4g", ov).c_str(),
                  N > p ? num_or_na("%.4g", param(z.std, i) * factor).c_str() : "n/a");
    }
    os << fmt("  (N = %.0f points, p = %.0f parameters: OpenCV's sigma^2 = sum|e|^2 / (N - p), zcal's / (2N - p))\n", N, p);
    if (opencv_na) os << "  n/a: OpenCV's standard deviations are not finite (" << opencv_std_why(c) << ")\n";
    if (!(N > p)) os << "  n/a: no scaled column, sqrt((2N-p)/(N-p)) needs N > p\n";
}

// Iterations, solve times (OpenCV single-threaded, default threads, with LU) and workspace.
void print_cost_rows(std::ostream &os, const Comparison &c) {
    const CalibResult &z = c.zcal, &o = c.opencv;
    os << fmt("  %-10s %18u %18s\n", "iterations", z.iterations, "n/a");
    os << fmt("  %-10s %18.3f %18.3f   (median of %zu; OpenCV with cv::setNumThreads(%d))\n", "solve ms",
              z.solve_ms, o.solve_ms, z.times_ms.size(), o.threads);
    if (c.opencv_mt.ok)
        os << fmt("  %-10s %18s %18.3f   (OpenCV with its default %d threads)\n", "", "", c.opencv_mt.solve_ms,
                  c.opencv_mt.threads);
    if (c.opencv_lu.ok)
        os << fmt("  %-10s %18s %18.3f   (OpenCV with CALIB_USE_LU, 1 thread)\n", "", "", c.opencv_lu.solve_ms);
    os << fmt("  %-10s %18zu %18s\n", "workspace", z.workspace_bytes, "n/a");
}

// Per-view RMS of both, matched by view name.
void print_view_rows(std::ostream &os, const Comparison &c) {
    const CalibResult &z = c.zcal, &o = c.opencv;
    os << "\n  per-view RMS, px:\n";
    std::size_t wname = 4;
    for (const ViewResult &v : z.views) wname = std::max(wname, v.name.size());
    os << fmt("    %-*s %12s %12s %11s\n", static_cast<int>(wname), "view", "zcal", "OpenCV", "|diff|");
    for (const ViewResult &zv : z.views) {  // by name: a view rejected by robust mode has no OpenCV twin
        auto ov = std::find_if(o.views.begin(), o.views.end(), [&](const ViewResult &v) { return v.name == zv.name; });
        if (ov == o.views.end())
            os << fmt("    %-*s %12.6f %12s\n", static_cast<int>(wname), zv.name.c_str(), zv.rms, "(rejected)");
        else
            os << fmt("    %-*s %12.6f %12s %11s\n", static_cast<int>(wname), zv.name.c_str(), zv.rms,
                      num_or_na("%.6f", ov->rms).c_str(), num_or_na("%.2g", std::fabs(zv.rms - ov->rms)).c_str());
    }
    os << "\n";
}

// The verdict line, with the failures that make a disagreement.
void print_verdict(std::ostream &os, const Comparison &c) {
    if (!c.judged) {
        os << "  verdict: not judged: " << c.not_judged_why << "\n";
    } else if (c.agree) {
        os << "  verdict: AGREE: every difference within its tolerance\n";
    } else {
        os << "  verdict: DISAGREE:\n";
        for (const std::string &f : c.failures) os << "    " << f << "\n";
    }
}

}  // namespace

void print_comparison(std::ostream &os, const Comparison &c, const RunInfo &info) {
    const CalibResult &z = c.zcal, &o = c.opencv;
    print_comparison_head(os, c, info);
    if (c.opencv_not_run) {
        print_not_run(os, c);
        return;
    }
    if (!o.ok && o.status != "not run") os << "  OpenCV: " << o.status << ": " << o.status_message << "\n";
    if (!z.ok || !o.ok) return;
    print_parameter_rows(os, c, info);
    print_std_rows(os, c, info);
    print_cost_rows(os, c);
    print_view_rows(os, c);
    print_verdict(os, c);
}

nlohmann::json comparison_json(const Comparison &c, const RunInfo &info) {
    using nlohmann::json;
    json j;
    j["zcal"] = result_json(c.zcal, info, false);
    j["opencv"] = result_json(c.opencv, info, true);
    if (c.opencv_mt.ok) {
        j["opencv"]["solve_ms_default_threads"] = c.opencv_mt.solve_ms;
        j["opencv"]["default_threads"] = c.opencv_mt.threads;
    }
    if (c.opencv_lu.ok) j["opencv"]["solve_ms_use_lu"] = c.opencv_lu.solve_ms;
    j["opencv"]["term_criteria"] = {{"max_count", info.opt.cv_max_iterations}, {"epsilon", DBL_EPSILON}};
    j["tolerances"] = {{"f_rel", c.tol.f_rel}, {"pp_px", c.tol.pp_px}, {"k_abs", c.tol.k_abs},
                       {"rms_px", c.tol.rms_px}};
    j["judged"] = c.judged;
    j["agree"] = c.judged ? json(c.agree) : json(nullptr);
    if (!c.judged) j["not_judged"] = c.not_judged_why;
    j["failures"] = c.failures;
    return j;
}

}  // namespace zc
