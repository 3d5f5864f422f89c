/* rotation.h - private: rotation matrices (rotation.c; the public Rodrigues
 * conversions are declared in zcal.h). */
#ifndef ZCAL_ROTATION_H
#define ZCAL_ROTATION_H

#include "zcal_math.h"

/* Nearest rotation (Frobenius) to Q: R = U V^T from the SVD Q = U S V^T,
 * with det R = +1. ZCAL_ERR_DEGENERATE_VIEW when Q has rank < 2. */
zcal_status zcal_nearest_rotation(const zcal_real Q[9], zcal_real R[9]);

/* Q = [r1 r2 r1 x r2] (row-major): the matrix whose first two columns are
 * r1, r2 and whose third is their cross product. */
void zcal_rotation_columns(const zcal_real r1[3], const zcal_real r2[3], zcal_real Q[9]);

/* Rodrigues vector of a rotation matrix known to be one (no checks, no
 * Jacobian): the value path of zcal_rodrigues_from_matrix(). */
zcal_status zcal_rotation_to_rvec(const zcal_real R[9], zcal_real rvec[3]);

#endif /* ZCAL_ROTATION_H */
