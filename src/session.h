/* session.h - private: the workspace layout of a calibration session.
 *
 * Workspace (caller memory, aligned here to 8 bytes):
 *   [global block: zcal_ws_global]          ZCAL_WS_GLOBAL_REALS reals
 *   [view record 0] ... [view record max_views-1], each view_stride bytes:
 *     view_hdr                              16 bytes (ZCAL_WS_VIEW_HEADER)
 *     reals[ZCAL_WS_VIEW_REALS]:
 *       [0..5]   pose (rvec, tvec)                        VIEW_R_POSE
 *       [6]      sum of squared residuals of the last pass (over `used` points)  VIEW_R_SSE
 *       [7..72]  LM blocks F (10 x 6: slot-major) and e (6)  VIEW_R_F, VIEW_R_E
 *                (VIEW_LM_REALS); before the first LM pass the homography H (9)
 *                lives at [7..15] (VIEW_R_H; VIEW_H_VALID says so)
 *     image points  max_points zcal_point2
 *     board points  max_points zcal_point2 (sessions without a grid only)
 *     outlier mask  ceil(max_points / 8) bytes
 *   rounded up to 8 bytes.
 * Nothing is read before it is written, so results do not depend on what the
 * workspace held before (tested with random and NaN fills).
 */
#ifndef ZCAL_SESSION_H
#define ZCAL_SESSION_H

#include "camera.h"
#include "homography.h"
#include "zhang.h"

#define ZCAL_SESSION_MAGIC 0x7A63616Cu /* "zcal" */

/* Largest number of free intrinsics. */
#define ZCAL_P_MAX ZCAL_NUM_INTRINSICS

/* Sizes: a pose (rvec, tvec), its 6 x 6 normal block, the distortion terms
 * k1 k2 p1 p2 k3 of zcal_camera.dist. */
#define ZCAL_POSE_REALS 6u
#define ZCAL_POSE_BLOCK (ZCAL_POSE_REALS * ZCAL_POSE_REALS)
#define ZCAL_DIST_TERMS 5u

/* The view record's reals (offsets), and the size of its LM block. */
#define VIEW_R_POSE 0u
#define VIEW_R_SSE (VIEW_R_POSE + ZCAL_POSE_REALS)
#define VIEW_R_LM (VIEW_R_SSE + 1u)
#define VIEW_R_F VIEW_R_LM            /* 10 x 6: F[a * 6 + k], a the intrinsic slot */
#define VIEW_R_E (VIEW_R_LM + ZCAL_P_MAX * ZCAL_POSE_REALS) /* 6 */
#define VIEW_R_H VIEW_R_LM            /* 9, overlays F until the first LM pass */
#define VIEW_LM_REALS (ZCAL_P_MAX * ZCAL_POSE_REALS + ZCAL_POSE_REALS) /* F and e: 66 */

/* view_hdr.flags (internal bits besides the public ZCAL_VIEW_REJECTED). */
#define VIEW_H_VALID 0x100u
#define VIEW_TMP_POSED 0x400u    /* has a radial camera (start_radial.c), while that start runs */

typedef struct view_hdr {
    uint32_t n;        /* points */
    uint32_t flags;    /* ZCAL_VIEW_REJECTED, VIEW_H_VALID */
    uint32_t outliers; /* points masked out */
    uint32_t used;     /* points used in the last pass */
} view_hdr;

typedef struct zcal_ws_global {
    zcal_real M[ZCAL_P_MAX * ZCAL_P_MAX]; /* U - sum W V*^-1 W^T over all 10 slots (lower triangle) */
    zcal_real S[ZCAL_P_MAX * ZCAL_P_MAX]; /* the same on the free intrinsics, damped, then factored */
    zcal_real Udiag[ZCAL_P_MAX];          /* diag(U), slots, for Marquardt damping */
    zcal_real ga[ZCAL_P_MAX];             /* J_a^T r, slots */
    zcal_real rhs[ZCAL_P_MAX];            /* J_a^T r - sum W V*^-1 J_b^T r, slots */
    zcal_real V[ZCAL_POSE_BLOCK];         /* per-view J_b^T J_b, then its scaled Cholesky factor */
    zcal_real d6[ZCAL_POSE_REALS];        /* per-view Jacobi scaling of V */
} zcal_ws_global;

static inline view_hdr *zcal_view_hdr(const zcal_calib *s, uint32_t i)
{
    return (view_hdr *)(void *)(s->priv.views + (size_t)i * s->priv.view_stride);
}

static inline zcal_real *zcal_view_reals(const zcal_calib *s, uint32_t i)
{
    return (zcal_real *)(void *)(s->priv.views + (size_t)i * s->priv.view_stride +
                                 ZCAL_WS_VIEW_HEADER);
}

