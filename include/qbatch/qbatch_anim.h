/*
 * qbatch animation: keyframe clips and their sampling, local-to-model transforms, skinning
 * palettes, linear-blend and dual-quaternion skinning. The conventions of qbatch.h hold
 * (scalar-last Hamilton quaternions, active rotations p' = q p q̄, statuses, contexts).
 *
 * Every function takes the qb_context: its backend picks the kernels (scalar, sse41, avx2,
 * avx512; QB_BACKEND_OPENCL runs sampling, batched local to model and skinning on the device,
 * kernels/sample.cl, l2m.cl and skin.cl, while single-instance local to model, a serial chain,
 * runs on the best CPU backend; the palettes are one scalar pass on the host for every
 * backend, the affine local to model the best CPU backend's, in double with the same bits
 * everywhere), its accuracy picks slerp HIGH or FAST, its thread
 * count splits the lanes of sampling, the instances of qb_local_to_model_batch and
 * qb_local_to_model_affine_batch and the vertices of skinning across CPU threads in large
 * calls (OpenCL uses the device's own parallelism), and check_inputs turns on the
 * per-element input checks described per function. Structural checks (NULL pointers,
 * counts, parent order, index ranges of clips) are always on. Failures return a status and
 * leave a message naming the track and key, the joint, or the vertex and influence, in
 * qb_context_last_error(ctx); nothing is written then. Blending (qb_blend_poses) runs on
 * every backend, OpenCL on the device.
 *
 * A transform (rotation q, translation t, uniform scale s) maps a point p to s R(q) p + t.
 * Transforms compose as (q1, t1, s1) (q2, t2, s2) = (q1 q2, t1 + s1 R(q1) t2, s1 s2).
 */
#ifndef QBATCH_QBATCH_ANIM_H
#define QBATCH_QBATCH_ANIM_H

#include <stddef.h>
#include <stdint.h>

#include "qbatch/qbatch.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------------------------ */
/* Poses                                                                                        */

/*
 * A pose of n transforms in SoA form: rotation (4 arrays), translation (3 arrays) and uniform
 * scale (1 array). Where a function says so, translation.x == NULL means "no translations"
 * and scale == NULL means "no scales" (read as 0 and 1, or not written).
 */
typedef struct {
    qb_quat_soa rotation;
    qb_vec3_soa translation;
    float *scale;
} qb_pose_soa;

typedef struct {
    qb_const_quat_soa rotation;
    qb_const_vec3_soa translation;
    const float *scale;
} qb_const_pose_soa;

/* ------------------------------------------------------------------------------------------ */
/* Keyframe tracks and clips                                                                    */

/*
 * One track: key_count >= 1 keys at strictly increasing, finite times. Rotation keys are
 * float[4 * key_count] (x, y, z, w), finite and non-zero; they are normalised, and each key
 * is negated where needed so that consecutive keys lie in one hemisphere (dot >= 0), at build
 * time. translations (float[3 * key_count]) and scales (float[key_count], finite, > 0) are
 * optional (NULL: zero translation, unit scale).
 */
typedef struct {
    size_t key_count;
    const float *times;
    const float *rotations;
    const float *translations;
    const float *scales;
    const float *scales3; /* per-axis scales, float[3 * key_count] (sx, sy, sz), finite, > 0;
                           * NULL: none. Not together with scales. A clip with per-axis scales
                           * is sampled by the "3" entry points (per-axis scales, below). */
} qb_track_desc;

/* A clip: one track per joint, copied into the library's own layout. Immutable once built, so
 * one clip may be sampled from many threads at once. */
typedef struct qb_clip qb_clip;

