/* ztest.c - see ztest.h. */
#include "ztest.h"

#include <stdlib.h>

int zt_quick(void)
{
    const char *q = getenv("ZCAL_TEST_QUICK");
    return q != NULL && q[0] != '\0' && !(q[0] == '0' && q[1] == '\0');
}

unsigned zt_add_views(zcal_calib *s, const zt_camera *cam, unsigned nviews, unsigned cols,
                      unsigned rows, double sigma, zt_rng *r, zt_pose *poses)
{
    zcal_point2 board[ZCAL_TEST_POINTS], image[ZCAL_TEST_POINTS];
    unsigned v, added = 0;
    if (cols * rows > ZCAL_TEST_POINTS) {
        return 0;
    }
    for (v = 0; v < nviews; ++v) {
        zt_pose p;
        if (!zt_random_pose(r, cam, cols, rows, 1.0, 2.0, &p)) {
            return added;
        }
        if (!zt_make_view(cam, &p, cols, rows, 1.0, sigma, r, board, image)) {
            return added;
        }
        if (zcal_calib_add_view(s, board, image, cols * rows, NULL) != ZCAL_OK) {
            return added;
        }
        if (poses != NULL) {
            poses[added] = p;
        }
        ++added;
    }
    return added;
}

double zt_camera_error(const zcal_camera *est, const zt_camera *t, double err[10])
{
    const double hx = fmax(t->cx + 0.5, t->width - 0.5 - t->cx) / t->fx;
    const double hy = fmax(t->cy + 0.5, t->height - 0.5 - t->cy) / t->fy;
    const double rc = sqrt(hx * hx + hy * hy);
    const double w[5] = {rc * rc, rc * rc * rc * rc, rc, rc, rc * rc * rc * rc * rc * rc};
    double worst = 0.0;
    unsigned k;
    err[0] = zt_rel(est->fx, t->fx);
    err[1] = zt_rel(est->fy, t->fy);
    err[2] = zt_rel(est->cx, t->cx);
    err[3] = zt_rel(est->cy, t->cy);
    err[4] = fabs((double)est->skew - t->skew) / t->fx;
    for (k = 0; k < 5; ++k) {
        err[5 + k] = fabs((double)est->dist[k] - t->dist[k]) * w[k];
    }
    for (k = 0; k < 10; ++k) {
        if (isnan(err[k])) {
            return NAN; /* a NaN estimate never passes a tolerance */
        }
        if (err[k] > worst) {
            worst = err[k];
        }
    }
    return worst;
}
