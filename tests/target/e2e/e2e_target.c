/*
 * End-to-end calibration on the target, on real corner data, checked
 * against the host double result (e2e_ref.h), plus the figures that only a
 * run can give:
 *
 *  - pass A, the calibration as firmware runs it (zcal_calib_init, every
 *    zcal_calib_add_view, zcal_calib_solve) between zt_mark() calls, so the
 *    QEMU plugin counts its instructions; its result is what is checked;
 *  - every other public entry point called on the same data, its stack
 *    measured (painted before the call, scanned after);
 *  - the result saved through the power-safe store onto a NOR flash
 *    simulated in RAM, and loaded back bit for bit;
 *  - pass B, the session again with zcal_calib_initialize and
 *    zcal_calib_refine apart (instructions of the LM alone), each call's
 *    stack measured; its result must equal pass A's bit for bit.
 *
 * Lines "zt-fig KEY VALUE" carry the figures to tests/target/tools/report.sh.
 * Exit status: 0 when the result is within the tolerances, 1 otherwise
 * (or any failed call).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "e2e_calib.h"
#include "e2e_ref.h"
#include "ramflash.h"
#include "rt.h"
#include "zcal.h"
#include "zcal_blob.h"
#include "zcal_store.h"

#ifndef ZT_BOARD
#define ZT_BOARD "?"
#endif

/* ---- printing reals without printf's %g ----------------------------------
   newlib-nano's float printf allocates (its dtoa uses malloc) and is
   large; the 16 KiB board has room for neither. Ten significant digits,
   for the log only: every comparison is made on the values themselves. */
typedef struct {
    char s[24];
} real_str;

static real_str fmt(double v)
{
    real_str r;
    char *p = r.s;
    double a = fabs(v), m;
    int e = 0;
    unsigned long hi, lo;
    if (v != v) {
        strcpy(r.s, "nan");
        return r;
    }
    if (v < 0) {
        *p++ = '-';
    }
    if (a > 1e300) {
        strcpy(p, "inf");
        return r;
    }
    if (a == 0.0) {
        strcpy(p, "0");
        return r;
    }
    e = (int)floor(log10(a));
    m = a / pow(10.0, (double)e);
    if (m >= 10.0) {
        m /= 10.0;
        ++e;
    } else if (m < 1.0) {
        m *= 10.0;
        --e;
    }
    /* 1 + 9 digits, rounded; carry into the exponent when it rounds to 10 */
    m = floor(m * 1e9 + 0.5);
    if (m >= 1e10) {
        m /= 10.0;
        ++e;
    }
    hi = (unsigned long)(m / 1e9);
    lo = (unsigned long)(m - (double)hi * 1e9);
    sprintf(p, "%lu.%09lue%+d", hi, lo, e);
    return r;
}

/* ---- stack of one call ---------------------------------------------------- */
enum { MAX_ENTRIES = 36 };
static const char *stack_name[MAX_ENTRIES];
static unsigned long stack_max[MAX_ENTRIES];
static int n_entries;

static void stack_record(const char *name, uintptr_t sp, uintptr_t low)
{
    unsigned long used = (unsigned long)(sp - low);
    int i;
    for (i = 0; i < n_entries; ++i) {
        if (strcmp(stack_name[i], name) == 0) {
            break;
        }
    }
    if (i == n_entries) {
        if (n_entries == MAX_ENTRIES) {
            return;
        }
        stack_name[n_entries++] = name;
        stack_max[i] = 0;
    }
    if (used > stack_max[i]) {
        stack_max[i] = used;
    }
}

/* Paint below the current SP, run the call, record how deep it went. The
   frame of this function is fixed in its prologue, so SP is the same at
   zt_stack_paint() and at the call. */
#define STACK_OF(name, call)                                                                  \
    do {                                                                                      \
        uintptr_t sp_ = zt_stack_sp();                                                        \
        zt_stack_paint();                                                                     \
        call;                                                                                 \
        stack_record(name, sp_, zt_stack_low());                                              \
    } while (0)

static int failures;

