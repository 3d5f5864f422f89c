/* pose_lm.c - Levenberg-Marquardt over the 6 pose parameters (rvec, tvec),
 * residuals in pixels through the full lens model, and the covariance.
 *
 * The damped normal equations (N + lambda diag N) delta = g, N = J^T J and
 * g = J^T e (e = observed - projected), are solved Jacobi-scaled; damping,
 * step acceptance and the stop tests are the library's one LM policy (lm.h,
 * Nielsen's schedule, as the session's refinement). Each trial is a full
 * Jacobian pass at the trial state: from IPPE's start nearly every trial is
 * accepted, and then that pass is already the next iteration's normal
 * equations, so an iteration costs one pass over the points instead of two
 * (a trial cost pass, then a Jacobian pass), and the normal matrix of the
 * final state, which gives the covariance, comes for free. A trial that
 * fails stops its pass as soon as the partial cost reaches the current one
 * (a sum of squares only grows), so a rejection costs part of a pass.
 *
 * Stop tests (lm.h's), after an accepted trial: the cost at the rounding
 * floor of the pixel coordinates (SMALL_COST); a relative decrease and a
 * predicted one below ZCAL_TOL_STEP, or below the rounding resolution of the
 * cost when that is coarser (FTOL, ftol_at()); a relative step below
 * ZCAL_TOL_STEP (rvec in radians, tvec relative to |tvec|) or below
 * ZCAL_LM_SIGMA_STEP standard deviations of every parameter (sigma / sqrt(N_jj),
 * a lower bound of the marginal one) (XTOL): more iterations change nothing
 * the data can resolve. Before a trial: a predicted decrease below the same
 * FTOL tolerance (the trial could only meet the rounding floor). After
 * ZCAL_LM_MAX_REJECTS rejections in a row: NO_PROGRESS. A second start also
 * stops when it enters the basin of the first solution (in_basin()).
 *
 * Covariance: sigma^2 N^-1 at the solution, sigma the caller's or
 * sqrt(cost / (2n - 6)).
 */
#include "pose.h"

#include "camera.h"
#include "linalg.h"
#include "lm.h"

#define NP 6u

/* Where row r of a packed 6 x 6 lower triangle starts, ZCAL_TRI_LOWER(r, 0): a table,
 * so that loops over the rows do not multiply. */
static const unsigned char tri6_row[NP] = {0u, 1u, 3u, 6u, 10u, 15u};

/* Add one point's Jacobian rows pu, pv and residual (eu, ev): N += pu pu^T
 * + pv pv^T (the packed lower triangle, in its order; written out: the loop
 * form costs twice the instructions on a Cortex-M), g += pu eu + pv ev. */
static void accumulate(zcal_pose_normal *restrict o, const zcal_real *restrict pu,
                       const zcal_real *restrict pv, zcal_real eu, zcal_real ev)
{
    zcal_real *restrict N = o->N;
    const zcal_real u0 = pu[0], u1 = pu[1], u2 = pu[2], u3 = pu[3], u4 = pu[4], u5 = pu[5];
    const zcal_real v0 = pv[0], v1 = pv[1], v2 = pv[2], v3 = pv[3], v4 = pv[4], v5 = pv[5];
    N[0] += u0 * u0 + v0 * v0;
    N[1] += u1 * u0 + v1 * v0;
    N[2] += u1 * u1 + v1 * v1;
    N[3] += u2 * u0 + v2 * v0;
    N[4] += u2 * u1 + v2 * v1;
    N[5] += u2 * u2 + v2 * v2;
    N[6] += u3 * u0 + v3 * v0;
    N[7] += u3 * u1 + v3 * v1;
    N[8] += u3 * u2 + v3 * v2;
    N[9] += u3 * u3 + v3 * v3;
    N[10] += u4 * u0 + v4 * v0;
    N[11] += u4 * u1 + v4 * v1;
    N[12] += u4 * u2 + v4 * v2;
    N[13] += u4 * u3 + v4 * v3;
    N[14] += u4 * u4 + v4 * v4;
    N[15] += u5 * u0 + v5 * v0;
    N[16] += u5 * u1 + v5 * v1;
    N[17] += u5 * u2 + v5 * v2;
    N[18] += u5 * u3 + v5 * v3;
    N[19] += u5 * u4 + v5 * v4;
    N[20] += u5 * u5 + v5 * v5;
    o->g[0] += u0 * eu + v0 * ev;
    o->g[1] += u1 * eu + v1 * ev;
    o->g[2] += u2 * eu + v2 * ev;
    o->g[3] += u3 * eu + v3 * ev;
    o->g[4] += u4 * eu + v4 * ev;
    o->g[5] += u5 * eu + v5 * ev;
}

