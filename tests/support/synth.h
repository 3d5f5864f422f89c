/* synth.h - synthetic calibration scenes with known truth, for the tests.
 *
 * Everything here is double precision and independent of the library: the
 * projection below is a second, straightforward implementation of the model
 * of docs/DESIGN.md section 2, so the tests compare zcal against it, not against
 * itself. Deterministic: a seeded splitmix64 generator. */
#ifndef ZCAL_TEST_SYNTH_H
#define ZCAL_TEST_SYNTH_H

#include <stdint.h>

#include "zcal.h"

typedef struct zt_rng {
    uint64_t s;
} zt_rng;

void zt_seed(zt_rng *r, uint64_t seed);
uint64_t zt_next(zt_rng *r);
double zt_uniform(zt_rng *r, double lo, double hi);
double zt_normal(zt_rng *r);

typedef struct zt_camera {
    double fx, fy, cx, cy, skew; /* pixels */
    double dist[5];              /* k1 k2 p1 p2 k3 */
    unsigned width, height;      /* pixels */
} zt_camera;

typedef struct zt_pose {
    double rvec[3], tvec[3];
} zt_pose;

/* What the random camera carries besides fx fy cx cy. */
#define ZT_SKEW 0x1u       /* skew up to 0.5% of fx */
#define ZT_TANGENTIAL 0x2u /* p1 p2 in [-2e-3, 2e-3] */
#define ZT_K3 0x4u         /* k3 in [-0.05, 0.05] */
#define ZT_RADIAL 0x8u     /* k1 in [-0.5, 0.3], k2 in [-0.2, 0.2] */

/* Random camera: focal 300..3000 px, aspect 0.9..1.1, field of view 40..80
 * degrees horizontally, principal point up to 8% off centre; distortion as
 * asked, resampled until r -> r L(r) is increasing up to the image corner. */
void zt_random_camera(zt_rng *r, unsigned what, zt_camera *cam);

/* Reference projection of the board point (X, Y, 0). Returns 0 if behind. */
int zt_project(const zt_camera *cam, const zt_pose *pose, double X, double Y, double *u, double *v);

/* The true homography of the (distortion-free) camera and pose: A [r1 r2 t]. */
void zt_homography(const zt_camera *cam, const zt_pose *pose, double H[9]);

/* Rotation matrix of a Rodrigues vector (reference, double). */
void zt_rodrigues(const double rvec[3], double R[9]);

/* Random pose of a cols x rows board (pitch board units) seen whole, at
 * least `margin` px inside the image, tilted 15..50 degrees about a random
 * in-plane axis, spun freely in plane, filling 50..80% of the image width.
 * Returns 1 on success (bounded number of tries). */
int zt_random_pose(zt_rng *r, const zt_camera *cam, unsigned cols, unsigned rows, double pitch,
                   double margin, zt_pose *pose);

/* Board points of the grid (row-major) and their images with Gaussian noise
 * of sigma px per coordinate, as zcal_real. Returns 0 if a point is behind. */
int zt_make_view(const zt_camera *cam, const zt_pose *pose, unsigned cols, unsigned rows,
                 double pitch, double sigma, zt_rng *r, zcal_point2 *board, zcal_point2 *image);

/* The truth as a zcal_camera. */
void zt_to_zcal(const zt_camera *c, zcal_camera *out);

/* Relative error helpers. */
double zt_rel(double est, double truth);

#endif
