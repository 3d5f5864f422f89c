/* undistort.c - batch point undistortion and the camera matrix for
 * undistorted output (the equivalents of OpenCV's undistortPoints and
 * getOptimalNewCameraMatrix; docs/UNDISTORT.md).
 *
 * The points: each is what zcal_camera_undistort() returns for it, bit for
 * bit (the same Newton, through camera.c's one-point core), the camera
 * checked once for the batch.
 *
 * The new camera follows getOptimalNewCameraMatrix with the principal point
 * not centred. The source image is sampled on a 9 x 9 grid, points
 * (j w / 8, i h / 8) for i, j = 0..8 (OpenCV 4.6: the last row and column lie
 * on the image's far edge, half a pixel beyond the last pixel centre), and
 * each is undistorted to normalised coordinates. The outer rectangle bounds
 * every sample; the inner one lies inside the grid's border: its left edge
 * is the largest x of the left column, its right edge the smallest x of the
 * right column, its top and bottom likewise from the top and bottom rows.
 * Each rectangle (x0, y0, width, height) gives the pinhole camera that maps
 * it onto the output's pixel centres 0..W-1, 0..H-1:
 *     fx = (W - 1) / width,  cx = -fx x0,   fy = (H - 1) / height,  cy = -fy y0,
 * and the result is the blend (1 - alpha) inner + alpha outer, term by term.
 * The valid rectangle is the inner one through the new camera, its corner
 * and its size each rounded to the nearest integer (ties to even, as
 * OpenCV's cvRound), intersected with the output image.
 *
 * Unlike OpenCV, samples beyond the camera's valid radius are left out (the
 * lens model says nothing true there), and undistortion is converged rather
 * than five fixed-point steps in float.
 */
#include "zcal_undistort.h"

#include "camera.h"
#include "linalg.h"

/* Points per side of the sample grid (OpenCV's N). */
#define GRID_N 9u

/* The undistorted extent of the sample grid. Sides: left column, right
 * column, top row, bottom row; kept counts the samples of each inside the
 * valid radius. */
typedef struct grid_bounds {
    zcal_real ix0, ix1, iy0, iy1; /* inner rectangle: edges */
    zcal_real ox0, ox1, oy0, oy1; /* outer rectangle: edges */
    uint32_t kept[4];
} grid_bounds;

/* A camera that is a pinhole: finite, focal lengths non-zero, no distortion.
 * Its skew is used; its valid_radius is not (a pinhole does not fold). */