/* The left Jacobian L of the rotation at rvec: R(rvec + d) = exp([L d]x) R
 * to first order, L = I + beta K + gamma K^2 with K = [rvec]x,
 * beta = (1 - cos th) / th^2, gamma = (th - sin th) / th^3, from their
 * Taylor series below ZCAL_TOL_SMALL_ANGLE (as the Rodrigues coefficients of
 * rotation.c, whose first omitted terms are of the same size). */
static void left_jacobian(const zcal_real r[3], zcal_real L[9])
{
    const zcal_real th2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    const zcal_real K[9] = {ZR(0), -r[2], r[1], r[2], ZR(0), -r[0], -r[1], r[0], ZR(0)};
    zcal_real K2[9], beta, gamma;
    unsigned k;
    if (th2 < ZCAL_TOL_SMALL_ANGLE * ZCAL_TOL_SMALL_ANGLE) {
        beta = ZR(0.5) - th2 / ZR(24) * (ZR(1) - th2 / ZR(30) * (ZR(1) - th2 / ZR(56)));
        gamma = (ZR(1) - th2 / ZR(20) * (ZR(1) - th2 / ZR(42) * (ZR(1) - th2 / ZR(72)))) / ZR(6);
    } else {
        const zcal_real th = zsqrt(th2);
        beta = (ZR(1) - zcos(th)) / th2;
        gamma = (th - zsin(th)) / (th2 * th);
    }
    zcal_mat3_mul(K, K, K2);
    for (k = 0; k < 9; ++k) {
        L[k] = beta * K[k] + gamma * K2[k];
    }
    L[0] += ZR(1);
    L[4] += ZR(1);
    L[8] += ZR(1);
}

/* The sums of a pass, taken in (w, t) (camera.h: a rotation increment w on
 * the left), turned into (rvec, tvec): with L the left Jacobian at rvec,
 * J_rvec = J_w L, so with T = diag(L, I), N = T^T N_w T and g = T^T g_w:
 * the same normal equations as the Rodrigues Jacobian of every point, for
 * one 3 x 3 product per pass instead of per point. N_tw L replaces N_tw row
 * by row (each row of it depends on that row alone). */
static ZCAL_NOINLINE void to_rvec(const zcal_real rvec[3], zcal_pose_normal *o)
{
    const zcal_real *N = o->N;
    const zcal_real Nww[9] = {N[0], N[1], N[3], N[1], N[2], N[4], N[3], N[4], N[5]};
    zcal_real L[9], AL[9], g[3];
    unsigned r, c, j;
    left_jacobian(rvec, L);
    for (r = 0; r < 3; ++r) { /* AL = N_ww L */
        for (c = 0; c < 3; ++c) {
            AL[r * 3 + c] = ZR(0);
            for (j = 0; j < 3; ++j) {
                AL[r * 3 + c] += Nww[r * 3 + j] * L[j * 3 + c];
            }
        }
        g[r] = L[0 * 3 + r] * o->g[0] + L[1 * 3 + r] * o->g[1] + L[2 * 3 + r] * o->g[2];
    }
    for (r = 0; r < 3; ++r) {
        zcal_real bl[3];
        for (c = 0; c < 3; ++c) { /* row r of N_tw L */
            bl[c] = ZR(0);
            for (j = 0; j < 3; ++j) {
                bl[c] += o->N[tri6_row[3u + r] + j] * L[j * 3 + c];
            }
        }
        for (c = 0; c <= r; ++c) { /* L^T N_ww L */
            o->N[tri6_row[r] + c] = L[0 * 3 + r] * AL[0 * 3 + c] + L[1 * 3 + r] * AL[1 * 3 + c] +
                              L[2 * 3 + r] * AL[2 * 3 + c];
        }
        for (c = 0; c < 3; ++c) {
            o->N[tri6_row[3u + r] + c] = bl[c];
        }
        o->g[r] = g[r];
    }
}