/*
 * Builds a clip from track_count >= 1 tracks. duration is the loop period (QB_WRAP_LOOP maps
 * a time t to t - duration floor(t / duration)); 0 means the latest key time of all tracks.
 * For a seamless loop, give every track keys at 0 and at the duration with equal values.
 * Refused with QB_ERR_INVALID_INPUT (message: "track J key K: ...") for unsorted, duplicate
 * or non-finite times, zero or non-finite rotations, non-finite translations, non-positive or
 * non-finite scales or per-axis scales; with QB_ERR_INVALID_ARGUMENT for NULL arrays, a track
 * with both scales and scales3, key_count 0, a negative or non-finite duration, a duration of
 * 0 when no key lies after time 0, or more than 2^24 - 1 keys in all. Tracks of one clip may
 * mix uniform, per-axis and no scales.
 */
QB_API qb_status qb_clip_create(qb_context *ctx, const qb_track_desc *tracks, size_t track_count,
                                float duration, qb_clip **out);
/* Releases a clip. NULL is accepted. */
QB_API void qb_clip_destroy(qb_clip *clip);
QB_API size_t qb_clip_track_count(const qb_clip *clip);
QB_API float qb_clip_duration(const qb_clip *clip);
/* Non-zero when some track has translation keys, when some track has (uniform) scale keys,
 * and when some track has per-axis scale keys. */
QB_API int qb_clip_has_translations(const qb_clip *clip);
QB_API int qb_clip_has_scales(const qb_clip *clip);
QB_API int qb_clip_has_scales3(const qb_clip *clip);

/* ------------------------------------------------------------------------------------------ */
/* Sampling                                                                                     */

typedef enum {
    QB_INTERP_NLERP = 0, /* normalised lerp of the two keys around t (ozz's choice) */
    QB_INTERP_SLERP,     /* slerp, HIGH or FAST after the context's accuracy */
    /* A C1 cubic through the keys. Rotations: the cumulative form (Kim, Kim and Shin 1995) of
     * the cubic Bezier curve on SO(3) whose inner control rotations follow the keys' angular
     * velocities, each the duration-weighted mean of its two neighbouring segments' (one-sided
     * at a track's ends; Catmull-Rom tangents for uneven key times):
     *     q(u) = q_k exp(b1(u) w1) exp(b2(u) w2) exp(b3(u) w3),  u = fraction in the segment,
     *     b1 = 1 - (1 - u)^3, b2 = 3u^2 - 2u^3, b3 = u^3,
     * w1 = dt v_k / 3, w3 = dt v_k+1 / 3, w2 joining them (exp of a rotation vector r being
     * the turn by |r| about r). Continuous angular velocity across keys, exact for a constant
     * one. Translations and scales: the matching cubic Hermite (the same tangents). */
    QB_INTERP_SPLINE
} qb_interp;

typedef enum {
    QB_WRAP_CLAMP = 0, /* before the first key: the first key; after the last: the last */
    QB_WRAP_LOOP       /* t wraps into [0, duration), then clamps to the track's keys */
} qb_wrap;

typedef struct {
    qb_interp interp;
    qb_wrap wrap;
} qb_sample_mode;

/*
 * A playback cursor: the key segment each track of one clip was last sampled in, so that
 * sampling at nearby times (forward playback) finds its keys in O(1) instead of a binary
 * search. A cursor belongs to one clip and must not be used by two threads at once; results
 * are the same with or without it.
 */
typedef struct qb_sample_cursor qb_sample_cursor;
QB_API qb_status qb_sample_cursor_create(const qb_clip *clip, qb_sample_cursor **out);
QB_API void qb_sample_cursor_destroy(qb_sample_cursor *cursor);

/*
 * Samples every track of the clip at one time into out (track_count elements). Translations
 * and scales: linear (cubic with QB_INTERP_SPLINE). out.translation.x == NULL skips
 * translations, out.scale == NULL skips scales (and must be NULL for a clip with per-axis
 * scales: qb_sample_clip3). cursor may be NULL (every track is then found by binary
 * search). Accuracy: nlerp <= 3e-7 per component against the exact nlerp of the keys;
 * slerp as qb_slerp; the spline <= 1e-6 against the same curve in long double (the clip
 * stores its segments in float). With check_inputs, a non-finite time is refused.
 */
