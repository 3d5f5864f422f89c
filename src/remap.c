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
 * ix (+ bias), low word >> 27 = fx. OpenCV (cvRound) rounds a tie, 32 p an
 * exact half, to even; this rounds it up: the one difference.
 *
 * Ranges (the clamp of umap.c and the limits of zcal_undistort.h). Nodes:
 * |n| <= zcal_map_limit() < 2^(14+F) (2 ZCAL_MAP_MAX_SIZE pixels), so node
 * differences are below 2^(15+F) <= 2^31 (int32). Weights: (S - t) and t
 * times 2^(32-F-k) are at most 2^(32-F) <= 2^27 (int32; F >= 5). Products
 * are below 2^(14+F) 2^(32-F) = 2^46 and their sums below 2^47 (int64). A
 * position is a convex combination of nodes: |p| <= 2^14 pixels, so P lies in
 * [2^14 - 1, 3 2^14 + 1] 2^32, positive and below 2^48, and its high word
 * below 2^16; a step is below 2^(15+F) 2^(32-F-k) = 2^(47-k). The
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

/* The dual halfword multiply-accumulate of the DSP extension (blend_v). */
#if defined(__ARM_FEATURE_SIMD32) && __ARM_FEATURE_SIMD32
#include <arm_acle.h>
#define REMAP_SMLAD 1
#else
#define REMAP_SMLAD 0
#endif

#define FB ZCAL_MAP_FRAC_BITS
#define BIAS_PX 32768u
#define BIAS ((uint64_t)BIAS_PX << 32)
#define HALF ((uint64_t)1 << 26)

/* Helpers the per-cell loops inline (gcc's -Os would otherwise call them);
 * the fast loop is kept whole (gcc would clone it with the mask as an
 * immediate, which costs an instruction per pixel). */
#if defined(__GNUC__) || defined(__clang__)
#define REMAP_INLINE static inline __attribute__((always_inline))
#else
#define REMAP_INLINE static inline
#endif
#if defined(__GNUC__) && !defined(__clang__)
#define REMAP_LOOP static __attribute__((noipa))
#else
#define REMAP_LOOP static ZCAL_NOINLINE
#endif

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

static void band_weights(const zcal_umap *m, const zcal_map_node *top, const zcal_map_node *bot,
                         uint32_t t, band_w *b)
{
    const uint32_t k = m->step_log2, S = (uint32_t)1 << k, c = 32u - (uint32_t)FB - k;
    const uint32_t wt = (S - t) << c, wb = t << c, dt = (S - t) << (c - k), db = t << (c - k);
    b->top = top;
    b->bot = bot;
    b->wt = (int32_t)wt;
    b->wb = (int32_t)wb;
    b->dt = (int32_t)dt;
    b->db = (int32_t)db;
    b->k = k;
    b->nx = m->nodes_x;
    b->ncell = m->nodes_x > 1u ? m->nodes_x - 1u : 1u;
    b->w = m->dst_width;
}

/* The biased position between nodes a (top) and c (bottom) at the row of
 * weights b (high word: integer part + BIAS_PX, plus HALF for the rounding
 * to 1/32). */
REMAP_INLINE uint64_t col_pos(const band_w *b, int32_t a, int32_t c)
{
    const int64_t q = ((int64_t)a * b->wt) + ((int64_t)c * b->wb);
    return BIAS + HALF + (uint64_t)q;
}

REMAP_INLINE uint64_t col_x(const band_w *b, uint32_t i)
{
    return col_pos(b, b->top[i].u, b->bot[i].u);
}

REMAP_INLINE uint64_t col_y(const band_w *b, uint32_t i)
{
    return col_pos(b, b->top[i].v, b->bot[i].v);
}

REMAP_INLINE int col_valid(const band_w *b, uint32_t i)
{
    return b->top[i].u != ZCAL_MAP_INVALID && b->bot[i].u != ZCAL_MAP_INVALID;
}

/* The per-pixel step of a cell from its node differences along the top
 * (da) and the bottom (dc) row; valid nodes: both fit int32. */
REMAP_INLINE uint64_t cell_step(const band_w *b, int32_t da, int32_t dc)
{
    const int64_t q = ((int64_t)da * b->dt) + ((int64_t)dc * b->db);
    return (uint64_t)q;
}

REMAP_INLINE uint64_t step_x(const band_w *b, uint32_t i, uint32_t i1)
{
    return cell_step(b, b->top[i1].u - b->top[i].u, b->bot[i1].u - b->bot[i].u);
}

