// `zcal-cli pose`: zcal_pose_planar and cv::solvePnP on each view. See pose.hpp.
#include "pose.hpp"
#include "io.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "camera_zcal.hpp"
#include "zcal.h"
#include "zcal_pose.h"

namespace zc {

namespace {


cv::Matx33d rotation(const std::array<double, 3> &r) {
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(r[0], r[1], r[2]), R);
    return R;
}

// Angle of Ra Rb^T, radians. From the Frobenius norm, |Ra - Rb| = 2 sqrt(2)
// sin(angle / 2), which keeps its precision for small angles (acos of the
// trace does not: at 1e-8 rad the trace differs from 3 by 1e-16).
double rotation_angle(const std::array<double, 3> &a, const std::array<double, 3> &b) {
    double s = cv::norm(rotation(a) - rotation(b), cv::NORM_L2) / (2.0 * std::sqrt(2.0));
    return 2.0 * std::asin(std::min(1.0, s));
}

double relative_translation(const std::array<double, 3> &t, const std::array<double, 3> &ref) {
    double d = std::hypot(std::hypot(t[0] - ref[0], t[1] - ref[1]), t[2] - ref[2]);
    return d / std::hypot(std::hypot(ref[0], ref[1]), ref[2]);
}

std::array<double, 3> vec3(const cv::Mat &m) {
    return {m.at<double>(0), m.at<double>(1), m.at<double>(2)};
}

PoseSolution from_zcal(const zcal_pose_solution &s) {
    PoseSolution o;
    for (int i = 0; i < 3; ++i) {
        o.rvec[i] = s.pose.rvec[i];
        o.tvec[i] = s.pose.tvec[i];
    }
    o.rms = s.rms;
    for (int i = 0; i < 36; ++i) o.cov[i] = s.cov[i];
    o.sigma_rot = std::sqrt(o.cov[0] + o.cov[7] + o.cov[14]);
    o.sigma_trans = std::sqrt(o.cov[21] + o.cov[28] + o.cov[35]);
    o.iterations = s.iterations;
    o.stop = zcal_stop_str(s.stop);
    return o;
}

// zcal_pose_planar on one view (the pixels as given, distorted).
void zcal_view(const zcal_camera &cam, const CornerView &v, PoseView *pv) {
    std::vector<zcal_point2> board, image;
    for (const CornerPoint &p : v.points) {
        board.push_back(zcal_point2{static_cast<zcal_real>(p.X), static_cast<zcal_real>(p.Y)});
        image.push_back(zcal_point2{static_cast<zcal_real>(p.u), static_cast<zcal_real>(p.v)});
    }
    zcal_pose_result res;
    zcal_status st = zcal_pose_planar(&cam, board.data(), image.data(), static_cast<uint32_t>(board.size()),
                                      nullptr, &res);
    pv->ok = st == ZCAL_OK;
    if (!pv->ok) {
        pv->status = static_cast<int>(st);
        pv->status_name = zcal_status_str(st);
        pv->message = zcal_status_message(st);
        return;
    }
    for (uint32_t k = 0; k < res.count && k < ZCAL_POSE_MAX_SOLUTIONS; ++k) pv->sol.push_back(from_zcal(res.sol[k]));
    pv->ambiguous = (res.flags & ZCAL_POSE_AMBIGUOUS) != 0;
}

// OpenCV on the same distorted pixels, camera matrix and distortion, in double.
// OpenCV's projection has no skew term: the caller does not judge a camera with skew.
//
// SOLVEPNP_ITERATIVE (cvFindExtrinsicCameraParams2) stops after 20 LM
// iterations or a step below FLT_EPSILON: has it reached OpenCV's minimum?
// Checked by cv::solvePnPRefineLM from its answer with a tight criterion
// (COUNT+EPS, 100, DBL_EPSILON), and by a second ITERATIVE from its own
// answer. On OpenCV's left*.jpg (13 views, the camera from calibrate) both
// move the pose by at most 5.7e-9 rad (left01; 1e-9 or less elsewhere) and
// lower the cost by at most 7e-13 px^2 of 1.4 to 80, about 3e-13 relative:
// the rounding floor of the cost (54 residuals of a few tenths of a pixel,
// each rounded to ~1e-13 px), so a drift along the flat bottom of the
// minimum, not progress; a second refinement from the refined pose moves it
// by 1e-11 or less. ITERATIVE has converged, and its answer is the one
// compared (zcal's agrees with it to 4e-9 rad); refine_rot / refine_trans
// report the check per view ('cv moved' in the table).
void opencv_view(const Camera &c, const CornerView &v, CvPose *out) {
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (const CornerPoint &p : v.points) {
        obj.emplace_back(p.X, p.Y, 0.0);
        img.emplace_back(p.u, p.v);
    }
    cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    cv::Mat D = (cv::Mat_<double>(1, 5) << c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]);
    try {
        cv::Mat rvec, tvec;
        if (!cv::solvePnP(obj, img, K, D, rvec, tvec, false, cv::SOLVEPNP_IPPE) ||
            !cv::solvePnP(obj, img, K, D, rvec, tvec, true, cv::SOLVEPNP_ITERATIVE)) {
            out->error = "cv::solvePnP returned false";
            return;
        }
        out->rvec = vec3(rvec);
        out->tvec = vec3(tvec);
        cv::Mat r2 = rvec.clone(), t2 = tvec.clone();
        cv::solvePnPRefineLM(obj, img, K, D, r2, t2,
                             cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, DBL_EPSILON));
        out->refine_rot = rotation_angle(vec3(r2), out->rvec);
        out->refine_trans = relative_translation(out->tvec, vec3(t2));
        std::vector<cv::Point2d> proj;
        cv::projectPoints(obj, rvec, tvec, K, D, proj);
        double ss = 0;
        for (std::size_t i = 0; i < img.size(); ++i) ss += std::pow(cv::norm(proj[i] - img[i]), 2);
        out->rms = std::sqrt(ss / static_cast<double>(img.size()));
        out->ok = std::isfinite(out->rms);
        if (!out->ok) out->error = "OpenCV's pose is not finite";
    } catch (const cv::Exception &e) {
        out->error = "OpenCV: " + e.err;
    }
}

