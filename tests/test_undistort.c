/* test_undistort.c - batch point undistortion and the new camera matrix
 * (include/zcal_undistort.h: zcal_undistort_points, zcal_undistort_new_camera). */
#include "ztest.h"

#include <float.h>
#include <string.h>

#include "zcal_undistort.h"
#include "vectors/newcam_vectors.h"

/* Named tolerances, side by side per precision. */
#ifdef ZCAL_REAL_FLOAT
#define ZT_TOL_RT_PX 5e-4        /* |distort(undistort(p)) - p|, pixels (double forward model) */
#define ZT_TOL_NEWCAM_REL 1e-6   /* new camera vs the converged reference, relative */
#define ZT_TOL_NARROW_REL 1e-4   /* new camera of a one-pixel-wide source (cancellation), relative */
#else
#define ZT_TOL_RT_PX 1e-9
#define ZT_TOL_NEWCAM_REL 1e-10
#define ZT_TOL_NARROW_REL 1e-9
#endif
/* new camera vs OpenCV 4.6's own at alpha 0, relative: OpenCV undistorts its
 * samples with five fixed-point steps in float, 2.4e-4 (sample camera) and
 * 1.1e-3 (strong camera) away from converged; towards alpha 1 the corners
 * weigh in and the gap reaches 5.6% and 36% (docs/UNDISTORT.md). */
#define ZT_TOL_NEWCAM_OPENCV0 2e-3
/* How far outside a dense border point may land, pixels (the source
 * extent OpenCV samples, 0..w x 0..h, for the valid rectangle; the output's
 * pixel centres 0..W-1 x 0..H-1 at alpha 1): the rectangles come from 9
 * samples per side, and the border curves between them. */
#define ZT_TOL_BORDER_PX 0.25

#define ZT_BATCH 32u

/* -DZT_FIGURES prints the figures docs/UNDISTORT.md quotes. */
#ifdef ZT_FIGURES
#define FIG(...) printf(__VA_ARGS__)
#else
#define FIG(...) ((void)0)
#endif

/* The cameras of the vectors: 0 sample-like (OpenCV's sample images), 1 the
 * strong camera (k1 = -0.4, image corners beyond the valid radius), and
 * 2 the sample-like one with a skew of 5% of fx and k2 = 0.08 (a lens that
 * does not fold: a skew this large would push a corner of camera 0 beyond
 * its fold). Valid radius set. */
static void vec_camera(unsigned k, zcal_camera *c, uint32_t *w, uint32_t *h)
{
    const zt_newcam_cam *v = &zt_newcam_cams[k == 2u ? 0u : k];
    zcal_real vr;
    unsigned i;
    memset(c, 0, sizeof *c);
    c->fx = (zcal_real)v->fx;
    c->fy = (zcal_real)v->fy;
    c->cx = (zcal_real)v->cx;
    c->cy = (zcal_real)v->cy;
    for (i = 0; i < 5u; ++i) {
        c->dist[i] = (zcal_real)v->dist[i];
    }
    if (k == 2u) {
        c->skew = (zcal_real)(0.05 * v->fx);
        c->dist[1] = 0.08f;
    }
    ZT_STATUS(zcal_camera_valid_radius(c, &vr, NULL), ZCAL_OK);
    c->valid_radius = vr;
    *w = v->width;
    *h = v->height;
}

/* The forward model in double: normalised (x, y) to pixels. */
static void ref_pixel(const zcal_camera *c, double x, double y, double uv[2])
{
    const double k1 = c->dist[0], k2 = c->dist[1], p1 = c->dist[2], p2 = c->dist[3];
    const double k3 = c->dist[4], r2 = x * x + y * y;
    const double L = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * L + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double yd = y * L + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    uv[0] = (double)c->fx * xd + (double)c->skew * yd + (double)c->cx;
    uv[1] = (double)c->fy * yd + (double)c->cy;
}

/* fx, fy, cx, cy of a camera by index 0..3. */
static double term(const zcal_camera *c, unsigned i)
{
    return (double)(i == 0u ? c->fx : i == 1u ? c->fy : i == 2u ? c->cx : c->cy);
}

static int is_nan_point(const zcal_point2 *p)
{
    return isnan(p->x) && isnan(p->y);
}

/* Every point as zcal_camera_undistort() gives it, bit for bit; refused
 * points NaN with the single call's status; the count; the same output with
 * the optional outputs left out. */