static void check_status(const char *what, zcal_status st)
{
    if (st != ZCAL_OK) {
        printf("e2e: %s: %s\n", what, zcal_status_str(st));
        ++failures;
    }
}

/* ---- comparison with the host double result ---------------------------- */
static double rel(double a, double ref)
{
    return fabs(a - ref) / fabs(ref);
}

static void compare(const char *what, double got, double ref, double diff, double tol,
                    const char *unit)
{
    int ok = diff <= tol;
    printf("e2e: %-5s target %s  host %s  diff %s %s (tolerance %s) %s\n", what, fmt(got).s,
           fmt(ref).s, fmt(diff).s, unit, fmt(tol).s, ok ? "ok" : "FAIL");
    if (!ok) {
        ++failures;
    }
}

static void check_result(const zcal_result *res)
{
    static const double ref_dist[5] = E2E_REF_DIST;
    const char *dist_name[5] = {"k1", "k2", "p1", "p2", "k3"};
    int i;
#ifdef ZCAL_REAL_FLOAT
    /* Float on the target against double on the host. */
    const double tol_focal = 1e-4; /* relative */
    const double tol_pp = 0.05;    /* pixels */
    const double tol_rms = 1e-4;   /* pixels */
#else
    /* Double against double: relative, for every figure. */
    const double tol_focal = 1e-9, tol_pp = 1e-9, tol_rms = 1e-9;
#endif
    compare("fx", (double)res->camera.fx, E2E_REF_FX, rel((double)res->camera.fx, E2E_REF_FX),
            tol_focal, "rel");
    compare("fy", (double)res->camera.fy, E2E_REF_FY, rel((double)res->camera.fy, E2E_REF_FY),
            tol_focal, "rel");
#ifdef ZCAL_REAL_FLOAT
    compare("cx", (double)res->camera.cx, E2E_REF_CX, fabs((double)res->camera.cx - E2E_REF_CX),
            tol_pp, "px");
    compare("cy", (double)res->camera.cy, E2E_REF_CY, fabs((double)res->camera.cy - E2E_REF_CY),
            tol_pp, "px");
    compare("rms", (double)res->rms, E2E_REF_RMS, fabs((double)res->rms - E2E_REF_RMS), tol_rms,
            "px");
    for (i = 0; i < 5; ++i) {
        /* Reported, not judged: the distortion terms are not in the
           acceptance tolerances of a float build. */
        printf("e2e: %-5s target %s  host %s  diff %s (not judged)\n", dist_name[i],
               fmt((double)res->camera.dist[i]).s, fmt(ref_dist[i]).s,
               fmt(fabs((double)res->camera.dist[i] - ref_dist[i])).s);
    }
#else
    compare("cx", res->camera.cx, E2E_REF_CX, rel(res->camera.cx, E2E_REF_CX), tol_pp, "rel");
    compare("cy", res->camera.cy, E2E_REF_CY, rel(res->camera.cy, E2E_REF_CY), tol_pp, "rel");
    compare("rms", res->rms, E2E_REF_RMS, rel(res->rms, E2E_REF_RMS), tol_rms, "rel");
    for (i = 0; i < 5; ++i) {
        /* Relative to the coefficient, or to 1 for coefficients below 1 in
           size (a near-zero p1 has no meaningful relative error). */
        double d = fabs(res->camera.dist[i] - ref_dist[i]);
        double scale = fabs(ref_dist[i]) > 1.0 ? fabs(ref_dist[i]) : 1.0;
        compare(dist_name[i], res->camera.dist[i], ref_dist[i], d / scale, 1e-9, "rel/max(|k|,1)");
    }
#endif
    if (res->points_used != E2E_REF_POINTS) {
        printf("e2e: points used %u, host %u: FAIL\n", (unsigned)res->points_used,
               (unsigned)E2E_REF_POINTS);
        ++failures;
    }
    printf("e2e: iterations %u (host %u), stop %s\n", (unsigned)res->iterations,
           (unsigned)E2E_REF_ITERATIONS, zcal_stop_str(res->stop));
}

