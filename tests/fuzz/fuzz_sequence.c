/* fuzz_sequence.c - libFuzzer harness for random sequences of session calls:
 * zcal_calib_init, add_view, initialize, refine, solve, view, point_outlier
 * and view_count, with arguments decoded from the input (configurations,
 * views and options sometimes invalid, NULL pointers, too small workspaces).
 *
 * Input layout (every byte optional, see fuzz_common.h):
 *   [4 bytes] fill of the two session structs and of the outputs,
 *   [config] the first zcal_calib_init (see decode_config),
 *   then up to MAX_OPS operations: [op byte] and its arguments; the op's
 *   low 4 bits choose the call (see run_op), the high bits a variant.
 *
 * Every call goes to session A and to a shadow session B. B holds the same
 * views, built by the same successful calls; when a call fails on A and
 * leaves A changed (an initialize, refine or solve that discarded its
 * estimate), B is rebuilt from scratch: zcal_calib_init and the same views.
 * Checked after every call (include/zcal.h and its session contract):
 *  - no byte changed outside the caller's objects: every object (sessions,
 *    workspaces, inputs, outputs) is a guarded exact-size allocation, and
 *    inputs (points, options, configuration) are unchanged;
 *  - the status is in the call's documented list, and A and B agree on it;
 *  - on failure the outputs are untouched and the session is byte-identical
 *    (struct and workspace), except that initialize / refine / solve may
 *    discard the estimate when they fail while computing: then A must act
 *    exactly like the fresh B from then on (same statuses, same bits), and
 *    view / point_outlier / refine return ZCAL_ERR_STATE until an
 *    initialize or solve succeeds;
 *  - a refusal on arguments or state (NULL, ARG, STATE, OPTIONS_MISMATCH,
 *    NONFINITE of an option, TOO_FEW_VIEWS from the view count,
 *    TOO_MANY_VIEWS) changes nothing, byte for byte;
 *    options outside their documented ranges are refused;
 *  - on success every output real is finite, the model of the options is
 *    imposed, and A's outputs equal B's bit for bit (memcmp);
 *  - view, point_outlier and view_count never change the session;
 *  - refine with ZCAL_FLAG_USE_GUESS returns OPTIONS_MISMATCH exactly when
 *    the estimate's initialize or solve was not given USE_GUESS with a guess
 *    equal in every value.
 * The workspaces of A and B are filled differently, so results must not
 * depend on what the workspace held before.
 */
#include <stdarg.h>

#include "fuzz_session.h"

#define MAX_OPS 16u
/* initialize / refine / solve calls per input (the rest are skipped): each
 * can cost milliseconds when solve tries its further starts */
#define MAX_EST 4u
#define TRACE_BYTES 4096u

/* What the harness knows of session A's stage. */
enum {
    ST_UNINIT,  /* never initialised: every call is refused */
    ST_VIEWS,   /* views only: view, point_outlier, refine give ZCAL_ERR_STATE */
    ST_EST,     /* an estimate from a successful initialize, refine or solve */
    ST_UNKNOWN  /* a view was added after an estimate: not ruled on by the header */
};

typedef struct fz_sess {
    fz_box sbox;          /* the zcal_calib */
    fz_box wbox;          /* its workspace (mem NULL before the first init) */
    unsigned char *snap;  /* struct + workspace bytes before a call */
    size_t snap_len;
} fz_sess;

typedef struct fz_view {
    uint32_t n;
    zcal_point2 board[FZ_MAXP];
    zcal_point2 image[FZ_MAXP];
} fz_view;

static struct {
    fz_sess a, b;
    int stage;
    zcal_calib_config cfg; /* of the live session; cfg.grid -> grid */
    zcal_grid grid;
    size_t ws_bytes;
    unsigned ws_skew;
    unsigned rebuilds;
    fz_scene scene;
    fz_view views[FZ_MAXV];
    uint32_t nviews;
    int from_guess;        /* the estimate started from start_guess */
    zcal_camera start_guess;
    zcal_options opt;      /* the last options decoded */
    int have_opt;
    unsigned char fill_out_a, fill_out_b;
    char trace[TRACE_BYTES];
    size_t tlen;
    int quiet; /* a probe: its calls are not traced one by one */
    unsigned est_calls;
} G;

static zcal_calib *sa(void) { return (zcal_calib *)fz_box_ptr(&G.a.sbox); }
static zcal_calib *sb(void) { return (zcal_calib *)fz_box_ptr(&G.b.sbox); }

/* ---- Trace of the calls, printed with a violation ---------------------- */

