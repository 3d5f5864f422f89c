/* store.c - power-safe storage of a calibration in two slots of NOR flash
 * (the record layout, the rules and the order of a save are the file comment
 * of include/zcal_store.h).
 *
 * Why a save survives a cut anywhere: it writes only the slot that does not
 * hold the newest valid record, and a record counts only once its commit
 * area is exact, which is programmed last, after the rest was read back
 * exact. Until then the slot is invalid (a commit area that is erased or
 * partly programmed is not the commit word, and an erase or program left
 * half done breaks a CRC or the padding); the other slot is never touched.
 * So a load finds the previous newest record, or the new one once it is
 * committed, and nothing in between.
 *
 * Flash access goes through the caller's three callbacks, the only indirect
 * calls in the library (the stack checks allow them in this file alone).
 * Read-back comparisons go through a small chunk on the stack; the record
 * image lives in the caller's work buffer.
 */
#include "zcal_store.h"

#include <string.h>

#include "zcal_math.h"

/* Offsets of the header fields (zcal_store.h). The version (u16) and the
 * unit (u16, at 6) are read and written as one u32, version | unit << 16. */
#define STORE_OFF_MAGIC 0u
#define STORE_OFF_VERSION 4u
#define STORE_OFF_SEQ 8u
#define STORE_OFF_LEN 12u
#define STORE_OFF_PCRC 16u
#define STORE_OFF_HCRC 20u
/* Bytes of flash compared per read when checking what was written. */
#define STORE_CHUNK 32u
/* The value of an erased byte. */
#define STORE_ERASED 0xFFu

/* The little-endian u32 at b[off]. */
static uint32_t store_get32(const unsigned char *b, uint32_t off)
{
    return (uint32_t)b[off] | ((uint32_t)b[off + 1u] << 8) | ((uint32_t)b[off + 2u] << 16) |
           ((uint32_t)b[off + 3u] << 24);
}

/* Store v at b[off], little-endian. */
static void store_put32(unsigned char *b, uint32_t off, uint32_t v)
{
    uint32_t i;
    for (i = 0; i < 4u; ++i) {
        b[off + i] = (unsigned char)((v >> (8u * i)) & 0xFFu);
    }
}

/* n rounded up to a multiple of the power of two u (n, u small: no wrap). */
static uint32_t store_round(uint32_t n, uint32_t u)
{
    return (n + (u - 1u)) & ~(u - 1u);
}

/* Offset of the commit area of a record with an L-byte payload. */
static uint32_t store_commit_at(uint32_t len, uint32_t unit)
{
    return store_round(ZCAL_STORE_HEADER_BYTES + len, unit);
}

/* Bytes of a record with an L-byte payload. */
static uint32_t store_record_bytes(uint32_t len, uint32_t unit)
{
    return store_commit_at(len, unit) + store_round(ZCAL_STORE_COMMIT_BYTES, unit);
}

/* a newer than b in serial-number arithmetic: a - b in 1 .. 2^31 - 1. */
static int store_newer(uint32_t a, uint32_t b)
{
    const uint32_t d = a - b;
    return (d != 0u) && (d < 0x80000000u);
}

/* The callbacks; a non-zero return is ZCAL_ERR_FLASH_IO. */
static zcal_status store_read(const zcal_flash *f, uint32_t addr, unsigned char *dst, uint32_t len)
{
    return (f->read(f->ctx, addr, dst, len) == 0) ? ZCAL_OK : ZCAL_ERR_FLASH_IO;
}

static zcal_status store_program(const zcal_flash *f, uint32_t addr, const unsigned char *src,
                                 uint32_t len)
{
    return (f->program(f->ctx, addr, src, len) == 0) ? ZCAL_OK : ZCAL_ERR_FLASH_IO;
}

static zcal_status store_erase(const zcal_flash *f, uint32_t addr)
{
    return (f->erase(f->ctx, addr) == 0) ? ZCAL_OK : ZCAL_ERR_FLASH_IO;
}

