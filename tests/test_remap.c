/* test_remap.c - the undistortion map (zcal_umap_*) and the streaming remap
 * (zcal_remap_*): the nodes against a double forward model, the interpolated
 * map against the exact one, the remapped image against a straightforward
 * reference with OpenCV's arithmetic, streaming through a ring of exactly the
 * strip size, every status.
 *
 * Frames are small (an 80 x 48 source made by a formula, static) so that the
 * program runs on the 16 KiB Cortex-M0+ board; the map accuracy is measured
 * on 640 x 480 maps, two node rows at a time. */
#include "ztest.h"

#include <string.h>

#include "zcal_undistort.h"

/* Named tolerances. A node against the double model: half a fixed-point
 * unit of rounding, plus the model evaluated in zcal_real (float: about
 * 1e-4 px at 700 px from the origin, the curvature term adds 1/16 of five
 * such errors). */
#define ZT_MAP_UNIT (1.0 / (double)(1u << ZCAL_MAP_FRAC_BITS))
#ifdef ZCAL_REAL_FLOAT
#define ZT_TOL_NODE_PX (0.5 * ZT_MAP_UNIT + 4e-4)
#else
#define ZT_TOL_NODE_PX (0.5 * ZT_MAP_UNIT + 1e-9)
#endif
/* The goals of the interpolated map at a 16-pixel grid, pixels. */
#define ZT_GOAL_SAMPLE_PX 0.05
#define ZT_GOAL_STRONG_PX 0.1

#define SW 80u /* source frame of the remap tests */
#define SH 48u
#define RING_MAX 12u /* rows of the streaming ring (the test maps need at most 10) */
#define NODES_A 82u /* one 640-px grid row at step 8 (81 nodes), two at step 16 */
#define NODES_B 64u /* two 80-px grid rows at step 4 (21 nodes each) */

static uint8_t src[SH][SW];
static uint8_t ring[RING_MAX][SW];
static const uint8_t *full[SH];
static zcal_map_node nodes_a[NODES_A];
static zcal_map_node nodes_b[NODES_B];

/* A textured source: gradients, a checker of 4-pixel squares, fine noise. */
static void make_source(void)
{
    uint32_t x, y;
    for (y = 0; y < SH; ++y) {
        for (x = 0; x < SW; ++x) {
            const uint32_t h = (x * 2654435761u) ^ (y * 40503u);
            src[y][x] = (uint8_t)((x * 5u + y * 3u + (((x >> 2) ^ (y >> 2)) & 1u) * 90u + (h >> 27)) & 255u);
        }
        full[y] = src[y];
    }
}

static zcal_camera camera(double fx, double fy, double cx, double cy, double k1, double k2)
{
    zcal_camera c;
    memset(&c, 0, sizeof c);
    c.fx = (zcal_real)fx;
    c.fy = (zcal_real)fy;
    c.cx = (zcal_real)cx;
    c.cy = (zcal_real)cy;
    c.dist[0] = (zcal_real)k1;
    c.dist[1] = (zcal_real)k2;
    return c;
}

/* ---- double references ---------------------------------------------------- */

/* The source pixel of output pixel (X, Y): ray through new_cam, then cam. */
static void ref_pixel(const zcal_umap *m, double X, double Y, double uv[2], int *inside)
{
    const zcal_camera *c = &m->cam, *n = &m->new_cam;
    const double y = (Y - n->cy) / n->fy, x = (X - n->cx - n->skew * y) / n->fx;
    const double r2 = x * x + y * y, k1 = c->dist[0], k2 = c->dist[1], p1 = c->dist[2];
    const double p2 = c->dist[3], k3 = c->dist[4], vr = c->valid_radius;
    const double L = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * L + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double yd = y * L + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    uv[0] = c->fx * xd + c->skew * yd + c->cx;
    uv[1] = c->fy * yd + c->cy;
    if (inside != NULL) {
        *inside = !(vr > 0 && r2 > vr * vr);
    }
}

/* A node as the map defines it: the model lowered by 1/16 of its discrete
 * Laplacian over the neighbouring nodes (umap.c). corrected 0: the model. */
static void ref_node(const zcal_umap *m, uint32_t i, uint32_t j, int corrected, double uv[2],
                     int *inside)
{
    const double S = (double)(1u << m->step_log2), X = i * S, Y = j * S;
    double f[2], a[2], b[2], c[2], d[2];
    unsigned k;
    ref_pixel(m, X, Y, f, inside);
    ref_pixel(m, X - S, Y, a, NULL);
    ref_pixel(m, X + S, Y, b, NULL);
    ref_pixel(m, X, Y - S, c, NULL);
    ref_pixel(m, X, Y + S, d, NULL);
    for (k = 0; k < 2; ++k) {
        uv[k] = f[k] - (corrected ? (a[k] + b[k] + c[k] + d[k] - 4 * f[k]) / 16 : 0);
    }
}

/* The map's position (pixels) at output pixel X of the row at offset t of a
 * band, bilinear between the band's nodes, in double (exact: every term is
 * an integer times a power of two). Returns 0 for a cell with an invalid node. */