static void test_batch_matches_single(void **state)
{
    zt_rng r;
    unsigned t, i;
    (void)state;
    zt_seed(&r, 901);
    for (t = 0; t < ZT_COUNT(60, 8); ++t) {
        zt_camera c;
        zcal_camera zc;
        zcal_point2 in[ZT_BATCH], out[ZT_BATCH], out2[ZT_BATCH];
        zcal_status ps[ZT_BATCH];
        uint32_t refused = 99u, want = 0u;
        zt_random_camera(&r, ZT_RADIAL | ZT_TANGENTIAL | ZT_K3 | ZT_SKEW, &c);
        zt_to_zcal(&c, &zc);
        if (t % 2u == 0u) {
            zcal_real fold;
            ZT_STATUS(zcal_camera_valid_radius(&zc, &fold, NULL), ZCAL_OK);
            zc.valid_radius = (zcal_real)((double)fold * zt_uniform(&r, 0.2, 1.0));
        }
        for (i = 0; i < ZT_BATCH; ++i) {
            in[i].x = (zcal_real)zt_uniform(&r, -0.3 * c.width, 1.3 * c.width);
            in[i].y = (zcal_real)zt_uniform(&r, -0.3 * c.height, 1.3 * c.height);
        }
        in[5].x = (zcal_real)NAN;
        in[9].y = (zcal_real)INFINITY;
        ZT_STATUS(zcal_undistort_points(&zc, in, ZT_BATCH, NULL, out, &refused, ps), ZCAL_OK);
        for (i = 0; i < ZT_BATCH; ++i) {
            const zcal_real uv[2] = {in[i].x, in[i].y};
            zcal_real xy[2];
            const zcal_status st = zcal_camera_undistort(&zc, uv, xy);
            assert_int_equal(ps[i], st);
            if (st == ZCAL_OK) {
                assert_memory_equal(&out[i].x, &xy[0], sizeof xy[0]);
                assert_memory_equal(&out[i].y, &xy[1], sizeof xy[1]);
            } else {
                assert_true(is_nan_point(&out[i]));
                ++want;
            }
        }
        assert_int_equal(refused, want);
        assert_int_equal(ps[5], ZCAL_ERR_NONFINITE);
        assert_int_equal(ps[9], ZCAL_ERR_NONFINITE);
        ZT_STATUS(zcal_undistort_points(&zc, in, ZT_BATCH, NULL, out2, NULL, NULL), ZCAL_OK);
        assert_memory_equal(out, out2, sizeof out);
    }
}

/* Undistort a grid over the w x h image (step px, edges included) in
 * batches, and distort each result again in double: the largest distance
 * from the pixel it came from. Points refused must be beyond the valid
 * radius, and none may be refused when all_inside. */
static double round_trip(const zcal_camera *c, uint32_t w, uint32_t h, unsigned step,
                         int all_inside, uint32_t *refused_total)
{
    const unsigned nx = (w - 1u) / step + 2u, ny = (h - 1u) / step + 2u;
    double worst = 0;
    unsigned k = 0, total = nx * ny;
    *refused_total = 0u;
    while (k < total) {
        zcal_point2 in[ZT_BATCH], out[ZT_BATCH];
        zcal_status ps[ZT_BATCH];
        uint32_t i, n = 0u, refused;
        for (; n < ZT_BATCH && k < total; ++n, ++k) {
            const unsigned ix = k % nx, iy = k / nx;
            in[n].x = (zcal_real)(ix + 1u == nx ? w - 1u : ix * step);
            in[n].y = (zcal_real)(iy + 1u == ny ? h - 1u : iy * step);
        }
        ZT_STATUS(zcal_undistort_points(c, in, n, NULL, out, &refused, ps), ZCAL_OK);
        *refused_total += refused;
        for (i = 0; i < n; ++i) {
            double uv[2], e;
            if (ps[i] != ZCAL_OK) {
                assert_false(all_inside);
                assert_int_equal(ps[i], ZCAL_ERR_BEYOND_VALID_RADIUS);
                continue;
            }
            ref_pixel(c, (double)out[i].x, (double)out[i].y, uv);
            e = hypot(uv[0] - (double)in[i].x, uv[1] - (double)in[i].y);
            worst = e > worst ? e : worst;
        }
    }
    return worst;
}

/* distort(undistort(p)) = p for a realistic lens (the whole image inside
 * the valid radius) and for the strong camera (k1 = -0.4: what lies inside
 * its valid radius, up to the fold where Newton converges slowest). */
static void test_round_trip(void **state)
{
    const unsigned step = ZT_COUNT(4, 32);
    zcal_camera c;
    uint32_t w, h, refused;
    double e;
    (void)state;
    vec_camera(0u, &c, &w, &h);
    e = round_trip(&c, w, h, step, 1, &refused);
    FIG("rt sample %.3g\n", e);
    ZT_NEAR(e, 0, ZT_TOL_RT_PX);
    vec_camera(1u, &c, &w, &h);
    e = round_trip(&c, w, h, step, 0, &refused);
    FIG("rt strong %.3g refused %u\n", e, refused);
    ZT_NEAR(e, 0, ZT_TOL_RT_PX);
    assert_true(refused > 0u); /* the corners lie beyond the fold */
    vec_camera(2u, &c, &w, &h);
    e = round_trip(&c, w, h, step, 1, &refused);
    FIG("rt skew %.3g\n", e);
    ZT_NEAR(e, 0, ZT_TOL_RT_PX);
}

