/* umap.c - the undistortion map: for the output pixels of a grid, the source
 * pixel each one reads, in fixed point; and the strip of source rows that the
 * streaming remap (remap.c) needs.
 *
 * Node (i, j) is the output pixel (X, Y) = (i S, j S), S = 2^step_log2. Its
 * ray through the output pinhole camera (fx', fy', cx', cy', skew s'),
 *     y = (Y - cy') / fy',   x = (X - cx' - s' y) / fx',
 * goes through the source camera's lens and matrix,
 *     (xd, yd) = distort(x, y),   u = fx xd + s yd + cx,   v = fy yd + cy,
 * the forward model cv::initUndistortRectifyMap evaluates at every pixel
 * (with R = identity); no undistortion, so no iteration. A ray beyond the
 * source camera's valid radius (|(x, y)| > valid_radius > 0), or one whose
 * pixel overflows, gives u = ZCAL_MAP_INVALID.
 *
 * Curvature correction. The remap interpolates the nodes bilinearly. For a
 * smooth map f the bilinear interpolant of samples at the nodes errs, in a
 * cell with offsets (s, t) from its top-left node, by
 *     interp - f ~ (f_XX / 2) s (S - s) + (f_YY / 2) t (S - t)
 * (the mixed term vanishes: bilinear interpolation reproduces XY), from 0 at
 * the nodes to (S^2 / 8) (f_XX + f_YY) at the cell centre. A node lowered by
 * half of that, delta = (S^2 / 16) (f_XX + f_YY), centres the error on zero
 * and halves its largest value (for a radial lens f_XX and f_YY share their
 * sign). delta is taken from the second differences over the neighbouring
 * nodes, S^2 (f_XX + f_YY) ~ f(X+S,Y) + f(X-S,Y) + f(X,Y+S) + f(X,Y-S) - 4 f,
 * evaluated by the lens polynomial whatever the valid radius (it is smooth
 * there; only the node itself must lie inside); a neighbour that overflows
 * leaves the node uncorrected. Measured at step 16 on 640 x 480 frames
 * (tests/test_remap.c, output camera = source K): largest error 0.086 px
 * plain, 0.043 px corrected (k1 -0.27, k2 0.02); 0.111 and 0.057 px (k1 -0.4).
 *
 * Fixed point: (u, v) 2^ZCAL_MAP_FRAC_BITS, rounded to nearest (ties away
 * from zero), clamped to +-zcal_map_limit() (2 ZCAL_MAP_MAX_SIZE pixels). Only
 * a node at least ZCAL_MAP_MAX_SIZE pixels beyond any source image is moved,
 * which no usable map has (its cells read the border nearly everywhere), and
 * the bound keeps the remap's arithmetic in range (remap.c).
 */
#include "umap.h"

#include "camera.h"
#include "remap.h"


int zcal_umap_shape_ok(const zcal_umap *m)
{
    return m->src_width >= 2u && m->src_width <= ZCAL_MAP_MAX_SIZE && m->src_height >= 2u &&
           m->src_height <= ZCAL_MAP_MAX_SIZE && m->dst_width >= 1u &&
           m->dst_width <= ZCAL_MAP_MAX_SIZE && m->dst_height >= 1u &&
           m->dst_height <= ZCAL_MAP_MAX_SIZE && m->step_log2 >= ZCAL_MAP_STEP_LOG2_MIN &&
           m->step_log2 <= ZCAL_MAP_STEP_LOG2_MAX &&
           m->nodes_x == ZCAL_MAP_NODES(m->dst_width, m->step_log2) &&
           m->nodes_y == ZCAL_MAP_NODES(m->dst_height, m->step_log2);
}

/* The camera rules of zcal_umap_init(), the finite values aside. */
static int cameras_ok(const zcal_camera *cam, const zcal_camera *nc)
{
    unsigned i;
    for (i = 0; i < 5u; ++i) {
        if (nc->dist[i] != ZR(0)) {
            return 0;
        }
    }
    return cam->fx != ZR(0) && cam->fy != ZR(0) && !(cam->valid_radius < ZR(0)) &&
           nc->fx != ZR(0) && nc->fy != ZR(0) && !(nc->valid_radius < ZR(0));
}

