/* fuzz_store.c - libFuzzer harness for the power-safe store (zcal_store.h):
 * its load path on any flash image, then a save on that image, whole or cut.
 *
 * Input: byte 0 picks the geometry (its low 7 bits modulo the table below,
 * the same as tests/fuzz/gen_store_vectors.py's) and the real format of the
 * save (bit 7: binary64); byte 1 says whether and where the save's power is
 * cut (0: no cut; else the cut kind of tests/support/simflash.h from its
 * high nibble, the program/erase call from its low nibble), bytes 2 and 3 the
 * cut's argument (bytes programmed, bytes erased, or the random mix); the
 * rest is the flash image from its first address, bytes beyond the input
 * erased (0xFF). On the simulated NOR flash of tests/support/simflash.c:
 *
 * 1. zcal_store_load(). Checked: the status is documented; on failure out and
 *    info are untouched; the harness's own reading of both slots, from the
 *    record table of zcal_store.h (not from src/store.c), agrees: each slot
 *    valid, empty or corrupt; on success the slot returned is the newest
 *    valid one (serial-number order, slot 0 when neither is newer), with its
 *    number, the other slot's state, and the calibration zcal_blob_read()
 *    gives for its payload; ZCAL_ERR_STORE_EMPTY exactly when both slots are
 *    empty, ZCAL_ERR_STORE_CORRUPT when no slot is valid otherwise.
 * 2. zcal_store_save() of a fixed calibration. Without a cut: ZCAL_OK, into
 *    the slot without the newest valid record, numbered one past it (1 when
 *    none), nothing outside that slot changed, and the load then gives the
 *    new calibration. With a cut: nothing outside the target slot changed,
 *    and the load gives what step 1 gave, or the new calibration.
 * 3. The store keeps the flash rules (aligned whole-unit programs over
 *    erased bytes, erases at block starts, accesses inside the flash).
 */
#include "fuzz_common.h"

#include "simflash.h"
#include "zcal_store.h"

/* (unit, erase block, slot 0 offset, slot 1 offset, slot bytes): gen_store_vectors.py's table. */
static const uint32_t geos[5][5] = {
    {8, 256, 0, 512, 512},
    {1, 128, 0, 384, 384},
    {16, 512, 512, 0, 512},
    {256, 1024, 0, 1024, 1024},
    {4, 64, 64, 1024, 640},
};
#define FLASH_MAX 2048u

static const zcal_status load_documented[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_FLASH_GEOMETRY, ZCAL_ERR_WORKSPACE_TOO_SMALL, ZCAL_ERR_FLASH_IO,
    ZCAL_ERR_STORE_EMPTY, ZCAL_ERR_STORE_CORRUPT,
};

/* CRC-32 bit by bit from its definition (reflected 0xEDB88320), not zcal_crc32(). */
static uint32_t ref_crc(const uint8_t *p, uint32_t n)
{
    uint32_t c = 0xFFFFFFFFu, i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : (c >> 1);
    }
    return c ^ 0xFFFFFFFFu;
}

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static uint32_t up(uint32_t n, uint32_t u)
{
    return (n + u - 1u) / u * u;
}

static int all(const uint8_t *p, uint32_t n, uint8_t v)
{
    uint32_t i;
    for (i = 0; i < n; i++) {
        if (p[i] != v) return 0;
    }
    return 1;
}

enum { SL_VALID, SL_EMPTY, SL_CORRUPT };

typedef struct judged {
    int verdict;
    uint32_t seq;
    zcal_blob_calib calib;
} judged;

/* A slot's bytes judged by the rules of zcal_store.h. */
static void judge(const uint8_t *s, uint32_t slot_bytes, uint32_t unit, judged *j)
{
    uint32_t len, m, c;
    j->verdict = SL_CORRUPT;
    if (all(s, 24, 0xFF)) {
        j->verdict = SL_EMPTY;
        return;
    }
    if (ref_crc(s, 20) != le32(s + 20) || le32(s) != 0x5253435Au || s[4] != 1 || s[5] != 0 ||
        (uint32_t)(s[6] | (s[7] << 8)) != unit)
        return;
    len = le32(s + 12);
    if (len > 264u) return;
    m = up(24u + len, unit);
    c = up(8u, unit);
    if (m + c > slot_bytes) return;
    if (ref_crc(s + 24, len) != le32(s + 16) || !all(s + 24 + len, m - 24u - len, 0) ||
        le32(s + m) != 0x4B4F435Au || le32(s + m + 4) != le32(s + 20) || !all(s + m + 8, c - 8u, 0))
        return;
    if (zcal_blob_read(s + 24, len, &j->calib) != ZCAL_OK) return;
    j->seq = le32(s + 8);
    j->verdict = SL_VALID;
}

