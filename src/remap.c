/* remap.c - the streaming remap: one output row per call, the map's nodes
 * interpolated bilinearly in exact fixed point, the 8-bit source sampled as
 * OpenCV's remap does it (INTER_LINEAR, BORDER_CONSTANT, float maps).
 *
 * Positions. The output row at offset t (0..S) of band j, in the cell
 * between node columns i and i + 1, reads at pixel s (0..S)
 *     p = [a (S-s)(S-t) + b s (S-t) + c (S-s) t + d s t] / (S^2 2^F),
 * a, b the band's top nodes, c, d its bottom ones, F = ZCAL_MAP_FRAC_BITS,
 * S = 2^k. Times 2^32 that is an integer (F + 2k <= 16 + 12 < 32), built as
 *     column   P_i = top_i (S-t) 2^(32-F-k) + bot_i t 2^(32-F-k)
 *     step     D   = (top_i+1 - top_i)(S-t) 2^(32-F-2k) + (bot_i+1 - bot_i) t 2^(32-F-2k)
 *     P(s) = P_i + s D   (exact: no drift; P(S) = P_i+1),
 * held in a uint64_t with a bias of 2^15 pixels (BIAS), so that every value
 * is positive and all of it is well-defined unsigned arithmetic: the high
 * word is floor(p) + 2^15, the low word the fraction.
 *
 * Rounding as OpenCV's remap of float maps: X = round(32 p), ix = X >> 5,
 * fx = X & 31. With A = P + 2^26 (1/64 pixel): high word = floor(p + 1/64) =
 * ix (+ bias), low word >> 27 = fx. OpenCV rounds ties (32 p exactly half an
 * odd integer... i.e. any exact half) to even, this rounds them up: the one
 * difference, at positions whose 32 p is an exact half.
 *
 * Ranges (the clamp of umap.c and the limits of zcal_undistort.h). Nodes:
 * |n| <= ZCAL_MAP_LIMIT < 2^(14+F) (2 ZCAL_MAP_MAX_SIZE pixels), so node
 * differences are below 2^(15+F) <= 2^31 (int32). Weights: (S - t) and t
 * times 2^(32-F-k) are at most 2^(32-F) <= 2^27 (int32; F >= 5). Products
 * are below 2^(14+F) 2^(32-F) = 2^46 and their sums below 2^47 (int64). A
 * position is a convex combination of nodes: |p| <= 2^14 pixels, so P lies in
 * [2^14 - 1, 3 2^14 + 1] 2^32, positive and below 2^48, and its high word
 * below 2^16; a step is below 2^(15+F) 2^(32-F-k) 2 = 2^(48-k). The
 * accumulators only ever hold P(s) + 2^26 for s <= S: no overflow anywhere,
 * whatever the map, for every step ZCAL_MAP_STEP_LOG2_MIN..MAX (k <= 6).
 *
 * Sampling, per pixel, in integers:
 *     top = p00 32 + (p01 - p00) fx,   bot = p10 32 + (p11 - p10) fx,
 *     out = (top 32 + (bot - top) fy + 512) >> 10,
 * which is OpenCV's (sum of w p + 2^14) >> 15 with w00 = (32-fx)(32-fy) 32,
 * w01 = fx (32-fy) 32, w10 = (32-fx) fy 32, w11 = fx fy 32 (its 8-bit
 * weights, exact multiples of 32): sum w p = 32 (top (32-fy) + bot fy).
 * BORDER_CONSTANT: a tap outside the source image reads the border value,
 * tap by tap; a sample with no tap inside is the border value. A cell with
 * an invalid node is border.
 *
 * Per cell and output row, when the sample positions at both node columns
 * lie in [0, w-2] and their rows in the caller's table (so does every pixel
 * between: p is linear in s), a loop without bounds checks; otherwise the
 * checked path, pixel by pixel.
 */
#include "remap.h"

#include "umap.h"

#define FB ZCAL_MAP_FRAC_BITS
#define BIAS_PX 32768u
#define BIAS ((uint64_t)BIAS_PX << 32)
#define HALF ((uint64_t)1 << 26)

/* The weights of one output row of a band. */
typedef struct band_w {
    const zcal_map_node *top;
    const zcal_map_node *bot;
    int32_t wt, wb; /* column: (S - t), t times 2^(32-F-k) */
    int32_t dt, db; /* step: (S - t), t times 2^(32-F-2k) */
    uint32_t k;     /* log2 S */
    uint32_t nx;    /* node columns */
    uint32_t ncell; /* cells: nx - 1, or 1 for a map of one column */
    uint32_t w;     /* output width */
} band_w;

