/*
 * test_blob.c: stored calibration (zcal_blob_write / zcal_blob_read / zcal_crc32).
 *
 * The golden vectors below come from tests/fuzz/gen_blob_vectors.py, an
 * independent Python encoder written from the layout table in zcal_blob.h
 * (struct.pack + zlib.crc32), not from src/blob.c. Every value in them is
 * exactly representable in binary32, so the float and the double build must
 * both produce these bytes. golden_v2_* is what zcal_blob_write() writes;
 * golden_v1_* is the same record in format version 1 (no valid radius, no
 * result flags), which the reader still takes.
 *
 * Uses only the CMocka subset that also runs on Cortex-M under QEMU.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <float.h>
#include <string.h>

#include "golden.h"
#include "zcal_blob.h"

/* ==== Test vectors ========================================================= */

static const unsigned char golden_v2_f32[172] = {
    0x5A, 0x43, 0x41, 0x4C, 0x02, 0x00, 0x04, 0x00, 0xAC, 0x00, 0x00, 0x00,
    0x80, 0x02, 0x00, 0x00, 0xE0, 0x01, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00,
    0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00,
    0x11, 0x00, 0x00, 0x00, 0x38, 0x04, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00,
    0x14, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0xEF, 0xBE, 0xAD, 0xDE,
    0xDF, 0xD8, 0x34, 0x01, 0x07, 0x00, 0x00, 0x00, 0x04, 0x03, 0x02, 0x01,
    0x00, 0x20, 0x4B, 0x44, 0x00, 0xD0, 0x4A, 0x44, 0x00, 0xE0, 0x9F, 0x43,
    0x00, 0x20, 0x71, 0x43, 0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x90, 0xBE,
    0x00, 0x00, 0xB0, 0x3D, 0x00, 0x00, 0x80, 0x3A, 0x00, 0x00, 0x00, 0xBA,
    0x00, 0x00, 0x80, 0x3C, 0x00, 0x00, 0x40, 0x3F, 0x00, 0x00, 0x20, 0x3F,
    0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0xE0, 0x3E, 0x00, 0x00, 0x00, 0x3D,
    0x00, 0x00, 0x00, 0x3B, 0x00, 0x00, 0x80, 0x3B, 0x00, 0x00, 0x00, 0x39,
    0x00, 0x00, 0x80, 0x38, 0x00, 0x00, 0x00, 0x3C, 0x00, 0x00, 0x40, 0x3E,
    0x00, 0x00, 0x50, 0x3E, 0x00, 0x00, 0x40, 0x3F, 0x02, 0x00, 0x00, 0x00,
    0x78, 0xAB, 0xE0, 0xF6,
};
static const unsigned char golden_v2_f64[264] = {
    0x5A, 0x43, 0x41, 0x4C, 0x02, 0x00, 0x08, 0x00, 0x08, 0x01, 0x00, 0x00,
    0x80, 0x02, 0x00, 0x00, 0xE0, 0x01, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00,
    0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00,
    0x11, 0x00, 0x00, 0x00, 0x38, 0x04, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00,
    0x14, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0xEF, 0xBE, 0xAD, 0xDE,
    0xDF, 0xD8, 0x34, 0x01, 0x07, 0x00, 0x00, 0x00, 0x04, 0x03, 0x02, 0x01,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x64, 0x89, 0x40, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x5A, 0x89, 0x40, 0x00, 0x00, 0x00, 0x00, 0x00, 0xFC, 0x73, 0x40,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x24, 0x6E, 0x40, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0xE0, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xD2, 0xBF,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xB6, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x50, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0xBF,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x90, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0xE8, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE4, 0x3F,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE0, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0xDC, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xA0, 0x3F,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x60, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x70, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x20, 0x3F,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x10, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xC8, 0x3F,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xCA, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0xE8, 0x3F, 0x02, 0x00, 0x00, 0x00, 0x29, 0x2F, 0x8C, 0x1B,
};
static const unsigned char golden_v1_f32[164] = {
    0x5A, 0x43, 0x41, 0x4C, 0x01, 0x00, 0x04, 0x00, 0xA4, 0x00, 0x00, 0x00,
    0x80, 0x02, 0x00, 0x00, 0xE0, 0x01, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00,
    0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00,
    0x11, 0x00, 0x00, 0x00, 0x38, 0x04, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00,
    0x14, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0xEF, 0xBE, 0xAD, 0xDE,
    0xDF, 0xD8, 0x34, 0x01, 0x07, 0x00, 0x00, 0x00, 0x04, 0x03, 0x02, 0x01,
    0x00, 0x20, 0x4B, 0x44, 0x00, 0xD0, 0x4A, 0x44, 0x00, 0xE0, 0x9F, 0x43,
    0x00, 0x20, 0x71, 0x43, 0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x90, 0xBE,
    0x00, 0x00, 0xB0, 0x3D, 0x00, 0x00, 0x80, 0x3A, 0x00, 0x00, 0x00, 0xBA,
    0x00, 0x00, 0x80, 0x3C, 0x00, 0x00, 0x40, 0x3F, 0x00, 0x00, 0x20, 0x3F,
    0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0xE0, 0x3E, 0x00, 0x00, 0x00, 0x3D,
    0x00, 0x00, 0x00, 0x3B, 0x00, 0x00, 0x80, 0x3B, 0x00, 0x00, 0x00, 0x39,
    0x00, 0x00, 0x80, 0x38, 0x00, 0x00, 0x00, 0x3C, 0x00, 0x00, 0x40, 0x3E,
    0x00, 0x00, 0x50, 0x3E, 0x09, 0x1A, 0x54, 0x87,
};
static const unsigned char golden_v1_f64[252] = {
    0x5A, 0x43, 0x41, 0x4C, 0x01, 0x00, 0x08, 0x00, 0xFC, 0x00, 0x00, 0x00,
    0x80, 0x02, 0x00, 0x00, 0xE0, 0x01, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00,
    0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00,
    0x11, 0x00, 0x00, 0x00, 0x38, 0x04, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00,
    0x14, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0xEF, 0xBE, 0xAD, 0xDE,
    0xDF, 0xD8, 0x34, 0x01, 0x07, 0x00, 0x00, 0x00, 0x04, 0x03, 0x02, 0x01,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x64, 0x89, 0x40, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x5A, 0x89, 0x40, 0x00, 0x00, 0x00, 0x00, 0x00, 0xFC, 0x73, 0x40,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x24, 0x6E, 0x40, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0xE0, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xD2, 0xBF,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xB6, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x50, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0xBF,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x90, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0xE8, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE4, 0x3F,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE0, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0xDC, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xA0, 0x3F,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x60, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x70, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x20, 0x3F,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x10, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xC8, 0x3F,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xCA, 0x3F, 0xA8, 0xED, 0x60, 0x00,
};

/* Offsets of the documented layout, kept here independently of src/blob.c. */
#define T_OFF_MAGIC 0u
#define T_OFF_VERSION 4u
#define T_OFF_REAL 6u
#define T_OFF_SIZE 8u
#define T_OFF_WIDTH 12u
#define T_OFF_HEIGHT 16u
#define T_OFF_DIST 20u
#define T_OFF_FLAGS 24u
#define T_OFF_INIT 28u
#define T_OFF_STOP 32u
#define T_OFF_ITER 36u
#define T_OFF_POINTS 40u
#define T_OFF_OUTLIERS 44u
#define T_OFF_VIEWS 48u
#define T_OFF_VIEWS_REJ 52u
#define T_OFF_TAG 56u
#define T_OFF_REALS 72u
/* Index of each stored real (camera 0..9, std 10..19, rms, sigma, and in
 * version 2 the camera's valid radius). */
#define T_R_FX 0u
#define T_R_FY 1u
#define T_R_CX 2u
#define T_R_K1 5u
#define T_R_STD 10u
#define T_R_RMS 20u
#define T_R_SIGMA 21u
#define T_R_VALID 22u
#define T_NUM_REALS 23u    /* version 2 */
#define T_V1_NUM_REALS 22u /* version 1 */
/* Version 2: the result flags follow the reals, then the CRC. */
#define T_OFF_RFLAGS(fmt) (T_OFF_REALS + T_NUM_REALS * (size_t)(fmt))
#define T_V1 1u
#define T_V2 2u

/* What golden_v1_* holds: the golden record without what version 1 lacks. */
static void golden_calib_v1(zcal_blob_calib *c)
{
    zt_golden_calib(c);
    c->camera.valid_radius = 0;
    c->result_flags = 0u;
}

/* ==== Helpers ================================================================ */

/* Reference CRC-32, bit by bit from the definition (reflected 0xEDB88320). */
static uint32_t ref_crc32(const unsigned char *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++) {
            c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : (c >> 1);
        }
    }
    return c ^ 0xFFFFFFFFu;
}

static void le_put(unsigned char *b, size_t off, uint64_t v, size_t bytes)
{
    size_t i;
    for (i = 0; i < bytes; i++) {
        b[off + i] = (unsigned char)(v >> (8u * i));
    }
}

static uint64_t le_get(const unsigned char *b, size_t off, size_t bytes)
{
    uint64_t v = 0;
    size_t i;
    for (i = 0; i < bytes; i++) {
        v |= (uint64_t)b[off + i] << (8u * i);
    }
    return v;
}

/* Recompute the trailing CRC with the reference implementation. */
static void fix_crc(unsigned char *b, size_t len)
{
    le_put(b, len - 4u, ref_crc32(b, len - 4u), 4u);
}

static const unsigned char *golden_bytes_v(uint32_t ver, uint32_t fmt)
{
    if (ver == T_V1) return fmt == ZCAL_BLOB_REAL_F32 ? golden_v1_f32 : golden_v1_f64;
    return fmt == ZCAL_BLOB_REAL_F32 ? golden_v2_f32 : golden_v2_f64;
}