static void tracef(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void tracef(const char *fmt, ...)
{
    va_list ap;
    int k;
    if (G.quiet) return;
    if (G.tlen + 512u > TRACE_BYTES) { /* keep the later half */
        memmove(G.trace, G.trace + TRACE_BYTES / 2u, G.tlen - TRACE_BYTES / 2u);
        G.tlen -= TRACE_BYTES / 2u;
    }
    va_start(ap, fmt);
    k = vsnprintf(G.trace + G.tlen, TRACE_BYTES - G.tlen, fmt, ap);
    va_end(ap);
    if (k > 0) G.tlen += (size_t)k < TRACE_BYTES - G.tlen ? (size_t)k : TRACE_BYTES - G.tlen - 1u;
}

static void dump_trace(void)
{
    fprintf(stderr, "/* config: max_views %u max_points %u image %u x %u grid %s, %u views held, stage %d */\n",
            G.cfg.max_views, G.cfg.max_points, G.cfg.image_width, G.cfg.image_height,
            G.cfg.grid != NULL ? "yes" : "no", G.nviews, G.stage);
    fprintf(stderr, "calls (latest last):\n%.*s", (int)G.tlen, G.trace);
}

/* ---- Session snapshots -------------------------------------------------- */

static void snap_take(fz_sess *s)
{
    const size_t ws = s->wbox.mem != NULL ? s->wbox.size : 0u;
    s->snap_len = sizeof(zcal_calib) + ws;
    s->snap = (unsigned char *)realloc(s->snap, s->snap_len);
    if (s->snap == NULL) abort();
    memcpy(s->snap, fz_box_ptr(&s->sbox), sizeof(zcal_calib));
    if (ws != 0u) memcpy(s->snap + sizeof(zcal_calib), fz_box_ptr(&s->wbox), ws);
}

/* Struct and workspace byte-identical to the snapshot. */
static int snap_same(const fz_sess *s)
{
    const size_t ws = s->wbox.mem != NULL ? s->wbox.size : 0u;
    if (s->snap_len != sizeof(zcal_calib) + ws) return 0;
    if (memcmp(s->snap, fz_box_ptr(&s->sbox), sizeof(zcal_calib)) != 0) return 0;
    return ws == 0u || memcmp(s->snap + sizeof(zcal_calib), fz_box_ptr(&s->wbox), ws) == 0;
}

static void check_guards(const fz_sess *s, const char *what)
{
    fuzz_check(fz_box_intact(&s->sbox), "%s: wrote next to the session struct", what);
    fuzz_check(fz_box_intact(&s->wbox), "%s: wrote next to the workspace", what);
}

/* ---- Rebuilding the shadow ---------------------------------------------- */

static const zcal_point2 *view_board(const fz_view *v)
{
    return G.cfg.grid != NULL ? NULL : v->board;
}

/* B := a fresh session with A's configuration and views, in a new workspace
 * with another fill. */
static void rebuild_b(void)
{
    uint32_t i;
    zcal_status st;
    void *ws;
    G.rebuilds++;
    fz_box_free(&G.b.wbox);
    ws = fz_box_new(&G.b.wbox, G.ws_bytes, (G.ws_skew + 3u + G.rebuilds) % 8u,
                    (unsigned char)(0x5Au + 17u * G.rebuilds));
    st = zcal_calib_init(sb(), &G.cfg, ws, G.ws_bytes);
    fuzz_check(st == ZCAL_OK, "rebuild: init of the shadow %s", zcal_status_str(st));
    for (i = 0; i < G.nviews; i++) {
        st = zcal_calib_add_view(sb(), view_board(&G.views[i]), G.views[i].image, G.views[i].n, NULL);
        fuzz_check(st == ZCAL_OK, "rebuild: view %u accepted by A refused by a fresh session: %s", i,
                   zcal_status_str(st));
    }
    tracef("  (shadow rebuilt: fresh session, %u views)\n", G.nviews);
}

/* ---- view, point_outlier, view_count ------------------------------------- */

/* zcal_calib_view(i) on A and B. snap: check here that neither changed. */
static void call_view(uint32_t i, unsigned nulls, int snap)
{
    fz_box ba, bb;
    zcal_view_result *oa = (zcal_view_result *)fz_box_new(&ba, sizeof *oa, 0, G.fill_out_a);
    zcal_view_result *ob = (zcal_view_result *)fz_box_new(&bb, sizeof *ob, 0, G.fill_out_b);
    zcal_view_result oa0, ob0;
    zcal_status s1, s2;
    memcpy(&oa0, oa, sizeof oa0);
    memcpy(&ob0, ob, sizeof ob0);
    if (snap) {
        snap_take(&G.a);
        snap_take(&G.b);
    }
    s1 = zcal_calib_view((nulls & 1u) ? NULL : sa(), i, (nulls & 2u) ? NULL : oa);
    s2 = zcal_calib_view((nulls & 1u) ? NULL : sb(), i, (nulls & 2u) ? NULL : ob);
    tracef("view(%u)%s -> %s\n", i, nulls ? " NULL args" : "", zcal_status_str(s1));
    fuzz_check(fz_documented(FZ_FN_VIEW, s1, 0), "view: status %s not documented", zcal_status_str(s1));
    fuzz_check(s1 == s2, "view(%u): %s on A, %s on the shadow", i, zcal_status_str(s1), zcal_status_str(s2));
    fuzz_check(fz_box_intact(&ba) && fz_box_intact(&bb), "view: wrote next to the output");
    if (nulls != 0u) fuzz_check(s1 == ZCAL_ERR_NULL, "view with a NULL pointer: %s", zcal_status_str(s1));
    if (nulls == 0u && (G.stage == ST_UNINIT || G.stage == ST_VIEWS)) {
        fuzz_check(s1 == ZCAL_ERR_STATE, "view(%u) without an estimate: %s", i, zcal_status_str(s1));
    }
    if (nulls == 0u && G.stage == ST_EST) {
        fuzz_check(s1 == (i < G.nviews ? ZCAL_OK : ZCAL_ERR_ARG), "view(%u) of %u after an estimate: %s", i,
                   G.nviews, zcal_status_str(s1));
    }
    if (s1 == ZCAL_OK) {
        fz_check_view(oa, i);
        fuzz_check(oa->points == G.views[i].n, "view %u: %u points, %u added", i, oa->points, G.views[i].n);
        fuzz_check(memcmp(oa, ob, sizeof *oa) == 0, "view(%u): A and the shadow differ", i);
    } else {
        fuzz_check(memcmp(oa, &oa0, sizeof oa0) == 0 && memcmp(ob, &ob0, sizeof ob0) == 0,
                   "view(%u): output written on %s", i, zcal_status_str(s1));
    }
    if (snap) {
        fuzz_check(snap_same(&G.a) && snap_same(&G.b), "view(%u) changed the session", i);
        check_guards(&G.a, "view");
        check_guards(&G.b, "view");
    }
    fz_box_free(&ba);
    fz_box_free(&bb);
}

static void call_outlier(uint32_t i, uint32_t j, unsigned nulls, int snap)
{
    fz_box ba, bb;
    int *oa = (int *)fz_box_new(&ba, sizeof *oa, 0, G.fill_out_a);
    int *ob = (int *)fz_box_new(&bb, sizeof *ob, 0, G.fill_out_b);
    const int oa0 = *oa, ob0 = *ob;
    zcal_status s1, s2;
    if (snap) {
        snap_take(&G.a);
        snap_take(&G.b);
    }
    s1 = zcal_calib_point_outlier((nulls & 1u) ? NULL : sa(), i, j, (nulls & 2u) ? NULL : oa);
    s2 = zcal_calib_point_outlier((nulls & 1u) ? NULL : sb(), i, j, (nulls & 2u) ? NULL : ob);
    tracef("point_outlier(%u, %u)%s -> %s\n", i, j, nulls ? " NULL args" : "", zcal_status_str(s1));
    fuzz_check(fz_documented(FZ_FN_OUTLIER, s1, 0), "point_outlier: status %s not documented",
               zcal_status_str(s1));
    fuzz_check(s1 == s2, "point_outlier(%u, %u): %s on A, %s on the shadow", i, j, zcal_status_str(s1),
               zcal_status_str(s2));
    fuzz_check(fz_box_intact(&ba) && fz_box_intact(&bb), "point_outlier: wrote next to the output");
    if (nulls != 0u) fuzz_check(s1 == ZCAL_ERR_NULL, "point_outlier with a NULL pointer: %s", zcal_status_str(s1));
    if (nulls == 0u && (G.stage == ST_UNINIT || G.stage == ST_VIEWS)) {
        fuzz_check(s1 == ZCAL_ERR_STATE, "point_outlier without an estimate: %s", zcal_status_str(s1));
    }
    if (nulls == 0u && G.stage == ST_EST) {
        const int in = i < G.nviews && j < G.views[i].n;
        fuzz_check(s1 == (in ? ZCAL_OK : ZCAL_ERR_ARG), "point_outlier(%u, %u) after an estimate: %s", i, j,
                   zcal_status_str(s1));
    }
    if (s1 == ZCAL_OK) {
        fuzz_check(*oa == 0 || *oa == 1, "point_outlier: %d", *oa);
        fuzz_check(*oa == *ob, "point_outlier(%u, %u): %d on A, %d on the shadow", i, j, *oa, *ob);
    } else {
        fuzz_check(*oa == oa0 && *ob == ob0, "point_outlier: output written on %s", zcal_status_str(s1));
    }
    if (snap) {
        fuzz_check(snap_same(&G.a) && snap_same(&G.b), "point_outlier(%u, %u) changed the session", i, j);
        check_guards(&G.a, "point_outlier");
        check_guards(&G.b, "point_outlier");
    }
    fz_box_free(&ba);
    fz_box_free(&bb);
}

static void call_view_count(int null_s)
{
    uint32_t ca, cb;
    snap_take(&G.a);
    ca = zcal_calib_view_count(null_s ? NULL : sa());
    cb = zcal_calib_view_count(null_s ? NULL : sb());
    tracef("view_count%s -> %u\n", null_s ? "(NULL)" : "", ca);
    fuzz_check(snap_same(&G.a), "view_count changed the session");
    fuzz_check(ca == cb, "view_count: %u on A, %u on the shadow", ca, cb);
    fuzz_check(ca == ((null_s || G.stage == ST_UNINIT) ? 0u : G.nviews), "view_count %u, %u views held", ca,
               G.nviews);
}

/* Every view and point result of A against B; the sessions unchanged. */
static void probe_all(void)
{
    uint32_t i, j;
    snap_take(&G.a);
    snap_take(&G.b);
    G.quiet = 1;
    for (i = 0; i <= G.nviews; i++) {
        call_view(i, 0u, 0);
        if (G.stage != ST_EST && i > 0u) continue;
        for (j = 0; j <= (i < G.nviews ? G.views[i].n : 0u); j++) call_outlier(i, j, 0u, 0);
    }
    G.quiet = 0;
    tracef("  (probe: every view and point result of A and the shadow compared)\n");
    fuzz_check(snap_same(&G.a) && snap_same(&G.b), "view / point_outlier changed the session");
}

/* ---- initialize, refine, solve -------------------------------------------- */

static zcal_status call_est(fz_fn fn, zcal_calib *s, const zcal_options *o, zcal_result *r)
{
    switch (fn) {
    case FZ_FN_INITIALIZE: return zcal_calib_initialize(s, o, r);
    case FZ_FN_REFINE: return zcal_calib_refine(s, o, r);
    default: return zcal_calib_solve(s, o, r);
    }
}

/* Is refine's guess the one the estimate's initialize or solve was given?
 * "Equal in every value" (valid_radius aside): 1 the same bytes, -1 equal
 * values in other bytes (+0 and -0), 0 different. */
static int same_guess(const zcal_camera *a, const zcal_camera *b)
{
    const zcal_real va[10] = {a->fx, a->fy, a->cx, a->cy, a->skew, a->dist[0], a->dist[1], a->dist[2], a->dist[3],
                              a->dist[4]};
    const zcal_real vb[10] = {b->fx, b->fy, b->cx, b->cy, b->skew, b->dist[0], b->dist[1], b->dist[2], b->dist[3],
                              b->dist[4]};
    int k;
    if (memcmp(va, vb, sizeof va) == 0) return 1;
    for (k = 0; k < 10; k++) {
        if (!(va[k] == vb[k])) return 0;
    }
    return -1;
}

/* The refusals the call must give, from what the header documents: must is
 * set when one is certain; st lists every status it may then return (the
 * order of the checks is not documented). */
typedef struct refusal {
    int must;
    int n;
    zcal_status st[12];
} refusal;

static void refusal_add(refusal *r, zcal_status st, int must)
{
    r->st[r->n++] = st;
    r->must |= must;
}

static void expect_refusals(fz_fn fn, const zcal_options *o, unsigned nulls, unsigned verdict, refusal *r)
{
    const int guess_refine = fn == FZ_FN_REFINE && (o->flags & ZCAL_FLAG_USE_GUESS) != 0u;
    memset(r, 0, sizeof *r);
    refusal_add(r, ZCAL_ERR_NULL, nulls != 0u);
    refusal_add(r, ZCAL_ERR_STATE, G.stage == ST_UNINIT || (fn == FZ_FN_REFINE && G.stage == ST_VIEWS));
    if (fn == FZ_FN_REFINE && G.stage == ST_UNKNOWN) refusal_add(r, ZCAL_ERR_STATE, 0);
    refusal_add(r, ZCAL_ERR_ARG, (verdict & FZ_OPT_ARG) != 0u);
    refusal_add(r, ZCAL_ERR_NONFINITE, (verdict & FZ_OPT_NONFINITE) != 0u);
    if ((verdict & FZ_OPT_EDGE) != 0u) { /* a value the header does not rule on */
        refusal_add(r, ZCAL_ERR_ARG, 0);
        refusal_add(r, ZCAL_ERR_NONFINITE, 0);
    }
    refusal_add(r, ZCAL_ERR_TOO_FEW_VIEWS, fn != FZ_FN_REFINE && G.nviews == 0u);
    if (G.nviews < fz_min_views(o)) refusal_add(r, ZCAL_ERR_TOO_FEW_VIEWS, 0);
    if (guess_refine && (G.stage == ST_EST || G.stage == ST_UNKNOWN)) {
        refusal_add(r, ZCAL_ERR_OPTIONS_MISMATCH,
                    G.stage == ST_EST && (!G.from_guess || same_guess(&o->guess, &G.start_guess) == 0));
    }
}

/* A failure that is a refusal at entry: the session must be unchanged. */
static int entry_refusal(zcal_status st, const zcal_options *o, unsigned verdict)
{
    return st == ZCAL_ERR_NULL || st == ZCAL_ERR_ARG || st == ZCAL_ERR_STATE || st == ZCAL_ERR_CORRUPT ||
           st == ZCAL_ERR_OPTIONS_MISMATCH || (st == ZCAL_ERR_NONFINITE && (verdict & FZ_OPT_NONFINITE) != 0u) ||
           (st == ZCAL_ERR_TOO_FEW_VIEWS && G.nviews < fz_min_views(o));
}

static void est_success(fz_fn fn, const zcal_options *o, const zcal_result *ra, const zcal_result *rb)
{
    const char *name = fz_fn_name[fn];
    fz_check_result(ra, o, G.cfg.image_width, G.cfg.image_height, name);
    fuzz_check(memcmp(ra, rb, sizeof *ra) == 0, "%s: the results of A and the shadow differ", name);
    if ((o->flags & ZCAL_FLAG_USE_GUESS) != 0u && fn == FZ_FN_INITIALIZE) {
        fuzz_check(ra->init == ZCAL_INIT_GUESS, "initialize with USE_GUESS: init %s", zcal_init_str(ra->init));
    }
    if (fn != FZ_FN_REFINE) { /* refine's USE_GUESS: this guess, whichever start won */
        G.from_guess = (o->flags & ZCAL_FLAG_USE_GUESS) != 0u;
        G.start_guess = o->guess;
    }
    if (fn == FZ_FN_REFINE && (o->flags & ZCAL_FLAG_USE_GUESS) != 0u) {
        fuzz_check(G.from_guess && same_guess(&o->guess, &G.start_guess) != 0,
                   "refine with USE_GUESS accepted a guess the estimate did not start from");
    }
    G.stage = ST_EST;
    probe_all();
}

static void est_failure(fz_fn fn, zcal_status st, const zcal_options *o, unsigned verdict)
{
    const char *name = fz_fn_name[fn];
    const int ca = !snap_same(&G.a), cb = !snap_same(&G.b);
    if (entry_refusal(st, o, verdict)) {
        fuzz_check(!ca && !cb, "%s refused with %s but changed the session (%s)", name, zcal_status_str(st),
                   ca ? "A" : "shadow");
    }
    if (fn == FZ_FN_REFINE && st == ZCAL_ERR_OPTIONS_MISMATCH) {
        fuzz_check(G.stage == ST_EST && (o->flags & ZCAL_FLAG_USE_GUESS) != 0u &&
                       (!G.from_guess || same_guess(&o->guess, &G.start_guess) == 0),
                   "refine: OPTIONS_MISMATCH for the guess the estimate was made with");
    }
    if (!ca && !cb) {
        /* nothing changed: a refusal, or a failure before any estimate */
        /* refine counts the views robust mode has not rejected: too few of
         * them is a refusal at entry the harness cannot predict */
        fuzz_check(entry_refusal(st, o, verdict) || (st == ZCAL_ERR_NONFINITE && (verdict & FZ_OPT_EDGE) != 0u) ||
                       (fn == FZ_FN_REFINE && st == ZCAL_ERR_TOO_FEW_VIEWS) || G.stage != ST_EST,
                   "%s failed with %s while computing and kept the estimate", name, zcal_status_str(st));
        return;
    }
    /* the estimate was discarded: A is now a fresh session holding its views */
    G.stage = ST_VIEWS;
    G.from_guess = 0;
    rebuild_b();
    probe_all();
}

static void call_estimate(fz_fn fn, const zcal_options *opt, unsigned nulls)
{
    const char *name = fz_fn_name[fn];
    fz_box bo, ba, bb;
    zcal_options *o = (zcal_options *)fz_box_new(&bo, sizeof *o, 0, 0);
    zcal_result *ra = (zcal_result *)fz_box_new(&ba, sizeof *ra, 0, G.fill_out_a);
    zcal_result *rb = (zcal_result *)fz_box_new(&bb, sizeof *rb, 0, G.fill_out_b);
    zcal_result ra0, rb0;
    const unsigned verdict = fz_options_verdict(opt);
    refusal ex;
    zcal_status s1, s2;
    int k;
    memcpy(o, opt, sizeof *o);
    memcpy(&ra0, ra, sizeof ra0);
    memcpy(&rb0, rb, sizeof rb0);
    expect_refusals(fn, o, nulls, verdict, &ex);
    snap_take(&G.a);
    snap_take(&G.b);
    s1 = call_est(fn, (nulls & 1u) ? NULL : sa(), (nulls & 2u) ? NULL : o, (nulls & 4u) ? NULL : ra);
    fuzz_check(memcmp(o, opt, sizeof *o) == 0, "%s changed the options", name);
    /* The shadow gets the call too, unless it failed on A while computing
     * (A changed): then the shadow is rebuilt instead (est_failure). */
    s2 = s1;
    if (s1 == ZCAL_OK || snap_same(&G.a)) {
        s2 = call_est(fn, (nulls & 1u) ? NULL : sb(), (nulls & 2u) ? NULL : o, (nulls & 4u) ? NULL : rb);
    }
    tracef("%s(dist %d flags 0x%x iter %u robust %g/%u guess fx %g)%s -> %s\n", name, (int)o->dist,
           (unsigned)o->flags, o->max_iterations, (double)o->robust_k, o->robust_rounds, (double)o->guess.fx,
           nulls ? " NULL args" : "", zcal_status_str(s1));
    fuzz_check(fz_box_intact(&bo) && fz_box_intact(&ba) && fz_box_intact(&bb), "%s: wrote next to its arguments",
               name);
    check_guards(&G.a, name);
    check_guards(&G.b, name);
    fuzz_check(fz_documented(fn, s1, 0), "%s: status %s not documented", name, zcal_status_str(s1));
    fuzz_check(s1 == s2, "%s: %s on A, %s on the shadow", name, zcal_status_str(s1), zcal_status_str(s2));
    if (nulls != 0u) fuzz_check(s1 == ZCAL_ERR_NULL, "%s with a NULL pointer: %s", name, zcal_status_str(s1));
    if (ex.must) {
        int found = 0;
        for (k = 0; k < ex.n; k++) found |= (s1 == ex.st[k]);
        fuzz_check(found, "%s: %s, expected a refusal on its arguments or the state", name, zcal_status_str(s1));
    }
    if (s1 == ZCAL_OK) {
        tracef("  (result: init %s, starts %u, rms %g, stop %s)\n", zcal_init_str(ra->init), ra->starts,
               (double)ra->rms, zcal_stop_str(ra->stop));
        est_success(fn, o, ra, rb);
    } else {
        fuzz_check(memcmp(ra, &ra0, sizeof ra0) == 0 && memcmp(rb, &rb0, sizeof rb0) == 0,
                   "%s: result written on %s", name, zcal_status_str(s1));
        if (nulls & 1u) {
            fuzz_check(snap_same(&G.a) && snap_same(&G.b), "%s(NULL session) changed a session", name);
        } else {
            est_failure(fn, s1, o, verdict);
        }
    }
    fz_box_free(&bo);
    fz_box_free(&ba);
    fz_box_free(&bb);
}

/* ---- add_view ------------------------------------------------------------- */

/* A view to add: synthetic, or spoiled in one of several ways. */
typedef struct add_args {
    zcal_point2 board[FZ_MAXP + 4u];
    zcal_point2 image[FZ_MAXP + 4u];
    uint32_t n;
    int board_null, image_null, board_in_grid;
    int clean; /* an unspoiled synthetic view */
} add_args;

static void raw_points(fz_in *in, add_args *a, uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; i++) {
        a->board[i].x = fz_real(in);
        a->board[i].y = fz_real(in);
        a->image[i].x = fz_real(in);
        a->image[i].y = fz_real(in);
    }
    a->n = n;
}