static int ref_position(const zcal_umap *m, const zcal_map_node *top, const zcal_map_node *bot,
                        uint32_t t, uint32_t X, double p[2])
{
    const uint32_t k = m->step_log2, S = 1u << k;
    const uint32_t ncell = m->nodes_x > 1 ? m->nodes_x - 1 : 1;
    const uint32_t c = (X >> k) < ncell ? (X >> k) : ncell - 1, s = X - (c << k);
    const uint32_t c1 = c + 1 < m->nodes_x ? c + 1 : c;
    const double w00 = (double)(S - s) * (S - t), w01 = (double)s * (S - t);
    const double w10 = (double)(S - s) * t, w11 = (double)s * t;
    const double scale = (double)S * S * (double)(1u << ZCAL_MAP_FRAC_BITS);
    if (top[c].u == ZCAL_MAP_INVALID || top[c1].u == ZCAL_MAP_INVALID ||
        bot[c].u == ZCAL_MAP_INVALID || bot[c1].u == ZCAL_MAP_INVALID) {
        return 0;
    }
    p[0] = (w00 * top[c].u + w01 * top[c1].u + w10 * bot[c].u + w11 * bot[c1].u) / scale;
    p[1] = (w00 * top[c].v + w01 * top[c1].v + w10 * bot[c].v + w11 * bot[c1].v) / scale;
    return 1;
}

/* OpenCV's remap of one sample (INTER_LINEAR, BORDER_CONSTANT, 8-bit, float
 * maps): position rounded to 1/32 pixel, 15-bit weights, taps outside the
 * image read the border. half_up: round ties up (zcal) instead of to even
 * (cvRound). *tie: the position had a tie. */
static uint8_t ref_sample(const double p[2], uint8_t border, int half_up, int *tie)
{
    const double X = p[0] * 32, Y = p[1] * 32;
    const long Xr = half_up ? (long)floor(X + 0.5) : (long)nearbyint(X);
    const long Yr = half_up ? (long)floor(Y + 0.5) : (long)nearbyint(Y);
    const long sx = (long)floor((double)Xr / 32), sy = (long)floor((double)Yr / 32);
    const long fx = Xr - 32 * sx, fy = Yr - 32 * sy;
    const long w[4] = {(32 - fx) * (32 - fy) * 32, fx * (32 - fy) * 32, (32 - fx) * fy * 32,
                       fx * fy * 32};
    long v[4], sum = 0;
    unsigned i;
    *tie = (X - floor(X) == 0.5) || (Y - floor(Y) == 0.5);
    if (sx >= (long)SW || sx + 1 < 0 || sy >= (long)SH || sy + 1 < 0) {
        return border;
    }
    for (i = 0; i < 4; ++i) {
        const long x = sx + (long)(i & 1u), y = sy + (long)(i >> 1);
        v[i] = (x >= 0 && x < (long)SW && y >= 0 && y < (long)SH) ? src[y][x] : border;
        sum += v[i] * w[i];
    }
    return (uint8_t)((sum + 16384) >> 15);
}

/* ---- the map ---------------------------------------------------------------- */

static void check_nodes(const zcal_camera *cam, const zcal_camera *nc, uint32_t w, uint32_t h,
                        uint32_t step, uint32_t expect_invalid_min)
{
    zcal_umap m;
    uint32_t i, j, bad, total_bad = 0;
    double worst = 0;
    ZT_STATUS(zcal_umap_init(&m, cam, nc, w, h, w, h, step), ZCAL_OK);
    assert_true(m.nodes_x <= NODES_A);
    for (j = 0; j < m.nodes_y; ++j) {
        ZT_STATUS(zcal_umap_row(&m, j, nodes_a, &bad), ZCAL_OK);
        total_bad += bad;
        for (i = 0; i < m.nodes_x; ++i) {
            double uv[2];
            int inside;
            ref_node(&m, i, j, 1, uv, &inside);
            if (!inside) {
                assert_int_equal(nodes_a[i].u, ZCAL_MAP_INVALID);
                --bad;
                continue;
            }
            assert_int_not_equal(nodes_a[i].u, ZCAL_MAP_INVALID);
            worst = fmax(worst, fabs(nodes_a[i].u * ZT_MAP_UNIT - uv[0]));
            worst = fmax(worst, fabs(nodes_a[i].v * ZT_MAP_UNIT - uv[1]));
        }
        assert_int_equal(bad, 0); /* the count is the number of invalid nodes */
    }
    assert_true(total_bad >= expect_invalid_min);
    if (!(worst <= ZT_TOL_NODE_PX)) {
        fail_msg("node error %.3g px > %.3g", worst, ZT_TOL_NODE_PX);
    }
}

