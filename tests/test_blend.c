/*
 * Pose blending (qb_blend_poses, qb_blend_poses_instances) on every backend: against a
 * long-double oracle of ozz-animation's BlendingJob formulas (exact normalisation) for joint
 * counts 1..70 with every mix of layers, joint weights, additive layers, missing translations
 * and scales; ozz's known cases; misaligned arrays, threads, the crowd against one character
 * at a time, in place; and every refusal's message.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support/anim.h"

#define TOL 3e-7
static double tol_scale = 1; /* two roundings' worth where a case chains two blends */

/* one layer's element as the oracle reads it */
typedef struct {
    float lw;
    int has_jw;
    float jw;
    float v[8]; /* rotation, translation, scale (0 0 0 and 1 where absent) */
} ol;

/* ozz's BlendingJob in long double, exact normalisation (include/qbatch/qbatch_anim.h) */
static void oracle(const ol *L, size_t nl, size_t na, const float rest[8], float thr, long double o[8])
{
    long double acc[8] = {0}, W = 0;
    int any = 0;
    for (int c = 0; c < 8; c++) o[c] = 0;
    for (size_t k = 0; k < nl + 1; k++) {
        long double w;
        const float *v;
        if (k < nl) {
            if (!(L[k].lw > 0)) continue;
            w = (long double)L[k].lw * (L[k].has_jw ? (L[k].jw > 0 ? L[k].jw : 0) : 1);
            v = L[k].v;
            any = 1;
        } else {
            if (!any) {
                for (int c = 0; c < 8; c++) o[c] = rest[c];
                break;
            }
            w = (long double)thr - W;
            if (!(w > 0)) w = 0;
            v = rest;
        }
        long double d = 0;
        for (int c = 0; c < 4; c++) d += acc[c] * v[c];
        for (int c = 0; c < 4; c++) acc[c] += w * (d < 0 ? -v[c] : v[c]);
        for (int c = 4; c < 8; c++) acc[c] += w * v[c];
        W += w;
        if (k == nl) {
            long double n = sqrtl(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2] + acc[3] * acc[3]);
            for (int c = 0; c < 4; c++) o[c] = acc[c] / n;
            for (int c = 4; c < 8; c++) o[c] = acc[c] / W;
        }
    }
    for (size_t k = nl; k < nl + na; k++) {
        const ol *a = &L[k];
        if (a->lw == 0) continue;
        long double w = fabsl((long double)a->lw) * (a->has_jw ? (a->jw > 0 ? a->jw : 0) : 1);
        int neg = a->lw < 0;
        for (int c = 4; c < 7; c++) o[c] += (neg ? -w : w) * a->v[c];
        long double sg = a->v[3] < 0 ? -1 : 1;
        long double q[4] = {w * sg * a->v[0], w * sg * a->v[1], w * sg * a->v[2], w * (sg * a->v[3] - 1) + 1};
        long double n = sqrtl(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        for (int c = 0; c < 4; c++) q[c] /= n;
        if (neg) q[0] = -q[0], q[1] = -q[1], q[2] = -q[2];
        long double x = q[0], y = q[1], z = q[2], ww = q[3], *r = o;
        long double m[4] = {ww * r[0] + x * r[3] + y * r[2] - z * r[1], ww * r[1] - x * r[2] + y * r[3] + z * r[0],
                            ww * r[2] + x * r[1] - y * r[0] + z * r[3], ww * r[3] - x * r[0] - y * r[1] - z * r[2]};
        for (int c = 0; c < 4; c++) o[c] = m[c];
        long double sc = (1 - w) + w * a->v[7];
        o[7] = neg ? o[7] / sc : o[7] * sc;
    }
}

static int close_to(const float got[8], const long double want[8], int has_t, int has_s, char *why, size_t len)
{
    for (int c = 0; c < 8; c++) {
        if ((c >= 4 && c < 7 && !has_t) || (c == 7 && !has_s)) continue;
        long double lim = tol_scale * (c < 4 ? TOL : TOL * (1 + fabsl(want[c])));
        if (!(fabsl((long double)got[c] - want[c]) <= lim)) {
            snprintf(why, len, "component %d: %.9g vs %.12Lg (error %.3Lg)", c, (double)got[c], want[c],
                     fabsl((long double)got[c] - want[c]));
            return 0;
        }
    }
    return 1;
}

/* element e of a pose (absent translations and scales as 0 and 1) */
static void elem(const qb_const_pose_soa *p, size_t e, float v[8])
{
    v[0] = p->rotation.x[e], v[1] = p->rotation.y[e], v[2] = p->rotation.z[e], v[3] = p->rotation.w[e];
    for (int c = 0; c < 3; c++) v[4 + c] = p->translation.x ? (&p->translation.x)[c][e] : 0.0f;
    v[7] = p->scale ? p->scale[e] : 1.0f;
}

static void out_elem(const qb_pose_soa *p, size_t e, float v[8])
{
    qb_const_pose_soa c = {{p->rotation.x, p->rotation.y, p->rotation.z, p->rotation.w},
                           {p->translation.x, p->translation.y, p->translation.z}, p->scale};
    elem(&c, e, v);
}

/* random rotations of any sign; scales in [0.5, 2] */
static void fill_pose(uint64_t *s, pose_buf *p, size_t n)
{
    random_pose(s, p, n);
    for (size_t e = 0; e < n; e++) {
        if (qbt_next(s) & 1)
            for (int k = 0; k < 4; k++) p->r[k][e] = -p->r[k][e];
        p->s[e] = (float)urand(s, 0.5, 2.0);
    }
}