/* ---- pass A: the calibration as firmware runs it ------------------------- */
static zcal_calib ses; /* pass A's session, then pass B's (same workspace) */
static zcal_result res_a;

static void pass_a(void)
{
    static const int ref_view_status[E2E_VIEWS] = E2E_REF_VIEW_STATUS;
    zcal_status st_init, st_solve, st_view[E2E_VIEWS];
    zcal_calib_config cfg;
    zcal_options opt;
    uint32_t v;
    uintptr_t sp = zt_stack_sp();

    zcal_options_default(&opt);
    e2e_config(&cfg);
    zt_stack_paint();
    zt_mark(0);
    st_init = E2E_INIT(&ses, &cfg);
    for (v = 0; v < E2E_VIEWS; ++v) {
        st_view[v] = E2E_ADD(&ses, v);
    }
    zt_mark(1);
    st_solve = zcal_calib_solve(&ses, &opt, &res_a);
    zt_mark(2);
    stack_record("calibration_total", sp, zt_stack_low());

    check_status("zcal_calib_init", st_init);
    for (v = 0; v < E2E_VIEWS; ++v) {
        if ((int)st_view[v] != ref_view_status[v]) {
            printf("e2e: view %s: %s, host %s: FAIL\n", e2e_view_name[v],
                   zcal_status_str(st_view[v]), zcal_status_str((zcal_status)ref_view_status[v]));
            ++failures;
        }
    }
    check_status("zcal_calib_solve", st_solve);
}

/* ---- pass B: initialize and refine apart, stack of each call -------------
   A new session over the same workspace. */
static zcal_result res_b;

static void pass_b(void)
{
    zcal_options opt;
    zcal_calib_config cfg;
    zcal_result res_init;
    zcal_status st = ZCAL_OK;
    uint32_t v;
    uintptr_t sp;

    STACK_OF("zcal_options_default", zcal_options_default(&opt));
    e2e_config(&cfg);
    STACK_OF("zcal_calib_init", st = E2E_INIT(&ses, &cfg));
    check_status("zcal_calib_init (B)", st);
    for (v = 0; v < E2E_VIEWS; ++v) {
        STACK_OF("zcal_calib_add_view", st = E2E_ADD(&ses, v));
        (void)st; /* compared in pass A */
    }
    /* The marks sit inside the painted window, around the call alone. */
    sp = zt_stack_sp();
    zt_stack_paint();
    zt_mark(3);
    st = zcal_calib_initialize(&ses, &opt, &res_init);
    zt_mark(4);
    stack_record("zcal_calib_initialize", sp, zt_stack_low());
    check_status("zcal_calib_initialize", st);
    zt_stack_paint();
    zt_mark(5);
    st = zcal_calib_refine(&ses, &opt, &res_b);
    zt_mark(6);
    stack_record("zcal_calib_refine", sp, zt_stack_low());
    check_status("zcal_calib_refine", st);
    if (res_a.starts == 1u && (memcmp(&res_b.camera, &res_a.camera, sizeof res_a.camera) != 0 ||
                               memcmp(&res_b.rms, &res_a.rms, sizeof res_a.rms) != 0)) {
        /* solve is documented as initialize then refine when its first start is good enough. */
        printf("e2e: initialize + refine differs from solve: fx %s vs %s: FAIL\n",
               fmt((double)res_b.camera.fx).s, fmt((double)res_a.camera.fx).s);
        ++failures;
    } else if (res_a.starts > 1u && res_a.rms > res_b.rms) {
        /* ... and otherwise keeps the lowest RMS of its starts, the first among them. */
        printf("e2e: solve (%u starts) kept RMS %s, above initialize + refine's %s: FAIL\n", (unsigned)res_a.starts,
               fmt((double)res_a.rms).s, fmt((double)res_b.rms).s);
        ++failures;
    } else if (res_a.starts > 1u) {
        printf("e2e: solve tried %u starts: RMS %s, initialize + refine %s\n", (unsigned)res_a.starts,
               fmt((double)res_a.rms).s, fmt((double)res_b.rms).s);
    }
    /* zcal_calib_solve on its own (pass A measured the whole calibration). */
    STACK_OF("zcal_calib_solve", st = zcal_calib_solve(&ses, &opt, &res_init));
    check_status("zcal_calib_solve (B)", st);
}

