/* fuzz_workspace.c - libFuzzer harness for a session whose workspace (and a
 * few fields of its struct) is overwritten from outside between calls.
 *
 * Input layout (every byte optional, see fuzz_common.h):
 *   [config: 6 bytes] max_views, max_points, image size, grid, base skew, fill
 *   [scene] the synthetic camera (fz_scene_make)
 *   [views: count, then each view] synthetic views of the scene
 *   [prep: byte + options] nothing, initialize, solve, or initialize + refine
 *   then up to MAX_ROUNDS rounds: [writes: count, each mode + place + value]
 *   and [calls: byte] which estimate call and whether an add_view follows.
 * Every round calls view_count, view(i) for i up to max_views,
 * point_outlier(i, j) for every i up to max_views and j up to max_points,
 * then initialize / refine / solve (small iteration bound) and add_view.
 * The workspace is a guarded exact-size allocation (fuzz_session.h) at any
 * alignment, so that an access outside it is a sanitizer report.
 * Checked after every call (include/zcal.h, session state rules):
 *  - no sanitizer report, no hang;
 *  - the status is in the call's documented list, ZCAL_ERR_CORRUPT included;
 *  - on success every output real is finite (and the model imposed), on
 *    failure the outputs are untouched;
 *  - nothing next to the workspace or the struct was written;
 *  - view, point_outlier and view_count change nothing; a refused add_view
 *    and an estimate call refused with NULL, ARG, STATE, CORRUPT or
 *    OPTIONS_MISMATCH change nothing either, byte for byte.
 * Where the writes land follows the layout of src/session.h (view records of
 * a 16-byte header n, flags, outliers, used, then 73 reals, image points,
 * board points and the outlier mask); it only steers the writes: any byte
 * pattern is a valid test.
 */
#include "fuzz_session.h"

#define MAX_ROUNDS 5u
#define MAX_WRITES 4u

static struct {
    fz_box sbox, wbox;
    zcal_calib_config cfg;
    zcal_grid grid;
    size_t bytes;
    uint32_t added;          /* views added before the writes began */
    zcal_options opt;
    fz_scene scene;
    unsigned char *snap;
    size_t snap_len;
    char what[160];          /* the last call, printed with a violation */
} W;

static zcal_calib *ses(void) { return (zcal_calib *)fz_box_ptr(&W.sbox); }
static unsigned char *wsp(void) { return (unsigned char *)fz_box_ptr(&W.wbox); }

static void dump(void)
{
    fprintf(stderr, "/* config: max_views %u max_points %u image %u x %u grid %s, %u views added; last call: %s */\n",
            W.cfg.max_views, W.cfg.max_points, W.cfg.image_width, W.cfg.image_height,
            W.cfg.grid != NULL ? "yes" : "no", W.added, W.what);
}

static void snap_take(void)
{
    W.snap_len = sizeof(zcal_calib) + W.bytes;
    memcpy(W.snap, ses(), sizeof(zcal_calib));
    memcpy(W.snap + sizeof(zcal_calib), wsp(), W.bytes);
}

static int snap_same(void)
{
    return memcmp(W.snap, ses(), sizeof(zcal_calib)) == 0 &&
           memcmp(W.snap + sizeof(zcal_calib), wsp(), W.bytes) == 0;
}

static void check_guards(void)
{
    fuzz_check(fz_box_intact(&W.sbox), "%s: wrote next to the session struct", W.what);
    fuzz_check(fz_box_intact(&W.wbox), "%s: wrote next to the workspace", W.what);
}

/* ---- Writes from outside ------------------------------------------------ */

static const uint32_t odd_u32[12] = {0u, 1u, 3u, 4u, 5u, 8u, 19u, 20u, 21u, 0x80000000u, 0xFFFFFFFFu, 0x101u};

static uint32_t some_u32(fz_in *in)
{
    const uint8_t b = fz_u8(in);
    return b < 200u ? odd_u32[b % 12u] : fz_u32(in);
}

/* A real: special, a small change of the old value, or out of any image. */
static zcal_real some_real(fz_in *in, zcal_real old)
{
    const uint8_t b = fz_u8(in);
    if (b < 100u) return fz_special(b);
    if (b < 180u) return old * (zcal_real)(1.0 + fz_range(in, -1e-3, 1e-3));
    if (b < 220u) return (zcal_real)fz_range(in, -2000.0, 2000.0);
    return fz_raw_real(in);
}

static void put_u32(size_t off, uint32_t v)
{
    if (off + sizeof v <= W.bytes) memcpy(wsp() + off, &v, sizeof v);
}

static void put_real(fz_in *in, size_t off)
{
    zcal_real x;
    if (off + sizeof x > W.bytes) return;
    memcpy(&x, wsp() + off, sizeof x);
    x = some_real(in, x);
    memcpy(wsp() + off, &x, sizeof x);
}