/* The biased position (high word: integer part + BIAS_PX) at a node column. */
typedef struct col {
    uint64_t x, y;
    int valid;
} col;

static void band_weights(const zcal_umap *m, const zcal_map_node *top, const zcal_map_node *bot,
                         uint32_t t, band_w *b)
{
    const uint32_t k = m->step_log2, S = 1u << k, c = 32u - (uint32_t)FB - k;
    b->top = top;
    b->bot = bot;
    b->wt = (int32_t)((S - t) << c);
    b->wb = (int32_t)(t << c);
    b->dt = (int32_t)((S - t) << (c - k));
    b->db = (int32_t)(t << (c - k));
    b->k = k;
    b->nx = m->nodes_x;
    b->ncell = m->nodes_x > 1u ? m->nodes_x - 1u : 1u;
    b->w = m->dst_width;
}

static col column(const band_w *b, uint32_t i)
{
    const zcal_map_node a = b->top[i], c = b->bot[i];
    col r;
    r.valid = a.u != ZCAL_MAP_INVALID && c.u != ZCAL_MAP_INVALID;
    r.x = BIAS + HALF + (uint64_t)((int64_t)a.u * b->wt + (int64_t)c.u * b->wb);
    r.y = BIAS + HALF + (uint64_t)((int64_t)a.v * b->wt + (int64_t)c.v * b->wb);
    return r;
}

/* The per-pixel steps of cell i (columns i and i1, both valid). */
static void cell_steps(const band_w *b, uint32_t i, uint32_t i1, uint64_t *dx, uint64_t *dy)
{
    const zcal_map_node *t = b->top, *d = b->bot;
    *dx = (uint64_t)((int64_t)(t[i1].u - t[i].u) * b->dt + (int64_t)(d[i1].u - d[i].u) * b->db);
    *dy = (uint64_t)((int64_t)(t[i1].v - t[i].v) * b->dt + (int64_t)(d[i1].v - d[i].v) * b->db);
}

/* Pixels of cell i: S, the last one up to the output's edge (S + 1 when the
 * last pixel sits on the last node column). */
static uint32_t cell_pixels(const band_w *b, uint32_t i)
{
    return i + 1u == b->ncell ? b->w - (i << b->k) : 1u << b->k;
}

static uint32_t hi32(uint64_t a)
{
    return (uint32_t)(a >> 32);
}

/* ---- drawing ------------------------------------------------------------- */

/* The caller's table and what sampling needs of the source. */
typedef struct table {
    const uint8_t *const *rows;
    uint32_t first, count; /* rows[i] is source row first + i */
    uint32_t w, h;         /* source image */
    uint32_t border;
} table;

/* The sample at a node column lies in [0, w-2] x [first, first + count - 2]. */
static int fast_ok(const table *tb, const col *c)
{
    return hi32(c->x) - BIAS_PX <= tb->w - 2u && tb->count >= 2u &&
           hi32(c->y) - BIAS_PX - tb->first <= tb->count - 2u;
}

/* The fast loop holds y in 32 bits: [8 bits row | 5 bits fy | 19 bits
 * fraction], relative to the segment's first table row. Exact when the
 * positions' lowest bit, 2^(32-F-2k) of a pixel's 2^32, is at or above
 * bit 8 of 2^32 (F + 2k <= 24: every step at F = 12) and the segment spans
 * fewer than 256 rows. */
#define Y32_SHIFT 8u

/* A segment for the fast loop. */
typedef struct seg {
    uint64_t ax, dx;            /* x without the bias: high word ix */
    uint32_t ay, dy;            /* y in the 32-bit layout above */
    const uint8_t *const *rows; /* the table from the segment's first row */
} seg;

/* n pixels, every sample inside. The two taps of a row are read as one
 * little-endian pair (a halfword load where the core allows it), the four
 * spread as v = p00 | p01 << 8 | p10 << 16 | p11 << 24, and the rows
 * interpolated side by side in the two halves of one word:
 *     a = p00 | p10 << 16,  b = p01 | p11 << 16,
 *     tb = 32 a + (b - a) fx = top | bot << 16   (top, bot <= 8160),
 * then out = (top (32 - fy) + bot fy + 512) >> 10 with the weights packed
 * the same way, w = (32 - fy) | fy << 16 (halfword multiplies where the core
 * has them). Equal to the formula of the header, term by term. */
