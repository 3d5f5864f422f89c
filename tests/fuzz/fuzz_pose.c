/* fuzz_pose.c - libFuzzer harness for zcal_pose_planar(), zcal_pose_points()
 * and zcal_undistort_points().
 *
 * Input: [mode] [count] [opts] then data drawn by the generator the mode picks:
 *   0  every coordinate from fz_real() (quantised, special or raw bits), the
 *      camera a plausible one from the input
 *   1  a synthetic camera and pose (fuzz_common.h) projecting a grid, plus
 *      noise and a few special values; planar call
 *   2  the same projected from 3-D points (the grid lifted off its plane by
 *      input-chosen heights, sometimes all zero: the coplanar path); 3-D call
 *   3  camera values themselves special (NaN, huge, zero focal, negative
 *      valid radius) on mode 1's points
 * Options come from the input: defaults, or USE_GUESS with a guess that may
 * be special, max_iterations 0..3 or the default, sigma and ambiguity ratio
 * in and out of range.
 * Contract checked (include/zcal_pose.h, zcal_undistort.h): the status is one
 * of the documented ones; NULL gives ZCAL_ERR_NULL, n < 4 TOO_FEW_POINTS, n too
 * large ARG; a non-finite point or camera value is never ok; on success 1 or
 * 2 solutions (1 with USE_GUESS), sorted by RMS, every value finite, RMS >= 0,
 * the covariance symmetric with a non-negative diagonal, every point in front
 * of the camera, the ambiguity flag as documented; on failure the result is
 * untouched. zcal_undistort_points: per-point statuses documented, refused
 * count = points not ok, refused points NaN, the rest finite.
 */
#include "fuzz_common.h"
#include "zcal_pose.h"
#include "zcal_undistort.h"

#define FZ_MAXP 96u

static zcal_point2 board[FZ_MAXP];
static zcal_point3 object[FZ_MAXP];
static zcal_point2 image[FZ_MAXP];
static zcal_point2 und[FZ_MAXP];
static zcal_status pst[FZ_MAXP];
static zcal_camera cam;

static const zcal_status documented[] = {
    ZCAL_ERR_NULL,        ZCAL_ERR_ARG,          ZCAL_ERR_TOO_FEW_POINTS, ZCAL_ERR_NONFINITE,
    ZCAL_ERR_DUPLICATE_POINTS, ZCAL_ERR_COLLINEAR, ZCAL_ERR_EDGE_ON,      ZCAL_ERR_BEYOND_VALID_RADIUS,
    ZCAL_ERR_DEGENERATE_VIEW, ZCAL_ERR_BEHIND_CAMERA, ZCAL_ERR_NO_CONVERGENCE, ZCAL_ERR_SINGULAR,
};
static const zcal_status point_documented[] = {
    ZCAL_ERR_BEYOND_VALID_RADIUS, ZCAL_ERR_NONFINITE, ZCAL_ERR_SINGULAR, ZCAL_ERR_NO_CONVERGENCE,
};

static void to_camera(const fz_cam *c, zcal_camera *z)
{
    unsigned i;
    zcal_real vr = 0;
    memset(z, 0, sizeof *z);
    z->fx = (zcal_real)c->fx;
    z->fy = (zcal_real)c->fy;
    z->cx = (zcal_real)c->cx;
    z->cy = (zcal_real)c->cy;
    z->skew = (zcal_real)c->skew;
    for (i = 0; i < 5; i++) z->dist[i] = (zcal_real)c->k[i];
    if (zcal_camera_valid_radius(z, &vr, NULL) == ZCAL_OK) z->valid_radius = vr;
}

static void specials(fz_in *in, uint32_t n)
{
    uint32_t k, ns = fz_u8(in) < 200u ? 0u : 1u + fz_u8(in) % 3u;
    for (k = 0; k < ns && n > 0u; k++) {
        uint32_t i = fz_u8(in) % n;
        zcal_real *slot[5] = {&board[i].x, &board[i].y, &image[i].x, &image[i].y, &object[i].z};
        *slot[fz_u8(in) % 5u] = fz_special(fz_u8(in));
    }
}