static void spoil(fz_in *in, add_args *a, uint8_t how)
{
    const uint32_t mp = G.cfg.max_points, n = a->n;
    const uint32_t k = n > 0u ? fz_u8(in) % n : 0u, m = n > 0u ? fz_u8(in) % n : 0u;
    const zcal_real w = (zcal_real)G.cfg.image_width, h = (zcal_real)G.cfg.image_height;
    uint32_t i;
    switch (how % 12u) {
    case 0: { /* one wild coordinate */
        zcal_real *slot[4] = {&a->board[k].x, &a->board[k].y, &a->image[k].x, &a->image[k].y};
        if (n > 0u) *slot[fz_u8(in) % 4u] = fz_real(in);
        break;
    }
    case 1: /* two points coincide */
        if (n > 0u) {
            a->image[k] = a->image[m];
            a->board[k] = a->board[m];
        }
        break;
    case 2: /* board points on a line */
        for (i = 0; i < n; i++) a->board[i].y = a->board[0].y;
        break;
    case 3: /* image points on a line: edge-on */
        for (i = 0; i < n; i++) a->image[i].y = a->image[0].y;
        break;
    case 4: /* one point just outside the image, or exactly on its border */
        if (n > 0u) {
            const uint8_t b = fz_u8(in);
            zcal_real *c = (b & 1u) ? &a->image[k].x : &a->image[k].y;
            const zcal_real lim = (b & 2u) ? (zcal_real)-0.5 : ((b & 1u) ? w : h) - (zcal_real)0.5;
            *c = (b & 4u) ? lim : lim + ((b & 2u) ? -1 : 1) * (zcal_real)fz_range(in, 1e-3, 2.0);
        }
        break;
    case 5: /* a special value */
        if (n > 0u) a->image[k].x = fz_special(fz_u8(in));
        break;
    case 6: { /* a count out of range */
        static const uint32_t counts[4] = {0u, 3u, 1u, 2u};
        const uint8_t b = fz_u8(in);
        if (b & 4u) {
            raw_points(in, a, mp + 1u + b % 3u); /* more than max_points */
        } else {
            a->n = counts[b % 4u] < n ? counts[b % 4u] : n;
        }
        break;
    }
    case 7: a->image_null = 1; break;
    case 8:
        if (G.cfg.grid != NULL) a->board_in_grid = 1;
        else a->board_null = 1;
        break;
    case 9: /* fewer points: a grid view of the wrong size, a partial board */
        if (n > 4u) a->n = 4u + fz_u8(in) % (n - 4u);
        break;
    case 10: raw_points(in, a, 4u + fz_u8(in) % (mp - 3u)); break;
    default: /* all points the same */
        for (i = 0; i < n; i++) a->image[i] = a->image[0];
        break;
    }
}