/* The strong camera: the image corners lie beyond its valid radius (their
 * distorted radius 0.665 exceeds the 0.609 the lens reaches at the fold),
 * the middle of each edge inside; refused points are NaN, the others done. */
static void test_beyond_valid_radius(void **state)
{
    static const float px[9][2] = {{319.5f, 239.5f}, {0, 0},     {639, 0},  {0, 479},
                                   {639, 479},       {0, 239.5f}, {319.5f, 0}, {639, 239.5f},
                                   {319.5f, 479}};
    zcal_camera c;
    zcal_point2 in[9], out[9];
    zcal_status ps[9];
    uint32_t w, h, refused = 0u, i;
    (void)state;
    vec_camera(1u, &c, &w, &h);
    for (i = 0; i < 9u; ++i) {
        in[i].x = (zcal_real)px[i][0];
        in[i].y = (zcal_real)px[i][1];
    }
    ZT_STATUS(zcal_undistort_points(&c, in, 9u, NULL, out, &refused, ps), ZCAL_OK);
    assert_int_equal(refused, 4u);
    for (i = 0; i < 9u; ++i) {
        if (i >= 1u && i <= 4u) {
            assert_int_equal(ps[i], ZCAL_ERR_BEYOND_VALID_RADIUS);
            assert_true(is_nan_point(&out[i]));
        } else {
            assert_int_equal(ps[i], ZCAL_OK);
            assert_false(is_nan_point(&out[i]));
        }
    }
    ZT_NEAR(out[0].x, 0, 1e-12);
    ZT_NEAR(out[0].y, 0, 1e-12);
}

/* NaN and infinite pixels: ZCAL_ERR_NONFINITE and NaN, the rest done. */
static void test_nonfinite_points(void **state)
{
    zcal_camera c;
    zcal_point2 in[6], out[6];
    zcal_status ps[6];
    uint32_t w, h, refused = 0u, i;
    (void)state;
    vec_camera(0u, &c, &w, &h);
    for (i = 0; i < 6u; ++i) {
        in[i].x = (zcal_real)(100 + 50 * i);
        in[i].y = (zcal_real)(80 + 40 * i);
    }
    in[1].x = (zcal_real)NAN;
    in[2].y = (zcal_real)-INFINITY;
    in[4].x = (zcal_real)INFINITY;
    in[4].y = (zcal_real)NAN;
    ZT_STATUS(zcal_undistort_points(&c, in, 6u, NULL, out, &refused, ps), ZCAL_OK);
    assert_int_equal(refused, 3u);
    for (i = 0; i < 6u; ++i) {
        const int bad = i == 1u || i == 2u || i == 4u;
        assert_int_equal(ps[i], bad ? ZCAL_ERR_NONFINITE : ZCAL_OK);
        assert_int_equal(is_nan_point(&out[i]), bad);
    }
}

/* With new_cam, each point is the pinhole projection of its normalised
 * result: u = fx x + skew y + cx, v = fy y + cy. */
static void test_new_cam_mapping(void **state)
{
    zcal_camera c, nc;
    zcal_point2 in[ZT_BATCH], xy[ZT_BATCH], px[ZT_BATCH];
    zcal_status ps[ZT_BATCH];
    uint32_t w, h, refused, i;
    zt_rng r;
    (void)state;
    zt_seed(&r, 903);
    vec_camera(2u, &c, &w, &h);
    memset(&nc, 0, sizeof nc);
    nc.fx = 410.5f;
    nc.fy = -395.25f; /* any non-zero focal length, a flipped axis too */
    nc.cx = 300;
    nc.cy = 250;
    nc.skew = 3.5f;
    for (i = 0; i < ZT_BATCH; ++i) {
        in[i].x = (zcal_real)zt_uniform(&r, 0, w - 1.0);
        in[i].y = (zcal_real)zt_uniform(&r, 0, h - 1.0);
    }
    ZT_STATUS(zcal_undistort_points(&c, in, ZT_BATCH, NULL, xy, &refused, NULL), ZCAL_OK);
    assert_int_equal(refused, 0u);
    ZT_STATUS(zcal_undistort_points(&c, in, ZT_BATCH, &nc, px, &refused, ps), ZCAL_OK);
    assert_int_equal(refused, 0u);
    for (i = 0; i < ZT_BATCH; ++i) {
        const double u = (double)nc.fx * xy[i].x + (double)nc.skew * xy[i].y + (double)nc.cx;
        const double v = (double)nc.fy * xy[i].y + (double)nc.cy;
        assert_int_equal(ps[i], ZCAL_OK);
        ZT_NEAR(px[i].x, u, 1e-12 + ZT_TOL_PROJ * 10 * (1 + fabs(u)));
        ZT_NEAR(px[i].y, v, 1e-12 + ZT_TOL_PROJ * 10 * (1 + fabs(v)));
    }
    /* the camera's own pinhole: undistorted pixels, the principal point fixed */
    nc = c;
    memset(nc.dist, 0, sizeof nc.dist);
    in[0].x = c.cx;
    in[0].y = c.cy;
    ZT_STATUS(zcal_undistort_points(&c, in, 1u, &nc, px, NULL, NULL), ZCAL_OK);
    ZT_NEAR(px[0].x, c.cx, 1e-9);
    ZT_NEAR(px[0].y, c.cy, 1e-9);
}

