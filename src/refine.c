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
 * lambda follows Nielsen's rule. At the end, one undamped pass gives the
 * exact Schur complement S, and S^-1 is the intrinsics block of (J^T J)^-1:
 * cov(a) = sigma^2 S^-1 with sigma^2 = sum |e|^2 / (2N - p_total).
 */
#include "session.h"

#include "linalg.h"

void zcal_cam_to_vec(const zcal_camera *c, zcal_real x[ZCAL_NUM_INTRINSICS])
{
    unsigned k;
    x[ZCAL_P_FX] = c->fx;
    x[ZCAL_P_FY] = c->fy;
    x[ZCAL_P_CX] = c->cx;
    x[ZCAL_P_CY] = c->cy;
    x[ZCAL_P_SKEW] = c->skew;
    for (k = 0; k < 5; ++k) {
        x[ZCAL_P_K1 + k] = c->dist[k];
    }
}

void zcal_vec_to_cam(const zcal_real x[ZCAL_NUM_INTRINSICS], zcal_camera *c)
{
    unsigned k;
    c->fx = x[ZCAL_P_FX];
    c->fy = x[ZCAL_P_FY];
    c->cx = x[ZCAL_P_CX];
    c->cy = x[ZCAL_P_CY];
    c->skew = x[ZCAL_P_SKEW];
    for (k = 0; k < 5; ++k) {
        c->dist[k] = x[ZCAL_P_K1 + k];
    }
}

void zcal_param_map_make(const zcal_options *opt, const zcal_camera *cam, param_map *pm)
{
    unsigned nd = (unsigned)opt->dist, k;
    pm->p = 0;
    pm->fix_aspect = (opt->flags & ZCAL_FLAG_FIX_ASPECT) != 0u;
    pm->aspect = cam->fx / cam->fy;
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
    zcal_real sum_s;  /* sum e_i^T g_i */
    uint32_t npts;
    uint32_t nviews;
} pass_out;