/* The sums of a normal pass at the prepared pose g, in (w, t): the points'
 * loop of zcal_pose_normal_pass(), in a frame of its own, so that its locals
 * and the rotation's (zcal_pose_geom_init()) are never on the stack at once. */
static ZCAL_NOINLINE zcal_status normal_sums(const zcal_camera *cam, const zcal_pose_src *s,
                                             const zcal_pose_geom *geom, zcal_real bound,
                                             zcal_pose_normal *o)
{
    zcal_real cost = ZR(0);
    uint32_t i;
    unsigned k;
    for (k = 0; k < ZCAL_POSE_TRI_REALS; ++k) {
        o->N[k] = ZR(0);
    }
    for (k = 0; k < NP; ++k) {
        o->g[k] = ZR(0);
    }
    o->complete = 0;
    for (i = 0; i < s->n; ++i) {
        zcal_real X[3], uv[2], pu[NP], pv[NP], eu, ev;
        zcal_status st;
        zcal_pose_src_model(s, i, X);
        st = zcal_project_point_local_jac(cam, geom, X, uv, pu, pv);
        if (st != ZCAL_OK) {
            return st;
        }
        eu = s->image[i].x - uv[0];
        ev = s->image[i].y - uv[1];
        accumulate(o, pu, pv, eu, ev);
        cost += eu * eu + ev * ev;
        if (bound >= ZR(0) && !(cost < bound)) {
            o->cost = cost; /* cannot be accepted: the rest of the pass is of no use */
            return zfinite(cost) ? ZCAL_OK : ZCAL_ERR_NONFINITE;
        }
    }
    o->cost = cost;
    o->complete = 1;
    return ZCAL_OK;
}

zcal_status zcal_pose_normal_pass(const zcal_camera *cam, const zcal_pose_src *s,
                                  const zcal_pose *pose, zcal_real bound, zcal_pose_normal *o)
{
    zcal_pose_geom geom;
    zcal_status st = zcal_pose_geom_init(pose, &geom);
    if (st == ZCAL_OK) {
        st = normal_sums(cam, s, &geom, bound, o);
    }
    if (st != ZCAL_OK || !o->complete) {
        return st;
    }
    to_rvec(pose->rvec, o);
    return zcal_all_finite(o->g, NP) ? ZCAL_OK : ZCAL_ERR_NONFINITE;
}

/* The cost of n points at the rounding floor of pixel coordinates. */
static zcal_real floor_cost(const zcal_pose_src *s, zcal_real scale)
{
    return (zcal_real)s->n * zsq(ZCAL_POSE_RMS_FLOOR(scale));
}

/* A trial step of the damped system at cur. */
typedef struct pose_trial {
    zcal_real delta[NP];
    zcal_real pred;  /* predicted decrease, delta^T (g + lambda D delta) (lm.h) */
    zcal_real zstep; /* largest |delta_j| sqrt(N_jj) */
} pose_trial;

static zcal_status damped_step(const zcal_pose_normal *cur, zcal_real lambda, pose_trial *t)
{
    zcal_real F[NP * NP], d[NP];
    unsigned k, b;
    for (k = 0; k < NP; ++k) {
        for (b = 0; b <= k; ++b) {
            F[k * NP + b] = cur->N[tri6_row[k] + b];
        }
        F[k * NP + k] += lambda * cur->N[tri6_row[k] + k];
        t->delta[k] = cur->g[k];
    }
    if (zcal_spd_solve_scaled(F, NP, NP, t->delta, d) != ZCAL_OK) {
        return ZCAL_ERR_SINGULAR;
    }
    t->pred = ZR(0);
    t->zstep = ZR(0);
    for (k = 0; k < NP; ++k) {
        const zcal_real dk = t->delta[k], nkk = cur->N[tri6_row[k] + k];
        t->pred += dk * (cur->g[k] + lambda * nkk * dk);
        t->zstep = zmax(t->zstep, zfabs(dk) * zsqrt(nkk));
    }
    return ZCAL_OK;
}

static void apply_step(const zcal_pose *x, const zcal_real delta[NP], zcal_pose *xt)
{
    unsigned k;
    for (k = 0; k < 3; ++k) {
        xt->rvec[k] = x->rvec[k] + delta[k];
        xt->tvec[k] = x->tvec[k] + delta[3 + k];
    }
}