/* The session struct: only fields that do not give the workspace's extent
 * (max_views, max_points, view_stride and the pointers cannot be checked
 * against the caller's buffer). */
static void put_struct(fz_in *in)
{
    zcal_calib *s = ses();
    switch (fz_u8(in) % 12u) {
    case 0: s->priv.n_views = fz_u8(in) % (W.cfg.max_views + 2u); break;
    case 1: s->priv.stage = some_u32(in); break;
    case 2: s->priv.width = some_u32(in); break;
    case 3: s->priv.grid_pitch = some_real(in, s->priv.grid_pitch); break;
    case 4: s->priv.camera.fx = some_real(in, s->priv.camera.fx); break;
    case 5: s->priv.camera.dist[fz_u8(in) % 5u] = some_real(in, s->priv.camera.dist[0]); break;
    case 6: s->priv.init = (zcal_init_kind)some_u32(in); break;
    case 7: s->priv.starts = some_u32(in); break;
    case 8: s->priv.start_flags = some_u32(in); break;
    case 9: s->priv.grid_rows = some_u32(in); break;
    case 10: s->priv.magic ^= 1u << (fz_u8(in) % 32u); break;
    default: s->priv.camera.valid_radius = some_real(in, s->priv.camera.valid_radius); break;
    }
}

/* One write into the workspace or the struct. */
static void write_one(fz_in *in)
{
    const size_t rs = sizeof(zcal_real), p = W.cfg.max_points;
    const size_t base = (size_t)((ZCAL_WS_ALIGN - (uintptr_t)wsp() % ZCAL_WS_ALIGN) % ZCAL_WS_ALIGN);
    const size_t views = base + rs * ZCAL_WS_GLOBAL_REALS;
    const size_t stride = ZCAL_WS_VIEW_BYTES(p, W.cfg.grid != NULL ? 2u : 4u);
    const size_t rec = views + (size_t)(fz_u8(in) % W.cfg.max_views) * stride;
    const size_t reals = rec + ZCAL_WS_VIEW_HEADER;
    const size_t pts = reals + rs * ZCAL_WS_VIEW_REALS;
    const size_t mask = pts + rs * p * (W.cfg.grid != NULL ? 2u : 4u);
    const uint8_t mode = fz_u8(in);
    switch (mode % 9u) {
    case 0: wsp()[fz_u16(in) % W.bytes] = fz_u8(in); break;
    case 1: put_u32(rec + 4u * (fz_u8(in) % 4u), some_u32(in)); break;        /* n, flags, outliers, used */
    case 2: put_real(in, reals + rs * (fz_u8(in) % ZCAL_WS_VIEW_REALS)); break; /* pose, sse, H / LM blocks */
    case 3: put_real(in, pts + rs * (fz_u16(in) % (2u * p * (W.cfg.grid != NULL ? 1u : 2u)))); break;
    case 4: if (mask + p / 8u < W.bytes) wsp()[mask + fz_u8(in) % ((p + 7u) / 8u)] ^= (unsigned char)(1u << (fz_u8(in) % 8u)); break;
    case 5: put_real(in, base + rs * (fz_u16(in) % ZCAL_WS_GLOBAL_REALS)); break;
    case 6: put_struct(in); break;
    case 7: { /* one view record over another: plausible, but not where it belongs */
        const size_t to = views + (size_t)(fz_u8(in) % W.cfg.max_views) * stride;
        if (to + stride <= W.bytes && rec + stride <= W.bytes) memmove(wsp() + to, wsp() + rec, stride);
        break;
    }
    default: wsp()[fz_u16(in) % W.bytes] ^= (unsigned char)(1u << (fz_u8(in) % 8u)); break;
    }
}

/* ---- The calls ------------------------------------------------------------ */

static void call_view(uint32_t i)
{
    fz_box b;
    zcal_view_result *o = (zcal_view_result *)fz_box_new(&b, sizeof *o, 0, 0xA7);
    zcal_view_result o0;
    zcal_status st;
    memcpy(&o0, o, sizeof o0);
    snprintf(W.what, sizeof W.what, "view(%u)", i);
    snap_take();
    st = zcal_calib_view(ses(), i, o);
    fuzz_check(fz_documented(FZ_FN_VIEW, st, 1), "view(%u): status %s not documented", i, zcal_status_str(st));
    fuzz_check(snap_same(), "view(%u) changed the session", i);
    fuzz_check(fz_box_intact(&b), "view: wrote next to its output");
    if (st == ZCAL_OK) fz_check_view(o, i);
    else fuzz_check(memcmp(o, &o0, sizeof o0) == 0, "view(%u): output written on %s", i, zcal_status_str(st));
    fz_box_free(&b);
}

