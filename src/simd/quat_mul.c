/* The quat_mul kernels of one ISA: the maths of quat_mul.h through the loop drivers of map.h. */
#include "map.h"
#include "quat_mul.h"

QB_SOA_KERNEL(quat_mul, 8, 4, quat_mul_body)
