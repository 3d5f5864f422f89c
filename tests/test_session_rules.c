/* test_session_rules.c - the session's contract under a careless or hostile
 * caller: a corrupted workspace gives ZCAL_ERR_CORRUPT and no access outside
 * it; a call that fails while computing leaves no half-done estimate; refine
 * applies its own options (or refuses a guess it did not start from); the
 * terms a model does not estimate are 0; the fixed-value rules of the flags
 * hold for the closed form too; robust mode keeps small views; the limits
 * zcal.h documents are the ones enforced. */
#include "ztest.h"

#include <stdlib.h>

#include "zcal_blob.h"
#include <string.h>

#define SR_VIEWS 8u
#define SR_COLS 8u
#define SR_ROWS 6u
#define SR_POINTS (SR_COLS * SR_ROWS)
#define SR_W 640u
#define SR_H 480u

/* The scene: 800 px focal, mild barrel distortion. */
static const zt_camera sr_cam = {800.0, 790.0, 322.0, 236.0, 0, {-0.12, 0.05, 0, 0, 0}, SR_W, SR_H};

static zcal_point2 sr_board[SR_VIEWS][SR_POINTS], sr_image[SR_VIEWS][SR_POINTS];

static void sr_make_views_of(const zt_camera *cam, double sigma, uint64_t seed)
{
    zt_rng r;
    unsigned v;
    zt_seed(&r, seed);
    for (v = 0; v < SR_VIEWS; ++v) {
        zt_pose p;
        assert_true(zt_random_pose(&r, cam, SR_COLS, SR_ROWS, 1.0, 10.0, &p));
        assert_true(zt_make_view(cam, &p, SR_COLS, SR_ROWS, 1.0, sigma, &r, sr_board[v],
                                 sr_image[v]));
    }
}

static void sr_make_views(double sigma, uint64_t seed)
{
    sr_make_views_of(&sr_cam, sigma, seed);
}

/* A session in an exact-size heap workspace (so that ASan sees any access
 * past its end), holding the scene's views. grid: a grid session. */
typedef struct sr_session {
    zcal_calib s;
    unsigned char *ws;
    size_t bytes;
} sr_session;

static void sr_open(sr_session *t, int grid)
{
    static const zcal_grid g = {SR_COLS, SR_ROWS, 1};
    const zcal_calib_config cfg = {SR_VIEWS, SR_POINTS, SR_W, SR_H, grid ? &g : NULL};
    unsigned v;
    t->bytes = zcal_workspace_bytes(SR_VIEWS, SR_POINTS, grid);
    t->ws = malloc(t->bytes);
    assert_non_null(t->ws);
    memset(t->ws, 0x5A, t->bytes);
    ZT_STATUS(zcal_calib_init(&t->s, &cfg, t->ws, t->bytes), ZCAL_OK);
    for (v = 0; v < SR_VIEWS; ++v) {
        ZT_STATUS(zcal_calib_add_view(&t->s, grid ? NULL : sr_board[v], sr_image[v], SR_POINTS, NULL),
                  ZCAL_OK);
    }
}

static void sr_close(sr_session *t)
{
    free(t->ws);
    t->ws = NULL;
}

static int sr_same_result(const zcal_result *a, const zcal_result *b)
{
    return memcmp(a, b, sizeof *a) == 0;
}

/* The aligned start of the workspace and the byte offset of view i's record
 * (the layout of src/session.h, from the public size macros). */
static unsigned char *sr_view_record(const sr_session *t, unsigned i, int grid)
{
    uintptr_t base = ((uintptr_t)t->ws + (ZCAL_WS_ALIGN - 1u)) & ~(uintptr_t)(ZCAL_WS_ALIGN - 1u);
    return (unsigned char *)base + sizeof(zcal_real) * ZCAL_WS_GLOBAL_REALS +
           (size_t)i * ZCAL_WS_VIEW_BYTES(SR_POINTS, grid ? 2u : 4u);
}

/* view header: n, flags, outliers, used (uint32 each) */
static void sr_set_u32(unsigned char *p, unsigned field, uint32_t v)
{
    memcpy(p + 4u * field, &v, sizeof v);
}

static zcal_real *sr_view_reals(const sr_session *t, unsigned i, int grid)
{
    return (zcal_real *)(void *)(sr_view_record(t, i, grid) + ZCAL_WS_VIEW_HEADER);
}

/* What each call must answer on a corrupted session: the estimate calls read
 * every record; zcal_calib_view() reads a view's header, pose and sum of
 * squares; zcal_calib_point_outlier() its header and one mask bit. */
