/* homography.c - plane-to-image homography: normalised DLT + ML refinement.
 *
 * 1. Hartley normalisation: each point set is centred and scaled so its mean
 *    distance from the centroid is sqrt(2). Without it the DLT's columns
 *    differ by the square of the pixel range (1e7 for a 4000-px image) and
 *    float32 loses the null vector entirely.
 * 2. DLT: each correspondence gives two rows of A h = 0,
 *       [X Y 1 0 0 0 -uX -uY -u] and [0 0 0 X Y 1 -vX -vY -v];
 *    the rows are folded one at a time into a 9x9 triangular factor by Givens
 *    rotations (memory independent of n, condition number not squared), and
 *    h is the right singular vector of that factor for its smallest singular
 *    value (one-sided Jacobi SVD, bounded sweeps).
 * 3. Maximum likelihood: Levenberg-Marquardt on the 9 entries minimising the
 *    image-side error (the maximum-likelihood estimate), still in normalised
 *    coordinates (a uniform scale of the image error leaves the minimiser
 *    unchanged). The residual is invariant to h -> s h, so J h = 0 and J^T J
 *    is singular along h; adding rho h h^T / |h|^2 (rho = mean diagonal)
 *    removes that one direction without changing the step orthogonal to h.
 *    Built unless ZCAL_WITH_HOMOGRAPHY_ML is 0 (zcal_config.h): the DLT's h
 *    is then the answer.
 */
#include "homography.h"

#include "linalg.h"
#if ZCAL_WITH_HOMOGRAPHY_ML
#include "lm.h"
#endif

/* The scratch of a fit (zcal_hom_scratch, offsets in reals). The DLT: its
 * 9 x 9 triangular factor, whose SVD leaves it behind, and the right
 * singular vectors. Then the ML, over them: the normal matrix N (packed
 * lower triangle, ZCAL_TRI_LOWER), the normalised h (written by the DLT over
 * its spent factor), N's damped factor F (9 x 9, lower triangle), and the
 * gradient g, trial ht and scaling d of a trial; the pixel homography goes
 * to F's place once the refinement is over. */
#define HS_DLT_R 0u
#define HS_DLT_V 81u
#define HS_N 0u
#define HS_H 45u
#define HS_F 54u
#define HS_G 135u
#define HS_HT 144u
#define HS_D 153u
/* The regions follow one another (the ML's N, h, F, g, ht, d) and N is a
 * packed 9 x 9 triangle; checked in every configuration. */
#if HS_D + 9u != ZCAL_HOM_SCRATCH_REALS || HS_H + 9u > HS_DLT_V || \
    HS_N + ZCAL_TRI_LOWER(8u, 8u) + 1u != HS_H || HS_F + 81u != HS_G || HS_G + 9u != HS_HT || \
    HS_HT + 9u != HS_D
#error "homography.c: the scratch layout does not fit zcal_hom_scratch"
#endif

static zcal_status make_norm(const zcal_board_src *b, uint32_t n, zcal_point_norm *t)
{
    zcal_real sx = ZR(0), sy = ZR(0), sd = ZR(0);
    uint32_t i;
    for (i = 0; i < n; ++i) {
        zcal_point2 p;
        zcal_board_get(b, i, &p);
        sx += p.x;
        sy += p.y;
    }
    t->mx = sx / (zcal_real)n;
    t->my = sy / (zcal_real)n;
    for (i = 0; i < n; ++i) {
        zcal_point2 p;
        zcal_real dx, dy;
        zcal_board_get(b, i, &p);
        dx = p.x - t->mx;
        dy = p.y - t->my;
        sd += zsqrt(dx * dx + dy * dy);
    }
    sd /= (zcal_real)n;
    if (!zfinite(sd) || !zfinite(t->mx) || !zfinite(t->my)) {
        return ZCAL_ERR_NONFINITE; /* finite inputs whose sums overflow */
    }
    if (!(sd > ZR(0)) || !(sd > ZCAL_TOL_DUP * (zfabs(t->mx) + zfabs(t->my)))) {
        return ZCAL_ERR_DUPLICATE_POINTS; /* all points coincide */
    }
    t->s = ZR(1.4142135623730951) / sd;
    return ZCAL_OK;
}

