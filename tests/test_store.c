/*
 * test_store.c: power-safe storage of a calibration (zcal_store_save /
 * zcal_store_load), on the simulated NOR flash of tests/support/simflash.c.
 *
 * - the record's bytes against golden vectors from an independent encoder
 *   (tests/fuzz/gen_store_vectors.py, written from the table in
 *   zcal_store.h), and this file's own encoder (used to make start states)
 *   against the same vectors;
 * - round trips in both real formats over several flash geometries, the
 *   sequence numbers across their wrap, the rules a valid record must meet;
 * - the power-cut campaign: from several start states (empty flash, one
 *   valid slot, two, one corrupt, numbers near the wrap), a save is cut at
 *   every program and erase call, after every byte of each program, with
 *   each byte half-programmed, and inside every erase (partly erased, random
 *   mixes); after each cut the load must give the calibration before the
 *   save or the new one, bit for bit, and a further save and load must work.
 *   It prints "store power-cut campaign: N cut points" for the README;
 * - every single-bit flip of either slot's record is detected; stuck bits
 *   and failing callbacks give their statuses and leave the other slot as it
 *   was.
 *
 * Under ZCAL_TEST_QUICK (emulation, valgrind) and ZCAL_TEST_SMALL (16 KiB
 * boards) the campaign runs on two geometries and fewer start states, still
 * at every operation and byte; the host's plain and ASan runs take all.
 * Uses only the CMocka subset that also runs on Cortex-M under QEMU.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <string.h>

#include "golden.h"
#include "simflash.h"
#include "ztest.h"
#include "zcal_store.h"

/* ==== Golden vectors (tests/fuzz/gen_store_vectors.py c) ===================== */

static const unsigned char golden_store_f32_u8[208] = {
    0x5A, 0x43, 0x53, 0x52, 0x01, 0x00, 0x08, 0x00, 0x01, 0x00, 0x00, 0x00,
    0xAC, 0x00, 0x00, 0x00, 0x1C, 0xDF, 0x44, 0x21, 0x2B, 0xF6, 0x33, 0x3C,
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
    0x78, 0xAB, 0xE0, 0xF6, 0x00, 0x00, 0x00, 0x00, 0x5A, 0x43, 0x4F, 0x4B,
    0x2B, 0xF6, 0x33, 0x3C,
};
static const unsigned char golden_store_f64_u32[320] = {
    0x5A, 0x43, 0x53, 0x52, 0x01, 0x00, 0x20, 0x00, 0x02, 0x00, 0x00, 0x00,
    0x08, 0x01, 0x00, 0x00, 0x1C, 0xDF, 0x44, 0x21, 0xF7, 0xA0, 0xE0, 0x3D,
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
    0x5A, 0x43, 0x4F, 0x4B, 0xF7, 0xA0, 0xE0, 0x3D, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
};

/* ==== Geometries, calibrations, the encoder ================================== */

/* A flash layout: program unit, erase block, where the range starts, the
 * slots' offsets in it, their size. */
typedef struct geo {
    uint32_t unit, erase, base, slot0, slot1, slot_bytes;
} geo;

static const geo geos[] = {
    {8, 256, 0x08040000u, 0, 512, 512},     /* a binary64 record spans two erase blocks */
    {1, 128, 0, 384, 0, 384},               /* byte-programmable, three blocks, slot 1 first */
#ifndef ZCAL_TEST_SMALL
    {16, 512, 0x10000000u, 0, 1024, 512},   /* a gap between the slots */
    {256, 1024, 0, 0, 1024, 1024},          /* a large unit: padding and commit area of 256 */
    {4, 4096, 0x00100000u, 4096, 8192, 4096}, /* one large block per slot, slots not at 0 */
    {32, 2048, 0x08000000u, 2048, 0, 2048},
#endif
};
#define NGEOS (sizeof geos / sizeof geos[0])
/* The geometries of the quick campaign: the first two. */
#define NGEOS_QUICK 2u

#ifdef ZCAL_TEST_SMALL
#define SIM_BYTES 1024u
#else
#define SIM_BYTES 12288u
#endif
#define WORK_MAX ZCAL_STORE_WORK_BYTES(256)
#define GUARD 16u

static unsigned char mem[SIM_BYTES];   /* the flash */
static unsigned char start_img[SIM_BYTES]; /* a start state */
static unsigned char done_img[SIM_BYTES];  /* after the uncut save */
static unsigned char work[WORK_MAX + GUARD];
static zt_flash sim;

static const uint32_t fmts[2] = {ZCAL_BLOB_REAL_F32, ZCAL_BLOB_REAL_F64};

static uint32_t flash_size(const geo *g)
{
    const uint32_t a = g->slot0 > g->slot1 ? g->slot0 : g->slot1;
    return a + g->slot_bytes;
}

/* The simulated flash of g, erased, and its descriptor. */
static zcal_flash setup(const geo *g)
{
    assert_true(flash_size(g) <= SIM_BYTES);
    zt_flash_init(&sim, mem, g->base, flash_size(g), g->erase, g->unit);
    return zt_flash_desc(&sim, g->slot0, g->slot1, g->slot_bytes);
}

static size_t work_bytes(const geo *g)
{
    return ZCAL_STORE_WORK_BYTES(g->unit);
}

/* The work buffer with its guard bytes set; check_guard() after the call. */
static void *fresh_work(const geo *g)
{
    memset(work, 0x5C, sizeof work);
    (void)g;
    return work;
}

static void check_guard(const geo *g)
{
    size_t i;
    for (i = work_bytes(g); i < work_bytes(g) + GUARD; i++) {
        if (work[i] != 0x5C) fail_msg("work buffer overrun at %u", (unsigned)i);
    }
}

/* Calibration number k: distinct valid values (0 the oldest, 1 the one
 * before a save, 2 the one saved, 3 a further one). */