#define SEE_EST 0x1u     /* initialize and solve give ZCAL_ERR_CORRUPT */
#define SEE_REFINE 0x2u  /* refine gives ZCAL_ERR_CORRUPT */
#define SEE_VIEW 0x4u    /* zcal_calib_view(0) gives ZCAL_ERR_CORRUPT (else ZCAL_OK) */
#define SEE_POINT 0x8u   /* zcal_calib_point_outlier(0, 0) gives ZCAL_ERR_CORRUPT (else ZCAL_OK) */
#define SEE_ALL (SEE_EST | SEE_REFINE | SEE_VIEW | SEE_POINT)

static void sr_expect_status(const char *what, const char *call, zcal_status got, zcal_status want)
{
    if (got != want) {
        fail_msg("%s: %s gave %s, expected %s", what, call, zcal_status_str(got), zcal_status_str(want));
    }
}

static void sr_expect_corrupt(sr_session *t, const char *what, unsigned see)
{
    zcal_options o;
    zcal_result res, before;
    zcal_view_result vr;
    int out;
    zcal_status st;
    zcal_options_default(&o);
    memset(&res, 0xA7, sizeof res);
    before = res;
    if ((see & SEE_VIEW) == 0u) {
        sr_expect_status(what, "view", zcal_calib_view(&t->s, 0, &vr), ZCAL_OK);
    }
    if ((see & SEE_POINT) == 0u) {
        sr_expect_status(what, "point_outlier", zcal_calib_point_outlier(&t->s, 0, 0, &out), ZCAL_OK);
    }
    if ((see & SEE_REFINE) != 0u) {
        sr_expect_status(what, "refine", zcal_calib_refine(&t->s, &o, &res), ZCAL_ERR_CORRUPT);
    }
    if ((see & SEE_VIEW) != 0u) {
        sr_expect_status(what, "view", zcal_calib_view(&t->s, 0, &vr), ZCAL_ERR_CORRUPT);
    }
    if ((see & SEE_POINT) != 0u) {
        sr_expect_status(what, "point_outlier", zcal_calib_point_outlier(&t->s, 0, 0, &out),
                         ZCAL_ERR_CORRUPT);
    }
    st = zcal_calib_initialize(&t->s, &o, &res);
    sr_expect_status(what, "initialize", st, ZCAL_ERR_CORRUPT);
    sr_expect_status(what, "solve", zcal_calib_solve(&t->s, &o, &res), ZCAL_ERR_CORRUPT);
    assert_true(sr_same_result(&res, &before));
}

/* One corruption of view 0's record. */
typedef enum {
    C_COUNT_HUGE, C_COUNT_SMALL, C_COUNT_GRID, C_FLAGS, C_OUTLIERS, C_USED, C_MASK, C_MASK_TAIL,
    C_POINT_NAN, C_POINT_OUT, C_BOARD_NAN, C_POSE_NAN, C_SSE_NEG, C_H_NAN, C_POINTS_SAME, C_KINDS
} corruption;

typedef struct corruption_case {
    const char *name;
    unsigned see;   /* SEE_* */
    int before;     /* applied before the solve (views only, homographies stored) */
} corruption_case;

static const corruption_case c_cases[C_KINDS] = {
    {"point count 200000", SEE_ALL, 0},
    {"point count 3", SEE_ALL, 0},
    {"point count off the grid", SEE_ALL, 0},
    {"unknown flag bit", SEE_ALL, 0},
    {"outlier count > points", SEE_ALL, 0},
    {"used count > points", SEE_ALL, 0},
    {"mask bit without its count", SEE_EST | SEE_REFINE, 0},
    {"mask bit past the last point", SEE_EST | SEE_REFINE, 0},
    {"image point NaN", SEE_EST | SEE_REFINE, 0},
    {"image point outside the image", SEE_EST | SEE_REFINE, 0},
    {"board point NaN", SEE_EST | SEE_REFINE, 0},
    {"pose NaN", SEE_EST | SEE_REFINE | SEE_VIEW, 0},
    {"negative sum of squares", SEE_EST | SEE_REFINE | SEE_VIEW, 0},
    /* the stored homography, before any LM pass overwrote it */
    {"stored homography NaN", SEE_EST, 1},
    /* every point moved onto one pixel: finite and inside the image, so
     * only the refit of the homography can tell (refine does not refit) */
    {"all points on one pixel", SEE_EST, 0}};

