/*
 * The input checks' screen (src/check.c), written once against the vector layer and compiled
 * per ISA: one branch-free pass over a block of SoA inputs that flags every element the exact
 * checks could refuse, and some they accept (the bounds, with check.c's margin, come in lo and
 * hi). A flagged block is then judged element by element by check.c, so verdicts and messages
 * stay the exact ones; only the speed of the common case, nothing bad, is this file's. SoA
 * streams and the _aos operations' interleaved quaternions and points are read here; any
 * other layout returns -1 and check.c screens it itself.
 */
#include "vec.h"
#include "../ops.h"

static const float iota[16] __attribute__((aligned(64))) = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};

/* x is finite: x - x is 0, and NaN for infinities and NaN */
QB_INLINE vm finite(vf x) { return v_eq(v_sub(x, x), v_set1(0.0f)); }

/* lo <= x <= hi, false for NaN */
QB_INLINE vm within(vf x, vf lo, vf hi) { return v_mand(v_mnot(v_lt(x, lo)), v_mand(v_mnot(v_gt(x, hi)), v_eq(x, x))); }

QB_INLINE vf ld(const float *p, size_t i, size_t r) { return r >= QB_W ? v_load(p + i) : v_load_n(p + i, r); }

/* the verdict of one kind on lanes [i, i + QB_W) (fewer at the tail: the others pass); aos:
 * quaternions and points interleaved in p[0] (strides 4 and 3), as the _aos operations take */
QB_INLINE vm ok_lanes(qb_in_kind kind, const int aos, const float *const *p, size_t i, size_t r, vf lo, vf hi, vf lim,
                      vf margin)
{
    const vf zero = v_set1(0.0f), big = v_set1(3.40282347e38f);
    vf v[9];
    switch (kind) {
    case QB_IN_QUAT:
    case QB_IN_QUAT_ANY: {
        if (aos) v_load_aos4(p[0] + 4 * i, r < QB_W ? r : QB_W, &v[0], &v[1], &v[2], &v[3]);
        else QB_UNROLL for (int c = 0; c < 4; c++) v[c] = ld(p[c], i, r);
        vf n2 = v_fma(v[0], v[0], v_fma(v[1], v[1], v_fma(v[2], v[2], v_mul(v[3], v[3]))));
        if (kind == QB_IN_QUAT) return within(n2, lo, hi);
        return v_mand(v_gt(n2, zero), v_mnot(v_gt(n2, big))); /* zero, overflow or not finite */
    }
    case QB_IN_AXIS: {
        QB_UNROLL for (int c = 0; c < 3; c++) v[c] = ld(p[c], i, r);
        vf n2 = v_fma(v[0], v[0], v_fma(v[1], v[1], v_mul(v[2], v[2])));
        return v_mand(v_gt(n2, zero), v_mnot(v_gt(n2, big)));
    }
    case QB_IN_VEC3:
        if (aos) v_load_aos3(p[0] + 3 * i, r < QB_W ? r : QB_W, &v[0], &v[1], &v[2]);
        else QB_UNROLL for (int c = 0; c < 3; c++) v[c] = ld(p[c], i, r);
        return v_mand(finite(v[0]), v_mand(finite(v[1]), finite(v[2])));
    case QB_IN_SCALAR:
        return finite(ld(p[0], i, r));
    case QB_IN_MAT3: {
        /* columns orthonormal to within lim (|c_a . c_b - [a == b]|) and det > margin */
        QB_UNROLL for (int c = 0; c < 9; c++) v[c] = ld(p[c], i, r);
        vf worst = zero;
        QB_UNROLL for (int a = 0; a < 3; a++)
            QB_UNROLL for (int b = a; b < 3; b++) {
                vf e = v_fma(v[a], v[b], v_fma(v[3 + a], v[3 + b], v_fms(v[6 + a], v[6 + b], v_set1(a == b ? 1.0f : 0.0f))));
                worst = v_max(worst, v_max(e, v_xor(e, v_signmask())));
            }
        vf det = v_add(v_sub(v_mul(v[0], v_fms(v[4], v[8], v_mul(v[5], v[7]))),
                             v_mul(v[1], v_fms(v[3], v[8], v_mul(v[5], v[6])))),
                       v_mul(v[2], v_fms(v[3], v[7], v_mul(v[4], v[6]))));
        return v_mand(v_mnot(v_gt(worst, lim)), v_mand(v_gt(det, margin), v_eq(worst, worst)));
    }
    }
    return v_eq(zero, zero);
}