static void make_calib(unsigned k, zcal_blob_calib *c)
{
    memset(c, 0, sizeof *c);
    c->camera.fx = (zcal_real)(800.0 + 37.25 * k);
    c->camera.fy = (zcal_real)(790.5 + 11.0 * k);
    c->camera.cx = (zcal_real)(320.125 - k);
    c->camera.cy = (zcal_real)(240.0625 + 0.5 * k);
    c->camera.dist[0] = (zcal_real)(-0.25 + 0.01 * k);
    c->camera.dist[1] = (zcal_real)(0.0625 - 0.003 * k);
    c->camera.dist[2] = (zcal_real)(0.001 * k);
    c->camera.dist[3] = (zcal_real)(-0.0005);
    c->camera.dist[4] = (zcal_real)(0.01 + 0.001 * k);
    c->camera.valid_radius = (zcal_real)(0.8 + 0.1 * k);
    c->std.fx = (zcal_real)(0.5 + 0.1 * k);
    c->std.fy = (zcal_real)0.4;
    c->std.cx = (zcal_real)0.3;
    c->std.cy = (zcal_real)0.25;
    c->std.dist[0] = (zcal_real)0.002;
    c->std.dist[1] = (zcal_real)0.003;
    c->std.dist[2] = (zcal_real)0.0001;
    c->std.dist[3] = (zcal_real)0.0001;
    c->std.dist[4] = (zcal_real)0.004;
    c->rms = (zcal_real)(0.125 + 0.03125 * k);
    c->sigma = (zcal_real)(0.15 + 0.03125 * k);
    c->image_width = 640u;
    c->image_height = 480u;
    c->dist = ZCAL_DIST_K1K2P1P2K3;
    c->init = ZCAL_INIT_ZHANG;
    c->stop = ZCAL_STOP_FTOL;
    c->iterations = 10u + k;
    c->points_used = 1000u + k;
    c->outliers = k;
    c->views_used = 12u;
    c->tag[0] = 0xCA11B000u + k;
}

/* What blob_of(k, fmt) gives: calibration k as a blob of that format. */
static size_t blob_of(unsigned k, uint32_t fmt, unsigned char *b)
{
    zcal_blob_calib c;
    size_t n = 0;
    make_calib(k, &c);
    ZT_STATUS(zcal_blob_write(&c, fmt, b, ZCAL_BLOB_MAX_BYTES, &n), ZCAL_OK);
    return n;
}

/* c is calibration k stored in format fmt, bit for bit: it writes the same blob. */
static int is_calib(const zcal_blob_calib *c, unsigned k, uint32_t fmt)
{
    unsigned char a[ZCAL_BLOB_MAX_BYTES], b[ZCAL_BLOB_MAX_BYTES];
    size_t na = 0;
    const size_t nb = blob_of(k, fmt, b);
    if (zcal_blob_write(c, fmt, a, sizeof a, &na) != ZCAL_OK) return 0;
    return na == nb && memcmp(a, b, na) == 0;
}

static void put32(unsigned char *b, uint32_t v)
{
    b[0] = (unsigned char)v;
    b[1] = (unsigned char)(v >> 8);
    b[2] = (unsigned char)(v >> 16);
    b[3] = (unsigned char)(v >> 24);
}

static uint32_t up(uint32_t n, uint32_t u)
{
    return (n + u - 1u) / u * u;
}

/* This file's encoder of a record (the table of zcal_store.h): into out,
 * returns its length. */
static uint32_t enc_record(unsigned char *out, const unsigned char *blob, uint32_t len, uint32_t seq,
                           uint32_t unit)
{
    const uint32_t m = up(24u + len, unit), c = up(8u, unit);
    uint32_t hcrc;
    memset(out, 0, m + c);
    put32(out, 0x5253435Au);
    out[4] = 1;
    out[5] = 0;
    out[6] = (unsigned char)unit;
    out[7] = (unsigned char)(unit >> 8);
    put32(out + 8, seq);
    put32(out + 12, len);
    put32(out + 16, zcal_crc32(0, blob, len));
    hcrc = zcal_crc32(0, out, 20);
    put32(out + 20, hcrc);
    memcpy(out + 24, blob, len);
    put32(out + m, 0x4B4F435Au);
    put32(out + m + 4, hcrc);
    return m + c;
}

/* Recompute the header CRC (and its copy in the commit area) of the record at r. */
static void reseal(unsigned char *r, uint32_t len, uint32_t unit)
{
    const uint32_t hcrc = zcal_crc32(0, r, 20);
    put32(r + 20, hcrc);
    put32(r + up(24u + len, unit) + 4, hcrc);
}

/* Offset of slot s in mem. */
static uint32_t slot_off(const geo *g, unsigned s)
{
    return s == 0 ? g->slot0 : g->slot1;
}

/* Put calibration k (format fmt) as a record numbered seq into slot s of mem. */
static uint32_t place(const geo *g, unsigned s, unsigned k, uint32_t fmt, uint32_t seq)
{
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    const uint32_t n = (uint32_t)blob_of(k, fmt, b);
    return enc_record(mem + slot_off(g, s), b, n, seq, g->unit);
}

/* Load and expect calibration k (format fmt) from slot s numbered seq. */
static void expect_load(const zcal_flash *d, const geo *g, unsigned k, uint32_t fmt, unsigned s,
                        uint32_t seq, zcal_status other)
{
    zcal_blob_calib c;
    zcal_store_info info;
    ZT_STATUS(zcal_store_load(d, fresh_work(g), work_bytes(g), &c, &info), ZCAL_OK);
    check_guard(g);
    if (!is_calib(&c, k, fmt)) fail_msg("loaded a calibration other than number %u", k);
    assert_int_equal(info.slot, s);
    assert_int_equal(info.sequence, seq);
    ZT_STATUS(info.other, other);
}

/* ==== Format ==================================================================== */

/* The golden record of one format and unit, as saved as record number seq
 * into slot s: the slot's bytes, and the rest of the slot still erased. */
