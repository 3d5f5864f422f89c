/* zhang.c - Zhang's closed-form intrinsics, extrinsics from H, linear k1 k2.
 *
 * Closed form (Zhang 1998). With B = A^-T A^-1 symmetric,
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
 * reduced system (streaming QR + Jacobi SVD). Then (Zhang, appendix B):
 *     v0 = (B12 B13 - B11 B23) / (B11 B22 - B12^2)
 *     l  = B33 - (B13^2 + v0 (B12 B13 - B11 B23)) / B11
 *     alpha = sqrt(l / B11),  beta = sqrt(l B11 / (B11 B22 - B12^2))
 *     gamma = -B12 alpha^2 beta / l,  u0 = gamma v0 / beta - B13 alpha^2 / l.
 * Everything is done on N H with N = [1/s 0 -c/s; 0 1/s -d/s; 0 0 1] (image
 * centred and scaled to about [-1, 1]); N is upper triangular, so N A is a
 * camera matrix too and A = N^-1 (N A). Each N H is scaled to unit norm so
 * every view weighs the same.
 */
#include "zhang.h"

#include <string.h>

#include "camera.h"
#include "linalg.h"
#include "rotation.h"

typedef struct {
    zcal_real s, c, d; /* normalised = (pixel - (c, d)) / s */
} img_norm;

