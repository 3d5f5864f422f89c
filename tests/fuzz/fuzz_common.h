/* fuzz_common.h - shared helpers of the libFuzzer harnesses (tests/fuzz/).
 *
 * The input is read as a stream: every draw takes the next bytes, and an
 * exhausted input reads as zeros, so every byte string is a valid input and
 * a short one still runs to the end. Harnesses check the library's contract
 * and call fuzz_fail() (abort) when it is broken: libFuzzer then records the
 * input as a crash, just as it does for a sanitizer report.
 */
#ifndef ZCAL_FUZZ_COMMON_H
#define ZCAL_FUZZ_COMMON_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "zcal.h"
#include "synth.h"

typedef struct fz_in {
    const uint8_t *p;
    size_t n;
    size_t at;
} fz_in;

static inline void fz_init(fz_in *in, const uint8_t *p, size_t n)
{
    in->p = p;
    in->n = n;
    in->at = 0;
}

static inline uint8_t fz_u8(fz_in *in)
{
    return (in->at < in->n) ? in->p[in->at++] : 0u;
}

static inline uint32_t fz_u16(fz_in *in)
{
    uint32_t lo = fz_u8(in);
    return lo | ((uint32_t)fz_u8(in) << 8);
}

static inline uint32_t fz_u32(fz_in *in)
{
    uint32_t lo = fz_u16(in);
    return lo | (fz_u16(in) << 16);
}

static inline uint64_t fz_u64(fz_in *in)
{
    uint64_t lo = fz_u32(in);
    return lo | ((uint64_t)fz_u32(in) << 32);
}

/* Uniform-ish in [lo, hi] from 16 bits. */
static inline double fz_range(fz_in *in, double lo, double hi)
{
    return lo + (hi - lo) * ((double)fz_u16(in) / 65535.0);
}

/* Any bit pattern of zcal_real: NaN, infinities, subnormals included. */
static inline zcal_real fz_raw_real(fz_in *in)
{
    zcal_real x;
#ifdef ZCAL_REAL_FLOAT
    uint32_t u = fz_u32(in);
#else
    uint64_t u = fz_u64(in);
#endif
    memcpy(&x, &u, sizeof x);
    return x;
}

/* One of the values that break numerical code, chosen by a byte. (NAN and
 * INFINITY, not 0/0: the harness itself runs under float-divide-by-zero.) */
static inline zcal_real fz_special(uint8_t k)
{
    switch (k % 12u) {
    case 0: return (zcal_real)NAN;
    case 1: return (zcal_real)INFINITY;
    case 2: return -(zcal_real)INFINITY;
    case 3: return ZCAL_REAL_MAX;                  /* +huge */
    case 4: return -ZCAL_REAL_MAX;                 /* -huge */
    case 5: return ZCAL_REAL_MIN / (zcal_real)4;   /* subnormal */
    case 6: return -(zcal_real)0;                  /* -0 */
    case 7: return (zcal_real)0;
    case 8: return ZCAL_REAL_EPS;
    case 9: return (zcal_real)1e18;
    case 10: return (zcal_real)-1e18;
    default: return ZCAL_REAL_MIN;
    }
}

/* A value that is mostly a quantised small number (so duplicates, exact
 * collinearity and zeros are common), sometimes special, sometimes raw. */
static inline zcal_real fz_real(fz_in *in)
{
    uint8_t k = fz_u8(in);
    if (k < 200u) {
        int16_t q = (int16_t)fz_u16(in);
        return (zcal_real)q / (zcal_real)(1u << (k % 8u));
    }
    if (k < 240u) {
        return fz_special(fz_u8(in));
    }
    return fz_raw_real(in);
}

static inline int fz_finite(zcal_real x)
{
    return isfinite(x) != 0;
}

/* Set by a harness: prints its decoded input (as C initialisers, for a
 * minimal reproducer) when a violation is found. */
static void (*fz_on_fail)(void);

#define fuzz_fail(...)                                                                           \
    do {                                                                                         \
        fprintf(stderr, "fuzz contract violation at %s:%d: ", __FILE__, __LINE__);              \
        fprintf(stderr, __VA_ARGS__);                                                            \
        fputc('\n', stderr);                                                                     \
        if (fz_on_fail != NULL) fz_on_fail();                                                    \
        abort();                                                                                 \
    } while (0)

