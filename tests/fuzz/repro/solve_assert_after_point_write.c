/* Reproducer for tests/fuzz/FINDINGS.md (fuzz_workspace): a stored image
 * point changed from outside to another value inside the image (which the
 * session's checks cannot tell from a real one) makes zcal_calib_solve()
 * abort on ZCAL_ASSERT(tmp.rms == best_rms) (src/calib.c): the first start
 * uses the homography stored at add_view, the refinement overwrites it, the
 * later starts and the re-run of the best one refit it from the changed point.
 *   make lib && cc -std=c99 -Iinclude -Isrc -Itests/support tests/fuzz/repro/solve_assert_after_point_write.c \
 *       tests/support/synth.c build/libzcal.a -lm && ./a.out
 * Private layout from src/session.h, only to place the write. */
#include <stdio.h>

#include "session.h"
#include "synth.h"

static unsigned char ws[ZCAL_WORKSPACE_BYTES(4, 20)];

int main(void)
{
    zt_rng rng;
    zt_camera cam;
    zcal_calib s;
    zcal_calib_config cfg = {4, 20, 0, 0, NULL};
    zcal_options opt;
    zcal_result res;
    zcal_status st;
    uint32_t v, tries;
    zt_seed(&rng, 3);
    zt_random_camera(&rng, ZT_RADIAL, &cam);
    cfg.image_width = cam.width;
    cfg.image_height = cam.height;
    for (tries = 0; tries < 200u; ++tries) {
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
        /* the write from outside: one image point moved 40 px, still inside the image */
        zcal_view_image(&s, 0)[7].x += (zcal_real)(zt_uniform(&rng, 0.0, 1.0) < 0.5 ? -40 : 40);
        zcal_options_default(&opt);
        opt.dist = ZCAL_DIST_NONE;
        opt.flags = ZCAL_FLAG_USE_GUESS | ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT;
        opt.max_iterations = 7;
        zt_to_zcal(&cam, &opt.guess);
        opt.guess.fx *= (zcal_real)zt_uniform(&rng, 0.7, 1.3);
        st = zcal_calib_solve(&s, &opt, &res); /* aborts in the failing case */
        printf("try %u: solve %s, starts %u\n", tries, zcal_status_str(st), res.starts);
    }
    return 0;
}
