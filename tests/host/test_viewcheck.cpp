// Unit tests of the view geometry checks (host_tools/viewcheck.cpp): grids
// seen through random homographies and a strong barrel lens pass, whole or cut
// down to a random part (ChArUco views); merged pairs and swapped or reversed
// corners are caught and named; sets that are not a lattice are not judged.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "viewcheck.hpp"
#include "expect.hpp"

namespace {

struct Homography {
    double h[9];
};

// A board of cols x rows corners (square s) seen at tilt `tilt` degrees about
// a random axis, filling part of a 1280x960 image, with radial distortion k1.
Homography random_pose(std::mt19937 &rng, double tilt_deg, double s, int cols, int rows) {
    std::uniform_real_distribution<double> u(-1, 1);
    const double f = 800, pi = 3.14159265358979;
    const double a = u(rng) * pi, t = tilt_deg * pi / 180;
    const double ax[3] = {std::cos(a), std::sin(a), 0};
    // Rodrigues for axis ax, angle t
    const double c = std::cos(t), sn = std::sin(t), C = 1 - c;
    const double R[9] = {c + ax[0] * ax[0] * C, ax[0] * ax[1] * C - ax[2] * sn, ax[0] * ax[2] * C + ax[1] * sn,
                         ax[1] * ax[0] * C + ax[2] * sn, c + ax[1] * ax[1] * C, ax[1] * ax[2] * C - ax[0] * sn,
                         ax[2] * ax[0] * C - ax[1] * sn, ax[2] * ax[1] * C + ax[0] * sn, c + ax[2] * ax[2] * C};
    const double w = (cols - 1) * s, hgt = (rows - 1) * s;
    const double T[3] = {-R[0] * w / 2 - R[1] * hgt / 2 + 0.2 * u(rng) * w, -R[3] * w / 2 - R[4] * hgt / 2 + 0.2 * u(rng) * hgt,
                         -R[6] * w / 2 - R[7] * hgt / 2 + 1.6 * w};
    Homography H;
    const double K[9] = {f, 0, 640, 0, f, 480, 0, 0, 1};
    const double M[9] = {R[0], R[1], T[0], R[3], R[4], T[1], R[6], R[7], T[2]};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double v = 0;
            for (int k = 0; k < 3; ++k) v += K[i * 3 + k] * M[k * 3 + j];
            H.h[i * 3 + j] = v;
        }
    return H;
}

zc::CornerView grid_view(const Homography &H, int cols, int rows, double s, double k1) {
    zc::CornerView v;
    v.name = "v";
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < cols; ++i) {
            const double X = i * s, Y = j * s;
            const double *h = H.h;
            const double z = h[6] * X + h[7] * Y + h[8];
            double px = (h[0] * X + h[1] * Y + h[2]) / z, py = (h[3] * X + h[4] * Y + h[5]) / z;
            const double x = (px - 640) / 800, y = (py - 480) / 800, r2 = x * x + y * y;
            px = 640 + 800 * x * (1 + k1 * r2);
            py = 480 + 800 * y * (1 + k1 * r2);
            v.points.push_back(zc::CornerPoint{X, Y, px, py});
        }
    return v;
}

zc::CornerPoint &at(zc::CornerView &v, int cols, int i, int j) { return v.points[static_cast<std::size_t>(j * cols + i)]; }

void test_good_views() {
    std::mt19937 rng(7);
    int bad = 0, n = 0;
    double worst = 1e9;
    for (int rep = 0; rep < 600; ++rep) {
        const double tilt = 75.0 * (rep % 6) / 5.0;  // 0 .. 75 degrees
        const double s = rep % 3 == 0 ? 0.02423 : 1.0;
        Homography H = random_pose(rng, tilt, s, 9, 6);
        zc::CornerView v = grid_view(H, 9, 6, s, rep % 2 ? -0.25 : 0.0);
        zc::ViewCheck c = zc::check_view(v);
        ++n;
        if (c.kind != zc::ViewCheck::Kind::Ok) {
            ++bad;
            std::printf("  tilt %.0f: %s %s\n", tilt, c.cause.c_str(), c.detail.c_str());
        }
        worst = std::min(worst, c.min_ratio);
    }
    expect(bad == 0, "600 good 9x6 views (tilt 0..75 degrees, k1 0 or -0.25): none faulted (" + std::to_string(bad) + ")");
    expect(worst > 0.6, "good views: smallest neighbour distance / local spacing " + std::to_string(worst) + " > 0.6");
    std::printf("  good views: %d checked, smallest distance / local spacing %.3f\n", n, worst);
}

