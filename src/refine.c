/* refine.c - Levenberg-Marquardt over intrinsics, distortion and all poses.
 *
 * Unknowns: a (p <= 10 free intrinsics) and b_i (6 per view: rvec, tvec).
 * The normal matrix of the damped Gauss-Newton step is an arrow:
 *
 *     [ U + l Da    W_1   ...  W_n  ] [da ]   [g_a ]
 *     [ W_1^T    V*_1            0  ] [db1] = [g_1 ]      V*_i = V_i + l Dv_i
 *     [  ...            ...         ] [...]   [... ]
 *     [ W_n^T      0         V*_n   ] [dbn]   [g_n ]
 *
 * with U = sum J_a^T J_a, V_i = sum J_bi^T J_bi, W_i = sum J_a^T J_bi over
 * the points of view i, and g = J^T r. Eliminating the poses (Schur
 * complement on the intrinsics block):
 *
 *     S da = g_a - sum_i W_i e_i,   S = U + l Da - sum_i W_i F_i,
 *     F_i = V*_i^-1 W_i^T (6 x p),  e_i = V*_i^-1 g_i (6),
 *     db_i = e_i - F_i da.
 *
 * One pass over the points builds U, and per view V_i, W_i, g_i in scratch;
 * at the end of each view V*_i is factored and F_i, e_i (66 reals) are kept
 * in the view record. Memory and time per iteration are therefore linear in
 * the number of views; S is only p x p. The step for the poses is recomputed
 * from F_i, e_i whenever it is needed (trial, then acceptance) with the same
 * operations in the same order, so it is bit-identical and never stored.
 *
 * The damping is Marquardt's (l times the diagonal), which makes the step
 * invariant to the units of each parameter; all solves are Jacobi-scaled.
 * lambda follows Nielsen's rule, with a floor of 1/10 instead of 1/3 on good
 * steps (about 2 iterations fewer on average from Zhang's start, measured over
 * 200 random cameras). At the end, one undamped pass gives the
 * exact Schur complement S, and S^-1 is the intrinsics block of (J^T J)^-1:
 * cov(a) = sigma^2 S^-1 with sigma^2 = sum |e|^2 / (2N - p_total).
 */
#include "refine.h"

#include "linalg.h"

/* Marquardt parameter below which the pose blocks are solved undamped. */
#define LAMBDA_UNDAMPED ZR(1e-6)

void zcal_param_map_make(const zcal_options *opt, zcal_real aspect, param_map *pm)
{
    unsigned nd = (unsigned)opt->dist, k;
    pm->p = 0;
    pm->fix_aspect = (opt->flags & ZCAL_FLAG_FIX_ASPECT) != 0u;
    pm->aspect = aspect;
    if (!pm->fix_aspect) {
        pm->idx[pm->p++] = ZCAL_P_FX;
    }
    pm->idx[pm->p++] = ZCAL_P_FY;
    if ((opt->flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) == 0u) {
        pm->idx[pm->p++] = ZCAL_P_CX;
        pm->idx[pm->p++] = ZCAL_P_CY;
    }
    if ((opt->flags & ZCAL_FLAG_SKEW) != 0u) {
        pm->idx[pm->p++] = ZCAL_P_SKEW;
    }
    for (k = 0; k < nd; ++k) {
        pm->idx[pm->p++] = ZCAL_P_K1 + k;
    }
}

/* Totals of one Jacobian pass. */
typedef struct pass_out {
    zcal_real cost;   /* sum |e|^2 */
    zcal_real gcos2;  /* largest (g_j)^2 / (H_jj cost): squared gradient cosine */
    zcal_real sum_s;  /* sum g_i^T V*_i^-1 g_i */
    zcal_real diff2;  /* sum |e_j - e_j'|^2 over successive used points j', j of a view */
    uint32_t npts;
    uint32_t ndiff;   /* terms of diff2 */
    uint32_t nviews;
} pass_out;

/* Slots of the 10-vector, for the structured accumulation. */
#define SFX ZCAL_P_FX
#define SFY ZCAL_P_FY
#define SCX ZCAL_P_CX
#define SCY ZCAL_P_CY
#define SSK ZCAL_P_SKEW
#define SK1 ZCAL_P_K1
#define NS ZCAL_NUM_INTRINSICS