static void test_map_nodes(void **state)
{
    const zcal_camera sample = camera(536, 536, 342, 235, -0.27, 0.02);
    const zcal_camera strong = camera(600, 600, 319.5, 239.5, -0.4, 0);
    const zcal_camera sample_k = camera(536, 536, 342, 235, 0, 0);
    const zcal_camera strong_k = camera(600, 600, 319.5, 239.5, 0, 0);
    zcal_camera wide = camera(600, 600, 319.5, 239.5, -0.4, 0), out = camera(300, 300, 319.5, 239.5, 0, 0);
    zcal_camera tang = camera(520, 540, 330, 230, 0.12, -0.05);
    zcal_camera skewed = camera(500, 505, 310, 250, 0, 0);
    (void)state;
    tang.dist[2] = (zcal_real)0.002;
    tang.dist[3] = (zcal_real)-0.0015;
    tang.dist[4] = (zcal_real)0.01;
    tang.skew = (zcal_real)0.8;
    skewed.skew = (zcal_real)1.5;
    wide.valid_radius = (zcal_real)0.9; /* the fold of k1 = -0.4 is at 0.913 */
    check_nodes(&sample, &sample_k, 160, 120, 2, 0);
    check_nodes(&sample, &sample_k, 640, 480, 3, 0);
    check_nodes(&sample, &sample_k, 640, 480, 4, 0);
    check_nodes(&strong, &strong_k, 640, 480, 6, 0);
    check_nodes(&tang, &skewed, 640, 480, 5, 0);
    check_nodes(&wide, &out, 640, 480, 3, 100); /* the corners lie beyond the valid radius */
}

/* Largest distance between the map interpolated from its nodes and the
 * exact model, over the output pixels (every third row and column in quick
 * mode); *plain: the same with the model itself at the nodes. */
static double interpolation_error(const zcal_camera *cam, const zcal_camera *nc, uint32_t step,
                                  double *plain)
{
    zcal_umap m;
    uint32_t X, Y, j = 0, stride = zt_quick() ? 3u : 1u, cell = UINT32_MAX, cell_band = 0;
    double worst = 0, worst_plain = 0, q[4][2];
    zcal_map_node *top = nodes_a, *bot = nodes_a + NODES_A / 2u;
    ZT_STATUS(zcal_umap_init(&m, cam, nc, 640, 480, 640, 480, step), ZCAL_OK);
    assert_true(m.nodes_x <= NODES_A / 2u);
    ZT_STATUS(zcal_umap_row(&m, 0, top, NULL), ZCAL_OK);
    ZT_STATUS(zcal_umap_row(&m, 1, bot, NULL), ZCAL_OK);
    for (Y = 0; Y < 480; Y += stride) {
        const uint32_t band = (Y >> step) < m.nodes_y - 2 ? (Y >> step) : m.nodes_y - 2;
        const uint32_t t = Y - (band << step);
        while (j < band) {
            memcpy(top, bot, m.nodes_x * sizeof *top);
            ++j;
            ZT_STATUS(zcal_umap_row(&m, j + 1, bot, NULL), ZCAL_OK);
        }
        for (X = 0; X < 640; X += stride) {
            const uint32_t c = (X >> step) < m.nodes_x - 2 ? (X >> step) : m.nodes_x - 2;
            const double s = (double)(X - (c << step)) / (1u << step), tt = (double)t / (1u << step);
            double p[2], e[2], pl[2];
            unsigned k;
            if (c != cell || band != cell_band) { /* the model at the cell's corners */
                for (k = 0; k < 4; ++k) {
                    ref_pixel(&m, (double)((c + (k & 1u)) << step), (double)((band + (k >> 1)) << step),
                              q[k], NULL);
                }
                cell = c;
                cell_band = band;
            }
            assert_true(ref_position(&m, top, bot, t, X, p));
            ref_pixel(&m, X, Y, e, NULL);
            worst = fmax(worst, hypot(p[0] - e[0], p[1] - e[1]));
            for (k = 0; k < 2; ++k) {
                pl[k] = (1 - tt) * ((1 - s) * q[0][k] + s * q[1][k]) + tt * ((1 - s) * q[2][k] + s * q[3][k]);
            }
            worst_plain = fmax(worst_plain, hypot(pl[0] - e[0], pl[1] - e[1]));
        }
    }
    *plain = worst_plain;
    return worst;
}

static void test_map_interpolation(void **state)
{
    const zcal_camera sample = camera(536, 536, 342, 235, -0.27, 0.02);
    const zcal_camera strong = camera(600, 600, 319.5, 239.5, -0.4, 0);
    const zcal_camera sample_k = camera(536, 536, 342, 235, 0, 0);
    const zcal_camera strong_k = camera(600, 600, 319.5, 239.5, 0, 0);
    double e1, e2, p1, p2;
    (void)state;
    e1 = interpolation_error(&sample, &sample_k, 4, &p1);
    e2 = interpolation_error(&strong, &strong_k, 4, &p2);
    print_message("  map at step 16, 640x480, output K = source K: largest error %.4f px "
                  "(k1 -0.27, k2 0.02; plain node sampling %.4f), %.4f px (k1 -0.4; plain %.4f)\n",
                  e1, p1, e2, p2);
    assert_true(e1 <= ZT_GOAL_SAMPLE_PX);
    assert_true(e2 <= ZT_GOAL_STRONG_PX);
    assert_true(e1 < 0.6 * p1 && e2 < 0.6 * p2); /* the curvature correction halves it */
}

/* ---- the remap ---------------------------------------------------------------- */

/* Remap the whole output with the full-frame table, each row against the
 * reference from the same nodes; *ties counts pixels where OpenCV's rounding
 * of ties differs (zcal rounds them up). */
