/* fuzz_blob.c - libFuzzer harness for the stored-calibration reader and writer.
 *
 * 1. The whole input is a candidate blob for zcal_blob_read(). Checked:
 *    the status is documented; on failure the output is untouched; on
 *    success the blob is version 1 or 2 with that version's size, every
 *    content rule of zcal_blob.h holds (version 1: no valid radius, no
 *    result flags), and writing the record back in the blob's own real
 *    format gives the input byte for byte for version 2, and for version 1
 *    the same bytes as version 2: version and size updated, a +0 valid
 *    radius and zero result flags appended, a new CRC (except a binary64
 *    blob read by a float build, which rounds).
 * 2. The input, copied over a zcal_blob_calib record, is given to
 *    zcal_blob_write() in both formats. Checked: documented status; on
 *    success the blob is version 2 and reads back, and in the native format
 *    bit for bit (std.valid_radius, not stored, reads back as +0).
 */
#include "fuzz_common.h"

#include "zcal_blob.h"

static const zcal_status read_documented[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_BLOB_SIZE, ZCAL_ERR_BLOB_MAGIC,
    ZCAL_ERR_BLOB_VERSION, ZCAL_ERR_BLOB_CRC, ZCAL_ERR_BLOB_CONTENT,
};
static const zcal_status write_documented[] = {
    ZCAL_ERR_NULL, ZCAL_ERR_ARG, ZCAL_ERR_NONFINITE, ZCAL_ERR_BLOB_SIZE,
};

static int same_bits(const zcal_real *a, const zcal_real *b)
{
    return memcmp(a, b, sizeof *a) == 0;
}

/* Every stored field (std.valid_radius is not stored). */
static int same_record(const zcal_blob_calib *a, const zcal_blob_calib *b)
{
    const zcal_real *ra[23] = {&a->camera.fx, &a->camera.fy, &a->camera.cx, &a->camera.cy,
                               &a->camera.skew, &a->camera.dist[0], &a->camera.dist[1],
                               &a->camera.dist[2], &a->camera.dist[3], &a->camera.dist[4],
                               &a->std.fx, &a->std.fy, &a->std.cx, &a->std.cy, &a->std.skew,
                               &a->std.dist[0], &a->std.dist[1], &a->std.dist[2],
                               &a->std.dist[3], &a->std.dist[4], &a->rms, &a->sigma,
                               &a->camera.valid_radius};
    const zcal_real *rb[23] = {&b->camera.fx, &b->camera.fy, &b->camera.cx, &b->camera.cy,
                               &b->camera.skew, &b->camera.dist[0], &b->camera.dist[1],
                               &b->camera.dist[2], &b->camera.dist[3], &b->camera.dist[4],
                               &b->std.fx, &b->std.fy, &b->std.cx, &b->std.cy, &b->std.skew,
                               &b->std.dist[0], &b->std.dist[1], &b->std.dist[2],
                               &b->std.dist[3], &b->std.dist[4], &b->rms, &b->sigma,
                               &b->camera.valid_radius};
    int i;
    for (i = 0; i < 23; i++) {
        if (!same_bits(ra[i], rb[i])) return 0;
    }
    for (i = 0; i < (int)ZCAL_BLOB_TAGS; i++) {
        if (a->tag[i] != b->tag[i]) return 0;
    }
    return a->image_width == b->image_width && a->image_height == b->image_height &&
           a->dist == b->dist && a->flags == b->flags && a->result_flags == b->result_flags &&
           a->init == b->init && a->stop == b->stop && a->iterations == b->iterations &&
           a->points_used == b->points_used && a->outliers == b->outliers &&
           a->views_used == b->views_used && a->views_rejected == b->views_rejected;
}

/* The content rules of zcal_blob.h, restated independently, for a record
 * read from a blob of format version `version` (1 or 2). */