static void camera_specials(fz_in *in)
{
    zcal_real *slot[7] = {&cam.fx, &cam.fy, &cam.cx, &cam.cy, &cam.dist[0], &cam.dist[1],
                          &cam.valid_radius};
    uint8_t k = fz_u8(in);
    if (k % 4u == 0u) *slot[k % 7u] = (zcal_real)0;
    else if (k % 4u == 1u) cam.valid_radius = -(zcal_real)1;
    else *slot[fz_u8(in) % 7u] = fz_special(fz_u8(in));
}

/* Grid board and its image through a synthetic camera and pose; heights
 * for the 3-D points when lift is set. */
static void project_grid(fz_in *in, uint32_t n, int lift)
{
    fz_cam c;
    double R[9], t[3], pitch = fz_range(in, 0.01, 10.0), bw, bh, sigma;
    uint32_t cols = 2u + fz_u8(in) % 9u, w = 64u + fz_u16(in) % 2000u, h = 64u + fz_u16(in) % 1500u, i;
    int flat = fz_u8(in) < 64u;
    bw = (double)(cols - 1u) * pitch;
    bh = (double)((n + cols - 1u) / cols) * pitch;
    fz_camera(in, w, h, &c);
    to_camera(&c, &cam);
    fz_pose(in, bw, bh, R, t);
    sigma = fz_u8(in) < 128u ? 0.0 : fz_range(in, 0.0, 1.0);
    for (i = 0; i < n; i++) {
        double X = (double)(i % cols) * pitch, Y = (double)(i / cols) * pitch;
        double Z = (lift && !flat) ? fz_range(in, -0.5, 0.5) * bw : 0.0, u = -1e6, v = -1e6;
        double xc = R[0] * X + R[1] * Y + R[2] * Z + t[0], yc = R[3] * X + R[4] * Y + R[5] * Z + t[1];
        double zc = R[6] * X + R[7] * Y + R[8] * Z + t[2];
        if (zc > 1e-9) {
            fz_cam c0 = c;
            double Rz[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, tz[3] = {xc, yc, zc};
            (void)fz_project(&c0, Rz, tz, 0.0, 0.0, &u, &v);
        }
        board[i].x = (zcal_real)X;
        board[i].y = (zcal_real)Y;
        object[i].x = (zcal_real)X;
        object[i].y = (zcal_real)Y;
        object[i].z = (zcal_real)Z;
        image[i].x = (zcal_real)(u + sigma * fz_range(in, -1.0, 1.0));
        image[i].y = (zcal_real)(v + sigma * fz_range(in, -1.0, 1.0));
    }
}

static void generate(fz_in *in, uint32_t mode, uint32_t n)
{
    uint32_t i;
    if (n > FZ_MAXP) return;
    if (mode == 0u) {
        fz_cam c;
        fz_camera(in, 640u, 480u, &c);
        to_camera(&c, &cam);
        for (i = 0; i < n; i++) {
            board[i].x = fz_real(in);
            board[i].y = fz_real(in);
            object[i].x = board[i].x;
            object[i].y = board[i].y;
            object[i].z = fz_u8(in) < 128u ? (zcal_real)0 : fz_real(in);
            image[i].x = fz_real(in);
            image[i].y = fz_real(in);
        }
        return;
    }
    project_grid(in, n, mode == 2u);
    specials(in, n);
    if (mode == 3u) camera_specials(in);
}

static int finite_inputs(uint32_t n, int three_d)
{
    uint32_t i;
    for (i = 0; i < n; i++) {
        if (!fz_finite(image[i].x) || !fz_finite(image[i].y)) return 0;
        if (three_d ? (!fz_finite(object[i].x) || !fz_finite(object[i].y) || !fz_finite(object[i].z))
                    : (!fz_finite(board[i].x) || !fz_finite(board[i].y))) return 0;
    }
    return 1;
}

static int camera_finite(const zcal_camera *c)
{
    unsigned i;
    for (i = 0; i < 5; i++) if (!fz_finite(c->dist[i])) return 0;
    return fz_finite(c->fx) && fz_finite(c->fy) && fz_finite(c->cx) && fz_finite(c->cy) &&
           fz_finite(c->skew) && fz_finite(c->valid_radius);
}

static void options(fz_in *in, zcal_pose_options *o)
{
    uint8_t k = fz_u8(in);
    zcal_pose_options_default(o);
    if (k & 1u) {
        unsigned i;
        o->flags |= ZCAL_POSE_USE_GUESS;
        for (i = 0; i < 3; i++) {
            o->guess.rvec[i] = (zcal_real)fz_range(in, -3.0, 3.0);
            o->guess.tvec[i] = (zcal_real)fz_range(in, -10.0, 10.0);
        }
        o->guess.tvec[2] = (zcal_real)fz_range(in, 0.0, 100.0);
        if (fz_u8(in) > 240u) o->guess.rvec[fz_u8(in) % 3u] = fz_special(fz_u8(in));
    }
    if (k & 2u) o->max_iterations = fz_u8(in) % 4u;
    if (k & 4u) o->sigma = (fz_u8(in) < 200u) ? (zcal_real)fz_range(in, -1.0, 3.0) : fz_special(fz_u8(in));
    if (k & 8u) o->ambiguity_ratio = (fz_u8(in) < 200u) ? (zcal_real)fz_range(in, 0.0, 5.0) : fz_special(fz_u8(in));
    if (k & 16u) o->flags |= 0x80u; /* an unknown flag */
}

static void check_solutions(const zcal_pose_result *r, const zcal_pose_options *o, uint32_t n, int three_d)
{
    uint32_t s, i, k;
    fuzz_check(r->count >= 1u && r->count <= ZCAL_POSE_MAX_SOLUTIONS, "count %u", r->count);
    if (o->flags & ZCAL_POSE_USE_GUESS) fuzz_check(r->count == 1u, "USE_GUESS: %u solutions", r->count);
    for (s = 0; s < r->count; s++) {
        const zcal_pose_solution *p = &r->sol[s];
        double R[9];
        for (k = 0; k < 3; k++) {
            fuzz_check(fz_finite(p->pose.rvec[k]) && fz_finite(p->pose.tvec[k]), "solution %u not finite", s);
        }
        fuzz_check(fz_finite(p->rms) && p->rms >= 0, "rms %g", (double)p->rms);
        for (k = 0; k < 36; k++) fuzz_check(fz_finite(p->cov[k]), "cov[%u] not finite", k);
        for (k = 0; k < 6; k++) {
            fuzz_check(p->cov[k * 7] >= 0, "cov diagonal %u negative", k);
            for (i = 0; i < k; i++) {
                double a = (double)p->cov[k * 6 + i], b = (double)p->cov[i * 6 + k];
                fuzz_check(fabs(a - b) <= 1e-6 * (fabs(a) + fabs(b)) + 1e-300, "cov not symmetric");
            }
        }
        {
            double rv[3] = {(double)p->pose.rvec[0], (double)p->pose.rvec[1], (double)p->pose.rvec[2]};
            zt_rodrigues(rv, R);
        }
        for (i = 0; i < n; i++) {
            double X = three_d ? (double)object[i].x : (double)board[i].x;
            double Y = three_d ? (double)object[i].y : (double)board[i].y;
            double Z = three_d ? (double)object[i].z : 0.0;
            double zc = R[6] * X + R[7] * Y + R[8] * Z + (double)p->pose.tvec[2];
            /* relative slack: the library decides in zcal_real */
            fuzz_check(zc > -1e-5 * (fabs(X) + fabs(Y) + fabs(Z) + fabs((double)p->pose.tvec[2])),
                       "solution %u puts point %u behind the camera (Zc = %g)", s, i, zc);
        }
        if (s > 0) fuzz_check(r->sol[s].rms >= r->sol[s - 1].rms, "solutions not sorted by RMS");
    }
    if (r->count == 2u) {
        double ratio = o->ambiguity_ratio > 0 ? (double)o->ambiguity_ratio : (double)ZCAL_POSE_AMBIGUITY_RATIO;
        int amb = (double)r->sol[1].rms <= ratio * (double)r->sol[0].rms;
        /* the library's rule also has a rounding floor on RMS1 (docs/POSE.md),
           far below 0.01 px at the image sizes drawn here */
        fuzz_check(!!(r->flags & ZCAL_POSE_AMBIGUOUS) == amb || r->sol[0].rms < 1e-2,
                   "ambiguity flag %u with RMS %g and %g", r->flags, (double)r->sol[0].rms, (double)r->sol[1].rms);
    } else {
        fuzz_check(!(r->flags & ZCAL_POSE_AMBIGUOUS), "ambiguous with one solution");
    }
}

static void check_undistort(uint32_t n)
{
    uint32_t refused = 12345u, bad = 0, i;
    zcal_status st = zcal_undistort_points(&cam, image, n, NULL, und, &refused, pst);
    if (!camera_finite(&cam)) {
        fuzz_check(st != ZCAL_OK, "undistort_points: non-finite camera accepted");
    }
    if (st != ZCAL_OK) {
        fuzz_check(st == ZCAL_ERR_NONFINITE || st == ZCAL_ERR_ARG, "undistort_points: %s", zcal_status_str(st));
        return;
    }
    for (i = 0; i < n; i++) {
        fuzz_check(fz_status_in(pst[i], point_documented, 4), "point %u: status %s", i, zcal_status_str(pst[i]));
        if (pst[i] != ZCAL_OK) {
            ++bad;
            fuzz_check(isnan(und[i].x) && isnan(und[i].y), "refused point %u not NaN", i);
        } else {
            fuzz_check(fz_finite(und[i].x) && fz_finite(und[i].y), "point %u ok but not finite", i);
        }
        if (!fz_finite(image[i].x) || !fz_finite(image[i].y)) fuzz_check(pst[i] != ZCAL_OK, "NaN point ok");
    }
    fuzz_check(refused == bad, "refused %u, statuses say %u", refused, bad);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in;
    uint32_t mode, n;
    uint8_t c;
    zcal_pose_options opt, def;
    zcal_pose_result res, res0;
    zcal_status st;
    int three_d;
    fz_init(&in, data, size);
    mode = fz_u8(&in);
    c = fz_u8(&in);
    n = ((mode & 0x80u) && c >= 250u) ? ZCAL_MAX_POINTS_PER_VIEW + 1u : c % 70u;
    memset(board, 0, sizeof board);
    memset(object, 0, sizeof object);
    memset(image, 0, sizeof image);
    memset(&cam, 0, sizeof cam);
    cam.fx = cam.fy = 500;
    options(&in, &opt);
    generate(&in, mode & 3u, n);
    three_d = (mode & 3u) == 2u || ((mode & 3u) == 0u && (mode & 0x40u));
    memset(&res, 0xA5, sizeof res);
    res0 = res;
    st = three_d ? zcal_pose_points(&cam, object, image, n, (mode & 0x20u) ? NULL : &opt, &res)
                 : zcal_pose_planar(&cam, board, image, n, (mode & 0x20u) ? NULL : &opt, &res);
    fuzz_check(fz_status_in(st, documented, sizeof documented / sizeof documented[0]),
               "undocumented status %d (%s)", (int)st, zcal_status_str(st));
    if (n > ZCAL_MAX_POINTS_PER_VIEW) {
        fuzz_check(st == ZCAL_ERR_ARG, "n = %u: %s", n, zcal_status_str(st));
        return 0;
    }
    if (n < 4u) fuzz_check(st == ZCAL_ERR_TOO_FEW_POINTS || st == ZCAL_ERR_ARG || st == ZCAL_ERR_NONFINITE,
                           "n = %u: %s", n, zcal_status_str(st));
    if (!finite_inputs(n, three_d) || !camera_finite(&cam)) fuzz_check(st != ZCAL_OK, "non-finite input accepted");
    if (st != ZCAL_OK) {
        fuzz_check(memcmp(&res, &res0, sizeof res) == 0, "result written on failure (%s)", zcal_status_str(st));
    } else {
        zcal_pose_options_default(&def);
        check_solutions(&res, (mode & 0x20u) ? &def : &opt, n, three_d);
    }
    if (n <= FZ_MAXP) check_undistort(n);
    return 0;
}
