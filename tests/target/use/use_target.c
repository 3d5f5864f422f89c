/*
 * Using a calibration on the target: pose, point undistortion, the new
 * camera matrix, the undistortion map and the streaming remap of a whole
 * frame, on the sample camera (the host double calibration of OpenCV's
 * left*.jpg corners) and those corners, checked against the host double
 * results (use_ref.h), with the figures only a run can give:
 *
 *  - instructions of each call, between zt_mark() calls (the QEMU plugin
 *    counts them): the planar pose of each 54-point view (both solutions
 *    refined), undistortion of 54 points, the new camera, the map set-up and
 *    ring size, the generation of every grid row, and the remap of a
 *    USE_WIDTH x USE_HEIGHT frame (map rows generated on the way included);
 *  - the stack of each call (painted before, scanned after);
 *  - the RAM the streaming remap needs: the ring of source rows, two grid
 *    rows and the state; a second pass streams the frame through that ring,
 *    rows arriving in order as from a sensor, and must give the same frame.
 *
 * Lines "zt-fig KEY VALUE" carry the figures to tests/target/tools/report.sh.
 * Exit status 0 when every check holds.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "e2e_data.h"
#include "rt.h"
#include "use_frame.h"
#include "use_ref.h"

#ifndef ZT_BOARD
#define ZT_BOARD "?"
#endif

#ifdef ZCAL_REAL_FLOAT
#define USE_TOL_ROT 1e-4  /* rad, float pose vs the host double pose */
#define USE_TOL_T 1e-4    /* relative */
#else
#define USE_TOL_ROT 1e-9
#define USE_TOL_T 1e-9
#endif

static int failures;
static uint32_t marks;

static void mark(void) { zt_mark(marks++); }

static void stack_fig(const char *name, uintptr_t sp)
{
    printf("zt-fig stack %s %lu\n", name, (unsigned long)(sp - zt_stack_low()));
}

static void check(const char *what, zcal_status st)
{
    if (st != ZCAL_OK) {
        printf("use: %s: %s: FAIL\n", what, zcal_status_str(st));
        ++failures;
    }
}

/* Micro-units, printed as integers (nano's printf has no float here). */
static long micro(double v) { return (long)(v * 1e6 + (v < 0 ? -0.5 : 0.5)); }

/* ---- pose of every view ----------------------------------------------------- */
static void pose_views(const zcal_camera *cam)
{
    static const double ref[E2E_VIEWS][8] = USE_REF_POSES;
    double worst_r = 0, worst_t = 0;
    uint32_t v;
    for (v = 0; v < E2E_VIEWS; ++v) {
        const uint32_t a = e2e_view_start[v], n = e2e_view_start[v + 1] - a;
        zcal_pose_result res;
        const uintptr_t sp = zt_stack_sp();
        zcal_status st;
        double dr = 0, dt = 0, tn = 0;
        unsigned k;
        zt_stack_paint();
        mark();
        st = zcal_pose_planar(cam, &e2e_board[a], &e2e_image[a], n, NULL, &res);
        mark();
        if (v == 0) {
            stack_fig("zcal_pose_planar", sp);
            printf("zt-fig pose_points %u\nzt-fig pose_solutions %u\n", (unsigned)n,
                   (unsigned)res.count);
        }
        check("zcal_pose_planar", st);
        if (st != ZCAL_OK) {
            continue;
        }
        for (k = 0; k < 3; ++k) {
            dr += ((double)res.sol[0].pose.rvec[k] - ref[v][k]) * ((double)res.sol[0].pose.rvec[k] - ref[v][k]);
            dt += ((double)res.sol[0].pose.tvec[k] - ref[v][3 + k]) * ((double)res.sol[0].pose.tvec[k] - ref[v][3 + k]);
            tn += ref[v][3 + k] * ref[v][3 + k];
        }
        dr = sqrt(dr);
        dt = sqrt(dt / tn);
        worst_r = dr > worst_r ? dr : worst_r;
        worst_t = dt > worst_t ? dt : worst_t;
        if (!(dr <= USE_TOL_ROT) || !(dt <= USE_TOL_T) || res.count != (uint32_t)ref[v][7]) {
            printf("use: pose of %s: rvec off by %ld e-6 rad, tvec by %ld e-6 relative, %u solutions "
                   "(host %u): FAIL\n", e2e_view_name[v], micro(dr), micro(dt), (unsigned)res.count,
                   (unsigned)ref[v][7]);
            ++failures;
        }
    }
    printf("zt-fig pose_views %u\n", (unsigned)E2E_VIEWS);
    printf("use: pose of %u views vs host double: rotation within %ld e-9 rad, translation within "
           "%ld e-9 relative\n", (unsigned)E2E_VIEWS, (long)(worst_r * 1e9 + 0.5), (long)(worst_t * 1e9 + 0.5));
}

