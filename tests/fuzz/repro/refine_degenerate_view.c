/* Reproducer for tests/fuzz/FINDINGS.md: zcal_calib_refine returns
 * ZCAL_ERR_DEGENERATE_VIEW (not in its documented list). Float build:
 *   gcc -std=c99 -DZCAL_REAL_FLOAT -Iinclude tests/fuzz/repro/refine_degenerate_view.c build/libzcal_f32.a -lm
 * Data: the views the fuzzer had accepted (tests/fuzz/regress/calib/f32-refine-degenerate-view-undocumented-0d085aee). */
#include <stdio.h>
#include "zcal.h"
static const zcal_point2 board0[20] = {
    {0x0p+0, 0x0p+0}, {0x1.9648bep+3, 0x0p+0},
    {0x1.9648bep+4, 0x0p+0}, {0x1.30b68ep+5, 0x0p+0},
    {0x1.9648bep+5, 0x0p+0}, {0x1.fbdaecp+5, 0x0p+0},
    {0x1.30b68ep+6, 0x0p+0}, {0x0p+0, 0x1.9648bep+3},
    {0x1.9648bep+3, 0x1.9648bep+3}, {0x1.9648bep+4, 0x1.9648bep+3},
    {0x1.30b68ep+5, 0x1.9648bep+3}, {0x1.9648bep+5, 0x1.9648bep+3},
    {0x1.fbdaecp+5, 0x1.9648bep+3}, {0x1.30b68ep+6, 0x1.9648bep+3},
    {0x0p+0, 0x1.9648bep+4}, {0x1.9648bep+3, 0x1.9648bep+4},
    {0x1.9648bep+4, 0x1.9648bep+4}, {0x1.30b68ep+5, 0x1.9648bep+4},
    {0x1.9648bep+5, 0x1.9648bep+4}, {0x1.fbdaecp+5, 0x1.9648bep+4},
};
static const zcal_point2 image0[20] = {
    {0x1.742402p+7, 0x1.dfp+7}, {0x1.a032dcp+7, 0x1.eaa752p+7},
    {0x1.c69beap+7, 0x1.f6bcep+7}, {0x1.eb779ap+7, 0x1.021f14p+8},
    {0x1.07b3ecp+8, 0x1.06b3cap+8}, {0x1.16cc32p+8, 0x1.0bc826p+8},
    {0x1.26714ep+8, 0x1.10133ep+8}, {0x1.709aeep+7, 0x1.fd63e2p+7},
    {0x1.9fe0e6p+7, 0x1.0514f4p+8}, {0x1.c7d148p+7, 0x1.0b33c6p+8},
    {0x1.ed63dp+7, 0x1.0f20a2p+8}, {0x1.0958cep+8, 0x1.14447cp+8},
    {0x1.19257p+8, 0x1.18ad44p+8}, {0x1.298b1ep+8, 0x1.1d62a8p+8},
    {0x1.6eeddep+7, 0x1.0fd2dcp+8}, {0x1.9e2f9cp+7, 0x1.14dec8p+8},
    {0x1.c9d1bcp+7, 0x1.19ca86p+8}, {0x1.f0eb1p+7, 0x1.1ed29ap+8},
    {0x1.0a8a26p+8, 0x1.23477ep+8}, {0x1.1bec9cp+8, 0x1.279c06p+8},
};
static const zcal_point2 board1[9] = {
    {0x0p+0, 0x0p+0}, {0x1.9648bep+3, 0x0p+0},
    {0x1.9648bep+4, 0x0p+0}, {0x1.30b68ep+5, 0x0p+0},
    {0x1.9648bep+5, 0x0p+0}, {0x1.fbdaecp+5, 0x0p+0},
    {0x1.30b68ep+6, 0x0p+0}, {0x0p+0, 0x1.9648bep+3},
    {0x1.9648bep+3, 0x1.9648bep+3},
};
static const zcal_point2 image1[9] = {
    {0x1.1b3038p+8, 0x1.16d4d4p+8}, {0x1.10ec0ep+8, 0x1.140c9p+8},
    {0x1.069edap+8, 0x1.1142bap+8}, {0x1.f88566p+7, 0x1.0e75bcp+8},
    {0x1.e3a2d4p+7, 0x1.0ba3eep+8}, {0x1.ce88fep+7, 0x1.08cb96p+8},
    {0x1.b92a28p+7, 0x1.05eae4p+8}, {0x1.1f2ab2p+8, 0x1.0ee2e8p+8},
    {0x1.14d374p+8, 0x1.0c1092p+8},
};
static const zcal_point2 board2[15] = {
    {0x0p+0, 0x0p+0}, {0x1.9648bep+3, 0x0p+0},
    {0x1.9648bep+4, 0x0p+0}, {0x1.30b68ep+5, 0x0p+0},
    {0x1.9648bep+5, 0x0p+0}, {0x1.fbdaecp+5, 0x0p+0},
    {0x1.30b68ep+6, 0x0p+0}, {0x0p+0, 0x1.9648bep+3},
    {0x1.9648bep+3, 0x1.9648bep+3}, {0x1.9648bep+4, 0x1.9648bep+3},
    {0x1.30b68ep+5, 0x1.9648bep+3}, {0x1.9648bep+5, 0x1.9648bep+3},
    {0x1.fbdaecp+5, 0x1.9648bep+3}, {0x1.30b68ep+6, 0x1.9648bep+3},
    {0x0p+0, 0x1.9648bep+4},
};
static const zcal_point2 image2[15] = {
    {0x1.9d5aa4p+7, 0x1.02331cp+8}, {0x1.bc433ap+7, 0x1.003f0ap+8},
    {0x1.dacadcp+7, 0x1.fc983ep+7}, {0x1.f915d6p+7, 0x1.f8b03ep+7},
    {0x1.0ba394p+8, 0x1.f3db46p+7}, {0x1.1af436p+8, 0x1.efe278p+7},
    {0x1.29f1e6p+8, 0x1.ecbfccp+7}, {0x1.a2503ep+7, 0x1.0e6f4cp+8},
    {0x1.c139aep+7, 0x1.0c698cp+8}, {0x1.dfc3e4p+7, 0x1.0a90b4p+8},
    {0x1.fe6166p+7, 0x1.0894bcp+8}, {0x1.0e4c86p+8, 0x1.0699eep+8},
    {0x1.1d6d3ep+8, 0x1.049e38p+8}, {0x1.2ca4cp+8, 0x1.029f64p+8},
    {0x1.a75674p+7, 0x1.1a4788p+8},
};
static unsigned char ws[ZCAL_WORKSPACE_BYTES(5, 49)];
int main(void) {
    const zcal_calib_config cfg = {5, 49, 640, 480, NULL};
    zcal_calib s; zcal_options o; zcal_result r; zcal_status st;
    if (zcal_calib_init(&s, &cfg, ws, sizeof ws) != ZCAL_OK) return 1;
    printf("add %s\n", zcal_status_str(zcal_calib_add_view(&s, board0, image0, 20, NULL)));
    printf("add %s\n", zcal_status_str(zcal_calib_add_view(&s, board1, image1, 9, NULL)));
    printf("add %s\n", zcal_status_str(zcal_calib_add_view(&s, board2, image2, 15, NULL)));
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_K1K2;
    o.flags = 0x3e; /* FIX_ASPECT | FIX_PRINCIPAL_POINT | USE_GUESS | ROBUST | NO_DIST_CHECK */
    o.max_iterations = 14;
    o.robust_rounds = 1;
    o.guess.fx = 0x1.aeaf0ep+10; o.guess.fy = 0x1.47d8d8p+11; o.guess.cx = 320; o.guess.cy = 240;
    st = zcal_calib_initialize(&s, &o, &r);
    printf("initialize %s\n", zcal_status_str(st));
    st = zcal_calib_refine(&s, &o, &r);
    printf("refine %s\n", zcal_status_str(st));
    return 0;
}
