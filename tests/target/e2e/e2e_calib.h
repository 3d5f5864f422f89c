/*
 * The end-to-end calibration shared by the host reference (e2e_ref.c) and
 * the target run (e2e_target.c): one session over the corner data of
 * e2e_data.h (generated from the corner file), default options
 * (k1 k2 p1 p2 k3), zcal_calib_solve. Both sides run this same code on the
 * same decimal literals.
 *
 * With E2E_USE_GRID (and a corner file whose views share a row-major
 * grid), the session takes its board points from a zcal_grid instead of
 * storing them: half the workspace, for the 16 KiB board.
 */
#ifndef E2E_CALIB_H
#define E2E_CALIB_H

#include <stdint.h>
#include <string.h>

#include "e2e_data.h"
#include "zcal.h"

#if defined(E2E_USE_GRID) && !defined(E2E_GRID_COLS)
#error "E2E_USE_GRID: the corner file's views do not share a row-major grid"
#endif

#ifdef E2E_USE_GRID
#define E2E_WS_BYTES ZCAL_WORKSPACE_BYTES_GRID(E2E_VIEWS, E2E_MAX_POINTS)
static const zcal_grid e2e_grid = {E2E_GRID_COLS, E2E_GRID_ROWS, E2E_R(E2E_GRID_PITCH)};
#define E2E_GRID_PTR (&e2e_grid)
#define E2E_BOARD(v) ((const zcal_point2 *)NULL)
#else
#define E2E_WS_BYTES ZCAL_WORKSPACE_BYTES(E2E_VIEWS, E2E_MAX_POINTS)
#define E2E_GRID_PTR ((const zcal_grid *)NULL)
#define E2E_BOARD(v) (&e2e_board[e2e_view_start[v]])
#endif

/* The workspace (the library takes any alignment; the union lets the
   target program borrow it as aligned scratch between sessions). */
static union {
    unsigned char bytes[E2E_WS_BYTES];
    double align;
} e2e_ws;

/** The session's configuration. */
static void e2e_config(zcal_calib_config *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->max_views = E2E_VIEWS;
    cfg->max_points = E2E_MAX_POINTS;
    cfg->image_width = E2E_WIDTH;
    cfg->image_height = E2E_HEIGHT;
    cfg->grid = E2E_GRID_PTR;
}

/* The library calls themselves, as expressions (no wrapper function, so
   that a stack measurement around them sees the library's frames only). */
/* Options that run LM to the minimum (no cost or gradient stop, a step stop
 * at rounding level): two configurations compared at their default stops
 * differ by where each stopped (about 1e-8 relative on OpenCV's samples);
 * run to the minimum they must agree to rounding. A macro: not every
 * program that includes this header uses it. */
#define E2E_TIGHT_OPTIONS(opt)                  \
    do {                                        \
        zcal_options_default(opt);              \
        (opt)->ftol = 0;                        \
        (opt)->gtol = 0;                        \
        (opt)->xtol = (zcal_real)1e-15;         \
        (opt)->max_iterations = 100u;           \
    } while (0)

#define E2E_INIT(s, cfg) zcal_calib_init((s), (cfg), e2e_ws.bytes, sizeof e2e_ws.bytes)
/** Add view v; the status says whether the session kept it. */
#define E2E_ADD(s, v)                                                                        \
    zcal_calib_add_view((s), E2E_BOARD(v), &e2e_image[e2e_view_start[v]],                     \
                        e2e_view_start[(v) + 1u] - e2e_view_start[v], NULL)

#endif