static void check_remap(const zcal_camera *cam, const zcal_camera *nc, uint32_t dw, uint32_t dh,
                        uint32_t step, uint8_t border, unsigned *ties)
{
    zcal_umap m;
    zcal_remap r;
    uint8_t out[SW], want[SW];
    uint32_t y;
    ZT_STATUS(zcal_umap_init(&m, cam, nc, SW, SH, dw, dh, step), ZCAL_OK);
    assert_true(dw <= SW && 2 * m.nodes_x <= NODES_A);
    ZT_STATUS(zcal_remap_init(&r, &m, nodes_a, NODES_A, border), ZCAL_OK);
    for (y = 0; y < dh; ++y) {
        const zcal_map_node *top = r.nodes, *bot = r.nodes + m.nodes_x;
        const uint32_t t = y - (r.band << step);
        uint32_t x;
        for (x = 0; x < dw; ++x) {
            double p[2];
            int tie;
            if (!ref_position(&m, top, bot, t, x, p)) {
                want[x] = border;
                continue;
            }
            want[x] = ref_sample(p, border, 1, &tie);
            if (tie && ref_sample(p, border, 0, &tie) != want[x]) {
                ++*ties;
            }
        }
        ZT_STATUS(zcal_remap_row(&r, full, 0, SH, out), ZCAL_OK);
        if (memcmp(out, want, dw) != 0) {
            for (x = 0; x < dw && out[x] == want[x]; ++x) {
            }
            fail_msg("step %u row %u pixel %u: %u, reference %u", (unsigned)step, (unsigned)y,
                     (unsigned)x, out[x], want[x]);
        }
    }
    ZT_STATUS(zcal_remap_row(&r, full, 0, SH, out), ZCAL_ERR_STATE);
}

/* The remap's test cameras on the 80 x 48 frame. */
static zcal_camera remap_camera(unsigned which, zcal_camera *nc)
{
    zcal_camera c;
    switch (which) {
    case 0: /* the sample-like lens, scaled; output zoomed out: black corners */
        c = camera(67, 67, 42.75, 23.4, -0.27, 0.02);
        *nc = camera(48, 48, 39.5, 23.5, 0, 0);
        break;
    case 1: /* strong barrel with a valid radius; output wide enough to pass it */
        c = camera(75, 75, 39.5, 23.5, -0.4, 0);
        c.valid_radius = (zcal_real)0.9;
        *nc = camera(33, 33, 39.5, 23.5, 0, 0);
        break;
    case 2: /* pincushion, tangential, k3, skew; output zoomed in and skewed */
        c = camera(71, 69, 41, 22, 0.1, -0.05);
        c.skew = (zcal_real)0.25;
        c.dist[2] = (zcal_real)0.002;
        c.dist[3] = (zcal_real)-0.001;
        c.dist[4] = (zcal_real)0.01;
        *nc = camera(83, 82, 38, 25, 0, 0);
        nc->skew = (zcal_real)0.4;
        break;
    default: /* a sheared, shifted view that leaves the image on every side */
        c = camera(67, 67, 39.5, 23.5, -0.1, 0);
        *nc = camera(58, 100, 50, 6, 0, 0);
        nc->skew = (zcal_real)21;
        break;
    }
    return c;
}

static void test_remap_matches_reference(void **state)
{
    unsigned which, ties = 0;
    uint32_t step;
    (void)state;
    for (which = 0; which < 4; ++which) {
        zcal_camera nc, c = remap_camera(which, &nc);
        for (step = ZCAL_MAP_STEP_LOG2_MIN; step <= ZCAL_MAP_STEP_LOG2_MAX; ++step) {
            check_remap(&c, &nc, SW, SH, step, (uint8_t)(which * 60u), &ties);
        }
        check_remap(&c, &nc, 77, 41, 3, 9, &ties); /* another output size */
        check_remap(&c, &nc, 1, 1, 2, 9, &ties);   /* one node, one cell */
        check_remap(&c, &nc, SW, 1, 4, 9, &ties);  /* one node row */
        check_remap(&c, &nc, 1, SH, 5, 9, &ties);  /* one node column */
    }
    print_message("  remap = reference on 4 cameras x 9 maps; %u pixels at a rounding tie "
                  "where OpenCV (ties to even) would differ\n", ties);
}

/* The same camera in and out, no distortion: every position is a pixel. */
static void test_identity(void **state)
{
    const zcal_camera c = camera(67, 67, 39.5, 23.5, 0, 0);
    zcal_umap m;
    zcal_remap r;
    uint8_t out[SW];
    uint32_t step, y;
    (void)state;
    for (step = ZCAL_MAP_STEP_LOG2_MIN; step <= ZCAL_MAP_STEP_LOG2_MAX; ++step) {
        ZT_STATUS(zcal_umap_init(&m, &c, &c, SW, SH, SW, SH, step), ZCAL_OK);
        ZT_STATUS(zcal_remap_init(&r, &m, nodes_a, NODES_A, 0), ZCAL_OK);
        for (y = 0; y < SH; ++y) {
            uint32_t first, count;
            ZT_STATUS(zcal_remap_span(&r, &first, &count), ZCAL_OK);
            assert_int_equal(first, y);
            assert_int_equal(count, y + 1 < SH ? 2 : 1);
            ZT_STATUS(zcal_remap_row(&r, full, 0, SH, out), ZCAL_OK);
            assert_memory_equal(out, src[y], SW);
        }
    }
}