static void check_rules(const zcal_blob_calib *c, uint32_t version)
{
    const zcal_real zero = 0;
    int nd = -1, k;
    const zcal_real *r = &c->camera.fx;
    switch ((uint32_t)c->dist) {
    case 0: nd = 0; break;
    case 1: nd = 1; break;
    case 2: nd = 2; break;
    case 4: nd = 4; break;
    case 5: nd = 5; break;
    default: fuzz_fail("accepted dist %u", (unsigned)c->dist);
    }
    (void)r;
    fuzz_check(c->image_width > 0u && c->image_height > 0u, "accepted image size 0");
    fuzz_check((c->flags & ~ZCAL_BLOB_FLAGS_MASK) == 0u, "accepted flags 0x%x", (unsigned)c->flags);
    fuzz_check((uint32_t)c->init >= 1u && (uint32_t)c->init <= (version == 1u ? 3u : 5u),
               "accepted init %u in version %u", (unsigned)c->init, (unsigned)version);
    fuzz_check((c->result_flags & ~ZCAL_BLOB_RESULT_FLAGS_MASK) == 0u, "accepted result flags 0x%x",
               (unsigned)c->result_flags);
    fuzz_check(fz_finite(c->camera.valid_radius) && c->camera.valid_radius >= 0,
               "accepted valid radius %g", (double)c->camera.valid_radius);
    fuzz_check(same_bits(&c->std.valid_radius, &zero), "std.valid_radius not +0");
    if (version == 1u) {
        fuzz_check(same_bits(&c->camera.valid_radius, &zero) && c->result_flags == 0u,
                   "version 1 gave a valid radius or result flags");
    }
    fuzz_check((uint32_t)c->stop <= 6u, "accepted stop %u", (unsigned)c->stop);
    fuzz_check(c->iterations <= ZCAL_LM_HARD_MAX_ITER, "accepted iterations %u", (unsigned)c->iterations);
    fuzz_check(fz_finite(c->camera.fx) && c->camera.fx > 0, "accepted fx %g", (double)c->camera.fx);
    fuzz_check(fz_finite(c->camera.fy) && c->camera.fy > 0, "accepted fy %g", (double)c->camera.fy);
    fuzz_check(fz_finite(c->camera.cx) && fz_finite(c->camera.cy) && fz_finite(c->camera.skew),
               "accepted non-finite cx/cy/skew");
    fuzz_check(fz_finite(c->std.fx) && c->std.fx >= 0 && fz_finite(c->std.fy) && c->std.fy >= 0 &&
                   fz_finite(c->std.cx) && c->std.cx >= 0 && fz_finite(c->std.cy) && c->std.cy >= 0 &&
                   fz_finite(c->std.skew) && c->std.skew >= 0,
               "accepted a bad standard deviation");
    for (k = 0; k < 5; k++) {
        fuzz_check(fz_finite(c->camera.dist[k]) && fz_finite(c->std.dist[k]) && c->std.dist[k] >= 0,
                   "accepted dist term %d", k);
        if (k >= nd) {
            fuzz_check(c->camera.dist[k] == 0 && c->std.dist[k] == 0, "accepted unestimated term %d", k);
        }
    }
    fuzz_check(fz_finite(c->rms) && c->rms >= 0 && fz_finite(c->sigma) && c->sigma >= 0,
               "accepted rms/sigma");
}