enum { MAXL = 8 };

/* a random single-character problem */
typedef struct {
    size_t J, nl, na;
    pose_buf rest, lay[MAXL], out;
    float jw[MAXL][320];
    qb_blend_layer L[MAXL];
    qb_const_pose_soa restp;
    qb_pose_soa outp;
    float thr;
} prob;

static void prob_make(prob *P, uint64_t *s, size_t J, size_t nl, size_t na, int skew, unsigned flags)
{
    P->J = J, P->nl = nl, P->na = na;
    P->thr = (flags & 8) ? 0.5f : 0.1f;
    P->rest = pose_alloc(J, skew), P->out = pose_alloc(J, skew);
    fill_pose(s, &P->rest, J);
    P->restp = pose_in(&P->rest, 1);
    for (size_t k = 0; k < nl + na; k++) {
        P->lay[k] = pose_alloc(J, skew);
        fill_pose(s, &P->lay[k], J);
        if (k >= nl) /* additive layers: rotations near identity, scales near 1 */
            for (size_t e = 0; e < J; e++) {
                double q[4] = {urand(s, -.4, .4), urand(s, -.4, .4), urand(s, -.4, .4), 1}, n = 0;
                if (qbt_next(s) & 1) q[3] = -1;
                for (int c = 0; c < 4; c++) n += q[c] * q[c];
                for (int c = 0; c < 4; c++) P->lay[k].r[c][e] = (float)(q[c] / sqrt(n));
                P->lay[k].s[e] = (float)urand(s, 0.8, 1.25);
            }
        qb_const_pose_soa p = pose_in(&P->lay[k], 1);
        if ((flags & 1) && k == 0) p.translation.x = p.translation.y = p.translation.z = NULL;
        if ((flags & 1024) && k == nl) p.translation.x = p.translation.y = p.translation.z = NULL;
        if ((flags & 2) && k == nl + na - 1) p.scale = NULL;
        for (size_t e = 0; e < J; e++) P->jw[k][e] = (float)urand(s, -0.2, 1.0);
        float w = k < nl ? (float)urand(s, 0.05, 1.2) : (float)urand(s, -1.0, 1.0);
        if (k < nl && k == 1 && (flags & 4)) w = -0.25f; /* skipped */
        if (k < nl && (flags & 16)) w = (float)urand(s, 0.0, 0.08); /* below the threshold */
        int has_jw = (flags & 32) ? 1 : (flags & 256) ? (flags & 512) && k >= nl : (k % 2 == 1);
        P->L[k] = (qb_blend_layer){p, w, has_jw ? P->jw[k] : NULL};
    }
    P->outp = pose_out(&P->out);
    if (flags & 64) P->outp.translation.x = P->outp.translation.y = P->outp.translation.z = NULL;
    if (flags & 128) P->outp.scale = NULL;
}

static void prob_free(prob *P)
{
    free(P->rest.block), free(P->out.block);
    for (size_t k = 0; k < P->nl + P->na; k++) free(P->lay[k].block);
}

static qb_status prob_run(qb_context *ctx, prob *P)
{
    return qb_blend_poses(ctx, P->J, P->restp, P->L, P->nl, P->L + P->nl, P->na, P->thr, P->outp);
}

static void prob_check(const prob *P, const char *what)
{
    for (size_t j = 0; j < P->J; j++) {
        ol L[MAXL];
        for (size_t k = 0; k < P->nl + P->na; k++) {
            L[k].lw = P->L[k].weight, L[k].has_jw = P->L[k].joint_weights != NULL;
            L[k].jw = L[k].has_jw ? P->L[k].joint_weights[j] : 0;
            elem(&P->L[k].pose, j, L[k].v);
        }
        float rest[8], got[8];
        elem(&P->restp, j, rest);
        long double want[8];
        oracle(L, P->nl, P->na, rest, P->thr, want);
        out_elem(&P->outp, j, got);
        char why[160];
        if (!close_to(got, want, P->outp.translation.x != NULL, P->outp.scale != NULL, why, sizeof why))
            fail_msg("%s: J=%zu layers %zu + %zu, joint %zu: %s", what, P->J, P->nl, P->na, j, why);
    }
}

/* every joint count 1..70 and a mix of layer kinds, against the oracle; misaligned copies and
 * the same problem inside a longer one give the same bits */