QB_API qb_status qb_sample_clip(qb_context *ctx, const qb_clip *clip, float time,
                                qb_sample_mode mode, qb_sample_cursor *cursor, qb_pose_soa out);

/*
 * Samples one track of the clip at n times (any order; on the CPU backends increasing runs of
 * times take a walk from the previous key rather than a binary search per time, on OpenCL each
 * time takes a binary search; the results are the same) into out (n elements; translation and
 * scale optional as for qb_sample_clip). With check_inputs, non-finite times are refused,
 * naming the first.
 */
QB_API qb_status qb_track_sample(qb_context *ctx, const qb_clip *clip, size_t track,
                                 const float *times, size_t n, qb_sample_mode mode,
                                 qb_pose_soa out);

/*
 * A crowd: `instances` copies of one clip sampled at their own times (times[i] for instance
 * i) into out, SoA across instances: element (track j, instance i) at index j * instances + i
 * (the layout of qb_local_to_model_batch), so the wide backends fill their lanes with
 * instances. Results are bit-identical to qb_sample_clip of each instance. Different clips:
 * qb_sample_clips_instances. With check_inputs,
 * non-finite times are refused, naming the first.
 */
QB_API qb_status qb_sample_clip_instances(qb_context *ctx, const qb_clip *clip, const float *times,
                                          size_t instances, qb_sample_mode mode, qb_pose_soa out);

/*
 * A crowd of different clips: instance i plays clips[i] at times[i], into out in the layout of
 * qb_sample_clip_instances. Every clip must have the same track count (the skeleton's joints);
 * refused with QB_ERR_INVALID_ARGUMENT naming the first instance whose clip is NULL or has
 * another count. Consecutive instances with the same clip share the vector lanes, so a crowd
 * ordered by clip (by animation state, as engines keep them) runs at the speed of
 * qb_sample_clip_instances; results are bit-identical to it (and to qb_sample_clip).
 */
QB_API qb_status qb_sample_clips_instances(qb_context *ctx, const qb_clip *const *clips, const float *times,
                                           size_t instances, qb_sample_mode mode, qb_pose_soa out);

/* ------------------------------------------------------------------------------------------ */
/* Local to model                                                                               */

/*
 * Model-space transforms of a skeleton: model[j] = model[parents[j]] local[j], and
 * model[j] = local[j] for roots (parents[j] == -1). parents must be in topological order,
 * -1 <= parents[j] < j (refused with QB_ERR_INVALID_INPUT naming the joint otherwise), and
 * joint_count <= 32768 (int16 parents). local.scale == NULL means unit scales; model.scale may
 * then be NULL too (if it is not, it is filled with 1), while local.scale with a NULL
 * model.scale is refused. local and model may be the very same arrays (in place), but must not
 * otherwise overlap. With check_inputs, non-finite values and rotations whose norm is further
 * than the context's unit_tolerance (default 1e-3) from 1 are refused, naming the joint and
 * instance.
 */
QB_API qb_status qb_local_to_model(qb_context *ctx, const int16_t *parents, size_t joint_count,
                                   qb_const_pose_soa local, qb_pose_soa model);

/*
 * The same for `instances` copies of one skeleton at once (a crowd), SoA across instances:
 * element (joint j, instance i) of every array is at index j * instances + i, so the wide
 * backends fill their lanes with instances. CPU threads split the instances; on OpenCL each
 * instance is a work-item (one instance runs on the CPU, as qb_local_to_model does).
 */
QB_API qb_status qb_local_to_model_batch(qb_context *ctx, const int16_t *parents,
                                         size_t joint_count, size_t instances,
                                         qb_const_pose_soa local, qb_pose_soa model);

/* ------------------------------------------------------------------------------------------ */
/* Skinning palettes                                                                            */