static void call_outlier(uint32_t i, uint32_t j)
{
    int o = 0x5A5A;
    zcal_status st;
    snprintf(W.what, sizeof W.what, "point_outlier(%u, %u)", i, j);
    st = zcal_calib_point_outlier(ses(), i, j, &o);
    fuzz_check(fz_documented(FZ_FN_OUTLIER, st, 1), "point_outlier: status %s not documented", zcal_status_str(st));
    if (st == ZCAL_OK) fuzz_check(o == 0 || o == 1, "point_outlier(%u, %u): %d", i, j, o);
    else fuzz_check(o == 0x5A5A, "point_outlier: output written on %s", zcal_status_str(st));
}

/* Every view and point result, up to the configured capacity. */
static void call_readers(void)
{
    uint32_t i, j, n;
    snprintf(W.what, sizeof W.what, "view_count");
    snap_take();
    n = zcal_calib_view_count(ses());
    fuzz_check(n <= W.cfg.max_views, "view_count %u beyond max_views %u", n, W.cfg.max_views);
    for (i = 0; i <= W.cfg.max_views; i++) call_view(i);
    for (i = 0; i <= W.cfg.max_views; i++) {
        for (j = 0; j <= W.cfg.max_points; j++) call_outlier(i, j);
    }
    fuzz_check(snap_same(), "view_count / point_outlier changed the session");
    check_guards();
}

static zcal_status est(fz_fn fn, const zcal_options *o, zcal_result *r)
{
    switch (fn) {
    case FZ_FN_INITIALIZE: return zcal_calib_initialize(ses(), o, r);
    case FZ_FN_REFINE: return zcal_calib_refine(ses(), o, r);
    default: return zcal_calib_solve(ses(), o, r);
    }
}

static void call_est(fz_fn fn, const zcal_options *opt)
{
    fz_box bo, br;
    zcal_options *o = (zcal_options *)fz_box_new(&bo, sizeof *o, 0, 0);
    zcal_result *r = (zcal_result *)fz_box_new(&br, sizeof *r, 0, 0x3C);
    zcal_result r0;
    zcal_status st;
    memcpy(o, opt, sizeof *o);
    memcpy(&r0, r, sizeof r0);
    snprintf(W.what, sizeof W.what, "%s(dist %d flags 0x%x iter %u)", fz_fn_name[fn], (int)o->dist,
             (unsigned)o->flags, o->max_iterations);
    snap_take();
    st = est(fn, o, r);
    fuzz_check(memcmp(o, opt, sizeof *o) == 0, "%s changed the options", W.what);
    fuzz_check(fz_box_intact(&bo) && fz_box_intact(&br), "%s: wrote next to its arguments", W.what);
    check_guards();
    fuzz_check(fz_documented(fn, st, 1), "%s: status %s not documented", W.what, zcal_status_str(st));
    if (st == ZCAL_OK) {
        fz_check_result(r, o, W.cfg.image_width, W.cfg.image_height, W.what);
    } else {
        fuzz_check(memcmp(r, &r0, sizeof r0) == 0, "%s: result written on %s", W.what, zcal_status_str(st));
        if (st == ZCAL_ERR_CORRUPT && fn != FZ_FN_REFINE && !snap_same()) {
            /* found while computing (a homography refit that fails, or the
             * best start's re-run giving another answer): the estimate is
             * discarded, as for any such failure */
            zcal_view_result v;
            const zcal_status vs = zcal_calib_view(ses(), 0, &v);
            fuzz_check(vs == ZCAL_ERR_STATE, "%s: ZCAL_ERR_CORRUPT while computing left an estimate (view: %s)",
                       W.what, zcal_status_str(vs));
        } else if (st == ZCAL_ERR_NULL || st == ZCAL_ERR_ARG || st == ZCAL_ERR_STATE ||
                   st == ZCAL_ERR_CORRUPT || st == ZCAL_ERR_OPTIONS_MISMATCH) {
            fuzz_check(snap_same(), "%s refused with %s but changed the session", W.what, zcal_status_str(st));
        }
    }
    fz_box_free(&bo);
    fz_box_free(&br);
}

