/* slerp (HIGH and FAST) and nlerp, SoA and AoS: the maths of src/simd/slerp.h and nlerp.h
 * (embedded before this file), through the drivers of common.cl. */
QB_SOA_KERNEL(qb_slerp_high, 9, 4, slerp_high_body)
QB_SOA_KERNEL(qb_slerp_fast, 9, 4, slerp_fast_body)
QB_SOA_KERNEL(qb_nlerp, 9, 4, nlerp_body)
QB_AOS_QQT_KERNEL(qb_slerp_aos_high, slerp_high_body)
QB_AOS_QQT_KERNEL(qb_slerp_aos_fast, slerp_fast_body)
QB_AOS_QQT_KERNEL(qb_nlerp_aos, nlerp_body)
