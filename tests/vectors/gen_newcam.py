#!/usr/bin/env python3
"""Reference values of the new camera matrix for tests/test_undistort.c.

Writes tests/vectors/newcam_vectors.h (to stdout):
    python3 tests/vectors/gen_newcam.py > tests/vectors/newcam_vectors.h
Needs numpy and OpenCV's Python module cv2 (Debian: apt install python3-opencv,
which installs it for the system's own python3).

Two answers per camera and alpha:
  - OpenCV's own: cv2.getOptimalNewCameraMatrix (centerPrincipalPoint false)
    and its valid rectangle. OpenCV undistorts its 81 samples with
    cv2.undistortPoints' default of five fixed-point steps, in float, and knows
    no valid radius: its values carry that error.
  - The converged one: OpenCV's rule (the 9 x 9 grid at (j w / 8, i h / 8),
    inner and outer rectangles, the blend, the valid rectangle rounded and
    intersected) on samples undistorted to convergence in double (Newton),
    each checked through cv2.projectPoints to reproduce its pixel within
    1e-9 px, and samples beyond the camera's valid radius left out, as zcal
    documents. zcal must give this one.
"""
import math
import sys

import cv2
import numpy as np

N = 9
VALID_RADIUS_MAX = 10.0  # ZCAL_VALID_RADIUS_MAX

CAMERAS = [
    # name, width, height, fx, fy, cx, cy, (k1, k2, p1, p2, k3)
    ("sample", 640, 480, 536.0, 536.0, 342.0, 235.0, (-0.27, 0.02, 0.001, -0.0005, 0.0)),
    ("strong", 640, 480, 600.0, 600.0, 319.5, 239.5, (-0.4, 0.0, 0.0, 0.0, 0.0)),
]
ALPHAS = (0.0, 0.3, 0.5, 0.7, 1.0)  # 0.3 and 0.7: valid rectangles that round up


def slope(d, r):
    r2 = r * r
    return 1 + r2 * (3 * d[0] + r2 * (5 * d[1] + 7 * d[4] * r2))


def valid_radius(d):
    """First r where d(r L(r))/dr <= 0 (scan and bisection, as zcal's lens.c)."""
    lo = 0.0
    for i in range(1, 1025):
        r = VALID_RADIUS_MAX * i / 1024
        if slope(d, r) <= 0:
            hi = r
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                if slope(d, mid) > 0:
                    lo = mid
                else:
                    hi = mid
            return lo
        lo = r
    return VALID_RADIUS_MAX


def radial(d, r):
    r2 = r * r
    return r * (1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4])))


def distort(d, x, y):
    r2 = x * x + y * y
    L = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]))
    return (x * L + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x),
            y * L + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y)


def newton(d, xd, yd):
    x, y = xd, yd
    for _ in range(100):
        r2 = x * x + y * y
        L = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]))
        Lp = d[0] + r2 * (2 * d[1] + 3 * d[4] * r2)
        a = L + 2 * x * x * Lp + 2 * d[2] * y + 6 * d[3] * x
        b = 2 * x * y * Lp + 2 * d[2] * x + 2 * d[3] * y
        e = L + 2 * y * y * Lp + 6 * d[2] * y + 2 * d[3] * x
        fx, fy = distort(d, x, y)
        ex, ey = fx - xd, fy - yd
        det = a * e - b * b
        dx, dy = (e * ex - b * ey) / det, (a * ey - b * ex) / det
        x, y = x - dx, y - dy
        if abs(dx) + abs(dy) < 1e-15 * (1 + abs(x) + abs(y)):
            break
    return x, y


def grid(w, h):
    return [(np.float32(j) * w / (N - 1), np.float32(i) * h / (N - 1), i, j)
            for i in range(N) for j in range(N)]


def converged_samples(cam):
    """(x, y, i, j) of the samples inside the valid radius, and the closest
    call of the in/out decision (relative margin)."""
    _, w, h, fx, fy, cx, cy, d = cam
    vr = valid_radius(d)
    rdv = radial(d, vr) + 3 * (abs(d[2]) + abs(d[3])) * vr * vr
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
    out, margin = [], math.inf
    for u, v, i, j in grid(w, h):
        yd = (float(v) - cy) / fy
        xd = (float(u) - cx) / fx
        rd = math.hypot(xd, yd)
        margin = min(margin, abs(rd - rdv) / rdv)
        if rd > rdv:
            continue
        x, y = newton(d, xd, yd)
        r = math.hypot(x, y)
        margin = min(margin, abs(r - vr) / vr)
        if r > vr:
            continue
        p, _ = cv2.projectPoints(np.array([[x, y, 1.0]]), np.zeros(3), np.zeros(3), K,
                                 np.array(d))
        err = math.hypot(p[0, 0, 0] - float(u), p[0, 0, 1] - float(v))
        if err > 1e-9:
            sys.exit("sample (%g, %g) does not reproduce its pixel: %g px" % (u, v, err))
        out.append((x, y, i, j))
    return out, margin, vr


