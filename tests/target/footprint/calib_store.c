/*
 * Footprint program "calibrate + power-safe store": the calibration
 * (footprint.h), then the result made a blob (zcal_blob_from_result) and
 * saved with the two-slot store (zcal_store_save) into a small NOR flash
 * kept in RAM, then loaded back (zcal_store_load), as firmware keeps its
 * calibration through power cuts. Exit 0 when the result matches the host
 * reference and the camera loaded equals the one stored.
 *
 * The flash's three callbacks (tests/target/ramflash.h) are the program's,
 * not the library's: the
 * flash figure does not count them, and the stack figure of the store's
 * entry points leaves out their frames (zcal_store.h).
 */
#include "footprint.h"
#include "ramflash.h"
#include "zcal_store.h"

#ifdef ZCAL_REAL_FLOAT
#define FP_BLOB_REAL ZCAL_BLOB_REAL_F32
#else
#define FP_BLOB_REAL ZCAL_BLOB_REAL_F64
#endif

/* Two slots of the fewest 256-byte erase blocks that hold a record of this
   precision (one block in float: 208 bytes), 8-byte program units
   (tests/target/ramflash.h). */
#define FP_UNIT ZT_RAMFLASH_UNIT
#define FP_SLOT ZCAL_STORE_ROUND(ZCAL_STORE_RECORD_BYTES(FP_BLOB_REAL, FP_UNIT), ZT_RAMFLASH_ERASE)

/* The flash image and the store's work buffer, named for the RAM figure
   (fp_flash stands for flash the firmware would have anyway; fp_store_work
   is RAM it needs only during a save or a load). */
unsigned char fp_flash[2u * FP_SLOT];
unsigned char fp_store_work[ZCAL_STORE_WORK_BYTES(FP_UNIT)];

int main(void)
{
    zcal_flash flash;
    zt_ramflash image;
    zcal_options opt;
    zcal_result res;
    zcal_blob_calib blob, back;
    zcal_store_info saved, loaded;
    zcal_status st;
    if (fp_calibrate(&opt, &res) != ZCAL_OK) {
        return 1;
    }
    zt_ramflash_init(&flash, &image, fp_flash, FP_SLOT); /* erased, as a part leaves the factory */
    st = zcal_store_load(&flash, fp_store_work, sizeof fp_store_work, &back, &loaded);
    if (st != ZCAL_ERR_STORE_EMPTY) {
        printf("footprint: store: load of the blank flash: status %d, not STORE_EMPTY: FAIL\n",
               (int)st);
        return 1;
    }
    st = zcal_blob_from_result(&res, &opt, E2E_WIDTH, E2E_HEIGHT, &blob);
    if (st == ZCAL_OK) {
        st = zcal_store_save(&flash, &blob, FP_BLOB_REAL, fp_store_work, sizeof fp_store_work,
                             &saved);
    }
    if (st == ZCAL_OK) {
        st = zcal_store_load(&flash, fp_store_work, sizeof fp_store_work, &back, &loaded);
    }
    if (st != ZCAL_OK) {
        printf("footprint: store: status %d\n", (int)st);
        return 1;
    }
    if (loaded.slot != saved.slot || loaded.sequence != saved.sequence ||
        loaded.other != ZCAL_ERR_STORE_EMPTY) {
        printf("footprint: store: loaded slot %u sequence %u, saved slot %u sequence %u: FAIL\n",
               (unsigned)loaded.slot, (unsigned)loaded.sequence, (unsigned)saved.slot,
               (unsigned)saved.sequence);
        return 1;
    }
    if (memcmp(&back.camera, &res.camera, sizeof res.camera) != 0) {
        printf("footprint: store: camera loaded differs: FAIL\n");
        return 1;
    }
    printf("footprint: store: record of %u bytes saved to slot %u (sequence %u) and loaded back\n",
           (unsigned)ZCAL_STORE_RECORD_BYTES(FP_BLOB_REAL, FP_UNIT), (unsigned)loaded.slot,
           (unsigned)loaded.sequence);
    return fp_report(&res) ? 0 : 1;
}
