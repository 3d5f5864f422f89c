// Independent checks on zcal-cli's JSON output (acceptance criteria of the
// host tools). It recomputes every difference from the numbers themselves
// rather than trusting the tool's own verdict.
//
//   check_results compare CMP.json             zcal on OpenCV's minimum (double tolerances)
//   check_results f32 DOUBLE.json F32.json     float build close to the double build
//   check_results skew NOSKEW.json SKEW.json   skew estimated, RMS not above the zero-skew RMS
//   check_results truth CORNERS CAL.json REL   synthetic truth recovered within REL
//   check_results sigma CORNERS CAL.json K     each free parameter within K std devs of the truth
//   check_results refused CAL.json NAME STATUS [NAME STATUS...]   views refused by name
//   check_results same A.json B.json REL       two calibrations agree (camera, RMS)
//   check_results pose POSE.json TOL           zcal's best pose within TOL of OpenCV's in every view
//   check_results get FILE.json KEY[.KEY...]   print one value
//
// Exit 0 when the check holds, 1 when it does not, 2 on unusable input.
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

using nlohmann::json;

namespace {

int bad = 0;

json load(const char *path) {
    std::ifstream f(path);
    if (!f) {
        std::fprintf(stderr, "check_results: cannot read %s\n", path);
        std::exit(2);
    }
    try {
        return json::parse(f);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "check_results: %s: %s\n", path, e.what());
        std::exit(2);
    }
}

void need(bool ok, const char *fmt_, ...) __attribute__((format(printf, 2, 3)));
void need(bool ok, const char *fmt_, ...) {
    char buf[256];
    va_list ap;
    va_start(ap, fmt_);
    std::vsnprintf(buf, sizeof buf, fmt_, ap);
    va_end(ap);
    std::printf("  %s %s\n", ok ? "ok  " : "FAIL", buf);
    if (!ok) ++bad;
}

double num(const json &j) {
    if (!j.is_number()) {
        std::fprintf(stderr, "check_results: expected a number, got %s\n", j.dump().c_str());
        std::exit(2);
    }
    return j.get<double>();
}

bool status_ok(const json &side, const char *what) {
    if (!side.contains("status") || side["status"] != "ok") {
        std::printf("  FAIL %s status %s\n", what, side.value("status", std::string("missing")).c_str());
        ++bad;
        return false;
    }
    return true;
}

int cmd_compare(const json &j) {
    // Acceptance 1: |dfx|/fx, |dfy|/fy <= 1e-5; |dcx|, |dcy| <= 5e-3 px; |dk| <= 1e-4; |dRMS| <= 1e-5 px.
    const json &z = j.at("zcal"), &o = j.at("opencv");
    if (!status_ok(z, "zcal") || !status_ok(o, "opencv")) return 1;
    const json &zc = z["camera"], &oc = o["camera"];
    double dfx = std::fabs(num(zc["fx"]) - num(oc["fx"])) / num(oc["fx"]);
    double dfy = std::fabs(num(zc["fy"]) - num(oc["fy"])) / num(oc["fy"]);
    double dcx = std::fabs(num(zc["cx"]) - num(oc["cx"]));
    double dcy = std::fabs(num(zc["cy"]) - num(oc["cy"]));
    double dk = 0;
    for (int i = 0; i < 5; ++i) dk = std::fmax(dk, std::fabs(num(zc["dist"][i]) - num(oc["dist"][i])));
    double drms = std::fabs(num(z["rms"]) - num(o["rms"]));
    need(dfx <= 1e-5, "|dfx|/fx  = %.3g (<= %.0e)", dfx, 1e-5);
    need(dfy <= 1e-5, "|dfy|/fy  = %.3g (<= %.0e)", dfy, 1e-5);
    need(dcx <= 5e-3, "|dcx|     = %.3g px (<= %.0e)", dcx, 5e-3);
    need(dcy <= 5e-3, "|dcy|     = %.3g px (<= %.0e)", dcy, 5e-3);
    need(dk <= 1e-4, "max |dk|  = %.3g (<= %.0e)", dk, 1e-4);
    need(drms <= 1e-5, "|dRMS|    = %.3g px (<= %.0e)", drms, 1e-5);
    need(z["views"].size() == o["views"].size(), "views: zcal %zu, OpenCV %zu", z["views"].size(), o["views"].size());
    std::printf("  solve_ms: zcal %.3f, OpenCV %.3f (1 thread)\n", num(z["solve_ms"]), num(o["solve_ms"]));
    return bad ? 1 : 0;
}