/* Does the header say this view must be refused? */
static int add_must_fail(const add_args *a)
{
    return G.stage == ST_UNINIT || a->image_null || a->board_null || a->board_in_grid || a->n < 4u ||
           a->n > G.cfg.max_points || G.nviews >= G.cfg.max_views ||
           (G.cfg.grid != NULL && a->n != G.cfg.grid->cols * G.cfg.grid->rows);
}

static void call_add(const add_args *a, unsigned nulls, int with_info)
{
    fz_box bb, bi, ia, ib;
    const size_t pts = (a->n > 0u ? a->n : 1u) * sizeof(zcal_point2);
    zcal_point2 *board = (zcal_point2 *)fz_box_new(&bb, pts, 0, 0);
    zcal_point2 *image = (zcal_point2 *)fz_box_new(&bi, pts, 0, 0);
    zcal_homography_info *ha = (zcal_homography_info *)fz_box_new(&ia, sizeof *ha, 0, G.fill_out_a);
    zcal_homography_info *hb = (zcal_homography_info *)fz_box_new(&ib, sizeof *hb, 0, G.fill_out_b);
    const zcal_point2 *pb = NULL, *pi = image;
    zcal_homography_info ha0, hb0;
    zcal_status s1, s2;
    memcpy(board, a->board, a->n * sizeof(zcal_point2));
    memcpy(image, a->image, a->n * sizeof(zcal_point2));
    memcpy(&ha0, ha, sizeof ha0);
    memcpy(&hb0, hb, sizeof hb0);
    if ((G.cfg.grid == NULL && !a->board_null) || a->board_in_grid) pb = board;
    if (a->image_null) pi = NULL;
    snap_take(&G.a);
    snap_take(&G.b);
    s1 = zcal_calib_add_view((nulls & 1u) ? NULL : sa(), pb, pi, a->n, with_info ? ha : NULL);
    fuzz_check(memcmp(board, a->board, a->n * sizeof(zcal_point2)) == 0 &&
                   memcmp(image, a->image, a->n * sizeof(zcal_point2)) == 0,
               "add_view changed its points");
    s2 = zcal_calib_add_view((nulls & 1u) ? NULL : sb(), pb, pi, a->n, with_info ? hb : NULL);
    tracef("add_view(n %u%s%s%s) -> %s\n", a->n, pb == NULL ? ", board NULL" : "", pi == NULL ? ", image NULL" : "",
           (nulls & 1u) ? ", session NULL" : "", zcal_status_str(s1));
    fuzz_check(fz_box_intact(&bb) && fz_box_intact(&bi) && fz_box_intact(&ia) && fz_box_intact(&ib),
               "add_view: wrote next to its arguments");
    check_guards(&G.a, "add_view");
    check_guards(&G.b, "add_view");
    fuzz_check(fz_documented(FZ_FN_ADD, s1, 0), "add_view: status %s not documented", zcal_status_str(s1));
    fuzz_check(s1 == s2, "add_view: %s on A, %s on the shadow", zcal_status_str(s1), zcal_status_str(s2));
    if (nulls != 0u) fuzz_check(s1 == ZCAL_ERR_NULL, "add_view(NULL session): %s", zcal_status_str(s1));
    if (add_must_fail(a)) fuzz_check(s1 != ZCAL_OK, "add_view: ok for a view the header refuses");
    if (nulls == 0u && G.stage != ST_UNINIT && a->clean && a->n <= G.cfg.max_points && G.nviews >= G.cfg.max_views) {
        fuzz_check(s1 == ZCAL_ERR_TOO_MANY_VIEWS, "add_view to a full session: %s", zcal_status_str(s1));
    }
    if (s1 == ZCAL_OK) {
        fz_view *v = &G.views[G.nviews++];
        if (with_info) {
            fz_check_info(ha);
            fuzz_check(memcmp(ha, hb, sizeof *ha) == 0, "add_view: info of A and the shadow differ");
        }
        v->n = a->n;
        memcpy(v->board, a->board, a->n * sizeof(zcal_point2));
        memcpy(v->image, a->image, a->n * sizeof(zcal_point2));
        if (G.stage == ST_EST) G.stage = ST_UNKNOWN;
    } else {
        fuzz_check(snap_same(&G.a) && snap_same(&G.b), "add_view refused (%s) but changed the session",
                   zcal_status_str(s1));
        fuzz_check(memcmp(ha, &ha0, sizeof ha0) == 0 && memcmp(hb, &hb0, sizeof hb0) == 0,
                   "add_view: info written on %s", zcal_status_str(s1));
    }
    fz_box_free(&bb);
    fz_box_free(&bi);
    fz_box_free(&ia);
    fz_box_free(&ib);
}