/* The descriptor's rules (zcal_store.h), and a slot that holds a record of an
 * L-byte payload; NULL callbacks are ZCAL_ERR_NULL. */
static zcal_status store_check_flash(const zcal_flash *f, uint32_t len)
{
    const uint32_t u = f->unit_bytes;
    const uint32_t e = f->erase_bytes;
    const uint32_t s = f->slot_bytes;
    uint32_t i;
    uint32_t gap;

    if ((f->read == NULL) || (f->program == NULL) || (f->erase == NULL)) {
        return ZCAL_ERR_NULL;
    }
    if ((u == 0u) || (u > ZCAL_STORE_MAX_UNIT) || ((u & (u - 1u)) != 0u)) {
        return ZCAL_ERR_FLASH_GEOMETRY;
    }
    if ((e == 0u) || ((e % u) != 0u) || (s == 0u) || ((s % e) != 0u)) {
        return ZCAL_ERR_FLASH_GEOMETRY;
    }
    if (s < store_record_bytes(len, u)) {
        return ZCAL_ERR_FLASH_GEOMETRY;
    }
    for (i = 0; i < 2u; ++i) {
        /* aligned, and the last byte addr + s - 1 within 2^32 - 1 */
        if (((f->slot_addr[i] % e) != 0u) || (f->slot_addr[i] > (0xFFFFFFFFu - (s - 1u)))) {
            return ZCAL_ERR_FLASH_GEOMETRY;
        }
    }
    gap = (f->slot_addr[0] >= f->slot_addr[1]) ? (f->slot_addr[0] - f->slot_addr[1])
                                                : (f->slot_addr[1] - f->slot_addr[0]);
    return (gap < s) ? ZCAL_ERR_FLASH_GEOMETRY : ZCAL_OK;
}

/* Compare len bytes of flash at addr with want (NULL: erased), a chunk at a
 * time; ZCAL_ERR_FLASH_VERIFY at the first difference. */
static zcal_status store_verify(const zcal_flash *f, uint32_t addr, const unsigned char *want,
                                uint32_t len)
{
    unsigned char chunk[STORE_CHUNK];
    uint32_t done;
    zcal_status st = ZCAL_OK;

    for (done = 0; (done < len) && (st == ZCAL_OK); done += STORE_CHUNK) {
        uint32_t n = len - done;
        uint32_t i;
        if (n > STORE_CHUNK) {
            n = STORE_CHUNK;
        }
        st = store_read(f, addr + done, chunk, n);
        for (i = 0; (i < n) && (st == ZCAL_OK); ++i) {
            const unsigned char w = (want != NULL) ? want[done + i] : STORE_ERASED;
            if (chunk[i] != w) {
                st = ZCAL_ERR_FLASH_VERIFY;
            }
        }
    }
    return st;
}

/* 1 when the n bytes at b all equal v. */
static int store_all(const unsigned char *b, uint32_t n, unsigned char v)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        if (b[i] != v) {
            return 0;
        }
    }
    return 1;
}

/* The header at w (already read) describes a record this flash can hold:
 * its CRC, magic, version, unit and a length that fits the slot. */
static int store_header_ok(const zcal_flash *f, const unsigned char *w)
{
    const uint32_t len = store_get32(w, STORE_OFF_LEN);
    const uint32_t vu = store_get32(w, STORE_OFF_VERSION);

    if (zcal_crc32(0u, w, STORE_OFF_HCRC) != store_get32(w, STORE_OFF_HCRC)) {
        return 0;
    }
    if ((store_get32(w, STORE_OFF_MAGIC) != ZCAL_STORE_MAGIC) ||
        (vu != (ZCAL_STORE_VERSION | (f->unit_bytes << 16)))) {
        return 0;
    }
    return (len <= ZCAL_BLOB_MAX_BYTES) && (store_record_bytes(len, f->unit_bytes) <= f->slot_bytes);
}