static void apply_norm(const zcal_point_norm *t, const zcal_point2 *p, zcal_real *x, zcal_real *y)
{
    *x = t->s * (p->x - t->mx);
    *y = t->s * (p->y - t->my);
}

static void board_norm(const zcal_point_norm *t, const zcal_board_src *b, uint32_t i, zcal_real *x,
                       zcal_real *y)
{
    zcal_point2 p;
    zcal_board_get(b, i, &p);
    apply_norm(t, &p, x, y);
}

/* Both normalisations of a view's point sets. */
static zcal_status view_norms(const zcal_board_src *board, const zcal_point2 *image, uint32_t n,
                              zcal_view_norms *nv)
{
    zcal_board_src isrc;
    zcal_status st;
    zcal_board_src_points(&isrc, image);
    st = make_norm(board, n, &nv->board);
    if (st == ZCAL_OK) {
        st = make_norm(&isrc, n, &nv->image);
    }
    return st;
}

/* Larger eigenvalue l1 of the symmetric 2x2 [cxx cxy; cxy cyy] and its
 * determinant (= l1 l2, so l2 = det / l1 without cancellation). */
static zcal_real scatter_l1(zcal_real cxx, zcal_real cyy, zcal_real cxy, zcal_real *det)
{
    const zcal_real tr = cxx + cyy;
    const zcal_real disc = zsqrt(zmax(ZR(0), ZR(0.25) * (cxx - cyy) * (cxx - cyy) + cxy * cxy));
    *det = cxx * cyy - cxy * cxy;
    return ZR(0.5) * tr + disc;
}

/* Smallest over largest eigenvalue of the 2x2 scatter of normalised points. */
static zcal_real spread_ratio(const zcal_board_src *p, uint32_t n, const zcal_point_norm *t)
{
    zcal_real sxx = ZR(0), syy = ZR(0), sxy = ZR(0), det, l1, l2;
    uint32_t i;
    for (i = 0; i < n; ++i) {
        zcal_real x, y;
        board_norm(t, p, i, &x, &y);
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
    }
    l1 = scatter_l1(sxx, syy, sxy, &det);
    l2 = (l1 > ZR(0)) ? det / l1 : ZR(0); /* det = l1 l2, no cancellation */
    return (l1 > ZR(0)) ? l2 / l1 : ZR(0);
}

/* Is there a point whose removal leaves the others collinear? Then no four
 * points are in general position (no three collinear) and no homography is
 * determined, whatever the noise makes of the DLT's singular values. O(n):
 * the second moments of the normalised points are formed once and each
 * point's own contribution is taken out in turn. */
static int all_but_one_collinear(const zcal_board_src *p, uint32_t n, const zcal_point_norm *t)
{
    zcal_real sx = ZR(0), sy = ZR(0), sxx = ZR(0), syy = ZR(0), sxy = ZR(0);
    uint32_t i;
    for (i = 0; i < n; ++i) {
        zcal_real x, y;
        board_norm(t, p, i, &x, &y);
        sx += x;
        sy += y;
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
    }
    for (i = 0; i < n; ++i) {
        const zcal_real m = (zcal_real)(n - 1u);
        zcal_real x, y, mx, my, cxx, cyy, cxy, det, l1;
        board_norm(t, p, i, &x, &y);
        mx = (sx - x) / m;
        my = (sy - y) / m;
        cxx = (sxx - x * x) / m - mx * mx;
        cyy = (syy - y * y) / m - my * my;
        cxy = (sxy - x * y) / m - mx * my;
        l1 = scatter_l1(cxx, cyy, cxy, &det);
        if (!(l1 > ZR(0)) || !(det / l1 > ZCAL_TOL_COLLINEAR * l1)) {
            return 1;
        }
    }
    return 0;
}

/* Any two points closer than ZCAL_TOL_DUP (normalised units)? O(n^2),
 * bounded by n, on the raw coordinates with the tolerance scaled back.
 * Grid boards are distinct by construction (pitch > 0) and not checked. */