static void golden_case(const geo *g, uint32_t fmt, const unsigned char *want, uint32_t n, unsigned s)
{
    const zcal_flash d = setup(g);
    zcal_blob_calib c, back;
    zcal_store_info info;
    unsigned char b[ZCAL_BLOB_MAX_BYTES], rec[WORK_MAX];
    size_t bn = 0;
    unsigned i;
    uint32_t k;

    zt_golden_calib(&c);
    for (i = 0; i <= s; i++) {
        ZT_STATUS(zcal_store_save(&d, &c, fmt, fresh_work(g), work_bytes(g), &info), ZCAL_OK);
        check_guard(g);
    }
    assert_int_equal(info.slot, s);
    assert_int_equal(info.sequence, s + 1u);
    assert_int_equal(sim.violations, 0);
    assert_int_equal(ZCAL_STORE_RECORD_BYTES(fmt, g->unit), n);
    assert_memory_equal(mem + slot_off(g, s), want, n);
    for (k = n; k < g->slot_bytes; k++) assert_int_equal(mem[slot_off(g, s) + k], 0xFF);
    /* this file's encoder makes the same bytes */
    ZT_STATUS(zcal_blob_write(&c, fmt, b, sizeof b, &bn), ZCAL_OK);
    assert_int_equal(enc_record(rec, b, (uint32_t)bn, s + 1u, g->unit), n);
    assert_memory_equal(rec, want, n);
    ZT_STATUS(zcal_store_load(&d, fresh_work(g), work_bytes(g), &back, &info), ZCAL_OK);
    assert_int_equal(info.slot, s);
    ZT_STATUS(info.other, s == 0 ? ZCAL_ERR_STORE_EMPTY : ZCAL_OK);
}

static void test_golden_records(void **state)
{
    const geo g8 = {8, 256, 0x08000000u, 0, 256, 256};
    const geo g32 = {32, 512, 0, 512, 0, 512};
    (void)state;
    assert_int_equal(ZCAL_STORE_RECORD_BYTES(ZCAL_BLOB_REAL_F32, 8), 208);
    assert_int_equal(ZCAL_STORE_RECORD_BYTES(ZCAL_BLOB_REAL_F64, 8), 296);
    assert_int_equal(ZCAL_STORE_WORK_BYTES(8), 296);
    assert_int_equal(ZCAL_STORE_WORK_BYTES(1), 296);
    assert_int_equal(ZCAL_STORE_WORK_BYTES(256), 768);
    golden_case(&g8, ZCAL_BLOB_REAL_F32, golden_store_f32_u8, sizeof golden_store_f32_u8, 0);
    golden_case(&g32, ZCAL_BLOB_REAL_F64, golden_store_f64_u32, sizeof golden_store_f64_u32, 1);
}

/* ==== Round trips and sequence numbers ========================================== */

/* Saves alternate between the slots, numbered 1, 2, 3, ...; each load gives the last. */
static void test_round_trips(void **state)
{
    unsigned gi, f, i;
    (void)state;
    for (gi = 0; gi < NGEOS; gi++) {
        const geo *g = &geos[gi];
        for (f = 0; f < 2; f++) {
            const zcal_flash d = setup(g);
            zcal_blob_calib c, out;
            zcal_store_info info;
            memset(&out, 0x3B, sizeof out);
            ZT_STATUS(zcal_store_load(&d, fresh_work(g), work_bytes(g), &out, &info), ZCAL_ERR_STORE_EMPTY);
            for (i = 0; i < 6; i++) {
                make_calib(i, &c);
                ZT_STATUS(zcal_store_save(&d, &c, fmts[(f + i / 2) % 2], fresh_work(g), work_bytes(g), &info),
                          ZCAL_OK);
                check_guard(g);
                assert_int_equal(info.slot, i % 2);
                assert_int_equal(info.sequence, i + 1);
                ZT_STATUS(info.other, i == 0 ? ZCAL_ERR_STORE_EMPTY : ZCAL_OK);
                expect_load(&d, g, i, fmts[(f + i / 2) % 2], i % 2, i + 1, i == 0 ? ZCAL_ERR_STORE_EMPTY : ZCAL_OK);
            }
            assert_int_equal(sim.violations, 0);
        }
    }
}

/* Two records numbered a (slot 0) and b (slot 1): which one loads, and where
 * the next save goes with which number. */
static void serial_case(uint32_t a, uint32_t b, unsigned newest)
{
    const geo *g = &geos[0];
    const zcal_flash d = setup(g);
    zcal_blob_calib c;
    zcal_store_info info;
    const uint32_t seq = newest == 0 ? a : b;
    place(g, 0, 0, ZCAL_BLOB_REAL_F32, a);
    place(g, 1, 1, ZCAL_BLOB_REAL_F32, b);
    expect_load(&d, g, newest, ZCAL_BLOB_REAL_F32, newest, seq, ZCAL_OK);
    make_calib(2, &c);
    ZT_STATUS(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F32, fresh_work(g), work_bytes(g), &info), ZCAL_OK);
    assert_int_equal(info.slot, 1u - newest);
    assert_int_equal(info.sequence, seq + 1u);
    expect_load(&d, g, 2, ZCAL_BLOB_REAL_F32, 1u - newest, seq + 1u, ZCAL_OK);
}

static void test_sequence_numbers(void **state)
{
    (void)state;
    serial_case(1, 2, 1);
    serial_case(2, 1, 0);
    serial_case(0xFFFFFFFFu, 0, 1);          /* 0 is newer than 0xFFFFFFFF */
    serial_case(0, 0xFFFFFFFFu, 0);
    serial_case(0xFFFFFFFEu, 0xFFFFFFFFu, 1); /* the next save is numbered 0 */
    serial_case(0x7FFFFFFFu, 0x80000000u, 1); /* across the signed boundary */
    serial_case(0x80000000u, 0x7FFFFFFFu, 0);
    serial_case(5, 5, 0);                     /* equal: slot 0 */
    serial_case(0, 0x80000000u, 0);           /* exactly 2^31 apart: neither newer, slot 0 */
    serial_case(0x80000000u, 0, 0);
    serial_case(3, 0x80000002u, 1);           /* 2^31 - 1 apart: the larger is newer */
}