// The verdict from the views zcal solved.
void judge_pose(PoseReport *rep) {
    rep->failures.clear();
    rep->judged = false;
    rep->agree = false;
    if (rep->solved == 0) {
        rep->not_judged_why = "zcal gave no pose for any view";
        return;
    }
    if (rep->cam.skew != 0) {
        rep->not_judged_why = "the camera has skew, which OpenCV's projection cannot represent";
        return;
    }
    rep->judged = true;
    for (PoseView &v : rep->views) {
        if (!v.ok) continue;
        if (!v.cv.ok) {
            rep->failures.push_back(v.name + ": no OpenCV pose (" + v.cv.error + ")");
            continue;
        }
        const bool close = v.rot_diff <= rep->tol.rot_rad && v.trans_rel <= rep->tol.trans_rel;
        // OpenCV in zcal's second minimum: zcal's best must fit no worse (its
        // RMS above OpenCV's by rounding at most).
        const bool best_fits = v.matched == 0 || v.sol[0].rms <= v.cv.rms * (1 + rep->tol.trans_rel);
        v.agree = close && best_fits;
        if (!close)
            rep->failures.push_back(fmt("%s: rotation differs by %.3g rad (tolerance %.0e), translation by %.3g "
                                        "relative (tolerance %.0e)",
                                        v.name.c_str(), v.rot_diff, rep->tol.rot_rad, v.trans_rel,
                                        rep->tol.trans_rel));
        else if (!best_fits)
            rep->failures.push_back(fmt("%s: OpenCV's pose is zcal's second solution, and fits better (RMS %.6g px) "
                                        "than zcal's first (%.6g px)",
                                        v.name.c_str(), v.cv.rms, v.sol[0].rms));
    }
    rep->agree = rep->failures.empty();
}

std::string vec_text(const std::array<double, 3> &a) { return fmt("%11.7f %11.7f %11.7f", a[0], a[1], a[2]); }

nlohmann::json vec_json(const std::array<double, 3> &a) { return nlohmann::json::array({a[0], a[1], a[2]}); }

}  // namespace