/* Exact C text of a real (hex float), for reproducers. */
static inline void fz_print_real(zcal_real x)
{
    if (isnan(x)) fputs("NAN", stderr);
    else if (isinf(x)) fputs(x > 0 ? "INFINITY" : "-INFINITY", stderr);
    else fprintf(stderr, "%a", (double)x);
}

#define fuzz_check(cond, ...)                                                                    \
    do {                                                                                         \
        if (!(cond)) fuzz_fail(__VA_ARGS__);                                                     \
    } while (0)

/* Is st one of the listed statuses? list ends with ZCAL_OK (which is always allowed). */
static inline int fz_status_in(zcal_status st, const zcal_status *list, size_t n)
{
    size_t i;
    if (st == ZCAL_OK) return 1;
    for (i = 0; i < n; i++) {
        if (list[i] == st) return 1;
    }
    return 0;
}

/* ---- Synthetic views (double precision, independent of the library) ------ */

typedef struct fz_cam {
    double fx, fy, cx, cy, skew, k[5]; /* k1 k2 p1 p2 k3 */
} fz_cam;

/* Project board point (X, Y, 0) with pose (R, t); returns 0 when behind the camera. */
static inline int fz_project(const fz_cam *c, const double R[9], const double t[3], double X,
                             double Y, double *u, double *v)
{
    double xc = R[0] * X + R[1] * Y + t[0];
    double yc = R[3] * X + R[4] * Y + t[1];
    double zc = R[6] * X + R[7] * Y + t[2];
    double x, y, r2, rad, xd, yd;
    if (!(zc > 1e-9)) return 0;
    x = xc / zc;
    y = yc / zc;
    r2 = x * x + y * y;
    rad = 1.0 + c->k[0] * r2 + c->k[1] * r2 * r2 + c->k[4] * r2 * r2 * r2;
    xd = x * rad + 2.0 * c->k[2] * x * y + c->k[3] * (r2 + 2.0 * x * x);
    yd = y * rad + c->k[2] * (r2 + 2.0 * y * y) + 2.0 * c->k[3] * x * y;
    *u = c->fx * xd + c->skew * yd + c->cx;
    *v = c->fy * yd + c->cy;
    return 1;
}

/* A plausible camera for an image of w x h pixels, parameters from the input. */
static inline void fz_camera(fz_in *in, uint32_t w, uint32_t h, fz_cam *c)
{
    double f = fz_range(in, 0.5, 3.0) * (double)(w > h ? w : h);
    c->fx = f;
    c->fy = f * fz_range(in, 0.8, 1.25);
    c->cx = 0.5 * (double)w + fz_range(in, -0.1, 0.1) * (double)w;
    c->cy = 0.5 * (double)h + fz_range(in, -0.1, 0.1) * (double)h;
    c->skew = (fz_u8(in) < 32u) ? fz_range(in, -2.0, 2.0) : 0.0;
    c->k[0] = fz_range(in, -0.4, 0.4);
    c->k[1] = fz_range(in, -0.2, 0.2);
    c->k[2] = fz_range(in, -0.005, 0.005);
    c->k[3] = fz_range(in, -0.005, 0.005);
    c->k[4] = (fz_u8(in) < 64u) ? fz_range(in, -0.05, 0.05) : 0.0;
}

/* A board pose looking at the centre of a board of extent (bw, bh) from the
 * front: Xc = R X + t with t = -R c + (dx, dy, d), c the board centre. */
static inline void fz_pose(fz_in *in, double bw, double bh, double R[9], double t[3])
{
    double r[3], c[3], d = fz_range(in, 1.2, 6.0) * (bw > bh ? bw : bh);
    int i;
    r[0] = fz_range(in, -0.8, 0.8);
    r[1] = fz_range(in, -0.8, 0.8);
    r[2] = fz_range(in, -3.2, 3.2);
    zt_rodrigues(r, R); /* tests/support/synth.c */
    c[0] = 0.5 * bw;
    c[1] = 0.5 * bh;
    c[2] = 0.0;
    for (i = 0; i < 3; i++) {
        t[i] = -(R[3 * i] * c[0] + R[3 * i + 1] * c[1] + R[3 * i + 2] * c[2]);
    }
    t[0] += fz_range(in, -0.2, 0.2) * bw;
    t[1] += fz_range(in, -0.2, 0.2) * bh;
    t[2] += d;
}

#endif /* ZCAL_FUZZ_COMMON_H */