static void op_add(fz_in *in, uint8_t variant, unsigned nulls)
{
    add_args a;
    memset(&a, 0, sizeof a);
    if (G.stage == ST_UNINIT) {
        raw_points(in, &a, 4u + fz_u8(in) % 8u);
    } else {
        a.n = fz_view_synth(in, &G.scene, a.board, a.image);
        a.clean = a.n != 0u && variant < 8u;
        if (a.n == 0u) raw_points(in, &a, 4u + fz_u8(in) % (G.cfg.max_points - 3u));
        if (variant >= 8u) spoil(in, &a, fz_u8(in));
    }
    call_add(&a, nulls, (variant & 1u) != 0u);
}

/* ---- init ------------------------------------------------------------------- */

/* A configuration: mostly small and valid, sometimes out of its documented
 * ranges. *verdict: 0 valid, FZ_OPT_ARG / FZ_OPT_NONFINITE documented as
 * refused, FZ_OPT_EDGE not ruled on (grid sizes, pitch <= 0). */
static void decode_config(fz_in *in, zcal_calib_config *c, zcal_grid *g, unsigned *verdict)
{
    static const uint32_t bad_views[4] = {0u, 65536u, 0xFFFFFFFFu, 65535u};
    static const uint32_t bad_points[4] = {0u, 3u, 65536u, 65535u};
    static const uint32_t bad_size[4] = {0u, 1u, ZCAL_MAX_IMAGE_SIZE, ZCAL_MAX_IMAGE_SIZE + 1u};
    uint8_t b;
    memset(c, 0, sizeof *c);
    b = fz_u8(in);
    c->max_views = b < 240u ? 1u + b % FZ_MAXV : bad_views[b % 4u];
    b = fz_u8(in);
    c->max_points = b < 240u ? 4u + b % (FZ_MAXP - 3u) : bad_points[b % 4u];
    b = fz_u8(in);
    c->image_width = b < 240u ? 64u + 8u * b : bad_size[b % 4u];
    b = fz_u8(in);
    c->image_height = b < 240u ? 48u + 6u * b : bad_size[b % 4u];
    b = fz_u8(in);
    if (b & 1u) {
        g->cols = 2u + fz_u8(in) % 4u;
        g->rows = 2u + fz_u8(in) % 4u;
        g->pitch = (zcal_real)fz_range(in, 0.5, 30.0);
        if (b >= 224u) { /* out of range */
            switch (b % 4u) {
            case 1: g->cols = fz_u8(in) % 2u; break;
            case 3: g->pitch = fz_special(fz_u8(in)); break;
            default: g->rows = 1u + fz_u8(in) % 2u * 30u; break;
            }
        }
        c->grid = g;
    }
    *verdict = 0;
    if (c->max_views < 1u || c->max_views > ZCAL_MAX_VIEWS || c->max_points < 4u ||
        c->max_points > ZCAL_MAX_POINTS_PER_VIEW || c->image_width < 1u || c->image_width > ZCAL_MAX_IMAGE_SIZE ||
        c->image_height < 1u || c->image_height > ZCAL_MAX_IMAGE_SIZE) {
        *verdict |= FZ_OPT_ARG;
    }
    if (c->grid != NULL && !fz_finite(g->pitch)) *verdict |= FZ_OPT_NONFINITE;
    if (c->grid != NULL && (g->cols < 2u || g->rows < 2u || !(g->pitch > 0) ||
                            (uint64_t)g->cols * g->rows > c->max_points)) {
        *verdict |= FZ_OPT_EDGE;
    }
}