/* The span of every output row against its definition (zcal_remap_span):
 * the rows iy, iy + 1 inside the image of each pixel in a cell of four
 * valid nodes whose sample touches the image (ix in -1..w-1, iy in
 * -1..h-1), with ix, iy = floor(p + 1/64) exactly (p is exact in double:
 * numerators below 2^43, the scale a power of two). The span of a row in
 * the band of the row above comes with the drawing of that row; this
 * checks it against the same rule. */
static void check_span(const zcal_camera *cam, const zcal_camera *nc, uint32_t dw, uint32_t dh,
                       uint32_t step)
{
    zcal_umap m;
    zcal_remap r;
    uint8_t out[SW];
    uint32_t y;
    ZT_STATUS(zcal_umap_init(&m, cam, nc, SW, SH, dw, dh, step), ZCAL_OK);
    assert_true(dw <= SW && 2 * m.nodes_x <= NODES_A);
    ZT_STATUS(zcal_remap_init(&r, &m, nodes_a, NODES_A, 0), ZCAL_OK);
    for (y = 0; y < dh; ++y) {
        const zcal_map_node *top = r.nodes, *bot = r.nodes + m.nodes_x;
        const uint32_t t = y - (r.band << step);
        long lo = SH, hi = -1;
        uint32_t x, first, count;
        for (x = 0; x < dw; ++x) {
            double p[2];
            long ix, iy;
            if (!ref_position(&m, top, bot, t, x, p)) {
                continue;
            }
            ix = (long)floor(p[0] + 1.0 / 64.0);
            iy = (long)floor(p[1] + 1.0 / 64.0);
            if (ix < -1 || ix > (long)SW - 1 || iy < -1 || iy > (long)SH - 1) {
                continue;
            }
            lo = (iy < 0 ? 0 : iy) < lo ? (iy < 0 ? 0 : iy) : lo;
            hi = (iy + 1 > (long)SH - 1 ? (long)SH - 1 : iy + 1) > hi
                     ? (iy + 1 > (long)SH - 1 ? (long)SH - 1 : iy + 1)
                     : hi;
        }
        ZT_STATUS(zcal_remap_span(&r, &first, &count), ZCAL_OK);
        if (hi < lo) {
            assert_int_equal(count, 0);
        } else if (first != (uint32_t)lo || count != (uint32_t)(hi - lo + 1)) {
            fail_msg("step %u row %u: span %u+%u, reference %ld..%ld", (unsigned)step,
                     (unsigned)y, (unsigned)first, (unsigned)count, lo, hi);
        }
        ZT_STATUS(zcal_remap_row(&r, full, 0, SH, out), ZCAL_OK);
    }
}

static void test_span_exact(void **state)
{
    unsigned which;
    uint32_t step;
    (void)state;
    for (which = 0; which < 4; ++which) {
        zcal_camera nc, c = remap_camera(which, &nc);
        for (step = ZCAL_MAP_STEP_LOG2_MIN; step <= ZCAL_MAP_STEP_LOG2_MAX; ++step) {
            check_span(&c, &nc, SW, SH, step);
        }
        check_span(&c, &nc, 77, 41, 3);
        check_span(&c, &nc, 1, 1, 2);
        check_span(&c, &nc, SW, 1, 4);
        check_span(&c, &nc, 1, SH, 5);
    }
}

/* Streaming: source rows arrive in order into a ring of exactly
 * zcal_umap_strip_rows() rows; each output row equals the full-frame one,
 * and some output row needs the whole ring (the size is the least). */
static void check_stream(const zcal_camera *c, const zcal_camera *nc, uint32_t step)
{
    zcal_umap m;
    zcal_remap rs, rf;
    const uint8_t *table[RING_MAX];
    uint8_t a[SW], b[SW];
    uint32_t R, y, next = 0, need = 0, i;
    ZT_STATUS(zcal_umap_init(&m, c, nc, SW, SH, SW, SH, step), ZCAL_OK);
    ZT_STATUS(zcal_umap_strip_rows(&m, nodes_a, &R), ZCAL_OK);
    if (!(R <= RING_MAX)) { /* 0: every cell has an invalid node */
        fail_msg("strip of %u rows (step %u)", (unsigned)R, (unsigned)step);
    }
    ZT_STATUS(zcal_remap_init(&rs, &m, nodes_a, NODES_A, 5), ZCAL_OK);
    ZT_STATUS(zcal_remap_init(&rf, &m, nodes_b, NODES_B, 5), ZCAL_OK);
    for (y = 0; y < SH; ++y) {
        uint32_t first, count;
        ZT_STATUS(zcal_remap_span(&rs, &first, &count), ZCAL_OK);
        assert_true(count <= R);
        while (count > 0 && next < first + count) { /* the sensor delivers the next row */
            memcpy(ring[next % R], src[next], SW);
            ++next;
        }
        if (count > 0) {
            assert_true(next - first <= R); /* the ring still holds row first */
            need = next - first > need ? next - first : need;
        }
        for (i = 0; i < count; ++i) {
            table[i] = ring[(first + i) % R];
        }
        ZT_STATUS(zcal_remap_row(&rs, table, first, count, a), ZCAL_OK);
        ZT_STATUS(zcal_remap_row(&rf, full, 0, SH, b), ZCAL_OK);
        assert_memory_equal(a, b, SW);
    }
    assert_int_equal(need, R);
}