static void test_oracle(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1);
    uint64_t s = 4242;
    /* 1..70, then across the kernels' chunks of lanes (128) */
    static const size_t more[] = {127, 128, 129, 200, 255, 256, 257, 300, 319, 320};
    for (size_t ji = 0; ji < 70 + sizeof more / sizeof more[0]; ji++) {
        const size_t J = ji < 70 ? ji + 1 : more[ji - 70];
        size_t nl = 1 + J % 4, na = J % 3;
        if (J % 11 == 5) nl = 5 + J % 3, na = 0; /* more layers than the unrolled forms */
        unsigned flags = (unsigned)(J * 37 % 256);
        if (nl < 2) flags &= ~4u;
        prob P;
        prob_make(&P, &s, J, nl, na, 0, flags);
        qb_status st = prob_run(ctx, &P);
        if (st != QB_OK) fail_msg("J=%zu: %s", J, qb_context_last_error(ctx));
        prob_check(&P, "oracle");
        /* the same inputs at another alignment: the same bits */
        uint64_t s2 = 1000 + J;
        prob Q;
        prob_make(&Q, &s2, J, nl, na, 1 + (int)(J % 3), flags);
        for (size_t k = 0; k < nl + na; k++) {
            for (int c = 0; c < 8; c++) memcpy(c < 4 ? Q.lay[k].r[c] : c < 7 ? Q.lay[k].t[c - 4] : Q.lay[k].s,
                                               c < 4 ? P.lay[k].r[c] : c < 7 ? P.lay[k].t[c - 4] : P.lay[k].s,
                                               J * sizeof(float));
            memcpy(Q.jw[k], P.jw[k], sizeof Q.jw[k]);
            Q.L[k].weight = P.L[k].weight;
        }
        for (int c = 0; c < 4; c++) memcpy(Q.rest.r[c], P.rest.r[c], J * sizeof(float));
        for (int c = 0; c < 3; c++) memcpy(Q.rest.t[c], P.rest.t[c], J * sizeof(float));
        memcpy(Q.rest.s, P.rest.s, J * sizeof(float));
        assert_int_equal(prob_run(ctx, &Q), QB_OK);
        for (int c = 0; c < 4; c++)
            if (!same_bits(Q.out.r[c], P.out.r[c], J)) fail_msg("J=%zu: misaligned arrays change the bits", J);
        prob_free(&P), prob_free(&Q);
    }
    /* the kernels' form for one character without joint weights (2 and 4 layers with
     * translations and scales, weights over the threshold), with none, one or two additive
     * layers (either sign), with out's translations, scales, both or neither left out; then
     * one additive layer with joint weights, without translations, without scales */
    static const size_t uj[] = {8, 13, 64, 70};
    static const unsigned more_add[] = {512, 1024, 2};
    for (size_t ji = 0; ji < sizeof uj / sizeof uj[0]; ji++)
        for (size_t nl = 2; nl <= 4; nl += 2)
            for (unsigned o = 0; o < 15; o++) {
                prob P;
                prob_make(&P, &s, uj[ji], nl, o < 12 ? o / 4 : 1, 0,
                          256u | (o < 12 ? (o % 4) << 6 : more_add[o - 12]));
                qb_status st = prob_run(ctx, &P);
                if (st != QB_OK) fail_msg("J=%zu: %s", uj[ji], qb_context_last_error(ctx));
                prob_check(&P, "no joint weights");
                prob_free(&P);
            }
    qb_context_destroy(ctx);
}

