/* fuzz_homography.c - libFuzzer harness for zcal_homography_estimate().
 *
 * Input: [mode] [count] then point data drawn by the generator the mode picks:
 *   0  every coordinate from fz_real() (quantised, special or raw bits)
 *   1  a grid board and an image from a homography drawn from the input,
 *      plus noise; a few points overwritten by special values
 *   2  a synthetic camera and pose (tests/fuzz/fuzz_common.h) projecting a
 *      grid, plus noise and occasional wild points
 *   3  board quantised, image an affine image of it (collinear and
 *      edge-on configurations are frequent)
 * Contract checked (include/zcal.h): the status is one of the documented
 * ones; n < 4 gives ZCAL_ERR_TOO_FEW_POINTS and n > ZCAL_MAX_POINTS_PER_VIEW
 * ZCAL_ERR_ARG; a non-finite input point is never ok; on success H is
 * finite and scaled as documented (H[8] = 1, or |H| = 1 when the origin is
 * near the vanishing line), maps every board point to a finite pixel, and
 * the diagnostics are in range; on failure H and info are untouched.
 */
#include "fuzz_common.h"

#define FZ_MAXP 128u

static zcal_point2 board[FZ_MAXP];
static zcal_point2 image[FZ_MAXP];

static const zcal_status documented[] = {
    ZCAL_ERR_NULL,          ZCAL_ERR_ARG,     ZCAL_ERR_TOO_FEW_POINTS,
    ZCAL_ERR_NONFINITE,     ZCAL_ERR_DUPLICATE_POINTS, ZCAL_ERR_COLLINEAR,
    ZCAL_ERR_EDGE_ON,       ZCAL_ERR_DEGENERATE_VIEW,  ZCAL_ERR_NO_CONVERGENCE,
};

static void gen_grid(fz_in *in, uint32_t n, double *bw, double *bh)
{
    uint32_t cols = 2u + fz_u8(in) % 10u, i;
    double pitch = fz_range(in, 0.01, 100.0);
    for (i = 0; i < n; i++) {
        board[i].x = (zcal_real)((double)(i % cols) * pitch);
        board[i].y = (zcal_real)((double)(i / cols) * pitch);
    }
    *bw = (double)(cols - 1u) * pitch;
    *bh = (double)((n + cols - 1u) / cols - 1u) * pitch;
    if (*bh <= 0.0) *bh = pitch;
}

static void add_noise_and_specials(fz_in *in, uint32_t n)
{
    double sigma = (fz_u8(in) < 128u) ? 0.0 : fz_range(in, 0.0, 2.0);
    uint32_t nspecial = fz_u8(in) < 200u ? 0u : 1u + fz_u8(in) % 3u, i;
    for (i = 0; i < n && sigma > 0.0; i++) {
        image[i].x += (zcal_real)(sigma * fz_range(in, -1.0, 1.0));
        image[i].y += (zcal_real)(sigma * fz_range(in, -1.0, 1.0));
    }
    for (i = 0; i < nspecial && n > 0u; i++) {
        uint32_t k = fz_u8(in) % n;
        zcal_real *slot[4] = {&board[k].x, &board[k].y, &image[k].x, &image[k].y};
        *slot[fz_u8(in) % 4u] = fz_special(fz_u8(in));
    }
}

