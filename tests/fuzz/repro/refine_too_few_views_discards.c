/* Reproducer for tests/fuzz/FINDINGS.md (fuzz_sequence): zcal_calib_refine
 * given options that need more views than the session holds returns
 * ZCAL_ERR_TOO_FEW_VIEWS, a refusal known at entry, but discards the
 * estimate: zcal_calib_view() then gives ZCAL_ERR_STATE. A refusal at entry
 * must change nothing (as initialize and solve do for the same case).
 *   make lib && cc -std=c99 -Iinclude -Itests/support tests/fuzz/repro/refine_too_few_views_discards.c \
 *       tests/support/synth.c build/libzcal.a -lm && ./a.out
 * Data: one synthetic view (tests/support/synth.c); initialize with
 * ZCAL_FLAG_USE_GUESS (one view is enough), then refine without it (two needed). */
#include <stdio.h>
#include <string.h>

#include "synth.h"
#include "zcal.h"

static unsigned char ws[ZCAL_WORKSPACE_BYTES(4, 20)];

int main(void)
{
    zt_rng rng;
    zt_camera cam;
    zt_pose pose;
    zcal_point2 board[20], image[20];
    zcal_calib s, before;
    zcal_calib_config cfg = {4, 20, 0, 0, NULL};
    zcal_options opt;
    zcal_result res;
    zcal_view_result v;
    zcal_status st;
    zt_seed(&rng, 7);
    zt_random_camera(&rng, 0, &cam);
    cfg.image_width = cam.width;
    cfg.image_height = cam.height;
    if (!zt_random_pose(&rng, &cam, 5, 4, 10.0, 2.0, &pose) ||
        !zt_make_view(&cam, &pose, 5, 4, 10.0, 0.0, &rng, board, image)) {
        return 2;
    }
    if (zcal_calib_init(&s, &cfg, ws, sizeof ws) != ZCAL_OK ||
        zcal_calib_add_view(&s, board, image, 20, NULL) != ZCAL_OK) {
        return 2;
    }
    zcal_options_default(&opt);
    opt.flags = ZCAL_FLAG_USE_GUESS;
    zt_to_zcal(&cam, &opt.guess);
    st = zcal_calib_initialize(&s, &opt, &res);
    printf("initialize(USE_GUESS), 1 view: %s\n", zcal_status_str(st));
    printf("view(0): %s\n", zcal_status_str(zcal_calib_view(&s, 0, &v)));
    memcpy(&before, &s, sizeof s);
    opt.flags = 0; /* the closed-form model: needs 2 views */
    st = zcal_calib_refine(&s, &opt, &res);
    printf("refine(no flags): %s\n", zcal_status_str(st));
    printf("session struct unchanged: %s\n", memcmp(&before, &s, sizeof s) == 0 ? "yes" : "NO");
    st = zcal_calib_view(&s, 0, &v);
    printf("view(0) after the refused refine: %s (expected ZCAL_OK: the estimate kept)\n", zcal_status_str(st));
    return st == ZCAL_OK ? 0 : 1;
}