/* The record after the header (all of it at w): payload CRC, zero padding,
 * the commit area exact. */
static int store_body_ok(const unsigned char *w, uint32_t unit)
{
    const uint32_t len = store_get32(w, STORE_OFF_LEN);
    const uint32_t pay_end = ZCAL_STORE_HEADER_BYTES + len;
    const uint32_t c = store_commit_at(len, unit);
    const uint32_t end = store_record_bytes(len, unit);

    if (zcal_crc32(0u, &w[ZCAL_STORE_HEADER_BYTES], len) != store_get32(w, STORE_OFF_PCRC)) {
        return 0;
    }
    if ((store_all(&w[pay_end], c - pay_end, 0u) == 0) ||
        (store_get32(w, c) != ZCAL_STORE_COMMIT) ||
        (store_get32(w, c + 4u) != store_get32(w, STORE_OFF_HCRC))) {
        return 0;
    }
    return store_all(&w[c + ZCAL_STORE_COMMIT_BYTES], end - (c + ZCAL_STORE_COMMIT_BYTES), 0u);
}

/* Read slot s into w and judge it: ZCAL_OK with its sequence number and the
 * calibration in *c (written only then), ZCAL_ERR_STORE_EMPTY,
 * ZCAL_ERR_STORE_CORRUPT, or ZCAL_ERR_FLASH_IO. */
static zcal_status store_slot(const zcal_flash *f, uint32_t s, unsigned char *w,
                              zcal_blob_calib *c, uint32_t *seq)
{
    const uint32_t a = f->slot_addr[s];
    uint32_t len;
    zcal_status st = store_read(f, a, w, ZCAL_STORE_HEADER_BYTES);

    if (st != ZCAL_OK) {
        return st;
    }
    if (store_all(w, ZCAL_STORE_HEADER_BYTES, STORE_ERASED) != 0) {
        return ZCAL_ERR_STORE_EMPTY;
    }
    if (store_header_ok(f, w) == 0) {
        return ZCAL_ERR_STORE_CORRUPT;
    }
    len = store_get32(w, STORE_OFF_LEN);
    st = store_read(f, a + ZCAL_STORE_HEADER_BYTES, &w[ZCAL_STORE_HEADER_BYTES],
                    store_record_bytes(len, f->unit_bytes) - ZCAL_STORE_HEADER_BYTES);
    if (st != ZCAL_OK) {
        return st;
    }
    if ((store_body_ok(w, f->unit_bytes) == 0) ||
        (zcal_blob_read(&w[ZCAL_STORE_HEADER_BYTES], len, c) != ZCAL_OK)) {
        return ZCAL_ERR_STORE_CORRUPT;
    }
    *seq = store_get32(w, STORE_OFF_SEQ);
    return ZCAL_OK;
}

/* What both slots hold. */
typedef struct store_scan_result {
    zcal_status verdict[2]; /* ZCAL_OK, ZCAL_ERR_STORE_EMPTY or ZCAL_ERR_STORE_CORRUPT */
    uint32_t seq[2];        /* of a valid slot */
    int newest;             /* the newest valid slot, -1 when none is */
} store_scan_result;

/* Judge both slots, reading each into w. With out, the newest valid slot's
 * calibration goes to *out (written only when a slot is valid); tmp is
 * scratch for slot 0's. ZCAL_OK, or ZCAL_ERR_FLASH_IO from a read. */