static inline zcal_point2 *zcal_view_image(const zcal_calib *s, uint32_t i)
{
    return (zcal_point2 *)(void *)(zcal_view_reals(s, i) + ZCAL_WS_VIEW_REALS);
}

static inline zcal_point2 *zcal_view_board(const zcal_calib *s, uint32_t i)
{
    return zcal_view_image(s, i) + s->priv.max_points;
}

static inline unsigned char *zcal_view_mask(const zcal_calib *s, uint32_t i)
{
    return (unsigned char *)(zcal_view_image(s, i) +
                             (size_t)s->priv.max_points * (s->priv.reals_per_point / 2u));
}

static inline int zcal_is_outlier(const unsigned char *mask, uint32_t j)
{
    return (mask[j >> 3] >> (j & 7u)) & 1u;
}

static inline zcal_ws_global *zcal_global(const zcal_calib *s)
{
    return (zcal_ws_global *)(void *)s->priv.global;
}

/* A Jacobian pass (refine.c) keeps the pose of the view it is on, prepared
 * for projecting, in the global block's S: S is written from M only once
 * the pass is over (calib.c checks the size). */
static inline zcal_view_geom *zcal_pass_geom(const zcal_calib *s)
{
    return (zcal_view_geom *)(void *)zcal_global(s)->S;
}

/* A start's refits of the homographies (start.c) take their scratch from
 * the global block, idle before the LM's first pass (calib.c checks the
 * size). */
static inline zcal_hom_scratch *zcal_global_hom(const zcal_calib *s)
{
    return (zcal_hom_scratch *)(void *)s->priv.global;
}

/* The closed form of a start (start.c) takes its 6 x 6 matrices from the
 * global block, idle before the LM's first pass (calib.c checks the size). */
static inline zcal_zhang_scratch *zcal_global_zhang(const zcal_calib *s)
{
    return (zcal_zhang_scratch *)(void *)s->priv.global;
}

/* zcal_calib_solve() keeps the result of its last start in the global
 * block, which is idle from the end of one refinement to the next start
 * (the global block is aligned to ZCAL_WS_ALIGN; calib.c checks the size):
 * a zcal_result off the stack. */
static inline zcal_result *zcal_global_result(const zcal_calib *s)
{
    return (zcal_result *)(void *)s->priv.global;
}

/* Board source of the session: its grid, or else the points pts. */
static inline void zcal_session_board_src(const zcal_calib *s, const zcal_point2 *pts,
                                          zcal_board_src *b)
{
    if (s->priv.grid_cols != 0u) {
        b->pts = 0;
        b->cols = s->priv.grid_cols;
        b->pitch = s->priv.grid_pitch;
    } else {
        zcal_board_src_points(b, pts);
    }
}

/* Board source of view i: the grid, or its stored board points. */
static inline void zcal_view_board_src(const zcal_calib *s, uint32_t i, zcal_board_src *b)
{
    zcal_session_board_src(s, zcal_view_board(s, i), b);
}

static inline void zcal_pose_load(const zcal_real *r, zcal_pose *p)
{
    unsigned k;
    for (k = 0; k < 3; ++k) {
        p->rvec[k] = r[VIEW_R_POSE + k];
        p->tvec[k] = r[VIEW_R_POSE + 3u + k];
    }
}

static inline void zcal_pose_store(zcal_real *r, const zcal_pose *p)
{
    unsigned k;
    for (k = 0; k < 3; ++k) {
        r[VIEW_R_POSE + k] = p->rvec[k];
        r[VIEW_R_POSE + 3u + k] = p->tvec[k];
    }
}

/* The pose of view i prepared for projecting, with dR (the LM's Jacobian
 * pass) or without. */
static inline zcal_status zcal_view_geom_load(const zcal_calib *s, uint32_t i, zcal_view_geom *g)
{
    zcal_pose pose;
    zcal_pose_load(zcal_view_reals(s, i), &pose);
    return zcal_view_geom_init(&pose, g);
}

static inline zcal_status zcal_pose_geom_load(const zcal_calib *s, uint32_t i, zcal_pose_geom *g)
{
    zcal_pose pose;
    zcal_pose_load(zcal_view_reals(s, i), &pose);
    return zcal_pose_geom_init(&pose, g);
}

/* What a pass over the points of view i needs: its board source and its
 * pose prepared for projecting. */
static inline zcal_status zcal_view_prepare(const zcal_calib *s, uint32_t i, zcal_board_src *b,
                                            zcal_pose_geom *g)
{
    zcal_view_board_src(s, i, b);
    return zcal_pose_geom_load(s, i, g);
}

#endif /* ZCAL_SESSION_H */
