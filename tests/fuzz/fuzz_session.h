/* fuzz_session.h - helpers of the session harnesses (fuzz_sequence.c,
 * fuzz_workspace.c): guarded allocations, the documented statuses of each
 * session call, checks of what a successful call returns, synthetic views
 * and options decoded from the input.
 *
 * Guarded allocation ("box"): one heap block of exactly
 *   [FZ_GUARD + skew guard bytes][object][FZ_GUARD guard bytes],
 * the guards filled with a pattern and poisoned for ASan, so that any access
 * just outside the object is a sanitizer report and any write is also seen
 * by fz_box_intact(); farther out, the allocator's own redzone follows.
 */
#ifndef ZCAL_FUZZ_SESSION_H
#define ZCAL_FUZZ_SESSION_H

#include "fuzz_common.h"

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#include <sanitizer/asan_interface.h>
#define FZ_HAVE_ASAN 1
#endif
#endif
#ifndef FZ_HAVE_ASAN
#define ASAN_POISON_MEMORY_REGION(a, n) ((void)(a), (void)(n))
#define ASAN_UNPOISON_MEMORY_REGION(a, n) ((void)(a), (void)(n))
#endif

#define NDOC(a) (sizeof(a) / sizeof((a)[0]))

/* Session size bounds of both harnesses: small, so that executions are fast. */
#define FZ_MAXV 6u
#define FZ_MAXP 20u

/* ---- Guarded allocations ------------------------------------------------- */

#define FZ_GUARD 64u

typedef struct fz_box {
    unsigned char *mem;
    size_t lead; /* guard bytes before the object: FZ_GUARD + skew */
    size_t size; /* object bytes */
} fz_box;

static inline unsigned char fz_guard_byte(size_t k)
{
    return (unsigned char)(0xA5u ^ (unsigned)(k * 29u));
}

static inline void fz_box_poison(const fz_box *b)
{
    ASAN_POISON_MEMORY_REGION(b->mem, b->lead);
    ASAN_POISON_MEMORY_REGION(b->mem + b->lead + b->size, FZ_GUARD);
}

static inline void fz_box_unpoison(const fz_box *b)
{
    ASAN_UNPOISON_MEMORY_REGION(b->mem, b->lead + b->size + FZ_GUARD);
}

/* A guarded object of size bytes, skew (0..7) bytes past an aligned address;
 * its bytes set to fill. */
static inline void *fz_box_new(fz_box *b, size_t size, size_t skew, unsigned char fill)
{
    size_t k;
    b->lead = FZ_GUARD + skew;
    b->size = size;
    b->mem = (unsigned char *)malloc(b->lead + size + FZ_GUARD);
    if (b->mem == NULL) abort();
    for (k = 0; k < b->lead; k++) b->mem[k] = fz_guard_byte(k);
    memset(b->mem + b->lead, fill, size);
    for (k = 0; k < FZ_GUARD; k++) b->mem[b->lead + size + k] = fz_guard_byte(k + 7u);
    fz_box_poison(b);
    return b->mem + b->lead;
}

static inline void *fz_box_ptr(const fz_box *b)
{
    return b->mem + b->lead;
}

/* Both guards still hold their pattern (nothing wrote next to the object). */
static inline int fz_box_intact(const fz_box *b)
{
    size_t k;
    int ok = 1;
    if (b->mem == NULL) return 1;
    fz_box_unpoison(b);
    for (k = 0; k < b->lead && ok; k++) ok = b->mem[k] == fz_guard_byte(k);
    for (k = 0; k < FZ_GUARD && ok; k++) ok = b->mem[b->lead + b->size + k] == fz_guard_byte(k + 7u);
    fz_box_poison(b);
    return ok;
}

static inline void fz_box_free(fz_box *b)
{
    if (b->mem == NULL) return;
    fz_box_unpoison(b);
    free(b->mem);
    b->mem = NULL;
}

/* ---- Documented statuses -------------------------------------------------- */

typedef enum fz_fn {
    FZ_FN_INIT, FZ_FN_ADD, FZ_FN_INITIALIZE, FZ_FN_REFINE, FZ_FN_SOLVE, FZ_FN_VIEW, FZ_FN_OUTLIER
} fz_fn;

static const char *const fz_fn_name[] = {"init", "add_view", "initialize", "refine", "solve", "view",
                                         "point_outlier"};

/* The @return lists of include/zcal.h, but ZCAL_ERR_CORRUPT (listed for every
 * call that reads a session): the harness passes corrupt_ok only when it
 * corrupted the session itself. */