/* ==== What a valid record is ===================================================== */

/* The verdict on slot 1 (slot 0 empty) after edit() changed a good record there. */
static void rule_case(const char *what, void (*edit)(unsigned char *r, uint32_t len, uint32_t unit),
                      zcal_status want)
{
    const geo *g = &geos[0];
    const zcal_flash d = setup(g);
    unsigned char b[ZCAL_BLOB_MAX_BYTES];
    const uint32_t n = (uint32_t)blob_of(1, ZCAL_BLOB_REAL_F32, b);
    zcal_blob_calib out, before;
    zcal_store_info info;
    zcal_status st;
    enc_record(mem + slot_off(g, 1), b, n, 9, g->unit);
    edit(mem + slot_off(g, 1), n, g->unit);
    memset(&out, 0x77, sizeof out);
    before = out;
    st = zcal_store_load(&d, fresh_work(g), work_bytes(g), &out, &info);
    if (st != want) fail_msg("%s: load gave %s, expected %s", what, zcal_status_str(st), zcal_status_str(want));
    if (st != ZCAL_OK) assert_memory_equal(&out, &before, sizeof out);
}

static void e_none(unsigned char *r, uint32_t len, uint32_t unit) { (void)r; (void)len; (void)unit; }
static void e_magic(unsigned char *r, uint32_t len, uint32_t unit) { r[3] = 'Q'; reseal(r, len, unit); }
static void e_version(unsigned char *r, uint32_t len, uint32_t unit) { r[4] = 2; reseal(r, len, unit); }
static void e_unit(unsigned char *r, uint32_t len, uint32_t unit) { r[6] = 4; reseal(r, len, unit); }
static void e_hcrc(unsigned char *r, uint32_t len, uint32_t unit) { (void)len; (void)unit; r[20] ^= 1; }
static void e_hcrc_copy(unsigned char *r, uint32_t len, uint32_t unit) { r[up(24u + len, unit) + 4] ^= 0x80; }
static void e_commit(unsigned char *r, uint32_t len, uint32_t unit) { r[up(24u + len, unit)] = 0xFF; }
static void e_no_commit(unsigned char *r, uint32_t len, uint32_t unit)
{
    memset(r + up(24u + len, unit), 0xFF, up(8u, unit));
}
static void e_pad(unsigned char *r, uint32_t len, uint32_t unit)
{
    (void)unit;
    r[24u + len] = 1; /* a f32 blob of 172 bytes leaves 4 bytes of padding at unit 8 */
}
static void e_pcrc(unsigned char *r, uint32_t len, uint32_t unit) { r[16] ^= 4; reseal(r, len, unit); }
static void e_payload(unsigned char *r, uint32_t len, uint32_t unit) { (void)len; (void)unit; r[24 + 100] ^= 2; }
static void e_too_long(unsigned char *r, uint32_t len, uint32_t unit)
{
    r[12] = 0x09; /* 265 bytes: longer than any blob */
    r[13] = 0x01;
    reseal(r, len, unit);
}
/* A payload whose own CRC holds but which is not a blob zcal_blob_read() takes
 * (distortion model 3): every CRC of the record made to match. */
static void e_bad_blob(unsigned char *r, uint32_t len, uint32_t unit)
{
    unsigned char *b = r + 24;
    uint32_t crc;
    b[20] = 3;
    crc = zcal_crc32(0, b, len - 4u);
    put32(b + len - 4u, crc);
    put32(r + 16, zcal_crc32(0, b, len));
    reseal(r, len, unit);
}
static void e_header_erased(unsigned char *r, uint32_t len, uint32_t unit)
{
    (void)len; (void)unit;
    memset(r, 0xFF, 24); /* the rest stays: still "empty" by the header */
}
static void e_header_one_byte(unsigned char *r, uint32_t len, uint32_t unit)
{
    (void)len; (void)unit;
    memset(r, 0xFF, 24);
    r[23] = 0xFE;
}

static void test_record_rules(void **state)
{
    (void)state;
    rule_case("intact", e_none, ZCAL_OK);
    rule_case("magic", e_magic, ZCAL_ERR_STORE_CORRUPT);
    rule_case("version 2", e_version, ZCAL_ERR_STORE_CORRUPT);
    rule_case("unit 4 on a flash of unit 8", e_unit, ZCAL_ERR_STORE_CORRUPT);
    rule_case("header CRC", e_hcrc, ZCAL_ERR_STORE_CORRUPT);
    rule_case("header CRC copy", e_hcrc_copy, ZCAL_ERR_STORE_CORRUPT);
    rule_case("commit word", e_commit, ZCAL_ERR_STORE_CORRUPT);
    rule_case("commit area erased", e_no_commit, ZCAL_ERR_STORE_CORRUPT);
    rule_case("padding", e_pad, ZCAL_ERR_STORE_CORRUPT);
    rule_case("payload CRC field", e_pcrc, ZCAL_ERR_STORE_CORRUPT);
    rule_case("payload", e_payload, ZCAL_ERR_STORE_CORRUPT);
    rule_case("length 265", e_too_long, ZCAL_ERR_STORE_CORRUPT);
    rule_case("payload not a blob", e_bad_blob, ZCAL_ERR_STORE_CORRUPT);
    rule_case("header erased", e_header_erased, ZCAL_ERR_STORE_EMPTY);
    rule_case("header erased but one byte", e_header_one_byte, ZCAL_ERR_STORE_CORRUPT);
}