/* in == out gives what separate arrays give, refused points included. */
static void test_in_place(void **state)
{
    zcal_camera c, nc;
    zcal_point2 a[ZT_BATCH], b[ZT_BATCH];
    zcal_status pa[ZT_BATCH], pb[ZT_BATCH];
    uint32_t w, h, ra, rb, i, pass;
    zt_rng r;
    (void)state;
    zt_seed(&r, 904);
    vec_camera(1u, &c, &w, &h);
    nc = c;
    memset(nc.dist, 0, sizeof nc.dist);
    for (pass = 0; pass < 2u; ++pass) {
        const zcal_camera *ncp = pass == 0u ? NULL : &nc;
        for (i = 0; i < ZT_BATCH; ++i) {
            a[i].x = (zcal_real)zt_uniform(&r, 0, w - 1.0);
            a[i].y = (zcal_real)zt_uniform(&r, 0, h - 1.0);
        }
        a[3].y = (zcal_real)NAN;
        ZT_STATUS(zcal_undistort_points(&c, a, ZT_BATCH, ncp, b, &rb, pb), ZCAL_OK);
        ZT_STATUS(zcal_undistort_points(&c, a, ZT_BATCH, ncp, a, &ra, pa), ZCAL_OK);
        assert_memory_equal(a, b, sizeof a);
        assert_memory_equal(pa, pb, sizeof pa);
        assert_int_equal(ra, rb);
        assert_true(ra >= 1u);
    }
}

/* Each refused call returns its status and writes nothing: the outputs keep
 * their 0xA5 fill. */
static void points_untouched(const zcal_camera *c, const zcal_point2 *in,
                             const zcal_camera *nc, int null_out, zcal_status want)
{
    zcal_point2 out[4], guard[4];
    zcal_status ps[4], gps[4];
    uint32_t refused, grefused;
    memset(out, 0xA5, sizeof out);
    memset(guard, 0xA5, sizeof guard);
    memset(ps, 0xA5, sizeof ps);
    memset(gps, 0xA5, sizeof gps);
    memset(&refused, 0xA5, sizeof refused);
    memset(&grefused, 0xA5, sizeof grefused);
    ZT_STATUS(zcal_undistort_points(c, in, 4u, nc, null_out ? NULL : out, &refused, ps), want);
    assert_memory_equal(out, guard, sizeof out);
    assert_memory_equal(ps, gps, sizeof ps);
    assert_memory_equal(&refused, &grefused, sizeof refused);
}

static void test_points_errors(void **state)
{
    zcal_camera c, bad, nc;
    zcal_point2 in[4];
    uint32_t w, h, i;
    (void)state;
    vec_camera(0u, &c, &w, &h);
    for (i = 0; i < 4u; ++i) {
        in[i].x = (zcal_real)(100 * i);
        in[i].y = (zcal_real)(90 * i);
    }
    nc = c;
    memset(nc.dist, 0, sizeof nc.dist);
    points_untouched(NULL, in, NULL, 0, ZCAL_ERR_NULL);
    points_untouched(&c, NULL, NULL, 0, ZCAL_ERR_NULL);
    points_untouched(&c, in, NULL, 1, ZCAL_ERR_NULL);
    bad = c;
    bad.fx = 0;
    points_untouched(&bad, in, NULL, 0, ZCAL_ERR_ARG);
    bad = c;
    bad.fy = 0;
    points_untouched(&bad, in, &nc, 0, ZCAL_ERR_ARG);
    bad = c;
    bad.valid_radius = -1;
    points_untouched(&bad, in, NULL, 0, ZCAL_ERR_ARG);
    bad = c;
    bad.dist[1] = (zcal_real)NAN;
    points_untouched(&bad, in, NULL, 0, ZCAL_ERR_NONFINITE);
    bad = c;
    bad.cx = (zcal_real)INFINITY;
    points_untouched(&bad, in, NULL, 0, ZCAL_ERR_NONFINITE);
    bad = nc; /* new_cam with distortion */
    bad.dist[3] = 1e-3f;
    points_untouched(&c, in, &bad, 0, ZCAL_ERR_ARG);
    bad = nc;
    bad.fx = 0;
    points_untouched(&c, in, &bad, 0, ZCAL_ERR_ARG);
    bad = nc;
    bad.fy = 0;
    points_untouched(&c, in, &bad, 0, ZCAL_ERR_ARG);
    bad = nc;
    bad.skew = (zcal_real)NAN;
    points_untouched(&c, in, &bad, 0, ZCAL_ERR_NONFINITE);
    /* n = 0: nothing to do, the count written */
    {
        uint32_t refused = 7u;
        ZT_STATUS(zcal_undistort_points(&c, in, 0u, NULL, in, &refused, NULL), ZCAL_OK);
        assert_int_equal(refused, 0u);
    }
}

