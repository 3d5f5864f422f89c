/* golden.c - the calibration of the golden vectors (golden.h). */
#include "golden.h"

#include <string.h>

void zt_golden_calib(zcal_blob_calib *c)
{
    static const zcal_real cam[10] = {812.5, 811.25, 319.75, 241.125, 0.5, -0.28125,
                                      0.0859375, 0.0009765625, -0.00048828125, 0.015625};
    static const zcal_real sd[10] = {0.75, 0.625, 0.5, 0.4375, 0.03125, 0.001953125,
                                     0.00390625, 0.0001220703125, 6.103515625e-05, 0.0078125};
    int k;
    memset(c, 0, sizeof *c);
    c->camera.fx = cam[0]; c->camera.fy = cam[1]; c->camera.cx = cam[2];
    c->camera.cy = cam[3]; c->camera.skew = cam[4];
    c->std.fx = sd[0]; c->std.fy = sd[1]; c->std.cx = sd[2]; c->std.cy = sd[3]; c->std.skew = sd[4];
    for (k = 0; k < 5; k++) {
        c->camera.dist[k] = cam[5 + k];
        c->std.dist[k] = sd[5 + k];
    }
    c->rms = 0.1875;
    c->sigma = 0.203125;
    c->image_width = 640u;
    c->image_height = 480u;
    c->dist = ZCAL_DIST_K1K2P1P2K3;
    c->flags = ZCAL_FLAG_SKEW;
    c->init = ZCAL_INIT_ZHANG;
    c->stop = ZCAL_STOP_FTOL;
    c->iterations = 17u;
    c->points_used = 1080u;
    c->outliers = 3u;
    c->views_used = 20u;
    c->views_rejected = 1u;
    c->tag[0] = 0xDEADBEEFu;
    c->tag[1] = 20240607u;
    c->tag[2] = 7u;
    c->tag[3] = 0x01020304u;
    c->camera.valid_radius = 0.75;
    c->result_flags = ZCAL_RESULT_CORNERS_BEYOND_VALID;
}