static int has_duplicates(const zcal_board_src *p, uint32_t n, const zcal_point_norm *t)
{
    const zcal_real tol = ZCAL_TOL_DUP / t->s;
    uint32_t i, j;
    if (p->pts == 0) {
        return 0;
    }
    for (i = 0; i < n; ++i) {
        const zcal_real xi = p->pts[i].x, yi = p->pts[i].y;
        for (j = i + 1; j < n; ++j) {
            if (zfabs(xi - p->pts[j].x) + zfabs(yi - p->pts[j].y) < tol) {
                return 1;
            }
        }
    }
    return 0;
}

zcal_status zcal_homography_check_points(const zcal_board_src *board, const zcal_point2 *image,
                                         uint32_t n, zcal_view_norms *norms)
{
    zcal_view_norms nv;
    zcal_board_src isrc;
    zcal_status st;
    uint32_t i;
    if (board == 0 || image == 0) {
        return ZCAL_ERR_NULL;
    }
    zcal_board_src_points(&isrc, image);
    if (n > ZCAL_MAX_POINTS_PER_VIEW) {
        return ZCAL_ERR_ARG;
    }
    if (n < 4) {
        return ZCAL_ERR_TOO_FEW_POINTS;
    }
    for (i = 0; i < n; ++i) {
        zcal_point2 p;
        zcal_board_get(board, i, &p);
        if (!zfinite(p.x) || !zfinite(p.y) || !zfinite(image[i].x) || !zfinite(image[i].y)) {
            return ZCAL_ERR_NONFINITE;
        }
    }
    st = view_norms(board, image, n, &nv);
    if (st != ZCAL_OK) {
        return st;
    }
    if (has_duplicates(board, n, &nv.board) || has_duplicates(&isrc, n, &nv.image)) {
        return ZCAL_ERR_DUPLICATE_POINTS;
    }
    if (!(spread_ratio(board, n, &nv.board) > ZCAL_TOL_COLLINEAR)) {
        return ZCAL_ERR_COLLINEAR;
    }
    if (!(spread_ratio(&isrc, n, &nv.image) > ZCAL_TOL_COLLINEAR)) {
        return ZCAL_ERR_EDGE_ON;
    }
    if (all_but_one_collinear(board, n, &nv.board) || all_but_one_collinear(&isrc, n, &nv.image)) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    if (norms != 0) {
        *norms = nv;
    }
    return ZCAL_OK;
}

#if ZCAL_WITH_HOMOGRAPHY_ML
/* Cost sum |e|^2 of h (normalised coordinates); -1 if some point maps to
 * w <= 0 (the point crosses the vanishing line: not a valid board view). */
static zcal_real ml_cost(const zcal_real h[9], const zcal_board_src *board, const zcal_point2 *image,
                         uint32_t n, const zcal_point_norm *tb, const zcal_point_norm *ti)
{
    zcal_real cost = ZR(0);
    uint32_t i;
    for (i = 0; i < n; ++i) {
        zcal_real X, Y, u, v, w, eu, ev;
        board_norm(tb, board, i, &X, &Y);
        apply_norm(ti, &image[i], &u, &v);
        w = h[6] * X + h[7] * Y + h[8];
        if (!(w > ZR(0))) {
            return ZR(-1);
        }
        eu = u - (h[0] * X + h[1] * Y + h[2]) / w;
        ev = v - (h[3] * X + h[4] * Y + h[5]) / w;
        cost += eu * eu + ev * ev;
    }
    return zfinite(cost) ? cost : ZR(-1);
}

/* Normal equations of the ML problem at h: A (packed lower triangle,
 * ZCAL_TRI_LOWER), g = J^T r; returns cost. Not inlined: its per-point rows
 * are not on the stack of the trials. */