static size_t golden_size_v(uint32_t ver, uint32_t fmt)
{
    if (ver == T_V1) return fmt == ZCAL_BLOB_REAL_F32 ? sizeof golden_v1_f32 : sizeof golden_v1_f64;
    return fmt == ZCAL_BLOB_REAL_F32 ? sizeof golden_v2_f32 : sizeof golden_v2_f64;
}

/* The blob the writer writes (version 2). */
static const unsigned char *golden_bytes(uint32_t fmt)
{
    return golden_bytes_v(T_V2, fmt);
}

static size_t golden_size(uint32_t fmt)
{
    return golden_size_v(T_V2, fmt);
}

static unsigned num_reals(uint32_t ver)
{
    return ver == T_V1 ? T_V1_NUM_REALS : T_NUM_REALS;
}

static int same_real(zcal_real a, zcal_real b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

/* with_valid: compare valid_radius too (stored for the camera, not for std). */
static void assert_same_camera(const zcal_camera *a, const zcal_camera *b, int with_valid)
{
    int k;
    if (with_valid) assert_true(same_real(a->valid_radius, b->valid_radius));
    assert_true(same_real(a->fx, b->fx));
    assert_true(same_real(a->fy, b->fy));
    assert_true(same_real(a->cx, b->cx));
    assert_true(same_real(a->cy, b->cy));
    assert_true(same_real(a->skew, b->skew));
    for (k = 0; k < 5; k++) {
        assert_true(same_real(a->dist[k], b->dist[k]));
    }
}

/* Every stored field equal, reals bit for bit (so -0.0 and 0.0 differ);
 * std.valid_radius is not stored, see assert_std_valid_zero(). */
static void assert_same_calib(const zcal_blob_calib *a, const zcal_blob_calib *b)
{
    int k;
    assert_same_camera(&a->camera, &b->camera, 1);
    assert_same_camera(&a->std, &b->std, 0);
    assert_true(same_real(a->rms, b->rms));
    assert_true(same_real(a->sigma, b->sigma));
    assert_int_equal(a->image_width, b->image_width);
    assert_int_equal(a->image_height, b->image_height);
    assert_int_equal(a->dist, b->dist);
    assert_int_equal(a->flags, b->flags);
    assert_int_equal(a->result_flags, b->result_flags);
    assert_int_equal(a->init, b->init);
    assert_int_equal(a->stop, b->stop);
    assert_int_equal(a->iterations, b->iterations);
    assert_int_equal(a->points_used, b->points_used);
    assert_int_equal(a->outliers, b->outliers);
    assert_int_equal(a->views_used, b->views_used);
    assert_int_equal(a->views_rejected, b->views_rejected);
    for (k = 0; k < (int)ZCAL_BLOB_TAGS; k++) {
        assert_int_equal(a->tag[k], b->tag[k]);
    }
}

/* What the reader gives for the unstored std.valid_radius: +0, whatever was written. */
static void assert_std_valid_zero(const zcal_blob_calib *c)
{
    assert_true(same_real(c->std.valid_radius, (zcal_real)0));
}

/* Pointer to the i-th stored real of a record (storage order). */
static zcal_real *real_slot(zcal_blob_calib *c, unsigned i)
{
    zcal_camera *cam = (i < 10u) ? &c->camera : &c->std;
    unsigned j = i % 10u;
    if (i == T_R_RMS) return &c->rms;
    if (i == T_R_SIGMA) return &c->sigma;
    if (i == T_R_VALID) return &c->camera.valid_radius;
    switch (j) {
    case 0: return &cam->fx;
    case 1: return &cam->fy;
    case 2: return &cam->cx;
    case 3: return &cam->cy;
    case 4: return &cam->skew;
    default: return &cam->dist[j - 5u];
    }
}

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t rng_next(void)
{
    /* xorshift64*: deterministic, the same on every target */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 0x2545F4914F6CDD1Dull;
}

static float f32_from_bits(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static uint32_t f32_bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static double f64_from_bits(uint64_t u)
{
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

static uint64_t f64_bits(double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    return u;
}

/* A random finite binary32 value over the whole range (subnormals, zeros of
 * either sign, huge), optionally non-negative. */
static float rand_f32(int nonneg)
{
    uint32_t u;
    do {
        u = (uint32_t)(rng_next() >> 32);
    } while (((u >> 23) & 0xFFu) == 0xFFu);
    if (nonneg) u &= 0x7FFFFFFFu;
    return f32_from_bits(u);
}

/* A random finite zcal_real, whole range. */
static zcal_real rand_real(int nonneg)
{
#ifdef ZCAL_REAL_FLOAT
    return rand_f32(nonneg);
#else
    uint64_t u;
    do {
        u = rng_next();
    } while (((u >> 52) & 0x7FFu) == 0x7FFu);
    if (nonneg) u &= 0x7FFFFFFFFFFFFFFFull;
    return f64_from_bits(u);
#endif
}

static const zcal_dist_model all_models[5] = {ZCAL_DIST_NONE, ZCAL_DIST_K1, ZCAL_DIST_K1K2,
                                             ZCAL_DIST_K1K2P1P2, ZCAL_DIST_K1K2P1P2K3};
static const int model_terms[5] = {0, 1, 2, 4, 5};

/* A random valid record. With f32_only, every real is a binary32 value. */
static void rand_calib(zcal_blob_calib *c, int f32_only)
{
    unsigned i;
    int m = (int)(rng_next() % 5u);
    memset(c, 0xA5, sizeof *c); /* padding differs from the written record: fields must carry it all */
    for (i = 0; i < T_NUM_REALS; i++) {
        int nonneg = (i >= T_R_STD) || (i == T_R_FX) || (i == T_R_FY); /* T_R_VALID too */
        zcal_real v = f32_only ? (zcal_real)rand_f32(nonneg) : rand_real(nonneg);
        if ((i == T_R_FX || i == T_R_FY) && !(v > 0)) v = (zcal_real)1;
        *real_slot(c, i) = v;
    }
    for (i = (unsigned)model_terms[m]; i < 5u; i++) {
        c->camera.dist[i] = (rng_next() & 1u) ? (zcal_real)0 : -(zcal_real)0;
        c->std.dist[i] = (rng_next() & 1u) ? (zcal_real)0 : -(zcal_real)0;
    }
    c->dist = all_models[m];
    c->image_width = (uint32_t)(rng_next() >> 32) | 1u;
    c->image_height = (uint32_t)(rng_next() >> 40) + 1u;
    c->flags = (uint32_t)(rng_next() & ZCAL_BLOB_FLAGS_MASK);
    c->result_flags = (uint32_t)(rng_next() & ZCAL_BLOB_RESULT_FLAGS_MASK);
    /* not stored, ignored by the writer: anything, NaN included */
    c->std.valid_radius = (rng_next() & 1u) ? (zcal_real)f32_from_bits(0x7FC00000u) : -rand_real(1);
    c->init = (zcal_init_kind)(1 + (int)(rng_next() % 5u));
    c->stop = (zcal_stop_reason)(int)(rng_next() % 7u);
    c->iterations = (uint32_t)(rng_next() % (ZCAL_LM_HARD_MAX_ITER + 1u));
    c->points_used = (uint32_t)(rng_next() >> 32);
    c->outliers = (uint32_t)(rng_next() >> 32);
    c->views_used = (uint32_t)(rng_next() >> 32);
    c->views_rejected = (uint32_t)(rng_next() >> 32);
    for (i = 0; i < ZCAL_BLOB_TAGS; i++) {
        c->tag[i] = (uint32_t)(rng_next() >> 32);
    }
}

/* Read a blob that must be refused with `want`; out must stay as it was. */
static void expect_refused(const unsigned char *b, size_t len, zcal_status want)
{
    zcal_blob_calib out, before;
    zcal_status st;
    memset(&out, 0x5A, sizeof out);
    memcpy(&before, &out, sizeof out);
    st = zcal_blob_read(b, len, &out);
    if (st != want) {
        fail_msg("len %u: status %d, expected %d", (unsigned)len, (int)st, (int)want);
    }
    assert_memory_equal(&out, &before, sizeof out);
}

static const uint32_t both_formats[2] = {ZCAL_BLOB_REAL_F32, ZCAL_BLOB_REAL_F64};
static const uint32_t both_versions[2] = {T_V2, T_V1};

/* ==== CRC-32 =================================================================== */

static void test_crc32_check_value(void **state)
{
    static const char check[] = "123456789";
    (void)state;
    assert_int_equal(zcal_crc32(0u, check, 9u), 0xCBF43926u);
    assert_int_equal(zcal_crc32(0u, check, 0u), 0u);
    assert_int_equal(zcal_crc32(0u, NULL, 0u), 0u);
    assert_int_equal(zcal_crc32(0x12345678u, NULL, 5u), 0x12345678u);
    /* chaining gives the one-shot value, split anywhere */
    {
        size_t k;
        for (k = 0; k <= 9u; k++) {
            uint32_t c = zcal_crc32(0u, check, k);
            assert_int_equal(zcal_crc32(c, check + k, 9u - k), 0xCBF43926u);
        }
    }
}

static void test_crc32_matches_bitwise_definition(void **state)
{
    unsigned char buf[300];
    size_t n, i;
    (void)state;
    for (n = 0; n < sizeof buf; n += 7u) {
        for (i = 0; i < n; i++) buf[i] = (unsigned char)(rng_next() >> 56);
        assert_int_equal(zcal_crc32(0u, buf, n), ref_crc32(buf, n));
    }
    /* every single byte value */
    for (i = 0; i < 256u; i++) {
        buf[0] = (unsigned char)i;
        assert_int_equal(zcal_crc32(0u, buf, 1u), ref_crc32(buf, 1u));
    }
}

/* ==== Sizes and golden bytes ==================================================== */

static void test_blob_size(void **state)
{
    static const uint32_t bad[] = {0u, 1u, 2u, 3u, 5u, 6u, 7u, 9u, 16u, 32u, 64u, 0x0804u,
                                   0x80000004u, 0xFFFFFFFFu};
    size_t i;
    (void)state;
    assert_int_equal(ZCAL_BLOB_VERSION, 2u);
    assert_int_equal(ZCAL_BLOB_VERSION_1, 1u);
    assert_int_equal(zcal_blob_size(ZCAL_BLOB_REAL_F32), 172u);
    assert_int_equal(zcal_blob_size(ZCAL_BLOB_REAL_F64), 264u);
    assert_int_equal(ZCAL_BLOB_BYTES(4u), 172u);
    assert_int_equal(ZCAL_BLOB_BYTES(8u), 264u);
    assert_int_equal(ZCAL_BLOB_V1_BYTES(4u), 164u);
    assert_int_equal(ZCAL_BLOB_V1_BYTES(8u), 252u);
    assert_int_equal(ZCAL_BLOB_MAX_BYTES, 264u);
    assert_int_equal(ZCAL_BLOB_NUM_REALS, T_NUM_REALS);
    assert_int_equal(ZCAL_BLOB_V1_NUM_REALS, T_V1_NUM_REALS);
    assert_int_equal(ZCAL_BLOB_RESULT_FLAGS_MASK, ZCAL_RESULT_WEAK | ZCAL_RESULT_CORNERS_BEYOND_VALID |
                                                      ZCAL_RESULT_FOLD_IN_DATA);
    assert_int_equal(sizeof golden_v2_f32, 172u);
    assert_int_equal(sizeof golden_v2_f64, 264u);
    assert_int_equal(sizeof golden_v1_f32, 164u);
    assert_int_equal(sizeof golden_v1_f64, 252u);
    assert_int_equal(T_OFF_RFLAGS(4u) + 8u, 172u);
    assert_int_equal(T_OFF_RFLAGS(8u) + 8u, 264u);
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(zcal_blob_size(bad[i]), 0u);
    }
}

static void test_write_golden_bytes(void **state)
{
    zcal_blob_calib c;
    unsigned char buf[ZCAL_BLOB_MAX_BYTES + 16];
    size_t written, i;
    (void)state;
    zt_golden_calib(&c);
    for (i = 0; i < 2; i++) {
        uint32_t fmt = both_formats[i];
        written = 12345u;
        memset(buf, 0xCC, sizeof buf);
        assert_int_equal(zcal_blob_write(&c, fmt, buf, sizeof buf, &written), ZCAL_OK);
        assert_int_equal(written, golden_size(fmt));
        assert_memory_equal(buf, golden_bytes(fmt), golden_size(fmt));
        /* nothing written past the blob */
        {
            size_t k;
            for (k = written; k < sizeof buf; k++) assert_int_equal(buf[k], 0xCC);
        }
    }
    /* std.valid_radius is not stored: whatever it holds, the same bytes */
    {
        static const float junk[] = {-1.0f, 0.5f, FLT_MAX};
        size_t j;
        for (j = 0; j < 4; j++) {
            volatile zcal_real zero = 0;
            zt_golden_calib(&c);
            c.std.valid_radius = (j < 3) ? (zcal_real)junk[j] : zero / zero;
            for (i = 0; i < 2; i++) {
                uint32_t fmt = both_formats[i];
                assert_int_equal(zcal_blob_write(&c, fmt, buf, sizeof buf, &written), ZCAL_OK);
                assert_memory_equal(buf, golden_bytes(fmt), golden_size(fmt));
            }
        }
    }
}

static void test_read_golden_bytes(void **state)
{
    zcal_blob_calib want, got;
    size_t i;
    (void)state;
    zt_golden_calib(&want);
    for (i = 0; i < 2; i++) {
        memset(&got, 0x33, sizeof got);
        assert_int_equal(zcal_blob_read(golden_bytes(both_formats[i]), golden_size(both_formats[i]), &got),
                         ZCAL_OK);
        assert_same_calib(&got, &want);
        assert_std_valid_zero(&got);
        assert_true(got.camera.valid_radius == (zcal_real)0.75);
        assert_int_equal(got.result_flags, ZCAL_RESULT_CORNERS_BEYOND_VALID);
    }
}

/* Version 1 still reads: every field it stores as before, and the fields it
 * lacks as 0 (valid radius +0 = not limited, no result flags). */
static void test_read_golden_v1_bytes(void **state)
{
    zcal_blob_calib want, got, v2;
    size_t i;
    (void)state;
    golden_calib_v1(&want);
    zt_golden_calib(&v2);
    for (i = 0; i < 2; i++) {
        uint32_t fmt = both_formats[i];
        memset(&got, 0x33, sizeof got);
        assert_int_equal(zcal_blob_read(golden_bytes_v(T_V1, fmt), golden_size_v(T_V1, fmt), &got), ZCAL_OK);
        assert_same_calib(&got, &want);
        assert_std_valid_zero(&got);
        assert_true(same_real(got.camera.valid_radius, (zcal_real)0));
        assert_int_equal(got.result_flags, 0u);
        /* and apart from those two, what the version-2 golden blob holds */
        got.camera.valid_radius = v2.camera.valid_radius;
        got.result_flags = v2.result_flags;
        assert_same_calib(&got, &v2);
    }
}

/* Reading a version-1 blob and writing it back gives version 2: the same
 * header and reals, version and size updated, a +0 valid radius and no
 * result flags appended, a new CRC. */
static void test_v1_rewritten_as_v2(void **state)
{
    zcal_blob_calib c;
    unsigned char want[ZCAL_BLOB_MAX_BYTES], got[ZCAL_BLOB_MAX_BYTES];
    size_t i, written;
    (void)state;
    for (i = 0; i < 2; i++) {
        uint32_t fmt = both_formats[i];
        size_t n1 = golden_size_v(T_V1, fmt), n2 = golden_size(fmt);
        assert_int_equal(zcal_blob_read(golden_bytes_v(T_V1, fmt), n1, &c), ZCAL_OK);
        assert_int_equal(zcal_blob_write(&c, fmt, got, sizeof got, &written), ZCAL_OK);
        assert_int_equal(written, n2);
        memset(want, 0, sizeof want);
        memcpy(want, golden_bytes_v(T_V1, fmt), n1 - 4u);
        le_put(want, T_OFF_VERSION, 2u, 2u);
        le_put(want, T_OFF_SIZE, n2, 4u);
        fix_crc(want, n2);
        assert_memory_equal(got, want, n2);
    }
}

/* Each field lands at its documented offset: change one, see exactly its bytes change. */
static void test_layout_offsets(void **state)
{
    zcal_blob_calib c;
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    size_t fi, k;
    (void)state;
    for (fi = 0; fi < 2; fi++) {
        uint32_t fmt = both_formats[fi];
        size_t n = golden_size(fmt);
        unsigned i;
        /* integer fields: the 15 of the header, then (i = 15) the result flags */
        for (i = 0; i < 16u; i++) {
            size_t off = (i < 15u) ? T_OFF_WIDTH + 4u * i : T_OFF_RFLAGS(fmt);
            uint64_t v;
            zt_golden_calib(&c);
            switch (i) {
            case 0: c.image_width = 0x0A0B0C0Du; break;
            case 1: c.image_height = 0x01020304u; break;
            case 2: break; /* dist: the golden value, 5, at its offset */
            case 3: c.flags = 0x20u; break;
            case 4: c.init = ZCAL_INIT_RADIAL; break;
            case 5: c.stop = ZCAL_STOP_MAX_ITER; break;
            case 6: c.iterations = 1000u; break;
            case 7: c.points_used = 0xFFFFFFFFu; break;
            case 8: c.outliers = 0x7FFF0001u; break;
            case 9: c.views_used = 65535u; break;
            case 10: c.views_rejected = 0x10000u; break;
            case 15: c.result_flags = ZCAL_RESULT_WEAK | ZCAL_RESULT_FOLD_IN_DATA; break;
            default: c.tag[i - 11u] = 0xA1B2C3D4u ^ i; break;
            }
            assert_int_equal(zcal_blob_write(&c, fmt, b, sizeof b, NULL), ZCAL_OK);
            v = le_get(b, off, 4u);
            switch (i) {
            case 0: assert_int_equal(v, 0x0A0B0C0Du); break;
            case 1: assert_int_equal(v, 0x01020304u); break;
            case 2: assert_int_equal(v, 5u); break;
            case 3: assert_int_equal(v, 0x20u); break;
            case 4: assert_int_equal(v, 5u); break;
            case 5: assert_int_equal(v, 6u); break;
            case 6: assert_int_equal(v, 1000u); break;
            case 7: assert_int_equal(v, 0xFFFFFFFFu); break;
            case 8: assert_int_equal(v, 0x7FFF0001u); break;
            case 9: assert_int_equal(v, 65535u); break;
            case 10: assert_int_equal(v, 0x10000u); break;
            case 15: assert_int_equal(v, 5u); break;
            default: assert_int_equal(v, 0xA1B2C3D4u ^ i); break;
            }
            /* everything else before the CRC is unchanged */
            for (k = 0; k < n - 4u; k++) {
                if (k < off || k >= off + 4u) {
                    if (b[k] != golden_bytes(fmt)[k]) fail_msg("field %u: byte %u changed", i, (unsigned)k);
                }
            }
            assert_int_equal(le_get(b, n - 4u, 4u), ref_crc32(b, n - 4u));
        }
        /* reals, the valid radius last */
        for (i = 0; i < T_NUM_REALS; i++) {
            size_t off = T_OFF_REALS + (size_t)fmt * i;
            zt_golden_calib(&c);
            *real_slot(&c, i) = (zcal_real)1.5;
            assert_int_equal(zcal_blob_write(&c, fmt, b, sizeof b, NULL), ZCAL_OK);
            if (fmt == ZCAL_BLOB_REAL_F32) {
                assert_int_equal(le_get(b, off, 4u), 0x3FC00000u);
            } else {
                assert_true(le_get(b, off, 8u) == 0x3FF8000000000000ull);
            }
            for (k = 0; k < n - 4u; k++) {
                if ((k < off || k >= off + fmt) && b[k] != golden_bytes(fmt)[k]) {
                    fail_msg("real %u: byte %u changed", i, (unsigned)k);
                }
            }
        }
    }
}

/* ==== Round trips ================================================================ */

#ifdef ZCAL_REAL_FLOAT
#define NATIVE_FORMAT ZCAL_BLOB_REAL_F32
#else
#define NATIVE_FORMAT ZCAL_BLOB_REAL_F64
#endif

static void roundtrip_one(const zcal_blob_calib *c, uint32_t fmt)
{
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    zcal_blob_calib got;
    size_t written = 0;
    zcal_status st = zcal_blob_write(c, fmt, b, sizeof b, &written);
    if (st != ZCAL_OK) fail_msg("write: status %d", (int)st);
    assert_int_equal(written, zcal_blob_size(fmt));
    assert_int_equal(le_get(b, T_OFF_VERSION, 2u), ZCAL_BLOB_VERSION);
    memset(&got, 0x3C, sizeof got);
    assert_int_equal(zcal_blob_read(b, written, &got), ZCAL_OK);
    assert_same_calib(&got, c);
    assert_std_valid_zero(&got);
}

/* The native format keeps every value bit for bit over the whole finite range. */
static void test_roundtrip_native_random(void **state)
{
    zcal_blob_calib c;
    int t;
    (void)state;
    for (t = 0; t < 3000; t++) {
        rand_calib(&c, 0);
        roundtrip_one(&c, NATIVE_FORMAT);
    }
}

/* binary32 values survive both formats exactly in both builds (widening is
 * exact, narrowing back is exact): this covers float subnormals, which the
 * widening has to normalise. */
static void test_roundtrip_f32_values_both_formats(void **state)
{
    zcal_blob_calib c;
    int t;
    size_t i;
    (void)state;
    for (t = 0; t < 3000; t++) {
        rand_calib(&c, 1);
        for (i = 0; i < 2; i++) roundtrip_one(&c, both_formats[i]);
    }
}

/* Edge values of every field, one at a time. */
static void test_roundtrip_each_field_extremes(void **state)
{
    static const uint32_t u32s[] = {0u, 1u, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFFu};
    zcal_blob_calib c;
    size_t fi, j;
    unsigned i;
    (void)state;
    for (fi = 0; fi < 2; fi++) {
        uint32_t fmt = both_formats[fi];
        /* counters and tags take any u32 */
        for (j = 0; j < sizeof u32s / sizeof u32s[0]; j++) {
            for (i = 0; i < 8u; i++) {
                zt_golden_calib(&c);
                switch (i) {
                case 0: c.points_used = u32s[j]; break;
                case 1: c.outliers = u32s[j]; break;
                case 2: c.views_used = u32s[j]; break;
                case 3: c.views_rejected = u32s[j]; break;
                default: c.tag[i - 4u] = u32s[j]; break;
                }
                roundtrip_one(&c, fmt);
            }
            if (u32s[j] != 0u) {
                zt_golden_calib(&c);
                c.image_width = u32s[j];
                c.image_height = u32s[j];
                roundtrip_one(&c, fmt);
            }
        }
        zt_golden_calib(&c);
        c.iterations = 0u;
        roundtrip_one(&c, fmt);
        c.iterations = ZCAL_LM_HARD_MAX_ITER;
        roundtrip_one(&c, fmt);
        c.flags = ZCAL_BLOB_FLAGS_MASK;
        roundtrip_one(&c, fmt);
        for (j = 0; j <= ZCAL_BLOB_RESULT_FLAGS_MASK; j++) {
            c.result_flags = (uint32_t)j;
            roundtrip_one(&c, fmt);
        }
        for (j = 0; j < 5; j++) { /* ZCAL_INIT_ZHANG .. ZCAL_INIT_RADIAL */
            c.init = (zcal_init_kind)(1 + (int)j);
            roundtrip_one(&c, fmt);
        }
        for (j = 0; j < 7; j++) {
            c.stop = (zcal_stop_reason)(int)j;
            roundtrip_one(&c, fmt);
        }
        /* every model, with its unestimated terms at +0 and at -0 */
        for (j = 0; j < 5; j++) {
            int k;
            zt_golden_calib(&c);
            c.dist = all_models[j];
            for (k = model_terms[j]; k < 5; k++) {
                c.camera.dist[k] = (k & 1) ? -(zcal_real)0 : (zcal_real)0;
                c.std.dist[k] = (k & 1) ? (zcal_real)0 : -(zcal_real)0;
            }
            roundtrip_one(&c, fmt);
        }
        /* reals at the edges of binary32 (valid in both formats and builds);
         * for the valid radius this includes 0 and -0 ("not limited") */
        for (i = 0; i < T_NUM_REALS; i++) {
            static const float edge[] = {0.0f, -0.0f, FLT_MIN, FLT_MAX, 1.4e-45f, 1e-40f, 1.0f};
            for (j = 0; j < sizeof edge / sizeof edge[0]; j++) {
                zcal_real v = (zcal_real)edge[j];
                zt_golden_calib(&c);
                if ((i == T_R_FX || i == T_R_FY) && !(v > 0)) continue;
                *real_slot(&c, i) = v;
                roundtrip_one(&c, fmt);
                if (i == T_R_CX || i == T_R_CX + 1u || i == T_R_CX + 2u || (i >= T_R_K1 && i < T_R_STD)) {
                    *real_slot(&c, i) = -v; /* signed fields */
                    roundtrip_one(&c, fmt);
                }
            }
        }
    }
}

static void test_from_result(void **state)
{
    zcal_result res;
    zcal_options opt;
    zcal_blob_calib c, before, want;
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    (void)state;
    zt_golden_calib(&want);
    memset(&res, 0, sizeof res);
    memset(&opt, 0, sizeof opt);
    res.camera = want.camera;
    res.std = want.std;
    res.rms = want.rms;
    res.sigma = want.sigma;
    res.points_used = want.points_used;
    res.outliers = want.outliers;
    res.views_used = want.views_used;
    res.views_rejected = want.views_rejected;
    res.iterations = want.iterations;
    res.stop = want.stop;
    res.init = want.init;
    res.params = 129u;
    res.init_rms = 3.5;
    res.flags = want.result_flags;
    res.valid_radius = want.camera.valid_radius;
    res.std.valid_radius = 0.125; /* copied with std, never stored */
    opt.dist = want.dist;
    opt.flags = want.flags;
    want.tag[0] = want.tag[1] = want.tag[2] = want.tag[3] = 0u;

    memset(&c, 0x77, sizeof c);
    memcpy(&before, &c, sizeof c);
    assert_int_equal(zcal_blob_from_result(NULL, &opt, 640u, 480u, &c), ZCAL_ERR_NULL);
    assert_int_equal(zcal_blob_from_result(&res, NULL, 640u, 480u, &c), ZCAL_ERR_NULL);
    assert_memory_equal(&c, &before, sizeof c);
    assert_int_equal(zcal_blob_from_result(&res, &opt, 640u, 480u, NULL), ZCAL_ERR_NULL);
    assert_int_equal(zcal_blob_from_result(&res, &opt, 640u, 480u, &c), ZCAL_OK);
    assert_same_calib(&c, &want);
    assert_true(c.camera.valid_radius == (zcal_real)0.75);
    assert_int_equal(c.result_flags, ZCAL_RESULT_CORNERS_BEYOND_VALID);
    assert_int_equal(zcal_blob_write(&c, NATIVE_FORMAT, b, sizeof b, NULL), ZCAL_OK);
    /* the new init kinds and every result flag come through */
    res.init = ZCAL_INIT_SEARCH;
    res.flags = ZCAL_RESULT_WEAK | ZCAL_RESULT_CORNERS_BEYOND_VALID | ZCAL_RESULT_FOLD_IN_DATA;
    res.camera.valid_radius = 0;
    assert_int_equal(zcal_blob_from_result(&res, &opt, 640u, 480u, &c), ZCAL_OK);
    assert_int_equal(c.init, ZCAL_INIT_SEARCH);
    assert_int_equal(c.result_flags, 0x07u);
    assert_true(same_real(c.camera.valid_radius, (zcal_real)0));
    roundtrip_one(&c, NATIVE_FORMAT);
    /* copied as given; an unknown result flag is the writer's to refuse */
    res.flags = 0x08u;
    assert_int_equal(zcal_blob_from_result(&res, &opt, 640u, 480u, &c), ZCAL_OK);
    assert_int_equal(c.result_flags, 0x08u);
    assert_int_equal(zcal_blob_write(&c, NATIVE_FORMAT, b, sizeof b, NULL), ZCAL_ERR_ARG);
}

/* ==== Exhaustive corruption ======================================================= */

/* Every proper prefix, and every extension by up to 8 bytes, is refused:
 * both versions (a version-2 blob cut to a version-1 size included). */
static void test_every_truncation_refused(void **state)
{
    unsigned char b[ZCAL_BLOB_MAX_BYTES + 8];
    size_t fi, vi, len;
    (void)state;
    for (fi = 0; fi < 2; fi++) {
        uint32_t fmt = both_formats[fi];
        size_t n = golden_size(fmt);
        for (vi = 0; vi < 2; vi++) {
            size_t nv = golden_size_v(both_versions[vi], fmt);
            memset(b, 0, sizeof b);
            memcpy(b, golden_bytes_v(both_versions[vi], fmt), nv);
            for (len = 0; len < nv; len++) {
                expect_refused(b, len, ZCAL_ERR_BLOB_SIZE);
            }
            for (len = nv + 1u; len <= nv + 8u; len++) {
                expect_refused(b, len, ZCAL_ERR_BLOB_SIZE);
            }
        }
        /* a blob written by zcal_blob_write, too (not just the golden one) */
        {
            zcal_blob_calib c;
            rand_calib(&c, 1);
            assert_int_equal(zcal_blob_write(&c, fmt, b, sizeof b, NULL), ZCAL_OK);
            for (len = 0; len < n; len++) expect_refused(b, len, ZCAL_ERR_BLOB_SIZE);
        }
    }
}

/* Status a single-bit flip at byte k must produce (order of checks in zcal_blob.h). */
static zcal_status flip_status(size_t k)
{
    if (k < 4u) return ZCAL_ERR_BLOB_MAGIC;
    if (k < 6u) return ZCAL_ERR_BLOB_VERSION;
    if (k >= 8u && k < 12u) return ZCAL_ERR_BLOB_SIZE;
    return ZCAL_ERR_BLOB_CRC; /* includes the real-format field and the CRC itself */
}

/* Every bit of a version-2 golden blob, a version-1 golden blob and a
 * written blob. (No single flip turns version 2 into 1 or back: 2 ^ 1 = 3
 * takes two bits.) */
static void test_every_bit_flip_refused(void **state)
{
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    size_t fi, k;
    int bit, t;
    (void)state;
    for (t = 0; t < 3; t++) {
        for (fi = 0; fi < 2; fi++) {
            uint32_t fmt = both_formats[fi];
            size_t n = (t == 1) ? golden_size_v(T_V1, fmt) : golden_size(fmt);
            if (t == 0) {
                memcpy(b, golden_bytes(fmt), n);
            } else if (t == 1) {
                memcpy(b, golden_bytes_v(T_V1, fmt), n);
            } else {
                zcal_blob_calib c;
                rand_calib(&c, 1);
                assert_int_equal(zcal_blob_write(&c, fmt, b, sizeof b, NULL), ZCAL_OK);
            }
            for (k = 0; k < n; k++) {
                for (bit = 0; bit < 8; bit++) {
                    b[k] ^= (unsigned char)(1u << bit);
                    expect_refused(b, n, flip_status(k));
                    b[k] ^= (unsigned char)(1u << bit);
                }
            }
            /* and the unflipped blob still reads */
            {
                zcal_blob_calib out;
                assert_int_equal(zcal_blob_read(b, n, &out), ZCAL_OK);
            }
        }
    }
}

/* Random multi-byte damage (fixed seed), both versions: never accepted. */
static void test_random_damage_refused(void **state)
{
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    zcal_blob_calib out;
    int t, j;
    (void)state;
    for (t = 0; t < 8000; t++) {
        uint32_t fmt = both_formats[t & 1];
        uint32_t ver = both_versions[(t >> 1) & 1];
        size_t n = golden_size_v(ver, fmt);
        int hits = 2 + (int)(rng_next() % 6u);
        memcpy(b, golden_bytes_v(ver, fmt), n);
        for (j = 0; j < hits; j++) {
            size_t k = 12u + (size_t)(rng_next() % (n - 12u)); /* keep magic/version/size */
            b[k] = (unsigned char)(b[k] ^ (unsigned char)(1u + (rng_next() % 255u)));
        }
        if (memcmp(b, golden_bytes_v(ver, fmt), n) == 0) continue;
        assert_int_equal(zcal_blob_read(b, n, &out), ZCAL_ERR_BLOB_CRC);
    }
}

/* ==== Content rules: CRC right, fields wrong ========================================== */

/* Patch `bytes` at `off` of a golden blob of version ver, fix the CRC, read
 * it: expect `want`; on ZCAL_OK give the record in *got (may be NULL). */
static void expect_patched_v(uint32_t ver, uint32_t fmt, size_t off, uint64_t v, size_t bytes,
                             zcal_status want, zcal_blob_calib *got)
{
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    size_t n = golden_size_v(ver, fmt);
    memcpy(b, golden_bytes_v(ver, fmt), n);
    le_put(b, off, v, bytes);
    fix_crc(b, n);
    if (want == ZCAL_OK) {
        zcal_blob_calib out;
        zcal_status st = zcal_blob_read(b, n, &out);
        if (st != ZCAL_OK) fail_msg("v%u off %u: status %d, expected OK", (unsigned)ver, (unsigned)off, (int)st);
        if (got != NULL) *got = out;
        return;
    }
    expect_refused(b, n, want);
}

static void patch_real_v(uint32_t ver, uint32_t fmt, unsigned i, double v, zcal_status want)
{
    size_t off = T_OFF_REALS + (size_t)fmt * i;
    if (fmt == ZCAL_BLOB_REAL_F32) {
        expect_patched_v(ver, fmt, off, f32_bits((float)v), 4u, want, NULL);
    } else {
        expect_patched_v(ver, fmt, off, f64_bits(v), 8u, want, NULL);
    }
}

static void test_header_fields_checked(void **state)
{
    size_t fi, vi;
    (void)state;
    for (fi = 0; fi < 2; fi++) {
        uint32_t fmt = both_formats[fi];
        for (vi = 0; vi < 2; vi++) {
            uint32_t ver = both_versions[vi];
            uint32_t other = (ver == T_V1) ? T_V2 : T_V1;
            size_t n = golden_size_v(ver, fmt);
            const zcal_status C = ZCAL_ERR_BLOB_CONTENT;
            expect_patched_v(ver, fmt, T_OFF_MAGIC, 0x4C41435Bu, 4u, ZCAL_ERR_BLOB_MAGIC, NULL);
            expect_patched_v(ver, fmt, T_OFF_MAGIC, 0x5A43414Cu, 4u, ZCAL_ERR_BLOB_MAGIC, NULL); /* big-endian magic */
            expect_patched_v(ver, fmt, T_OFF_VERSION, 0u, 2u, ZCAL_ERR_BLOB_VERSION, NULL);
            expect_patched_v(ver, fmt, T_OFF_VERSION, 3u, 2u, ZCAL_ERR_BLOB_VERSION, NULL);
            expect_patched_v(ver, fmt, T_OFF_VERSION, 0x100u, 2u, ZCAL_ERR_BLOB_VERSION, NULL);
            expect_patched_v(ver, fmt, T_OFF_VERSION, 0x100u | ver, 2u, ZCAL_ERR_BLOB_VERSION, NULL);
            expect_patched_v(ver, fmt, T_OFF_VERSION, (uint64_t)ver << 8, 2u, ZCAL_ERR_BLOB_VERSION, NULL); /* big-endian */
            expect_patched_v(ver, fmt, T_OFF_VERSION, 0xFFFFu, 2u, ZCAL_ERR_BLOB_VERSION, NULL);
            /* the other known version on this length: the layout and the
             * size disagree, like a real format that does not fit the size */
            expect_patched_v(ver, fmt, T_OFF_VERSION, other, 2u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_SIZE, n - 1u, 4u, ZCAL_ERR_BLOB_SIZE, NULL);
            expect_patched_v(ver, fmt, T_OFF_SIZE, n + 1u, 4u, ZCAL_ERR_BLOB_SIZE, NULL);
            expect_patched_v(ver, fmt, T_OFF_SIZE, n + 0x10000u, 4u, ZCAL_ERR_BLOB_SIZE, NULL);
            expect_patched_v(ver, fmt, T_OFF_SIZE, golden_size_v(other, fmt), 4u, ZCAL_ERR_BLOB_SIZE, NULL);
            /* the real format must agree with the length, and be known */
            expect_patched_v(ver, fmt, T_OFF_REAL, fmt == 4u ? 8u : 4u, 2u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_REAL, 0u, 2u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_REAL, 2u, 2u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_REAL, 16u, 2u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_REAL, fmt + 0x100u, 2u, C, NULL);
        }
        /* a garbage buffer: magic first, then length */
        {
            static const unsigned char junk[3] = {'Z', 'C', 'A'};
            static const unsigned char other[20] = {'P', 'K', 3, 4};
            expect_refused(junk, sizeof junk, ZCAL_ERR_BLOB_SIZE);
            expect_refused(other, sizeof other, ZCAL_ERR_BLOB_MAGIC);
            expect_refused(other, 4u, ZCAL_ERR_BLOB_MAGIC);
            expect_refused(golden_bytes(fmt), 15u, ZCAL_ERR_BLOB_SIZE);
            expect_refused(golden_bytes_v(T_V1, fmt), 15u, ZCAL_ERR_BLOB_SIZE);
        }
    }
}

/* Every size a (version, format) pair could claim, with a header of each
 * version and each format and a right CRC: only the pair's own is read. */
static void test_version_size_pairs(void **state)
{
    static const uint32_t vers[2] = {T_V1, T_V2};
    static const size_t sizes[4] = {164u, 172u, 252u, 264u};
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    size_t vi, fi, si;
    (void)state;
    for (vi = 0; vi < 2; vi++) {
        for (fi = 0; fi < 2; fi++) {
            uint32_t fmt = both_formats[fi];
            for (si = 0; si < 4; si++) {
                size_t n = sizes[si];
                zcal_blob_calib out;
                /* the golden bytes of this (version, format), cut or padded with zeros */
                size_t ng = golden_size_v(vers[vi], fmt);
                memset(b, 0, sizeof b);
                memcpy(b, golden_bytes_v(vers[vi], fmt), ng < n ? ng - 4u : n - 4u);
                le_put(b, T_OFF_SIZE, n, 4u);
                fix_crc(b, n);
                if (n == ng) {
                    assert_int_equal(zcal_blob_read(b, n, &out), ZCAL_OK);
                } else {
                    expect_refused(b, n, ZCAL_ERR_BLOB_CONTENT);
                }
            }
        }
    }
}

static void test_integer_fields_checked(void **state)
{
    size_t fi, vi;
    (void)state;
    for (fi = 0; fi < 2; fi++) {
        uint32_t fmt = both_formats[fi];
        const zcal_status C = ZCAL_ERR_BLOB_CONTENT;
        for (vi = 0; vi < 2; vi++) {
            uint32_t ver = both_versions[vi];
            zcal_blob_calib got;
            expect_patched_v(ver, fmt, T_OFF_WIDTH, 0u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_HEIGHT, 0u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_DIST, 3u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_DIST, 6u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_DIST, 0x80000005u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_DIST, 0xFFFFFFFFu, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_FLAGS, 0x40u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_FLAGS, 0x80000001u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_INIT, 0u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_INIT, 6u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_INIT, 0x80000001u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_INIT, 0xFFFFFFFFu, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_STOP, 7u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_STOP, 0xFFFFFFFFu, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_ITER, ZCAL_LM_HARD_MAX_ITER + 1u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_ITER, 0xFFFFFFFFu, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_DIST, 0x7FFFFFFFu, 4u, C, NULL); /* the *_FORCE_INT32 members */
            expect_patched_v(ver, fmt, T_OFF_INIT, 0x7FFFFFFFu, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_STOP, 0x7FFFFFFFu, 4u, C, NULL);
            /* golden has all five terms: a smaller model leaves nonzero terms it does not estimate */
            expect_patched_v(ver, fmt, T_OFF_DIST, 4u, 4u, C, NULL);
            expect_patched_v(ver, fmt, T_OFF_DIST, 0u, 4u, C, NULL);
            /* init 1..3 in both versions */
            expect_patched_v(ver, fmt, T_OFF_INIT, 2u, 4u, ZCAL_OK, &got);
            assert_int_equal(got.init, ZCAL_INIT_FALLBACK);
            expect_patched_v(ver, fmt, T_OFF_INIT, 3u, 4u, ZCAL_OK, &got);
            assert_int_equal(got.init, ZCAL_INIT_GUESS);
        }
        /* the search and radial starts exist from version 2 on */
        {
            zcal_blob_calib got;
            expect_patched_v(T_V2, fmt, T_OFF_INIT, 4u, 4u, ZCAL_OK, &got);
            assert_int_equal(got.init, ZCAL_INIT_SEARCH);
            expect_patched_v(T_V2, fmt, T_OFF_INIT, 5u, 4u, ZCAL_OK, &got);
            assert_int_equal(got.init, ZCAL_INIT_RADIAL);
            expect_patched_v(T_V1, fmt, T_OFF_INIT, 4u, 4u, C, NULL);
            expect_patched_v(T_V1, fmt, T_OFF_INIT, 5u, 4u, C, NULL);
        }
        /* result flags (version 2): bits 0..2 only */
        {
            zcal_blob_calib got;
            size_t off = T_OFF_RFLAGS(fmt);
            uint32_t bit;
            for (bit = 3; bit < 32; bit++) {
                expect_patched_v(T_V2, fmt, off, (uint64_t)1u << bit, 4u, C, NULL);
                expect_patched_v(T_V2, fmt, off, ((uint64_t)1u << bit) | 0x07u, 4u, C, NULL);
            }
            expect_patched_v(T_V2, fmt, off, 0xFFFFFFFFu, 4u, C, NULL);
            expect_patched_v(T_V2, fmt, off, 0xFFFFFFF8u, 4u, C, NULL);
            for (bit = 0; bit <= ZCAL_BLOB_RESULT_FLAGS_MASK; bit++) {
                expect_patched_v(T_V2, fmt, off, bit, 4u, ZCAL_OK, &got);
                assert_int_equal(got.result_flags, bit);
            }
        }
    }
}

static void test_real_fields_checked(void **state)
{
    size_t fi, vi;
    unsigned i;
    (void)state;
    for (fi = 0; fi < 2; fi++) {
        uint32_t fmt = both_formats[fi];
        const zcal_status C = ZCAL_ERR_BLOB_CONTENT;
        for (vi = 0; vi < 2; vi++) {
            uint32_t ver = both_versions[vi];
            unsigned nr = num_reals(ver);
            /* every real: NaN (quiet, signalling, negative) and both infinities */
            for (i = 0; i < nr; i++) {
                size_t off = T_OFF_REALS + (size_t)fmt * i;
                if (fmt == ZCAL_BLOB_REAL_F32) {
                    expect_patched_v(ver, fmt, off, 0x7FC00000u, 4u, C, NULL);
                    expect_patched_v(ver, fmt, off, 0x7F800001u, 4u, C, NULL);
                    expect_patched_v(ver, fmt, off, 0xFFC00000u, 4u, C, NULL);
                    expect_patched_v(ver, fmt, off, 0x7F800000u, 4u, C, NULL);
                    expect_patched_v(ver, fmt, off, 0xFF800000u, 4u, C, NULL);
                } else {
                    expect_patched_v(ver, fmt, off, 0x7FF8000000000000ull, 8u, C, NULL);
                    expect_patched_v(ver, fmt, off, 0x7FF0000000000001ull, 8u, C, NULL);
                    expect_patched_v(ver, fmt, off, 0xFFF8000000000000ull, 8u, C, NULL);
                    expect_patched_v(ver, fmt, off, 0x7FF0000000000000ull, 8u, C, NULL);
                    expect_patched_v(ver, fmt, off, 0xFFF0000000000000ull, 8u, C, NULL);
                }
            }
            /* focal lengths positive */
            patch_real_v(ver, fmt, T_R_FX, 0.0, C);
            patch_real_v(ver, fmt, T_R_FX, -0.0, C);
            patch_real_v(ver, fmt, T_R_FX, -812.5, C);
            patch_real_v(ver, fmt, T_R_FY, 0.0, C);
            patch_real_v(ver, fmt, T_R_FY, -1.0, C);
            /* standard deviations, rms, sigma (and the valid radius) not negative */
            for (i = T_R_STD; i < nr; i++) {
                patch_real_v(ver, fmt, i, -0.5, C);
                patch_real_v(ver, fmt, i, -1.4e-45, C); /* negative subnormal (binary32 and binary64) */
            }
        }
        /* the valid radius: 0 and -0 (not limited) and any positive value read */
        {
            static const double ok[] = {0.0, -0.0, 1.4e-45, 1.0, 10.0, 3.0e38};
            size_t j;
            for (j = 0; j < sizeof ok / sizeof ok[0]; j++) {
                zcal_blob_calib got;
                size_t off = T_OFF_REALS + (size_t)fmt * T_R_VALID;
                if (fmt == ZCAL_BLOB_REAL_F32) {
                    expect_patched_v(T_V2, fmt, off, f32_bits((float)ok[j]), 4u, ZCAL_OK, &got);
                } else {
                    expect_patched_v(T_V2, fmt, off, f64_bits(ok[j]), 8u, ZCAL_OK, &got);
                }
                /* as stored: a binary32 blob holds the value rounded to binary32 */
                assert_true(same_real(got.camera.valid_radius, fmt == ZCAL_BLOB_REAL_F32
                                                                    ? (zcal_real)(float)ok[j]
                                                                    : (zcal_real)ok[j]));
                assert_std_valid_zero(&got);
            }
        }
    }
    /* fx = 1e-300 is positive in binary64 but 0 in binary32: a float build
     * must refuse the binary64 blob, a double build must accept it */
    for (vi = 0; vi < 2; vi++) {
        unsigned char b[ZCAL_BLOB_MAX_BYTES];
        zcal_blob_calib out;
        size_t n = golden_size_v(both_versions[vi], ZCAL_BLOB_REAL_F64);
        memcpy(b, golden_bytes_v(both_versions[vi], ZCAL_BLOB_REAL_F64), n);
        le_put(b, T_OFF_REALS + 8u * T_R_FX, f64_bits(1e-300), 8u);
        fix_crc(b, n);
#ifdef ZCAL_REAL_FLOAT
        expect_refused(b, n, ZCAL_ERR_BLOB_CONTENT);
#else
        assert_int_equal(zcal_blob_read(b, n, &out), ZCAL_OK);
        assert_true(out.camera.fx == 1e-300);
#endif
        (void)out;
    }
    /* a valid radius beyond binary32 in a binary64 blob: a float build refuses it */
    {
        zcal_blob_calib got;
#ifdef ZCAL_REAL_FLOAT
        expect_patched_v(T_V2, ZCAL_BLOB_REAL_F64, T_OFF_REALS + 8u * T_R_VALID, f64_bits(1e39), 8u,
                         ZCAL_ERR_BLOB_CONTENT, NULL);
        (void)got;
#else
        expect_patched_v(T_V2, ZCAL_BLOB_REAL_F64, T_OFF_REALS + 8u * T_R_VALID, f64_bits(1e39), 8u,
                         ZCAL_OK, &got);
        assert_true(got.camera.valid_radius == 1e39);
#endif
    }
    /* unestimated terms must be zero: K1K2 model, k3 or p1 nonzero, or their std */
    {
        unsigned char b[ZCAL_BLOB_MAX_BYTES];
        zcal_blob_calib c, out;
        unsigned j;
        for (fi = 0; fi < 2; fi++) {
            uint32_t fmt = both_formats[fi];
            size_t n = golden_size(fmt);
            zt_golden_calib(&c);
            c.dist = ZCAL_DIST_K1K2;
            c.camera.dist[2] = c.camera.dist[3] = c.camera.dist[4] = 0;
            c.std.dist[2] = c.std.dist[3] = c.std.dist[4] = 0;
            assert_int_equal(zcal_blob_write(&c, fmt, b, sizeof b, NULL), ZCAL_OK);
            assert_int_equal(zcal_blob_read(b, n, &out), ZCAL_OK);
            for (j = T_R_K1 + 2u; j < T_R_RMS; j++) {
                size_t off;
                if (j >= T_R_K1 + 5u && j < T_R_STD + 7u) continue; /* std fx..k2 may be nonzero */
                off = T_OFF_REALS + (size_t)fmt * j;
                {
                    unsigned char p[ZCAL_BLOB_MAX_BYTES];
                    memcpy(p, b, n);
                    if (fmt == ZCAL_BLOB_REAL_F32) le_put(p, off, f32_bits(1e-3f), 4u);
                    else le_put(p, off, f64_bits(1e-3), 8u);
                    fix_crc(p, n);
                    expect_refused(p, n, ZCAL_ERR_BLOB_CONTENT);
                }
            }
        }
    }
}

/* ==== Writer contract ================================================================== */

static void test_write_arguments(void **state)
{
    zcal_blob_calib c;
    unsigned char buf[ZCAL_BLOB_MAX_BYTES + 8], before[sizeof buf];
    size_t written, fi;
    static const uint32_t bad_fmt[] = {0u, 1u, 2u, 3u, 5u, 16u, 0x0804u, 0xFFFFFFFFu};
    (void)state;
    zt_golden_calib(&c);
    memset(buf, 0xEE, sizeof buf);
    memcpy(before, buf, sizeof buf);
    written = 777u;
    assert_int_equal(zcal_blob_write(NULL, ZCAL_BLOB_REAL_F64, buf, sizeof buf, &written), ZCAL_ERR_NULL);
    assert_int_equal(zcal_blob_write(&c, ZCAL_BLOB_REAL_F64, NULL, sizeof buf, &written), ZCAL_ERR_NULL);
    for (fi = 0; fi < sizeof bad_fmt / sizeof bad_fmt[0]; fi++) {
        assert_int_equal(zcal_blob_write(&c, bad_fmt[fi], buf, sizeof buf, &written), ZCAL_ERR_ARG);
    }
    for (fi = 0; fi < 2; fi++) {
        uint32_t fmt = both_formats[fi];
        size_t n = golden_size(fmt);
        size_t cap;
        for (cap = 0; cap < n; cap++) {
            assert_int_equal(zcal_blob_write(&c, fmt, buf, cap, &written), ZCAL_ERR_BLOB_SIZE);
        }
        assert_memory_equal(buf, before, sizeof buf);
        assert_int_equal(written, 777u);
        /* exact capacity, no written pointer, unaligned destination */
        assert_int_equal(zcal_blob_write(&c, fmt, buf + 1, n, NULL), ZCAL_OK);
        assert_memory_equal(buf + 1, golden_bytes(fmt), n);
        assert_int_equal(buf[0], 0xEE);
        assert_int_equal(buf[n + 1], 0xEE);
        memcpy(buf, before, sizeof buf);
    }
    /* the reader reads only len bytes, at any alignment, both versions */
    {
        zcal_blob_calib out, want;
        zt_golden_calib(&want);
        memset(buf, 0xEE, sizeof buf);
        memcpy(buf + 3, golden_v2_f32, sizeof golden_v2_f32);
        assert_int_equal(zcal_blob_read(buf + 3, sizeof golden_v2_f32, &out), ZCAL_OK);
        assert_same_calib(&out, &want);
        golden_calib_v1(&want);
        memset(buf, 0xEE, sizeof buf);
        memcpy(buf + 5, golden_v1_f64, sizeof golden_v1_f64);
        assert_int_equal(zcal_blob_read(buf + 5, sizeof golden_v1_f64, &out), ZCAL_OK);
        assert_same_calib(&out, &want);
        assert_int_equal(zcal_blob_read(NULL, sizeof golden_v2_f32, &out), ZCAL_ERR_NULL);
        assert_int_equal(zcal_blob_read(golden_v2_f32, sizeof golden_v2_f32, NULL), ZCAL_ERR_NULL);
        assert_int_equal(zcal_blob_read(NULL, 0u, NULL), ZCAL_ERR_NULL);
    }
}

/* The writer refuses what the reader would refuse; nothing is written then. */
static void expect_write_refused(const zcal_blob_calib *c, zcal_status want)
{
    unsigned char buf[ZCAL_BLOB_MAX_BYTES], before[sizeof buf];
    size_t written = 4242u;
    size_t fi;
    for (fi = 0; fi < 2; fi++) {
        zcal_status st;
        memset(buf, 0x11, sizeof buf);
        memcpy(before, buf, sizeof buf);
        st = zcal_blob_write(c, both_formats[fi], buf, sizeof buf, &written);
        if (st != want) fail_msg("format %u: status %d, expected %d", (unsigned)both_formats[fi], (int)st, (int)want);
        assert_memory_equal(buf, before, sizeof buf);
        assert_int_equal(written, 4242u);
    }
}

static void test_write_content_rules(void **state)
{
    zcal_blob_calib c;
    unsigned i;
    volatile zcal_real big = ZCAL_REAL_MAX;
    const zcal_real inf = big * (zcal_real)2;
    volatile zcal_real zero = 0;
    const zcal_real nan = zero / zero;
    (void)state;
    for (i = 0; i < T_NUM_REALS; i++) {
        zt_golden_calib(&c);
        *real_slot(&c, i) = nan;
        expect_write_refused(&c, ZCAL_ERR_NONFINITE);
        *real_slot(&c, i) = inf;
        expect_write_refused(&c, ZCAL_ERR_NONFINITE);
        *real_slot(&c, i) = -inf;
        expect_write_refused(&c, ZCAL_ERR_NONFINITE);
    }
    zt_golden_calib(&c); c.image_width = 0; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.image_height = 0; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.dist = (zcal_dist_model)3; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.dist = (zcal_dist_model)-1; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.dist = ZCAL_DIST_K1K2P1P2; expect_write_refused(&c, ZCAL_ERR_ARG); /* k3 != 0 */
    zt_golden_calib(&c); c.dist = ZCAL_DIST_K1K2P1P2; c.camera.dist[4] = 0; expect_write_refused(&c, ZCAL_ERR_ARG); /* std k3 */
    zt_golden_calib(&c); c.flags = 0x40u; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.init = ZCAL_INIT_NONE; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.init = (zcal_init_kind)6; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.result_flags = 0x08u; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.result_flags = 0x80000000u; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.result_flags = 0xFFFFFFFFu; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.result_flags = 0x0Fu; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.camera.valid_radius = -(zcal_real)1; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.camera.valid_radius = -ZCAL_REAL_MIN; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.stop = (zcal_stop_reason)7; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.iterations = ZCAL_LM_HARD_MAX_ITER + 1u; expect_write_refused(&c, ZCAL_ERR_ARG);
    /* the members that only keep the enums int-sized are not values */
    zt_golden_calib(&c); c.dist = ZCAL_DIST_FORCE_INT32; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.init = ZCAL_INIT_FORCE_INT32; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.stop = ZCAL_STOP_FORCE_INT32; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.camera.fx = 0; expect_write_refused(&c, ZCAL_ERR_ARG);
    zt_golden_calib(&c); c.camera.fy = -(zcal_real)1; expect_write_refused(&c, ZCAL_ERR_ARG);
    for (i = T_R_STD; i < T_NUM_REALS; i++) {
        zt_golden_calib(&c);
        *real_slot(&c, i) = -(zcal_real)0.25;
        expect_write_refused(&c, ZCAL_ERR_ARG);
    }
#ifndef ZCAL_REAL_FLOAT
    /* positive in double, zero in binary32: refused in binary32 only */
    {
        unsigned char b[ZCAL_BLOB_MAX_BYTES];
        zt_golden_calib(&c);
        c.camera.fy = 1e-46;
        assert_int_equal(zcal_blob_write(&c, ZCAL_BLOB_REAL_F32, b, sizeof b, NULL), ZCAL_ERR_ARG);
        roundtrip_one(&c, ZCAL_BLOB_REAL_F64);
        c.camera.fy = 1e39; /* beyond binary32 */
        assert_int_equal(zcal_blob_write(&c, ZCAL_BLOB_REAL_F32, b, sizeof b, NULL), ZCAL_ERR_ARG);
        roundtrip_one(&c, ZCAL_BLOB_REAL_F64);
        zt_golden_calib(&c);
        c.camera.valid_radius = 1e39; /* beyond binary32 */
        assert_int_equal(zcal_blob_write(&c, ZCAL_BLOB_REAL_F32, b, sizeof b, NULL), ZCAL_ERR_ARG);
        roundtrip_one(&c, ZCAL_BLOB_REAL_F64);
        c.camera.valid_radius = 1e-46; /* 0 in binary32: still >= 0, so stored as +0 */
        assert_int_equal(zcal_blob_write(&c, ZCAL_BLOB_REAL_F32, b, sizeof b, NULL), ZCAL_OK);
        assert_int_equal(le_get(b, T_OFF_REALS + 4u * T_R_VALID, 4u), 0u);
    }
#endif
    /* -0.0 is not negative: accepted and kept */
    zt_golden_calib(&c);
    c.rms = -(zcal_real)0;
    c.std.cx = -(zcal_real)0;
    c.camera.valid_radius = -(zcal_real)0;
    roundtrip_one(&c, ZCAL_BLOB_REAL_F32);
    roundtrip_one(&c, ZCAL_BLOB_REAL_F64);
    /* new in version 2: the search and radial starts, a valid radius of 0 */
    zt_golden_calib(&c); c.init = ZCAL_INIT_SEARCH;
    roundtrip_one(&c, ZCAL_BLOB_REAL_F32); roundtrip_one(&c, ZCAL_BLOB_REAL_F64);
    zt_golden_calib(&c); c.init = ZCAL_INIT_RADIAL;
    roundtrip_one(&c, ZCAL_BLOB_REAL_F32); roundtrip_one(&c, ZCAL_BLOB_REAL_F64);
    zt_golden_calib(&c); c.camera.valid_radius = 0;
    roundtrip_one(&c, ZCAL_BLOB_REAL_F32); roundtrip_one(&c, ZCAL_BLOB_REAL_F64);
    /* std.valid_radius is not stored, so not checked: NaN, infinite, negative written, 0 read */
    zt_golden_calib(&c); c.std.valid_radius = nan;
    roundtrip_one(&c, ZCAL_BLOB_REAL_F32); roundtrip_one(&c, ZCAL_BLOB_REAL_F64);
    zt_golden_calib(&c); c.std.valid_radius = -inf;
    roundtrip_one(&c, ZCAL_BLOB_REAL_F32); roundtrip_one(&c, ZCAL_BLOB_REAL_F64);
    zt_golden_calib(&c); c.std.valid_radius = -(zcal_real)3;
    roundtrip_one(&c, ZCAL_BLOB_REAL_F32); roundtrip_one(&c, ZCAL_BLOB_REAL_F64);
}

/* ==== binary32 <-> binary64 conversion rule ============================================ */

/* The binary32 value a binary64 value rounds to (nearest, ties to even), or
 * 0 with *ok = 0 when it rounds beyond FLT_MAX. The host cast does the
 * rounding; only the overflow boundary is decided here, because converting
 * an out-of-range double to float is undefined in ISO C. */
static float expect_narrow(double d, int *ok)
{
    const double limit = 340282356779733661637539395458142568448.0; /* 2^128 - 2^103 */
    double a = d < 0 ? -d : d;
    *ok = 1;
    if (a >= limit) {
        *ok = 0;
        return 0.0f;
    }
    if (a > (double)FLT_MAX) return d < 0 ? -FLT_MAX : FLT_MAX;
    return (float)d;
}

static const double narrow_cases[] = {
    0.0, -0.0, 1.0, -1.0, 0.1, 1.0 / 3.0, 812.123456789012345,
    1.0 + 5.9604644775390625e-08,                 /* 1 + 2^-24: tie, to even (1) */
    1.0 + 1.7881393432617188e-07,                 /* 1 + 3*2^-24: tie, to even (up) */
    1.0 + 5.9604644775390625e-08 + 2.220446049250313e-16, /* just above the tie: up */
    16777217.0,                                   /* 2^24 + 1: tie, down to even */
    16777219.0,                                   /* 2^24 + 3: tie, up to even */
    3.4028234663852886e+38,                       /* FLT_MAX */
    3.4028235677973362e+38,                       /* just below FLT_MAX + half ulp: FLT_MAX */
    3.4028235677973366e+38,                       /* FLT_MAX + half ulp: tie, to even = overflow */
    3.5e+38, 1e+39, 1e+300, 1.7976931348623157e+308,
    1.1754943508222875e-38,                       /* FLT_MIN */
    1.1754942106924411e-38,                       /* largest binary32 subnormal */
    1.1754942807573643e-38,                       /* between largest subnormal and FLT_MIN: tie, to even (FLT_MIN) */
    1.401298464324817e-45,                        /* 2^-149, smallest subnormal */
    7.006492321624085e-46,                        /* 2^-150: tie, to even (0) */
    7.006492321624087e-46,                        /* just above 2^-150: 2^-149 */
    7.006492321624084e-46,                        /* just below 2^-150: 0 */
    2.1019476964872256e-45,                       /* 1.5 * 2^-149: tie, to even (2 * 2^-149) */
    3.5032461608120427e-45,                       /* 2.5 * 2^-149: tie, to even (2 * 2^-149) */
    1e-40, 1e-44, 1e-46, 1e-300, 2.2250738585072014e-308, 4.9406564584124654e-324,
};

/* Narrow one binary64 value through the library, in this build's direction:
 * double build: write binary32 and look at the stored bits;
 * float build: read a crafted binary64 blob. */
static void check_narrow(double d)
{
    int ok;
    float want = expect_narrow(d, &ok);
#ifdef ZCAL_REAL_FLOAT
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    zcal_blob_calib out;
    zcal_status st;
    memcpy(b, golden_v2_f64, sizeof golden_v2_f64);
    le_put(b, T_OFF_REALS + 8u * T_R_CX, f64_bits(d), 8u);
    fix_crc(b, sizeof golden_v2_f64);
    memset(&out, 0, sizeof out);
    st = zcal_blob_read(b, sizeof golden_v2_f64, &out);
    if (!ok) {
        if (st != ZCAL_ERR_BLOB_CONTENT) fail_msg("%.17g: status %d, expected CONTENT", d, (int)st);
        return;
    }
    if (st != ZCAL_OK) fail_msg("%.17g: status %d", d, (int)st);
    if (f32_bits(out.camera.cx) != f32_bits(want)) {
        fail_msg("%.17g: got 0x%08x, expected 0x%08x", d, (unsigned)f32_bits(out.camera.cx),
                 (unsigned)f32_bits(want));
    }
#else
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    zcal_blob_calib c;
    zcal_status st;
    zt_golden_calib(&c);
    c.camera.cx = d;
    st = zcal_blob_write(&c, ZCAL_BLOB_REAL_F32, b, sizeof b, NULL);
    if (!ok) {
        if (st != ZCAL_ERR_ARG) fail_msg("%.17g: status %d, expected ARG", d, (int)st);
        return;
    }
    if (st != ZCAL_OK) fail_msg("%.17g: status %d", d, (int)st);
    if (le_get(b, T_OFF_REALS + 4u * T_R_CX, 4u) != f32_bits(want)) {
        fail_msg("%.17g: got 0x%08x, expected 0x%08x", d,
                 (unsigned)le_get(b, T_OFF_REALS + 4u * T_R_CX, 4u), (unsigned)f32_bits(want));
    }
#endif
}

static void test_narrowing_rounds_to_nearest_even(void **state)
{
    size_t i;
    int t;
    (void)state;
    for (i = 0; i < sizeof narrow_cases / sizeof narrow_cases[0]; i++) {
        check_narrow(narrow_cases[i]);
        check_narrow(-narrow_cases[i]);
    }
    /* random binary64 patterns with exponents around the binary32 range */
    for (t = 0; t < 20000; t++) {
        uint64_t u = rng_next();
        uint64_t e = 1023u - 160u + (rng_next() % 300u); /* 2^-160 .. 2^140 */
        u = (u & 0x800FFFFFFFFFFFFFull) | (e << 52);
        if (t & 1) u &= ~0x000000001FFFFFFFull, u |= (uint64_t)(rng_next() & 1u) << 28; /* near ties */
        check_narrow(f64_from_bits(u));
    }
}

/* Widen one binary32 pattern through the library, in this build's direction:
 * float build: write binary64; double build: read a crafted binary32 blob. */
static void check_widen(uint32_t fbits)
{
    double want = (double)f32_from_bits(fbits);
#ifdef ZCAL_REAL_FLOAT
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    zcal_blob_calib c;
    zt_golden_calib(&c);
    c.camera.cx = f32_from_bits(fbits);
    assert_int_equal(zcal_blob_write(&c, ZCAL_BLOB_REAL_F64, b, sizeof b, NULL), ZCAL_OK);
    if (le_get(b, T_OFF_REALS + 8u * T_R_CX, 8u) != f64_bits(want)) {
        fail_msg("0x%08x: wrong binary64 bits", (unsigned)fbits);
    }
#else
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    zcal_blob_calib out;
    memcpy(b, golden_v2_f32, sizeof golden_v2_f32);
    le_put(b, T_OFF_REALS + 4u * T_R_CX, fbits, 4u);
    fix_crc(b, sizeof golden_v2_f32);
    assert_int_equal(zcal_blob_read(b, sizeof golden_v2_f32, &out), ZCAL_OK);
    if (f64_bits(out.camera.cx) != f64_bits(want)) fail_msg("0x%08x: wrong value", (unsigned)fbits);
#endif
}

static void test_widening_is_exact(void **state)
{
    uint32_t k;
    int t;
    (void)state;
    check_widen(0u);
    check_widen(0x80000000u);
    check_widen(0x7F7FFFFFu);
    check_widen(0xFF7FFFFFu);
    check_widen(0x00800000u);
    check_widen(0x007FFFFFu);
    for (k = 0; k < 23u; k++) { /* every subnormal with a single bit, and below it all ones */
        check_widen(1u << k);
        check_widen(0x80000000u | (1u << k));
        check_widen((1u << k) | ((1u << k) - 1u));
    }
    for (t = 0; t < 20000; t++) {
        uint32_t u = (uint32_t)(rng_next() >> 32);
        if (((u >> 23) & 0xFFu) == 0xFFu) continue;
        if (t & 1) u &= 0x807FFFFFu; /* subnormal */
        check_widen(u);
    }
}

/* ==== Main ============================================================================== */

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc32_check_value),
        cmocka_unit_test(test_crc32_matches_bitwise_definition),
        cmocka_unit_test(test_blob_size),
        cmocka_unit_test(test_write_golden_bytes),
        cmocka_unit_test(test_read_golden_bytes),
        cmocka_unit_test(test_read_golden_v1_bytes),
        cmocka_unit_test(test_v1_rewritten_as_v2),
        cmocka_unit_test(test_layout_offsets),
        cmocka_unit_test(test_roundtrip_native_random),
        cmocka_unit_test(test_roundtrip_f32_values_both_formats),
        cmocka_unit_test(test_roundtrip_each_field_extremes),
        cmocka_unit_test(test_from_result),
        cmocka_unit_test(test_every_truncation_refused),
        cmocka_unit_test(test_every_bit_flip_refused),
        cmocka_unit_test(test_random_damage_refused),
        cmocka_unit_test(test_header_fields_checked),
        cmocka_unit_test(test_version_size_pairs),
        cmocka_unit_test(test_integer_fields_checked),
        cmocka_unit_test(test_real_fields_checked),
        cmocka_unit_test(test_write_arguments),
        cmocka_unit_test(test_write_content_rules),
        cmocka_unit_test(test_narrowing_rounds_to_nearest_even),
        cmocka_unit_test(test_widening_is_exact),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
