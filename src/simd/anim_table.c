/* This ISA's animation table (compiled once per ISA, like table.c). */
#include "../anim/anim.h"
#include "vec.h"

void QB_FN(anim_sample)(const qb_sample_job *j, size_t n);
void QB_FN(anim_l2m)(const qb_l2m_job *j, size_t i0, size_t i1);
void QB_FN(anim_skin_lbs)(const qb_skin_job *j, size_t v0, size_t v1);
void QB_FN(anim_skin_dqs)(const qb_skin_job *j, size_t v0, size_t v1);

#if defined(QB_ISA_AVX512)
#define QB_ANIM_TABLE qb_anim_table_avx512
#elif defined(QB_ISA_AVX2)
#define QB_ANIM_TABLE qb_anim_table_avx2
#else
#define QB_ANIM_TABLE qb_anim_table_sse41
#endif

const qb_anim_table QB_ANIM_TABLE = {QB_FN(anim_sample), QB_FN(anim_l2m), QB_FN(anim_skin_lbs),
                                     QB_FN(anim_skin_dqs)};
