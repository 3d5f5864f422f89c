/* ramflash.h - a NOR flash kept in RAM, for the target programs that save a
 * calibration through the store (zcal_store.h): the end-to-end run and the
 * footprint program calib_store.
 *
 * NOR semantics: an erase sets every bit of one ZT_RAMFLASH_ERASE-byte block,
 * a program can only clear bits (new byte = old & data), in whole
 * ZT_RAMFLASH_UNIT-byte units at unit-aligned addresses. Any access outside
 * the image, or misaligned, fails (-1). The callbacks are the firmware's
 * side of the store: not library code, so not in its flash or stack figures.
 */
#ifndef ZT_RAMFLASH_H
#define ZT_RAMFLASH_H

#include <stdint.h>
#include <string.h>

#include "zcal_store.h"

#define ZT_RAMFLASH_UNIT 8u
#define ZT_RAMFLASH_ERASE 256u

/* The image: the callbacks' ctx. */
typedef struct zt_ramflash {
    unsigned char *bytes;
    uint32_t size;
} zt_ramflash;

/* Nonzero when addr .. addr+len-1 leaves the image. */
static int zt_ramflash_out(const zt_ramflash *r, uint32_t addr, uint32_t len)
{
    return addr > r->size || len > r->size - addr;
}

static int zt_ramflash_read(void *ctx, uint32_t addr, void *dst, uint32_t len)
{
    const zt_ramflash *r = (const zt_ramflash *)ctx;
    if (zt_ramflash_out(r, addr, len)) {
        return -1;
    }
    memcpy(dst, &r->bytes[addr], len);
    return 0;
}

static int zt_ramflash_program(void *ctx, uint32_t addr, const void *src, uint32_t len)
{
    const zt_ramflash *r = (const zt_ramflash *)ctx;
    const unsigned char *s = (const unsigned char *)src;
    uint32_t k;
    if (zt_ramflash_out(r, addr, len) || addr % ZT_RAMFLASH_UNIT != 0u || len % ZT_RAMFLASH_UNIT != 0u) {
        return -1;
    }
    for (k = 0; k < len; ++k) {
        r->bytes[addr + k] &= s[k];
    }
    return 0;
}

static int zt_ramflash_erase(void *ctx, uint32_t addr)
{
    const zt_ramflash *r = (const zt_ramflash *)ctx;
    if (zt_ramflash_out(r, addr, ZT_RAMFLASH_ERASE) || addr % ZT_RAMFLASH_ERASE != 0u) {
        return -1;
    }
    memset(&r->bytes[addr], 0xFF, ZT_RAMFLASH_ERASE);
    return 0;
}

/* The store's view of an image of two slots of slot_bytes each (whole erase
 * blocks), erased as a part leaves the factory. */
static void zt_ramflash_init(zcal_flash *f, zt_ramflash *r, unsigned char *bytes, uint32_t slot_bytes)
{
    r->bytes = bytes;
    r->size = 2u * slot_bytes;
    memset(bytes, 0xFF, r->size);
    memset(f, 0, sizeof *f);
    f->ctx = r;
    f->read = zt_ramflash_read;
    f->program = zt_ramflash_program;
    f->erase = zt_ramflash_erase;
    f->erase_bytes = ZT_RAMFLASH_ERASE;
    f->unit_bytes = ZT_RAMFLASH_UNIT;
    f->slot_addr[0] = 0;
    f->slot_addr[1] = slot_bytes;
    f->slot_bytes = slot_bytes;
}

#endif /* ZT_RAMFLASH_H */