/* Jacobian pass at the current state with damping lambda (see the top). */
static zcal_status jacobian_pass(const zcal_calib *s, const param_map *pm, const zcal_camera *cam,
                                 zcal_real lambda, pass_out *o)
{
    zcal_ws_global *g = zcal_global(s);
    const unsigned p = pm->p;
    zcal_real gnum = ZR(0);
    unsigned a, b, k;
    uint32_t i, j;

    for (a = 0; a < ZCAL_P_MAX * ZCAL_P_MAX; ++a) {
        g->M[a] = ZR(0);
    }
    for (a = 0; a < ZCAL_P_MAX; ++a) {
        g->Udiag[a] = g->ga[a] = g->rhs[a] = g->tg[a] = ZR(0);
    }
    o->cost = o->sum_s = ZR(0);
    o->npts = o->nviews = 0;

    for (i = 0; i < s->priv.n_views; ++i) {
        view_hdr *h = zcal_view_hdr(s, i);
        zcal_real *r = zcal_view_reals(s, i);
        const zcal_point2 *img = zcal_view_image(s, i);
        const unsigned char *mask = zcal_view_mask(s, i);
        zcal_board_src bs;
        zcal_view_geom geom;
        zcal_pose pose;
        zcal_real sse = ZR(0), d6[6], x6[6];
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
        for (a = 0; a < ZCAL_P_MAX * 6u; ++a) {
            g->W[a] = ZR(0);
        }
        for (a = 0; a < 6; ++a) {
            g->gb[a] = ZR(0);
        }
        for (j = 0; j < h->n; ++j) {
            zcal_real uv[2], Ji[2][ZCAL_NUM_INTRINSICS], Jp[2][6], Ja[2][ZCAL_P_MAX], e0, e1;
            zcal_point2 bp;
            if (zcal_is_outlier(mask, j)) {
                continue;
            }
            zcal_board_get(&bs, j, &bp);
            st = zcal_project_board(cam, &geom, bp.x, bp.y, uv, Ji, Jp);
            if (st != ZCAL_OK) {
                return st;
            }
            e0 = img[j].x - uv[0];
            e1 = img[j].y - uv[1];
            for (a = 0; a < p; ++a) {
                const unsigned c = pm->idx[a];
                Ja[0][a] = Ji[0][c];
                Ja[1][a] = Ji[1][c];
                if (pm->fix_aspect && c == ZCAL_P_FY) {
                    Ja[0][a] += pm->aspect * Ji[0][ZCAL_P_FX];
                    Ja[1][a] += pm->aspect * Ji[1][ZCAL_P_FX];
                }
            }
            for (a = 0; a < p; ++a) {
                g->ga[a] += Ja[0][a] * e0 + Ja[1][a] * e1;
                g->Udiag[a] += Ja[0][a] * Ja[0][a] + Ja[1][a] * Ja[1][a];
                for (b = 0; b <= a; ++b) {
                    g->M[a * ZCAL_P_MAX + b] += Ja[0][a] * Ja[0][b] + Ja[1][a] * Ja[1][b];
                }
                for (b = 0; b < 6; ++b) {
                    g->W[a * 6 + b] += Ja[0][a] * Jp[0][b] + Ja[1][a] * Jp[1][b];
                }
            }
            for (a = 0; a < 6; ++a) {
                g->gb[a] += Jp[0][a] * e0 + Jp[1][a] * e1;
                for (b = 0; b <= a; ++b) {
                    g->V[a * 6 + b] += Jp[0][a] * Jp[0][b] + Jp[1][a] * Jp[1][b];
                }
            }
            sse += e0 * e0 + e1 * e1;
            ++used;
        }
        r[VIEW_R_SSE] = sse;
        h->used = used;
        h->flags &= ~VIEW_H_VALID; /* F and e overwrite H below */
        o->cost += sse;
        o->npts += used;
        o->nviews += 1u;
        for (a = 0; a < 6; ++a) {
            const zcal_real vd = g->V[a * 6 + a];
            if (vd > ZR(0)) {
                gnum = zmax(gnum, g->gb[a] * g->gb[a] / vd);
            }
            g->V[a * 6 + a] = vd + lambda * vd;
        }
        if (zcal_spd_factor_scaled(g->V, 6, 6, d6) != ZCAL_OK) {
            return ZCAL_ERR_DEGENERATE_VIEW; /* this view's pose is not determined */
        }
        {
            zcal_real *F = r + VIEW_R_F, *E = r + VIEW_R_E;
            for (a = 0; a < p; ++a) { /* F = V*^-1 W^T, one column per intrinsic */
                for (k = 0; k < 6; ++k) {
                    x6[k] = g->W[a * 6 + k];
                }
                zcal_spd_solve_factored(g->V, 6, 6, d6, x6);
                for (k = 0; k < 6; ++k) {
                    F[k * ZCAL_P_MAX + a] = x6[k];
                }
            }
            for (k = 0; k < 6; ++k) {
                x6[k] = g->gb[k];
            }
            zcal_spd_solve_factored(g->V, 6, 6, d6, x6);
            for (k = 0; k < 6; ++k) {
                E[k] = x6[k];
                o->sum_s += x6[k] * g->gb[k];
            }
            for (a = 0; a < p; ++a) {
                zcal_real we = ZR(0), ft = ZR(0);
                for (b = 0; b <= a; ++b) {
                    zcal_real wf = ZR(0);
                    for (k = 0; k < 6; ++k) {
                        wf += g->W[a * 6 + k] * F[k * ZCAL_P_MAX + b];
                    }
                    g->M[a * ZCAL_P_MAX + b] -= wf;
                }
                for (k = 0; k < 6; ++k) {
                    we += g->W[a * 6 + k] * E[k];
                    ft += F[k * ZCAL_P_MAX + a] * g->gb[k];
                }
                g->rhs[a] -= we;
                g->tg[a] += ft;
            }
        }
    }
    for (a = 0; a < p; ++a) {
        g->rhs[a] += g->ga[a];
        if (g->Udiag[a] > ZR(0)) {
            gnum = zmax(gnum, g->ga[a] * g->ga[a] / g->Udiag[a]);
        }
    }
    o->gcos2 = (o->cost > ZR(0)) ? gnum / o->cost : ZR(0);
    if (!zfinite(o->cost)) {
        return ZCAL_ERR_NONFINITE;
    }
    return ZCAL_OK;
}

/* Damped Schur system solved in place: da = (M + l diag(U))^-1 rhs. */
static zcal_status solve_step(const zcal_calib *s, const param_map *pm, zcal_real lambda,
                              zcal_real da[ZCAL_P_MAX])
{
    zcal_ws_global *g = zcal_global(s);
    zcal_real d[ZCAL_P_MAX], dmax = ZR(0);
    unsigned a;
    for (a = 0; a < pm->p; ++a) {
        dmax = zmax(dmax, g->Udiag[a]);
    }
    for (a = 0; a < pm->p; ++a) {
        /* floor: a parameter without effect must not make the damped system singular */
        g->M[a * ZCAL_P_MAX + a] += lambda * zmax(g->Udiag[a], ZCAL_REAL_EPS * dmax);
        da[a] = g->rhs[a];
    }
    return zcal_spd_solve_scaled(g->M, pm->p, ZCAL_P_MAX, da, d);
}