static const zcal_status fz_doc_init[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE, ZCAL_ERR_WORKSPACE_TOO_SMALL,
};
static const zcal_status fz_doc_add[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_STATE, ZCAL_ERR_ARG, ZCAL_ERR_TOO_MANY_VIEWS, ZCAL_ERR_OUTSIDE_IMAGE,
    /* every status of zcal_homography_estimate() */
    ZCAL_ERR_TOO_FEW_POINTS, ZCAL_ERR_NONFINITE, ZCAL_ERR_DUPLICATE_POINTS, ZCAL_ERR_COLLINEAR,
    ZCAL_ERR_EDGE_ON, ZCAL_ERR_DEGENERATE_VIEW, ZCAL_ERR_NO_CONVERGENCE,
};
static const zcal_status fz_doc_initialize[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_STATE, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE, ZCAL_ERR_TOO_FEW_VIEWS,
    ZCAL_ERR_PARALLEL_VIEWS, ZCAL_ERR_DEGENERATE_VIEW, ZCAL_ERR_BEHIND_CAMERA, ZCAL_ERR_NO_CONVERGENCE,
};
static const zcal_status fz_doc_refine[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_STATE, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE, ZCAL_ERR_DEGENERATE_VIEW,
    ZCAL_ERR_TOO_FEW_VIEWS, ZCAL_ERR_NO_CONVERGENCE, ZCAL_ERR_SINGULAR, ZCAL_ERR_PARALLEL_VIEWS,
    ZCAL_ERR_PURE_TRANSLATION, ZCAL_ERR_BEHIND_CAMERA, ZCAL_ERR_DISTORTION_NOT_INVERTIBLE,
    ZCAL_ERR_TOO_MANY_OUTLIERS, ZCAL_ERR_OPTIONS_MISMATCH,
};
/* solve: "the statuses of the two calls (but not ZCAL_ERR_OPTIONS_MISMATCH)" */
static const zcal_status fz_doc_solve[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_STATE, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE, ZCAL_ERR_TOO_FEW_VIEWS,
    ZCAL_ERR_PARALLEL_VIEWS, ZCAL_ERR_DEGENERATE_VIEW, ZCAL_ERR_BEHIND_CAMERA, ZCAL_ERR_NO_CONVERGENCE,
    ZCAL_ERR_SINGULAR, ZCAL_ERR_PURE_TRANSLATION, ZCAL_ERR_DISTORTION_NOT_INVERTIBLE,
    ZCAL_ERR_TOO_MANY_OUTLIERS,
};
static const zcal_status fz_doc_view[] = {ZCAL_ERR_NULL, ZCAL_ERR_STATE, ZCAL_ERR_ARG};

/* Is st documented for f? (ZCAL_OK always is.) */
static inline int fz_documented(fz_fn f, zcal_status st, int corrupt_ok)
{
    if (corrupt_ok && st == ZCAL_ERR_CORRUPT && f != FZ_FN_INIT) return 1;
    switch (f) {
    case FZ_FN_INIT: return fz_status_in(st, fz_doc_init, NDOC(fz_doc_init));
    case FZ_FN_ADD: return fz_status_in(st, fz_doc_add, NDOC(fz_doc_add));
    case FZ_FN_INITIALIZE: return fz_status_in(st, fz_doc_initialize, NDOC(fz_doc_initialize));
    case FZ_FN_REFINE: return fz_status_in(st, fz_doc_refine, NDOC(fz_doc_refine));
    case FZ_FN_SOLVE: return fz_status_in(st, fz_doc_solve, NDOC(fz_doc_solve));
    default: return fz_status_in(st, fz_doc_view, NDOC(fz_doc_view));
    }
}

/* ---- What a successful call returns --------------------------------------- */

static inline int fz_camera_finite(const zcal_camera *c)
{
    int k, ok = fz_finite(c->fx) && fz_finite(c->fy) && fz_finite(c->cx) && fz_finite(c->cy) &&
                fz_finite(c->skew) && fz_finite(c->valid_radius);
    for (k = 0; k < 5; k++) ok = ok && fz_finite(c->dist[k]);
    return ok;
}

static inline int fz_model_terms(zcal_dist_model m)
{
    return (m == ZCAL_DIST_NONE) ? 0 : (m == ZCAL_DIST_K1) ? 1 : (m == ZCAL_DIST_K1K2) ? 2
         : (m == ZCAL_DIST_K1K2P1P2) ? 4 : 5;
}