/* A record longer than its slot is corrupt, though every CRC holds. */
static void test_record_beyond_slot(void **state)
{
    const geo g = {8, 256, 0, 0, 256, 256}; /* holds a binary32 record, not a binary64 one */
    const zcal_flash d = setup(&g);
    unsigned char b[ZCAL_BLOB_MAX_BYTES], rec[WORK_MAX];
    const uint32_t n = (uint32_t)blob_of(1, ZCAL_BLOB_REAL_F64, b);
    const uint32_t rn = enc_record(rec, b, n, 4, g.unit);
    zcal_blob_calib c, out;
    (void)state;
    memcpy(mem + 256, rec, 256); /* as far as the slot goes */
    ZT_STATUS(zcal_store_load(&d, fresh_work(&g), work_bytes(&g), &out, NULL), ZCAL_ERR_STORE_CORRUPT);
    assert_true(rn > 256);
    make_calib(0, &c);
    ZT_STATUS(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F64, fresh_work(&g), work_bytes(&g), NULL),
              ZCAL_ERR_FLASH_GEOMETRY);
    assert_int_equal(sim.reads + sim.programs + sim.erases, 2); /* the load's two header reads */
    ZT_STATUS(zcal_store_save(&d, &c, ZCAL_BLOB_REAL_F32, fresh_work(&g), work_bytes(&g), NULL), ZCAL_OK);
    expect_load(&d, &g, 0, ZCAL_BLOB_REAL_F32, 0, 1, ZCAL_ERR_STORE_CORRUPT);
}

/* ==== The power-cut campaign ===================================================== */

enum {
    ST_EMPTY,    /* erased flash: nothing before the save */
    ST_ONE0,     /* one record (slot 0, number 1), slot 1 erased */
    ST_ONE1,     /* one record in slot 1, slot 0 erased */
    ST_TWO_NEW1, /* two records, the newer in slot 1, the older in the other real format */
    ST_TWO_NEW0, /* two records, the newer in slot 0 */
    ST_CORRUPT1, /* slot 0 valid, slot 1 a record with one payload bit flipped */
    ST_GARBAGE1, /* slot 0 valid, slot 1 random bytes */
    ST_WRAP,     /* numbers 0xFFFFFFFE and 0xFFFFFFFF: the save writes number 0 */
    ST_WRAP0,    /* numbers 0 (newer, slot 0) and 0xFFFFFFFF */
    ST_SIGNED,   /* numbers 0x7FFFFFFF and 0x80000000 */
    ST_COUNT
};
static const char *const start_names[ST_COUNT] = {
    "empty", "one in slot 0", "one in slot 1", "two, newer in slot 1", "two, newer in slot 0",
    "slot 1 corrupt", "slot 1 garbage", "near the wrap", "just past the wrap", "signed boundary"};
static const int quick_starts[] = {ST_EMPTY, ST_ONE0, ST_TWO_NEW1, ST_CORRUPT1, ST_WRAP};

/* What a load gives before the save: calibration k of format fmt from slot
 * slot numbered seq, or (any = 0) no calibration. */
typedef struct prev_state {
    int any;
    unsigned k;
    uint32_t fmt;
    unsigned slot;
    uint32_t seq;
} prev_state;

static uint32_t other_fmt(uint32_t fmt)
{
    return fmt == ZCAL_BLOB_REAL_F32 ? ZCAL_BLOB_REAL_F64 : ZCAL_BLOB_REAL_F32;
}

static void save_k(const zcal_flash *d, const geo *g, unsigned k, uint32_t fmt)
{
    zcal_blob_calib c;
    make_calib(k, &c);
    ZT_STATUS(zcal_store_save(d, &c, fmt, fresh_work(g), work_bytes(g), NULL), ZCAL_OK);
}

static prev_state make_start(const zcal_flash *d, const geo *g, int which, uint32_t fmt)
{
    const uint32_t of = other_fmt(fmt);
    prev_state p = {1, 1, 0, 0, 0};
    uint32_t i, x = 0x2545F491u;
    p.fmt = fmt;
    switch (which) {
    case ST_EMPTY: p.any = 0; break;
    case ST_ONE0: save_k(d, g, 1, fmt); p.slot = 0; p.seq = 1; break;
    case ST_ONE1: place(g, 1, 1, fmt, 7); p.slot = 1; p.seq = 7; break;
    case ST_TWO_NEW1: save_k(d, g, 0, of); save_k(d, g, 1, fmt); p.slot = 1; p.seq = 2; break;
    case ST_TWO_NEW0: place(g, 1, 0, of, 40); place(g, 0, 1, fmt, 41); p.slot = 0; p.seq = 41; break;
    case ST_CORRUPT1:
        place(g, 0, 1, fmt, 5);
        place(g, 1, 0, of, 6);
        mem[slot_off(g, 1) + 24 + 30] ^= 0x08;
        p.slot = 0; p.seq = 5;
        break;
    case ST_GARBAGE1:
        place(g, 0, 1, fmt, 3);
        for (i = 0; i < g->slot_bytes; i++) {
            x ^= x << 13; x ^= x >> 17; x ^= x << 5;
            mem[slot_off(g, 1) + i] = (unsigned char)x;
        }
        p.slot = 0; p.seq = 3;
        break;
    case ST_WRAP: place(g, 0, 0, of, 0xFFFFFFFEu); place(g, 1, 1, fmt, 0xFFFFFFFFu); p.slot = 1; p.seq = 0xFFFFFFFFu; break;
    case ST_WRAP0: place(g, 0, 1, fmt, 0); place(g, 1, 0, of, 0xFFFFFFFFu); p.slot = 0; p.seq = 0; break;
    default: place(g, 0, 0, of, 0x7FFFFFFFu); place(g, 1, 1, fmt, 0x80000000u); p.slot = 1; p.seq = 0x80000000u; break;
    }
    return p;
}

/* Cut points tried, by kind. */
typedef struct tally {
    unsigned long op, bytes, partial, prefix, mix;
} tally;

/* One start state of one geometry and format, and what its uncut save did. */
typedef struct plan {
    const geo *g;
    zcal_flash d;
    uint32_t fmt;
    int start;
    prev_state prev;
    unsigned long nops;   /* program and erase calls of the save */
    zt_flash_op log[ZT_FLASH_LOG];
    unsigned target;      /* the slot it writes */
    uint32_t seq;         /* the number it writes */
} plan;