static ZCAL_NOINLINE zcal_real ml_normal(const zcal_real h[9], const zcal_board_src *board,
                           const zcal_point2 *image, uint32_t n, const zcal_point_norm *tb,
                           const zcal_point_norm *ti, zcal_real *A, zcal_real *g)
{
    zcal_real cost = ZR(0);
    uint32_t i;
    unsigned j, k;
    for (j = 0; j < ZCAL_TRI_REALS(9u); ++j) {
        A[j] = ZR(0);
    }
    for (j = 0; j < 9; ++j) {
        g[j] = ZR(0);
    }
    for (i = 0; i < n; ++i) {
        zcal_real X, Y, u, v, w, iw, uh, vh, eu, ev, ju[9], jv[9];
        board_norm(tb, board, i, &X, &Y);
        apply_norm(ti, &image[i], &u, &v);
        w = h[6] * X + h[7] * Y + h[8];
        iw = ZR(1) / w;
        uh = (h[0] * X + h[1] * Y + h[2]) * iw;
        vh = (h[3] * X + h[4] * Y + h[5]) * iw;
        eu = u - uh;
        ev = v - vh;
        cost += eu * eu + ev * ev;
        ju[0] = X * iw;
        ju[1] = Y * iw;
        ju[2] = iw;
        ju[3] = ju[4] = ju[5] = ZR(0);
        ju[6] = -uh * X * iw;
        ju[7] = -uh * Y * iw;
        ju[8] = -uh * iw;
        jv[0] = jv[1] = jv[2] = ZR(0);
        jv[3] = X * iw;
        jv[4] = Y * iw;
        jv[5] = iw;
        jv[6] = -vh * X * iw;
        jv[7] = -vh * Y * iw;
        jv[8] = -vh * iw;
        for (j = 0; j < 9; ++j) {
            g[j] += ju[j] * eu + jv[j] * ev;
            for (k = 0; k <= j; ++k) {
                A[ZCAL_TRI_LOWER(j, k)] += ju[j] * ju[k] + jv[j] * jv[k];
            }
        }
    }
    return cost;
}

/* h scaled to unit norm. */
static void normalize9(zcal_real h[9])
{
    zcal_real s = ZR(0);
    unsigned j;
    for (j = 0; j < 9; ++j) {
        s += h[j] * h[j];
    }
    s = ZR(1) / zsqrt(s);
    for (j = 0; j < 9; ++j) {
        h[j] *= s;
    }
}

/* Gauge term of the ML normal matrix M (packed) at h: adds rho h h^T / |h|^2
 * with rho the mean diagonal; returns |h|^2. */
static zcal_real ml_gauge(zcal_real *M, const zcal_real h[9])
{
    zcal_real rho = ZR(0), hn = ZR(0);
    unsigned j, k;
    for (j = 0; j < 9; ++j) {
        rho += M[ZCAL_TRI_LOWER(j, j)];
        hn += h[j] * h[j];
    }
    rho /= ZR(9) * hn;
    for (j = 0; j < 9; ++j) {
        for (k = 0; k <= j; ++k) {
            M[ZCAL_TRI_LOWER(j, k)] += rho * h[j] * h[k];
        }
    }
    return hn;
}

/* One damped trial from the scratch's h: factors N + lambda diag N in F and solves
 * it for the step, then ht = h + step; *step2 = |step|^2, *pred the
 * predicted decrease (lm.h). */
static zcal_status ml_trial(zcal_hom_scratch *w, zcal_real lambda, zcal_real *step2,
                            zcal_real *pred)
{
    const zcal_real *M = &w->r[HS_N], *g = &w->r[HS_G], *h = &w->r[HS_H];
    zcal_real *F = &w->r[HS_F], *ht = &w->r[HS_HT];
    unsigned j, k;
    for (j = 0; j < 9; ++j) {
        for (k = 0; k <= j; ++k) {
            F[j * 9 + k] = M[ZCAL_TRI_LOWER(j, k)];
        }
        F[j * 9 + j] += lambda * M[ZCAL_TRI_LOWER(j, j)];
        ht[j] = g[j];
    }
    if (zcal_spd_solve_scaled(F, 9, 9, ht, &w->r[HS_D]) != ZCAL_OK) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    *step2 = ZR(0);
    *pred = ZR(0);
    for (j = 0; j < 9; ++j) {
        *step2 += ht[j] * ht[j];
        *pred += ht[j] * (g[j] + lambda * M[ZCAL_TRI_LOWER(j, j)] * ht[j]);
        ht[j] += h[j];
    }
    return ZCAL_OK;
}

