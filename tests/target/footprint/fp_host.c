/*
 * The calibration of the end-to-end data (e2e_calib.h) on the host in
 * double, linked against a library of another configuration (make
 * target-footprint-m4f links the smallest one, build/minimal/libzcal.a),
 * against the default build's result (e2e_ref.h): what the configuration
 * costs in accuracy with float rounding out of the way. Prints one line
 * "fp-host ..." with the differences at the default stops (where each
 * configuration's LM stopped: information), the differences when both are
 * run to the minimum (E2E_TIGHT_OPTIONS), and the homographies' pixel RMS;
 * exits 1 unless, run to the minimum, fx, fy, cx, cy and the RMS agree
 * within 1e-9 relative (the bound the end-to-end run holds double builds to).
 */
#include <math.h>
#include <stdio.h>

#include "e2e_calib.h"
#include "e2e_ref.h"

static double rel(double a, double ref)
{
    return fabs(a - ref) / fabs(ref);
}

int main(void)
{
    zcal_calib s;
    zcal_calib_config cfg;
    zcal_options opt;
    zcal_result res;
    zcal_homography_info hi;
    double hsum = 0.0, worst = 0.0;
    unsigned long ml = 0;
    uint32_t v;
    zcal_status st;
    e2e_config(&cfg);
    st = E2E_INIT(&s, &cfg);
    for (v = 0; st == ZCAL_OK && v < E2E_VIEWS; ++v) {
        st = zcal_calib_add_view(&s, E2E_BOARD(v), &e2e_image[e2e_view_start[v]],
                                 e2e_view_start[v + 1u] - e2e_view_start[v], &hi);
        hsum += hi.rms;
        ml += hi.ml_iterations;
    }
    zcal_options_default(&opt);
    if (st == ZCAL_OK) {
        st = zcal_calib_solve(&s, &opt, &res);
    }
    if (st != ZCAL_OK) {
        printf("fp-host FAIL %s\n", zcal_status_str(st));
        return 1;
    }
    printf("fp-host default stops: rel fx %.3g fy %.3g cx %.3g cy %.3g rms %.3g, iterations %u (default %u, %s)",
           rel(res.camera.fx, E2E_REF_FX), rel(res.camera.fy, E2E_REF_FY), rel(res.camera.cx, E2E_REF_CX),
           rel(res.camera.cy, E2E_REF_CY), rel(res.rms, E2E_REF_RMS), (unsigned)res.iterations,
           (unsigned)E2E_REF_ITERATIONS, zcal_stop_str(res.stop));
    E2E_TIGHT_OPTIONS(&opt);
    st = zcal_calib_solve(&s, &opt, &res);
    if (st != ZCAL_OK) {
        printf("; FAIL to the minimum: %s\n", zcal_status_str(st));
        return 1;
    }
    worst = fmax(fmax(rel(res.camera.fx, E2E_MIN_FX), rel(res.camera.fy, E2E_MIN_FY)),
                 fmax(fmax(rel(res.camera.cx, E2E_MIN_CX), rel(res.camera.cy, E2E_MIN_CY)),
                      rel(res.rms, E2E_MIN_RMS)));
    printf("; to the minimum (%s): %s rel fx %.3g fy %.3g cx %.3g cy %.3g rms %.3g; homography rms mean %.6f px, "
           "ML iterations %lu\n",
           zcal_stop_str(res.stop), worst <= 1e-9 ? "PASS" : "FAIL", rel(res.camera.fx, E2E_MIN_FX),
           rel(res.camera.fy, E2E_MIN_FY), rel(res.camera.cx, E2E_MIN_CX), rel(res.camera.cy, E2E_MIN_CY),
           rel(res.rms, E2E_MIN_RMS), hsum / E2E_VIEWS, ml);
    return worst <= 1e-9 ? 0 : 1;
}
