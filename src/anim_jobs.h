/*
 * The animation job contract, as src/ops.h is the core's: the clip layout, the jobs the API
 * layer (src/anim/) hands the kernels, and the per-backend kernel table. The C reference
 * (src/ref/sample.c, l2m.c, skin.c) and the SIMD kernels (src/simd/anim/, compiled once per
 * ISA) implement the same table; the executors (src/backend.h) run it.
 */
#ifndef QBATCH_ANIM_JOBS_H
#define QBATCH_ANIM_JOBS_H

#include <stddef.h>
#include <stdint.h>

#include "qbatch/qbatch.h"
#include "qbatch/qbatch_anim.h"

/* Key indices travel as floats in the kernels (exact below 2^24), so the SIMD search and
 * gathers need no integer vectors. */
#define QB_ANIM_MAX_KEYS ((1u << 24) - 1u)
#define QB_KEY_RECORD 8     /* floats a key record */
#define QB_SPLINE_RECORD 24 /* floats a spline segment record (src/anim/spline.c) */
/* component e of key o: 0..3 rotation, 4..6 translation, 7 scale */
#define QB_KEY(c, o, e) ((c)->rec[QB_KEY_RECORD * (size_t)(o) + (e)])

/*
 * A clip: the keys of all tracks concatenated (times SoA, the rest as records), with
 * per-track first-key offset, last key index (count - 1) and first/last key times, all as
 * float arrays over tracks so lanes (= tracks) load them directly.
 */
struct qb_clip {
    size_t tracks, keys;
    float duration;
    int has_t, has_s;
    float max_last;             /* largest count - 1 over tracks (binary search depth) */
    float *time;                /* [keys] */
    float *rec;                 /* [keys][QB_KEY_RECORD]: each key as qx qy qz qw tx ty tz s
                                 * (rotation unit and hemisphere-consistent; 0 0 0 and 1 where
                                 * the clip has no translations or scales): one load a key for
                                 * the SIMD kernels, not eight gathers */
    float *spl;                 /* [keys][QB_SPLINE_RECORD]: QB_INTERP_SPLINE's segment from
                                 * each key: w1 w2 w3 (rotation vectors), the translation's
                                 * inner control points P1 P2, the scale's S1 S2, zeros */
    float *off, *last, *t_lo, *t_hi; /* [tracks] */
    void *block;                /* the one allocation behind all arrays */
    struct qb_clip *s3;         /* per-axis scales (NULL: none): a companion clip with this
                                 * clip's tracks and key times, identity rotations and each
                                 * key's (sx, sy, sz) as its translation, so that the sample
                                 * kernels interpolate per-axis scales as translations (the
                                 * same lerp, the same Hermite); the scale records above are
                                 * then 1 */
};

struct qb_sample_cursor {
    const qb_clip *clip;
    float *pos; /* [tracks]: key index of the last segment found */
};

/*
 * A sampling job over n lanes: each lane samples one track at one time. For a whole clip at
 * one time, lane i is track i (per-track arrays with stride 1, time with stride 0); for one
 * track at many times, lane i is time i (track arrays with stride 0, times with stride 1).
 * Strides are 0 (broadcast element 0) or 1.
 */
typedef struct {
    const qb_clip *clip;
    const float *off, *last, *t_lo, *t_hi; /* track data of lane 0 */
    int track_stride;
    const float *time;
    int time_stride;
    int loop;
    float duration;
    int interp;           /* qb_interp */
    int accuracy;         /* qb_accuracy, for slerp */
    float *cursor;        /* per-lane cursor (stride 1), or NULL */
    float *out_r[4];
    float *out_t[3];      /* NULL: not written */
    float *out_s;         /* NULL: not written */
} qb_sample_job;

/* local to model over `joints` joints; element (j, i) at j * stride + i, instances [i0, i1) */
typedef struct {
    const int16_t *parents;
    size_t joints, stride;
    const float *lr[4], *lt[3], *ls; /* ls NULL: unit scales */
    float *mr[4], *mt[3], *ms;       /* ms NULL: only when ls is NULL */
} qb_l2m_job;

