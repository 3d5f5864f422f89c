/* zhang.c - Zhang's closed-form intrinsics, its fallback, and the values the
 * FIX flags hold (extrinsics from H: zhang_extrinsics.c; linear k1 k2:
 * zhang_dist.c).
 *
 * Closed form (Zhang, MSR-TR-98-71, sec. 3.1). With B = A^-T A^-1 symmetric,
 * b = (B11, B12, B22, B13, B23, B33) and h_i the i-th column of H, the
 * orthonormality of r1, r2 gives two linear constraints per view:
 *     v12^T b = 0,   (v11 - v22)^T b = 0,
 *     v_ij = (h1i h1j, h1i h2j + h2i h1j, h2i h2j,
 *             h3i h1j + h1i h3j, h3i h2j + h2i h3j, h3i h3j).
 * Known structure adds exact linear constraints C b = 0:
 *     zero skew:        B12 = 0;
 *     principal point:  B p0 is proportional to e3 (A^-1 p0 = e3), i.e.
 *                       u0 B11 + v0 B12 + B13 = 0 and u0 B12 + v0 B22 + B23 = 0;
 *     aspect a = fx/fy (zero skew only): a^2 B11 - B22 = 0.
 * They are imposed exactly by writing b = Q c with Q an orthonormal basis of
 * null(C); the data rows become v^T Q and c is the null vector of the
 * reduced system (streaming QR + Jacobi SVD). Then (Zhang, MSR-TR-98-71,
 * appendix B):
 *     v0 = (B12 B13 - B11 B23) / (B11 B22 - B12^2)
 *     l  = B33 - (B13^2 + v0 (B12 B13 - B11 B23)) / B11
 *     alpha = sqrt(l / B11),  beta = sqrt(l B11 / (B11 B22 - B12^2))
 *     gamma = -B12 alpha^2 beta / l,  u0 = gamma v0 / beta - B13 alpha^2 / l.
 * Everything is done on N H with N = [1/s 0 -c/s; 0 1/s -d/s; 0 0 1] (image
 * centred and scaled to about [-1, 1]); N is upper triangular, so N A is a
 * camera matrix too and A = N^-1 (N A). Each N H is scaled to unit norm so
 * every view weighs the same.
 * Fallback, when the views do not determine b (as OpenCV's
 * initIntrinsicParams2D): principal point known, zero skew, so
 * B = diag(1/fx^2, 1/fy^2, 1) up to scale and the same two constraints are
 * linear in (1/fx^2, 1/fy^2): a 2x2 (or, aspect fixed, 1x1) least squares.
 */
#include "zhang.h"

#include "camera.h"
#include "linalg.h"

typedef struct {
    zcal_real s, c, d; /* normalised = (pixel - (c, d)) / s */
} img_norm;

/* The normalisation N: centre (c, d) = the image centre, scale s = half the larger side. */
static void make_img_norm(uint32_t width, uint32_t height, img_norm *n)
{
    zcal_image_centre(width, height, &n->c, &n->d);
    n->s = ZR(0.5) * zmax((zcal_real)width, (zcal_real)height);
}

/* Hn = N H scaled to unit Frobenius norm. Returns 0 if H is not usable. */
static int normalise_h(const zcal_real H[9], const img_norm *n, zcal_real Hn[9])
{
    zcal_real nrm = ZR(0);
    unsigned j;
    for (j = 0; j < 3; ++j) {
        Hn[0 * 3 + j] = (H[0 * 3 + j] - n->c * H[2 * 3 + j]) / n->s;
        Hn[1 * 3 + j] = (H[1 * 3 + j] - n->d * H[2 * 3 + j]) / n->s;
        Hn[2 * 3 + j] = H[2 * 3 + j];
    }
    for (j = 0; j < 9; ++j) {
        nrm += Hn[j] * Hn[j];
    }
    nrm = zsqrt(nrm);
    if (!(nrm > ZR(0)) || !zfinite(nrm)) {
        return 0;
    }
    for (j = 0; j < 9; ++j) {
        Hn[j] /= nrm;
    }
    return 1;
}

/* Zhang's v_ij of H (see the top of the file). */
static void vij(const zcal_real H[9], unsigned i, unsigned j, zcal_real v[6])
{
    const zcal_real h1i = H[0 * 3 + i], h2i = H[1 * 3 + i], h3i = H[2 * 3 + i];
    const zcal_real h1j = H[0 * 3 + j], h2j = H[1 * 3 + j], h3j = H[2 * 3 + j];
    v[0] = h1i * h1j;
    v[1] = h1i * h2j + h2i * h1j;
    v[2] = h2i * h2j;
    v[3] = h3i * h1j + h1i * h3j;
    v[4] = h3i * h2j + h2i * h3j;
    v[5] = h3i * h3j;
}

