// Random calibration problems for the stress test: hard but solvable.
//
// Each problem is a camera drawn at random (image 640x480 to 4000x3000,
// principal point up to 25% off centre, k1 in [-0.6, 0.3], k2 in
// [-0.2, 0.2], small tangential terms), 3 to 15 views of a chessboard tilted
// up to 70 degrees, and 0.2 px of Gaussian noise. Every point lies inside the
// image and inside the radius where the true lens is still monotonic, no
// board is seen nearly edge-on (its normal within 75 degrees of the line of
// sight), so
// the data are what a real lens of that shape would give; the image corners
// may lie beyond that radius (a polynomial lens that folds where no board
// reached). A seed gives the same problem on every machine (mt19937_64 and our
// own draws on it).
#ifndef ZCAL_STRESS_GEN_HPP
#define ZCAL_STRESS_GEN_HPP

#include <cstdint>
#include <string>
#include <vector>

#include "calib.hpp"
#include "corners.hpp"

namespace zs {

struct GenOptions {
    double noise = 0.2;       // pixels, Gaussian on u and v
    double max_tilt_deg = 70;     // board tilt about an axis in its plane, from the optical axis
    double max_los_deg = 75;      // angle between the board normal and the line of sight to it
    int min_views = 3, max_views = 15;
    int min_width = 640, max_width = 4000;
    double max_pp_offset = 0.25;  // fraction of the image size
    double shallow_share = 0;     // share of problems whose boards all tilt 3..12 degrees only
};

struct Problem {
    std::uint64_t seed = 0;
    zc::Camera truth;
    zc::Dist model = zc::Dist::K1K2P1P2K3;
    zc::CornerSet set;                 // pixels rounded to float32 (what OpenCV sees)
    std::vector<std::array<double, 3>> rvec, tvec;  // true poses
    int cols = 0, rows = 0;
    double square = 1;
    double r_fold = 0;      // normalised radius where r L(r) of the true lens stops increasing (1e9: never)
    double r_obs = 0;       // largest undistorted normalised radius of a point
    double max_tilt = 0;    // largest view tilt, degrees
    bool shallow = false;   // every board tilted 3..12 degrees (weakly determined focal length)
};

// Problem number `index` of the family started by `seed`. Returns false with
// *err when no placement was found (the caller skips that index).
bool generate(const GenOptions &opt, std::uint64_t seed, std::uint64_t index, Problem *p,
              std::string *err);

// Where r (1 + k1 r^2 + k2 r^4 + k3 r^6) stops increasing (1e9 if it never does
// below r = 10).
double fold_radius(const zc::Camera &c);

}  // namespace zs

#endif