/* ---- the other public entry points, once each, on the same data ----------
   First those that read pass A's session and result; then, with the
   session no longer needed, the rest, borrowing its workspace as scratch
   (the 16 KiB board has no room for separate buffers). */
static zcal_view_result view0;

static void probe_session(void)
{
    zcal_status st = ZCAL_OK;
    zcal_proj_jacobian jac;
    zcal_real X[3], uv[2], xy[2], R[9], dR[27], rv[3], drdR[27];
    uint32_t u32 = 0;
    int outlier = -1;

    STACK_OF("zcal_calib_view", st = zcal_calib_view(&ses, 0u, &view0));
    check_status("zcal_calib_view", st);
    STACK_OF("zcal_calib_point_outlier", st = zcal_calib_point_outlier(&ses, 0u, 0u, &outlier));
    check_status("zcal_calib_point_outlier", st);
    if (outlier != 0) {
        printf("e2e: point 0 of view 0 flagged an outlier without robust mode: FAIL\n");
        ++failures;
    }
    STACK_OF("zcal_calib_view_count", u32 = zcal_calib_view_count(&ses));
    if (u32 != E2E_REF_VIEWS_ADDED) {
        printf("e2e: zcal_calib_view_count %u, expected %u: FAIL\n", (unsigned)u32,
               (unsigned)E2E_REF_VIEWS_ADDED);
        ++failures;
    }
    X[0] = e2e_board[5].x;
    X[1] = e2e_board[5].y;
    X[2] = 0;
    STACK_OF("zcal_camera_project",
             st = zcal_camera_project(&res_a.camera, &view0.pose, X, uv, &jac));
    check_status("zcal_camera_project", st);
    STACK_OF("zcal_camera_undistort", st = zcal_camera_undistort(&res_a.camera, uv, xy));
    check_status("zcal_camera_undistort", st);
    STACK_OF("zcal_camera_distort", st = zcal_camera_distort(&res_a.camera, xy, uv));
    check_status("zcal_camera_distort", st);
    STACK_OF("zcal_rodrigues_to_matrix", st = zcal_rodrigues_to_matrix(view0.pose.rvec, R, dR));
    check_status("zcal_rodrigues_to_matrix", st);
    STACK_OF("zcal_rodrigues_from_matrix", st = zcal_rodrigues_from_matrix(R, rv, drdR));
    check_status("zcal_rodrigues_from_matrix", st);
}

/* ---- a NOR flash in RAM for the store (ramflash.h): two one-block slots */
enum { FLASH_BYTES = 2 * ZT_RAMFLASH_ERASE };

/* Save the blob's calibration twice through the store (slots 0 and 1), load
   it back each time: the same blob bit for bit, the newest record. */
static void probe_store(const zcal_blob_calib *bc, const unsigned char *blob, size_t written,
                        unsigned char *scratch)
{
    unsigned char *const flash = scratch;
    unsigned char *const work = scratch + FLASH_BYTES;
    unsigned char again[ZCAL_BLOB_MAX_BYTES];
    zcal_flash f;
    zt_ramflash image;
    zcal_blob_calib back;
    zcal_store_info info;
    zcal_status st = ZCAL_OK;
    size_t n = 0;
    uint32_t k;

    zt_ramflash_init(&f, &image, flash, ZT_RAMFLASH_ERASE);
    for (k = 0; k < 2u; ++k) {
        STACK_OF("zcal_store_save", st = zcal_store_save(&f, bc, ZCAL_BLOB_REAL_F32, work,
                                                         ZCAL_STORE_WORK_BYTES(ZT_RAMFLASH_UNIT), &info));
        check_status("zcal_store_save", st);
        memset(&back, 0, sizeof back);
        STACK_OF("zcal_store_load", st = zcal_store_load(&f, work, ZCAL_STORE_WORK_BYTES(ZT_RAMFLASH_UNIT),
                                                         &back, &info));
        check_status("zcal_store_load", st);
        if (st == ZCAL_OK) {
            st = zcal_blob_write(&back, ZCAL_BLOB_REAL_F32, again, sizeof again, &n);
        }
        if (st != ZCAL_OK || n != written || memcmp(again, blob, n) != 0 || info.slot != k ||
            info.sequence != k + 1u) {
            printf("e2e: store round trip %u: FAIL\n", (unsigned)k);
            ++failures;
        }
    }
    printf("e2e: store: saved and loaded twice (slots 0, 1), the blob bit for bit\n");
}