int zcal_umap_ok(const zcal_umap *m)
{
    return zcal_umap_shape_ok(m) && zcal_camera_finite(&m->cam) &&
           zcal_camera_finite(&m->new_cam) && cameras_ok(&m->cam, &m->new_cam);
}

zcal_status zcal_umap_init(zcal_umap *m, const zcal_camera *cam, const zcal_camera *new_cam,
                           uint32_t src_width, uint32_t src_height, uint32_t dst_width,
                           uint32_t dst_height, uint32_t step_log2)
{
    zcal_umap t;
    if (m == 0 || cam == 0 || new_cam == 0) {
        return ZCAL_ERR_NULL;
    }
    if (step_log2 < ZCAL_MAP_STEP_LOG2_MIN || step_log2 > ZCAL_MAP_STEP_LOG2_MAX) {
        return ZCAL_ERR_ARG;
    }
    t.cam = *cam;
    t.new_cam = *new_cam;
    t.src_width = src_width;
    t.src_height = src_height;
    t.dst_width = dst_width;
    t.dst_height = dst_height;
    t.step_log2 = step_log2;
    t.nodes_x = ZCAL_MAP_NODES(dst_width, step_log2);
    t.nodes_y = ZCAL_MAP_NODES(dst_height, step_log2);
    if (!zcal_umap_shape_ok(&t)) {
        return ZCAL_ERR_ARG;
    }
    if (!zcal_camera_finite(cam) || !zcal_camera_finite(new_cam)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (!cameras_ok(cam, new_cam)) {
        return ZCAL_ERR_ARG;
    }
    *m = t;
    return ZCAL_OK;
}

/* The source pixel uv of the output pixel (X, Y) by the lens polynomial;
 * *inside: the ray lies within the valid radius. Returns 0 on overflow. */
static int source_pixel(const zcal_umap *m, zcal_real X, zcal_real Y, zcal_real uv[2],
                        int *inside)
{
    const zcal_camera *c = &m->cam, *n = &m->new_cam;
    const zcal_real y = (Y - n->cy) / n->fy;
    const zcal_real x = (X - n->cx - n->skew * y) / n->fx;
    const zcal_real vr = c->valid_radius;
    zcal_real d[2];
    *inside = !(vr > ZR(0) && x * x + y * y > vr * vr);
    zcal_distort_normalized(c->dist, x, y, d, 0);
    uv[0] = c->fx * d[0] + c->skew * d[1] + c->cx;
    uv[1] = c->fy * d[1] + c->cy;
    return zfinite(uv[0]) && zfinite(uv[1]);
}

/* Pixels to fixed point: nearest (ties away from zero), clamped. The real
 * is split into its integer part and an exact remainder, so a float whose
 * unit in the last place is 1/2 or more still rounds right. */
static int32_t to_fixed(zcal_real p)
{
    const uint32_t one = (uint32_t)1 << ZCAL_MAP_FRAC_BITS;
    const zcal_real v = p * (zcal_real)one;
    const uint32_t reach = 2u * ZCAL_MAP_MAX_SIZE;
    const zcal_real bound = (zcal_real)reach * (zcal_real)one; /* a power of two: exact */
    const int32_t lim = zcal_map_limit();
    int32_t r;
    zcal_real f;
    if (!(v < bound)) {
        return lim;
    }
    if (!(v > -bound)) {
        return -lim;
    }
    r = (int32_t)v; /* |v| < 2^30: in range */
    f = v - (zcal_real)r;
    if (f >= ZR(0.5)) {
        ++r;
    } else if (f <= ZR(-0.5)) {
        --r;
    } else {
        /* nearest already */
    }
    return r > lim ? lim : (r < -lim ? -lim : r);
}

/* The pixels of a node's row neighbours, left and right, and whether both exist. */
typedef struct row_nbrs {
    zcal_real left[2];
    zcal_real right[2];
    int ok;
} row_nbrs;

/* Node at (X, Y) from its own pixel f (finite, inside) and its neighbours. */
static zcal_map_node make_node(const zcal_umap *m, zcal_real X, zcal_real Y, zcal_real S,
                               const zcal_real f[2], const row_nbrs *h)
{
    zcal_real up[2], down[2], corr[2] = {ZR(0), ZR(0)};
    zcal_map_node node;
    int in_up, in_down;
    if (h->ok && source_pixel(m, X, Y - S, up, &in_up) && source_pixel(m, X, Y + S, down, &in_down)) {
        unsigned c;
        for (c = 0; c < 2u; ++c) {
            const zcal_real lap = h->left[c] + h->right[c] + up[c] + down[c] - ZR(4) * f[c];
            corr[c] = lap * ZR(0.0625); /* delta = lap / 16 (header) */
        }
        if (!zfinite(corr[0]) || !zfinite(corr[1])) {
            corr[0] = ZR(0);
            corr[1] = ZR(0);
        }
    }
    node.u = to_fixed(f[0] - corr[0]);
    node.v = to_fixed(f[1] - corr[1]);
    return node;
}

zcal_status zcal_umap_row(const zcal_umap *m, uint32_t j, zcal_map_node *row, uint32_t *invalid)
{
    zcal_real S, Y, cur[2];
    row_nbrs h;
    uint32_t i, step, bad = 0;
    int cur_ok, cur_in, left_ok;
    if (m == 0 || row == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zcal_umap_ok(m)) {
        return ZCAL_ERR_CORRUPT;
    }
    if (j >= m->nodes_y) {
        return ZCAL_ERR_ARG;
    }
    step = (uint32_t)1 << m->step_log2;
    S = (zcal_real)step;
    Y = (zcal_real)j * S;
    left_ok = source_pixel(m, -S, Y, h.left, &cur_in);
    cur_ok = source_pixel(m, ZR(0), Y, cur, &cur_in);
    for (i = 0; i < m->nodes_x; ++i) { /* a window of three along the row */
        const zcal_real X = (zcal_real)i * S;
        int right_in;
        const int right_ok = source_pixel(m, X + S, Y, h.right, &right_in);
        h.ok = left_ok && right_ok;
        if (cur_ok && cur_in) {
            row[i] = make_node(m, X, Y, S, cur, &h);
        } else {
            row[i].u = ZCAL_MAP_INVALID;
            row[i].v = 0;
            ++bad;
        }
        h.left[0] = cur[0];
        h.left[1] = cur[1];
        left_ok = cur_ok;
        cur[0] = h.right[0];
        cur[1] = h.right[1];
        cur_ok = right_ok;
        cur_in = right_in;
    }
    if (invalid != 0) {
        *invalid = bad;
    }
    return ZCAL_OK;
}

/* Walks the rows as the remap does (remap.c: band change, then the rows an
 * output row reads). With rows arriving in order, when output row y runs
 * every row up to the highest any row y' <= y has read has arrived, and row
 * y still needs its lowest: the ring holds the newest `rows` rows, so
 * rows = max over y of (highest read so far - lowest read by y + 1). */
zcal_status zcal_umap_strip_rows(const zcal_umap *m, zcal_map_node *scratch, uint32_t *rows)
{
    uint32_t y, band = 0, ring = 0, high = 0, nx, k;
    int any = 0;
    if (m == 0 || scratch == 0 || rows == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zcal_umap_ok(m)) {
        return ZCAL_ERR_CORRUPT;
    }
    nx = m->nodes_x;
    if (zcal_umap_row(m, 0, scratch, 0) != ZCAL_OK ||
        zcal_umap_row(m, zcal_umap_band_bottom(m, 0), scratch + nx, 0) != ZCAL_OK) {
        return ZCAL_ERR_CORRUPT; /* not reached: m was checked */
    }
    for (y = 0; y < m->dst_height; ++y) {
        const uint32_t j = zcal_umap_band(m, y);
        uint32_t first, count;
        if (j != band) { /* one band down: the lower row moves up */
            for (k = 0; k < nx; ++k) {
                scratch[k] = scratch[nx + k];
            }
            if (zcal_umap_row(m, j + 1u, scratch + nx, 0) != ZCAL_OK) {
                return ZCAL_ERR_CORRUPT;
            }
            band = j;
        }
        zcal_remap_rows_read(m, scratch, scratch + nx, y - (j << m->step_log2), &first, &count);
        if (count > 0u) {
            const uint32_t last = first + count - 1u;
            high = (!any || last > high) ? last : high;
            any = 1;
            ring = (high - first + 1u > ring) ? high - first + 1u : ring;
        }
    }
    *rows = ring;
    return ZCAL_OK;
}