static void generate(fz_in *in, uint32_t mode, uint32_t n)
{
    uint32_t i;
    double bw, bh;
    if (n > FZ_MAXP) return; /* oversized count: the arrays stay as they are */
    switch (mode) {
    case 0:
        for (i = 0; i < n; i++) {
            board[i].x = fz_real(in);
            board[i].y = fz_real(in);
            image[i].x = fz_real(in);
            image[i].y = fz_real(in);
        }
        break;
    case 1: {
        double H[9];
        gen_grid(in, n, &bw, &bh);
        for (i = 0; i < 9; i++) H[i] = (double)(int16_t)fz_u16(in) / 256.0;
        if (fz_u8(in) < 200u) H[8] = 1.0 + fabs(H[8]);
        for (i = 0; i < n; i++) {
            double X = (double)board[i].x, Y = (double)board[i].y;
            double w = H[6] * X + H[7] * Y + H[8];
            if (w == 0.0) w = 1e-300; /* a point at infinity, without dividing by zero */
            image[i].x = (zcal_real)((H[0] * X + H[1] * Y + H[2]) / w);
            image[i].y = (zcal_real)((H[3] * X + H[4] * Y + H[5]) / w);
        }
        add_noise_and_specials(in, n);
        break;
    }
    case 2: {
        fz_cam c;
        double R[9], t[3];
        uint32_t w = 64u + fz_u16(in) % 4000u, h = 64u + fz_u16(in) % 3000u;
        gen_grid(in, n, &bw, &bh);
        fz_camera(in, w, h, &c);
        fz_pose(in, bw, bh, R, t);
        for (i = 0; i < n; i++) {
            double u = 0, v = 0;
            if (!fz_project(&c, R, t, (double)board[i].x, (double)board[i].y, &u, &v)) {
                u = -1e6;
                v = -1e6;
            }
            image[i].x = (zcal_real)u;
            image[i].y = (zcal_real)v;
        }
        add_noise_and_specials(in, n);
        break;
    }
    default: {
        double a = (double)(int8_t)fz_u8(in) / 8.0, b = (double)(int8_t)fz_u8(in) / 8.0;
        double c = (double)(int8_t)fz_u8(in) / 8.0, d = (double)(int8_t)fz_u8(in) / 8.0;
        for (i = 0; i < n; i++) {
            board[i].x = (zcal_real)(int8_t)fz_u8(in);
            board[i].y = (zcal_real)(int8_t)fz_u8(in);
            image[i].x = (zcal_real)(a * (double)board[i].x + b * (double)board[i].y + 100.0);
            image[i].y = (zcal_real)(c * (double)board[i].x + d * (double)board[i].y + 50.0);
        }
        add_noise_and_specials(in, n);
        break;
    }
    }
}

static uint32_t dump_n;
static void dump_points(void)
{
    uint32_t i;
    fprintf(stderr, "/* n = %u */\nstatic const zcal_point2 board[] = {", dump_n);
    for (i = 0; i < dump_n && i < FZ_MAXP; i++) {
        fputs(i % 2 ? " {" : "\n    {", stderr);
        fz_print_real(board[i].x); fputs(", ", stderr); fz_print_real(board[i].y); fputs("},", stderr);
    }
    fputs("\n};\nstatic const zcal_point2 image[] = {", stderr);
    for (i = 0; i < dump_n && i < FZ_MAXP; i++) {
        fputs(i % 2 ? " {" : "\n    {", stderr);
        fz_print_real(image[i].x); fputs(", ", stderr); fz_print_real(image[i].y); fputs("},", stderr);
    }
    fputs("\n};\n", stderr);
}

static int inputs_finite(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; i++) {
        if (!fz_finite(board[i].x) || !fz_finite(board[i].y) || !fz_finite(image[i].x) ||
            !fz_finite(image[i].y)) {
            return 0;
        }
    }
    return 1;
}

/* zcal.h: H[8] = 1, unless the board origin lies (nearly) on the vanishing
 * line (w = H[6] X + H[7] Y + H[8] at the origin below 1e-3 of its largest
 * value over the points): then |H| = 1. Recomputed here in double, with a
 * little slack around the 1e-3 boundary for the library's own rounding. */