#endif /* ZCAL_WITH_HOMOGRAPHY_ML */

/* The ML problem of one view, in normalised coordinates. */
typedef struct ml_problem {
    const zcal_board_src *board;
    const zcal_point2 *image;
    uint32_t n;
    const zcal_point_norm *tb, *ti;
} ml_problem;

#if ZCAL_WITH_HOMOGRAPHY_ML
/* One LM iteration from the scratch's h (cost *cost): trials until one lowers
 * the cost or a stop test holds (*done = 1: converged). */
static zcal_status ml_iteration(const ml_problem *p, zcal_real *cost, zcal_lm_damping *dmp,
                                zcal_hom_scratch *w, int *done)
{
    zcal_real *h = &w->r[HS_H];
    const zcal_real *ht = &w->r[HS_HT];
    zcal_real hn;
    unsigned j;
    (void)ml_normal(h, p->board, p->image, p->n, p->tb, p->ti, &w->r[HS_N], &w->r[HS_G]);
    hn = ml_gauge(&w->r[HS_N], h);
    *done = 0;
    for (;;) {
        zcal_real ct, step2, pred;
        if (ml_trial(w, dmp->lambda, &step2, &pred) != ZCAL_OK) {
            return ZCAL_ERR_DEGENERATE_VIEW;
        }
        ct = ml_cost(ht, p->board, p->image, p->n, p->tb, p->ti);
        if (ct >= ZR(0) && ct < *cost) {
            const int small = zcal_lm_small_relative_decrease(*cost, ct, ZCAL_TOL_STEP);
            zcal_lm_accepted(dmp, zcal_lm_gain(*cost, ct, pred));
            for (j = 0; j < 9; ++j) {
                h[j] = ht[j];
            }
            normalize9(h);
            *cost = ct;
            *done = zcal_lm_small_step(step2, hn, ZCAL_TOL_STEP) || small;
            return ZCAL_OK;
        }
        /* Rejected: at the rounding floor the step is tiny, or no step lowers
         * the cost any more; either is convergence. */
        if (zcal_lm_small_step(step2, hn, ZCAL_TOL_STEP) || zcal_lm_rejected(dmp)) {
            *done = 1;
            return ZCAL_OK;
        }
    }
}

/* Levenberg-Marquardt on the scratch's h (lm.h's policy). Not inlined: its
 * normal-equation pass is not on the stack of the DLT. */
static ZCAL_NOINLINE zcal_status ml_refine(const ml_problem *p, zcal_hom_scratch *w, uint32_t *iters)
{
    zcal_lm_damping dmp;
    zcal_real cost = ml_cost(&w->r[HS_H], p->board, p->image, p->n, p->tb, p->ti);
    unsigned it;
    if (cost < ZR(0)) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    zcal_lm_start(&dmp, &zcal_lm_marquardt);
    for (it = 0; it < (unsigned)ZCAL_HOMOGRAPHY_MAX_ITER; ++it) {
        int done;
        zcal_status st;
        *iters = it;
        if (zcal_lm_cost_at_floor(cost, p->n, ZR(1))) {
            return ZCAL_OK;
        }
        st = ml_iteration(p, &cost, &dmp, w, &done);
        if (st != ZCAL_OK) {
            return st;
        }
        if (done) {
            *iters = it + 1;
            return ZCAL_OK;
        }
    }
    *iters = it;
    return zcal_lm_cost_at_floor(cost, p->n, ZR(1)) ? ZCAL_OK : ZCAL_ERR_NO_CONVERGENCE;
}

#endif /* ZCAL_WITH_HOMOGRAPHY_ML */

