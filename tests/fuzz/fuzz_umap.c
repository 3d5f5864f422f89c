/* fuzz_umap.c - libFuzzer harness for the undistortion map and the
 * streaming remap: zcal_undistort_new_camera(), zcal_umap_init(),
 * zcal_umap_row(), zcal_umap_strip_rows(), zcal_remap_init/span/row().
 *
 * Input: [mode] then a source camera (plausible, from fz_camera, with a few
 * values made special in mode 1, or every value from fz_real in mode 2),
 * sizes (source and output up to FZ_MAXW x FZ_MAXH, sometimes 0, 1 or
 * beyond the limits), a step (in and out of range), the output camera
 * (zcal_undistort_new_camera with an input alpha, or raw values), a border
 * value, and a frame of source pixels.
 * Contract checked (include/zcal_undistort.h): every status documented; on
 * failure the outputs are untouched; on success the map has the documented
 * node counts, each node is ZCAL_MAP_INVALID or a finite fixed-point pair,
 * the invalid count matches, and the remap of the frame streamed through a
 * ring of exactly zcal_umap_strip_rows() rows (rows pushed in order) gives the
 * same output as through a table of the whole frame; every output row's span
 * lies inside the source image; a row after the last is ZCAL_ERR_STATE; a
 * table missing a needed row is refused with ZCAL_ERR_ARG; a map changed
 * from outside is ZCAL_ERR_CORRUPT or still consistent.
 */
#include "fuzz_common.h"
#include "zcal_undistort.h"

#define FZ_MAXW 160u
#define FZ_MAXH 120u
#define FZ_NODES_MAX (ZCAL_MAP_NODES(FZ_MAXW, ZCAL_MAP_STEP_LOG2_MIN))

static uint8_t frame[FZ_MAXH][FZ_MAXW];
static uint8_t out_a[FZ_MAXH][FZ_MAXW];
static uint8_t out_b[FZ_MAXW];
static uint8_t ring[FZ_MAXH][FZ_MAXW];
static const uint8_t *table[FZ_MAXH];
static zcal_map_node nodes[2 * FZ_NODES_MAX];

static const zcal_status init_documented[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG};
static const zcal_status newcam_documented[] = {ZCAL_ERR_NULL, ZCAL_ERR_NONFINITE, ZCAL_ERR_ARG,
                                                ZCAL_ERR_BEYOND_VALID_RADIUS,
                                                ZCAL_ERR_DISTORTION_NOT_INVERTIBLE,
                                                ZCAL_ERR_NO_CONVERGENCE, ZCAL_ERR_SINGULAR};

static void source_camera(fz_in *in, uint32_t mode, zcal_camera *z)
{
    fz_cam c;
    unsigned i;
    zcal_real vr = 0;
    fz_camera(in, FZ_MAXW, FZ_MAXH, &c);
    memset(z, 0, sizeof *z);
    z->fx = (zcal_real)c.fx;
    z->fy = (zcal_real)c.fy;
    z->cx = (zcal_real)c.cx;
    z->cy = (zcal_real)c.cy;
    z->skew = (zcal_real)c.skew;
    for (i = 0; i < 5; i++) z->dist[i] = (zcal_real)c.k[i];
    if (fz_u8(in) < 200u && zcal_camera_valid_radius(z, &vr, NULL) == ZCAL_OK) z->valid_radius = vr;
    if (mode == 1u) {
        zcal_real *slot[8] = {&z->fx, &z->fy, &z->cx, &z->cy, &z->skew, &z->dist[0], &z->dist[4],
                              &z->valid_radius};
        *slot[fz_u8(in) % 8u] = fz_u8(in) < 128u ? (zcal_real)0 : fz_special(fz_u8(in));
    } else if (mode == 2u) {
        zcal_real *slot[8] = {&z->fx, &z->fy, &z->cx, &z->cy, &z->skew, &z->dist[0], &z->dist[1],
                              &z->valid_radius};
        for (i = 0; i < 8; i++) *slot[i] = fz_real(in);
    }
}

static uint32_t dim(fz_in *in, uint32_t max)
{
    uint8_t k = fz_u8(in);
    if (k < 8u) return k % 3u;                            /* 0, 1, 2 */
    if (k == 255u) return ZCAL_MAP_MAX_SIZE + 1u + fz_u8(in);  /* beyond the limit */
    return 2u + fz_u16(in) % (max - 1u);
}