/* Orthonormal basis of null(C), C = k rows of 6 in A (6 x 6, the rows
 * after the k-th zero; destroyed): Q is 6 x (6 - k) row-major. V: 36 reals
 * of scratch. */
static zcal_status null_basis(zcal_real A[36], unsigned k, zcal_real Q[36], zcal_real V[36])
{
    zcal_real sv[6];
    unsigned i, j;
    zcal_status st;
    const unsigned m = 6u - k;
    if (k == 0) {
        for (i = 0; i < 36; ++i) {
            Q[i] = (i % 7u == 0u) ? ZR(1) : ZR(0);
        }
        return ZCAL_OK;
    }
    st = zcal_svd_jacobi(A, 6, 6, V, sv, 0);
    if (st != ZCAL_OK) {
        return st;
    }
    for (i = 0; i < 6; ++i) {
        for (j = 0; j < m; ++j) {
            Q[i * m + j] = V[i * 6 + (k + j)];
        }
    }
    return ZCAL_OK;
}

/* b (6) -> camera in normalised image coordinates; 0 if B is not positive definite. */
static int b_to_camera(const zcal_real b[6], zcal_camera *cam)
{
    const zcal_real B11 = b[0], B12 = b[1], B22 = b[2], B13 = b[3], B23 = b[4], B33 = b[5];
    const zcal_real den = B11 * B22 - B12 * B12;
    const zcal_real det = B11 * (B22 * B33 - B23 * B23) - B12 * (B12 * B33 - B23 * B13) +
                          B13 * (B12 * B23 - B22 * B13);
    zcal_real v0, l, alpha, beta, gamma, u0;
    if (!(B11 > ZR(0)) || !(den > ZR(0)) || !(det > ZR(0))) {
        return 0;
    }
    v0 = (B12 * B13 - B11 * B23) / den;
    l = B33 - (B13 * B13 + v0 * (B12 * B13 - B11 * B23)) / B11;
    if (!(l > ZR(0))) {
        return 0;
    }
    alpha = zsqrt(l / B11);
    beta = zsqrt(l * B11 / den);
    gamma = -B12 * alpha * alpha * beta / l;
    u0 = gamma * v0 / beta - B13 * alpha * alpha / l;
    cam->fx = alpha;
    cam->fy = beta;
    cam->skew = gamma;
    cam->cx = u0;
    cam->cy = v0;
    return zfinite(alpha) && zfinite(beta) && zfinite(gamma) && zfinite(u0) && zfinite(v0);
}

void zcal_fixed_values(uint32_t flags, const zcal_camera *guess, uint32_t width, uint32_t height,
                       zcal_real *aspect, zcal_real *cx, zcal_real *cy)
{
    *aspect = ZR(1);
    zcal_image_centre(width, height, cx, cy);
    if (guess == 0) {
        return;
    }
    if ((flags & ZCAL_FLAG_FIX_ASPECT) != 0u && guess->fx > ZR(0) && guess->fy > ZR(0)) {
        *aspect = guess->fx / guess->fy;
    }
    if ((flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) != 0u &&
        (guess->cx != ZR(0) || guess->cy != ZR(0))) {
        *cx = guess->cx;
        *cy = guess->cy;
    }
}

int zcal_aspect_usable(zcal_real aspect)
{
    const zcal_real a2 = aspect * aspect;
    return zfinite(aspect) && aspect > ZR(0) && zfinite(a2) && a2 > ZR(0) && zfinite(ZR(1) / a2);
}

int zcal_pinhole_finite(const zcal_camera *cam)
{
    return zfinite(cam->fx) && zfinite(cam->fy) && zfinite(cam->cx) && zfinite(cam->cy) &&
           zfinite(cam->skew);
}

/* The fixed values, the principal point normalised. */
static void fixed_values(uint32_t flags, const zcal_camera *guess, uint32_t width,
                         uint32_t height, const img_norm *nn, zcal_real *aspect, zcal_real *u0,
                         zcal_real *v0, zcal_real *cx, zcal_real *cy)
{
    zcal_fixed_values(flags, guess, width, height, aspect, cx, cy);
    *u0 = (*cx - nn->c) / nn->s;
    *v0 = (*cy - nn->d) / nn->s;
}

/* The rows of C (k of them, 6 reals each, returns k) for the structure the
 * flags fix: zero skew, then the aspect, then the principal point (u0, v0);
 * C is 6 x 6, the rows after the k-th zero. */