PoseTolerances pose_tolerances_for_build() {
    if (sizeof(zcal_real) == sizeof(float)) return PoseTolerances{1e-4, 1e-4};
    return PoseTolerances{1e-6, 1e-6};
}

void run_pose(const CornerSet &set, PoseReport *rep) {
    rep->width = set.width;
    rep->height = set.height;
    rep->tol = pose_tolerances_for_build();
    rep->views.clear();
    rep->solved = 0;
    const zcal_camera cam = to_zcal(rep->cam);
    for (const CornerView &v : set.views) {
        PoseView pv;
        pv.name = v.name;
        pv.points = v.points.size();
        zcal_view(cam, v, &pv);
        if (pv.ok) {
            ++rep->solved;
            opencv_view(rep->cam, v, &pv.cv);
            if (pv.cv.ok) {
                for (std::size_t k = 0; k < pv.sol.size(); ++k) {
                    const double r = rotation_angle(pv.sol[k].rvec, pv.cv.rvec);
                    if (k == 0 || r < pv.rot_diff) {
                        pv.matched = k;
                        pv.rot_diff = r;
                        pv.trans_rel = relative_translation(pv.sol[k].tvec, pv.cv.tvec);
                    }
                }
            }
        }
        rep->views.push_back(pv);
    }
    judge_pose(rep);
}

namespace {

void print_pose_head(std::ostream &os, const PoseReport &rep) {
    const Camera &c = rep.cam;
    os << fmt("zcal (%s) pose vs OpenCV %s on %s: %zu views, image %dx%d\n", zcal_precision(), CV_VERSION,
              rep.corners_path.c_str(), rep.views.size(), rep.width, rep.height);
    os << "  camera " << rep.camera_path
       << fmt(": fx %.6f fy %.6f cx %.6f cy %.6f skew %g\n", c.fx, c.fy, c.cx, c.cy, c.skew)
       << fmt("    dist %.6g %.6g %.6g %.6g %.6g, valid radius %s\n", c.dist[0], c.dist[1], c.dist[2], c.dist[3],
              c.dist[4], c.valid_radius > 0 ? fmt("%.4f", c.valid_radius).c_str() : "not limited");
    os << "  zcal: zcal_pose_planar (IPPE, both solutions refined by LM, full lens model, best first)\n"
       << "  OpenCV: cv::solvePnP SOLVEPNP_IPPE, then SOLVEPNP_ITERATIVE from it (useExtrinsicGuess), on the\n"
       << "  same distorted pixels, camera matrix and distortion; 'cv moved': how far solvePnPRefineLM\n"
       << "  (COUNT+EPS, 100, DBL_EPSILON) moves OpenCV's answer (its convergence check)\n";
}

void print_pose_rows(std::ostream &os, const PoseReport &rep, int w) {
    os << fmt("\n  %-*s %4s %10s %10s %3s %4s %10s %10s %10s %10s %10s %10s\n", w, "view", "n", "RMS px", "RMS2 px",
              "amb", "iter", "sigma_r", "sigma_t", "OpenCV RMS", "d_rot rad", "d_t rel", "cv moved");
    for (const PoseView &v : rep.views) {
        if (!v.ok) continue;
        const PoseSolution &s = v.sol[0];
        std::string rms2 = v.sol.size() > 1 ? fmt("%10.6f", v.sol[1].rms) : fmt("%10s", "-");
        os << fmt("  %-*s %4zu %10.6f %s %3s %4u %10.3g %10.3g", w, v.name.c_str(), v.points, s.rms, rms2.c_str(),
                  v.ambiguous ? "yes" : "", s.iterations, s.sigma_rot, s.sigma_trans);
        if (v.cv.ok)
            os << fmt(" %10.6f %10.2g %10.2g %10.2g%s", v.cv.rms, v.rot_diff, v.trans_rel,
                      std::max(v.cv.refine_rot, v.cv.refine_trans), v.matched ? "  (zcal's 2nd)" : "");
        else
            os << "  OpenCV: " << v.cv.error;
        os << "\n";
    }
    os << "  (sigma_r: sqrt(trace) of zcal's rvec covariance, rad; sigma_t: of its tvec, board units;\n"
          "  amb: ZCAL_POSE_AMBIGUOUS, RMS2 within the ambiguity ratio of RMS; d_rot, d_t: OpenCV's pose\n"
          "  against the zcal solution nearest to it, zcal's best unless marked (zcal's 2nd))\n";
    os << fmt("\n  %-*s %-35s %-35s\n", w, "view", "zcal rvec (rad)", "zcal tvec (board units)");
    for (const PoseView &v : rep.views)
        if (v.ok) os << fmt("  %-*s %s %s\n", w, v.name.c_str(), vec_text(v.sol[0].rvec).c_str(),
                            vec_text(v.sol[0].tvec).c_str());
}

}  // namespace

