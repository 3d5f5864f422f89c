/* start_radial.c - a start that strong distortion cannot mislead: the radial camera.
 *
 * With the distortion radial about the principal point c, a pixel p and its
 * board point X satisfy (p - c) = L(r) / Zc * A2 (Xc, Yc) with A2 = [[fx, s],
 * [0, fy]] and L > 0: the direction of p - c is that of A2 (R_12 X + t_12),
 * whatever L is. For a plane (X = (X, Y, 1) on the board) that is a 2 x 3
 * "radial camera" P = A2 [r1 r2 t]_(rows 1, 2) with
 *     (u - cu) (p2 . X) - (v - cv) (p1 . X) = 0        (one row per point),
 * linear in P (the 1D radial camera of Thirthala and Pollefeys, ICCV 2005);
 * and only the true centre lets one P explain every point of a view, so the
 * same constraint also finds the centre (as in Hartley and Kang, TPAMI 2007;
 * both in docs/DESIGN.md, references). So:
 *
 * 1. Centre. For a candidate c every view's P is the null vector of its rows
 *    (streaming QR, Jacobi SVD of the 6 x 6 factor) and the smallest singular
 *    value squared is how badly c explains the directions. Their sum over
 *    views is minimised over c: an 11 x 11 grid over +-0.5 half-diagonals
 *    about the image centre, then a pattern search halving its step. With
 *    little distortion the cost is flat and the centre loose; then the
 *    other starts serve, this one is for the strongly distorted cases.
 *
 * 2. Rotation. With Q = [p1 / a; p2] (a = fx / fy, 1 unless fixed; skew 0)
 *    Q = m^(1/2) [r11 r12 t1; r21 r22 t2]. With b the left 2 x 2 of Q,
 *    alpha = |b_col1|^2, beta = |b_col2|^2, gamma = b_col1 . b_col2, the
 *    missing third components c1, c2 of r1, r2 solve c1^2 = m - alpha,
 *    c2^2 = m - beta, c1 c2 = -gamma, so
 *        m = (alpha + beta + sqrt((alpha - beta)^2 + 4 gamma^2)) / 2
 *    and (c1, c2) up to a joint sign (the board mirrored in its plane's
 *    tilt). The sign of P is fixed by (p - c) . (P X) > 0 (L > 0).
 *
 * 3. Depth, focal length, lens. With the rotation and (t1, t2) known, each
 *    point has x_c, y_c (board units), rho = |(x_c, y_c)| and w = r31 X +
 *    r32 Y; only t_z is unknown per view. The measured distorted distance
 *    d = |((u - cu) / a, v - cv)| / hd (hd the half-diagonal) obeys, in a
 *    two-term division model rho / z = (d / f)(1 + l1 d^2 + l2 d^4)^-1,
 *        f rho + k1' rho d^2 + k2' rho d^4 - d t_z = d w,
 *    linear in f, k1' = f l1, k2' = f l2 and each t_z. Each view's t_z is
 *    eliminated by a QR of its rows (the rows left over are folded into the
 *    3-unknown system). The two signs of (c1, c2) fit a view equally well
 *    (the mirrored tilt flips w, and the fit follows with -f, -t_z); the one
 *    whose own small fit has f > 0 is the board in front of the camera.
 *    Then every pose is complete, fy = f hd, fx = a fy, and k1 k2 follow
 *    linearly (start.c).
 */
#include "start.h"

#include "linalg.h"
#include "refine.h"
#include "rotation.h"

#define CENTRE_GRID 11u          /* grid points per axis */
#define CENTRE_SPAN ZR(0.5)      /* half-width of the grid, half-diagonals */
#define CENTRE_REFINES 8u        /* pattern-search halvings */
#define RADIAL_MIN_POINTS 8u     /* fewest points for a view's radial camera */
#define RADIAL_P 6u              /* entries of a radial camera P (2 x 3, row-major) */

/* Scratch in a view's LM block while the start runs (the LM overwrites it):
 * after the homography (9 reals), the view's rotation (9) and the first row
 * of its depth QR (up to 5). */