zcal_status zcal_homography_estimate(const zcal_point2 *board, const zcal_point2 *image, uint32_t n,
                                     zcal_real H[9], zcal_homography_info *info)
{
    zcal_hom_scratch w;
    zcal_board_src b;
    zcal_view_norms nv;
    zcal_status st;
    if (board == 0 || H == 0) {
        return ZCAL_ERR_NULL;
    }
    zcal_board_src_points(&b, board);
    st = zcal_homography_check_points(&b, image, n, &nv);
    if (st != ZCAL_OK) {
        return st;
    }
    return zcal_homography_fit(&b, image, n, &nv, H, info, &w);
}

/* Normalised DLT: h into the scratch (unit norm, w > 0 at the points) from the
 * right singular vector of the smallest singular value; *rcond the ratio of
 * the second smallest singular value to the largest. Not inlined: its
 * singular values and rows are not on the stack of the ML refinement. */
static ZCAL_NOINLINE zcal_status dlt(const ml_problem *p, zcal_hom_scratch *w, zcal_real *rcond,
                                     unsigned *sweeps)
{
    zcal_real *M = &w->r[HS_DLT_R], *F = &w->r[HS_DLT_V], *h = &w->r[HS_H];
    zcal_real X, Y, sv[9];
    zcal_status st;
    unsigned j;
    uint32_t i;
    zcal_qr_reset(M, 9);
    for (i = 0; i < p->n; ++i) {
        zcal_real u, v;
        board_norm(p->tb, p->board, i, &X, &Y);
        apply_norm(p->ti, &p->image[i], &u, &v);
        {
            const zcal_real r1[9] = {X, Y, ZR(1), ZR(0), ZR(0), ZR(0), -u * X, -u * Y, -u};
            const zcal_real r2[9] = {ZR(0), ZR(0), ZR(0), X, Y, ZR(1), -v * X, -v * Y, -v};
            zcal_qr_add_row(M, 9, r1);
            zcal_qr_add_row(M, 9, r2);
        }
    }
    st = zcal_svd_jacobi(M, 9, 9, F, sv, sweeps);
    if (st != ZCAL_OK) {
        return st;
    }
    if (!(sv[7] > ZCAL_TOL_RANK * sv[0])) {
        return ZCAL_ERR_DEGENERATE_VIEW; /* null space of dimension >= 2 */
    }
    *rcond = sv[7] / sv[0];
    for (j = 0; j < 9; ++j) { /* h over R, which the SVD has left behind */
        h[j] = F[j * 9 + 8];
    }
    /* Sign: w = h7 X + h8 Y + h9 must be positive at every point. */
    board_norm(p->tb, p->board, 0, &X, &Y);
    if (h[6] * X + h[7] * Y + h[8] < ZR(0)) {
        for (j = 0; j < 9; ++j) {
            h[j] = -h[j];
        }
    }
    return ZCAL_OK;
}

#if !ZCAL_WITH_HOMOGRAPHY_ML
/* The test the ML refinement's cost makes at every step, for the DLT alone:
 * w > 0 at every point. Points on both sides of the vanishing line are a
 * mirror image, not a view of the board. */
static zcal_status dlt_in_front(const ml_problem *p, const zcal_real h[9])
{
    uint32_t i;
    for (i = 0; i < p->n; ++i) {
        zcal_real X, Y;
        board_norm(p->tb, p->board, i, &X, &Y);
        if (!(h[6] * X + h[7] * Y + h[8] > ZR(0))) {
            return ZCAL_ERR_DEGENERATE_VIEW;
        }
    }
    return ZCAL_OK;
}
#endif

/* Pixel homography out = Ti^-1 h Tb, scaled so that out[8] = 1 unless the
 * board origin lies (nearly) on the vanishing line compared with the points:
 * w = h7 X + h8 Y + h9 is positive at every point, and out[8] is w at the
 * origin; below 1e-3 of the largest w over the points the origin's pixel is
 * meaningless and out gets unit norm. Not inlined: its matrices are not on
 * the stack of the DLT and the refinement. */
