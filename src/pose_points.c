/* pose_points.c - the points of a pose problem: their checks, their
 * normalisations, the plane of coplanar object points, and the one pass that
 * undistorts every image point and streams the linear system of the start.
 *
 * Memory does not grow with n: every pass reads the caller's arrays again
 * and keeps sums; the undistorted points are never stored. Only one pass
 * undistorts (Newton on the lens map, the expensive part): the image-side
 * normalisation the DLT needs before its first row is taken from the cheap
 * linear K^-1 pixels instead, which differ from the undistorted points by the
 * lens alone; a normalisation only needs the right centre and scale roughly
 * (Hartley's argument is about orders of magnitude), so nothing is lost.
 */
#include "pose.h"

#include "camera.h"
#include "linalg.h"

/* Linear normalised coordinates K^-1 (u, v, 1) of a pixel (lens ignored). */
static void linear_normalised(const zcal_camera *cam, zcal_real ifx, zcal_real ify,
                              const zcal_point2 *p, zcal_real x[2])
{
    x[1] = (p->y - cam->cy) * ify;
    x[0] = (p->x - cam->cx - cam->skew * x[1]) * ifx;
}

/* Model point i as the normalisation sees it: plane coordinates (third 0)
 * or the 3-D point. */
static void model_point(const zcal_pose_src *s, int as_plane, uint32_t i, zcal_real X[3])
{
    if (as_plane) {
        zcal_pose_src_plane(s, i, X);
        X[2] = ZR(0);
    } else {
        zcal_pose_src_model(s, i, X);
    }
}

/* Sums of one pass: centroids, then the centred spreads. */
typedef struct spread {
    zcal_real m[3], mi[2];   /* model and image centroids */
    zcal_real sxx, syy, sxy; /* model scatter in the plane */
    zcal_real dm2, di2;      /* sum of squared distances from the centroids */
} spread;

static zcal_status centroids(const zcal_camera *cam, const zcal_pose_src *s, int as_plane,
                             spread *sp, zcal_real *scale)
{
    const zcal_real ifx = ZR(1) / cam->fx, ify = ZR(1) / cam->fy;
    const zcal_real inv = ZR(1) / (zcal_real)s->n;
    zcal_real a[5] = {ZR(0), ZR(0), ZR(0), ZR(0), ZR(0)}, big = ZR(1);
    uint32_t i;
    unsigned k;
    for (i = 0; i < s->n; ++i) {
        zcal_real X[3], x[2];
        model_point(s, as_plane, i, X);
        linear_normalised(cam, ifx, ify, &s->image[i], x);
        a[0] += X[0];
        a[1] += X[1];
        a[2] += X[2];
        a[3] += x[0];
        a[4] += x[1];
        big = zmax(big, zmax(zfabs(s->image[i].x), zfabs(s->image[i].y)));
    }
    for (k = 0; k < 3; ++k) {
        sp->m[k] = a[k] * inv;
    }
    sp->mi[0] = a[3] * inv;
    sp->mi[1] = a[4] * inv;
    *scale = big;
    return zcal_all_finite(a, 5) ? ZCAL_OK : ZCAL_ERR_NONFINITE;
}

static zcal_status spreads(const zcal_camera *cam, const zcal_pose_src *s, int as_plane, spread *sp)
{
    const zcal_real ifx = ZR(1) / cam->fx, ify = ZR(1) / cam->fy;
    uint32_t i;
    sp->sxx = sp->syy = sp->sxy = sp->dm2 = sp->di2 = ZR(0);
    for (i = 0; i < s->n; ++i) {
        zcal_real X[3], x[2], d0, d1, d2;
        model_point(s, as_plane, i, X);
        linear_normalised(cam, ifx, ify, &s->image[i], x);
        d0 = X[0] - sp->m[0];
        d1 = X[1] - sp->m[1];
        d2 = X[2] - sp->m[2];
        sp->sxx += d0 * d0;
        sp->syy += d1 * d1;
        sp->sxy += d0 * d1;
        sp->dm2 += d0 * d0 + d1 * d1 + d2 * d2;
        d0 = x[0] - sp->mi[0];
        d1 = x[1] - sp->mi[1];
        sp->di2 += d0 * d0 + d1 * d1;
    }
    return (zfinite(sp->dm2) && zfinite(sp->di2)) ? ZCAL_OK : ZCAL_ERR_NONFINITE;
}

/* Scale of a point set: RMS distance sqrt(dim) after scaling (Hartley's
 * normalisation with the RMS instead of the mean distance: no square root per
 * point). 0 when all points coincide to ZCAL_TOL_DUP of their offset. */
static zcal_real set_scale(zcal_real d2, uint32_t n, zcal_real dim, const zcal_real *m,
                           unsigned nm)
{
    const zcal_real rms = zsqrt(d2 / (zcal_real)n);
    zcal_real off = ZR(0);
    unsigned k;
    for (k = 0; k < nm; ++k) {
        off += zfabs(m[k]);
    }
    if (!(rms > ZR(0)) || !(rms > ZCAL_TOL_DUP * off)) {
        return ZR(0);
    }
    return zsqrt(dim) / rms;
}

