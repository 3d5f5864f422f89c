/* blob.c - stored calibration: serialise, check and parse (the layout is the
 * table in include/zcal_blob.h).
 *
 * Every multi-byte field is assembled with shifts, so the bytes do not depend
 * on the host's endianness or alignment. Reals travel as IEEE-754 bit
 * patterns; the conversions between binary32 and binary64 are done on the
 * bits with integers, so they are exact where exactness is possible, round
 * to nearest-even otherwise whatever the FPU's rounding mode, and the float
 * build needs no double-precision arithmetic (no soft-float calls on a
 * single-precision FPU).
 *
 * Versions: the writer always writes version 2; the reader also takes
 * version 1, which is version 2 without its tail (valid radius, result
 * flags), so both share one field-by-field path that stops after sigma for
 * version 1 and fills the missing fields with 0.
 *
 * The writer applies the reader's content rules before it writes a byte, and
 * at the end reads its own blob back, so every blob it writes reads.
 */
#include "zcal_blob.h"

#include <float.h>
#include <string.h>

#include "camera.h"

/* The bit-pattern conversions below assume IEEE-754 binary32 and binary64. */
#if FLT_RADIX != 2 || FLT_MANT_DIG != 24 || FLT_MAX_EXP != 128
#error "zcal blob: float is not IEEE-754 binary32"
#endif
#if DBL_MANT_DIG != 53 || DBL_MAX_EXP != 1024
#error "zcal blob: double is not IEEE-754 binary64"
#endif

#define B32_EXP_MASK 0xFFu
#define B32_FRAC_MASK 0x007FFFFFu
#define B64_EXP_MASK 0x7FFu
#define B64_FRAC_MASK 0x000FFFFFFFFFFFFFull
#define B64_IMPLICIT 0x0010000000000000ull

/* Offsets of the fixed part (see the table in zcal_blob.h). */
#define OFF_MAGIC 0u
#define OFF_VERSION 4u
#define OFF_REAL 6u
#define OFF_SIZE 8u
#define OFF_WIDTH 12u
#define OFF_HEIGHT 16u
#define OFF_DIST 20u
#define OFF_FLAGS 24u
#define OFF_INIT 28u
#define OFF_STOP 32u
#define OFF_ITER 36u
#define OFF_POINTS 40u
#define OFF_OUTLIERS 44u
#define OFF_VIEWS 48u
#define OFF_VIEWS_REJ 52u
#define OFF_TAG 56u
/* Offsets from the end of a version-2 blob: the result flags, then the CRC
 * (a version-1 blob ends with the CRC alone). */
#define TAIL_RESULT_FLAGS 8u
#define TAIL_CRC 4u
/* Smallest length whose header (magic, version, format, size) and CRC fit. */
#define BLOB_MIN_BYTES 16u

/* Index of each real in storage order: camera, standard deviations, rms,
 * sigma (versions 1 and 2), then the camera's valid radius (version 2). */
#define R_CAMERA 0u
#define R_STD ((size_t)ZCAL_NUM_INTRINSICS)
#define R_RMS (2u * (size_t)ZCAL_NUM_INTRINSICS)
#define R_SIGMA (R_RMS + 1u)
#define R_VALID (R_SIGMA + 1u)

/* The CRC-32 of zcal_blob.h (reflected polynomial 0xEDB88320, initial value
 * and final xor 0xFFFFFFFF), four bits at a time: crc_nibble[i] is what four
 * bitwise steps c = (c >> 1) ^ (0xEDB88320 if c & 1) make of c = i, so one
 * table step consumes the low nibble of the register. 64 bytes of read-only data
 * instead of the 1 KiB byte table; tests/test_blob.c checks the table
 * against the bitwise definition and the standard check value. */
uint32_t zcal_crc32(uint32_t crc, const void *data, size_t n)
{
    static const uint32_t crc_nibble[16] = {
        0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u,
        0x4DB26158u, 0x5005713Cu, 0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu,
        0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu};
    const unsigned char *p = (const unsigned char *)data;
    uint32_t c;
    size_t i; /* n is a size_t: a 32-bit counter could not reach every byte */

    if (p == NULL) {
        return crc;
    }
    c = crc ^ 0xFFFFFFFFu;
    for (i = 0; i < n; ++i) {
        c ^= (uint32_t)p[i];
        c = (c >> 4) ^ crc_nibble[c & 0x0Fu];
        c = (c >> 4) ^ crc_nibble[c & 0x0Fu];
    }
    return c ^ 0xFFFFFFFFu;
}