/* The newest valid slot of two judged ones, -1 when none. */
static int newest(const judged j[2])
{
    if (j[0].verdict == SL_VALID && j[1].verdict == SL_VALID) {
        const uint32_t d = j[1].seq - j[0].seq;
        return (d != 0u && d < 0x80000000u) ? 1 : 0;
    }
    if (j[0].verdict == SL_VALID) return 0;
    if (j[1].verdict == SL_VALID) return 1;
    return -1;
}

static zcal_status as_status(int verdict)
{
    return verdict == SL_VALID ? ZCAL_OK : (verdict == SL_EMPTY ? ZCAL_ERR_STORE_EMPTY : ZCAL_ERR_STORE_CORRUPT);
}

/* Two records are the same calibration stored in format fmt: they write the same blob. */
static int same_calib(const zcal_blob_calib *a, const zcal_blob_calib *b, uint32_t fmt)
{
    uint8_t x[ZCAL_BLOB_MAX_BYTES], y[ZCAL_BLOB_MAX_BYTES];
    size_t nx = 0, ny = 0;
    if (zcal_blob_write(a, fmt, x, sizeof x, &nx) != ZCAL_OK) return 0;
    if (zcal_blob_write(b, fmt, y, sizeof y, &ny) != ZCAL_OK) return 0;
    return nx == ny && memcmp(x, y, nx) == 0;
}

static void the_calib(zcal_blob_calib *c)
{
    memset(c, 0, sizeof *c);
    c->camera.fx = (zcal_real)612.5;
    c->camera.fy = (zcal_real)610.25;
    c->camera.cx = (zcal_real)322.0;
    c->camera.cy = (zcal_real)241.5;
    c->camera.dist[0] = (zcal_real)-0.125;
    c->camera.dist[1] = (zcal_real)0.03125;
    c->std.fx = (zcal_real)0.25;
    c->rms = (zcal_real)0.0625;
    c->sigma = (zcal_real)0.07;
    c->image_width = 640u;
    c->image_height = 480u;
    c->dist = ZCAL_DIST_K1K2;
    c->init = ZCAL_INIT_RADIAL;
    c->stop = ZCAL_STOP_XTOL;
    c->tag[0] = 0x5707Eu;
}