/*
 * Joint matrices for linear blend skinning: out[12 j ..] is the 3x4 row-major matrix
 * [s R | t] of model[j] inverse_bind[j] (rows r0, r1, r2; p' = M (p, 1)). Scales may be NULL
 * (unit). With check_inputs, non-finite values and rotations whose norm is further than the
 * context's unit_tolerance (default 1e-3) from 1 are refused, naming the pose and the joint.
 * Built on the host, the same on every backend.
 */
QB_API qb_status qb_palette_matrices(qb_context *ctx, qb_const_pose_soa model,
                                     qb_const_pose_soa inverse_bind, size_t joint_count, float *out);

/*
 * Unit dual quaternions for dual-quaternion skinning: out[8 j ..] = (real x y z w, dual x y z
 * w) of the rigid transform model[j] inverse_bind[j]: real = q, dual = (1/2) (t, 0) q.
 * Dual quaternions carry no scale: a composed scale further than 1e-3 from 1 is refused with
 * QB_ERR_INVALID_INPUT naming the joint (scales NULL: unit), with or without check_inputs.
 * check_inputs checks the poses as for qb_palette_matrices.
 */
QB_API qb_status qb_palette_dual_quats(qb_context *ctx, qb_const_pose_soa model,
                                       qb_const_pose_soa inverse_bind, size_t joint_count,
                                       float *out);

/* ------------------------------------------------------------------------------------------ */
/* Skinning                                                                                     */

/*
 * A vertex attribute of 3 floats with a byte stride: component c of vertex v is at
 * (const char *)c_ptr + v * stride. SoA streams: three arrays, stride 4. Interleaved (AoS)
 * vertices: x = base + offset, y = x + 1, z = x + 2, stride = the vertex size. stride must
 * be a multiple of 4.
 */
typedef struct {
    const float *x, *y, *z;
    size_t stride;
} qb_attr3;

typedef struct {
    float *x, *y, *z;
    size_t stride;
} qb_attr3_out;

/*
 * A skinning job over vertex_count vertices with `influences` (1..8) influences each: the
 * influences of vertex v are joints[k] and weights[k], k < influences, consecutive from
 * (const char *)joints + v * joint_stride and (const char *)weights + v * weight_stride
 * (packed streams: strides 2 * influences and 4 * influences; or fields of an AoS vertex).
 * Weights are >= 0 and sum to 1 within 1e-3; joints are < the palette's joint count, which is
 * at most 65536. normals.x == NULL: no normals (out_normals is then ignored).
 */
typedef struct {
    size_t vertex_count;
    int influences;
    const uint16_t *joints;
    size_t joint_stride;
    const float *weights;
    size_t weight_stride;
    qb_attr3 positions;
    qb_attr3 normals;
    qb_attr3_out out_positions;
    qb_attr3_out out_normals;
} qb_skin_desc;

/*
 * Linear blend skinning: p' = (sum_k w_k M[j_k]) (p, 1), n' = (sum_k w_k M[j_k]) (n, 0), with
 * the palette of qb_palette_matrices (float[12 * joint_count]). Normals are not renormalised
 * (as in ozz; with uniform scales n' is parallel to the exact normal).
 * check_inputs: joint indices >= joint_count, negative or non-finite weights, weights whose
 * sum is not within 1e-3 of 1 and non-finite positions or normals are refused naming the
 * vertex and influence. Without checks, an index out of range reads joint joint_count - 1
 * (that vertex's result is then meaningless), never memory outside the palette.
 * Outputs must not overlap the inputs (in-place skinning is not supported).
 */
QB_API qb_status qb_skin_lbs(qb_context *ctx, const float *palette, size_t joint_count,
                             const qb_skin_desc *desc);

