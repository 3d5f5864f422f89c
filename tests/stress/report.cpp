// The stress test's figures and verdict, from the files stress and stress-f32
// wrote (one line per problem, tab-separated, with a header).
//
//   stress-report [--title T] [--out REPORT.md] [--check] DOUBLE.tsv FLOAT.tsv
//
// Definitions (the same in the README):
//   reference minimum  the lower RMS of cv::calibrateCamera from its own start
//                      and from the true camera;
//   well-posed         reference RMS below 0.5 px (0.2 px noise: the model fits
//                      and the minimum is the true one);
//   reached (double)   zcal returned ZCAL_OK with an RMS at most 1e-5 px above
//                      the reference (lower counts: zcal found a better one);
//   reached (float)    ZCAL_OK with fx within 1e-4 relative of the double build.
// With --check the exit status is 1 unless, over the well-posed problems, the
// double build reached 100%, the float build at least 99.5%, and no problem
// whose reference RMS is below 0.5 px was refused by the double build.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "zcal.h"

namespace {

struct Row {
    std::map<std::string, std::string> f;
    double num(const std::string &k) const {
        auto it = f.find(k);
        if (it == f.end()) return NAN;
        try {
            return std::stod(it->second);
        } catch (...) {
            return NAN;
        }
    }
    const std::string &str(const std::string &k) const {
        static const std::string none;
        auto it = f.find(k);
        return it == f.end() ? none : it->second;
    }
};

bool read_rows(const std::string &path, std::vector<Row> *out) {
    std::ifstream in(path);
    if (!in) return false;
    std::string line;
    std::vector<std::string> head;
    if (!std::getline(in, line)) return false;
    {
        std::stringstream ss(line);
        std::string x;
        while (std::getline(ss, x, '\t')) head.push_back(x);
    }
    while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::string x;
        Row r;
        std::size_t i = 0;
        while (std::getline(ss, x, '\t') && i < head.size()) r.f[head[i++]] = x;
        if (i == head.size()) out->push_back(r);
    }
    return true;
}

double pct(std::size_t a, std::size_t b) { return b ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : 0.0; }

struct Quant {
    std::vector<double> v;
    void add(double x) { if (std::isfinite(x)) v.push_back(x); }
    double q(double p) {
        if (v.empty()) return NAN;
        std::sort(v.begin(), v.end());
        std::size_t k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
        return v[std::min(k, v.size() - 1)];
    }
    double mean() const {
        double s = 0;
        for (double x : v) s += x;
        return v.empty() ? NAN : s / static_cast<double>(v.size());
    }
};

// The counts and distributions the report prints, over both files.
struct Tally {
    std::size_t n = 0, wp = 0, reached = 0, cv_own = 0, cv_own_wp = 0, refused_low = 0, float_wp = 0,
                float_ok = 0, retried = 0, float_refused = 0, float_singular = 0;
    std::map<std::string, std::size_t> status, init, fstatus;
    std::size_t weak = 0, corners = 0;
    Quant iters, ms, starts, fx_rel, fiters;
    std::vector<std::string> failures, ffailures, refusals;

    // Every well-posed problem must have its float row, or the float rate means nothing.
    bool pass() const {
        return wp > 0 && float_wp == wp && reached == wp && refused_low == 0 && float_refused == 0 &&
               float_ok * 1000 >= float_wp * 995;
    }

    // The double build's row r of a problem (and its float row, when fby has it).
    void add(const Row &r, const std::map<std::string, const Row *> &fby) {
        const double ref = r.num("ref_rms"), z = r.num("z_rms");
        const bool well = ref < 0.5;
        const bool ok = r.str("status") == "ok";
        const bool reach = ok && z <= ref + 1e-5;
        const bool cv_reach = r.num("cv_rms") <= ref + 1e-5;
        status[r.str("status")]++;
        cv_own += cv_reach;
        if (ok) {
            init[r.str("z_init")]++;
            iters.add(r.num("z_iter"));
            starts.add(r.num("z_starts"));
            retried += r.num("z_starts") > 1;
            const unsigned fl = static_cast<unsigned>(r.num("z_flags"));
            weak += (fl & ZCAL_RESULT_WEAK) != 0;
            corners += (fl & ZCAL_RESULT_CORNERS_BEYOND_VALID) != 0;
        }
        ms.add(r.num("z_ms"));
        if (!ok && ref < 0.5) {
            ++refused_low;
            refusals.push_back(r.str("id") + " " + r.str("status"));
        }
        if (!well) return;
        ++wp;
        cv_own_wp += cv_reach;
        reached += reach;
        if (!reach) {
            char b[256];
            std::snprintf(b, sizeof b, "%s: %s, RMS %.6g against %.6g (views %s, k1 %.3f, r_obs %.2f)",
                          r.str("id").c_str(), r.str("status").c_str(), z, ref, r.str("views").c_str(),
                          r.num("k1"), r.num("r_obs"));
            failures.push_back(b);
        }
        auto it = fby.find(r.str("id"));
        if (it != fby.end()) add_float(*it->second, r, ok);
    }

