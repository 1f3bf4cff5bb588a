/* Point rotation and the Hamilton product: the maths of src/simd/rotate.h and quat_mul.h. */
QB_SOA_KERNEL(qb_rotate, 7, 3, rotate_body)
QB_AOS_QP_KERNEL(qb_rotate_aos, rotate_body)
QB_SOA_KERNEL(qb_quat_mul, 8, 4, quat_mul_body)