static void test_streaming(void **state)
{
    unsigned which;
    (void)state;
    for (which = 0; which < 4; ++which) {
        zcal_camera nc, c = remap_camera(which, &nc);
        check_stream(&c, &nc, 2);
        check_stream(&c, &nc, 4);
        check_stream(&c, &nc, 6);
    }
}

/* A table without one of the rows the next output row reads: refused, the
 * output untouched; with the row, accepted. */
static void test_missing_row(void **state)
{
    zcal_camera nc, c = remap_camera(0, &nc);
    zcal_umap m;
    zcal_remap r;
    uint8_t out[SW], keep[SW];
    uint32_t y, first, count, tried = 0;
    (void)state;
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, SW, SH, SW, SH, 4), ZCAL_OK);
    ZT_STATUS(zcal_remap_init(&r, &m, nodes_a, NODES_A, 0), ZCAL_OK);
    for (y = 0; y < SH; ++y) {
        memset(out, 0xA5, sizeof out);
        memcpy(keep, out, sizeof out);
        ZT_STATUS(zcal_remap_span(&r, &first, &count), ZCAL_OK);
        if (count > 0) { /* without its first row, without its last, past the image */
            ZT_STATUS(zcal_remap_row(&r, full + first + 1, first + 1, count - 1, out), ZCAL_ERR_ARG);
            ZT_STATUS(zcal_remap_row(&r, full + first, first, count - 1, out), ZCAL_ERR_ARG);
            ZT_STATUS(zcal_remap_row(&r, full, 0, first + count - 1, out), ZCAL_ERR_ARG);
            ZT_STATUS(zcal_remap_row(&r, full + first, first, SH - first + 1, out), ZCAL_ERR_ARG);
            assert_memory_equal(out, keep, SW);
            assert_int_equal(r.y, y);
            ++tried;
        }
        ZT_STATUS(zcal_remap_row(&r, full + first, first, count, out), ZCAL_OK);
    }
    assert_true(tried > SH / 2);
}

/* Cells with a node beyond the valid radius are border; so are pixels whose
 * sample misses the image. */
static void test_invalid_is_border(void **state)
{
    zcal_camera nc, c = remap_camera(1, &nc);
    zcal_umap m;
    zcal_remap r;
    uint8_t out[SW];
    uint32_t y, x, invalid = 0, bordered = 0, j, bad;
    (void)state;
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, SW, SH, SW, SH, 3), ZCAL_OK);
    for (j = 0; j < m.nodes_y; ++j) {
        ZT_STATUS(zcal_umap_row(&m, j, nodes_b, &bad), ZCAL_OK);
        invalid += bad;
    }
    assert_true(invalid > 0);
    ZT_STATUS(zcal_remap_init(&r, &m, nodes_a, NODES_A, 201), ZCAL_OK);
    for (y = 0; y < SH; ++y) {
        const zcal_map_node *top = r.nodes, *bot = r.nodes + m.nodes_x;
        const uint32_t t = y - (r.band << 3);
        int cell_ok[SW];
        for (x = 0; x < SW; ++x) { /* before the call: it moves to the next band */
            double p[2];
            cell_ok[x] = ref_position(&m, top, bot, t, x, p);
        }
        ZT_STATUS(zcal_remap_row(&r, full, 0, SH, out), ZCAL_OK);
        for (x = 0; x < SW; ++x) {
            if (!cell_ok[x]) {
                assert_int_equal(out[x], 201);
                ++bordered;
            }
        }
    }
    assert_true(bordered > 0);
}

/* A map of a source camera at a huge distance from the output: every node
 * clamped, every pixel border, nothing read, and no overflow anywhere. */
static void test_far_outside(void **state)
{
    zcal_camera c = camera(67, 67, 1e6, -1e6, 0, 0), nc = camera(67, 67, 39.5, 23.5, 0, 0);
    zcal_umap m;
    zcal_remap r;
    uint8_t out[SW];
    uint32_t y, x, first, count, R;
    (void)state;
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, SW, SH, SW, SH, 6), ZCAL_OK);
    ZT_STATUS(zcal_umap_row(&m, 0, nodes_b, NULL), ZCAL_OK);
    assert_int_equal(nodes_b[0].u, (int32_t)(((2u * ZCAL_MAP_MAX_SIZE) << ZCAL_MAP_FRAC_BITS) - 1u));
    assert_int_equal(nodes_b[0].v, -nodes_b[0].u);
    ZT_STATUS(zcal_umap_strip_rows(&m, nodes_b, &R), ZCAL_OK);
    assert_int_equal(R, 0);
    ZT_STATUS(zcal_remap_init(&r, &m, nodes_a, NODES_A, 3), ZCAL_OK);
    for (y = 0; y < SH; ++y) {
        ZT_STATUS(zcal_remap_span(&r, &first, &count), ZCAL_OK);
        assert_int_equal(count, 0);
        ZT_STATUS(zcal_remap_row(&r, NULL, 0, 0, out), ZCAL_OK);
        for (x = 0; x < SW; ++x) {
            assert_int_equal(out[x], 3);
        }
    }
}

