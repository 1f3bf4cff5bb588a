/* The slerp kernels of one ISA: the maths of slerp.h through the loop drivers of map.h. */
#include "map.h"
#include "slerp.h"

QB_SOA_KERNEL(slerp_high, 9, 4, slerp_high_body)
QB_SOA_KERNEL(slerp_fast, 9, 4, slerp_fast_body)
QB_AOS_QQT_KERNEL(slerp_aos_high, slerp_high_body)
QB_AOS_QQT_KERNEL(slerp_aos_fast, slerp_fast_body)