static int corrupt_view0(sr_session *t, corruption c, int grid)
{
    unsigned char *hdr = sr_view_record(t, 0, grid);
    zcal_real *r = sr_view_reals(t, 0, grid);
    zcal_point2 *img = (zcal_point2 *)(void *)(r + ZCAL_WS_VIEW_REALS);
    unsigned char *mask = (unsigned char *)(img + (size_t)SR_POINTS * (grid ? 1u : 2u));
    unsigned j;
    switch (c) {
    case C_COUNT_HUGE: sr_set_u32(hdr, 0, 200000u); break;
    case C_COUNT_SMALL: sr_set_u32(hdr, 0, 3u); break;
    case C_COUNT_GRID: if (!grid) return 0; sr_set_u32(hdr, 0, SR_POINTS - 1u); break;
    case C_FLAGS: sr_set_u32(hdr, 1, 0x80000000u); break;
    case C_OUTLIERS: sr_set_u32(hdr, 2, SR_POINTS + 1u); break;
    case C_USED: sr_set_u32(hdr, 3, 0xFFFFFFFFu); break;
    case C_MASK: mask[2] = 0x10; break;
    case C_MASK_TAIL: /* a bit past the last point: n = 47 on a board of 48 */
        if (grid) return 0;
        sr_set_u32(hdr, 0, SR_POINTS - 1u); /* n */
        sr_set_u32(hdr, 2, 1u);             /* outliers: the count agrees with the mask */
        sr_set_u32(hdr, 3, SR_POINTS - 1u); /* used */
        mask[(SR_POINTS - 1u) / 8u] |= (unsigned char)0x80u;
        break;
    case C_POINT_NAN: img[5].x = (zcal_real)NAN; break;
    case C_POINT_OUT: img[7].y = (zcal_real)(SR_H + 3); break;
    case C_BOARD_NAN: if (grid) return 0; img[SR_POINTS + 2].y = (zcal_real)NAN; break;
    case C_POSE_NAN: r[2] = (zcal_real)NAN; break;
    case C_SSE_NEG: r[6] = (zcal_real)-1; break;
    case C_H_NAN: r[7 + 4] = (zcal_real)NAN; break; /* H overlays the LM block at reals 7..15 */
    case C_POINTS_SAME:
        for (j = 0; j < SR_POINTS; ++j) {
            img[j].x = 10;
            img[j].y = 10;
        }
        break;
    default: return 0;
    }
    return 1;
}

/* A corrupted view record is refused by every call that reads it; the worst
 * one (200000 points) used to make initialize clear a mask past the end of
 * the workspace. */
static void test_corrupted_view_records(void **state)
{
    int grid;
    (void)state;
    sr_make_views(0.2, 11);
    for (grid = 0; grid <= 1; ++grid) {
        unsigned c;
        for (c = 0; c < C_KINDS; ++c) {
            sr_session t;
            zcal_options o;
            zcal_result res;
            int applied = 1;
            sr_open(&t, grid);
            zcal_options_default(&o);
            if (c_cases[c].before) {
                applied = corrupt_view0(&t, (corruption)c, grid);
            }
            ZT_STATUS(zcal_calib_solve(&t.s, &o, &res), c_cases[c].before && applied ? ZCAL_ERR_CORRUPT
                                                                                     : ZCAL_OK);
            if (c_cases[c].before) {
                ZT_STATUS(zcal_calib_initialize(&t.s, &o, &res), applied ? ZCAL_ERR_CORRUPT : ZCAL_OK);
                sr_close(&t);
                continue;
            }
            if (!corrupt_view0(&t, (corruption)c, grid)) {
                sr_close(&t);
                continue;
            }
            sr_expect_corrupt(&t, c_cases[c].name, c_cases[c].see);
            sr_close(&t);
        }
    }
}

/* Fields of the session struct that the library never writes so. */
static void test_corrupted_session_struct(void **state)
{
    unsigned k;
    (void)state;
    sr_make_views(0.2, 12);
    for (k = 0; k < 9u; ++k) {
        sr_session t;
        zcal_options o;
        zcal_result res;
        zcal_status st;
        sr_open(&t, k % 2u);
        zcal_options_default(&o);
        ZT_STATUS(zcal_calib_solve(&t.s, &o, &res), ZCAL_OK);
        switch (k) {
        case 0: t.s.priv.n_views = SR_VIEWS + 1u; break;
        case 1: t.s.priv.view_stride += 8u; break;
        case 2: t.s.priv.reals_per_point = 3u; break;
        case 3: t.s.priv.stage = 7u; break;
        case 4: t.s.priv.max_points = 200000u; break;
        case 5: t.s.priv.views += 8; break;
        case 6: t.s.priv.camera.fx = (zcal_real)NAN; break;
        case 7: t.s.priv.width = 0u; break;
        default: t.s.priv.grid_rows = 1000u; break;
        }
        sr_expect_corrupt(&t, "session struct", SEE_ALL);
        st = zcal_calib_add_view(&t.s, (k % 2u) ? NULL : sr_board[0], sr_image[0], SR_POINTS, NULL);
        if (st != ZCAL_ERR_CORRUPT) {
            fail_msg("case %u: add_view gave %s", k, zcal_status_str(st));
        }
        assert_int_equal(zcal_calib_view_count(&t.s), 0u);
        sr_close(&t);
    }
}

