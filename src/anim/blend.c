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

/* [p, p + b) meets [lo, hi), b >= 1: p in (lo - b, hi), one unsigned comparison (exact also
 * where b > lo: the bound wraps to p < hi); NULL (p = 0) meets only where b > lo */
static inline int meets(uintptr_t p, size_t b, uintptr_t lo, uintptr_t hi)
{
    return p - (lo - b + 1) < hi - lo + b - 1;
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

/* a kernel source's pose arrays: rotation required, translation all three or none (t[1] and
 * t[2] are cleared by gather() where t[0] is NULL) */
static inline int src_arrays_ok(const qb_blend_src *s)
{
    return (s->r[0] != NULL) & (s->r[1] != NULL) & (s->r[2] != NULL) & (s->r[3] != NULL) &
           !((s->t[0] != NULL) & ((s->t[1] == NULL) | (s->t[2] == NULL)));
}

/* any array of s meets [lo, hi): its pose arrays have b bytes, its weights wb, its joint
 * weights jb (0 only for NULL arrays) */
static inline int src_meets(const qb_blend_src *s, size_t b, size_t wb, size_t jb, uintptr_t lo, uintptr_t hi)
{
    int m = 0;
    for (int c = 0; c < 4; c++) m |= meets((uintptr_t)s->r[c], b, lo, hi);
    for (int c = 0; c < 3; c++) m |= meets((uintptr_t)s->t[c], b, lo, hi);
    return m | meets((uintptr_t)s->s, b, lo, hi) | meets((uintptr_t)s->w, wb, lo, hi) |
           meets((uintptr_t)s->jw, jb, lo, hi);
}

/* a pose's arrays as a kernel source, t[1] and t[2] NULL without t[0] */
static inline qb_blend_src gather(const qb_const_pose_soa *p, const float *w, const float *jw)
{
    const int t = p->translation.x != NULL;
    return (qb_blend_src){{p->rotation.x, p->rotation.y, p->rotation.z, p->rotation.w},
                          {p->translation.x, t ? p->translation.y : NULL, t ? p->translation.z : NULL},
                          p->scale, w, jw};
}

/* a layer into *s, and its verdict: non-zero where an array is missing or meets [lo, hi) */
static inline __attribute__((always_inline)) int take(const qb_const_pose_soa *p, const float *w,
                                                      const float *jw, size_t E, size_t wb, size_t jwb,
                                                      uintptr_t lo, uintptr_t hi, qb_blend_src *s)
{
    *s = gather(p, w, jw);
    return (!src_arrays_ok(s)) | (w == NULL) | src_meets(s, E, wb, jwb, lo, hi);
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
    const qb_const_pose_soa oc = {{out->rotation.x, out->rotation.y, out->rotation.z, out->rotation.w},
                                  {out->translation.x, out->translation.y, out->translation.z}, out->scale};
    const size_t nk = nl + na, E = JN * sizeof(float), wb = (crowd ? N : 1) * sizeof(float), jwb = J * sizeof(float);
    qb_blend_src stack[16], *src = nk <= 16 ? stack : malloc(nk * sizeof *src);
    if (!src) return qb_fail(ctx, QB_ERR_OUT_OF_MEMORY, "%s: no memory for %zu layers", fn, nk);
    /*
     * The argument rules as one verdict without branches, blend_rules() judging what it flags:
     * every pose's arrays present; out's arrays in address order, each E or more bytes past the
     * one before (arrays allocated in turn or cut from one block are), so disjoint; and no input
     * array in the hull [lo, hi) of out's, one unsigned comparison an array (meets()). Out in
     * place of an input pose, or its arrays in another order, go to the rules, which allow them.
     */
    const qb_blend_src os = gather(&oc, NULL, NULL);
    int flag = !src_arrays_ok(&os);
    /* each present array E or more bytes past the one before: a difference taken as signed,
     * so that arrays out of order give a negative one (user addresses are far below 2^63) */
#define QB_APART(a, b) ((intptr_t)((uintptr_t)(b) - (uintptr_t)(a)) < (intptr_t)E)
    flag |= QB_APART(os.r[0], os.r[1]) | QB_APART(os.r[1], os.r[2]) | QB_APART(os.r[2], os.r[3]);
    const float *last = os.r[3];
    if (os.t[0]) {
        flag |= QB_APART(last, os.t[0]) | QB_APART(os.t[0], os.t[1]) | QB_APART(os.t[1], os.t[2]);
        last = os.t[2];
    }
    if (os.s) flag |= QB_APART(last, os.s), last = os.s;
#undef QB_APART
    const uintptr_t lo = (uintptr_t)os.r[0], hi = (uintptr_t)last + E;
    /* the job is filled in place, field by field: a copy of a record just written a pointer at
     * a time would be read back in 16-byte pieces that the stores cannot forward */
    qb_blend_job jb;
    jb.rest = gather(rest, NULL, NULL);
    flag |= (!src_arrays_ok(&jb.rest)) | src_meets(&jb.rest, jwb, 0, 0, lo, hi);
    /* the layers as the kernels take them, in one pass with their verdicts; one character's
     * normal layers of weight <= 0 (or NaN) contribute nothing and are left out, and what the
     * kernels would otherwise find out in every block is found here once: ts, every layer has
     * translations and scales; uni, no joint weights; aw, the weights' sum in the kernels' order */
    size_t lj = 0;
    int ts = 1, uni = !crowd;
    float aw = 0.0f;
    for (size_t k = 0; k < nl; k++) {
        qb_blend_src *s = &src[lj];
        int keep = 1;
        if (crowd) {
            const qb_blend_crowd_layer *l = &in->many[k];
            flag |= take(&l->pose, l->weights, l->joint_weights, E, wb, jwb, lo, hi, s);
        } else {
            const qb_blend_layer *l = &in->one[k];
            flag |= take(&l->pose, &l->weight, l->joint_weights, E, wb, jwb, lo, hi, s);
            keep = l->weight > 0;
            aw = keep ? (lj == 0 ? l->weight : aw + l->weight) : aw;
            uni &= (!keep) | (s->jw == NULL);
        }
        ts &= (!keep) | ((s->t[0] != NULL) & (s->s != NULL));
        lj += (size_t)keep;
    }
    for (size_t k = 0; k < na; k++) {
        if (crowd) {
            const qb_blend_crowd_layer *l = &in->many_add[k];
            flag |= take(&l->pose, l->weights, l->joint_weights, E, wb, jwb, lo, hi, &src[lj + k]);
        } else {
            const qb_blend_layer *l = &in->one_add[k];
            flag |= take(&l->pose, &l->weight, l->joint_weights, E, wb, jwb, lo, hi, &src[lj + k]);
        }
    }
    if (flag && (st = blend_rules(ctx, fn, J, N, crowd, rest, in, nl, na, &oc))) goto done;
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
    jb.out_r[0] = out->rotation.x, jb.out_r[1] = out->rotation.y, jb.out_r[2] = out->rotation.z;
    jb.out_r[3] = out->rotation.w, jb.out_t[0] = out->translation.x, jb.out_t[1] = out->translation.y;
    jb.out_t[2] = out->translation.z, jb.out_s = out->scale;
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