static int all_bytes(const unsigned char *p, size_t n, unsigned char v)
{
    size_t k;
    for (k = 0; k < n; k++) {
        if (p[k] != v) return 0;
    }
    return 1;
}

/* zcal_calib_init on A with a new configuration (and on B when it succeeds). */
static void op_init(fz_in *in, unsigned nulls)
{
    fz_box bc, bg, bw;
    zcal_calib_config *c = (zcal_calib_config *)fz_box_new(&bc, sizeof *c, 0, 0);
    zcal_grid *g = (zcal_grid *)fz_box_new(&bg, sizeof *g, 0, 0);
    zcal_calib_config c0;
    zcal_grid g0;
    unsigned verdict, skew;
    size_t need, bytes;
    unsigned char fill;
    uint8_t b;
    zcal_status st;
    void *ws;
    decode_config(in, c, g, &verdict);
    if (c->grid != NULL) c->grid = g;
    memcpy(&c0, c, sizeof c0);
    memcpy(&g0, g, sizeof g0);
    need = zcal_workspace_bytes(c->max_views, c->max_points, c->grid != NULL);
    b = fz_u8(in);
    bytes = need;
    if (need == 0u || need > (1u << 20)) bytes = 64u + b; /* nothing usable, or too large to give */
    else if (b >= 248u) bytes = need - 1u - (b - 248u) % 4u * 13u; /* short */
    else if (b >= 200u) bytes = need + (b - 200u);
    skew = fz_u8(in) % 8u;
    fill = fz_u8(in);
    ws = fz_box_new(&bw, bytes, skew, fill);
    snap_take(&G.a);
    st = zcal_calib_init((nulls & 1u) ? NULL : sa(), (nulls & 2u) ? NULL : c, (nulls & 4u) ? NULL : ws, bytes);
    tracef("init(max_views %u max_points %u image %u x %u grid %s, %zu of %zu bytes)%s -> %s\n", c->max_views,
           c->max_points, c->image_width, c->image_height, c->grid ? "yes" : "no", bytes, need,
           nulls ? " NULL args" : "", zcal_status_str(st));
    fuzz_check(memcmp(c, &c0, sizeof c0) == 0 && memcmp(g, &g0, sizeof g0) == 0, "init changed its configuration");
    fuzz_check(fz_box_intact(&bc) && fz_box_intact(&bg) && fz_box_intact(&bw), "init: wrote next to its arguments");
    check_guards(&G.a, "init");
    fuzz_check(fz_documented(FZ_FN_INIT, st, 0), "init: status %s not documented", zcal_status_str(st));
    if (nulls != 0u) fuzz_check(st == ZCAL_ERR_NULL, "init with a NULL pointer: %s", zcal_status_str(st));
    if ((verdict & (FZ_OPT_ARG | FZ_OPT_NONFINITE)) != 0u) {
        fuzz_check(st == ZCAL_ERR_NULL || st == ZCAL_ERR_ARG || st == ZCAL_ERR_NONFINITE ||
                       ((verdict & FZ_OPT_EDGE) != 0u && st == ZCAL_ERR_WORKSPACE_TOO_SMALL),
                   "init: configuration out of range, %s", zcal_status_str(st));
    } else if (nulls == 0u && verdict == 0u) {
        fuzz_check(st == (bytes < need ? ZCAL_ERR_WORKSPACE_TOO_SMALL : ZCAL_OK),
                   "init: valid configuration, %zu of %zu bytes: %s", bytes, need, zcal_status_str(st));
    }
    if (st != ZCAL_OK) {
        fuzz_check(snap_same(&G.a), "init refused (%s) but changed the session", zcal_status_str(st));
        fz_box_unpoison(&bw);
        fuzz_check(all_bytes(ws, bytes, fill), "init refused (%s) but wrote the workspace", zcal_status_str(st));
        fz_box_free(&bw);
    } else {
        fz_box_free(&G.a.wbox);
        G.a.wbox = bw;
        G.cfg = *c;
        G.grid = *g;
        if (G.cfg.grid != NULL) G.cfg.grid = &G.grid;
        G.ws_bytes = bytes;
        G.ws_skew = skew;
        G.nviews = 0;
        G.stage = ST_VIEWS;
        G.from_guess = 0;
        fz_scene_make(in, &G.cfg, &G.scene);
        rebuild_b();
    }
    fz_box_free(&bc);
    fz_box_free(&bg);
}