/* refine cut to 2 iterations ends in ZCAL_ERR_NO_CONVERGENCE: it used to
 * leave the poses moved and readable. Now the session holds the views and no
 * estimate, and a solve afterwards gives bit for bit what a fresh session
 * gives. */
static void test_failed_refine_discards_estimate(void **state)
{
    sr_session a, b;
    zcal_options o, cut;
    zcal_result ra, rb, keep;
    zcal_view_result vr;
    int out;
    (void)state;
    sr_make_views(0.3, 13);
    sr_open(&a, 0);
    sr_open(&b, 0);
    zcal_options_default(&o);
    cut = o;
    cut.max_iterations = 2;
    ZT_STATUS(zcal_calib_initialize(&a.s, &o, &ra), ZCAL_OK);
    memset(&keep, 0xA7, sizeof keep);
    ra = keep;
    ZT_STATUS(zcal_calib_refine(&a.s, &cut, &ra), ZCAL_ERR_NO_CONVERGENCE);
    assert_true(sr_same_result(&ra, &keep)); /* output untouched */
    ZT_STATUS(zcal_calib_view(&a.s, 0, &vr), ZCAL_ERR_STATE);
    ZT_STATUS(zcal_calib_point_outlier(&a.s, 0, 0, &out), ZCAL_ERR_STATE);
    ZT_STATUS(zcal_calib_refine(&a.s, &o, &ra), ZCAL_ERR_STATE);
    assert_int_equal(zcal_calib_view_count(&a.s), SR_VIEWS);
    ZT_STATUS(zcal_calib_solve(&a.s, &o, &ra), ZCAL_OK);
    ZT_STATUS(zcal_calib_solve(&b.s, &o, &rb), ZCAL_OK);
    assert_true(sr_same_result(&ra, &rb));
    /* the same after a failed solve */
    ZT_STATUS(zcal_calib_solve(&a.s, &cut, &ra), ZCAL_ERR_NO_CONVERGENCE);
    ZT_STATUS(zcal_calib_view(&a.s, 3, &vr), ZCAL_ERR_STATE);
    ZT_STATUS(zcal_calib_solve(&a.s, &o, &ra), ZCAL_OK);
    assert_true(sr_same_result(&ra, &rb));
    sr_close(&a);
    sr_close(&b);
}