void test_merged() {
    std::mt19937 rng(11);
    for (int rep = 0; rep < 50; ++rep) {
        Homography H = random_pose(rng, 40, 1, 9, 6);
        zc::CornerView v = grid_view(H, 9, 6, 1, -0.2);
        const int i = rep % 8, j = rep % 6;
        zc::CornerPoint &a = at(v, 9, i, j), &b = at(v, 9, i + 1, j);
        a.u = b.u + 0.001;
        a.v = b.v;
        zc::ViewCheck c = zc::check_view(v);
        const std::string want = "(" + std::to_string(i) + "," + std::to_string(j) + ")-(" + std::to_string(i + 1) + "," +
                                 std::to_string(j) + ")";
        expect(c.kind == zc::ViewCheck::Kind::Merged && c.cause == "merged corners" &&
                   c.detail.find(want) != std::string::npos,
               "a merged pair " + want + " is caught and named: " + c.detail);
    }
    // Four pairs of one column merged at once (as cornerSubPix did on a wide-angle view).
    Homography H = random_pose(rng, 30, 1, 8, 6);
    zc::CornerView v = grid_view(H, 8, 6, 1, -0.3);
    for (int j : {0, 1, 2, 4}) at(v, 8, 0, j) = zc::CornerPoint{0, static_cast<double>(j), at(v, 8, 1, j).u, at(v, 8, 1, j).v};
    zc::ViewCheck c = zc::check_view(v);
    expect(c.kind == zc::ViewCheck::Kind::Merged, "four pairs merged in columns 0/1: caught (" + c.detail + ")");
    // A vertical pair.
    v = grid_view(H, 8, 6, 1, 0);
    at(v, 8, 3, 2).u = at(v, 8, 3, 3).u;
    at(v, 8, 3, 2).v = at(v, 8, 3, 3).v + 0.01;
    c = zc::check_view(v);
    expect(c.kind == zc::ViewCheck::Kind::Merged && c.detail.find("(3,2)-(3,3)") != std::string::npos,
           "a merged vertical pair is caught: " + c.detail);
}

void test_order() {
    std::mt19937 rng(13);
    for (int rep = 0; rep < 30; ++rep) {
        Homography H = random_pose(rng, 35, 1, 9, 6);
        zc::CornerView v = grid_view(H, 9, 6, 1, -0.1);
        const int i = 1 + rep % 6, j = rep % 6;
        std::swap(at(v, 9, i, j).u, at(v, 9, i + 1, j).u);  // two neighbours swapped
        std::swap(at(v, 9, i, j).v, at(v, 9, i + 1, j).v);
        zc::ViewCheck c = zc::check_view(v);
        expect(c.kind == zc::ViewCheck::Kind::Order && c.cause == "grid order",
               "swapped neighbours in row " + std::to_string(j) + ": grid order (" + c.cause + ": " + c.detail + ")");
    }
    Homography H = random_pose(rng, 20, 1, 9, 6);
    const zc::CornerView v = grid_view(H, 9, 6, 1, 0);
    zc::CornerView w = v;
    for (int i = 0; i < 9; ++i) {  // row 2 reversed: corner i gets the pixel of corner 8 - i
        at(w, 9, i, 2).u = v.points[static_cast<std::size_t>(2 * 9 + 8 - i)].u;
        at(w, 9, i, 2).v = v.points[static_cast<std::size_t>(2 * 9 + 8 - i)].v;
    }
    zc::ViewCheck c = zc::check_view(w);
    expect(c.kind == zc::ViewCheck::Kind::Order, "a reversed row: grid order (" + c.cause + ": " + c.detail + ")");
    // The whole grid mirrored is consistent: a board seen from behind, not a fault.
    zc::CornerView m = grid_view(H, 9, 6, 1, 0);
    for (zc::CornerPoint &p : m.points) p.u = 1279 - p.u;
    c = zc::check_view(m);
    expect(c.kind == zc::ViewCheck::Kind::Ok, "a mirrored grid is consistent (" + c.cause + ")");
}

