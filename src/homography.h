/* homography.h - private: board point sources and the checks shared by
 * the homography and the session. */
#ifndef ZCAL_HOMOGRAPHY_H
#define ZCAL_HOMOGRAPHY_H

#include "zcal_math.h"

/* Board points either from an array (pts != NULL) or from a grid:
 * point i = ((i % cols) * pitch, (i / cols) * pitch). */
typedef struct zcal_board_src {
    const zcal_point2 *pts;
    uint32_t cols;
    zcal_real pitch;
} zcal_board_src;

/* A board source over an array of points. */
static inline void zcal_board_src_points(zcal_board_src *b, const zcal_point2 *pts)
{
    b->pts = pts;
    b->cols = 0;
    b->pitch = ZR(0);
}

static inline void zcal_board_get(const zcal_board_src *b, uint32_t i, zcal_point2 *p)
{
    if (b->pts != 0) {
        *p = b->pts[i];
    } else {
        p->x = (zcal_real)(i % b->cols) * b->pitch;
        p->y = (zcal_real)(i / b->cols) * b->pitch;
    }
}

/* Hartley normalisation of a point set: normalised = s (p - m). */
typedef struct zcal_point_norm {
    zcal_real mx, my, s;
} zcal_point_norm;

/* The normalisations of a view's board and image points. */
typedef struct zcal_view_norms {
    zcal_point_norm board, image;
} zcal_view_norms;

/* Count, finiteness, duplicates, collinearity (board) and edge-on (image),
 * in that order; the statuses of zcal_homography_estimate(). On success
 * *norms (if not NULL) gets the normalisations, for zcal_homography_fit(). */
zcal_status zcal_homography_check_points(const zcal_board_src *board, const zcal_point2 *image,
                                         uint32_t n, zcal_view_norms *norms);

/* The scratch of one fit, 162 reals, laid out by homography.c: the DLT's
 * 9 x 9 triangular factor and right singular vectors, then over them the
 * ML's normal matrix (packed), h, its damped factor and a trial's vectors.
 * The caller's: on the stack of zcal_homography_estimate() and
 * zcal_calib_add_view() (a refused view must leave the workspace as it
 * was), in the workspace's idle global block for the refits of a start. */
#define ZCAL_HOM_SCRATCH_REALS 162u
typedef struct zcal_hom_scratch {
    zcal_real r[ZCAL_HOM_SCRATCH_REALS];
} zcal_hom_scratch;

/* The estimate proper, on points zcal_homography_check_points() accepted
 * and the normalisations it gave; H and info (may be NULL) are written only
 * on success. */
zcal_status zcal_homography_fit(const zcal_board_src *board, const zcal_point2 *image, uint32_t n,
                                const zcal_view_norms *norms, zcal_real H[9],
                                zcal_homography_info *info, zcal_hom_scratch *w);

/* The same with the normalisations computed again (a session's refit of
 * its stored points). */
zcal_status zcal_homography_refit(const zcal_board_src *board, const zcal_point2 *image, uint32_t n,
                                  zcal_real H[9], zcal_hom_scratch *w);

#endif /* ZCAL_HOMOGRAPHY_H */