/* A call refused on its arguments changes nothing, byte for byte. */
static void test_refused_call_changes_nothing(void **state)
{
    sr_session t;
    zcal_options o, bad;
    zcal_result res;
    zcal_calib copy;
    unsigned char *wcopy;
    (void)state;
    sr_make_views(0.2, 14);
    sr_open(&t, 1);
    zcal_options_default(&o);
    ZT_STATUS(zcal_calib_solve(&t.s, &o, &res), ZCAL_OK);
    copy = t.s;
    wcopy = malloc(t.bytes);
    assert_non_null(wcopy);
    memcpy(wcopy, t.ws, t.bytes);
    bad = o;
    bad.robust_rounds = 0;
    bad.flags = ZCAL_FLAG_ROBUST;
    ZT_STATUS(zcal_calib_refine(&t.s, &bad, &res), ZCAL_ERR_ARG);
#if !ZCAL_WITH_ROBUST
    /* valid options this build cannot serve: refused, like any other */
    bad = o;
    bad.flags = ZCAL_FLAG_ROBUST;
    ZT_STATUS(zcal_calib_refine(&t.s, &bad, &res), ZCAL_ERR_NOT_BUILT);
    ZT_STATUS(zcal_calib_solve(&t.s, &bad, &res), ZCAL_ERR_NOT_BUILT);
    ZT_STATUS(zcal_calib_initialize(&t.s, &bad, &res), ZCAL_ERR_NOT_BUILT);
#endif
    bad = o;
    bad.flags = ZCAL_FLAG_USE_GUESS;
    bad.guess.fx = bad.guess.fy = 800;
    ZT_STATUS(zcal_calib_refine(&t.s, &bad, &res), ZCAL_ERR_OPTIONS_MISMATCH);
    bad.ftol = (zcal_real)NAN;
    ZT_STATUS(zcal_calib_solve(&t.s, &bad, &res), ZCAL_ERR_NONFINITE);
    ZT_STATUS(zcal_calib_initialize(&t.s, NULL, &res), ZCAL_ERR_NULL);
    ZT_STATUS(zcal_calib_add_view(&t.s, NULL, sr_image[0], SR_POINTS, NULL), ZCAL_ERR_TOO_MANY_VIEWS);
    {
        zcal_view_result vr;
        int out;
        ZT_STATUS(zcal_calib_view(&t.s, SR_VIEWS, &vr), ZCAL_ERR_ARG);
        ZT_STATUS(zcal_calib_point_outlier(&t.s, 0, SR_POINTS, &out), ZCAL_ERR_ARG);
    }
    assert_memory_equal(&copy, &t.s, sizeof copy);
    assert_memory_equal(wcopy, t.ws, t.bytes);
    free(wcopy);
    sr_close(&t);

    /* views only: refine without an estimate (STATE), a view refused on
     * its points, and too few views for the model (one view, skew) */
    {
        static const zcal_grid g = {SR_COLS, SR_ROWS, 1};
        const zcal_calib_config cfg = {2, SR_POINTS, SR_W, SR_H, &g};
        zcal_point2 off[SR_POINTS];
        zcal_calib s1;
        const size_t bytes = zcal_workspace_bytes(2, SR_POINTS, 1);
        unsigned char *ws = malloc(bytes), *wc = malloc(bytes);
        assert_true(ws != NULL && wc != NULL);
        memset(ws, 0x5A, bytes); /* compared bytewise below: no uninitialised bytes */
        ZT_STATUS(zcal_calib_init(&s1, &cfg, ws, bytes), ZCAL_OK);
        ZT_STATUS(zcal_calib_add_view(&s1, NULL, sr_image[0], SR_POINTS, NULL), ZCAL_OK);
        copy = s1;
        memcpy(wc, ws, bytes);
        memcpy(off, sr_image[1], sizeof off);
        off[3].x = (zcal_real)(SR_W + 10);
        ZT_STATUS(zcal_calib_add_view(&s1, NULL, off, SR_POINTS, NULL), ZCAL_ERR_OUTSIDE_IMAGE);
        ZT_STATUS(zcal_calib_refine(&s1, &o, &res), ZCAL_ERR_STATE);
        bad = o;
        bad.flags = ZCAL_FLAG_SKEW;
        ZT_STATUS(zcal_calib_solve(&s1, &bad, &res), ZCAL_ERR_TOO_FEW_VIEWS);
        ZT_STATUS(zcal_calib_initialize(&s1, &bad, &res), ZCAL_ERR_TOO_FEW_VIEWS);
        assert_memory_equal(&copy, &s1, sizeof copy);
        assert_memory_equal(wc, ws, bytes);
        free(ws);
        free(wc);
    }
}

/* With USE_GUESS and a K1 model the guess's k2 p1 p2 k3 are not kept: they
 * are 0 in the result (σ 0), and the result can be stored. An extreme guess
 * with NO_DIST_CHECK used to give fx 124 for a true 800. */
static void test_unestimated_terms_are_zero(void **state)
{
    static const zcal_real guesses[2][5] = {{-0.1f, 0.04f, 0.002f, -0.001f, 0.01f},
                                            {-0.1f, 3.0f, 0.2f, -0.2f, 5.0f}};
    unsigned g;
    (void)state;
    sr_make_views(0.2, 15);
    for (g = 0; g < 2u; ++g) {
        sr_session t;
        zcal_options o;
        zcal_result res;
        unsigned k;
        sr_open(&t, 1);
        zcal_options_default(&o);
        o.dist = ZCAL_DIST_K1;
        o.flags = ZCAL_FLAG_USE_GUESS | (g == 1u ? ZCAL_FLAG_NO_DIST_CHECK : 0u);
        o.guess.fx = 760;
        o.guess.fy = 760;
        o.guess.cx = 320;
        o.guess.cy = 240;
        memcpy(o.guess.dist, guesses[g], sizeof o.guess.dist);
        ZT_STATUS(zcal_calib_solve(&t.s, &o, &res), ZCAL_OK);
        for (k = 1; k < 5u; ++k) {
            assert_true(res.camera.dist[k] == 0);
            assert_true(res.std.dist[k] == 0);
        }
        ZT_NEAR(res.camera.fx, sr_cam.fx, 0.02 * sr_cam.fx);
        assert_true(res.rms < 2.0);
        {
            zcal_blob_calib bc;
            unsigned char blob[512];
            size_t len = 0;
            ZT_STATUS(zcal_blob_from_result(&res, &o, SR_W, SR_H, &bc), ZCAL_OK);
            ZT_STATUS(zcal_blob_write(&bc, ZCAL_BLOB_REAL_F64, blob, sizeof blob, &len), ZCAL_OK);
            assert_true(len > 0u);
        }
        /* initialize alone: the start too */
        ZT_STATUS(zcal_calib_initialize(&t.s, &o, &res), ZCAL_OK);
        for (k = 1; k < 5u; ++k) {
            assert_true(res.camera.dist[k] == 0);
        }
        sr_close(&t);
    }
}