/* the lanes of one group's m elements that may be bad */
QB_INLINE vm screen_group(const qb_in_kind kind, const int aos, const float *const *p, size_t m, vf lo, vf hi, vf lim,
                          vf margin)
{
    vm bad = v_lt(v_set1(1.0f), v_set1(0.0f));
    size_t i = 0;
    for (; i + QB_W <= m; i += QB_W) bad = v_mor(bad, v_mnot(ok_lanes(kind, aos, p, i, QB_W, lo, hi, lim, margin)));
    if (i < m) { /* the tail: lanes past m were loaded as 0 and do not count */
        const vm live = v_lt(v_load(iota), v_set1((float)(m - i)));
        bad = v_mor(bad, v_mand(live, v_mnot(ok_lanes(kind, aos, p, i, m - i, lo, hi, lim, margin))));
    }
    return bad;
}

/*
 * The fast screen, in front of the lane screen above: a few sums a lane over the whole block
 * instead of a verdict a lane and element. Quaternions add (|q|^2 - 1)^2; matrices the squares
 * of the first two columns' Gram entries' deviations and of c0 x c1 - c2; the finite checks
 * (points, scalars) add x * 0, which is 0 for finite x and NaN for infinities and NaN. A float
 * sum of non-negative terms is at least each term (rounding is monotone), so a lane sum under
 * r^2 puts every term under r, and non-finite inputs reach the sums as inf or NaN and fail the
 * comparison. A block it flags (a bad element, or many close to the bound) goes to the lane
 * screen, so the verdicts are the lane screen's.
 *
 * Matrices: c0, c1 within a of orthonormal and c2 within a of c0 x c1 put every Gram entry of
 * (c0, c1, c2) within 4a + 4a^2 of the identity's, and det = c2 . (c0 x c1) >= 1 - 3a - a^2 > 0;
 * a = lim / 4.5 (lim <= 1/2) keeps 4a + 4a^2 under lim with room for float rounding.
 */
enum { ACCS = 4 }; /* independent sums a group, so that the adds' latency is hidden */

QB_INLINE vf fast_term(const qb_in_kind kind, const int aos, const float *const *p, size_t i, vf acc)
{
    const vf zero = v_set1(0.0f), one = v_set1(1.0f);
    vf v[9];
    switch (kind) {
    case QB_IN_QUAT: {
        vf dev;
        if (aos) dev = v_sub(v_norm2_aos4(p[0] + 4 * i), one);
        else {
            QB_UNROLL for (int c = 0; c < 4; c++) v[c] = v_load(p[c] + i);
            dev = v_fma(v[0], v[0], v_fma(v[1], v[1], v_fma(v[2], v[2], v_fms(v[3], v[3], one))));
        }
        return v_fma(dev, dev, acc);
    }
    case QB_IN_VEC3: /* any order of the components will do: no deinterleaving */
        QB_UNROLL for (int c = 0; c < 3; c++) v[c] = aos ? v_load(p[0] + 3 * i + c * QB_W) : v_load(p[c] + i);
        return v_fma(v_add(v_add(v[0], v[1]), v[2]), zero, acc);
    case QB_IN_SCALAR:
        return v_fma(v_load(p[0] + i), zero, acc);
    case QB_IN_MAT3: {
        QB_UNROLL for (int c = 0; c < 9; c++) v[c] = v_load(p[c] + i);
        /* column a is (v[a], v[3 + a], v[6 + a]) */
        vf e00 = v_fma(v[0], v[0], v_fma(v[3], v[3], v_fms(v[6], v[6], one)));
        vf e11 = v_fma(v[1], v[1], v_fma(v[4], v[4], v_fms(v[7], v[7], one)));
        vf e01 = v_fma(v[0], v[1], v_fma(v[3], v[4], v_mul(v[6], v[7])));
        vf dx = v_fms(v[3], v[7], v_fma(v[6], v[4], v[2]));
        vf dy = v_fms(v[6], v[1], v_fma(v[0], v[7], v[5]));
        vf dz = v_fms(v[0], v[4], v_fma(v[3], v[1], v[8]));
        vf s0 = v_fma(e00, e00, v_fma(e11, e11, v_mul(e01, e01)));
        vf s1 = v_fma(dx, dx, v_fma(dy, dy, v_mul(dz, dz)));
        return v_add(acc, v_add(s0, s1));
    }
    default:
        return acc;
    }
}

