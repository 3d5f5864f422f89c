/*
 * Footprint program "calibrate only": zcal_calib_init, zcal_calib_add_view,
 * zcal_options_default, zcal_calib_solve (footprint.h). Exit 0 when the
 * result matches the host reference.
 */
#include "footprint.h"

int main(void)
{
    zcal_options opt;
    zcal_result res;
    if (fp_calibrate(&opt, &res) != ZCAL_OK) {
        return 1;
    }
    return fp_report(&res) ? 0 : 1;
}