/* Add one point to the view's blocks. The intrinsics Jacobian has a fixed
 * pattern (camera.h): u-row (xd, 0, 1, 0, yd, Du), v-row (0, yd, 0, 1, 0, Dv)
 * with Du = fx dxk + skew dyk, Dv = fy dyk; written out it costs about 230
 * multiply-adds per point instead of 300 for dense 2 x 16 rows. All 10
 * slots are accumulated whatever is free; fixed ones are dropped when the
 * small system is formed. M and W are lower / slot-major. */
static void accumulate_point(zcal_real *restrict M, zcal_real *restrict Ud, zcal_real *restrict ga,
                             zcal_real *restrict V, zcal_real *restrict W, zcal_real *restrict gb,
                             const zcal_camera *restrict cam, const zcal_board_jac *restrict j,
                             zcal_real eu, zcal_real ev)
{
    const zcal_real xd = j->xd, yd = j->yd;
    zcal_real Du[5], Dv[5];
    unsigned i, k, b;
    for (i = 0; i < 5; ++i) {
        Du[i] = cam->fx * j->dxk[i] + cam->skew * j->dyk[i];
        Dv[i] = cam->fy * j->dyk[i];
    }
    M[SFX * NS + SFX] += xd * xd;
    M[SFY * NS + SFY] += yd * yd;
    M[SCX * NS + SFX] += xd;
    M[SCX * NS + SCX] += ZR(1);
    M[SCY * NS + SFY] += yd;
    M[SCY * NS + SCY] += ZR(1);
    M[SSK * NS + SFX] += xd * yd;
    M[SSK * NS + SCX] += yd;
    M[SSK * NS + SSK] += yd * yd;
    Ud[SFX] += xd * xd;
    Ud[SFY] += yd * yd;
    Ud[SCX] += ZR(1);
    Ud[SCY] += ZR(1);
    Ud[SSK] += yd * yd;
    ga[SFX] += xd * eu;
    ga[SFY] += yd * ev;
    ga[SCX] += eu;
    ga[SCY] += ev;
    ga[SSK] += yd * eu;
    for (i = 0; i < 5; ++i) {
        zcal_real *row = &M[(SK1 + i) * NS];
        row[SFX] += Du[i] * xd;
        row[SFY] += Dv[i] * yd;
        row[SCX] += Du[i];
        row[SCY] += Dv[i];
        row[SSK] += Du[i] * yd;
        for (b = 0; b <= i; ++b) {
            row[SK1 + b] += Du[i] * Du[b] + Dv[i] * Dv[b];
        }
        Ud[SK1 + i] += Du[i] * Du[i] + Dv[i] * Dv[i];
        ga[SK1 + i] += Du[i] * eu + Dv[i] * ev;
    }
    for (k = 0; k < 6; ++k) {
        const zcal_real pu = j->pu[k], pv = j->pv[k];
        W[SFX * 6 + k] += xd * pu;
        W[SFY * 6 + k] += yd * pv;
        W[SCX * 6 + k] += pu;
        W[SCY * 6 + k] += pv;
        W[SSK * 6 + k] += yd * pu;
        for (i = 0; i < 5; ++i) {
            W[(SK1 + i) * 6 + k] += Du[i] * pu + Dv[i] * pv;
        }
        for (b = 0; b <= k; ++b) {
            V[k * 6 + b] += pu * j->pu[b] + pv * j->pv[b];
        }
        gb[k] += pu * eu + pv * ev;
    }
}

/* Forward and backward substitution with the scaled factor of V*. */
static void lower_solve(const zcal_real *L, const zcal_real *d, zcal_real *x)
{
    unsigned i, k;
    for (i = 0; i < 6; ++i) {
        zcal_real v = d[i] * x[i];
        for (k = 0; k < i; ++k) {
            v -= L[i * 6 + k] * x[k];
        }
        x[i] = v / L[i * 6 + i];
    }
}