/* Restore the start state and save calibration 2 with power cut as given. */
static zcal_status cut_save(const plan *p, int kind, unsigned long op, uint32_t arg)
{
    zcal_blob_calib c;
    make_calib(2, &c);
    memcpy(mem, start_img, flash_size(p->g));
    zt_flash_reset(&sim);
    sim.cut_kind = kind;
    sim.cut_op = op;
    sim.cut_arg = arg;
    return zcal_store_save(&p->d, &c, p->fmt, fresh_work(p->g), work_bytes(p->g), NULL);
}

#define CUT_FAIL(p, kind, op, arg, ...)                                                          \
    do {                                                                                         \
        print_message("geometry unit %u erase %u, format %u, start \"%s\", cut kind %d at call " \
                      "%lu (%u):\n", (unsigned)(p)->g->unit, (unsigned)(p)->g->erase,            \
                      (unsigned)(p)->fmt, start_names[(p)->start], kind, op, (unsigned)(arg));    \
        fail_msg(__VA_ARGS__);                                                                   \
    } while (0)

/* One cut point: cut, power on, load; the previous or the new calibration
 * (which one where the cut fell says), bit for bit; then save and load again. */
static void cut_point(const plan *p, int kind, unsigned long op, uint32_t arg)
{
    const unsigned long commit = p->nops - 1u;
    const int before = op < commit || (op == commit && kind == ZT_CUT_OP);
    const int after = op >= p->nops;
    const uint32_t so = slot_off(p->g, p->target);
    zcal_blob_calib out, c3;
    zcal_store_info info;
    zcal_status st = cut_save(p, kind, op, arg);
    int was_prev, was_new;
    uint32_t next;

    if (sim.violations != 0) CUT_FAIL(p, kind, op, arg, "%lu flash rule violations", sim.violations);
    if (after ? st != ZCAL_OK : (st != ZCAL_ERR_FLASH_IO || !sim.cut_hit))
        CUT_FAIL(p, kind, op, arg, "save gave %s", zcal_status_str(st));
    zt_flash_power_on(&sim);
    /* only the target slot changed */
    if (memcmp(mem, start_img, so) != 0 ||
        memcmp(mem + so + p->g->slot_bytes, start_img + so + p->g->slot_bytes,
               flash_size(p->g) - so - p->g->slot_bytes) != 0)
        CUT_FAIL(p, kind, op, arg, "a byte outside the slot written changed");
    st = zcal_store_load(&p->d, fresh_work(p->g), work_bytes(p->g), &out, &info);
    was_new = st == ZCAL_OK && is_calib(&out, 2, p->fmt) && info.slot == p->target && info.sequence == p->seq;
    if (p->prev.any) {
        was_prev = st == ZCAL_OK && is_calib(&out, p->prev.k, p->prev.fmt) && info.slot == p->prev.slot &&
                   info.sequence == p->prev.seq;
    } else {
        was_prev = st == ZCAL_ERR_STORE_EMPTY || st == ZCAL_ERR_STORE_CORRUPT;
    }
    if (before && !was_prev) CUT_FAIL(p, kind, op, arg, "before the commit: load %s, not the previous", zcal_status_str(st));
    if (after && !was_new) CUT_FAIL(p, kind, op, arg, "after the save: load %s, not the new one", zcal_status_str(st));
    if (!was_prev && !was_new) CUT_FAIL(p, kind, op, arg, "load %s: neither the previous nor the new", zcal_status_str(st));
    /* and the store goes on working */
    next = was_new ? p->seq + 1u : (p->prev.any ? p->prev.seq + 1u : 1u);
    make_calib(3, &c3);
    zt_flash_reset(&sim);
    ZT_STATUS(zcal_store_save(&p->d, &c3, p->fmt, fresh_work(p->g), work_bytes(p->g), &info), ZCAL_OK);
    if (info.sequence != next) CUT_FAIL(p, kind, op, arg, "next save numbered %u", (unsigned)info.sequence);
    ZT_STATUS(zcal_store_load(&p->d, fresh_work(p->g), work_bytes(p->g), &out, &info), ZCAL_OK);
    if (!is_calib(&out, 3, p->fmt) || info.sequence != next) CUT_FAIL(p, kind, op, arg, "further save lost");
    if (sim.violations != 0) CUT_FAIL(p, kind, op, arg, "violations in the further save");
}

static unsigned popcount8(unsigned v)
{
    unsigned n = 0;
    for (; v != 0; v &= v - 1u) n++;
    return n;
}

/* Every cut point of one plan. */
static void campaign_plan(const plan *p, unsigned nmix, tally *t)
{
    unsigned long k;
    uint32_t j;
    for (k = 0; k <= p->nops; k++) {
        cut_point(p, ZT_CUT_OP, k, 0);
        t->op++;
    }
    for (k = 0; k < p->nops; k++) {
        const zt_flash_op *o = &p->log[k];
        if (o->erase) {
            /* every byte of the block up to the end of the largest record in it */
            const uint32_t bo = o->addr - p->d.slot_addr[p->target];
            const uint32_t span = (uint32_t)work_bytes(p->g) - bo;
            const uint32_t last = span < o->len ? span : o->len - 1u;
            for (j = 1; j <= last; j++) {
                cut_point(p, ZT_CUT_ERASE_PREFIX, k, j);
                t->prefix++;
            }
            for (j = 0; j < nmix; j++) {
                cut_point(p, ZT_CUT_ERASE_MIX, k, j);
                t->mix++;
            }
        } else {
            for (j = 1; j < o->len; j++) {
                cut_point(p, ZT_CUT_PROGRAM_BYTES, k, j);
                t->bytes++;
            }
            for (j = 0; j < o->len; j++) {
                /* a half-programmed byte differs from both ends only with two bits to clear */
                if (popcount8(~(unsigned)done_img[o->addr - p->g->base + j] & 0xFFu) >= 2) {
                    cut_point(p, ZT_CUT_PROGRAM_PARTIAL, k, j);
                    t->partial++;
                }
            }
        }
    }
}