/* The new camera of camera k (0, 1, 2) at alpha, source size. */
static void new_camera(unsigned k, zcal_real alpha, zcal_camera *c, uint32_t *w, uint32_t *h,
                       zcal_camera *nc, zcal_rect *roi)
{
    vec_camera(k, c, w, h);
    ZT_STATUS(zcal_undistort_new_camera(c, *w, *h, alpha, 0u, 0u, nc, roi), ZCAL_OK);
    assert_true(nc->skew == 0 && nc->valid_radius == 0);
    assert_true(nc->dist[0] == 0 && nc->dist[1] == 0 && nc->dist[2] == 0 && nc->dist[3] == 0 &&
                nc->dist[4] == 0);
}

/* Output pixel (u, v) of nc back to the source c: how far outside the
 * extent OpenCV samples, 0..w x 0..h (its grid's last column and row lie at
 * w and h, half a pixel beyond the last pixel's edge), it lands (0 inside). */
static double back_outside(const zcal_camera *c, uint32_t w, uint32_t h, const zcal_camera *nc,
                           double u, double v)
{
    zcal_real xy[2], uv[2];
    double o = 0;
    xy[1] = (zcal_real)((v - (double)nc->cy) / (double)nc->fy);
    xy[0] = (zcal_real)((u - (double)nc->cx) / (double)nc->fx);
    ZT_STATUS(zcal_camera_distort(c, xy, uv), ZCAL_OK);
    o = fmax(o, -(double)uv[0]);
    o = fmax(o, (double)uv[0] - w);
    o = fmax(o, -(double)uv[1]);
    o = fmax(o, (double)uv[1] - h);
    return o;
}

/* Every output pixel of the valid rectangle has a source pixel: its border,
 * sampled densely, maps back (new_cam^-1, then the lens) inside the source
 * image and inside the valid radius; at alpha 0 it is the whole output but
 * the last row and column, as in OpenCV. */
static void test_valid_roi_maps_inside(void **state)
{
    static const float alphas[3] = {0.0f, 0.5f, 1.0f};
    const unsigned step = ZT_COUNT(1, 7);
    unsigned k, a;
    (void)state;
    for (k = 0; k < 3u; ++k) {
        for (a = 0; a < 3u; ++a) {
            zcal_camera c, nc;
            zcal_rect roi;
            uint32_t w, h, t;
            double worst = 0;
            new_camera(k, (zcal_real)alphas[a], &c, &w, &h, &nc, &roi);
            assert_true(roi.width > 0u && roi.height > 0u);
            assert_true(roi.x + roi.width <= w && roi.y + roi.height <= h);
            if (a == 0u) {
                assert_true(roi.x == 0u && roi.y == 0u && roi.width == w - 1u &&
                            roi.height == h - 1u);
            }
            for (t = 0; t < roi.width; t += step) {
                const double u = roi.x + t;
                worst = fmax(worst, back_outside(&c, w, h, &nc, u, roi.y + 0.5));
                worst = fmax(worst, back_outside(&c, w, h, &nc, u, roi.y + roi.height - 1.0));
            }
            for (t = 0; t < roi.height; t += step) {
                const double v = roi.y + t;
                worst = fmax(worst, back_outside(&c, w, h, &nc, roi.x + 0.5, v));
                worst = fmax(worst, back_outside(&c, w, h, &nc, roi.x + roi.width - 1.0, v));
            }
            FIG("roi cam %u alpha %.1f worst %.3g roi %u %u %u %u\n", k, alphas[a], worst, roi.x, roi.y, roi.width, roi.height);
            ZT_NEAR(worst, 0, ZT_TOL_BORDER_PX);
        }
    }
}

/* Source pixel (u, v) through the lens and into nc: how far outside the
 * output's pixel centres 0..w-1 x 0..h-1 it lands; -1 when undistortion refuses it (beyond the
 * valid radius, or in the band just beyond where Newton finds no inverse:
 * the samples zcal_undistort_new_camera leaves out). */