static ZCAL_NOINLINE void run_fast(uint8_t *o, uint32_t n, const seg *sg)
{
    const uint8_t *const end = o + n;
    const uint8_t *const *const rows = sg->rows;
    const uint64_t dx = sg->dx;
    const uint32_t dy = sg->dy;
    uint64_t ax = sg->ax;
    uint32_t ay = sg->ay;
    do {
        const uint8_t *const *r = rows + (ay >> 24);
        const uint32_t ix = hi32(ax), fx = (uint32_t)ax >> 27, fy = (ay >> 19) & 31u;
        const uint8_t *p = r[0] + ix, *q = r[1] + ix;
        const uint32_t v = ((uint32_t)p[0] | ((uint32_t)p[1] << 8)) |
                           (((uint32_t)q[0] | ((uint32_t)q[1] << 8)) << 16);
        const uint32_t a = v & 0x00FF00FFu, b = (v >> 8) & 0x00FF00FFu;
        const int32_t tb = (int32_t)((a << 5) + (b - a) * fx);
        const int32_t w = (int32_t)((fy << 16) - fy + 32u);
        const int32_t sum = (int32_t)(int16_t)(tb & 0xFFFF) * (int32_t)(int16_t)(w & 0xFFFF) +
                            512 + (tb >> 16) * (w >> 16);
        *o = (uint8_t)(sum >> 10);
        ax += dx;
        ay += dy;
    } while (++o != end);
}

/* The fast loop for a cell whose columns c0, c1 are both inside: 0 when
 * its rows span 256 or more (then the careful path). */
static int try_fast(const table *tb, uint8_t *o, uint32_t n, const col *c0, const col *c1,
                    uint64_t dx, uint64_t dy, uint32_t k)
{
    const uint32_t y0 = hi32(c0->y), y1 = hi32(c1->y);
    const uint32_t base = y0 < y1 ? y0 : y1, rise = y0 < y1 ? y1 - y0 : y0 - y1;
    seg sg;
    if ((uint32_t)FB + 2u * k > 32u - Y32_SHIFT || rise > 255u) {
        return 0;
    }
    sg.ax = c0->x - BIAS;
    sg.dx = dx;
    sg.ay = (uint32_t)((c0->y - ((uint64_t)base << 32)) >> Y32_SHIFT);
    sg.dy = (uint32_t)(dy >> Y32_SHIFT);
    sg.rows = tb->rows + (base - BIAS_PX - tb->first);
    run_fast(o, n, &sg);
    return 1;
}

/* A tap: the pixel, or the border value outside the image (x, y modulo
 * 2^32: a negative one is large). Inside, the row is in the table: the
 * table covers the rows the output row reads (zcal_remap_rows_read()). */
static uint32_t tap(const table *tb, uint32_t x, uint32_t y)
{
    return (x < tb->w && y < tb->h) ? tb->rows[y - tb->first][x] : tb->border;
}

/* n pixels, each tap checked. */
static void run_careful(const table *tb, uint8_t *o, uint32_t n, uint64_t ax, uint64_t dx,
                        uint64_t ay, uint64_t dy)
{
    uint32_t s;
    for (s = 0; s < n; ++s) {
        const uint32_t ix = hi32(ax) - BIAS_PX, iy = hi32(ay) - BIAS_PX;
        if (ix + 1u > tb->w || iy + 1u > tb->h) { /* ix or iy outside -1..size-1 */
            o[s] = (uint8_t)tb->border;
        } else {
            const uint32_t fx = (uint32_t)ax >> 27, fy = (uint32_t)ay >> 27;
            const uint32_t p00 = tap(tb, ix, iy), p01 = tap(tb, ix + 1u, iy);
            const uint32_t p10 = tap(tb, ix, iy + 1u), p11 = tap(tb, ix + 1u, iy + 1u);
            const uint32_t top = (p00 << 5) + (p01 - p00) * fx;
            const uint32_t bot = (p10 << 5) + (p11 - p10) * fx;
            o[s] = (uint8_t)(((top << 5) + (bot - top) * fy + 512u) >> 10);
        }
        ax += dx;
        ay += dy;
    }
}