static void make_img_norm(uint32_t width, uint32_t height, img_norm *n)
{
    n->c = ZR(0.5) * ((zcal_real)width - ZR(1));
    n->d = ZR(0.5) * ((zcal_real)height - ZR(1));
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

/* Orthonormal basis of null(C), C = k rows of 6: Q is 6 x (6 - k) row-major. */
static zcal_status null_basis(const zcal_real *C, unsigned k, zcal_real Q[36])
{
    zcal_real A[36], V[36], sv[6];
    unsigned i, j;
    zcal_status st;
    const unsigned m = 6u - k;
    if (k == 0) {
        for (i = 0; i < 36; ++i) {
            Q[i] = (i % 7u == 0u) ? ZR(1) : ZR(0);
        }
        return ZCAL_OK;
    }
    for (i = 0; i < 36; ++i) {
        A[i] = (i < 6u * k) ? C[i] : ZR(0);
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
    *cx = ZR(0.5) * ((zcal_real)width - ZR(1));
    *cy = ZR(0.5) * ((zcal_real)height - ZR(1));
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

/* The fixed values, the principal point normalised. */
static void fixed_values(uint32_t flags, const zcal_camera *guess, uint32_t width,
                         uint32_t height, const img_norm *nn, zcal_real *aspect, zcal_real *u0,
                         zcal_real *v0, zcal_real *cx, zcal_real *cy)
{
    zcal_fixed_values(flags, guess, width, height, aspect, cx, cy);
    *u0 = (*cx - nn->c) / nn->s;
    *v0 = (*cy - nn->d) / nn->s;
}

/* The closed form proper, in normalised coordinates. Returns ZCAL_OK with
 * *ok = 0 when the views do not support it (rank or positive definiteness). */
static zcal_status closed_form(const zcal_real *H, size_t stride, uint32_t n, const img_norm *nn,
                               uint32_t flags, zcal_real aspect, zcal_real u0, zcal_real v0,
                               zcal_camera *cam, int *ok)
{
    zcal_real C[24], Q[36], R[36], V[36], sv[6], b[6], c[6];
    unsigned k = 0, m, i, j;
    uint32_t v;
    zcal_status st;
    const int skew = (flags & ZCAL_FLAG_SKEW) != 0u;
    *ok = 0;
    for (i = 0; i < 24; ++i) {
        C[i] = ZR(0);
    }
    if (!skew) {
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
    m = 6u - k;
    st = null_basis(C, k, Q);
    if (st != ZCAL_OK) {
        return st;
    }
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
    if (m == 1) {
        c[0] = ZR(1);
    } else {
        st = zcal_svd_jacobi(R, m, m, V, sv, 0);
        if (st != ZCAL_OK) {
            return st;
        }
        if (!(sv[m - 2] > ZCAL_TOL_RANK * sv[0])) {
            return ZCAL_OK; /* b not determined: fall back */
        }
        for (j = 0; j < m; ++j) {
            c[j] = V[j * m + (m - 1)];
        }
    }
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
    *ok = b_to_camera(b, cam);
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
    zcal_real a00 = ZR(0), a01 = ZR(0), a11 = ZR(0), g0 = ZR(0), g1 = ZR(0), x, y;
    uint32_t v;
    unsigned r;
    for (v = 0; v < n; ++v) {
        zcal_real Hn[9], P[9];
        unsigned j;
        if (!normalise_h(H + (size_t)v * stride, nn, Hn)) {
            return ZCAL_ERR_DEGENERATE_VIEW;
        }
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
            a00 += ax * ax;
            a01 += ax * ay;
            a11 += ay * ay;
            g0 += ax * rhs;
            g1 += ay * rhs;
        }
    }
    if (fix_aspect) {
        if (!(a11 > ZR(0))) {
            return ZCAL_ERR_PARALLEL_VIEWS;
        }
        y = g1 / a11;
        x = y / (aspect * aspect);
    } else {
        const zcal_real det = a00 * a11 - a01 * a01;
        if (!(det > ZCAL_TOL_RANK * a00 * a11)) {
            return ZCAL_ERR_PARALLEL_VIEWS;
        }
        x = (a11 * g0 - a01 * g1) / det;
        y = (a00 * g1 - a01 * g0) / det;
    }
    if (!(x > ZR(0)) || !(y > ZR(0)) || !zfinite(x) || !zfinite(y)) {
        return ZCAL_ERR_PARALLEL_VIEWS;
    }
    cam->fx = ZR(1) / zsqrt(x);
    cam->fy = ZR(1) / zsqrt(y);
    cam->cx = u0;
    cam->cy = v0;
    cam->skew = ZR(0);
    return ZCAL_OK;
}

zcal_status zcal_zhang_intrinsics_strided(const zcal_real *H, size_t stride, uint32_t n,
                                          uint32_t width, uint32_t height, uint32_t flags,
                                          const zcal_camera *guess, zcal_camera *cam,
                                          zcal_init_kind *kind)
{
    img_norm nn;
    zcal_camera out;
    zcal_real aspect, u0, v0, fcx, fcy;
    zcal_init_kind k = ZCAL_INIT_ZHANG;
    zcal_status st;
    int ok = 0;
    unsigned i;

    make_img_norm(width, height, &nn);
    fixed_values(flags, guess, width, height, &nn, &aspect, &u0, &v0, &fcx, &fcy);
    if (!zcal_aspect_usable(aspect) || !zfinite(u0) || !zfinite(v0)) {
        return ZCAL_ERR_ARG;
    }
    /* Fix-aspect with skew is not linear in b: solve without it, impose it after. */
    st = closed_form(H, stride, n, &nn,
                     ((flags & ZCAL_FLAG_SKEW) != 0u) ? (flags & ~ZCAL_FLAG_FIX_ASPECT) : flags,
                     aspect, u0, v0, &out, &ok);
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
    /* Back to pixels: A = N^-1 (N A). */
    out.fx *= nn.s;
    out.fy *= nn.s;
    out.skew *= nn.s;
    out.cx = out.cx * nn.s + nn.c;
    out.cy = out.cy * nn.s + nn.d;
    for (i = 0; i < 5; ++i) {
        out.dist[i] = ZR(0);
    }
    out.valid_radius = ZR(0);
    if ((flags & ZCAL_FLAG_FIX_PRINCIPAL_POINT) != 0u) {
        out.cx = fcx; /* exact, not the round trip through N */
        out.cy = fcy;
    }
    if ((flags & ZCAL_FLAG_SKEW) == 0u) {
        out.skew = ZR(0);
    }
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
    return zcal_zhang_intrinsics_strided(&H[0][0], 9, n, width, height, flags, guess, cam, kind);
}

zcal_status zcal_zhang_extrinsics(const zcal_camera *cam, const zcal_real H[9], zcal_pose *pose)
{
    zcal_real Ai[9], q[3][3], Q[9], Rm[9], rvec[3], n1, n2, l;
    unsigned i, j;
    zcal_status st;
    if (cam == 0 || H == 0 || pose == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zfinite(cam->fx) || !zfinite(cam->fy) || !zfinite(cam->cx) || !zfinite(cam->cy) ||
        !zfinite(cam->skew) || !zcal_all_finite(H, 9)) {
        return ZCAL_ERR_NONFINITE;
    }
    if (!(cam->fx > ZR(0)) || !(cam->fy > ZR(0))) {
        return ZCAL_ERR_ARG;
    }
    /* A^-1 of [[fx s cx] [0 fy cy] [0 0 1]]. */
    Ai[0] = ZR(1) / cam->fx;
    Ai[1] = -cam->skew / (cam->fx * cam->fy);
    Ai[2] = (cam->skew * cam->cy - cam->cx * cam->fy) / (cam->fx * cam->fy);
    Ai[3] = ZR(0);
    Ai[4] = ZR(1) / cam->fy;
    Ai[5] = -cam->cy / cam->fy;
    Ai[6] = ZR(0);
    Ai[7] = ZR(0);
    Ai[8] = ZR(1);
    for (j = 0; j < 3; ++j) {
        const zcal_real h[3] = {H[0 * 3 + j], H[1 * 3 + j], H[2 * 3 + j]};
        zcal_mat3_vec(Ai, h, q[j]);
    }
    n1 = zsqrt(zcal_dot3(q[0], q[0]));
    n2 = zsqrt(zcal_dot3(q[1], q[1]));
    if (!(n1 > ZR(0)) || !(n2 > ZR(0)) || !zfinite(n1 + n2)) {
        return ZCAL_ERR_DEGENERATE_VIEW;
    }
    l = ZR(2) / (n1 + n2);
    if (q[2][2] < ZR(0)) { /* the board must lie in front of the camera */
        l = -l;
    }
    {
        zcal_real r3[3];
        for (i = 0; i < 3; ++i) {
            q[0][i] *= l;
            q[1][i] *= l;
            q[2][i] *= l;
        }
        zcal_cross3(q[0], q[1], r3);
        for (i = 0; i < 3; ++i) {
            Q[i * 3 + 0] = q[0][i];
            Q[i * 3 + 1] = q[1][i];
            Q[i * 3 + 2] = r3[i];
        }
    }
    st = zcal_nearest_rotation(Q, Rm);
    if (st != ZCAL_OK) {
        return st;
    }
    st = zcal_rotation_to_rvec(Rm, rvec); /* Rm is a rotation by construction */
    if (st != ZCAL_OK) {
        return st;
    }
    if (!zcal_all_finite(q[2], 3)) {
        return ZCAL_ERR_NONFINITE; /* finite but extreme H overflowed */
    }
    for (i = 0; i < 3; ++i) {
        pose->rvec[i] = rvec[i];
        pose->tvec[i] = q[2][i];
    }
    return ZCAL_OK;
}

zcal_status zcal_radial_init(zcal_radial_acc *acc)
{
    if (acc == 0) {
        return ZCAL_ERR_NULL;
    }
    (void)memset(acc, 0, sizeof *acc); /* padding too: the accumulator compares bytewise */
    acc->ata[0] = acc->ata[1] = acc->ata[2] = ZR(0);
    acc->atb[0] = acc->atb[1] = ZR(0);
    acc->cost = ZR(0);
    acc->n = 0;
    return ZCAL_OK;
}

zcal_status zcal_radial_add_point(zcal_radial_acc *acc, const zcal_camera *cam,
                                  const zcal_view_geom *g, zcal_real X, zcal_real Y, zcal_real u,
                                  zcal_real v)
{
    zcal_real Xc[3], x, y, r2, r4, du, dv, eu, ev;
    unsigned i;
    for (i = 0; i < 3; ++i) {
        Xc[i] = g->R[i * 3 + 0] * X + g->R[i * 3 + 1] * Y + g->t[i];
    }
    if (!(Xc[2] > ZR(0))) {
        return zfinite(Xc[2]) ? ZCAL_ERR_BEHIND_CAMERA : ZCAL_ERR_NONFINITE;
    }
    x = Xc[0] / Xc[2];
    y = Xc[1] / Xc[2];
    r2 = x * x + y * y;
    r4 = r2 * r2;
    du = cam->fx * x + cam->skew * y; /* ideal u - u0 */
    dv = cam->fy * y;                 /* ideal v - v0 */
    eu = u - (du + cam->cx);
    ev = v - (dv + cam->cy);
    acc->ata[0] += du * du * r4 + dv * dv * r4;
    acc->ata[1] += du * du * r2 * r4 + dv * dv * r2 * r4;
    acc->ata[2] += du * du * r4 * r4 + dv * dv * r4 * r4;
    acc->atb[0] += du * r2 * eu + dv * r2 * ev;
    acc->atb[1] += du * r4 * eu + dv * r4 * ev;
    acc->cost += eu * eu + ev * ev;
    acc->n += 1u;
    return (zcal_all_finite(acc->ata, 3) && zcal_all_finite(acc->atb, 2) && zfinite(acc->cost))
               ? ZCAL_OK
               : ZCAL_ERR_NONFINITE;
}

zcal_status zcal_radial_add(zcal_radial_acc *acc, const zcal_camera *cam, const zcal_pose *pose,
                            const zcal_point2 *board, const zcal_point2 *image, uint32_t n)
{
    zcal_view_geom g;
    zcal_radial_acc tmp;
    zcal_status st;
    uint32_t i;
    if (acc == 0 || cam == 0 || pose == 0 || board == 0 || image == 0) {
        return ZCAL_ERR_NULL;
    }
    if (!zfinite(cam->fx) || !zfinite(cam->fy) || !zfinite(cam->cx) || !zfinite(cam->cy) ||
        !zfinite(cam->skew)) {
        return ZCAL_ERR_NONFINITE;
    }
    st = zcal_view_geom_init(pose, &g, 0);
    if (st != ZCAL_OK) {
        return st;
    }
    (void)memcpy(&tmp, acc, sizeof tmp); /* the accumulator changes only if the whole view is good */
    for (i = 0; i < n; ++i) {
        if (!zfinite(board[i].x) || !zfinite(board[i].y) || !zfinite(image[i].x) ||
            !zfinite(image[i].y)) {
            return ZCAL_ERR_NONFINITE;
        }
        st = zcal_radial_add_point(&tmp, cam, &g, board[i].x, board[i].y, image[i].x, image[i].y);
        if (st != ZCAL_OK) {
            return st;
        }
    }
    (void)memcpy(acc, &tmp, sizeof tmp); /* bytewise: padding included */
    return ZCAL_OK;
}

zcal_status zcal_radial_solve(const zcal_radial_acc *acc, uint32_t nk, zcal_real k[2])
{
    if (acc == 0 || k == 0) {
        return ZCAL_ERR_NULL;
    }
    if (nk != 1u && nk != 2u) {
        return ZCAL_ERR_ARG;
    }
    if (nk == 1u) {
        if (!(acc->ata[0] > ZR(0))) {
            return ZCAL_ERR_SINGULAR;
        }
        k[0] = acc->atb[0] / acc->ata[0];
    } else {
        const zcal_real det = acc->ata[0] * acc->ata[2] - acc->ata[1] * acc->ata[1];
        zcal_real k1, k2;
        if (!(det > ZCAL_TOL_RANK * acc->ata[0] * acc->ata[2])) {
            return ZCAL_ERR_SINGULAR;
        }
        k1 = (acc->ata[2] * acc->atb[0] - acc->ata[1] * acc->atb[1]) / det;
        k2 = (acc->ata[0] * acc->atb[1] - acc->ata[1] * acc->atb[0]) / det;
        if (!zfinite(k1) || !zfinite(k2)) {
            return ZCAL_ERR_SINGULAR;
        }
        k[0] = k1;
        k[1] = k2;
    }
    return zfinite(k[0]) ? ZCAL_OK : ZCAL_ERR_SINGULAR;
}
