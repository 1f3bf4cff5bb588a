/* The convert kernels of one ISA: the maths of convert.h through the loop drivers of map.h. */
#include "map.h"
#include "convert.h"

QB_SOA_KERNEL(quat_to_mat3, 4, 9, quat_to_mat3_body)
QB_SOA_KERNEL(mat3_to_quat, 9, 4, mat3_to_quat_body)
QB_SOA_KERNEL(axis_angle_to_quat, 4, 4, axis_angle_to_quat_body)
QB_SOA_KERNEL(quat_normalize, 4, 4, quat_normalize_body)