static void draw_row(const zcal_remap *r, const table *tb, uint8_t *out)
{
    const zcal_umap *m = r->map;
    band_w b;
    col c0, c1;
    uint32_t i, s;
    int f0, f1;
    band_weights(m, r->nodes, r->nodes + m->nodes_x, r->y - (r->band << m->step_log2), &b);
    c0 = column(&b, 0);
    f0 = fast_ok(tb, &c0);
    for (i = 0; i < b.ncell; ++i) {
        const uint32_t n = cell_pixels(&b, i), i1 = i + 1u < b.nx ? i + 1u : i;
        uint8_t *o = out + (i << b.k);
        c1 = column(&b, i1);
        f1 = fast_ok(tb, &c1);
        if (!c0.valid || !c1.valid) {
            for (s = 0; s < n; ++s) {
                o[s] = (uint8_t)tb->border;
            }
        } else {
            uint64_t dx, dy;
            cell_steps(&b, i, i1, &dx, &dy);
            if (!f0 || !f1 || !try_fast(tb, o, n, &c0, &c1, dx, dy, b.k)) {
                run_careful(tb, o, n, c0.x, dx, c0.y, dy);
            }
        }
        c0 = c1;
        f0 = f1;
    }
}

/* ---- the rows a row reads ------------------------------------------------ */

/* Rows read so far: lo..hi, any = 0 for none. */
typedef struct span {
    uint32_t lo, hi;
    int any;
} span;

/* A pixel whose sample touches the image (iy in -1..h-1, biased iyb) reads
 * rows max(iy, 0) .. min(iy + 1, h - 1). */
static void span_add(span *sp, uint32_t iyb, uint32_t h)
{
    const uint32_t iy = iyb - BIAS_PX;
    const uint32_t lo = iy == UINT32_MAX ? 0u : iy, hi = iy + 1u < h ? iy + 1u : iy;
    if (!sp->any || lo < sp->lo) {
        sp->lo = lo;
    }
    if (!sp->any || hi > sp->hi) {
        sp->hi = hi;
    }
    sp->any = 1;
}

/* Where a position stands against the image: 0 touching it, else a bit
 * for each side it lies beyond (left, right, above, below). */
static uint32_t side(uint64_t x, uint64_t y, uint32_t w, uint32_t h)
{
    const uint32_t ix = hi32(x), iy = hi32(y);
    return (ix + 1u < BIAS_PX ? 1u : 0u) | (ix >= BIAS_PX + w ? 2u : 0u) |
           (iy + 1u < BIAS_PX ? 4u : 0u) | (iy >= BIAS_PX + h ? 8u : 0u);
}

/* Cell of n pixels from c0 with steps dx, dy: both ends touching, every
 * pixel between does (positions are linear); both beyond one side, none
 * does; else pixel by pixel. */
static void span_cell(span *sp, const col *c0, uint32_t n, uint64_t dx, uint64_t dy, uint32_t w,
                      uint32_t h)
{
    const uint64_t ex = c0->x + dx * (n - 1u), ey = c0->y + dy * (n - 1u);
    const uint32_t a = side(c0->x, c0->y, w, h), e = side(ex, ey, w, h);
    uint64_t x = c0->x, y = c0->y;
    uint32_t s;
    if ((a | e) == 0u) {
        span_add(sp, hi32(c0->y), h);
        span_add(sp, hi32(ey), h);
    } else if ((a & e) == 0u) {
        for (s = 0; s < n; ++s) {
            if (side(x, y, w, h) == 0u) {
                span_add(sp, hi32(y), h);
            }
            x += dx;
            y += dy;
        }
    }
}

void zcal_remap_rows_read(const zcal_umap *m, const zcal_map_node *top, const zcal_map_node *bot,
                          uint32_t t, uint32_t *first, uint32_t *count)
{
    band_w b;
    span sp = {0u, 0u, 0};
    col c0, c1;
    uint32_t i;
    band_weights(m, top, bot, t, &b);
    c0 = column(&b, 0);
    for (i = 0; i < b.ncell; ++i) {
        const uint32_t i1 = i + 1u < b.nx ? i + 1u : i;
        c1 = column(&b, i1);
        if (c0.valid && c1.valid) {
            uint64_t dx, dy;
            cell_steps(&b, i, i1, &dx, &dy);
            span_cell(&sp, &c0, cell_pixels(&b, i), dx, dy, m->src_width, m->src_height);
        }
        c0 = c1;
    }
    *first = sp.any ? sp.lo : 0u;
    *count = sp.any ? sp.hi - sp.lo + 1u : 0u;
}

/* ---- the calls ----------------------------------------------------------- */

/* The rows of band j into the state's nodes, and the span of row y. */
static void load_span(zcal_remap *r)
{
    const zcal_umap *m = r->map;
    zcal_remap_rows_read(m, r->nodes, r->nodes + m->nodes_x, r->y - (r->band << m->step_log2),
                         &r->first, &r->count);
}

