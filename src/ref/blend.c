/*
 * Reference pose blend (ozz-animation's BlendingJob, include/qbatch/qbatch_anim.h): every
 * element in double from the float inputs, rounded once per output. The same decisions as
 * the SIMD kernels (src/simd/anim/blend.h): a layer contributes where its weight is > 0, an
 * incoming rotation is negated where its dot with the accumulation is < 0, the rest pose
 * enters with max(threshold - accumulated, 0), additive rotations are fixed to w >= 0.
 */
#include "quat_double.h"
#include "ref.h"

typedef struct {
    double r[4], t[3], s;
} dxf;

/* element e of a source (pose e, NULL translations and scales read as 0 and 1) */
static void load(const qb_blend_src *s, size_t e, dxf *x)
{
    for (int k = 0; k < 4; k++) x->r[k] = s->r[k][e];
    for (int k = 0; k < 3; k++) x->t[k] = s->t[0] ? s->t[k][e] : 0.0;
    x->s = s->s ? s->s[e] : 1.0;
}

/* the weight of layer s at (row, lane): weight x max(joint weight, 0), or the weight */
static double weight(const qb_blend_job *j, const qb_blend_src *s, size_t row, size_t lane, double *lw)
{
    *lw = j->crowd ? s->w[lane] : s->w[0];
    if (!s->jw) return *lw;
    double jw = s->jw[j->crowd ? row : lane];
    return *lw * (jw > 0 ? jw : 0.0);
}

/* acc += w x, x's rotation negated where it opposes the accumulated one */
static void accumulate(dxf *acc, const dxf *x, double w)
{
    double d = acc->r[0] * x->r[0] + acc->r[1] * x->r[1] + acc->r[2] * x->r[2] + acc->r[3] * x->r[3];
    double sg = d < 0 ? -1.0 : 1.0;
    for (int k = 0; k < 4; k++) acc->r[k] += w * sg * x->r[k];
    for (int k = 0; k < 3; k++) acc->t[k] += w * x->t[k];
    acc->s += w * x->s;
}

static void blend_row(const qb_blend_job *j, size_t row, size_t l0, size_t l1)
{
    for (size_t lane = l0; lane < l1; lane++) {
        const size_t e = row * j->stride + lane, re = j->crowd ? row : lane;
        dxf acc = {{0, 0, 0, 0}, {0, 0, 0}, 0}, x, o;
        double accw = 0;
        int any = 0;
        for (size_t k = 0; k < j->layers; k++) {
            const qb_blend_src *s = &j->src[k];
            double lw, w = weight(j, s, row, lane, &lw);
            if (!(lw > 0)) continue;
            load(s, e, &x);
            accumulate(&acc, &x, w);
            accw += w;
            any = 1;
        }
        load(&j->rest, re, &x);
        if (!any) {
            o = x; /* no contributing layer: the rest pose exactly */
        } else {
            double bp = j->threshold - accw;
            if (bp > 0) accumulate(&acc, &x, bp), accw = j->threshold;
            double n = sqrt(acc.r[0] * acc.r[0] + acc.r[1] * acc.r[1] + acc.r[2] * acc.r[2] + acc.r[3] * acc.r[3]);
            for (int k = 0; k < 4; k++) o.r[k] = acc.r[k] / n;
            for (int k = 0; k < 3; k++) o.t[k] = acc.t[k] / accw;
            o.s = acc.s / accw;
        }
        for (size_t k = j->layers; k < j->layers + j->additive; k++) {
            const qb_blend_src *s = &j->src[k];
            double lw, w = weight(j, s, row, lane, &lw);
            if (lw == 0 || lw != lw) continue;
            load(s, e, &x);
            const int neg = lw < 0;
            if (neg) w = -w; /* |lw| x max(joint weight, 0) */
            for (int c = 0; c < 3; c++) o.t[c] += (neg ? -w : w) * x.t[c];
            double sg = x.r[3] < 0 ? -1.0 : 1.0;
            double iq[4] = {w * sg * x.r[0], w * sg * x.r[1], w * sg * x.r[2], w * (sg * x.r[3] - 1) + 1};
            double n = sqrt(iq[0] * iq[0] + iq[1] * iq[1] + iq[2] * iq[2] + iq[3] * iq[3]);
            for (int c = 0; c < 4; c++) iq[c] /= n;
            if (neg) iq[0] = -iq[0], iq[1] = -iq[1], iq[2] = -iq[2];
            double m[4];
            qb_dquat_mul(iq, o.r, m);
            for (int c = 0; c < 4; c++) o.r[c] = m[c];
            double sc = (1 - w) + w * x.s;
            o.s = neg ? o.s / sc : o.s * sc;
        }
        for (int k = 0; k < 4; k++) j->out_r[k][e] = (float)o.r[k];
        if (j->out_t[0])
            for (int k = 0; k < 3; k++) j->out_t[k][e] = (float)o.t[k];
        if (j->out_s) j->out_s[e] = (float)o.s;
    }
}

void qb_ref_anim_blend(const qb_blend_job *j, size_t r0, size_t r1, size_t l0, size_t l1)
{
    for (size_t r = r0; r < r1; r++) blend_row(j, r, l0, l1);
}

int qb_ref_anim_blend_take(const qb_blend_args *a, qb_blend_job *jb, qb_blend_src *src)
{
    return qb_blend_take_lanes(a, jb, src);
}