/* Relative tolerance of the FTOL tests at cost: ZCAL_TOL_STEP, or the
 * rounding resolution of the cost when that is coarser. Each residual
 * carries a rounding error de of about eps times the pixel scale (a few
 * half-ulps through the projection), independent from point to point, so
 * the cost sum e^2 moves by 2 sum e de, of standard deviation about
 * sqrt(cost) eps scale; four of those: a decrease (actual or predicted)
 * below it is rounding, not progress. In float, at the rounding floor of a
 * noise-free view or with residuals of a few tenths of a pixel, this is
 * above ZCAL_TOL_STEP, and trials there only meet the floor and are
 * rejected, each costing a whole pass (the cost never rises early enough to
 * stop it). */
static zcal_real ftol_at(zcal_real cost, zcal_real scale)
{
    const zcal_real noise = ZR(4) * zsqrt(cost) * ZCAL_REAL_EPS * scale;
    return cost > ZR(0) ? zmax(ZCAL_TOL_STEP, noise / cost) : ZCAL_TOL_STEP;
}

/* Stop tests after a trial from (x, cur) to cost_new was accepted (not
 * inlined: its arithmetic would make lm_trial() save every FPU register). */
static ZCAL_NOINLINE zcal_stop_reason pose_step_stop(const zcal_pose *x, const zcal_pose_normal *cur,
                                  zcal_real cost_new, const pose_trial *t, uint32_t n,
                                  zcal_real scale)
{
    const zcal_real t2 = x->tvec[0] * x->tvec[0] + x->tvec[1] * x->tvec[1] +
                         x->tvec[2] * x->tvec[2];
    const zcal_real r2 = zsq(t->delta[0]) + zsq(t->delta[1]) + zsq(t->delta[2]);
    const zcal_real d2 = zsq(t->delta[3]) + zsq(t->delta[4]) + zsq(t->delta[5]);
    const zcal_real ftol = ftol_at(cur->cost, scale);
    if (zcal_lm_cost_at_floor(cost_new, n, scale)) {
        return ZCAL_STOP_SMALL_COST;
    }
    if (zcal_lm_small_decrease(cur->cost, cost_new, ftol) &&
        zcal_lm_small_prediction(t->pred, cur->cost, ftol)) {
        return ZCAL_STOP_FTOL;
    }
    if ((zcal_lm_small_step(r2, ZR(1), ZCAL_TOL_STEP) &&
         zcal_lm_small_step(d2, t2, ZCAL_TOL_STEP)) ||
        zcal_lm_small_step(zsq(t->zstep), cost_new / (zcal_real)(2u * n - NP),
                           ZR(ZCAL_LM_SIGMA_STEP))) {
        return ZCAL_STOP_XTOL;
    }
    return ZCAL_STOP_NONE;
}

/* How well the quadratic model of the first minimum must predict the cost
 * and the gradient at a point of the second run for the point to be in its
 * basin: within this fraction of the model's own excess. */
#define BASIN_MODEL ZR(0.2)

/* How far toward the first minimum a step must go for its landing to
 * count as in that basin (step_lands_in_basin()): at least half the way, in
 * N1's metric. Near a distinct minimum the step covers nearly none of it. */
#define BASIN_LAND ZR(0.5)

/* The excess of x over the first minimum b in its quadratic model,
 * q = D^T N1 D (D = x - x1), and N1 D into ND. */
static zcal_real basin_excess(const zcal_pose_basin *b, const zcal_pose *x, zcal_real ND[NP])
{
    zcal_real D[NP], q = ZR(0);
    unsigned k, j;
    for (k = 0; k < 3; ++k) {
        D[k] = x->rvec[k] - b->x->rvec[k];
        D[3 + k] = x->tvec[k] - b->x->tvec[k];
    }
    for (k = 0; k < NP; ++k) { /* N1 packed: row k up to the diagonal, then column k below it */
        unsigned p = tri6_row[k];
        ND[k] = ZR(0);
        for (j = 0; j <= k; ++j) {
            ND[k] += b->N[p + j] * D[j];
        }
        p += k;
        for (j = k + 1u; j < NP; ++j) {
            p += j; /* (j, k) */
            ND[k] += b->N[p] * D[j];
        }
        q += D[k] * ND[k];
    }
    return q;
}

/* 1 when the model of the first minimum b predicts the cost at a point of
 * excess q within BASIN_MODEL of q. */
