/**
 * @file zcal_blob.h
 * @brief Stored calibration: a fixed, versioned, checksummed byte layout for flash.
 *
 * A blob is a little-endian byte string of a fixed length that depends only
 * on the real format chosen by the writer (binary32 or binary64), never on
 * the precision zcal was built with: a float build and a double build write
 * the same bytes for the same values and format, and each reads what the
 * other wrote. The layout of version 2, the one written, byte by byte:
 *
 * | offset | size | field                                                    |
 * |-------:|-----:|----------------------------------------------------------|
 * |      0 |    4 | magic, bytes 'Z' 'C' 'A' 'L' (u32 0x4C41435A)            |
 * |      4 |    2 | format version, u16 = 2                                  |
 * |      6 |    2 | real format, u16: 4 = IEEE-754 binary32, 8 = binary64    |
 * |      8 |    4 | total size in bytes, u32 (172 or 264), CRC included      |
 * |     12 |    4 | image width, u32, pixels, > 0                            |
 * |     16 |    4 | image height, u32, pixels, > 0                           |
 * |     20 |    4 | distortion model, u32 (zcal_dist_model: 0 1 2 4 5)       |
 * |     24 |    4 | flags, u32 (ZCAL_FLAG_* of the solve, bits 0..5 only)    |
 * |     28 |    4 | init kind, u32 (zcal_init_kind 1..5)                     |
 * |     32 |    4 | stop reason, u32 (zcal_stop_reason 0..6)                 |
 * |     36 |    4 | LM iterations, u32, <= ZCAL_LM_HARD_MAX_ITER             |
 * |     40 |    4 | points used, u32                                         |
 * |     44 |    4 | outliers, u32                                            |
 * |     48 |    4 | views used, u32                                          |
 * |     52 |    4 | views rejected, u32                                      |
 * |     56 |   16 | tag[4], u32 each, caller-defined (serial, date, station) |
 * |     72 |  10R | camera: fx fy cx cy skew k1 k2 p1 p2 k3                  |
 * |  72+10R|  10R | standard deviations, same order                          |
 * |  72+20R|    R | rms, pixels                                              |
 * |  72+21R|    R | sigma, pixels                                            |
 * |  72+22R|    R | camera valid_radius, normalised, >= 0 (0 = not limited)  |
 * |  72+23R|    4 | result flags, u32 (ZCAL_RESULT_*, bits 0..2 only)        |
 * |  76+23R|    4 | CRC-32 of bytes 0 .. 76+23R-1, u32                       |
 *
 * R is the real format (4 or 8). Blob sizes: 172 bytes (binary32), 264
 * bytes (binary64). The CRC is zlib's CRC-32 (reflected polynomial
 * 0xEDB88320, initial value and final xor 0xFFFFFFFF). The standard
 * deviation of valid_radius is not stored.
 *
 * Version 1 (still read, no longer written) is the same up to sigma and then
 * ends: version field 1, size 164 (binary32) or 252 (binary64), init kind
 * 1..3, and at 72+22R the CRC-32 of bytes 0 .. 72+22R-1. It has no valid
 * radius and no result flags; the reader gives camera.valid_radius = 0 (not
 * limited), result_flags = 0 and std.valid_radius = 0.
 *
 * Real conversion rule: reals are stored as IEEE-754 bit patterns. Writing
 * binary64 from a float build and reading binary32 into a double build are
 * exact. Writing binary32 from a double build and reading binary64 into a
 * float build round to nearest, ties to even (the IEEE-754 default, done in
 * integer arithmetic, independent of the FPU's rounding mode); a result that
 * rounds beyond the binary32 range is refused (ZCAL_ERR_ARG on write,
 * ZCAL_ERR_BLOB_CONTENT on read), and one that rounds below the smallest
 * subnormal becomes a signed zero.
 *
 * Content rules (the writer refuses what the reader would refuse, so every
 * written blob reads back): width, height > 0; dist a zcal_dist_model value
 * and every distortion term it does not estimate exactly zero (either sign);
 * flags within ZCAL_BLOB_FLAGS_MASK; init in 1..5 (version 1: 1..3); stop
 * in 0..6; iterations <= ZCAL_LM_HARD_MAX_ITER; every stored real finite;
 * fx, fy > 0; every standard deviation, rms, sigma and valid_radius >= 0;
 * result flags within ZCAL_BLOB_RESULT_FLAGS_MASK.
 */
