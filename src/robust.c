/* robust.c - outlier rejection between LM rounds.
 *
 * Rule: with e the reprojection error of a point (pixels) and |e| its
 * length, the robust spread is sigma = median(|e|) / sqrt(2 ln 2): for
 * isotropic Gaussian noise of standard deviation sigma per coordinate, |e|
 * is Rayleigh-distributed with median sigma sqrt(2 ln 2) = 1.1774 sigma.
 * A point is an outlier when |e| > k sigma (opt->robust_k, default 4; for
 * Rayleigh P(|e| > 4 sigma) = exp(-8) = 3.4e-4). Every point of every
 * active view is re-judged each round, so a point wrongly rejected early
 * comes back. A view that loses more than half of its points, or keeps
 * fewer than 6, is rejected whole. A view added with fewer than 6 points is
 * not judged at all (used as it is, left out of the median): with 8 or 10
 * residuals against 6 pose parameters, the pose absorbs most of any one
 * point's error, and its residuals would look like outliers beside the
 * larger views' or hide one. More than half of all judged points rejected
 * gives ZCAL_ERR_TOO_MANY_OUTLIERS.
 *
 * The median is found without storing residuals: one pass for the largest
 * |e|, then three passes of a 32-bin histogram, each narrowing the interval
 * that holds the median by 32 (relative precision 32^-3 = 3e-5).
 */
#include "robust.h"

#define HIST_BINS 32u
#define HIST_PASSES 3u
#define MIN_VIEW_POINTS 6u

typedef enum { PASS_MAX, PASS_HIST, PASS_MARK } pass_kind;

typedef struct robust_pass {
    pass_kind kind;
    zcal_real lo, hi;          /* PASS_HIST interval */
    zcal_real thr;             /* PASS_MARK threshold */
    zcal_real max;             /* PASS_MAX result */
    uint32_t below;            /* PASS_HIST: points below lo */
    uint32_t bins[HIST_BINS];  /* PASS_HIST counts */
    uint32_t n;                /* points visited */
    uint32_t changed;          /* PASS_MARK: mask bits flipped */
} robust_pass;

static void visit(robust_pass *rp, zcal_real e, unsigned char *mask, uint32_t j, uint32_t *nout)
{
    rp->n += 1u;
    if (rp->kind == PASS_MAX) {
        rp->max = zmax(rp->max, e);
    } else if (rp->kind == PASS_HIST) {
        if (e < rp->lo) {
            rp->below += 1u;
        } else if (e <= rp->hi) {
            const zcal_real w = (rp->hi - rp->lo) / (zcal_real)HIST_BINS;
            uint32_t b = (w > ZR(0)) ? (uint32_t)((e - rp->lo) / w) : 0u;
            if (b >= HIST_BINS) {
                b = HIST_BINS - 1u;
            }
            rp->bins[b] += 1u;
        } else {
            /* above the interval: not counted */
        }
    } else {
        const int out = e > rp->thr;
        const int was = zcal_is_outlier(mask, j);
        if (out != was) {
            mask[j >> 3] = (unsigned char)(mask[j >> 3] ^ (1u << (j & 7u)));
            rp->changed += 1u;
        }
        if (out) {
            *nout += 1u;
        }
    }
}

/* Visit |e| of every point of every active view. */
static zcal_status run_pass(zcal_calib *s, const zcal_camera *cam, robust_pass *rp)
{
    uint32_t i, j;
    rp->n = 0;
    for (i = 0; i < s->priv.n_views; ++i) {
        view_hdr *h = zcal_view_hdr(s, i);
        unsigned char *mask = zcal_view_mask(s, i);
        zcal_pose_geom geom;
        uint32_t nout = 0;
        zcal_status st;
        if ((h->flags & ZCAL_VIEW_REJECTED) != 0u || h->n < MIN_VIEW_POINTS) {
            continue; /* a view of 4 or 5 points is not judged */
        }
        st = zcal_pose_geom_load(s, i, &geom);
        if (st != ZCAL_OK) {
            return st;
        }
        for (j = 0; j < h->n; ++j) {
            zcal_real e[2];
            st = zcal_point_residual(s, i, j, cam, &geom, e);
            if (st != ZCAL_OK) {
                return st;
            }
            visit(rp, zsqrt(e[0] * e[0] + e[1] * e[1]), mask, j, &nout);
        }
        if (rp->kind == PASS_MARK) {
            h->outliers = nout;
        }
    }
    return ZCAL_OK;
}

zcal_status zcal_robust_round(zcal_calib *s, const zcal_options *opt, const zcal_camera *cam,
                              uint32_t *changed)
{
    const zcal_real scale = zmax((zcal_real)s->priv.width, (zcal_real)s->priv.height);
    robust_pass rp;
    zcal_real sigma;
    uint32_t half, pass, b, i, total = 0, npts = 0;
    zcal_status st;

    rp.kind = PASS_MAX;
    rp.max = ZR(0);
    st = run_pass(s, cam, &rp);
    if (st != ZCAL_OK) {
        return st;
    }
    half = (rp.n + 1u) / 2u;
    rp.lo = ZR(0);
    rp.hi = rp.max;
    for (pass = 0; pass < HIST_PASSES; ++pass) {
        uint32_t cum;
        zcal_real w;
        rp.kind = PASS_HIST;
        rp.below = 0;
        for (b = 0; b < HIST_BINS; ++b) {
            rp.bins[b] = 0;
        }
        st = run_pass(s, cam, &rp);
        if (st != ZCAL_OK) {
            return st;
        }
        cum = rp.below;
        w = (rp.hi - rp.lo) / (zcal_real)HIST_BINS;
        for (b = 0; b < HIST_BINS; ++b) {
            if (cum + rp.bins[b] >= half) {
                break;
            }
            cum += rp.bins[b];
        }
        if (b >= HIST_BINS) {
            b = HIST_BINS - 1u;
        }
        rp.hi = rp.lo + w * (zcal_real)(b + 1u);
        rp.lo = rp.lo + w * (zcal_real)b;
    }
    sigma = ZR(0.5) * (rp.lo + rp.hi) / ZR(1.1774100225154747);
    rp.kind = PASS_MARK;
    /* Residuals at the rounding floor are never outliers. */
    rp.thr = zmax(opt->robust_k * sigma, ZR(1000) * ZCAL_REAL_EPS * scale);
    rp.changed = 0;
    st = run_pass(s, cam, &rp);
    if (st != ZCAL_OK) {
        return st;
    }
    for (i = 0; i < s->priv.n_views; ++i) {
        view_hdr *h = zcal_view_hdr(s, i);
        if ((h->flags & ZCAL_VIEW_REJECTED) != 0u || h->n < MIN_VIEW_POINTS) {
            continue;
        }
        if (2u * h->outliers > h->n || h->n - h->outliers < MIN_VIEW_POINTS) {
            h->flags |= ZCAL_VIEW_REJECTED;
            rp.changed += 1u;
            continue;
        }
        total += h->outliers;
        npts += h->n;
    }
    if (2u * total > npts) {
        return ZCAL_ERR_TOO_MANY_OUTLIERS;
    }
    *changed = rp.changed;
    return ZCAL_OK;
}
