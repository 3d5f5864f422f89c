/* camera_vec.c - a camera as the 10-vector of its intrinsics and back.
 *
 * The order is ZCAL_P_*: fx fy cx cy skew k1 k2 p1 p2 k3, the slots of the
 * LM's parameter vector, of the guess hash and of the stored calibration.
 * On its own so that the blob reader, which needs only this, links nothing
 * else of the camera model.
 */
#include "camera.h"

void zcal_camera_to_vec(const zcal_camera *c, zcal_real x[ZCAL_NUM_INTRINSICS])
{
    unsigned k;
    x[ZCAL_P_FX] = c->fx;
    x[ZCAL_P_FY] = c->fy;
    x[ZCAL_P_CX] = c->cx;
    x[ZCAL_P_CY] = c->cy;
    x[ZCAL_P_SKEW] = c->skew;
    for (k = 0; k < 5; ++k) {
        x[ZCAL_P_K1 + k] = c->dist[k];
    }
}

void zcal_camera_from_vec(const zcal_real x[ZCAL_NUM_INTRINSICS], zcal_camera *c)
{
    unsigned k;
    c->fx = x[ZCAL_P_FX];
    c->fy = x[ZCAL_P_FY];
    c->cx = x[ZCAL_P_CX];
    c->cy = x[ZCAL_P_CY];
    c->skew = x[ZCAL_P_SKEW];
    for (k = 0; k < 5; ++k) {
        c->dist[k] = x[ZCAL_P_K1 + k];
    }
    c->valid_radius = ZR(0);
}