/* Store the low 16 bits of v at b[off], little-endian. */
static void put_u16(unsigned char *b, size_t off, uint32_t v)
{
    b[off] = (unsigned char)(v & 0xFFu);
    b[off + 1u] = (unsigned char)((v >> 8) & 0xFFu);
}

/* Store v at b[off], little-endian. */
static void put_u32(unsigned char *b, size_t off, uint32_t v)
{
    uint32_t i;
    for (i = 0; i < 4u; ++i) {
        b[off + i] = (unsigned char)((v >> (8u * i)) & 0xFFu);
    }
}

/* Store v at b[off], little-endian. */
static void put_u64(unsigned char *b, size_t off, uint64_t v)
{
    uint32_t i;
    for (i = 0; i < 8u; ++i) {
        uint32_t sh = 8u * i;
        b[off + i] = (unsigned char)((v >> sh) & 0xFFu);
    }
}

/* The little-endian u16 at b[off]. */
static uint32_t get_u16(const unsigned char *b, size_t off)
{
    uint32_t lo = b[off];
    uint32_t hi = b[off + 1u];
    return lo | (hi << 8);
}

/* The little-endian u32 at b[off]. */
static uint32_t get_u32(const unsigned char *b, size_t off)
{
    uint32_t v = 0u;
    uint32_t i;
    for (i = 0; i < 4u; ++i) {
        uint32_t byte = b[off + i];
        v |= byte << (8u * i);
    }
    return v;
}

/* The little-endian u64 at b[off]. */
static uint64_t get_u64(const unsigned char *b, size_t off)
{
    uint64_t v = 0u;
    uint32_t i;
    for (i = 0; i < 8u; ++i) {
        uint64_t byte = b[off + i];
        uint32_t sh = 8u * i;
        v |= byte << sh;
    }
    return v;
}

/* Widen a binary32 pattern to binary64, exactly. NaN stays NaN (payload
 * shifted), infinities stay infinite. */
static uint64_t b32_to_b64(uint32_t f)
{
    uint64_t sign = (uint64_t)(f >> 31) << 63;
    uint32_t e = (f >> 23) & B32_EXP_MASK;
    uint64_t frac = (uint64_t)f & B32_FRAC_MASK;
    uint64_t out;

    if (e == B32_EXP_MASK) {
        out = sign | ((uint64_t)B64_EXP_MASK << 52) | (frac << 29);
    } else if (e != 0u) {
        out = sign | (((uint64_t)e + 896u) << 52) | (frac << 29); /* 896 = 1023 - 127 */
    } else if (frac == 0u) {
        out = sign;
    } else {
        /* Subnormal frac * 2^-149: normalise. The leading one is at bit p,
         * 0 <= p <= 22, so the value is 2^(p - 149) * 1.xxx; at most 22 steps. */
        const uint64_t one = 1u;
        uint32_t p = 22u;
        while ((frac & (one << p)) == 0u) {
            --p;
        }
        uint32_t sh = 52u - p;
        uint64_t normalised = frac << sh;
        out = sign | (((uint64_t)p + 874u) << 52) /* 874 = 1023 - 149 */
              | (normalised & B64_FRAC_MASK);
    }
    return out;
}

/* Narrow a binary64 pattern to binary32 with round to nearest, ties to even.
 * Returns 0 (and leaves *out) when d is NaN or infinite or when the rounded
 * value overflows binary32. */
