/**
 * @file zcal_store.h
 * @brief Power-safe storage of a calibration: two slots of NOR flash, a blob in each.
 *
 * The store keeps a zcal blob (zcal_blob.h) in one of two slots of flash the
 * caller describes (zcal_flash: read, program and erase callbacks, the erase
 * block and program unit sizes, where the slots are). Each save writes a
 * complete record into the slot that does not hold the newest valid record,
 * and marks it valid last, with a commit area programmed only after the rest
 * has been read back and found exact; loading returns the newest record that
 * verifies and says which slot it came from. Power lost at any moment of a
 * save therefore leaves either the calibration before it or the new one,
 * never neither and never a mix (tests/test_store.c cuts power at every
 * operation, every programmed byte and inside every erase to show it).
 * No heap, no static state: the caller gives a work buffer of
 * ZCAL_STORE_WORK_BYTES(unit) bytes to each call.
 *
 * Flash model (NOR): erasing a block sets every bit of it to 1 (bytes read
 * 0xFF); programming can only clear bits, in whole program units at
 * unit-aligned addresses, each unit programmed once after an erase.
 *
 * A record, store format version 1, little-endian, U the program unit and L
 * the payload length:
 *
 * | offset  | size | field                                                   |
 * |--------:|-----:|---------------------------------------------------------|
 * |       0 |    4 | magic, bytes 'Z' 'C' 'S' 'R' (u32 0x5253435A)           |
 * |       4 |    2 | store format version, u16 = 1                           |
 * |       6 |    2 | program unit U the record was written with, u16, bytes  |
 * |       8 |    4 | sequence number, u32                                    |
 * |      12 |    4 | payload length L, u32 (the blob's size, <= 264)         |
 * |      16 |    4 | CRC-32 of the payload (bytes 24 .. 24+L-1), u32         |
 * |      20 |    4 | CRC-32 of bytes 0 .. 19 (the header), u32               |
 * |      24 |    L | payload: a zcal blob (zcal_blob_write())                |
 * |    24+L |      | zero bytes up to M = 24+L rounded up to a multiple of U |
 * |       M |    4 | commit word, bytes 'Z' 'C' 'O' 'K' (u32 0x4B4F435A)     |
 * |     M+4 |    4 | the header CRC again (bytes 20 .. 23), u32              |
 * |     M+8 |      | zero bytes up to M + C, C = 8 rounded up to U           |
 *
 * The record is M + C bytes: ZCAL_STORE_RECORD_BYTES(). CRC-32 is
 * zcal_crc32() (zlib's). A slot holds a valid record when its header CRC
 * matches, the magic, version and unit are these and the configured unit,
 * the record fits the slot, the payload CRC matches, every padding byte is
 * zero, the commit area is exactly as above, and zcal_blob_read() accepts the
 * payload. A slot whose first 24 bytes all read 0xFF is empty; any other
 * slot without a valid record is corrupt.
 *
 * Sequence numbers: each save writes the newest valid record's number plus 1
 * (modulo 2^32), or 1 when no slot is valid. Of two valid records, a is newer
 * than b when (uint32_t)(a - b) is in 1 .. 2^31 - 1 (serial-number
 * arithmetic, so 0 is newer than 0xFFFFFFFF); when neither is newer (equal,
 * or exactly 2^31 apart: never written by the store) slot 0 counts as newer.
 *
 * A save, in order: the caller's arguments and geometry checked and the blob
 * made (nothing read or written before); both slots read and judged; the
 * target slot (the one not holding the newest valid record: slot 0 when
 * neither is valid) erased, block by block over the record's length, and read
 * back blank; bytes 0 .. M-1 programmed and read back exact; the commit area
 * programmed and read back exact. A cut or failure before the commit area is
 * whole leaves the target slot invalid and the other slot as it was.
 *
 * The callbacks are the library's only indirect calls. A store entry point's
 * stack is the library's frames (FIRMWARE.md) plus the deepest of the
 * caller's callbacks.
 */
#ifndef ZCAL_STORE_H
#define ZCAL_STORE_H

#include "zcal_blob.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Store format version written and read. */
#define ZCAL_STORE_VERSION 1u
/** Record magic, the bytes 'Z' 'C' 'S' 'R' read as a little-endian u32. */
#define ZCAL_STORE_MAGIC 0x5253435Au
/** Commit word, the bytes 'Z' 'C' 'O' 'K' read as a little-endian u32. */
#define ZCAL_STORE_COMMIT 0x4B4F435Au
/** Bytes of the record header. */
#define ZCAL_STORE_HEADER_BYTES 24u
/** Bytes of the commit area before rounding up to the program unit. */
#define ZCAL_STORE_COMMIT_BYTES 8u
/** Largest program unit, bytes (units are powers of two from 1). */
#define ZCAL_STORE_MAX_UNIT 4096u
/** n rounded up to a multiple of the program unit u (a power of two); a constant expression. */
#define ZCAL_STORE_ROUND(n, u) ((((size_t)(n) + (size_t)(u)) - 1u) / (size_t)(u) * (size_t)(u))
/** Bytes of a record holding a blob of real format r (ZCAL_BLOB_REAL_F32 or _F64), program
 *  unit u: 208 (binary32) or 296 (binary64) bytes for u = 8; a constant expression. */
#define ZCAL_STORE_RECORD_BYTES(r, u)                                                           \
    (ZCAL_STORE_ROUND(ZCAL_STORE_HEADER_BYTES + ZCAL_BLOB_BYTES(r), (u)) +                      \
     ZCAL_STORE_ROUND(ZCAL_STORE_COMMIT_BYTES, (u)))