/* A result of initialize / refine / solve (ZCAL_OK): every real finite, the
 * enums in range, and the model of the options imposed (zcal.h: distortion
 * terms not estimated and skew without ZCAL_FLAG_SKEW are 0, FIX_ASPECT and
 * FIX_PRINCIPAL_POINT values kept, their std 0). */
static inline void fz_check_result(const zcal_result *r, const zcal_options *o, uint32_t w, uint32_t h,
                                   const char *what)
{
    const zcal_camera *c = &r->camera, *g = &o->guess;
    int k;
    fuzz_check(fz_camera_finite(c) && fz_camera_finite(&r->std), "%s: ok with a camera or std not finite", what);
    fuzz_check(fz_finite(r->rms) && fz_finite(r->sigma) && fz_finite(r->init_rms) && fz_finite(r->data_radius) &&
                   fz_finite(r->valid_radius) && fz_finite(r->valid_radius_px) && fz_finite(r->valid_area),
               "%s: ok with a real of the result not finite", what);
    fuzz_check(c->fx > 0 && c->fy > 0, "%s: ok with fx %g fy %g", what, (double)c->fx, (double)c->fy);
    fuzz_check((int)r->stop >= 0 && (int)r->stop <= (int)ZCAL_STOP_MAX_ITER, "%s: stop %d", what, (int)r->stop);
    fuzz_check((int)r->init >= 1 && (int)r->init <= (int)ZCAL_INIT_RADIAL, "%s: init %d", what, (int)r->init);
    for (k = fz_model_terms(o->dist); k < 5; k++) {
        fuzz_check(c->dist[k] == 0 && r->std.dist[k] == 0, "%s: dist[%d] = %g (std %g) not estimated by model %d",
                   what, k, (double)c->dist[k], (double)r->std.dist[k], (int)o->dist);
    }
    if ((o->flags & ZCAL_FLAG_SKEW) == 0u) {
        fuzz_check(c->skew == 0 && r->std.skew == 0, "%s: skew %g without ZCAL_FLAG_SKEW", what, (double)c->skew);
    }
    if ((o->flags & ZCAL_FLAG_FIX_ASPECT) != 0u) {
        const double a = (g->fx > 0 && g->fy > 0) ? (double)g->fx / (double)g->fy : 1.0;
        fuzz_check(fabs((double)c->fx - a * (double)c->fy) <= 8.0 * ZCAL_REAL_EPS * (double)c->fx,
                   "%s: FIX_ASPECT %.9g, fx / fy = %.9g", what, a, (double)c->fx / (double)c->fy);
    }
    if ((o->flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) != 0u) {
        const int centre = g->cx == 0 && g->cy == 0;
        const zcal_real cx = centre ? (zcal_real)0.5 * ((zcal_real)w - 1) : g->cx;
        const zcal_real cy = centre ? (zcal_real)0.5 * ((zcal_real)h - 1) : g->cy;
        fuzz_check(c->cx == cx && c->cy == cy && r->std.cx == 0 && r->std.cy == 0,
                   "%s: FIX_PRINCIPAL_POINT at (%.9g, %.9g), got (%.9g, %.9g)", what, (double)cx, (double)cy,
                   (double)c->cx, (double)c->cy);
    }
}

/* A view result (ZCAL_OK): pose and RMS finite, counts consistent, known flags. */
static inline void fz_check_view(const zcal_view_result *v, uint32_t i)
{
    int k;
    for (k = 0; k < 3; k++) {
        fuzz_check(fz_finite(v->pose.rvec[k]) && fz_finite(v->pose.tvec[k]), "view %u: ok, pose not finite", i);
    }
    fuzz_check(fz_finite(v->rms) && v->rms >= 0, "view %u: ok, rms %g", i, (double)v->rms);
    fuzz_check(v->outliers <= v->points, "view %u: %u outliers of %u points", i, v->outliers, v->points);
    fuzz_check((v->flags & ~ZCAL_VIEW_REJECTED) == 0u, "view %u: flags 0x%x", i, v->flags);
}

static inline void fz_check_info(const zcal_homography_info *hi)
{
    fuzz_check(fz_finite(hi->rcond) && fz_finite(hi->rms), "add_view: ok, homography info not finite");
}

/* ---- Synthetic scene ------------------------------------------------------- */