static zcal_status store_scan(const zcal_flash *f, unsigned char *w, zcal_blob_calib *tmp,
                              zcal_blob_calib *out, store_scan_result *r)
{
    zcal_blob_calib *const second = (out != NULL) ? out : tmp;
    uint32_t s;

    r->seq[0] = 0u;
    r->seq[1] = 0u;
    r->verdict[0] = store_slot(f, 0u, w, tmp, &r->seq[0]);
    if (r->verdict[0] == ZCAL_ERR_FLASH_IO) {
        return ZCAL_ERR_FLASH_IO;
    }
    /* slot 1 straight into *out: if it is the one returned, no copy */
    r->verdict[1] = store_slot(f, 1u, w, second, &r->seq[1]);
    if (r->verdict[1] == ZCAL_ERR_FLASH_IO) {
        return ZCAL_ERR_FLASH_IO;
    }
    r->newest = -1;
    for (s = 0; s < 2u; ++s) {
        if ((r->verdict[s] == ZCAL_OK) &&
            ((r->newest < 0) || store_newer(r->seq[s], r->seq[r->newest]))) {
            r->newest = (int)s;
        }
    }
    if ((r->newest == 0) && (out != NULL)) {
        *out = *tmp;
    }
    return ZCAL_OK;
}

/* The arguments every store call shares: NULLs, geometry for a payload of
 * len bytes, the work buffer. */
static zcal_status store_check_args(const zcal_flash *f, const void *work, size_t work_bytes,
                                    uint32_t len)
{
    zcal_status st;

    if ((f == NULL) || (work == NULL)) {
        return ZCAL_ERR_NULL;
    }
    st = store_check_flash(f, len);
    if (st != ZCAL_OK) {
        return st;
    }
    if (work_bytes < (size_t)store_record_bytes(ZCAL_BLOB_MAX_BYTES, f->unit_bytes)) {
        return ZCAL_ERR_WORKSPACE_TOO_SMALL;
    }
    return ZCAL_OK;
}

/* The record image of the len-byte blob already at w + 24: header, padding,
 * commit area. */
static void store_build(unsigned char *w, uint32_t len, uint32_t unit, uint32_t seq)
{
    const uint32_t c = store_commit_at(len, unit);
    const uint32_t end = store_record_bytes(len, unit);
    uint32_t hcrc;

    store_put32(w, STORE_OFF_MAGIC, ZCAL_STORE_MAGIC);
    store_put32(w, STORE_OFF_VERSION, ZCAL_STORE_VERSION | (unit << 16));
    store_put32(w, STORE_OFF_SEQ, seq);
    store_put32(w, STORE_OFF_LEN, len);
    store_put32(w, STORE_OFF_PCRC, zcal_crc32(0u, &w[ZCAL_STORE_HEADER_BYTES], len));
    hcrc = zcal_crc32(0u, w, STORE_OFF_HCRC);
    store_put32(w, STORE_OFF_HCRC, hcrc);
    (void)memset(&w[ZCAL_STORE_HEADER_BYTES + len], 0, c - (ZCAL_STORE_HEADER_BYTES + len));
    (void)memset(&w[c], 0, end - c);
    store_put32(w, c, ZCAL_STORE_COMMIT);
    store_put32(w, c + 4u, hcrc);
}

/* Write the record image at w (payload len bytes) into slot s: erase the
 * blocks it covers, check them blank, program and check everything before
 * the commit area, then the commit area. */
static zcal_status store_write_slot(const zcal_flash *f, uint32_t s, const unsigned char *w,
                                    uint32_t len)
{
    const uint32_t a = f->slot_addr[s];
    const uint32_t c = store_commit_at(len, f->unit_bytes);
    const uint32_t end = store_record_bytes(len, f->unit_bytes);
    uint32_t off;
    zcal_status st = ZCAL_OK;

    /* end <= slot_bytes, a whole number of blocks: the loop stays in the slot */
    for (off = 0; (off < end) && (st == ZCAL_OK); off += f->erase_bytes) {
        st = store_erase(f, a + off);
    }
    if (st == ZCAL_OK) {
        st = store_verify(f, a, NULL, end);
    }
    if (st == ZCAL_OK) {
        st = store_program(f, a, w, c);
    }
    if (st == ZCAL_OK) {
        st = store_verify(f, a, w, c);
    }
    if (st == ZCAL_OK) {
        st = store_program(f, a + c, &w[c], end - c);
    }
    if (st == ZCAL_OK) {
        st = store_verify(f, a + c, &w[c], end - c);
    }
    return st;
}