/* ---- statuses ------------------------------------------------------------------ */

static void test_umap_statuses(void **state)
{
    zcal_camera c = camera(67, 67, 39.5, 23.5, -0.2, 0), nc = camera(58, 58, 39.5, 23.5, 0, 0);
    zcal_camera bad;
    zcal_umap m, keep;
    uint32_t n = 12345, R = 777;
    (void)state;
    memset(&m, 0x5A, sizeof m);
    keep = m;
    ZT_STATUS(zcal_umap_init(NULL, &c, &nc, SW, SH, SW, SH, 4), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_umap_init(&m, NULL, &nc, SW, SH, SW, SH, 4), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_umap_init(&m, &c, NULL, SW, SH, SW, SH, 4), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, 1, SH, SW, SH, 4), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, SW, 1, SW, SH, 4), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, ZCAL_MAP_MAX_SIZE + 1, SH, SW, SH, 4), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, SW, SH, 0, SH, 4), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, SW, SH, SW, 0, 4), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, SW, SH, SW, ZCAL_MAP_MAX_SIZE + 1, 4), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, SW, SH, SW, SH, ZCAL_MAP_STEP_LOG2_MIN - 1), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, SW, SH, SW, SH, ZCAL_MAP_STEP_LOG2_MAX + 1), ZCAL_ERR_ARG);
    bad = c;
    bad.fx = 0;
    ZT_STATUS(zcal_umap_init(&m, &bad, &nc, SW, SH, SW, SH, 4), ZCAL_ERR_ARG);
    bad = c;
    bad.valid_radius = -1;
    ZT_STATUS(zcal_umap_init(&m, &bad, &nc, SW, SH, SW, SH, 4), ZCAL_ERR_ARG);
    bad = c;
    bad.dist[1] = (zcal_real)NAN;
    ZT_STATUS(zcal_umap_init(&m, &bad, &nc, SW, SH, SW, SH, 4), ZCAL_ERR_NONFINITE);
    bad = nc;
    bad.dist[3] = (zcal_real)1e-3;
    ZT_STATUS(zcal_umap_init(&m, &c, &bad, SW, SH, SW, SH, 4), ZCAL_ERR_ARG);
    bad = nc;
    bad.fy = 0;
    ZT_STATUS(zcal_umap_init(&m, &c, &bad, SW, SH, SW, SH, 4), ZCAL_ERR_ARG);
    bad = nc;
    bad.cx = (zcal_real)INFINITY;
    ZT_STATUS(zcal_umap_init(&m, &c, &bad, SW, SH, SW, SH, 4), ZCAL_ERR_NONFINITE);
    assert_memory_equal(&m, &keep, sizeof m);
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, SW, SH, SW, SH, 4), ZCAL_OK);
    assert_int_equal(m.nodes_x, ZCAL_MAP_NODES(SW, 4));
    assert_int_equal(m.nodes_x, 6); /* 0, 16, ..., 80: the first at or beyond 79 */
    assert_int_equal(m.nodes_y, 4); /* 0, ..., 48: the first at or beyond 47 */

    /* rows and strips */
    memset(nodes_b, 0x77, sizeof nodes_b);
    ZT_STATUS(zcal_umap_row(NULL, 0, nodes_b, &n), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_umap_row(&m, 0, NULL, &n), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_umap_row(&m, m.nodes_y, nodes_b, &n), ZCAL_ERR_ARG);
    ZT_STATUS(zcal_umap_strip_rows(NULL, nodes_b, &R), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_umap_strip_rows(&m, NULL, &R), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_umap_strip_rows(&m, nodes_b, NULL), ZCAL_ERR_NULL);
    keep = m;
    m.nodes_x += 1; /* corrupt: no longer what init wrote */
    ZT_STATUS(zcal_umap_row(&m, 0, nodes_b, &n), ZCAL_ERR_CORRUPT);
    ZT_STATUS(zcal_umap_strip_rows(&m, nodes_b, &R), ZCAL_ERR_CORRUPT);
    m = keep;
    m.dst_height = 2 * SH;
    ZT_STATUS(zcal_umap_row(&m, 0, nodes_b, &n), ZCAL_ERR_CORRUPT);
    m = keep;
    m.step_log2 = 9;
    ZT_STATUS(zcal_umap_row(&m, 0, nodes_b, &n), ZCAL_ERR_CORRUPT);
    m = keep;
    m.cam.fx = (zcal_real)NAN;
    ZT_STATUS(zcal_umap_row(&m, 0, nodes_b, &n), ZCAL_ERR_CORRUPT);
    m = keep;
    m.new_cam.dist[0] = (zcal_real)0.1;
    ZT_STATUS(zcal_umap_strip_rows(&m, nodes_b, &R), ZCAL_ERR_CORRUPT);
    assert_int_equal(n, 12345);
    assert_int_equal(R, 777);
    assert_int_equal(nodes_b[0].u, (int32_t)0x77777777);
    m = keep;
    ZT_STATUS(zcal_umap_row(&m, m.nodes_y - 1, nodes_b, &n), ZCAL_OK);
    assert_int_equal(n, 0);
    ZT_STATUS(zcal_umap_row(&m, 0, nodes_b, NULL), ZCAL_OK);
    ZT_STATUS(zcal_umap_strip_rows(&m, nodes_b, &R), ZCAL_OK);
    assert_true(R >= 2 && R <= SH);
}