static unsigned constraint_rows(uint32_t flags, zcal_real aspect, zcal_real u0, zcal_real v0,
                                zcal_real C[36])
{
    unsigned k = 0, i;
    for (i = 0; i < 36; ++i) {
        C[i] = ZR(0);
    }
    if ((flags & ZCAL_FLAG_SKEW) == 0u) {
        C[k * 6 + 1] = ZR(1);
        ++k;
        if ((flags & ZCAL_FLAG_FIX_ASPECT) != 0u) {
            C[k * 6 + 0] = aspect * aspect;
            C[k * 6 + 2] = ZR(-1);
            ++k;
        }
    }
    if ((flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) != 0u) {
        C[k * 6 + 0] = u0;
        C[k * 6 + 1] = v0;
        C[k * 6 + 3] = ZR(1);
        ++k;
        C[k * 6 + 1] = u0;
        C[k * 6 + 2] = v0;
        C[k * 6 + 4] = ZR(1);
        ++k;
    }
    return k;
}

/* R = the m x m triangular factor of the reduced system: the two rows
 * v12^T Q and (v11 - v22)^T Q of every normalised view. Not inlined (nor
 * null_vector()): the two are never on the stack at once. */
static ZCAL_NOINLINE zcal_status reduced_system(const zcal_real *H, size_t stride, uint32_t n,
                                  const img_norm *nn, const zcal_real Q[36], unsigned m,
                                  zcal_real R[36])
{
    uint32_t v;
    unsigned i, j;
    zcal_qr_reset(R, m);
    for (v = 0; v < n; ++v) {
        zcal_real Hn[9], v12[6], v11[6], v22[6], r1[6], r2[6];
        if (!normalise_h(H + (size_t)v * stride, nn, Hn)) {
            return ZCAL_ERR_DEGENERATE_VIEW;
        }
        vij(Hn, 0, 1, v12);
        vij(Hn, 0, 0, v11);
        vij(Hn, 1, 1, v22);
        for (j = 0; j < m; ++j) {
            r1[j] = ZR(0);
            r2[j] = ZR(0);
            for (i = 0; i < 6; ++i) {
                r1[j] += v12[i] * Q[i * m + j];
                r2[j] += (v11[i] - v22[i]) * Q[i * m + j];
            }
        }
        zcal_qr_add_row(R, m, r1);
        zcal_qr_add_row(R, m, r2);
    }
    return ZCAL_OK;
}

/* c = the null vector of the m x m factor R (destroyed), the right singular
 * vector of the smallest singular value; *determined = 0 when the second
 * smallest is also negligible (c not unique). V: 36 reals of scratch. */
static ZCAL_NOINLINE zcal_status null_vector(zcal_real R[36], unsigned m, zcal_real c[6],
                                             int *determined, zcal_real V[36])
{
    *determined = 0;
    if (m == 1) {
        c[0] = ZR(1);
    } else {
        zcal_real sv[6];
        unsigned j;
        const zcal_status st = zcal_svd_jacobi(R, m, m, V, sv, 0);
        if (st != ZCAL_OK) {
            return st;
        }
        if (!(sv[m - 2] > ZCAL_TOL_RANK * sv[0])) {
            return ZCAL_OK;
        }
        for (j = 0; j < m; ++j) {
            c[j] = V[j * m + (m - 1)];
        }
    }
    *determined = 1;
    return ZCAL_OK;
}

/* b = Q c (Q is 6 x m), signed so that B11 >= 0. */
static void b_from_null(const zcal_real Q[36], unsigned m, const zcal_real c[6], zcal_real b[6])
{
    unsigned i, j;
    for (i = 0; i < 6; ++i) {
        b[i] = ZR(0);
        for (j = 0; j < m; ++j) {
            b[i] += Q[i * m + j] * c[j];
        }
    }
    if (b[0] < ZR(0)) {
        for (i = 0; i < 6; ++i) {
            b[i] = -b[i];
        }
    }
}

/* The closed form proper, in normalised coordinates. Returns ZCAL_OK with
 * *ok = 0 when the views do not support it (rank or positive definiteness). */
