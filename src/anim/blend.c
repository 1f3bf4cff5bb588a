/*
 * Pose blending (qb_blend_poses, qb_blend_poses_instances): ozz-animation's BlendingJob with
 * exact normalisation (formulas in include/qbatch/qbatch_anim.h). The API checks, then the
 * context's executor runs one qb_blend_job (src/anim_jobs.h): one row of joint lanes for a
 * character, one row a joint of instance lanes for a crowd.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "checks.h"

/* a layer of either form, as the checks see it */
typedef struct {
    const qb_const_pose_soa *pose; /* the caller's layer's */
    const float *w;                /* one float (a character) or N (a crowd) */
    const float *jw;
} layer_in;

/* the caller's layers and additive layers, of one form: one (a character) or many (a crowd) */
typedef struct {
    const qb_blend_layer *one, *one_add;
    const qb_blend_crowd_layer *many, *many_add;
    size_t nl;
} layers_ref;

/* layer k of the layers then the additive layers, as the checks see it */
static inline layer_in lay(const layers_ref *r, size_t k)
{
    if (r->many) {
        const qb_blend_crowd_layer *l = k < r->nl ? &r->many[k] : &r->many_add[k - r->nl];
        return (layer_in){&l->pose, l->weights, l->joint_weights};
    }
    const qb_blend_layer *l = k < r->nl ? &r->one[k] : &r->one_add[k - r->nl];
    return (layer_in){&l->pose, &l->weight, l->joint_weights};
}

typedef struct {
    const char *what; /* "layers", "additive", "rest" */
    size_t k, N;
    int crowd;
} elem_name;

static void name_elem(char *buf, size_t len, size_t e, const void *arg)
{
    const elem_name *a = arg;
    char head[40];
    if (a->k == SIZE_MAX) snprintf(head, sizeof head, "%s", a->what);
    else snprintf(head, sizeof head, "%s[%zu]", a->what, a->k);
    if (a->crowd) snprintf(buf, len, "%s joint %zu instance %zu", head, e / a->N, e % a->N);
    else snprintf(buf, len, "%s joint %zu", head, e);
}

typedef struct {
    const void *p;
    size_t bytes;
    int pose; /* a pose array: out may be it exactly */
} span;

/* & rather than &&: the addresses compare unpredictably, so each comparison as a branch
 * would be a coin toss for the predictor */
static int overlaps(const span *a, const span *b)
{
    uintptr_t a0 = (uintptr_t)a->p, b0 = (uintptr_t)b->p;
    return (a0 < b0 + b->bytes) & (b0 < a0 + a->bytes);
}

/* a shares memory with b other than as the very same pose array */
static int clashes(const span *a, const span *b)
{
    return overlaps(a, b) & !(b->pose & (a->p == b->p) & (a->bytes == b->bytes));
}

/* a pose's arrays: rotation required, translation all three or none */
static inline int pose_arrays_ok(const qb_const_pose_soa *p)
{
    return (p->rotation.x != NULL) & (p->rotation.y != NULL) & (p->rotation.z != NULL) & (p->rotation.w != NULL) &
           !(p->translation.x && (!p->translation.y || !p->translation.z));
}

/* the refusal of a pose that fails pose_arrays_ok, named `what` (`what`[k].pose for
 * k != SIZE_MAX) */
static qb_status pose_arrays_fail(qb_context *ctx, const char *fn, const char *what, size_t k, qb_const_pose_soa p)
{
    const float *r[4] = {p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w};
    int bad = -1;
    for (int c = 0; c < 4 && bad < 0; c++)
        if (!r[c]) bad = c;
    char name[48];
    if (k == SIZE_MAX) snprintf(name, sizeof name, "%s", what);
    else snprintf(name, sizeof name, "%s[%zu].pose", what, k);
    if (bad >= 0) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s.rotation.%c is NULL", fn, name, "xyzw"[bad]);
    return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                   "%s: %s.translation.x is set but y or z is NULL (all three or none)", fn, name);
}

static size_t pose_spans(qb_const_pose_soa p, size_t bytes, span *s)
{
    const float *c[8] = {p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w,
                         p.translation.x, p.translation.y, p.translation.z, p.scale};
    size_t n = 0;
    for (int k = 0; k < 8; k++)
        if (c[k] && (k < 4 || k == 7 || p.translation.x)) s[n++] = (span){c[k], bytes, 1};
    return n;
}

static qb_status check_values(qb_context *ctx, const char *fn, const char *what, const layers_ref *in, size_t k0,
                              size_t nl, size_t J, size_t N, int crowd)
{
    qb_status st;
    for (size_t k = 0; k < nl; k++) {
        const layer_in l = lay(in, k0 + k);
        for (size_t i = 0; i < (crowd ? N : 1); i++)
            if (!isfinite(l.w[i])) {
                if (crowd)
                    return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: %s[%zu] weights[%zu] = %g is not finite", fn,
                                   what, k, i, (double)l.w[i]);
                return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: %s[%zu]: weight %g is not finite", fn, what, k,
                               (double)l.w[i]);
            }
        if (l.jw)
            for (size_t j = 0; j < J; j++)
                if (!isfinite(l.jw[j]))
                    return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: %s[%zu]: joint_weights[%zu] = %g is not finite",
                                   fn, what, k, j, (double)l.jw[j]);
        qb_field f[3];
        qb_pose_fields(*l.pose, f);
        f[0].kind = QB_FIELD_NONZERO_QUAT;
        elem_name en = {what, k, N, crowd};
        if ((st = qb_check_fields(ctx, fn, f, 3, J * N, name_elem, &en))) return st;
    }
    return QB_OK;
}

