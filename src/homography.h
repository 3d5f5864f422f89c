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

/* The estimate proper, on points zcal_homography_check_points() accepted;
 * norms are the normalisations it gave, or NULL to compute them again. */
zcal_status zcal_homography_fit(const zcal_board_src *board, const zcal_point2 *image, uint32_t n,
                                const zcal_view_norms *norms, zcal_real H[9],
                                zcal_homography_info *info);

#endif /* ZCAL_HOMOGRAPHY_H */
