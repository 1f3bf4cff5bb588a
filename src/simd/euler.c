/* The Euler-angle kernels of one ISA: the instances of euler.h through the loop drivers of map.h. */
#include "map.h"
#include "euler.h"

QB_SOA_KERNEL(from_euler_tb_p, 3, 4, from_euler_tb_p_body)
QB_SOA_KERNEL(from_euler_tb_n, 3, 4, from_euler_tb_n_body)
QB_SOA_KERNEL(from_euler_pr_p, 3, 4, from_euler_pr_p_body)
QB_SOA_KERNEL(from_euler_pr_n, 3, 4, from_euler_pr_n_body)
QB_SOA_KERNEL(to_euler_tb_p, 4, 3, to_euler_tb_p_body)
QB_SOA_KERNEL(to_euler_tb_n, 4, 3, to_euler_tb_n_body)
QB_SOA_KERNEL(to_euler_pr_p, 4, 3, to_euler_pr_p_body)
QB_SOA_KERNEL(to_euler_pr_n, 4, 3, to_euler_pr_n_body)
QB_SOA_KERNEL(to_euler_tb_pi, 4, 3, to_euler_tb_pi_body)
QB_SOA_KERNEL(to_euler_tb_ni, 4, 3, to_euler_tb_ni_body)
QB_SOA_KERNEL(to_euler_pr_pi, 4, 3, to_euler_pr_pi_body)
QB_SOA_KERNEL(to_euler_pr_ni, 4, 3, to_euler_pr_ni_body)