def rectangles(samples):
    ix0, ix1, iy0, iy1 = -math.inf, math.inf, -math.inf, math.inf
    xs = [s[0] for s in samples]
    ys = [s[1] for s in samples]
    for x, y, i, j in samples:
        if j == 0:
            ix0 = max(ix0, x)
        if j == N - 1:
            ix1 = min(ix1, x)
        if i == 0:
            iy0 = max(iy0, y)
        if i == N - 1:
            iy1 = min(iy1, y)
    return (ix0, ix1, iy0, iy1), (min(xs), max(xs), min(ys), max(ys))


def blend(inner, outer, w, h, alpha):
    def fit(r):
        fx = (w - 1) / (r[1] - r[0])
        fy = (h - 1) / (r[3] - r[2])
        return fx, fy, -fx * r[0], -fy * r[2]
    a, b = fit(inner), fit(outer)
    return tuple(a[k] * (1 - alpha) + b[k] * alpha for k in range(4))


def roi(inner, m, w, h):
    fx, fy, cx, cy = m
    def axis(p0, p1, size):
        a = int(np.rint(p0))  # ties to even, as cvRound
        n = int(np.rint(p1 - p0))
        lo, hi = max(a, 0), min(a + n, size)
        return (lo, hi - lo) if n > 0 and hi > lo else (0, 0)
    x, rw = axis(fx * inner[0] + cx, fx * inner[1] + cx, w)
    y, rh = axis(fy * inner[2] + cy, fy * inner[3] + cy, h)
    return (0, 0, 0, 0) if rw == 0 or rh == 0 else (x, y, rw, rh)


def main():
    print("/* newcam_vectors.h - generated by tests/vectors/gen_newcam.py with OpenCV %s:"
          % cv2.__version__)
    print(" * do not edit. Per camera and alpha: fx fy cx cy and the valid rectangle")
    print(" * x y width height, OpenCV's own (getOptimalNewCameraMatrix) and the")
    print(" * converged reference (OpenCV's rule on converged samples inside the")
    print(" * valid radius). */")
    print("typedef struct zt_newcam_vec {")
    print("    unsigned cam;        /* index into zt_newcam_cams */")
    print("    double alpha;")
    print("    double opencv[4];    /* fx fy cx cy of getOptimalNewCameraMatrix */")
    print("    unsigned opencv_roi[4];")
    print("    double converged[4]; /* fx fy cx cy of the converged reference */")
    print("    unsigned converged_roi[4];")
    print("} zt_newcam_vec;")
    print()
    print("typedef struct zt_newcam_cam {")
    print("    const char *name;")
    print("    unsigned width, height;")
    print("    double fx, fy, cx, cy, dist[5];")
    print("    unsigned kept; /* samples inside the valid radius, of 81 */")
    print("} zt_newcam_cam;")
    print()
    rows, cams = [], []
    for ci, cam in enumerate(CAMERAS):
        name, w, h, fx, fy, cx, cy, d = cam
        samples, margin, vr = converged_samples(cam)
        if margin < 1e-6:
            sys.exit("%s: a sample within 1e-6 of the valid radius" % name)
        inner, outer = rectangles(samples)
        cams.append('    {"%s", %du, %du, %r, %r, %r, %r, {%s}, %du}, /* valid radius %.6f,'
                    ' closest sample %.2g relative */'
                    % (name, w, h, fx, fy, cx, cy, ", ".join(repr(float(k)) for k in d),
                       len(samples), vr, margin))
        K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
        for alpha in ALPHAS:
            M, r = cv2.getOptimalNewCameraMatrix(K, np.array(d), (w, h), alpha)
            ocv = (M[0, 0], M[1, 1], M[0, 2], M[1, 2])
            m = blend(inner, outer, w, h, alpha)
            rr = roi(inner, m, w, h)
            rows.append("    {%du, %.1f, {%s}, {%s}, {%s}, {%s}}," % (
                ci, alpha, ", ".join("%.17g" % v for v in ocv),
                ", ".join("%du" % v for v in r),
                ", ".join("%.17g" % v for v in m), ", ".join("%du" % v for v in rr)))
    print("static const zt_newcam_cam zt_newcam_cams[] = {")
    print("\n".join(cams))
    print("};")
    print()
    print("static const zt_newcam_vec zt_newcam_vecs[] = {")
    print("\n".join(rows))
    print("};")


if __name__ == "__main__":
    main()