/* The camera and board the synthetic views of a session come from. */
typedef struct fz_scene {
    zt_camera cam;
    unsigned cols, rows; /* board corners (the grid's in a grid session) */
    double pitch;
    int synth;           /* image large and square enough for whole-board poses */
    int have_last;
    zt_pose last;        /* pose of the last synthetic view */
} fz_scene;

static inline void fz_scene_make(fz_in *in, const zcal_calib_config *cfg, fz_scene *sc)
{
    const double w = (double)cfg->image_width, h = (double)cfg->image_height;
    const double hfov = fz_range(in, 40.0, 80.0) * 3.141592653589793 / 180.0;
    const double f = w / (2.0 * tan(0.5 * hfov));
    const uint8_t kind = fz_u8(in);
    int k;
    memset(sc, 0, sizeof *sc);
    sc->cam.width = cfg->image_width;
    sc->cam.height = cfg->image_height;
    sc->cam.fx = f;
    sc->cam.fy = f * fz_range(in, 0.95, 1.05);
    sc->cam.cx = 0.5 * (w - 1.0) + fz_range(in, -0.05, 0.05) * w;
    sc->cam.cy = 0.5 * (h - 1.0) + fz_range(in, -0.05, 0.05) * h;
    sc->cam.skew = (kind & 1u) ? fz_range(in, -0.003, 0.003) * f : 0.0;
    for (k = 0; k < 5; k++) sc->cam.dist[k] = 0.0;
    if (kind & 2u) {
        sc->cam.dist[0] = fz_range(in, -0.25, 0.1);
        sc->cam.dist[1] = fz_range(in, -0.05, 0.05);
    }
    if (kind & 4u) {
        sc->cam.dist[2] = fz_range(in, -1e-3, 1e-3);
        sc->cam.dist[3] = fz_range(in, -1e-3, 1e-3);
    }
    if (kind & 8u) sc->cam.dist[4] = fz_range(in, -0.01, 0.01);
    if (cfg->grid != NULL) {
        sc->cols = cfg->grid->cols;
        sc->rows = cfg->grid->rows;
        sc->pitch = (double)cfg->grid->pitch;
    } else {
        sc->cols = 2u + fz_u8(in) % 4u;
        if (2u * sc->cols > cfg->max_points) sc->cols = cfg->max_points / 2u;
        sc->rows = cfg->max_points / sc->cols;
        sc->rows = sc->rows < 2u ? 2u : (sc->rows > 5u ? 5u : sc->rows);
        sc->pitch = fz_range(in, 0.5, 30.0);
    }
    sc->synth = w >= 32.0 && h >= 32.0 && w <= 4.0 * h && h <= 4.0 * w && sc->cols >= 2u && sc->rows >= 2u &&
                sc->cols * sc->rows <= FZ_MAXP && sc->pitch > 0.0 && sc->pitch < 1e6;
}

/* One synthetic view into board / image (room for FZ_MAXP points): a pose of
 * the whole board from tests/support/synth.c, or the last pose again, or it
 * moved by a translation only (degenerate sets of views); noise sometimes.
 * Returns the number of points, 0 when no pose was found. */
static inline uint32_t fz_view_synth(fz_in *in, fz_scene *sc, zcal_point2 *board, zcal_point2 *image)
{
    const uint8_t k = fz_u8(in);
    zt_rng rng;
    zt_pose pose;
    double sigma = 0.0;
    int i;
    if (!sc->synth) return 0;
    zt_seed(&rng, fz_u32(in));
    if (k % 16u == 15u && sc->have_last) {
        pose = sc->last; /* the same view again */
    } else if (k % 16u == 14u && sc->have_last) {
        pose = sc->last; /* a translation only */
        for (i = 0; i < 3; i++) pose.tvec[i] *= fz_range(in, 0.9, 1.1);
    } else if (!zt_random_pose(&rng, &sc->cam, sc->cols, sc->rows, sc->pitch, 1.0, &pose)) {
        return 0;
    }
    if (k >= 192u) sigma = fz_range(in, 0.01, 0.5);
    if (!zt_make_view(&sc->cam, &pose, sc->cols, sc->rows, sc->pitch, sigma, &rng, board, image)) return 0;
    sc->last = pose;
    sc->have_last = 1;
    return sc->cols * sc->rows;
}

/* ---- Options ---------------------------------------------------------------- */

static const zcal_dist_model fz_models[5] = {ZCAL_DIST_NONE, ZCAL_DIST_K1, ZCAL_DIST_K1K2, ZCAL_DIST_K1K2P1P2,
                                             ZCAL_DIST_K1K2P1P2K3};