#ifndef ZCAL_BLOB_H
#define ZCAL_BLOB_H

#include "zcal.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Format version written by this library (it also reads ZCAL_BLOB_VERSION_1). */
#define ZCAL_BLOB_VERSION 2u
/** The first format version: read, never written. */
#define ZCAL_BLOB_VERSION_1 1u
/** Magic, the bytes 'Z' 'C' 'A' 'L' read as a little-endian u32. */
#define ZCAL_BLOB_MAGIC 0x4C41435Au
/** Real format: IEEE-754 binary32 (the value is the width in bytes). */
#define ZCAL_BLOB_REAL_F32 4u
/** Real format: IEEE-754 binary64 (the value is the width in bytes). */
#define ZCAL_BLOB_REAL_F64 8u
/** Number of reals in version 2: camera (10), standard deviations (10), rms,
 *  sigma, the camera's valid_radius. */
#define ZCAL_BLOB_NUM_REALS 23u
/** Number of reals in version 1: camera (10), standard deviations (10), rms, sigma. */
#define ZCAL_BLOB_V1_NUM_REALS 22u
/** Bytes before the first real. */
#define ZCAL_BLOB_HEADER_BYTES 72u
/** Version-2 blob size for real format r (4 or 8): reals, result flags, CRC; a constant expression. */
#define ZCAL_BLOB_BYTES(r) (((ZCAL_BLOB_HEADER_BYTES + (ZCAL_BLOB_NUM_REALS * (size_t)(r))) + 4u) + 4u)
/** Version-1 blob size for real format r (4 or 8): 164 or 252 bytes, a constant expression. */
#define ZCAL_BLOB_V1_BYTES(r) ((ZCAL_BLOB_HEADER_BYTES + (ZCAL_BLOB_V1_NUM_REALS * (size_t)(r))) + 4u)
/** Largest blob (version 2, binary64): 264 bytes. `static uint8_t flash_copy[ZCAL_BLOB_MAX_BYTES];` */
#define ZCAL_BLOB_MAX_BYTES ZCAL_BLOB_BYTES(ZCAL_BLOB_REAL_F64)
/** Flags a blob may carry: ZCAL_FLAG_SKEW .. ZCAL_FLAG_NO_DIST_CHECK. */
#define ZCAL_BLOB_FLAGS_MASK 0x3Fu
/** Result flags a blob may carry: ZCAL_RESULT_WEAK, ZCAL_RESULT_CORNERS_BEYOND_VALID,
 *  ZCAL_RESULT_FOLD_IN_DATA. */
#define ZCAL_BLOB_RESULT_FLAGS_MASK 0x07u
/** Number of caller-defined words. */
#define ZCAL_BLOB_TAGS 4u

/** What a blob holds. */
typedef struct zcal_blob_calib {
    zcal_camera camera;      /**< intrinsics (pixels), distortion (dimensionless) and valid_radius
                                  (0 from a version-1 blob) */
    zcal_camera std;         /**< standard deviation of each parameter, same units (0 where
                                  fixed); std.valid_radius is not stored: ignored by the writer,
                                  0 from the reader */
    zcal_real rms;           /**< RMS reprojection error of the solve, pixels */
    zcal_real sigma;         /**< residual standard deviation sqrt(sum e^2 / (2N - p)), pixels */
    uint32_t image_width;    /**< pixels */
    uint32_t image_height;   /**< pixels */
    zcal_dist_model dist;    /**< distortion terms that were estimated */
    uint32_t flags;          /**< ZCAL_FLAG_* the solve used */
    uint32_t result_flags;   /**< ZCAL_RESULT_* of the solve (0 from a version-1 blob) */
    zcal_init_kind init;     /**< how the intrinsics were initialised */
    zcal_stop_reason stop;   /**< why the refinement stopped */
    uint32_t iterations;     /**< LM iterations */
    uint32_t points_used;    /**< points in the solution */
    uint32_t outliers;       /**< points rejected by robust mode */
    uint32_t views_used;     /**< views in the solution */
    uint32_t views_rejected; /**< views rejected by robust mode */
    uint32_t tag[ZCAL_BLOB_TAGS]; /**< caller-defined, stored as given (e.g. serial, date) */
} zcal_blob_calib;

