/* Euler angles: the instances of src/simd/euler.h (embedded before this file), through the
 * drivers of common.cl. */
QB_SOA_KERNEL(qb_from_euler_tb_p, 3, 4, from_euler_tb_p_body)
QB_SOA_KERNEL(qb_from_euler_tb_n, 3, 4, from_euler_tb_n_body)
QB_SOA_KERNEL(qb_from_euler_pr_p, 3, 4, from_euler_pr_p_body)
QB_SOA_KERNEL(qb_from_euler_pr_n, 3, 4, from_euler_pr_n_body)
QB_SOA_KERNEL(qb_to_euler_tb_p, 4, 3, to_euler_tb_p_body)
QB_SOA_KERNEL(qb_to_euler_tb_n, 4, 3, to_euler_tb_n_body)
QB_SOA_KERNEL(qb_to_euler_pr_p, 4, 3, to_euler_pr_p_body)
QB_SOA_KERNEL(qb_to_euler_pr_n, 4, 3, to_euler_pr_n_body)
QB_SOA_KERNEL(qb_to_euler_tb_pi, 4, 3, to_euler_tb_pi_body)
QB_SOA_KERNEL(qb_to_euler_tb_ni, 4, 3, to_euler_tb_ni_body)
QB_SOA_KERNEL(qb_to_euler_pr_pi, 4, 3, to_euler_pr_pi_body)
QB_SOA_KERNEL(qb_to_euler_pr_ni, 4, 3, to_euler_pr_ni_body)