/* refine's own options decide the model: a fixed principal point or aspect
 * given only to refine is imposed, a term it does not estimate is 0. */
static void test_refine_applies_its_options(void **state)
{
    sr_session t;
    zcal_options o, r;
    zcal_result res;
    unsigned k;
    (void)state;
    sr_make_views(0.2, 16);
    sr_open(&t, 0);
    zcal_options_default(&o);
    o.flags = ZCAL_FLAG_SKEW;
    ZT_STATUS(zcal_calib_solve(&t.s, &o, &res), ZCAL_OK);

    zcal_options_default(&r);
    r.flags = ZCAL_FLAG_FIX_PRINCIPAL_POINT;
    r.guess.cx = 330;
    r.guess.cy = 230;
    ZT_STATUS(zcal_calib_refine(&t.s, &r, &res), ZCAL_OK);
    assert_true(res.camera.cx == (zcal_real)330 && res.camera.cy == (zcal_real)230);
    assert_true(res.camera.skew == 0); /* no ZCAL_FLAG_SKEW here */

    r.flags = ZCAL_FLAG_FIX_PRINCIPAL_POINT; /* guess (0, 0): the image centre */
    r.guess.cx = r.guess.cy = 0;
    ZT_STATUS(zcal_calib_refine(&t.s, &r, &res), ZCAL_OK);
    assert_true(res.camera.cx == (zcal_real)319.5 && res.camera.cy == (zcal_real)239.5);

    zcal_options_default(&r);
    r.flags = ZCAL_FLAG_FIX_ASPECT;
    r.guess.fx = 1.05f;
    r.guess.fy = 1;
    ZT_STATUS(zcal_calib_refine(&t.s, &r, &res), ZCAL_OK);
    ZT_NEAR(res.camera.fx / res.camera.fy, (zcal_real)1.05f, 4 * ZCAL_REAL_EPS);

    zcal_options_default(&r);
    r.dist = ZCAL_DIST_K1;
    ZT_STATUS(zcal_calib_refine(&t.s, &r, &res), ZCAL_OK);
    for (k = 1; k < 5u; ++k) {
        assert_true(res.camera.dist[k] == 0);
    }
    sr_close(&t);
}

/* USE_GUESS is a start option: refine accepts it only for the guess the
 * estimate started from, and refuses any other with a named status. */
static void test_refine_guess_must_match(void **state)
{
    sr_session t;
    zcal_options o, other;
    zcal_result res;
    (void)state;
    sr_make_views(0.2, 17);
    sr_open(&t, 1);
    zcal_options_default(&o);
    ZT_STATUS(zcal_calib_initialize(&t.s, &o, &res), ZCAL_OK);
    o.flags = ZCAL_FLAG_USE_GUESS;
    o.guess.fx = o.guess.fy = 780;
    o.guess.cx = 320;
    o.guess.cy = 240;
    ZT_STATUS(zcal_calib_refine(&t.s, &o, &res), ZCAL_ERR_OPTIONS_MISMATCH);
    ZT_STATUS(zcal_calib_initialize(&t.s, &o, &res), ZCAL_OK);
    assert_int_equal(res.init, ZCAL_INIT_GUESS);
    other = o;
    other.guess.fx = 781;
    ZT_STATUS(zcal_calib_refine(&t.s, &other, &res), ZCAL_ERR_OPTIONS_MISMATCH);
    ZT_STATUS(zcal_calib_refine(&t.s, &o, &res), ZCAL_OK); /* the same options throughout */
    ZT_STATUS(zcal_calib_refine(&t.s, &o, &res), ZCAL_OK);  /* and again, from the refined state */
    /* solve with a guess, whichever start wins, then refine with the same options */
    o.guess.fx = o.guess.fy = 90; /* far off: another start wins */
    ZT_STATUS(zcal_calib_solve(&t.s, &o, &res), ZCAL_OK);
    ZT_STATUS(zcal_calib_refine(&t.s, &o, &res), ZCAL_OK);
    o.flags |= ZCAL_FLAG_ROBUST;
    ZT_STATUS(zcal_calib_refine(&t.s, &o, &res), ZCAL_WITH_ROBUST ? ZCAL_OK : ZCAL_ERR_NOT_BUILT);
    sr_close(&t);
}

/* The closed form follows the flag documentation: FIX_PRINCIPAL_POINT with a
 * (0, 0) guess means the image centre, FIX_ASPECT with no positive focal in
 * the guess means aspect 1. */