static int cost_in_model(const zcal_pose_basin *b, zcal_real cost, zcal_real q,
                         zcal_real floor_cost)
{
    return zfabs(cost - b->cost - q) <= BASIN_MODEL * q + floor_cost;
}

/* 1 when x, with the normal equations cur there, lies in the basin of the
 * first minimum b: there the cost is c1 + D^T N1 D to second order
 * (D = x - x1) and the gradient g = J^T e is -N1 D. Both predictions must
 * hold within BASIN_MODEL of the excess (in the Jacobi-scaled metric for the
 * gradient): at a distinct minimum the gradient vanishes while N1 D does not,
 * so the two are never confused; or x is within the rounding floor of x1. */
static int in_basin(const zcal_pose_basin *b, const zcal_pose *x, const zcal_pose_normal *cur,
                    zcal_real floor_cost)
{
    zcal_real ND[NP], e2 = ZR(0), r2 = ZR(0);
    const zcal_real q = basin_excess(b, x, ND);
    unsigned k;
    if (q <= floor_cost) {
        return 1;
    }
    if (!cost_in_model(b, cur->cost, q, floor_cost)) {
        return 0;
    }
    for (k = 0; k < NP; ++k) {
        e2 += zsq(cur->g[k] + ND[k]) / b->N[tri6_row[k] + k];
        r2 += zsq(ND[k]) / b->N[tri6_row[k] + k];
    }
    return e2 <= zsq(BASIN_MODEL) * r2;
}

/* 1 when the step from x (normal equations cur there) to xt ends the slide
 * into the first minimum b before its pass is made: the model of b predicts
 * the cost at x (as in in_basin()), and the step, toward the minimum that
 * x's own model points to, lands within BASIN_LAND of x1 (in N1's metric:
 * its excess at most BASIN_LAND^2 of x's). Near a distinct minimum the step
 * vanishes while x - x1 does not, so this is never met there; at the end
 * of a slide it saves the pass of a trial that in_basin() would only have
 * confirmed. */
static int step_lands_in_basin(const zcal_pose_basin *b, const zcal_pose *x,
                               const zcal_pose_normal *cur, const zcal_pose *xt,
                               zcal_real floor_cost)
{
    zcal_real ND[NP];
    const zcal_real q = basin_excess(b, x, ND);
    return cost_in_model(b, cur->cost, q, floor_cost) &&
           basin_excess(b, xt, ND) <= zsq(BASIN_LAND) * q + floor_cost;
}

/* The state of one LM run. */
typedef struct pose_run {
    zcal_pose x;
    zcal_pose_normal cur;
    uint32_t it;
    zcal_stop_reason stop;
    int rejected; /* the last trial was rejected */
} pose_run;

/* The cost alone at a trial pose, stopping once it reaches bound: the same
 * pixels as zcal_pose_normal_pass() bit for bit (zcal_project_point(), the
 * same sums), at a fifth of the instructions. *cost is at least bound when it stopped early. */
static zcal_status pose_cost_pass(const zcal_camera *cam, const zcal_pose_src *s, const zcal_pose *pose,
                             zcal_real bound, zcal_real *cost)
{
    zcal_pose_geom g;
    zcal_real c = ZR(0);
    uint32_t i;
    zcal_status st = zcal_pose_geom_init(pose, &g);
    if (st != ZCAL_OK) {
        return st;
    }
    for (i = 0; i < s->n; ++i) {
        zcal_real X[3], uv[2], eu, ev;
        zcal_pose_src_model(s, i, X);
        st = zcal_project_point(cam, &g, X, uv);
        if (st != ZCAL_OK) {
            return st;
        }
        eu = s->image[i].x - uv[0];
        ev = s->image[i].y - uv[1];
        c += eu * eu + ev * ev;
        if (!(c < bound)) {
            break; /* cannot be accepted */
        }
    }
    *cost = c;
    return zfinite(c) ? ZCAL_OK : ZCAL_ERR_NONFINITE;
}

zcal_status zcal_pose_cost(const zcal_camera *cam, const zcal_pose_src *s, const zcal_pose *pose,
                           zcal_real bound, zcal_real *cost)
{
    return pose_cost_pass(cam, s, pose, bound, cost);
}

/* A trial's pass. After a rejection (the damping is growing: another
 * rejection is likely) the cost is taken alone first and the normal
 * equations only for a trial it accepts; otherwise the normal pass at once
 * (stopping early once the cost reaches the current one). Both give the
 * same cost bit for bit, so the LM decisions do not depend on the order.
 * Returns 1 when the trial lowers the cost (next then holds its normal
 * equations). */