/* whether the fast screen flags elements [0, *done) of one group; *done is the whole vectors */
QB_INLINE int fast_group(const qb_in_kind kind, const int aos, const float *const *p, size_t m, vf r2, size_t *done)
{
    vf acc[ACCS];
    QB_UNROLL for (int k = 0; k < ACCS; k++) acc[k] = v_set1(0.0f);
    size_t i = 0;
    for (; i + ACCS * QB_W <= m; i += ACCS * QB_W)
        QB_UNROLL for (int k = 0; k < ACCS; k++) acc[k] = fast_term(kind, aos, p, i + (size_t)k * QB_W, acc[k]);
    for (; i + QB_W <= m; i += QB_W) acc[0] = fast_term(kind, aos, p, i, acc[0]);
    *done = i;
    return !v_all(v_lt(v_add(v_add(acc[0], acc[1]), v_add(acc[2], acc[3])), r2));
}

int QB_FN(screen)(const qb_op_desc *d, const qb_streams *s, size_t i0, size_t m, float lo, float hi, float lim,
                  float margin)
{
    const int aos = d->in_stride[0] != 1;
    const vf vlo = v_set1(lo), vhi = v_set1(hi), vlim = v_set1(lim), vmargin = v_set1(margin);
    vm bad = v_lt(v_set1(1.0f), v_set1(0.0f));
    const float rq = __builtin_fminf(1.0f - lo, hi - 1.0f), am = lim > 0 && lim <= 0.5f ? lim / 4.5f : 0;
    int first = 0;
    for (int g = 0; g < d->n_groups; g++) {
        const qb_in_kind kind = d->groups[g];
        const int w = kind == QB_IN_SCALAR ? 1 : kind == QB_IN_MAT3 ? 9 : kind == QB_IN_QUAT || kind == QB_IN_QUAT_ANY ? 4 : 3;
        const float *p[9];
        const int interleaved = aos && kind != QB_IN_SCALAR;
        if (interleaved && kind != QB_IN_QUAT && kind != QB_IN_QUAT_ANY && kind != QB_IN_VEC3) return -1;
        for (int c = 0; c < (interleaved ? 1 : w); c++) p[c] = s->in[first + c] + i0 * (interleaved ? (size_t)w : 1);
        /* the fast screen's bound where it has one (r2 > 0), then the lane screen on what it
         * flags or left over */
        const float r2 = kind == QB_IN_QUAT ? (rq > 0 ? rq * rq : 0) : kind == QB_IN_MAT3 ? am * am
                       : kind == QB_IN_VEC3 || kind == QB_IN_SCALAR ? 1.0f : 0;
        size_t done = 0;
        const float *rest[9];
        switch (kind) { /* one loop a kind and layout, both constants in it */
#define KIND(K) \
    case K: \
        if (r2 > 0 && !(interleaved ? fast_group(K, 1, p, m, v_set1(r2), &done) \
                                    : fast_group(K, 0, p, m, v_set1(r2), &done))) { \
            for (int c = 0; c < (interleaved ? 1 : w); c++) rest[c] = p[c] + done * (interleaved ? (size_t)w : 1); \
        } else { \
            done = 0; \
            for (int c = 0; c < (interleaved ? 1 : w); c++) rest[c] = p[c]; \
        } \
        if (done < m) \
            bad = v_mor(bad, interleaved ? screen_group(K, 1, rest, m - done, vlo, vhi, vlim, vmargin) \
                                         : screen_group(K, 0, rest, m - done, vlo, vhi, vlim, vmargin)); \
        break;
            KIND(QB_IN_QUAT) KIND(QB_IN_QUAT_ANY) KIND(QB_IN_AXIS) KIND(QB_IN_VEC3) KIND(QB_IN_SCALAR) KIND(QB_IN_MAT3)
#undef KIND
        }
        first += interleaved ? 1 : w;
    }
    return v_any(bad);
}