/* Pose step of a view: db = e - F da (the same operations wherever used). */
static void view_step(const zcal_real *r, const zcal_real *da, unsigned p, zcal_real db[6])
{
    const zcal_real *F = r + VIEW_R_F, *E = r + VIEW_R_E;
    unsigned k, a;
    for (k = 0; k < 6; ++k) {
        zcal_real v = E[k];
        for (a = 0; a < p; ++a) {
            v -= F[k * ZCAL_P_MAX + a] * da[a];
        }
        db[k] = v;
    }
}

static void apply_intrinsics(const param_map *pm, const zcal_camera *cam, const zcal_real *da,
                             zcal_camera *out)
{
    zcal_real x[ZCAL_NUM_INTRINSICS];
    unsigned a;
    zcal_cam_to_vec(cam, x);
    for (a = 0; a < pm->p; ++a) {
        x[pm->idx[a]] += da[a];
    }
    if (pm->fix_aspect) {
        x[ZCAL_P_FX] = pm->aspect * x[ZCAL_P_FY];
    }
    zcal_vec_to_cam(x, out);
}

/* Cost at the trial state (intrinsics ct, poses + db); *xrel gets the
 * largest relative pose step. Any point behind the camera rejects the trial. */
static zcal_status trial_pass(const zcal_calib *s, const param_map *pm, const zcal_camera *ct,
                              const zcal_real *da, zcal_real *cost, zcal_real *xrel)
{
    zcal_real total = ZR(0), rel = ZR(0);
    uint32_t i, j;
    unsigned k;
    for (i = 0; i < s->priv.n_views; ++i) {
        const view_hdr *h = zcal_view_hdr(s, i);
        const zcal_real *r = zcal_view_reals(s, i);
        const zcal_point2 *img = zcal_view_image(s, i);
        const unsigned char *mask = zcal_view_mask(s, i);
        zcal_board_src bs;
        zcal_view_geom geom;
        zcal_pose pose;
        zcal_real db[6], tn;
        zcal_status st;
        if ((h->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        view_step(r, da, pm->p, db);
        zcal_pose_load(r, &pose);
        tn = zsqrt(zcal_dot3(pose.tvec, pose.tvec));
        for (k = 0; k < 3; ++k) {
            rel = zmax(rel, zfabs(db[k]));
            rel = zmax(rel, zfabs(db[3 + k]) / tn);
            pose.rvec[k] += db[k];
            pose.tvec[k] += db[3 + k];
        }
        st = zcal_view_geom_init(&pose, &geom, 0);
        if (st != ZCAL_OK) {
            return st;
        }
        zcal_view_board_src(s, i, &bs);
        for (j = 0; j < h->n; ++j) {
            zcal_real uv[2], e0, e1;
            zcal_point2 bp;
            if (zcal_is_outlier(mask, j)) {
                continue;
            }
            zcal_board_get(&bs, j, &bp);
            st = zcal_project_board(ct, &geom, bp.x, bp.y, uv, 0, 0);
            if (st != ZCAL_OK) {
                return st;
            }
            e0 = img[j].x - uv[0];
            e1 = img[j].y - uv[1];
            total += e0 * e0 + e1 * e1;
        }
    }
    if (!zfinite(total)) {
        return ZCAL_ERR_NONFINITE;
    }
    *cost = total;
    *xrel = rel;
    return ZCAL_OK;
}

static void accept_poses(const zcal_calib *s, const param_map *pm, const zcal_real *da)
{
    uint32_t i;
    unsigned k;
    for (i = 0; i < s->priv.n_views; ++i) {
        zcal_real *r = zcal_view_reals(s, i);
        zcal_real db[6];
        if ((zcal_view_hdr(s, i)->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        view_step(r, da, pm->p, db);
        for (k = 0; k < 6; ++k) {
            r[VIEW_R_POSE + k] += db[k];
        }
    }
}

zcal_status zcal_residual_pass(const zcal_calib *s, const zcal_camera *cam, zcal_real *cost,
                               uint32_t *npts)
{
    zcal_real total = ZR(0);
    uint32_t i, j, n = 0;
    for (i = 0; i < s->priv.n_views; ++i) {
        view_hdr *h = zcal_view_hdr(s, i);
        zcal_real *r = zcal_view_reals(s, i);
        const zcal_point2 *img = zcal_view_image(s, i);
        const unsigned char *mask = zcal_view_mask(s, i);
        zcal_board_src bs;
        zcal_view_geom geom;
        zcal_pose pose;
        zcal_real sse = ZR(0);
        uint32_t used = 0;
        zcal_status st;
        if ((h->flags & ZCAL_VIEW_REJECTED) != 0u) {
            continue;
        }
        zcal_pose_load(r, &pose);
        st = zcal_view_geom_init(&pose, &geom, 0);
        if (st != ZCAL_OK) {
            return st;
        }
        zcal_view_board_src(s, i, &bs);
        for (j = 0; j < h->n; ++j) {
            zcal_real uv[2], e0, e1;
            zcal_point2 bp;
            if (zcal_is_outlier(mask, j)) {
                continue;
            }
            zcal_board_get(&bs, j, &bp);
            st = zcal_project_board(cam, &geom, bp.x, bp.y, uv, 0, 0);
            if (st != ZCAL_OK) {
                return st;
            }
            e0 = img[j].x - uv[0];
            e1 = img[j].y - uv[1];
            sse += e0 * e0 + e1 * e1;
            ++used;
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
    zcal_real vif = ZR(0);
    unsigned a, b;
    zcal_status st;
    for (a = 0; a < pm->p; ++a) {
        sdiag[a] = g->M[a * ZCAL_P_MAX + a];
    }
    st = zcal_spd_factor_scaled(g->M, pm->p, ZCAL_P_MAX, d);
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
        zcal_spd_solve_factored(g->M, pm->p, ZCAL_P_MAX, d, col);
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
    zcal_vec_to_cam(x, &rep->std);
    rep->vif = vif;
    return ZCAL_OK;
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
    zcal_status st;

    rep->vif = ZR(0);

    while (stop == ZCAL_STOP_NONE) {
        zcal_real da[ZCAL_P_MAX], cost_t = ZR(0), xrel = ZR(0);
        zcal_camera ct;
        int ok;
        if (it >= opt->max_iterations) {
            stop = ZCAL_STOP_MAX_ITER;
            break;
        }
        st = jacobian_pass(s, pm, &cur, lambda, &po);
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
        ok = solve_step(s, pm, lambda, da) == ZCAL_OK;
        if (ok) {
            apply_intrinsics(pm, &cur, da, &ct);
            ok = trial_pass(s, pm, &ct, da, &cost_t, &xrel) == ZCAL_OK && cost_t < po.cost;
        }
        if (ok) {
            const zcal_ws_global *g = zcal_global(s);
            zcal_real pred = po.sum_s, rho, t;
            unsigned a;
            for (a = 0; a < pm->p; ++a) {
                pred += da[a] * (g->ga[a] - g->tg[a] + lambda * g->Udiag[a] * da[a]);
            }
            xrel = zmax(xrel, intrinsics_xrel(pm, &cur, da));
            accept_poses(s, pm, da);
            cur = ct;
            rho = (pred > ZR(0)) ? (po.cost - cost_t) / pred : ZR(1);
            t = ZR(2) * rho - ZR(1);
            lambda *= zmax(ZR(1) / ZR(3), ZR(1) - t * t * t);
            lambda = zmax(lambda, ZR(1e-12));
            nu = ZR(2);
            rejects = 0;
            if (cost_t <= small) {
                stop = ZCAL_STOP_SMALL_COST;
            } else if ((po.cost - cost_t) <= opt->ftol * po.cost && pred <= opt->ftol * po.cost) {
                stop = ZCAL_STOP_FTOL;
            } else if (xrel <= opt->xtol) {
                stop = ZCAL_STOP_XTOL;
            }
        } else {
            lambda *= nu;
            nu *= ZR(2);
            if (++rejects > (uint32_t)ZCAL_LM_MAX_REJECTS || !(lambda < ZR(1e16))) {
                stop = ZCAL_STOP_NO_PROGRESS;
            }
        }
    }
    /* Final undamped pass: cost, per-view sums, and the exact Schur complement. */
    st = jacobian_pass(s, pm, &cur, ZR(0), &po);
    if (st != ZCAL_OK) {
        return st;
    }
    ptotal = pm->p + 6u * po.nviews;
    rep->iterations = it;
    rep->stop = stop;
    rep->cost = po.cost;
    rep->npts = po.npts;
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
