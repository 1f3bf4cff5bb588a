/* This ISA's animation table (compiled once per ISA, like ../table.c). */
#include "../../anim_jobs.h"
#include "../vec.h"

void QB_FN(anim_sample)(const qb_sample_job *j, size_t n);
void QB_FN(anim_l2m)(const qb_l2m_job *j, size_t i0, size_t i1);
void QB_FN(anim_skin_lbs)(const qb_skin_job *j, size_t v0, size_t v1);
void QB_FN(anim_skin_dqs)(const qb_skin_job *j, size_t v0, size_t v1);
void QB_FN(anim_blend)(const qb_blend_job *j, size_t r0, size_t r1, size_t l0, size_t l1);
void QB_FN(anim_l2m_affine)(const qb_affine_job *j, size_t i0, size_t i1);
int QB_FN(anim_blend_take)(const qb_blend_args *a, qb_blend_job *jb, qb_blend_src *src);

const qb_anim_table QB_ANIM_TABLE = {QB_FN(anim_sample), QB_FN(anim_l2m), QB_FN(anim_skin_lbs),
                                     QB_FN(anim_skin_dqs), QB_FN(anim_blend), QB_FN(anim_l2m_affine),
                                     QB_FN(anim_blend_take)};