static zcal_status closed_form(const zcal_real *H, size_t stride, uint32_t n, const img_norm *nn,
                               uint32_t flags, zcal_real aspect, zcal_real u0, zcal_real v0,
                               zcal_camera *cam, int *ok, zcal_zhang_scratch *w)
{
    zcal_real b[6], c[6];
    const unsigned k = constraint_rows(flags, aspect, u0, v0, w->R); /* C, in R until the basis */
    const unsigned m = 6u - k;
    int determined;
    zcal_status st;
    *ok = 0;
    st = null_basis(w->R, k, w->Q, w->V);
    if (st != ZCAL_OK) {
        return st;
    }
    st = reduced_system(H, stride, n, nn, w->Q, m, w->R);
    if (st != ZCAL_OK) {
        return st;
    }
    st = null_vector(w->R, m, c, &determined, w->V);
    if (st != ZCAL_OK || !determined) {
        return st; /* not determined: ZCAL_OK with *ok = 0, fall back */
    }
    b_from_null(w->Q, m, c, b);
    *ok = b_to_camera(b, cam);
    return ZCAL_OK;
}

/* Add the two rows of one normalised view Hn to the fallback's normal
 * equations a = (a00, a01, a11, g0, g1) in (x, y) = (1/fx^2, 1/fy^2); with
 * the aspect fixed, x = y / aspect^2 is folded into the y column. */
static void fallback_add_view(const zcal_real Hn[9], zcal_real u0, zcal_real v0, int fix_aspect,
                              zcal_real aspect, zcal_real a[5])
{
    zcal_real P[9];
    unsigned j, r;
    for (j = 0; j < 3; ++j) { /* shift the principal point to the origin */
        P[0 * 3 + j] = Hn[0 * 3 + j] - u0 * Hn[2 * 3 + j];
        P[1 * 3 + j] = Hn[1 * 3 + j] - v0 * Hn[2 * 3 + j];
        P[2 * 3 + j] = Hn[2 * 3 + j];
    }
    for (r = 0; r < 2; ++r) {
        zcal_real ax, ay, rhs;
        if (r == 0) {
            ax = P[0] * P[1];
            ay = P[3] * P[4];
            rhs = -P[6] * P[7];
        } else {
            ax = P[0] * P[0] - P[1] * P[1];
            ay = P[3] * P[3] - P[4] * P[4];
            rhs = -(P[6] * P[6] - P[7] * P[7]);
        }
        if (fix_aspect) { /* x = y / aspect^2 */
            ay += ax / (aspect * aspect);
            ax = ZR(0);
        }
        a[0] += ax * ax;
        a[1] += ax * ay;
        a[2] += ay * ay;
        a[3] += ax * rhs;
        a[4] += ay * rhs;
    }
}

/* Solve the fallback's normal equations a (see fallback_add_view) for
 * x = 1/fx^2, y = 1/fy^2, both positive and finite. */
static zcal_status fallback_solve(const zcal_real a[5], int fix_aspect, zcal_real aspect,
                                  zcal_real *x, zcal_real *y)
{
    if (fix_aspect) {
        if (!(a[2] > ZR(0))) {
            return ZCAL_ERR_PARALLEL_VIEWS;
        }
        *y = a[4] / a[2];
        *x = *y / (aspect * aspect);
    } else {
        const zcal_real det = a[0] * a[2] - a[1] * a[1];
        if (!(det > ZCAL_TOL_RANK * a[0] * a[2])) {
            return ZCAL_ERR_PARALLEL_VIEWS;
        }
        *x = (a[2] * a[3] - a[1] * a[4]) / det;
        *y = (a[0] * a[4] - a[1] * a[3]) / det;
    }
    if (!(*x > ZR(0)) || !(*y > ZR(0)) || !zfinite(*x) || !zfinite(*y)) {
        return ZCAL_ERR_PARALLEL_VIEWS;
    }
    return ZCAL_OK;
}

/* Fallback (as OpenCV's initIntrinsicParams2D): principal point known (fixed,
 * or the image centre), zero skew; then B = diag(1/fx^2, 1/fy^2, 1) up to
 * scale and the same two constraints are linear in (1/fx^2, 1/fy^2). */
static zcal_status fallback(const zcal_real *H, size_t stride, uint32_t n, const img_norm *nn,
                            uint32_t flags, zcal_real aspect, zcal_real u0, zcal_real v0,
                            zcal_camera *cam)
{
    const int fix_aspect = (flags & ZCAL_FLAG_FIX_ASPECT) != 0u;
    zcal_real a[5] = {ZR(0), ZR(0), ZR(0), ZR(0), ZR(0)}, x, y;
    zcal_status st;
    uint32_t v;
    for (v = 0; v < n; ++v) {
        zcal_real Hn[9];
        if (!normalise_h(H + (size_t)v * stride, nn, Hn)) {
            return ZCAL_ERR_DEGENERATE_VIEW;
        }
        fallback_add_view(Hn, u0, v0, fix_aspect, aspect, a);
    }
    st = fallback_solve(a, fix_aspect, aspect, &x, &y);
    if (st != ZCAL_OK) {
        return st;
    }
    cam->fx = ZR(1) / zsqrt(x);
    cam->fy = ZR(1) / zsqrt(y);
    cam->cx = u0;
    cam->cy = v0;
    cam->skew = ZR(0);
    return ZCAL_OK;
}