/*
 * Dual-quaternion skinning (Kavan, Collins, Zara, O'Sullivan 2007, "Skinning with dual
 * quaternions"; 2008, "Geometric skinning with approximate dual quaternion blending"): the
 * unit dual quaternions of qb_palette_dual_quats (float[8 * joint_count]) are blended with
 * weights, each negated where its real part lies in the other hemisphere from the vertex's
 * largest-weight influence, divided by the norm of the blended real part, and applied to the
 * point; normals are rotated by the real part only. Checks as for qb_skin_lbs.
 */
QB_API qb_status qb_skin_dqs(qb_context *ctx, const float *palette, size_t joint_count,
                             const qb_skin_desc *desc);

/* ------------------------------------------------------------------------------------------ */
/* Blending                                                                                     */

/*
 * Pose blending with ozz-animation's BlendingJob semantics (ozz/animation/runtime/
 * blending_job.h), with exact normalisation where ozz uses reciprocal square-root estimates.
 * For each joint j (and, in the crowd form, each instance):
 *
 * 1. Normal layers, in order. A layer contributes where its weight is > 0 (others are
 *    skipped); it adds with w = weight x max(joint_weights[j], 0), or w = weight without
 *    joint weights:
 *        T += w t,  S += w s,  W += w,
 *        Q += w q, with q negated first where Q . q < 0 (shortest path; Q starts at 0, so the
 *        first contributing layer is taken as it is).
 * 2. The rest pose: where W < threshold it adds as a layer of weight threshold - W, and W
 *    becomes threshold. ozz decides this per joint when a contributing layer has joint
 *    weights and once for the pose (against the summed layer weights) otherwise; without
 *    joint weights every joint's W is that sum, so the per-joint rule gives the same result
 *    in both cases. With no contributing layer at all the output is the rest pose exactly.
 * 3. Normalisation: q = Q / |Q|, t = T / W, s = S / W (exact square root and divisions).
 * 4. Additive layers, in order, each with w = |weight| x max(joint_weights[j], 0) (or
 *    |weight|); weight 0 is skipped. The additive rotation a is first negated where a_w < 0:
 *        t += w t_a,  q = normalise(w a_x, w a_y, w a_z, w (a_w - 1) + 1) q  (pre-multiplied),
 *        s *= (1 - w) + w s_a;
 *    a negative weight subtracts, as ozz does: t -= w t_a, the rotation's conjugate, s /= ...
 *
 * Poses: rest and every layer hold joint_count transforms; translation.x == NULL reads as
 * zero translations and scale == NULL as unit scales; out.translation.x == NULL or out.scale
 * == NULL is not written. out may be the very arrays of rest or of one layer (in place); any
 * other overlap of out with an input (or of out's arrays with one another) is refused with
 * QB_ERR_INVALID_ARGUMENT. threshold must be finite and > 0 (ozz's default is 0.1).
 * Refused with QB_ERR_INVALID_ARGUMENT: NULL ctx, rest, out or layer rotation arrays, NULL
 * layers or additive with a count, joint_count 0 with layers, a translation with x set but
 * y or z NULL, a bad threshold. check_inputs adds: non-finite weights and joint weights, and
 * non-finite or zero rotations, non-finite translations and scales are refused with
 * QB_ERR_INVALID_INPUT naming the layer and joint ("layers[1] joint 4: rotation is not
 * finite", "additive[0]: weight nan is not finite", "rest joint 2: ...").
 * Accuracy: within 3e-7 of the formulas in exact arithmetic per rotation component, and
 * relative to 1 + |value| for translations and scales (the scalar backend computes in double
 * and rounds once). CPU threads split the joints; OpenCL blends on the device, one element a
 * work-item (kernels/blend.cl), from a staged copy of the layers.
 */
typedef struct {
    qb_const_pose_soa pose;     /* joint_count local transforms */
    float weight;               /* the layer's weight; a layer with weight <= 0 is skipped
                                   (additive layers: < 0 subtracts, see above) */
    const float *joint_weights; /* NULL, or joint_count per-joint weights (negative read as 0) */
} qb_blend_layer;