static zcal_status check_pinhole(const zcal_camera *c)
{
    unsigned k;
    if (!zcal_camera_finite(c)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (!(zfabs(c->fx) > ZR(0)) || !(zfabs(c->fy) > ZR(0))) {
        return ZCAL_ERR_ARG;
    }
    for (k = 0; k < 5u; ++k) {
        if (c->dist[k] != ZR(0)) {
            return ZCAL_ERR_ARG;
        }
    }
    return ZCAL_OK;
}

/* Normalised (x, y) to pixels of the pinhole c, in place. */
static zcal_status pinhole_pixels(const zcal_camera *c, zcal_real xy[2])
{
    const zcal_real u = c->fx * xy[0] + c->skew * xy[1] + c->cx;
    const zcal_real v = c->fy * xy[1] + c->cy;
    if (!zfinite(u) || !zfinite(v)) {
        return ZCAL_ERR_NONFINITE;
    }
    xy[0] = u;
    xy[1] = v;
    return ZCAL_OK;
}

zcal_status zcal_undistort_points(const zcal_camera *cam, const zcal_point2 *in, uint32_t n,
                                  const zcal_camera *new_cam, zcal_point2 *out, uint32_t *refused,
                                  zcal_status *point_status)
{
    zcal_real lim2;
    zcal_status st;
    uint32_t i, bad = 0u;
    if (cam == 0 || in == 0 || out == 0) {
        return ZCAL_ERR_NULL;
    }
    st = zcal_camera_undistort_prepare(cam, &lim2);
    if (st == ZCAL_OK && new_cam != 0) {
        st = check_pinhole(new_cam);
    }
    if (st != ZCAL_OK) {
        return st; /* nothing written */
    }
    for (i = 0u; i < n; ++i) {
        /* read before writing: in and out may be the same array */
        const zcal_real uv[2] = {in[i].x, in[i].y};
        zcal_real xy[2];
        st = zcal_camera_undistort_one(cam, lim2, uv, xy);
        if (st == ZCAL_OK && new_cam != 0) {
            st = pinhole_pixels(new_cam, xy);
        }
        if (st != ZCAL_OK) {
            xy[0] = (zcal_real)NAN;
            xy[1] = (zcal_real)NAN;
            ++bad;
        }
        out[i].x = xy[0];
        out[i].y = xy[1];
        if (point_status != 0) {
            point_status[i] = st;
        }
    }
    if (refused != 0) {
        *refused = bad;
    }
    return ZCAL_OK;
}

/* One undistorted sample (x, y) at grid column j, row i. */
static void bounds_add(grid_bounds *b, uint32_t i, uint32_t j, const zcal_real xy[2])
{
    b->ox0 = zmin(b->ox0, xy[0]);
    b->ox1 = zmax(b->ox1, xy[0]);
    b->oy0 = zmin(b->oy0, xy[1]);
    b->oy1 = zmax(b->oy1, xy[1]);
    if (j == 0u) {
        b->ix0 = zmax(b->ix0, xy[0]);
        ++b->kept[0];
    }
    if (j == GRID_N - 1u) {
        b->ix1 = zmin(b->ix1, xy[0]);
        ++b->kept[1];
    }
    if (i == 0u) {
        b->iy0 = zmax(b->iy0, xy[1]);
        ++b->kept[2];
    }
    if (i == GRID_N - 1u) {
        b->iy1 = zmin(b->iy1, xy[1]);
        ++b->kept[3];
    }
}

/* Undistort the sample grid of a w x h image into b. With a valid radius, a
 * sample undistortion refuses is left out: beyond the valid radius, or in
 * the thin band just outside the radius the lens reaches there, which the
 * check before Newton lets through for the tangential terms and where Newton
 * then finds no inverse (ZCAL_ERR_NO_CONVERGENCE, ZCAL_ERR_SINGULAR). Without
 * one (a lens that folds inside the image, its camera not limited), such a
 * refusal ends the call. */
static zcal_status grid_sample(const zcal_camera *cam, zcal_real lim2, uint32_t w, uint32_t h,
                               grid_bounds *b)
{
    const zcal_real big = ZCAL_REAL_MAX, steps = (zcal_real)GRID_N - ZR(1);
    uint32_t i, j, k;
    b->ix0 = b->iy0 = b->ox1 = b->oy1 = -big;
    b->ix1 = b->iy1 = b->ox0 = b->oy0 = big;
    for (k = 0u; k < 4u; ++k) {
        b->kept[k] = 0u;
    }
    for (i = 0u; i < GRID_N; ++i) {
        for (j = 0u; j < GRID_N; ++j) {
            /* exact: j w and i h are integers below 2^24 (sizes up to 1e6) */
            const zcal_real uv[2] = {(zcal_real)j * (zcal_real)w / steps,
                                     (zcal_real)i * (zcal_real)h / steps};
            zcal_real xy[2];
            const zcal_status st = zcal_camera_undistort_one(cam, lim2, uv, xy);
            if (st == ZCAL_OK) {
                bounds_add(b, i, j, xy);
            } else if (!(cam->valid_radius > ZR(0))) {
                return st;
            } else {
                /* left out */
            }
        }
    }
    for (k = 0u; k < 4u; ++k) {
        if (b->kept[k] == 0u) {
            return ZCAL_ERR_BEYOND_VALID_RADIUS; /* a side of the image not bounded */
        }
    }
    /* an inner rectangle with no inside: the undistorted border crosses itself */
    if (!(b->ix1 > b->ix0) || !(b->iy1 > b->iy0)) {
        return ZCAL_ERR_DISTORTION_NOT_INVERTIBLE;
    }
    return ZCAL_OK;
}

/* The pinhole that maps the rectangle [x0, x1] x [y0, y1] onto pixel centres
 * 0..W-1 x 0..H-1, weighted by wgt, added to c (fx fy cx cy). */
static void add_fit(zcal_real x0, zcal_real x1, zcal_real y0, zcal_real y1, zcal_real sw,
                    zcal_real sh, zcal_real wgt, zcal_camera *c)
{
    const zcal_real fx = sw / (x1 - x0), fy = sh / (y1 - y0);
    c->fx += fx * wgt;
    c->fy += fy * wgt;
    c->cx += -fx * x0 * wgt;
    c->cy += -fy * y0 * wgt;
}

/* Nearest integer, ties to even (OpenCV's cvRound in the default rounding
 * mode), of v clamped to [-lim, lim] (lim at most 2 ZCAL_MAX_IMAGE_SIZE:
 * exact in zcal_real and in int32_t). */
static int32_t round_even(zcal_real v, int32_t lim)
{
    const zcal_real c = zmin(zmax(v, -(zcal_real)lim), (zcal_real)lim);
    int32_t t = (int32_t)c; /* toward zero */
    zcal_real frac;
    if ((zcal_real)t > c) {
        --t; /* now the floor */
    }
    frac = c - (zcal_real)t;
    if (frac > ZR(0.5) || (frac == ZR(0.5) && (t & 1) != 0)) {
        ++t;
    }
    return t;
}

/* One axis of the valid rectangle from the inner rectangle's pixel edges
 * p0, p1: corner and size each rounded, as OpenCV turns a float rectangle
 * into an integer one, then intersected with 0..size-1. Returns the length
 * (0: empty) and the start in *start. */
static uint32_t roi_axis(zcal_real p0, zcal_real p1, uint32_t size, uint32_t *start)
{
    const int32_t lim = 2 * (int32_t)size;
    const int32_t a = round_even(p0, lim), len = round_even(p1 - p0, lim);
    const int32_t lo = a > 0 ? a : 0, end = a + len, hi = end < (int32_t)size ? end : (int32_t)size;
    int32_t n;
    if (len <= 0 || hi <= lo) {
        *start = 0u;
        return 0u;
    }
    n = hi - lo;
    *start = (uint32_t)lo;
    return (uint32_t)n;
}

/* The valid rectangle: the inner rectangle through the new camera c, in a
 * w x h output. Through the blend its left edge lands at
 * alpha fx1 (x0_inner - x0_outer), in [0, w - 1], and likewise for the
 * others: the intersection only settles rounding. */
static void valid_rect(const grid_bounds *b, const zcal_camera *c, uint32_t w, uint32_t h,
                       zcal_rect *r)
{
    uint32_t x, y;
    const uint32_t rw = roi_axis(c->fx * b->ix0 + c->cx, c->fx * b->ix1 + c->cx, w, &x);
    const uint32_t rh = roi_axis(c->fy * b->iy0 + c->cy, c->fy * b->iy1 + c->cy, h, &y);
    if (rw == 0u || rh == 0u) {
        r->x = r->y = r->width = r->height = 0u; /* OpenCV's empty rectangle */
        return;
    }
    r->x = x;
    r->y = y;
    r->width = rw;
    r->height = rh;
}

zcal_status zcal_undistort_new_camera(const zcal_camera *cam, uint32_t width, uint32_t height,
                                      zcal_real alpha, uint32_t new_width, uint32_t new_height,
                                      zcal_camera *new_cam, zcal_rect *valid)
{
    zcal_real lim2;
    zcal_camera c;
    grid_bounds b;
    zcal_rect r;
    zcal_status st;
    unsigned k;
    const uint32_t w = new_width != 0u ? new_width : width;
    const uint32_t h = new_height != 0u ? new_height : height;
    if (cam == 0 || new_cam == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zfinite(alpha)) {
        return ZCAL_ERR_NONFINITE;
    }
    st = zcal_camera_undistort_prepare(cam, &lim2);
    if (st != ZCAL_OK) {
        return st;
    }
    /* the output needs two pixel centres per axis to span a rectangle; a
     * mirrored source (fx or fy negative) would turn the rectangles inside out */
    if (width < 1u || width > ZCAL_MAX_IMAGE_SIZE || height < 1u || height > ZCAL_MAX_IMAGE_SIZE ||
        w < 2u || w > ZCAL_MAX_IMAGE_SIZE || h < 2u || h > ZCAL_MAX_IMAGE_SIZE ||
        !(alpha >= ZR(0)) || !(alpha <= ZR(1)) || !(cam->fx > ZR(0)) || !(cam->fy > ZR(0))) {
        return ZCAL_ERR_ARG;
    }
    st = grid_sample(cam, lim2, width, height, &b);
    if (st != ZCAL_OK) {
        return st;
    }
    c.fx = c.fy = c.cx = c.cy = c.skew = c.valid_radius = ZR(0);
    for (k = 0; k < 5u; ++k) {
        c.dist[k] = ZR(0);
    }
    add_fit(b.ix0, b.ix1, b.iy0, b.iy1, (zcal_real)w - ZR(1), (zcal_real)h - ZR(1),
            ZR(1) - alpha, &c);
    add_fit(b.ox0, b.ox1, b.oy0, b.oy1, (zcal_real)w - ZR(1), (zcal_real)h - ZR(1), alpha, &c);
    if (!zcal_camera_finite(&c) || !(c.fx > ZR(0)) || !(c.fy > ZR(0))) {
        return ZCAL_ERR_NONFINITE; /* undistorted extents too small or large to represent */
    }
    valid_rect(&b, &c, w, h, &r);
    *new_cam = c;
    if (valid != 0) {
        *valid = r;
    }
    return ZCAL_OK;
}
