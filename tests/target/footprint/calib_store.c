/*
 * Footprint program "calibrate + power-safe store": the calibration
 * (footprint.h), then the result made a blob (zcal_blob_from_result) and
 * saved with the two-slot store (zcal_store_save) into a small NOR flash
 * kept in RAM, then loaded back (zcal_store_load), as firmware keeps its
 * calibration through power cuts. Exit 0 when the result matches the host
 * reference and the camera loaded equals the one stored.
 *
 * The flash's three callbacks are the program's, not the library's: the
 * flash figure does not count them, and the stack figure of the store's
 * entry points leaves out their frames (zcal_store.h).
 */
#include "footprint.h"
#include "zcal_store.h"

#ifdef ZCAL_REAL_FLOAT
#define FP_BLOB_REAL ZCAL_BLOB_REAL_F32
#else
#define FP_BLOB_REAL ZCAL_BLOB_REAL_F64
#endif

/* A small NOR flash: 8-byte program units, 256-byte erase blocks, two slots
   of the fewest blocks that hold a record of this precision (one block in
   float: 208 bytes). */
#define FP_UNIT 8u
#define FP_ERASE 256u
#define FP_SLOT ZCAL_STORE_ROUND(ZCAL_STORE_RECORD_BYTES(FP_BLOB_REAL, FP_UNIT), FP_ERASE)

/* The flash image and the store's work buffer, named for the RAM figure
   (fp_flash stands for flash the firmware would have anyway; fp_store_work
   is RAM it needs only during a save or a load). */
unsigned char fp_flash[2u * FP_SLOT];
unsigned char fp_store_work[ZCAL_STORE_WORK_BYTES(FP_UNIT)];

/* Nonzero when addr .. addr+len-1 leaves the image. */
static int fp_out(uint32_t addr, uint32_t len)
{
    return addr > sizeof fp_flash || len > sizeof fp_flash - addr;
}

static int fp_read(void *ctx, uint32_t addr, void *dst, uint32_t len)
{
    (void)ctx;
    if (fp_out(addr, len)) {
        return -1;
    }
    memcpy(dst, &fp_flash[addr], len);
    return 0;
}

/* NOR programming only clears bits. */
static int fp_program(void *ctx, uint32_t addr, const void *src, uint32_t len)
{
    const unsigned char *s = (const unsigned char *)src;
    uint32_t k;
    (void)ctx;
    if (fp_out(addr, len) || addr % FP_UNIT != 0u || len % FP_UNIT != 0u) {
        return -1;
    }
    for (k = 0; k < len; ++k) {
        fp_flash[addr + k] &= s[k];
    }
    return 0;
}

/* NOR erasing sets every bit of the block. */
static int fp_erase(void *ctx, uint32_t addr)
{
    (void)ctx;
    if (fp_out(addr, FP_ERASE) || addr % FP_ERASE != 0u) {
        return -1;
    }
    memset(&fp_flash[addr], 0xFF, FP_ERASE);
    return 0;
}

int main(void)
{
    zcal_flash flash;
    zcal_options opt;
    zcal_result res;
    zcal_blob_calib blob, back;
    zcal_store_info saved, loaded;
    zcal_status st;
    if (fp_calibrate(&opt, &res) != ZCAL_OK) {
        return 1;
    }
    memset(&flash, 0, sizeof flash);
    flash.read = fp_read;
    flash.program = fp_program;
    flash.erase = fp_erase;
    flash.erase_bytes = FP_ERASE;
    flash.unit_bytes = FP_UNIT;
    flash.slot_addr[0] = 0;
    flash.slot_addr[1] = FP_SLOT;
    flash.slot_bytes = FP_SLOT;
    memset(fp_flash, 0xFF, sizeof fp_flash); /* as a part leaves the factory: erased */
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
