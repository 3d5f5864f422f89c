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
 * at the end of each view the Schur engine (schur.c) factors V*_i and keeps
 * F_i, e_i (66 reals) in the view record. Memory and time per iteration are
 * therefore linear in the number of views; S is only p x p. The step for the poses is recomputed
 * from F_i, e_i whenever it is needed (trial, then acceptance) with the same
 * operations in the same order, so it is bit-identical and never stored.
 *
 * The damping is Marquardt's (l times the diagonal), which makes the step
 * invariant to the units of each parameter; all solves are Jacobi-scaled.
 * lambda, step acceptance and the generic stop tests follow the library's
 * one LM policy (lm.c, Nielsen's schedule). At the end, one undamped pass
 * gives the exact Schur complement S, and S^-1 is the intrinsics block of (J^T J)^-1:
 * cov(a) = sigma^2 S^-1 with sigma^2 = sum |e|^2 / (2N - p_total).
 */
#include "refine.h"

#include "linalg.h"
#include "lm.h"
#include "schur.h"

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
#define NP ZCAL_POSE_REALS

#if ZCAL_SCHUR_LOCAL != ZCAL_POSE_REALS
#error "the Schur engine's local block must be a pose"
#endif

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
    const zcal_real xd = j->lens.xd, yd = j->lens.yd;
    zcal_real Du[ZCAL_DIST_TERMS], Dv[ZCAL_DIST_TERMS];
    unsigned i, k, b;
    for (i = 0; i < ZCAL_DIST_TERMS; ++i) {
        Du[i] = cam->fx * j->lens.dxk[i] + cam->skew * j->lens.dyk[i];
        Dv[i] = cam->fy * j->lens.dyk[i];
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
    for (i = 0; i < ZCAL_DIST_TERMS; ++i) {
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
    for (k = 0; k < NP; ++k) {
        const zcal_real pu = j->pu[k], pv = j->pv[k];
        W[SFX * NP + k] += xd * pu;
        W[SFY * NP + k] += yd * pv;
        W[SCX * NP + k] += pu;
        W[SCY * NP + k] += pv;
        W[SSK * NP + k] += yd * pu;
        for (i = 0; i < ZCAL_DIST_TERMS; ++i) {
            W[(SK1 + i) * NP + k] += Du[i] * pu + Dv[i] * pv;
        }
        for (b = 0; b <= k; ++b) {
            V[k * NP + b] += pu * j->pu[b] + pv * j->pv[b];
        }
        gb[k] += pu * eu + pv * ev;
    }
}

/* Clear the global block and the totals before a pass. */
static void pass_reset(zcal_ws_global *g, pass_out *o)
{
    unsigned a;
    for (a = 0; a < NS * NS; ++a) {
        g->M[a] = ZR(0);
    }
    for (a = 0; a < NS; ++a) {
        g->Udiag[a] = g->ga[a] = g->rhs[a] = ZR(0);
    }
    o->cost = o->sum_s = o->diff2 = ZR(0);
    o->npts = o->nviews = o->ndiff = 0;
}

/* Accumulate the points of view i at the current state into the global
 * block and the view's blocks (V in scratch, W^T in F, g_b in E). */
static zcal_status view_points_pass(const zcal_calib *s, uint32_t i, const zcal_camera *cam,
                                    const zcal_view_geom *geom, zcal_real *F, zcal_real *E,
                                    pass_out *o)
{
    zcal_ws_global *g = zcal_global(s);
    view_hdr *h = zcal_view_hdr(s, i);
    zcal_real *r = zcal_view_reals(s, i);
    const zcal_point2 *img = zcal_view_image(s, i);
    const unsigned char *mask = zcal_view_mask(s, i);
    zcal_board_src bs;
    zcal_real sse = ZR(0), pu = ZR(0), pv = ZR(0);
    uint32_t used = 0, j;
    zcal_view_board_src(s, i, &bs);
    for (j = 0; j < h->n; ++j) {
        zcal_real uv[2], eu, ev;
        zcal_board_jac jac;
        zcal_point2 bp;
        zcal_status st;
        if (zcal_is_outlier(mask, j)) {
            continue;
        }
        zcal_board_get(&bs, j, &bp);
        st = zcal_project_board_jac(cam, geom, bp.x, bp.y, uv, &jac);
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
    return ZCAL_OK;
}

/* One view of a pass: its points, then the elimination of its pose;
 * *gnum gets the pose part of the gradient-cosine numerator. The view's
 * pose, prepared for projecting, lives in the global block's S, idle during
 * the pass (session.h): 312 bytes in double off the pass's stack. */
static zcal_status view_pass(const zcal_calib *s, uint32_t i, const zcal_camera *cam,
                             zcal_real lambda, pass_out *o, zcal_real *gnum)
{
    zcal_ws_global *g = zcal_global(s);
    zcal_real *r = zcal_view_reals(s, i);
    zcal_real *F = r + VIEW_R_F, *E = r + VIEW_R_E;
    zcal_view_geom *geom = zcal_pass_geom(s);
    unsigned a;
    zcal_status st = zcal_view_geom_load(s, i, geom);
    if (st != ZCAL_OK) {
        return st;
    }
    for (a = 0; a < ZCAL_POSE_BLOCK; ++a) {
        g->V[a] = ZR(0);
    }
    for (a = 0; a < VIEW_LM_REALS; ++a) { /* F (as W) and e (as g_b) overwrite H: mark it gone */
        F[a] = ZR(0);
    }
    zcal_view_hdr(s, i)->flags &= ~VIEW_H_VALID;
    st = view_points_pass(s, i, cam, geom, F, E, o);
    if (st != ZCAL_OK) {
        return st;
    }
    for (a = 0; a < NP; ++a) {
        const zcal_real vd = g->V[a * NP + a];
        if (vd > ZR(0)) {
            *gnum = zmax(*gnum, E[a] * E[a] / vd);
        }
    }
    return zcal_schur_eliminate(NS, g->M, g->rhs, g->V, g->d6, F, E, lambda, &o->sum_s);
}

/* The intrinsics part of the gradient-cosine numerator: the largest
 * g_j^2 / U_jj over the free intrinsics (fy carrying fx with a fixed aspect). */
static zcal_real intrinsics_gnum(const zcal_ws_global *g, const param_map *pm,
                                 zcal_real pose_gnum)
{
    zcal_real gnum = pose_gnum;
    unsigned a;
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
    return gnum;
}

/* Jacobian pass at the current state with damping lambda (see the top). */
static zcal_status jacobian_pass(const zcal_calib *s, const param_map *pm, const zcal_camera *cam,
                                 zcal_real lambda, pass_out *o)
{
    zcal_ws_global *g = zcal_global(s);
    zcal_real gnum = ZR(0);
    unsigned a;
    uint32_t i;
    pass_reset(g, o);
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_status st;
        if ((zcal_view_hdr(s, i)->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        st = view_pass(s, i, cam, lambda, o, &gnum);
        if (st != ZCAL_OK) {
            return st;
        }
    }
    gnum = intrinsics_gnum(g, pm, gnum);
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
 * in the 10 slots. Not inlined: its buffers are not on the stack of the
 * trial pass. */
static ZCAL_NOINLINE zcal_status solve_step(const zcal_calib *s, const param_map *pm, zcal_real lambda,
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

/* Pose step of a view: db = e - F^T da10. */
static void view_step(const zcal_real *r, const zcal_real *da10, zcal_real db[NP])
{
    zcal_schur_back(NS, r + VIEW_R_F, r + VIEW_R_E, da10, db);
}

/* The intrinsics moved by the free step da (fx following fy with a fixed
 * aspect ratio). */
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
        zcal_real db[NP], tn, sse;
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

/* Every active view's pose moved by its step for da10. */
static void accept_poses(const zcal_calib *s, const zcal_real *da10)
{
    uint32_t i;
    unsigned k;
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_real *r = zcal_view_reals(s, i);
        zcal_real db[NP];
        if ((zcal_view_hdr(s, i)->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        view_step(r, da10, db);
        for (k = 0; k < NP; ++k) {
            r[VIEW_R_POSE + k] += db[k];
        }
    }
}

zcal_status zcal_point_residual(const zcal_calib *s, uint32_t i, uint32_t j, const zcal_camera *cam,
                                const zcal_pose_geom *geom, zcal_real e[2])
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
    zcal_pose_geom geom;
    zcal_real total = ZR(0);
    uint32_t j, n = 0;
    zcal_status st = zcal_pose_geom_init(pose, &geom);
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

/* Unknowns of the problem the pass saw: the free intrinsics and 6 per view. */
static uint32_t unknowns(const param_map *pm, const pass_out *po)
{
    return pm->p + NP * po->nviews;
}

/* Stop test after a pass: the cost at the rounding floor of the pixel scale,
 * or the gradient cosine below gtol. */
static zcal_stop_reason pass_stop(const pass_out *po, const zcal_options *opt, zcal_real scale)
{
    if (zcal_lm_cost_at_floor(po->cost, po->npts, scale)) {
        return ZCAL_STOP_SMALL_COST;
    }
    if (po->gcos2 <= opt->gtol * opt->gtol) {
        return ZCAL_STOP_GTOL;
    }
    return ZCAL_STOP_NONE;
}

/* A trial of the session's LM and what the tests after it need. */
typedef struct lm_trial {
    zcal_real da[ZCAL_P_MAX];            /* step of the free intrinsics */
    zcal_real da10[ZCAL_NUM_INTRINSICS]; /* the same in the 10 slots */
    zcal_real pred;                      /* predicted decrease, intrinsics part, then total */
    zcal_real zstep;                     /* largest |da_j| sqrt(S_jj) */
    zcal_real cost;                      /* cost at the trial state */
    zcal_real xrel;                      /* largest relative step */
    zcal_camera cam;                     /* intrinsics at the trial state */
} lm_trial;

/* Stop test after an accepted step: the cost at the floor, the decrease
 * and the predicted one below ftol, or the step below xtol or below
 * ZCAL_LM_SIGMA_STEP standard deviations of every intrinsic (sigma^2 S_jj^-1,
 * a lower bound of the marginal variance): more iterations change nothing
 * the data can resolve. */
static zcal_stop_reason step_stop(const pass_out *po, const lm_trial *t, const param_map *pm,
                                  const zcal_options *opt, zcal_real scale)
{
    const uint32_t pt = unknowns(pm, po);
    if (zcal_lm_cost_at_floor(t->cost, po->npts, scale)) {
        return ZCAL_STOP_SMALL_COST;
    }
    if (zcal_lm_small_decrease(po->cost, t->cost, opt->ftol) &&
        zcal_lm_small_prediction(t->pred, po->cost, opt->ftol)) {
        return ZCAL_STOP_FTOL;
    }
    if (t->xrel <= opt->xtol ||
        (2u * po->npts > pt && zsq(t->zstep) <= zsq(ZR(ZCAL_LM_SIGMA_STEP)) * t->cost /
                                                    (zcal_real)(2u * po->npts - pt))) {
        return ZCAL_STOP_XTOL;
    }
    return ZCAL_STOP_NONE;
}

/* Solve the damped step and try it: 1 if it lowers the cost (t filled),
 * 0 if it is rejected; *stop = FTOL when the model promises less than ftol
 * (nothing left to gain: a trial there would only meet the rounding floor
 * and be rejected). */
static ZCAL_NOINLINE int try_step(zcal_calib *s, const param_map *pm, const zcal_options *opt,
                                  const zcal_camera *cur, zcal_real lambda, const pass_out *po,
                                  lm_trial *t, zcal_stop_reason *stop)
{
    t->cost = ZR(0);
    t->xrel = ZR(0);
    t->pred = ZR(0);
    t->zstep = ZR(0);
    if (solve_step(s, pm, lambda, t->da, t->da10, &t->pred, &t->zstep) != ZCAL_OK) {
        return 0;
    }
    if (zcal_lm_small_prediction(t->pred + po->sum_s, po->cost, opt->ftol)) {
        *stop = ZCAL_STOP_FTOL;
        return 0;
    }
    apply_intrinsics(pm, cur, t->da, &t->cam);
    if (trial_pass(s, &t->cam, t->da10, &t->cost, &t->xrel) != ZCAL_OK || !(t->cost < po->cost)) {
        return 0;
    }
    t->pred += po->sum_s;
    t->xrel = zmax(t->xrel, intrinsics_xrel(pm, cur, t->da));
    return 1;
}

/* One step from the pass po: the damped system solved and tried; when it
 * lowers the cost, the poses and *cur move to it. The damping and *stop
 * follow. Not inlined: the trial (a camera, the step) is not on the stack
 * of the Jacobian pass. Returns 1 when the state moved. */
static ZCAL_NOINLINE int lm_step(zcal_calib *s, const param_map *pm, const zcal_options *opt,
                                 zcal_real scale, const pass_out *po, zcal_lm_damping *dmp,
                                 zcal_camera *cur, zcal_stop_reason *stop)
{
    lm_trial t;
    if (try_step(s, pm, opt, cur, dmp->lambda, po, &t, stop)) {
        accept_poses(s, t.da10);
        *cur = t.cam;
        zcal_lm_accepted(dmp, zcal_lm_gain(po->cost, t.cost, t.pred));
        *stop = step_stop(po, &t, pm, opt, scale);
        return 1;
    }
    if (*stop == ZCAL_STOP_NONE && zcal_lm_rejected(dmp)) {
        *stop = ZCAL_STOP_NO_PROGRESS;
    }
    return 0; /* rejected: try again with more damping, or FTOL set by try_step */
}

/* The report of a run from its final undamped pass; the covariance (its
 * buffers kept off the stack of the LM loop). */
static ZCAL_NOINLINE zcal_status lm_finish(const zcal_calib *s, const param_map *pm,
                                           const pass_out *po, uint32_t it, zcal_stop_reason stop,
                                           lm_report *rep)
{
    const uint32_t ptotal = unknowns(pm, po);
    rep->iterations = it;
    rep->stop = stop;
    rep->cost = po->cost;
    rep->npts = po->npts;
    /* Residual structure: for white noise E|e_j - e_j'|^2 = 2 E|e|^2, so this
     * is near 1; a systematic misfit (a local minimum) is smooth across
     * neighbouring corners and makes it large. */
    rep->structure = (po->ndiff > 0u && po->diff2 > ZR(0))
                         ? (po->cost / (zcal_real)po->npts) /
                               (po->diff2 / (ZR(2) * (zcal_real)po->ndiff))
                         : ZR(1);
    if (2u * po->npts <= ptotal) {
        return ZCAL_ERR_TOO_FEW_VIEWS;
    }
    rep->sigma = zsqrt(po->cost / (zcal_real)(2u * po->npts - ptotal));
    return covariance(s, pm, zsq(rep->sigma), rep);
}

zcal_status zcal_lm_run(zcal_calib *s, const zcal_options *opt, const param_map *pm,
                        zcal_camera *cam, lm_report *rep)
{
    const zcal_real scale = zmax((zcal_real)s->priv.width, (zcal_real)s->priv.height);
    zcal_lm_damping dmp;
    zcal_camera cur = *cam;
    zcal_stop_reason stop = ZCAL_STOP_NONE;
    pass_out po;
    uint32_t it = 0;
    int fresh = 0;
    zcal_status st;

    rep->vif = ZR(0);
    zcal_lm_start(&dmp, &zcal_lm_nielsen);
    while (stop == ZCAL_STOP_NONE) {
        if (it >= opt->max_iterations) {
            stop = ZCAL_STOP_MAX_ITER;
            break;
        }
        /* Near convergence lambda is negligible; the pose blocks are then left
         * undamped, so that this pass is also the final one if the loop stops
         * before moving (its Schur complement is the exact one). */
        fresh = dmp.lambda < LAMBDA_UNDAMPED;
        st = jacobian_pass(s, pm, &cur, fresh ? ZR(0) : dmp.lambda, &po);
        if (st != ZCAL_OK) {
            return st;
        }
        ++it;
        stop = pass_stop(&po, opt, scale);
        if (stop != ZCAL_STOP_NONE) {
            break;
        }
        if (lm_step(s, pm, opt, scale, &po, &dmp, &cur, &stop)) {
            fresh = 0; /* moved: the last pass no longer describes the state */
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
    st = lm_finish(s, pm, &po, it, stop, rep);
    if (st != ZCAL_OK) {
        return st;
    }
    *cam = cur;
    return stop == ZCAL_STOP_MAX_ITER ? ZCAL_ERR_NO_CONVERGENCE : ZCAL_OK;
}
