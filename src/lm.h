/* lm.h - private: the one Levenberg-Marquardt policy of the library (lm.c).
 *
 * Every LM loop in zcal (the maximum-likelihood homography, the session's
 * refinement over intrinsics and poses) solves its own damped normal
 * equations (A + lambda D) delta = g, D = diag(A) (Marquardt), and leaves
 * three decisions to this module, so that they follow one rule:
 *   - damping: lambda follows one rule (zcal_lm_accepted, zcal_lm_rejected)
 *     under a schedule of constants (zcal_lm_schedule): Nielsen's for the
 *     session, Marquardt's fixed factors for the homography;
 *   - step acceptance: a trial is taken when it lowers the cost; its gain
 *     ratio (actual over predicted decrease, zcal_lm_gain) only steers lambda;
 *   - stop tests: the cost at the rounding floor, a decrease below a relative
 *     tolerance, a step below a relative tolerance, and too many rejected
 *     trials in a row (no step lowers the cost any more).
 * The predicted decrease of a step is delta^T (g + lambda D delta), the drop
 * of the Gauss-Newton model |r - J delta|^2 (cost = |r|^2, g = J^T r).
 */
#ifndef ZCAL_LM_H
#define ZCAL_LM_H

#include "zcal_math.h"

/* How lambda moves: one rule with two schedules.
 *   accepted step of gain ratio rho: lambda *= max(shrink, 1 - (2 rho - 1)^3)
 *       when the schedule follows the gain (Nielsen), else lambda *= shrink;
 *       shrink is shrink_after_reject on the first step after a rejection;
 *       then lambda = max(lambda, lambda_min), nu = grow0;
 *   rejected trial: lambda *= nu, nu *= grow_rate;
 *       more than max_rejects in a row, or lambda >= lambda_max (when set):
 *       no step lowers the cost any more. */
typedef struct zcal_lm_schedule {
    zcal_real lambda0;             /* Marquardt parameter of the first trial */
    zcal_real shrink;              /* on a run of accepted steps */
    zcal_real shrink_after_reject; /* on the first accepted step after a rejection */
    zcal_real lambda_min;
    zcal_real grow0;               /* first growth factor after an accepted step */
    zcal_real grow_rate;           /* growth of the growth factor per rejection */
    zcal_real lambda_max;          /* no step of use beyond this lambda; 0: no such bound */
    uint32_t max_rejects;
    int use_gain;                  /* 1: Nielsen's gain-ratio rule; 0: fixed factors */
} zcal_lm_schedule;

/* The session's refinement over intrinsics and poses: Nielsen's rule, with
 * the floor 1/10 on a run of good steps (about 2 iterations fewer on average
 * from Zhang's start, measured over 200 random cameras) but 1/3 right after
 * a rejection (falling by 10 there just repeats the rejection: a saw-tooth of
 * two wasted passes per step, seen on strongly distorted lenses). */
extern const zcal_lm_schedule zcal_lm_nielsen;

/* The homography's maximum-likelihood refinement: Marquardt's fixed factors
 * (1/10 down, 10 up), 12 rejections in a row (lambda grown by 10^12: no step
 * lowers the cost), no bound on lambda. Its problem is 9 unknowns started by
 * the DLT, a few iterations; Nielsen's rule would end it elsewhere within the
 * stop tolerance, not bit for bit, and so change every calibration's last
 * digits for no gain. */
extern const zcal_lm_schedule zcal_lm_marquardt;

/* Damping state of one LM run. */
typedef struct zcal_lm_damping {
    const zcal_lm_schedule *rule;
    zcal_real lambda; /* Marquardt parameter of the next trial */
    zcal_real nu;     /* growth factor of lambda on the next rejection */
    uint32_t rejects; /* trials rejected since the last accepted step */
} zcal_lm_damping;

/* Damping at the start of a run under a schedule. */
void zcal_lm_start(zcal_lm_damping *d, const zcal_lm_schedule *rule);

/* Gain ratio of an accepted trial: (cost - cost_trial) / pred, 1 when the
 * model predicts no decrease (pred <= 0). */
zcal_real zcal_lm_gain(zcal_real cost, zcal_real cost_trial, zcal_real pred);

/* An accepted step of gain ratio rho (see zcal_lm_schedule). */
void zcal_lm_accepted(zcal_lm_damping *d, zcal_real rho);

/* A rejected trial (see zcal_lm_schedule). Returns 1 when no step will lower
 * the cost any more, 0 to try again. */
int zcal_lm_rejected(zcal_lm_damping *d);

/* Stop test: the decrease cost - cost_new is at most tol * cost. */
int zcal_lm_small_decrease(zcal_real cost, zcal_real cost_new, zcal_real tol);

/* The same test in the division form, (cost - cost_new) / cost <= tol
 * (cost > 0), which the homography refinement has always used: the two can
 * differ in the last bit, and the homography keeps its decisions. */
int zcal_lm_small_relative_decrease(zcal_real cost, zcal_real cost_new, zcal_real tol);

/* Stop test: a predicted decrease pred is at most tol * cost. */
int zcal_lm_small_prediction(zcal_real pred, zcal_real cost, zcal_real tol);

/* Stop test: a step of squared norm step2 is at most tol times a typical
 * size of squared norm size2. */
int zcal_lm_small_step(zcal_real step2, zcal_real size2, zcal_real tol);

/* Stop test: the cost of n residual pairs is at the rounding floor of values
 * of magnitude scale (each component below eps/4 of scale). */
int zcal_lm_cost_at_floor(zcal_real cost, uint32_t n, zcal_real scale);

#endif /* ZCAL_LM_H */
