/*
 * The footprint programs (calib_only.c, calib_blob.c, calib_store.c;
 * mk/target.mk): what a firmware that calibrates links of zcal, on the
 * end-to-end corner data (e2e_data.h, OpenCV's left*.jpg views) so that
 * the programs also run under QEMU. Their flash figure is the library's
 * share of the linked image (tests/target/tools/mapsize.awk over the link
 * map), so the harness below (printing, checks) does not count.
 *
 * The session and workspace are static, sized for 20 views x 54 points
 * (the size docs/FIRMWARE.md quotes), with the grid board of the corner
 * data when its views share one (board points not stored).
 */
#ifndef FOOTPRINT_H
#define FOOTPRINT_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "e2e_data.h"
#include "e2e_ref.h"
#include "rt.h"
#include "zcal.h"

#define FP_VIEWS 20u
#define FP_POINTS 54u
#if E2E_VIEWS > FP_VIEWS || E2E_MAX_POINTS > FP_POINTS
#error "the footprint programs are sized for 20 views x 54 points"
#endif

#ifdef E2E_GRID_COLS
#define FP_WS_BYTES ZCAL_WORKSPACE_BYTES_GRID(FP_VIEWS, FP_POINTS)
static const zcal_grid fp_grid = {E2E_GRID_COLS, E2E_GRID_ROWS, E2E_R(E2E_GRID_PITCH)};
#define FP_GRID (&fp_grid)
#define FP_BOARD(v) ((const zcal_point2 *)NULL)
#else
#define FP_WS_BYTES ZCAL_WORKSPACE_BYTES(FP_VIEWS, FP_POINTS)
#define FP_GRID ((const zcal_grid *)NULL)
#define FP_BOARD(v) (&e2e_board[e2e_view_start[v]])
#endif

/* The caller's memory, named so that the RAM figure can be read off the
   image (arm-none-eabi-nm -S: fp_session, fp_workspace). */
zcal_calib fp_session;
union fp_ws {
    unsigned char bytes[FP_WS_BYTES];
    double align;
} fp_workspace;

/* The calibration as firmware runs it: init, every view, default options,
   solve; between zt_mark() calls, so that the QEMU plugin counts the
   instructions of the views (marks 1 -> 2) and of the solve (2 -> 3). The
   homographies' pixel RMS (zcal_homography_info) is printed, in 1e-6 px. */
static zcal_status fp_calibrate(zcal_options *opt, zcal_result *res)
{
    zcal_calib_config cfg;
    zcal_homography_info hi;
    double hsum = 0.0, hmax = 0.0;
    unsigned long ml = 0;
    zcal_status st;
    uint32_t v;
    memset(&cfg, 0, sizeof cfg);
    cfg.max_views = FP_VIEWS;
    cfg.max_points = FP_POINTS;
    cfg.image_width = E2E_WIDTH;
    cfg.image_height = E2E_HEIGHT;
    cfg.grid = FP_GRID;
    zcal_options_default(opt);
    zt_mark(0);
    st = zcal_calib_init(&fp_session, &cfg, fp_workspace.bytes, sizeof fp_workspace.bytes);
    for (v = 0; st == ZCAL_OK && v < E2E_VIEWS; ++v) {
        st = zcal_calib_add_view(&fp_session, FP_BOARD(v), &e2e_image[e2e_view_start[v]],
                                 e2e_view_start[v + 1u] - e2e_view_start[v], &hi);
        if (st == ZCAL_OK) {
            hsum += (double)hi.rms;
            hmax = (double)hi.rms > hmax ? (double)hi.rms : hmax;
            ml += hi.ml_iterations;
        }
    }
    zt_mark(1);
    if (st == ZCAL_OK) {
        st = zcal_calib_solve(&fp_session, opt, res);
    }
    zt_mark(2);
    if (st != ZCAL_OK) {
        printf("footprint: calibration: status %d\n", (int)st);
        return st;
    }
    printf("footprint: homography rms mean %lu max %lu (1e-6 px), ML iterations %lu\n",
           (unsigned long)(hsum / E2E_VIEWS * 1e6 + 0.5), (unsigned long)(hmax * 1e6 + 0.5), ml);
    return st;
}

/* The bits of a real in hex, for a bit-for-bit comparison between builds
   (newlib-nano's printf has no %llx). */
typedef struct {
    char s[17];
} fp_hex;

static fp_hex fp_bits(zcal_real v)
{
    unsigned char b[sizeof v];
    fp_hex h;
    size_t k;
    memcpy(b, &v, sizeof v);
    for (k = 0; k < sizeof v; ++k) { /* most significant byte first (little-endian target) */
        h.s[2u * k] = "0123456789abcdef"[b[sizeof v - 1u - k] >> 4];
        h.s[2u * k + 1u] = "0123456789abcdef"[b[sizeof v - 1u - k] & 15u];
    }
    h.s[2u * sizeof v] = '\0';
    return h;
}

/* x - ref in units of 1e-9 of scale, rounded toward zero, clamped to what a
   32-bit long holds. */
static long fp_diff(double x, double ref, double scale)
{
    const double d = (x - ref) / scale * 1e9;
    return d > 2e9 ? 2000000000L : d < -2e9 ? -2000000000L : (long)d;
}

/* Prints the result (values as bits) and its difference from the host
   double reference, and checks it with the end-to-end run's float
   tolerances (tests/target/e2e): fx, fy 1e-4 relative, cx, cy 0.05 px,
   rms 1e-4 px. Returns 1 on pass. */
static int fp_report(const zcal_result *r)
{
    static const char *const name[5] = {"k1", "k2", "p1", "p2", "k3"};
    const long dfx = fp_diff((double)r->camera.fx, E2E_REF_FX, E2E_REF_FX);
    const long dfy = fp_diff((double)r->camera.fy, E2E_REF_FY, E2E_REF_FY);
    const long dcx = fp_diff((double)r->camera.cx, E2E_REF_CX, 1.0);
    const long dcy = fp_diff((double)r->camera.cy, E2E_REF_CY, 1.0);
    const long drms = fp_diff((double)r->rms, E2E_REF_RMS, 1.0);
    int ok, k;
    printf("footprint: fx %s fy %s cx %s cy %s\n", fp_bits(r->camera.fx).s,
           fp_bits(r->camera.fy).s, fp_bits(r->camera.cx).s, fp_bits(r->camera.cy).s);
    for (k = 0; k < 5; ++k) {
        printf("footprint: %s %s\n", name[k], fp_bits(r->camera.dist[k]).s);
    }
    printf("footprint: rms %s iterations %u starts %u init %d\n", fp_bits(r->rms).s,
           (unsigned)r->iterations, (unsigned)r->starts, (int)r->init);
    printf("footprint: minus host double: fx %ld fy %ld (1e-9 rel), cx %ld cy %ld rms %ld (1e-9 px)\n",
           dfx, dfy, dcx, dcy, drms);
    ok = labs(dfx) <= 100000L && labs(dfy) <= 100000L && labs(dcx) <= 50000000L &&
         labs(dcy) <= 50000000L && labs(drms) <= 100000L && r->points_used == E2E_REF_POINTS;
    printf("footprint: result against the host double reference: %s\n", ok ? "PASS" : "FAIL");
    return ok;
}

#endif