static void test_zhang_fixed_value_rules(void **state)
{
    zt_camera cam = sr_cam;
    zcal_real H[SR_VIEWS][9];
    zcal_camera guess, out;
    zcal_init_kind kind;
    zt_rng r;
    unsigned v, k;
    (void)state;
    cam.cx = 319.5;
    cam.cy = 239.5;
    cam.fy = cam.fx;
    zt_seed(&r, 18);
    for (v = 0; v < SR_VIEWS; ++v) {
        zt_pose p;
        double h[9];
        assert_true(zt_random_pose(&r, &cam, SR_COLS, SR_ROWS, 1.0, 10.0, &p));
        zt_homography(&cam, &p, h);
        for (k = 0; k < 9u; ++k) {
            H[v][k] = (zcal_real)h[k];
        }
    }
    memset(&guess, 0, sizeof guess);
    ZT_STATUS(zcal_zhang_intrinsics((const zcal_real(*)[9])H, SR_VIEWS, SR_W, SR_H,
                                    ZCAL_FLAG_FIX_PRINCIPAL_POINT, &guess, &out, &kind),
              ZCAL_OK);
    assert_true(out.cx == (zcal_real)319.5 && out.cy == (zcal_real)239.5);
    ZT_NEAR(out.fx, cam.fx, 1e-3 * cam.fx);
    for (k = 0; k < 3u; ++k) {
        guess.fx = k == 0 ? 0 : -5;
        guess.fy = k == 2 ? 3 : (k == 0 ? 0 : -5);
        ZT_STATUS(zcal_zhang_intrinsics((const zcal_real(*)[9])H, SR_VIEWS, SR_W, SR_H,
                                        ZCAL_FLAG_FIX_ASPECT, &guess, &out, &kind),
                  ZCAL_OK);
        assert_true(out.fx == out.fy);
        ZT_NEAR(out.fx, cam.fx, 1e-3 * cam.fx);
    }
}

/* Robust mode keeps views of 4 or 5 points that have no outlier (it used to
 * reject every one of them and return ZCAL_ERR_TOO_FEW_VIEWS). */
static void test_robust_small_views(void **state)
{
    static const unsigned pick[5] = {0, 7, 19, 40, 47}; /* 4 corners and one inside */
    zcal_calib s;
    static unsigned char ws[ZCAL_WORKSPACE_BYTES(SR_VIEWS, 5)];
    const zcal_calib_config cfg = {SR_VIEWS, 5, SR_W, SR_H, NULL};
    zt_camera pinhole = sr_cam;
    zcal_options o;
    zcal_result res;
    unsigned v, k;
    (void)state;
    ZT_NEEDS(ZCAL_WITH_ROBUST);
    memset(pinhole.dist, 0, sizeof pinhole.dist);
    sr_make_views_of(&pinhole, 0.1, 19);
    ZT_STATUS(zcal_calib_init(&s, &cfg, ws, sizeof ws), ZCAL_OK);
    for (v = 0; v < SR_VIEWS; ++v) {
        zcal_point2 b[5], im[5];
        for (k = 0; k < 5u; ++k) {
            b[k] = sr_board[v][pick[k]];
            im[k] = sr_image[v][pick[k]];
        }
        ZT_STATUS(zcal_calib_add_view(&s, b, im, v % 2u ? 5u : 4u, NULL), ZCAL_OK);
    }
    zcal_options_default(&o);
    o.dist = ZCAL_DIST_NONE;
    o.flags = ZCAL_FLAG_ROBUST;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_OK);
    assert_int_equal(res.views_rejected, 0u);
    assert_int_equal(res.views_used, SR_VIEWS);
}

/* The limits zcal.h documents are the ones enforced. */
static void test_documented_limits(void **state)
{
    static unsigned char ws[ZCAL_WORKSPACE_BYTES(2, 4)];
    zcal_calib s;
    zcal_calib_config cfg = {2, 4, ZCAL_MAX_IMAGE_SIZE, ZCAL_MAX_IMAGE_SIZE, NULL};
    zcal_options o;
    zcal_result res;
    (void)state;
    ZT_STATUS(zcal_calib_init(&s, &cfg, ws, sizeof ws), ZCAL_OK);
    cfg.image_width = ZCAL_MAX_IMAGE_SIZE + 1u;
    ZT_STATUS(zcal_calib_init(&s, &cfg, ws, sizeof ws), ZCAL_ERR_ARG);
    cfg.image_width = 640;
    cfg.image_height = ZCAL_MAX_IMAGE_SIZE + 1u;
    ZT_STATUS(zcal_calib_init(&s, &cfg, ws, sizeof ws), ZCAL_ERR_ARG);
    cfg.image_height = 480;
    ZT_STATUS(zcal_calib_init(&s, &cfg, ws, sizeof ws), ZCAL_OK);
    zcal_options_default(&o);
    o.flags = ZCAL_FLAG_ROBUST;
    o.robust_k = (zcal_real)1.99;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_ARG);
    o.robust_k = 2;
    o.robust_rounds = 0;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_ARG);
    o.robust_rounds = 101;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_ARG);
    o.robust_rounds = 100;
    /* options accepted (a build without robust mode refuses them before the views) */
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_WITH_ROBUST ? ZCAL_ERR_TOO_FEW_VIEWS : ZCAL_ERR_NOT_BUILT);
    o.flags = ZCAL_FLAG_FIX_ASPECT;
    o.guess.fx = ZCAL_REAL_MIN;
    o.guess.fy = ZCAL_REAL_MAX;
    ZT_STATUS(zcal_calib_solve(&s, &o, &res), ZCAL_ERR_ARG); /* a ratio that underflows */
}

