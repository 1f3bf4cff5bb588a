/* This ISA's function table (the file is compiled once per ISA, like every kernel here). */
#include "vec.h"
#include "../ops.h"

#define K(name) void QB_FN(name)(const qb_streams *s, size_t n);
K(slerp_high) K(slerp_fast) K(slerp_aos_high) K(slerp_aos_fast) K(nlerp) K(nlerp_aos)
K(rotate) K(rotate_aos) K(quat_mul) K(quat_to_mat3) K(mat3_to_quat) K(axis_angle_to_quat)
K(quat_normalize) K(quat_conjugate) K(quat_log) K(quat_exp) K(quat_interp_lie)
K(from_euler_tb_p) K(from_euler_tb_n) K(from_euler_pr_p) K(from_euler_pr_n) K(to_euler_tb_p) K(to_euler_tb_n)
K(to_euler_pr_p) K(to_euler_pr_n) K(to_euler_tb_pi) K(to_euler_tb_ni) K(to_euler_pr_pi) K(to_euler_pr_ni)
#undef K
int QB_FN(screen)(const qb_op_desc *d, const qb_streams *s, size_t i0, size_t m, float lo, float hi, float lim,
                  float margin);

#define BOTH(f) {f, f}

const qb_kernel_table QB_TABLE = {.fn = {
    [QB_OP_SLERP] = {QB_FN(slerp_high), QB_FN(slerp_fast)},
    [QB_OP_NLERP] = BOTH(QB_FN(nlerp)),
    [QB_OP_ROTATE] = BOTH(QB_FN(rotate)),
    [QB_OP_QUAT_MUL] = BOTH(QB_FN(quat_mul)),
    [QB_OP_QUAT_TO_MAT3] = BOTH(QB_FN(quat_to_mat3)),
    [QB_OP_MAT3_TO_QUAT] = BOTH(QB_FN(mat3_to_quat)),
    [QB_OP_AXIS_ANGLE_TO_QUAT] = BOTH(QB_FN(axis_angle_to_quat)),
    [QB_OP_QUAT_NORMALIZE] = BOTH(QB_FN(quat_normalize)),
    [QB_OP_SLERP_AOS] = {QB_FN(slerp_aos_high), QB_FN(slerp_aos_fast)},
    [QB_OP_NLERP_AOS] = BOTH(QB_FN(nlerp_aos)),
    [QB_OP_ROTATE_AOS] = BOTH(QB_FN(rotate_aos)),
    [QB_OP_QUAT_CONJUGATE] = BOTH(QB_FN(quat_conjugate)),
    [QB_OP_QUAT_LOG] = BOTH(QB_FN(quat_log)),
    [QB_OP_QUAT_EXP] = BOTH(QB_FN(quat_exp)),
    [QB_OP_QUAT_INTERP_LIE] = BOTH(QB_FN(quat_interp_lie)),
    [QB_OP_FROM_EULER] = BOTH(QB_FN(from_euler_tb_p)), BOTH(QB_FN(from_euler_tb_n)),
    BOTH(QB_FN(from_euler_pr_p)), BOTH(QB_FN(from_euler_pr_n)),
    [QB_OP_TO_EULER] = BOTH(QB_FN(to_euler_tb_p)), BOTH(QB_FN(to_euler_tb_n)),
    BOTH(QB_FN(to_euler_pr_p)), BOTH(QB_FN(to_euler_pr_n)), BOTH(QB_FN(to_euler_tb_pi)),
    BOTH(QB_FN(to_euler_tb_ni)), BOTH(QB_FN(to_euler_pr_pi)), BOTH(QB_FN(to_euler_pr_ni)),
}, .screen = QB_FN(screen)};
