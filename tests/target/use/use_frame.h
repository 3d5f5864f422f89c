/*
 * The frame and the camera of the "use the calibration" run on the targets
 * (use_target.c) and of its host reference (use_ref.c): the sample camera is
 * the host double calibration of OpenCV's left*.jpg corners (e2e_ref.h), the
 * source frame a synthetic 8-bit pattern computed from integers (the same on
 * every machine), with sharp edges and a fine texture so that every
 * fractional position matters.
 */
#ifndef USE_FRAME_H
#define USE_FRAME_H

#include <stdint.h>
#include <string.h>

#include "e2e_ref.h"
#include "zcal_pose.h"
#include "zcal_undistort.h"

#ifndef USE_WIDTH
#define USE_WIDTH 640u
#endif
#ifndef USE_HEIGHT
#define USE_HEIGHT 480u
#endif
/** Grid step of the map: 2^USE_STEP_LOG2 = 16 pixels. */
#define USE_STEP_LOG2 4u
#define USE_NODES_X ZCAL_MAP_NODES(USE_WIDTH, USE_STEP_LOG2)

/** Source pixel (x, y) of the synthetic frame. */
static uint8_t use_pixel(uint32_t x, uint32_t y)
{
    const uint32_t check = ((x >> 4) ^ (y >> 4)) & 1u;
    return (uint8_t)((check ? 192u : 48u) + ((x + 2u * y) & 31u));
}

/** Source row y into dst (USE_WIDTH bytes), as a sensor would deliver it. */
static void use_source_row(uint32_t y, uint8_t *dst)
{
    uint32_t x;
    for (x = 0; x < USE_WIDTH; ++x) {
        dst[x] = use_pixel(x, y);
    }
}

/** The sample camera (host double calibration), its valid radius computed
 *  here as the solver would have set it. */
static zcal_status use_camera(zcal_camera *c)
{
    static const double dist[5] = E2E_REF_DIST;
    zcal_real vr = 0;
    zcal_status st;
    unsigned i;
    memset(c, 0, sizeof *c);
    c->fx = (zcal_real)E2E_REF_FX;
    c->fy = (zcal_real)E2E_REF_FY;
    c->cx = (zcal_real)E2E_REF_CX;
    c->cy = (zcal_real)E2E_REF_CY;
    c->skew = (zcal_real)E2E_REF_SKEW;
    for (i = 0; i < 5; ++i) {
        c->dist[i] = (zcal_real)dist[i];
    }
    st = zcal_camera_valid_radius(c, &vr, NULL);
    c->valid_radius = vr;
    return st;
}

#endif