static uint8_t mem[FLASH_MAX], img[FLASH_MAX];
static uint8_t work[ZCAL_STORE_WORK_BYTES(256)];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint32_t *g = geos[(size > 0 ? data[0] & 0x7Fu : 0u) % 5u];
    const uint32_t fmt = (size > 0 && (data[0] & 0x80u)) ? ZCAL_BLOB_REAL_F64 : ZCAL_BLOB_REAL_F32;
    const uint8_t action = size > 1 ? data[1] : 0u;
    const uint32_t arg = (size > 2 ? data[2] : 0u) | ((size > 3 ? (uint32_t)data[3] : 0u) << 8);
    const uint32_t unit = g[0], sb = g[4];
    const uint32_t flash = (g[2] > g[3] ? g[2] : g[3]) + sb;
    const uint32_t so[2] = {g[2], g[3]};
    const size_t wb = ZCAL_STORE_WORK_BYTES(unit);
    zt_flash sim;
    zcal_flash d;
    judged j[2];
    zcal_blob_calib out, before, mine;
    zcal_store_info info, info0;
    zcal_status st;
    int s, nw, cut;
    uint32_t target, seq;

    zt_flash_init(&sim, mem, 0, flash, g[1], unit);
    if (size > 4) memcpy(mem, data + 4, (size - 4) < flash ? (size - 4) : flash);
    memcpy(img, mem, flash);
    d = zt_flash_desc(&sim, so[0], so[1], sb);
    for (s = 0; s < 2; s++) judge(mem + so[s], sb, unit, &j[s]);
    nw = newest(j);

    /* 1. the load */
    memset(&out, 0x6B, sizeof out);
    memset(&info, 0x6B, sizeof info);
    before = out;
    info0 = info;
    st = zcal_store_load(&d, work, wb, &out, &info);
    fuzz_check(fz_status_in(st, load_documented, sizeof load_documented / sizeof load_documented[0]),
               "load: status %d", (int)st);
    fuzz_check(sim.violations == 0 && sim.programs == 0 && sim.erases == 0, "load: wrote or broke a flash rule");
    fuzz_check(memcmp(mem, img, flash) == 0, "load changed the flash");
    if (nw < 0) {
        const zcal_status want = (j[0].verdict == SL_EMPTY && j[1].verdict == SL_EMPTY) ? ZCAL_ERR_STORE_EMPTY
                                                                                       : ZCAL_ERR_STORE_CORRUPT;
        fuzz_check(st == want, "load: %s, the harness expects %s", zcal_status_str(st), zcal_status_str(want));
        fuzz_check(memcmp(&out, &before, sizeof out) == 0 && memcmp(&info, &info0, sizeof info) == 0,
                   "load: outputs written on failure");
    } else {
        fuzz_check(st == ZCAL_OK, "load: %s, the harness finds slot %d valid", zcal_status_str(st), nw);
        fuzz_check(info.slot == (uint32_t)nw && info.sequence == j[nw].seq, "load: slot %u number %u, expected %d %u",
                   (unsigned)info.slot, (unsigned)info.sequence, nw, (unsigned)j[nw].seq);
        fuzz_check(info.other == as_status(j[1 - nw].verdict), "load: other slot %s", zcal_status_str(info.other));
        fuzz_check(same_calib(&out, &j[nw].calib, ZCAL_BLOB_REAL_F64), "load: not the calibration of slot %d", nw);
    }

    /* 2. a save on the same flash, whole or cut */
    the_calib(&mine);
    target = nw == 0 ? 1u : 0u;
    seq = nw < 0 ? 1u : j[nw].seq + 1u;
    zt_flash_reset(&sim);
    if (action != 0u) {
        sim.cut_kind = ZT_CUT_OP + (action >> 4) % 5;
        sim.cut_op = action & 0x0Fu;
        sim.cut_arg = arg;
    }
    st = zcal_store_save(&d, &mine, fmt, work, wb, &info);
    cut = sim.cut_hit;
    fuzz_check(sim.violations == 0, "save broke a flash rule");
    fuzz_check(cut ? st == ZCAL_ERR_FLASH_IO : st == ZCAL_OK, "save: %s", zcal_status_str(st));
    fuzz_check(memcmp(mem, img, so[target]) == 0 &&
                   memcmp(mem + so[target] + sb, img + so[target] + sb, flash - so[target] - sb) == 0,
               "save: a byte outside slot %u changed", (unsigned)target);
    if (st == ZCAL_OK) {
        fuzz_check(info.slot == target && info.sequence == seq, "save: slot %u number %u, expected %u %u",
                   (unsigned)info.slot, (unsigned)info.sequence, (unsigned)target, (unsigned)seq);
    }
    zt_flash_power_on(&sim);
    zt_flash_reset(&sim);
    st = zcal_store_load(&d, work, wb, &out, &info);
    if (st == ZCAL_OK && info.slot == target && info.sequence == seq && same_calib(&out, &mine, fmt)) return 0;
    fuzz_check(cut, "after a whole save the load gives %s, not the new calibration", zcal_status_str(st));
    /* cut: what step 1 gave */
    if (nw < 0) {
        fuzz_check(st == ZCAL_ERR_STORE_EMPTY || st == ZCAL_ERR_STORE_CORRUPT, "after a cut: %s from nothing",
                   zcal_status_str(st));
    } else {
        fuzz_check(st == ZCAL_OK && info.slot == (uint32_t)nw && info.sequence == j[nw].seq &&
                       same_calib(&out, &j[nw].calib, ZCAL_BLOB_REAL_F64),
                   "after a cut: neither the calibration before nor the new one (%s)", zcal_status_str(st));
    }
    return 0;
}