static int b64_to_b32(uint64_t d, uint32_t *out)
{
    uint32_t sign = (uint32_t)(d >> 63) << 31;
    uint32_t e = (uint32_t)(d >> 52) & B64_EXP_MASK;
    uint64_t m = (d & B64_FRAC_MASK) | B64_IMPLICIT; /* 53-bit significand */
    const uint64_t one = 1u;
    uint32_t shift;
    uint32_t shift_m1;
    uint32_t base;
    uint64_t q;
    uint64_t r;
    uint64_t half;
    uint32_t bits;

    if (e == B64_EXP_MASK) {
        return 0;
    }
    /* value = m * 2^(e - 1075), in [2^(e-1023), 2^(e-1022)). Below 2^-150,
     * half the smallest binary32 subnormal, it rounds to a signed zero; this
     * covers zero and every binary64 subnormal (e = 0). */
    if (e < 873u) {
        *out = sign;
        return 1;
    }
    if (e > 1150u) { /* >= 2^128: beyond every binary32 */
        return 0;
    }
    if (e >= 897u) { /* normal binary32: e - 1023 >= -126 */
        shift = 29u;
        base = (e - 897u) << 23; /* (biased binary32 exponent - 1) << 23 */
    } else {
        /* Subnormal binary32: value = q * 2^-149 with q = m * 2^(e - 1075 + 149),
         * i.e. m shifted right by 926 - e: 30 .. 53 for e = 896 .. 873 (at 53,
         * q = 0 and the rounding alone decides between 0 and 2^-149). */
        shift = 926u - e;
        base = 0u;
    }
    q = m >> shift;
    r = m & ((one << shift) - 1u);
    shift_m1 = shift - 1u;
    half = one << shift_m1;
    if ((r > half) || ((r == half) && ((q & 1u) != 0u))) {
        ++q;
    }
    /* q includes the implicit bit: a carry out of the fraction moves into
     * the exponent, and a subnormal that rounds up to 2^23 becomes the
     * smallest normal, both by plain addition. */
    bits = base + (uint32_t)q;
    if (((bits >> 23) & B32_EXP_MASK) == B32_EXP_MASK) {
        return 0;
    }
    *out = sign | bits;
    return 1;
}

/* 1 when x is neither NaN nor infinite. NaN fails the first test, +-Inf the
 * second; no classification macro and no arithmetic that could trap. */
static int real_is_finite(zcal_real x)
{
    return (x == x) && (x <= ZCAL_REAL_MAX) && (x >= -ZCAL_REAL_MAX);
}

/* real_word: an unsigned integer as wide as zcal_real, to hold its bit
 * pattern; REAL_NATIVE: the stored format that holds that pattern as it is.
 * The other format goes through b32_to_b64() or b64_to_b32(). */
#ifdef ZCAL_REAL_FLOAT
typedef uint32_t real_word;
#define REAL_NATIVE ZCAL_BLOB_REAL_F32
#else
typedef uint64_t real_word;
#define REAL_NATIVE ZCAL_BLOB_REAL_F64
#endif

/* The bits of the native pattern u in the other format: widened exactly
 * (float build), or narrowed with rounding (double build: 0 when the
 * rounded value overflows binary32). */
static int native_to_other(real_word u, uint64_t *bits)
{
#ifdef ZCAL_REAL_FLOAT
    *bits = b32_to_b64(u);
    return 1;
#else
    uint32_t f;
    if (b64_to_b32(u, &f) == 0) {
        return 0;
    }
    *bits = (uint64_t)f;
    return 1;
#endif
}

/* The native pattern of bits stored in the other format: narrowed with
 * rounding (float build: 0 when beyond binary32), or widened exactly
 * (double build). */
static int other_to_native(uint64_t bits, real_word *u)
{
#ifdef ZCAL_REAL_FLOAT
    return b64_to_b32(bits, u);
#else
    *u = b32_to_b64((uint32_t)bits);
    return 1;
#endif
}

/* Encode x in the stored format fmt; 0 when it does not fit. */
static int real_encode(zcal_real x, uint32_t fmt, uint64_t *bits)
{
    real_word u;
    (void)memcpy(&u, &x, sizeof u);
    if (fmt == REAL_NATIVE) {
        *bits = (uint64_t)u;
        return 1;
    }
    return native_to_other(u, bits);
}

/* Decode bits stored in format fmt into *x; 0 when the value does not fit. */
static int real_decode(uint64_t bits, uint32_t fmt, zcal_real *x)
{
    real_word u;
    if (fmt == REAL_NATIVE) {
        u = (real_word)bits;
    } else if (other_to_native(bits, &u) == 0) {
        return 0;
    } else {
        /* converted */
    }
    (void)memcpy(x, &u, sizeof u);
    return 1;
}

