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

int QB_FN(screen)(const qb_op_desc *d, const qb_streams *s, size_t i0, size_t m, float lo, float hi, float lim,
                  float margin)
{
    const int aos = d->in_stride[0] != 1;
    const vf vlo = v_set1(lo), vhi = v_set1(hi), vlim = v_set1(lim), vmargin = v_set1(margin);
    vm bad = v_lt(v_set1(1.0f), v_set1(0.0f));
    int first = 0;
    for (int g = 0; g < d->n_groups; g++) {
        const qb_in_kind kind = d->groups[g];
        const int w = kind == QB_IN_SCALAR ? 1 : kind == QB_IN_MAT3 ? 9 : kind == QB_IN_QUAT || kind == QB_IN_QUAT_ANY ? 4 : 3;
        const float *p[9];
        const int interleaved = aos && kind != QB_IN_SCALAR;
        if (interleaved && kind != QB_IN_QUAT && kind != QB_IN_QUAT_ANY && kind != QB_IN_VEC3) return -1;
        for (int c = 0; c < (interleaved ? 1 : w); c++) p[c] = s->in[first + c] + i0 * (interleaved ? (size_t)w : 1);
        switch (kind) { /* one loop a kind and layout, both constants in it */
#define KIND(K) \
    case K: \
        bad = v_mor(bad, interleaved ? screen_group(K, 1, p, m, vlo, vhi, vlim, vmargin) \
                                     : screen_group(K, 0, p, m, vlo, vhi, vlim, vmargin)); \
        break;
            KIND(QB_IN_QUAT) KIND(QB_IN_QUAT_ANY) KIND(QB_IN_AXIS) KIND(QB_IN_VEC3) KIND(QB_IN_SCALAR) KIND(QB_IN_MAT3)
#undef KIND
        }
        first += interleaved ? 1 : w;
    }
    return v_any(bad);
}
