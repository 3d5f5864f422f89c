/*
 * A program that uses zcal the way an application does, built against each
 * way of getting it (tests/consumer/run.sh): add_subdirectory, the installed
 * CMake package, pkg-config. It calibrates a noise-free synthetic camera and
 * checks the answer in the precision it was built for, after checking that
 * the library and this program agree on that precision and on the knobs.
 *
 * Built with ZCAL_CONSUMER_FLOAT when linked with zcal_f32 (the build under
 * test must then define ZCAL_REAL_FLOAT for it), and with
 * ZCAL_CONSUMER_MAX_VIEWS=n when the build passes a user config header that
 * sets ZCAL_MAX_VIEWS to n.
 */
#include <math.h>
#include <stdio.h>
#include "zcal.h"

#define VIEWS 8
#define COLS 8
#define ROWS 6
#define N (COLS * ROWS)

#ifdef ZCAL_CONSUMER_FLOAT
#define PRECISION "float"
#define REAL_BYTES 4u
#define TOL 1e-4 /* noise-free recovery, relative (test_calib's bound) */
#else
#define PRECISION "double"
#define REAL_BYTES 8u
#define TOL 1e-9
#endif

static unsigned char workspace[ZCAL_WORKSPACE_BYTES_GRID(VIEWS, N)];

/* The library's own size of the same workspace: differs from the macro, which
   this program expanded, when the two were built for different precisions. */
static int check_build(void)
{
    const size_t lib_bytes = zcal_workspace_bytes(VIEWS, N, 1);
    if (sizeof(zcal_real) != REAL_BYTES || lib_bytes != sizeof workspace) {
        printf("FAIL: built for %s, zcal_real has %u bytes; workspace %u bytes here, %u in the library\n",
               PRECISION, (unsigned)sizeof(zcal_real), (unsigned)sizeof workspace,
               (unsigned)lib_bytes);
        return 0;
    }
#ifdef ZCAL_CONSUMER_MAX_VIEWS
    if (ZCAL_MAX_VIEWS != ZCAL_CONSUMER_MAX_VIEWS ||
        zcal_workspace_bytes(ZCAL_CONSUMER_MAX_VIEWS + 1u, N, 1) != 0 ||
        zcal_workspace_bytes(ZCAL_CONSUMER_MAX_VIEWS, N, 1) == 0) {
        printf("FAIL: the user config (ZCAL_MAX_VIEWS %u) did not reach this program and the library\n",
               (unsigned)ZCAL_CONSUMER_MAX_VIEWS);
        return 0;
    }
#endif
    return 1;
}

static int fail(const char *what, zcal_status st)
{
    printf("FAIL: %s: %s\n", what, zcal_status_str(st));
    return 1;
}

/* Relative error of an intrinsic. */
static double rel(zcal_real got, zcal_real want)
{
    return fabs((double)got - (double)want) / fabs((double)want);
}

int main(void)
{
    const zcal_camera truth = {820, 805, 331, 244, 0, {(zcal_real)-0.21, (zcal_real)0.05, 0, 0, 0}, 0};
    const zcal_grid grid = {COLS, ROWS, 30};
    const zcal_calib_config cfg = {VIEWS, N, 640, 480, &grid};
    zcal_calib session;
    zcal_options opt;
    zcal_result res;
    zcal_status st;
    double err;
    int v, i;

    if (!check_build()) {
        return 1;
    }
    st = zcal_calib_init(&session, &cfg, workspace, sizeof workspace);
    if (st != ZCAL_OK) {
        return fail("init", st);
    }
    for (v = 0; v < VIEWS; ++v) {
        const double a = 6.2831853 * v / VIEWS;
        const zcal_pose pose = {{(zcal_real)(0.4 * cos(a)), (zcal_real)(0.4 * sin(a)), (zcal_real)0.1},
                                {-105, -75, 560}};
        zcal_point2 image[N];
        for (i = 0; i < N; ++i) {
            const zcal_real X[3] = {(zcal_real)(i % COLS) * 30, (zcal_real)(i / COLS) * 30, 0};
            zcal_real uv[2];
            st = zcal_camera_project(&truth, &pose, X, uv, NULL);
            if (st != ZCAL_OK) {
                return fail("project", st);
            }
            image[i].x = uv[0];
            image[i].y = uv[1];
        }
        st = zcal_calib_add_view(&session, NULL, image, N, NULL);
        if (st != ZCAL_OK) {
            return fail("add_view", st);
        }
    }
    zcal_options_default(&opt);
    opt.dist = ZCAL_DIST_K1K2;
    st = zcal_calib_solve(&session, &opt, &res);
    if (st != ZCAL_OK) {
        return fail("solve", st);
    }
    /* The worst relative error of fx fy cx cy. */
    err = rel(res.camera.fx, truth.fx);
    if (rel(res.camera.fy, truth.fy) > err) err = rel(res.camera.fy, truth.fy);
    if (rel(res.camera.cx, truth.cx) > err) err = rel(res.camera.cx, truth.cx);
    if (rel(res.camera.cy, truth.cy) > err) err = rel(res.camera.cy, truth.cy);
    /* One short line: run.sh puts it on its line for this build. */
    printf("%s: error %.1e (bound %.0e)\n", PRECISION, err, TOL);
    return err <= TOL ? 0 : 1;
}