QB_API qb_status qb_blend_poses(qb_context *ctx, size_t joint_count, qb_const_pose_soa rest,
                                const qb_blend_layer *layers, size_t layer_count,
                                const qb_blend_layer *additive, size_t additive_count,
                                float threshold, qb_pose_soa out);

/*
 * The crowd form: `instances` characters of one skeleton, SoA across instances as
 * qb_sample_clip_instances writes them (element (joint j, instance i) at j * instances + i),
 * so the wide backends fill their lanes with instances. Every layer's weight is per instance
 * (weights[i]); joint weights and the rest pose (joint_count transforms) are shared. Which
 * layers contribute, and the rest pose's share, are decided per instance. Each instance is
 * bit-identical to qb_blend_poses on that instance's pose, weights and the shared rest, on
 * every backend. In place as for qb_blend_poses (out may be the arrays of one layer; the rest
 * pose only when instances is 1). check_inputs names "layers[k] joint j instance i" and
 * "layers[k] weights[i]". CPU threads split the instances.
 */
typedef struct {
    qb_const_pose_soa pose;     /* joint_count x instances: element (j, i) at j * instances + i */
    const float *weights;       /* [instances]: the layer's weight for each instance */
    const float *joint_weights; /* NULL, or joint_count per-joint weights, shared by the instances */
} qb_blend_crowd_layer;

QB_API qb_status qb_blend_poses_instances(qb_context *ctx, size_t joint_count, size_t instances,
                                          qb_const_pose_soa rest, /* joint_count, shared */
                                          const qb_blend_crowd_layer *layers, size_t layer_count,
                                          const qb_blend_crowd_layer *additive, size_t additive_count,
                                          float threshold, qb_pose_soa out);

/* ------------------------------------------------------------------------------------------ */
/* Per-axis scales and affine model space                                                       */

/*
 * Real rigs carry per-axis scales (glTF TRS, FBX and X matrices). A "3" pose is a pose whose
 * scale has three components: the transform (q, t, s) maps p to R(q) diag(s) p + t, its
 * matrix is the affine [R(q) diag(s) | t]. Composed down a hierarchy such transforms are no
 * longer of that form (a scale under a rotation becomes shear), so model space is carried as
 * affine 3x4 matrices, as ozz-animation does: M_j = M_parent(j) L_j. A matrix is 12 floats,
 * row-major, the top three rows of the 4x4 [A | t]: p' = A p + t.
 */
typedef struct {
    qb_quat_soa rotation;
    qb_vec3_soa translation;
    qb_vec3_soa scale; /* x == NULL: not written */
} qb_pose3_soa;

typedef struct {
    qb_const_quat_soa rotation;
    qb_const_vec3_soa translation; /* x == NULL: zero translations */
    qb_const_vec3_soa scale;       /* x == NULL: unit scales */
} qb_const_pose3_soa;

/*
 * qb_sample_clip and qb_sample_clip_instances with per-axis scales: rotations and
 * translations bit-identical to what those give; scales per axis, interpolated as
 * translations are (linear, the same cubic Hermite with QB_INTERP_SPLINE), on every backend
 * (OpenCL on the device). A clip with uniform scales gives (s, s, s), one without scales
 * (1, 1, 1); in a clip with per-axis scales, a track with uniform scale keys gives (s, s, s)
 * and one without scale keys is sampled as keys of (1, 1, 1). out.scale.x == NULL skips
 * scales, out.translation.x == NULL translations.
 * Arguments, cursor and checks as for qb_sample_clip and qb_sample_clip_instances (the
 * crowd's layout too). The uniform-scale entry points (qb_sample_clip, qb_track_sample,
 * qb_sample_clip_instances, qb_sample_clips_instances) refuse a clip with per-axis scales
 * when asked for scales (out.scale != NULL) with QB_ERR_INVALID_ARGUMENT, and sample its
 * rotations and translations as usual otherwise.
 */