/* The reals of a version-2 blob, in storage order. c->std.valid_radius is
 * not among them: the solver gives no deviation for the fold radius, so
 * there is nothing to keep, and the writer does not look at it. */
static void calib_to_reals(const zcal_blob_calib *c, zcal_real r[ZCAL_BLOB_NUM_REALS])
{
    zcal_camera_to_vec(&c->camera, &r[R_CAMERA]);
    zcal_camera_to_vec(&c->std, &r[R_STD]);
    r[R_RMS] = c->rms;
    r[R_SIGMA] = c->sigma;
    r[R_VALID] = c->camera.valid_radius;
}

/* The reals of a record from storage order; std.valid_radius, not stored,
 * becomes 0. */
static void calib_from_reals(const zcal_real r[ZCAL_BLOB_NUM_REALS], zcal_blob_calib *c)
{
    zcal_camera_from_vec(&r[R_CAMERA], &c->camera);
    zcal_camera_from_vec(&r[R_STD], &c->std); /* std.valid_radius = 0 */
    c->camera.valid_radius = r[R_VALID];
    c->rms = r[R_RMS];
    c->sigma = r[R_SIGMA];
}

/* Number of distortion terms a model estimates; -1 for an unknown model. */
static int dist_terms(uint32_t model)
{
    int n;
    switch (model) {
    case (uint32_t)ZCAL_DIST_NONE: n = 0; break;
    case (uint32_t)ZCAL_DIST_K1: n = 1; break;
    case (uint32_t)ZCAL_DIST_K1K2: n = 2; break;
    case (uint32_t)ZCAL_DIST_K1K2P1P2: n = 4; break;
    case (uint32_t)ZCAL_DIST_K1K2P1P2K3: n = 5; break;
    default: n = -1; break;
    }
    return n;
}

/* 1 when every stored real is finite. A version-1 blob leaves r[R_VALID]
 * at 0, so all of them can be checked. */
static int reals_all_finite(const zcal_real r[ZCAL_BLOB_NUM_REALS])
{
    uint32_t i;
    for (i = 0; i < ZCAL_BLOB_NUM_REALS; ++i) {
        if (real_is_finite(r[i]) == 0) {
            return 0;
        }
    }
    return 1;
}

/* 1 when the stored codes of the three enums are valid. Checked on the raw
 * u32, before any conversion to an enum type: an enum may be narrower than
 * 32 bits (with -fshort-enums, arm-none-eabi's default, an enum without a
 * *_FORCE_INT32 member like zcal.h's is one byte), and converting 0x80000005
 * to such a one-byte model enum would give the valid 5. init_max is the last
 * init kind the blob's version knows: version 1 was defined before the
 * search and radial starts, and a reader of version 1 must not accept a code
 * no version-1 writer could have meant. */
static int codes_ok(uint32_t dist, uint32_t init, uint32_t init_max, uint32_t stop)
{
    int ok = 1;
    if (dist_terms(dist) < 0) {
        ok = 0;
    }
    if ((init < (uint32_t)ZCAL_INIT_ZHANG) || (init > init_max)) {
        ok = 0;
    }
    if (stop > (uint32_t)ZCAL_STOP_MAX_ITER) {
        ok = 0;
    }
    return ok;
}

/* 1 when the other integer fields and the (finite) reals obey the rules in
 * zcal_blob.h; the enum fields must have passed codes_ok(). */
static int content_ok(const zcal_blob_calib *c)
{
    const zcal_real zero = ZR(0);
    int nd = dist_terms((uint32_t)c->dist);
    unsigned k;

    if ((c->image_width == 0u) || (c->image_height == 0u) || (nd < 0)) {
        return 0;
    }
    if ((c->flags & ~ZCAL_BLOB_FLAGS_MASK) != 0u) {
        return 0;
    }
    if ((c->result_flags & ~ZCAL_BLOB_RESULT_FLAGS_MASK) != 0u) {
        return 0;
    }
    if (c->iterations > (uint32_t)ZCAL_LM_HARD_MAX_ITER) {
        return 0;
    }
    if (!(c->camera.fx > zero) || !(c->camera.fy > zero) || !(c->camera.valid_radius >= zero)) {
        return 0;
    }
    for (k = (unsigned)nd; k < 5u; ++k) {
        if ((c->camera.dist[k] != zero) || (c->std.dist[k] != zero)) {
            return 0;
        }
    }
    if (!(c->std.fx >= zero) || !(c->std.fy >= zero) || !(c->std.cx >= zero) ||
        !(c->std.cy >= zero) || !(c->std.skew >= zero)) {
        return 0;
    }
    for (k = 0; k < 5u; ++k) {
        if (!(c->std.dist[k] >= zero)) {
            return 0;
        }
    }
    return ((c->rms >= zero) && (c->sigma >= zero)) ? 1 : 0;
}