/*
 * The argument rules of blend() one by one, in their order, with their messages: called only
 * where its one-pass verdict flags something (a refusal, or out in place of an input pose, or
 * out's arrays out of address order), so that the common call pays for the verdict alone.
 * QB_OK when nothing is refused.
 */
static __attribute__((noinline, cold)) qb_status blend_rules(qb_context *ctx, const char *fn, size_t J, size_t N,
                                                             int crowd, const qb_const_pose_soa *rest,
                                                             const layers_ref *in, size_t nl, size_t na,
                                                             const qb_const_pose_soa *oc)
{
    if (!pose_arrays_ok(rest)) return pose_arrays_fail(ctx, fn, "rest", SIZE_MAX, *rest);
    if (!pose_arrays_ok(oc)) return pose_arrays_fail(ctx, fn, "out", SIZE_MAX, *oc);
    for (size_t k = 0; k < nl + na; k++) {
        const layer_in l = lay(in, k);
        if (!pose_arrays_ok(l.pose))
            return pose_arrays_fail(ctx, fn, k < nl ? "layers" : "additive", k < nl ? k : k - nl, *l.pose);
        if (!l.w)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s[%zu].weights is NULL", fn,
                           k < nl ? "layers" : "additive", k < nl ? k : k - nl);
    }
    /* out's arrays: disjoint from one another (E bytes each); each an input pose array of its
     * own size exactly (in place) or disjoint from every input */
    const size_t E = J * N * sizeof(float);
    span os[8];
    const size_t no = pose_spans(*oc, E, os);
    for (size_t a = 1; a < no; a++) { /* by address */
        span p = os[a];
        size_t b = a;
        for (; b > 0 && (uintptr_t)os[b - 1].p > (uintptr_t)p.p; b--) os[b] = os[b - 1];
        os[b] = p;
    }
    for (size_t a = 1; a < no; a++)
        if ((uintptr_t)os[a].p - (uintptr_t)os[a - 1].p < E)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: out's arrays overlap", fn);
    for (size_t k = 0; k <= nl + na; k++) {
        span is[10];
        const layer_in l = k < nl + na ? lay(in, k) : (layer_in){rest, NULL, NULL};
        size_t ni = pose_spans(*l.pose, k < nl + na ? E : J * sizeof(float), is);
        if (k < nl + na) {
            is[ni++] = (span){l.w, (crowd ? N : 1) * sizeof(float), 0};
            if (l.jw) is[ni++] = (span){l.jw, J * sizeof(float), 0};
        }
        for (size_t a = 0; a < no; a++)
            for (size_t b = 0; b < ni; b++)
                if (clashes(&os[a], &is[b])) {
                    if (k == nl + na) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: out overlaps rest", fn);
                    return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: out overlaps %s[%zu] (only the very "
                                   "arrays of one pose may be shared)", fn, k < nl ? "layers" : "additive",
                                   k < nl ? k : k - nl);
                }
    }
    return QB_OK;
}