typedef struct {
    const float *palette;
    size_t pal_stride; /* floats from one joint's record to the next (LBS: 12, or 16 padded) */
    size_t joints;
    int k;
    const uint16_t *jidx;
    size_t jstride;
    const float *w;
    size_t wstride;
    const float *p[3];
    size_t pstride;
    const float *nrm[3]; /* nrm[0] NULL: no normals */
    size_t nstride;
    float *op[3];
    size_t opstride;
    float *on[3];
    size_t onstride;
    int pn_in;    /* interleaved inputs with nrm = p + 3, packed at 24 bytes: 6 floats read a vertex */
    int pn_out;   /* outputs with on = op + 3 at one stride: 1, 6 floats stored a vertex; 2, packed
                     at 24 bytes (whole blocks as contiguous records) */
    int prefetch; /* software prefetch ahead of the streams (batches far beyond the caches) */
    int stream;   /* non-temporal stores of the outputs (SoA, 64-byte aligned, beyond the caches) */
} qb_skin_job;

/*
 * A pose blend (qb_blend_poses, qb_blend_poses_instances) over rows x lanes elements. One
 * character: one row, lane = joint; a crowd: row = joint, lane = instance. Element (row, lane)
 * of the layer poses and of the output is at row * stride + lane; the rest pose, the joint
 * weights and the layer weights are read per lane or broadcast, after `crowd`:
 *   crowd 0: rest[lane], joint_weights[lane], *weight (one float, every lane)
 *   crowd 1: rest[row],  joint_weights[row],  weight[lane]
 * so that one kernel serves both, the same arithmetic per element. One character's normal
 * layers all have weight > 0 (the API leaves the others out); a crowd's weights are any.
 */
typedef struct {
    const float *r[4], *t[3], *s; /* t[0] NULL: zero translations (t[1], t[2] unread); s NULL: unit scales */
    const float *w;               /* the layer's weight(s) */
    const float *jw;              /* NULL, or per-joint weights (negative read as 0) */
} qb_blend_src;

typedef struct {
    size_t rows, lanes, stride;
    int crowd;
    size_t layers, additive;
    const qb_blend_src *src; /* layers, then additive layers */
    qb_blend_src rest;       /* w and jw unused */
    float threshold;
    /* found by the API once a call: ts, every normal layer has translations and scales;
     * uniform, one character without joint weights whose layers' weights sum (wsum, summed in
     * layer order) to the threshold or more, so every lane's weight is wsum and no lane reads
     * the rest pose */
    int ts, uniform;
    float wsum;
    /* no input array lies inside the hull of out's (so none is out's, in place) */
    int apart;
    float *out_r[4], *out_t[3], *out_s; /* out_t[0], out_s NULL: not written */
} qb_blend_job;

/*
 * What the blend API hands its backend's take (qb_blend_take_lanes): the caller's arguments,
 * layers and additive as qb_blend_layer (crowd 0) or qb_blend_crowd_layer (crowd 1) records,
 * and the arrays' sizes in bytes: E a layer pose's and out's, jwb the rest pose's and joint
 * weights', wb a layer's weights'.
 */
typedef struct {
    const qb_const_pose_soa *rest;
    const qb_pose_soa *out;
    const void *layers, *additive;
    size_t nl, na, E, jwb, wb;
    int crowd;
} qb_blend_args;

_Static_assert(sizeof(qb_blend_layer) == 80 && sizeof(qb_blend_crowd_layer) == 80 && sizeof(qb_blend_src) == 80 &&
                   offsetof(qb_blend_layer, weight) == 64 && offsetof(qb_blend_layer, joint_weights) == 72 &&
                   offsetof(qb_blend_crowd_layer, weights) == 64 && offsetof(qb_blend_crowd_layer, joint_weights) == 72 &&
                   offsetof(qb_blend_src, w) == 64 && offsetof(qb_blend_src, jw) == 72 &&
                   sizeof(qb_const_pose_soa) == 64 && sizeof(qb_pose_soa) == 64 && offsetof(qb_blend_job, out_s) ==
                   offsetof(qb_blend_job, out_r) + 56,
               "a layer record is a pose's eight arrays, then its weight(s), then its joint weights");