    // The float build's row q of a well-posed problem whose double row is r (ok: double succeeded).
    void add_float(const Row &q, const Row &r, bool ok) {
        ++float_wp;
        fstatus[q.str("status")]++;
        const double rel = std::fabs(q.num("z_fx") - r.num("z_fx")) / std::fabs(r.num("z_fx"));
        const bool fok = q.str("status") == "ok" && ok && rel <= 1e-4;
        if (q.str("status") == "ok") {
            fx_rel.add(rel);
            fiters.add(q.num("z_iter"));
        }
        float_ok += fok;
        if (q.str("status") != "ok") {
            // refusals the precision can explain: a Schur complement singular in float
            const bool singular = q.str("status") == "ZCAL_ERR_PARALLEL_VIEWS" ||
                                  q.str("status") == "ZCAL_ERR_PURE_TRANSLATION";
            (singular ? float_singular : float_refused) += 1;
        }
        if (!fok) {
            char b[256];
            std::snprintf(b, sizeof b, "%s: %s, fx %.4g relative from double (views %s, std(fx)/fx %.2g)",
                          q.str("id").c_str(), q.str("status").c_str(), rel, r.str("views").c_str(),
                          r.num("z_sfx") / r.num("z_fx"));
            ffailures.push_back(b);
        }
    }
};

// The title, the rate table and the summary lines.
void write_summary(std::ostream &o, const std::string &title, Tally &t) {
    char b[1024];
    o << "## " << title << "\n\n";
    std::snprintf(b, sizeof b,
                  "%zu problems, %zu well-posed (reference RMS < 0.5 px).\n\n"
                  "| | reached the reference minimum | rate |\n|---|---:|---:|\n"
                  "| zcal, double (RMS within 1e-5 px) | %zu / %zu | %.2f%% |\n"
                  "| zcal, float (fx within 1e-4 of double) | %zu / %zu | %.2f%% |\n"
                  "| OpenCV 4.6 from its own start | %zu / %zu | %.2f%% |\n\n",
                  t.n, t.wp, t.reached, t.wp, pct(t.reached, t.wp), t.float_ok, t.float_wp, pct(t.float_ok, t.float_wp),
                  t.cv_own_wp, t.wp, pct(t.cv_own_wp, t.wp));
    o << b;
    std::snprintf(b, sizeof b,
                  "- refusals of problems whose reference RMS is below 0.5 px: double %zu; float %zu, and %zu "
                  "numerically singular in float (listed below)\n"
                  "- LM iterations of the returned solution (double): mean %.1f, median %.0f, 99%% %.0f, max %.0f "
                  "(bound %d); float: mean %.1f, max %.0f\n"
                  "- starts tried: more than one on %zu problems (%.1f%%), max %.0f\n"
                  "- float against double, |dfx|/fx: median %.2g, 99%% %.2g, max %.2g\n"
                  "- flags: weak on %zu, image corners beyond the valid radius on %zu\n"
                  "- solve time per problem, double, this machine: median %.2f ms, max %.1f ms\n",
                  t.refused_low, t.float_refused, t.float_singular, t.iters.mean(), t.iters.q(0.5), t.iters.q(0.99),
                  t.iters.q(1.0), ZCAL_LM_DEFAULT_MAX_ITER, t.fiters.mean(),
                  t.fiters.q(1.0), t.retried, pct(t.retried, t.n), t.starts.q(1.0), t.fx_rel.q(0.5), t.fx_rel.q(0.99),
                  t.fx_rel.q(1.0), t.weak, t.corners, t.ms.q(0.5), t.ms.q(1.0));
    o << b;
    o << "- the start the solution came from:";
    for (const auto &kv : t.init) o << " " << kv.first << " " << kv.second << ";";
    o << "\n- double statuses:";
    for (const auto &kv : t.status) o << " " << kv.first << " " << kv.second << ";";
    o << "\n- float statuses (well-posed):";
    for (const auto &kv : t.fstatus) o << " " << kv.first << " " << kv.second << ";";
    o << "\n";
}

// The problems missed or refused, one list per kind (none printed when empty).
void write_lists(std::ostream &o, const Tally &t) {
    if (!t.failures.empty()) {
        o << "\nWell-posed problems the double build missed:\n";
        for (const std::string &s : t.failures) o << "- " << s << "\n";
    }
    if (!t.refusals.empty()) {
        o << "\nRefusals below 0.5 px:\n";
        for (const std::string &s : t.refusals) o << "- " << s << "\n";
    }
    if (!t.ffailures.empty()) {
        o << "\nWell-posed problems the float build missed:\n";
        for (const std::string &s : t.ffailures) o << "- " << s << "\n";
    }
}

}  // namespace

int main(int argc, char **argv) {
    std::string title = "stress test", out_path;
    bool check = false;
    std::vector<std::string> files;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--title" && i + 1 < argc) title = argv[++i];
        else if (a == "--out" && i + 1 < argc) out_path = argv[++i];
        else if (a == "--check") check = true;
        else files.push_back(a);
    }
    if (files.size() != 2) {
        std::cerr << "usage: stress-report [--title T] [--out FILE] [--check] DOUBLE.tsv FLOAT.tsv\n";
        return 2;
    }
    std::vector<Row> d, f;
    if (!read_rows(files[0], &d) || !read_rows(files[1], &f)) {
        std::cerr << "stress-report: cannot read " << files[0] << " or " << files[1] << "\n";
        return 2;
    }
    std::map<std::string, const Row *> fby;
    for (const Row &r : f) fby[r.str("id")] = &r;
    Tally t;
    t.n = d.size();
    for (const Row &r : d) t.add(r, fby);
    const bool pass = t.pass();

    std::ostringstream o;
    write_summary(o, title, t);
    write_lists(o, t);
    if (check) o << "\nverdict: " << (pass ? "PASS" : "FAIL") << "\n";
    std::cout << o.str();
    if (!out_path.empty()) {
        std::ofstream of(out_path);
        of << o.str();
    }
    return (check && !pass) ? 1 : 0;
}
