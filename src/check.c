/*
 * The core's input checks (qb_options.check_inputs), driven by src/ops.h's table: every
 * element is validated before anything is written, and the first bad one is reported by
 * index, argument and reason. (The argument checks are inline, in check.h.)
 */
#include <math.h>
#include <stdio.h>

#include "check.h"

static qb_status qb_check_exact(qb_context *ctx, qb_op op, const qb_streams *s, size_t i0, size_t n);

/* The floats of element i of group g, gathered from its streams. */
static int gather(const qb_op_desc *d, const qb_streams *s, int first, int count, size_t i,
                  float *v)
{
    int k = 0;
    for (int j = first; j < first + count; j++)
        for (int c = 0; c < d->in_stride[j]; c++) v[k++] = s->in[j][i * d->in_stride[j] + c];
    return k;
}

static int finite_all(const float *v, int k)
{
    for (int j = 0; j < k; j++)
        if (!isfinite(v[j])) return 0;
    return 1;
}

const char *qb_check_element(qb_in_kind kind, const float *v, int k, float tol, double *val)
{
    if (!finite_all(v, k)) return "is not finite";
    double n2 = 0;
    for (int j = 0; j < k && j < 4; j++) n2 += (double)v[j] * v[j];
    *val = sqrt(n2);
    switch (kind) {
    case QB_IN_QUAT:
        return fabs(*val - 1.0) > tol ? "is not a unit quaternion" : NULL;
    case QB_IN_QUAT_ANY:
        return n2 == 0 ? "is a zero quaternion" : NULL;
    case QB_IN_AXIS:
        return n2 == 0 ? "is a zero axis" : NULL;
    case QB_IN_MAT3: {
        /* columns unit, pairwise orthogonal, and a right-handed frame */
        double worst = 0;
        for (int a = 0; a < 3; a++)
            for (int b = a; b < 3; b++) {
                double dot = 0;
                for (int r = 0; r < 3; r++) dot += (double)v[3 * r + a] * v[3 * r + b];
                double e = fabs(dot - (a == b));
                if (e > worst) worst = e;
            }
        double det = v[0] * ((double)v[4] * v[8] - (double)v[5] * v[7]) -
                     v[1] * ((double)v[3] * v[8] - (double)v[5] * v[6]) +
                     v[2] * ((double)v[3] * v[7] - (double)v[4] * v[6]);
        *val = worst;
        if (worst > 2 * tol) return "is not orthonormal";
        *val = det;
        return det < 0 ? "is a reflection (det < 0), not a rotation" : NULL;
    }
    default:
        return NULL;
    }
}

/*
 * The screen in front of the exact checks: one branch-free float pass over a block that flags
 * every element the exact check (double, above) could refuse, and some it accepts. Its bounds
 * sit inside the exact ones by a margin far above float's rounding of a sum of four squares
 * (a few ulp of 1, ~5e-7), so a bad element is never missed; a flagged block is then judged
 * element by element by qb_check_element, so verdicts and messages are the exact ones.
 */
enum { SCREEN_BLOCK = 1024 };
#define SCREEN_MARGIN 1e-5f

static inline float sq(float v) { return v * v; }
static inline int finite_f(float v) { return __builtin_fabsf(v) <= 3.40282347e38f; } /* NaN: 0 */

static inline __attribute__((always_inline)) int screen_quat(const float *const *p, size_t st, size_t m,
                                                             float lo, float hi)
{
    int bad = 0;
    for (size_t i = 0; i < m; i++) {
        float n2 = sq(p[0][i * st]) + sq(p[1][i * st]) + sq(p[2][i * st]) + sq(p[3][i * st]);
        bad += !(n2 >= lo) | !(n2 <= hi);
    }
    return bad;
}