int cmd_f32(const json &d, const json &f) {
    // Acceptance 2: focal within 1e-4 relative, principal point within 0.05 px, RMS within 1e-4 px.
    if (!status_ok(d, "double") || !status_ok(f, "float")) return 1;
    if (d.value("precision", "") != "double" || f.value("precision", "") != "float") {
        std::printf("  FAIL precisions are %s and %s, expected double and float\n",
                    d.value("precision", "?").c_str(), f.value("precision", "?").c_str());
        return 1;
    }
    const json &a = d["camera"], &b = f["camera"];
    double dfx = std::fabs(num(a["fx"]) - num(b["fx"])) / num(a["fx"]);
    double dfy = std::fabs(num(a["fy"]) - num(b["fy"])) / num(a["fy"]);
    double dcx = std::fabs(num(a["cx"]) - num(b["cx"]));
    double dcy = std::fabs(num(a["cy"]) - num(b["cy"]));
    double drms = std::fabs(num(d["rms"]) - num(f["rms"]));
    double dk = 0;
    for (int i = 0; i < 5; ++i) dk = std::fmax(dk, std::fabs(num(a["dist"][i]) - num(b["dist"][i])));
    need(dfx <= 1e-4, "|dfx|/fx = %.3g (<= %.0e)", dfx, 1e-4);
    need(dfy <= 1e-4, "|dfy|/fy = %.3g (<= %.0e)", dfy, 1e-4);
    need(dcx <= 0.05, "|dcx|    = %.3g px (<= %.2g)", dcx, 0.05);
    need(dcy <= 0.05, "|dcy|    = %.3g px (<= %.2g)", dcy, 0.05);
    need(drms <= 1e-4, "|dRMS|   = %.3g px (<= %.0e)", drms, 1e-4);
    std::printf("  (max |dk| = %.3g, not part of the criterion)\n", dk);
    return bad ? 1 : 0;
}

int cmd_skew(const json &n, const json &s) {
    // Acceptance 3: with --skew, skew is estimated and RMS <= the zero-skew RMS.
    if (!status_ok(n, "zero-skew") || !status_ok(s, "skew")) return 1;
    double skew = num(s["camera"]["skew"]), sd = num(s["std"]["skew"]);
    double r0 = num(n["rms"]), r1 = num(s["rms"]);
    need(num(n["camera"]["skew"]) == 0.0, "zero-skew run reports skew %g (must be exactly 0)",
         num(n["camera"]["skew"]));
    need(skew != 0.0 && sd > 0.0, "skew estimated: %.6g px, std %.3g px", skew, sd);
    // The skew model contains the zero-skew one, so its minimum cannot be higher;
    // 1e-12 px covers only the last bits of the two RMS computations.
    need(r1 <= r0 + 1e-12, "RMS with skew %.9f <= zero-skew RMS %.9f", r1, r0);
    return bad ? 1 : 0;
}

bool read_truth(const char *corners, double t[10]) {
    std::ifstream f(corners);
    std::string line, key = "# truth fx fy cx cy skew k1 k2 p1 p2 k3:";
    while (std::getline(f, line))
        if (line.compare(0, key.size(), key) == 0) {
            std::istringstream ss(line.substr(key.size()));
            for (int i = 0; i < 10; ++i)
                if (!(ss >> t[i])) return false;
            return true;
        }
    return false;
}

void camera_vec(const json &cam, double e[10]) {
    double v[5] = {num(cam["fx"]), num(cam["fy"]), num(cam["cx"]), num(cam["cy"]), num(cam["skew"])};
    for (int i = 0; i < 5; ++i) e[i] = v[i];
    for (int i = 0; i < 5; ++i) e[5 + i] = num(cam["dist"][i]);
}

const char *kNames[10] = {"fx", "fy", "cx", "cy", "skew", "k1", "k2", "p1", "p2", "k3"};

// Noisy data: the error of each estimated parameter (std > 0) against the
// truth, in units of its reported standard deviation.
int cmd_sigma(const char *corners, const json &c, double k) {
    double t[10], e[10], sd[10];
    if (!read_truth(corners, t)) {
        std::fprintf(stderr, "check_results: no truth line in %s\n", corners);
        return 2;
    }
    if (!status_ok(c, "calibration")) return 1;
    camera_vec(c["camera"], e);
    camera_vec(c["std"], sd);
    for (int i = 0; i < 10; ++i) {
        if (!(sd[i] > 0)) continue;
        double z = std::fabs(e[i] - t[i]) / sd[i];
        need(z <= k, "%s: %.6g, truth %.6g: %.2f std devs (<= %g)", kNames[i], e[i], t[i], z, k);
    }
    return bad ? 1 : 0;
}