static double forward_outside(const zcal_camera *c, const zcal_camera *nc, uint32_t w,
                              uint32_t h, double u, double v)
{
    zcal_point2 p, q;
    zcal_status st;
    double o = 0;
    p.x = (zcal_real)u;
    p.y = (zcal_real)v;
    ZT_STATUS(zcal_undistort_points(c, &p, 1u, nc, &q, NULL, &st), ZCAL_OK);
    if (st != ZCAL_OK) {
        assert_true(st == ZCAL_ERR_BEYOND_VALID_RADIUS || st == ZCAL_ERR_NO_CONVERGENCE ||
                    st == ZCAL_ERR_SINGULAR);
        return -1;
    }
    o = fmax(o, -(double)q.x);
    o = fmax(o, (double)q.x - (w - 1.0));
    o = fmax(o, -(double)q.y);
    o = fmax(o, (double)q.y - (h - 1.0));
    return o;
}

/* alpha 1 keeps every source pixel: the source border, sampled densely,
 * lands inside the output. For the strong camera, whose border leaves the
 * valid radius between grid samples, the samples inside it land inside. */
static void test_alpha1_keeps_source(void **state)
{
    const unsigned step = ZT_COUNT(1, 7);
    unsigned k;
    (void)state;
    for (k = 0; k < 3u; ++k) {
        zcal_camera c, nc;
        zcal_rect roi;
        uint32_t w, h, t, i, j, kept = 0u;
        double worst = 0;
        new_camera(k, 1, &c, &w, &h, &nc, &roi);
        if (k != 1u) { /* the whole image inside the valid radius: a -1 fails */
            for (t = 0; t < w; t += step) {
                worst = fmax(worst, fabs(forward_outside(&c, &nc, w, h, t, 0)));
                worst = fmax(worst, fabs(forward_outside(&c, &nc, w, h, t, h - 1.0)));
            }
            for (t = 0; t < h; t += step) {
                worst = fmax(worst, fabs(forward_outside(&c, &nc, w, h, 0, t)));
                worst = fmax(worst, fabs(forward_outside(&c, &nc, w, h, w - 1.0, t)));
            }
            FIG("alpha1 cam %u worst %.3g\n", k, worst);
            ZT_NEAR(worst, 0, ZT_TOL_BORDER_PX);
            continue;
        }
#ifdef ZT_FIGURES
        for (t = 0; t < w; t += 1) {
            worst = fmax(worst, forward_outside(&c, &nc, w, h, t, 0));
            worst = fmax(worst, forward_outside(&c, &nc, w, h, t, h - 1.0));
        }
        for (t = 0; t < h; t += 1) {
            worst = fmax(worst, forward_outside(&c, &nc, w, h, 0, t));
            worst = fmax(worst, forward_outside(&c, &nc, w, h, w - 1.0, t));
        }
        FIG("strong alpha1 dense border worst %.3g\n", worst);
#endif
        for (i = 0; i < 9u; ++i) {
            for (j = 0; j < 9u; ++j) {
                const double o = forward_outside(&c, &nc, w, h, j * w / 8.0, i * h / 8.0);
                if (o >= 0) {
                    ++kept;
                    /* the outer rectangle spans pixel centres 0..size-1 */
                    ZT_NEAR(o, 0, 1e-3);
                }
            }
        }
        assert_int_equal(kept, zt_newcam_cams[1].kept);
    }
}

/* alpha 0.5 is the blend of the two ends, term by term, and lies between. */
static void test_alpha_half_between(void **state)
{
    unsigned k;
    (void)state;
    for (k = 0; k < 3u; ++k) {
        zcal_camera c, n0, n1, nh;
        zcal_rect r0, r1, rh;
        uint32_t w, h;
        unsigned i;
        new_camera(k, 0, &c, &w, &h, &n0, &r0);
        new_camera(k, 1, &c, &w, &h, &n1, &r1);
        new_camera(k, 0.5f, &c, &w, &h, &nh, &rh);
        for (i = 0; i < 4u; ++i) { /* fx fy cx cy */
            const double a = term(&n0, i), b = term(&n1, i);
            ZT_NEAR(term(&nh, i), 0.5 * (a + b), ZT_TOL_NEWCAM_REL * 10 * a);
        }
        assert_true(n1.fx < nh.fx && nh.fx < n0.fx && n1.fy < nh.fy && nh.fy < n0.fy);
        assert_true(r0.x <= rh.x && rh.x <= r1.x && r0.y <= rh.y && rh.y <= r1.y);
        assert_true(r1.width <= rh.width && rh.width <= r0.width);
    }
}

/* The skew is undistorted: the skewed camera's new camera differs from the
 * one of the same camera without skew by the shear it removes, and the
 * properties above hold for it (cameras 2 of the tests above). Here: the
 * source principal point is undistorted to the normalised origin, which the
 * new camera puts at its (cx, cy), whatever the skew. */