/*
 * The blend API's take, written once on 64-bit lanes (four pointers a vector, GCC's and Clang's
 * vector extension) and compiled by each backend with its flags: copies the rest pose, out's
 * arrays and every layer (normal then additive, none left out) into the job and src, and
 * returns non-zero where the API's rules must judge the call (src/anim/blend.c): an array
 * missing (a rotation array; translation y or z beside x; a layer's weights), out's arrays
 * not in address order E or more bytes apart, or an input array meeting the hull [lo, hi) of
 * out's. Each test's answer is a lane's sign bit:
 *   NULL: x == 0;
 *   [x, x + b) meets [lo, hi), b >= 1: x in (lo - b, hi), that is d = x - (lo - b + 1) in
 *   [0, hi - lo + b - 1), where ~d & (d - (hi - lo + b - 1)) has the sign bit (exact while
 *   addresses and sizes are below 2^62: sizes here are below 2^58, user addresses below 2^57).
 */
typedef uint64_t qb_u64x2 __attribute__((vector_size(16)));
typedef uint64_t qb_u64x4 __attribute__((vector_size(32)));
/* lanes i, j, k, l of the eight of a and b; a and b as one vector; half h of v: Clang's and
 * GCC 12's builtin, GCC's own shuffle and copies before it */
#if defined(__clang__) || __GNUC__ >= 12
#define QB_SHUF4(a, b, i, j, k, l) __builtin_shufflevector(a, b, i, j, k, l)
#define QB_CAT2(a, b) __builtin_shufflevector(a, b, 0, 1, 2, 3)
#define QB_HALF(v, h) __builtin_shufflevector(v, v, 2 * (h), 2 * (h) + 1)
#else
#define QB_SHUF4(a, b, i, j, k, l) __builtin_shuffle(a, b, (qb_u64x4){i, j, k, l})
#define QB_CAT2(a, b) ((qb_u64x4){(a)[0], (a)[1], (b)[0], (b)[1]})
#define QB_HALF(v, h) ((qb_u64x2){(v)[2 * (h)], (v)[2 * (h) + 1]})
#endif

/* four pointers at p in 16-byte pieces: the caller has often just written them (arguments
 * by value are copied in 16-byte pieces), and a wider load across two stores waits for them
 * to reach the cache instead of taking their data */
static inline void qb_take_load4(qb_u64x4 *v, const void *p)
{
    qb_u64x2 a, b;
    __builtin_memcpy(&a, p, sizeof a);
    __builtin_memcpy(&b, (const char *)p + sizeof a, sizeof b);
    *v = QB_CAT2(a, b);
}

#define QB_TAKE_NULL(x) ((x) == 0)
#define QB_TAKE_MEETS(d, x, c1, c2) ((d) = (x) - (c1), ~(d) & ((d) - (c2)))

/* a pose's {r0..r3} and {t0, t1, t2, s} into *bad: a rotation array missing, t1 or t2 missing
 * beside t0, an array meeting the hull (t0..t2 looked at only where t0 is set); vectors go by
 * pointer (no vector in a signature: the same code in every ISA's ABI) */
static inline void qb_take_pose(qb_u64x4 *bad, const qb_u64x4 *r, const qb_u64x4 *t, const qb_u64x4 *c1,
                                const qb_u64x4 *c2)
{
    const qb_u64x4 zt = (qb_u64x4)QB_TAKE_NULL(*t), t12 = {0, ~0ull, ~0ull, 0};
    const qb_u64x4 tn = QB_SHUF4(zt, zt, 0, 0, 0, 0) & t12; /* t1, t2 where t0 is NULL */
    qb_u64x4 d;
    *bad |= (qb_u64x4)QB_TAKE_NULL(*r) | QB_TAKE_MEETS(d, *r, *c1, *c2);
    *bad |= (QB_TAKE_MEETS(d, *t, *c1, *c2) | (zt & t12)) & ~tn;
}