/* The plan of start state `start`: make it, then the uncut save and its calls. */
static void make_plan(plan *p, const geo *g, uint32_t fmt, int start)
{
    zcal_blob_calib c;
    zcal_store_info info;
    unsigned long k;
    p->g = g;
    p->fmt = fmt;
    p->start = start;
    p->d = setup(g);
    p->prev = make_start(&p->d, g, start, fmt);
    memcpy(start_img, mem, flash_size(g));
    zt_flash_reset(&sim);
    make_calib(2, &c);
    ZT_STATUS(zcal_store_save(&p->d, &c, fmt, fresh_work(g), work_bytes(g), &info), ZCAL_OK);
    check_guard(g);
    assert_int_equal(sim.violations, 0);
    assert_true(sim.ops >= 3 && sim.ops <= ZT_FLASH_LOG);
    memcpy(done_img, mem, flash_size(g));
    p->nops = sim.ops;
    memcpy(p->log, sim.log, sizeof p->log);
    p->target = info.slot;
    p->seq = info.sequence;
    /* where the save goes: the slot without the newest record, numbered one past it */
    assert_int_equal(p->target, p->prev.any ? 1u - p->prev.slot : 0u);
    assert_int_equal(p->seq, p->prev.any ? p->prev.seq + 1u : 1u);
    /* erases first, then the program of bytes 0 .. M-1, then the commit area */
    for (k = 0; k + 2u < p->nops; k++) assert_true(p->log[k].erase);
    assert_false(p->log[p->nops - 2u].erase);
    assert_false(p->log[p->nops - 1u].erase);
    assert_int_equal(p->log[p->nops - 1u].len, up(8u, g->unit));
}

static void test_power_cut_campaign(void **state)
{
    static plan p;
    const int quick = zt_quick();
    const unsigned ngeo = quick ? NGEOS_QUICK : (unsigned)NGEOS;
    const unsigned nstart = quick ? (unsigned)(sizeof quick_starts / sizeof quick_starts[0]) : (unsigned)ST_COUNT;
    const unsigned nmix = quick ? 4u : 8u;
    tally t = {0, 0, 0, 0, 0};
    unsigned gi, f, s;
    unsigned long total;
    (void)state;
    for (gi = 0; gi < ngeo; gi++) {
        for (f = 0; f < 2; f++) {
            for (s = 0; s < nstart; s++) {
                make_plan(&p, &geos[gi], fmts[f], quick ? quick_starts[s] : (int)s);
                campaign_plan(&p, nmix, &t);
            }
        }
    }
    total = t.op + t.bytes + t.partial + t.prefix + t.mix;
    print_message("store power-cut campaign: %lu cut points (%lu before or after a program or erase call, "
                  "%lu after a byte of a program, %lu with a byte half-programmed, %lu with an erase "
                  "block partly erased, %lu in a random mix), %u geometries x 2 real formats x %u start "
                  "states, %s: every one loaded the previous or the new calibration\n",
                  total, t.op, t.bytes, t.partial, t.prefix, t.mix, ngeo, nstart, quick ? "quick" : "full");
    assert_true(total > 0);
}

/* ==== Bit flips, stuck bits, failing callbacks =================================== */

/* Two records (calibration 0 in slot 0, 1 in slot 1): every single-bit flip of
 * either record is found, and the load falls back to the other one; with the
 * other slot erased, a flip leaves no valid record (ZCAL_ERR_STORE_CORRUPT). */
static void test_bit_flips(void **state)
{
    const unsigned ngeo = zt_quick() ? NGEOS_QUICK : (unsigned)NGEOS;
    unsigned long flips = 0;
    unsigned gi, f, s;
    (void)state;
    for (gi = 0; gi < ngeo; gi++) {
        const geo *g = &geos[gi];
        for (f = 0; f < 2; f++) {
            const zcal_flash d = setup(g);
            const uint32_t n = ZCAL_STORE_RECORD_BYTES(fmts[f], g->unit);
            uint32_t i;
            unsigned b;
            zcal_blob_calib out;
            save_k(&d, g, 0, fmts[f]);
            save_k(&d, g, 1, fmts[f]);
            for (s = 0; s < 2; s++) {
                for (i = 0; i < n; i++) {
                    for (b = 0; b < 8; b++) {
                        mem[slot_off(g, s) + i] ^= (unsigned char)(1u << b);
                        expect_load(&d, g, 1u - s, fmts[f], 1u - s, 2u - s, ZCAL_ERR_STORE_CORRUPT);
                        mem[slot_off(g, s) + i] ^= (unsigned char)(1u << b);
                        flips++;
                    }
                }
            }
            memset(mem + slot_off(g, 0), 0xFF, g->slot_bytes);
            for (i = 0; i < n; i++) {
                for (b = 0; b < 8; b++) {
                    mem[slot_off(g, 1) + i] ^= (unsigned char)(1u << b);
                    ZT_STATUS(zcal_store_load(&d, fresh_work(g), work_bytes(g), &out, NULL),
                              ZCAL_ERR_STORE_CORRUPT);
                    mem[slot_off(g, 1) + i] ^= (unsigned char)(1u << b);
                    flips++;
                }
            }
            expect_load(&d, g, 1, fmts[f], 1, 2, ZCAL_ERR_STORE_EMPTY);
        }
    }
    print_message("store bit flips: %lu single-bit flips of a record, every one detected\n", flips);
}

/* Slot 0 holds calibration 0 (number 1), slot 1 calibration 1 (number 2): a
 * save goes to slot 0. */
static void two_records(const zcal_flash *d, const geo *g, uint32_t fmt)
{
    save_k(d, g, 0, fmt);
    save_k(d, g, 1, fmt);
    memcpy(start_img, mem, flash_size(g));
    zt_flash_reset(&sim);
}

