// Synthetic corner files from a known camera, for tests and benchmarks.
#ifndef ZCAL_HOST_SYNTH_HPP
#define ZCAL_HOST_SYNTH_HPP

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "calib.hpp"
#include "corners.hpp"

namespace zc {

struct SynthOptions {
    int views = 12;
    double noise = 0.0;          // Gaussian sigma on u and v, pixels
    std::uint64_t seed = 1;
    int cols = 9, rows = 6;      // inner corners
    double square = 1.0;         // board units
    int width = 640, height = 480;
    Camera camera;               // filled from a lens preset, then overridden
    int outliers = 0;            // points moved by 15..30 px in a random direction
    double max_tilt_deg = 40;    // board tilt about x and y, |angle| <= this
};

// Lens presets: "opencv" (like OpenCV's left*.jpg camera), "pinhole",
// "wide" (strong barrel), "tele" (long focal, little distortion).
bool lens_preset(const std::string &name, int width, int height, Camera *cam);
const char *lens_preset_names();

struct SynthView {
    std::array<double, 3> rvec, tvec;
};

// Fills *set with views of a board seen by opt.camera (every point inside the
// image), *poses with the true poses. Returns false (with *err) when no
// valid pose could be found for some view (e.g. a board far too large).
bool synthesize(const SynthOptions &opt, CornerSet *set, std::vector<SynthView> *poses,
                std::string *err);

// Pinhole + Brown-Conrady projection written from docs/DESIGN.md section 2,
// independent of zcal (so tests built on synth do not trust zcal's own model).
bool project(const Camera &c, const std::array<double, 3> &rvec, const std::array<double, 3> &tvec,
             double X, double Y, double *u, double *v);

}  // namespace zc

#endif
