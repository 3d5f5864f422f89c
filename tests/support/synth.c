/* synth.c - see synth.h. */
#include "synth.h"

#include <math.h>

void zt_seed(zt_rng *r, uint64_t seed)
{
    r->s = seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull;
}

uint64_t zt_next(zt_rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

double zt_uniform(zt_rng *r, double lo, double hi)
{
    const double u = (double)(zt_next(r) >> 11) * (1.0 / 9007199254740992.0);
    return lo + (hi - lo) * u;
}

double zt_normal(zt_rng *r)
{
    /* Box-Muller, one value per call (the pair's twin is dropped: simple, deterministic). */
    double u1 = zt_uniform(r, 0.0, 1.0), u2 = zt_uniform(r, 0.0, 1.0);
    if (u1 < 1e-300) {
        u1 = 1e-300;
    }
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

static void distort(const double d[5], double x, double y, double *xd, double *yd)
{
    const double r2 = x * x + y * y;
    const double L = 1.0 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
    *xd = x * L + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
    *yd = y * L + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
}

/* Radial map increasing (derivative >= 0.2) out to the undistorted radius
 * whose image is the farthest corner. */
static int monotonic_to_corner(const zt_camera *c)
{
    const double k1 = c->dist[0], k2 = c->dist[1], k3 = c->dist[4];
    const double hx = fmax(c->cx + 0.5, c->width - 0.5 - c->cx) / c->fx;
    const double hy = fmax(c->cy + 0.5, c->height - 0.5 - c->cy) / c->fy;
    const double rd = sqrt(hx * hx + hy * hy) * 1.05;
    double r;
    for (r = 0.0; r < 4.0; r += 0.002) {
        const double r2 = r * r;
        const double f = r * (1.0 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2);
        const double df = 1.0 + 3.0 * k1 * r2 + 5.0 * k2 * r2 * r2 + 7.0 * k3 * r2 * r2 * r2;
        if (df < 0.2) {
            return 0;
        }
        if (f >= rd) {
            return 1;
        }
    }
    return 0;
}

void zt_random_camera(zt_rng *r, unsigned what, zt_camera *cam)
{
    unsigned tries;
    for (tries = 0; tries < 10000u; ++tries) {
        const double f = zt_uniform(r, 300.0, 3000.0);
        const double aspect = zt_uniform(r, 0.9, 1.1);
        const double hfov = zt_uniform(r, 40.0, 80.0) * 3.141592653589793 / 180.0;
        const double w = 2.0 * f * tan(0.5 * hfov);
        unsigned k;
        cam->fx = f;
        cam->fy = f / aspect;
        cam->width = (unsigned)w;
        cam->height = (unsigned)(0.75 * w);
        cam->cx = 0.5 * (cam->width - 1.0) + zt_uniform(r, -0.08, 0.08) * cam->width;
        cam->cy = 0.5 * (cam->height - 1.0) + zt_uniform(r, -0.08, 0.08) * cam->height;
        cam->skew = (what & ZT_SKEW) ? zt_uniform(r, -0.005, 0.005) * f : 0.0;
        for (k = 0; k < 5; ++k) {
            cam->dist[k] = 0.0;
        }
        if (what & ZT_RADIAL) {
            cam->dist[0] = zt_uniform(r, -0.5, 0.3);
            cam->dist[1] = zt_uniform(r, -0.2, 0.2);
        }
        if (what & ZT_TANGENTIAL) {
            cam->dist[2] = zt_uniform(r, -2e-3, 2e-3);
            cam->dist[3] = zt_uniform(r, -2e-3, 2e-3);
        }
        if (what & ZT_K3) {
            cam->dist[4] = zt_uniform(r, -0.05, 0.05);
        }
        if (monotonic_to_corner(cam)) {
            return;
        }
    }
}

void zt_rodrigues(const double rv[3], double R[9])
{
    const double th = sqrt(rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2]);
    double k[3] = {1.0, 0.0, 0.0}, c, s, C;
    if (th > 0.0) {
        k[0] = rv[0] / th;
        k[1] = rv[1] / th;
        k[2] = rv[2] / th;
    }
    c = cos(th);
    s = sin(th);
    C = 1.0 - c;
    R[0] = c + k[0] * k[0] * C;
    R[1] = k[0] * k[1] * C - k[2] * s;
    R[2] = k[0] * k[2] * C + k[1] * s;
    R[3] = k[1] * k[0] * C + k[2] * s;
    R[4] = c + k[1] * k[1] * C;
    R[5] = k[1] * k[2] * C - k[0] * s;
    R[6] = k[2] * k[0] * C - k[1] * s;
    R[7] = k[2] * k[1] * C + k[0] * s;
    R[8] = c + k[2] * k[2] * C;
}

void zt_homography(const zt_camera *c, const zt_pose *p, double H[9])
{
    double Rm[9], M[9];
    const double A[9] = {c->fx, c->skew, c->cx, 0, c->fy, c->cy, 0, 0, 1};
    unsigned i, j;
    zt_rodrigues(p->rvec, Rm);
    for (i = 0; i < 3; ++i) {
        M[i * 3 + 0] = Rm[i * 3 + 0];
        M[i * 3 + 1] = Rm[i * 3 + 1];
        M[i * 3 + 2] = p->tvec[i];
    }
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            H[i * 3 + j] = A[i * 3] * M[j] + A[i * 3 + 1] * M[3 + j] + A[i * 3 + 2] * M[6 + j];
        }
    }
}