static int camera_finite(const zcal_camera *c)
{
    unsigned i;
    for (i = 0; i < 5; i++) if (!fz_finite(c->dist[i])) return 0;
    return fz_finite(c->fx) && fz_finite(c->fy) && fz_finite(c->cx) && fz_finite(c->cy) &&
           fz_finite(c->skew) && fz_finite(c->valid_radius);
}

/* Every grid row: statuses, node values, invalid counts. */
static void check_rows(const zcal_umap *m)
{
    uint32_t j, i, inv;
    zcal_status st;
    for (j = 0; j < m->nodes_y; j++) {
        uint32_t bad = 0;
        st = zcal_umap_row(m, j, nodes, &inv);
        fuzz_check(st == ZCAL_OK, "umap_row %u: %s", j, zcal_status_str(st));
        for (i = 0; i < m->nodes_x; i++) bad += nodes[i].u == ZCAL_MAP_INVALID;
        fuzz_check(bad == inv, "row %u: %u invalid nodes, reported %u", j, bad, inv);
    }
    memset(nodes, 0x5A, sizeof nodes);
    st = zcal_umap_row(m, m->nodes_y, nodes, NULL);
    fuzz_check(st == ZCAL_ERR_ARG, "umap_row past the last row: %s", zcal_status_str(st));
    fuzz_check(nodes[0].u == 0x5A5A5A5A, "umap_row wrote on failure");
}