#define VIEW_R_ROT (VIEW_R_LM + 9u)
#define VIEW_R_DEPTH (VIEW_R_LM + 18u)
#define RADIAL_FOCAL_STEPS 8         /* focal search: f0 2^(k/4), |k| <= this */

typedef struct radial_geom {
    zcal_real c0u, c0v, hd; /* image centre and half-diagonal, pixels */
    zcal_real aspect;       /* fx / fy assumed */
} radial_geom;

/* Board normalisation of view i: centroid and scale (RMS distance sqrt(2)). */
static void radial_board_norm(const zcal_calib *s, uint32_t i, zcal_real *mx, zcal_real *my, zcal_real *sc)
{
    const view_hdr *h = zcal_view_hdr(s, i);
    zcal_board_src bs;
    zcal_real sx = ZR(0), sy = ZR(0), sq = ZR(0), var;
    uint32_t j;
    zcal_view_board_src(s, i, &bs);
    for (j = 0; j < h->n; ++j) {
        zcal_point2 p;
        zcal_board_get(&bs, j, &p);
        sx += p.x;
        sy += p.y;
    }
    *mx = sx / (zcal_real)h->n;
    *my = sy / (zcal_real)h->n;
    for (j = 0; j < h->n; ++j) {
        zcal_point2 p;
        zcal_board_get(&bs, j, &p);
        sq += zsq(p.x - *mx) + zsq(p.y - *my);
    }
    var = sq / (zcal_real)h->n;
    *sc = var > ZR(0) ? zsqrt(ZR(2) / var) : ZR(1);
}

/* Radial camera of view i for the centre (cu, cv) in normalised image
 * coordinates: P (6, normalised board coordinates) and the residual (the
 * smallest singular value squared). 0 when the view cannot give one. The
 * 6 x 6 factor and its right singular vectors in the global block's M and
 * S, idle while a start runs (576 bytes in double off the stack). */
static int view_radial(const zcal_calib *s, uint32_t i, const radial_geom *g, zcal_real cu,
                       zcal_real cv, zcal_real P[RADIAL_P], zcal_real *res)
{
    const view_hdr *h = zcal_view_hdr(s, i);
    const zcal_point2 *img = zcal_view_image(s, i);
    zcal_real *R = zcal_global(s)->M, *V = zcal_global(s)->S;
    zcal_real sv[RADIAL_P], mx, my, sc;
    zcal_board_src bs;
    uint32_t j;
    unsigned k;
    if (h->n < RADIAL_MIN_POINTS) {
        return 0;
    }
    radial_board_norm(s, i, &mx, &my, &sc);
    zcal_view_board_src(s, i, &bs);
    zcal_qr_reset(R, RADIAL_P);
    for (j = 0; j < h->n; ++j) {
        zcal_point2 p;
        zcal_real X, Y, du, dv;
        zcal_board_get(&bs, j, &p);
        X = sc * (p.x - mx);
        Y = sc * (p.y - my);
        du = (img[j].x - g->c0u) / g->hd - cu;
        dv = (img[j].y - g->c0v) / g->hd - cv;
        {
            const zcal_real row[RADIAL_P] = {-dv * X, -dv * Y, -dv, du * X, du * Y, du};
            zcal_qr_add_row(R, RADIAL_P, row);
        }
    }
    /* P: the right singular vector of the smallest singular value (the last) */
    if (zcal_svd_jacobi(R, RADIAL_P, RADIAL_P, V, sv, 0) != ZCAL_OK ||
        !(sv[RADIAL_P - 2u] > ZCAL_TOL_RANK * sv[0])) {
        return 0;
    }
    for (k = 0; k < RADIAL_P; ++k) {
        P[k] = V[k * RADIAL_P + (RADIAL_P - 1u)];
    }
    *res = sv[RADIAL_P - 1u] * sv[RADIAL_P - 1u];
    return 1;
}

/* How badly the centre (cu, cv) explains the directions of every view: the
 * summed residual of the views that have a radial camera there, and in
 * *nfail the views that have none (a centre that loses a view is worse,
 * whatever its sum). */