int cmd_truth(const char *corners, const json &c, double rel) {
    std::ifstream f(corners);
    std::string line, key = "# truth fx fy cx cy skew k1 k2 p1 p2 k3:";
    double t[10];
    bool found = false;
    while (std::getline(f, line))
        if (line.compare(0, key.size(), key) == 0) {
            std::istringstream ss(line.substr(key.size()));
            found = true;
            for (double &x : t) found = found && static_cast<bool>(ss >> x);
            break;
        }
    if (!found) {
        std::fprintf(stderr, "check_results: no truth line in %s\n", corners);
        return 2;
    }
    if (!status_ok(c, "calibration")) return 1;
    const json &cam = c["camera"];
    double e[10] = {num(cam["fx"]), num(cam["fy"]), num(cam["cx"]), num(cam["cy"]), num(cam["skew"])};
    for (int i = 0; i < 5; ++i) e[5 + i] = num(cam["dist"][i]);
    const char *names[10] = {"fx", "fy", "cx", "cy", "skew", "k1", "k2", "p1", "p2", "k3"};
    double scale = t[0];  // pixels are judged relative to the focal length
    for (int i = 0; i < 10; ++i) {
        double err = std::fabs(e[i] - t[i]) / (i < 5 ? scale : 1.0);
        need(err <= rel, "%s: error %.3g %s (<= %.1g)", names[i], err, i < 5 ? "of fx" : "abs", rel);
    }
    return bad ? 1 : 0;
}

int cmd_refused(const json &c, int argc, char **argv) {
    const json &r = c.at("refused_views");
    for (int i = 0; i + 1 < argc; i += 2) {
        bool hit = false;
        for (const json &v : r) hit = hit || (v["name"] == argv[i] && v["status"] == argv[i + 1]);
        std::printf("  %s view %s refused with %s\n", hit ? "ok  " : "FAIL", argv[i], argv[i + 1]);
        if (!hit) ++bad;
        for (const json &v : c.value("views", json::array()))
            if (v["name"] == argv[i]) {
                std::printf("  FAIL refused view %s is in the solution\n", argv[i]);
                ++bad;
            }
    }
    if (r.size() != static_cast<std::size_t>(argc / 2)) {
        std::printf("  FAIL %zu views refused, expected %d: %s\n", r.size(), argc / 2, r.dump().c_str());
        ++bad;
    }
    return bad ? 1 : 0;
}

int cmd_same(const json &a, const json &b, double rel) {
    if (!status_ok(a, "first") || !status_ok(b, "second")) return 1;
    for (const char *k : {"fx", "fy", "cx", "cy", "skew"}) {
        double x = num(a["camera"][k]), y = num(b["camera"][k]);
        need(std::fabs(x - y) <= rel * std::fmax(1.0, std::fabs(x)), "%s: %.12g vs %.12g", k, x, y);
    }
    for (int i = 0; i < 5; ++i) {
        double x = num(a["camera"]["dist"][i]), y = num(b["camera"]["dist"][i]);
        need(std::fabs(x - y) <= rel * std::fmax(1.0, std::fabs(x)), "dist: %.12g vs %.12g", x, y);
    }
    need(std::fabs(num(a["rms"]) - num(b["rms"])) <= rel, "rms: %.12g vs %.12g", num(a["rms"]), num(b["rms"]));
    return bad ? 1 : 0;
}

// Rotation matrix of a Rodrigues vector.
void rodrigues(const json &r, double R[9]) {
    double v[3] = {num(r[0]), num(r[1]), num(r[2])};
    double t = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    double k[3] = {0, 0, 0};
    if (t > 0)
        for (int i = 0; i < 3; ++i) k[i] = v[i] / t;
    double c = std::cos(t), s = std::sin(t), C = 1 - c;
    R[0] = c + k[0] * k[0] * C;        R[1] = k[0] * k[1] * C - k[2] * s; R[2] = k[0] * k[2] * C + k[1] * s;
    R[3] = k[1] * k[0] * C + k[2] * s; R[4] = c + k[1] * k[1] * C;        R[5] = k[1] * k[2] * C - k[0] * s;
    R[6] = k[2] * k[0] * C - k[1] * s; R[7] = k[2] * k[1] * C + k[0] * s; R[8] = c + k[2] * k[2] * C;
}

