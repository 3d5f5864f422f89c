/* schur.c - the arrow-matrix Schur engine (see schur.h).
 *
 * With V* = D^-1 L L^T D^-1 (Jacobi-scaled Cholesky, D = diag(V*)^-1/2),
 * G = L^-1 D W^T and h = L^-1 D g_b give
 *     W V*^-1 W^T = G^T G,   W V*^-1 g_b = G^T h,   g_b^T V*^-1 g_b = h^T h,
 * and then F = D L^-T G, e = D L^-T h, all in place: no block of the arrow
 * but the global one is ever formed (Triggs et al., "Bundle adjustment - a
 * modern synthesis", 2000, sec. 6.1).
 */
#include "schur.h"

#include "linalg.h"

#define NL ZCAL_SCHUR_LOCAL

zcal_status zcal_schur_eliminate(unsigned ng, zcal_real *M, zcal_real *rhs, zcal_real *V,
                                 zcal_real *d, zcal_real *F, zcal_real *E, zcal_real lambda,
                                 zcal_real *sum_s)
{
    unsigned a, b, k;
    for (k = 0; k < NL; ++k) {
        V[k * NL + k] += lambda * V[k * NL + k];
    }
    if (zcal_spd_factor_scaled(V, NL, NL, d) != ZCAL_OK) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    for (a = 0; a < ng; ++a) {
        zcal_spd_solve_lower(V, NL, NL, d, &F[a * NL]);
    }
    zcal_spd_solve_lower(V, NL, NL, d, E);
    for (a = 0; a < ng; ++a) {
        zcal_real gh = ZR(0);
        for (b = 0; b <= a; ++b) {
            zcal_real gg = ZR(0);
            for (k = 0; k < NL; ++k) {
                gg += F[a * NL + k] * F[b * NL + k];
            }
            M[a * ng + b] -= gg;
        }
        for (k = 0; k < NL; ++k) {
            gh += F[a * NL + k] * E[k];
        }
        rhs[a] -= gh;
    }
    for (k = 0; k < NL; ++k) {
        *sum_s += E[k] * E[k];
    }
    for (a = 0; a < ng; ++a) {
        zcal_spd_solve_upper(V, NL, NL, d, &F[a * NL]);
    }
    zcal_spd_solve_upper(V, NL, NL, d, E);
    return ZCAL_OK;
}

void zcal_schur_back(unsigned ng, const zcal_real *F, const zcal_real *E, const zcal_real *dg,
                     zcal_real db[ZCAL_SCHUR_LOCAL])
{
    unsigned k, a;
    for (k = 0; k < NL; ++k) {
        zcal_real v = E[k];
        for (a = 0; a < ng; ++a) {
            v -= F[a * NL + k] * dg[a];
        }
        db[k] = v;
    }
}