void test_partial_and_lattice() {
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(0, 1);
    int bad = 0, checked = 0, caught = 0;
    for (int rep = 0; rep < 200; ++rep) {
        Homography H = random_pose(rng, 50, 0.04, 11, 8);
        zc::CornerView full = grid_view(H, 11, 8, 0.04, -0.25), part;
        for (const zc::CornerPoint &p : full.points)
            if (u(rng) < 0.6) part.points.push_back(p);
        zc::ViewCheck c = zc::check_view(part);
        bad += c.kind != zc::ViewCheck::Kind::Ok;
        checked += c.kind == zc::ViewCheck::Kind::Ok && c.pairs > 0 && c.cells > 0;
        // The same partial view with one corner pulled onto a neighbour it has in the subset.
        for (std::size_t k = 0; k < part.points.size(); ++k) {
            const zc::CornerPoint &a = part.points[k];
            std::size_t m = 0;
            while (m < part.points.size() &&
                   !(std::fabs(part.points[m].X - a.X - 0.04) < 1e-9 && std::fabs(part.points[m].Y - a.Y) < 1e-9))
                ++m;
            if (m == part.points.size()) continue;
            zc::CornerView merged = part;
            merged.points[k].u = part.points[m].u + 0.002;
            merged.points[k].v = part.points[m].v;
            caught += zc::check_view(merged).kind == zc::ViewCheck::Kind::Merged;
            break;
        }
    }
    expect(bad == 0, "200 random 60% subsets of an 11x8 grid (ChArUco-like partial views): all a lattice, no fault (" +
                         std::to_string(bad) + " not)");
    // A sparse subset can lack a whole cell, or the parallel edges a pair's spacing is taken
    // from (then that pair is not judged): 199 of the 200 (seed 17) have both.
    expect(checked >= 195, "... with neighbour pairs and cells checked in " + std::to_string(checked) + " (>= 195)");
    expect(caught >= 195, "... and with one corner pulled onto its neighbour, caught as merged in " +
                              std::to_string(caught) + " (>= 195)");
    // Rectangular spacing.
    zc::CornerView r;
    for (int j = 0; j < 5; ++j)
        for (int i = 0; i < 7; ++i) r.points.push_back(zc::CornerPoint{i * 0.03, j * 0.02, 100 + i * 30.0, 50 + j * 20.0});
    zc::ViewCheck c = zc::check_view(r);
    expect(c.kind == zc::ViewCheck::Kind::Ok && c.pairs == 58 && c.cells == 24,
           "7x5 lattice with 0.03 x 0.02 spacing: " + std::to_string(c.pairs) + " pairs, " + std::to_string(c.cells) + " cells");
    // Not lattices: not judged.
    zc::CornerView z;
    for (int k = 0; k < 20; ++k) z.points.push_back(zc::CornerPoint{u(rng), u(rng), 100 * u(rng), 100 * u(rng)});
    expect(zc::check_view(z).kind == zc::ViewCheck::Kind::NotLattice, "random board points: not a lattice");
    zc::CornerView few;
    for (int k = 0; k < 3; ++k) few.points.push_back(zc::CornerPoint{k * 1.0, 0, k * 10.0, 0});
    expect(zc::check_view(few).kind == zc::ViewCheck::Kind::NotLattice, "3 points: not judged");
    zc::CornerView dup = r;
    dup.points.push_back(r.points[3]);
    expect(zc::check_view(dup).kind == zc::ViewCheck::Kind::NotLattice, "a board point twice: not a lattice");
    zc::CornerView line;
    for (int k = 0; k < 9; ++k) line.points.push_back(zc::CornerPoint{k * 1.0, 0, k * 10.0, 5});
    expect(zc::check_view(line).kind == zc::ViewCheck::Kind::NotLattice, "one row: not a lattice (no second axis)");
}

}  // namespace

int main() {
    test_good_views();
    test_merged();
    test_order();
    test_partial_and_lattice();
    std::printf("test_viewcheck: %d checks, %d failed\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
