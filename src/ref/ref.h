/*
 * The portable C reference: the oracle every other backend is checked against.
 *
 * Written for clarity and accuracy rather than speed: HIGH-accuracy operations compute in
 * double from the float inputs and round once at the end, so they are within about half a
 * float ulp of the exact result. The FAST slerp is the float polynomial algorithm itself
 * (src/poly.h), so that the FAST path has a reference with the same maths as the SIMD code.
 * Compiled without ISA flags and with -ffp-contract=off. The animation half (sample.c,
 * spline.c, l2m.c, skin.c) implements src/anim_jobs.h's table the same way, in double.
 */
#ifndef QBATCH_REF_H
#define QBATCH_REF_H

#include <math.h>

#include "../anim_jobs.h"
#include "../ops.h"

/* One element: in[] holds the element's inputs in stream order (an AoS stream contributes its
 * stride's worth of floats), out[] its outputs likewise. */
typedef void (*qb_ref_elem)(const float *in, float *out);

/* Runs f on every element, gathering and scattering through the op's stream strides. */
static inline __attribute__((always_inline)) void qb_ref_map(const qb_streams *s, size_t n,
                                                             qb_op op, qb_ref_elem f)
{
    const qb_op_desc *d = &qb_op_descs[op];
    for (size_t i = 0; i < n; i++) {
        float in[QB_MAX_IN * 4], out[QB_MAX_OUT * 4];
        int k = 0;
        for (int j = 0; j < d->n_in; j++)
            for (int c = 0; c < d->in_stride[j]; c++) in[k++] = s->in[j][i * d->in_stride[j] + c];
        f(in, out);
        k = 0;
        for (int j = 0; j < d->n_out; j++)
            for (int c = 0; c < d->out_stride[j]; c++) s->out[j][i * d->out_stride[j] + c] = out[k++];
    }
}

/* Defines the kernel qb_ref_<name> from an element function. */
#define QB_REF_KERNEL(name, op, elem) \
    void qb_ref_##name(const qb_streams *s, size_t n) { qb_ref_map(s, n, op, elem); }

/* double-precision helpers */
static inline double qb_ref_dot4(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}
/* q / |q| in double; a zero q gives NaN. */
static inline void qb_ref_unit4(const float *q, double *u)
{
    double n = sqrt((double)q[0] * q[0] + (double)q[1] * q[1] + (double)q[2] * q[2] +
                    (double)q[3] * q[3]);
    for (int i = 0; i < 4; i++) u[i] = q[i] / n;
}

void qb_ref_slerp_high(const qb_streams *s, size_t n);
void qb_ref_slerp_fast(const qb_streams *s, size_t n);
void qb_ref_slerp_aos_high(const qb_streams *s, size_t n);
void qb_ref_slerp_aos_fast(const qb_streams *s, size_t n);
void qb_ref_nlerp(const qb_streams *s, size_t n);
void qb_ref_nlerp_aos(const qb_streams *s, size_t n);
void qb_ref_rotate(const qb_streams *s, size_t n);
void qb_ref_rotate_aos(const qb_streams *s, size_t n);
void qb_ref_quat_mul(const qb_streams *s, size_t n);
void qb_ref_quat_to_mat3(const qb_streams *s, size_t n);
void qb_ref_mat3_to_quat(const qb_streams *s, size_t n);
void qb_ref_axis_angle_to_quat(const qb_streams *s, size_t n);
void qb_ref_quat_normalize(const qb_streams *s, size_t n);
void qb_ref_quat_conjugate(const qb_streams *s, size_t n);
void qb_ref_quat_log(const qb_streams *s, size_t n);
void qb_ref_quat_exp(const qb_streams *s, size_t n);
void qb_ref_quat_interp_lie(const qb_streams *s, size_t n);
/* the Euler instances, in the order of the QB_OP_FROM_EULER and QB_OP_TO_EULER ops */
void qb_ref_from_euler_tb_p(const qb_streams *s, size_t n);
void qb_ref_from_euler_tb_n(const qb_streams *s, size_t n);
void qb_ref_from_euler_pr_p(const qb_streams *s, size_t n);
void qb_ref_from_euler_pr_n(const qb_streams *s, size_t n);
void qb_ref_to_euler_tb_p(const qb_streams *s, size_t n);
void qb_ref_to_euler_tb_n(const qb_streams *s, size_t n);
void qb_ref_to_euler_pr_p(const qb_streams *s, size_t n);
void qb_ref_to_euler_pr_n(const qb_streams *s, size_t n);
void qb_ref_to_euler_tb_pi(const qb_streams *s, size_t n);
void qb_ref_to_euler_tb_ni(const qb_streams *s, size_t n);
void qb_ref_to_euler_pr_pi(const qb_streams *s, size_t n);
void qb_ref_to_euler_pr_ni(const qb_streams *s, size_t n);

/* the animation table's reference kernels (anim_table.c) */
void qb_ref_anim_sample(const qb_sample_job *j, size_t n);
void qb_ref_anim_l2m(const qb_l2m_job *j, size_t i0, size_t i1);
void qb_ref_anim_l2m_affine(const qb_affine_job *j, size_t i0, size_t i1);
void qb_ref_anim_skin_lbs(const qb_skin_job *j, size_t v0, size_t v1);
void qb_ref_anim_skin_dqs(const qb_skin_job *j, size_t v0, size_t v1);
void qb_ref_anim_blend(const qb_blend_job *j, size_t r0, size_t r1, size_t l0, size_t l1);
int qb_ref_anim_blend_take(const qb_blend_args *a, qb_blend_job *jb, qb_blend_src *src);
/* QB_INTERP_SPLINE: rotation (unit) and, where asked, translation and scale at fraction u of
 * the segment from key a0 to a1 (a1 == a0 at a track's last key), in double (spline.c) */
void qb_ref_spline_eval(const qb_clip *c, size_t a0, size_t a1, double u, double *out_r, double *out_t,
                        double *out_s);

#endif /* QBATCH_REF_H */