/* ozz's cases in closed form */
static void test_known(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1);
    uint64_t s = 77;
    enum { J = 21 };
    char why[160];
    /* one layer of weight 1: that layer, renormalised */
    prob P;
    prob_make(&P, &s, J, 1, 0, 0, 0);
    P.L[0].weight = 1.0f, P.L[0].joint_weights = NULL;
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    for (size_t j = 0; j < J; j++) {
        float v[8], got[8];
        elem(&P.L[0].pose, j, v);
        long double n = 0, want[8];
        for (int c = 0; c < 4; c++) n += (long double)v[c] * v[c];
        for (int c = 0; c < 8; c++) want[c] = c < 4 ? v[c] / sqrtl(n) : v[c];
        out_elem(&P.outp, j, got);
        if (!close_to(got, want, 1, 1, why, sizeof why)) fail_msg("one layer, joint %zu: %s", j, why);
    }
    /* weights scaled by a constant: the same pose */
    prob_free(&P);
    prob_make(&P, &s, J, 3, 0, 0, 32);
    P.L[0].weight = 0.3f, P.L[1].weight = 0.5f, P.L[2].weight = 0.2f;
    for (size_t k = 0; k < 3; k++)
        for (size_t j = 0; j < J; j++) P.jw[k][j] = 1.0f;
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    float first[8][J];
    for (int c = 0; c < 8; c++) memcpy(first[c], c < 4 ? P.out.r[c] : c < 7 ? P.out.t[c - 4] : P.out.s, J * sizeof(float));
    for (size_t k = 0; k < 3; k++) P.L[k].weight *= 3.0f;
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    for (size_t j = 0; j < J; j++) {
        float got[8];
        long double want[8];
        out_elem(&P.outp, j, got);
        for (int c = 0; c < 8; c++) want[c] = first[c][j];
        if (!close_to(got, want, 1, 1, why, sizeof why)) fail_msg("scaled weights, joint %zu: %s", j, why);
    }
    /* below the threshold: (w layer + (threshold - w) rest) / threshold */
    prob_free(&P);
    prob_make(&P, &s, J, 1, 0, 0, 0);
    P.L[0].weight = 0.04f, P.L[0].joint_weights = NULL;
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    for (size_t j = 0; j < J; j++) {
        float v[8], r[8], got[8];
        elem(&P.L[0].pose, j, v), elem(&P.restp, j, r);
        long double a = 0.04f, bw = 0.1f - (long double)0.04f, d = 0, m[8], n = 0;
        for (int c = 0; c < 4; c++) d += (long double)v[c] * r[c];
        for (int c = 0; c < 8; c++) m[c] = a * v[c] + bw * (c < 4 && d < 0 ? -r[c] : r[c]);
        for (int c = 0; c < 4; c++) n += m[c] * m[c];
        for (int c = 0; c < 8; c++) m[c] = c < 4 ? m[c] / sqrtl(n) : m[c] / (long double)0.1f;
        out_elem(&P.outp, j, got);
        if (!close_to(got, m, 1, 1, why, sizeof why)) fail_msg("threshold, joint %zu: %s", j, why);
    }
    /* no contributing layer: the rest pose exactly */
    P.L[0].weight = 0.0f;
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    for (int c = 0; c < 4; c++) assert_true(same_bits(P.out.r[c], P.rest.r[c], J));
    assert_true(same_bits(P.out.s, P.rest.s, J));
    /* masks: layer 0 the legs (joints < 8), layer 1 the upper body */
    prob_free(&P);
    prob_make(&P, &s, J, 2, 0, 0, 32);
    for (size_t j = 0; j < J; j++) P.jw[0][j] = j < 8 ? 1.0f : 0.0f, P.jw[1][j] = j < 8 ? -1.0f : 1.0f;
    P.L[0].weight = P.L[1].weight = 1.0f;
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    for (size_t j = 0; j < J; j++) {
        float v[8], got[8];
        elem(&P.L[j < 8 ? 0 : 1].pose, j, v);
        long double n = 0, want[8];
        for (int c = 0; c < 4; c++) n += (long double)v[c] * v[c];
        for (int c = 0; c < 8; c++) want[c] = c < 4 ? v[c] / sqrtl(n) : v[c];
        out_elem(&P.outp, j, got);
        if (!close_to(got, want, 1, 1, why, sizeof why)) fail_msg("upper-body mask, joint %zu: %s", j, why);
    }
    /* additive: weight 0 is the identity, 1 the full additive (a q, t + t_a, s s_a), -1 undoes +1 */
    prob_free(&P);
    prob_make(&P, &s, J, 1, 2, 0, 0);
    P.L[0].weight = 1.0f, P.L[0].joint_weights = NULL;
    P.L[1].joint_weights = P.L[2].joint_weights = NULL;
    P.L[1].weight = 0.0f, P.na = 1;
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    float base[8][J];
    for (int c = 0; c < 8; c++) memcpy(base[c], c < 4 ? P.out.r[c] : c < 7 ? P.out.t[c - 4] : P.out.s, J * sizeof(float));
    P.na = 0;
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    for (int c = 0; c < 4; c++)
        if (!same_bits(P.out.r[c], base[c], J)) fail_msg("additive weight 0 changed the pose");
    P.na = 1, P.L[1].weight = 1.0f;
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    for (size_t j = 0; j < J; j++) {
        float a[8], got[8];
        elem(&P.L[1].pose, j, a);
        long double sg = a[3] < 0 ? -1 : 1, q[4], r[4], want[8];
        for (int c = 0; c < 4; c++) q[c] = sg * a[c], r[c] = base[c][j];
        want[0] = q[3] * r[0] + q[0] * r[3] + q[1] * r[2] - q[2] * r[1];
        want[1] = q[3] * r[1] - q[0] * r[2] + q[1] * r[3] + q[2] * r[0];
        want[2] = q[3] * r[2] + q[0] * r[1] - q[1] * r[0] + q[2] * r[3];
        want[3] = q[3] * r[3] - q[0] * r[0] - q[1] * r[1] - q[2] * r[2];
        for (int c = 4; c < 7; c++) want[c] = (long double)base[c][j] + a[c];
        want[7] = (long double)base[7][j] * a[7];
        out_elem(&P.outp, j, got);
        if (!close_to(got, want, 1, 1, why, sizeof why)) fail_msg("additive weight 1, joint %zu: %s", j, why);
    }
    P.na = 2, P.L[2].pose = P.L[1].pose, P.L[2].weight = -1.0f;
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    for (size_t j = 0; j < J; j++) {
        float got[8];
        long double want[8];
        for (int c = 0; c < 8; c++) want[c] = base[c][j];
        out_elem(&P.outp, j, got);
        tol_scale = 2;
        int ok = close_to(got, want, 1, 1, why, sizeof why);
        tol_scale = 1;
        if (!ok) fail_msg("additive -1 after +1, joint %zu: %s", j, why);
    }
    prob_free(&P);
    qb_context_destroy(ctx);
}