/* both forms' argument rules, checks and job; crowd is a constant where it is inlined */
static inline __attribute__((always_inline)) qb_status
blend(qb_context *ctx, const char *fn, size_t J, size_t N, const int crowd, const qb_const_pose_soa *rest,
      const layers_ref *in, size_t nl, size_t na, float threshold, const qb_pose_soa *out)
{
    qb_status st;
    if (!(threshold > 0) || !isfinite(threshold))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: threshold %g is not finite and > 0", fn, (double)threshold);
    if (J == 0 || N == 0) {
        if (nl + na == 0) return QB_OK;
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s is 0 with layers", fn,
                       J == 0 ? "joint_count" : "instances");
    }
    size_t JN;
    if (__builtin_mul_overflow(J, N, &JN) || JN > SIZE_MAX / 64) /* no division: slow on every x86 */
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %zu joints x %zu instances is too large", fn, J, N);
    const size_t nk = nl + na, E = JN * sizeof(float), wb = (crowd ? N : 1) * sizeof(float), jwb = J * sizeof(float);
    qb_blend_src stack[16], *src = nk <= 16 ? stack : malloc(nk * sizeof *src);
    if (!src) return qb_fail(ctx, QB_ERR_OUT_OF_MEMORY, "%s: no memory for %zu layers", fn, nk);
    /*
     * The argument rules as one verdict without branches, the backend's take
     * (qb_blend_take_lanes, src/anim_jobs.h), which also copies the arguments into the job:
     * every pose's arrays present; out's arrays in address order, each E or more bytes past the
     * one before (arrays allocated in turn or cut from one block are), so disjoint; and no
     * input array in the hull of out's. blend_rules() judges what it flags: out in place of an
     * input pose, or its arrays in another order, are allowed there.
     */
    qb_blend_job jb;
    const qb_blend_args args = {rest, out, crowd ? (const void *)in->many : (const void *)in->one,
                                crowd ? (const void *)in->many_add : (const void *)in->one_add,
                                nl, na, E, jwb, wb, crowd};
    const int flag = ctx->anim->blend_take(&args, &jb, src);
    /* what the kernels would otherwise find out in every block, found here once: ts, every kept
     * layer has translations and scales; uni, no joint weights; aw, the weights' sum in the
     * kernels' order. One character's normal layers of weight <= 0 (or NaN) contribute nothing
     * and are left out of src (the take copied every one, for its verdict). */
    size_t lj = 0;
    int ts = 1, uni = !crowd;
    float aw = 0.0f;
    for (size_t k = 0; k < nl; k++) {
        const qb_const_pose_soa *p;
        int keep = 1;
        if (crowd) {
            p = &in->many[k].pose;
        } else {
            const qb_blend_layer *l = &in->one[k];
            p = &l->pose;
            keep = l->weight > 0;
            aw = keep ? (lj == 0 ? l->weight : aw + l->weight) : aw;
            uni &= (!keep) | (l->joint_weights == NULL);
        }
        ts &= (!keep) | ((p->translation.x != NULL) & (p->scale != NULL));
        lj += (size_t)keep;
    }
    if (lj < nl) {
        size_t d = 0;
        for (size_t k = 0; k < nl; k++)
            if (in->one[k].weight > 0) src[d++] = src[k];
        for (size_t k = 0; k < na; k++) src[d++] = src[nl + k];
    }
    if (flag) {
        const qb_const_pose_soa oc = {{out->rotation.x, out->rotation.y, out->rotation.z, out->rotation.w},
                                      {out->translation.x, out->translation.y, out->translation.z}, out->scale};
        if ((st = blend_rules(ctx, fn, J, N, crowd, rest, in, nl, na, &oc))) goto done;
    }
    if (ctx->check_inputs) {
        if ((st = check_values(ctx, fn, "layers", in, 0, nl, J, N, crowd)) ||
            (st = check_values(ctx, fn, "additive", in, nl, na, J, N, crowd)))
            goto done;
        qb_field f[3];
        qb_pose_fields(*rest, f);
        f[0].kind = QB_FIELD_NONZERO_QUAT;
        elem_name en = {"rest", SIZE_MAX, 1, 0};
        if ((st = qb_check_fields(ctx, fn, f, 3, J, name_elem, &en))) goto done;
    }
    jb.rows = crowd ? J : 1, jb.lanes = crowd ? N : J, jb.stride = crowd ? N : J, jb.crowd = crowd;
    jb.layers = lj, jb.additive = na, jb.src = src, jb.threshold = threshold;
    jb.ts = ts & (lj > 0), jb.uniform = uni & (lj > 0) & !(threshold - aw > 0), jb.wsum = aw, jb.apart = !flag;
    st = ctx->exec->blend(ctx, &jb);
done:
    if (src != stack) free(src);
    return st;
}

static qb_status layer_args(qb_context *ctx, const char *fn, size_t nl, size_t na, const void *layers,
                            const void *additive)
{
    if (nl && !layers) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: layers is NULL", fn);
    if (na && !additive) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: additive is NULL", fn);
    if (nl > SIZE_MAX / 2 / sizeof(qb_blend_src) || na > SIZE_MAX / 2 / sizeof(qb_blend_src))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: too many layers", fn);
    return QB_OK;
}

qb_status qb_blend_poses(qb_context *ctx, size_t joint_count, qb_const_pose_soa rest, const qb_blend_layer *layers,
                         size_t layer_count, const qb_blend_layer *additive, size_t additive_count, float threshold,
                         qb_pose_soa out)
{
    static const char fn[] = "qb_blend_poses";
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    qb_status st = layer_args(ctx, fn, layer_count, additive_count, layers, additive);
    if (st) return st;
    const layers_ref in = {layers, additive, NULL, NULL, layer_count};
    return blend(ctx, fn, joint_count, 1, 0, &rest, &in, layer_count, additive_count, threshold, &out);
}

qb_status qb_blend_poses_instances(qb_context *ctx, size_t joint_count, size_t instances, qb_const_pose_soa rest,
                                   const qb_blend_crowd_layer *layers, size_t layer_count,
                                   const qb_blend_crowd_layer *additive, size_t additive_count, float threshold,
                                   qb_pose_soa out)
{
    static const char fn[] = "qb_blend_poses_instances";
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    qb_status st = layer_args(ctx, fn, layer_count, additive_count, layers, additive);
    if (st) return st;
    const layers_ref in = {NULL, NULL, layers, additive, layer_count};
    return blend(ctx, fn, joint_count, instances, 1, &rest, &in, layer_count, additive_count, threshold, &out);
}