static void check_scale(const zcal_real H[9], uint32_t n)
{
#ifdef ZCAL_REAL_FLOAT
    const double tol = 1e-5;
#else
    const double tol = 1e-12;
#endif
    double wmax = 0.0, nrm = 0.0, ratio;
    uint32_t i;
    for (i = 0; i < n; i++) {
        double w = (double)H[6] * (double)board[i].x + (double)H[7] * (double)board[i].y + (double)H[8];
        if (w > wmax) wmax = w;
    }
    for (i = 0; i < 9; i++) nrm += (double)H[i] * (double)H[i];
    nrm = sqrt(nrm);
    fuzz_check(wmax > 0.0, "ok, but w <= 0 at every point");
    ratio = (double)H[8] / wmax;
    if (H[8] == (zcal_real)1) {
        fuzz_check(ratio > 0.999e-3, "H[8] = 1 although w(origin) / max w = %g < 1e-3", ratio);
    } else {
        fuzz_check(ratio <= 1.001e-3, "ok with H[8] = %g, documented 1 (w(origin) / max w = %g)",
                   (double)H[8], ratio);
        fuzz_check(fabs(nrm - 1.0) <= tol, "H[8] = %g and |H| = %.17g, documented 1", (double)H[8], nrm);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in;
    uint32_t mode, n, i;
    uint8_t c;
    zcal_real H[9], H0[9];
    zcal_homography_info info, info0;
    zcal_homography_info *pinfo;
    zcal_status st;
    const zcal_point2 *pb = board, *pi = image;
    zcal_real *pH = H;

    fz_init(&in, data, size);
    mode = fz_u8(&in);
    c = fz_u8(&in);
    if ((mode & 0x80u) != 0u && c >= 250u) {
        n = ZCAL_MAX_POINTS_PER_VIEW + 1u + (uint32_t)(c - 250u) * 1000u; /* too many: ARG, nothing read */
    } else {
        n = c % 80u;
    }
    pinfo = (mode & 0x04u) ? NULL : &info;
    if ((mode & 0x78u) == 0x78u) { /* rare: one NULL pointer */
        switch (c % 3u) {
        case 0: pb = NULL; break;
        case 1: pi = NULL; break;
        default: pH = NULL; break;
        }
    }
    memset(board, 0, sizeof board);
    memset(image, 0, sizeof image);
    generate(&in, mode & 3u, n);
    dump_n = n;
    fz_on_fail = dump_points;

    memset(H, 0xA5, sizeof H);
    memset(&info, 0x5A, sizeof info);
    memcpy(H0, H, sizeof H);
    memcpy(&info0, &info, sizeof info);

    st = zcal_homography_estimate(pb, pi, n, pH, pinfo);

    fuzz_check(fz_status_in(st, documented, sizeof documented / sizeof documented[0]),
               "undocumented status %d (%s)", (int)st, zcal_status_str(st));
    if (pb == NULL || pi == NULL || pH == NULL) {
        fuzz_check(st == ZCAL_ERR_NULL, "NULL pointer: status %s", zcal_status_str(st));
    } else if (n > ZCAL_MAX_POINTS_PER_VIEW) {
        fuzz_check(st == ZCAL_ERR_ARG, "n = %u: status %s", n, zcal_status_str(st));
    } else if (n < 4u) {
        fuzz_check(st == ZCAL_ERR_TOO_FEW_POINTS, "n = %u: status %s", n, zcal_status_str(st));
    } else if (!inputs_finite(n)) {
        fuzz_check(st != ZCAL_OK, "non-finite input accepted");
    }
    if (st != ZCAL_OK) {
        fuzz_check(memcmp(H, H0, sizeof H) == 0, "H written on failure (%s)", zcal_status_str(st));
        fuzz_check(memcmp(&info, &info0, sizeof info) == 0, "info written on failure (%s)",
                   zcal_status_str(st));
        return 0;
    }
    for (i = 0; i < 9; i++) fuzz_check(fz_finite(H[i]), "ok with H[%u] not finite", i);
    check_scale(H, n);
    for (i = 0; i < n; i++) {
        double X = (double)board[i].x, Y = (double)board[i].y;
        double w = (double)H[6] * X + (double)H[7] * Y + (double)H[8];
        double u, v;
        fuzz_check(w != 0.0, "ok, but board point %u maps to infinity (w = 0)", i);
        u = ((double)H[0] * X + (double)H[1] * Y + (double)H[2]) / w;
        v = ((double)H[3] * X + (double)H[4] * Y + (double)H[5]) / w;
        fuzz_check(isfinite(u) && isfinite(v), "ok, but board point %u maps to infinity", i);
    }
    if (pinfo != NULL) {
        fuzz_check(fz_finite(info.rcond) && info.rcond >= 0 && info.rcond <= 1, "rcond %g",
                   (double)info.rcond);
        fuzz_check(fz_finite(info.rms) && info.rms >= 0, "rms %g", (double)info.rms);
        fuzz_check(info.svd_sweeps <= ZCAL_SVD_MAX_SWEEPS, "svd_sweeps %u", info.svd_sweeps);
        fuzz_check(info.ml_iterations <= ZCAL_HOMOGRAPHY_MAX_ITER, "ml_iterations %u",
                   info.ml_iterations);
    }
    return 0;
}