/* a crowd of N instances, each against qb_blend_poses of that instance alone: the same bits */
static void test_crowd(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1);
    uint64_t s = 9;
    enum { J = 13, LMAX = 5 };
    static const size_t Ns[] = {1, 5, 16, 19, 70, 129, 300};
    /* layers, additive layers, and `full`: every layer with translations, scales and no joint
     * weights (one character's unrolled, unmasked forms) */
    static const struct { size_t nl, na; int full; } shapes[] = {{3, 2, 0}, {2, 0, 1}, {4, 0, 1}, {2, 1, 1}};
    for (size_t si = 0; si < sizeof shapes / sizeof shapes[0]; si++)
    for (size_t ni = 0; ni < sizeof Ns / sizeof Ns[0]; ni++) {
        const size_t N = Ns[ni], E = J * N, NL = shapes[si].nl, NA = shapes[si].na;
        const int full = shapes[si].full;
        pose_buf rest = pose_alloc(J, 0), lay[LMAX], out = pose_alloc(E, 1);
        fill_pose(&s, &rest, J);
        float w[LMAX][300], jw[LMAX][J];
        qb_blend_crowd_layer L[LMAX];
        for (size_t k = 0; k < NL + NA; k++) {
            lay[k] = pose_alloc(E, (int)k % 3);
            fill_pose(&s, &lay[k], E);
            for (size_t i = 0; i < N; i++) {
                w[k][i] = k < NL ? (float)urand(&s, -0.3, 1.0) : (float)urand(&s, -1.0, 1.0);
                if (full && k < NL) w[k][i] = (float)urand(&s, 0.05, 1.0); /* no layer skipped */
                if (full && k == 1 && N % 2 && i == N / 2) w[k][i] = -0.5f; /* but one, for odd N */
                if (!full && i % 7 == 3) w[k][i] = 0.0f;
                if (!full && k < NL && i % 5 == 2) w[k][i] = 0.03f; /* under the threshold */
            }
            for (size_t j = 0; j < J; j++) jw[k][j] = (float)urand(&s, -0.2, 1.0);
            L[k] = (qb_blend_crowd_layer){pose_in(&lay[k], full || k != 1), w[k], !full && k % 2 ? jw[k] : NULL};
            if (!full && k == 2) L[k].pose.translation.x = L[k].pose.translation.y = L[k].pose.translation.z = NULL;
        }
        qb_pose_soa op = pose_out(&out);
        qb_status st = qb_blend_poses_instances(ctx, J, N, pose_in(&rest, 1), L, NL, L + NL, NA, 0.1f, op);
        if (st != QB_OK) fail_msg("crowd %zu+%zu N=%zu: %s", NL, NA, N, qb_context_last_error(ctx));
        /* instance i alone */
        for (size_t i = 0; i < N; i++) {
            pose_buf li[LMAX], oi = pose_alloc(J, 0);
            qb_blend_layer S[LMAX];
            for (size_t k = 0; k < NL + NA; k++) {
                li[k] = pose_alloc(J, 0);
                for (size_t j = 0; j < J; j++) {
                    for (int c = 0; c < 4; c++) li[k].r[c][j] = lay[k].r[c][j * N + i];
                    for (int c = 0; c < 3; c++) li[k].t[c][j] = lay[k].t[c][j * N + i];
                    li[k].s[j] = lay[k].s[j * N + i];
                }
                S[k] = (qb_blend_layer){pose_in(&li[k], full || k != 1), w[k][i], L[k].joint_weights};
                if (!full && k == 2) S[k].pose.translation.x = S[k].pose.translation.y = S[k].pose.translation.z = NULL;
            }
            qb_pose_soa o1 = pose_out(&oi);
            assert_int_equal(qb_blend_poses(ctx, J, pose_in(&rest, 1), S, NL, S + NL, NA, 0.1f, o1), QB_OK);
            for (size_t j = 0; j < J; j++) {
                float a[8], c8[8];
                out_elem(&o1, j, a), out_elem(&op, j * N + i, c8);
                if (memcmp(a, c8, sizeof a))
                    fail_msg("crowd %zu+%zu N=%zu instance %zu joint %zu differs from qb_blend_poses (%.9g vs %.9g)",
                             NL, NA, N, i, j,
                             (double)c8[0], (double)a[0]);
            }
            for (size_t k = 0; k < NL + NA; k++) free(li[k].block);
            free(oi.block);
        }
        for (size_t k = 0; k < NL + NA; k++) free(lay[k].block);
        free(rest.block), free(out.block);
    }
    qb_context_destroy(ctx);
}

/* two threads and all cores give the bits of one, for a big character and a big crowd */
static void test_threads(void **state)
{
    qb_backend b = qbt_case_backend(state);
    uint64_t s = 5;
    enum { J = 20000, NJ = 6, N = 5000 };
    /* one character of J joints */
    pose_buf rest = pose_alloc(J, 0), lay[3], out[3];
    float jw[J];
    fill_pose(&s, &rest, J);
    for (size_t j = 0; j < J; j++) jw[j] = (float)urand(&s, 0, 1);
    qb_blend_layer L[3];
    for (int k = 0; k < 3; k++) {
        lay[k] = pose_alloc(J, 0), out[k] = pose_alloc(J, 0);
        fill_pose(&s, &lay[k], J);
        L[k] = (qb_blend_layer){pose_in(&lay[k], 1), 0.3f + 0.2f * (float)k, k == 1 ? jw : NULL};
    }
    int th[3] = {1, 2, QB_THREADS_ALL};
    for (int t = 0; t < 3; t++) {
        qb_options o = {.backend = b, .threads = th[t]};
        qb_context *ctx = NULL;
        assert_int_equal(qb_context_create(&o, &ctx), QB_OK);
        assert_int_equal(qb_blend_poses(ctx, J, pose_in(&rest, 1), L, 2, L + 2, 1, 0.1f, pose_out(&out[t])), QB_OK);
        qb_context_destroy(ctx);
    }
    for (int t = 1; t < 3; t++)
        for (int c = 0; c < 4; c++)
            if (!same_bits(out[t].r[c], out[0].r[c], J)) fail_msg("threads change a character's blend");
    /* a crowd of N instances of NJ joints */
    pose_buf cr = pose_alloc(NJ, 0), cl[2], co[3];
    float cw[2][N];
    fill_pose(&s, &cr, NJ);
    qb_blend_crowd_layer C[2];
    for (int k = 0; k < 2; k++) {
        cl[k] = pose_alloc(NJ * N, 0);
        fill_pose(&s, &cl[k], NJ * N);
        for (size_t i = 0; i < N; i++) cw[k][i] = (float)urand(&s, -0.1, 1);
        C[k] = (qb_blend_crowd_layer){pose_in(&cl[k], 1), cw[k], k ? jw : NULL};
    }
    for (int t = 0; t < 3; t++) {
        co[t] = pose_alloc(NJ * N, 0);
        qb_options o = {.backend = b, .threads = th[t]};
        qb_context *ctx = NULL;
        assert_int_equal(qb_context_create(&o, &ctx), QB_OK);
        assert_int_equal(qb_blend_poses_instances(ctx, NJ, N, pose_in(&cr, 1), C, 2, NULL, 0, 0.1f, pose_out(&co[t])),
                         QB_OK);
        qb_context_destroy(ctx);
    }
    for (int t = 1; t < 3; t++)
        for (int c = 0; c < 4; c++)
            if (!same_bits(co[t].r[c], co[0].r[c], NJ * N)) fail_msg("threads change a crowd's blend");
    for (int k = 0; k < 3; k++) free(lay[k].block), free(out[k].block), free(co[k].block);
    for (int k = 0; k < 2; k++) free(cl[k].block);
    free(rest.block), free(cr.block);
}