// Rotation angle between two Rodrigues vectors (from |Ra - Rb|_F = 2 sqrt(2) sin(angle/2)).
double rotation_angle(const json &a, const json &b) {
    double A[9], B[9], f = 0;
    rodrigues(a, A);
    rodrigues(b, B);
    for (int i = 0; i < 9; ++i) f += (A[i] - B[i]) * (A[i] - B[i]);
    return 2 * std::asin(std::fmin(1.0, std::sqrt(f) / (2 * std::sqrt(2.0))));
}

// Pose: from the numbers alone, in every solved view, OpenCV's pose against
// the nearest of zcal's solutions: rotation angle and |dt| / |t| within TOL,
// and zcal's best RMS not above OpenCV's.
int cmd_pose(const json &j, double tol) {
    const json &views = j.at("views");
    need(!views.empty(), "%zu views solved", views.size());
    double worst_r = 0, worst_t = 0;
    for (const json &v : views) {
        const json &o = v.at("opencv");
        if (!o.contains("rvec")) {
            need(false, "view %s: no OpenCV pose", v.value("name", std::string("?")).c_str());
            continue;
        }
        std::size_t k = 0;
        double angle = 0;
        for (std::size_t s = 0; s < v.at("solutions").size(); ++s) {
            double a = rotation_angle(v.at("solutions")[s].at("rvec"), o.at("rvec"));
            if (s == 0 || a < angle) {
                angle = a;
                k = s;
            }
        }
        const json &z = v.at("solutions").at(k);
        double dt = 0, tn = 0;
        for (int i = 0; i < 3; ++i) {
            double d = num(z.at("tvec")[i]) - num(o.at("tvec")[i]);
            dt += d * d;
            tn += num(o.at("tvec")[i]) * num(o.at("tvec")[i]);
        }
        double rel = std::sqrt(dt / tn);
        worst_r = std::fmax(worst_r, angle);
        worst_t = std::fmax(worst_t, rel);
        if (!(angle <= tol && rel <= tol))
            need(false, "view %s: rotation %.3g rad, translation %.3g rel (<= %g)",
                 v.value("name", std::string("?")).c_str(), angle, rel, tol);
        const double best = num(v.at("solutions")[0].at("rms"));
        if (!(best <= num(o.at("rms")) * (1 + tol) + 1e-12))
            need(false, "view %s: zcal's best RMS %.9g above OpenCV's %.9g", v.value("name", std::string("?")).c_str(),
                 best, num(o.at("rms")));
        if (k != 0) std::printf("  note view %s: OpenCV's pose is zcal's solution %zu\n", v.value("name", std::string("?")).c_str(), k + 1);
    }
    need(worst_r <= tol, "drot %.2g rad over %zu views (<= %g)", worst_r, views.size(), tol);
    need(worst_t <= tol, "dt %.2g rel (<= %g)", worst_t, tol);
    return bad ? 1 : 0;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: see the comment at the top of check_results.cpp\n");
        return 2;
    }
    std::string mode = argv[1];
    if (mode == "compare") return cmd_compare(load(argv[2]));
    if (mode == "f32" && argc == 4) return cmd_f32(load(argv[2]), load(argv[3]));
    if (mode == "skew" && argc == 4) return cmd_skew(load(argv[2]), load(argv[3]));
    if (mode == "truth" && argc == 5) return cmd_truth(argv[2], load(argv[3]), std::atof(argv[4]));
    if (mode == "sigma" && argc == 5) return cmd_sigma(argv[2], load(argv[3]), std::atof(argv[4]));
    if (mode == "refused" && argc >= 5) return cmd_refused(load(argv[2]), argc - 3, argv + 3);
    if (mode == "same" && argc == 5) return cmd_same(load(argv[2]), load(argv[3]), std::atof(argv[4]));
    if (mode == "pose" && argc == 4) return cmd_pose(load(argv[2]), std::atof(argv[3]));
    if (mode == "get" && argc == 4) {
        json j = load(argv[2]);
        std::string path = argv[3];
        std::size_t s = 0;
        while (true) {
            std::size_t e = path.find('.', s);
            std::string k = path.substr(s, e == std::string::npos ? std::string::npos : e - s);
            if (j.is_array()) j = j.at(std::stoul(k));
            else j = j.at(k);
            if (e == std::string::npos) break;
            s = e + 1;
        }
        std::printf("%s\n", j.is_string() ? j.get<std::string>().c_str() : j.dump().c_str());
        return 0;
    }
    std::fprintf(stderr, "check_results: bad arguments\n");
    return 2;
}