REMAP_INLINE uint64_t step_y(const band_w *b, uint32_t i, uint32_t i1)
{
    return cell_step(b, b->top[i1].v - b->top[i].v, b->bot[i1].v - b->bot[i].v);
}

/* Pixels of cell i: S, the last one up to the output's edge (S + 1 when the
 * last pixel sits on the last node column). */
REMAP_INLINE uint32_t cell_pixels(const band_w *b, uint32_t i)
{
    return i + 1u == b->ncell ? b->w - (i << b->k) : (uint32_t)1 << b->k;
}

/* The next column: i + 1, or i itself in a map of one column. */
REMAP_INLINE uint32_t next_col(const band_w *b, uint32_t i)
{
    return i + 1u < b->nx ? i + 1u : i;
}

REMAP_INLINE uint32_t hi32(uint64_t a)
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
    uint32_t x_lim;        /* w - 2: the fast loop's last column */
    uint32_t y_starts;     /* count - 1 (0 for none): the table rows it may start on */
} table;

/* The sample at a node column lies in [0, w-2] x [first, first + count - 2]
 * (biased high words hx, hy). */
REMAP_INLINE int inside(const table *tb, uint64_t x, uint64_t y)
{
    return hi32(x) - BIAS_PX <= tb->x_lim && hi32(y) - BIAS_PX - tb->first < tb->y_starts;
}

/* The fast loops hold x and y each in 32 bits, [8 bits column or row |
 * 5 bits fx or fy | 19 bits below], relative to the segment's least column
 * and row: the biased position less that one, shifted right by 8. Exact
 * when the positions' lowest bit, 2^(32-F-2k) of a pixel's 2^32, is at or
 * above bit 8 (F + 2k <= 24: every step at F = 12) and the segment spans
 * fewer than 256 columns and rows (a wrapped step adds modulo 2^32: every
 * sum it reaches lies in range). */
#define SEG_SHIFT 8u

/* A segment for the fast loops. */
typedef struct seg {
    uint32_t ax, dx, ay, dy;    /* x and y in the 32-bit layout above */
    uint32_t mask;              /* 0x00FF00FF: in a register, it pairs with a shift */
    uint32_t col;               /* the segment's least column */
    const uint8_t *r0, *r1;     /* run_row: its row and the next, from col */
    const uint8_t *const *rows; /* run_fast: the table from the segment's first row */
} seg;

/* The vertical blend of a pair tb = top | bot << 16 with the weights
 * w = (32 - fy) | fy << 16, plus 512: top (32 - fy) + bot fy + 512 (all
 * halves below 2^15: the signed halfword products are exact). One dual
 * multiply-accumulate where the core has it (ACLE's __smlad, the DSP
 * extension of the Cortex-M4 and M7); else two halfword products. */
#if REMAP_SMLAD
REMAP_INLINE uint32_t blend_v(uint32_t tb, uint32_t w)
{
    return (uint32_t)__smlad(tb, w, 512);
}
#else
REMAP_INLINE uint32_t blend_v(uint32_t tb, uint32_t w)
{
    const uint32_t tlo = tb & 0xFFFFu, thi = tb >> 16, wlo = w & 0xFFFFu, whi = w >> 16;
    const int32_t sum = ((int32_t)(int16_t)tlo * (int32_t)(int16_t)wlo) + 512 +
                        ((int32_t)(int16_t)thi * (int32_t)(int16_t)whi);
    return (uint32_t)sum;
}
#endif

/* One sample from the pair of rows r0 (iy), r1 (iy + 1) at column ix. The
 * two taps of a row are read as one little-endian pair (a halfword load
 * where the core allows it), the four spread as
 * v = p00 | p01 << 8 | p10 << 16 | p11 << 24, and the rows interpolated
 * side by side in the two halves of one word:
 *     a = p00 | p10 << 16,  b = p01 | p11 << 16,
 *     tb = 32 a + (b - a) fx = top | bot << 16   (top, bot <= 8160),
 * then out = (top (32 - fy) + bot fy + 512) >> 10 (blend_v). Equal to the
 * formula of the header, term by term. mask: 0x00FF00FF. */