/* Slot 1 is as it was, and loads. */
static void slot1_intact(const zcal_flash *d, const geo *g, uint32_t fmt)
{
    zcal_blob_calib out;
    zcal_store_info info;
    assert_memory_equal(mem + g->slot1, start_img + g->slot1, g->slot_bytes);
    ZT_STATUS(zcal_store_load(d, fresh_work(g), work_bytes(g), &out, &info), ZCAL_OK);
    assert_true(is_calib(&out, 1, fmt));
    assert_int_equal(info.slot, 1);
    assert_int_equal(info.sequence, 2);
}

/* Bits that will not program (worn cells) or will not erase: the save reports
 * ZCAL_ERR_FLASH_VERIFY, slot 1 keeps the newest calibration, and once the
 * flash is healthy again the next save works. */
static void test_stuck_bits(void **state)
{
    unsigned gi, f, c;
    (void)state;
    for (gi = 0; gi < NGEOS_QUICK; gi++) {
        const geo *g = &geos[gi];
        for (f = 0; f < 2; f++) {
            const uint32_t m = up(24u + (uint32_t)zcal_blob_size(fmts[f]), g->unit);
            /* where, and which kind: header, payload, padding-free commit word, header CRC copy */
            const uint32_t at[5] = {0, 24, 24 + 100, m, m + 4};
            for (c = 0; c < 6; c++) {
                const zcal_flash d = setup(g);
                zcal_blob_calib x;
                two_records(&d, g, fmts[f]);
                make_calib(2, &x);
                if (c < 5) {
                    sim.stuck_addr = g->base + g->slot0 + at[c];
                    sim.stuck1 = 0xFF; /* no bit there can be cleared */
                } else {
                    sim.stuck_addr = g->base + g->slot0 + 50;
                    sim.stuck0 = 0x10; /* one bit stays 0 through the erase */
                }
                ZT_STATUS(zcal_store_save(&d, &x, fmts[f], fresh_work(g), work_bytes(g), NULL),
                          ZCAL_ERR_FLASH_VERIFY);
                assert_int_equal(sim.violations, 0);
                if (c == 5) assert_int_equal(sim.programs, 0); /* found blank-checking */
                slot1_intact(&d, g, fmts[f]);
                sim.stuck1 = sim.stuck0 = 0;
                ZT_STATUS(zcal_store_save(&d, &x, fmts[f], fresh_work(g), work_bytes(g), NULL), ZCAL_OK);
                expect_load(&d, g, 2, fmts[f], 0, 3, ZCAL_OK);
            }
        }
    }
}

/* Each read, program and erase call of a save failing in turn:
 * ZCAL_ERR_FLASH_IO, slot 1 as it was; a failed erase or program leaves the
 * previous calibration; a failed read, the previous one or (only in the last
 * check, after the commit area) the new one. Then a load's reads failing:
 * ZCAL_ERR_FLASH_IO, out and info untouched. */
static void test_callback_failures(void **state)
{
    const geo *g = &geos[0];
    unsigned long reads, programs, erases, i, load_reads;
    unsigned f;
    (void)state;
    for (f = 0; f < 2; f++) {
        zcal_flash d = setup(g);
        zcal_blob_calib x, out, before;
        zcal_store_info info, info0;
        two_records(&d, g, fmts[f]);
        make_calib(2, &x);
        ZT_STATUS(zcal_store_save(&d, &x, fmts[f], fresh_work(g), work_bytes(g), NULL), ZCAL_OK);
        reads = sim.reads;
        programs = sim.programs;
        erases = sim.erases;
        assert_int_equal(programs, 2);
        for (i = 1; i <= reads + programs + erases; i++) {
            const unsigned long kind = i <= reads ? 0 : (i <= reads + programs ? 1 : 2);
            memcpy(mem, start_img, flash_size(g));
            zt_flash_reset(&sim);
            if (kind == 0) sim.fail_read = i;
            else if (kind == 1) sim.fail_program = i - reads;
            else sim.fail_erase = i - reads - programs;
            memset(&info, 0x6E, sizeof info);
            info0 = info;
            ZT_STATUS(zcal_store_save(&d, &x, fmts[f], fresh_work(g), work_bytes(g), &info), ZCAL_ERR_FLASH_IO);
            assert_memory_equal(&info, &info0, sizeof info);
            assert_memory_equal(mem + g->slot1, start_img + g->slot1, g->slot_bytes);
            zt_flash_reset(&sim);
            ZT_STATUS(zcal_store_load(&d, fresh_work(g), work_bytes(g), &out, &info), ZCAL_OK);
            if (kind != 0 || !is_calib(&out, 2, fmts[f])) {
                assert_true(is_calib(&out, 1, fmts[f]));
                assert_int_equal(info.slot, 1);
            }
        }
        /* a load whose reads fail */
        memcpy(mem, start_img, flash_size(g));
        zt_flash_reset(&sim);
        ZT_STATUS(zcal_store_load(&d, fresh_work(g), work_bytes(g), &out, &info), ZCAL_OK);
        load_reads = sim.reads;
        assert_int_equal(load_reads, 4); /* each slot: the header, then the rest */
        for (i = 1; i <= load_reads; i++) {
            zt_flash_reset(&sim);
            sim.fail_read = i;
            memset(&out, 0x2D, sizeof out);
            memset(&info, 0x2D, sizeof info);
            before = out;
            info0 = info;
            ZT_STATUS(zcal_store_load(&d, fresh_work(g), work_bytes(g), &out, &info), ZCAL_ERR_FLASH_IO);
            assert_memory_equal(&out, &before, sizeof out);
            assert_memory_equal(&info, &info0, sizeof info);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_golden_records),
        cmocka_unit_test(test_round_trips),
        cmocka_unit_test(test_sequence_numbers),
        cmocka_unit_test(test_record_rules),
        cmocka_unit_test(test_record_beyond_slot),
        cmocka_unit_test(test_power_cut_campaign),
        cmocka_unit_test(test_bit_flips),
        cmocka_unit_test(test_stuck_bits),
        cmocka_unit_test(test_callback_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