static zcal_real centre_cost(const zcal_calib *s, const radial_geom *g, zcal_real cu, zcal_real cv,
                             uint32_t *nfail)
{
    zcal_real sum = ZR(0), P[RADIAL_P], r;
    uint32_t i;
    *nfail = 0;
    for (i = 0; i < s->priv.n_views; ++i) {
        if (view_radial(s, i, g, cu, cv, P, &r)) {
            sum += r;
        } else {
            *nfail += 1u;
        }
    }
    return sum;
}

/* Keeps (u, v) in the best so far when it loses fewer views, or as many at
 * a lower cost. */
typedef struct {
    zcal_real u, v, cost;
    uint32_t nfail;
} centre_best;

static void centre_try(const zcal_calib *s, const radial_geom *g, zcal_real u, zcal_real v, centre_best *b)
{
    uint32_t nf;
    const zcal_real c = centre_cost(s, g, u, v, &nf);
    if (nf < b->nfail || (nf == b->nfail && c < b->cost)) {
        b->u = u;
        b->v = v;
        b->cost = c;
        b->nfail = nf;
    }
}

static void centre_search(const zcal_calib *s, const radial_geom *g, zcal_real *cu, zcal_real *cv)
{
    const uint32_t gaps = CENTRE_GRID - 1u;
    const zcal_real step0 = ZR(2) * CENTRE_SPAN / (zcal_real)gaps;
    zcal_real step = step0;
    centre_best b;
    uint32_t a, bi, r;
    b.u = b.v = b.cost = ZR(0);
    b.nfail = UINT32_MAX; /* the first candidate is taken */
    for (a = 0; a < CENTRE_GRID; ++a) {
        for (bi = 0; bi < CENTRE_GRID; ++bi) {
            centre_try(s, g, -CENTRE_SPAN + step0 * (zcal_real)a, -CENTRE_SPAN + step0 * (zcal_real)bi, &b);
        }
    }
    for (r = 0; r < CENTRE_REFINES; ++r) {
        const zcal_real u0 = b.u, v0 = b.v;
        int du, dv;
        step *= ZR(0.5);
        for (du = -1; du <= 1; ++du) {
            for (dv = -1; dv <= 1; ++dv) {
                if (du != 0 || dv != 0) {
                    centre_try(s, g, u0 + step * (zcal_real)du, v0 + step * (zcal_real)dv, &b);
                }
            }
        }
    }
    *cu = b.u;
    *cv = b.v;
}

/* Rotation and (t1, t2) of view i from its radial camera (see the top); hyp
 * 0 or 1 picks the sign of (c1, c2). 0 when the camera is not a view. */