QB_API qb_status qb_sample_clip3(qb_context *ctx, const qb_clip *clip, float time,
                                 qb_sample_mode mode, qb_sample_cursor *cursor, qb_pose3_soa out);
QB_API qb_status qb_sample_clip_instances3(qb_context *ctx, const qb_clip *clip,
                                           const float *times, size_t instances,
                                           qb_sample_mode mode, qb_pose3_soa out);

/*
 * Affine model-space matrices of a skeleton (parents as for qb_local_to_model):
 * model[12 j ..] = M_j = M_parents[j] L_j, M_j = L_j for roots, L_j = [R(q_j) diag(s_j) | t_j].
 * Rotations are normalised first (a zero rotation is refused with check_inputs, read as the
 * identity without). Each entry in double from the float inputs and the parent's matrix as
 * written, rounded once: on the host, the same bits on every backend (a crowd's instances
 * side by side in the SIMD backends' double lanes).
 * Scales may be negative (a mirror), not zero. model must not overlap local (refused with
 * QB_ERR_INVALID_ARGUMENT). check_inputs: non-finite values, rotations further than
 * unit_tolerance from unit norm, and zero or non-finite scales are refused naming the joint
 * and instance ("joint J instance I").
 */
QB_API qb_status qb_local_to_model_affine(qb_context *ctx, const int16_t *parents,
                                          size_t joint_count, qb_const_pose3_soa local,
                                          float *model);

/*
 * The same for `instances` copies of one skeleton: local element (joint j, instance i) at
 * index j * instances + i (the layout of qb_sample_clip_instances3), model matrices instance
 * after instance: M of (j, i) at model[12 (i * joint_count + j) ..], so that each instance's
 * matrices are one palette input. CPU threads split the instances.
 */
QB_API qb_status qb_local_to_model_affine_batch(qb_context *ctx, const int16_t *parents,
                                                size_t joint_count, size_t instances,
                                                qb_const_pose3_soa local, float *model);

/*
 * LBS palette from affine matrices: out[12 b ..] = model[remap[b]] inverse_bind[b] for
 * b < count, matrices as above (inverse_bind: count matrices). remap NULL: model[b], count <=
 * joint_count (QB_ERR_INVALID_ARGUMENT otherwise); remap[b] >= joint_count is refused with
 * QB_ERR_INVALID_INPUT naming b, with or without check_inputs. This is the palette of a mesh
 * that uses `count` of the skeleton's joint_count joints (ozz's joint remaps); qb_skin_lbs
 * takes it as it is. In double, rounded once, on the host for every backend; out must not
 * overlap the inputs. check_inputs: non-finite entries of the matrices read are refused
 * naming the matrix ("model matrix J", "inverse_bind matrix B").
 */
QB_API qb_status qb_palette_matrices_affine(qb_context *ctx, const float *model,
                                            size_t joint_count, const uint16_t *remap,
                                            const float *inverse_bind, size_t count, float *out);

/*
 * Dual quaternions (layout of qb_palette_dual_quats) of rigid 3x4 matrices, a palette of
 * qb_palette_matrices_affine: real = q of A (Shepperd's method in double, normalised, w >= 0),
 * dual = (1/2) (t, 0) q. Dual quaternions carry rotation and translation only: a matrix
 * whose A is not a rotation (max |A^T A - I| entry > 2e-3, or det A < 0) is refused with
 * QB_ERR_INVALID_INPUT naming it ("matrix B"), with or without check_inputs; check_inputs
 * also names a non-finite row. On the host for every backend.
 */
QB_API qb_status qb_palette_dual_quats_from_matrices(qb_context *ctx, const float *matrices,
                                                     size_t count, float *out);

#ifdef __cplusplus
}
#endif

#endif /* QBATCH_QBATCH_ANIM_H */