/* Size of a blob of a version and real format; 0 when either is unknown. */
static size_t blob_bytes(uint32_t version, uint32_t real_format)
{
    size_t n = 0u;
    if ((real_format == ZCAL_BLOB_REAL_F32) || (real_format == ZCAL_BLOB_REAL_F64)) {
        if (version == ZCAL_BLOB_VERSION) {
            n = ZCAL_BLOB_BYTES(real_format);
        } else if (version == ZCAL_BLOB_VERSION_1) {
            n = ZCAL_BLOB_V1_BYTES(real_format);
        } else {
            /* unknown version: 0 */
        }
    }
    return n;
}

/* What the writer refuses before it assembles a byte, in the documented
 * order; ZCAL_OK with r holding the reals of c in storage order. */
static zcal_status write_checks(const zcal_blob_calib *c, size_t size, size_t cap,
                                zcal_real r[ZCAL_BLOB_NUM_REALS])
{
    if (size == 0u) {
        return ZCAL_ERR_ARG;
    }
    calib_to_reals(c, r);
    if (reals_all_finite(r) == 0) {
        return ZCAL_ERR_NONFINITE;
    }
    if ((codes_ok((uint32_t)c->dist, (uint32_t)c->init, (uint32_t)ZCAL_INIT_RADIAL,
                  (uint32_t)c->stop) == 0) ||
        (content_ok(c) == 0)) {
        return ZCAL_ERR_ARG;
    }
    if (cap < size) {
        return ZCAL_ERR_BLOB_SIZE;
    }
    return ZCAL_OK;
}

/* The fixed part of a version-2 blob of real format fmt and size bytes:
 * magic, version, format, size, then the integer fields of c and its tags. */
static void put_header(unsigned char *b, const zcal_blob_calib *c, uint32_t fmt, size_t size)
{
    uint32_t i;
    put_u32(b, OFF_MAGIC, ZCAL_BLOB_MAGIC);
    put_u16(b, OFF_VERSION, ZCAL_BLOB_VERSION);
    put_u16(b, OFF_REAL, fmt);
    put_u32(b, OFF_SIZE, (uint32_t)size);
    put_u32(b, OFF_WIDTH, c->image_width);
    put_u32(b, OFF_HEIGHT, c->image_height);
    put_u32(b, OFF_DIST, (uint32_t)c->dist);
    put_u32(b, OFF_FLAGS, c->flags);
    put_u32(b, OFF_INIT, (uint32_t)c->init);
    put_u32(b, OFF_STOP, (uint32_t)c->stop);
    put_u32(b, OFF_ITER, c->iterations);
    put_u32(b, OFF_POINTS, c->points_used);
    put_u32(b, OFF_OUTLIERS, c->outliers);
    put_u32(b, OFF_VIEWS, c->views_used);
    put_u32(b, OFF_VIEWS_REJ, c->views_rejected);
    for (i = 0; i < ZCAL_BLOB_TAGS; ++i) {
        put_u32(b, OFF_TAG + (4u * i), c->tag[i]);
    }
}

/* The reals r of a version-2 blob in format fmt, after the fixed part; 0
 * when one overflows binary32. */
static int put_reals(unsigned char *b, const zcal_real r[ZCAL_BLOB_NUM_REALS], uint32_t fmt)
{
    size_t off = ZCAL_BLOB_HEADER_BYTES;
    uint64_t bits;
    uint32_t i;
    for (i = 0; i < ZCAL_BLOB_NUM_REALS; ++i) {
        if (real_encode(r[i], fmt, &bits) == 0) {
            return 0;
        }
        if (fmt == ZCAL_BLOB_REAL_F32) {
            put_u32(b, off, (uint32_t)bits);
        } else {
            put_u64(b, off, bits);
        }
        off += (size_t)fmt;
    }
    return 1;
}