static void test_skew_camera(void **state)
{
    zcal_camera c, nc, plain, npl;
    zcal_rect roi;
    zcal_point2 p, q;
    uint32_t w, h;
    (void)state;
    new_camera(2u, 0.5f, &c, &w, &h, &nc, &roi);
    p.x = c.cx;
    p.y = c.cy;
    ZT_STATUS(zcal_undistort_points(&c, &p, 1u, &nc, &q, NULL, NULL), ZCAL_OK);
    ZT_NEAR(q.x, nc.cx, 1e-9 * nc.cx);
    ZT_NEAR(q.y, nc.cy, 1e-9 * nc.cy);
    plain = c;
    plain.skew = 0;
    ZT_STATUS(zcal_undistort_new_camera(&plain, w, h, 0.5f, 0u, 0u, &npl, NULL), ZCAL_OK);
    /* the shear moves the left and right edges' extremes: the width differs */
    assert_true(fabs((double)npl.fx - (double)nc.fx) > 1);
}

/* The vectors of tests/vectors/gen_newcam.py: the converged reference
 * (OpenCV's rule, converged samples, samples beyond the valid radius left
 * out) closely, with its valid rectangle exactly; OpenCV's own at alpha 0
 * within what its five fixed-point steps cost. */
static void test_opencv_vectors(void **state)
{
    unsigned k;
    (void)state;
    for (k = 0; k < sizeof zt_newcam_vecs / sizeof zt_newcam_vecs[0]; ++k) {
        const zt_newcam_vec *v = &zt_newcam_vecs[k];
        zcal_camera c, nc;
        zcal_rect roi;
        uint32_t w, h;
        unsigned i;
        new_camera(v->cam, (zcal_real)v->alpha, &c, &w, &h, &nc, &roi);
        for (i = 0; i < 4u; ++i) {
            ZT_NEAR(term(&nc, i), v->converged[i], ZT_TOL_NEWCAM_REL * fabs(v->converged[i]));
            if (v->alpha == 0) {
                ZT_NEAR(term(&nc, i), v->opencv[i], ZT_TOL_NEWCAM_OPENCV0 * fabs(v->opencv[i]));
            }
        }
        assert_int_equal(roi.x, v->converged_roi[0]);
        assert_int_equal(roi.y, v->converged_roi[1]);
        assert_int_equal(roi.width, v->converged_roi[2]);
        assert_int_equal(roi.height, v->converged_roi[3]);
        if (v->alpha == 0) {
            assert_memory_equal(v->opencv_roi, v->converged_roi, sizeof v->opencv_roi);
        }
    }
}

/* Another output size scales the fit: fx = (W' - 1) / width of the blended
 * rectangle, so fx and cx scale by (W' - 1) / (W - 1); 0 is the source size. */
static void test_new_size(void **state)
{
    zcal_camera c, n1, n2, n0;
    zcal_rect r1, r2;
    uint32_t w, h;
    double sx, sy;
    (void)state;
    vec_camera(0u, &c, &w, &h);
    ZT_STATUS(zcal_undistort_new_camera(&c, w, h, 0.3f, 0u, 0u, &n1, &r1), ZCAL_OK);
    ZT_STATUS(zcal_undistort_new_camera(&c, w, h, 0.3f, w, 0u, &n0, NULL), ZCAL_OK);
    assert_memory_equal(&n0, &n1, sizeof n0);
    ZT_STATUS(zcal_undistort_new_camera(&c, w, h, 0.3f, 2u * w, h / 2u, &n2, &r2), ZCAL_OK);
    sx = (2.0 * w - 1) / (w - 1.0);
    sy = (h / 2.0 - 1) / (h - 1.0);
    ZT_NEAR(n2.fx, sx * n1.fx, ZT_TOL_NEWCAM_REL * 10 * sx * n1.fx);
    ZT_NEAR(n2.cx, sx * n1.cx, ZT_TOL_NEWCAM_REL * 10 * sx * n1.cx);
    ZT_NEAR(n2.fy, sy * n1.fy, ZT_TOL_NEWCAM_REL * 10 * sy * n1.fy);
    ZT_NEAR(n2.cy, sy * n1.cy, ZT_TOL_NEWCAM_REL * 10 * sy * n1.cy);
    assert_true(r2.x + r2.width <= 2u * w && r2.y + r2.height <= h / 2u);
    ZT_NEAR(r2.width, sx * r1.width, 2);
}

/* A refused new-camera call returns its status and writes nothing. */
static void newcam_untouched(const zcal_camera *c, uint32_t w, uint32_t h, zcal_real alpha,
                             uint32_t nw, uint32_t nh, zcal_status want)
{
    zcal_camera nc, gnc;
    zcal_rect r, gr;
    memset(&nc, 0xA5, sizeof nc);
    memset(&gnc, 0xA5, sizeof gnc);
    memset(&r, 0xA5, sizeof r);
    memset(&gr, 0xA5, sizeof gr);
    ZT_STATUS(zcal_undistort_new_camera(c, w, h, alpha, nw, nh, &nc, &r), want);
    assert_memory_equal(&nc, &gnc, sizeof nc);
    assert_memory_equal(&r, &gr, sizeof r);
}

