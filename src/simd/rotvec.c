/* The rotation-vector kernels of one ISA: the maths of rotvec.h through the loop drivers of map.h. */
#include "map.h"
#include "rotvec.h"

QB_SOA_KERNEL(quat_conjugate, 4, 4, quat_conjugate_body)
QB_SOA_KERNEL(quat_log, 4, 3, quat_log_body)
QB_SOA_KERNEL(quat_exp, 3, 4, quat_exp_body)
QB_SOA_KERNEL(quat_interp_lie, 9, 4, quat_interp_lie_body)