/* ---- The operations ------------------------------------------------------ */

/* The options of an estimate call: new, the last ones, or the last ones
 * with one flag or the model changed (refine's own options). */
static void pick_options(fz_in *in, uint8_t variant, zcal_options *o)
{
    if (!G.have_opt || (variant & 1u) != 0u) {
        fz_options(in, &G.scene, &G.opt);
        G.have_opt = 1;
    }
    *o = G.opt;
    if ((variant & 2u) != 0u) {
        const uint8_t b = fz_u8(in);
        if (b & 1u) o->flags ^= 1u << (b / 2u % 6u);
        else o->dist = fz_models[b / 2u % 5u];
    }
}

/* An estimate call, if the input has not used up its MAX_EST. */
static void op_estimate(fz_in *in, fz_fn fn, uint8_t variant, unsigned nulls)
{
    zcal_options o;
    pick_options(in, variant, &o);
    if (nulls != 0u) nulls = 1u + fz_u8(in) % 7u;
    if (nulls == 0u && ++G.est_calls > MAX_EST) return;
    call_estimate(fn, &o, nulls);
}

/* The pointer arguments to pass as NULL: bit 0 the session, 1 and 2 the next ones. */
static unsigned pick_nulls(fz_in *in)
{
    const uint8_t b = fz_u8(in);
    return 1u + b % 7u;
}

