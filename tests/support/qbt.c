/* The operation table for tests and benchmarks: public calls, long-double oracles, bounds
 * and input generators (qbt.h). */
#include "qbt.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- backends ------------------------------------------------------------------------ */

int qbt_backends(qb_backend *out, int cpu_only)
{
    int n = 0;
    for (int b = QB_BACKEND_SCALAR; b < QB_BACKEND_COUNT; b++)
        if (!cpu_only || b != QB_BACKEND_OPENCL) out[n++] = (qb_backend)b;
    return n;
}

/* ---- random numbers ------------------------------------------------------------------ */

uint64_t qbt_next(uint64_t *s)
{
    uint64_t x = *s ? *s : 0x9E3779B97F4A7C15ull;
    x ^= x >> 12, x ^= x << 25, x ^= x >> 27;
    *s = x;
    return x * 2685821657736338717ull;
}

double qbt_uniform(uint64_t *s) { return (double)(qbt_next(s) >> 11) * (1.0 / 9007199254740992.0); }

static double urange(uint64_t *s, double lo, double hi) { return lo + (hi - lo) * qbt_uniform(s); }

/* uniform on S^3 by rejection from the cube */
void qbt_random_quat(uint64_t *s, double q[4])
{
    double n;
    do {
        n = 0;
        for (int i = 0; i < 4; i++) q[i] = urange(s, -1, 1), n += q[i] * q[i];
    } while (n > 1 || n < 1e-4);
    n = sqrt(n);
    for (int i = 0; i < 4; i++) q[i] /= n;
}

static void random_dir(uint64_t *s, double v[3])
{
    double n;
    do {
        n = 0;
        for (int i = 0; i < 3; i++) v[i] = urange(s, -1, 1), n += v[i] * v[i];
    } while (n > 1 || n < 1e-4);
    n = sqrt(n);
    for (int i = 0; i < 3; i++) v[i] /= n;
}

static void to_float(const double *d, float *f, int k)
{
    for (int i = 0; i < k; i++) f[i] = (float)d[i];
}

/* ---- long-double quaternion helpers ---------------------------------------------------- */

typedef long double ld;

static void unitl(const float *q, ld *u)
{
    ld n = sqrtl((ld)q[0] * q[0] + (ld)q[1] * q[1] + (ld)q[2] * q[2] + (ld)q[3] * q[3]);
    for (int i = 0; i < 4; i++) u[i] = q[i] / n;
}

static void qmull(const ld *a, const ld *b, ld *r)
{
    ld x = a[3] * b[0] + b[3] * a[0] + a[1] * b[2] - a[2] * b[1];
    ld y = a[3] * b[1] + b[3] * a[1] + a[2] * b[0] - a[0] * b[2];
    ld z = a[3] * b[2] + b[3] * a[2] + a[0] * b[1] - a[1] * b[0];
    ld w = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
    r[0] = x, r[1] = y, r[2] = z, r[3] = w;
}

static void mat_of_quatl(const ld *q, ld *m)
{
    ld x = q[0], y = q[1], z = q[2], w = q[3];
    m[0] = 1 - 2 * (y * y + z * z), m[1] = 2 * (x * y - w * z), m[2] = 2 * (x * z + w * y);
    m[3] = 2 * (x * y + w * z), m[4] = 1 - 2 * (x * x + z * z), m[5] = 2 * (y * z - w * x);
    m[6] = 2 * (x * z - w * y), m[7] = 2 * (y * z + w * x), m[8] = 1 - 2 * (x * x + y * y);
}

static ld sincl(ld x) { return fabsl(x) < 1e-6L ? 1 - x * x / 6 : sinl(x) / x; }

/* ---- oracles: independent of src/ref (other formulas, long double) -------------------- */

