/* golden.h - the calibration of the golden vectors.
 *
 * The blob vectors (tests/fuzz/gen_blob_vectors.py) and the store records
 * (tests/fuzz/gen_store_vectors.py) encode this calibration, every value
 * exact in binary32; test_blob and test_store compare zcal's encoding of it
 * with theirs byte for byte.
 */
#ifndef ZCAL_TEST_GOLDEN_H
#define ZCAL_TEST_GOLDEN_H

#include "zcal_blob.h"

/* The golden calibration (version 2: with valid_radius and result flags). */
void zt_golden_calib(zcal_blob_calib *c);

#endif