static int screen_block(const qb_op_desc *d, const qb_streams *s, size_t i0, size_t m, float tol)
{
    const float lo = sq(1.0f - tol) + SCREEN_MARGIN, hi = sq(1.0f + tol) - SCREEN_MARGIN;
    int bad = 0, first = 0, soa = d->in_stride[0] == 1;
    for (int g = 0; g < d->n_groups; g++) {
        qb_in_kind kind = d->groups[g];
        int w = kind == QB_IN_SCALAR ? 1 : kind == QB_IN_MAT3 ? 9 : kind == QB_IN_QUAT || kind == QB_IN_QUAT_ANY ? 4 : 3;
        /* SoA: w streams of stride 1; AoS: one stream of stride w */
        const float *p[9];
        size_t st = soa ? 1 : (size_t)w;
        for (int c = 0; c < w; c++) p[c] = soa || kind == QB_IN_SCALAR ? s->in[first + c] + i0 : s->in[first] + i0 * st + c;
        if (kind == QB_IN_SCALAR) st = 1;
        switch (kind) {
        case QB_IN_QUAT: /* constant strides, so that the compiler vectorises the common two */
            bad |= st == 1 ? screen_quat(p, 1, m, lo, hi) : st == 4 ? screen_quat(p, 4, m, lo, hi)
                                                                : screen_quat(p, st, m, lo, hi);
            break;
        case QB_IN_QUAT_ANY:
        case QB_IN_AXIS:
            for (size_t i = 0; i < m; i++) {
                float n2 = sq(p[0][i * st]) + sq(p[1][i * st]) + sq(p[2][i * st]);
                if (kind == QB_IN_QUAT_ANY) n2 += sq(p[3][i * st]);
                bad |= !(n2 > 0 && n2 <= 3.40282347e38f); /* zero, overflow or not finite */
            }
            break;
        case QB_IN_VEC3:
            for (size_t i = 0; i < m; i++)
                bad |= !(finite_f(p[0][i * st]) & finite_f(p[1][i * st]) & finite_f(p[2][i * st]));
            break;
        case QB_IN_SCALAR:
            for (size_t i = 0; i < m; i++) bad += !finite_f(p[0][i]);
            break;
        case QB_IN_MAT3: {
            const float lim = 2 * tol - SCREEN_MARGIN;
            for (size_t i = 0; i < m; i++) {
                float v[9];
                for (int c = 0; c < 9; c++) v[c] = p[c][i * st];
                float worst = 0;
                for (int a = 0; a < 3; a++)
                    for (int b = a; b < 3; b++) {
                        float e = v[a] * v[b] + v[3 + a] * v[3 + b] + v[6 + a] * v[6 + b] - (a == b);
                        worst = __builtin_fmaxf(worst, __builtin_fabsf(e));
                    }
                float det = v[0] * (v[4] * v[8] - v[5] * v[7]) - v[1] * (v[3] * v[8] - v[5] * v[6]) +
                            v[2] * (v[3] * v[7] - v[4] * v[6]);
                bad |= !(worst <= lim && det > SCREEN_MARGIN); /* NaN fails both */
            }
            break;
        }
        }
        first += soa || kind == QB_IN_SCALAR ? w : 1;
    }
    return bad;
}

/* the backend's vector screen where it has one for this layout, else screen_block */
static int screen(const qb_context *ctx, const qb_op_desc *d, const qb_streams *s, size_t i0, size_t m)
{
    const float tol = ctx->unit_tolerance;
    if (ctx->table && ctx->table->screen) {
        const float lo = sq(1.0f - tol) + SCREEN_MARGIN, hi = sq(1.0f + tol) - SCREEN_MARGIN;
        int r = ctx->table->screen(d, s, i0, m, lo, hi, 2 * tol - SCREEN_MARGIN, SCREEN_MARGIN);
        if (r >= 0) return r;
    }
    return screen_block(d, s, i0, m, tol);
}

qb_status qb_check_inputs(qb_context *ctx, qb_op op, const qb_streams *s, size_t n)
{
    const qb_op_desc *d = &qb_op_descs[op];
    for (size_t b = 0; b < n; b += SCREEN_BLOCK) {
        size_t m = n - b < SCREEN_BLOCK ? n - b : SCREEN_BLOCK;
        if (screen(ctx, d, s, b, m)) {
            qb_status st = qb_check_exact(ctx, op, s, b, n);
            if (st != QB_OK) return st;
            /* the flagged block held no bad element: on with the screen after it */
        }
    }
    return QB_OK;
}

/* The exact checks from element i0 (the first bad one is reported); QB_OK when every element
 * of the flagged block passes. */
static qb_status qb_check_exact(qb_context *ctx, qb_op op, const qb_streams *s, size_t i0, size_t n)
{
    const qb_op_desc *d = &qb_op_descs[op];
    int counts[4];
    for (int g = 0; g < d->n_groups; g++) {
        qb_in_kind k = d->groups[g];
        int soa = d->in_stride[0] == 1;
        counts[g] = k == QB_IN_SCALAR ? 1 : !soa ? 1 : k == QB_IN_MAT3 ? 9 : (k == QB_IN_QUAT || k == QB_IN_QUAT_ANY) ? 4 : 3;
    }
    size_t end = i0 + SCREEN_BLOCK < n ? i0 + SCREEN_BLOCK : n;
    for (size_t i = i0; i < end; i++) {
        int first = 0;
        for (int g = 0; g < d->n_groups; g++) {
            float v[9];
            double val = 0;
            int k = gather(d, s, first, counts[g], i, v);
            const char *why = qb_check_element(d->groups[g], v, k, ctx->unit_tolerance, &val);
            if (why) {
                char vals[160];
                int len = 0;
                for (int j = 0; j < k && len < (int)sizeof vals - 20; j++)
                    len += snprintf(vals + len, sizeof vals - (size_t)len, "%s%.9g", j ? ", " : "",
                                    (double)v[j]);
                return qb_fail(ctx, QB_ERR_INVALID_INPUT,
                               "qb_%s: element %zu of %s %s: (%s), measure %.9g, tolerance %g; "
                               "nothing was written", d->name, i, d->group_names[g], why, vals, val,
                               (double)ctx->unit_tolerance);
            }
            first += counts[g];
        }
    }
    return QB_OK;
}