/* Smallest over largest eigenvalue of the 2 x 2 scatter [sxx sxy; sxy syy]
 * (l2 = det / l1, no cancellation). */
static zcal_real scatter_ratio(zcal_real sxx, zcal_real syy, zcal_real sxy)
{
    const zcal_real disc = zsqrt(ZR(0.25) * zsq(sxx - syy) + sxy * sxy);
    const zcal_real l1 = ZR(0.5) * (sxx + syy) + disc;
    return (l1 > ZR(0)) ? (sxx * syy - sxy * sxy) / (l1 * l1) : ZR(0);
}

/* Is there a point whose removal leaves the other plane points collinear?
 * Then no four are in general position and no homography is determined.
 * Without the point q_i (d = q_i - m) the scatter about the new centroid is
 * S - n / (n - 1) d d^T: one pass, no point stored. */
static int plane_all_but_one_collinear(const zcal_pose_src *s, const spread *sp)
{
    const zcal_real c = (zcal_real)s->n / (zcal_real)(s->n - 1u);
    uint32_t i;
    for (i = 0; i < s->n; ++i) {
        zcal_real X[3], d0, d1;
        model_point(s, 1, i, X);
        d0 = X[0] - sp->m[0];
        d1 = X[1] - sp->m[1];
        if (!(scatter_ratio(sp->sxx - c * d0 * d0, sp->syy - c * d1 * d1, sp->sxy - c * d0 * d1) >
              ZCAL_TOL_COLLINEAR)) {
            return 1;
        }
    }
    return 0;
}

static zcal_status check_finite(const zcal_pose_src *s)
{
    uint32_t i;
    for (i = 0; i < s->n; ++i) {
        zcal_real X[3];
        zcal_pose_src_model(s, i, X);
        if (!zcal_all_finite(X, 3) || !zfinite(s->image[i].x) || !zfinite(s->image[i].y)) {
            return ZCAL_ERR_NONFINITE;
        }
    }
    return ZCAL_OK;
}

zcal_status zcal_pose_prepare(const zcal_camera *cam, const zcal_pose_src *s, int as_plane,
                              zcal_pose_norm *nm)
{
    spread sp;
    unsigned k;
    /* a non-finite value, or finite ones whose sums overflow, make the sums
     * non-finite: no separate pass needed */
    zcal_status st = centroids(cam, s, as_plane, &sp, &nm->scale);
    if (st == ZCAL_OK) {
        st = spreads(cam, s, as_plane, &sp);
    }
    if (st != ZCAL_OK) {
        return st;
    }
    nm->sm = set_scale(sp.dm2, s->n, as_plane ? ZR(2) : ZR(3), sp.m, 3);
    nm->si = set_scale(sp.di2, s->n, ZR(2), sp.mi, 2);
    if (!(nm->sm > ZR(0)) || !(nm->si > ZR(0))) {
        return ZCAL_ERR_DUPLICATE_POINTS; /* all points coincide */
    }
    for (k = 0; k < 3; ++k) {
        nm->m[k] = sp.m[k];
    }
    nm->mi[0] = sp.mi[0];
    nm->mi[1] = sp.mi[1];
    /* Points are not compared pair by pair: n^2 comparisons a frame (a
     * quarter of a 54-point pose's budget, and hours for 65535 points) to
     * refuse what is only a repeated measurement. A set that repeats too few
     * distinct points is caught below (collinear, all but one collinear) or
     * by the rank of the DLT. */
    if (as_plane && !(scatter_ratio(sp.sxx, sp.syy, sp.sxy) > ZCAL_TOL_COLLINEAR)) {
        return ZCAL_ERR_COLLINEAR;
    }
    if (as_plane && plane_all_but_one_collinear(s, &sp)) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    return ZCAL_OK;
}

/* Centroid and 3 x 3 scatter (upper triangle, row-major) of object points. */
static zcal_status object_scatter(const zcal_pose_src *s, zcal_real c[3], zcal_real S[9])
{
    const zcal_real inv = ZR(1) / (zcal_real)s->n;
    uint32_t i;
    unsigned a, b;
    c[0] = c[1] = c[2] = ZR(0);
    for (i = 0; i < s->n; ++i) {
        c[0] += s->object[i].x;
        c[1] += s->object[i].y;
        c[2] += s->object[i].z;
    }
    for (a = 0; a < 3; ++a) {
        c[a] *= inv;
    }
    for (a = 0; a < 9; ++a) {
        S[a] = ZR(0);
    }
    for (i = 0; i < s->n; ++i) {
        const zcal_real d[3] = {s->object[i].x - c[0], s->object[i].y - c[1],
                                s->object[i].z - c[2]};
        for (a = 0; a < 3; ++a) {
            for (b = a; b < 3; ++b) {
                S[a * 3 + b] += d[a] * d[b] * inv;
            }
        }
    }
    S[3] = S[1];
    S[6] = S[2];
    S[7] = S[5];
    return zcal_all_finite(S, 9) && zcal_all_finite(c, 3) ? ZCAL_OK : ZCAL_ERR_NONFINITE;
}