static void probe_scratch(void)
{
    zcal_real(*const H)[9] = (zcal_real(*)[9])(void *)e2e_ws.bytes;
    unsigned char *const blob = e2e_ws.bytes + sizeof(zcal_real[E2E_VIEWS][9]);
    zcal_status st = ZCAL_OK;
    zcal_homography_info info;
    zcal_camera cam;
    zcal_init_kind kind;
    zcal_pose pose;
    zcal_radial_acc acc;
    zcal_real k[2];
    zcal_blob_calib bc;
    size_t written = 0, sz = 0;
    const char *str = NULL;
    uint32_t u32 = 0, v;
    zcal_options opt;

    /* Scratch: E2E_VIEWS homographies, one blob, the store's flash and work buffer. */
    typedef char scratch_fits[sizeof(zcal_real[E2E_VIEWS][9]) + ZCAL_BLOB_MAX_BYTES + FLASH_BYTES +
                                          ZCAL_STORE_WORK_BYTES(ZT_RAMFLASH_UNIT) <=
                                      sizeof e2e_ws.bytes
                                  ? 1
                                  : -1];
    (void)sizeof(scratch_fits);
    zcal_options_default(&opt);
    for (v = 0; v < E2E_VIEWS; ++v) {
        const uint32_t a = e2e_view_start[v], n = e2e_view_start[v + 1] - a;
        STACK_OF("zcal_homography_estimate",
                 st = zcal_homography_estimate(&e2e_board[a], &e2e_image[a], n, H[v], &info));
        check_status("zcal_homography_estimate", st);
    }
    STACK_OF("zcal_zhang_intrinsics",
             st = zcal_zhang_intrinsics((const zcal_real(*)[9])H, E2E_VIEWS, E2E_WIDTH,
                                        E2E_HEIGHT, 0u, NULL, &cam, &kind));
    check_status("zcal_zhang_intrinsics", st);
    STACK_OF("zcal_radial_init", st = zcal_radial_init(&acc));
    check_status("zcal_radial_init", st);
    for (v = 0; v < E2E_VIEWS; ++v) {
        const uint32_t a = e2e_view_start[v], n = e2e_view_start[v + 1] - a;
        STACK_OF("zcal_zhang_extrinsics", st = zcal_zhang_extrinsics(&cam, H[v], &pose));
        check_status("zcal_zhang_extrinsics", st);
        STACK_OF("zcal_radial_add",
                 st = zcal_radial_add(&acc, &cam, &pose, &e2e_board[a], &e2e_image[a], n));
        check_status("zcal_radial_add", st);
    }
    STACK_OF("zcal_radial_solve", st = zcal_radial_solve(&acc, 2u, k));
    check_status("zcal_radial_solve", st);

    STACK_OF("zcal_blob_from_result",
             st = zcal_blob_from_result(&res_a, &opt, E2E_WIDTH, E2E_HEIGHT, &bc));
    check_status("zcal_blob_from_result", st);
    STACK_OF("zcal_blob_size", sz = zcal_blob_size(ZCAL_BLOB_REAL_F32));
    STACK_OF("zcal_blob_write",
             st = zcal_blob_write(&bc, ZCAL_BLOB_REAL_F32, blob, ZCAL_BLOB_MAX_BYTES, &written));
    check_status("zcal_blob_write", st);
    STACK_OF("zcal_blob_read", st = zcal_blob_read(blob, written, &bc));
    check_status("zcal_blob_read", st);
    STACK_OF("zcal_crc32", u32 = zcal_crc32(0u, blob, written));
    (void)u32;
    if (sz != written) {
        printf("e2e: zcal_blob_size %lu, written %lu: FAIL\n", (unsigned long)sz,
               (unsigned long)written);
        ++failures;
    }
    probe_store(&bc, blob, written, blob + ZCAL_BLOB_MAX_BYTES);

    STACK_OF("zcal_status_str", str = zcal_status_str(ZCAL_ERR_COLLINEAR));
    STACK_OF("zcal_status_message", str = zcal_status_message(ZCAL_ERR_COLLINEAR));
    STACK_OF("zcal_init_str", str = zcal_init_str(ZCAL_INIT_ZHANG));
    STACK_OF("zcal_stop_str", str = zcal_stop_str(ZCAL_STOP_GTOL));
    STACK_OF("zcal_workspace_bytes", sz = zcal_workspace_bytes(20u, 54u, 0));
    (void)str;
    (void)sz;
}

