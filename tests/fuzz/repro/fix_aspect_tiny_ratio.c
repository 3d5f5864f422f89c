/* Reproducer for tests/fuzz/FINDINGS.md (fuzz_workspace, float): with
 * ZCAL_FLAG_FIX_ASPECT and a guess whose fx / fy is tiny but positive (here
 * fx = FLT_MIN), the options are accepted and the closed form's fallback
 * (src/zhang.c, fallback) divides by aspect * aspect, which is 0 in float.
 * The division is a UBSan report under -fsanitize=float-divide-by-zero:
 *   clang-14 -std=c99 -DZCAL_REAL_FLOAT -fsanitize=float-divide-by-zero -fno-sanitize-recover=all \
 *       -Iinclude -Isrc -Itests/support tests/fuzz/repro/fix_aspect_tiny_ratio.c tests/support/synth.c src/[a-z]*.c -lm && ./a.out */
#include <float.h>
#include <stdio.h>

#include "synth.h"
#include "zcal.h"

static unsigned char ws[ZCAL_WORKSPACE_BYTES(4, 20)];

int main(void)
{
    zt_rng rng;
    zt_camera cam;
    zcal_calib s;
    zcal_calib_config cfg = {4, 20, 0, 0, NULL};
    zcal_options opt;
    zcal_result res;
    uint32_t v;
    zt_seed(&rng, 5);
    zt_random_camera(&rng, 0, &cam);
    cfg.image_width = cam.width;
    cfg.image_height = cam.height;
    if (zcal_calib_init(&s, &cfg, ws, sizeof ws) != ZCAL_OK) return 2;
    for (v = 0; v < 4u; ++v) {
        zt_pose pose;
        zcal_point2 board[20], image[20];
        if (!zt_random_pose(&rng, &cam, 5, 4, 10.0, 2.0, &pose) ||
            !zt_make_view(&cam, &pose, 5, 4, 10.0, 0.0, &rng, board, image) ||
            zcal_calib_add_view(&s, board, image, 20, NULL) != ZCAL_OK) {
            return 2;
        }
    }
    zcal_options_default(&opt);
    opt.flags = ZCAL_FLAG_FIX_ASPECT;
    opt.guess.fx = (zcal_real)FLT_MIN; /* fx / fy = 2e-41: positive, its square 0 in float */
    opt.guess.fy = (zcal_real)500;
    printf("solve: %s\n", zcal_status_str(zcal_calib_solve(&s, &opt, &res)));
    return 0;
}
