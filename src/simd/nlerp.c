/* The nlerp kernels of one ISA: the maths of nlerp.h through the loop drivers of map.h. */
#include "map.h"
#include "nlerp.h"

QB_SOA_KERNEL(nlerp, 9, 4, nlerp_body)
QB_AOS_QQT_KERNEL(nlerp_aos, nlerp_body)
