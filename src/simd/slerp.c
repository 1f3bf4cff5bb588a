/* The slerp kernels of one ISA: the maths of slerp.h through the loop drivers of map.h. */
#include "map.h"
#include "slerp.h"

QB_SOA_KERNEL_3PHASE(slerp_high, 9, 4, 5, 3, slerp_high_angle, slerp_high_trig, slerp_high_apply)
QB_SOA_KERNEL_2PHASE(slerp_fast, 9, 4, 2, slerp_fast_coef, slerp_fast_apply)
QB_AOS_QQT_KERNEL(slerp_aos_high, slerp_high_body)
QB_AOS_QQT_KERNEL(slerp_aos_fast, slerp_fast_body)