zcal_status zcal_remap_init(zcal_remap *r, const zcal_umap *m, zcal_map_node *nodes,
                            size_t nodes_len, uint8_t border)
{
    zcal_remap t;
    if (r == 0 || m == 0 || nodes == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zcal_umap_ok(m)) {
        return ZCAL_ERR_CORRUPT;
    }
    if (nodes_len / 2u < m->nodes_x) {
        return ZCAL_ERR_WORKSPACE_TOO_SMALL;
    }
    if (zcal_umap_row(m, 0, nodes, 0) != ZCAL_OK ||
        zcal_umap_row(m, zcal_umap_band_bottom(m, 0), nodes + m->nodes_x, 0) != ZCAL_OK) {
        return ZCAL_ERR_CORRUPT; /* not reached: m was checked */
    }
    t.map = m;
    t.nodes = nodes;
    t.y = 0;
    t.band = 0;
    t.border = border;
    load_span(&t);
    *r = t;
    return ZCAL_OK;
}

zcal_status zcal_remap_span(const zcal_remap *r, uint32_t *first, uint32_t *count)
{
    if (r == 0 || first == 0 || count == 0) {
        return ZCAL_ERR_NULL;
    }
    if (r->map == 0 || r->y >= r->map->dst_height) {
        return ZCAL_ERR_STATE;
    }
    *first = r->first;
    *count = r->count;
    return ZCAL_OK;
}

/* The state against its map: CORRUPT when they disagree; a whole map check
 * when this row ends a band (the next one is generated after drawing). */
static zcal_status state_ok(const zcal_remap *r)
{
    const zcal_umap *m = r->map;
    if (m == 0 || r->nodes == 0) {
        return ZCAL_ERR_STATE;
    }
    if (!zcal_umap_shape_ok(m)) {
        return ZCAL_ERR_CORRUPT;
    }
    if (r->y >= m->dst_height) {
        return ZCAL_ERR_STATE;
    }
    if (r->band != zcal_umap_band(m, r->y) || r->count > m->src_height ||
        r->first > m->src_height - r->count) {
        return ZCAL_ERR_CORRUPT;
    }
    if (r->y + 1u < m->dst_height && zcal_umap_band(m, r->y + 1u) != r->band &&
        !zcal_umap_ok(m)) {
        return ZCAL_ERR_CORRUPT;
    }
    return ZCAL_OK;
}

/* The caller's table covers the rows the output row reads, all non-NULL. */
static zcal_status table_ok(const zcal_remap *r, const uint8_t *const *rows, uint32_t first,
                            uint32_t count)
{
    uint32_t i;
    if (r->count == 0u) {
        return ZCAL_OK;
    }
    if (rows == 0) {
        return ZCAL_ERR_NULL;
    }
    if (count > r->map->src_height || first > r->map->src_height - count ||
        r->first < first || r->first + r->count > first + count) {
        return ZCAL_ERR_ARG;
    }
    for (i = r->first - first; i < r->first - first + r->count; ++i) {
        if (rows[i] == 0) {
            return ZCAL_ERR_NULL;
        }
    }
    return ZCAL_OK;
}

zcal_status zcal_remap_row(zcal_remap *r, const uint8_t *const *rows, uint32_t first,
                           uint32_t count, uint8_t *out)
{
    const zcal_umap *m;
    table tb;
    zcal_status st;
    uint32_t k;
    if (r == 0 || out == 0) {
        return ZCAL_ERR_NULL;
    }
    st = state_ok(r);
    if (st == ZCAL_OK) {
        st = table_ok(r, rows, first, count);
    }
    if (st != ZCAL_OK) {
        return st;
    }
    m = r->map;
    tb.rows = rows;
    tb.first = first;
    tb.count = r->count == 0u ? 0u : count; /* an unused table is never read */
    tb.w = m->src_width;
    tb.h = m->src_height;
    tb.border = r->border;
    draw_row(r, &tb, out);
    if (++r->y < m->dst_height) {
        const uint32_t j = zcal_umap_band(m, r->y), nx = m->nodes_x;
        if (j != r->band) { /* one band down: the lower row moves up */
            for (k = 0; k < nx; ++k) {
                r->nodes[k] = r->nodes[nx + k];
            }
            st = zcal_umap_row(m, j + 1u, r->nodes + nx, 0);
            ZCAL_ASSERT(st == ZCAL_OK); /* the map was checked (state_ok) */
            r->band = j;
        }
        load_span(r);
    } else {
        r->first = 0;
        r->count = 0;
    }
    return ZCAL_OK;
}