/* The domain zcal.h documents for both precisions: fields of view down to 9
 * degrees (focal 4000 px across 640) and board units from 1e-6 to 1e12 per
 * square solve in float as in double; 12 views, 0.2 px noise, 10 scenes each. */
static zcal_status sr_solve_scene(double f, double pitch, uint64_t seed, zcal_result *res)
{
    static unsigned char ws[ZCAL_WORKSPACE_BYTES(12, SR_POINTS)];
    const zt_camera cam = {f, f, 320, 240, 0, {0, 0, 0, 0, 0}, SR_W, SR_H};
    const zcal_calib_config cfg = {12, SR_POINTS, SR_W, SR_H, NULL};
    zcal_point2 b[SR_POINTS], im[SR_POINTS];
    zcal_calib s;
    zcal_options o;
    zt_rng r;
    unsigned v;
    zt_seed(&r, seed);
    ZT_STATUS(zcal_calib_init(&s, &cfg, ws, sizeof ws), ZCAL_OK);
    for (v = 0; v < 12u; ++v) {
        zt_pose p;
        assert_true(zt_random_pose(&r, &cam, SR_COLS, SR_ROWS, pitch, 10.0, &p));
        assert_true(zt_make_view(&cam, &p, SR_COLS, SR_ROWS, pitch, 0.2, &r, b, im));
        ZT_STATUS(zcal_calib_add_view(&s, b, im, SR_POINTS, NULL), ZCAL_OK);
    }
    zcal_options_default(&o);
    return zcal_calib_solve(&s, &o, res);
}

static void test_documented_domain(void **state)
{
    static const double focal[3] = {1500, 2500, 4000};
    static const double pitch[4] = {1e-6, 1e3, 1e9, 1e12};
    const unsigned scenes = ZT_COUNT(10u, ZCAL_TEST_QUICK_SCENES);
    unsigned k, seed;
    (void)state;
    for (seed = 1; seed <= scenes; ++seed) {
        zcal_result res;
        zcal_status st;
        for (k = 0; k < 3u; ++k) {
            st = sr_solve_scene(focal[k], 1.0, seed, &res);
            if (st != ZCAL_OK) fail_msg("focal %g seed %u: %s", focal[k], seed, zcal_status_str(st));
            ZT_NEAR(res.camera.fx, focal[k], 6.0 * res.std.fx + 1e-3 * focal[k]);
        }
    }
#ifdef ZCAL_REAL_FLOAT
    /* in float, huge board units (1e9) need the focal search's start */
    ZT_NEEDS(ZCAL_WITH_FOCAL_SEARCH);
#endif
    for (seed = 1; seed <= scenes; ++seed) {
        zcal_result res;
        zcal_status st;
        for (k = 0; k < 4u; ++k) {
            st = sr_solve_scene(800, pitch[k], seed, &res);
            if (st != ZCAL_OK) fail_msg("pitch %g seed %u: %s", pitch[k], seed, zcal_status_str(st));
            ZT_NEAR(res.camera.fx, 800.0, 6.0 * res.std.fx);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_corrupted_view_records),
        cmocka_unit_test(test_corrupted_session_struct),
        cmocka_unit_test(test_failed_refine_discards_estimate),
        cmocka_unit_test(test_refused_call_changes_nothing),
        cmocka_unit_test(test_unestimated_terms_are_zero),
        cmocka_unit_test(test_refine_applies_its_options),
        cmocka_unit_test(test_refine_guess_must_match),
        cmocka_unit_test(test_zhang_fixed_value_rules),
        cmocka_unit_test(test_robust_small_views),
        cmocka_unit_test(test_documented_limits),
        cmocka_unit_test(test_documented_domain),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
