// zcal through its public API: one session per solve, views added one by one
// (a refused view is reported by name and left out), then zcal_calib_solve.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "calib.hpp"
#include "camera_zcal.hpp"
#include "viewcheck.hpp"
#include "zcal.h"

namespace zc {

const char *zcal_precision() { return sizeof(zcal_real) == sizeof(float) ? "float" : "double"; }

const char *dist_name(Dist d) {
    switch (d) {
    case Dist::None: return "none";
    case Dist::K1: return "k1";
    case Dist::K1K2: return "k1k2";
    case Dist::K1K2P1P2: return "k1k2p1p2";
    case Dist::K1K2P1P2K3: return "k1k2p1p2k3";
    }
    return "?";
}

bool dist_from_name(const std::string &s, Dist *d) {
    for (Dist x : {Dist::None, Dist::K1, Dist::K1K2, Dist::K1K2P1P2, Dist::K1K2P1P2K3})
        if (s == dist_name(x)) {
            *d = x;
            return true;
        }
    return false;
}

int dist_terms(Dist d) {
    switch (d) {
    case Dist::None: return 0;
    case Dist::K1: return 1;
    case Dist::K1K2: return 2;
    case Dist::K1K2P1P2: return 4;
    case Dist::K1K2P1P2K3: return 5;
    }
    return 0;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

namespace {

constexpr std::size_t kMaxWorkspaceBytes = std::size_t(1) << 30;

zcal_dist_model to_zcal(Dist d) {
    switch (d) {
    case Dist::None: return ZCAL_DIST_NONE;
    case Dist::K1: return ZCAL_DIST_K1;
    case Dist::K1K2: return ZCAL_DIST_K1K2;
    case Dist::K1K2P1P2: return ZCAL_DIST_K1K2P1P2;
    case Dist::K1K2P1P2K3: return ZCAL_DIST_K1K2P1P2K3;
    }
    return ZCAL_DIST_K1K2P1P2K3;
}

Camera from_zcal(const zcal_camera &c) {
    Camera o;
    o.fx = c.fx;
    o.fy = c.fy;
    o.cx = c.cx;
    o.cy = c.cy;
    o.skew = c.skew;
    for (int i = 0; i < 5; ++i) o.dist[i] = c.dist[i];
    o.valid_radius = c.valid_radius;
    return o;
}

struct ViewData {
    std::vector<zcal_point2> board, image;
};

// What to do about a lens that folds inside the data, for the message: the
// next model with fewer radial terms (or, for k1 alone, the one with k2).
std::string fold_advice(const CalibResult &r, const SolveOptions &opt) {
    const char *other = "k1k2", *how = "fewer";
    switch (opt.dist) {
    case Dist::K1: how = "more"; break;
    case Dist::K1K2: other = "k1"; break;
    case Dist::K1K2P1P2K3: other = "k1k2p1p2"; break;
    default: break;  // k1k2p1p2: k1k2
    }
    char within[64], b[640];
    std::snprintf(within, sizeof within, "within %.0f%% of", 100.0 * ZCAL_FOLD_MARGIN);
    std::snprintf(b, sizeof b,
                  ": the fitted lens folds at normalised radius %.4f (%.1f px from the principal point), "
                  "%s the radius %.4f (%.1f px) that the points cover, so it maps two rays to one "
                  "pixel where it was measured. Try a model with %s terms (--dist %s), views that put "
                  "the board into the image corners, or, to accept it, --no-dist-check",
                  r.fold_radius, r.fold_radius_px, r.fold_radius < r.fold_data_radius ? "inside" : within,
                  r.fold_data_radius, r.fold_data_radius_px, how, other);
    return b;
}

void set_status(CalibResult *r, zcal_status st) {
    r->ok = st == ZCAL_OK;
    r->status = r->ok ? "ok" : zcal_status_str(st);
    r->status_message = zcal_status_message(st);
}

// The views as zcal points (board, image), rounded through float first when
// asked; returns the size of the largest view (at least 4).
std::size_t load_views(const CornerSet &set, const SolveOptions &opt, std::vector<ViewData> *data) {
    data->assign(set.views.size(), ViewData());
    std::size_t max_points = 4;
    for (std::size_t i = 0; i < set.views.size(); ++i) {
        const CornerView &v = set.views[i];
        max_points = std::max(max_points, v.points.size());
        for (const CornerPoint &p : v.points) {
            double X = p.X, Y = p.Y, u = p.u, w = p.v;
            if (opt.round_to_float) {
                // What OpenCV is given (cv::Point3f, cv::Point2f). Through a
                // volatile float: g++ 12 at -O2 was seen folding
                // (double)(float)x back to x when it vectorised the u/v pair.
                volatile float fX = static_cast<float>(X), fY = static_cast<float>(Y);
                volatile float fu = static_cast<float>(u), fw = static_cast<float>(w);
                X = fX;
                Y = fY;
                u = fu;
                w = fw;
            }
            (*data)[i].board.push_back(zcal_point2{static_cast<zcal_real>(X), static_cast<zcal_real>(Y)});
            (*data)[i].image.push_back(zcal_point2{static_cast<zcal_real>(u), static_cast<zcal_real>(w)});
        }
    }
    return max_points;
}

// Sizes the workspace for cfg into *ws; false (with r's status set) when
// zcal refuses the sizes or they need more memory than this tool allows.
bool allocate_workspace(const zcal_calib_config &cfg, std::vector<unsigned char> *ws, CalibResult *r) {
    std::size_t bytes = zcal_workspace_bytes(cfg.max_views, cfg.max_points, 0);
    if (bytes == 0) {
        set_status(r, ZCAL_ERR_ARG);
        return false;
    }
    // The workspace is views x the largest view: a small file with one huge
    // view and many tiny ones could ask for more memory than the host has.
    if (bytes > kMaxWorkspaceBytes) {
        r->status = "workspace_too_large";
        r->status_message = std::to_string(cfg.max_views) + " views x " + std::to_string(cfg.max_points) +
                            " points (the largest view) need " + std::to_string(bytes >> 20) +
                            " MiB of workspace, more than this tool allows (" +
                            std::to_string(kMaxWorkspaceBytes >> 20) + " MiB)";
        return false;
    }
    ws->resize(bytes);
    r->workspace_bytes = bytes;
    r->have_workspace = true;
    return true;
}

// The zcal options equivalent to the tool's.
zcal_options to_zcal_options(const SolveOptions &opt) {
    zcal_options zo;
    zcal_options_default(&zo);
    zo.dist = to_zcal(opt.dist);
    if (opt.skew) zo.flags |= ZCAL_FLAG_SKEW;
    if (opt.fix_aspect) zo.flags |= ZCAL_FLAG_FIX_ASPECT;
    if (opt.fix_principal_point) zo.flags |= ZCAL_FLAG_FIX_PRINCIPAL_POINT;
    if (opt.robust) zo.flags |= ZCAL_FLAG_ROBUST;
    if (opt.no_dist_check) zo.flags |= ZCAL_FLAG_NO_DIST_CHECK;
    if (opt.max_iterations > 0) zo.max_iterations = static_cast<uint32_t>(opt.max_iterations);
    return zo;
}

// One timed run: a fresh session, every view added (refusals recorded in r),
// then the solve (or initialize + refine for one start) into *res.
zcal_status solve_once(const CornerSet &set, const std::vector<ViewData> &data, const zcal_calib_config &cfg,
                       std::vector<unsigned char> *ws, const zcal_options &zo, const SolveOptions &opt,
                       zcal_calib *s, zcal_result *res, CalibResult *r) {
    r->refused.clear();
    r->used_index.clear();
    auto t0 = std::chrono::steady_clock::now();
    zcal_status st = zcal_calib_init(s, &cfg, ws->data(), ws->size());
    if (st != ZCAL_OK) return st;
    for (std::size_t i = 0; i < data.size(); ++i) {
        zcal_status vs = zcal_calib_add_view(s, data[i].board.data(), data[i].image.data(),
                                             static_cast<uint32_t>(data[i].board.size()), nullptr);
        if (vs == ZCAL_OK) {
            r->used_index.push_back(i);
        } else {
            r->refused.push_back(RefusedView{set.views[i].name, static_cast<int>(vs),
                                             zcal_status_str(vs), zcal_status_message(vs)});
        }
    }
    std::memset(res, 0, sizeof *res);
    if (r->used_index.empty()) {
        st = ZCAL_ERR_TOO_FEW_VIEWS;
    } else if (opt.one_start) {
        st = zcal_calib_initialize(s, &zo, res);
        if (st == ZCAL_OK) st = zcal_calib_refine(s, &zo, res);
    } else {
        st = zcal_calib_solve(s, &zo, res);
    }
    auto t1 = std::chrono::steady_clock::now();
    r->times_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    return st;
}

// On a lens that folds inside the data: solves again with the check off (not
// timed) so that the message names where the lens folds and how far the
// points reach.
void explain_fold(zcal_calib *s, const zcal_options &zo, const SolveOptions &opt, CalibResult *r) {
    zcal_options zo2 = zo;
    zcal_result r2;
    zo2.flags |= ZCAL_FLAG_NO_DIST_CHECK;
    if (zcal_calib_solve(s, &zo2, &r2) != ZCAL_OK) return;
    r->have_fold = true;
    r->fold_radius = r2.valid_radius;
    r->fold_radius_px = r2.valid_radius_px;
    r->fold_data_radius = r2.data_radius;
    // the data radius in pixels along u: fx rd L(rd), as valid_radius_px
    const double rd = r2.data_radius, rr = rd * rd;
    const double L = 1 + rr * (r2.camera.dist[0] + rr * (r2.camera.dist[1] + rr * r2.camera.dist[4]));
    r->fold_data_radius_px = r2.camera.fx * rd * L;
    r->status_message += fold_advice(*r, opt);
}

// The solution's summary (camera, errors, counts, domain) from zcal_result.
void copy_solution(const zcal_result &res, CalibResult *r) {
    r->camera = from_zcal(res.camera);
    r->std = from_zcal(res.std);
    r->have_std = true;
    r->rms = res.rms;
    r->sigma = res.sigma;
    r->init_rms = res.init_rms;
    r->points_used = res.points_used;
    r->outliers = res.outliers;
    r->iterations = res.iterations;
    r->have_iterations = true;
    r->views_used = res.views_used;
    r->params = res.params;
    r->stop = zcal_stop_str(res.stop);
    r->init = zcal_init_str(res.init);
    r->flags = res.flags;
    r->starts = res.starts;
    r->data_radius = res.data_radius;
    r->valid_radius = res.valid_radius;
    r->valid_radius_px = res.valid_radius_px;
    r->valid_area = res.valid_area;
    r->have_domain = true;
}

// Used view k of a solved session into *v (with the per-point outlier marks in
// robust mode); false, with r's status set, if the library refuses.
bool read_view(zcal_calib *s, std::size_t k, const CornerSet &set, const SolveOptions &opt, ViewResult *v,
               CalibResult *r) {
    zcal_view_result vr;
    zcal_status vs = zcal_calib_view(s, static_cast<uint32_t>(k), &vr);
    if (vs != ZCAL_OK) {  // cannot happen after a successful solve; never print garbage
        set_status(r, vs);
        r->status_message = "zcal_calib_view failed after a successful solve";
        return false;
    }
    v->name = set.views[r->used_index[k]].name;
    v->rms = vr.rms;
    for (int j = 0; j < 3; ++j) {
        v->rvec[j] = vr.pose.rvec[j];
        v->tvec[j] = vr.pose.tvec[j];
    }
    v->points = vr.points;
    v->outliers = vr.outliers;
    v->rejected = (vr.flags & ZCAL_VIEW_REJECTED) != 0;
    if (!opt.robust) return true;
    for (uint32_t j = 0; j < vr.points; ++j) {
        int out = 0;
        if (zcal_calib_point_outlier(s, static_cast<uint32_t>(k), j, &out) != ZCAL_OK) {
            set_status(r, ZCAL_ERR_STATE);
            r->status_message = "zcal_calib_point_outlier failed after a successful solve";
            return false;
        }
        v->outlier.push_back(static_cast<char>(out != 0));
    }
    return true;
}

// "ok" promises finite numbers: check rather than trust.
void check_finite(CalibResult *r) {
    const Camera &c = r->camera;
    bool finite = std::isfinite(c.fx) && std::isfinite(c.fy) && std::isfinite(c.cx) &&
                  std::isfinite(c.cy) && std::isfinite(c.skew) && std::isfinite(r->rms);
    for (double d : c.dist) finite = finite && std::isfinite(d);
    if (!finite) {
        r->ok = false;
        r->status = "nonfinite_result";
        r->status_message = "zcal returned ZCAL_OK with a non-finite result (library bug)";
    }
}

}  // namespace

CalibResult run_zcal(const CornerSet &set, const SolveOptions &opt) {
    CalibResult r;
    r.solver = std::string("zcal (") + zcal_precision() + ")";

    std::vector<ViewData> data;
    std::size_t max_points = load_views(set, opt, &data);

    zcal_calib_config cfg;
    std::memset(&cfg, 0, sizeof cfg);
    cfg.max_views = static_cast<uint32_t>(std::max<std::size_t>(1, set.views.size()));
    cfg.max_points = static_cast<uint32_t>(max_points);
    cfg.image_width = static_cast<uint32_t>(set.width);
    cfg.image_height = static_cast<uint32_t>(set.height);
    cfg.grid = nullptr;
    std::vector<unsigned char> ws;
    if (!allocate_workspace(cfg, &ws, &r)) return r;

    zcal_options zo = to_zcal_options(opt);
    int repeat = std::max(1, opt.repeat);
    zcal_calib s;
    zcal_result res;
    zcal_status st = ZCAL_OK;
    for (int rep = 0; rep < repeat; ++rep) {
        st = solve_once(set, data, cfg, &ws, zo, opt, &s, &res, &r);
        if (st != ZCAL_OK) break;  // deterministic: a failure would repeat
    }
    r.solve_ms = median(r.times_ms);
    set_status(&r, st);
    if (st == ZCAL_ERR_DISTORTION_NOT_INVERTIBLE && !opt.no_dist_check) explain_fold(&s, zo, opt, &r);
    if (st != ZCAL_OK) return r;

    copy_solution(res, &r);
    for (std::size_t k = 0; k < r.used_index.size(); ++k) {
        ViewResult v;
        if (!read_view(&s, k, set, opt, &v, &r)) return r;
        r.views.push_back(v);
    }
    check_finite(&r);
    return r;
}

namespace {

struct PointError {
    double e;  // |detection - reprojection|, px
    double r;  // distance of the detection from the principal point, px
};

// The error of each point of solution view k, from all the solution's residuals.
std::vector<PointError> view_errors(const std::vector<Residual> &all, const Camera &cam, std::size_t k) {
    std::vector<PointError> e;
    for (const Residual &q : all)
        if (q.view == k) e.push_back(PointError{std::hypot(q.eu, q.ev), std::hypot(q.u - cam.cx, q.v - cam.cy)});
    return e;
}

// Whether the worst `drop` points of e (sorted worst first) all lie in the
// outer quarter of the view's radii, and beyond half the image's half
// diagonal (half_diag): the lens model, not the points, is short.
bool errors_at_edge(const std::vector<PointError> &e, std::size_t drop, double half_diag) {
    std::vector<double> radii;
    for (const PointError &p : e) radii.push_back(p.r);
    std::sort(radii.begin(), radii.end());
    const double outer = std::max(radii[(radii.size() * 3) / 4], 0.5 * half_diag);
    for (std::size_t j = 0; j < drop; ++j)
        if (e[j].r < outer) return false;
    return true;
}

// The likely cause of flagged view k (bar: the RMS above which it is flagged).
void explain_flag(const CornerSet &set, const CalibResult &r, const std::vector<Residual> &all, std::size_t k,
                  double bar, const ViewCheck &chk, ViewResult *v) {
    if (view_faulty(chk)) {
        v->cause = chk.cause;
        v->cause_detail = chk.detail;
        return;
    }
    std::vector<PointError> e = view_errors(all, r.camera, k);
    std::sort(e.begin(), e.end(), [](const PointError &a, const PointError &b) { return a.e > b.e; });
    // The fewest worst points (at most a tenth) without which the view is under the bar.
    const std::size_t most = std::max<std::size_t>(1, e.size() / 10);
    std::size_t drop = 0;
    double rest = 0;
    for (std::size_t n = 1; n <= most && n < e.size() && drop == 0; ++n) {
        double ss = 0;
        for (std::size_t j = n; j < e.size(); ++j) ss += e[j].e * e[j].e;
        rest = std::sqrt(ss / static_cast<double>(e.size() - n));
        if (rest <= bar) drop = n;
    }
    char b[400];
    if (drop > 0 && errors_at_edge(e, drop, 0.5 * std::hypot(set.width, set.height))) {
        v->cause = "lens edge";
        std::snprintf(b, sizeof b, "%zu of its points, all among the farthest from the principal point, carry the "
                                   "error (largest %.3g px; %.3g px RMS without them): the lens model falls short "
                                   "there (more distortion terms, or views that cover the image edge)", drop, e[0].e, rest);
    } else if (drop > 0) {
        v->cause = "outlier points";
        std::snprintf(b, sizeof b, "%zu of its %zu points carry the error (largest %.3g px; %.3g px RMS without them); "
                                   "--robust rejects such points", drop, e.size(), e[0].e, rest);
    } else if (e.size() > most) {
        v->cause = "unknown";
        std::snprintf(b, sizeof b, "the whole view fits badly (%.3g px RMS without its worst %zu points): blur, motion, "
                                   "a board that is not flat, or another board", rest, most);
    } else {
        v->cause = "unknown";
        std::snprintf(b, sizeof b, "%zu of its points project: too few to say why", e.size());
    }
    v->cause_detail = b;
}

}  // namespace

std::vector<Residual> residuals(const CornerSet &set, const CalibResult &r) {
    const zcal_camera cam = to_zcal(r.camera);
    std::vector<Residual> res;
    for (std::size_t k = 0; k < r.views.size(); ++k) {
        zcal_pose pose;
        for (int j = 0; j < 3; ++j) {
            pose.rvec[j] = static_cast<zcal_real>(r.views[k].rvec[j]);
            pose.tvec[j] = static_cast<zcal_real>(r.views[k].tvec[j]);
        }
        for (const CornerPoint &p : set.views[r.used_index[k]].points) {
            zcal_real X[3] = {static_cast<zcal_real>(p.X), static_cast<zcal_real>(p.Y), 0};
            zcal_real uv[2];
            if (zcal_camera_project(&cam, &pose, X, uv, nullptr) != ZCAL_OK) continue;
            res.push_back(Residual{p.u, p.v, p.u - static_cast<double>(uv[0]), p.v - static_cast<double>(uv[1]), k});
        }
    }
    return res;
}

void flag_views(const CornerSet &set, CalibResult *r) {
    std::vector<double> rms;
    std::vector<ViewCheck> chk(r->views.size());
    for (std::size_t k = 0; k < r->views.size(); ++k) {
        chk[k] = check_view(set.views[r->used_index[k]]);
        r->views[k].spacing_ratio =
            chk[k].kind == ViewCheck::Kind::NotLattice || chk[k].pairs == 0 ? -1 : chk[k].min_ratio;
        if (!r->views[k].rejected) rms.push_back(r->views[k].rms);
    }
    double bar = -1;  // no RMS rule with fewer than 3 views
    if (rms.size() >= 3) {
        std::sort(rms.begin(), rms.end());
        const std::size_t n = rms.size();
        r->median_view_rms = n % 2 ? rms[n / 2] : 0.5 * (rms[n / 2 - 1] + rms[n / 2]);
        bar = std::max(kFlagRatio * r->median_view_rms, kFlagFloorPx);
    }
    std::vector<Residual> all;  // computed for the first flag only
    for (std::size_t k = 0; k < r->views.size(); ++k) {
        ViewResult &v = r->views[k];
        if (v.rejected) continue;
        v.rms_ratio = r->median_view_rms > 0 ? v.rms / r->median_view_rms : 0;
        // Far above the rest, or corners that are merged or out of order whatever the RMS
        // (when most views are spoilt, the median is too).
        if (!(bar >= 0 && v.rms > bar) && !view_faulty(chk[k])) continue;
        v.flagged = true;
        ++r->flagged_views;
        if (all.empty() && !view_faulty(chk[k])) all = residuals(set, *r);
        explain_flag(set, *r, all, k, bar, chk[k], &v);
    }
}

CornerSet kept_points(const CornerSet &set, const CalibResult &zcal) {
    CornerSet out;
    out.width = set.width;
    out.height = set.height;
    for (std::size_t k = 0; k < zcal.views.size(); ++k) {
        const ViewResult &v = zcal.views[k];
        if (v.rejected) continue;
        const CornerView &src = set.views[zcal.used_index[k]];
        CornerView cv{src.name, src.first_line, {}};
        for (std::size_t j = 0; j < src.points.size(); ++j)
            if (j >= v.outlier.size() || !v.outlier[j]) cv.points.push_back(src.points[j]);
        out.views.push_back(std::move(cv));
    }
    return out;
}

}  // namespace zc