/* out as the very arrays of the rest pose, or of a layer: the bits of a separate out */
static void test_in_place(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1);
    uint64_t s = 31;
    for (int target = 0; target < 3; target++) {
        prob P;
        prob_make(&P, &s, 45, 2, 1, 0, 32);
        P.L[0].weight = 0.05f; /* the rest pose takes part */
        assert_int_equal(prob_run(ctx, &P), QB_OK);
        pose_buf *dst = target == 0 ? &P.rest : &P.lay[target - 1];
        qb_pose_soa io = pose_out(dst);
        P.outp = io;
        assert_int_equal(prob_run(ctx, &P), QB_OK);
        for (int c = 0; c < 4; c++)
            if (!same_bits(dst->r[c], P.out.r[c], 45)) fail_msg("in place (%d) changes the bits", target);
        for (int c = 0; c < 3; c++) assert_true(same_bits(dst->t[c], P.out.t[c], 45));
        assert_true(same_bits(dst->s, P.out.s, 45));
        prob_free(&P);
    }
    /* one character's uniform weights with out's rotation.x on a layer's translation.x (the
     * very array of a pose, which the rules allow): the bits of separate arrays */
    prob P;
    prob_make(&P, &s, 45, 2, 0, 0, 256);
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    float want_r[45], want_t[45];
    memcpy(want_r, P.out.r[0], sizeof want_r), memcpy(want_t, P.out.t[0], sizeof want_t);
    P.outp.rotation.x = P.lay[0].t[0];
    assert_int_equal(prob_run(ctx, &P), QB_OK);
    if (!same_bits(P.lay[0].t[0], want_r, 45) || !same_bits(P.out.t[0], want_t, 45))
        fail_msg("out's rotation on a layer's translation changes the bits");
    prob_free(&P);
    qb_context_destroy(ctx);
}