static int upgrade(const zcal_calib *s, uint32_t i, const radial_geom *g, zcal_real cu, zcal_real cv,
                   unsigned hyp, zcal_real Rm[9], zcal_real t[2])
{
    const view_hdr *h = zcal_view_hdr(s, i);
    const zcal_point2 *img = zcal_view_image(s, i);
    zcal_real P[RADIAL_P], Q[RADIAL_P], mx, my, sc, res, al, be, ga, m, c1, c2, sm, dot = ZR(0);
    zcal_board_src bs;
    uint32_t j;
    unsigned k;
    if (!view_radial(s, i, g, cu, cv, P, &res)) {
        return 0;
    }
    /* back to raw board coordinates: P X_norm = P T X_raw, T = [sc 0 -sc mx; 0 sc -sc my; 0 0 1] */
    radial_board_norm(s, i, &mx, &my, &sc);
    for (k = 0; k < 2u; ++k) {
        const zcal_real p0 = P[3u * k], p1 = P[3u * k + 1u], p2 = P[3u * k + 2u];
        P[3u * k] = p0 * sc;
        P[3u * k + 1u] = p1 * sc;
        P[3u * k + 2u] = p2 - p0 * sc * mx - p1 * sc * my;
    }
    /* sign: the pixel lies on the side the radial camera points to */
    zcal_view_board_src(s, i, &bs);
    for (j = 0; j < h->n; ++j) {
        zcal_point2 p;
        zcal_board_get(&bs, j, &p);
        dot += ((img[j].x - g->c0u) / g->hd - cu) * (P[0] * p.x + P[1] * p.y + P[2]) +
               ((img[j].y - g->c0v) / g->hd - cv) * (P[3] * p.x + P[4] * p.y + P[5]);
    }
    for (k = 0; k < RADIAL_P; ++k) {
        Q[k] = (dot < ZR(0)) ? -P[k] : P[k];
    }
    for (k = 0; k < 3u; ++k) {
        Q[k] /= g->aspect;
    }
    al = Q[0] * Q[0] + Q[3] * Q[3];
    be = Q[1] * Q[1] + Q[4] * Q[4];
    ga = Q[0] * Q[1] + Q[3] * Q[4];
    m = ZR(0.5) * (al + be + zsqrt(zsq(al - be) + ZR(4) * ga * ga));
    if (!(m > ZR(0)) || !zfinite(m)) {
        return 0;
    }
    if (m - al >= m - be) {
        c1 = zsqrt(zmax(ZR(0), m - al));
        c2 = c1 > ZR(0) ? -ga / c1 : ZR(0);
    } else {
        c2 = zsqrt(zmax(ZR(0), m - be));
        c1 = -ga / c2;
    }
    if (hyp != 0u) {
        c1 = -c1;
        c2 = -c2;
    }
    sm = zsqrt(m);
    {
        const zcal_real r1[3] = {Q[0] / sm, Q[3] / sm, c1 / sm};
        const zcal_real r2[3] = {Q[1] / sm, Q[4] / sm, c2 / sm};
        zcal_real r3[3], M[9];
        zcal_cross3(r1, r2, r3);
        for (k = 0; k < 3u; ++k) {
            M[k * 3u] = r1[k];
            M[k * 3u + 1u] = r2[k];
            M[k * 3u + 2u] = r3[k];
        }
        if (zcal_nearest_rotation(M, Rm) != ZCAL_OK) {
            return 0;
        }
    }
    t[0] = Q[2] / sm;
    t[1] = Q[5] / sm;
    return zcal_all_finite(Rm, 9) && zcal_all_finite(t, 2);
}

/* The depth rows of view i (see the top, step 3), folded by QR into the
 * factor D. With ffix > 0 the focal length is that (normalised) value and
 * the columns are t_z, k1', k2' and the right-hand side d w - f rho (4);
 * else t_z, f, k1', and with nk = 2 k2', then d w (4 or 5). */
static unsigned depth_rows(const zcal_calib *s, uint32_t i, const radial_geom *g, zcal_real cu,
                           zcal_real cv, const zcal_real Rm[9], const zcal_real t[2], zcal_real ffix,
                           unsigned nk, zcal_real *D)
{
    const view_hdr *h = zcal_view_hdr(s, i);
    const zcal_point2 *img = zcal_view_image(s, i);
    const unsigned n = ffix > ZR(0) ? 4u : 2u + nk + 1u;
    zcal_board_src bs;
    uint32_t j;
    zcal_view_board_src(s, i, &bs);
    zcal_qr_reset(D, n);
    for (j = 0; j < h->n; ++j) {
        zcal_point2 p;
        zcal_real xc, yc, w, rho, du, dv, d, d2, row[5];
        unsigned c;
        zcal_board_get(&bs, j, &p);
        xc = Rm[0] * p.x + Rm[1] * p.y + t[0];
        yc = Rm[3] * p.x + Rm[4] * p.y + t[1];
        w = Rm[6] * p.x + Rm[7] * p.y;
        rho = zsqrt(xc * xc + yc * yc);
        du = ((img[j].x - g->c0u) / g->hd - cu) / g->aspect;
        dv = (img[j].y - g->c0v) / g->hd - cv;
        d = zsqrt(du * du + dv * dv);
        d2 = d * d;
        row[0] = -d;
        c = 1u;
        if (!(ffix > ZR(0))) {
            row[c] = rho;
            c += 1u;
        }
        row[c] = rho * d2;
        c += 1u;
        if (ffix > ZR(0) || nk > 1u) {
            row[c] = rho * d2 * d2;
            c += 1u;
        }
        row[c] = d * w - (ffix > ZR(0) ? ffix * rho : ZR(0));
        zcal_qr_add_row(D, n, row);
    }
    return n;
}