static void test_new_camera_errors(void **state)
{
    zcal_camera c, bad, nc;
    uint32_t w, h;
    (void)state;
    vec_camera(0u, &c, &w, &h);
    newcam_untouched(NULL, w, h, 0, 0u, 0u, ZCAL_ERR_NULL);
    ZT_STATUS(zcal_undistort_new_camera(&c, w, h, 0, 0u, 0u, NULL, NULL), ZCAL_ERR_NULL);
    newcam_untouched(&c, w, h, (zcal_real)NAN, 0u, 0u, ZCAL_ERR_NONFINITE);
    newcam_untouched(&c, w, h, (zcal_real)INFINITY, 0u, 0u, ZCAL_ERR_NONFINITE);
    newcam_untouched(&c, w, h, -0.01f, 0u, 0u, ZCAL_ERR_ARG);
    newcam_untouched(&c, w, h, 1.01f, 0u, 0u, ZCAL_ERR_ARG);
    newcam_untouched(&c, 0u, h, 0, 0u, 0u, ZCAL_ERR_ARG);
    newcam_untouched(&c, w, 0u, 0, 0u, 0u, ZCAL_ERR_ARG);
    newcam_untouched(&c, ZCAL_MAX_IMAGE_SIZE + 1u, h, 0, w, 0u, ZCAL_ERR_ARG);
    newcam_untouched(&c, w, h, 0, ZCAL_MAX_IMAGE_SIZE + 1u, 0u, ZCAL_ERR_ARG);
    newcam_untouched(&c, w, h, 0, 0u, ZCAL_MAX_IMAGE_SIZE + 1u, ZCAL_ERR_ARG);
    newcam_untouched(&c, w, h, 0, 1u, 0u, ZCAL_ERR_ARG); /* one column spans nothing */
    newcam_untouched(&c, 1u, h, 0, 0u, 0u, ZCAL_ERR_ARG);
    /* a source one pixel wide: its left and right grid columns, a pixel
     * apart, bend across each other; without distortion it spans a rectangle */
    newcam_untouched(&c, 1u, h, 0, 2u, 0u, ZCAL_ERR_DISTORTION_NOT_INVERTIBLE);
    bad = c;
    memset(bad.dist, 0, sizeof bad.dist);
    ZT_STATUS(zcal_undistort_new_camera(&bad, 1u, h, 0, 2u, 0u, &nc, NULL), ZCAL_OK);
    ZT_NEAR(nc.fx, c.fx, ZT_TOL_NARROW_REL * c.fx); /* the one pixel's width onto the two of the output */
    bad = c;
    bad.fx = 0;
    newcam_untouched(&bad, w, h, 0, 0u, 0u, ZCAL_ERR_ARG);
    bad = c;
    bad.fy = -bad.fy; /* a mirrored source */
    newcam_untouched(&bad, w, h, 0, 0u, 0u, ZCAL_ERR_ARG);
    bad = c;
    bad.valid_radius = -0.5f;
    newcam_untouched(&bad, w, h, 0, 0u, 0u, ZCAL_ERR_ARG);
    bad = c;
    bad.dist[4] = (zcal_real)NAN;
    newcam_untouched(&bad, w, h, 0, 0u, 0u, ZCAL_ERR_NONFINITE);
    /* a valid radius so small no side of the image keeps a sample */
    bad = c;
    bad.valid_radius = 0.05f;
    newcam_untouched(&bad, w, h, 0, 0u, 0u, ZCAL_ERR_BEYOND_VALID_RADIUS);
    /* the strong camera without its valid radius: its corners have no
     * inverse (distorted radius beyond what the lens reaches) */
    vec_camera(1u, &bad, &w, &h);
    bad.valid_radius = 0;
    newcam_untouched(&bad, w, h, 0, 0u, 0u, ZCAL_ERR_NO_CONVERGENCE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_batch_matches_single),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_beyond_valid_radius),
        cmocka_unit_test(test_nonfinite_points),
        cmocka_unit_test(test_new_cam_mapping),
        cmocka_unit_test(test_in_place),
        cmocka_unit_test(test_points_errors),
        cmocka_unit_test(test_valid_roi_maps_inside),
        cmocka_unit_test(test_alpha1_keeps_source),
        cmocka_unit_test(test_alpha_half_between),
        cmocka_unit_test(test_skew_camera),
        cmocka_unit_test(test_opencv_vectors),
        cmocka_unit_test(test_new_size),
        cmocka_unit_test(test_new_camera_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