REMAP_INLINE uint8_t sample(const uint8_t *r0, const uint8_t *r1, uint32_t ix, uint32_t fx,
                            uint32_t fy, uint32_t mask)
{
    /* The vertical weights (32 - fy) | fy << 16 by fy: one load, and halves
     * the compiler cannot prove small, so that it keeps the halfword
     * multiplies. */
    static const uint32_t fy_weights[32] = {
        0x00000020u, 0x0001001Fu, 0x0002001Eu, 0x0003001Du, 0x0004001Cu, 0x0005001Bu,
        0x0006001Au, 0x00070019u, 0x00080018u, 0x00090017u, 0x000A0016u, 0x000B0015u,
        0x000C0014u, 0x000D0013u, 0x000E0012u, 0x000F0011u, 0x00100010u, 0x0011000Fu,
        0x0012000Eu, 0x0013000Du, 0x0014000Cu, 0x0015000Bu, 0x0016000Au, 0x00170009u,
        0x00180008u, 0x00190007u, 0x001A0006u, 0x001B0005u, 0x001C0004u, 0x001D0003u,
        0x001E0002u, 0x001F0001u};
    const uint8_t *p = r0 + ix, *q = r1 + ix;
    const uint32_t v = ((uint32_t)p[0] | ((uint32_t)p[1] << 8)) |
                       (((uint32_t)q[0] | ((uint32_t)q[1] << 8)) << 16);
    const uint32_t a = v & mask, b = (v >> 8) & mask;
    const uint32_t tb = (a << 5) + ((b - a) * fx);
    return (uint8_t)(blend_v(tb, fy_weights[fy]) >> 10);
}

/* n pixels, every sample inside. */
REMAP_LOOP void run_fast(uint8_t *out, uint32_t n, const seg *sg)
{
    const uint8_t *const end = out + n;
    const uint8_t *const *const rows = sg->rows;
    const uint32_t dx = sg->dx, dy = sg->dy, mask = sg->mask, col = sg->col;
    uint32_t ax = sg->ax, ay = sg->ay;
    uint8_t *o = out;
    do {
        const uint8_t *const *r = rows + (ay >> 24);
        *o = sample(r[0], r[1], col + (ax >> 24), (ax >> 19) & 31u, (ay >> 19) & 31u, mask);
        ax += dx;
        ay += dy;
        ++o;
    } while (o != end);
}

/* n pixels, every sample inside and on the same source row (the segment's
 * first): the row pointers stay in registers. */
REMAP_LOOP void run_row(uint8_t *out, uint32_t n, const seg *sg)
{
    const uint8_t *const end = out + n;
    const uint8_t *const r0 = sg->r0, *const r1 = sg->r1;
    const uint32_t dx = sg->dx, dy = sg->dy, mask = sg->mask;
    uint32_t ax = sg->ax, ay = sg->ay;
    uint8_t *o = out;
    do {
        *o = sample(r0, r1, ax >> 24, (ax >> 19) & 31u, (ay >> 19) & 31u, mask);
        ax += dx;
        ay += dy;
        ++o;
    } while (o != end);
}

/* A tap: the pixel, or the border value outside the image (x, y modulo
 * 2^32: a negative one is large). Inside, the row is in the table: the
 * table covers the rows the output row reads (zcal_remap_rows_read()). */
static uint32_t tap(const table *tb, uint32_t x, uint32_t y)
{
    return (x < tb->w && y < tb->h) ? tb->rows[y - tb->first][x] : tb->border;
}