zcal_status zcal_pose_find_plane(zcal_pose_src *s)
{
    zcal_real c[3], S[9], V[9], sv[3], e1[3], e2[3], e3[3];
    unsigned k;
    zcal_status st = check_finite(s);
    if (st == ZCAL_OK) {
        st = object_scatter(s, c, S);
    }
    if (st == ZCAL_OK) {
        /* the scatter is symmetric positive semi-definite: its singular
         * values are its eigenvalues, V its eigenvectors */
        st = zcal_svd_jacobi(S, 3, 3, V, sv, 0);
    }
    if (st != ZCAL_OK) {
        return st;
    }
    s->plane = 0;
    if (!(sv[0] > ZR(0))) {
        return ZCAL_ERR_DUPLICATE_POINTS;
    }
    if (!(sv[1] > ZCAL_TOL_COLLINEAR * sv[0])) {
        return ZCAL_ERR_COLLINEAR;
    }
    if (sv[2] > ZCAL_TOL_COLLINEAR * sv[0]) {
        return ZCAL_OK;
    }
    for (k = 0; k < 3; ++k) {
        e1[k] = V[k * 3 + 0];
        e2[k] = V[k * 3 + 1];
        s->org[k] = c[k];
    }
    zcal_cross3(e1, e2, e3); /* E = (e1; e2; e3) a rotation */
    for (k = 0; k < 3; ++k) {
        s->E[0 + k] = e1[k];
        s->E[3 + k] = e2[k];
        s->E[6 + k] = e3[k];
    }
    s->plane = 1;
    return ZCAL_OK;
}

/* The status of a point undistortion failed at: the lens model has no
 * answer there (beyond its valid radius, or where it folds). */
static zcal_status undistort_status(zcal_status st)
{
    return (st == ZCAL_ERR_NONFINITE || st == ZCAL_ERR_ARG) ? st : ZCAL_ERR_BEYOND_VALID_RADIUS;
}

/* Add one point to the translation sums (pose.h). */
static void add_tsums(zcal_pose_tsums *ts, const zcal_real x[2], const zcal_real P[3])
{
    const zcal_real r2 = x[0] * x[0] + x[1] * x[1];
    ts->v[0] += x[0];
    ts->v[1] += x[1];
    ts->v[2] += r2;
    ts->v[3] += P[0];
    ts->v[4] += P[1];
    ts->v[5] += x[0] * P[0];
    ts->v[6] += x[0] * P[1];
    ts->v[7] += x[1] * P[0];
    ts->v[8] += x[1] * P[1];
    ts->v[9] += r2 * P[0];
    ts->v[10] += r2 * P[1];
}

zcal_status zcal_pose_undistort_pass(const zcal_camera *cam, const zcal_pose_src *s,
                                     const zcal_pose_norm *nm, unsigned dlt, zcal_real *F,
                                     zcal_pose_tsums *ts)
{
    zcal_real a[5] = {ZR(0), ZR(0), ZR(0), ZR(0), ZR(0)}, inv = ZR(1) / (zcal_real)s->n;
    uint32_t i;
    unsigned k;
    if (dlt != ZCAL_POSE_DLT_NONE) {
        zcal_pose_dlt_reset(F, dlt);
    }
    if (ts != 0) {
        for (k = 0; k < 11u; ++k) {
            ts->v[k] = ZR(0);
        }
    }
    for (i = 0; i < s->n; ++i) {
        const zcal_real uv[2] = {s->image[i].x, s->image[i].y};
        zcal_real xy[2], P[3];
        const zcal_status st = zcal_camera_undistort(cam, uv, xy);
        if (st != ZCAL_OK) {
            return undistort_status(st);
        }
        if (dlt != ZCAL_POSE_DLT_NONE) {
            model_point(s, dlt == ZCAL_POSE_DLT_PLANE, i, P);
            for (k = 0; k < 3; ++k) {
                P[k] = nm->sm * (P[k] - nm->m[k]);
            }
        }
        if (ts != 0) {
            add_tsums(ts, xy, P);
        }
        xy[0] = nm->si * (xy[0] - nm->mi[0]);
        xy[1] = nm->si * (xy[1] - nm->mi[1]);
        a[0] += xy[0];
        a[1] += xy[1];
        a[2] += xy[0] * xy[0];
        a[3] += xy[1] * xy[1];
        a[4] += xy[0] * xy[1];
        if (dlt != ZCAL_POSE_DLT_NONE) {
            zcal_pose_dlt_add(F, dlt, P, xy);
        }
    }
    /* edge-on: the undistorted points' scatter about their own centroid
     * (the sums are about a nearby centre, so the shift costs no digits) */
    a[0] *= inv;
    a[1] *= inv;
    if (!(scatter_ratio(a[2] * inv - a[0] * a[0], a[3] * inv - a[1] * a[1],
                        a[4] * inv - a[0] * a[1]) > ZCAL_TOL_COLLINEAR)) {
        return ZCAL_ERR_EDGE_ON;
    }
    return ZCAL_OK;
}
