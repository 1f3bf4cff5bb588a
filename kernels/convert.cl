/* Conversions: the maths of src/simd/convert.h. */
QB_SOA_KERNEL(qb_quat_to_mat3, 4, 9, quat_to_mat3_body)
QB_SOA_KERNEL(qb_mat3_to_quat, 9, 4, mat3_to_quat_body)
QB_SOA_KERNEL(qb_axis_angle_to_quat, 4, 4, axis_angle_to_quat_body)
QB_SOA_KERNEL(qb_quat_normalize, 4, 4, quat_normalize_body)