/* Pass A through a table of the whole frame, pass B through the ring. */
static void check_remap(const zcal_umap *m, uint8_t border, uint32_t strip)
{
    zcal_remap r;
    uint32_t y, first, count, next = 0, i;
    zcal_status st;
    for (y = 0; y < m->src_height; y++) table[y] = frame[y];
    st = zcal_remap_init(&r, m, nodes, 2 * m->nodes_x, border);
    fuzz_check(st == ZCAL_OK, "remap_init: %s", zcal_status_str(st));
    for (y = 0; y < m->dst_height; y++) {
        st = zcal_remap_row(&r, table, 0, m->src_height, out_a[y]);
        fuzz_check(st == ZCAL_OK, "remap_row %u (whole frame): %s", y, zcal_status_str(st));
    }
    st = zcal_remap_row(&r, table, 0, m->src_height, out_b);
    fuzz_check(st == ZCAL_ERR_STATE, "remap_row after the frame: %s", zcal_status_str(st));
    st = zcal_remap_init(&r, m, nodes, 2 * m->nodes_x, border);
    fuzz_check(st == ZCAL_OK, "remap_init (B): %s", zcal_status_str(st));
    for (y = 0; y < m->dst_height; y++) {
        st = zcal_remap_span(&r, &first, &count);
        fuzz_check(st == ZCAL_OK, "remap_span %u: %s", y, zcal_status_str(st));
        fuzz_check(count == 0 || (first < m->src_height && count <= m->src_height - first),
                   "row %u: span %u + %u outside the source", y, first, count);
        fuzz_check(count <= strip, "row %u reads %u rows, ring of %u", y, count, strip);
        while (count > 0 && next < first + count) {
            memcpy(ring[next % strip], frame[next], m->src_width);
            next++;
        }
        fuzz_check(count == 0 || first + strip >= next, "row %u: row %u left the ring of %u", y, first, strip);
        for (i = 0; i < count; i++) table[i] = ring[(first + i) % strip];
        if (count > 1u && y == 0u) {
            memset(out_b, 0x77, sizeof out_b);
            st = zcal_remap_row(&r, table + 1, first + 1u, count - 1u, out_b);
            fuzz_check(st == ZCAL_ERR_ARG, "table missing the first row: %s", zcal_status_str(st));
            fuzz_check(out_b[0] == 0x77, "remap_row wrote on failure");
        }
        st = zcal_remap_row(&r, table, first, count, out_b);
        fuzz_check(st == ZCAL_OK, "remap_row %u (ring): %s", y, zcal_status_str(st));
        fuzz_check(memcmp(out_b, out_a[y], m->dst_width) == 0, "row %u: ring and whole frame differ", y);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in;
    zcal_camera cam, ncam, ncam0;
    zcal_rect roi, roi0;
    zcal_umap m, m0;
    uint32_t mode, sw, sh, dw, dh, step, strip = 0, x, y;
    uint8_t border;
    zcal_status st;
    fz_init(&in, data, size);
    mode = fz_u8(&in) % 3u;
    source_camera(&in, mode, &cam);
    sw = dim(&in, FZ_MAXW);
    sh = dim(&in, FZ_MAXH);
    dw = dim(&in, FZ_MAXW);
    dh = dim(&in, FZ_MAXH);
    step = fz_u8(&in) < 240u ? 2u + fz_u8(&in) % 5u : fz_u8(&in) % 9u;
    border = fz_u8(&in);
    memset(&ncam, 0xA5, sizeof ncam);
    memset(&roi, 0xA5, sizeof roi);
    ncam0 = ncam;
    roi0 = roi;
    st = zcal_undistort_new_camera(&cam, sw, sh, (zcal_real)fz_range(&in, -0.2, 1.2),
                                   fz_u8(&in) < 128u ? 0u : dw, fz_u8(&in) < 128u ? 0u : dh, &ncam, &roi);
    fuzz_check(fz_status_in(st, newcam_documented, 7), "new_camera: %s", zcal_status_str(st));
    if (!camera_finite(&cam)) fuzz_check(st != ZCAL_OK, "new_camera: non-finite camera accepted");
    if (st != ZCAL_OK) {
        fuzz_check(memcmp(&ncam, &ncam0, sizeof ncam) == 0 && memcmp(&roi, &roi0, sizeof roi) == 0,
                   "new_camera wrote on failure");
        memset(&ncam, 0, sizeof ncam); /* an output camera from the input instead */
        ncam.fx = (zcal_real)fz_range(&in, -10.0, 400.0);
        ncam.fy = ncam.fx;
        ncam.cx = (zcal_real)fz_range(&in, -50.0, 200.0);
        ncam.cy = (zcal_real)fz_range(&in, -50.0, 200.0);
    } else {
        fuzz_check(fz_finite(ncam.fx) && fz_finite(ncam.fy) && ncam.fx > 0 && ncam.fy > 0 &&
                   fz_finite(ncam.cx) && fz_finite(ncam.cy), "new_camera: not a camera");
        fuzz_check(ncam.skew == 0 && ncam.dist[0] == 0 && ncam.valid_radius == 0, "new_camera: not a pinhole");
    }
    memset(&m, 0x3C, sizeof m);
    m0 = m;
    st = zcal_umap_init(&m, &cam, &ncam, sw, sh, dw, dh, step);
    fuzz_check(fz_status_in(st, init_documented, 3), "umap_init: %s", zcal_status_str(st));
    if (st != ZCAL_OK) {
        fuzz_check(memcmp(&m, &m0, sizeof m) == 0, "umap_init wrote on failure");
        return 0;
    }
    fuzz_check(camera_finite(&cam) && sw >= 2u && sh >= 1u && dw >= 1u && dh >= 1u &&
               sw <= ZCAL_MAP_MAX_SIZE && dw <= ZCAL_MAP_MAX_SIZE &&
               step >= ZCAL_MAP_STEP_LOG2_MIN && step <= ZCAL_MAP_STEP_LOG2_MAX,
               "umap_init accepted %ux%u -> %ux%u step %u", sw, sh, dw, dh, step);
    fuzz_check(m.nodes_x == ZCAL_MAP_NODES(dw, step) && m.nodes_y == ZCAL_MAP_NODES(dh, step), "node counts");
    if (sw > FZ_MAXW || sh > FZ_MAXH || dw > FZ_MAXW || dh > FZ_MAXH) {
        return 0; /* accepted sizes beyond this harness's buffers */
    }
    check_rows(&m);
    st = zcal_umap_strip_rows(&m, nodes, &strip);
    fuzz_check(st == ZCAL_OK, "strip_rows: %s", zcal_status_str(st));
    fuzz_check(strip <= sh, "ring of %u rows for a %u-row source", strip, sh);
    for (y = 0; y < sh; y++)
        for (x = 0; x < sw; x++) frame[y][x] = (fz_u8(&in) < 128u) ? (uint8_t)(x * 7u + y * 13u) : fz_u8(&in);
    check_remap(&m, border, strip > 0u ? strip : 1u);
    m.nodes_x += 1u; /* changed from outside */
    st = zcal_umap_row(&m, 0, nodes, NULL);
    fuzz_check(st == ZCAL_ERR_CORRUPT, "umap_row on a changed map: %s", zcal_status_str(st));
    return 0;
}
