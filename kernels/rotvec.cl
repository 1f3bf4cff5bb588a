/* The conjugate, log, exp and the Lie-group interpolation: the maths of src/simd/rotvec.h
 * (embedded before this file), through the drivers of common.cl. */
QB_SOA_KERNEL(qb_quat_conjugate, 4, 4, quat_conjugate_body)
QB_SOA_KERNEL(qb_quat_log, 4, 3, quat_log_body)
QB_SOA_KERNEL(qb_quat_exp, 3, 4, quat_exp_body)
QB_SOA_KERNEL(qb_quat_interp_lie, 9, 4, quat_interp_lie_body)