static void upper_solve(const zcal_real *L, const zcal_real *d, zcal_real *x)
{
    unsigned i, k;
    for (i = 6; i-- > 0;) {
        zcal_real v = x[i];
        for (k = i + 1; k < 6; ++k) {
            v -= L[k * 6 + i] * x[k];
        }
        x[i] = v / L[i * 6 + i];
    }
    for (i = 0; i < 6; ++i) {
        x[i] *= d[i];
    }
}

/* End of a view: eliminate its pose. With V* = D^-1 L L^T D^-1 (Jacobi-
 * scaled Cholesky), G = L^-1 D W^T and h = L^-1 D g_b give
 *   W V*^-1 W^T = G^T G,   W V*^-1 g_b = G^T h,   g_b^T V*^-1 g_b = h^T h,
 * and then F = D L^-T G, e = D L^-T h, all in place in the view record. */
static zcal_status eliminate_view(zcal_ws_global *g, zcal_real *F, zcal_real *E, zcal_real lambda,
                                  zcal_real *sum_s)
{
    unsigned a, b, k;
    for (k = 0; k < 6; ++k) {
        g->V[k * 6 + k] += lambda * g->V[k * 6 + k];
    }
    if (zcal_spd_factor_scaled(g->V, 6, 6, g->d6) != ZCAL_OK) {
        return ZCAL_ERR_DEGENERATE_VIEW; /* this view's pose is not determined */
    }
    for (a = 0; a < NS; ++a) {
        lower_solve(g->V, g->d6, &F[a * 6]);
    }
    lower_solve(g->V, g->d6, E);
    for (a = 0; a < NS; ++a) {
        zcal_real gh = ZR(0);
        for (b = 0; b <= a; ++b) {
            zcal_real gg = ZR(0);
            for (k = 0; k < 6; ++k) {
                gg += F[a * 6 + k] * F[b * 6 + k];
            }
            g->M[a * NS + b] -= gg;
        }
        for (k = 0; k < 6; ++k) {
            gh += F[a * 6 + k] * E[k];
        }
        g->rhs[a] -= gh;
    }
    for (k = 0; k < 6; ++k) {
        *sum_s += E[k] * E[k];
    }
    for (a = 0; a < NS; ++a) {
        upper_solve(g->V, g->d6, &F[a * 6]);
    }
    upper_solve(g->V, g->d6, E);
    return ZCAL_OK;
}