static ZCAL_NOINLINE zcal_status denormalise(const ml_problem *p, const zcal_real h[9], zcal_real out[9])
{
    zcal_real T[9], tmp[9], nrm = ZR(0), wmax = ZR(0), sc;
    unsigned j;
    uint32_t i;
    T[0] = p->tb->s; T[1] = ZR(0); T[2] = -p->tb->s * p->tb->mx;
    T[3] = ZR(0); T[4] = p->tb->s; T[5] = -p->tb->s * p->tb->my;
    T[6] = ZR(0); T[7] = ZR(0); T[8] = ZR(1);
    zcal_mat3_mul(h, T, tmp);
    T[0] = ZR(1) / p->ti->s; T[1] = ZR(0); T[2] = p->ti->mx;
    T[3] = ZR(0); T[4] = ZR(1) / p->ti->s; T[5] = p->ti->my;
    zcal_mat3_mul(T, tmp, out);
    for (j = 0; j < 9; ++j) {
        nrm += out[j] * out[j];
    }
    nrm = zsqrt(nrm);
    for (i = 0; i < p->n; ++i) {
        zcal_point2 q;
        zcal_board_get(p->board, i, &q);
        wmax = zmax(wmax, out[6] * q.x + out[7] * q.y + out[8]);
    }
    sc = (out[8] > ZR(1e-3) * wmax) ? out[8] : nrm;
    for (j = 0; j < 9; ++j) {
        out[j] /= sc;
    }
    return zcal_all_finite(out, 9) ? ZCAL_OK : ZCAL_ERR_DEGENERATE_VIEW;
}

/* RMS pixel error of the homography H over the view's points. */
static zcal_real pixel_rms(const ml_problem *p, const zcal_real H[9])
{
    zcal_real ss = ZR(0);
    uint32_t i;
    for (i = 0; i < p->n; ++i) {
        zcal_point2 q;
        zcal_real w, eu, ev;
        zcal_board_get(p->board, i, &q);
        w = H[6] * q.x + H[7] * q.y + H[8];
        eu = p->image[i].x - (H[0] * q.x + H[1] * q.y + H[2]) / w;
        ev = p->image[i].y - (H[3] * q.x + H[4] * q.y + H[5]) / w;
        ss += eu * eu + ev * ev;
    }
    return zsqrt(ss / (zcal_real)p->n);
}

zcal_status zcal_homography_fit(const zcal_board_src *board, const zcal_point2 *image, uint32_t n,
                                const zcal_view_norms *norms, zcal_real H[9],
                                zcal_homography_info *info, zcal_hom_scratch *w)
{
    ml_problem p;
    zcal_real *out = &w->r[HS_F]; /* free once the refinement is over */
    zcal_real rcond = ZR(0);
    zcal_status st;
    unsigned sweeps = 0, j;
    uint32_t iters = 0;

    p.board = board;
    p.image = image;
    p.n = n;
    p.tb = &norms->board;
    p.ti = &norms->image;
    st = dlt(&p, w, &rcond, &sweeps);
#if ZCAL_WITH_HOMOGRAPHY_ML
    if (st == ZCAL_OK) {
        st = ml_refine(&p, w, &iters);
    }
#else
    if (st == ZCAL_OK) {
        st = dlt_in_front(&p, &w->r[HS_H]);
    }
#endif
    if (st == ZCAL_OK) {
        st = denormalise(&p, &w->r[HS_H], out);
    }
    if (st != ZCAL_OK) {
        return st;
    }
    if (info != 0) {
        info->svd_sweeps = sweeps;
        info->ml_iterations = iters;
        info->rcond = rcond;
        info->rms = pixel_rms(&p, out);
    }
    for (j = 0; j < 9; ++j) {
        H[j] = out[j];
    }
    return ZCAL_OK;
}

zcal_status zcal_homography_refit(const zcal_board_src *board, const zcal_point2 *image, uint32_t n,
                                  zcal_real H[9], zcal_hom_scratch *w)
{
    zcal_view_norms nv;
    /* cannot fail on points zcal_homography_check_points() accepted; a
     * session's stored points changed from outside can fail here */
    const zcal_status st = view_norms(board, image, n, &nv);
    return st == ZCAL_OK ? zcal_homography_fit(board, image, n, &nv, H, 0, w) : st;
}