static int pose_trial_pass(const zcal_camera *cam, const zcal_pose_src *s, const zcal_pose *xt,
                      const pose_run *r, zcal_pose_normal *next)
{
    if (r->rejected) {
        zcal_real c = r->cur.cost;
        if (pose_cost_pass(cam, s, xt, r->cur.cost, &c) != ZCAL_OK || !(c < r->cur.cost)) {
            return 0;
        }
        return zcal_pose_normal_pass(cam, s, xt, ZR(-1), next) == ZCAL_OK && next->complete &&
               next->cost < r->cur.cost;
    }
    return zcal_pose_normal_pass(cam, s, xt, r->cur.cost, next) == ZCAL_OK && next->complete &&
           next->cost < r->cur.cost;
}

/* One trial from r->x: accepted (r moves, the stop tests run) or rejected
 * (the damping grows). Not inlined: its trial normal equations then share
 * the stack only with the calls a trial makes, not with the covariance. */
static ZCAL_NOINLINE void lm_trial(const zcal_camera *cam, const zcal_pose_src *s, zcal_real scale,
                     zcal_lm_damping *dmp, zcal_pose_basin *b, pose_run *r)
{
    zcal_pose_normal next;
    pose_trial t;
    zcal_pose xt;
    ++r->it; /* a singular damped system counts as a rejected trial */
    if (damped_step(&r->cur, dmp->lambda, &t) == ZCAL_OK) {
        if (zcal_lm_small_prediction(t.pred, r->cur.cost, ftol_at(r->cur.cost, scale))) {
            --r->it; /* no trial made */
            r->stop = ZCAL_STOP_FTOL; /* nothing left to gain */
            return;
        }
        apply_step(&r->x, t.delta, &xt);
        if (b->set && step_lands_in_basin(b, &r->x, &r->cur, &xt, floor_cost(s, scale))) {
            --r->it; /* no trial made */
            b->merged = 1;
            return;
        }
        if (pose_trial_pass(cam, s, &xt, r, &next)) {
            r->rejected = 0;
            zcal_lm_accepted(dmp, zcal_lm_gain(r->cur.cost, next.cost, t.pred));
            r->stop = pose_step_stop(&r->x, &r->cur, next.cost, &t, s->n, scale);
            r->x = xt;
            r->cur = next;
            if (b->set && in_basin(b, &r->x, &r->cur, floor_cost(s, scale))) {
                b->merged = 1;
            }
            return;
        }
    }
    r->rejected = 1;
    if (zcal_lm_rejected(dmp)) {
        r->stop = ZCAL_STOP_NO_PROGRESS;
    }
}

/* The last Gauss-Newton step, which the cost can no longer judge. LM stops
 * (FTOL, NO_PROGRESS) once a decrease is below the cost's rounding noise
 * (ftol_at()); in float, with residuals of a tenth of a pixel, that noise
 * hides a remaining gain worth a tenth of a standard deviation of a weakly
 * determined rotation. The undamped step from the last normal equations has
 * a prediction far more precise than the cost (its rounding is that of the
 * gradient, about eps scale per residual through J N^-1 J^T): taken when it
 * predicts a decrease the cost could not see and stays within one standard
 * deviation, where the quadratic model holds. No pass is made: the RMS and
 * the covariance keep the last pass's values, which the step changes by
 * less than their rounding. Not inlined: its trial stays off the frame of
 * the LM loop. */
static ZCAL_NOINLINE void polish(pose_run *r, uint32_t n, zcal_real scale)
{
    pose_trial t;
    zcal_pose xt;
    if ((r->stop != ZCAL_STOP_FTOL && r->stop != ZCAL_STOP_NO_PROGRESS) ||
        damped_step(&r->cur, ZR(0), &t) != ZCAL_OK) {
        return;
    }
    if (t.pred > ZR(0) && t.pred <= ftol_at(r->cur.cost, scale) * r->cur.cost &&
        zsq(t.zstep) <= r->cur.cost / (zcal_real)(2u * n - NP)) {
        apply_step(&r->x, t.delta, &xt);
        r->x = xt;
    }
}

/* sigma^2 N^-1 into cov (6 x 6, both triangles), written only when it is
 * finite; its buffers kept off the frame of the LM loop. */