int main(void)
{
    int i;
    uintptr_t heap_at_start;
    printf("e2e: %s, zcal_real = %s, %u views, %u points, image %ux%u%s\n", ZT_BOARD,
           sizeof(zcal_real) == 4 ? "float" : "double", (unsigned)E2E_VIEWS,
           (unsigned)E2E_POINTS, (unsigned)E2E_WIDTH, (unsigned)E2E_HEIGHT,
#ifdef E2E_USE_GRID
           ", grid session"
#else
           ""
#endif
    );
    heap_at_start = zt_heap_used();
    pass_a();
    check_result(&res_a);
    probe_session();
    probe_scratch();
    pass_b();

    /* Workspace sizes: the constant expression and its run-time twin. */
    printf("zt-fig workspace_20x54 %lu\n", (unsigned long)ZCAL_WORKSPACE_BYTES(20, 54));
    printf("zt-fig workspace_20x54_grid %lu\n", (unsigned long)ZCAL_WORKSPACE_BYTES_GRID(20, 54));
    printf("zt-fig workspace_e2e %lu\n", (unsigned long)sizeof e2e_ws.bytes);
    if (zcal_workspace_bytes(20u, 54u, 0) != ZCAL_WORKSPACE_BYTES(20, 54) ||
        zcal_workspace_bytes(20u, 54u, 1) != ZCAL_WORKSPACE_BYTES_GRID(20, 54)) {
        printf("e2e: zcal_workspace_bytes disagrees with ZCAL_WORKSPACE_BYTES: FAIL\n");
        ++failures;
    }
    printf("zt-fig session_bytes %lu\n", (unsigned long)sizeof(zcal_calib));
    printf("zt-fig views %u\nzt-fig points %u\nzt-fig iterations %u\n", (unsigned)E2E_VIEWS,
           (unsigned)res_a.points_used, (unsigned)res_a.iterations);
    printf("zt-fig iterations_refine %u\n", (unsigned)res_b.iterations);
    printf("zt-fig fx %s\n", fmt((double)res_a.camera.fx).s);
    printf("zt-fig fy %s\n", fmt((double)res_a.camera.fy).s);
    printf("zt-fig cx %s\n", fmt((double)res_a.camera.cx).s);
    printf("zt-fig cy %s\n", fmt((double)res_a.camera.cy).s);
    printf("zt-fig rms %s\n", fmt((double)res_a.rms).s);
    /* Order of the zt_mark() calls above, for the instruction counts. */
    printf("zt-marks calib_begin views_added solved init_begin init_end refine_begin refine_end\n");
    for (i = 0; i < n_entries; ++i) {
        printf("zt-fig stack %s %lu\n", stack_name[i], stack_max[i]);
    }
    /* The C library allocates its FILE structures at the first printf;
       after that, nothing here allocates, so any growth is the library's. */
    if (zt_heap_used() != heap_at_start) {
        printf("e2e: the heap grew by %lu bytes during the calibration: FAIL\n",
               (unsigned long)(zt_heap_used() - heap_at_start));
        ++failures;
    }
    printf("e2e: %s\n", failures == 0 ? "PASS" : "FAIL");
    return failures == 0 ? 0 : 1;
}