size_t zcal_blob_size(uint32_t real_format)
{
    return blob_bytes(ZCAL_BLOB_VERSION, real_format);
}

zcal_status zcal_blob_from_result(const zcal_result *res, const zcal_options *opt, uint32_t width,
                                  uint32_t height, zcal_blob_calib *out)
{
    zcal_blob_calib c;
    uint32_t k;

    if ((res == NULL) || (opt == NULL) || (out == NULL)) {
        return ZCAL_ERR_NULL;
    }
    c.camera = res->camera;
    c.std = res->std;
    c.rms = res->rms;
    c.sigma = res->sigma;
    c.image_width = width;
    c.image_height = height;
    c.dist = opt->dist;
    c.flags = opt->flags;
    c.result_flags = res->flags;
    c.init = res->init;
    c.stop = res->stop;
    c.iterations = res->iterations;
    c.points_used = res->points_used;
    c.outliers = res->outliers;
    c.views_used = res->views_used;
    c.views_rejected = res->views_rejected;
    for (k = 0; k < ZCAL_BLOB_TAGS; ++k) {
        c.tag[k] = 0u;
    }
    *out = c;
    return ZCAL_OK;
}

zcal_status zcal_blob_write(const zcal_blob_calib *c, uint32_t real_format, void *buf, size_t cap,
                            size_t *written)
{
    /* Assembled here and copied out in one go: nothing reaches buf on failure. */
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    zcal_real r[ZCAL_BLOB_NUM_REALS];
    zcal_blob_calib check;
    const size_t size = zcal_blob_size(real_format);
    zcal_status st;

    if ((c == NULL) || (buf == NULL)) {
        return ZCAL_ERR_NULL;
    }
    st = write_checks(c, size, cap, r);
    if (st != ZCAL_OK) {
        return st;
    }
    put_header(b, c, real_format, size);
    if (put_reals(b, r, real_format) == 0) {
        return ZCAL_ERR_ARG; /* overflows binary32 */
    }
    put_u32(b, size - TAIL_RESULT_FLAGS, c->result_flags);
    put_u32(b, size - TAIL_CRC, zcal_crc32(0u, b, size - TAIL_CRC));

    /* Read it back: a value that passed the rules in this precision may not
     * in the stored one (fx = 1e-300 becomes 0 in binary32). The writer
     * never produces a blob the reader refuses. */
    if (zcal_blob_read(b, size, &check) != ZCAL_OK) {
        return ZCAL_ERR_ARG;
    }
    (void)memcpy(buf, b, size);
    if (written != NULL) {
        *written = size;
    }
    return ZCAL_OK;
}

/* The frame of a blob, in the order zcal_blob_read() documents: length,
 * magic, version, size field, CRC, then the layout the version and the real
 * format choose; ZCAL_OK with the version and the format. */
static zcal_status check_frame(const unsigned char *b, size_t len, uint32_t *version,
                               uint32_t *fmt)
{
    size_t layout;

    if (len < 4u) {
        return ZCAL_ERR_BLOB_SIZE;
    }
    if (get_u32(b, OFF_MAGIC) != ZCAL_BLOB_MAGIC) {
        return ZCAL_ERR_BLOB_MAGIC;
    }
    if (len < BLOB_MIN_BYTES) {
        return ZCAL_ERR_BLOB_SIZE;
    }
    *version = get_u16(b, OFF_VERSION);
    if ((*version != ZCAL_BLOB_VERSION) && (*version != ZCAL_BLOB_VERSION_1)) {
        return ZCAL_ERR_BLOB_VERSION;
    }
    if ((size_t)get_u32(b, OFF_SIZE) != len) {
        return ZCAL_ERR_BLOB_SIZE;
    }
    if (zcal_crc32(0u, b, len - TAIL_CRC) != get_u32(b, len - TAIL_CRC)) {
        return ZCAL_ERR_BLOB_CRC;
    }
    /* Only now, with the length confirmed by the size field and the CRC, do
     * the version and the real format choose the layout, and the length must
     * be that layout's: a version-1 header on a blob of a version-2 size (or
     * the reverse) is content that cannot be right, like a binary32 blob of
     * the binary64 size, and is refused the same way. */
    *fmt = get_u16(b, OFF_REAL);
    layout = blob_bytes(*version, *fmt);
    if ((layout == 0u) || (layout != len)) {
        return ZCAL_ERR_BLOB_CONTENT;
    }
    return ZCAL_OK;
}