int zt_project(const zt_camera *cam, const zt_pose *pose, double X, double Y, double *u, double *v)
{
    double R[9], Xc[3], xd, yd;
    unsigned i;
    zt_rodrigues(pose->rvec, R);
    for (i = 0; i < 3; ++i) {
        Xc[i] = R[i * 3 + 0] * X + R[i * 3 + 1] * Y + pose->tvec[i];
    }
    if (Xc[2] <= 0.0) {
        return 0;
    }
    distort(cam->dist, Xc[0] / Xc[2], Xc[1] / Xc[2], &xd, &yd);
    *u = cam->fx * xd + cam->skew * yd + cam->cx;
    *v = cam->fy * yd + cam->cy;
    return 1;
}

/* R = Rz(spin) * Raxis(tilt); rvec from R (angle in (0, pi)). */
static void rvec_of(const double R[9], double rv[3])
{
    const double c = 0.5 * (R[0] + R[4] + R[8] - 1.0);
    const double th = acos(c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c));
    const double s = sin(th);
    rv[0] = (R[7] - R[5]) * th / (2.0 * s);
    rv[1] = (R[2] - R[6]) * th / (2.0 * s);
    rv[2] = (R[3] - R[1]) * th / (2.0 * s);
}

static void mul3(const double A[9], const double B[9], double C[9])
{
    unsigned i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            C[i * 3 + j] = A[i * 3] * B[j] + A[i * 3 + 1] * B[3 + j] + A[i * 3 + 2] * B[6 + j];
        }
    }
}

int zt_random_pose(zt_rng *r, const zt_camera *cam, unsigned cols, unsigned rows, double pitch,
                   double margin, zt_pose *pose)
{
    unsigned tries;
    const double bw = (cols - 1) * pitch, bh = (rows - 1) * pitch;
    for (tries = 0; tries < 2000u; ++tries) {
        const double tilt = zt_uniform(r, 15.0, 50.0) * 3.141592653589793 / 180.0;
        const double az = zt_uniform(r, 0.0, 6.283185307179586);
        const double spin = zt_uniform(r, -0.6, 0.6);
        const double fill = zt_uniform(r, 0.5, 0.8);
        const double ax[3] = {cos(az) * tilt, sin(az) * tilt, 0.0};
        const double sp[3] = {0.0, 0.0, spin};
        double Rt[9], Rs[9], R[9], Z, cxn, cyn, u, v;
        unsigned i, j, ok = 1;
        zt_rodrigues(ax, Rt);
        zt_rodrigues(sp, Rs);
        mul3(Rt, Rs, R);
        rvec_of(R, pose->rvec);
        /* distance so the board spans `fill` of the width; centre placed at random */
        Z = cam->fx * bw / (fill * cam->width);
        cxn = zt_uniform(r, -0.25, 0.25) * cam->width / cam->fx;
        cyn = zt_uniform(r, -0.25, 0.25) * cam->height / cam->fy;
        for (i = 0; i < 3; ++i) { /* board centre at (cxn Z, cyn Z, Z) */
            pose->tvec[i] = -(R[i * 3 + 0] * 0.5 * bw + R[i * 3 + 1] * 0.5 * bh);
        }
        pose->tvec[0] += cxn * Z;
        pose->tvec[1] += cyn * Z;
        pose->tvec[2] += Z;
        for (j = 0; j < rows && ok; ++j) {
            for (i = 0; i < cols && ok; ++i) {
                if (!zt_project(cam, pose, i * pitch, j * pitch, &u, &v) || u < margin ||
                    v < margin || u > cam->width - 1.0 - margin ||
                    v > cam->height - 1.0 - margin) {
                    ok = 0;
                }
            }
        }
        if (ok) {
            return 1;
        }
    }
    return 0;
}

int zt_make_view(const zt_camera *cam, const zt_pose *pose, unsigned cols, unsigned rows,
                 double pitch, double sigma, zt_rng *r, zcal_point2 *board, zcal_point2 *image)
{
    unsigned i, j;
    for (j = 0; j < rows; ++j) {
        for (i = 0; i < cols; ++i) {
            double u, v;
            const unsigned k = j * cols + i;
            if (!zt_project(cam, pose, i * pitch, j * pitch, &u, &v)) {
                return 0;
            }
            if (sigma > 0.0) {
                u += sigma * zt_normal(r);
                v += sigma * zt_normal(r);
            }
            board[k].x = (zcal_real)(i * pitch);
            board[k].y = (zcal_real)(j * pitch);
            image[k].x = (zcal_real)u;
            image[k].y = (zcal_real)v;
        }
    }
    return 1;
}

void zt_to_zcal(const zt_camera *c, zcal_camera *out)
{
    unsigned k;
    out->fx = (zcal_real)c->fx;
    out->fy = (zcal_real)c->fy;
    out->cx = (zcal_real)c->cx;
    out->cy = (zcal_real)c->cy;
    out->skew = (zcal_real)c->skew;
    for (k = 0; k < 5; ++k) {
        out->dist[k] = (zcal_real)c->dist[k];
    }
    out->valid_radius = 0; /* not limited */
}

double zt_rel(double est, double truth)
{
    const double d = fabs(est - truth);
    return truth != 0.0 ? d / fabs(truth) : d;
}