/* The camera out of the normalised solve back in pixels, A = N^-1 (N A),
 * with no distortion, and the fixed principal point and zero skew exact. */
static void to_pixels(const img_norm *nn, uint32_t flags, zcal_real fcx, zcal_real fcy,
                      zcal_camera *out)
{
    unsigned i;
    out->fx *= nn->s;
    out->fy *= nn->s;
    out->skew *= nn->s;
    out->cx = out->cx * nn->s + nn->c;
    out->cy = out->cy * nn->s + nn->d;
    for (i = 0; i < 5; ++i) {
        out->dist[i] = ZR(0);
    }
    out->valid_radius = ZR(0);
    if ((flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) != 0u) {
        out->cx = fcx; /* exact, not the round trip through N */
        out->cy = fcy;
    }
    if ((flags & ZCAL_FLAG_SKEW) == 0u) {
        out->skew = ZR(0);
    }
}

zcal_status zcal_zhang_intrinsics_strided(const zcal_real *H, size_t stride, uint32_t n,
                                          uint32_t width, uint32_t height, uint32_t flags,
                                          const zcal_camera *guess, zcal_camera *cam,
                                          zcal_init_kind *kind, zcal_zhang_scratch *w)
{
    img_norm nn;
    zcal_camera out;
    zcal_real aspect, u0, v0, fcx, fcy;
    zcal_init_kind k = ZCAL_INIT_ZHANG;
    zcal_status st;
    int ok = 0;

    make_img_norm(width, height, &nn);
    fixed_values(flags, guess, width, height, &nn, &aspect, &u0, &v0, &fcx, &fcy);
    if (!zcal_aspect_usable(aspect) || !zfinite(u0) || !zfinite(v0)) {
        return ZCAL_ERR_ARG;
    }
    /* Fix-aspect with skew is not linear in b: solve without it, impose it after. */
    st = closed_form(H, stride, n, &nn,
                     ((flags & ZCAL_FLAG_SKEW) != 0u) ? (flags & ~ZCAL_FLAG_FIX_ASPECT) : flags,
                     aspect, u0, v0, &out, &ok, w);
    if (st != ZCAL_OK) {
        return st;
    }
    if (ok && (flags & ZCAL_FLAG_FIX_ASPECT) != 0u) {
        /* exactly fx = aspect fy: the constraint row alone holds it only to
         * rounding (and with skew it was left out) */
        const zcal_real f = zsqrt(out.fx * out.fy / aspect);
        out.fy = f;
        out.fx = aspect * f;
    }
    if (!ok) {
        k = ZCAL_INIT_FALLBACK;
        st = fallback(H, stride, n, &nn, flags, aspect, u0, v0, &out);
        if (st != ZCAL_OK) {
            return st;
        }
    }
    to_pixels(&nn, flags, fcx, fcy, &out);
    *cam = out;
    if (kind != 0) {
        *kind = k;
    }
    return ZCAL_OK;
}

zcal_status zcal_zhang_intrinsics(const zcal_real (*H)[9], uint32_t n, uint32_t width,
                                  uint32_t height, uint32_t flags, const zcal_camera *guess,
                                  zcal_camera *cam, zcal_init_kind *kind)
{
    zcal_zhang_scratch w;
    uint32_t v;
    if (H == 0 || cam == 0) {
        return ZCAL_ERR_NULL;
    }
    if (width == 0 || height == 0 ||
        (flags & ~(ZCAL_FLAG_SKEW | ZCAL_FLAG_FIX_ASPECT | ZCAL_FLAG_FIX_PRINCIPAL_POINT)) != 0u) {
        return ZCAL_ERR_ARG;
    }
    if (n == 0) {
        return ZCAL_ERR_TOO_FEW_VIEWS;
    }
    for (v = 0; v < n; ++v) {
        if (!zcal_all_finite(H[v], 9)) {
            return ZCAL_ERR_NONFINITE;
        }
    }
    if (guess != 0 && (!zfinite(guess->fx) || !zfinite(guess->fy) || !zfinite(guess->cx) ||
                       !zfinite(guess->cy))) {
        return ZCAL_ERR_NONFINITE;
    }
    return zcal_zhang_intrinsics_strided(&H[0][0], 9, n, width, height, flags, guess, cam, kind,
                                         &w);
}