/* Which slot a save writes and with which number: the one not holding the
 * newest valid record (slot 0 when none is valid), numbered one past it (1
 * when none). On its own so that its scratch record is off the stack while
 * the blob is written. */
static ZCAL_NOINLINE zcal_status store_target(const zcal_flash *f, unsigned char *w,
                                              zcal_store_info *t)
{
    zcal_blob_calib tmp;
    store_scan_result r;
    const zcal_status st = store_scan(f, w, &tmp, NULL, &r);

    if (st != ZCAL_OK) {
        return st;
    }
    t->slot = 0u;
    t->sequence = 1u;
    if (r.newest >= 0) {
        t->sequence = r.seq[r.newest] + 1u;
    }
    if (r.newest == 0) {
        t->slot = 1u;
    }
    t->other = r.verdict[1u - t->slot];
    return ZCAL_OK;
}

zcal_status zcal_store_save(const zcal_flash *flash, const zcal_blob_calib *calib,
                            uint32_t real_format, void *work, size_t work_bytes,
                            zcal_store_info *info)
{
    unsigned char *const w = (unsigned char *)work;
    const uint32_t len = (uint32_t)zcal_blob_size(real_format);
    zcal_store_info t;
    zcal_status st;

    if ((flash == NULL) || (calib == NULL) || (work == NULL)) {
        return ZCAL_ERR_NULL;
    }
    if (len == 0u) {
        return ZCAL_ERR_ARG;
    }
    st = store_check_args(flash, work, work_bytes, len);
    if (st == ZCAL_OK) {
        /* the calibration's checks, before any flash access */
        st = zcal_blob_write(calib, real_format, &w[ZCAL_STORE_HEADER_BYTES],
                             work_bytes - ZCAL_STORE_HEADER_BYTES, NULL);
    }
    if (st == ZCAL_OK) {
        st = store_target(flash, w, &t);
    }
    if (st == ZCAL_OK) {
        /* the scan read records into w: write the blob again (same bytes) */
        st = zcal_blob_write(calib, real_format, &w[ZCAL_STORE_HEADER_BYTES],
                             work_bytes - ZCAL_STORE_HEADER_BYTES, NULL);
    }
    if (st == ZCAL_OK) {
        store_build(w, len, flash->unit_bytes, t.sequence);
        st = store_write_slot(flash, t.slot, w, len);
    }
    if ((st == ZCAL_OK) && (info != NULL)) {
        *info = t;
    }
    return st;
}

zcal_status zcal_store_load(const zcal_flash *flash, void *work, size_t work_bytes,
                            zcal_blob_calib *out, zcal_store_info *info)
{
    zcal_blob_calib tmp;
    store_scan_result r;
    zcal_status st;
    uint32_t s;

    if (out == NULL) {
        return ZCAL_ERR_NULL;
    }
    /* any slot must hold at least the smallest record written */
    st = store_check_args(flash, work, work_bytes, (uint32_t)ZCAL_BLOB_BYTES(ZCAL_BLOB_REAL_F32));
    if (st == ZCAL_OK) {
        st = store_scan(flash, (unsigned char *)work, &tmp, out, &r);
    }
    if (st != ZCAL_OK) {
        return st;
    }
    if (r.newest < 0) {
        return ((r.verdict[0] == ZCAL_ERR_STORE_EMPTY) && (r.verdict[1] == ZCAL_ERR_STORE_EMPTY))
                   ? ZCAL_ERR_STORE_EMPTY
                   : ZCAL_ERR_STORE_CORRUPT;
    }
    s = (uint32_t)r.newest;
    if (info != NULL) {
        info->slot = s;
        info->sequence = r.seq[s];
        info->other = r.verdict[1u - s];
    }
    return ZCAL_OK;
}