/* n pixels, each tap checked. */
static ZCAL_NOINLINE void run_careful(const table *tb, uint8_t *o, uint32_t n, uint64_t x0,
                                      uint64_t dx, uint64_t y0, uint64_t dy)
{
    uint64_t ax = x0, ay = y0;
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

/* The least of two high words, and whether they lie 256 or more apart. */
REMAP_INLINE uint32_t seg_base(uint64_t p0, uint64_t p1, int *far)
{
    const uint32_t h0 = hi32(p0), h1 = hi32(p1);
    *far = (h0 < h1 ? h1 - h0 : h0 - h1) > 255u;
    return h0 < h1 ? h0 : h1;
}

/* A position and a step in the fast loops' 32-bit layout, from base. */
REMAP_INLINE uint32_t seg_pos(uint64_t p, uint32_t base)
{
    return (uint32_t)((p - ((uint64_t)base << 32)) >> SEG_SHIFT);
}

/* The step D (two's complement) from P1 - P0 = D 2^k, a multiple of 2^k:
 * the shift of its magnitude is exact. */
REMAP_INLINE uint64_t step_of(uint64_t diff, uint32_t k)
{
    return (diff >> 63) != 0u ? 0u - ((0u - diff) >> k) : diff >> k;
}

/* Bits sh..sh+31 of diff (0 < sh < 32), by word: a variable 64-bit shift
 * is a library call at -Os. */
REMAP_INLINE uint32_t seg_step(uint64_t diff, uint32_t sh)
{
    return ((uint32_t)diff >> sh) | (hi32(diff) << (32u - sh));
}

/* The cell from (x0, y0) to (x1, y1), n pixels, both columns inside: a
 * fast loop (run_row when both ends lie on one source row, so do the pixels
 * between), unless its columns or rows span 256 or more or the fixed point
 * does not fit its layout (then the careful one). The steps come from the
 * ends: P1 - P0 = D 2^k exactly (the column weights are the step weights
 * times 2^k), so the layout's step, bits 8..39 of D, is bits 8+k..39+k of
 * P1 - P0 (a logical shift: it differs from the arithmetic one only above
 * bit 55-k, never reached for k <= 6). */
static void run_inside(const table *tb, uint8_t *o, uint32_t n, uint64_t x0, uint64_t y0,
                       uint64_t x1, uint64_t y1, uint32_t k)
{
    int far_x, far_y;
    const uint32_t bx = seg_base(x0, x1, &far_x), by = seg_base(y0, y1, &far_y);
    seg sg;
    if (far_x || far_y || (uint32_t)FB + 2u * k > 32u - SEG_SHIFT) {
        run_careful(tb, o, n, x0, step_of(x1 - x0, k), y0, step_of(y1 - y0, k));
        return;
    }
    sg.ax = seg_pos(x0, bx);
    sg.dx = seg_step(x1 - x0, k + SEG_SHIFT);
    sg.ay = seg_pos(y0, by);
    sg.dy = seg_step(y1 - y0, k + SEG_SHIFT);
    sg.mask = 0x00FF00FFu;
    sg.col = bx - BIAS_PX;
    sg.rows = tb->rows + (by - BIAS_PX - tb->first);
    if (hi32(y0) == hi32(y1)) {
        sg.r0 = sg.rows[0] + sg.col;
        sg.r1 = sg.rows[1] + sg.col;
        run_row(o, n, &sg);
    } else {
        run_fast(o, n, &sg);
    }
}

/* ---- the rows a row reads ------------------------------------------------ */

/* A pixel whose sample touches the image (iy in -1..h-1) reads rows
 * max(iy, 0) .. min(iy + 1, h - 1); so a set of them reads from
 * max(min iy, 0) to min(max iy + 1, h - 1), and only the least and the
 * largest biased row hy = iy + BIAS_PX matter. A range: lo | hi << 32
 * (lo > hi: empty). */

REMAP_INLINE uint64_t span_join(uint64_t sp, uint32_t hy)
{
    const uint32_t lo = (uint32_t)sp, hi = hi32(sp);
    return (uint64_t)(hy < lo ? hy : lo) | ((uint64_t)(hy > hi ? hy : hi) << 32);
}

/* The sample at a biased position touches the image: ix in -1..w-1, iy in -1..h-1. */
REMAP_INLINE int touches(uint32_t hx, uint32_t hy, uint32_t w, uint32_t h)
{
    return hx - (BIAS_PX - 1u) <= w && hy - (BIAS_PX - 1u) <= h;
}

/* Where a position stands against the image: 0 touching it, else a bit
 * for each side it lies beyond (left, right, above, below). */
static uint32_t side(uint64_t x, uint64_t y, uint32_t w, uint32_t h)
{
    const uint32_t ix = hi32(x), iy = hi32(y);
    return (ix + 1u < BIAS_PX ? 1u : 0u) | (ix >= BIAS_PX + w ? 2u : 0u) |
           (iy + 1u < BIAS_PX ? 4u : 0u) | (iy >= BIAS_PX + h ? 8u : 0u);
}

/* Cell i of a valid pair of columns joined to sp: only its last pixel
 * (last_only: both ends touch, so does every pixel between), else every
 * touching pixel (ends on different sides); none when both ends lie beyond
 * one side. */
static ZCAL_NOINLINE uint64_t span_cell(uint64_t sp0, const band_w *b, uint32_t i, int last_only,
                                        uint32_t w, uint32_t h)
{
    const uint32_t n = cell_pixels(b, i), i1 = next_col(b, i);
    const uint64_t dx = step_x(b, i, i1), dy = step_y(b, i, i1), last = (uint64_t)n - 1u;
    uint64_t x = col_x(b, i), y = col_y(b, i), sp = sp0;
    if (last_only) {
        sp = span_join(sp, hi32(y + (dy * last)));
    } else if ((side(x, y, w, h) & side(x + (dx * last), y + (dy * last), w, h)) == 0u) {
        uint32_t s;
        for (s = 0; s < n; ++s) {
            if (touches(hi32(x), hi32(y), w, h)) {
                sp = span_join(sp, hi32(y));
            }
            x += dx;
            y += dy;
        }
    } else {
        /* beyond one side at both ends: every pixel is (linear), none reads */
    }
    return sp;
}

/* Each valid cell whose two columns both touch the image adds its first
 * pixel; every pixel between lies between its first and its last (linear,
 * so monotone), and its last pixel's rows lie between those of the first
 * and of the next column, which the next cell adds as its own first pixel
 * when it is valid and touching; else (and for the row's last cell) the
 * last pixel is added itself. Cells partly outside go pixel by pixel.
 * Column flags f: bit 0 valid, bit 1 touching. One accumulator lo, hi for
 * all of it (span_join is a min and a max). The walk keeps the common cell
 * (both columns valid and touching) inline and the rest in span_rare. */
/* The rows of biased rows lo..hi (lo > hi: none): a sample at row iy reads
 * rows max(iy, 0) .. min(iy + 1, h - 1). */
static void span_range(uint32_t lo0, uint32_t hi0, uint32_t h, uint32_t *first, uint32_t *count)
{
    uint32_t lo = lo0, hi = hi0;
    if (lo > hi) {
        *first = 0;
        *count = 0;
        return;
    }
    lo = lo - BIAS_PX == UINT32_MAX ? 0u : lo - BIAS_PX; /* iy -1 reads row 0 */
    hi = hi - BIAS_PX + 1u < h ? hi - BIAS_PX + 1u : h - 1u;
    *first = lo;
    *count = hi - lo + 1u;
}

typedef struct span_walk {
    const band_w *b;
    uint32_t lo, hi;  /* biased rows so far (lo > hi: none) */
    uint32_t hy0, f0; /* column i: biased row, flags */
    uint32_t pending; /* cell i - 1's last pixel not yet covered */
    uint32_t w, h;    /* source image */
} span_walk;

/* Cell i when its columns are not both valid and touching (both: their
 * flags and-ed). When cell i - 1 was (pending), column i is valid and
 * touching, so that cell's last pixel is covered unless cell i is invalid
 * (a valid cell i adds its touching first pixel, pixel by pixel). */
static ZCAL_NOINLINE void span_rare(span_walk *q, uint32_t i, uint32_t both)
{
    uint64_t sp = (uint64_t)q->lo | ((uint64_t)q->hi << 32);
    if (q->pending != 0u && (both & 1u) == 0u) {
        sp = span_cell(sp, q->b, i - 1u, 1, q->w, q->h);
    }
    if ((both & 1u) != 0u) {
        sp = span_cell(sp, q->b, i, 0, q->w, q->h);
    }
    q->pending = 0;
    q->lo = (uint32_t)sp;
    q->hi = hi32(sp);
}

void zcal_remap_rows_read(const zcal_umap *m, const zcal_map_node *top, const zcal_map_node *bot,
                          uint32_t t, uint32_t *first, uint32_t *count)
{
    const uint32_t w = m->src_width, h = m->src_height, nx = m->nodes_x;
    band_w b;
    span_walk q;
    uint32_t i;
    band_weights(m, top, bot, t, &b);
    q.b = &b;
    q.lo = UINT32_MAX;
    q.hi = 0;
    q.w = w;
    q.h = h;
    q.hy0 = hi32(col_y(&b, 0));
    q.f0 = (col_valid(&b, 0) ? 1u : 0u) | (touches(hi32(col_x(&b, 0)), q.hy0, w, h) ? 2u : 0u);
    q.pending = 0;
    if (nx == 1u && q.f0 == 3u) { /* one pixel */
        q.lo = q.hy0;
        q.hi = q.hy0;
    }
    for (i = 0; i + 1u < nx; ++i) {
        const zcal_map_node a = top[i + 1u], d = bot[i + 1u];
        const uint32_t hy1 = hi32(col_pos(&b, a.v, d.v));
        const uint32_t f1 = (a.u != ZCAL_MAP_INVALID && d.u != ZCAL_MAP_INVALID ? 1u : 0u) |
                            (touches(hi32(col_pos(&b, a.u, d.u)), hy1, w, h) ? 2u : 0u);
        if ((q.f0 & f1) == 3u) {
            q.lo = q.hy0 < q.lo ? q.hy0 : q.lo;
            q.hi = q.hy0 > q.hi ? q.hy0 : q.hi;
            q.pending = 1;
        } else {
            span_rare(&q, i, q.f0 & f1);
        }
        q.hy0 = hy1;
        q.f0 = f1;
    }
    if (q.pending != 0u) {
        span_rare(&q, nx - 1u, 0u); /* the last cell's last pixel: as if cell nx - 1 were invalid */
    }
    span_range(q.lo, q.hi, h, first, count);
}

/* One output row, cell by cell: border, the fast loop, or the careful one.
 * The columns slide: column i + 1 of one cell is column i of the next; f
 * holds bit 0 for a valid column, bit 1 for one inside. */
static ZCAL_NOINLINE void draw_row(const zcal_remap *r, const table *tb, uint8_t *out)
{
    const zcal_umap *m = r->map;
    const uint32_t k = m->step_log2, S = (uint32_t)1 << k, nx = m->nodes_x;
    const zcal_map_node *tp = r->nodes, *bp = r->nodes + nx;
    const zcal_map_node *const tlast = tp + (nx - 1u);
    uint8_t *o = out;
    band_w b;
    uint64_t x0, y0;
    uint32_t f0, last_n;
    band_weights(m, tp, bp, r->y - (r->band << k), &b);
    x0 = col_x(&b, 0);
    y0 = col_y(&b, 0);
    f0 = col_valid(&b, 0) ? (inside(tb, x0, y0) ? 3u : 1u) : 0u;
    if (nx == 1u) { /* one column, one pixel */
        if (f0 != 0u) {
            run_careful(tb, o, 1u, x0, 0u, y0, 0u);
        } else {
            *o = (uint8_t)tb->border;
        }
        return;
    }
    last_n = m->dst_width - ((nx - 2u) << k); /* the last cell: up to the edge */
    while (tp != tlast) {
        const uint32_t n = tp + 1 == tlast ? last_n : S;
        const zcal_map_node a = tp[1], d = bp[1];
        const uint64_t x1 = col_pos(&b, a.u, d.u), y1 = col_pos(&b, a.v, d.v);
        uint32_t v1 = 0u;
        uint32_t f1;
        if (a.u != ZCAL_MAP_INVALID && d.u != ZCAL_MAP_INVALID) {
            v1 = 1u;
        }
        f1 = v1 != 0u ? (inside(tb, x1, y1) ? 3u : 1u) : 0u;
        const uint32_t both = f0 & f1;
        if (both == 0u) {
            uint32_t s;
            for (s = 0; s < n; ++s) {
                o[s] = (uint8_t)tb->border;
            }
        } else if (both == 3u) {
            run_inside(tb, o, n, x0, y0, x1, y1, k);
        } else {
            run_careful(tb, o, n, x0, cell_step(&b, a.u - tp->u, d.u - bp->u), y0,
                        cell_step(&b, a.v - tp->v, d.v - bp->v));
        }
        x0 = x1;
        y0 = y1;
        f0 = f1;
        ++tp;
        ++bp;
        o += S;
    }
}

/* ---- the calls ----------------------------------------------------------- */

/* The span of the state's next row, from the band in its nodes. */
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

/* After a row: the next one, one band down when it starts one (the lower
 * node row moves up, the next one is generated below it), and its span. */
static void advance(zcal_remap *r)
{
    const zcal_umap *m = r->map;
    r->y += 1u;
    if (r->y < m->dst_height) {
        const uint32_t j = zcal_umap_band(m, r->y), nx = m->nodes_x;
        if (j != r->band) {
            uint32_t k;
            zcal_status st;
            for (k = 0; k < nx; ++k) {
                r->nodes[k] = r->nodes[nx + k];
            }
            st = zcal_umap_row(m, j + 1u, r->nodes + nx, 0);
            ZCAL_ASSERT(st == ZCAL_OK); /* the map was checked (state_ok) */
            (void)st;
            r->band = j;
        }
        load_span(r);
    } else {
        r->first = 0;
        r->count = 0;
    }
}

zcal_status zcal_remap_row(zcal_remap *r, const uint8_t *const *rows, uint32_t first,
                           uint32_t count, uint8_t *out)
{
    const zcal_umap *m;
    table tb;
    zcal_status st;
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
    tb.x_lim = tb.w - 2u;
    tb.y_starts = tb.count > 0u ? tb.count - 1u : 0u;
    draw_row(r, &tb, out);
    advance(r);
    return ZCAL_OK;
}