static inline __attribute__((always_inline)) int qb_blend_take_lanes(const qb_blend_args *a, qb_blend_job *jb,
                                                                   qb_blend_src *src)
{
    const size_t E = a->E;
    qb_u64x4 o0, o1, bad = {0, 0, 0, 0};
    qb_take_load4(&o0, a->out);
    qb_take_load4(&o1, (const char *)a->out + sizeof o0);
    __builtin_memcpy(jb->out_r, &o0, sizeof o0);
    __builtin_memcpy(jb->out_t, &o1, sizeof o1);
    /* out: its present arrays in address order, each E or more bytes past the one before (a
     * difference below E, taken as signed, has the sign bit of difference - E), which also
     * finds a NULL among them past the first: rotation.x NULL is the one to look for */
    const qb_pose_soa *out = a->out;
    bad[0] = (uint64_t)(out->rotation.x == NULL) << 63;
    uintptr_t last;
    if (out->translation.x && out->scale) { /* translations and scales: the seven differences at once */
        const qb_u64x4 n0 = QB_SHUF4(o0, o1, 1, 2, 3, 4), n1 = QB_SHUF4(o1, o1, 1, 2, 3, 3);
        const qb_u64x4 first3 = {~0ull, ~0ull, ~0ull, 0};
        bad |= ((n0 - o0) - E) | (((n1 - o1) - E) & first3);
        last = (uintptr_t)out->scale;
    } else { /* the present arrays in turn */
        const float *const p[8] = {out->rotation.x, out->rotation.y, out->rotation.z, out->rotation.w,
                                   out->translation.x, out->translation.y, out->translation.z, out->scale};
        int f = 0;
        last = (uintptr_t)p[3];
        for (int k = 1; k < 4; k++) f |= (intptr_t)((uintptr_t)p[k] - (uintptr_t)p[k - 1]) < (intptr_t)E;
        if (p[4]) {
            for (int k = 4; k < 7; k++) f |= (intptr_t)((uintptr_t)p[k] - (k == 4 ? last : (uintptr_t)p[k - 1])) < (intptr_t)E;
            last = (uintptr_t)p[6];
        }
        if (p[7]) f |= (intptr_t)((uintptr_t)p[7] - last) < (intptr_t)E, last = (uintptr_t)p[7];
        bad |= (qb_u64x4){(uint64_t)f << 63, 0, 0, 0};
    }
    const uintptr_t lo = (uintptr_t)out->rotation.x, span = last + E - lo;
    const qb_u64x4 one = {1, 1, 1, 1};
    const qb_u64x4 c1 = (lo + one) - E, c2 = (span - one) + E;
    const qb_u64x4 r1 = (lo + one) - a->jwb, r2 = (span - one) + a->jwb;
    const qb_u64x2 w1 = {lo + 1 - a->wb, lo + 1 - a->jwb}, w2 = {span - 1 + a->wb, span - 1 + a->jwb};
    const qb_u64x2 wreq = {~0ull, 0};
    qb_u64x2 bw = {0, 0}, d;
    {
        qb_u64x4 r, t;
        const qb_u64x4 z = {0, 0, 0, 0};
        qb_take_load4(&r, a->rest);
        qb_take_load4(&t, (const char *)a->rest + sizeof r);
        __builtin_memcpy(jb->rest.r, &r, sizeof r);
        __builtin_memcpy(jb->rest.t, &t, sizeof t);
        __builtin_memcpy(&jb->rest.w, &z, 2 * sizeof(void *));
        qb_take_pose(&bad, &r, &t, &r1, &r2);
    }
    const size_t n = a->nl + a->na;
    for (size_t k = 0; k < n; k++) {
        const char *l = k < a->nl ? (const char *)a->layers + 80 * k : (const char *)a->additive + 80 * (k - a->nl);
        qb_u64x4 r, t;
        uint64_t w, jw;
        qb_take_load4(&r, l);
        qb_take_load4(&t, l + 32);
        /* a character's weight is the record's own float (4 bytes, often just written) */
        if (a->crowd) __builtin_memcpy(&w, l + 64, sizeof w);
        else w = (uintptr_t)(l + 64);
        __builtin_memcpy(&jw, l + 72, sizeof jw);
        const qb_u64x2 x = {w, jw};
        __builtin_memcpy(&src[k], &r, sizeof r);
        __builtin_memcpy(src[k].t, &t, sizeof t);
        __builtin_memcpy(&src[k].w, &x, sizeof x);
        qb_take_pose(&bad, &r, &t, &c1, &c2);
        bw |= ((qb_u64x2)QB_TAKE_NULL(x) & wreq) | QB_TAKE_MEETS(d, x, w1, w2);
    }
    bw |= QB_HALF(bad, 0) | QB_HALF(bad, 1);
    return (int)((bw[0] | bw[1]) >> 63);
}

