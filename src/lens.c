/* lens.c - the domain of a fitted lens: where its radial polynomial folds.
 *
 * With L(r) = 1 + k1 r^2 + k2 r^4 + k3 r^6, the radial map r -> r L(r) sends
 * the undistorted normalised radius to the distorted one. It is invertible
 * only while it increases, i.e. while its derivative
 *     g(r) = d(r L)/dr = 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6
 * stays positive. The first r where g(r) <= 0 is the fold: beyond it two
 * rays meet on one pixel, and a polynomial fitted to data says nothing true.
 * A fit is sound as long as the fold lies beyond the points that made it; the
 * image corners may lie beyond the fold (wide lenses whose corners no board
 * reached), and then the model is used only inside it.
 *
 * The fold is found by a scan of g in 1024 steps up to ZCAL_VALID_RADIUS_MAX
 * (g is a cubic in r^2: at most three sign changes, and two roots closer
 * than a step would only touch zero), then bisection. In pixels the valid
 * region is the ellipse of distorted normalised radius rd = r L(r) about the
 * principal point (semi-axes fx rd and fy rd, sheared by the skew); its share
 * of the image is integrated row by row, each row's chord exact.
 */
#include "lens.h"

#include "linalg.h"

#define FOLD_SCAN_STEPS 1024u
#define FOLD_BISECTIONS 60u
#define FOLD_HALVINGS 1100u /* more than the binary exponent range of double */
#define AREA_ROWS 1024u

/* g(r) = d(r L)/dr = 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6, the slope of the radial map. */
static zcal_real fold_slope(const zcal_real dist[5], zcal_real r)
{
    const zcal_real r2 = r * r;
    return ZR(1) + r2 * (ZR(3) * dist[0] + r2 * (ZR(5) * dist[1] + ZR(7) * dist[4] * r2));
}

/* Smallest r > 0 where r (1 + k1 r^2 + k2 r^4 + k3 r^6) stops increasing, or
 * ZCAL_VALID_RADIUS_MAX when it does not before that (dist finite). */
static zcal_real fold_radius(const zcal_real dist[5])
{
    const zcal_real rmax = ZR(ZCAL_VALID_RADIUS_MAX);
    zcal_real lo = ZR(0);
    uint32_t i, b;
    for (i = 1u; i <= FOLD_SCAN_STEPS; ++i) {
        const zcal_real r = rmax * (zcal_real)i / (zcal_real)FOLD_SCAN_STEPS;
        if (!(fold_slope(dist, r) > ZR(0))) {
            zcal_real hi = r;
            if (i == 1u) {
                /* a fold inside the first step (coefficients beyond any real
                 * lens): halve down to where the slope is positive again, so
                 * the bisection starts with the fold bracketed; at most the
                 * exponent range of zcal_real */
                for (b = 0u; b < FOLD_HALVINGS && !(lo > ZR(0)); ++b) {
                    const zcal_real half = ZR(0.5) * hi;
                    if (!(half > ZR(0))) {
                        break;
                    }
                    if (fold_slope(dist, half) > ZR(0)) {
                        lo = half;
                    } else {
                        hi = half;
                    }
                }
            }
            for (b = 0u; b < FOLD_BISECTIONS; ++b) {
                const zcal_real mid = ZR(0.5) * (lo + hi);
                if (!(hi - lo > ZCAL_REAL_EPS * hi)) {
                    break; /* at the rounding level */
                }
                if (fold_slope(dist, mid) > ZR(0)) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            /* lo: the largest radius known to be still increasing; never 0
             * (g(0) = 1, and the first step is tiny against any real fold) */
            return lo > ZR(0) ? lo : ZR(0.5) * hi;
        }
        lo = r;
    }
    return rmax;
}

zcal_real zcal_lens_radial(const zcal_real dist[5], zcal_real r)
{
    const zcal_real r2 = r * r;
    return r * (ZR(1) + r2 * (dist[0] + r2 * (dist[1] + r2 * dist[4])));
}

/* Distorted normalised coordinates of a pixel (the inverse of the intrinsics). */
static void pixel_to_distorted(const zcal_camera *c, zcal_real u, zcal_real v, zcal_real *xd,
                               zcal_real *yd)
{
    *yd = (v - c->cy) / c->fy;
    *xd = (u - c->cx - c->skew * *yd) / c->fx;
}

int zcal_lens_corners_inside(const zcal_camera *c, uint32_t width, uint32_t height, zcal_real rd)
{
    const zcal_real w = (zcal_real)width - ZR(0.5), h = (zcal_real)height - ZR(0.5);
    const zcal_real cu[4] = {ZR(-0.5), w, ZR(-0.5), w}, cv[4] = {ZR(-0.5), ZR(-0.5), h, h};
    unsigned k;
    for (k = 0; k < 4u; ++k) {
        zcal_real xd, yd;
        pixel_to_distorted(c, cu[k], cv[k], &xd, &yd);
        if (!(xd * xd + yd * yd < rd * rd)) {
            return 0;
        }
    }
    return 1;
}

zcal_real zcal_lens_area_inside(const zcal_camera *c, uint32_t width, uint32_t height, zcal_real rd)
{
    const zcal_real left = ZR(-0.5), right = (zcal_real)width - ZR(0.5);
    const zcal_real dv = (zcal_real)height / (zcal_real)AREA_ROWS;
    zcal_real sum = ZR(0);
    uint32_t i;
    for (i = 0u; i < AREA_ROWS; ++i) {
        const zcal_real v = ZR(-0.5) + dv * ((zcal_real)i + ZR(0.5));
        const zcal_real yd = (v - c->cy) / c->fy;
        const zcal_real q = rd * rd - yd * yd;
        if (q > ZR(0)) {
            const zcal_real half = zfabs(c->fx) * zsqrt(q), mid = c->cx + c->skew * yd;
            const zcal_real a = zmax(left, mid - half), b = zmin(right, mid + half);
            if (b > a) {
                sum += b - a;
            }
        }
    }
    return zmin(ZR(1), sum / ((zcal_real)AREA_ROWS * (zcal_real)width));
}

/* 1 when k1, k2 and k3 (dist[0], dist[1], dist[4]), the only members the
 * fold depends on, are finite. Not zcal_camera_finite(): that would also
 * refuse a NaN fx .. skew, p1, p2 or valid_radius, which zcal.h documents
 * zcal_camera_valid_radius() as not using. */
static int radial_finite(const zcal_real dist[5])
{
    return zfinite(dist[0]) && zfinite(dist[1]) && zfinite(dist[4]);
}

zcal_status zcal_camera_valid_radius(const zcal_camera *cam, zcal_real *r, zcal_real *rd)
{
    zcal_real f;
    if (cam == 0 || r == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!radial_finite(cam->dist)) {
        return ZCAL_ERR_NONFINITE;
    }
    f = fold_radius(cam->dist);
    if (rd != 0) {
        const zcal_real d = zcal_lens_radial(cam->dist, f);
        if (!zfinite(d)) {
            return ZCAL_ERR_NONFINITE; /* coefficients so large r L(r) overflows */
        }
        *rd = d;
    }
    *r = f;
    return ZCAL_OK;
}
