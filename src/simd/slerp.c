/* The slerp kernels of one ISA: the maths of slerp.h through the loop drivers of map.h. */
#include "map.h"
#include "slerp.h"

/* HIGH: runs of pairs whose t all lie in [0, 1] take the interior form alone, runs whose t
 * all lie in [-1, 2] the interior and beyond forms (slerp.h), the others the general body */
QB_INLINE int slerp_pair_kind(const qb_streams *s, size_t i)
{
    vf t = v_load(s->in[8] + i), t2 = v_load(s->in[8] + i + QB_W);
    if (v_all(slerp_interior(t)) & v_all(slerp_interior(t2))) return 1;
    return v_all(slerp_within(t)) & v_all(slerp_within(t2)) ? 2 : 0;
}
QB_SOA_KERNEL_SPLIT(slerp_high, 9, 4, slerp_pair_kind, 2, slerp_interior_coef, slerp_interior_apply, 3,
                    slerp_within_coef, slerp_within_apply, 5, 3, slerp_high_p1, slerp_high_p2, slerp_high_p3)
QB_SOA_KERNEL_2PHASE(slerp_fast, 9, 4, 2, slerp_fast_coef, slerp_fast_apply)
QB_AOS_QQT_KERNEL(slerp_aos_high, slerp_high_body)
QB_AOS_QQT_KERNEL(slerp_aos_fast, slerp_fast_body)