static void test_remap_statuses(void **state)
{
    zcal_camera c = camera(67, 67, 39.5, 23.5, -0.2, 0), nc = camera(58, 58, 39.5, 23.5, 0, 0);
    zcal_umap m, keep;
    zcal_remap r, rkeep;
    const uint8_t *table[SH];
    uint8_t out[SW], okeep[SW];
    uint32_t first = 99, count = 99, y;
    (void)state;
    ZT_STATUS(zcal_umap_init(&m, &c, &nc, SW, SH, SW, SH, 4), ZCAL_OK);
    memset(&r, 0x3C, sizeof r);
    rkeep = r;
    ZT_STATUS(zcal_remap_init(NULL, &m, nodes_a, 2 * m.nodes_x, 0), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_remap_init(&r, NULL, nodes_a, 2 * m.nodes_x, 0), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_remap_init(&r, &m, NULL, 2 * m.nodes_x, 0), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_remap_init(&r, &m, nodes_a, 2 * m.nodes_x - 1, 0), ZCAL_ERR_WORKSPACE_TOO_SMALL);
    keep = m;
    m.nodes_y = 1;
    ZT_STATUS(zcal_remap_init(&r, &m, nodes_a, NODES_A, 0), ZCAL_ERR_CORRUPT);
    m = keep;
    assert_memory_equal(&r, &rkeep, sizeof r);
    ZT_STATUS(zcal_remap_init(&r, &m, nodes_a, 2 * m.nodes_x, 0), ZCAL_OK);

    ZT_STATUS(zcal_remap_span(NULL, &first, &count), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_remap_span(&r, NULL, &count), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_remap_span(&r, &first, NULL), ZCAL_ERR_NULL);
    assert_int_equal(first, 99);
    ZT_STATUS(zcal_remap_span(&r, &first, &count), ZCAL_OK);
    assert_true(count > 0);

    memset(out, 0xEE, sizeof out);
    memcpy(okeep, out, sizeof out);
    memcpy(table, full, sizeof table);
    ZT_STATUS(zcal_remap_row(NULL, full, 0, SH, out), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_remap_row(&r, full, 0, SH, NULL), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_remap_row(&r, NULL, 0, SH, out), ZCAL_ERR_NULL);
    table[first + count - 1] = NULL; /* a row the output row reads */
    ZT_STATUS(zcal_remap_row(&r, table, 0, SH, out), ZCAL_ERR_NULL);
    table[first + count - 1] = full[first + count - 1];
    ZT_STATUS(zcal_remap_row(&r, table, 1, SH, out), ZCAL_ERR_ARG); /* past the image */
    rkeep = r;
    r.band = 3; /* corrupt state */
    ZT_STATUS(zcal_remap_row(&r, full, 0, SH, out), ZCAL_ERR_CORRUPT);
    r = rkeep;
    r.count = SH + 1;
    ZT_STATUS(zcal_remap_row(&r, full, 0, SH, out), ZCAL_ERR_CORRUPT);
    r = rkeep;
    m.src_width = 0; /* the map changed under the state */
    ZT_STATUS(zcal_remap_row(&r, full, 0, SH, out), ZCAL_ERR_CORRUPT);
    m = keep;
    r.map = NULL;
    ZT_STATUS(zcal_remap_row(&r, full, 0, SH, out), ZCAL_ERR_STATE);
    ZT_STATUS(zcal_remap_span(&r, &first, &count), ZCAL_ERR_STATE);
    r = rkeep;
    assert_memory_equal(out, okeep, SW);
    for (y = 0; y < SH; ++y) {
        if (y == 15) { /* band 0 ends here: the whole map is checked before the next band */
            m.cam.fx = (zcal_real)NAN;
            ZT_STATUS(zcal_remap_row(&r, full, 0, SH, okeep), ZCAL_ERR_CORRUPT);
            assert_int_equal(okeep[0], 0xEE);
            assert_int_equal(r.y, 15);
            m = keep;
        }
        ZT_STATUS(zcal_remap_row(&r, full, 0, SH, out), ZCAL_OK);
    }
    ZT_STATUS(zcal_remap_row(&r, full, 0, SH, out), ZCAL_ERR_STATE);
    ZT_STATUS(zcal_remap_span(&r, &first, &count), ZCAL_ERR_STATE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_map_nodes),
        cmocka_unit_test(test_map_interpolation),
        cmocka_unit_test(test_remap_matches_reference),
        cmocka_unit_test(test_identity),
        cmocka_unit_test(test_span_exact),
        cmocka_unit_test(test_streaming),
        cmocka_unit_test(test_missing_row),
        cmocka_unit_test(test_invalid_is_border),
        cmocka_unit_test(test_far_outside),
        cmocka_unit_test(test_umap_statuses),
        cmocka_unit_test(test_remap_statuses),
    };
    make_source();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