/* Back substitution in the triangular factor G (leading dimension ld,
 * unknowns nu, right-hand side in column nu), keeping the fewest trailing
 * unknowns dropped that gives finite values with x[0] > 0 when need_pos
 * (dropping trailing unknowns of a QR factor solves the smaller problem). */
static int back_solve(const zcal_real *G, unsigned ld, unsigned nu, int need_pos, zcal_real *x)
{
    unsigned nt, c, a;
    for (nt = nu; nt > 0u; --nt) {
        int ok = 1;
        for (c = 0; c < nu; ++c) {
            x[c] = ZR(0);
        }
        for (c = 0; c < nt; ++c) {
            const unsigned k = nt - 1u - c; /* bottom row first */
            zcal_real v = G[k * ld + nu];
            if (!(zfabs(G[k * ld + k]) > ZR(0))) {
                ok = 0;
                break;
            }
            for (a = k + 1u; a < nt; ++a) {
                v -= G[k * ld + a] * x[a];
            }
            x[k] = v / G[k * ld + k];
        }
        if (ok && zcal_all_finite(x, nu) && (!need_pos || x[0] > ZR(0))) {
            return 1;
        }
    }
    return 0;
}

/* Rotation of view i kept in the scratch by the upgrade. */
static const zcal_real *view_rot(const zcal_calib *s, uint32_t i)
{
    return zcal_view_reals(s, i) + VIEW_R_ROT;
}

/* Poses of every view for the normalised focal length f: t_z of the views
 * with a radial camera from the depth fit at that f, the others from their
 * homographies with cam's intrinsics. Returns 0 when it fails. */
static int poses_for_focal(const zcal_calib *s, const radial_geom *g, zcal_real cu, zcal_real cv,
                           zcal_real f, const zcal_camera *cam)
{
    zcal_real G[9], x[2];
    uint32_t i;
    unsigned k, a;
    zcal_qr_reset(G, 3);
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_real *r = zcal_view_reals(s, i);
        zcal_real D[16];
        if ((zcal_view_hdr(s, i)->flags & VIEW_TMP_POSED) == 0u) {
            continue;
        }
        (void)depth_rows(s, i, g, cu, cv, view_rot(s, i), r + VIEW_R_POSE + 3u, f, 0u, D);
        for (k = 0; k < 4u; ++k) {
            r[VIEW_R_DEPTH + k] = D[k];
        }
        for (k = 1; k < 4u; ++k) {
            zcal_real row[3];
            for (a = 0; a < 3u; ++a) {
                row[a] = D[k * 4u + 1u + a];
            }
            zcal_qr_add_row(G, 3, row);
        }
    }
    if (!back_solve(G, 3, 2, 0, x)) {
        x[0] = x[1] = ZR(0);
    }
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_real *r = zcal_view_reals(s, i);
        zcal_pose pose;
        if ((zcal_view_hdr(s, i)->flags & VIEW_TMP_POSED) != 0u) {
            const zcal_real *D0 = r + VIEW_R_DEPTH;
            const zcal_real tz = (D0[3] - D0[1] * x[0] - D0[2] * x[1]) / D0[0];
            if (tz > ZR(0) && zfinite(tz)) {
                r[VIEW_R_POSE + 5u] = tz;
                continue;
            }
        }
        if (zcal_zhang_extrinsics(cam, r + VIEW_R_H, &pose) != ZCAL_OK) {
            return 0;
        }
        /* a view with a radial camera keeps its rotation, t1 and t2 */
        if ((zcal_view_hdr(s, i)->flags & VIEW_TMP_POSED) == 0u) {
            zcal_pose_store(r, &pose);
        } else {
            r[VIEW_R_POSE + 5u] = pose.tvec[2];
        }
    }
    return 1;
}