static void run_op(fz_in *in, uint8_t op)
{
    const uint8_t kind = op & 15u, variant = op >> 4;
    const uint32_t nv = G.nviews + 1u;
    switch (kind) {
    case 0: case 1: case 2: case 3: op_add(in, variant, 0u); break;
    case 4: op_add(in, (uint8_t)(variant | 8u), 0u); break;
    case 5: case 6: op_estimate(in, FZ_FN_INITIALIZE, variant, 0u); break;
    case 7: case 8: op_estimate(in, FZ_FN_REFINE, variant, 0u); break;
    case 9: case 10: op_estimate(in, FZ_FN_SOLVE, variant, 0u); break;
    case 11: call_view(fz_u8(in) % (nv + 1u), 0u, 1); break;
    case 12: {
        const uint32_t i = fz_u8(in) % (nv + 1u);
        const uint32_t np = (i < G.nviews ? G.views[i].n : 4u) + 2u;
        call_outlier(i, fz_u8(in) % np, 0u, 1);
        break;
    }
    case 13: call_view_count(variant == 15u); break;
    case 14: op_init(in, variant >= 14u ? pick_nulls(in) : 0u); break;
    default: /* NULL pointers */
        switch (variant % 6u) {
        case 0: op_add(in, 0u, 1u); break;
        case 1: op_estimate(in, FZ_FN_INITIALIZE, 0u, 1u); break;
        case 2: op_estimate(in, FZ_FN_REFINE, 0u, 1u); break;
        case 3: op_estimate(in, FZ_FN_SOLVE, 0u, 1u); break;
        case 4: call_view(0u, 1u + fz_u8(in) % 3u, 1); break;
        default: call_outlier(0u, 0u, 1u + fz_u8(in) % 3u, 1); break;
        }
        break;
    }
    /* the count of views held, after every call */
    fuzz_check(zcal_calib_view_count(sa()) == (G.stage == ST_UNINIT ? 0u : G.nviews),
               "view_count %u, %u views held", zcal_calib_view_count(sa()), G.nviews);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in;
    uint32_t k;
    unsigned char fa, fb;
    fz_init(&in, data, size);
    memset(&G, 0, sizeof G);
    fz_on_fail = dump_trace;
    fa = fz_u8(&in);
    fb = fz_u8(&in);
    G.fill_out_a = fz_u8(&in);
    G.fill_out_b = (unsigned char)(G.fill_out_a ^ 0xFFu ^ fz_u8(&in));
    if (G.fill_out_b == G.fill_out_a) G.fill_out_b ^= 0x55u; /* so that an unwritten byte shows */
    (void)fz_box_new(&G.a.sbox, sizeof(zcal_calib), 0, fa);
    (void)fz_box_new(&G.b.sbox, sizeof(zcal_calib), 0, fb);
    G.stage = ST_UNINIT;
    op_init(&in, 0u);
    for (k = 0; k < MAX_OPS && in.at < in.n; k++) run_op(&in, fz_u8(&in));
#ifdef FZ_TRACE /* build with -DFZ_TRACE to see the calls of an input */
    dump_trace();
#endif
    fz_box_free(&G.a.sbox);
    fz_box_free(&G.b.sbox);
    fz_box_free(&G.a.wbox);
    fz_box_free(&G.b.wbox);
    free(G.a.snap);
    free(G.b.snap);
    fz_on_fail = NULL;
    return 0;
}
