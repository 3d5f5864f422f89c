/* scene4.c - see scene4.h. */
#include "scene4.h"

#include <string.h>

#include "synth.h"

static const zt_camera zs_truth = {600.0, 590.0, 322.0, 238.0, 0.0, {-0.12, 0, 0, 0, 0}, ZS_W, ZS_H};
static const double zs_rvec[ZS_NV][3] = {
    {0.35, -0.20, 0.05}, {-0.30, 0.32, -0.10}, {0.12, 0.40, 0.30}, {-0.38, -0.28, -0.02}};

static void zs_pose_d(unsigned v, zt_pose *p)
{
    const double c0 = 0.5 * ZS_PITCH * (ZS_COLS - 1u), c1 = 0.5 * ZS_PITCH * (ZS_ROWS - 1u);
    double R[9];
    unsigned i;
    zt_rodrigues(zs_rvec[v], R);
    for (i = 0; i < 3; i++) {
        p->rvec[i] = zs_rvec[v][i];
        p->tvec[i] = -(R[3 * i] * c0 + R[3 * i + 1] * c1);
    }
    p->tvec[2] += 300.0 + 30.0 * v;
}

void zs_camera(zcal_camera *c)
{
    memset(c, 0, sizeof *c);
    zt_to_zcal(&zs_truth, c);
}

void zs_pose(unsigned v, zcal_pose *p)
{
    zt_pose d;
    unsigned i;
    zs_pose_d(v, &d);
    for (i = 0; i < 3; i++) {
        p->rvec[i] = (zcal_real)d.rvec[i];
        p->tvec[i] = (zcal_real)d.tvec[i];
    }
}

void zs_view(unsigned v, zcal_point2 *board, zcal_point2 *image)
{
    zt_pose p;
    zs_pose_d(v, &p);
    (void)zt_make_view(&zs_truth, &p, ZS_COLS, ZS_ROWS, ZS_PITCH, 0.0, NULL, board, image);
}

void zs_homography(unsigned v, zcal_real H[9])
{
    double Hd[9];
    zt_pose p;
    unsigned i;
    zs_pose_d(v, &p);
    zt_homography(&zs_truth, &p, Hd);
    for (i = 0; i < 9; i++) {
        H[i] = (zcal_real)(Hd[i] / Hd[8]);
    }
}