/* ---- points and the new camera ---------------------------------------------- */
static zcal_point2 und[E2E_MAX_POINTS];

static void points_and_camera(const zcal_camera *cam, zcal_camera *ncam)
{
    static const double nref[4] = USE_REF_NEWCAM;
    const uint32_t n = e2e_view_start[1];
    uint32_t refused = 99;
    uintptr_t sp = zt_stack_sp();
    zcal_status st;
    zcal_rect roi;
    zt_stack_paint();
    mark();
    st = zcal_undistort_points(cam, e2e_image, n, NULL, und, &refused, NULL);
    mark();
    stack_fig("zcal_undistort_points", sp);
    check("zcal_undistort_points", st);
    if (refused != 0) {
        printf("use: %u of the first view's points refused: FAIL\n", (unsigned)refused);
        ++failures;
    }
    zt_stack_paint();
    mark();
    st = zcal_undistort_new_camera(cam, USE_WIDTH, USE_HEIGHT, 0, 0, 0, ncam, &roi);
    mark();
    stack_fig("zcal_undistort_new_camera", sp);
    check("zcal_undistort_new_camera", st);
    if (!(fabs((double)ncam->fx - nref[0]) <= 1e-3 * nref[0]) ||
        !(fabs((double)ncam->cx - nref[2]) <= 1e-3 * nref[0])) {
        printf("use: new camera fx %ld e-6, host %ld e-6: FAIL\n", micro((double)ncam->fx), micro(nref[0]));
        ++failures;
    }
}

/* ---- the map and the remap ---------------------------------------------------- */
static uint8_t frame[USE_HEIGHT][USE_WIDTH];
static uint8_t out_a[USE_HEIGHT][USE_WIDTH];
static uint8_t out_b[USE_HEIGHT][USE_WIDTH];
static const uint8_t *table[USE_HEIGHT];
static zcal_map_node nodes[2 * USE_NODES_X];
static zcal_umap map;
static zcal_remap rm;

static void map_setup(const zcal_camera *cam, const zcal_camera *ncam, uint32_t *strip)
{
    uintptr_t sp = zt_stack_sp();
    zcal_status st;
    uint32_t j, bad = 0, inv;
    zt_stack_paint();
    mark();
    st = zcal_umap_init(&map, cam, ncam, USE_WIDTH, USE_HEIGHT, USE_WIDTH, USE_HEIGHT, USE_STEP_LOG2);
    mark();
    stack_fig("zcal_umap_init", sp);
    check("zcal_umap_init", st);
    zt_stack_paint();
    mark();
    st = zcal_umap_strip_rows(&map, nodes, strip);
    mark();
    stack_fig("zcal_umap_strip_rows", sp);
    check("zcal_umap_strip_rows", st);
    zt_stack_paint();
    mark();
    for (j = 0; j < map.nodes_y && st == ZCAL_OK; ++j) {
        st = zcal_umap_row(&map, j, nodes, &inv);
        bad += inv;
    }
    mark();
    stack_fig("zcal_umap_row", sp);
    check("zcal_umap_row", st);
    printf("zt-fig map_nodes %u\nzt-fig map_invalid %u\n", (unsigned)(map.nodes_x * map.nodes_y), (unsigned)bad);
}

/* Pass A: the whole frame in memory, one table of every row. */
static void remap_frame(void)
{
    uintptr_t sp = zt_stack_sp();
    zcal_status st;
    uint32_t y;
    for (y = 0; y < USE_HEIGHT; ++y) {
        use_source_row(y, frame[y]);
        table[y] = frame[y];
    }
    zt_stack_paint();
    mark();
    st = zcal_remap_init(&rm, &map, nodes, 2 * USE_NODES_X, 0);
    for (y = 0; y < USE_HEIGHT && st == ZCAL_OK; ++y) {
        st = zcal_remap_row(&rm, table, 0, USE_HEIGHT, out_a[y]);
    }
    mark();
    stack_fig("zcal_remap_row", sp);
    check("zcal_remap (whole frame)", st);
}

/* Pass B: rows arrive in order into a ring of `strip` rows (the frame is the
   sensor); before each output row, the rows it reads are pushed. */