/* Lie-group route: slerp = q0 (q0^-1 q1)^t, the power through the axis-angle of q0^-1 q1. */
static void oracle_slerp_q(const float *in, int flip, ld *out)
{
    ld a[4], b[4], ac[4], r[4], e[4];
    unitl(in, a);
    unitl(in + 4, b);
    ld t = in[8];
    ld d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    if ((d < 0) != (flip != 0))
        for (int i = 0; i < 4; i++) b[i] = -b[i];
    ac[0] = -a[0], ac[1] = -a[1], ac[2] = -a[2], ac[3] = a[3];
    qmull(ac, b, r);
    ld vn = sqrtl(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    ld phi = atan2l(vn, r[3]);
    ld k = vn > 0 ? phi / vn : 1 / r[3]; /* phi / |v|, the limit at |v| = 0 */
    ld s = t * k * sincl(t * phi);
    e[0] = s * r[0], e[1] = s * r[1], e[2] = s * r[2], e[3] = cosl(t * phi);
    qmull(a, e, out);
}
static void oracle_slerp(const float *in, ld *out) { oracle_slerp_q(in, 0, out); }

static void oracle_nlerp_q(const float *in, int flip, ld *out)
{
    ld a[4], b[4];
    unitl(in, a);
    unitl(in + 4, b);
    ld t = in[8], d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    ld sg = ((d < 0) != (flip != 0)) ? -1 : 1, n = 0;
    for (int i = 0; i < 4; i++) out[i] = (1 - t) * a[i] + t * sg * b[i], n += out[i] * out[i];
    n = sqrtl(n);
    for (int i = 0; i < 4; i++) out[i] /= n;
}
static void oracle_nlerp(const float *in, ld *out) { oracle_nlerp_q(in, 0, out); }

/* R(q) p with the matrix of q / |q| */
static void oracle_rotate(const float *in, ld *out)
{
    ld q[4], m[9];
    unitl(in, q);
    mat_of_quatl(q, m);
    for (int r = 0; r < 3; r++) out[r] = m[3 * r] * in[4] + m[3 * r + 1] * in[5] + m[3 * r + 2] * in[6];
}

static void oracle_quat_mul(const float *in, ld *out)
{
    ld a[4], b[4];
    for (int i = 0; i < 4; i++) a[i] = in[i], b[i] = in[4 + i];
    qmull(a, b, out);
}

static void oracle_quat_to_mat3(const float *in, ld *out)
{
    ld q[4];
    unitl(in, q);
    mat_of_quatl(q, out);
}

/* the unit quaternion whose matrix is nearest (for the inputs used: R of a unit q, rounded)
 * by Shepperd's pivot in long double; sign fixed later (sign_free) */
static void oracle_mat3_to_quat(const float *in, ld *out)
{
    ld m[9], q[4];
    for (int i = 0; i < 9; i++) m[i] = in[i];
    ld c[4] = {1 + m[0] - m[4] - m[8], 1 - m[0] + m[4] - m[8], 1 - m[0] - m[4] + m[8], 1 + m[0] + m[4] + m[8]};
    int p = 0;
    for (int i = 1; i < 4; i++)
        if (c[i] > c[p]) p = i;
    ld r = 0.5L * sqrtl(c[p]), s = 0.25L / r;
    ld dx = m[7] - m[5], dy = m[2] - m[6], dz = m[3] - m[1];
    ld sxy = m[1] + m[3], sxz = m[2] + m[6], syz = m[5] + m[7];
    switch (p) {
    case 0: q[0] = r, q[1] = sxy * s, q[2] = sxz * s, q[3] = dx * s; break;
    case 1: q[1] = r, q[0] = sxy * s, q[2] = syz * s, q[3] = dy * s; break;
    case 2: q[2] = r, q[0] = sxz * s, q[1] = syz * s, q[3] = dz * s; break;
    default: q[3] = r, q[0] = dx * s, q[1] = dy * s, q[2] = dz * s; break;
    }
    ld n = sqrtl(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int i = 0; i < 4; i++) out[i] = q[i] / n;
}

static void oracle_axis_angle(const float *in, ld *out)
{
    ld n = sqrtl((ld)in[0] * in[0] + (ld)in[1] * in[1] + (ld)in[2] * in[2]);
    ld h = (ld)in[3] / 2, s = sinl(h) / n;
    out[0] = in[0] * s, out[1] = in[1] * s, out[2] = in[2] * s, out[3] = cosl(h);
}

static void oracle_normalize(const float *in, ld *out) { unitl(in, out); }

static void oracle_conjugate(const float *in, ld *out)
{
    out[0] = -(ld)in[0], out[1] = -(ld)in[1], out[2] = -(ld)in[2], out[3] = in[3];
}

/* log: the axis-angle of q / |q| on the w >= 0 side, angle = 2 atan2(|v|, |w|) in [0, pi]
 * (at |v| = 0 the limit 2 v / w) */
static void oracle_log(const float *in, ld *out)
{
    ld q[4];
    unitl(in, q);
    if (q[3] < 0)
        for (int i = 0; i < 4; i++) q[i] = -q[i];
    ld vn = sqrtl(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    ld f = vn > 0 ? 2 * atan2l(vn, q[3]) / vn : 2 / q[3];
    for (int i = 0; i < 3; i++) out[i] = f * q[i];
}

/* exp: (sin(a/2) r / a, cos(a/2)), a = |r| (at a = 0: (r/2, 1)) */
static void oracle_exp(const float *in, ld *out)
{
    ld a = sqrtl((ld)in[0] * in[0] + (ld)in[1] * in[1] + (ld)in[2] * in[2]);
    ld f = a > 0 ? sinl(a / 2) / a : 0.5L;
    for (int i = 0; i < 3; i++) out[i] = f * in[i];
    out[3] = cosl(a / 2);
}

/* ---- Euler angles: products of elementary rotations, angles back through the matrix ----- */

/* a sequence as scipy reads it: axes 0..2 in the order given, intrinsic when upper case */
typedef struct {
    int ax[3];
    int intrinsic, proper;
} eseq;

static eseq seq_parse(const char *s)
{
    eseq e;
    e.intrinsic = s[0] >= 'X' && s[0] <= 'Z';
    for (int n = 0; n < 3; n++) e.ax[n] = (s[n] | 0x20) - 'x';
    e.proper = e.ax[0] == e.ax[2];
    return e;
}

/* the rotation by angle t about axis a: (sin(t/2) e_a, cos(t/2)), from (sin, cos)(t/2) */
static void elem_quatl(int a, ld sh, ld ch, ld *q)
{
    q[0] = q[1] = q[2] = 0, q[a] = sh, q[3] = ch;
}

/* q of angles (first, second, third) of sequence e: extrinsic q_c(g) q_b(b) q_a(a),
 * intrinsic q_A(a) q_B(b) q_C(g); el[n] are the elementary quaternions */
static void euler_compose(const eseq *e, ld el[3][4], ld *q)
{
    ld r[4] = {0, 0, 0, 1}, t[4];
    for (int n = 0; n < 3; n++) {
        if (e->intrinsic) qmull(r, el[n], t);
        else qmull(el[n], r, t);
        memcpy(r, t, sizeof t);
    }
    memcpy(q, r, sizeof r);
}

static void euler_quatl(const eseq *e, const ld *ang, ld *q)
{
    ld el[3][4];
    for (int n = 0; n < 3; n++) elem_quatl(e->ax[n], sinl(ang[n] / 2), cosl(ang[n] / 2), el[n]);
    euler_compose(e, el, q);
}

static void oracle_from_euler(const char *seq, const float *in, ld *out)
{
    eseq e = seq_parse(seq);
    ld ang[3] = {in[0], in[1], in[2]};
    euler_quatl(&e, ang, out);
}

/* R(q / |q|) in the homogeneous form (products of floats are exact in long double, and the
 * diagonal's pairs are summed before their difference: a gimbal-lock quaternion whose
 * components are equal in magnitude gives exact zeros) */
static void mat_homl(const float *qf, ld m[3][3])
{
    ld x = qf[0], y = qf[1], z = qf[2], w = qf[3];
    ld n2 = (x * x + y * y) + (z * z + w * w);
    m[0][0] = ((w * w + x * x) - (y * y + z * z)) / n2;
    m[1][1] = ((w * w + y * y) - (x * x + z * z)) / n2;
    m[2][2] = ((w * w + z * z) - (x * x + y * y)) / n2;
    m[0][1] = 2 * (x * y - w * z) / n2, m[1][0] = 2 * (x * y + w * z) / n2;
    m[0][2] = 2 * (x * z + w * y) / n2, m[2][0] = 2 * (x * z - w * y) / n2;
    m[1][2] = 2 * (y * z - w * x) / n2, m[2][1] = 2 * (y * z + w * x) / n2;
}

/* the angle of a rotation about axis a from its matrix */
static ld axis_anglel(ld m[3][3], int a)
{
    int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
    return atan2l(m[a2][a1], m[a1][a1]);
}

/* the rotation matrix of angle t about axis a */
static void elem_matl(int a, ld t, ld m[3][3])
{
    int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
    memset(m, 0, 9 * sizeof(ld));
    m[a][a] = 1, m[a1][a1] = m[a2][a2] = cosl(t), m[a1][a2] = -sinl(t), m[a2][a1] = sinl(t);
}

static void matmull(ld a[3][3], ld b[3][3], ld r[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
}

static ld levi_civita(int i, int j, int k) { return (ld)((i - j) * (j - k) * (k - i) / 2); }

/*
 * The angles of q by the classical matrix formulas (not Bernardes-Viollet), in long double:
 * the sequence as intrinsic axes (i, j, k) (an extrinsic one reversed, its angles reversed),
 * R = R_i(t1) R_j(t2) R_k(t3); Tait-Bryan: t2 = atan2(s R_ik, |(R_ii, R_ij)|), t1 =
 * atan2(-s R_jk, R_kk), t3 = atan2(-s R_ij, R_ii); proper (k the remaining axis): t2 =
 * atan2(|(R_ij, R_ik)|, R_ii), t1 = atan2(R_ji, -s R_ki), t3 = atan2(R_ij, s R_ik); s =
 * eps_ijk. At gimbal lock (t2 within 1e-7 of its end) scipy's convention: the third angle (of
 * the sequence as given) is 0 and the first the one rotation left, read from R with the
 * middle rotation taken off.
 */
static void oracle_to_euler(const char *seq, const float *in, ld *out)
{
    eseq e = seq_parse(seq);
    int ax[3];
    for (int n = 0; n < 3; n++) ax[n] = e.intrinsic ? e.ax[n] : e.ax[2 - n];
    int i = ax[0], j = ax[1], k = e.proper ? 3 - i - j : ax[2];
    ld m[3][3], s = levi_civita(i, j, k), t1, t2, t3;
    const ld pi = 3.14159265358979323846264338327950288L;
    mat_homl(in, m);
    int lock;
    if (e.proper) {
        t2 = atan2l(hypotl(m[i][j], m[i][k]), m[i][i]);
        t1 = atan2l(m[j][i], -s * m[k][i]);
        t3 = atan2l(m[i][j], s * m[i][k]);
        lock = t2 < 1e-7L || t2 > pi - 1e-7L;
    } else {
        t2 = atan2l(s * m[i][k], hypotl(m[i][i], m[i][j]));
        t1 = atan2l(-s * m[j][k], m[k][k]);
        t3 = atan2l(-s * m[i][j], m[i][i]);
        lock = fabsl(fabsl(t2) - pi / 2) < 1e-7L;
    }
    if (lock) {
        ld mj[3][3], mt[3][3], r[3][3];
        elem_matl(j, t2, mj);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) mt[a][b] = mj[b][a];
        if (e.intrinsic) { /* R R_j(t2)^T = R_i(t1), t3 = 0 */
            matmull(m, mt, r);
            t1 = axis_anglel(r, i), t3 = 0;
        } else { /* (t1, t2, t3) are (third, second, first): R_j(t2)^T R = R_k'(t3), t1 = 0 */
            matmull(mt, m, r);
            t3 = axis_anglel(r, ax[2]), t1 = 0;
        }
    }
    out[0] = e.intrinsic ? t1 : t3, out[1] = t2, out[2] = e.intrinsic ? t3 : t1;
}

/* ---- generators ------------------------------------------------------------------------ */

/* q1 = q0 (rotation by `angle` about a random axis), in double */
static void near_rotation(uint64_t *s, const double *q0, double angle, double *q1)
{
    double n[3];
    random_dir(s, n);
    double h = angle / 2, e[4] = {n[0] * sin(h), n[1] * sin(h), n[2] * sin(h), cos(h)};
    ld a[4] = {q0[0], q0[1], q0[2], q0[3]}, b[4] = {e[0], e[1], e[2], e[3]}, r[4];
    qmull(a, b, r);
    for (int i = 0; i < 4; i++) q1[i] = (double)r[i];
}

enum { C_UNIFORM, C_IDENTICAL, C_OPPOSITE, C_NEAR_ID, C_NEAR_OPP, C_DOT0, C_T_ENDS };

static void gen_interp(int cls, int extrap, uint64_t *s, float *in)
{
    double q0[4], q1[4];
    qbt_random_quat(s, q0);
    switch (cls) {
    case C_IDENTICAL: memcpy(q1, q0, sizeof q1); break;
    case C_OPPOSITE: for (int i = 0; i < 4; i++) q1[i] = -q0[i]; break;
    case C_NEAR_ID:
    case C_NEAR_OPP:
        near_rotation(s, q0, pow(10, urange(s, -7, -2)), q1);
        if (cls == C_NEAR_OPP)
            for (int i = 0; i < 4; i++) q1[i] = -q1[i];
        break;
    case C_DOT0: {
        double v[4], d = 0, n = 0, eps = pow(10, urange(s, -8, -3)) * (qbt_next(s) & 1 ? 1 : -1);
        qbt_random_quat(s, v);
        for (int i = 0; i < 4; i++) d += v[i] * q0[i];
        for (int i = 0; i < 4; i++) v[i] -= d * q0[i], n += v[i] * v[i];
        n = sqrt(n);
        for (int i = 0; i < 4; i++) q1[i] = v[i] / n * sqrt(1 - eps * eps) + eps * q0[i];
        break;
    }
    default: qbt_random_quat(s, q1); break;
    }
    to_float(q0, in, 4);
    to_float(q1, in + 4, 4);
    if (cls == C_T_ENDS) in[8] = (float)(qbt_next(s) & 1);
    else in[8] = extrap ? (float)urange(s, -1, 2) : (float)qbt_uniform(s);
}

static void gen_rotate(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double q[4], p[3];
    qbt_random_quat(s, q);
    if (cls == 1) q[0] = q[1] = q[2] = 0, q[3] = 1;
    if (cls == 2) { /* half turn: w = 0 */
        double v[3];
        random_dir(s, v);
        q[0] = v[0], q[1] = v[1], q[2] = v[2], q[3] = 0;
    }
    random_dir(s, p);
    double r = pow(10, urange(s, -3, 3));
    for (int i = 0; i < 3; i++) p[i] *= r;
    to_float(q, in, 4);
    to_float(p, in + 4, 3);
}

static void gen_quat_mul(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double a[4], b[4];
    qbt_random_quat(s, a);
    qbt_random_quat(s, b);
    if (cls == 1) b[0] = b[1] = b[2] = 0, b[3] = 1;
    if (cls == 2) b[0] = -a[0], b[1] = -a[1], b[2] = -a[2], b[3] = a[3];
    to_float(a, in, 4);
    to_float(b, in + 4, 4);
}

/* quaternions with structure: 0 uniform, 1 identity, 2 half turns, 3 coordinate-axis half
 * turns, 4 near half turns (w ~ 1e-4) */
static void special_quat(int cls, uint64_t *s, double *q)
{
    qbt_random_quat(s, q);
    if (cls == 1) q[0] = q[1] = q[2] = 0, q[3] = 1;
    if (cls == 2 || cls == 4) {
        double v[3], w = cls == 4 ? pow(10, urange(s, -6, -2)) : 0;
        random_dir(s, v);
        for (int i = 0; i < 3; i++) q[i] = v[i] * sqrt(1 - w * w);
        q[3] = w;
    }
    if (cls == 3) {
        int a = (int)(qbt_next(s) % 3);
        q[0] = q[1] = q[2] = q[3] = 0;
        q[a] = 1;
    }
}

static void gen_quat_to_mat3(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double q[4];
    special_quat(cls, s, q);
    to_float(q, in, 4);
}

static void gen_mat3_to_quat(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double q[4];
    special_quat(cls, s, q);
    ld ql[4] = {q[0], q[1], q[2], q[3]}, m[9];
    mat_of_quatl(ql, m);
    for (int i = 0; i < 9; i++) in[i] = (float)m[i];
}

static void gen_axis_angle(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double v[3];
    random_dir(s, v);
    double r = pow(10, urange(s, -3, 3));
    for (int i = 0; i < 3; i++) in[i] = (float)(v[i] * r);
    in[3] = cls == 1 ? (float)urange(s, -1e4, 1e4) : cls == 2 ? 0.0f : (float)urange(s, -4 * M_PI, 4 * M_PI);
}

static void gen_normalize(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double q[4];
    qbt_random_quat(s, q);
    double r = cls == 0 ? 1 + urange(s, -1e-3, 1e-3) : pow(10, urange(s, -15, 15));
    for (int i = 0; i < 4; i++) in[i] = (float)(q[i] * r);
}

static void gen_conjugate(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double q[4];
    qbt_random_quat(s, q);
    /* any-scale: 1e-40 (subnormal) to 1e38 */
    double r = cls == 0 ? 1 : pow(10, urange(s, -40, 38));
    for (int i = 0; i < 4; i++) in[i] = (float)(q[i] * r);
}

/* the unit quaternion of a rotation by `angle` about a random axis */
static void axis_quat(uint64_t *s, double angle, double *q)
{
    double v[3];
    random_dir(s, v);
    for (int i = 0; i < 3; i++) q[i] = v[i] * sin(angle / 2);
    q[3] = cos(angle / 2);
}

/* (unit inputs only, as every class of the table: test_stress runs them with the input checks
 * on; log's non-unit inputs are tests/test_euler.c's) */
enum { L_UNIFORM, L_NEAR_ID, L_IDENTITY, L_NEAR_PI, L_W_NEG, L_HALF_TURN };

static void gen_log(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double q[4];
    qbt_random_quat(s, q);
    int flip = 0;
    switch (cls) {
    case L_NEAR_ID: /* below ~7e-4, w rounds to 1 */
        axis_quat(s, pow(10, urange(s, -7, -2)), q);
        break;
    case L_IDENTITY: q[0] = q[1] = q[2] = 0, q[3] = 1, flip = qbt_next(s) & 1; break;
    case L_NEAR_PI: axis_quat(s, M_PI - pow(10, urange(s, -6, -3)), q), flip = qbt_next(s) & 1; break;
    case L_W_NEG: flip = q[3] > 0; break;
    case L_HALF_TURN: { /* w = +0 or -0 */
        double v[3];
        random_dir(s, v);
        for (int i = 0; i < 3; i++) q[i] = v[i];
        q[3] = qbt_next(s) & 1 ? -0.0 : 0.0;
        break;
    }
    default: break;
    }
    if (flip)
        for (int i = 0; i < 4; i++) q[i] = -q[i];
    to_float(q, in, 4);
}

static void gen_exp(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double v[3], r;
    random_dir(s, v);
    switch (cls) {
    case 1: r = qbt_next(s) % 8 ? pow(10, urange(s, -8, -3)) : 0; break; /* tiny, 1 in 8 zero */
    case 2: r = urange(s, M_PI, 100); break;                              /* large */
    case 3: r = pow(10, urange(s, 2, log10(25000.0))); break;             /* huge, to the limit */
    default: r = urange(s, 0, M_PI); break;                               /* |r| <= pi */
    }
    for (int i = 0; i < 3; i++) in[i] = (float)(v[i] * r);
}

/* the middle angle at gimbal lock: proper 0 or pi, Tait-Bryan -pi/2 or pi/2 (hi picks) */
static double lock_angle(const eseq *e, int hi)
{
    return e->proper ? (hi ? M_PI : 0) : (hi ? M_PI_2 : -M_PI_2);
}

enum { F_UNIFORM, F_LOCK, F_SMALL, F_LARGE };        /* from_euler's classes */
enum { T_UNIFORM, T_LOCK, T_NEAR_LOCK, T_AXIS };     /* to_euler's */

/* from_euler: uniform angles in [-pi, pi]; the middle at a lock value; small angles (1 in 4
 * exactly 0); large ones, 1 to 25000 in magnitude */
static void gen_from_euler(const char *seq, int cls, uint64_t *s, float *in)
{
    eseq e = seq_parse(seq);
    for (int n = 0; n < 3; n++) {
        double a;
        switch (cls) {
        case F_SMALL: a = qbt_next(s) % 4 ? pow(10, urange(s, -8, -2)) : 0; break;
        case F_LARGE: a = pow(10, urange(s, 0, log10(25000.0))); break;
        default: a = urange(s, 0, M_PI); break;
        }
        in[n] = (float)(qbt_next(s) & 1 ? -a : a);
    }
    if (cls == F_LOCK) in[1] = (float)lock_angle(&e, (int)(qbt_next(s) & 1));
}

/* to_euler: uniform rotations; rotations at gimbal lock, built from the angles with the
 * middle's sine and cosine exact (0, +-1 or the same +-sqrt(1/2)), so that the rounded
 * quaternion keeps the lock's exact zeros; near the lock (the middle 1e-5 to 1e-3 inside
 * its end); rotations about one coordinate axis (identity, quarter and half turns exact).
 * Either sign of q. */
static void gen_to_euler(const char *seq, int cls, uint64_t *s, float *in)
{
    eseq e = seq_parse(seq);
    double q[4];
    qbt_random_quat(s, q);
    if (cls == T_LOCK || cls == T_NEAR_LOCK) {
        int hi = (int)(qbt_next(s) & 1);
        ld el[3][4], r[4];
        for (int n = 0; n < 3; n += 2) {
            ld a = urange(s, -M_PI, M_PI);
            elem_quatl(e.ax[n], sinl(a / 2), cosl(a / 2), el[n]);
        }
        if (cls == T_LOCK) {
            const ld h = 0.707106781186547524400844362104849039L;
            ld sh = e.proper ? hi : (hi ? h : -h), ch = e.proper ? !hi : h;
            elem_quatl(e.ax[1], sh, ch, el[1]);
        } else {
            ld d = pow(10, urange(s, -5, -3)), b = lock_angle(&e, hi);
            b = b > 0 ? b - d : b + d;
            elem_quatl(e.ax[1], sinl(b / 2), cosl(b / 2), el[1]);
        }
        euler_compose(&e, el, r);
        for (int i = 0; i < 4; i++) q[i] = (double)r[i];
    } else if (cls == T_AXIS) {
        static const double sc[][2] = {{0, 1}, {1, 0}, {M_SQRT1_2, M_SQRT1_2}, {-M_SQRT1_2, M_SQRT1_2}};
        int a = (int)(qbt_next(s) % 3), kind = (int)(qbt_next(s) % 5);
        q[0] = q[1] = q[2] = 0;
        if (kind < 4) q[a] = sc[kind][0], q[3] = sc[kind][1];
        else {
            double t = urange(s, -M_PI, M_PI);
            q[a] = sin(t / 2), q[3] = cos(t / 2);
        }
    }
    if (qbt_next(s) & 1)
        for (int i = 0; i < 4; i++) q[i] = -q[i];
    to_float(q, in, 4);
}

/* ---- calls through the public API -------------------------------------------------------- */

#define CQ(p, k) ((qb_const_quat_soa){p[k], p[k + 1], p[k + 2], p[k + 3]})
#define OQ(p, k) ((qb_quat_soa){p[k], p[k + 1], p[k + 2], p[k + 3]})

static qb_status call_slerp(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_slerp(c, CQ(i, 0), CQ(i, 4), i[8], OQ(o, 0), n);
}
static qb_status call_nlerp(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_nlerp(c, CQ(i, 0), CQ(i, 4), i[8], OQ(o, 0), n);
}
static qb_status call_rotate(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_rotate(c, CQ(i, 0), (qb_const_vec3_soa){i[4], i[5], i[6]},
                     (qb_vec3_soa){o[0], o[1], o[2]}, n);
}
static qb_status call_quat_mul(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_quat_mul(c, CQ(i, 0), CQ(i, 4), OQ(o, 0), n);
}
static qb_status call_quat_to_mat3(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    qb_mat3_soa m;
    for (int k = 0; k < 9; k++) m.m[k] = o[k];
    return qb_quat_to_mat3(c, CQ(i, 0), m, n);
}
static qb_status call_mat3_to_quat(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    qb_const_mat3_soa m;
    for (int k = 0; k < 9; k++) m.m[k] = i[k];
    return qb_mat3_to_quat(c, m, OQ(o, 0), n);
}
static qb_status call_axis_angle(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_axis_angle_to_quat(c, (qb_const_vec3_soa){i[0], i[1], i[2]}, i[3], OQ(o, 0), n);
}
static qb_status call_normalize(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_quat_normalize(c, CQ(i, 0), OQ(o, 0), n);
}
static qb_status call_slerp_aos(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_slerp_aos(c, i[0], i[1], i[2], o[0], n);
}
static qb_status call_nlerp_aos(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_nlerp_aos(c, i[0], i[1], i[2], o[0], n);
}
static qb_status call_rotate_aos(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_rotate_aos(c, i[0], i[1], o[0], n);
}

static qb_status call_conjugate(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_quat_conjugate(c, CQ(i, 0), OQ(o, 0), n);
}
static qb_status call_log(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_quat_log(c, CQ(i, 0), (qb_vec3_soa){o[0], o[1], o[2]}, n);
}
static qb_status call_exp(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_quat_exp(c, (qb_const_vec3_soa){i[0], i[1], i[2]}, OQ(o, 0), n);
}
static qb_status call_interp_lie(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_quat_interp_lie(c, CQ(i, 0), CQ(i, 4), i[8], OQ(o, 0), n);
}

/* one row a sequence: the call, the oracle and the generator with the sequence bound in */
#define FROM_EULER_FNS(tag, seq)                                                                     \
    static qb_status call_from_##tag(qb_context *c, const float *const *i, float *const *o, size_t n) \
    {                                                                                                \
        return qb_quat_from_euler(c, seq, (qb_const_vec3_soa){i[0], i[1], i[2]}, OQ(o, 0), n);       \
    }                                                                                                \
    static void oracle_from_##tag(const float *in, ld *out) { oracle_from_euler(seq, in, out); }     \
    static void gen_from_##tag(int cls, int extrap, uint64_t *s, float *in)                          \
    {                                                                                                \
        (void)extrap;                                                                                \
        gen_from_euler(seq, cls, s, in);                                                             \
    }
#define TO_EULER_FNS(tag, seq)                                                                       \
    static qb_status call_to_##tag(qb_context *c, const float *const *i, float *const *o, size_t n)   \
    {                                                                                                \
        return qb_quat_to_euler(c, seq, CQ(i, 0), (qb_vec3_soa){o[0], o[1], o[2]}, n);               \
    }                                                                                                \
    static void oracle_to_##tag(const float *in, ld *out) { oracle_to_euler(seq, in, out); }         \
    static void gen_to_##tag(int cls, int extrap, uint64_t *s, float *in)                            \
    {                                                                                                \
        (void)extrap;                                                                                \
        gen_to_euler(seq, cls, s, in);                                                               \
    }
/* from_euler: the four kernel instances (Tait-Bryan/proper x the sign of the axis permutation:
 * src/euler_seq.c), intrinsic and extrinsic */
FROM_EULER_FNS(ZYX, "ZYX") FROM_EULER_FNS(xzy, "xzy") FROM_EULER_FNS(zxz, "zxz") FROM_EULER_FNS(XZX, "XZX")
/* to_euler: the eight (those x extrinsic/intrinsic) */
TO_EULER_FNS(ZYX, "ZYX") TO_EULER_FNS(XYZ, "XYZ") TO_EULER_FNS(xyz, "xyz") TO_EULER_FNS(xzy, "xzy")
TO_EULER_FNS(zxz, "zxz") TO_EULER_FNS(xzx, "xzx") TO_EULER_FNS(XYX, "XYX") TO_EULER_FNS(ZYZ, "ZYZ")

#define ONES9 {1, 1, 1, 1, 1, 1, 1, 1, 1}
/* test_only, scale_by_r, err_mode, seq of the rows that need none */
#define PLAIN 0, 0, QBT_ERR_COMPONENTS, NULL
#define INTERP_CLASSES 7, {"uniform", "identical", "opposite", "near-identical", "near-opposite", "dot~0", "t-ends"}

/* bounds of the rotation-vector and Euler rows, about 1.5x the largest error measured over
 * 10^6 elements a class on scalar, sse41, avx2 and opencl (accuracy_sweep; docs/accuracy.md) */
#define B_LOG 8e-7   /* relative below |r| = 1 (QBT_ERR_LOG); measured 5.4e-7 (near-pi) */
#define B_EXP 4e-7   /* scale_by_r; measured 8.2e-8, the norm 2.0e-7 */
#define B_LIE 1e-6   /* measured 7.4e-7 (dot~0, t in [-1, 2]; 3.4e-7 with t in [0, 1]) */
#define B_FROM 4e-7  /* scale_by_r; measured 1.9e-7, the norm 2.7e-7 */
#define B_TO 7e-7    /* QBT_ERR_TO_EULER; measured 4.7e-7 (near-lock, sse41) */
#define FROM_ROW(name, tag, only)                                                                  \
    {name, 3, 4, ONES9, ONES9, 3, 4, 0, 0, 1, 0, 0, {B_FROM, B_FROM}, call_from_##tag, oracle_from_##tag, \
     gen_from_##tag, 4, {"uniform", "lock", "small", "large"}, 28, .test_only = only, .scale_by_r = 1,     \
     .seq = #tag}
#define TO_ROW(name, tag, only)                                                                    \
    {name, 4, 3, ONES9, ONES9, 4, 3, 0, 0, 0, 0, 0, {B_TO, B_TO}, call_to_##tag, oracle_to_##tag,        \
     gen_to_##tag, 4, {"uniform", "lock", "near-lock", "axis"}, 28, .test_only = only,                   \
     .err_mode = QBT_ERR_TO_EULER, .seq = #tag}

const qbt_op qbt_ops[] = {
    {"slerp", 9, 4, ONES9, ONES9, 9, 4, 1, 1, 1, 0, 0, {3e-7, 1e-6}, call_slerp, oracle_slerp, gen_interp, INTERP_CLASSES, 52, PLAIN},
    {"nlerp", 9, 4, ONES9, ONES9, 9, 4, 0, 1, 1, 0, 0, {3e-7, 3e-7}, call_nlerp, oracle_nlerp, gen_interp, INTERP_CLASSES, 52, PLAIN},
    {"rotate", 7, 3, ONES9, ONES9, 7, 3, 0, 0, 0, 0, 1, {5e-7, 5e-7}, call_rotate, oracle_rotate, gen_rotate, 3, {"uniform", "identity", "half-turn"}, 40, PLAIN},
    {"quat_mul", 8, 4, ONES9, ONES9, 8, 4, 0, 0, 0, 0, 0, {3e-7, 3e-7}, call_quat_mul, oracle_quat_mul, gen_quat_mul, 3, {"uniform", "identity", "inverse"}, 48, PLAIN},
    {"quat_to_mat3", 4, 9, ONES9, ONES9, 4, 9, 0, 0, 0, 0, 0, {3e-7, 3e-7}, call_quat_to_mat3, oracle_quat_to_mat3, gen_quat_to_mat3, 5, {"uniform", "identity", "half-turn", "axis-half-turn", "near-half-turn"}, 52, PLAIN},
    {"mat3_to_quat", 9, 4, ONES9, ONES9, 9, 4, 0, 0, 1, 1, 0, {3e-7, 3e-7}, call_mat3_to_quat, oracle_mat3_to_quat, gen_mat3_to_quat, 5, {"uniform", "identity", "half-turn", "axis-half-turn", "near-half-turn"}, 52, PLAIN},
    {"axis_angle_to_quat", 4, 4, ONES9, ONES9, 4, 4, 0, 0, 1, 0, 0, {3e-7, 3e-7}, call_axis_angle, oracle_axis_angle, gen_axis_angle, 3, {"uniform", "large-angle", "zero-angle"}, 32, PLAIN},
    {"quat_normalize", 4, 4, ONES9, ONES9, 4, 4, 0, 0, 1, 0, 0, {3e-7, 3e-7}, call_normalize, oracle_normalize, gen_normalize, 2, {"near-unit", "any-scale"}, 32, PLAIN},
    {"slerp_aos", 3, 1, {4, 4, 1}, {4}, 9, 4, 1, 1, 1, 0, 0, {3e-7, 1e-6}, call_slerp_aos, oracle_slerp, gen_interp, INTERP_CLASSES, 52, PLAIN},
    {"nlerp_aos", 3, 1, {4, 4, 1}, {4}, 9, 4, 0, 1, 1, 0, 0, {3e-7, 3e-7}, call_nlerp_aos, oracle_nlerp, gen_interp, INTERP_CLASSES, 52, PLAIN},
    {"rotate_aos", 2, 1, {4, 3}, {3}, 7, 3, 0, 0, 0, 0, 1, {5e-7, 5e-7}, call_rotate_aos, oracle_rotate, gen_rotate, 3, {"uniform", "identity", "half-turn"}, 40, PLAIN},
    {"quat_conjugate", 4, 4, ONES9, ONES9, 4, 4, 0, 0, 0, 0, 0, {0, 0}, call_conjugate, oracle_conjugate, gen_conjugate, 2, {"uniform", "any-scale"}, 32, PLAIN},
    {"quat_log", 4, 3, ONES9, ONES9, 4, 3, 0, 0, 0, 0, 0, {B_LOG, B_LOG}, call_log, oracle_log, gen_log, 6,
     {"uniform", "near-identity", "identity", "near-pi", "w<0", "half-turn"}, 28, .err_mode = QBT_ERR_LOG},
    {"quat_exp", 3, 4, ONES9, ONES9, 3, 4, 0, 0, 1, 0, 0, {B_EXP, B_EXP}, call_exp, oracle_exp, gen_exp, 4,
     {"|r|<=pi", "tiny", "large", "huge"}, 28, .scale_by_r = 1},
    {"quat_interp_lie", 9, 4, ONES9, ONES9, 9, 4, 0, 1, 1, 0, 0, {B_LIE, B_LIE}, call_interp_lie, oracle_slerp, gen_interp, INTERP_CLASSES, 52, PLAIN},
    FROM_ROW("quat_from_euler", ZYX, 0), FROM_ROW("quat_from_euler_xzy", xzy, 1),
    FROM_ROW("quat_from_euler_zxz", zxz, 1), FROM_ROW("quat_from_euler_XZX", XZX, 1),
    TO_ROW("quat_to_euler", ZYX, 0), TO_ROW("quat_to_euler_XYZ", XYZ, 1),
    TO_ROW("quat_to_euler_xyz", xyz, 1), TO_ROW("quat_to_euler_xzy", xzy, 1),
    TO_ROW("quat_to_euler_zxz", zxz, 1), TO_ROW("quat_to_euler_xzx", xzx, 1),
    TO_ROW("quat_to_euler_XYX", XYX, 1), TO_ROW("quat_to_euler_ZYZ", ZYZ, 1),
};
const int qbt_op_count = (int)(sizeof qbt_ops / sizeof qbt_ops[0]);

const qbt_op *qbt_find_op(const char *name)
{
    for (int i = 0; i < qbt_op_count; i++)
        if (!strcmp(qbt_ops[i].name, name)) return &qbt_ops[i];
    return NULL;
}

/* ---- buffers ------------------------------------------------------------------------------ */

int qbt_alloc(qbt_buffers *b, const qbt_op *op, size_t n, int skew)
{
    memset(b, 0, sizeof *b);
    b->op = op, b->n = n;
    for (int k = 0; k < op->n_in; k++) {
        b->in_base[k] = qb_aligned_alloc((n * (size_t)op->in_stride[k] + (size_t)skew + 16) * sizeof(float));
        if (!b->in_base[k]) return qbt_free(b), -1;
        b->in[k] = b->in_base[k] + skew;
    }
    for (int k = 0; k < op->n_out; k++) {
        b->out_base[k] = qb_aligned_alloc((n * (size_t)op->out_stride[k] + (size_t)skew + 16) * sizeof(float));
        if (!b->out_base[k]) return qbt_free(b), -1;
        b->out[k] = b->out_base[k] + skew;
        memset(b->out[k], 0, n * (size_t)op->out_stride[k] * sizeof(float));
    }
    return 0;
}

void qbt_free(qbt_buffers *b)
{
    for (int k = 0; k < QBT_MAX_STREAMS; k++) qb_aligned_free(b->in_base[k]), qb_aligned_free(b->out_base[k]);
    memset(b, 0, sizeof *b);
}

static void scatter_in(qbt_buffers *b, size_t i, const float *v)
{
    int j = 0;
    for (int k = 0; k < b->op->n_in; k++)
        for (int c = 0; c < b->op->in_stride[k]; c++) b->in[k][i * (size_t)b->op->in_stride[k] + (size_t)c] = v[j++];
}

void qbt_gather_in(const qbt_buffers *b, size_t i, float *v)
{
    int j = 0;
    for (int k = 0; k < b->op->n_in; k++)
        for (int c = 0; c < b->op->in_stride[k]; c++) v[j++] = b->in[k][i * (size_t)b->op->in_stride[k] + (size_t)c];
}

void qbt_gather_out(const qbt_buffers *b, size_t i, float *v)
{
    int j = 0;
    for (int k = 0; k < b->op->n_out; k++)
        for (int c = 0; c < b->op->out_stride[k]; c++) v[j++] = b->out[k][i * (size_t)b->op->out_stride[k] + (size_t)c];
}

void qbt_fill(qbt_buffers *b, int cls, int extrap, uint64_t seed)
{
    uint64_t s = seed * 0x9E3779B97F4A7C15ull + 1;
    float v[QBT_MAX_STREAMS * 4];
    for (size_t i = 0; i < b->n; i++) {
        b->op->gen(cls, extrap, &s, v);
        scatter_in(b, i, v);
    }
}

void qbt_fill_mixed(qbt_buffers *b, int extrap, uint64_t seed)
{
    uint64_t s = seed * 0x9E3779B97F4A7C15ull + 7;
    float v[QBT_MAX_STREAMS * 4];
    for (size_t i = 0; i < b->n; i++) {
        b->op->gen((int)(qbt_next(&s) % (uint64_t)b->op->n_classes), extrap, &s, v);
        scatter_in(b, i, v);
    }
}

qb_status qbt_run(qb_context *ctx, qbt_buffers *b)
{
    return b->op->call(ctx, (const float *const *)b->in, b->out, b->n);
}

/* ---- errors -------------------------------------------------------------------------------- */

/* the angle between the rotations of quaternions a and b, either sign: 4 atan2(|a - b|, |a + b|)
 * on the nearer sign (for unit ones |a -+ b| = 2 sin, 2 cos of a quarter of that angle) */
static ld rotation_anglel(const ld *a, const ld *b)
{
    ld dm = 0, dp = 0;
    for (int i = 0; i < 4; i++) dm += (a[i] - b[i]) * (a[i] - b[i]), dp += (a[i] + b[i]) * (a[i] + b[i]);
    dm = sqrtl(dm), dp = sqrtl(dp);
    return 4 * atan2l(dm < dp ? dm : dp, dm < dp ? dp : dm);
}

static qbt_err error_vs(const qbt_op *op, const float *in, const float *out, const ld *ref)
{
    qbt_err e = {0, 0, 0};
    ld scale = 1;
    if (op->scale_by_p) {
        scale = sqrtl((ld)in[4] * in[4] + (ld)in[5] * in[5] + (ld)in[6] * in[6]);
        if (scale < 1e-30L) scale = 1e-30L;
    }
    ld r_norm = 0;
    if (op->scale_by_r) r_norm = sqrtl((ld)in[0] * in[0] + (ld)in[1] * in[1] + (ld)in[2] * in[2]);
    if (op->err_mode == QBT_ERR_LOG) { /* relative below |r| = 1 */
        scale = sqrtl(ref[0] * ref[0] + ref[1] * ref[1] + ref[2] * ref[2]);
        if (scale > 1) scale = 1;
        if (scale < 1e-30L) scale = 1e-30L;
    }
    int flip = 0;
    if (op->sign_free) {
        ld d = 0;
        for (int i = 0; i < 4; i++) d += out[i] * ref[i];
        flip = d < 0;
    }
    for (int i = 0; i < op->out_floats; i++) {
        ld r = flip ? -ref[i] : ref[i];
        if (op->scale_by_r) /* (x, y, z) relative to |r|, w to max(1, |r|) */
            scale = i < 3 ? (r_norm > 1e-30L ? r_norm : 1e-30L) : (r_norm > 1 ? r_norm : 1);
        double a = (double)(fabsl(out[i] - r) / scale);
        if (!(a <= e.abs_err)) e.abs_err = isnan(a) ? INFINITY : a;
    }
    if (op->out_quat) {
        ld n = 0, o[4];
        for (int i = 0; i < 4; i++) n += (ld)out[i] * out[i], o[i] = out[i];
        e.norm_err = (double)fabsl(sqrtl(n) - 1);
        e.angle_err = (double)rotation_anglel(o, ref);
        if (isnan(e.norm_err)) e.norm_err = INFINITY, e.angle_err = INFINITY;
    }
    return e;
}

/* |x| modulo 2 pi, in [0, pi] */
static ld wrapped_absl(ld x)
{
    const ld two_pi = 6.28318530717958647692528676655900577L;
    x = fmodl(x, two_pi);
    if (x > two_pi / 2) x -= two_pi;
    if (x < -two_pi / 2) x += two_pi;
    return fabsl(x);
}

/* QBT_ERR_TO_EULER (qbt.h) */
static qbt_err euler_error(const qbt_op *op, const float *in, const float *out, const ld *ref)
{
    qbt_err e = {0, 0, 0};
    eseq sq = seq_parse(op->seq);
    const float pi_f = (float)M_PI, half_pi_f = (float)M_PI_2;
    const ld pi = 3.14159265358979323846264338327950288L;
    int in_range = fabsf(out[0]) <= pi_f && fabsf(out[2]) <= pi_f &&
                   (sq.proper ? out[1] >= 0 && out[1] <= pi_f : fabsf(out[1]) <= half_pi_f);
    if (!in_range) {
        e.abs_err = e.angle_err = INFINITY;
        return e;
    }
    ld bp = sq.proper ? ref[1] : ref[1] + pi / 2; /* in [0, pi]; 0 and pi are the locks */
    int lock = bp < 1e-7L || bp > pi - 1e-7L;
    ld wgt = lock ? 1 : sinl(bp);
    ld ea = wrapped_absl(out[0] - ref[0]) * wgt, ec = wrapped_absl(out[2] - ref[2]) * wgt;
    ld eb = fabsl(out[1] - ref[1]);
    if (lock && out[2] != 0) ec = INFINITY;
    ld ang[3] = {out[0], out[1], out[2]}, qa[4], qn[4];
    euler_quatl(&sq, ang, qa);
    unitl(in, qn);
    ld rot = rotation_anglel(qa, qn);
    ld m = ea > eb ? ea : eb;
    m = ec > m ? ec : m;
    m = rot > m ? rot : m;
    e.abs_err = isnan((double)m) ? INFINITY : (double)m;
    e.angle_err = isnan((double)rot) ? INFINITY : (double)rot;
    return e;
}

qbt_err qbt_element_error(const qbt_op *op, const float *in, const float *out)
{
    ld ref[QBT_MAX_STREAMS * 4];
    op->oracle(in, ref);
    if (op->err_mode == QBT_ERR_TO_EULER) return euler_error(op, in, out, ref);
    qbt_err e = error_vs(op, in, out, ref);
    if (op->err_mode == QBT_ERR_LOG && in[3] == 0) {
        /* a half turn: the rotation by pi about u is the one about -u */
        for (int i = 0; i < 3; i++) ref[i] = -ref[i];
        qbt_err f = error_vs(op, in, out, ref);
        if (f.abs_err < e.abs_err) e = f;
    }
    if (op->has_t) {
        /* within 1e-6 of dot = 0 both arcs are equally short to float precision: accept either */
        ld d = 0, n0 = 0, n1 = 0;
        for (int i = 0; i < 4; i++) d += (ld)in[i] * in[4 + i], n0 += (ld)in[i] * in[i], n1 += (ld)in[4 + i] * in[4 + i];
        if (fabsl(d) < 1e-6L * sqrtl(n0 * n1)) {
            if (op->oracle == oracle_slerp) oracle_slerp_q(in, 1, ref);
            else oracle_nlerp_q(in, 1, ref);
            qbt_err f = error_vs(op, in, out, ref);
            if (f.abs_err < e.abs_err) e = f;
        }
    }
    return e;
}

uint32_t qbt_ulp_diff(float a, float b)
{
    if (isnan(a) || isnan(b)) return isnan(a) && isnan(b) ? 0 : UINT32_MAX;
    int32_t ia, ib;
    memcpy(&ia, &a, 4), memcpy(&ib, &b, 4);
    if (ia < 0) ia = (int32_t)(0x80000000u - (uint32_t)ia);
    if (ib < 0) ib = (int32_t)(0x80000000u - (uint32_t)ib);
    int64_t d = (int64_t)ia - ib;
    return (uint32_t)(d < 0 ? -d : d);
}
