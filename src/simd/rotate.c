/* The rotate kernels of one ISA: the maths of rotate.h through the loop drivers of map.h. */
#include "map.h"
#include "rotate.h"

QB_SOA_KERNEL(rotate, 7, 3, rotate_body)
QB_AOS_QP_KERNEL(rotate_aos, rotate_body)
