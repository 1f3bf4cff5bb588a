/* The scalar backend's function table. */
#include "ref.h"

#define BOTH(f) {f, f}

const qb_kernel_table qb_table_scalar = {.fn = {
    [QB_OP_SLERP] = {qb_ref_slerp_high, qb_ref_slerp_fast},
    [QB_OP_NLERP] = BOTH(qb_ref_nlerp),
    [QB_OP_ROTATE] = BOTH(qb_ref_rotate),
    [QB_OP_QUAT_MUL] = BOTH(qb_ref_quat_mul),
    [QB_OP_QUAT_TO_MAT3] = BOTH(qb_ref_quat_to_mat3),
    [QB_OP_MAT3_TO_QUAT] = BOTH(qb_ref_mat3_to_quat),
    [QB_OP_AXIS_ANGLE_TO_QUAT] = BOTH(qb_ref_axis_angle_to_quat),
    [QB_OP_QUAT_NORMALIZE] = BOTH(qb_ref_quat_normalize),
    [QB_OP_SLERP_AOS] = {qb_ref_slerp_aos_high, qb_ref_slerp_aos_fast},
    [QB_OP_NLERP_AOS] = BOTH(qb_ref_nlerp_aos),
    [QB_OP_ROTATE_AOS] = BOTH(qb_ref_rotate_aos),
    [QB_OP_QUAT_CONJUGATE] = BOTH(qb_ref_quat_conjugate),
    [QB_OP_QUAT_LOG] = BOTH(qb_ref_quat_log),
    [QB_OP_QUAT_EXP] = BOTH(qb_ref_quat_exp),
    [QB_OP_QUAT_INTERP_LIE] = BOTH(qb_ref_quat_interp_lie),
    [QB_OP_FROM_EULER] = BOTH(qb_ref_from_euler_tb_p), BOTH(qb_ref_from_euler_tb_n),
    BOTH(qb_ref_from_euler_pr_p), BOTH(qb_ref_from_euler_pr_n),
    [QB_OP_TO_EULER] = BOTH(qb_ref_to_euler_tb_p), BOTH(qb_ref_to_euler_tb_n),
    BOTH(qb_ref_to_euler_pr_p), BOTH(qb_ref_to_euler_pr_n), BOTH(qb_ref_to_euler_tb_pi),
    BOTH(qb_ref_to_euler_tb_ni), BOTH(qb_ref_to_euler_pr_pi), BOTH(qb_ref_to_euler_pr_ni),
}};