/* The guess: the scene's camera, perturbed, random, or with a special value. */
static inline void fz_guess(fz_in *in, const fz_scene *sc, zcal_camera *g)
{
    const uint8_t b = fz_u8(in);
    int k;
    zt_to_zcal(&sc->cam, g);
    if (b % 8u == 1u) { /* a few percent off */
        g->fx *= (zcal_real)fz_range(in, 0.9, 1.1);
        g->fy *= (zcal_real)fz_range(in, 0.9, 1.1);
        g->cx += (zcal_real)fz_range(in, -20.0, 20.0);
        g->cy += (zcal_real)fz_range(in, -20.0, 20.0);
    } else if (b % 8u == 2u) { /* anywhere */
        g->fx = (zcal_real)fz_range(in, 10.0, 10000.0);
        g->fy = (zcal_real)fz_range(in, 10.0, 10000.0);
        g->cx = (zcal_real)fz_range(in, -100.0, 3000.0);
        g->cy = (zcal_real)fz_range(in, -100.0, 3000.0);
    } else if (b % 8u == 3u) {
        g->cx = g->cy = 0; /* FIX_PRINCIPAL_POINT: the image centre */
    } else if (b % 8u == 4u) {
        g->fx = (fz_u8(in) & 1u) ? 0 : (zcal_real)-fz_range(in, 1.0, 1000.0); /* not a camera */
    } else if (b % 8u == 5u) {
        zcal_real *slot[11] = {&g->fx, &g->fy, &g->cx, &g->cy, &g->skew, &g->dist[0], &g->dist[1],
                               &g->dist[2], &g->dist[3], &g->dist[4], &g->valid_radius};
        *slot[fz_u8(in) % 11u] = fz_special(fz_u8(in));
    } else if (b % 8u == 6u) {
        for (k = 0; k < 5; k++) g->dist[k] = 0; /* no distortion */
    }
    if (b >= 224u) g->valid_radius = (zcal_real)fz_range(in, -1.0, 5.0); /* ignored by the options */
}

/* Options from zcal_options_default(), perturbed: sometimes outside their
 * documented ranges, iteration bound small. */
static inline void fz_options(fz_in *in, const fz_scene *sc, zcal_options *o)
{
    static const zcal_dist_model bad_dist[4] = {(zcal_dist_model)3, (zcal_dist_model)6, (zcal_dist_model)-1,
                                                ZCAL_DIST_FORCE_INT32};
    static const double robust_k[8] = {2.0, 2.5, 3.0, 6.0, 1.5, 0.0, -1.0, 1e30};
    uint8_t b;
    zcal_options_default(o);
    b = fz_u8(in);
    o->dist = (b < 248u) ? fz_models[b % 5u] : bad_dist[b % 4u];
    o->flags = fz_u8(in) & 0x3Fu;
    if (fz_u8(in) >= 250u) o->flags |= 0x40u << (fz_u8(in) % 26u); /* an unknown flag */
    o->max_iterations = 1u + fz_u8(in) % 30u;
    b = fz_u8(in);
    if (b >= 200u) {
        switch (b % 10u) {
        case 0: o->max_iterations = 0u; break;
        case 1: o->max_iterations = ZCAL_LM_HARD_MAX_ITER + 1u; break;
        case 2: o->ftol = o->xtol = o->gtol = 0; break;
        case 3: o->ftol = fz_special(fz_u8(in)); break;
        case 4: o->xtol = fz_special(fz_u8(in)); break;
        case 5: o->gtol = fz_special(fz_u8(in)); break;
        case 6: o->ftol = (zcal_real)-1e-3; break;
        case 7: o->ftol = o->xtol = o->gtol = (zcal_real)1e-2; break;
        case 8: o->robust_k = fz_special(fz_u8(in)); break;
        default: o->max_iterations = 0x80000000u; break;
        }
    }
    b = fz_u8(in);
    if (b >= 160u) o->robust_k = (zcal_real)robust_k[b % 8u];
    o->robust_rounds = fz_u8(in) % 6u;
    if (b == 255u) o->robust_rounds = 101u;
    b = fz_u8(in);
    if (b >= 200u) {
        switch (b % 8u) {
        case 0: o->weak_focal = o->weak_center = 0; break;
        case 1: o->retry_rms = 0; break; /* every start */
        case 2: o->retry_rms = fz_special(fz_u8(in)); break;
        case 3: o->weak_focal = fz_special(fz_u8(in)); break;
        case 4: o->weak_center = (zcal_real)-1; break;
        case 5: o->retry_rms = (zcal_real)1e-9; break;
        case 6: o->weak_center = fz_special(fz_u8(in)); break;
        default: o->weak_focal = (zcal_real)1e-6; break;
        }
    }
    if ((o->flags & (ZCAL_FLAG_USE_GUESS | ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT)) != 0u ||
        fz_u8(in) >= 240u) {
        fz_guess(in, sc, &o->guess);
    }
}

