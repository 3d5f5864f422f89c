/* lm.c - the Levenberg-Marquardt policy shared by every LM loop (see lm.h).
 *
 * Damping follows Nielsen (IMM-REP-1999-05, the rule also given by Madsen,
 * Nielsen and Tingleff, "Methods for non-linear least squares problems",
 * 2004, sec. 3.2): after an accepted step of gain ratio rho,
 *     lambda *= max(1/3, 1 - (2 rho - 1)^3),  nu = 2,
 * after a rejected one lambda *= nu, nu *= 2 (zcal_lm_nielsen, with the
 * floor changes lm.h gives). Marquardt's original fixed factors (1963),
 * lambda / 10 on success and * 10 on failure, are the same rule with the
 * gain ignored (zcal_lm_marquardt).
 */
#include "lm.h"

/* Fields: lambda0, shrink, shrink_after_reject, lambda_min, grow0, grow_rate,
 * lambda_max, max_rejects, use_gain. */
const zcal_lm_schedule zcal_lm_nielsen = {ZR(1e-3), ZR(0.1), ZR(1) / ZR(3),
                                          ZR(1e-12), ZR(2), ZR(2), ZR(1e16),
                                          (uint32_t)ZCAL_LM_MAX_REJECTS, 1};

const zcal_lm_schedule zcal_lm_marquardt = {ZR(1e-3), ZR(0.1), ZR(0.1), ZR(1e-9), ZR(10), ZR(1),
                                            ZR(0), 12u, 0};

void zcal_lm_start(zcal_lm_damping *d, const zcal_lm_schedule *rule)
{
    d->rule = rule;
    d->lambda = rule->lambda0;
    d->nu = rule->grow0;
    d->rejects = 0;
}

zcal_real zcal_lm_gain(zcal_real cost, zcal_real cost_trial, zcal_real pred)
{
    return (pred > ZR(0)) ? (cost - cost_trial) / pred : ZR(1);
}

void zcal_lm_accepted(zcal_lm_damping *d, zcal_real rho)
{
    const zcal_lm_schedule *r = d->rule;
    const zcal_real shrink = d->rejects > 0u ? r->shrink_after_reject : r->shrink;
    if (r->use_gain) {
        const zcal_real t = ZR(2) * rho - ZR(1);
        d->lambda *= zmax(shrink, ZR(1) - t * t * t);
    } else {
        d->lambda *= shrink;
    }
    d->lambda = zmax(d->lambda, r->lambda_min);
    d->nu = r->grow0;
    d->rejects = 0;
}

int zcal_lm_rejected(zcal_lm_damping *d)
{
    d->lambda *= d->nu;
    d->nu *= d->rule->grow_rate;
    ++d->rejects;
    return d->rejects > d->rule->max_rejects ||
           (d->rule->lambda_max > ZR(0) && !(d->lambda < d->rule->lambda_max));
}

int zcal_lm_small_decrease(zcal_real cost, zcal_real cost_new, zcal_real tol)
{
    return (cost - cost_new) <= tol * cost;
}

int zcal_lm_small_relative_decrease(zcal_real cost, zcal_real cost_new, zcal_real tol)
{
    return (cost - cost_new) / cost <= tol;
}

int zcal_lm_small_prediction(zcal_real pred, zcal_real cost, zcal_real tol)
{
    return pred <= tol * cost;
}

int zcal_lm_small_step(zcal_real step2, zcal_real size2, zcal_real tol)
{
    return step2 <= zsq(tol) * size2;
}

int zcal_lm_cost_at_floor(zcal_real cost, uint32_t n, zcal_real scale)
{
    return cost <= (zcal_real)n * zsq(ZR(0.25) * ZCAL_REAL_EPS * scale);
}