static ZCAL_NOINLINE zcal_status pose_covariance(const zcal_pose_normal *cur, zcal_real sigma2,
                                            zcal_real cov[NP * NP])
{
    zcal_real F[NP * NP], W[NP * NP], d[NP];
    unsigned a, b, k;
    k = 0;
    for (a = 0; a < NP; ++a) { /* N unpacked row by row, zeros above the diagonal */
        for (b = 0; b < NP; ++b) {
            F[a * NP + b] = ZR(0);
            W[a * NP + b] = ZR(0);
        }
        for (b = 0; b <= a; ++b) {
            F[a * NP + b] = cur->N[k];
            ++k;
        }
    }
    if (zcal_spd_factor_scaled(F, NP, NP, d) != ZCAL_OK) {
        return ZCAL_ERR_SINGULAR;
    }
    /* D N D = F F^T: N^-1 = D W^T W D with W = F^-1 (lower triangular,
     * column by column, forward substitution) */
    for (b = 0; b < NP; ++b) {
        W[b * NP + b] = ZR(1) / F[b * NP + b];
        for (a = b + 1; a < NP; ++a) {
            zcal_real v = ZR(0);
            for (k = b; k < a; ++k) {
                v -= F[a * NP + k] * W[k * NP + b];
            }
            W[a * NP + b] = v / F[a * NP + a];
        }
    }
    for (a = 0; a < NP; ++a) { /* into F, free once W is made */
        for (b = 0; b <= a; ++b) {
            zcal_real v = ZR(0);
            for (k = a; k < NP; ++k) {
                v += W[k * NP + a] * W[k * NP + b];
            }
            F[a * NP + b] = F[b * NP + a] = sigma2 * d[a] * d[b] * v;
        }
    }
    if (!zcal_all_finite(F, NP * NP)) {
        return ZCAL_ERR_SINGULAR;
    }
    for (a = 0; a < NP * NP; ++a) {
        cov[a] = F[a];
    }
    return ZCAL_OK;
}

zcal_status zcal_pose_refine(const zcal_camera *cam, const zcal_pose_src *s,
                             zcal_real scale, const zcal_pose_options *opt,
                             const zcal_pose *start, zcal_pose_basin *basin,
                             zcal_pose_solution *out)
{
    zcal_lm_damping dmp;
    pose_run r;
    zcal_real sigma;
    zcal_status st;
    r.x = *start;
    r.it = 0;
    r.stop = ZCAL_STOP_NONE;
    r.rejected = 0;
    st = zcal_pose_normal_pass(cam, s, start, ZR(-1), &r.cur);
    if (st != ZCAL_OK) {
        return st;
    }
    basin->merged = basin->set && in_basin(basin, &r.x, &r.cur, floor_cost(s, scale));
    zcal_lm_start(&dmp, &zcal_lm_nielsen);
    if (zcal_lm_cost_at_floor(r.cur.cost, s->n, scale)) {
        r.stop = ZCAL_STOP_SMALL_COST;
    }
    while (r.stop == ZCAL_STOP_NONE && !basin->merged) {
        if (r.it >= opt->max_iterations) {
            r.stop = ZCAL_STOP_MAX_ITER;
            break;
        }
        lm_trial(cam, s, scale, &dmp, basin, &r);
    }
    if (basin->merged) {
        return ZCAL_OK;
    }
    if (r.stop == ZCAL_STOP_MAX_ITER) {
        return ZCAL_ERR_NO_CONVERGENCE;
    }
    polish(&r, s->n, scale);
    sigma = opt->sigma > ZR(0) ? opt->sigma : zsqrt(r.cur.cost / (zcal_real)(2u * s->n - NP));
    st = pose_covariance(&r.cur, sigma * sigma, out->cov);
    if (st != ZCAL_OK) {
        return st;
    }
    out->pose = r.x;
    out->rms = zsqrt(r.cur.cost / (zcal_real)s->n);
    out->iterations = r.it;
    out->stop = r.stop;
    if (!basin->set) {
        unsigned k;
        basin->x = &out->pose;
        for (k = 0; k < ZCAL_POSE_TRI_REALS; ++k) {
            basin->N[k] = r.cur.N[k];
        }
        basin->cost = r.cur.cost;
        basin->set = 1;
    }
    return ZCAL_OK;
}
