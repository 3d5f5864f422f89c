/* schur.h - private: the arrow-matrix Schur engine (schur.c).
 *
 * A least-squares problem whose unknowns are one global block (size ng, given
 * as data) and many local blocks of ZCAL_SCHUR_LOCAL unknowns each, every
 * residual touching the global block and one local block, has the damped
 * normal matrix of an arrow:
 *     [ U       W_1 ... W_n ]
 *     [ W_1^T   V*_1        ]      V*_i = V_i + lambda diag(V_i)
 *     [ ...          ...    ]
 *     [ W_n^T         V*_n  ]
 * Eliminating each local block as its residuals end (zcal_schur_eliminate)
 * leaves the global system S dg = rhs, S = U - sum W_i V*_i^-1 W_i^T, of size
 * ng whatever the number of blocks; each block keeps F_i = V*_i^-1 W_i^T
 * (ng x 6, stored slot-major: F[a * 6 + k]) and e_i = V*_i^-1 g_i (6), from
 * which its step follows once dg is known (zcal_schur_back). A session's
 * blocks are its poses and its global block the intrinsics; a stereo session
 * would have two cameras and their relative pose as the global block.
 */
#ifndef ZCAL_SCHUR_H
#define ZCAL_SCHUR_H

#include "zcal_math.h"

/* Unknowns of one local block (a pose: rvec, tvec). */
#define ZCAL_SCHUR_LOCAL 6u

/* End of a local block. In: V (6 x 6, lower triangle, J_b^T J_b), F holding
 * W^T (ng x 6 slot-major) and E holding g_b. Damps V by lambda (Marquardt),
 * factors it (d: its Jacobi scaling), subtracts W V*^-1 W^T from the lower
 * triangle of M (ng x ng, row stride ng) and W V*^-1 g_b from rhs, adds
 * g_b^T V*^-1 g_b to *sum_s, and leaves F = V*^-1 W^T, E = V*^-1 g_b.
 * ZCAL_ERR_DEGENERATE_VIEW when V* is not positive definite (the block's
 * unknowns are not determined). */
zcal_status zcal_schur_eliminate(unsigned ng, zcal_real *M, zcal_real *rhs, zcal_real *V,
                                 zcal_real *d, zcal_real *F, zcal_real *E, zcal_real lambda,
                                 zcal_real *sum_s);

/* Step of a local block for the global step dg: db = e - F^T dg (the same
 * operations wherever it is used, so it is bit-identical and need not be
 * stored). */
void zcal_schur_back(unsigned ng, const zcal_real *F, const zcal_real *E, const zcal_real *dg,
                     zcal_real db[ZCAL_SCHUR_LOCAL]);

#endif /* ZCAL_SCHUR_H */