/* Reprojection cost of the candidate focal length fp (pixels, fy): poses as
 * above, k1 k2 linear; *cam gets the candidate. Negative when it fails. */
static zcal_real focal_cost(const zcal_calib *s, const zcal_options *opt, const radial_geom *g,
                            zcal_real cu, zcal_real cv, zcal_real fp, zcal_camera *cam)
{
    zcal_real cost;
    uint32_t npts;
    unsigned k;
    cam->fy = fp;
    cam->fx = g->aspect * fp;
    for (k = 0; k < ZCAL_DIST_TERMS; ++k) {
        cam->dist[k] = ZR(0);
    }
    if (!poses_for_focal(s, g, cu, cv, fp / g->hd, cam) ||
        zcal_start_radial(s, opt->dist, cam) != ZCAL_OK ||
        zcal_residual_pass(s, cam, &cost, &npts) != ZCAL_OK || !zfinite(cost)) {
        return ZR(-1);
    }
    return cost;
}

/* Each view's rotation and (t1, t2): the sign hypothesis whose own (t_z, f,
 * k1') fit has the larger (positive) focal length. The rotation goes to the
 * scratch and the pose slots (rvec), t1 t2 to the pose slots; the view is
 * marked VIEW_TMP_POSED. Returns the views that have one. Not inlined (nor
 * linear_focal()): their locals are not on the stack of the focal search. */
static ZCAL_NOINLINE uint32_t upgrade_views(const zcal_calib *s, const radial_geom *g, zcal_real cu, zcal_real cv)
{
    uint32_t i, used = 0;
    unsigned k;
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_real *r = zcal_view_reals(s, i);
        zcal_real Rb[9], tb[2], best = ZR(0), rvec[3];
        unsigned hyp;
        zcal_view_hdr(s, i)->flags &= ~VIEW_TMP_POSED;
        for (hyp = 0; hyp < 2u; ++hyp) {
            zcal_real Rm[9], t[2], D4[16], x[2];
            if (!upgrade(s, i, g, cu, cv, hyp, Rm, t)) {
                continue;
            }
            (void)depth_rows(s, i, g, cu, cv, Rm, t, ZR(0), 1u, D4);
            /* The two signs fit equally well (mirroring the tilt flips w, and
             * the fit follows with -f, -k1', -t_z): the board is in front of
             * the camera with a positive focal length for one of them. The
             * (f, k1') rows of the factor do not involve t_z. */
            if (back_solve(D4 + 5, 4u, 2u, 0, x) && x[0] > best) {
                best = x[0];
                for (k = 0; k < 9u; ++k) {
                    Rb[k] = Rm[k];
                }
                tb[0] = t[0];
                tb[1] = t[1];
            }
        }
        if (!(best > ZR(0)) || zcal_rotation_to_rvec(Rb, rvec) != ZCAL_OK) {
            continue; /* no radial camera: the pose comes from the homography */
        }
        for (k = 0; k < 9u; ++k) {
            r[VIEW_R_ROT + k] = Rb[k];
        }
        for (k = 0; k < 3u; ++k) {
            r[VIEW_R_POSE + k] = rvec[k];
        }
        r[VIEW_R_POSE + 3u] = tb[0];
        r[VIEW_R_POSE + 4u] = tb[1];
        zcal_view_hdr(s, i)->flags |= VIEW_TMP_POSED;
        ++used;
    }
    return used;
}

/* The focal length of the linear fit with f unknown (see the top), normalised;
 * 0 when the fit gives none. */
static ZCAL_NOINLINE zcal_real linear_focal(const zcal_calib *s, const radial_geom *g, zcal_real cu, zcal_real cv)
{
    zcal_real G[16], x[3];
    uint32_t i;
    unsigned k, a;
    zcal_qr_reset(G, 4);
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_real D[25];
        if ((zcal_view_hdr(s, i)->flags & VIEW_TMP_POSED) == 0u) {
            continue;
        }
        (void)depth_rows(s, i, g, cu, cv, view_rot(s, i), zcal_view_reals(s, i) + VIEW_R_POSE + 3u,
                         ZR(0), 2u, D);
        for (k = 1; k < 5u; ++k) {
            zcal_real row[4];
            for (a = 0; a < 4u; ++a) {
                row[a] = D[k * 5u + 1u + a];
            }
            zcal_qr_add_row(G, 4, row);
        }
    }
    return back_solve(G, 4, 3, 1, x) ? x[0] : ZR(0);
}

