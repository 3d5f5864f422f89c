/* Reproducer for tests/fuzz/FINDINGS.md (fuzz_workspace): a stored image
 * point changed from outside to another value inside the image (which the
 * session's checks cannot tell from a real one) made zcal_calib_solve()
 * abort on an assert that its re-run of the best start gives the first run's
 * answer: the first start uses the homography stored at add_view, the
 * refinement overwrites it, the later starts and the re-run refit it from
 * the changed point. Now a different re-run is ZCAL_ERR_CORRUPT. Exits 1 if
 * solve gives a status other than OK, NO_CONVERGENCE, CORRUPT or a named
 * degeneracy, or if a failed solve left an estimate behind.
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
        st = zcal_calib_solve(&s, &opt, &res); /* used to abort */
        printf("try %u: solve %s\n", tries, zcal_status_str(st));
        if (st != ZCAL_OK && st != ZCAL_ERR_NO_CONVERGENCE && st != ZCAL_ERR_CORRUPT &&
            st != ZCAL_ERR_PARALLEL_VIEWS && st != ZCAL_ERR_DISTORTION_NOT_INVERTIBLE) {
            return 1;
        }
        if (st != ZCAL_OK) {
            zcal_view_result vr;
            if (zcal_calib_view(&s, 0, &vr) != ZCAL_ERR_STATE) {
                return 1; /* a failure must discard the estimate */
            }
        }
    }
    return 0;
}