static void call_add(fz_in *in)
{
    zcal_point2 board[FZ_MAXP], image[FZ_MAXP];
    fz_box bb, bi;
    zcal_point2 *pb, *pi;
    zcal_homography_info hi;
    uint32_t n = fz_view_synth(in, &W.scene, board, image);
    zcal_status st;
    if (n == 0u) return;
    pb = (zcal_point2 *)fz_box_new(&bb, n * sizeof *pb, 0, 0);
    pi = (zcal_point2 *)fz_box_new(&bi, n * sizeof *pi, 0, 0);
    memcpy(pb, board, n * sizeof *pb);
    memcpy(pi, image, n * sizeof *pi);
    memset(&hi, 0x6B, sizeof hi);
    snprintf(W.what, sizeof W.what, "add_view(n %u)", n);
    snap_take();
    st = zcal_calib_add_view(ses(), W.cfg.grid != NULL ? NULL : pb, pi, n, &hi);
    fuzz_check(fz_box_intact(&bb) && fz_box_intact(&bi), "add_view: wrote next to its points");
    fuzz_check(memcmp(pb, board, n * sizeof *pb) == 0 && memcmp(pi, image, n * sizeof *pi) == 0,
               "add_view changed its points");
    check_guards();
    fuzz_check(fz_documented(FZ_FN_ADD, st, 1), "add_view: status %s not documented", zcal_status_str(st));
    if (st == ZCAL_OK) {
        fz_check_info(&hi);
    } else {
        fuzz_check(snap_same(), "add_view refused (%s) but changed the session", zcal_status_str(st));
    }
    fz_box_free(&bb);
    fz_box_free(&bi);
}

/* ---- The session before the writes --------------------------------------- */

static int build(fz_in *in)
{
    uint8_t b;
    unsigned skew;
    uint32_t i, n;
    void *ws;
    memset(&W.cfg, 0, sizeof W.cfg);
    W.cfg.max_views = 1u + fz_u8(in) % FZ_MAXV;
    W.cfg.max_points = 4u + fz_u8(in) % (FZ_MAXP - 3u);
    b = fz_u8(in);
    W.cfg.image_width = 320u + 8u * b;
    W.cfg.image_height = 240u + 6u * b;
    if (fz_u8(in) & 1u) {
        W.grid.cols = 2u + fz_u8(in) % 4u;
        W.grid.rows = 2u + fz_u8(in) % 4u;
        W.grid.pitch = (zcal_real)fz_range(in, 0.5, 30.0);
        if (W.grid.cols * W.grid.rows > W.cfg.max_points) W.cfg.max_points = W.grid.cols * W.grid.rows;
        W.cfg.grid = &W.grid;
    }
    skew = fz_u8(in) % 8u; /* any alignment of the base */
    W.bytes = zcal_workspace_bytes(W.cfg.max_views, W.cfg.max_points, W.cfg.grid != NULL);
    ws = fz_box_new(&W.wbox, W.bytes, skew, fz_u8(in));
    W.snap = (unsigned char *)malloc(sizeof(zcal_calib) + W.bytes);
    if (W.snap == NULL) abort();
    if (zcal_calib_init(ses(), &W.cfg, ws, W.bytes) != ZCAL_OK) return 0;
    fz_scene_make(in, &W.cfg, &W.scene);
    n = fz_u8(in) % (W.cfg.max_views + 1u);
    for (i = 0; i < n; i++) {
        zcal_point2 board[FZ_MAXP], image[FZ_MAXP];
        const uint32_t k = fz_view_synth(in, &W.scene, board, image);
        if (k != 0u && zcal_calib_add_view(ses(), W.cfg.grid != NULL ? NULL : board, image, k, NULL) == ZCAL_OK) {
            W.added++;
        }
    }
    fz_options(in, &W.scene, &W.opt);
    b = fz_u8(in) % 4u;
    if (b == 1u || b == 3u) (void)zcal_calib_initialize(ses(), &W.opt, &(zcal_result){0});
    if (b == 2u) (void)zcal_calib_solve(ses(), &W.opt, &(zcal_result){0});
    if (b == 3u) (void)zcal_calib_refine(ses(), &W.opt, &(zcal_result){0});
    return 1;
}

static void round_calls(fz_in *in)
{
    static const fz_fn fns[3] = {FZ_FN_INITIALIZE, FZ_FN_REFINE, FZ_FN_SOLVE};
    const uint32_t writes = fz_u8(in) % (MAX_WRITES + 1u);
    uint32_t k;
    uint8_t c;
    for (k = 0; k < writes; k++) write_one(in);
    call_readers();
    c = fz_u8(in);
    if (c & 0x80u) fz_options(in, &W.scene, &W.opt);
    if (c % 4u != 3u) {
        call_est(fns[c % 4u], &W.opt);
        if (c & 0x40u) write_one(in); /* between calls too */
        call_readers();
    }
    if (c & 0x20u) call_add(in);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in;
    uint32_t r;
    fz_init(&in, data, size);
    memset(&W, 0, sizeof W);
    fz_on_fail = dump;
    (void)fz_box_new(&W.sbox, sizeof(zcal_calib), 0, 0);
    if (build(&in)) {
        for (r = 0; r < MAX_ROUNDS && in.at < in.n; r++) round_calls(&in);
    }
    fz_box_free(&W.sbox);
    fz_box_free(&W.wbox);
    free(W.snap);
    fz_on_fail = NULL;
    return 0;
}