/** Work buffer of zcal_store_save() and zcal_store_load() for program unit u: the largest
 *  record (binary64). `static unsigned char work[ZCAL_STORE_WORK_BYTES(8)];` is 296 bytes. */
#define ZCAL_STORE_WORK_BYTES(u) ZCAL_STORE_RECORD_BYTES(ZCAL_BLOB_REAL_F64, (u))

/** Copy len bytes of flash at addr into dst. Any address and length within a slot.
 *  Returns 0 on success, anything else on failure (the call then fails with ZCAL_ERR_FLASH_IO). */
typedef int (*zcal_flash_read_fn)(void *ctx, uint32_t addr, void *dst, uint32_t len);
/** Program len bytes from src at addr: addr a multiple of the program unit, len a whole number of
 *  units (possibly several; split it if the device cannot cross its page boundaries), within one
 *  slot, every unit erased before. Returns 0 on success. */
typedef int (*zcal_flash_program_fn)(void *ctx, uint32_t addr, const void *src, uint32_t len);
/** Erase the one erase block that starts at addr (a multiple of the erase block size): every bit
 *  to 1. Returns 0 on success. */
typedef int (*zcal_flash_erase_fn)(void *ctx, uint32_t addr);

/** The caller's flash: callbacks, geometry and the two slots. */
typedef struct zcal_flash {
    void *ctx;                     /**< passed to every callback as given */
    zcal_flash_read_fn read;       /**< required */
    zcal_flash_program_fn program; /**< required */
    zcal_flash_erase_fn erase;     /**< required */
    uint32_t erase_bytes;          /**< erase block, bytes: a multiple of unit_bytes */
    uint32_t unit_bytes;           /**< program unit, bytes: a power of two, 1 .. ZCAL_STORE_MAX_UNIT */
    uint32_t slot_addr[2];         /**< first address of each slot: multiples of erase_bytes,
                                        the slots disjoint, each inside the 32-bit address space */
    uint32_t slot_bytes;           /**< bytes of each slot: whole erase blocks, at least
                                        ZCAL_STORE_RECORD_BYTES(ZCAL_BLOB_REAL_F32, unit_bytes) */
} zcal_flash;

/** Which record a call read or wrote. */
typedef struct zcal_store_info {
    uint32_t slot;     /**< 0 or 1 */
    uint32_t sequence; /**< the record's sequence number */
    zcal_status other; /**< the other slot: ZCAL_OK (a valid, older record), ZCAL_ERR_STORE_EMPTY
                            or ZCAL_ERR_STORE_CORRUPT; for a save, as it was (it is not written) */
} zcal_store_info;

/**
 * @brief Save a calibration into the slot that does not hold the newest valid record.
 *
 * The steps and what a failure or a power cut leaves are in the file comment:
 * on any failure the other slot is untouched and the newest valid record is
 * what it was; the target slot may hold an uncommitted (invalid) record.
 * @param[in]  flash        the flash and its slots
 * @param[in]  calib        calibration (the rules of zcal_blob_write())
 * @param[in]  real_format  ZCAL_BLOB_REAL_F32 or ZCAL_BLOB_REAL_F64
 * @param[in]  work         work buffer, any alignment, contents ignored
 * @param[in]  work_bytes   at least ZCAL_STORE_WORK_BYTES(flash->unit_bytes)
 * @param[out] info         the slot written, its sequence number and the other slot's state,
 *                          or NULL; written only on success
 * @return ZCAL_OK; ZCAL_ERR_NULL (flash, a callback, calib or work); ZCAL_ERR_ARG (unknown real
 *         format, or calib outside the blob's content rules); ZCAL_ERR_NONFINITE (a stored real
 *         of calib is NaN or infinite); ZCAL_ERR_FLASH_GEOMETRY (the zcal_flash rules broken, or
 *         a slot too small for a record of this format); ZCAL_ERR_WORKSPACE_TOO_SMALL;
 *         ZCAL_ERR_FLASH_IO (a callback failed); ZCAL_ERR_FLASH_VERIFY (the slot did not read
 *         back blank after the erase, or as programmed: worn or stuck bits). Every status but
 *         FLASH_IO and FLASH_VERIFY is returned before any callback is called.
 */
ZCAL_NODISCARD zcal_status zcal_store_save(const zcal_flash *flash, const zcal_blob_calib *calib,
                                           uint32_t real_format, void *work, size_t work_bytes,
                                           zcal_store_info *info);

/**
 * @brief Load the newest valid calibration of the two slots.
 *
 * Reads both slots; only reads (no callback but read is called).
 * @param[in]  flash       the flash and its slots
 * @param[in]  work        work buffer, any alignment, contents ignored
 * @param[in]  work_bytes  at least ZCAL_STORE_WORK_BYTES(flash->unit_bytes)
 * @param[out] out         the calibration, written only on success
 * @param[out] info        the slot it came from, its sequence number and the other slot's
 *                         state, or NULL; written only on success
 * @return ZCAL_OK; ZCAL_ERR_NULL (flash, a callback, work or out); ZCAL_ERR_FLASH_GEOMETRY;
 *         ZCAL_ERR_WORKSPACE_TOO_SMALL; ZCAL_ERR_FLASH_IO (a read failed: nothing is returned
 *         even if the other slot is valid); ZCAL_ERR_STORE_EMPTY (both slots empty: nothing
 *         was ever saved); ZCAL_ERR_STORE_CORRUPT (no valid record, and a slot is not empty:
 *         an interrupted first save, or damaged flash).
 */
ZCAL_NODISCARD zcal_status zcal_store_load(const zcal_flash *flash, void *work, size_t work_bytes,
                                           zcal_blob_calib *out, zcal_store_info *info);

#ifdef __cplusplus
}
#endif

#endif /* ZCAL_STORE_H */
