// Geometry checks of a detected view: see viewcheck.hpp.
#include "viewcheck.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <utility>
#include <vector>

namespace zc {

namespace {

using Cell = std::pair<long, long>;  // (i, j): column, row on the lattice

// The step of a lattice coordinate and each value's integer index from the
// smallest; false when the values are not integer multiples of one step.
bool lattice_axis(const std::vector<double> &vals, std::vector<long> *idx) {
    std::vector<double> s(vals);
    std::sort(s.begin(), s.end());
    const double span = s.back() - s.front();
    if (!(span > 0)) return false;
    const double tol = 1e-9 * std::max(span, std::max(std::fabs(s.front()), std::fabs(s.back())));
    double step = span;
    for (std::size_t k = 1; k < s.size(); ++k)
        if (s[k] - s[k - 1] > tol) step = std::min(step, s[k] - s[k - 1]);
    idx->clear();
    for (double x : vals) {
        double q = (x - s.front()) / step;
        long i = std::lround(q);
        // A thousandth of a step: board coordinates written with a few decimals
        // (a square of 1/30 as 0.033333) still make a lattice.
        if (std::fabs(q - static_cast<double>(i)) > 1e-3) return false;
        idx->push_back(i);
    }
    return true;
}

struct Lattice {
    std::map<Cell, std::size_t> at;  // (i, j) -> point index
    std::set<std::pair<Cell, Cell>> merged;  // neighbour pairs below kMergeFraction of their spacing
    const CornerView *v = nullptr;
    double dist(const Cell &a, const Cell &b) const {
        const CornerPoint &p = v->points[at.at(a)], &q = v->points[at.at(b)];
        return std::hypot(p.u - q.u, p.v - q.v);
    }
    bool has(const Cell &c) const { return at.count(c) != 0; }
};

bool build_lattice(const CornerView &v, Lattice *L) {
    if (v.points.size() < 4) return false;
    std::vector<double> xs, ys;
    for (const CornerPoint &p : v.points) {
        xs.push_back(p.X);
        ys.push_back(p.Y);
    }
    std::vector<long> ix, iy;
    if (!lattice_axis(xs, &ix) || !lattice_axis(ys, &iy)) return false;
    L->v = &v;
    for (std::size_t k = 0; k < ix.size(); ++k)
        if (!L->at.emplace(Cell(ix[k], iy[k]), k).second) return false;  // a board point twice
    return true;
}

std::string cell_name(const Cell &c) { return "(" + std::to_string(c.first) + "," + std::to_string(c.second) + ")"; }

// The median image length of the neighbour edges along (di, dj) whose first
// corner lies within two steps of a, other than the edge a-b itself; 0 if none.
double local_spacing(const Lattice &L, const Cell &a, long di, long dj) {
    std::vector<double> len;
    for (long s = -2; s <= 2; ++s)
        for (long t = -2; t <= 2; ++t) {
            if (s == 0 && t == 0) continue;
            Cell p(a.first + s, a.second + t), q(a.first + s + di, a.second + t + dj);
            if (L.has(p) && L.has(q)) len.push_back(L.dist(p, q));
        }
    if (len.empty()) return 0;
    std::nth_element(len.begin(), len.begin() + static_cast<long>(len.size() / 2), len.end());
    return len[len.size() / 2];
}

void check_merged(Lattice &L, ViewCheck *r) {
    double worst = -1;
    std::string detail;
    for (const auto &e : L.at) {
        const Cell &a = e.first;
        for (int dir = 0; dir < 2; ++dir) {
            const long di = dir == 0 ? 1 : 0, dj = dir == 0 ? 0 : 1;
            Cell b(a.first + di, a.second + dj);
            if (!L.has(b)) continue;
            double ref = local_spacing(L, a, di, dj);
            if (!(ref > 0)) continue;
            ++r->pairs;
            double d = L.dist(a, b), ratio = d / ref;
            if (ratio < kMergeFraction) L.merged.insert(std::make_pair(a, b));
            if (worst < 0 || ratio < worst) {
                worst = ratio;
                char buf[160];
                std::snprintf(buf, sizeof buf, "%s-%s %.3g px apart, local spacing %.3g px", cell_name(a).c_str(),
                              cell_name(b).c_str(), d, ref);
                detail = buf;
            }
        }
    }
    r->min_ratio = worst < 0 ? 0 : worst;
    if (worst >= 0 && worst < kMergeFraction) {
        r->kind = ViewCheck::Kind::Merged;
        r->cause = "merged corners";
        char lim[48];
        std::snprintf(lim, sizeof lim, " (less than %g of it)", kMergeFraction);
        r->detail = detail + lim;
    }
}

// z of (b - a) x (c - b)
double turn(const CornerPoint &a, const CornerPoint &b, const CornerPoint &c) {
    return (b.u - a.u) * (c.v - b.v) - (b.v - a.v) * (c.u - b.u);
}

void check_order(const Lattice &L, ViewCheck *r) {
    struct Quad { Cell c; double t[4]; };
    std::vector<Quad> quads;
    double area = 0;
    for (const auto &e : L.at) {
        const Cell &a = e.first;
        Cell k[4] = {a, Cell(a.first + 1, a.second), Cell(a.first + 1, a.second + 1), Cell(a.first, a.second + 1)};
        if (!L.has(k[1]) || !L.has(k[2]) || !L.has(k[3])) continue;
        // A cell with a merged edge is degenerate, not misordered: check_merged reports it.
        if (L.merged.count(std::make_pair(k[0], k[1])) || L.merged.count(std::make_pair(k[3], k[2])) ||
            L.merged.count(std::make_pair(k[0], k[3])) || L.merged.count(std::make_pair(k[1], k[2])))
            continue;
        const CornerPoint *p[4];
        for (int m = 0; m < 4; ++m) p[m] = &L.v->points[L.at.at(k[m])];
        Quad q{a, {}};
        for (int m = 0; m < 4; ++m) {
            q.t[m] = turn(*p[m], *p[(m + 1) % 4], *p[(m + 2) % 4]);
            area += q.t[m];
        }
        quads.push_back(q);
    }
    r->cells = quads.size();
    const double sign = area < 0 ? -1.0 : 1.0;
    for (const Quad &q : quads)
        for (int m = 0; m < 4; ++m)
            if (!(sign * q.t[m] > 0)) {
                r->kind = ViewCheck::Kind::Order;
                r->cause = "grid order";
                r->detail = "the cell at " + cell_name(q.c) + " is folded or not convex (corners out of order)";
                return;
            }
}

}  // namespace

ViewCheck check_view(const CornerView &v) {
    ViewCheck r;
    Lattice L;
    if (!build_lattice(v, &L)) {
        r.kind = ViewCheck::Kind::NotLattice;
        r.cause = "not a lattice";
        r.detail = "board points not on a regular grid: not checked";
        return r;
    }
    // Both, order first: a misordered corner also makes edges look merged
    // (a reversed row turns its neighbours' edges into long diagonals), while a
    // merged pair's cells are left out of the order check.
    ViewCheck merged;
    check_merged(L, &merged);
    check_order(L, &r);
    r.pairs = merged.pairs;
    r.min_ratio = merged.min_ratio;
    if (r.kind == ViewCheck::Kind::Ok && merged.kind == ViewCheck::Kind::Merged) {
        r.kind = merged.kind;
        r.cause = merged.cause;
        r.detail = merged.detail;
    }
    return r;
}

}  // namespace zc