#define USE_RING_MAX 160u
static uint8_t ring[USE_RING_MAX][USE_WIDTH];

static uint32_t span_max; /* most source rows one output row reads */

static void remap_stream(uint32_t strip)
{
    uint32_t y, next = 0, first, count, i;
    zcal_status st;
    if (strip > USE_RING_MAX) {
        printf("use: ring of %u rows exceeds the program's %u: FAIL\n", (unsigned)strip, (unsigned)USE_RING_MAX);
        ++failures;
        return;
    }
    st = zcal_remap_init(&rm, &map, nodes, 2 * USE_NODES_X, 0);
    for (y = 0; y < USE_HEIGHT && st == ZCAL_OK; ++y) {
        st = zcal_remap_span(&rm, &first, &count);
        if (st != ZCAL_OK) {
            break;
        }
        span_max = count > span_max ? count : span_max;
        while (count > 0 && next < first + count && next < USE_HEIGHT) {
            memcpy(ring[next % strip], frame[next], USE_WIDTH); /* the sensor's next row */
            ++next;
        }
        if (count > 0 && (first + strip < next)) {
            printf("use: output row %u reads source row %u, already out of the ring: FAIL\n",
                   (unsigned)y, (unsigned)first);
            ++failures;
            return;
        }
        for (i = 0; i < count; ++i) {
            table[i] = ring[(first + i) % strip];
        }
        st = zcal_remap_row(&rm, table, first, count, out_b[y]);
    }
    check("zcal_remap (streamed through the ring)", st);
    if (memcmp(out_a, out_b, sizeof out_a) != 0) {
        printf("use: the streamed frame differs from the whole-frame remap: FAIL\n");
        ++failures;
    }
}

static void check_frame(void)
{
    unsigned long long sum = 0, ref = USE_REF_SUM;
    uint32_t x, y;
    for (y = 0; y < USE_HEIGHT; ++y) {
        for (x = 0; x < USE_WIDTH; ++x) {
            sum += out_a[y][x];
        }
    }
    printf("use: remapped frame: sum %lu, host double %lu\n", (unsigned long)sum, (unsigned long)ref);
#ifdef ZCAL_REAL_FLOAT
    /* float map nodes may differ from double ones in their last fixed-point
       bit, which moves a rare sample across a 1/32-pixel rounding step */
    if (!((double)(sum > ref ? sum - ref : ref - sum) <= 1e-4 * (double)ref)) {
#else
    if (sum != ref) {
#endif
        printf("use: remapped frame differs from the host double one: FAIL\n");
        ++failures;
    }
}

int main(void)
{
    zcal_camera cam, ncam;
    uint32_t strip = 0;
    printf("use: %s, zcal_real = %s, frame %ux%u, map step %u\n", ZT_BOARD,
           sizeof(zcal_real) == 4 ? "float" : "double", (unsigned)USE_WIDTH, (unsigned)USE_HEIGHT,
           1u << USE_STEP_LOG2);
    check("use_camera", use_camera(&cam));
    pose_views(&cam);
    points_and_camera(&cam, &ncam);
    map_setup(&cam, &ncam, &strip);
    remap_frame();
    remap_stream(strip);
    check_frame();
    if (strip != USE_REF_STRIP) {
        printf("use: ring of %u rows, host %u\n", (unsigned)strip, (unsigned)USE_REF_STRIP);
    }
    printf("zt-fig remap_width %u\nzt-fig remap_height %u\nzt-fig strip_rows %u\nzt-fig span_max %u\n",
           (unsigned)USE_WIDTH, (unsigned)USE_HEIGHT, (unsigned)strip, (unsigned)span_max);
    printf("zt-fig remap_state_bytes %lu\nzt-fig map_state_bytes %lu\nzt-fig node_rows_bytes %lu\n",
           (unsigned long)sizeof(zcal_remap), (unsigned long)sizeof(zcal_umap),
           (unsigned long)sizeof nodes);
    printf("zt-fig ring_bytes %lu\nzt-fig table_bytes %lu\n", (unsigned long)strip * USE_WIDTH,
           (unsigned long)(strip * sizeof(const uint8_t *)));
    /* Order of the marks: 2 per view, then the rest in pairs. */
    printf("zt-marks pose*%u undistort_points new_camera umap_init strip_rows map_rows remap_frame\n",
           (unsigned)E2E_VIEWS);
    printf("use: %s\n", failures == 0 ? "PASS" : "FAIL");
    return failures == 0 ? 0 : 1;
}