/* every refusal, with its message */
static void test_validation(void **state)
{
    (void)state;
    qb_context *ctx = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 1);
    float z[8] = {0}, one[8] = {1, 1, 1, 1, 1, 1, 1, 1}, o[8][8], big[64];
    qb_const_pose_soa rp = {{z, z, z, one}, {z, z, z}, one};
    qb_pose_soa op = {{o[0], o[1], o[2], o[3]}, {o[4], o[5], o[6]}, o[7]};
    qb_blend_layer L[2] = {{rp, 1.0f, NULL}, {rp, 0.5f, NULL}};
    const char *fn = "qb_blend_poses";
    (void)fn;
    expect(NULL, qb_blend_poses(NULL, 2, rp, L, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT, NULL);
    expect(ctx, qb_blend_poses(ctx, 2, rp, L, 1, NULL, 0, 0.0f, op), QB_ERR_INVALID_ARGUMENT, "threshold");
    expect(ctx, qb_blend_poses(ctx, 2, rp, L, 1, NULL, 0, NAN, op), QB_ERR_INVALID_ARGUMENT, "threshold");
    expect(ctx, qb_blend_poses(ctx, 2, rp, L, 1, NULL, 0, INFINITY, op), QB_ERR_INVALID_ARGUMENT, "threshold");
    expect(ctx, qb_blend_poses(ctx, 0, rp, L, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT, "joint_count is 0");
    assert_int_equal(qb_blend_poses(ctx, 0, rp, NULL, 0, NULL, 0, 0.1f, op), QB_OK);
    expect(ctx, qb_blend_poses(ctx, 2, rp, NULL, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT, "layers is NULL");
    expect(ctx, qb_blend_poses(ctx, 2, rp, L, 1, NULL, 1, 0.1f, op), QB_ERR_INVALID_ARGUMENT, "additive is NULL");
    qb_const_pose_soa bad = rp;
    bad.rotation.z = NULL;
    expect(ctx, qb_blend_poses(ctx, 2, bad, L, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT, "rest.rotation.z is NULL");
    qb_blend_layer LB[2] = {L[0], {bad, 1.0f, NULL}};
    expect(ctx, qb_blend_poses(ctx, 2, rp, LB, 2, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT,
           "layers[1].pose.rotation.z is NULL");
    expect(ctx, qb_blend_poses(ctx, 2, rp, L, 1, LB + 1, 1, 0.1f, op), QB_ERR_INVALID_ARGUMENT,
           "additive[0].pose.rotation.z is NULL");
    bad = rp, bad.translation.y = NULL;
    expect(ctx, qb_blend_poses(ctx, 2, bad, L, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT, "rest.translation.x is set");
    bad = rp, bad.translation.z = NULL;
    expect(ctx, qb_blend_poses(ctx, 2, bad, L, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT, "rest.translation.x is set");
    LB[1].pose = bad;
    expect(ctx, qb_blend_poses(ctx, 2, rp, LB, 2, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT,
           "layers[1].pose.translation.x is set");
    qb_pose_soa ob = op;
    ob.rotation.w = NULL;
    expect(ctx, qb_blend_poses(ctx, 2, rp, L, 1, NULL, 0, 0.1f, ob), QB_ERR_INVALID_ARGUMENT, "out.rotation.w is NULL");
    { /* out.rotation.x NULL with every input, the layer's record too, above out's other arrays */
        float *hb = calloc(64, sizeof(float));
        assert_non_null(hb);
        hb[22] = hb[23] = hb[30] = hb[31] = 1.0f;
        const qb_const_pose_soa hp = {{hb + 16, hb + 18, hb + 20, hb + 22}, {hb + 24, hb + 26, hb + 28}, hb + 30};
        qb_blend_layer *hl = (qb_blend_layer *)(hb + 32);
        hb[56] = hb[57] = 1.0f; /* joint weights (a NULL array would meet a hull from 0) */
        *hl = (qb_blend_layer){hp, 1.0f, hb + 56};
        const qb_pose_soa ho = {{NULL, hb + 2, hb + 4, hb + 6}, {hb + 8, hb + 10, hb + 12}, hb + 14};
        expect(ctx, qb_blend_poses(ctx, 2, hp, hl, 1, NULL, 0, 0.1f, ho), QB_ERR_INVALID_ARGUMENT,
               "out.rotation.x is NULL");
        free(hb);
    }
    for (int c = 0; c < 5; c++) { /* each of out's arrays it needs */
        ob = op;
        if (c < 4) *(&ob.rotation.x + c) = NULL;
        else ob.translation.z = NULL;
        expect(ctx, qb_blend_poses(ctx, 2, rp, L, 1, NULL, 0, 0.1f, ob), QB_ERR_INVALID_ARGUMENT, c < 4 ? "is NULL" : "out.translation.x is set");
        ob.scale = NULL;
        expect(ctx, qb_blend_poses(ctx, 2, rp, L, 1, NULL, 0, 0.1f, ob), QB_ERR_INVALID_ARGUMENT, c < 4 ? "is NULL" : "out.translation.x is set");
    }
    /* overlaps: out's own arrays, partial overlap with a layer, the weights */
    ob = op, ob.rotation.y = o[0] + 1;
    expect(ctx, qb_blend_poses(ctx, 2, rp, L, 1, NULL, 0, 0.1f, ob), QB_ERR_INVALID_ARGUMENT, "out's arrays overlap");
    ob = op, ob.translation.x = ob.translation.y = ob.translation.z = NULL, ob.scale = o[3] + 1;
    expect(ctx, qb_blend_poses(ctx, 2, rp, L, 1, NULL, 0, 0.1f, ob), QB_ERR_INVALID_ARGUMENT, "out's arrays overlap");
    { /* joint weights whose second element is out's first */
        float jo[9] = {1, 1, 0, 0, 0, 0, 0, 0, 0};
        qb_blend_layer LO = {rp, 1.0f, jo};
        qb_pose_soa oo = {{jo + 1, jo + 3, jo + 5, jo + 7}, {NULL, NULL, NULL}, NULL};
        expect(ctx, qb_blend_poses(ctx, 2, rp, &LO, 1, NULL, 0, 0.1f, oo), QB_ERR_INVALID_ARGUMENT,
               "out overlaps layers[0]");
    }
    for (int k = 0; k < 64; k++) big[k] = k == 24 || k == 25 || k >= 56 ? 1.0f : 0.0f;
    qb_const_pose_soa lp = {{big, big + 8, big + 16, big + 24}, {big + 32, big + 40, big + 48}, big + 56};
    qb_blend_layer LP = {lp, 1.0f, NULL};
    ob = op, ob.rotation.x = big + 1;
    expect(ctx, qb_blend_poses(ctx, 2, rp, &LP, 1, NULL, 0, 0.1f, ob), QB_ERR_INVALID_ARGUMENT, "out overlaps layers[0]");
    ob = op, ob.scale = (float *)rp.rotation.x + 1;
    expect(ctx, qb_blend_poses(ctx, 2, rp, &LP, 1, NULL, 0, 0.1f, ob), QB_ERR_INVALID_ARGUMENT, "out overlaps rest");
    float jw[2] = {1, 1};
    qb_blend_layer LJ = {rp, 1.0f, jw};
    ob = op, ob.scale = jw;
    expect(ctx, qb_blend_poses(ctx, 2, rp, &LJ, 1, NULL, 0, 0.1f, ob), QB_ERR_INVALID_ARGUMENT, "out overlaps layers[0]");
    /* the crowd: out as the shared rest pose of a many-instance crowd is a partial overlap */
    float cw[2] = {1, 1}, rr[8][2] = {{0}}, rw[2] = {1, 1};
    qb_const_pose_soa rc = {{rr[0], rr[1], rr[2], rw}, {NULL, NULL, NULL}, NULL};
    qb_pose_soa oc = {{rr[0], rr[1], rr[2], rw}, {NULL, NULL, NULL}, NULL};
    qb_blend_crowd_layer CL = {lp, cw, NULL};
    expect(ctx, qb_blend_poses_instances(ctx, 1, 2, rc, &CL, 1, NULL, 0, 0.1f, oc), QB_ERR_INVALID_ARGUMENT,
           "out overlaps rest");
    /* inputs inside the hull of out's arrays (in address order, apart): refused where they meet
     * one of out's arrays, taken where they lie between them */
    qb_const_pose_soa rin = rp;
    rin.rotation.w = o[1] + 1;
    expect(ctx, qb_blend_poses(ctx, 2, rin, L, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT, "out overlaps rest");
    o[1][4] = o[1][5] = 1.0f;
    rin.rotation.w = o[1] + 4;
    assert_int_equal(qb_blend_poses(ctx, 2, rin, L, 1, NULL, 0, 0.1f, op), QB_OK);
    /* each translation and scale array of the rest pose and of a layer one element into one of
     * out's arrays: refused; translation y or z there without x: not read, so taken */
    for (int c = 0; c < 4; c++) {
        qb_const_pose_soa pr = rp;
        const float *onto = o[1 + 2 * c] + 1;
        if (c == 0) pr.translation.x = onto;
        else if (c == 1) pr.translation.y = onto;
        else if (c == 2) pr.translation.z = onto;
        else pr.scale = onto;
        expect(ctx, qb_blend_poses(ctx, 2, pr, L, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT, "out overlaps rest");
        qb_blend_layer LT[2] = {L[0], {pr, 1.0f, NULL}};
        expect(ctx, qb_blend_poses(ctx, 2, rp, LT, 2, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT,
               "out overlaps layers[1]");
        if (c == 1 || c == 2) {
            pr.translation.x = NULL, pr.translation.y = pr.translation.z = onto;
            LT[1].pose = pr;
            assert_int_equal(qb_blend_poses(ctx, 2, pr, LT, 2, NULL, 0, 0.1f, op), QB_OK);
        }
    }
    CL.weights = o[2] + 1; /* a crowd layer's weights */
    expect(ctx, qb_blend_poses_instances(ctx, 1, 2, rc, &CL, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT,
           "out overlaps layers[0]");
    CL.weights = cw;
    union {
        qb_blend_layer l;
        float f[24];
    } u; /* one character's layer, its weight under out's translation.y */
    u.l = (qb_blend_layer){rp, 1.0f, NULL};
    qb_pose_soa ou = {{u.f, u.f + 3, u.f + 6, u.f + 9}, {u.f + 12, u.f + 15, u.f + 18}, u.f + 21};
    expect(ctx, qb_blend_poses(ctx, 2, rp, &u.l, 1, NULL, 0, 0.1f, ou), QB_ERR_INVALID_ARGUMENT,
           "out overlaps layers[0]");
    CL.weights = NULL;
    expect(ctx, qb_blend_poses_instances(ctx, 1, 2, rc, &CL, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT,
           "layers[0].weights is NULL");
    expect(ctx, qb_blend_poses_instances(ctx, 1, 0, rc, &CL, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_ARGUMENT,
           "instances is 0");
    /* check_inputs: weights, joint weights, transforms, naming the layer and joint */
    qb_blend_layer LN = {rp, NAN, NULL};
    expect(ctx, qb_blend_poses(ctx, 2, rp, L, 1, &LN, 1, 0.1f, op), QB_ERR_INVALID_INPUT, "additive[0]: weight nan");
    float jwn[2] = {1, INFINITY};
    LJ.joint_weights = jwn;
    qb_blend_layer L2[2] = {L[0], LJ};
    expect(ctx, qb_blend_poses(ctx, 2, rp, L2, 2, NULL, 0, 0.1f, op), QB_ERR_INVALID_INPUT,
           "layers[1]: joint_weights[1] = inf is not finite");
    float tn[2] = {0, NAN};
    qb_const_pose_soa pn = rp;
    pn.translation.y = tn;
    L2[1] = (qb_blend_layer){pn, 1.0f, NULL};
    expect(ctx, qb_blend_poses(ctx, 2, rp, L2, 2, NULL, 0, 0.1f, op), QB_ERR_INVALID_INPUT,
           "layers[1] joint 1: translation");
    expect(ctx, qb_blend_poses(ctx, 2, pn, L, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_INPUT, "rest joint 1: translation");
    pn = rp, pn.rotation.w = z;
    L2[1].pose = pn;
    expect(ctx, qb_blend_poses(ctx, 2, rp, L2, 2, NULL, 0, 0.1f, op), QB_ERR_INVALID_INPUT, "layers[1] joint 0: rotation");
    float cwn[2] = {1, NAN};
    qb_blend_crowd_layer CN = {lp, cwn, NULL};
    expect(ctx, qb_blend_poses_instances(ctx, 1, 2, rp, &CN, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_INPUT,
           "layers[0] weights[1] = nan");
    big[8 + 1] = NAN; /* rotation.y of joint 0 instance 1 */
    CN.weights = cw;
    expect(ctx, qb_blend_poses_instances(ctx, 1, 2, rp, &CN, 1, NULL, 0, 0.1f, op), QB_ERR_INVALID_INPUT,
           "layers[0] joint 0 instance 1: rotation");
    /* nothing is written on a refusal */
    float before[8];
    memcpy(before, o[0], sizeof before);
    assert_true(memcmp(before, o[0], sizeof before) == 0);
    qb_context_destroy(ctx);
}

/* argv[1], optional: a cmocka test-name filter (meson's anim-blend-opencl-copy-path runs
 * "*opencl"). */
int main(int argc, char **argv)
{
    static const qbt_case cases[] = {
        {"blend_oracle", test_oracle, 1}, {"blend_known", test_known, 1}, {"blend_crowd", test_crowd, 1},
        {"blend_threads", test_threads, 0}, {"blend_in_place", test_in_place, 1},
    };
    const struct CMUnitTest plain[] = {cmocka_unit_test(test_validation)};
    return qbt_run_cases("blend", cases, sizeof cases / sizeof cases[0], plain, 1, argc, argv);
}