void print_pose(std::ostream &os, const PoseReport &rep) {
    print_pose_head(os, rep);
    int w = 4;
    for (const PoseView &v : rep.views) w = std::max(w, static_cast<int>(v.name.size()));
    for (const PoseView &v : rep.views)
        if (!v.ok) os << "  view " << v.name << " refused: " << v.status_name << " (" << v.message << ")\n";
    if (rep.solved > 0) print_pose_rows(os, rep, w);
    os << "\n";
    if (!rep.judged)
        os << "  verdict: not judged: " << rep.not_judged_why << "\n";
    else if (rep.agree)
        os << fmt("  verdict: AGREE: every view within %.0e rad and %.0e relative\n", rep.tol.rot_rad,
                  rep.tol.trans_rel);
    else {
        os << "  verdict: DISAGREE:\n";
        for (const std::string &f : rep.failures) os << "    " << f << "\n";
    }
}

nlohmann::json pose_json(const PoseReport &rep) {
    using nlohmann::json;
    json j;
    j["solver"] = std::string("zcal (") + zcal_precision() + ")";
    j["precision"] = zcal_precision();
    j["opencv"] = CV_VERSION;
    j["camera_file"] = rep.camera_path;
    j["corners"] = rep.corners_path;
    j["image_size"] = json::array({rep.width, rep.height});
    const Camera &c = rep.cam;
    j["camera"] = {{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}, {"skew", c.skew},
                   {"dist", json::array({c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]})},
                   {"valid_radius", c.valid_radius}};
    json views = json::array(), refused = json::array();
    for (const PoseView &v : rep.views) {
        if (!v.ok) {
            refused.push_back({{"name", v.name}, {"status", v.status_name}, {"message", v.message}});
            continue;
        }
        json jv = {{"name", v.name}, {"points", v.points}, {"ambiguous", v.ambiguous}};
        json sols = json::array();
        for (const PoseSolution &s : v.sol)
            sols.push_back({{"rvec", vec_json(s.rvec)}, {"tvec", vec_json(s.tvec)}, {"rms", s.rms},
                            {"sigma_rotation", s.sigma_rot}, {"sigma_translation", s.sigma_trans},
                            {"covariance", s.cov}, {"iterations", s.iterations}, {"stop", s.stop}});
        jv["solutions"] = sols;
        if (v.cv.ok) {
            jv["opencv"] = {{"rvec", vec_json(v.cv.rvec)}, {"tvec", vec_json(v.cv.tvec)}, {"rms", v.cv.rms},
                            {"refine_rotation", v.cv.refine_rot}, {"refine_translation", v.cv.refine_trans}};
            jv["matched_solution"] = v.matched;
            jv["rotation_diff"] = v.rot_diff;
            jv["translation_rel_diff"] = v.trans_rel;
        } else {
            jv["opencv"] = {{"error", v.cv.error}};
            jv["matched_solution"] = nullptr;
            jv["rotation_diff"] = nullptr;
            jv["translation_rel_diff"] = nullptr;
        }
        jv["agree"] = rep.judged ? json(v.agree) : json(nullptr);
        views.push_back(jv);
    }
    j["views"] = views;
    j["refused_views"] = refused;
    j["views_solved"] = rep.solved;
    j["tolerances"] = {{"rotation_rad", rep.tol.rot_rad}, {"translation_rel", rep.tol.trans_rel}};
    j["judged"] = rep.judged;
    j["agree"] = rep.judged ? json(rep.agree) : json(nullptr);
    if (!rep.judged) j["not_judged"] = rep.not_judged_why;
    j["failures"] = rep.failures;
    return j;
}

}  // namespace zc