/**
 * @brief CRC-32 as zlib's crc32(): reflected polynomial 0xEDB88320.
 *
 * Chain calls by passing the previous result; start with 0.
 * zcal_crc32(0, "123456789", 9) == 0xCBF43926.
 * @param[in] crc   previous CRC (0 to start)
 * @param[in] data  bytes, may be NULL only when n == 0
 * @param[in] n     number of bytes
 * @return the updated CRC (crc unchanged when data is NULL).
 */
uint32_t zcal_crc32(uint32_t crc, const void *data, size_t n);

/**
 * @brief Size of a blob in a real format.
 * @param[in] real_format ZCAL_BLOB_REAL_F32 or ZCAL_BLOB_REAL_F64
 * @return the size of the blob zcal_blob_write() writes (version 2): 172
 *         or 264; 0 for any other format.
 */
size_t zcal_blob_size(uint32_t real_format);

/**
 * @brief Fill a blob record from the result of a solve.
 *
 * Copies camera (with its valid_radius), std, rms, sigma, the counters,
 * stop, init and flags (into result_flags) from res, dist and flags from
 * opt, and the image size; tag[] is set to zero.
 * @param[in]  res     result of zcal_calib_solve()
 * @param[in]  opt     the options that solve used
 * @param[in]  width   image width, pixels
 * @param[in]  height  image height, pixels
 * @param[out] out     record
 * @return ZCAL_OK; ZCAL_ERR_NULL. (The values are checked by zcal_blob_write().)
 */
ZCAL_NODISCARD zcal_status zcal_blob_from_result(const zcal_result *res, const zcal_options *opt,
                                                 uint32_t width, uint32_t height,
                                                 zcal_blob_calib *out);

/**
 * @brief Serialise a calibration into a blob (always version ZCAL_BLOB_VERSION).
 * @param[in]  c            calibration
 * @param[in]  real_format  ZCAL_BLOB_REAL_F32 or ZCAL_BLOB_REAL_F64
 * @param[out] buf          destination, any alignment; only the first
 *                          zcal_blob_size(real_format) bytes are written
 * @param[in]  cap          bytes available at buf
 * @param[out] written      bytes written, or NULL
 * @return ZCAL_OK; ZCAL_ERR_NULL (c or buf); ZCAL_ERR_ARG (unknown real
 *         format, a field outside the content rules, or a real that
 *         overflows binary32); ZCAL_ERR_NONFINITE (a stored real, the
 *         camera's valid_radius included, is NaN or infinite);
 *         ZCAL_ERR_BLOB_SIZE (cap too small). On failure nothing is
 *         written. std.valid_radius is not stored and not checked.
 */
ZCAL_NODISCARD zcal_status zcal_blob_write(const zcal_blob_calib *c, uint32_t real_format,
                                           void *buf, size_t cap, size_t *written);

/**
 * @brief Parse and check a blob; accept it only when every byte is right.
 *
 * Reads version 2 and version 1 (see the layout above). Checks, in this
 * order: len >= 4 (else SIZE); magic (MAGIC); len >= 16 (SIZE); version 1
 * or 2 (VERSION); the size field equals len (SIZE); the CRC (CRC); the real
 * format, the version and the size agree (a version-1 blob of a version-2
 * size, or the reverse, is CONTENT like a binary32 blob of the binary64
 * size), the reals convert, and the content rules of that version hold
 * (CONTENT).
 * @param[in]  blob  bytes, any alignment
 * @param[in]  len   number of bytes: exactly the blob, nothing more
 * @param[out] out   calibration, written only on success
 * @return ZCAL_OK; ZCAL_ERR_NULL; ZCAL_ERR_BLOB_SIZE; ZCAL_ERR_BLOB_MAGIC;
 *         ZCAL_ERR_BLOB_VERSION; ZCAL_ERR_BLOB_CRC; ZCAL_ERR_BLOB_CONTENT.
 */
ZCAL_NODISCARD zcal_status zcal_blob_read(const void *blob, size_t len, zcal_blob_calib *out);

#ifdef __cplusplus
}
#endif

#endif /* ZCAL_BLOB_H */
