/*
 * Footprint program "calibrate + blob": the calibration (footprint.h), then
 * the result stored as a blob (zcal_blob_from_result, zcal_blob_write) and
 * read back (zcal_blob_read), as firmware keeps a calibration in flash.
 * Exit 0 when the result matches the host reference and the camera read back
 * equals the one stored.
 *
 * Linked once more with every public function kept (-Wl,-u for each, see
 * mk/target.mk), it is the program "everything".
 */
#include "footprint.h"
#include "zcal_blob.h"

#ifdef ZCAL_REAL_FLOAT
#define FP_BLOB_REAL ZCAL_BLOB_REAL_F32
#else
#define FP_BLOB_REAL ZCAL_BLOB_REAL_F64
#endif

/* The record firmware would keep in flash (a RAM copy here; named for the
   RAM figure). */
unsigned char fp_record[ZCAL_BLOB_BYTES(FP_BLOB_REAL)];

int main(void)
{
    zcal_options opt;
    zcal_result res;
    zcal_blob_calib blob, back;
    size_t used = 0;
    zcal_status st;
    if (fp_calibrate(&opt, &res) != ZCAL_OK) {
        return 1;
    }
    st = zcal_blob_from_result(&res, &opt, E2E_WIDTH, E2E_HEIGHT, &blob);
    if (st == ZCAL_OK) {
        st = zcal_blob_write(&blob, FP_BLOB_REAL, fp_record, sizeof fp_record, &used);
    }
    if (st == ZCAL_OK) {
        st = zcal_blob_read(fp_record, used, &back);
    }
    if (st != ZCAL_OK) {
        printf("footprint: blob: status %d\n", (int)st);
        return 1;
    }
    if (memcmp(&back.camera, &res.camera, sizeof res.camera) != 0) {
        printf("footprint: blob: camera read back differs: FAIL\n");
        return 1;
    }
    printf("footprint: blob of %u bytes written and read back\n", (unsigned)used);
    return fp_report(&res) ? 0 : 1;
}