static void fuzz_read(const uint8_t *data, size_t size)
{
    zcal_blob_calib out, before;
    unsigned char again[ZCAL_BLOB_MAX_BYTES], want[ZCAL_BLOB_MAX_BYTES];
    size_t written = 0, k;
    zcal_status st;
    uint32_t fmt, version;

    memset(&out, 0x6B, sizeof out);
    memcpy(&before, &out, sizeof out);
    st = zcal_blob_read(data, size, &out);
    fuzz_check(st == ZCAL_OK || fz_status_in(st, read_documented, 6), "read: status %d", (int)st);
    if (st != ZCAL_OK) {
        fuzz_check(memcmp(&out, &before, sizeof out) == 0, "read: output written on failure");
        return;
    }
    version = (uint32_t)data[4] | ((uint32_t)data[5] << 8);
    fmt = (uint32_t)data[6] | ((uint32_t)data[7] << 8);
    fuzz_check(version == 1u || version == 2u, "read: accepted version %u", (unsigned)version);
    fuzz_check(fmt == 4u || fmt == 8u, "read: accepted real format %u", (unsigned)fmt);
    /* sizes from the table: 72 + 22R + 4 (version 1), 72 + 23R + 8 (version 2) */
    fuzz_check(size == (version == 1u ? 76u + 22u * fmt : 80u + 23u * fmt),
               "read: accepted %zu bytes of version %u, format %u", size, (unsigned)version,
               (unsigned)fmt);
    check_rules(&out, version);
    st = zcal_blob_write(&out, fmt, again, sizeof again, &written);
    fuzz_check(st == ZCAL_OK, "a record the reader accepted is refused by the writer: %d", (int)st);
    fuzz_check(written == 80u + 23u * fmt, "rewritten size %zu, format %u", written, (unsigned)fmt);
    fuzz_check(again[4] == 2u && again[5] == 0u, "rewritten as version %u", (unsigned)again[4]);
#ifdef ZCAL_REAL_FLOAT
    if (fmt == ZCAL_BLOB_REAL_F64) return; /* narrowed on read: need not give the same bytes */
#endif
    /* what the writer must give: the input itself (version 2), or the input
     * without its CRC, as version 2 of that size, and zero bytes for a +0
     * valid radius and no result flags (version 1); then the CRC */
    memset(want, 0, sizeof want);
    memcpy(want, data, size - 4u);
    want[4] = 2u;
    want[5] = 0u;
    for (k = 0; k < 4u; k++) want[8u + k] = (unsigned char)(written >> (8u * k));
    {
        uint32_t crc = zcal_crc32(0u, want, written - 4u);
        for (k = 0; k < 4u; k++) want[written - 4u + k] = (unsigned char)(crc >> (8u * k));
    }
    if (version == 2u) fuzz_check(memcmp(want, data, size) == 0, "harness: version-2 expectation wrong");
    fuzz_check(memcmp(again, want, written) == 0, "re-encoding a valid version-%u blob gave other bytes",
               (unsigned)version);
}

static void fuzz_write(const uint8_t *data, size_t size)
{
    zcal_blob_calib c, back;
    unsigned char buf[ZCAL_BLOB_MAX_BYTES + 8];
    size_t f;
    static const uint32_t fmts[2] = {ZCAL_BLOB_REAL_F32, ZCAL_BLOB_REAL_F64};

    memset(&c, 0, sizeof c);
    memcpy(&c, data, size < sizeof c ? size : sizeof c);
    for (f = 0; f < 2; f++) {
        size_t cap = sizeof buf, written = 0;
        zcal_status st;
        if (size > sizeof c) cap = data[sizeof c] % (sizeof buf + 1u); /* sometimes short */
        memset(buf, 0xC3, sizeof buf);
        st = zcal_blob_write(&c, fmts[f], buf, cap, &written);
        fuzz_check(st == ZCAL_OK || fz_status_in(st, write_documented, 4), "write: status %d", (int)st);
        if (st != ZCAL_OK) {
            size_t k;
            for (k = 0; k < sizeof buf; k++) fuzz_check(buf[k] == 0xC3, "write: buffer touched on failure");
            continue;
        }
        fuzz_check(written == zcal_blob_size(fmts[f]) && written <= cap, "write: size %zu", written);
        fuzz_check(written == 80u + 23u * fmts[f], "write: size %zu is not version 2's", written);
        fuzz_check(buf[4] == 2u && buf[5] == 0u, "write: version %u", (unsigned)buf[4]);
        st = zcal_blob_read(buf, written, &back);
        fuzz_check(st == ZCAL_OK, "a written blob does not read back: %d", (int)st);
        check_rules(&back, 2u);
#ifdef ZCAL_REAL_FLOAT
        if (fmts[f] == ZCAL_BLOB_REAL_F32 || fmts[f] == ZCAL_BLOB_REAL_F64)
#else
        if (fmts[f] == ZCAL_BLOB_REAL_F64)
#endif
            fuzz_check(same_record(&c, &back), "native round trip not exact");
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_read(data, size);
    fuzz_write(data, size);
    return 0;
}