/* The integer fields of a blob of the given version into c; 0 when an enum
 * code is not one that version knows. */
static int get_fields(const unsigned char *b, uint32_t version, zcal_blob_calib *c)
{
    const uint32_t dist = get_u32(b, OFF_DIST);
    const uint32_t init = get_u32(b, OFF_INIT);
    const uint32_t stop = get_u32(b, OFF_STOP);
    uint32_t init_max;
    uint32_t i;

    if (version == ZCAL_BLOB_VERSION_1) {
        init_max = (uint32_t)ZCAL_INIT_GUESS;
    } else {
        init_max = (uint32_t)ZCAL_INIT_RADIAL;
    }
    if (codes_ok(dist, init, init_max, stop) == 0) {
        return 0;
    }
    c->image_width = get_u32(b, OFF_WIDTH);
    c->image_height = get_u32(b, OFF_HEIGHT);
    c->dist = (zcal_dist_model)dist; /* in range: codes_ok() */
    c->flags = get_u32(b, OFF_FLAGS);
    c->init = (zcal_init_kind)init;
    c->stop = (zcal_stop_reason)stop;
    c->iterations = get_u32(b, OFF_ITER);
    c->points_used = get_u32(b, OFF_POINTS);
    c->outliers = get_u32(b, OFF_OUTLIERS);
    c->views_used = get_u32(b, OFF_VIEWS);
    c->views_rejected = get_u32(b, OFF_VIEWS_REJ);
    for (i = 0; i < ZCAL_BLOB_TAGS; ++i) {
        c->tag[i] = get_u32(b, OFF_TAG + (4u * i));
    }
    return 1;
}

/* The reals of a blob of the given version and format into r, in storage
 * order; 0 when one does not convert (beyond binary32). */
static int get_reals(const unsigned char *b, uint32_t version, uint32_t fmt,
                     zcal_real r[ZCAL_BLOB_NUM_REALS])
{
    size_t off = ZCAL_BLOB_HEADER_BYTES;
    uint32_t n;
    uint32_t i;

    if (version == ZCAL_BLOB_VERSION_1) {
        n = ZCAL_BLOB_V1_NUM_REALS;
    } else {
        n = ZCAL_BLOB_NUM_REALS;
    }
    /* Version 1 stores no valid radius: 0, "not limited", the value a camera
     * had before the solver computed one. */
    r[R_VALID] = ZR(0);
    for (i = 0; i < n; ++i) {
        uint64_t bits = (fmt == ZCAL_BLOB_REAL_F32) ? (uint64_t)get_u32(b, off) : get_u64(b, off);
        if (real_decode(bits, fmt, &r[i]) == 0) {
            return 0;
        }
        off += (size_t)fmt;
    }
    return 1;
}

zcal_status zcal_blob_read(const void *blob, size_t len, zcal_blob_calib *out)
{
    const unsigned char *b = (const unsigned char *)blob;
    zcal_blob_calib c;
    zcal_real r[ZCAL_BLOB_NUM_REALS];
    uint32_t version;
    uint32_t fmt;
    zcal_status st;

    if ((b == NULL) || (out == NULL)) {
        return ZCAL_ERR_NULL;
    }
    st = check_frame(b, len, &version, &fmt);
    if (st != ZCAL_OK) {
        return st;
    }
    if (get_fields(b, version, &c) == 0) {
        return ZCAL_ERR_BLOB_CONTENT;
    }
    if (get_reals(b, version, fmt, r) == 0) {
        return ZCAL_ERR_BLOB_CONTENT;
    }
    /* Version 1 ends with the CRC after the reals, and has no result flags: 0. */
    c.result_flags = (version == ZCAL_BLOB_VERSION_1) ? 0u : get_u32(b, len - TAIL_RESULT_FLAGS);
    calib_from_reals(r, &c);
    if ((reals_all_finite(r) == 0) || (content_ok(&c) == 0)) {
        return ZCAL_ERR_BLOB_CONTENT;
    }
    *out = c;
    return ZCAL_OK;
}