/* Jacobian pass at the current state with damping lambda (see the top). */
static zcal_status jacobian_pass(const zcal_calib *s, const param_map *pm, const zcal_camera *cam,
                                 zcal_real lambda, pass_out *o)
{
    zcal_ws_global *g = zcal_global(s);
    zcal_real gnum = ZR(0);
    unsigned a;
    uint32_t i, j;

    for (a = 0; a < NS * NS; ++a) {
        g->M[a] = ZR(0);
    }
    for (a = 0; a < NS; ++a) {
        g->Udiag[a] = g->ga[a] = g->rhs[a] = ZR(0);
    }
    o->cost = o->sum_s = o->diff2 = ZR(0);
    o->npts = o->nviews = o->ndiff = 0;

    for (i = 0; i < s->priv.n_views; ++i) {
        view_hdr *h = zcal_view_hdr(s, i);
        zcal_real *r = zcal_view_reals(s, i);
        zcal_real *F = r + VIEW_R_F, *E = r + VIEW_R_E;
        const zcal_point2 *img = zcal_view_image(s, i);
        const unsigned char *mask = zcal_view_mask(s, i);
        zcal_board_src bs;
        zcal_view_geom geom;
        zcal_pose pose;
        zcal_real sse = ZR(0), pu = ZR(0), pv = ZR(0);
        uint32_t used = 0;
        zcal_status st;

        if ((h->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        zcal_view_board_src(s, i, &bs);
        zcal_pose_load(r, &pose);
        st = zcal_view_geom_init(&pose, &geom, 1);
        if (st != ZCAL_OK) {
            return st;
        }
        for (a = 0; a < 36; ++a) {
            g->V[a] = ZR(0);
        }
        for (a = 0; a < 66; ++a) { /* F (as W) and e (as g_b) overwrite H: mark it gone */
            F[a] = ZR(0);
        }
        h->flags &= ~VIEW_H_VALID;
        for (j = 0; j < h->n; ++j) {
            zcal_real uv[2], eu, ev;
            zcal_board_jac jac;
            zcal_point2 bp;
            if (zcal_is_outlier(mask, j)) {
                continue;
            }
            zcal_board_get(&bs, j, &bp);
            st = zcal_project_board_jac(cam, &geom, bp.x, bp.y, uv, &jac);
            if (st != ZCAL_OK) {
                return st;
            }
            eu = img[j].x - uv[0];
            ev = img[j].y - uv[1];
            accumulate_point(g->M, g->Udiag, g->ga, g->V, F, E, cam, &jac, eu, ev);
            sse += eu * eu + ev * ev;
            if (used > 0u) {
                o->diff2 += zsq(eu - pu) + zsq(ev - pv);
                o->ndiff += 1u;
            }
            pu = eu;
            pv = ev;
            ++used;
        }
        r[VIEW_R_SSE] = sse;
        h->used = used;
        o->cost += sse;
        o->npts += used;
        o->nviews += 1u;
        for (a = 0; a < 6; ++a) {
            const zcal_real vd = g->V[a * 6 + a];
            if (vd > ZR(0)) {
                gnum = zmax(gnum, E[a] * E[a] / vd);
            }
        }
        st = eliminate_view(g, F, E, lambda, &o->sum_s);
        if (st != ZCAL_OK) {
            return st;
        }
    }
    for (a = 0; a < pm->p; ++a) {
        const unsigned c = pm->idx[a];
        zcal_real gf = g->ga[c], df = g->Udiag[c];
        if (pm->fix_aspect && c == ZCAL_P_FY) {
            gf += pm->aspect * g->ga[ZCAL_P_FX];
            df += pm->aspect * pm->aspect * g->Udiag[ZCAL_P_FX];
        }
        if (df > ZR(0)) {
            gnum = zmax(gnum, gf * gf / df);
        }
    }
    for (a = 0; a < NS; ++a) {
        g->rhs[a] += g->ga[a];
    }
    o->gcos2 = (o->cost > ZR(0)) ? gnum / o->cost : ZR(0);
    if (!zfinite(o->cost)) {
        return ZCAL_ERR_NONFINITE;
    }
    return ZCAL_OK;
}

/* Entry (i, j) of the symmetric 10 x 10 whose lower triangle is stored. */
static zcal_real sym10(const zcal_real *M, unsigned i, unsigned j)
{
    return (i >= j) ? M[i * NS + j] : M[j * NS + i];
}

/* The small system on the free intrinsics: S = T^T M T, rhs_f = T^T rhs,
 * T selecting the free slots (and, with a fixed aspect ratio a, the free fy
 * carrying fx = a fy: column e_fy + a e_fx). udiag gets diag(T^T U T);
 * U_fx,fy is structurally zero, so that diagonal is U_fyfy + a^2 U_fxfx. */
static void reduce_free(zcal_ws_global *g, const param_map *pm, zcal_real *rhs_f, zcal_real *udiag)
{
    const unsigned p = pm->p;
    unsigned a, b;
    for (a = 0; a < p; ++a) {
        const unsigned ca = pm->idx[a];
        const int ma = pm->fix_aspect && ca == ZCAL_P_FY;
        for (b = 0; b <= a; ++b) {
            const unsigned cb = pm->idx[b];
            const int mb = pm->fix_aspect && cb == ZCAL_P_FY;
            zcal_real v = sym10(g->M, ca, cb);
            if (ma) {
                v += pm->aspect * sym10(g->M, ZCAL_P_FX, cb);
            }
            if (mb) {
                v += pm->aspect * sym10(g->M, ca, ZCAL_P_FX);
            }
            if (ma && mb) {
                v += pm->aspect * pm->aspect * sym10(g->M, ZCAL_P_FX, ZCAL_P_FX);
            }
            g->S[a * NS + b] = v;
        }
        rhs_f[a] = g->rhs[ca] + (ma ? pm->aspect * g->rhs[ZCAL_P_FX] : ZR(0));
        udiag[a] = g->Udiag[ca] + (ma ? pm->aspect * pm->aspect * g->Udiag[ZCAL_P_FX] : ZR(0));
    }
}

/* Damped Schur system: da (free) = (S + l diag(U_f))^-1 rhs_f, and its image
 * in the 10 slots. */
static zcal_status solve_step(const zcal_calib *s, const param_map *pm, zcal_real lambda,
                              zcal_real da[ZCAL_P_MAX], zcal_real da10[NS], zcal_real *pred,
                              zcal_real *zstep)
{
    zcal_ws_global *g = zcal_global(s);
    zcal_real d[ZCAL_P_MAX], udiag[ZCAL_P_MAX], rhs_f[ZCAL_P_MAX], dmax = ZR(0);
    unsigned a;
    zcal_status st;
    reduce_free(g, pm, rhs_f, udiag);
    for (a = 0; a < pm->p; ++a) {
        dmax = zmax(dmax, udiag[a]);
    }
    for (a = 0; a < pm->p; ++a) {
        /* floor: a parameter without effect must not make the damped system singular */
        udiag[a] = zmax(udiag[a], ZCAL_REAL_EPS * dmax);
        g->S[a * NS + a] += lambda * udiag[a];
        da[a] = rhs_f[a];
    }
    st = zcal_spd_solve_scaled(g->S, pm->p, NS, da, d);
    if (st != ZCAL_OK) {
        return st;
    }
    /* predicted reduction delta^T g + l delta^T D delta, the pose part through
     * sum_s; and the largest |delta_j| sqrt(S_jj) (d_j = S_jj^-1/2), the step in
     * units of what the data say about parameter j */
    *pred = ZR(0);
    *zstep = ZR(0);
    for (a = 0; a < NS; ++a) {
        da10[a] = ZR(0);
    }
    for (a = 0; a < pm->p; ++a) {
        *pred += da[a] * (rhs_f[a] + lambda * udiag[a] * da[a]);
        *zstep = zmax(*zstep, zfabs(da[a]) / d[a]);
        da10[pm->idx[a]] = da[a];
    }
    if (pm->fix_aspect) {
        da10[ZCAL_P_FX] = pm->aspect * da10[ZCAL_P_FY];
    }
    return ZCAL_OK;
}

/* Pose step of a view: db = e - F^T da10 (the same operations wherever used). */
static void view_step(const zcal_real *r, const zcal_real *da10, zcal_real db[6])
{
    const zcal_real *F = r + VIEW_R_F, *E = r + VIEW_R_E;
    unsigned k, a;
    for (k = 0; k < 6; ++k) {
        zcal_real v = E[k];
        for (a = 0; a < NS; ++a) {
            v -= F[a * 6 + k] * da10[a];
        }
        db[k] = v;
    }
}

static void apply_intrinsics(const param_map *pm, const zcal_camera *cam, const zcal_real *da,
                             zcal_camera *out)
{
    zcal_real x[ZCAL_NUM_INTRINSICS];
    unsigned a;
    zcal_camera_to_vec(cam, x);
    for (a = 0; a < pm->p; ++a) {
        x[pm->idx[a]] += da[a];
    }
    if (pm->fix_aspect) {
        x[ZCAL_P_FX] = pm->aspect * x[ZCAL_P_FY];
    }
    zcal_camera_from_vec(x, out);
}

/* Cost at the trial state (intrinsics ct, poses + db); *xrel gets the
 * largest relative pose step. Any point behind the camera rejects the trial. */
static zcal_status trial_pass(const zcal_calib *s, const zcal_camera *ct, const zcal_real *da10,
                              zcal_real *cost, zcal_real *xrel)
{
    zcal_real total = ZR(0), rel = ZR(0);
    uint32_t i;
    unsigned k;
    for (i = 0; i < s->priv.n_views; ++i) {
        const zcal_real *r = zcal_view_reals(s, i);
        zcal_pose pose;
        zcal_real db[6], tn, sse;
        uint32_t used;
        zcal_status st;
        if ((zcal_view_hdr(s, i)->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        view_step(r, da10, db);
        zcal_pose_load(r, &pose);
        tn = zsqrt(zcal_dot3(pose.tvec, pose.tvec));
        for (k = 0; k < 3; ++k) {
            rel = zmax(rel, zfabs(db[k]));
            rel = zmax(rel, zfabs(db[3 + k]) / tn);
            pose.rvec[k] += db[k];
            pose.tvec[k] += db[3 + k];
        }
        st = zcal_view_sse(s, i, ct, &pose, &sse, &used);
        if (st != ZCAL_OK) {
            return st;
        }
        total += sse;
    }
    if (!zfinite(total)) {
        return ZCAL_ERR_NONFINITE;
    }
    *cost = total;
    *xrel = rel;
    return ZCAL_OK;
}

static void accept_poses(const zcal_calib *s, const zcal_real *da10)
{
    uint32_t i;
    unsigned k;
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_real *r = zcal_view_reals(s, i);
        zcal_real db[6];
        if ((zcal_view_hdr(s, i)->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        view_step(r, da10, db);
        for (k = 0; k < 6; ++k) {
            r[VIEW_R_POSE + k] += db[k];
        }
    }
}

zcal_status zcal_point_residual(const zcal_calib *s, uint32_t i, uint32_t j, const zcal_camera *cam,
                                const zcal_view_geom *geom, zcal_real e[2])
{
    const zcal_point2 *img = zcal_view_image(s, i);
    zcal_board_src bs;
    zcal_point2 bp;
    zcal_real uv[2];
    zcal_status st;
    zcal_view_board_src(s, i, &bs);
    zcal_board_get(&bs, j, &bp);
    st = zcal_project_board(cam, geom, bp.x, bp.y, uv);
    if (st != ZCAL_OK) {
        return st;
    }
    e[0] = img[j].x - uv[0];
    e[1] = img[j].y - uv[1];
    return ZCAL_OK;
}

zcal_status zcal_view_sse(const zcal_calib *s, uint32_t i, const zcal_camera *cam,
                          const zcal_pose *pose, zcal_real *sse, uint32_t *used)
{
    const view_hdr *h = zcal_view_hdr(s, i);
    const unsigned char *mask = zcal_view_mask(s, i);
    zcal_view_geom geom;
    zcal_real total = ZR(0);
    uint32_t j, n = 0;
    zcal_status st = zcal_view_geom_init(pose, &geom, 0);
    if (st != ZCAL_OK) {
        return st;
    }
    for (j = 0; j < h->n; ++j) {
        zcal_real e[2];
        if (zcal_is_outlier(mask, j)) {
            continue;
        }
        st = zcal_point_residual(s, i, j, cam, &geom, e);
        if (st != ZCAL_OK) {
            return st;
        }
        total += e[0] * e[0] + e[1] * e[1];
        ++n;
    }
    *sse = total;
    *used = n;
    return ZCAL_OK;
}

zcal_status zcal_residual_pass(const zcal_calib *s, const zcal_camera *cam, zcal_real *cost,
                               uint32_t *npts)
{
    zcal_real total = ZR(0);
    uint32_t i, n = 0;
    for (i = 0; i < s->priv.n_views; ++i) {
        view_hdr *h = zcal_view_hdr(s, i);
        zcal_real *r = zcal_view_reals(s, i);
        zcal_pose pose;
        zcal_real sse;
        uint32_t used;
        zcal_status st;
        if ((h->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        zcal_pose_load(r, &pose);
        st = zcal_view_sse(s, i, cam, &pose, &sse, &used);
        if (st != ZCAL_OK) {
            return st;
        }
        r[VIEW_R_SSE] = sse;
        h->used = used;
        total += sse;
        n += used;
    }
    if (!zfinite(total)) {
        return ZCAL_ERR_NONFINITE;
    }
    *cost = total;
    *npts = n;
    return ZCAL_OK;
}

/* Largest relative intrinsics step: pixels relative to fy, coefficients absolute. */
static zcal_real intrinsics_xrel(const param_map *pm, const zcal_camera *cam, const zcal_real *da)
{
    zcal_real rel = ZR(0);
    unsigned a;
    for (a = 0; a < pm->p; ++a) {
        const zcal_real typ = (pm->idx[a] < ZCAL_P_K1) ? zfabs(cam->fy) : ZR(1);
        rel = zmax(rel, zfabs(da[a]) / typ);
    }
    return rel;
}

/* Covariance from the undamped pass: S^-1 column by column; std and the
 * largest variance inflation factor S_jj (S^-1)_jj of the pinhole part. */
static zcal_status covariance(const zcal_calib *s, const param_map *pm, zcal_real sigma2,
                              lm_report *rep)
{
    zcal_ws_global *g = zcal_global(s);
    zcal_real d[ZCAL_P_MAX], sdiag[ZCAL_P_MAX], x[ZCAL_NUM_INTRINSICS], col[ZCAL_P_MAX];
    zcal_real rhs_f[ZCAL_P_MAX], udiag[ZCAL_P_MAX], vif = ZR(0);
    unsigned a, b;
    zcal_status st;
    reduce_free(g, pm, rhs_f, udiag);
    for (a = 0; a < pm->p; ++a) {
        sdiag[a] = g->S[a * NS + a];
    }
    st = zcal_spd_factor_scaled(g->S, pm->p, NS, d);
    if (st != ZCAL_OK) {
        return st;
    }
    for (a = 0; a < ZCAL_NUM_INTRINSICS; ++a) {
        x[a] = ZR(0);
    }
    for (a = 0; a < pm->p; ++a) {
        zcal_real var;
        for (b = 0; b < pm->p; ++b) {
            col[b] = (a == b) ? ZR(1) : ZR(0);
        }
        zcal_spd_solve_factored(g->S, pm->p, NS, d, col);
        var = col[a];
        if (!(var >= ZR(0)) || !zfinite(var)) {
            return ZCAL_ERR_SINGULAR;
        }
        x[pm->idx[a]] = zsqrt(sigma2 * var);
        if (pm->idx[a] < ZCAL_P_K1) {
            vif = zmax(vif, sdiag[a] * var);
        }
    }
    if (pm->fix_aspect) {
        x[ZCAL_P_FX] = pm->aspect * x[ZCAL_P_FY];
    }
    zcal_camera_from_vec(x, &rep->std);
    rep->vif = vif;
    /* a variance inflation beyond what the working precision resolves: the
     * views do not determine the intrinsics */
    return vif < ZR(1) / ZCAL_TOL_SINGULAR_SCHUR ? ZCAL_OK : ZCAL_ERR_SINGULAR;
}

zcal_status zcal_lm_run(zcal_calib *s, const zcal_options *opt, const param_map *pm,
                        zcal_camera *cam, lm_report *rep)
{
    const zcal_real scale = zmax((zcal_real)s->priv.width, (zcal_real)s->priv.height);
    zcal_real lambda = ZR(1e-3), nu = ZR(2), small;
    zcal_camera cur = *cam;
    zcal_stop_reason stop = ZCAL_STOP_NONE;
    pass_out po;
    uint32_t it = 0, rejects = 0, ptotal;
    int fresh = 0;
    zcal_status st;

    rep->vif = ZR(0);

    while (stop == ZCAL_STOP_NONE) {
        zcal_real da[ZCAL_P_MAX], da10[ZCAL_NUM_INTRINSICS], cost_t = ZR(0), xrel = ZR(0), pred = ZR(0);
        zcal_real zstep = ZR(0);
        zcal_camera ct;
        int ok;
        if (it >= opt->max_iterations) {
            stop = ZCAL_STOP_MAX_ITER;
            break;
        }
        /* Near convergence lambda is negligible; the pose blocks are then left
         * undamped, so that this pass is also the final one if the loop stops
         * before moving (its Schur complement is the exact one). */
        fresh = lambda < LAMBDA_UNDAMPED;
        st = jacobian_pass(s, pm, &cur, fresh ? ZR(0) : lambda, &po);
        if (st != ZCAL_OK) {
            return st;
        }
        ++it;
        small = (zcal_real)po.npts * zsq(ZR(0.25) * ZCAL_REAL_EPS * scale);
        if (po.cost <= small) {
            stop = ZCAL_STOP_SMALL_COST;
            break;
        }
        if (po.gcos2 <= opt->gtol * opt->gtol) {
            stop = ZCAL_STOP_GTOL;
            break;
        }
        ok = solve_step(s, pm, lambda, da, da10, &pred, &zstep) == ZCAL_OK;
        if (ok && pred + po.sum_s <= opt->ftol * po.cost) {
            /* the model promises less than ftol: nothing left to gain (a trial
             * here would only meet the rounding floor and be rejected) */
            stop = ZCAL_STOP_FTOL;
            break;
        }
        if (ok) {
            apply_intrinsics(pm, &cur, da, &ct);
            ok = trial_pass(s, &ct, da10, &cost_t, &xrel) == ZCAL_OK && cost_t < po.cost;
        }
        if (ok) {
            zcal_real rho, t;
            pred += po.sum_s;
            xrel = zmax(xrel, intrinsics_xrel(pm, &cur, da));
            accept_poses(s, da10);
            cur = ct;
            fresh = 0; /* moved: the last pass no longer describes the state */
            rho = (pred > ZR(0)) ? (po.cost - cost_t) / pred : ZR(1);
            t = ZR(2) * rho - ZR(1);
            /* Nielsen's rule; on a run of good steps lambda may fall by 10 at
             * once, but right after a rejection only by 3: falling by 10 there
             * just repeats the rejection (a saw-tooth of two wasted passes
             * per step, seen on strongly distorted lenses). */
            lambda *= zmax(rejects > 0u ? ZR(1) / ZR(3) : ZR(0.1), ZR(1) - t * t * t);
            lambda = zmax(lambda, ZR(1e-12));
            nu = ZR(2);
            rejects = 0;
            if (cost_t <= small) {
                stop = ZCAL_STOP_SMALL_COST;
            } else if ((po.cost - cost_t) <= opt->ftol * po.cost && pred <= opt->ftol * po.cost) {
                stop = ZCAL_STOP_FTOL;
            } else if (xrel <= opt->xtol ||
                       (2u * po.npts > pm->p + 6u * po.nviews &&
                        zsq(zstep) <= zsq(ZR(ZCAL_LM_SIGMA_STEP)) * cost_t /
                                          (zcal_real)(2u * po.npts - pm->p - 6u * po.nviews))) {
                /* the step is below xtol, or below ZCAL_LM_SIGMA_STEP standard
                 * deviations of every intrinsic (sigma^2 S_jj^-1, a lower bound
                 * of the marginal variance): more iterations change nothing the
                 * data can resolve */
                stop = ZCAL_STOP_XTOL;
            } else {
                /* keep iterating */
            }
        } else {
            lambda *= nu;
            nu *= ZR(2);
            if (++rejects > (uint32_t)ZCAL_LM_MAX_REJECTS || !(lambda < ZR(1e16))) {
                stop = ZCAL_STOP_NO_PROGRESS;
            }
        }
    }
    /* Final undamped pass: cost, per-view sums, and the exact Schur complement
     * (unless the last pass of the loop already was exactly that). */
    if (!fresh) {
        st = jacobian_pass(s, pm, &cur, ZR(0), &po);
        if (st != ZCAL_OK) {
            return st;
        }
    }
    ptotal = pm->p + 6u * po.nviews;
    rep->iterations = it;
    rep->stop = stop;
    rep->cost = po.cost;
    rep->npts = po.npts;
    /* Residual structure: for white noise E|e_j - e_j'|^2 = 2 E|e|^2, so this
     * is near 1; a systematic misfit (a local minimum) is smooth across
     * neighbouring corners and makes it large. */
    rep->structure = (po.ndiff > 0u && po.diff2 > ZR(0))
                         ? (po.cost / (zcal_real)po.npts) / (po.diff2 / (ZR(2) * (zcal_real)po.ndiff))
                         : ZR(1);
    if (2u * po.npts <= ptotal) {
        return ZCAL_ERR_TOO_FEW_VIEWS;
    }
    rep->sigma = zsqrt(po.cost / (zcal_real)(2u * po.npts - ptotal));
    st = covariance(s, pm, zsq(rep->sigma), rep);
    if (st != ZCAL_OK) {
        return st;
    }
    *cam = cur;
    return stop == ZCAL_STOP_MAX_ITER ? ZCAL_ERR_NO_CONVERGENCE : ZCAL_OK;
}