/*
 * Affine local to model (qb_local_to_model_affine_batch) of instances [i0, i1): element
 * (joint j, instance i) of the local pose at j * N + i, instance i's matrices at
 * model + 12 * i * J, each joint's after its parent's (src/anim/affine.c has the formulas).
 */
typedef struct {
    const int16_t *parents;
    size_t J, N;
    qb_const_pose3_soa l;
    float *model;
} qb_affine_job;

typedef struct {
    void (*sample)(const qb_sample_job *j, size_t n);
    void (*l2m)(const qb_l2m_job *j, size_t i0, size_t i1);
    void (*skin_lbs)(const qb_skin_job *j, size_t v0, size_t v1);
    void (*skin_dqs)(const qb_skin_job *j, size_t v0, size_t v1);
    /* lanes [l0, l1) of rows [r0, r1) */
    void (*blend)(const qb_blend_job *j, size_t r0, size_t r1, size_t l0, size_t l1);
    /* instances [i0, i1): every backend gives the reference's bits (double, rounded once) */
    void (*l2m_affine)(const qb_affine_job *j, size_t i0, size_t i1);
    /* qb_blend_take_lanes compiled with the backend's flags */
    int (*blend_take)(const qb_blend_args *a, qb_blend_job *jb, qb_blend_src *src);
} qb_anim_table;

extern const qb_anim_table qb_anim_table_scalar;
extern const qb_anim_table qb_anim_table_sse41;
extern const qb_anim_table qb_anim_table_avx2;
extern const qb_anim_table qb_anim_table_avx512;


/*
 * The time a lane samples at, shared by every backend so that all pick the same key segment:
 * loop: u = t - duration floor(t / duration) (one division, one product, one difference, each
 * rounded once; u == duration after rounding is taken as 0), then clamp to the track's keys.
 */
static inline float qb_anim_wrap_time(float t, int loop, float duration, float lo, float hi)
{
    if (loop) {
        float q = t / duration;
        float f = (float)__builtin_floorf(q);
        float u = t - f * duration;
        t = u >= duration ? 0.0f : u;
    }
    t = t < lo ? lo : t;
    t = t > hi ? hi : t;
    return t;
}

/* The interpolation fraction between keys at t0 <= t <= t1 (0 when they are one key). */
static inline float qb_anim_alpha(float t, float t0, float t1)
{
    return t1 > t0 ? (t - t0) / (t1 - t0) : 0.0f;
}

/* The largest k in [0, last] with time[off + k] <= t, given time[off] <= t (a NaN t gives
 * 0): the key segment every backend and the CPU executor's hint walk agree on. */
static inline size_t qb_anim_find_key(const float *time, size_t off, size_t last, float t)
{
    size_t lo = 0, hi = last; /* invariant: time[off + lo] <= t */
    while (lo < hi) {
        size_t mid = lo + (hi - lo + 1) / 2;
        if (time[off + mid] <= t) lo = mid;
        else hi = mid - 1;
    }
    return lo;
}

#endif /* QBATCH_ANIM_JOBS_H */