/* What the header's documented ranges say of the options: FZ_OPT_ARG and/or
 * FZ_OPT_NONFINITE when a value is outside them (the call must refuse with
 * one of those), FZ_OPT_EDGE when a value is one the header does not rule on
 * (robust_k, robust_rounds, a guess that is no camera, a value of the guess
 * that no flag uses): then either outcome is allowed. */
#define FZ_OPT_ARG 1u
#define FZ_OPT_NONFINITE 2u
#define FZ_OPT_EDGE 4u

static inline unsigned fz_options_verdict(const zcal_options *o)
{
    const uint32_t known = 0x3Fu;
    const zcal_camera *g = &o->guess;
    const zcal_real used_all[10] = {g->fx, g->fy, g->cx, g->cy, g->skew,
                                    g->dist[0], g->dist[1], g->dist[2], g->dist[3], g->dist[4]};
    const zcal_real tol[6] = {o->ftol, o->xtol, o->gtol, o->weak_focal, o->weak_center, o->retry_rms};
    unsigned v = 0, k;
    if (fz_model_terms(o->dist) == 5 && o->dist != ZCAL_DIST_K1K2P1P2K3) v |= FZ_OPT_ARG;
    if ((o->flags & ~known) != 0u) v |= FZ_OPT_ARG;
    if (o->max_iterations < 1u || o->max_iterations > ZCAL_LM_HARD_MAX_ITER) v |= FZ_OPT_ARG;
    for (k = 0; k < 6u; k++) {
        if (!fz_finite(tol[k])) v |= FZ_OPT_NONFINITE;
        else if (tol[k] < 0) v |= FZ_OPT_ARG;
    }
    if (!fz_finite(o->robust_k)) v |= FZ_OPT_NONFINITE;
    if ((o->flags & ZCAL_FLAG_ROBUST) != 0u &&
        (!(o->robust_k >= 2) || o->robust_rounds < 1u || o->robust_rounds > 100u)) {
        v |= FZ_OPT_EDGE;
    }
    /* the values of the guess each flag uses */
    if ((o->flags & ZCAL_FLAG_USE_GUESS) != 0u) {
        for (k = 0; k < 10u; k++) {
            if (!fz_finite(used_all[k])) v |= FZ_OPT_NONFINITE;
        }
        if (!(g->fx > 0) || !(g->fy > 0)) v |= FZ_OPT_EDGE;
    }
    if ((o->flags & ZCAL_FLAG_FIX_ASPECT) != 0u) {
        if (!fz_finite(g->fx) || !fz_finite(g->fy)) v |= FZ_OPT_NONFINITE;
        else if (g->fx > 0 && g->fy > 0 && !(fz_finite(g->fx / g->fy) && g->fx / g->fy > 0)) v |= FZ_OPT_EDGE;
    }
    if ((o->flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) != 0u && (!fz_finite(g->cx) || !fz_finite(g->cy))) {
        v |= FZ_OPT_NONFINITE;
    }
    if ((o->flags & (ZCAL_FLAG_USE_GUESS | ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT)) != 0u) {
        for (k = 0; k < 10u; k++) {
            if (!fz_finite(used_all[k])) v |= FZ_OPT_EDGE; /* a value no flag uses may be refused too */
        }
    }
    return v;
}

/* Fewest views the options can be solved from at all: the closed form needs
 * 2 (3 with skew) unless the principal point is fixed or a guess given. */
static inline uint32_t fz_min_views(const zcal_options *o)
{
    const int known_pp = (o->flags & (ZCAL_FLAG_USE_GUESS | ZCAL_FLAG_FIX_PRINCIPAL_POINT)) != 0u;
    const int skew = (o->flags & ZCAL_FLAG_SKEW) != 0u;
    return known_pp ? (skew ? 2u : 1u) : (skew ? 3u : 2u);
}

#endif /* ZCAL_FUZZ_SESSION_H */