static zcal_status radial_done(const zcal_calib *s, zcal_status st)
{
    uint32_t i;
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_view_hdr(s, i)->flags &= ~VIEW_TMP_POSED;
    }
    return st;
}

zcal_status zcal_start_radial_camera(const zcal_calib *s, const zcal_options *opt, zcal_camera *cam)
{
    zcal_camera fixbuf, c, best;
    const zcal_camera *fixed = zcal_start_fixed(s, opt, &fixbuf);
    radial_geom g;
    zcal_real cu = ZR(0), cv = ZR(0), f0, fbest = ZR(0), cbest = ZR(-1), ratio;
    int k;
    unsigned r;
    zcal_image_centre(s->priv.width, s->priv.height, &g.c0u, &g.c0v);
    g.hd = zcal_image_half_diagonal(s->priv.width, s->priv.height);
    g.aspect = (fixed != 0 && (opt->flags & ZCAL_FLAG_FIX_ASPECT) != 0u) ? fixed->fx / fixed->fy : ZR(1);
    if (fixed != 0 && (opt->flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) != 0u) {
        cu = (fixed->cx - g.c0u) / g.hd;
        cv = (fixed->cy - g.c0v) / g.hd;
    } else {
        centre_search(s, &g, &cu, &cv);
    }
    if (upgrade_views(s, &g, cu, cv) == 0u) {
        return radial_done(s, ZCAL_ERR_PARALLEL_VIEWS);
    }
    /* The linear fit's focal length is biased where the lens terms trade
     * against it; it centres a search scored by the reprojection cost. */
    f0 = linear_focal(s, &g, cu, cv);
    f0 = (f0 > ZR(0) ? f0 : ZR(1)) * g.hd;
    c = opt->guess;
    c.cx = g.c0u + cu * g.hd;
    c.cy = g.c0v + cv * g.hd;
    c.skew = ZR(0);
    c.valid_radius = ZR(0);
    best = c;
    for (k = -RADIAL_FOCAL_STEPS; k <= RADIAL_FOCAL_STEPS; ++k) {
        zcal_real f = f0, cost;
        int j;
        for (j = 0; j < (k < 0 ? -k : k); ++j) { /* f0 2^(k/4) */
            f = (k < 0) ? f / ZR(1.189207115002721) : f * ZR(1.189207115002721);
        }
        cost = focal_cost(s, opt, &g, cu, cv, f, &c);
        if (cost >= ZR(0) && (cbest < ZR(0) || cost < cbest)) {
            cbest = cost;
            fbest = f;
            best = c;
        }
    }
    if (cbest < ZR(0)) {
        return radial_done(s, ZCAL_ERR_PARALLEL_VIEWS);
    }
    ratio = ZR(1.0905077326652577); /* 2^(1/8) */
    for (r = 0; r < 3u; ++r) {
        const zcal_real cand[2] = {fbest / ratio, fbest * ratio};
        unsigned j;
        for (j = 0; j < 2u; ++j) {
            const zcal_real cost = focal_cost(s, opt, &g, cu, cv, cand[j], &c);
            if (cost >= ZR(0) && cost < cbest) {
                cbest = cost;
                fbest = cand[j];
                best = c;
            }
        }
        ratio = zsqrt(ratio);
    }
    /* leave the winner's poses in the workspace */
    if (focal_cost(s, opt, &g, cu, cv, fbest, &c) < ZR(0)) {
        return radial_done(s, ZCAL_ERR_PARALLEL_VIEWS);
    }
    best.dist[0] = best.dist[1] = ZR(0); /* k1 k2 again from the poses (start.c) */
    *cam = best;
    return radial_done(s, ZCAL_OK);
}
